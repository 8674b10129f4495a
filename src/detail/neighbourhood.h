#pragma once
// Shared by detection and tracing: "the nearest neighbour of V in the direction D" of the
// paper's §3.2 (Fig. 5 right): the candidate whose edge from V, projected on V's tangent plane,
// points along D, weighed by how much of the edge's length the projection keeps.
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

//! The candidate best aligned with \p dir within 60° (score > 0.5), or kNoVertex. The score is
//! the projected edge's cosine with dir times the fraction of the edge's length the projection
//! keeps, i.e. (projected edge · dir) / |3-D edge|. \p normals are the per-vertex unit normals
//! (3·#V) giving V's tangent plane; isolated vertices are skipped.
//!
//! Why the length: at a crease vertex E1 is one side's normal wherever Max's weights favour that
//! side (issue 12, a hex nut's bore rim); an edge straight across the crease then projects to a
//! near-zero vector whose direction is arbitrary, and on a staggered tessellation it pointed
//! along E3 better than the rim's own chords, so "the neighbour along E3" was off the rim. On a
//! smooth surface the projection keeps nearly all of an edge (cos of half the turn across it),
//! so the choice there is the same as by the projected angle alone.
inline std::uint32_t best_aligned(const TriMesh& mesh, const std::vector<double>& normals,
                                  std::uint32_t v, std::span<const std::uint32_t> candidates,
                                  const Eigen::Vector3d& dir) {
  const Eigen::Vector3d p = mesh.position(v), n = vec3(normals, v);
  std::uint32_t best = kNoVertex;
  double best_score = 0.5;
  for (std::uint32_t u : candidates) {
    if (mesh.is_isolated(u)) continue;
    const Eigen::Vector3d e = mesh.position(u) - p;
    const double len = e.norm();
    if (len == 0.0) continue;
    const Eigen::Vector3d d = e - e.dot(n) * n;
    const double score = d.dot(dir) / len;
    if (score > best_score) best_score = score, best = u;
  }
  return best;
}

}  // namespace fl::detail
