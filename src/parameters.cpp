// The table of the method's parameters (parameters.h): one entry per parameter drives the CLI
// flags, validation, the lines.json dump and the Python keywords.
#include "featurelines/parameters.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>

#include "featurelines/errors.h"

namespace fl {
namespace {

// Reads and writes one field of ExtractParams. The cast back is exact: values are validated
// against the entry's type (integral for int, 0/1 for bool) before set() is called.
#define FL_FIELD(field)                                                      \
  [](const ExtractParams& p) -> double { return static_cast<double>(p.field); }, \
      [](ExtractParams& p, double v) { p.field = static_cast<decltype(p.field)>(v); }

constexpr double kInf = std::numeric_limits<double>::infinity();
using T = ParameterType;

// Order = precedence (parameters.h) and the order of lines.json's "parameters".
const ParameterInfo kParameters[] = {
    {"reorder", "", T::integer, 0, 2, false, false,
     "Locality reorder of the mesh inside extract(): 0 off, 1 automatic (only when the vertex "
     "numbering is scrambled), 2 always; outputs keep the input's order",
     false, true, "",
     [](const ExtractParams& p) -> double { return static_cast<double>(p.reorder); },
     [](ExtractParams& p, double v) { p.reorder = static_cast<ExtractParams::Reorder>(static_cast<int>(v)); }},
    {"outlier_distance", "", T::real, 0, 1000, false, false,
     "Vertices farther than this (mean edge lengths) off their neighbours' surface are "
     "impulsive-noise outliers, moved back before any stage (0 = off)",
     false, true, "", FL_FIELD(outliers.distance)},
    {"crease_angle_deg", "crease-angle", T::real, 0, 180, true, true,
     "Crease angle phi of Eq. (3), degrees: normals turning by more than phi make a crease (C0)",
     true, true, "", FL_FIELD(saliency.crease_angle_deg)},
    {"promote_sharp_edges", "", T::boolean, 0, 1, false, false,
     "CAD path: both ends of an edge whose faces turn by more than phi are creases", false, true, "",
     FL_FIELD(promote_sharp_edges)},
    {"shallow_crease_angle_deg", "", T::real, 0, 180, false, false,
     "CAD path: creases of this angle up to phi (chamfers, drafts; not facets of a round) are C0 lines too, degrees (0 = off)",
     false, true, "", FL_FIELD(shallow_creases.min_angle_deg)},
    {"round_boundary_angle_deg", "", T::real, 0, 180, false, false,
     "CAD path: an edge turning by this angle up to phi is a C1 boundary where a round goes on "
     "one face across and the other side is flat (see round_boundary_half_turn), degrees (0 = off)",
     false, true, "", FL_FIELD(shallow_creases.boundary_min_angle_deg)},
    {"round_boundary_flat_fraction", "", T::real, 0, 1, false, false,
     "Round boundaries: the flat side's faces lie within this fraction of the edge's angle of the face beside it",
     false, true, "", FL_FIELD(shallow_creases.boundary_flat_fraction)},
    {"round_boundary_half_turn", "", T::real, 0, 1, false, false,
     "Round boundaries also beside a one-row strip ending at a crease, where the edge turns by at most "
     "this fraction of the round's next edge (an inscribed round's end edge turns half as much; 0 = off)",
     false, true, "", FL_FIELD(shallow_creases.boundary_half_turn)},
    {"smooth", "", T::boolean, 0, 1, false, false,
     "Run the tensor smoothing of Eq. (5) (the noisy path)", false, true, "", FL_FIELD(smooth)},
    {"smooth_iterations", "smooth-iterations", T::integer, 0, 1000, false, false,
     "Iterations t of Eq. (5); setting it also sets smooth = (t > 0)", true, true, "",
     [](const ExtractParams& p) -> double { return p.smoothing.iterations; },
     [](ExtractParams& p, double v) {
       p.smoothing.iterations = static_cast<int>(v);
       p.smooth = v > 0;
     }},
    {"ring", "ring", T::integer, 1, 4, false, false,
     "Neighbourhood ring of smoothing, curvature and neighbour search at once (sets smooth_ring, "
     "curvature_ring, detection_ring)",
     true, false, "", [](const ExtractParams& p) -> double { return p.curvature.ring; },
     [](ExtractParams& p, double v) { p.set_ring(static_cast<int>(v)); }},
    {"smooth_ring", "", T::integer, 1, 4, false, false, "Ring of Eq. (5)'s neighbourhood", false,
     true, "", FL_FIELD(smoothing.ring)},
    {"localisation_iterations", "", T::integer, 0, 1000, false, false,
     "Noisy path: C1 points are localised on the estimate after this many smoothing iterations "
     "(0 = the final one)",
     false, true, "", FL_FIELD(localisation_iterations)},
    {"localisation_min_raw", "", T::boolean, 0, 1, false, false,
     "Noisy path: the C1 localisation profile reads the smaller |k1| of that estimate and of the "
     "unsmoothed tensors' one, vertex by vertex",
     false, true, "", FL_FIELD(localisation_min_raw)},
    {"localisation_raw_ring", "", T::integer, 1, 4, false, false,
     "Noisy path: ring of the unsmoothed estimate's gradient read by localisation_min_raw", false,
     true, "", FL_FIELD(localisation_raw_ring)},
    {"output_curvature_iterations", "", T::integer, 0, 1000, false, false,
     "Noisy path: the reported curvature is Eq. (4) after this many smoothing iterations",
     false, true, "", FL_FIELD(output_curvature_iterations)},
    {"output_curvature_ring", "", T::integer, 0, 4, false, false,
     "Noisy path: ring of the reported curvature's gradient (0 = report the line stages' "
     "estimate)",
     false, true, "", FL_FIELD(output_curvature_ring)},
    {"gap_on_output_curvature", "", T::boolean, 0, 1, false, false,
     "Noisy path: the C1 profile test reads |k1| of the reported curvature's estimate "
     "(output_curvature_iterations / _ring) instead of the line stages' one",
     false, true, "", FL_FIELD(gap_on_output_curvature)},
    {"crease_confirm_fraction", "", T::real, 0, 4, false, false,
     "Noisy path: a raw crease stays one only where its smoothed 1-ring normals spread by this "
     "fraction of phi (0 = off)",
     false, true, "", FL_FIELD(crease_confirm_fraction)},
    {"crease_hysteresis_fraction", "", T::real, 0, 4, false, false,
     "Noisy path: surface vertices beside a crease turning by this fraction of phi extend it "
     "(0 = off)",
     false, true, "", FL_FIELD(crease_hysteresis_fraction)},
    {"demote_continuous_turns", "", T::boolean, 0, 1, false, false,
     "Noisy path: a raw crease whose smoothed normals turn on steadily over rings 1-3 (a fillet, "
     "not a jump) is surface",
     false, true, "", FL_FIELD(demote_continuous_turns)},
    {"area_orientation", "", T::boolean, 0, 1, false, false,
     "Noisy path: where Max's vertex normal points against the area-weighted one, the latter "
     "gives the denoised normals their sign (Max's normal flips under strong noise)",
     false, true, "", FL_FIELD(area_orientation)},
    {"sharp_chain_length", "", T::real, 0, 1000, false, false,
     "Noisy path: pieces of edges turning by more than phi and 6x the median edge's turn, at "
     "least this many mean edge lengths long, are creases after the confirm (0 = off)",
     false, true, "", FL_FIELD(sharp_chain_length)},
    {"strong_noise_confirm_fraction", "", T::real, 0, 4, false, false,
     "Auto mode, noisy path: crease_confirm_fraction reaches this at noise strong_noise_to and "
     "above, rising from strong_noise_from (0 = off)",
     false, true, "", FL_FIELD(strong_noise_confirm_fraction)},
    {"strong_noise_from", "", T::real, 0, 100, false, false,
     "Auto mode: noise estimate (mean edge lengths) where the strong-noise confirm fraction starts to rise",
     false, true, "", FL_FIELD(strong_noise_from)},
    {"strong_noise_to", "", T::real, 0, 100, false, false,
     "Auto mode: noise estimate (mean edge lengths) where the strong-noise confirm fraction is reached",
     false, true, "", FL_FIELD(strong_noise_to)},
    {"strong_noise_side_ratio", "", T::real, 0, 1000, false, false,
     "Auto mode, noisy path: min_side_ratio falls to this at noise strong_noise_to and above, "
     "from strong_noise_from (0 = off)",
     false, true, "", FL_FIELD(strong_noise_side_ratio)},
    {"strong_noise_crease_min_piece", "", T::integer, 0, 1000000, false, false,
     "Auto mode, noisy path: gap_crease_min_piece rises to this at noise strong_noise_to and "
     "above, from strong_noise_from (0 = off)",
     false, true, "", FL_FIELD(strong_noise_crease_min_piece)},
    {"flank_filter_max_noise", "", T::real, 0, 100, false, false,
     "Auto mode, noisy path: the inflection flank filter runs only below this noise estimate, "
     "mean edge lengths (0 = at every level)",
     false, true, "", FL_FIELD(flank_filter_max_noise)},
    {"min_anisotropic_ratio", "", T::real, 0, 1, true, false,
     "Floor of Eq. (5)'s anisotropic length, as a fraction of the edge length", false, true, "",
     FL_FIELD(smoothing.min_anisotropic_ratio)},
    {"curvature_ring", "", T::integer, 1, 4, false, false,
     "Ring of the least-squares normal gradient of Eq. (4)", false, true, "",
     FL_FIELD(curvature.ring)},
    {"exclude_sharp_neighbours", "", T::boolean, 0, 1, false, false,
     "Leave crease/corner neighbours out of a surface vertex's curvature fit", false, true, "",
     FL_FIELD(curvature.exclude_sharp_neighbours)},
    {"gap_ratio", "gap-ratio", T::real, 1, 1000, true, false,
     "Curvature gap threshold e of C1: a ratio above e (or below 1/e) is a gap", true, true, "",
     FL_FIELD(detection.gap_ratio)},
    {"detection_ring", "", T::integer, 1, 4, false, false,
     "Depth of the +-E2 / +-E3 neighbour search of C0-C3", false, true, "",
     FL_FIELD(detection.ring)},
    {"flat_curvature", "flat-curvature", T::real, 0, 1, false, true,
     "Curvature below this many 1/(mean edge length) counts as flat; 0 = automatic (8 x the 10th "
     "percentile of |k1|, clamped to flat_floor_min..flat_floor_max)",
     true, true, "", FL_FIELD(detection.flat_curvature)},
    {"flat_floor_noise_factor", "", T::real, 0, 1000, false, false,
     "Automatic flat floor: this many times the 10th percentile of |k1|", false, true, "",
     FL_FIELD(detection.flat_floor_noise_factor)},
    {"flat_floor_min", "", T::real, 0, 1, false, true,
     "Automatic flat floor: lower clamp, in 1/(mean edge length)", false, true, "",
     FL_FIELD(detection.flat_floor_min)},
    {"flat_floor_max", "", T::real, 0, 1, false, true,
     "Automatic flat floor: upper clamp, in 1/(mean edge length)", false, true, "",
     FL_FIELD(detection.flat_floor_max)},
    {"orthogonal_angle_deg", "", T::real, 0, 90, true, false,
     "C2: the sides' dominant directions must differ by more than this angle, degrees", false, true,
     "", FL_FIELD(detection.orthogonal_angle_deg)},
    {"anisotropy", "", T::real, 0, 1, true, false,
     "Directions and signs are trusted only where |k2| <= anisotropy |k1|", false, true, "",
     FL_FIELD(detection.anisotropy)},
    {"consistency_filter", "", T::boolean, 0, 1, false, false,
     "Keep a point only if a neighbour along +-E3 is a point too", false, true, "",
     FL_FIELD(detection.consistency_filter)},
    {"consistency_filter_sharp", "", T::boolean, 0, 1, false, false,
     "C0 points too must have a point along +-E3 (off: also kept between two crease neighbours on opposite sides)", false, true, "",
     FL_FIELD(detection.consistency_filter_sharp)},
    {"crease_neighbour_fraction", "", T::real, 0, 1, false, false,
     "Consistency filter at creases: an edge must keep this share of its length on the tangent "
     "plane to count as along E3 (0 = the paper's projected rule)",
     false, true, "", FL_FIELD(detection.crease_neighbour_fraction)},
    {"gap_crease_crossing_deg", "", T::real, 0, 90, false, true,
     "CAD path: C1 also compares vertices beside a crease where its line meets the crease at more than this angle, degrees (0 = never)",
     false, true, "", FL_FIELD(detection.gap_crease_crossing_deg)},
    {"thin_gap_band", "", T::boolean, 0, 1, false, false,
     "Keep C1 points only where the curvature step is steepest across the band", false, true, "",
     FL_FIELD(detection.thin_gap_band)},
    {"gap_half_step", "", T::boolean, 0, 1, false, false,
     "C1 by the half-step crossing of the |k1| profile along +-E2 (noisy path)", false, true, "",
     FL_FIELD(detection.gap_half_step)},
    {"gap_reach", "", T::integer, 1, 16, false, false,
     "Steps along +-E2 of the half-step profile and of the C2 crossing walk", false, true, "",
     FL_FIELD(detection.gap_reach)},
    {"gap_crease_min_piece", "", T::integer, 0, 1000000, false, false,
     "Half-step C1: a profile running into a crease is that crease's leak (no gap) only where "
     "the crease is a connected piece of at least this many crease/corner vertices (<= 1 = any)",
     false, true, "", FL_FIELD(detection.gap_crease_min_piece)},
    {"gap_local_ratio", "", T::real, 0, 1000, false, false,
     "Half-step C1: the profile's values gap_reach/2 steps out on each side must differ by more "
     "than this ratio too (a step, not a slow curvature change; 0 = off)",
     false, true, "", FL_FIELD(detection.gap_local_ratio)},
    {"sign_strip_test", "", T::boolean, 0, 1, false, false,
     "C3: no inflection where a flat vertex lies between V and a side", false, true, "",
     FL_FIELD(detection.sign_strip_test)},
    {"orthogonal_crossing", "", T::boolean, 0, 1, false, false,
     "C2 as a zero crossing of the dominance along walks (false = 1-ring sides)", false, true, "",
     FL_FIELD(detection.orthogonal_crossing)},
    {"sign_zero_crossing", "", T::boolean, 0, 1, false, false,
     "C3 only on the zero crossing of the curvature across the line", false, true, "",
     FL_FIELD(detection.sign_zero_crossing)},
    {"inflection_flank_filter", "", T::boolean, 0, 1, false, false,
     "With gap_half_step: drop C1 points on the flanks of an inflection", false, true, "",
     FL_FIELD(detection.inflection_flank_filter)},
    {"gap_filter_cone_deg", "", T::real, 0, 90, false, false,
     "With gap_half_step: a C1 point the consistency filter dropped is kept where at least two "
     "other C1 candidates of its ring lie within this angle of +-E3, degrees (0 = off)",
     false, true, "", FL_FIELD(detection.gap_filter_cone_deg)},
    {"sign_run_length", "", T::integer, 0, 1000000, false, false,
     "Inflection flank filter: a C1 point whose profile valley touches a run of at least this "
     "many C3 points connected by mesh edges is a flank point (low noise only; 0 = off)",
     false, true, "", FL_FIELD(detection.sign_run_length)},
    {"gap_profile_beside_crease", "", T::boolean, 0, 1, false, false,
     "With gap_half_step: the C1 profile also reads the surface vertices beside a crease line "
     "(their fits leave the crease out) instead of ending there",
     false, true, "", FL_FIELD(detection.gap_profile_beside_crease)},
    {"centroid_ring", "", T::integer, 1, 4, false, false,
     "Ring of the centroids that make the representative points", false, true, "",
     FL_FIELD(tracing.centroid_ring)},
    {"max_gather", "", T::real, 0, 1000, true, false,
     "Points farther than this from the seed (mean edge lengths) are not averaged in", false, true,
     "", FL_FIELD(tracing.max_gather)},
    {"max_link", "", T::real, 0, 1000, true, false,
     "Longest link between two representative points, mean edge lengths", false, true, "",
     FL_FIELD(tracing.max_link)},
    {"max_link_c1", "", T::real, 0, 1000, false, false,
     "Longest link between two C1 representatives, mean edge lengths (0 = max_link)", false, true,
     "", FL_FIELD(tracing.max_link_c1)},
    {"link_angle_deg", "", T::real, 0, 90, true, false,
     "Half-angle of the cone around +-E3 searched for the next point, degrees", false, true, "",
     FL_FIELD(tracing.link_angle_deg)},
    {"c1_normal_turn_deg", "", T::real, 0, 180, false, false,
     "Largest turn of the surface normal between two C1 points linked or bridged into one line, "
     "degrees (0 = off; the noisy path sets 45)",
     false, true, "", FL_FIELD(tracing.c1_normal_turn_deg)},
    {"round_crease_kink", "", T::real, 0, 1, false, false,
     "A crease line whose profile across is more bend than kink (mean kink share under this) is the "
     "middle of a round and dropped (0 = off; the noisy path sets 0.25)",
     false, true, "", FL_FIELD(tracing.round_crease_kink)},
    {"min_length", "min-length", T::real, 0, 1e6, false, false,
     "Drop open lines shorter than this many mean edge lengths", true, true, "",
     FL_FIELD(tracing.min_length)},
    {"min_kind_run", "", T::integer, 0, 1000, false, false,
     "Runs of fewer points than this take their neighbours' kind", false, true, "",
     FL_FIELD(tracing.min_kind_run)},
    {"crease_side_radius", "", T::real, 0, 20, false, false,
     "Radius of the surface fit deciding a crease's kind, mean edge lengths; 0 = 1-ring side test", false, true, "",
     FL_FIELD(tracing.crease_side_radius)},
    {"crease_evidence_window", "", T::integer, 0, 100, false, false,
     "With crease_side_radius: points on either side whose summed evidence gives a crease's kind", false, true, "",
     FL_FIELD(tracing.crease_evidence_window)},
    {"corner_direction_agreement", "", T::real, 0, 1, false, false,
     "A corner whose sharp neighbours all run one way (this share of their direction tensor) is a crease point; 0 = off", false, true, "",
     FL_FIELD(tracing.corner_direction_agreement)},
    {"corner_check_radius", "", T::real, 0, 100, true, false,
     "Radius of the neighbours read by corner_direction_agreement, mean edge lengths", false, true, "",
     FL_FIELD(tracing.corner_check_radius)},
    {"resample_spacing", "", T::real, 0, 1000, true, false,
     "Spacing of the interpolated C1 lines, mean edge lengths", false, true, "",
     FL_FIELD(tracing.resample_spacing)},
    {"recentre_gap_points", "", T::boolean, 0, 1, false, false,
     "Move C1 points across the band to where |k1| reaches half the fillet's plateau", false, true,
     "", FL_FIELD(tracing.recentre_gap_points)},
    {"orient_gap_profile", "", T::boolean, 0, 1, false, false,
     "C1 recentring: the profile's low end is the end whose two outermost |k1| are lower (noisy path)",
     false, true, "", FL_FIELD(tracing.orient_gap_profile)},
    {"recentre_orthogonal_points", "", T::boolean, 0, 1, false, false,
     "Move C2 points across the band to where the principal-direction dominance crosses between its two sides",
     false, true, "", FL_FIELD(tracing.recentre_orthogonal_points)},
    {"recentre_sign_points", "", T::boolean, 0, 1, false, false,
     "Move C3 points across the band to where the curvature across the line crosses between its two sides",
     false, true, "", FL_FIELD(tracing.recentre_sign_points)},
    {"sharp_on_vertices", "", T::boolean, 0, 1, false, false,
     "C0 lines run through the crease vertices themselves (CAD path)", false, true, "",
     FL_FIELD(tracing.sharp_on_vertices)},
    {"sharp_edge_link_angle_deg", "", T::real, 0, 180, false, true,
     "Link C0 vertices joined by a mesh edge whose faces turn by more than this, degrees; follows "
     "crease_angle_deg unless given (0 = off)",
     false, true, "crease_angle_deg", FL_FIELD(tracing.sharp_edge_link_angle_deg)},
    {"junction_reach", "", T::real, 0, 1000, false, false,
     "A C1 line end pointing at a C0 line within this many mean edge lengths is extended onto it "
     "(0 = off)",
     false, true, "", FL_FIELD(tracing.junction_reach)},
    {"short_c1_length", "", T::real, 0, 1000, false, false,
     "A C1 line shorter than min_length whose both ends are joined to other lines (a fillet boundary between sharp edges) is kept down to this many mean edge lengths (0 = off)",
     false, true, "", FL_FIELD(tracing.short_c1_length)},
    {"short_c0_length", "", T::real, 0, 1000, false, false,
     "A sharp line on mesh vertices shorter than min_length whose both ends sit on corners or junctions (an edge of a coarse CAD mesh) is kept down to this many mean edge lengths where it covers new ground (0 = off)",
     false, true, "", FL_FIELD(tracing.short_c0_length)},
    {"bridge_gaps", "", T::boolean, 0, 1, false, false,
     "Bridge holes between chain ends by direction continuity (straight or around a corner)",
     false, true, "", FL_FIELD(tracing.bridge_gaps)},
    {"bridge_reach_c0", "", T::real, 0, 1000, true, false,
     "Longest hole bridged between two ends of C0 chains, mean edge lengths", false, true, "",
     FL_FIELD(tracing.bridge.reach_c0)},
    {"bridge_reach_c1", "", T::real, 0, 1000, true, false,
     "Longest hole bridged between two ends of C1 chains, mean edge lengths", false, true, "",
     FL_FIELD(tracing.bridge.reach_c1)},
    {"bridge_straight_angle_deg", "", T::real, 0, 180, true, false,
     "Straight bridge: largest angle between an end's tangent and the chord, degrees", false, true,
     "", FL_FIELD(tracing.bridge.straight_angle_deg)},
    {"bridge_bend_angle_deg", "", T::real, 0, 180, false, false,
     "Bending bridge: one end straight at the other, the other's tangent within this angle, degrees", false, true, "",
     FL_FIELD(tracing.bridge.bend_angle_deg)},
    {"bridge_offset_lateral", "", T::real, 0, 1000, false, false,
     "Offset bridge between C1 ends (parallel, each ahead of the other): largest lateral offset, mean "
     "edge lengths (0 = off; the noisy path sets 2.5)",
     false, true, "", FL_FIELD(tracing.bridge.offset_lateral)},
    {"bridge_snap_hole", "", T::real, 0, 1000, false, false,
     "Largest hole between two C1 ends joined whatever their tangents, mean edge lengths (the noisy "
     "path sets 2.5)",
     false, true, "", FL_FIELD(tracing.bridge.snap_hole)},
    {"bridge_passes", "", T::integer, 1, 100, false, false,
     "Passes of the bridging: each joins what the chains' lengths before it allow", false, true, "",
     FL_FIELD(tracing.bridge.max_passes)},
    {"bridge_max_turn_deg", "", T::real, 0, 180, true, false,
     "Bridge around a corner: largest turn between the two ends' tangents, degrees", false, true,
     "", FL_FIELD(tracing.bridge.max_turn_deg)},
    {"bridge_tangent_length", "", T::real, 0, 1000, true, false,
     "Arclength over which an end's tangent is measured, mean edge lengths", false, true, "",
     FL_FIELD(tracing.bridge.tangent_length)},
    {"bridge_corner_min_length", "", T::real, 0, 1000, false, false,
     "Both chains of a bridge around a corner must be at least this long, mean edge lengths",
     false, true, "", FL_FIELD(tracing.bridge.corner_min_length)},
    {"bridge_hook_length", "", T::real, 0, 1000, false, false,
     "An open end whose last points within this arclength turn off the straight line before "
     "them (a line run onto a blended corner patch) is also offered for bridging cut back to "
     "where it left that line, mean edge lengths (0 = off)",
     false, true, "", FL_FIELD(tracing.bridge.hook_length)},
    {"join_shared_ends", "", T::boolean, 0, 1, false, false,
     "Join two lines of one class and kind that end on the same point where no other line (spurs "
     "aside) ends",
     false, true, "", FL_FIELD(tracing.join_shared_ends)},
    {"end_reach", "", T::real, 0, 1000, false, false,
     "An open end that runs into another line of its class within this reach ends on it, mean "
     "edge lengths (0 = off)",
     false, true, "", FL_FIELD(tracing.end_reach)},
    {"duplicate_distance", "", T::real, 0, 1000, false, false,
     "Parallel duplicates closer than this to a longer line of their class are cut out, mean "
     "edge lengths (0 = off)",
     false, true, "", FL_FIELD(tracing.duplicate_distance)},
    {"flank_distance", "", T::real, 0, 1000, false, false,
     "A C1 gap line beside an inflection line within this distance is cut out, mean edge "
     "lengths (0 = off)",
     false, true, "", FL_FIELD(tracing.flank_distance)},
    {"unresolved_band", "", T::real, 0, 1000, false, false,
     "Two parallel C1 gap lines of one kind more than duplicate_distance and at most this far "
     "apart are one band's flanks and become one line on its middle, mean edge lengths (0 = off; "
     "the noisy path sets 2.5)",
     false, true, "", FL_FIELD(tracing.unresolved_band)},
    {"crease_branch_distance", "", T::real, 0, 1000, false, false,
     "A C0 piece shorter than 10 mean edge lengths with 80 % of its points within this distance "
     "of a longer C0 line is a crease band's side branch and is removed, mean edge lengths (0 = "
     "off; the noisy path sets 1.5)",
     false, true, "", FL_FIELD(tracing.crease_branch_distance)},
    {"fold_distance", "", T::real, 0, 1000, false, false,
     "A line that turns back and runs back along itself within this distance has the doubled "
     "stretch cut out, mean edge lengths (0 = off; the noisy path sets 1)",
     false, true, "", FL_FIELD(tracing.fold_distance)},
    {"min_side_ratio", "", T::real, 0, 1000, false, false,
     "A C1 gap line whose two sides' median |k1| differ by less than this factor is dropped "
     "(0 = off; the noisy path sets 2 = e)",
     false, true, "", FL_FIELD(tracing.min_side_ratio)},
    {"line_smoothing_iterations", "", T::integer, 0, 1000, false, false,
     "Taubin smoothing passes over the emitted polylines (0 = off)", false, true, "",
     FL_FIELD(tracing.smoothing.iterations)},
    {"line_smoothing_max_displacement", "", T::real, 0, 1000, false, false,
     "No smoothed line point moves farther than this, mean edge lengths", false, true, "",
     FL_FIELD(tracing.smoothing.max_displacement)},
    {"line_corner_angle_deg", "", T::real, 0, 180, false, false,
     "A line point turning by more than this within line_corner_reach is a corner: kept by the "
     "smoothing and the interpolation, degrees (0 = off)",
     false, true, "", FL_FIELD(tracing.smoothing.corner_angle_deg)},
    {"line_corner_reach", "", T::real, 0, 1000, true, false,
     "Reach of the corner test of the emitted polylines, mean edge lengths", false, true, "",
     FL_FIELD(tracing.smoothing.corner_reach)},
    {"crease_tree_links", "", T::boolean, 0, 1, false, false,
     "Link crease points along the paths of their spanning forest instead of mutual nearest neighbours (noisy crease bands "
     "several points wide; needs sharp_on_vertices off)",
     false, true, "", FL_FIELD(tracing.crease_tree_links)},
    // Segmentation (--segment; segmentation.h, primitive_fit.h).
    {"segment_band_width", "", T::real, 0, 3, true, false,
     "Segmentation: triangles within this of a line are its barrier band, mean edge lengths",
     false, true, "", FL_FIELD(segmentation.band_width)},
    {"segment_sample_step", "", T::real, 0, 6, true, true,
     "Segmentation: spacing of the line samples, mean edge lengths (below 2 band widths)", false,
     true, "", FL_FIELD(segmentation.sample_step)},
    {"segment_gap_close", "", T::real, 0, 100, false, false,
     "Segmentation: open line ends are extended by up to this to meet another line, mean edge "
     "lengths (0 = off)",
     false, true, "", FL_FIELD(segmentation.gap_close)},
    {"segment_min_region_area", "", T::real, 0, 1e6, false, false,
     "Segmentation: regions smaller than this join their best-fitting neighbour, mean edge "
     "lengths squared",
     false, true, "", FL_FIELD(segmentation.min_region_area)},
    {"chamfer_aspect", "", T::real, 0, 100, true, false,
     "A plane between two C0 lines is a chamfer when its width is at most this share of its "
     "length",
     false, true, "", FL_FIELD(segmentation.chamfer_aspect)},
    {"chamfer_turn_min_deg", "", T::real, 0, 90, false, false,
     "A chamfer turns by at least this against both neighbours, degrees", false, true, "",
     FL_FIELD(segmentation.chamfer_turn_deg[0])},
    {"chamfer_turn_max_deg", "", T::real, 0, 90, false, false,
     "A chamfer turns by at most this against both neighbours, degrees", false, true, "",
     FL_FIELD(segmentation.chamfer_turn_deg[1])},
    {"split_freeform", "", T::boolean, 0, 1, false, false,
     "Split regions no primitive fits by greedy primitive growing", false, true, "",
     FL_FIELD(segmentation.split_freeform)},
    {"split_tolerance", "", T::real, 0, 10, true, false,
     "Split: a face joins a part within max(3 RMS, this) of its primitive, mean edge lengths",
     false, true, "", FL_FIELD(segmentation.split_tolerance)},
    {"split_normal_deg", "", T::real, 0, 90, true, true,
     "Split: a face joins a part when its normal is within this of the primitive's, degrees",
     false, true, "", FL_FIELD(segmentation.split_normal_deg)},
    {"split_patch_faces", "", T::integer, 8, 1e6, false, false,
     "Split: faces in the seed patch whose fit starts a part", false, true, "",
     FL_FIELD(segmentation.split_patch_faces)},
    {"split_max_parts", "", T::integer, 1, 1e6, false, false,
     "Split: at most this many parts per region", false, true, "",
     FL_FIELD(segmentation.split_max_parts)},
    {"split_min_share", "", T::real, 0, 0.999, false, false,
     "Split: stop once the best part explains less than this share of the area left", false, true, "",
     FL_FIELD(segmentation.split_min_share)},
    {"merge_same_surface", "", T::boolean, 0, 1, false, false,
     "Merge touching regions of one type whose union fits as well", false, true, "",
     FL_FIELD(segmentation.merge_same_surface)},
    {"fit_freeform_rms", "", T::real, 0, 100, true, false,
     "Primitive fit: above this RMS no type fits and a region is freeform, mean edge lengths",
     false, true, "", FL_FIELD(segmentation.fit.freeform_rms)},
    {"fit_complexity_factor", "", T::real, 1, 100, false, false,
     "Primitive fit: a simpler type wins within this factor of the best RMS (plus the slack)",
     false, true, "", FL_FIELD(segmentation.fit.complexity_factor)},
    {"fit_complexity_slack", "", T::real, 0, 100, false, false,
     "Primitive fit: absolute slack of that comparison, mean edge lengths", false, true, "",
     FL_FIELD(segmentation.fit.complexity_slack)},
    {"fit_max_points", "", T::integer, 50, 1e7, false, false,
     "Primitive fit: at most this many points enter a fit", false, true, "",
     FL_FIELD(segmentation.fit.max_points)},
    {"fit_choice_points", "", T::integer, 50, 1e7, false, false,
     "Primitive fit: the type is chosen on at most this many of the points, then refitted on all",
     false, true, "", FL_FIELD(segmentation.fit.choice_points)},
    {"fit_iterations", "", T::integer, 1, 1000, false, false,
     "Primitive fit: Levenberg-Marquardt iterations per reweighting round", false, true, "",
     FL_FIELD(segmentation.fit.iterations)},
    {"fit_huber_k", "", T::real, 0, 100, true, false,
     "Primitive fit: Huber threshold in robust standard deviations", false, true, "",
     FL_FIELD(segmentation.fit.huber_k)},
};
#undef FL_FIELD

const ModeInfo kModes[] = {
    {"auto", "the data chooses (the default): the noise is estimated and a clean tessellation "
             "takes the cad path, anything else the noisy one (docs/method.md, \"Mode auto\")",
     [] { return ExtractParams{}; }},
    {"cad", "clean CAD tessellations: no smoothing, 1-ring neighbourhoods",
     [] { return ExtractParams{}; }},
    {"noisy", "noisy scans: the paper's tensor smoothing (10 iterations, 2-ring) and 2-ring "
              "neighbourhoods (--noisy)",
     [] { return ExtractParams::noisy(); }},
};

std::string number_text(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace

std::string ParameterInfo::flag_name() const {
  std::string f(flag.empty() ? name : flag);
  std::replace(f.begin(), f.end(), '_', '-');
  return "--" + f;
}

std::span<const ParameterInfo> parameters() { return kParameters; }

// Read from the entry itself rather than from a list of names, so that a new segmentation
// parameter cannot be missed: an entry is the segmentation's when putting back
// ExtractParams::segmentation undoes a change of its value.
bool is_segmentation_parameter(const ParameterInfo& p) {
  const ExtractParams original;
  const double v = p.get(original);
  ExtractParams changed = original;
  p.set(changed, p.type == ParameterType::boolean ? 1.0 - v : v + 1.0);
  if (p.get(changed) == v) return false;  // not a field this probe can move
  changed.segmentation = original.segmentation;
  return p.get(changed) == v;
}

const ParameterInfo& parameter(std::string_view name) {
  for (const ParameterInfo& p : kParameters)
    if (p.name == name) return p;
  // Suggest the names that share the first word ("gap" -> gap_ratio, gap_half_step, gap_reach).
  const std::string_view head = name.substr(0, name.find('_'));
  std::string near;
  for (const ParameterInfo& p : kParameters)
    if (!head.empty() && p.name.substr(0, p.name.find('_')) == head)
      near += (near.empty() ? "" : ", ") + std::string(p.name);
  throw InvalidInput("unknown parameter '" + std::string(name) + "'" +
                     (near.empty() ? std::string(" (see docs/formats.md for the list)")
                                   : " (did you mean " + near + "?)"));
}

std::string check_value(const ParameterInfo& p, double value) {
  const std::string got = ", got " + number_text(value);
  if (!std::isfinite(value)) return std::string(p.name) + " must be a finite number" + got;
  if (p.type == T::boolean) {
    if (value != 0.0 && value != 1.0) return std::string(p.name) + " must be true or false" + got;
    return {};
  }
  if (p.type == T::integer && value != std::floor(value))
    return std::string(p.name) + " must be an integer" + got;
  const bool low = p.min_open ? value > p.min : value >= p.min;
  const bool high = p.max == kInf || (p.max_open ? value < p.max : value <= p.max);
  if (low && high) return {};
  return std::string(p.name) + " must be in " + (p.min_open ? "(" : "[") + number_text(p.min) +
         ", " + number_text(p.max) + (p.max_open ? ")" : "]") + got;
}

std::string format_value(const ParameterInfo& p, double value) {
  if (p.type == T::boolean) return value != 0.0 ? "true" : "false";
  return number_text(value);
}

double parse_value(const ParameterInfo& p, std::string_view text) {
  if (p.type == T::boolean) {
    for (std::string_view t : {"true", "on", "yes", "1"})
      if (text == t) return 1.0;
    for (std::string_view f : {"false", "off", "no", "0"})
      if (text == f) return 0.0;
    throw InvalidInput(p.flag_name() + ": expected true or false, got '" + std::string(text) + "'");
  }
  double v = 0.0;
  const auto r = std::from_chars(text.data(), text.data() + text.size(), v);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size())
    throw InvalidInput(p.flag_name() + ": expected a number, got '" + std::string(text) + "'");
  return v;
}

std::span<const ModeInfo> modes() { return kModes; }

ExtractParams mode_params(std::string_view mode) {
  std::string known;
  for (const ModeInfo& m : kModes) {
    if (m.name == mode) return m.make();
    known += (known.empty() ? "" : ", ") + std::string(m.name);
  }
  throw InvalidInput("unknown mode '" + std::string(mode) + "' (expected " + known + ")");
}

namespace {

ExtractParams apply_overrides(ExtractParams params, const ParameterOverrides& overrides) {
  for (const auto& [name, value] : overrides) {
    const std::string error = check_value(parameter(name), value);  // also rejects unknown names
    if (!error.empty()) throw InvalidInput(error);
  }
  auto given = [&](std::string_view name) {
    return std::any_of(overrides.begin(), overrides.end(), [&](const auto& o) { return o.first == name; });
  };
  for (const ParameterInfo& p : kParameters) {
    // The last value given for a name wins.
    for (auto it = overrides.rbegin(); it != overrides.rend(); ++it)
      if (it->first == p.name) {
        p.set(params, it->second);
        break;
      }
  }
  for (const ParameterInfo& p : kParameters)
    if (!p.follows.empty() && !given(p.name) && given(p.follows) && p.get(params) != 0.0)
      p.set(params, parameter(p.follows).get(params));
  validate_params(params);
  return params;
}

}  // namespace

ExtractParams make_params(std::string_view mode, const ParameterOverrides& overrides) {
  return apply_overrides(mode_params(mode), overrides);
}

ExtractParams resolve_params(std::string_view mode, const TriMesh& mesh,
                             const ParameterOverrides& overrides, ModeChoice* choice) {
  ModeChoice c;
  ExtractParams base;
  if (mode == "auto") {
    make_params(mode, overrides);  // a bad name or value fails before the estimate
    c = choose_mode(estimate_noise(mesh));
    base = mode_choice_params(c);
  } else {
    base = mode_params(mode);
    c.requested = std::string(mode);
    c.path = base.smooth ? "noisy" : "cad";
  }
  ExtractParams params = apply_overrides(std::move(base), overrides);
  if (c.estimated) {
    NoiseRuleOverrides given;
    for (const auto& o : overrides) {
      given.confirm_fraction |= o.first == "crease_confirm_fraction";
      given.side_ratio |= o.first == "min_side_ratio";
      given.crease_min_piece |= o.first == "gap_crease_min_piece";
      given.flank_filter |= o.first == "inflection_flank_filter";
    }
    apply_noise_rules(c, params, given);
  }
  record_run_scale(c, params);
  if (choice) *choice = std::move(c);
  return params;
}

void validate_params(const ExtractParams& params) {
  for (const ParameterInfo& p : kParameters) {
    if (!p.dumped) continue;  // a shorthand reads back one of the fields checked under their names
    const std::string error = check_value(p, p.get(params));
    if (!error.empty()) throw InvalidInput(error);
  }
  if (params.detection.flat_floor_min > params.detection.flat_floor_max)
    throw InvalidInput("flat_floor_min must not exceed flat_floor_max, got " +
                       number_text(params.detection.flat_floor_min) + " > " +
                       number_text(params.detection.flat_floor_max));
}

}  // namespace fl
