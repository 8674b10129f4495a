#include "featurelines/tracing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "featurelines/dihedral.h"
#include "featurelines/evaluate.h"
#include "featurelines/pipeline.h"
#include "featurelines/tensor_smoothing.h"
#include "test_util.h"

namespace fl {
namespace {

// A right-angled triangular prism, 3 long: finely triangulated caps (n × n grid on each
// cap triangle) and sides made of long triangles spanning the whole length, as CAD exporters
// write them. The three long edges are 45° / 90° sharp and, because the caps' many short edges
// make the mean edge length small, each is several ē long: one mesh edge beyond the link reach.
GeneratedMesh long_prism(int n, double length) {
  GeneratedMesh g;
  auto add = [&](double x, double y, double z) {
    g.positions.insert(g.positions.end(), {x, y, z});
    return static_cast<std::uint32_t>(g.positions.size() / 3 - 1);
  };
  std::vector<std::vector<std::uint32_t>> cap(2);
  // Grid vertices (i, j) with i + j <= n, per cap; index map for each.
  std::vector<std::vector<int>> index(2, std::vector<int>((n + 1) * (n + 1), -1));
  for (int c = 0; c < 2; ++c)
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j)
        index[c][i * (n + 1) + j] = static_cast<int>(add(double(i) / n, double(j) / n, c * length));
  auto id = [&](int c, int i, int j) { return static_cast<std::uint32_t>(index[c][i * (n + 1) + j]); };
  for (int c = 0; c < 2; ++c)
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        // Outward: the z = 0 cap faces -z, the other +z.
        std::array<std::uint32_t, 3> a{id(c, i, j), id(c, i + 1, j), id(c, i, j + 1)};
        if (c == 0) std::swap(a[1], a[2]);
        g.triangles.insert(g.triangles.end(), a.begin(), a.end());
        if (i + j + 1 < n) {
          std::array<std::uint32_t, 3> b{id(c, i + 1, j), id(c, i + 1, j + 1), id(c, i, j + 1)};
          if (c == 0) std::swap(b[1], b[2]);
          g.triangles.insert(g.triangles.end(), b.begin(), b.end());
        }
      }
  // The boundary loop of a cap, counter-clockwise seen from +z: (0,0) → (n,0) → (0,n) → (0,0).
  std::vector<std::pair<int, int>> loop;
  for (int i = 0; i < n; ++i) loop.push_back({i, 0});
  for (int k = 0; k < n; ++k) loop.push_back({n - k, k});
  for (int j = n; j > 0; --j) loop.push_back({0, j});
  for (std::size_t k = 0; k < loop.size(); ++k) {
    const auto [i0, j0] = loop[k];
    const auto [i1, j1] = loop[(k + 1) % loop.size()];
    const std::uint32_t a = id(0, i0, j0), b = id(0, i1, j1), c = id(1, i0, j0), d = id(1, i1, j1);
    g.triangles.insert(g.triangles.end(), {a, b, d, a, d, c});
  }
  return g;
}

TEST(Tracing, LongSharpMeshEdgesAreLinkedAlongTheEdge) {
  const TriMesh m = test::mesh_of(long_prism(12, 3.0));
  ASSERT_EQ(m.report.n_boundary_edges, 0u);
  ASSERT_GT(3.0, 3.5 * m.mean_edge_length);  // the premise: each long edge is beyond the reach
  const std::vector<FeatureLine> baseline = dihedral_lines(m, {45.0});
  auto c0_coverage = [&](double link_angle) {
    ExtractParams p;
    p.tracing.sharp_edge_link_angle_deg = link_angle;  // used as given (φ = 45° here)
    const ExtractResult r = extract(m, p);
    std::vector<FeatureLine> c0;
    for (const FeatureLine& l : r.tracing.lines)
      if (l.c0) c0.push_back(l);
    return evaluate_lines(baseline, c0, m.mean_edge_length).recall;
  };
  EXPECT_GE(c0_coverage(45.0), 0.99);
  EXPECT_LT(c0_coverage(0.0), 0.9);  // without the edge links the long edges are missing
}

TEST(Tracing, CubeGivesTwelveStraightSharpLinesBetweenCorners) {
  for (bool inside_out : {false, true}) {
    GeneratedMesh g = generate_cube(2.0, 10);
    if (inside_out) flip_orientation(g);
    const ExtractResult r = extract(test::mesh_of(g));
    ASSERT_EQ(r.tracing.lines.size(), 12u);
    for (const FeatureLine& l : r.tracing.lines) {
      EXPECT_TRUE(l.c0);
      EXPECT_EQ(l.kind, inside_out ? LineKind::concave : LineKind::convex);
      EXPECT_FALSE(l.closed);
      EXPECT_NEAR(polyline_length(l), 2.0, 1e-9);  // corner to corner, on the mesh edges
      for (const auto& p : l.points) {
        int extreme = 0;
        for (int k = 0; k < 3; ++k) extreme += std::abs(std::abs(p[k]) - 1.0) < 1e-9;
        EXPECT_GE(extreme, 2);  // every point is on a cube edge: no zig-zag
      }
    }
  }
}

TEST(Tracing, GeneratedPartsAreRecoveredOnAlignedTessellations) {
  // The accuracy targets of docs/accuracy.md, on parts whose curves are known exactly.
  for (const char* name : {"cube", "rounded-box", "inflection"}) {
    const GeneratedMesh g = generate_part(name, {});
    const TriMesh m = test::mesh_of(g);
    const ExtractResult r = extract(m);
    const EvaluationResult e = evaluate_lines(g.truth, r.tracing.lines, m.mean_edge_length);
    EXPECT_GE(e.recall, 0.98) << name;
    EXPECT_GE(e.precision, 0.98) << name;
    EXPECT_GE(e.kind_accuracy, 0.94) << name;
  }
}

TEST(Tracing, RoundedBoxGivesClosedLoopsOnIrregularMeshes) {
  PartParams p;
  p.tess = Tessellation::irregular;
  const GeneratedMesh g = generate_part("rounded-box", p);
  const TriMesh m = test::mesh_of(g);
  const ExtractResult r = extract(m);
  const EvaluationResult e = evaluate_lines(g.truth, r.tracing.lines, m.mean_edge_length);
  EXPECT_GE(e.recall, 0.95);
  EXPECT_GE(e.precision, 0.95);
  for (const FeatureLine& l : r.tracing.lines) EXPECT_FALSE(l.c0);
}

TEST(Tracing, LongMinimumLengthDropsEverySpur) {
  const TriMesh m = test::mesh_of(generate_cube(2.0, 10));
  ExtractParams p;
  p.tracing.min_length = 100.0;  // edges are 10 mean edge lengths long
  const ExtractResult r = extract(m, p);
  EXPECT_TRUE(r.tracing.lines.empty());
  EXPECT_EQ(r.tracing.n_spurs_dropped, 12u);
}

TEST(Tracing, LocalisationOnTheC1ProfilesAloneGivesTheSameLines) {
  // extract() computes the noisy path's fine curvature only on localisation_vertices() (and
  // the frames only there and on their rings): the lines must be those of the whole pass.
  const GeneratedMesh g = test::noisy_part("rounded-box", 0.1, 3);
  const TriMesh m = test::mesh_of(g);
  const ExtractParams params = ExtractParams::noisy();
  const ExtractResult r = extract(m, params);
  NormalTensorResult t = normal_tensors(m, face_geometry(m).normals);
  const RingAdjacency ring = ring_adjacency(m, params.curvature.ring);
  SmoothingParams sp = params.smoothing;
  sp.iterations = params.localisation_iterations;
  smooth_tensors(m, ring_adjacency(m, sp.ring), t.tensors, t.orientation, sp);
  const Curvatures whole = principal_curvatures(m, ring, decompose_tensors(t.tensors, r.frames.e1),
                                                r.saliency, params.curvature);
  const std::vector<std::uint32_t> at =
      localisation_vertices(m, r.frames, r.line_curvature.k1.empty() ? r.curvature : r.line_curvature, r.detection, params.tracing);
  ASSERT_GT(r.detection.n_gap, 0u);
  ASSERT_FALSE(at.empty());
  std::vector<std::uint32_t> with_rings(at);
  for (std::uint32_t v : at)
    for (std::uint32_t u : ring.of(v)) with_rings.push_back(u);
  std::sort(with_rings.begin(), with_rings.end());
  with_rings.erase(std::unique(with_rings.begin(), with_rings.end()), with_rings.end());
  const Curvatures part = principal_curvatures(m, ring, decompose_tensors(t.tensors, r.frames.e1, with_rings),
                                               with_rings, r.saliency, params.curvature, at);
  ASSERT_EQ(part.k1.size(), at.size());
  for (std::size_t i = 0; i < at.size(); ++i) {
    EXPECT_EQ(part.k1[i], whole.k1[at[i]]);
    EXPECT_EQ(part.k2[i], whole.k2[at[i]]);
    EXPECT_EQ(part.near_sharp[i], whole.near_sharp[at[i]]);
    EXPECT_EQ(part.degenerate[i], whole.degenerate[at[i]]);
  }
  const TracingResult a =
      trace_lines(m, r.frames, r.saliency, r.line_curvature.k1.empty() ? r.curvature : r.line_curvature,
                  r.detection, params.tracing, &whole);
  ASSERT_EQ(a.lines.size(), r.tracing.lines.size());
  for (std::size_t i = 0; i < a.lines.size(); ++i) EXPECT_EQ(a.lines[i].points, r.tracing.lines[i].points);
}

TEST(Tracing, FilletBoundariesMeetTheSharpEdgesTheyRunInto) {
  // The inflection part's fillet boundaries and inflection line run into its two sharp end
  // walls. Near a crease the curvature is not measured, so the points stop about two rings
  // short; junction_reach extends a C1 line's end onto the sharp line it points at.
  for (const bool noisy : {false, true}) {
    const GeneratedMesh g = test::noisy_part("inflection", noisy ? 0.1 : 0.0, 1);
    const TriMesh m = test::mesh_of(g);
    const double ebar = m.mean_edge_length;
    auto ends_on_walls = [&](double reach, std::size_t* c1_lines) {
      ExtractParams p = noisy ? ExtractParams::noisy() : ExtractParams{};
      p.tracing.junction_reach = reach;
      const ExtractResult r = extract(m, p);
      // The end walls are the planes y = 0 and y = D; an end "meets" one within 1 ē.
      double d_max = 0;
      for (std::size_t v = 0; v < m.n_vertices(); ++v) d_max = std::max(d_max, m.position(v).y());
      std::size_t meeting = 0;
      *c1_lines = 0;
      for (const FeatureLine& l : r.tracing.lines) {
        if (l.c0 || l.closed || polyline_length(l) < 15 * ebar) continue;  // the long C1 lines
        ++*c1_lines;
        for (const Eigen::Vector3d& e : {l.points.front(), l.points.back()})
          meeting += std::min(e.y(), d_max - e.y()) < 1.0 * ebar;
      }
      return meeting;
    };
    std::size_t n_with = 0, n_without = 0;
    const std::size_t with = ends_on_walls(TracingParams{}.junction_reach, &n_with);
    const std::size_t without = ends_on_walls(0.0, &n_without);
    ASSERT_GE(n_with, 2u) << noisy;
    // Measured (seed 1): clean 6 of 6 ends on the walls, 0 without; noisy 3 of 6, 0 without.
    if (noisy) {
      EXPECT_GE(2 * with, 2 * n_with) << noisy;  // at least half the ends
    } else {
      EXPECT_EQ(with, 2 * n_with);
    }
    EXPECT_GT(with, without) << noisy;
  }
}

TEST(Tracing, RevolvedPartGivesOneClosedLoopPerCircle) {
  // Nine circles, each a closed truth curve. A representative whose cone misses its neighbour
  // leaves a gap of one or two links; a chain whose ends face each other across it is a loop.
  for (const auto& [tess, resolution] : {std::pair{Tessellation::aligned, 16.0}, std::pair{Tessellation::irregular, 24.0}}) {
    PartParams pp;
    pp.tess = tess;
    pp.resolution = resolution;
    const GeneratedMesh g = generate_part("revolved", pp);
    const ExtractResult r = extract(test::mesh_of(g));
    std::size_t closed = 0;
    for (const FeatureLine& l : r.tracing.lines) closed += l.closed;
    EXPECT_EQ(closed, g.truth.size()) << resolution;
    EXPECT_EQ(r.tracing.lines.size(), g.truth.size()) << resolution;
  }
}

TEST(Tracing, NoisyC1BandsWithHolesStayOneLine) {
  // The noisy rounded box: its C1 bands have holes a few edges long where the noise pushed the
  // estimate under a test. The noisy path links C1 representatives up to 5 ē apart (sharp ones
  // 3.5 ē): fewer, longer lines and more of the truth covered.
  const GeneratedMesh g = test::noisy_part("rounded-box", 0.1, 2);
  const TriMesh m = test::mesh_of(g);
  auto run = [&](double reach, std::size_t* n_lines) {
    ExtractParams p = ExtractParams::noisy();
    p.tracing.max_link_c1 = reach;
    const ExtractResult r = extract(m, p);
    *n_lines = r.tracing.lines.size();
    return evaluate_lines(g.truth, r.tracing.lines, g.mean_edge_length);
  };
  std::size_t n_short = 0, n_long = 0;
  const EvaluationResult short_reach = run(3.5, &n_short);
  const EvaluationResult long_reach = run(ExtractParams::noisy().tracing.max_link_c1, &n_long);
  EXPECT_EQ(ExtractParams::noisy().tracing.max_link_c1, 5.0);
  EXPECT_LT(n_long, n_short);
  EXPECT_GT(long_reach.recall, short_reach.recall);
  EXPECT_GE(long_reach.precision, 0.95);
}

TEST(Tracing, ProjectionLandsOnTheSurface) {
  const GeneratedMesh g = generate_sphere(1.0, 4);
  const TriMesh m = test::mesh_of(g);
  for (const Eigen::Vector3d& q : {Eigen::Vector3d(1.3, 0.2, 0.1), Eigen::Vector3d(-0.2, 0.5, -0.6)}) {
    std::uint32_t v = 0;
    const Eigen::Vector3d p = project_to_mesh(m, q, 0, &v);
    // On the icosphere (chord error ≤ 0.2%) and along the radial direction of q.
    EXPECT_NEAR(p.norm(), 1.0, 3e-3);
    EXPECT_GT(p.normalized().dot(q.normalized()), 0.999);
  }
}

}  // namespace
}  // namespace fl
