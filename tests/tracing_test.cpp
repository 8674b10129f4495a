#include "featurelines/tracing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "featurelines/dihedral.h"
#include "featurelines/evaluate.h"
#include "featurelines/generate.h"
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

TEST(Tracing, ASharpEdgeShorterThanTheToleranceBetweenTwoLinesIsALine) {
  // The prism made short: its three long edges become single mesh edges about 1.3 ē long,
  // each running from a corner of one cap's outline to the same corner of the other's (a hex
  // nut's vertical edges). Every point of such an edge lies within 1.5 ē of the two caps'
  // outlines, but no line runs along it: it is drawn, as a line from corner to corner.
  const double length = 0.12;
  const TriMesh m = test::mesh_of(long_prism(10, length));
  ASSERT_LT(length, 1.5 * m.mean_edge_length);  // the premise
  ASSERT_GT(length, 1.0 * m.mean_edge_length);
  const ExtractResult r = extract(m);
  int drawn = 0;
  for (const auto& corner : {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0)}) {
    const Eigen::Vector3d top = corner + Eigen::Vector3d(0, 0, length);
    for (const FeatureLine& l : r.tracing.lines) {
      if (!l.c0 || l.closed || std::abs(polyline_length(l) - length) > 1e-9) continue;
      const bool along = ((l.points.front() - corner).norm() < 1e-9 && (l.points.back() - top).norm() < 1e-9) ||
                         ((l.points.front() - top).norm() < 1e-9 && (l.points.back() - corner).norm() < 1e-9);
      drawn += along;
    }
  }
  EXPECT_EQ(drawn, 3);
}

TEST(Tracing, CubeGivesTwelveStraightSharpLinesBetweenCorners) {
  // Down to a coarse box: with 4 mesh edges a side an edge is 3.5 ē from corner to corner,
  // under min_length, and no longer line is there for it to meet (none was drawn before).
  // (With 3 a side, 8 of the 12: docs/method.md, "Edges from corner to corner".)
  for (int per_edge : {10, 4})
  for (bool inside_out : {false, true}) {
    SCOPED_TRACE(per_edge);
    GeneratedMesh g = generate_cube(2.0, per_edge);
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
  p.tracing.short_c0_length = 0.0;  // corner to corner, they would stay (the next test)
  const ExtractResult r = extract(m, p);
  EXPECT_TRUE(r.tracing.lines.empty());
  EXPECT_EQ(r.tracing.n_spurs_dropped, 12u);
  // With the default short_c0_length the twelve edges run from corner to corner, 210 ē of
  // them meeting end to end: every one stays, min_length or not.
  p.tracing.short_c0_length = 1.0;
  EXPECT_EQ(extract(m, p).tracing.lines.size(), 12u);
}

TEST(Tracing, LocalisationOnTheC1ProfilesAloneGivesTheSameLines) {
  // extract() computes the noisy path's fine curvature only on localisation_vertices() (and
  // the frames only there and on their rings): the lines must be those of the whole pass.
  const GeneratedMesh g = test::noisy_part("rounded-box", 0.1, 3);
  const TriMesh m = test::mesh_of(g);
  const ExtractParams params = ExtractParams::noisy();
  const ExtractResult r = extract(m, params);
  NormalTensorResult t = normal_tensors(m, face_geometry(m).normals);
  if (params.area_orientation) area_weighted_orientation(m, face_geometry(m), t.orientation);
  const RingAdjacency ring = ring_adjacency(m, params.curvature.ring);
  const NormalTensorResult unsmoothed = t;  // localisation_min_raw reads these too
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
  // The profile reads, vertex by vertex, the smaller |k1| of that estimate and of the unsmoothed
  // tensors' one over localisation_raw_ring (localisation_min_raw, on with --noisy).
  ASSERT_TRUE(params.localisation_min_raw);
  Curvatures localisation = whole;
  CurvatureParams raw_params = params.curvature;
  raw_params.ring = params.localisation_raw_ring;
  const Curvatures raw = principal_curvatures(m, ring_adjacency(m, raw_params.ring),
                                              decompose_tensors(unsmoothed.tensors, r.frames.e1), r.saliency,
                                              raw_params);
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    if (std::abs(raw.k1[v]) < std::abs(localisation.k1[v])) localisation.k1[v] = raw.k1[v];
    localisation.degenerate[v] |= raw.degenerate[v];
  }
  const TracingResult a =
      trace_lines(m, r.frames, r.saliency, r.line_curvature.k1.empty() ? r.curvature : r.line_curvature,
                  r.detection, params.tracing, &localisation);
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
    // Without the C1 cone of the consistency filter, which fills most of these holes (with it
    // both reaches cover the whole truth on this mesh, recall 1.000): the test is the reach's.
    p.detection.gap_filter_cone_deg = 0.0;
    const ExtractResult r = extract(m, p);
    *n_lines = r.tracing.lines.size();
    return evaluate_lines(g.truth, r.tracing.lines, g.mean_edge_length);
  };
  std::size_t n_short = 0, n_long = 0;
  const EvaluationResult short_reach = run(3.5, &n_short);
  const EvaluationResult long_reach = run(ExtractParams::noisy().tracing.max_link_c1, &n_long);
  EXPECT_EQ(ExtractParams::noisy().tracing.max_link_c1, 5.0);
  // Since session 8's C1 localisation (lines on the boundary, not ~1 ē inside) this mesh's
  // bands join at 3.5 ē too (5 lines either way); the longer reach still covers more.
  EXPECT_LE(n_long, n_short);
  EXPECT_GT(long_reach.recall, short_reach.recall);
  EXPECT_GE(long_reach.precision, 0.95);
}

TEST(Tracing, NoisyCubeEdgesComeOutAsWholeLines) {
  // The generated cube, irregular, at 0.3 ē of noise (as `generate cube --tess irregular --noise
  // 0.3 --seed S`): its crease bands are two or three points wide, and mutual nearest
  // neighbours left pieces of some edges side by side (worst edge covered 0.85 / 0.78 by its
  // best line on seeds 1 / 2 with no flags). Linked along their spanning tree, every edge's
  // best line covers at least 0.9 of it.
  for (std::uint64_t seed : {1u, 2u}) {
    const GeneratedMesh g = test::cli_part("cube", 0.3, seed);
    const TriMesh m = test::mesh_of(g);
    auto run = [&](bool tree) {
      ExtractParams p = ExtractParams::noisy();
      p.tracing.crease_tree_links = tree;
      return evaluate_lines(g.truth, extract(m, p).tracing.lines, g.mean_edge_length);
    };
    EXPECT_TRUE(ExtractParams::noisy().tracing.crease_tree_links);
    const EvaluationResult mutual = run(false), tree = run(true);
    EXPECT_GE(tree.integrity_worst, 0.9) << "seed " << seed;
    // Since the confirm keeps ramps by the input's sides (session 12, second round) seed 1's
    // bands have fewer holes and mutual links leave its edges whole too (worst 1.000, the tree
    // 0.974); seed 2 still needs the tree.
    if (seed == 2) {
      EXPECT_GT(tree.integrity_worst, mutual.integrity_worst) << "seed " << seed;
    }
    EXPECT_GE(tree.recall, 0.99) << "seed " << seed;
    EXPECT_GE(tree.precision, 0.99) << "seed " << seed;
  }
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

// ---- The steps of trace_lines() alone, on a flat grid where every answer is known exactly ----

using fl::test::flat_grid;  // a flat n × n grid of unit cells in z = 0 (test_util.h)

// Per-vertex inputs of a flat grid: normals +z, d1 = +x, d2 = +y, no feature anywhere.
struct FlatInputs {
  TensorFrames frames;
  Curvatures curvature;
  DetectionResult detection;
  std::vector<Saliency> saliency;
  explicit FlatInputs(std::size_t nv) {
    auto fill = [&](std::vector<double>& a, double x, double y, double z) {
      a.clear();
      for (std::size_t v = 0; v < nv; ++v) a.insert(a.end(), {x, y, z});
    };
    fill(frames.e1, 0, 0, 1), fill(frames.e2, 1, 0, 0), fill(frames.e3, 0, 1, 0);
    fill(curvature.d1, 1, 0, 0), fill(curvature.d2, 0, 1, 0);
    curvature.k1.assign(nv, 0.0), curvature.k2.assign(nv, 0.0);
    curvature.degenerate.assign(nv, 0), curvature.near_sharp.assign(nv, 0);
    detection.feature.assign(nv, 0), detection.convexity.assign(nv, 1);
    saliency.assign(nv, Saliency::surface);
  }
};

// A representative at (x, y) with the given direction (on a 40-grid: hint the nearest vertex).
Representative rep_at(double x, double y, Eigen::Vector3d dir, bool c0 = false, bool corner = false, int n = 40) {
  Representative r;
  r.position = {x, y, 0.0};
  r.direction = dir.normalized();
  r.vertex = static_cast<std::uint32_t>(std::lround(x) + n * std::lround(y));
  r.c0 = c0, r.corner = corner;
  r.bits = c0 ? kFeatureSharp : kFeatureGap;
  return r;
}
const Eigen::Vector3d kX(1, 0, 0), kY(0, 1, 0);

TEST(TracingSteps, GapPointsMoveToTheHalfPlateauOfTheCurvatureStep) {
  // |k1| steps from 0 (x ≤ 4) to 1 (x ≥ 5): the gap point on x = 4 moves to x = 4.5, the
  // middle of the step, along d1; without recentring it stays on its vertex.
  const int n = 12;
  const TriMesh m = flat_grid(n);
  FlatInputs in(m.n_vertices());
  for (std::size_t v = 0; v < m.n_vertices(); ++v) in.curvature.k1[v] = m.position(v).x() >= 5 ? 1.0 : 0.0;
  const std::uint32_t p = 4 + n * 6;
  in.detection.feature[p] = kFeatureGap;
  TracingParams params;
  const auto moved = locate_points(m, in.frames, in.curvature, in.curvature, in.detection, params);
  EXPECT_NEAR(moved[p].x(), 4.5, 1e-12);
  EXPECT_NEAR(moved[p].y(), 6.0, 1e-12);
  params.recentre_gap_points = false;
  EXPECT_EQ(locate_points(m, in.frames, in.curvature, in.curvature, in.detection, params)[p], m.position(p));
}

TEST(TracingSteps, AGapProfileIsOrientedByItsEndsWithOrientGapProfile) {
  // |k1| is 1 left of x = 4.5 and 0 right of it; the gap point is on column 4 (the high side),
  // and its neighbour on column 3 is marked near a crease in the localisation estimate, so the
  // walk towards the high side ends at once. The side with the larger maximum is then the
  // falling one and the old orientation finds no rising crossing (the point stays); by its
  // ends the profile rises from column 8 to column 4, crossing the half level at x = 4.5.
  const int n = 12;
  const TriMesh m = flat_grid(n);
  FlatInputs in(m.n_vertices());
  for (std::size_t v = 0; v < m.n_vertices(); ++v) in.curvature.k1[v] = m.position(v).x() < 4.5 ? 1.0 : 0.0;
  const std::uint32_t p = 4 + n * 6;
  in.detection.feature[p] = kFeatureGap;
  Curvatures fine = in.curvature;
  fine.near_sharp[p - 1] = 1;
  TracingParams params;
  EXPECT_EQ(locate_points(m, in.frames, in.curvature, fine, in.detection, params)[p], m.position(p));
  params.orient_gap_profile = true;
  const Eigen::Vector3d q = locate_points(m, in.frames, in.curvature, fine, in.detection, params)[p];
  EXPECT_NEAR(q.x(), 4.5, 1e-12);
  EXPECT_NEAR(q.y(), 6.0, 1e-12);
}

// The C2 / C3 profile of locate_points(): a flat grid whose curvature field changes at x = 4.5
// (between the vertex columns 4 and 5), the point on column 4, its line running along y.
// left / right set each side's k1 and its direction (d1 along x or y).
struct CrossingGrid {
  static constexpr int n = 12;
  TriMesh mesh = flat_grid(n);
  FlatInputs in{mesh.n_vertices()};
  std::uint32_t point = 4 + n * 6;
  CrossingGrid(std::uint8_t bit, double left_k, bool left_along_y, double right_k, bool right_along_y) {
    in.detection.line_direction.assign(3 * mesh.n_vertices(), 0.0);
    for (std::size_t v = 0; v < mesh.n_vertices(); ++v) {
      const bool left = mesh.position(v).x() < 4.5;
      const bool along_y = left ? left_along_y : right_along_y;
      in.curvature.k1[v] = left ? left_k : right_k;
      const Eigen::Vector3d d1 = along_y ? Eigen::Vector3d::UnitY() : Eigen::Vector3d::UnitX();
      const Eigen::Vector3d d2 = Eigen::Vector3d::UnitZ().cross(d1);
      for (int k = 0; k < 3; ++k) in.curvature.d1[3 * v + k] = d1[k], in.curvature.d2[3 * v + k] = d2[k];
    }
    in.detection.feature[point] = bit;
    in.detection.line_direction[3 * point + 1] = 1.0;
  }
  Eigen::Vector3d located(const TracingParams& params = {}) const {
    return locate_points(mesh, in.frames, in.curvature, in.curvature, in.detection, params)[point];
  }
};

TEST(TracingSteps, OrthogonalPointsMoveToTheMiddleOfTheTurn) {
  // The dominance |κ(t)| − |κ(s)| (t = y along the line) is +1 left (k1 = 1 along y) and −0.5
  // right (k1 = 0.5 across): the level halfway between the sides, 0.25, is crossed at x = 4.5,
  // the middle of the turn (zero would be crossed at 4.667, towards the weaker side).
  CrossingGrid g(kFeatureOrthogonal, 1.0, true, 0.5, false);
  EXPECT_NEAR(g.located().x(), 4.5, 1e-12);
  EXPECT_NEAR(g.located().y(), 6.0, 1e-12);
  TracingParams off;
  off.recentre_orthogonal_points = false;
  EXPECT_EQ(g.located(off), g.mesh.position(g.point));
  // One side much weaker than the other (a cylinder running into an isotropic patch): no move.
  CrossingGrid weak(kFeatureOrthogonal, 1.0, true, 0.2, false);
  EXPECT_EQ(weak.located(), weak.mesh.position(weak.point));
  // A gap point two rings away (the point is a stray of a C1 band): no move.
  g.in.detection.feature[g.point + 2] = kFeatureGap;
  EXPECT_EQ(g.located(), g.mesh.position(g.point));
}

TEST(TracingSteps, SignPointsMoveToTheMiddleOfTheCurvatureChange) {
  // The curvature across the line κ(s), s = x: +1 left, −0.5 right (k1 along x both sides):
  // halfway between the sides at x = 4.5.
  CrossingGrid g(kFeatureSign, 1.0, false, -0.5, false);
  EXPECT_NEAR(g.located().x(), 4.5, 1e-12);
  TracingParams off;
  off.recentre_sign_points = false;
  EXPECT_EQ(g.located(off), g.mesh.position(g.point));
  // No change of sign across the band: no move.
  CrossingGrid same(kFeatureSign, 1.0, false, 0.5, false);
  EXPECT_EQ(same.located(), same.mesh.position(same.point));
}

TEST(Tracing, OrthogonalCircleOfTheRevolvedPartLiesOnItsTruth) {
  // The cylinder ρ = 1.9 meets the convex round (radius 1.1) on the circle ρ = 1.9, z = 1.3,
  // where the principal directions turn by 90°. Detection marks the ring of vertices one edge
  // into the round; the line runs on the turn, not on that ring.
  for (const Tessellation tess : {Tessellation::aligned, Tessellation::irregular}) {
    PartParams pp;
    pp.tess = tess;
    const GeneratedMesh g = generate_part("revolved", pp);
    const ExtractResult r = extract(test::mesh_of(g));
    int orthogonal = 0;
    for (const FeatureLine& l : r.tracing.lines) {
      if (l.cause != LineCause::orthogonal) continue;
      ++orthogonal;
      double worst = 0.0;
      for (const Eigen::Vector3d& q : l.points)
        worst = std::max(worst, std::hypot(std::hypot(q.x(), q.y()) - 1.9, q.z() - 1.3));
      EXPECT_LT(worst, 0.15 * g.mean_edge_length) << int(tess);
    }
    EXPECT_EQ(orthogonal, 1) << int(tess);
  }
}

// Signed distance of p from the rounded box's nearest flat-face boundary, along the surface:
// + into an edge fillet (arc length), − onto the flat face; NaN on a corner sphere.
double rounded_box_offset(const Eigen::Vector3d& p) {
  const Eigen::Vector3d a(1.0, 0.7, 0.5);
  const double r = 0.3;
  int out = 0, i = -1, j = -1;
  for (int k = 0; k < 3; ++k)
    if (std::abs(p[k]) > a[k]) (i < 0 ? i : j) = k, ++out;
  if (out == 1) {
    double d = std::numeric_limits<double>::infinity();
    for (int k = 0; k < 3; ++k)
      if (k != i) d = std::min(d, a[k] - std::abs(p[k]));
    return -d;
  }
  if (out != 2) return std::numeric_limits<double>::quiet_NaN();
  const double angle = std::atan2(std::abs(p[j]) - a[j], std::abs(p[i]) - a[i]);
  return r * std::min(angle, std::numbers::pi / 2 - angle);
}

TEST(Tracing, FilletBoundariesOfANoisyRoundedBoxLieOnTheirTruth) {
  // Noise 0.3 ē (two seeds): detection finds the fillet boundaries on the 10-iteration
  // estimate about 2 ē inside the 4-ē fillets, and Eq. (5) sharpens the fillets' |k1| towards
  // their middle, so the half level of the 1-iteration profile alone left the C1 lines 0.95 ē
  // off their truth (median over the line points, off the corner spheres). With the unsmoothed
  // estimate (localisation_min_raw, ring 3) and the profile oriented by its ends: 0.61, 90 %
  // within 1.15 ē.
  auto offsets = [&](const ExtractParams& p) {
    std::vector<double> off;
    for (std::uint64_t seed : {1, 2}) {
      const GeneratedMesh g = test::noisy_part("rounded-box", 0.3, seed);
      for (const FeatureLine& l : extract(test::mesh_of(g), p).tracing.lines)
        if (l.cause == LineCause::gap)
          for (const Eigen::Vector3d& q : l.points)
            if (const double o = rounded_box_offset(q); !std::isnan(o)) off.push_back(std::abs(o) / g.mean_edge_length);
    }
    std::sort(off.begin(), off.end());
    return off;
  };
  const std::vector<double> on = offsets(ExtractParams::noisy());
  ASSERT_GT(on.size(), 200u);
  EXPECT_LT(on[on.size() / 2], 0.75);  // measured 0.61
  EXPECT_LT(on[on.size() * 9 / 10], 1.4);  // 1.15
  ExtractParams before = ExtractParams::noisy();
  before.localisation_min_raw = false;
  before.tracing.orient_gap_profile = false;
  const std::vector<double> off = offsets(before);
  ASSERT_GT(off.size(), 200u);
  EXPECT_GT(off[off.size() / 2], 0.9);  // 0.95: the bias this test guards against
}

TEST(TracingSteps, ABandTwoRowsWideGivesRepresentativesBetweenItsRows) {
  // Gap points on the rows y = 5 and y = 6 along x: every representative lies between them,
  // runs along x, and every point is covered once (far fewer representatives than points).
  const int n = 20;
  const TriMesh m = flat_grid(n);
  FlatInputs in(m.n_vertices());
  std::size_t points = 0;
  for (int i = 2; i < 18; ++i)
    for (int j : {5, 6}) in.detection.feature[i + n * j] = kFeatureGap, ++points;
  // The band runs along x: k2's direction d2 along it, d1 across.
  for (std::size_t v = 0; v < m.n_vertices(); ++v)
    for (int k = 0; k < 3; ++k) in.curvature.d1[3 * v + k] = kY[k], in.curvature.d2[3 * v + k] = kX[k];
  TracingParams params;
  params.recentre_gap_points = false;
  const auto pos = locate_points(m, in.frames, in.curvature, in.curvature, in.detection, params);
  const auto reps = make_representatives(m, in.frames, in.saliency, in.curvature, in.detection, pos, params);
  ASSERT_GE(reps.size(), 3u);
  EXPECT_LT(reps.size(), points / 2);
  for (const Representative& r : reps) {
    EXPECT_FALSE(r.c0);
    EXPECT_EQ(r.kind, LineKind::convex);
    EXPECT_GE(r.position.y(), 5.0 - 1e-9);
    EXPECT_LE(r.position.y(), 6.0 + 1e-9);
    EXPECT_GT(std::abs(r.direction.x()), 0.95);  // along the band
  }
}

TEST(TracingSteps, LinksFollowTheDirectionAndSkipCrossingsAndFarPoints) {
  // A row of C1 representatives 1 apart along x, one crossing representative at its middle
  // (direction y) and one in line but 6 beyond the last (max_link 3.5 ē ≈ 4).
  const TriMesh m = flat_grid(40);
  std::vector<Representative> reps;
  for (int i = 0; i < 6; ++i) reps.push_back(rep_at(5 + i, 10, kX));
  reps.push_back(rep_at(7.5, 10.5, kY));  // 6
  reps.push_back(rep_at(16, 10, kX));     // 7: too far from 5 (at x = 10)
  const RepresentativeLinks l = link_representatives(m, reps, TracingParams{});
  EXPECT_EQ(l.links[0], (std::vector<std::uint32_t>{1}));
  for (int i = 1; i < 5; ++i) EXPECT_EQ(l.links[i], (std::vector<std::uint32_t>{std::uint32_t(i - 1), std::uint32_t(i + 1)}));
  EXPECT_EQ(l.links[5], (std::vector<std::uint32_t>{4}));
  EXPECT_TRUE(l.links[6].empty());
  EXPECT_TRUE(l.links[7].empty());
  EXPECT_TRUE(l.sharp_edges.empty());  // C1 only
}

TEST(TracingSteps, C1LinksNeedTheSurfaceNormalToTurnLittle) {
  // A row of C1 representatives along x whose surface normal turns by 90° between the third and
  // the fourth (two face loops of a rounded box passing each other at a blended corner): two
  // chains with c1_normal_turn_deg 45, one without.
  const TriMesh m = flat_grid(40);
  std::vector<Representative> reps;
  for (int i = 0; i < 6; ++i) {
    reps.push_back(rep_at(5 + i, 10, kX));
    reps.back().normal = i < 3 ? Eigen::Vector3d(0, 0, 1) : Eigen::Vector3d(0, 1, 0);
  }
  TracingParams params;
  EXPECT_EQ(link_representatives(m, reps, params).links[2], (std::vector<std::uint32_t>{1, 3}));
  params.c1_normal_turn_deg = 45.0;
  const RepresentativeLinks l = link_representatives(m, reps, params);
  EXPECT_EQ(l.links[2], (std::vector<std::uint32_t>{1}));
  EXPECT_EQ(l.links[3], (std::vector<std::uint32_t>{4}));
  // A turn of 30° (a boundary on a curved surface) links; so do sharp points, whatever theirs.
  reps[3].normal = reps[4].normal = reps[5].normal = Eigen::Vector3d(0, std::sin(0.5236), std::cos(0.5236));
  EXPECT_EQ(link_representatives(m, reps, params).links[2], (std::vector<std::uint32_t>{1, 3}));
  for (Representative& r : reps) r.c0 = true, r.bits = kFeatureSharp;
  reps[3].normal = reps[4].normal = reps[5].normal = Eigen::Vector3d(0, 1, 0);
  EXPECT_EQ(link_representatives(m, reps, params).links[2], (std::vector<std::uint32_t>{1, 3}));
}

TEST(TracingSteps, SharpMeshEdgesLinkTheirVerticesWhateverTheirDirection) {
  // CAD path: two C0 representatives on the ends of one mesh edge are linked if its two faces
  // turn by more than sharp_edge_link_angle_deg, here a fold of the grid along x = 5 by 90°.
  const int n = 10;
  std::vector<double> p;
  std::vector<std::uint32_t> t;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = std::min(i, 5), z = std::max(i - 5, 0);  // x ≤ 5 flat, then up the wall
      p.insert(p.end(), {x, double(j), z});
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const std::uint32_t a = i + n * j, b = a + 1, c = a + n, d = c + 1;
      t.insert(t.end(), {a, b, d, a, d, c});
    }
  const TriMesh m = build_mesh(p, t);
  std::vector<Representative> reps;
  // Directions across the edge: the cone search cannot link them, only the mesh edge can.
  for (int j : {3, 4}) {
    Representative r = rep_at(5, j, kX, true, false, n);
    reps.push_back(r);
  }
  TracingParams params;
  const RepresentativeLinks with = link_representatives(m, reps, params);
  ASSERT_EQ(with.sharp_edges.size(), 1u);
  EXPECT_EQ(with.links[0], (std::vector<std::uint32_t>{1}));
  EXPECT_EQ(with.rep_of_vertex[5 + n * 3], 0u);
  params.sharp_edge_link_angle_deg = 0.0;
  EXPECT_TRUE(link_representatives(m, reps, params).links[0].empty());
  params.sharp_edge_link_angle_deg = 95.0;  // the fold turns by 90°: not sharp enough
  EXPECT_TRUE(link_representatives(m, reps, params).sharp_edges.empty());
}

TEST(TracingSteps, ChainsWalkPathsFromTheirEndsAndCyclesAsClosedLoops) {
  std::vector<Representative> reps(9, rep_at(1, 1, kX));
  std::vector<std::vector<std::uint32_t>> links(9);
  auto link = [&](std::uint32_t a, std::uint32_t b) { links[a].push_back(b), links[b].push_back(a); };
  link(2, 0), link(0, 1);                       // path 2-0-1 (walked from end 1 or 2)
  link(3, 4), link(4, 5), link(5, 6), link(6, 3);  // cycle
  reps[8].corner = true;                        // corners start no chain
  const auto chains = chain_representatives(reps, links);
  ASSERT_EQ(chains.size(), 3u);
  EXPECT_EQ(chains[0].reps, (std::vector<std::uint32_t>{1, 0, 2}));
  EXPECT_FALSE(chains[0].closed);
  EXPECT_EQ(chains[1].reps, (std::vector<std::uint32_t>{7}));  // alone: an end too
  EXPECT_EQ(chains[2].reps, (std::vector<std::uint32_t>{3, 4, 5, 6}));  // cycles come last
  EXPECT_TRUE(chains[2].closed);
}

// Representatives on a circle of radius r around (20, 20), every `step` radians, except the
// last `missing` ones (a gap); direction along the circle. Returns the chain in order.
RepresentativeChain circle_chain(std::vector<Representative>& reps, double r, int count, int missing) {
  RepresentativeChain ch;
  for (int k = 0; k < count - missing; ++k) {
    const double a = 2 * std::numbers::pi * k / count;
    ch.reps.push_back(static_cast<std::uint32_t>(reps.size()));
    reps.push_back(rep_at(20 + r * std::cos(a), 20 + r * std::sin(a), Eigen::Vector3d(-std::sin(a), std::cos(a), 0)));
  }
  return ch;
}

TEST(TracingSteps, ALoopWithOneLinkMissingIsClosedUnlessACornerIsThere) {
  const TriMesh m = flat_grid(40);
  const double ebar = m.mean_edge_length;
  std::vector<Representative> reps;
  std::vector<RepresentativeChain> chains{circle_chain(reps, 8.0, 40, 4)};  // a gap of ~6 < 2·3.5 ē
  std::vector<RepresentativeChain> copy = chains;
  EXPECT_EQ(close_gapped_loops(reps, copy, TracingParams{}, ebar), 1u);
  EXPECT_TRUE(copy[0].closed);
  // A half circle's ends do not face each other.
  std::vector<Representative> half;
  std::vector<RepresentativeChain> open{circle_chain(half, 3.0, 12, 6)};
  EXPECT_EQ(close_gapped_loops(half, open, TracingParams{}, ebar), 0u);
  // A corner in the gap: the two ends are two sharp edges meeting there.
  const double a = 2 * std::numbers::pi * 38 / 40;
  reps.push_back(rep_at(20 + 8 * std::cos(a), 20 + 8 * std::sin(a), kX, true, true));
  copy = chains;
  EXPECT_EQ(close_gapped_loops(reps, copy, TracingParams{}, ebar), 0u);
}

TEST(TracingSteps, TwoSharpChainsMeetingAtACornerBecomeOneLineThroughIt) {
  // An L of two C0 chains, each ending 1 short of the corner (10, 10); a third chain ending at
  // another corner (30, 10) with a fourth and a fifth: three ends there, so the corner is added
  // to each and none is joined.
  const TriMesh m = flat_grid(40);
  std::vector<Representative> reps;
  std::vector<RepresentativeChain> chains;
  auto sharp_chain = [&](Eigen::Vector2d from, Eigen::Vector2d to, int count) {
    RepresentativeChain ch;
    const Eigen::Vector2d d = (to - from).normalized();
    for (int k = 0; k < count; ++k) {
      const Eigen::Vector2d q = from + (to - from) * (double(k) / (count - 1));
      ch.reps.push_back(static_cast<std::uint32_t>(reps.size()));
      reps.push_back(rep_at(q.x(), q.y(), Eigen::Vector3d(d.x(), d.y(), 0), true));
    }
    chains.push_back(ch);
  };
  sharp_chain({2, 10}, {9, 10}, 8);
  sharp_chain({10, 11}, {10, 18}, 8);
  sharp_chain({22, 10}, {29, 10}, 8);
  sharp_chain({31, 10}, {38, 10}, 8);
  sharp_chain({30, 11}, {30, 18}, 8);
  const auto corner_a = static_cast<std::uint32_t>(reps.size());
  reps.push_back(rep_at(10, 10, kX, true, true));
  const auto corner_b = static_cast<std::uint32_t>(reps.size());
  reps.push_back(rep_at(30, 10, kX, true, true));
  join_at_corners(m, reps, {}, chains, TracingParams{});
  ASSERT_EQ(chains.size(), 4u);
  EXPECT_EQ(chains[0].reps.size(), 17u);  // 8 + the corner + 8
  EXPECT_EQ(chains[0].reps[8], corner_a);
  EXPECT_FALSE(chains[0].closed);
  for (int c = 1; c < 4; ++c) {
    EXPECT_EQ(chains[c].reps.size(), 9u) << c;
    EXPECT_TRUE(chains[c].reps.front() == corner_b || chains[c].reps.back() == corner_b) << c;
  }
}

TEST(TracingSteps, AChainCurledAroundACornerJoinsItAtItsNearerEndOnly) {
  // A teardrop of 5 C0 points beside a corner at (20, 20): both ends within the 3.5-ē reach
  // (1.26 and 1.68 away) with their outward tangents towards it. The corner goes on the nearer
  // end only, never on both (an open line starting and ending on one point).
  const TriMesh m = flat_grid(40);
  std::vector<Representative> reps;
  RepresentativeChain ch;
  const double xy[5][2] = {{21.2, 20.4}, {22.5, 21.2}, {23.5, 20.0}, {22.5, 18.8}, {21.6, 19.5}};
  for (const auto& p : xy) {
    ch.reps.push_back(static_cast<std::uint32_t>(reps.size()));
    reps.push_back(rep_at(p[0], p[1], kX, true));
  }
  const auto corner = static_cast<std::uint32_t>(reps.size());
  reps.push_back(rep_at(20, 20, kX, true, true));
  std::vector<RepresentativeChain> chains{ch};
  join_at_corners(m, reps, {}, chains, TracingParams{});
  ASSERT_EQ(chains.size(), 1u);
  ASSERT_EQ(chains[0].reps.size(), 6u);
  EXPECT_EQ(chains[0].reps.front(), corner);
  EXPECT_NE(chains[0].reps.back(), corner);
  EXPECT_FALSE(chains[0].closed);

  // A circle of radius 6 through the corner, open 12° either side of it (ends 1.25 away): a
  // loop through the corner, closed there.
  std::vector<Representative> ring;
  RepresentativeChain loop;
  for (int k = 1; k < 30; ++k) {
    const double a = -std::numbers::pi / 2 + 2 * std::numbers::pi * k / 30;
    loop.reps.push_back(static_cast<std::uint32_t>(ring.size()));
    ring.push_back(rep_at(20 + 6 * std::cos(a), 26 + 6 * std::sin(a), kX, true));
  }
  const auto ring_corner = static_cast<std::uint32_t>(ring.size());
  ring.push_back(rep_at(20, 20, kX, true, true));
  std::vector<RepresentativeChain> loops{loop};
  join_at_corners(m, ring, {}, loops, TracingParams{});
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_TRUE(loops[0].closed);
  ASSERT_EQ(loops[0].reps.size(), 30u);
  EXPECT_EQ(std::count(loops[0].reps.begin(), loops[0].reps.end(), ring_corner), 1);
}

TEST(TracingSteps, AC1EndRunningIntoASharpLineEndsOnACopyOfItsPoint) {
  // A sharp line along y at x = 20; a C1 chain along x ending 3 short of it (within
  // junction_reach 6 ē) ends on it; one running parallel to it, 3 beside, does not.
  const TriMesh m = flat_grid(40);
  std::vector<Representative> reps;
  std::vector<RepresentativeChain> chains(3);
  for (int j = 5; j < 35; ++j) {
    chains[2].reps.push_back(static_cast<std::uint32_t>(reps.size()));  // the sharp line's chain
    reps.push_back(rep_at(20, j, kY, true));
  }
  for (int i = 8; i <= 17; ++i) {
    chains[0].reps.push_back(static_cast<std::uint32_t>(reps.size()));
    reps.push_back(rep_at(i, 12, kX));
  }
  for (int j = 20; j <= 30; ++j) {
    chains[1].reps.push_back(static_cast<std::uint32_t>(reps.size()));
    reps.push_back(rep_at(17, j, kY));
  }
  const std::size_t before = reps.size();
  TracingParams params;
  EXPECT_EQ(end_on_sharp_lines(reps, chains, params, m.mean_edge_length), 1u);
  ASSERT_EQ(reps.size(), before + 1);
  const Representative& joint = reps.back();
  EXPECT_TRUE(joint.joint);
  EXPECT_FALSE(joint.c0);
  EXPECT_EQ(joint.position, Eigen::Vector3d(20, 12, 0));  // the sharp line's nearest point ahead
  EXPECT_EQ(chains[0].reps.back(), before);
  EXPECT_EQ(chains[1].reps.size(), 11u);
  params.junction_reach = 2.0;  // 3 away: out of reach
  chains[0].reps.pop_back();
  reps.pop_back();
  EXPECT_EQ(end_on_sharp_lines(reps, chains, params, m.mean_edge_length), 0u);
}

TEST(TracingSteps, AC1EndDoesNotEndOnAStrayCreaseBit) {
  // A C1 chain along x pointing at a crease bit of two representatives 3 ahead (the middle of a
  // noisy fillet, which emit_lines() drops as a spur): not extended. A crease fragment with four
  // representatives within min_length, or a sharp line of min_length, is a target.
  const TriMesh m = flat_grid(40);
  for (int n_bit : {2, 4}) {
    std::vector<Representative> reps;
    std::vector<RepresentativeChain> chains(2);
    for (int j = 0; j < n_bit; ++j) {
      chains[0].reps.push_back(static_cast<std::uint32_t>(reps.size()));
      reps.push_back(rep_at(20, 11 + j, kY, true));
    }
    for (int i = 8; i <= 17; ++i) {
      chains[1].reps.push_back(static_cast<std::uint32_t>(reps.size()));
      reps.push_back(rep_at(i, 12, kX));
    }
    const std::size_t expected = n_bit == 2 ? 0u : 1u;  // 4 bits 1 apart: 3 < min_length 4 ē
    EXPECT_EQ(end_on_sharp_lines(reps, chains, TracingParams{}, m.mean_edge_length), expected) << n_bit;
  }
}

TEST(TracingSteps, CreaseChainsThatBendRatherThanKinkAreRoundsAndDropped) {
  // Crease chains of three representatives: kink shares 0.18 (the middle of a noisy fillet), 0.8
  // (a crease) and none measured (kept); one of two at 0.1 (beside a corner: kept); a C1 chain
  // with a low share (not a crease: kept).
  std::vector<Representative> reps;
  std::vector<RepresentativeChain> chains;
  auto add_chain = [&](int n, float share, bool c0) {
    RepresentativeChain ch;
    for (int k = 0; k < n; ++k) {
      ch.reps.push_back(static_cast<std::uint32_t>(reps.size()));
      reps.push_back(rep_at(k, double(chains.size()), kX, c0));
      reps.back().kink_share = share;
    }
    chains.push_back(ch);
  };
  add_chain(3, 0.18f, true);
  add_chain(3, 0.8f, true);
  add_chain(3, -1.0f, true);
  add_chain(2, 0.1f, true);
  add_chain(3, 0.1f, false);
  std::vector<RepresentativeChain> off = chains;
  EXPECT_EQ(drop_round_creases(reps, off, 0.0), 0u);  // 0 = off
  EXPECT_EQ(off.size(), 5u);
  EXPECT_EQ(drop_round_creases(reps, chains, 0.25), 1u);
  ASSERT_EQ(chains.size(), 4u);
  EXPECT_EQ(chains[0].reps.front(), 3u);  // the first chain went, the others kept their order
  EXPECT_EQ(chains[3].reps.front(), 11u);
}

TEST(TracingSteps, SharpEdgesNoChainRunsAlongBecomeLinesOfTheirOwn) {
  std::vector<RepresentativeChain> chains(1);
  chains[0].reps = {0, 1, 2};
  const std::vector<std::array<std::uint32_t, 2>> edges{{1, 0}, {2, 1}, {2, 3}, {0, 2}};
  EXPECT_EQ(add_untraversed_sharp_edges(edges, chains), 2u);
  ASSERT_EQ(chains.size(), 3u);
  EXPECT_EQ(chains[1].reps, (std::vector<std::uint32_t>{2, 3}));
  EXPECT_EQ(chains[2].reps, (std::vector<std::uint32_t>{0, 2}));
  chains.resize(1);
  chains[0].closed = true;  // the closing segment 2–0 is run along too
  EXPECT_EQ(add_untraversed_sharp_edges(edges, chains), 1u);
}

TEST(TracingSteps, KindsFlickerNotAndChainsSplitWhereTheyChange) {
  // convex ×4, one concave (a flicker, shorter than min_kind_run 3), convex ×3, inflection ×5.
  std::vector<Representative> reps(13, rep_at(1, 1, kX));
  for (int i : {4}) reps[i].kind = LineKind::concave;
  for (int i = 8; i < 13; ++i) reps[i].kind = LineKind::inflection;
  std::vector<RepresentativeChain> chains(1);
  for (std::uint32_t i = 0; i < 13; ++i) chains[0].reps.push_back(i);
  chains[0].closed = true;
  const auto pieces = split_by_kind(reps, chains, 3);
  ASSERT_EQ(pieces.size(), 2u);
  EXPECT_EQ(pieces[0].reps.size(), 8u);
  EXPECT_EQ(pieces[1].reps.size(), 5u);
  EXPECT_FALSE(pieces[0].closed);  // a split loop is open
  EXPECT_FALSE(pieces[1].closed);
  EXPECT_EQ(reps[4].kind, LineKind::convex);
  // One kind throughout: the loop stays one closed piece.
  std::vector<Representative> same(13, rep_at(1, 1, kX));
  const auto whole = split_by_kind(same, chains, 3);
  ASSERT_EQ(whole.size(), 1u);
  EXPECT_TRUE(whole[0].closed);
}

// A folded strip along x with its crease on the row y = 0: z = slope·|y| (a valley, concave)
// or −slope·|y| (a ridge, convex), the other rows jittered in x and y, then noise. E1 = +z and
// E3 = x at every vertex; the crease row's vertices are the C0 points.
struct Fold {
  TriMesh mesh;
  TensorFrames frames;
  std::vector<Saliency> saliency;
  DetectionResult detection;
  std::vector<std::uint32_t> crease;  // the crease row, away from the strip's ends
};
Fold folded_strip(double slope, double noise, std::uint64_t seed) {
  const int nx = 40, ny = 8;  // x in [0, 40], y in [-8, 8]
  GeneratedMesh g;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> jitter(-0.3, 0.3);
  for (int j = -ny; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double x = i + (i > 0 && i < nx ? jitter(rng) : 0.0), y = j + (j != 0 ? jitter(rng) : 0.0);
      g.positions.insert(g.positions.end(), {x, y, slope * std::abs(y)});
    }
  auto id = [&](int i, int j) { return static_cast<std::uint32_t>((j + ny) * (nx + 1) + i); };
  for (int j = -ny; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if ((i + j) % 2 == 0) g.triangles.insert(g.triangles.end(), {a, b, c, a, c, d});
      else g.triangles.insert(g.triangles.end(), {a, b, d, b, c, d});
    }
  g.mean_edge_length = 1.2;
  add_noise(g, noise, seed);
  Fold f;
  f.mesh = build_mesh(g.positions, g.triangles);
  const std::size_t nv = f.mesh.n_vertices();
  f.frames.e1.assign(3 * nv, 0.0), f.frames.e2.assign(3 * nv, 0.0), f.frames.e3.assign(3 * nv, 0.0);
  for (std::size_t v = 0; v < nv; ++v) f.frames.e1[3 * v + 2] = 1.0, f.frames.e2[3 * v + 1] = 1.0, f.frames.e3[3 * v] = 1.0;
  f.saliency.assign(nv, Saliency::surface);
  f.detection.feature.assign(nv, 0);
  f.detection.convexity.assign(nv, 0);
  for (int i = 0; i <= nx; ++i) {
    f.saliency[id(i, 0)] = Saliency::crease;
    f.detection.feature[id(i, 0)] = kFeatureSharp;
    if (i >= 6 && i <= nx - 6) f.crease.push_back(id(i, 0));
  }
  return f;
}

TEST(TracingSteps, CreaseKindsFromTheSurfaceFitHoldWhereTheOneRingTestReadsNoise) {
  // A 45° crease (slopes ±tan 22.5°) under noise of 1.5 ē (normal component σ = 0.5 ē): the
  // fit over 4 ē gets the kind of (nearly) every crease vertex, ridge and valley alike; the
  // 1-ring side test of detection, on the same vertices, gets many wrong.
  const double slope = std::tan(22.5 * std::numbers::pi / 180.0);
  for (std::uint64_t seed : {1u, 2u, 3u})
    for (double sign : {-1.0, 1.0}) {
      const Fold f = folded_strip(sign * slope, 1.5, seed);
      const std::vector<float> evidence = crease_convexity(f.mesh, f.frames, f.saliency, f.detection, 4.0);
      ASSERT_EQ(evidence.size(), f.mesh.n_vertices());
      const double expected = sign < 0 ? 1.0 : -1.0;  // a ridge is convex
      int fit_right = 0, ring_right = 0;
      for (std::uint32_t v : f.crease) {
        fit_right += evidence[v] * expected > 0;
        double side = 0.0;
        for (std::uint32_t u : f.mesh.neighbours_of(v)) {
          const Eigen::Vector3d d = f.mesh.position(u) - f.mesh.position(v);
          side += d.z() / d.norm();
        }
        ring_right += (side < 0 ? 1.0 : -1.0) == expected;
      }
      const double n = double(f.crease.size());
      // Measured: the fit 0.97-1.00 on these six strips, the 1-ring test 0.45-0.72.
      EXPECT_GE(fit_right / n, 0.9) << "seed " << seed << " sign " << sign;
      EXPECT_LE(ring_right / n, fit_right / n - 0.15) << "seed " << seed << " sign " << sign;
      // Only crease points get evidence.
      for (std::size_t v = 0; v < f.mesh.n_vertices(); ++v) {
        if (!f.detection.feature[v]) {
          EXPECT_EQ(evidence[v], 0.0f);
        }
      }
    }
}

TEST(TracingSteps, TheKinkShareTellsACreaseFromARound) {
  // The folded strip (a V of ±45° slopes, noise 0.3 ē) against a round: the same strip bent to a
  // circular arc of radius 4 (a fillet about four edges wide). Kink share |c| / (|c| + |d|·R):
  // high on the V, low on the arc.
  const double slope = 1.0;
  for (std::uint64_t seed : {1u, 2u}) {
    Fold v = folded_strip(slope, 0.3, seed);
    std::vector<float> share;
    crease_convexity(v.mesh, v.frames, v.saliency, v.detection, 4.0, &share);
    double on_v = 0.0;
    for (std::uint32_t u : v.crease) on_v += share[u];
    on_v /= double(v.crease.size());
    Fold r = folded_strip(slope, 0.0, seed);
    std::vector<double> pos(3 * r.mesh.n_vertices());
    for (std::uint32_t u = 0; u < r.mesh.n_vertices(); ++u) {
      const Eigen::Vector3d p = r.mesh.position(u);
      const double radius = 4.0, y = std::clamp(p.y(), -radius, radius);
      pos[3 * u] = p.x(), pos[3 * u + 1] = p.y(), pos[3 * u + 2] = radius - std::sqrt(radius * radius - y * y);
      if (std::abs(p.y()) > radius) pos[3 * u + 2] += std::abs(p.y()) - radius;  // tangent flanks (45° at the rim)
    }
    std::vector<std::uint32_t> tris;
    for (std::uint32_t f = 0; f < r.mesh.n_faces(); ++f)
      for (int k = 0; k < 3; ++k) tris.push_back(r.mesh.corner(f, k));
    r.mesh = build_mesh(pos, tris);
    crease_convexity(r.mesh, r.frames, r.saliency, r.detection, 4.0, &share);
    double on_arc = 0.0;
    for (std::uint32_t u : r.crease) on_arc += share[u];
    on_arc /= double(r.crease.size());
    EXPECT_GT(on_v, 0.5) << "seed " << seed;
    EXPECT_LT(on_arc, 0.25) << "seed " << seed;
  }
}

TEST(TracingSteps, CreaseEvidenceAlongTheChainDecidesItsKind) {
  // 13 sharp representatives: convex with evidence +2, except a run of three points whose own
  // kind is concave with weak evidence −0.5 (longer than min_kind_run, so the run rule alone
  // splits the chain in three). Summed over 3 neighbours each way, the evidence keeps it whole.
  std::vector<Representative> reps(13, rep_at(1, 1, kX, true));
  for (auto& r : reps) r.crease_evidence = 2.0f;
  for (int i : {5, 6, 7}) reps[i].kind = LineKind::concave, reps[i].crease_evidence = -0.5f;
  std::vector<RepresentativeChain> chains(1);
  for (std::uint32_t i = 0; i < 13; ++i) chains[0].reps.push_back(i);
  std::vector<Representative> runs_only = reps;
  EXPECT_EQ(split_by_kind(runs_only, chains, 3, 0).size(), 3u);
  std::vector<Representative> windowed = reps;
  const auto whole = split_by_kind(windowed, chains, 3, 3);
  ASSERT_EQ(whole.size(), 1u);
  EXPECT_EQ(windowed[6].kind, LineKind::convex);
  // A real change, convex (+2) ×8 then concave (−2) ×8, splits exactly where it is.
  std::vector<Representative> change(16, rep_at(1, 1, kX, true));
  for (int i = 0; i < 16; ++i) {
    change[i].kind = i < 8 ? LineKind::convex : LineKind::concave;
    change[i].crease_evidence = i < 8 ? 2.0f : -2.0f;
  }
  std::vector<RepresentativeChain> long_chain(1);
  for (std::uint32_t i = 0; i < 16; ++i) long_chain[0].reps.push_back(i);
  const auto two = split_by_kind(change, long_chain, 3, 3);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0].reps.size(), 8u);
  EXPECT_EQ(change[7].kind, LineKind::convex);
  EXPECT_EQ(change[8].kind, LineKind::concave);
}

TEST(TracingSteps, CornersOnASingleCreaseBecomeCreasePoints) {
  // Sharp representatives every ē: along x through a "corner" at the origin (noise on a
  // crease), and along x, y and z from a real corner at (20, 0, 0), and along x and y (an L)
  // from one at (40, 0, 0).
  std::vector<Representative> reps;
  auto add = [&](Eigen::Vector3d p, Eigen::Vector3d d, bool corner) {
    Representative r;
    r.position = p, r.direction = d.normalized(), r.c0 = true, r.corner = corner, r.bits = kFeatureSharp;
    reps.push_back(r);
    return reps.size() - 1;
  };
  const Eigen::Vector3d x = Eigen::Vector3d::UnitX(), y = Eigen::Vector3d::UnitY(), z = Eigen::Vector3d::UnitZ();
  const std::size_t on_crease = add({0, 0, 0}, y, true);  // its own direction is noise
  for (int i : {-3, -2, -1, 1, 2, 3}) add(double(i) * x, x, false);
  const std::size_t three = add({20, 0, 0}, x, true);
  for (int i = 1; i <= 3; ++i) add(Eigen::Vector3d(20 - i, 0, 0), x, false), add(Eigen::Vector3d(20, i, 0), y, false),
                                add(Eigen::Vector3d(20, 0, i), z, false);
  const std::size_t l_corner = add({40, 0, 0}, x, true);
  for (int i = 1; i <= 3; ++i) add(Eigen::Vector3d(40 - i, 0, 0), x, false), add(Eigen::Vector3d(40, i, 0), y, false);
  std::vector<Representative> off = reps;
  EXPECT_EQ(demote_crease_corners(off, 0.0, 3.0, 1.0), 0u);  // off
  EXPECT_TRUE(off[on_crease].corner);
  EXPECT_EQ(demote_crease_corners(reps, 0.85, 3.0, 1.0), 1u);
  EXPECT_FALSE(reps[on_crease].corner);
  EXPECT_NEAR(std::abs(reps[on_crease].direction.dot(x)), 1.0, 1e-12);  // the crease's direction
  EXPECT_TRUE(reps[three].corner);
  EXPECT_TRUE(reps[l_corner].corner);
}

TEST(TracingSteps, NoiseCornersAmongCornersAreDemotedRoundByRound) {
  // A crease along x, points every ½, with a run of five "corners" from 0 to 2 (noise). Within
  // 1.2 the inner ones see fewer than two crease points at first: one round demotes the run's
  // two ends only, the rounds of crease_tree_links the whole run.
  auto crease = [] {
    std::vector<Representative> reps;
    for (int i = -8; i <= 12; ++i) {
      Representative r;
      r.position = {0.5 * i, 0, 0}, r.direction = Eigen::Vector3d::UnitX(), r.c0 = true, r.bits = kFeatureSharp;
      r.corner = i >= 0 && i <= 4;
      if (r.corner) r.direction = Eigen::Vector3d::UnitY();  // a corner's own direction is noise
      reps.push_back(r);
    }
    return reps;
  };
  std::vector<Representative> one = crease(), rounds = crease();
  EXPECT_EQ(demote_crease_corners(one, 0.85, 1.2, 1.0), 2u);
  EXPECT_TRUE(one[8 + 1].corner && one[8 + 2].corner && one[8 + 3].corner);
  EXPECT_EQ(demote_crease_corners(rounds, 0.85, 1.2, 1.0, 8), 5u);
  for (const Representative& r : rounds) {
    EXPECT_FALSE(r.corner);
    EXPECT_NEAR(std::abs(r.direction.x()), 1.0, 1e-9);
  }
}

// A noisy crease band along x from 0 to `length`: representatives about 1 apart, scattered
// over three rows 0.6 apart, their directions off x by up to 30° (a rim at 0.3 ē of noise).
std::vector<Representative> noisy_crease_band(double length, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> along(-0.3, 0.3), turn(-30.0, 30.0);
  std::uniform_int_distribution<int> row(-1, 1);
  std::vector<Representative> reps;
  for (double x = 0.0; x <= length; x += 1.0) {
    const double a = turn(rng) * std::numbers::pi / 180.0;
    reps.push_back(rep_at(x + along(rng), 10.0 + 0.6 * row(rng), Eigen::Vector3d(std::cos(a), std::sin(a), 0), true));
  }
  return reps;
}

double longest_chain_length(const std::vector<Representative>& reps, const std::vector<RepresentativeChain>& chains) {
  double longest = 0.0;
  for (const RepresentativeChain& ch : chains) {
    double l = 0.0;
    for (std::size_t k = 0; k + 1 < ch.reps.size(); ++k) l += (reps[ch.reps[k + 1]].position - reps[ch.reps[k]].position).norm();
    longest = std::max(longest, l);
  }
  return longest;
}

TEST(TracingSteps, ANoisyCreaseBandSeveralPointsWideIsOneChainAlongItsTree) {
  // Mutual nearest neighbours cut such a band into pieces side by side; the paths of its
  // spanning tree run along the whole band (30 long) in one chain, the side points as twigs.
  const TriMesh m = flat_grid(40);
  TracingParams mutual;
  mutual.sharp_on_vertices = false;
  TracingParams tree = mutual;
  tree.crease_tree_links = true;
  double mutual_sum = 0.0;
  for (std::uint32_t seed = 1; seed <= 5; ++seed) {
    const std::vector<Representative> reps = noisy_crease_band(30.0, seed);
    const auto by_tree = chain_representatives(reps, link_representatives(m, reps, tree).links);
    EXPECT_GE(longest_chain_length(reps, by_tree), 0.9 * 30.0) << "seed " << seed;
    const auto by_mutual = chain_representatives(reps, link_representatives(m, reps, mutual).links);
    mutual_sum += longest_chain_length(reps, by_mutual);
  }
  EXPECT_LT(mutual_sum / 5.0, 0.9 * 30.0);  // what the tree is for
}

TEST(TracingSteps, TreeLinksKeepTheThroughLineOfAJunction) {
  // A crease along x (every ½ from 0 to 20) and a second one leaving it at x = 10 at 35°, 12
  // long: the longest way through the tree runs from x = 0 onto the branch, but the x line
  // stays one chain through the junction and the branch is a chain of its own.
  const TriMesh m = flat_grid(40);
  std::vector<Representative> reps;
  for (int i = 0; i <= 40; ++i) reps.push_back(rep_at(0.5 * i, 10.0, kX, true));
  const double c = std::cos(35.0 * std::numbers::pi / 180.0), s = std::sin(35.0 * std::numbers::pi / 180.0);
  for (int j = 1; j <= 24; ++j) reps.push_back(rep_at(10.0 + 0.5 * j * c, 10.0 + 0.5 * j * s, Eigen::Vector3d(c, s, 0), true));
  TracingParams params;
  params.sharp_on_vertices = false;
  params.crease_tree_links = true;
  const auto chains = chain_representatives(reps, link_representatives(m, reps, params).links);
  std::size_t on_x = 0, longest_y = 0;
  for (const RepresentativeChain& ch : chains) {
    std::size_t xs = 0;
    for (std::uint32_t r : ch.reps) xs += r <= 40;
    if (xs > 0) {
      ++on_x;
      EXPECT_EQ(xs, 41u);
      EXPECT_EQ(ch.reps.size(), 41u);  // no turn onto the branch
    } else {
      longest_y = std::max(longest_y, ch.reps.size());
    }
  }
  EXPECT_EQ(on_x, 1u);
  EXPECT_GE(longest_y, 23u);
}

TEST(TracingSteps, TreeLinksRunThroughANoiseCornerCluster) {
  // A crease along x (every 1 from 0 to 30) with three noise corners at x = 14, 15, 16 that
  // demote_crease_corners() left (fandisk_noisy0.1's top edge): without corners as tree nodes
  // the 4-long hole exceeds the 3.5 reach and the crease is two chains; with them it is one.
  const TriMesh m = flat_grid(40);
  std::vector<Representative> reps;
  for (int i = 0; i <= 30; ++i) reps.push_back(rep_at(i, 10.0, kX, true, i >= 14 && i <= 16));
  TracingParams params;
  params.sharp_on_vertices = false;
  params.crease_tree_links = true;
  std::vector<RepresentativeChain> chains = chain_representatives(reps, link_representatives(m, reps, params).links);
  ASSERT_EQ(chains.size(), 1u);
  EXPECT_EQ(chains[0].reps.size(), 31u);
  // A chain that ends on a corner (the tree links corners) keeps it once, not twice.
  chains[0].reps.resize(15);  // 0 … 14, ending on the corner at 14
  join_at_corners(m, reps, {}, chains, params);
  ASSERT_EQ(chains.size(), 1u);
  EXPECT_EQ(chains[0].reps.size(), 15u);
  EXPECT_EQ(chains[0].reps.back(), 14u);
}

TEST(TracingSteps, LineChainsCarryVotesFixedEndsAndSharpEdges) {
  std::vector<Representative> reps;
  reps.push_back(rep_at(1, 1, kX, true, true));  // a corner
  reps.push_back(rep_at(2, 1, kX, true));
  reps.push_back(rep_at(3, 1, kX, true));
  std::vector<RepresentativeChain> pieces(2);
  pieces[0].reps = {0, 1, 2};
  pieces[1].reps = {1, 2};
  const auto lines = to_line_chains(reps, pieces, {{{0, 1}}, {{1, 2}}}, true);
  ASSERT_EQ(lines.size(), 2u);
  EXPECT_TRUE(lines[0].c0);
  EXPECT_TRUE(lines[0].on_vertices);
  EXPECT_TRUE(lines[0].sharp_edges_only);
  EXPECT_EQ(lines[0].end_fixed, (std::array<bool, 2>{true, false}));
  EXPECT_EQ(lines[0].votes, (std::array<std::size_t, 4>{3, 0, 0, 0}));
  EXPECT_EQ(lines[0].points[2], Eigen::Vector3d(3, 1, 0));
  EXPECT_EQ(lines[1].end_fixed, (std::array<bool, 2>{false, false}));
  EXPECT_FALSE(to_line_chains(reps, pieces, {{{0, 1}}}, true)[0].sharp_edges_only);
  EXPECT_FALSE(to_line_chains(reps, pieces, {}, false)[0].on_vertices);
}

TEST(TracingSteps, ShortOpenLinesAreSpursLongOnesAreEmittedOnTheSurface) {
  const TriMesh m = flat_grid(40);
  const double ebar = m.mean_edge_length;
  auto line = [&](double length) {
    LineChain c;
    for (double x = 5; x <= 5 + length + 1e-9; x += 1.0) {
      c.points.emplace_back(x, 10.0, 0.0);
      c.hints.push_back(static_cast<std::uint32_t>(std::lround(x) + 40 * 10));
    }
    c.votes = {0, c.points.size(), 0, 0};
    return c;
  };
  TracingParams params;  // min_length 4 ē ≈ 4.6
  std::size_t spurs = 0;
  const auto lines = emit_lines(m, {line(3.0), line(20.0)}, params, &spurs);
  EXPECT_EQ(spurs, 1u);
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0].cause, LineCause::gap);
  EXPECT_NEAR(polyline_length(lines[0]), 20.0, 1e-6);
  for (const Eigen::Vector3d& p : lines[0].points) EXPECT_NEAR(p.z(), 0.0, 1e-12);
  EXPECT_LT(ebar * params.min_length, 20.0);
}

}  // namespace
}  // namespace fl
