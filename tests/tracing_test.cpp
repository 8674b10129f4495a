#include "featurelines/tracing.h"

#include <gtest/gtest.h>

#include <cmath>

#include "featurelines/evaluate.h"
#include "featurelines/pipeline.h"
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
