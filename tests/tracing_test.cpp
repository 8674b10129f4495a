#include "featurelines/tracing.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "featurelines/evaluate.h"
#include "featurelines/pipeline.h"
#include "featurelines/tensor_smoothing.h"
#include "test_util.h"

namespace fl {
namespace {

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
  PartParams pp;
  pp.tess = Tessellation::irregular;
  GeneratedMesh g = generate_part("rounded-box", pp);
  add_noise(g, 0.1, 3);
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
      localisation_vertices(m, r.frames, r.curvature, r.detection, params.tracing);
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
      trace_lines(m, r.frames, r.saliency, r.curvature, r.detection, params.tracing, &whole);
  ASSERT_EQ(a.lines.size(), r.tracing.lines.size());
  for (std::size_t i = 0; i < a.lines.size(); ++i) EXPECT_EQ(a.lines[i].points, r.tracing.lines[i].points);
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
