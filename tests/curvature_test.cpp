#include "featurelines/curvature.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>

#include "featurelines/pipeline.h"
#include "test_util.h"

namespace fl {
namespace {
using test::at;

Curvatures curvatures_of(const TriMesh& m, const ExtractParams& p = {}) {
  return extract(m, p).curvature;
}

// Eq. (6) of the paper: max_n |x_n − x̃_n| / max_n |x̃_n|.
double max_relative_error(const std::vector<double>& x, const std::vector<double>& truth) {
  double scale = 0, err = 0;
  for (double t : truth) scale = std::max(scale, std::abs(t));
  for (std::size_t i = 0; i < x.size(); ++i) err = std::max(err, std::abs(x[i] - truth[i]));
  return err / scale;
}

struct HK {
  std::vector<double> h, k;
};
HK mean_gaussian(const Curvatures& c) {
  HK r;
  for (std::size_t v = 0; v < c.k1.size(); ++v) {
    r.h.push_back(0.5 * (c.k1[v] + c.k2[v]));
    r.k.push_back(c.k1[v] * c.k2[v]);
  }
  return r;
}

TEST(Curvature, PlaneIsFlat) {
  const TriMesh m = test::mesh_of(generate_plane(10, 3.0));
  const Curvatures c = curvatures_of(m);
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    EXPECT_NEAR(c.k1[v], 0.0, 1e-9);
    EXPECT_NEAR(c.k2[v], 0.0, 1e-9);
  }
}

TEST(Curvature, SphereAtEveryScaleIsUmbilicWithPositiveSign) {
  // CGAL's scale sweep: the estimate must scale exactly as 1/length.
  for (double scale : {1e-3, 1.0, 1e3}) {
    GeneratedMesh g = generate_sphere(1.0, 4);
    test::transform(g, test::some_rotation(), scale, Eigen::Vector3d(3, -2, 1) * scale);
    const Curvatures c = curvatures_of(test::mesh_of(g));
    for (std::size_t v = 0; v < c.k1.size(); ++v) {
      // 1-ring least squares on an icosphere of 2562 vertices: within 0.5% (measured 1e-5).
      EXPECT_NEAR(c.k1[v] * scale, 1.0, 5e-3);
      EXPECT_NEAR(c.k2[v] * scale, 1.0, 5e-3);
    }
  }
}

TEST(Curvature, InsideOutSphereIsConcave) {
  GeneratedMesh g = generate_sphere(2.0, 3);
  flip_orientation(g);
  const Curvatures c = curvatures_of(test::mesh_of(g));
  for (std::size_t v = 0; v < c.k1.size(); ++v) {
    EXPECT_NEAR(c.k1[v], -0.5, 0.5 * 5e-3);
    EXPECT_NEAR(c.k2[v], -0.5, 0.5 * 5e-3);
  }
}

TEST(Curvature, CylinderHasOneCurvatureAndE3AlongTheAxis) {
  for (bool inside_out : {false, true}) {
    GeneratedMesh g = generate_cylinder(0.5, 3.0, 64, 40);
    if (inside_out) flip_orientation(g);
    const TriMesh m = test::mesh_of(g);
    const Curvatures c = curvatures_of(m);
    const double sign = inside_out ? -1.0 : 1.0;
    int checked = 0;
    for (std::size_t v = 0; v < m.n_vertices(); ++v) {
      if (m.is_boundary[v]) continue;
      bool next_to_boundary = false;
      for (std::uint32_t u : m.neighbours_of(v)) next_to_boundary |= m.is_boundary[u] != 0;
      if (next_to_boundary) continue;
      ++checked;
      // Chord error of a 64-gon: the circumscribed circle is within 0.2% of r.
      EXPECT_NEAR(c.k1[v], sign * 2.0, 2.0 * 0.01);
      EXPECT_NEAR(c.k2[v], 0.0, 2.0 * 0.01);
      EXPECT_GT(std::abs(at(c.d2, v).z()), 0.999);  // k2 direction = the axis
      EXPECT_LT(std::abs(at(c.d1, v).z()), 0.05);
    }
    EXPECT_GT(checked, 64 * 30);
  }
}

TEST(Curvature, CleanTorusMatchesTheAnalyticMeanAndGaussianCurvature) {
  const GeneratedMesh g = generate_torus();
  const TriMesh m = test::mesh_of(g);
  const HK ours = mean_gaussian(curvatures_of(m));
  // Measured 0.0015 / 0.0034 (Table 2 of the paper: 0.0572 / 0.359). The 1-ring least-squares
  // gradient is second-order accurate on a symmetric grid; 0.01 leaves a 3x margin.
  EXPECT_LT(max_relative_error(ours.h, g.mean_curvature), 0.01);
  EXPECT_LT(max_relative_error(ours.k, g.gaussian_curvature), 0.01);
}

TEST(Curvature, NoisyTorusBeatsThePaperAndMeyerTenfold) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    GeneratedMesh g = generate_torus();
    add_noise(g, 0.1, seed);
    const TriMesh m = test::mesh_of(g);
    const HK ours = mean_gaussian(curvatures_of(m, ExtractParams::noisy()));
    const MeyerCurvatures meyer = meyer_curvatures(m);
    const double h = max_relative_error(ours.h, g.mean_curvature);
    const double k = max_relative_error(ours.k, g.gaussian_curvature);
    EXPECT_LT(h, 0.585) << "seed " << seed;  // the paper's Table 2, noisy mesh
    EXPECT_LT(k, 1.267) << "seed " << seed;
    EXPECT_LT(10 * h, max_relative_error(meyer.mean, g.mean_curvature)) << "seed " << seed;
    EXPECT_LT(10 * k, max_relative_error(meyer.gaussian, g.gaussian_curvature)) << "seed " << seed;
  }
}

TEST(Curvature, MeyerOperatorsOnTheCleanTorus) {
  // The baseline itself must be right: libigl's Meyer operators give 0.0024 / 0.0024 here.
  const GeneratedMesh g = generate_torus();
  const MeyerCurvatures meyer = meyer_curvatures(test::mesh_of(g));
  EXPECT_LT(max_relative_error(meyer.mean, g.mean_curvature), 0.005);
  EXPECT_LT(max_relative_error(meyer.gaussian, g.gaussian_curvature), 0.005);
}

TEST(Curvature, RotationAndVertexPermutationDoNotChangeTheResult) {
  GeneratedMesh g = generate_torus({2.0, 0.7, 48, 24});
  const Curvatures base = curvatures_of(test::mesh_of(g));
  GeneratedMesh r = g;
  test::transform(r, test::some_rotation(), 1.0);
  const Curvatures rotated = curvatures_of(test::mesh_of(r));
  // Reverse the vertex order (and remap faces): each vertex must keep its values.
  GeneratedMesh p = g;
  const std::size_t nv = g.n_vertices();
  for (std::size_t v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k) p.positions[3 * (nv - 1 - v) + k] = g.positions[3 * v + k];
  for (auto& i : p.triangles) i = static_cast<std::uint32_t>(nv - 1 - i);
  const Curvatures permuted = curvatures_of(test::mesh_of(p));
  for (std::size_t v = 0; v < nv; ++v) {
    EXPECT_NEAR(rotated.k1[v], base.k1[v], 1e-9);
    EXPECT_NEAR(rotated.k2[v], base.k2[v], 1e-9);
    EXPECT_NEAR(permuted.k1[nv - 1 - v], base.k1[v], 1e-9);
  }
}

TEST(Curvature, SameOutputForAnyThreadCount) {
  GeneratedMesh g = generate_torus();
  add_noise(g, 0.1, 7);
  const TriMesh m = test::mesh_of(g);
  ExtractResult one, two;
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 1);
    one = extract(m, ExtractParams::noisy());
  }
  {
    tbb::global_control c(tbb::global_control::max_allowed_parallelism, 2);
    two = extract(m, ExtractParams::noisy());
  }
  EXPECT_EQ(one.curvature.k1, two.curvature.k1);  // bitwise
  EXPECT_EQ(one.curvature.k2, two.curvature.k2);
  EXPECT_EQ(one.frames.e1, two.frames.e1);
  EXPECT_EQ(one.detection.feature, two.detection.feature);
  ASSERT_EQ(one.tracing.lines.size(), two.tracing.lines.size());
  for (std::size_t i = 0; i < one.tracing.lines.size(); ++i)
    EXPECT_EQ(one.tracing.lines[i].points, two.tracing.lines[i].points);
}

}  // namespace
}  // namespace fl
