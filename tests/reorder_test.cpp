// The locality order (reorder.h): a permutation with its inverse, a rebuilt mesh equal to
// build_mesh() of the permuted arrays, no dependence on the input's numbering or on the thread
// count, and extract() results that come back in the input's order: a shuffled input gives
// exactly the shuffled result.
#include "featurelines/reorder.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cstdlib>
#include <numeric>
#include <random>

#include "featurelines/pipeline.h"
#include "test_util.h"

namespace {

using fl::GeneratedMesh;
using fl::MeshOrder;
using fl::TriMesh;

// The same mesh with its vertices renumbered by a random permutation (and, if asked, its faces
// listed in a random order); each face keeps its corners' cyclic order.
struct Shuffled {
  GeneratedMesh g;
  std::vector<std::uint32_t> vertex_new;  // original vertex -> shuffled index
  std::vector<std::uint32_t> face_new;    // original face -> shuffled index
};

Shuffled shuffle(const GeneratedMesh& in, std::uint64_t seed, bool faces_too) {
  Shuffled s;
  const std::size_t nv = in.n_vertices(), nf = in.n_faces();
  std::mt19937_64 rng(seed);
  s.vertex_new.resize(nv);
  std::iota(s.vertex_new.begin(), s.vertex_new.end(), 0u);
  std::shuffle(s.vertex_new.begin(), s.vertex_new.end(), rng);
  s.face_new.resize(nf);
  std::iota(s.face_new.begin(), s.face_new.end(), 0u);
  if (faces_too) std::shuffle(s.face_new.begin(), s.face_new.end(), rng);
  s.g = in;
  for (std::size_t v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k) s.g.positions[3 * s.vertex_new[v] + k] = in.positions[3 * v + k];
  for (std::size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) s.g.triangles[3 * s.face_new[f] + k] = s.vertex_new[in.triangles[3 * f + k]];
  return s;
}

GeneratedMesh part(const char* name, double noise, double resolution = 16.0) {
  return fl::test::noisy_part(name, noise, 3, resolution);
}

void expect_permutation(const std::vector<std::uint32_t>& to_old, const std::vector<std::uint32_t>& to_new) {
  ASSERT_EQ(to_old.size(), to_new.size());
  std::vector<std::uint8_t> seen(to_old.size(), 0);
  for (std::size_t i = 0; i < to_old.size(); ++i) {
    ASSERT_LT(to_old[i], to_old.size());
    EXPECT_FALSE(seen[to_old[i]]) << "index " << to_old[i] << " twice";
    seen[to_old[i]] = 1;
    EXPECT_EQ(to_new[to_old[i]], i);
  }
}

// Mean |i − j| over the edges (i, j), in units of #V: about 1/3 for a random numbering.
double mean_edge_span(const TriMesh& m) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t v = 0; v < m.n_vertices(); ++v)
    for (std::uint32_t u : m.neighbours_of(v))
      if (u > v) sum += double(u - v), ++n;
  return sum / double(n) / double(m.n_vertices());
}

TEST(Reorder, OrderIsAPermutationWithItsInverse) {
  const TriMesh mesh = fl::test::mesh_of(part("rounded-box", 0.0));
  const MeshOrder o = fl::locality_order(mesh);
  expect_permutation(o.vertex_old, o.vertex_new);
  expect_permutation(o.face_old, o.face_new);
  // Round trip of a per-vertex array with 3 values per vertex: to the new order by hand, back
  // with restore_vertex_order().
  std::vector<double> original(3 * mesh.n_vertices());
  for (std::size_t i = 0; i < original.size(); ++i) original[i] = double(i) * 0.5;
  std::vector<double> reordered(original.size());
  for (std::size_t v = 0; v < mesh.n_vertices(); ++v)
    for (int k = 0; k < 3; ++k) reordered[3 * v + k] = original[3 * o.vertex_old[v] + k];
  EXPECT_NE(reordered, original);
  fl::restore_vertex_order(reordered, o, 3);
  EXPECT_EQ(reordered, original);
  std::vector<double> wrong(5);
  EXPECT_THROW(fl::restore_vertex_order(wrong, o, 3), std::logic_error);
}

TEST(Reorder, ReorderedMeshIsBuildMeshOfThePermutedArrays) {
  // An open mesh with two components, so boundary flags and component labels are exercised.
  GeneratedMesh a = part("cube", 0.0), b = fl::generate_plane(12, 1.0);
  const std::uint32_t base = static_cast<std::uint32_t>(a.n_vertices());
  a.positions.insert(a.positions.end(), b.positions.begin(), b.positions.end());
  for (std::uint32_t i : b.triangles) a.triangles.push_back(i + base);
  const Shuffled s = shuffle(a, 5, true);
  const TriMesh mesh = fl::test::mesh_of(s.g);
  ASSERT_EQ(mesh.report.n_components, 2u);
  const MeshOrder o = fl::locality_order(mesh);
  const TriMesh r = fl::reordered_mesh(mesh, o);
  std::vector<double> pos(mesh.positions.size());
  std::vector<std::uint32_t> tri(mesh.triangles.size());
  for (std::size_t v = 0; v < mesh.n_vertices(); ++v)
    for (int k = 0; k < 3; ++k) pos[3 * v + k] = mesh.positions[3 * o.vertex_old[v] + k];
  for (std::size_t f = 0; f < mesh.n_faces(); ++f)
    for (int k = 0; k < 3; ++k) tri[3 * f + k] = o.vertex_new[mesh.triangles[3 * o.face_old[f] + k]];
  const TriMesh expected = fl::build_mesh(pos, tri);
  EXPECT_EQ(r.positions, expected.positions);
  EXPECT_EQ(r.triangles, expected.triangles);
  EXPECT_EQ(r.vf_offsets, expected.vf_offsets);
  EXPECT_EQ(r.vertex_faces, expected.vertex_faces);
  EXPECT_EQ(r.vv_offsets, expected.vv_offsets);
  EXPECT_EQ(r.vertex_vertices, expected.vertex_vertices);
  EXPECT_EQ(r.is_boundary, expected.is_boundary);
  EXPECT_EQ(r.component, expected.component);
  EXPECT_EQ(r.mean_edge_length, expected.mean_edge_length);  // same sum in the same order
  EXPECT_EQ(r.report.n_boundary_edges, expected.report.n_boundary_edges);
  EXPECT_GT(r.report.n_boundary_edges, 0u);
}

TEST(Reorder, OrderIgnoresTheInputNumberingAndGivesLocality) {
  const GeneratedMesh g = part("revolved", 0.1);
  const TriMesh plain = fl::test::mesh_of(g);
  const TriMesh shuffled = fl::test::mesh_of(shuffle(g, 11, true).g);
  const TriMesh a = fl::reordered_mesh(plain, fl::locality_order(plain));
  const TriMesh b = fl::reordered_mesh(shuffled, fl::locality_order(shuffled));
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.mean_edge_length, b.mean_edge_length);
  // A random numbering puts a vertex's neighbours a third of the index range away on average;
  // the Z-order keeps them within a few percent of it (measured 0.004 at 12K faces).
  EXPECT_GT(mean_edge_span(shuffled), 0.25);
  EXPECT_LT(mean_edge_span(b), 0.03);
}

// Entry v of a (input numbering) must equal entry map[v] of b (the shuffled numbering).
template <class T>
void expect_permuted(const std::vector<T>& a, const std::vector<T>& b, const std::vector<std::uint32_t>& map,
                     std::size_t stride, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  ASSERT_EQ(a.size(), stride * map.size()) << what;
  std::size_t bad = 0;
  for (std::size_t v = 0; v < map.size(); ++v)
    for (std::size_t k = 0; k < stride; ++k) bad += !(a[stride * v + k] == b[stride * map[v] + k]);
  EXPECT_EQ(bad, 0u) << what;
}

void expect_same_lines(const fl::ExtractResult& a, const fl::ExtractResult& b) {
  ASSERT_EQ(a.tracing.lines.size(), b.tracing.lines.size());
  for (std::size_t i = 0; i < a.tracing.lines.size(); ++i) {
    const fl::FeatureLine &la = a.tracing.lines[i], &lb = b.tracing.lines[i];
    EXPECT_EQ(la.id, lb.id);
    EXPECT_EQ(la.c0, lb.c0);
    EXPECT_EQ(la.kind, lb.kind);
    EXPECT_EQ(la.closed, lb.closed);
    EXPECT_EQ(la.points, lb.points) << "line " << i;
  }
}

void expect_permuted_result(const fl::ExtractResult& a, const fl::ExtractResult& b, const Shuffled& s) {
  const auto& m = s.vertex_new;
  expect_permuted(a.frames.e1, b.frames.e1, m, 3, "e1");
  expect_permuted(a.frames.e2, b.frames.e2, m, 3, "e2");
  expect_permuted(a.frames.e3, b.frames.e3, m, 3, "e3");
  expect_permuted(a.frames.sigma, b.frames.sigma, m, 3, "sigma");
  expect_permuted(a.saliency, b.saliency, m, 1, "saliency");
  expect_permuted(a.curvature.k1, b.curvature.k1, m, 1, "k1");
  expect_permuted(a.curvature.k2, b.curvature.k2, m, 1, "k2");
  expect_permuted(a.curvature.d1, b.curvature.d1, m, 3, "d1");
  expect_permuted(a.curvature.near_sharp, b.curvature.near_sharp, m, 1, "near_sharp");
  expect_permuted(a.detection.feature, b.detection.feature, m, 1, "feature");
  expect_permuted(a.detection.convexity, b.detection.convexity, m, 1, "convexity");
  expect_permuted(a.detection.line_direction, b.detection.line_direction, m, 3, "line_direction");
  EXPECT_EQ(a.detection.n_points, b.detection.n_points);
  expect_same_lines(a, b);
}

TEST(Reorder, ShuffledVerticesGiveThePermutedResultCadAndNoisy) {
  for (const bool noisy : {false, true}) {
    SCOPED_TRACE(noisy ? "noisy" : "cad");
    const GeneratedMesh g = part("rounded-box", noisy ? 0.1 : 0.0);
    const Shuffled s = shuffle(g, 7, false);
    fl::ExtractParams p = noisy ? fl::ExtractParams::noisy() : fl::ExtractParams{};
    p.reorder = fl::ExtractParams::Reorder::on;  // these small meshes need no reorder on their own
    const TriMesh ma = fl::test::mesh_of(g), mb = fl::test::mesh_of(s.g);
    const fl::ExtractResult a = fl::extract(ma, p), b = fl::extract(mb, p);
    ASSERT_GT(a.tracing.lines.size(), 4u);
    expect_permuted_result(a, b, s);
  }
}

TEST(Reorder, ShuffledFacesGiveTheSameRegionsRenumberedByFirstFace) {
  const GeneratedMesh g = part("cube", 0.0);
  fl::ExtractParams p;
  p.segment = true;
  p.reorder = fl::ExtractParams::Reorder::on;
  const TriMesh ma = fl::test::mesh_of(g);
  const fl::ExtractResult a = fl::extract(ma, p);
  {
    // Vertices shuffled, faces in the same order: the same regions with the same ids.
    const Shuffled v = shuffle(g, 8, false);
    const TriMesh mv = fl::test::mesh_of(v.g);
    const fl::ExtractResult b = fl::extract(mv, p);
    expect_permuted_result(a, b, v);
    EXPECT_EQ(a.segmentation.face_region, b.segmentation.face_region);
    ASSERT_EQ(a.segmentation.regions.size(), b.segmentation.regions.size());
    for (std::size_t r = 0; r < a.segmentation.regions.size(); ++r) {
      EXPECT_EQ(a.segmentation.regions[r].id, int(r));
      EXPECT_EQ(b.segmentation.regions[r].id, int(r));
      EXPECT_EQ(a.segmentation.regions[r].n_faces, b.segmentation.regions[r].n_faces);
      EXPECT_EQ(a.segmentation.regions[r].area, b.segmentation.regions[r].area);
    }
  }
  // Faces shuffled too: the same regions, numbered by first face in each input's order.
  const Shuffled s = shuffle(g, 9, true);
  const TriMesh mb = fl::test::mesh_of(s.g);
  const fl::ExtractResult b = fl::extract(mb, p);
  expect_permuted_result(a, b, s);
  const auto& fa = a.segmentation.face_region;
  const auto& fb = b.segmentation.face_region;
  ASSERT_EQ(fa.size(), fb.size());
  ASSERT_EQ(a.segmentation.regions.size(), 6u);  // the cube's six planes
  // The same partition (a bijection of ids), and in both results ids ordered by first face.
  std::vector<int> to_b(6, -1);
  for (std::size_t f = 0; f < fa.size(); ++f) {
    const int ra = fa[f], rb = fb[s.face_new[f]];
    if (to_b[ra] < 0) to_b[ra] = rb;
    EXPECT_EQ(to_b[ra], rb);
  }
  for (const auto* fr : {&fa, &fb}) {
    int next = 0;
    for (std::int32_t r : *fr) {
      EXPECT_LE(r, next);
      if (r == next) ++next;
    }
  }
  for (std::size_t r = 0; r < 6; ++r) {
    const fl::Region &ra = a.segmentation.regions[r], &rb = b.segmentation.regions[std::size_t(to_b[r])];
    EXPECT_EQ(ra.n_faces, rb.n_faces);
    std::vector<int> na, nb;  // neighbour ids of a's region in b's numbering, and b's own
    for (const auto& n : ra.neighbours) na.push_back(to_b[std::size_t(n.region)]);
    for (const auto& n : rb.neighbours) nb.push_back(n.region);
    std::sort(na.begin(), na.end());
    EXPECT_EQ(na, nb);  // restore_face_order() re-sorts by the new ids
  }
}

TEST(Reorder, OneAndTwoThreadsGiveTheSameOrderAndResult) {
  // Large enough for TBB to split every loop and sort (> 2^14 vertices).
  const GeneratedMesh g = shuffle(part("revolved", 0.1, 48.0), 13, true).g;
  const TriMesh mesh = fl::test::mesh_of(g);
  ASSERT_GT(mesh.n_vertices(), 40000u);
  fl::ExtractParams p = fl::ExtractParams::noisy();
  p.reorder = fl::ExtractParams::Reorder::on;
  MeshOrder o1, o2;
  fl::ExtractResult r1, r2;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    o1 = fl::locality_order(mesh);
    r1 = fl::extract(mesh, p);
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    o2 = fl::locality_order(mesh);
    r2 = fl::extract(mesh, p);
  }
  EXPECT_EQ(o1.vertex_old, o2.vertex_old);
  EXPECT_EQ(o1.face_old, o2.face_old);
  EXPECT_EQ(r1.frames.e1, r2.frames.e1);
  EXPECT_EQ(r1.curvature.k1, r2.curvature.k1);
  EXPECT_EQ(r1.detection.feature, r2.detection.feature);
  expect_same_lines(r1, r2);
}

TEST(Reorder, ExtractRecordsTheReorderStagesAndCanBeTurnedOff) {
  const TriMesh mesh = fl::test::mesh_of(part("cube", 0.0));
  fl::ExtractParams p;
  p.reorder = fl::ExtractParams::Reorder::on;
  const fl::ExtractResult on = fl::extract(mesh, p);
  ASSERT_GE(on.timings_ms.size(), 3u);
  // The outlier test runs first, on the input as numbered; then the reorder.
  EXPECT_EQ(on.timings_ms[0].first, "outliers");
  EXPECT_EQ(on.timings_ms[1].first, "reorder");
  EXPECT_EQ(on.timings_ms.back().first, "restore_order");
  for (const auto mode : {fl::ExtractParams::Reorder::off, fl::ExtractParams::Reorder::automatic}) {
    p.reorder = mode;  // automatic: 12K faces fit in one window, nothing to reorder
    const fl::ExtractResult off = fl::extract(mesh, p);
    for (const auto& [name, ms] : off.timings_ms) EXPECT_NE(name, "reorder");
    // The cube's 12 sharp edges either way (the runs differ only by rounding and tie order).
    std::size_t c0_on = 0, c0_off = 0;
    for (const auto& l : on.tracing.lines) c0_on += l.c0;
    for (const auto& l : off.tracing.lines) c0_off += l.c0;
    EXPECT_EQ(c0_on, c0_off);
    EXPECT_EQ(on.n_corner, off.n_corner);
  }
}

TEST(Reorder, FarEdgesTellAScrambledOrderFromALocalOne) {
  const GeneratedMesh g = part("revolved", 0.0, 32.0);
  const TriMesh plain = fl::test::mesh_of(g);
  const TriMesh shuffled = fl::test::mesh_of(shuffle(g, 21, true).g);
  const TriMesh ordered = fl::reordered_mesh(shuffled, fl::locality_order(shuffled));
  const std::size_t nv = plain.n_vertices();
  const auto window = static_cast<std::uint32_t>(nv / 64);
  // A random numbering: an edge's ends are within nv/64 of each other with probability ≈ 2/64.
  EXPECT_GT(fl::far_edge_fraction(shuffled.triangles, nv, window), 0.9);
  EXPECT_LT(fl::far_edge_fraction(ordered.triangles, nv, window), 0.1);
  // Exact counts on a hand-made case: one face (0, 1, 10) with window 5: edges 1–10 and 10–0
  // are far.
  EXPECT_DOUBLE_EQ(fl::far_edge_fraction({0, 1, 10}, 11, 5), 2.0 / 3.0);
  EXPECT_EQ(fl::far_edge_fraction({0, 1, 10}, 11, 20), 0.0);  // fewer vertices than the window
  // The default window is larger than these meshes: automatic leaves them alone.
  EXPECT_FALSE(fl::needs_reorder(shuffled));
}

}  // namespace
