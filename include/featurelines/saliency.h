#pragma once
//! \file saliency.h
//! \brief Feature-saliency classification of the paper's Eq. (2) with ε from Eq. (3).
#include <cstdint>
#include <array>
#include <vector>

#include <Eigen/Core>

#include "featurelines/mesh.h"
#include "featurelines/normal_tensor.h"

namespace fl {

//! Values are pinned by the output contract (the PLY `saliency` property).
enum class Saliency : std::uint8_t { surface = 0, crease = 1, corner = 2 };

struct SaliencyParams {
  //! φ of Eq. (3), in degrees, in (0, 180). Two planes whose normals differ by more than φ make
  //! a crease. Larger = fewer, sharper creases. Default 45° (the value of §3.2's IsSharpVtx).
  double crease_angle_deg = 45.0;
};

//! ε of Eq. (3) solved for ε: φ = 2·atan((ε+1)^(-1/2))  ⇔  ε = 1/tan²(φ/2) − 1.
//! \throw InvalidInput unless 0 < φ < 180.
double saliency_epsilon(double crease_angle_deg);

//! \brief Eq. (2): the class with the largest of S_Su = σ1−σ2, ε·S_Cr = ε(σ2−σ3), ε·S_Co = εσ3.
//! Isolated vertices (zero tensor) are classified surface.
std::vector<Saliency> classify_saliency(const TensorFrames& frames, const SaliencyParams& params = {});

//! \brief Noisy path: a crease or corner of the raw tensor (Eq. 2 before smoothing) stays one
//! only where the denoised normals of its 1-ring (and its own) still spread by at least
//! \p min_spread_deg (largest angle between any two of them); elsewhere it was the noise's and
//! becomes surface. Anisotropic smoothing keeps the two sides of a real crease apart (their
//! normals stay ≈ the crease angle apart) while it flattens the noise. Returns how many
//! vertices were demoted. Parallel; the result does not depend on the thread count.
//! \param normals #V×3 smoothed normals (E1 after Eq. 5).
//! \param turn_max_deg > 0: also demote a crease whose spread is below this angle and grows
//! like a continuous turn (continuous_turn()), unless a 1-ring neighbour spreads by at least it.
//! \param jump_deg > 0 (the pipeline passes φ): a crease whose 1-ring spreads too little is kept
//! where the smoothing put its jump a ring off: the denoised normals of its closed 2-ring, taken
//! as lines (sign-free), spread by at least \p jump_deg and by three times its 1-ring's, and it
//! lies inside a run of raw creases along that jump (two crease or corner neighbours on opposite
//! sides, their edges within 30° of n × n' of the 2-ring's widest pair), and it lies on the
//! crease: within 1.5 of its 1-ring's mean edge lengths of the line where its own tangent plane
//! meets the plane through that pair's other-side member with that member's normal.
//! \param sides_crease_deg > 0 (the pipeline passes φ): a crease whose 1-ring spreads too little
//! is also kept where the input's faces round it (its 1-ring's and its neighbours') still turn:
//! split by the plane through it along their normal tensor's crease direction, the two sides'
//! area-weighted normals turn by at least 0.9 × \p sides_crease_deg, and a 1-ring neighbour is
//! kept or passes that test too (the smoothing blurred the crease into a ramp; docs/method.md).
std::size_t confirm_creases(const TriMesh& mesh, const std::vector<double>& normals,
                            std::vector<Saliency>& saliency, double min_spread_deg,
                            double turn_max_deg = 0.0, double jump_deg = 0.0, double sides_crease_deg = 0.0);

//! The spreads (largest angle between any two, degrees) of the denoised normals of v with its
//! 1-, 2- and 3-ring.
std::array<double, 3> ring_spreads(const TriMesh& mesh, const std::vector<double>& normals,
                                   std::uint32_t v);

//! \brief Whether ring spreads (ring_spreads()) grow like a steady turn of the normal rather than
//! a jump. Across a crease the spread is the crease angle from the 1-ring on (ratios 1 : 1 : 1);
//! across a fillet or bend it grows with the ring's radius (1 : 2 : 3). The test takes the
//! midpoint for the 2-ring, s2 > 1.5·s1, and above a blurred crease's growth for the 3-ring,
//! s3 > 4/3·s2 (the smoothing spreads a crease of ≈ φ over ±2 rings), for s1 below \p max_deg
//! (a turn of φ inside one ring is a crease by Eq. (2)'s own angle, whatever follows).
bool continuous_turn(const std::array<double, 3>& spreads, double max_deg);

//! The turning angle at which Eq. (2) would call vertex v a crease rather than surface: the φ
//! with ε(φ)(σ2 − σ3) = σ1 − σ2, i.e. 2·atan((1 + (σ1−σ2)/(σ2−σ3))^(-1/2)); 0 for a flat fan.
double crease_angle_of(const TensorFrames& frames, std::size_t v);

//! \brief The candidates of extend_creases(): surface vertices whose raw tensor turns by at least
//! max(\p low_angle_deg, the 90th percentile of crease_angle_of() over the surface vertices).
//! The percentile keeps the hysteresis above the noise: at 0.3 ē of noise half the surface
//! vertices' raw fans turn by 29° and a tenth by 41°, so a fixed 34° would grow creases along
//! the noise; at 0.1 ē the percentile is 13–15° and the fixed angle applies.
std::vector<std::uint8_t> weak_creases(const TensorFrames& raw, const std::vector<Saliency>& saliency,
                                       double low_angle_deg);

//! \brief Noisy path, hysteresis along creases (as in Canny's edge detector). Noise scatters a
//! raw crease's turning angle around its true value, so a sharp edge whose angle is near φ is
//! otherwise found at every other vertex. A surface vertex becomes a crease where
//! \p candidate[v] (its raw tensor turns by at least a lower angle, crease_angle_of()), its
//! denoised 1-ring normals spread by at least \p min_spread_deg (as confirm_creases() asks of
//! every crease), and a 1-ring neighbour is a crease or corner; repeated \p iterations times,
//! so a crease's gaps along its line fill but it does not grow into the smooth surface beside
//! it (whose fans lie on one side). Returns how many vertices were added. Parallel, Jacobi
//! (the result does not depend on the thread count). \p turn_max_deg > 0: a candidate whose
//! spreads grow like a continuous turn (continuous_turn()) is not eligible.
std::size_t extend_creases(const TriMesh& mesh, const std::vector<double>& normals,
                           const std::vector<std::uint8_t>& candidate, std::vector<Saliency>& saliency,
                           double min_spread_deg, int iterations, double turn_max_deg = 0.0);

//! \brief Noisy path, after confirm_creases() and extend_creases(): the false creases noise leaves
//! on a fillet are scattered pieces along it, most of whose members still grow like a turn under
//! a looser test (s2 > 1.5·s1 and s3 > 1.25·s2, s1 below \p max_deg; ring_spreads()), while the
//! members of a real crease, joined into one piece by the hysteresis, mostly do not (3–15 %;
//! a crease of ≈ φ blurred by the smoothing about half). Every connected piece of creases and
//! corners of which more than two thirds pass becomes surface. Returns how many vertices were
//! demoted. Deterministic.
std::size_t demote_turning_pieces(const TriMesh& mesh, const std::vector<double>& normals,
                                  std::vector<Saliency>& saliency, double max_deg);

//! A vertex of a sharp chain (sharp_chain_vertices()).
struct SharpChainVertex {
  std::uint32_t vertex;
  Eigen::Vector3d direction;  //!< unit: the chain's edges at the vertex, summed as lines
};

//! \brief Noisy path: the vertices of sharp edges that stand out of the noise. An edge is sharp
//! where its two faces turn by more than max(\p angle_deg, 6 × the median turning angle of all
//! interior edges — the noise's scale) and its two sides (the area-weighted normals of the faces
//! round its ends, split by the edge) by more than \p angle_deg; or, a knife edge, where its
//! faces turn by more than \p angle_deg and its sides by more than 120° (the normal tensor reads
//! a turn θ > 90° as 180° − θ, so Eq. (2) under-reads such edges); a connected piece of sharp edges whose length is at
//! least \p min_length mean edge lengths is a chain (noise turns single edges, a sharp edge turns
//! a run of them). The smoothing that the confirm reads blends the two sides of a narrow strip
//! (fandisk) and rounds small edges, where the input's face normals still show the jump.
//! Returns the chains' vertices in index order with their edges' direction; none when
//! \p min_length ≤ 0. Deterministic. \throw InvalidInput if the face normals do not match.
std::vector<SharpChainVertex> sharp_chain_vertices(const TriMesh& mesh, const FaceGeometry& faces,
                                                   double angle_deg, double min_length);

}  // namespace fl
