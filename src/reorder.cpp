// Locality order (Morton codes of the positions) and the mesh rebuilt in it. The rebuilt mesh
// must equal what build_mesh() makes of the permuted arrays, so that the stages cannot tell a
// reordered run from a run on a mesh that came in this order; mesh_test-style invariants are
// checked against build_mesh() itself in tests/reorder_test.cpp.
#include "featurelines/reorder.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numeric>
#include <stdexcept>

#include "detail/huge_pages.h"
#include "featurelines/pipeline.h"
#include "featurelines/saliency.h"
#include "featurelines/segmentation.h"

namespace fl {
namespace {

// Spreads the low 21 bits of x to every third bit (bit i → bit 3i).
std::uint64_t spread_bits(std::uint64_t x) {
  x &= 0x1fffff;
  x = (x | x << 32) & 0x1f00000000ffffull;
  x = (x | x << 16) & 0x1f0000ff0000ffull;
  x = (x | x << 8) & 0x100f00f00f00f00full;
  x = (x | x << 4) & 0x10c30c30c30c30c3ull;
  x = (x | x << 2) & 0x1249249249249249ull;
  return x;
}

struct Box {
  std::array<double, 3> lo{std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::infinity()};
  std::array<double, 3> hi{-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()};
};

}  // namespace

double far_edge_fraction(const std::vector<std::uint32_t>& triangles, std::size_t n_vertices,
                         std::uint32_t window) {
  const std::size_t nf = triangles.size() / 3;
  if (nf == 0 || n_vertices <= window) return 0.0;
  const std::size_t far = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, nf, 1 << 16), std::size_t(0),
      [&](const auto& range, std::size_t n) {
        for (std::size_t f = range.begin(); f != range.end(); ++f)
          for (int k = 0; k < 3; ++k) {
            const std::uint32_t a = triangles[3 * f + k], b = triangles[3 * f + (k + 1) % 3];
            n += (a > b ? a - b : b - a) > window;
          }
        return n;
      },
      std::plus<>());
  return double(far) / double(3 * nf);
}

bool needs_reorder(const TriMesh& mesh) {
  return far_edge_fraction(mesh.triangles, mesh.n_vertices()) > kReorderFarFraction;
}

MeshOrder locality_order(const TriMesh& mesh) {
  const std::size_t nv = mesh.n_vertices(), nf = mesh.n_faces();
  const std::vector<double>& p = mesh.positions;
  // min/max are exact, so the box does not depend on the order of the reduction.
  const Box box = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, nv, 1 << 14), Box{},
      [&](const auto& range, Box b) {
        for (std::size_t v = range.begin(); v != range.end(); ++v)
          for (int k = 0; k < 3; ++k) {
            b.lo[k] = std::min(b.lo[k], p[3 * v + k]);
            b.hi[k] = std::max(b.hi[k], p[3 * v + k]);
          }
        return b;
      },
      [](Box a, const Box& b) {
        for (int k = 0; k < 3; ++k) a.lo[k] = std::min(a.lo[k], b.lo[k]), a.hi[k] = std::max(a.hi[k], b.hi[k]);
        return a;
      });
  // One scale for all axes (a cube), so that cells are cubes and neighbours in space stay
  // neighbours along the curve whatever the part's proportions.
  double extent = 0.0;
  for (int k = 0; k < 3; ++k) extent = std::max(extent, box.hi[k] - box.lo[k]);
  const double scale = extent > 0.0 ? double((1u << 21) - 1) / extent : 0.0;

  MeshOrder order;
  std::vector<std::pair<std::uint64_t, std::uint32_t>> keys(nv);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1 << 14), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      std::uint64_t code = 0;
      for (int k = 0; k < 3; ++k) {
        const double q = std::floor((p[3 * v + k] - box.lo[k]) * scale);
        code |= spread_bits(std::uint64_t(std::clamp(q, 0.0, double((1u << 21) - 1)))) << k;
      }
      keys[v] = {code, static_cast<std::uint32_t>(v)};
    }
  });
  // A strict total order (code, position, input index): parallel_sort is not stable, but with no
  // two keys equal its result is unique. Positions break code ties before the index does, so a
  // shuffled input sorts the same way unless two vertices share a position.
  tbb::parallel_sort(keys.begin(), keys.end(), [&](const auto& a, const auto& b) {
    if (a.first != b.first) return a.first < b.first;
    for (int k = 0; k < 3; ++k) {
      const double pa = p[3 * std::size_t(a.second) + k], pb = p[3 * std::size_t(b.second) + k];
      if (pa != pb) return pa < pb;
    }
    return a.second < b.second;
  });
  order.vertex_old.resize(nv);
  order.vertex_new.resize(nv);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1 << 14), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      order.vertex_old[i] = keys[i].second;
      order.vertex_new[keys[i].second] = static_cast<std::uint32_t>(i);
    }
  });
  detail::release(keys);

  // Faces by their corners' new indices, rotated so that the smallest comes first (the face's
  // cyclic order is kept, so two orientations of one triangle differ): bucketed by that smallest
  // corner, whose faces are among its own vertex_faces, then sorted inside the bucket. Each
  // bucket is filled by its vertex alone, so the result does not depend on scheduling.
  // build_mesh() leaves no two faces on the same vertex set, so (second, third corner) orders a
  // bucket; the input index only guards against a mesh built some other way.
  auto rotated = [&](std::uint32_t f) {
    const std::uint32_t* t = &mesh.triangles[3 * std::size_t(f)];
    const std::uint32_t c0 = order.vertex_new[t[0]], c1 = order.vertex_new[t[1]], c2 = order.vertex_new[t[2]];
    if (c0 < c1 && c0 < c2) return std::array<std::uint32_t, 3>{c0, c1, c2};
    if (c1 < c2) return std::array<std::uint32_t, 3>{c1, c2, c0};
    return std::array<std::uint32_t, 3>{c2, c0, c1};
  };
  std::vector<std::uint32_t> smallest(nf);  // each face's smallest new corner, looked up once
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 1 << 14), [&](const auto& range) {
    for (std::size_t f = range.begin(); f != range.end(); ++f)
      smallest[f] = std::min({order.vertex_new[mesh.triangles[3 * f]], order.vertex_new[mesh.triangles[3 * f + 1]],
                              order.vertex_new[mesh.triangles[3 * f + 2]]});
  });
  std::vector<std::uint32_t> bucket(nv + 1, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1 << 12), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      std::uint32_t n = 0;
      for (std::uint32_t f : mesh.faces_of(order.vertex_old[v])) n += smallest[f] == v;
      bucket[v + 1] = n;
    }
  });
  std::partial_sum(bucket.begin(), bucket.end(), bucket.begin());
  order.face_old.resize(nf);
  order.face_new.resize(nf);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1 << 12), [&](const auto& range) {
    // (second corner, third corner, input face), packed in 64 + 32 bits for a cheap compare.
    std::vector<std::pair<std::uint64_t, std::uint32_t>> local;
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      local.clear();
      for (std::uint32_t f : mesh.faces_of(order.vertex_old[v])) {
        if (smallest[f] != v) continue;
        const auto c = rotated(f);
        local.push_back({std::uint64_t(c[1]) << 32 | c[2], f});
      }
      std::sort(local.begin(), local.end());
      for (std::size_t i = 0; i < local.size(); ++i) {
        order.face_old[bucket[v] + i] = local[i].second;
        order.face_new[local[i].second] = static_cast<std::uint32_t>(bucket[v] + i);
      }
    }
  });
  return order;
}

TriMesh reordered_mesh(const TriMesh& mesh, const MeshOrder& order) {
  const std::size_t nv = mesh.n_vertices(), nf = mesh.n_faces();
  if (order.vertex_old.size() != nv || order.face_old.size() != nf)
    throw std::logic_error("reordered_mesh: order does not fit the mesh");
  TriMesh out;
  out.report = mesh.report;
  detail::resize_huge(out.positions, 3 * nv);
  detail::resize_huge(out.triangles, 3 * nf);
  out.is_boundary.resize(nv);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1 << 14), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      const std::size_t o = order.vertex_old[v];
      for (int k = 0; k < 3; ++k) out.positions[3 * v + k] = mesh.positions[3 * o + k];
      out.is_boundary[v] = mesh.is_boundary[o];
    }
  });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 1 << 14), [&](const auto& range) {
    for (std::size_t f = range.begin(); f != range.end(); ++f) {
      const std::size_t o = order.face_old[f];
      for (int k = 0; k < 3; ++k) out.triangles[3 * f + k] = order.vertex_new[mesh.triangles[3 * o + k]];
    }
  });

  // vertex -> faces by a counting sort over the new triangles, as build_mesh() builds it (faces
  // in increasing index per vertex). The new triangles are local, so this serial pass is cheap;
  // mapping the old lists would gather through face_new at random.
  detail::assign_huge(out.vf_offsets, nv + 1, 0u);
  for (std::uint32_t v : out.triangles) ++out.vf_offsets[v + 1];
  std::partial_sum(out.vf_offsets.begin(), out.vf_offsets.end(), out.vf_offsets.begin());
  detail::resize_huge(out.vertex_faces, out.triangles.size());
  {
    std::vector<std::uint32_t> cursor(out.vf_offsets.begin(), out.vf_offsets.end() - 1);
    for (std::size_t f = 0; f < nf; ++f)
      for (int i = 0; i < 3; ++i) out.vertex_faces[cursor[out.triangles[3 * f + i]]++] = static_cast<std::uint32_t>(f);
  }
  // vertex -> vertices: a vertex keeps its number of neighbours; each 1-ring is collected from
  // its new faces and sorted by new index, as build_mesh() leaves it.
  std::vector<std::uint32_t> degree(nv);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1 << 14), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      const std::size_t o = order.vertex_old[v];
      degree[v] = mesh.vv_offsets[o + 1] - mesh.vv_offsets[o];
    }
  });
  detail::resize_huge(out.vv_offsets, nv + 1);
  out.vv_offsets[0] = 0;
  for (std::size_t v = 0; v < nv; ++v) out.vv_offsets[v + 1] = out.vv_offsets[v] + degree[v];
  detail::resize_huge(out.vertex_vertices, mesh.vertex_vertices.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1 << 12), [&](const auto& range) {
    std::vector<std::uint32_t> local;
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      local.clear();
      for (std::uint32_t f : out.faces_of(v))
        for (int i = 0; i < 3; ++i)
          if (out.triangles[3 * std::size_t(f) + i] != v) local.push_back(out.triangles[3 * std::size_t(f) + i]);
      std::sort(local.begin(), local.end());
      local.erase(std::unique(local.begin(), local.end()), local.end());
      if (local.size() != degree[v]) throw std::logic_error("reordered_mesh: adjacency does not fit the mesh");
      std::copy(local.begin(), local.end(), out.vertex_vertices.begin() + out.vv_offsets[v]);
    }
  });

  // ē as build_mesh() sums it: per vertex over its edges to higher indices, then over the
  // vertices in index order (the new order, so that the value is the reordered mesh's own).
  std::vector<double> edge_length_sum(nv, 0.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1 << 12), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      const Eigen::Vector3d pv = out.position(v);
      for (std::uint32_t u : out.neighbours_of(v))
        if (u > v) edge_length_sum[v] += (out.position(u) - pv).norm();
    }
  });
  double total_length = 0.0;
  std::size_t n_edges = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    total_length += edge_length_sum[v];
    for (std::uint32_t u : out.neighbours_of(v)) n_edges += u > v;
  }
  out.mean_edge_length = n_edges ? total_length / double(n_edges) : 0.0;

  // Components keep their vertex sets; labels follow the first vertex in new order.
  constexpr std::uint32_t kNone = std::numeric_limits<std::uint32_t>::max();
  out.component.assign(nv, kNone);
  std::vector<std::uint32_t> relabel(mesh.report.n_components, kNone);
  std::uint32_t next = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    const std::uint32_t c = mesh.component[order.vertex_old[v]];
    if (c == kNone) continue;
    if (relabel[c] == kNone) relabel[c] = next++;
    out.component[v] = relabel[c];
  }
  return out;
}

namespace {

// In place through a scratch copy that the caller reuses: a fresh output array per field would
// be a fresh mapping whose first touch costs more than the gather itself (docs/performance.md,
// "First touch of memory"); the scratch is touched once and the fields' own pages are reused.
template <class T>
void restore_through(std::vector<T>& values, std::vector<T>& scratch, const MeshOrder& order, std::size_t stride) {
  const std::size_t nv = order.vertex_new.size();
  if (values.empty()) return;
  if (values.size() != stride * nv) throw std::logic_error("restore_vertex_order: size does not fit the mesh");
  scratch.assign(values.begin(), values.end());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1 << 14), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      const std::size_t n = order.vertex_new[v];
      for (std::size_t k = 0; k < stride; ++k) values[stride * v + k] = scratch[stride * n + k];
    }
  });
}

}  // namespace

template <class T>
void restore_vertex_order(std::vector<T>& values, const MeshOrder& order, std::size_t stride) {
  std::vector<T> scratch;
  restore_through(values, scratch, order, stride);
}

template void restore_vertex_order(std::vector<double>&, const MeshOrder&, std::size_t);
template void restore_vertex_order(std::vector<std::uint8_t>&, const MeshOrder&, std::size_t);
template void restore_vertex_order(std::vector<std::int8_t>&, const MeshOrder&, std::size_t);
template void restore_vertex_order(std::vector<Saliency>&, const MeshOrder&, std::size_t);

void restore_face_order(SegmentationResult& seg, const MeshOrder& order) {
  const std::size_t nf = order.face_new.size();
  if (seg.face_region.empty()) return;
  if (seg.face_region.size() != nf) throw std::logic_error("restore_face_order: size does not fit the mesh");
  const std::vector<std::int32_t> in(std::move(seg.face_region));
  const std::size_t nr = seg.regions.size();
  // New ids in order of each region's first face in input order.
  std::vector<std::int32_t> relabel(nr, -1);
  std::int32_t next = 0;
  seg.face_region.resize(nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const std::int32_t r = in[order.face_new[f]];
    if (r >= 0 && std::size_t(r) < nr && relabel[r] < 0) relabel[r] = next++;
    seg.face_region[f] = r >= 0 && std::size_t(r) < nr ? relabel[r] : r;
  }
  for (std::size_t r = 0; r < nr; ++r)  // regions without a face (none expected) go last
    if (relabel[r] < 0) relabel[r] = next++;
  auto map = [&](int r) { return r >= 0 && std::size_t(r) < nr ? int(relabel[r]) : r; };
  std::vector<Region> regions(nr);
  for (std::size_t r = 0; r < nr; ++r) {
    Region g = std::move(seg.regions[r]);
    g.id = map(g.id);
    for (RegionNeighbour& n : g.neighbours) n.region = map(n.region);
    std::sort(g.neighbours.begin(), g.neighbours.end(),
              [](const RegionNeighbour& a, const RegionNeighbour& b) { return a.region < b.region; });
    // between holds (smaller id, larger id), as segment_regions() makes it.
    auto sides = [&](std::array<int, 2>& b) {
      b = {map(b[0]), map(b[1])};
      if (b[0] > b[1]) std::swap(b[0], b[1]);
    };
    if (g.fillet) sides(g.fillet->between);
    if (g.chamfer) sides(g.chamfer->between);
    regions[std::size_t(relabel[r])] = std::move(g);
  }
  seg.regions = std::move(regions);
}

void restore_input_order(ExtractResult& r, const MeshOrder& order) {
  std::vector<double> d;
  for (std::vector<double>* a : {&r.frames.sigma, &r.frames.e1, &r.frames.e2, &r.frames.e3, &r.curvature.d1,
                                 &r.curvature.d2, &r.line_curvature.d1, &r.line_curvature.d2,
                                 &r.detection.line_direction})
    restore_through(*a, d, order, 3);
  for (Curvatures* c : {&r.curvature, &r.line_curvature}) {
    restore_through(c->k1, d, order, 1);
    restore_through(c->k2, d, order, 1);
  }
  detail::release(d);
  std::vector<std::uint8_t> b;
  for (Curvatures* c : {&r.curvature, &r.line_curvature}) {  // empty arrays are skipped
    restore_through(c->degenerate, b, order, 1);
    restore_through(c->near_sharp, b, order, 1);
  }
  restore_through(r.detection.feature, b, order, 1);
  std::vector<Saliency> sal;
  restore_through(r.saliency, sal, order, 1);
  std::vector<std::int8_t> c;
  restore_through(r.detection.convexity, c, order, 1);
  restore_face_order(r.segmentation, order);
}

}  // namespace fl
