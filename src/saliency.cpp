// Eq. (2)-(3): Medioni's saliencies with Page et al.'s weighting ε, designed from a crease angle.
#include "featurelines/saliency.h"

#include <cmath>
#include <numbers>
#include <string>

#include "featurelines/errors.h"

namespace fl {

double saliency_epsilon(double crease_angle_deg) {
  if (!(crease_angle_deg > 0.0 && crease_angle_deg < 180.0))
    throw InvalidInput("crease angle must be in (0, 180) degrees, got " +
                       std::to_string(crease_angle_deg));
  const double t = std::tan(0.5 * crease_angle_deg * std::numbers::pi / 180.0);
  return 1.0 / (t * t) - 1.0;
}

std::vector<Saliency> classify_saliency(const TensorFrames& frames, const SaliencyParams& params) {
  const double eps = saliency_epsilon(params.crease_angle_deg);
  const std::size_t nv = frames.sigma.size() / 3;
  std::vector<Saliency> out(nv, Saliency::surface);
  for (std::size_t v = 0; v < nv; ++v) {
    const double s1 = frames.sigma[3 * v], s2 = frames.sigma[3 * v + 1], s3 = frames.sigma[3 * v + 2];
    const double surface = s1 - s2, crease = eps * (s2 - s3), corner = eps * s3;
    // Ties go to the smoother class: a perfectly balanced case is no evidence of a feature.
    if (corner > surface && corner > crease) out[v] = Saliency::corner;
    else if (crease > surface) out[v] = Saliency::crease;
  }
  return out;
}

}  // namespace fl
