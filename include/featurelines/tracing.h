#pragma once
//! \file tracing.h
//! \brief Line creation of the paper's §3.3: representative points, tracing along ±E3, chains
//! split by kind, joined through corners, closed loops; then the whole-line steps of
//! line_steps.h (bridges, junctions, duplicates, featureless lines), spur removal, smoothing.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "featurelines/detection.h"
#include "featurelines/line_steps.h"
#include "featurelines/lines.h"

namespace fl {

struct TracingParams {
  //! Radius of the centroid of §3.3 ("its 2- or 3-ring"), in rings, 1..4. Larger = smoother,
  //! sparser representative points.
  int centroid_ring = 2;
  //! Points farther than this from the seed point (after recentring), in ē, are not averaged
  //! into its representative even inside the centroid ring (> 0).
  double max_gather = 1.5;
  //! Longest link between two representative points, in mean edge lengths ē (> 0). Larger =
  //! bridges bigger holes in a band of points, at the risk of joining parallel lines.
  double max_link = 3.5;
  //! Longest link between two C1 (non-sharp) representatives, in ē; 0 = max_link. The noisy
  //! path sets 5: its C1 bands have holes a few edges long where noise pushed the estimate
  //! under a test, while its sharp bands are dense (a longer C0 reach cut the cube's corners).
  double max_link_c1 = 0.0;
  //! Half-angle of the cone around ±E3 in which the next representative is searched, degrees.
  double link_angle_deg = 40.0;
  //! Largest angle (degrees) between the surface normals (E1) of two C1 representatives that
  //! are linked or bridged into one line. The surface is tangent-continuous across a C1
  //! boundary, so its normal turns smoothly along the line, by little over a link; a larger
  //! turn is a hop onto another boundary (a blended corner, where three face loops of a
  //! rounded box pass within a few ē of each other). 0 = off; the noisy path sets 45.
  double c1_normal_turn_deg = 0.0;
  //! A crease chain whose profile across is more bend than kink — mean kink share (|c| over
  //! |c| + |d|·crease_side_radius of crease_convexity()'s fit) under this — is the middle of a
  //! round, not a crease (drop_round_creases()). 0 = off; needs crease_side_radius. The noisy
  //! path sets 0.25 (the kink a third of the bend at the fit's rim): the middle of the 0.3 ē
  //! rounded box's 4 ē fillets reads 0.16-0.19; real creases on curved surfaces (the sharp
  //! sphere, fandisk's blends) go down to 0.3, and 0.35 cost them recall.
  double round_crease_kink = 0.0;
  //! Chains shorter than this (in ē) are spurs and dropped; closed loops are always kept.
  double min_length = 4.0;
  //! Runs of fewer representative points than this take the kind of their neighbours before
  //! a chain is split where its kind changes (a flickering kind is noise, not a new line).
  int min_kind_run = 3;
  //! Radius (ē) of the surface fit that decides a crease point's kind (convex / concave) for
  //! its line: the height over the tangent plane fitted as a + b·s + c·|s| + d·s² across the
  //! crease (crease_convexity() in tracing.cpp). 0 = detection's 1-ring side test, which is
  //! exact on CAD meshes; the noisy path sets 4, where that test reads the vertex's own noise.
  double crease_side_radius = 0.0;
  //! With crease_side_radius: a crease representative's kind is the sign of the evidence summed
  //! over this many representatives on either side of it along its chain (split_by_kind()).
  int crease_evidence_window = 3;
  //! A corner representative whose sharp neighbours within corner_check_radius (ē) all run one
  //! way (the top eigenvalue of their directions' tensor ≥ this share of its trace) is a crease
  //! point, not a corner (demote_crease_corners()). 0 = off (the CAD path: its corners are
  //! exact); the noisy path sets 0.85, where noise makes "corners" of a few vertices on creases.
  double corner_direction_agreement = 0.0;
  double corner_check_radius = 3.0;
  //! Crease (C0) representatives are linked along the paths of their minimum spanning forest
  //! (links within max_link along the pair's direction, within link_angle_deg), not to mutual
  //! nearest neighbours: a noisy crease is a band two or three representatives wide whose
  //! kind and direction flicker, and mutual nearest neighbours cut it into pieces shorter than
  //! min_length, side by side (sharpsphere_noisy0.3's slot rims). At a node of three or more
  //! branches the straightest pair of branches at least 2 ē deep goes on (their directions read
  //! over 3 ē), corners are nodes like the others (a cluster of noise corners is no hole in the
  //! tree), and demote_crease_corners() runs until a round demotes none. Needs
  //! sharp_on_vertices off; the noisy path sets it (docs/method.md §3.3, step 3).
  bool crease_tree_links = false;
  //! Spacing of the interpolated C1 lines (centripetal Catmull–Rom), in ē (> 0).
  double resample_spacing = 1.0;
  //! Move C1 gap points across the band to where |k1| reaches half of the fillet's plateau
  //! (the centre of a blurred curvature step; method-notes §5). Off = the literal points.
  bool recentre_gap_points = true;
  //! With recentre_gap_points: the profile's low end is the end whose two outermost |k1| are
  //! lower (instead of the side with the lower maximum), so that one noisy value cannot turn
  //! it round. Off on the CAD path; on with --noisy (docs/method.md, "Strong noise: C1
  //! localisation").
  bool orient_gap_profile = false;
  //! Move C2 (orthogonal) points across the band to the interpolated crossing of the
  //! dominance |κ(t)| − |κ(s)| (t the line's own direction, s across it) at the level halfway
  //! between its two sides. Off = the vertices.
  bool recentre_orthogonal_points = true;
  //! Move C3 (sign) points across the band to the interpolated crossing of the normal
  //! curvature across the line, at the level halfway between its two sides. Off = the vertices.
  bool recentre_sign_points = true;
  //! C0 points are their own representatives and C0 lines run through the crease vertices
  //! (on CAD tessellations the mesh edges are the sharp edges). Off (the --noisy path): sharp
  //! points are averaged like the others, since a noisy crease is a band, not a vertex row.
  bool sharp_on_vertices = true;
  //! With sharp_on_vertices: two C0 vertices joined by a mesh edge whose faces turn by more than
  //! this angle (degrees; the CLI and Python set it to --crease-angle unless it is given itself, parameters.h) are linked, whatever
  //! the edge's length and the vertices' E3 (long CAD triangles; junctions of several sharp
  //! edges, where E3 is an average). 0 = off.
  double sharp_edge_link_angle_deg = 45.0;
  //! A C1 line's (any non-sharp line: gap, orthogonal or sign) open end that points at a sharp
  //! (C0) line within this distance (in ē, inside a 30° cone, crossing it at more than 30°) is
  //! extended onto it, so fillet boundaries meet the sharp edges they run into
  //! (near a crease the curvature is not measured and the points stop about two rings short).
  //! 0 = off.
  double junction_reach = 6.0;
  //! A C1 line shorter than min_length is kept, down to this length (in ē), where both its ends
  //! are fixed on other lines: joined to the sharp lines it runs into (junction_reach; a lone
  //! C1 representative is extended both ways along its direction, and only if both ways reach
  //! one) or to another line's junction. A fillet boundary between two sharp edges is that
  //! short on small CAD features (ABC 00007023: 3.3 ē). 0 = off (the noisy path: its short C1
  //! pieces beside noisy creases are noise).
  double short_c1_length = 1.0;
  //! A sharp line on mesh vertices (CAD path) shorter than min_length whose both ends sit on
  //! corners or junctions is one edge of the part, kept down to this length (in ē) where it
  //! covers new ground and meets the other lines, or belongs to a run of such edges at least
  //! min_length long (emit_lines()): on a coarse CAD mesh a box's edge is 3.5 ē from corner to
  //! corner. 0 = off.
  double short_c0_length = 1.0;
  //! Bridge holes between chain ends by direction continuity (bridge_gaps(), line_steps.h).
  bool bridge_gaps = true;
  BridgeParams bridge;
  //! An open end that runs into another line of its class within this reach (ē) ends on it
  //! (connect_ends_to_lines()). 0 = off.
  double end_reach = 4.0;
  //! Two pieces meeting end to end on one point where no other line (spurs aside) ends are
  //! joined into one line (join_at_shared_ends(), line_steps.h).
  bool join_shared_ends = true;
  //! Parallel duplicates closer than this (ē) to a longer line of their class are cut out
  //! (remove_parallel_duplicates()). 0 = off.
  double duplicate_distance = 1.25;
  //! A C1 gap line beside an inflection line within this distance (ē) is cut out as the
  //! smoothed |k1| valley of the inflection (remove_parallel_duplicates()). 0 = off (default on
  //! both paths): a convex and a concave fillet either side of a narrow strip are two real
  //! boundaries beside a spurious sign line (revolved part, resolution 12: recall 1.00 → 0.86),
  //! and on the noisy inflection part 2 ē cost sign recall 0.85 → 0.83 for kind 0.975 → 0.98.
  double flank_distance = 0.0;
  //! Two C1 gap lines of one kind running parallel more than duplicate_distance and at most
  //! this far apart (ē) are the flanks of one band too narrow to resolve and become one line on
  //! its middle (merge_unresolved_bands(), line_steps.h). 0 = off (the CAD path, where two
  //! fillet boundaries 2 ē apart are a narrow fillet); the noisy path sets 2.5.
  double unresolved_band = 0.0;
  //! A C0 piece shorter than 10 ē lying (≥ 80 % of its points) within this distance (ē) of a
  //! longer C0 line is a side branch of a noisy crease band and is removed
  //! (drop_crease_branches(), line_steps.h). 0 = off (the CAD path: its creases are single
  //! rows of vertices, and a short sharp edge beside a line is a real edge); the noisy path
  //! sets 1.5.
  double crease_branch_distance = 0.0;
  //! A line that turns back and runs back along itself within this distance (ē) has the doubled
  //! stretch cut out (remove_folds(), line_steps.h), in its chain and again after smoothing.
  //! 0 = off (the CAD path: a line round the end of a wall thinner than an edge turns back
  //! on mesh edges that are both sharp, ABC 00007681); the noisy path sets 1.
  double fold_distance = 0.0;
  //! A C1 gap line whose two sides' median |k1| differ by less than this factor is removed
  //! (drop_featureless_lines()). 0 = off (the CAD path: its estimates are noise-free); the
  //! noisy path sets 2 (= e, the gap ratio of C1).
  double min_side_ratio = 0.0;
  //! Smoothing of the emitted polylines (its spacing is resample_spacing).
  LineSmoothingParams smoothing;
};

struct TracingResult {
  std::vector<FeatureLine> lines;
  std::size_t n_representatives = 0;
  std::size_t n_spurs_dropped = 0;
  std::size_t n_junctions = 0;  //!< line ends extended onto another line (or a sharp line)
  std::size_t n_bridges = 0;    //!< holes bridged between chain ends
  std::size_t n_duplicates_removed = 0;  //!< parallel duplicate runs cut out
  std::size_t n_folds_removed = 0;  //!< chains' folds cut out (remove_folds())
  std::size_t n_featureless_removed = 0;  //!< C1 gap lines whose two sides agree
  std::size_t n_round_creases = 0;       //!< crease chains that were the middle of a round
  std::size_t n_joined = 0;  //!< pieces joined end to end (join_at_shared_ends())
};

// The steps of trace_lines(), in the order it calls them. Each takes plain data and is tested
// alone (tests/tracing_test.cpp); they assume params that trace_lines() accepts.

//! A representative point of §3.3: the projected centroid of a band's points (or, on the CAD
//! path, a sharp vertex itself), with the line direction there.
struct Representative {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();  //!< unit, sign-free line direction
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();     //!< unit surface normal (E1 at vertex)
  std::uint32_t vertex = 0;                             //!< nearest mesh vertex (projection hint)
  bool c0 = false;
  bool corner = false;  //!< a sharp corner (Saliency::corner): lines end or join there
  LineKind kind = LineKind::convex;
  std::uint8_t bits = 0;  //!< OR of the feature bits gathered
  bool joint = false;     //!< a copy of a sharp representative ending a C1 line (end_on_sharp_lines)
  //! With crease_side_radius: the summed convexity evidence of the C0 points gathered (> 0
  //! convex, < 0 concave; crease_convexity() in tracing.cpp); 0 = none.
  float crease_evidence = 0.0f;
  //! With crease_side_radius: the mean kink share of the C0 points gathered that have a fit
  //! (crease_convexity()'s kink_share), −1 = none.
  float kink_share = -1.0f;
};

//! A chain of representatives (indices into the representative vector), in order.
struct RepresentativeChain {
  std::vector<std::uint32_t> reps;
  bool closed = false;
};

//! \brief The kind of the crease (C0) points from the surface around them, for line creation:
//! within \p radius ē of each C0 vertex the height over the plane of its faces' mean normal is
//! fitted as a + b·s + c·|s| + d·s², s the distance across the crease (along the plane × E3);
//! c < 0 is a convex V. \return #V evidence −c / (standard error of c): > 0 convex, < 0
//! concave; 0 at other vertices, at corners (three sides: no V) and where the fit is degenerate.
//! Detection's 1-ring side test reads the vertex's own noise; this fit's a absorbs it and its c
//! averages tens of vertices (docs/method.md §3.3, "Crease kinds on noisy meshes").
//! \param kink_share when given: #V, |c| / (|c| + |d|·radius) where there is a fit (−1
//! elsewhere) — how much of the profile's turn is a kink rather than a bend: near 1 on a crease,
//! near 0 on a round (a parabola has no kink).
std::vector<float> crease_convexity(const TriMesh& mesh, const TensorFrames& frames,
                                    const std::vector<Saliency>& saliency, const DetectionResult& detection,
                                    double radius, std::vector<float>* kink_share = nullptr);

//! \brief Noisy path: corner representatives that sit on a single crease become crease points.
//! A corner is kept where the sharp (non-corner) representatives within \p radius ē of it run
//! in two or more directions (the top eigenvalue of Σ d dᵀ under \p agreement of its trace) or
//! are fewer than two; otherwise it gets their main direction and links like a crease point.
//! \return the number demoted. \p agreement ≤ 0 = off.
std::size_t demote_crease_corners(std::vector<Representative>& reps, double agreement, double radius,
                                  double mean_edge_length, int rounds = 1);

//! Step 1. Where each detected point lies: its vertex, except C1 gap points (with
//! recentre_gap_points), which move across their band to where |k1| of \p fine reaches half
//! its plateau (the centre of a blurred curvature step), and C2 orthogonal points (with
//! recentre_orthogonal_points) and C3 sign points (recentre_sign_points), which move to the
//! interpolated crossing of their indicator (the dominance, the curvature across the line) of
//! \p curvature at the level halfway between the band's two sides. \return #V positions (those of
//! vertices without a feature bit are unset).
std::vector<Eigen::Vector3d> locate_points(const TriMesh& mesh, const TensorFrames& frames,
                                           const Curvatures& curvature, const Curvatures& fine,
                                           const DetectionResult& detection, const TracingParams& params);

//! Step 2. Representatives: sharp points on CAD meshes (sharp_on_vertices) are their own;
//! every other point is covered by the projected centroid of the same-class, same-kind points
//! of its centroid ring within max_gather, whose direction is the band's elongation or the
//! points' own line directions.
std::vector<Representative> make_representatives(const TriMesh& mesh, const TensorFrames& frames,
                                                  const std::vector<Saliency>& saliency,
                                                  const Curvatures& curvature,
                                                  const DetectionResult& detection,
                                                  const std::vector<Eigen::Vector3d>& point_positions,
                                                  const TracingParams& params);

struct RepresentativeLinks {
  //! Per representative: the representatives linked to it (sorted, unique).
  std::vector<std::vector<std::uint32_t>> links;
  //! Sharp mesh edges between two C0 representatives (CAD path), also those at corners.
  std::vector<std::array<std::uint32_t, 2>> sharp_edges;
  //! Per vertex: the C0 representative on it, or kNoRepresentative (CAD path; empty otherwise).
  std::vector<std::uint32_t> rep_of_vertex;
};
inline constexpr std::uint32_t kNoRepresentative = 0xffffffffu;

//! Step 3. Links along ±direction: each representative (not a corner) picks its best successor
//! of its class in a cone of link_angle_deg on each side, within max_link (max_link_c1 for C1);
//! mutual picks are links. On the CAD path two C0 vertices joined by a sharp mesh edge are
//! linked whatever the edge's length (corners excepted: join_at_corners()).
RepresentativeLinks link_representatives(const TriMesh& mesh, const std::vector<Representative>& reps,
                                         const TracingParams& params);

//! Step 4. Chains: walks the links from the ends (representatives with at most one link),
//! then the remaining cycles (closed). Corners start no chain.
std::vector<RepresentativeChain> chain_representatives(const std::vector<Representative>& reps,
                                                       const std::vector<std::vector<std::uint32_t>>& links);

//! Step 5. An open chain (≥ 4 representatives, at least 4× as long as its gap) whose two ends
//! face each other (link cone) within 2·max_link is a loop with a link missing: closed, unless
//! a corner lies within max_link of the gap's middle. \return the number of chains closed.
std::size_t close_gapped_loops(const std::vector<Representative>& reps, std::vector<RepresentativeChain>& chains,
                               const TracingParams& params, double mean_edge_length);

//! Step 6. An open C0 chain end pointing at a corner (60° cone) within max_link (or across one
//! sharp mesh edge, \p rep_of_vertex non-empty) ends on it (a chain ending on a corner itself,
//! as crease_tree_links makes them, ends there); a corner reached by exactly two
//! chains of one kind joins them into one line through it (closed if it comes round). Chains
//! absorbed into another are removed, the order of the others kept.
void join_at_corners(const TriMesh& mesh, const std::vector<Representative>& reps,
                     const std::vector<std::uint32_t>& rep_of_vertex, std::vector<RepresentativeChain>& chains,
                     const TracingParams& params);

//! Step 6b (noisy path). A crease (C0) chain whose mean kink share (Representative::kink_share,
//! over its representatives that have one) is under \p min_kink_share bends rather than kinks:
//! it is the middle of a round, not a crease, and is removed. The smoothed tensor of a 90°
//! fillet a few ē wide reads as a crease along its middle; across it the surface is a parabola,
//! across a crease a V. Chains of fewer than three representatives are kept (a bit beside a
//! corner fits the corner). 0 = off. \return the number of chains removed.
std::size_t drop_round_creases(const std::vector<Representative>& reps, std::vector<RepresentativeChain>& chains,
                               double min_kink_share);

//! Step 7. A C1 chain's open end that points at a C0 representative within junction_reach ē
//! (30° cone, crossing the sharp line at more than 30°) ends on a copy of it (joint, with the
//! chain's kind: the sharp line keeps its own). Only representatives on a sharp line are
//! targets: of a closed chain or one of min_length, a corner, or one with at least four crease
//! representatives within min_length (a crease that noise split into fragments) — not a stray
//! crease bit that emit_lines() will drop as a spur. \return the number of ends extended.
std::size_t end_on_sharp_lines(std::vector<Representative>& reps, std::vector<RepresentativeChain>& chains,
                               const TracingParams& params, double mean_edge_length);

//! Step 8. Every sharp mesh edge that no chain runs along (between two corners, or at a
//! junction of three sharp edges whose points other chains used up) becomes a chain of its own.
//! \return the number of chains added.
std::size_t add_untraversed_sharp_edges(const std::vector<std::array<std::uint32_t, 2>>& sharp_edges,
                                        std::vector<RepresentativeChain>& chains);

//! Step 9. Kinds: where \p evidence_window > 0, a sharp representative carrying crease
//! evidence takes the sign of the evidence summed over the \p evidence_window representatives
//! on either side of it along its chain (one noisy crease point does not decide a kind; a
//! convex edge meeting a concave one keeps its split to within the window). Then runs of fewer
//! than \p min_kind_run representatives take a neighbour's kind (two passes), and chains are
//! split where the kind changes; the representatives' kinds are set to their piece's.
//! \return the pieces.
std::vector<RepresentativeChain> split_by_kind(std::vector<Representative>& reps,
                                               const std::vector<RepresentativeChain>& chains, int min_kind_run,
                                               int evidence_window = 0);

//! Step 10. The pieces as LineChain polylines for the steps of line_steps.h: points, hints,
//! votes per condition, fixed ends (corners, joints), on_vertices (C0 with sharp_on_vertices)
//! and sharp_edges_only (every segment one of \p sharp_edges).
std::vector<LineChain> to_line_chains(const std::vector<Representative>& reps,
                                      const std::vector<RepresentativeChain>& pieces,
                                      const std::vector<std::array<std::uint32_t, 2>>& sharp_edges,
                                      bool sharp_on_vertices);

//! Step 12 (step 11 being the line steps of line_steps.h). Emits the lines: open ones shorter
//! than min_length are spurs and dropped, the others smoothed, resampled and projected
//! (smooth_on_surface()). A short piece made only of sharp mesh edges is kept if it meets the
//! kept C0 lines at an end and covers sharp edges (at τ = 1.5 ē) none of them does.
//! \param n_spurs_dropped receives the number dropped.
std::vector<FeatureLine> emit_lines(const TriMesh& mesh, const std::vector<LineChain>& polylines,
                                    const TracingParams& params, std::size_t* n_spurs_dropped);

//! \brief Builds the feature lines from the detected points (DetectionResult::feature).
//! C0 lines follow the crease vertices themselves (mesh edges, no interpolation); C1 lines are
//! interpolated through the centroids of their band and projected onto the surface.
//! \param localisation optional curvatures used only to recentre C1 gap points (the noisy path
//! passes a less-smoothed estimate: detect at the coarse scale, localise at the fine one). Only
//! its k1, near_sharp and degenerate are read, at localisation_vertices().
TracingResult trace_lines(const TriMesh& mesh, const TensorFrames& frames,
                          const std::vector<Saliency>& saliency, const Curvatures& curvature,
                          const DetectionResult& detection, const TracingParams& params = {},
                          const Curvatures* localisation = nullptr);

//! \brief The vertices whose \p localisation curvatures trace_lines() may read with these
//! arguments: the recentred C1 gap points and their profiles across the band (sorted, unique).
//! Computing the localisation estimate on these alone gives the same lines.
std::vector<std::uint32_t> localisation_vertices(const TriMesh& mesh, const TensorFrames& frames,
                                                 const Curvatures& curvature,
                                                 const DetectionResult& detection,
                                                 const TracingParams& params = {});

//! Closest point on the mesh to \p point, searching the faces around the vertex nearest to it,
//! found by greedy descent from \p hint. Returns the point; \p vertex receives the nearest vertex.
Eigen::Vector3d project_to_mesh(const TriMesh& mesh, const Eigen::Vector3d& point,
                                std::uint32_t hint, std::uint32_t* vertex = nullptr);

}  // namespace fl
