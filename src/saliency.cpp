// Eq. (2)-(3): Medioni's saliencies with Page et al.'s weighting ε, designed from a crease angle.
#include "featurelines/saliency.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Core>
#include <algorithm>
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

double crease_angle_of(const TensorFrames& frames, std::size_t v) {
  const double s1 = frames.sigma[3 * v], s2 = frames.sigma[3 * v + 1], s3 = frames.sigma[3 * v + 2];
  if (!(s2 - s3 > 0.0)) return 0.0;
  const double ratio = std::max(s1 - s2, 0.0) / (s2 - s3);
  return 2.0 * std::atan(1.0 / std::sqrt(1.0 + ratio)) * 180.0 / std::numbers::pi;
}

std::vector<std::uint8_t> weak_creases(const TensorFrames& raw, const std::vector<Saliency>& saliency,
                                       double low_angle_deg) {
  const std::size_t nv = saliency.size();
  if (raw.sigma.size() != 3 * nv) throw InvalidInput("weak_creases: arrays do not match");
  std::vector<double> angle(nv, 0.0), surface;
  surface.reserve(nv);
  for (std::size_t v = 0; v < nv; ++v)
    if (saliency[v] == Saliency::surface) surface.push_back(angle[v] = crease_angle_of(raw, v));
  double low = low_angle_deg;
  if (!surface.empty()) {
    const auto q = surface.begin() + static_cast<std::ptrdiff_t>(surface.size() * 9 / 10);
    std::nth_element(surface.begin(), q, surface.end());
    low = std::max(low, *q);
  }
  std::vector<std::uint8_t> out(nv, 0);
  for (std::size_t v = 0; v < nv; ++v) out[v] = saliency[v] == Saliency::surface && angle[v] >= low;
  return out;
}

namespace {
// The cosine of the widest pair of denoised normals in v's closed 1-ring.
double spread_cosine(const TriMesh& mesh, const std::vector<double>& normals, std::uint32_t v,
                     std::vector<Eigen::Vector3d>& ns) {
  ns.assign(1, Eigen::Vector3d(&normals[3 * v]));
  for (std::uint32_t u : mesh.neighbours_of(v)) ns.emplace_back(&normals[3 * u]);
  double min_cos = 1.0;
  for (std::size_t i = 0; i < ns.size(); ++i)
    for (std::size_t j = i + 1; j < ns.size(); ++j) min_cos = std::min(min_cos, ns[i].dot(ns[j]));
  return min_cos;
}
}  // namespace

std::size_t extend_creases(const TriMesh& mesh, const std::vector<double>& normals,
                           const std::vector<std::uint8_t>& candidate, std::vector<Saliency>& saliency,
                           double min_spread_deg, int iterations) {
  const std::size_t nv = mesh.n_vertices();
  if (normals.size() != 3 * nv || candidate.size() != nv || saliency.size() != nv)
    throw InvalidInput("extend_creases: arrays do not match the mesh");
  const double max_cos = std::cos(min_spread_deg * std::numbers::pi / 180.0);
  std::vector<std::uint8_t> eligible(nv, 0), grow(nv, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    std::vector<Eigen::Vector3d> ns;
    for (std::size_t v = range.begin(); v != range.end(); ++v)
      eligible[v] = candidate[v] && saliency[v] == Saliency::surface &&
                    spread_cosine(mesh, normals, static_cast<std::uint32_t>(v), ns) <= max_cos;
  });
  std::size_t added = 0;
  for (int it = 0; it < iterations; ++it) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
      for (std::size_t v = range.begin(); v != range.end(); ++v) {
        grow[v] = 0;
        if (!eligible[v] || saliency[v] != Saliency::surface) continue;
        for (std::uint32_t u : mesh.neighbours_of(static_cast<std::uint32_t>(v)))
          if (saliency[u] != Saliency::surface) {
            grow[v] = 1;
            break;
          }
      }
    });
    std::size_t n = 0;
    for (std::size_t v = 0; v < nv; ++v)
      if (grow[v]) saliency[v] = Saliency::crease, ++n;
    added += n;
    if (n == 0) break;
  }
  return added;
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
    for (std::size_t v = range.begin(); v != range.end(); ++v)
      if (saliency[v] != Saliency::surface)
        spread_cos[v] = spread_cosine(mesh, normals, static_cast<std::uint32_t>(v), ns);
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
