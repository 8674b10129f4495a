// The dihedral-angle baseline: the measuring stick for what the normal-tensor method adds.
#include "featurelines/dihedral.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "featurelines/errors.h"

namespace fl {

std::vector<FeatureLine> dihedral_lines(const TriMesh& mesh, const DihedralParams& params) {
  if (!(params.angle_deg > 0 && params.angle_deg < 180))
    throw InvalidInput("dihedral angle must be in (0, 180) degrees");
  const FaceGeometry faces = face_geometry(mesh);
  const double cos_limit = std::cos(params.angle_deg * std::numbers::pi / 180.0);
  const std::size_t nv = mesh.n_vertices();
  auto normal = [&](std::uint32_t f) {
    return Eigen::Vector3d(faces.normals[3 * f], faces.normals[3 * f + 1],
                           faces.normals[3 * f + 2]);
  };
  // Sharp edges (u < w) of manifold edges, with their convexity.
  struct Edge {
    std::uint32_t a, b;
    bool convex;
  };
  std::vector<Edge> edges;
  std::vector<std::vector<std::uint32_t>> at(nv);
  for (std::uint32_t v = 0; v < nv; ++v) {
    for (std::uint32_t u : mesh.neighbours_of(v)) {
      if (u < v) continue;
      std::uint32_t shared[2];
      const std::uint32_t n = mesh.faces_of_edge(v, u, shared);
      if (n != 2) continue;
      const Eigen::Vector3d n0 = normal(shared[0]), n1 = normal(shared[1]);
      if (n0.dot(n1) >= cos_limit) continue;
      // Convex when the far corner of the second face lies below the first face's plane.
      std::uint32_t far = 0;
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t c = mesh.corner(shared[1], i);
        if (c != u && c != v) far = c;
      }
      const bool convex = (mesh.position(far) - mesh.position(v)).dot(n0) < 0;
      at[v].push_back(static_cast<std::uint32_t>(edges.size()));
      at[u].push_back(static_cast<std::uint32_t>(edges.size()));
      edges.push_back({v, u, convex});
    }
  }
  // Chain through vertices with exactly two sharp edges.
  std::vector<std::uint8_t> used(edges.size(), 0);
  std::vector<FeatureLine> lines;
  const double ebar = mesh.mean_edge_length > 0 ? mesh.mean_edge_length : 1.0;
  auto walk = [&](std::uint32_t start_vertex, std::uint32_t first_edge) {
    FeatureLine line;
    line.c0 = true;
    line.cause = LineCause::sharp;
    std::size_t convex = 0, count = 0;
    std::uint32_t v = start_vertex, e = first_edge;
    line.points.push_back(mesh.position(v));
    while (true) {
      used[e] = 1;
      convex += edges[e].convex;
      ++count;
      v = edges[e].a == v ? edges[e].b : edges[e].a;
      if (v == start_vertex) {
        line.closed = true;
        break;
      }
      line.points.push_back(mesh.position(v));
      if (at[v].size() != 2) break;
      const std::uint32_t next = at[v][0] == e ? at[v][1] : at[v][0];
      if (used[next]) break;
      e = next;
    }
    line.kind = 2 * convex >= count ? LineKind::convex : LineKind::concave;
    if (line.closed || polyline_length(line) >= params.min_length * ebar) {
      line.id = static_cast<int>(lines.size());
      lines.push_back(std::move(line));
    }
  };
  for (std::uint32_t v = 0; v < nv; ++v)
    if (at[v].size() != 2)
      for (std::uint32_t e : at[v])
        if (!used[e]) walk(v, e);
  for (std::uint32_t e = 0; e < edges.size(); ++e)
    if (!used[e]) walk(edges[e].a, e);  // the rest are closed loops
  return lines;
}

std::vector<double> sharp_edge_directions(const TriMesh& mesh, const FaceGeometry& faces,
                                          double angle_deg) {
  const double cos_limit = std::cos(angle_deg * std::numbers::pi / 180.0);
  const std::size_t nv = mesh.n_vertices();
  std::vector<double> out(3 * nv, 0.0);
  // Parallel over vertices; each writes only its own slot (deterministic).
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    for (std::size_t vi = range.begin(); vi != range.end(); ++vi) {
      const auto v = static_cast<std::uint32_t>(vi);
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (std::uint32_t u : mesh.neighbours_of(v)) {
        std::uint32_t shared[2];
        const std::uint32_t n = mesh.faces_of_edge(v, u, shared);
        if (n != 2) continue;
        const Eigen::Vector3d n0(&faces.normals[3 * std::size_t(shared[0])]);
        const Eigen::Vector3d n1(&faces.normals[3 * std::size_t(shared[1])]);
        if (n0.dot(n1) >= cos_limit) continue;
        Eigen::Vector3d d = (mesh.position(u) - mesh.position(v)).normalized();
        if (d.dot(sum) < 0) d = -d;  // a line direction: both edges of a through-chain agree
        sum += d;
      }
      const double len = sum.norm();
      if (len > 0)
        for (int k = 0; k < 3; ++k) out[3 * v + k] = sum[k] / len;
    }
  });
  return out;
}

}  // namespace fl
