#pragma once
// Shared by detection and tracing: "the nearest neighbour of V in the direction D" of the
// paper's §3.2 (Fig. 5 right): the candidate whose edge from V, projected on V's tangent plane,
// makes the smallest angle with D (at creases: among the edges the projection does not flatten).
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

//! Whether two neighbours of \p v that pass \p ok lie on opposite sides of it (their edges from
//! v more than 120° apart): v is inside a run of such points, as along a crease line, not at
//! its end or beside it. Used by the consistency filter (detection) and the crease confirm
//! (saliency) for runs of crease points.
template <class Ok>
bool has_opposite_neighbours(const TriMesh& mesh, std::uint32_t v, Ok&& ok) {
  const Eigen::Vector3d p = mesh.position(v);
  const auto nb = mesh.neighbours_of(v);
  for (std::size_t i = 0; i < nb.size(); ++i) {
    if (!ok(nb[i])) continue;
    for (std::size_t j = i + 1; j < nb.size(); ++j)
      if (ok(nb[j]) && (mesh.position(nb[i]) - p).normalized().dot((mesh.position(nb[j]) - p).normalized()) < -0.5)
        return true;
  }
  return false;
}

//! The candidate best aligned with \p dir within 60° (cos > 0.5), or kNoVertex. \p normals are
//! the per-vertex unit normals (3·#V) giving V's tangent plane; isolated vertices are skipped.
//! Candidates whose edge's projection keeps less than \p min_fraction of its 3-D length are
//! skipped too.
//!
//! Why the length: at a crease vertex E1 is one side's normal wherever Max's weights favour that
//! side (issue 12, a hex nut's bore rim); an edge straight across the crease then projects to a
//! near-zero vector whose direction is arbitrary, and on a staggered tessellation it pointed
//! along E3 better than the rim's own chords, so "the neighbour along E3" was off the rim and
//! the consistency filter dropped the whole rim. Detection asks for half the length at crease
//! and corner vertices on the CAD path (DetectionParams::crease_neighbour_fraction); elsewhere,
//! and in tracing, 0 keeps the paper's projected angle alone: requiring half the length
//! everywhere sent a C0 trace on the noisy cube off the edge across a face (bench lines:
//! precision 1.00 → 0.86, seed 1).
inline std::uint32_t best_aligned(const TriMesh& mesh, const std::vector<double>& normals,
                                  std::uint32_t v, std::span<const std::uint32_t> candidates,
                                  const Eigen::Vector3d& dir, double min_fraction = 0.0) {
  const Eigen::Vector3d p = mesh.position(v), n = vec3(normals, v);
  std::uint32_t best = kNoVertex;
  double best_cos = 0.5;
  for (std::uint32_t u : candidates) {
    if (mesh.is_isolated(u)) continue;
    const Eigen::Vector3d e = mesh.position(u) - p;
    const Eigen::Vector3d d = e - e.dot(n) * n;
    const double len = d.norm();
    if (len == 0.0 || len < min_fraction * e.norm()) continue;
    const double c = d.dot(dir) / len;
    if (c > best_cos) best_cos = c, best = u;
  }
  return best;
}

}  // namespace fl::detail
