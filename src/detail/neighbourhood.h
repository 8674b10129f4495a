#pragma once
// Shared by detection and tracing: "the nearest neighbour of V in the direction D" of the
// paper's §3.2 (Fig. 5 right), i.e. the candidate whose edge from V, projected on V's tangent
// plane, makes the smallest angle with D.
#include <Eigen/Core>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include "featurelines/mesh.h"

namespace fl::detail {

inline constexpr std::uint32_t kNoVertex = std::numeric_limits<std::uint32_t>::max();

inline Eigen::Vector3d vec3(const std::vector<double>& a, std::size_t v) {
  return {a[3 * v], a[3 * v + 1], a[3 * v + 2]};
}

//! The candidate best aligned with \p dir within 60° (cos > 0.5), or kNoVertex. \p normals are
//! the per-vertex unit normals (3·#V) giving V's tangent plane; isolated vertices are skipped.
inline std::uint32_t best_aligned(const TriMesh& mesh, const std::vector<double>& normals,
                                  std::uint32_t v, std::span<const std::uint32_t> candidates,
                                  const Eigen::Vector3d& dir) {
  const Eigen::Vector3d p = mesh.position(v), n = vec3(normals, v);
  std::uint32_t best = kNoVertex;
  double best_cos = 0.5;
  for (std::uint32_t u : candidates) {
    if (mesh.is_isolated(u)) continue;
    Eigen::Vector3d d = mesh.position(u) - p;
    d -= d.dot(n) * n;
    const double len = d.norm();
    if (len == 0.0) continue;
    const double c = d.dot(dir) / len;
    if (c > best_cos) best_cos = c, best = u;
  }
  return best;
}

}  // namespace fl::detail
