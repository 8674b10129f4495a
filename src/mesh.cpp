// Mesh cleaning and CSR adjacency. Everything here is built once per run, so it favours flat
// arrays and counting sorts over hash maps, and parallel loops in which each vertex writes only
// its own slot (results never depend on the thread count).
#include "featurelines/mesh.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <numeric>
#include <string>

#include "featurelines/errors.h"
#include "detail/huge_pages.h"

namespace fl {
namespace {

Eigen::Vector3d point(const std::vector<double>& p, std::uint32_t v) {
  return {p[3 * std::size_t(v)], p[3 * std::size_t(v) + 1], p[3 * std::size_t(v) + 2]};
}

// A face is geometrically degenerate when its area vanishes relative to its longest edge
// squared: such a face has no normal, and Max's weight (sin / product of edge lengths) is
// undefined on it. The relative test keeps the decision scale-free.
bool is_zero_area(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, bc = c - b;
  const double longest2 = std::max({ab.squaredNorm(), ac.squaredNorm(), bc.squaredNorm()});
  if (longest2 == 0.0) return true;
  return ab.cross(ac).norm() <= 1e-12 * longest2;
}

std::uint32_t find_root(std::vector<std::uint32_t>& parent, std::uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

// Why no face survived, for the error. (Duplicates alone never empty a mesh: the first of each
// is kept.) A mesh whose vertices all coincide is named as such: "degenerate" alone reads as if
// the file were broken.
std::string no_faces_message(const std::vector<double>& positions, std::size_t n_input) {
  if (n_input == 0) return "mesh has no faces";
  std::string what = "mesh has no usable faces: all " + std::to_string(n_input) +
                     " faces are degenerate (a repeated corner or zero area)";
  bool one_point = true;
  for (std::size_t i = 3; i < positions.size() && one_point; ++i) one_point = positions[i] == positions[i % 3];
  if (one_point) what += "; all vertices are at one point";
  return what;
}

// The scales the arithmetic holds. Face areas and their squares go as length^4 (and the zero-area
// test squares a cross product), so coordinates of 1e77 overflow a double and extents of 1e-77
// underflow it. Measured on a cube (session 13): at 1e100 every normal is NaN and extract wrote 0
// lines with exit 0; at 1e-100 every face tested as zero area. 1e±50 leaves a margin for sums over
// millions of faces and keeps length^4 and its inverse normal (not subnormal) doubles.
constexpr double kMaxCoordinate = 1e50;
constexpr double kMinExtent = 1e-50;

void check_scale(const std::vector<double>& positions) {
  struct Range {
    double max_abs = 0;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = Eigen::Vector3d::Constant(-std::numeric_limits<double>::infinity());
  };
  const std::size_t nv = positions.size() / 3;
  // min/max are exact, so the reduction does not depend on the thread count.
  const Range r = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, nv, 1 << 15), Range{},
      [&](const tbb::blocked_range<std::size_t>& range, Range acc) {
        for (std::size_t v = range.begin(); v != range.end(); ++v) {
          const Eigen::Vector3d q(positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]);
          acc.lo = acc.lo.cwiseMin(q);
          acc.hi = acc.hi.cwiseMax(q);
          acc.max_abs = std::max(acc.max_abs, q.cwiseAbs().maxCoeff());
        }
        return acc;
      },
      [](Range a, const Range& b) {
        a.lo = a.lo.cwiseMin(b.lo);
        a.hi = a.hi.cwiseMax(b.hi);
        a.max_abs = std::max(a.max_abs, b.max_abs);
        return a;
      });
  char number[32];
  if (r.max_abs > kMaxCoordinate) {
    std::snprintf(number, sizeof number, "%.3g", r.max_abs);
    throw InvalidInput("coordinates reach " + std::string(number) +
                       ": beyond 1e50 the method's squared areas overflow a double; rescale the mesh");
  }
  const double extent = nv == 0 ? 0.0 : (r.hi - r.lo).maxCoeff();
  if (extent > 0 && extent < kMinExtent) {
    std::snprintf(number, sizeof number, "%.3g", extent);
    throw InvalidInput("the mesh spans only " + std::string(number) +
                       ": below 1e-50 the method's squared areas underflow a double; rescale the mesh");
  }
}

}  // namespace

TriMesh build_mesh(std::vector<double> positions, std::vector<std::uint32_t> triangles) {
  if (positions.size() % 3 != 0) throw InvalidInput("positions must hold 3 values per vertex");
  if (triangles.size() % 3 != 0) throw InvalidInput("triangles must hold 3 indices per face");
  const std::size_t nv = positions.size() / 3;
  if (nv >= std::numeric_limits<std::uint32_t>::max())
    throw InvalidInput("too many vertices for 32-bit indices");
  // Validation in parallel; on failure a serial rescan names the first offender, so the message
  // never depends on scheduling.
  {
    std::atomic<bool> bad_position{false}, bad_index{false};
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, positions.size(), 1 << 16),
                      [&](const auto& range) {
                        bool bad = false;
                        for (std::size_t i = range.begin(); i != range.end(); ++i)
                          bad |= !std::isfinite(positions[i]);
                        if (bad) bad_position = true;
                      });
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, triangles.size(), 1 << 16),
                      [&](const auto& range) {
                        bool bad = false;
                        for (std::size_t i = range.begin(); i != range.end(); ++i)
                          bad |= triangles[i] >= nv;
                        if (bad) bad_index = true;
                      });
    if (bad_position)
      for (std::size_t i = 0; i < positions.size(); ++i)
        if (!std::isfinite(positions[i]))
          throw InvalidInput("vertex " + std::to_string(i / 3) + ": coordinate is not finite");
    if (bad_index)
      for (std::size_t i = 0; i < triangles.size(); ++i)
        if (triangles[i] >= nv)
          throw InvalidInput("face " + std::to_string(i / 3) + ": vertex index " +
                             std::to_string(triangles[i]) + " out of range (" +
                             std::to_string(nv) + " vertices)");
  }

  check_scale(positions);

  TriMesh mesh;
  mesh.positions = std::move(positions);

  // Drop degenerate and duplicate faces, keeping the first occurrence and the input order.
  // Duplicates share their smallest vertex, so the faces are bucketed by it (a stable counting
  // sort: increasing face index per bucket) and compared only within a bucket; each bucket marks
  // only its own faces, so the marks never depend on the thread count.
  {
    const std::size_t nf_in = triangles.size() / 3;
    enum : std::uint8_t { kKeep = 0, kDegenerate = 1, kDuplicate = 2 };
    std::vector<std::uint8_t> drop(nf_in, kKeep);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf_in, 4096), [&](const auto& range) {
      for (std::size_t f = range.begin(); f != range.end(); ++f) {
        const std::uint32_t a = triangles[3 * f], b = triangles[3 * f + 1], c = triangles[3 * f + 2];
        if (a == b || b == c || a == c ||
            is_zero_area(point(mesh.positions, a), point(mesh.positions, b),
                         point(mesh.positions, c)))
          drop[f] = kDegenerate;
      }
    });
    // The buckets hold each face's other two corners, sorted, beside its index, filled in face
    // order: the comparisons then read the buckets in sequence, not the faces at random.
    auto sorted_key = [&](std::size_t f) {
      std::uint32_t k[3] = {triangles[3 * f], triangles[3 * f + 1], triangles[3 * f + 2]};
      if (k[0] > k[1]) std::swap(k[0], k[1]);
      if (k[1] > k[2]) std::swap(k[1], k[2]);
      if (k[0] > k[1]) std::swap(k[0], k[1]);
      return std::array<std::uint32_t, 3>{k[0], k[1], k[2]};
    };
    std::vector<std::uint32_t> bucket_offsets(nv + 1, 0);
    for (std::size_t f = 0; f < nf_in; ++f)
      if (drop[f] == kKeep)
        ++bucket_offsets[std::min({triangles[3 * f], triangles[3 * f + 1], triangles[3 * f + 2]}) + 1];
    std::partial_sum(bucket_offsets.begin(), bucket_offsets.end(), bucket_offsets.begin());
    std::vector<std::array<std::uint32_t, 3>> bucket_faces;  // (mid, max, face)
    detail::resize_huge(bucket_faces, bucket_offsets[nv]);
    {
      std::vector<std::uint32_t> cursor(bucket_offsets.begin(), bucket_offsets.end() - 1);
      for (std::size_t f = 0; f < nf_in; ++f)
        if (drop[f] == kKeep) {
          const auto key = sorted_key(f);
          bucket_faces[cursor[key[0]]++] = {key[1], key[2], static_cast<std::uint32_t>(f)};
        }
    }
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 4096), [&](const auto& range) {
      std::vector<std::array<std::uint32_t, 3>> big;  // (mid, max, face) of a large bucket
      for (std::size_t v = range.begin(); v != range.end(); ++v) {
        const std::array<std::uint32_t, 3>* faces = bucket_faces.data() + bucket_offsets[v];
        const std::size_t k = bucket_offsets[v + 1] - bucket_offsets[v];
        if (k < 2) continue;
        if (k <= 32) {  // the usual case: a handful of faces, compared pairwise
          bool dropped[32] = {};  // every bucketed face starts as kept
          for (std::size_t j = 1; j < k; ++j)
            for (std::size_t i = 0; i < j; ++i)
              if (!dropped[i] && faces[i][0] == faces[j][0] && faces[i][1] == faces[j][1]) {
                dropped[j] = true;
                drop[faces[j][2]] = kDuplicate;
                break;
              }
          continue;
        }
        big.assign(faces, faces + k);
        std::sort(big.begin(), big.end());  // equal keys end up in increasing face order
        for (std::size_t j = 1; j < k; ++j)
          if (big[j][0] == big[j - 1][0] && big[j][1] == big[j - 1][1]) drop[big[j][2]] = kDuplicate;
      }
    });
    detail::release(bucket_faces);  // `= {}` would only clear it (initializer_list)
    std::size_t out = 0;
    for (std::size_t f = 0; f < nf_in; ++f) {
      if (drop[f] == kDegenerate) {
        ++mesh.report.n_degenerate_faces_dropped;
        continue;
      }
      if (drop[f] == kDuplicate) {
        ++mesh.report.n_duplicate_faces_dropped;
        continue;
      }
      if (out != f) {
        triangles[3 * out] = triangles[3 * f];
        triangles[3 * out + 1] = triangles[3 * f + 1];
        triangles[3 * out + 2] = triangles[3 * f + 2];
      }
      ++out;
    }
    triangles.resize(3 * out);
    triangles.shrink_to_fit();
  }
  mesh.triangles = std::move(triangles);
  const std::size_t nf = mesh.n_faces();
  if (nf == 0) throw InvalidInput(no_faces_message(mesh.positions, mesh.report.n_degenerate_faces_dropped));

  // vertex -> faces by a counting sort: faces appear in increasing index order per vertex.
  detail::assign_huge(mesh.vf_offsets, nv + 1, 0u);
  for (std::uint32_t v : mesh.triangles) ++mesh.vf_offsets[v + 1];
  std::partial_sum(mesh.vf_offsets.begin(), mesh.vf_offsets.end(), mesh.vf_offsets.begin());
  detail::resize_huge(mesh.vertex_faces, mesh.triangles.size());
  {
    std::vector<std::uint32_t> cursor(mesh.vf_offsets.begin(), mesh.vf_offsets.end() - 1);
    for (std::size_t f = 0; f < nf; ++f)
      for (int i = 0; i < 3; ++i)
        mesh.vertex_faces[cursor[mesh.triangles[3 * f + i]]++] = static_cast<std::uint32_t>(f);
  }

  // vertex -> vertices: one parallel pass collects each vertex's sorted 1-ring into a slot of
  // #faces + 1 entries (a manifold vertex has #faces neighbours, #faces + 1 on a boundary) and
  // does the per-vertex edge work on it; the slots are then packed in place in vertex order.
  // Only where a (non-manifold) vertex has more neighbours than its slot holds are the 1-rings
  // gathered a second time, straight into their final places.
  std::vector<std::uint32_t> degree(nv, 0);
  detail::resize_huge(mesh.vertex_vertices, mesh.triangles.size() + nv);
  auto slot = [&](std::size_t v) { return std::size_t(mesh.vf_offsets[v]) + v; };
  mesh.is_boundary.assign(nv, 0);
  // Per-vertex partial counts, summed in a fixed order afterwards (deterministic).
  std::vector<std::uint32_t> boundary_edges(nv, 0), nonmanifold_edges(nv, 0), inconsistent_edges(nv, 0);
  std::vector<std::uint8_t> nonmanifold_vertex(nv, 0);
  std::vector<double> edge_length_sum(nv, 0.0);
  std::atomic<bool> overflow{false};
  auto sorted_ring = [&](std::size_t v, std::vector<std::uint32_t>& local) {
    local.clear();
    for (std::uint32_t f : mesh.faces_of(v))
      for (int i = 0; i < 3; ++i)
        if (mesh.triangles[3 * f + i] != v) local.push_back(mesh.triangles[3 * f + i]);
    std::sort(local.begin(), local.end());
    local.erase(std::unique(local.begin(), local.end()), local.end());
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv), [&](const auto& range) {
    std::vector<std::uint32_t> local, fan_parent, count, first;
    std::vector<int> winding;  // per neighbour u: +1 per face running v→u, −1 per face running u→v
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      sorted_ring(v, local);
      degree[v] = static_cast<std::uint32_t>(local.size());
      const auto faces = mesh.faces_of(v);
      if (local.size() <= faces.size() + 1) std::copy(local.begin(), local.end(), mesh.vertex_vertices.begin() + slot(v));
      else overflow = true;

      // Edge (v,u): the faces around v that also contain u. One face = boundary edge, three or
      // more = non-manifold edge. Faces sharing an edge at v belong to one fan (union-find).
      // One pass over the faces (each holds u at most once: degenerate faces are gone), faces
      // in increasing j per u, so counts, first faces and the fans are those of a scan over
      // the faces for every u, at a third of the work.
      fan_parent.resize(faces.size());
      std::iota(fan_parent.begin(), fan_parent.end(), 0u);
      count.assign(local.size(), 0);
      winding.assign(local.size(), 0);
      first.resize(local.size());
      for (std::uint32_t j = 0; j < faces.size(); ++j) {
        const std::uint32_t* t = &mesh.triangles[3 * std::size_t(faces[j])];
        const int at_v = t[0] == v ? 0 : t[1] == v ? 1 : 2;
        for (int i = 0; i < 3; ++i) {
          if (t[i] == v) continue;
          const std::size_t k = std::size_t(std::lower_bound(local.begin(), local.end(), t[i]) - local.begin());
          if (count[k] == 0) first[k] = j;
          else fan_parent[find_root(fan_parent, j)] = find_root(fan_parent, first[k]);
          ++count[k];
          winding[k] += i == (at_v + 1) % 3 ? 1 : -1;
        }
      }
      const Eigen::Vector3d pv = mesh.position(v);
      for (std::size_t k = 0; k < local.size(); ++k) {
        const std::uint32_t u = local[k];
        if (count[k] == 1) mesh.is_boundary[v] = 1;
        if (u > v) {
          if (count[k] == 1) ++boundary_edges[v];
          if (count[k] >= 3) ++nonmanifold_edges[v];
          if (count[k] == 2 && winding[k] != 0) ++inconsistent_edges[v];
          edge_length_sum[v] += (mesh.position(u) - pv).norm();
        }
      }
      std::uint32_t fans = 0;
      for (std::uint32_t j = 0; j < faces.size(); ++j) fans += find_root(fan_parent, j) == j;
      nonmanifold_vertex[v] = fans > 1;
    }
  });
  mesh.vv_offsets.assign(nv + 1, 0);
  for (std::size_t v = 0; v < nv; ++v) mesh.vv_offsets[v + 1] = mesh.vv_offsets[v] + degree[v];
  if (!overflow) {
    // Every ring starts at or before its slot (sum of degrees <= sum of slot sizes), so a
    // forward copy in vertex order never overwrites a slot not yet moved.
    std::uint32_t* vv = mesh.vertex_vertices.data();
    for (std::size_t v = 0; v < nv; ++v)
      if (mesh.vv_offsets[v] != slot(v)) std::memmove(vv + mesh.vv_offsets[v], vv + slot(v), degree[v] * sizeof *vv);
    mesh.vertex_vertices.resize(mesh.vv_offsets[nv]);
  } else {
    mesh.vertex_vertices.assign(mesh.vv_offsets[nv], 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv), [&](const auto& range) {
      std::vector<std::uint32_t> local;
      for (std::size_t v = range.begin(); v != range.end(); ++v) {
        sorted_ring(v, local);
        std::copy(local.begin(), local.end(), mesh.vertex_vertices.begin() + mesh.vv_offsets[v]);
      }
    });
  }

  double total_length = 0.0;
  std::size_t n_edges = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    total_length += edge_length_sum[v];
    mesh.report.n_boundary_edges += boundary_edges[v];
    mesh.report.n_nonmanifold_edges += nonmanifold_edges[v];
    mesh.report.n_inconsistent_edges += inconsistent_edges[v];
    mesh.report.n_nonmanifold_vertices += nonmanifold_vertex[v];
    mesh.report.n_isolated_vertices += mesh.is_isolated(v);
    for (std::uint32_t u : mesh.neighbours_of(v)) n_edges += u > v;
  }
  mesh.mean_edge_length = n_edges ? total_length / double(n_edges) : 0.0;

  // Connected components by a concurrent union-find over the faces: a root is only ever linked
  // below a smaller root, by compare-and-swap (path halving likewise only moves a vertex's parent
  // to a smaller ancestor), so every set ends up with its smallest vertex as root whatever the
  // order of the links. Labels in order of first vertex.
  {
    std::vector<std::atomic<std::uint32_t>> parent(nv);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1 << 14), [&](const auto& range) {
      for (std::size_t v = range.begin(); v != range.end(); ++v)
        parent[v].store(static_cast<std::uint32_t>(v), std::memory_order_relaxed);
    });
    auto find = [&](std::uint32_t x) {
      for (;;) {
        std::uint32_t p = parent[x].load(std::memory_order_relaxed);
        if (p == x) return x;
        const std::uint32_t g = parent[p].load(std::memory_order_relaxed);
        if (g != p) parent[x].compare_exchange_weak(p, g, std::memory_order_relaxed);
        x = g;
      }
    };
    auto unite = [&](std::uint32_t a, std::uint32_t b) {
      for (;;) {
        a = find(a);
        b = find(b);
        if (a == b) return;
        if (a < b) std::swap(a, b);
        std::uint32_t expected = a;  // a is still a root unless another link got there first
        if (parent[a].compare_exchange_strong(expected, b)) return;
      }
    };
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 1 << 14), [&](const auto& range) {
      for (std::size_t f = range.begin(); f != range.end(); ++f) {
        unite(mesh.triangles[3 * f], mesh.triangles[3 * f + 1]);
        unite(mesh.triangles[3 * f], mesh.triangles[3 * f + 2]);
      }
    });
    constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
    mesh.component.assign(nv, kNone);
    std::vector<std::uint32_t> label_of_root(nv, kNone);
    std::uint32_t next = 0;
    for (std::size_t v = 0; v < nv; ++v) {
      if (mesh.is_isolated(v)) continue;
      const std::uint32_t r = find(static_cast<std::uint32_t>(v));
      if (label_of_root[r] == kNone) label_of_root[r] = next++;
      mesh.component[v] = label_of_root[r];
    }
    mesh.report.n_components = next;
  }
  // A soup of open pieces whose twins at the same positions are cracks, not boundaries: welded,
  // and built again (the welded vertices are then referenced by no face).
  if (mesh.report.n_boundary_edges > 0) {
    std::vector<std::uint32_t> welded_to = weld_boundary(mesh);
    if (!welded_to.empty()) {
      std::size_t n_welded = 0;
      for (std::size_t v = 0; v < nv; ++v) n_welded += welded_to[v] != v;
      std::vector<std::uint32_t> t = std::move(mesh.triangles);
      for (std::uint32_t& v : t) v = welded_to[v];
      const MeshReport first = mesh.report;
      TriMesh welded = build_mesh(std::move(mesh.positions), std::move(t));
      welded.report.n_degenerate_faces_dropped += first.n_degenerate_faces_dropped;
      welded.report.n_duplicate_faces_dropped += first.n_duplicate_faces_dropped;
      welded.report.n_isolated_vertices -= n_welded;  // referenced in the input
      welded.report.n_vertices_welded = n_welded;
      welded.welded_to = std::move(welded_to);
      return welded;
    }
  }
  // A face soup whose faces disagree on their winding (30 % of fandisk's faces turned over:
  // 581 lines for its 37, every edge read as a crease by the curvature's sign) is oriented
  // first; a consistent mesh costs nothing here.
  if (mesh.report.n_inconsistent_edges > 0) mesh.report.n_faces_reoriented = orient_faces(mesh);
  return mesh;
}

std::vector<std::uint32_t> weld_boundary(const TriMesh& mesh) {
  const std::size_t nv = mesh.n_vertices();
  std::vector<std::uint32_t> boundary;
  for (std::size_t v = 0; v < nv; ++v)
    if (mesh.is_boundary[v]) boundary.push_back(static_cast<std::uint32_t>(v));
  auto less = [&](std::uint32_t a, std::uint32_t b) {
    for (int k = 0; k < 3; ++k)
      if (mesh.positions[3 * a + k] != mesh.positions[3 * b + k]) return mesh.positions[3 * a + k] < mesh.positions[3 * b + k];
    return a < b;
  };
  std::sort(boundary.begin(), boundary.end(), less);
  auto same = [&](std::uint32_t a, std::uint32_t b) {
    return mesh.positions[3 * a] == mesh.positions[3 * b] && mesh.positions[3 * a + 1] == mesh.positions[3 * b + 1] &&
           mesh.positions[3 * a + 2] == mesh.positions[3 * b + 2];
  };
  std::vector<std::uint32_t> welded_to;
  for (std::size_t i = 1; i < boundary.size(); ++i) {
    if (!same(boundary[i], boundary[i - 1])) continue;
    if (welded_to.empty()) {
      welded_to.resize(nv);
      std::iota(welded_to.begin(), welded_to.end(), 0u);
    }
    welded_to[boundary[i]] = welded_to[boundary[i - 1]];  // the group's first (lowest) index
  }
  return welded_to;
}

std::size_t orient_faces(TriMesh& mesh) {
  const std::size_t nf = mesh.n_faces();
  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  // +1 where face f runs a→b, −1 where it runs b→a, 0 where it does not hold the edge.
  auto runs = [&](std::size_t f, std::uint32_t a, std::uint32_t b) {
    const std::uint32_t* t = &mesh.triangles[3 * f];
    for (int i = 0; i < 3; ++i) {
      if (t[i] == a && t[(i + 1) % 3] == b) return 1;
      if (t[i] == b && t[(i + 1) % 3] == a) return -1;
    }
    return 0;
  };
  std::vector<std::uint32_t> patch(nf, kNone);
  std::vector<std::uint8_t> flip(nf, 0);
  std::vector<std::uint32_t> queue, members;
  std::size_t turned = 0;
  for (std::size_t seed = 0; seed < nf; ++seed) {
    if (patch[seed] != kNone) continue;
    const std::uint32_t id = static_cast<std::uint32_t>(seed);
    patch[seed] = id;
    queue.assign(1, id);
    members.clear();
    double area_kept = 0.0, area_flipped = 0.0;
    for (std::size_t head = 0; head < queue.size(); ++head) {
      const std::uint32_t f = queue[head];
      members.push_back(f);
      const std::uint32_t* t = &mesh.triangles[3 * std::size_t(f)];
      const Eigen::Vector3d a = mesh.position(t[0]), b = mesh.position(t[1]), c = mesh.position(t[2]);
      (flip[f] ? area_flipped : area_kept) += (b - a).cross(c - a).norm();
      for (int i = 0; i < 3; ++i) {
        const std::uint32_t u = t[i], w = t[(i + 1) % 3];
        // The edge's other face, if it has exactly two.
        std::uint32_t other = kNone;
        int n_holding = 0;
        for (std::uint32_t g : mesh.faces_of(u))
          if (runs(g, u, w) != 0) {
            ++n_holding;
            if (g != f) other = g;
          }
        if (n_holding != 2 || other == kNone || patch[other] != kNone) continue;
        // f runs u→w (as stored); turned over when flipped. The neighbour must run w→u.
        const int f_runs = flip[f] ? -1 : 1;
        flip[other] = runs(other, u, w) == f_runs;
        patch[other] = id;
        queue.push_back(other);
      }
    }
    // The patch keeps the winding of most of its input area.
    const bool invert = area_flipped > area_kept;
    for (std::uint32_t f : members) {
      if (invert) flip[f] ^= 1;
      if (flip[f]) {
        std::swap(mesh.triangles[3 * std::size_t(f) + 1], mesh.triangles[3 * std::size_t(f) + 2]);
        ++turned;
      }
    }
  }
  return turned;
}

void k_ring(const TriMesh& mesh, std::uint32_t v, int k, RingScratch& scratch,
            std::vector<std::uint32_t>& out) {
  out.clear();
  if (scratch.stamp.size() != mesh.n_vertices()) {
    scratch.stamp.assign(mesh.n_vertices(), 0);
    scratch.current = 0;
  }
  if (++scratch.current == 0) {  // wrapped: clear the stamps once every 2^32 queries
    std::fill(scratch.stamp.begin(), scratch.stamp.end(), 0);
    scratch.current = 1;
  }
  const std::uint32_t mark = scratch.current;
  scratch.stamp[v] = mark;
  std::size_t ring_begin = 0;
  for (std::uint32_t u : mesh.neighbours_of(v)) {  // already sorted
    scratch.stamp[u] = mark;
    out.push_back(u);
  }
  for (int depth = 2; depth <= k; ++depth) {
    const std::size_t ring_end = out.size();
    for (std::size_t i = ring_begin; i < ring_end; ++i)
      for (std::uint32_t u : mesh.neighbours_of(out[i]))
        if (scratch.stamp[u] != mark) {
          scratch.stamp[u] = mark;
          out.push_back(u);
        }
    std::sort(out.begin() + static_cast<std::ptrdiff_t>(ring_end), out.end());
    ring_begin = ring_end;
  }
}

RingAdjacency ring_adjacency(const TriMesh& mesh, int k) {
  RingAdjacency ring;
  ring.k = k;
  const std::size_t nv = mesh.n_vertices();
  if (k <= 1) {
    ring.offsets = mesh.vv_offsets;
    ring.vertices = mesh.vertex_vertices;
    return ring;
  }
  // Two passes (sizes, then contents) keep the CSR exact without per-vertex allocations.
  // One stamp array per thread, not per task: a task-local RingScratch would zero-fill a
  // #V-sized array for every TBB task, O(#V × tasks) in all.
  struct Local {
    RingScratch scratch;
    std::vector<std::uint32_t> out;
  };
  tbb::enumerable_thread_specific<Local> locals;
  std::vector<std::uint32_t> sizes(nv);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv), [&](const auto& range) {
    auto& [scratch, out] = locals.local();
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      k_ring(mesh, static_cast<std::uint32_t>(v), k, scratch, out);
      sizes[v] = static_cast<std::uint32_t>(out.size());
    }
  });
  ring.offsets.assign(nv + 1, 0);
  std::uint64_t total = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    total += sizes[v];
    if (total >= std::numeric_limits<std::uint32_t>::max())
      throw InvalidInput("k-ring adjacency too large for 32-bit offsets; use a smaller ring");
    ring.offsets[v + 1] = static_cast<std::uint32_t>(total);
  }
  detail::resize_huge(ring.vertices, total);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv), [&](const auto& range) {
    auto& [scratch, out] = locals.local();
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      k_ring(mesh, static_cast<std::uint32_t>(v), k, scratch, out);
      std::copy(out.begin(), out.end(), ring.vertices.begin() + ring.offsets[v]);
    }
  });
  return ring;
}

FaceGeometry face_geometry(const TriMesh& mesh) {
  const std::size_t nf = mesh.n_faces();
  FaceGeometry g;
  detail::resize_huge(g.normals, 3 * nf);
  detail::resize_huge(g.areas, nf);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf), [&](const auto& range) {
    for (std::size_t f = range.begin(); f != range.end(); ++f) {
      const Eigen::Vector3d n = mesh.face_cross(f);
      const double len = n.norm();
      g.areas[f] = 0.5 * len;
      const Eigen::Vector3d unit = len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
      for (int i = 0; i < 3; ++i) g.normals[3 * f + i] = unit[i];
    }
  });
  return g;
}

}  // namespace fl
