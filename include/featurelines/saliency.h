#pragma once
//! \file saliency.h
//! \brief Feature-saliency classification of the paper's Eq. (2) with ε from Eq. (3).
#include <cstdint>
#include <vector>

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
std::size_t confirm_creases(const TriMesh& mesh, const std::vector<double>& normals,
                            std::vector<Saliency>& saliency, double min_spread_deg);

}  // namespace fl
