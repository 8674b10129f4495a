// Eq. (2)-(3): Medioni's saliencies with Page et al.'s weighting ε, designed from a crease angle.
#include "featurelines/saliency.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Core>
#include <atomic>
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

std::size_t confirm_creases(const TriMesh& mesh, const std::vector<double>& normals,
                            std::vector<Saliency>& saliency, double min_spread_deg) {
  if (normals.size() != 3 * mesh.n_vertices() || saliency.size() != mesh.n_vertices())
    throw InvalidInput("confirm_creases: arrays do not match the mesh");
  if (!(min_spread_deg > 0.0)) return 0;
  const double max_cos = std::cos(min_spread_deg * std::numbers::pi / 180.0);
  const double strong_cos = std::cos(std::min(2.0 * min_spread_deg, 180.0) * std::numbers::pi / 180.0);
  const std::size_t nv = mesh.n_vertices();
  // The cosine of the widest pair of denoised normals in each raw crease's closed 1-ring.
  std::vector<double> spread_cos(nv, 1.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    std::vector<Eigen::Vector3d> ns;
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      if (saliency[v] == Saliency::surface) continue;
      ns.assign(1, Eigen::Vector3d(&normals[3 * v]));
      for (std::uint32_t u : mesh.neighbours_of(static_cast<std::uint32_t>(v)))
        ns.emplace_back(&normals[3 * u]);
      double min_cos = 1.0;
      for (std::size_t i = 0; i < ns.size(); ++i)
        for (std::size_t j = i + 1; j < ns.size(); ++j) min_cos = std::min(min_cos, ns[i].dot(ns[j]));
      spread_cos[v] = min_cos;
    }
  });
  // Demote where the spread is small, unless a neighbour is a clear crease: near a corner the
  // smoothing blends three faces and the normals of a real crease's last vertices converge.
  std::vector<std::uint8_t> demote(nv, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      if (saliency[v] == Saliency::surface || spread_cos[v] <= max_cos) continue;
      bool beside_clear_crease = false;
      for (std::uint32_t u : mesh.neighbours_of(static_cast<std::uint32_t>(v)))
        beside_clear_crease |= spread_cos[u] <= strong_cos;
      demote[v] = !beside_clear_crease;
    }
  });
  std::size_t n = 0;
  for (std::size_t v = 0; v < demote.size(); ++v)
    if (demote[v]) saliency[v] = Saliency::surface, ++n;
  return n;
}

}  // namespace fl
