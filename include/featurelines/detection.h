#pragma once
//! \file detection.h
//! \brief Points on surface-feature lines: the conditions C0–C3 of the paper's §3.2 and the
//! consistency filter along ±E3.
#include <cstdint>
#include <vector>

#include "featurelines/curvature.h"
#include "featurelines/saliency.h"

namespace fl {

//! Bits of the PLY `feature` property (pinned by the output contract).
enum FeatureBit : std::uint8_t {
  kFeatureSharp = 1,       //!< C0: IsSharpVtx
  kFeatureGap = 2,         //!< C1: HasCurvatureGap
  kFeatureOrthogonal = 4,  //!< C2: IsOrthogonal
  kFeatureSign = 8,        //!< C3: IsConvexConcave
};

struct DetectionParams {
  //! e of §3.2 (C1): unitless, > 1. A curvature gap is a ratio |k1(V)/k1(V')| > e or < 1/e.
  //! Larger = only stronger jumps count. Default 2 (the paper's, after ref. [25]).
  double gap_ratio = 2.0;
  //! Depth of the ±E2 / ±E3 neighbour search: 1 = CAD, 2 = noisy (the paper's §3.3).
  int ring = 1;
  //! Flat-curvature floor, in units of 1/ē: |k| below it counts as 0 ("flat"), so that ratios
  //! of near-zero curvatures (noise) are never gaps. Larger = weak curvature ignored. Range
  //! [0, 1); 0 (default) = automatic, see automatic_flat_floor().
  double flat_curvature = 0.0;
  //! Automatic floor = clamp(flat_floor_noise_factor · (10th percentile of |k1|·ē over the
  //! surface vertices), flat_floor_min, flat_floor_max), in 1/ē. The minimum keeps fillets of
  //! radius up to ~50 ē detectable (a gap needs |k1| ≥ e·floor) while staying above the foot of
  //! the ramps that 1-ring fits and smoothing make of curvature steps; the maximum is the fixed
  //! floor used before (docs/method.md, "Flat floor").
  double flat_floor_noise_factor = 8.0;
  double flat_floor_min = 0.01;
  double flat_floor_max = 0.03;
  //! C2: the two sides' dominant directions must differ by more than this angle off parallel,
  //! in degrees (0, 90]. The paper says "mutually orthogonal"; 45° is halfway.
  double orthogonal_angle_deg = 45.0;
  //! Directions and signs are only trusted where the curvature is clearly anisotropic,
  //! |k2| ≤ anisotropy·|k1| (method-notes §3: on spheres and equal saddles E2 is undefined).
  //! Unitless in (0, 1]; smaller = stricter.
  double anisotropy = 0.7;
  //! §3.2's last paragraph: keep a point only if V_R or V_L (along ±E3) is a point too.
  bool consistency_filter = true;
  //! The paper's filter (V_R / V_L along ±E3) also judges C0 (crease) points. Off with
  //! --noisy: there a crease point is also kept when two of its crease neighbours lie on
  //! opposite sides of it (an angle over 120°), whatever E3 says — the smoothed tensors' E3
  //! turns off a curved crease, and the paper's filter broke the inflection part's S-profile
  //! edges into pieces (docs/method.md).
  bool consistency_filter_sharp = true;
  //! At crease and corner vertices V_R / V_L are taken only among the edges whose projection on
  //! the tangent plane keeps at least this fraction of their length (issue 12: with E1 one
  //! side's normal, an edge straight across the crease projects to a sliver that can point
  //! along E3). [0, 1); 0 = the paper's projected angle alone. 0.5 on the CAD path; 0 with
  //! --noisy, where it cost the noisy cube a line off its edge (precision 1.00 → 0.86).
  double crease_neighbour_fraction = 0.5;
  //! CAD path (the neighbour test of C1): a surface vertex beside a crease (Curvatures::
  //! near_sharp; its fit leaves the crease out) may be compared where V's line meets every
  //! crease it touches at more than this angle, in degrees [0, 90): a fillet's boundary running
  //! into a sharp edge, as where a fillet ends on one. Along a crease the one-sided fits read
  //! the crease's own turn and stay excluded. 0 = never (the rule before issue 12's session 7).
  double gap_crease_crossing_deg = 45.0;
  //! Keep a C1 gap point only where the curvature step is steepest across the band (non-
  //! maximum suppression along ±E2): thin lines where the ratio test fires over a wide band.
  bool thin_gap_band = false;
  //! C1 on smoothed (noisy) estimates: instead of comparing neighbours, follow |k1| along ±E2
  //! for gap_reach 1-ring steps; where the lowest and highest values differ by a gap (ratio
  //! > e), the points are the vertices where the profile crosses halfway between them. The
  //! smoothing turns every step into a ramp several edges wide, on which the neighbour ratio
  //! fires over the whole ramp (docs/method.md). Off on the CAD path, on with --noisy. Also
  //! marks the estimates as smoothed for C3, whose side plateaus are then read four steps out
  //! instead of three.
  bool gap_half_step = false;
  //! Steps along ±E2 of the half-step profile (1..16); about the smoothing's reach.
  int gap_reach = 6;
  //! With gap_half_step: a profile whose high side runs into a crease's estimates is the
  //! crease's curvature leaking (no gap) only where that crease is a line: a connected piece of
  //! at least this many crease / corner vertices. Strong noise leaves scattered raw creases of
  //! 1–7 vertices on fillets, and every profile that met one was rejected (docs/method.md,
  //! "Strong noise: C1"). ≤ 1 = every crease counts.
  int gap_crease_min_piece = 8;
  //! With gap_half_step: the profile's values gap_reach/2 steps out on each side (the smoothing's
  //! blur of a step) must differ by more than this ratio too: a curvature that changes slowly
  //! over the whole reach (a scan's oval handle, ratio 2–2.7 over 6 steps) is no gap. Unitless;
  //! 0 = off. 2.35: measured against 2, 2.5 and e (docs/method.md, "Strong noise: C1").
  double gap_local_ratio = 2.35;
  //! C3: no inflection where a flat vertex lies between V and one of the two sides (a flat
  //! strip between a convex and a concave fillet). Off with --noisy: smoothing blurs every zero
  //! crossing, so the vertices next to a real inflection are often below the floor.
  bool sign_strip_test = true;
  //! C3 only on the zero crossing: V's curvature across the line, |κ(E2)|, below the flat
  //! floor, or κ(E2) changing sign between V and a 1-ring neighbour along ±E2 with V the nearer
  //! to zero. Keeps the band of C3 points one or two vertices wide where the sides are compared
  //! over two rings.
  bool sign_zero_crossing = true;
  //! With gap_half_step: drop a C1 point whose |k1| profile fell, on its low side, into the zero
  //! crossing of an inflection (a valley on a C3 line): smoothing turns an inflection into a
  //! valley of |k1| and the half-step test drew C1 lines 2–3 ē on both sides of it.
  bool inflection_flank_filter = true;
  //! With gap_half_step and the consistency filter: a C1 point the filter dropped is kept where
  //! at least two other C1 candidates of its ring lie within this angle of ±E3 (projected on the
  //! tangent plane), degrees; 0 = off. The paper's filter reads one vertex, the one best aligned
  //! with E3, and beside a half-step band one vertex wide that is often off the line (noise
  //! turns E3 too): at 0.5 ē it removed about a third of the rounded box's C1 points, nearly all
  //! on its boundaries (docs/method.md, "Strong noise: C1 runs through the consistency filter").
  double gap_filter_cone_deg = 30.0;
  //! With inflection_flank_filter: a C1 point whose valley vertex or a 1-ring member of it is
  //! a C3 point on a run of at least this many C3 points connected by mesh edges, and the
  //! valley is within 4 ē, is a flank point too (besides three C3 points in the valley's
  //! 1-ring): near the ends of a noisy
  //! inflection line, where it has holes and drifts, three rarely meet. A narrow flat strip's
  //! C3 points come in runs of one to seven. Only where the flat floor is at most
  //! flat_floor_min (above it a strip's C3 runs are as long as a line's). 0 = off.
  int sign_run_length = 8;
  //! With gap_half_step: the |k1| profile also reads the surface vertices beside a crease line
  //! (Curvatures::near_sharp, within the ring of a crease piece of gap_crease_min_piece): their
  //! fits leave the crease out. Without it a side ended at the first of them, and a fillet
  //! boundary within about 3 ē of a crease (the near_sharp band is two rings wide on the noisy
  //! path) had no low side at all: no C1 point (docs/method.md, "C1 profiles beside creases").
  //! Beside scattered noise creases a side still ends there.
  bool gap_profile_beside_crease = true;
  //! C2 as a zero crossing: instead of comparing the dominant directions of V's two 1-ring
  //! sides, follow the dominance A(u) = |κ_u(t)| − |κ_u(s)| in a frame (t, s) at V (the axes of
  //! its ring's dominant line field) for gap_reach steps each way; V is a point where A changes
  //! sign between V and a neighbour and each side reaches a vertex whose dominant direction is
  //! clear and within orthogonal_angle/2 of t on one side and of s on the other, unless the
  //! sides' |k1| differ by a gap (then it is C1's boundary). A fillet whose k2/k1 is large is
  //! isotropic for several edges beside the turn (1-ring mixing, smoothing), where no 1-ring
  //! side is reliable (docs/method.md). false = the 1-ring side comparison.
  bool orthogonal_crossing = true;
};

struct DetectionResult {
  std::vector<std::uint8_t> feature;    //!< #V bitmask of FeatureBit, after the filter
  std::vector<std::int8_t> convexity;   //!< #V: +1 convex, −1 concave, 0 flat / inflection
  std::size_t n_sharp = 0, n_gap = 0, n_orthogonal = 0, n_sign = 0;  //!< points per condition
  std::size_t n_points = 0;         //!< vertices with any bit set
  std::size_t n_filtered_out = 0;   //!< candidates removed by the consistency filter
  std::size_t n_flank_removed = 0;  //!< C1 bits dropped by inflection_flank_filter
  double flat_floor = 0.0;          //!< the flat-curvature floor used, in 1/ē
  //! 3·#V: the line direction each point was evaluated with: E3 at crease and corner vertices;
  //! n × E2 (the k2 direction, or where V's estimate is isotropic the dominant field of its
  //! neighbours) at the others; at C2 points n × the walk across which the turn was found (it
  //! takes precedence). Zero where none. Tracing orients the representatives of C2 and C3
  //! points with it.
  std::vector<double> line_direction;
};

//! The automatic flat-curvature floor (in 1/ē) of DetectionParams::flat_curvature = 0.
double automatic_flat_floor(const TriMesh& mesh, const std::vector<Saliency>& saliency,
                            const Curvatures& curvature, const DetectionParams& params = {});

//! \brief Evaluates C0–C3 on every vertex, then the ±E3 consistency filter. Parallel.
//! \param frames tensor eigenvectors (after smoothing on the noisy path).
//! \param ring the params.ring-ring adjacency (ring_adjacency(mesh, params.ring)).
//! \param gap_curvature with gap_half_step, the estimate whose |k1| the C1 profile reads (its
//! own automatic flat floor); directions, signs and the other conditions keep \p curvature.
//! nullptr = \p curvature throughout.
DetectionResult detect_feature_points(const TriMesh& mesh, const RingAdjacency& ring,
                                      const TensorFrames& frames,
                                      const std::vector<Saliency>& saliency,
                                      const Curvatures& curvature,
                                      const DetectionParams& params = {},
                                      const Curvatures* gap_curvature = nullptr);

//! \brief DetectionParams::gap_crease_min_piece's mask: 1 where a vertex is, or has in its
//! \p ring, a crease or corner vertex of a connected piece (by mesh edges) of at least
//! \p min_piece crease / corner vertices. Parallel; the same for any thread count.
std::vector<std::uint8_t> near_crease_lines(const TriMesh& mesh, const RingAdjacency& ring,
                                            const std::vector<Saliency>& saliency, int min_piece);

//! \brief The consistency filter of §3.2's last paragraph alone (the last step of
//! detect_feature_points() with DetectionParams::consistency_filter): a point (raw[v] ≠ 0) is
//! kept where V_R or V_L — the ring vertices best aligned with ±line_direction[v] on E1's
//! tangent plane — is a point too; corners always (their E3 is undefined, lines meet there).
//! At creases and corners only edges whose projection keeps crease_neighbour_fraction of their
//! length are candidates (DetectionParams::crease_neighbour_fraction). With \p filter_sharp
//! false, a C0 point is also kept between two crease neighbours on opposite sides of it
//! (DetectionParams::consistency_filter_sharp). Returns the kept bits.
//! \param raw #V bitmasks before the filter. \param line_direction 3·#V (DetectionResult::
//! line_direction). \throw InvalidInput on arrays of the wrong size.
std::vector<std::uint8_t> consistency_filter(const TriMesh& mesh, const RingAdjacency& ring,
                                             const TensorFrames& frames, const std::vector<Saliency>& saliency,
                                             const std::vector<std::uint8_t>& raw,
                                             const std::vector<double>& line_direction,
                                             double crease_neighbour_fraction = 0.5,
                                             bool filter_sharp = true);

}  // namespace fl
