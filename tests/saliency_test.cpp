#include "featurelines/saliency.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "featurelines/errors.h"
#include "test_util.h"

namespace fl {
namespace {

std::vector<Saliency> classify(const TriMesh& m, double phi) {
  const NormalTensorResult t = normal_tensors(m, face_geometry(m).normals);
  return classify_saliency(decompose_tensors(t.tensors, t.orientation), {phi});
}

TEST(Saliency, EpsilonInvertsEquation3) {
  for (double phi : {3.0, 10.0, 45.0, 90.0, 150.0}) {
    const double eps = saliency_epsilon(phi);
    EXPECT_NEAR(2.0 * std::atan(1.0 / std::sqrt(eps + 1.0)) * 180.0 / std::numbers::pi, phi, 1e-9);
  }
  // The paper: "ε ≈ 100 is correspondent to having set a crease angle to 10 degrees".
  EXPECT_NEAR(saliency_epsilon(10.0), 129.6, 0.1);
  EXPECT_NEAR(saliency_epsilon(45.0), 4.8284, 1e-4);
  EXPECT_THROW(saliency_epsilon(0.0), InvalidInput);
  EXPECT_THROW(saliency_epsilon(180.0), InvalidInput);
}

TEST(Saliency, CubeFacesEdgesCorners) {
  const int n = 5;
  const TriMesh m = test::mesh_of(generate_cube(1.0, n));
  const auto s = classify(m, 45.0);
  int counts[3] = {0, 0, 0};
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    const Eigen::Vector3d p = m.position(v);
    const int on = (std::abs(std::abs(p.x()) - 0.5) < 1e-9) + (std::abs(std::abs(p.y()) - 0.5) < 1e-9) +
                   (std::abs(std::abs(p.z()) - 0.5) < 1e-9);
    const Saliency expected = on == 3 ? Saliency::corner : on == 2 ? Saliency::crease : Saliency::surface;
    EXPECT_EQ(s[v], expected) << "vertex " << v;
    ++counts[int(s[v])];
  }
  EXPECT_EQ(counts[2], 8);
  EXPECT_EQ(counts[1], 12 * (n - 1));
  EXPECT_EQ(counts[0], 6 * (n - 1) * (n - 1));
}

// A plane folded along x = 0 by a turning angle θ (the angle between the two face normals).
TriMesh folded_plane(double theta_deg) {
  GeneratedMesh g = generate_plane(10, 2.0);
  const double t = std::tan(theta_deg * std::numbers::pi / 180.0);
  for (std::size_t v = 0; v < g.n_vertices(); ++v)
    if (g.positions[3 * v] > 0) g.positions[3 * v + 2] = g.positions[3 * v] * t;
  return test::mesh_of(g);
}

TEST(Saliency, FoldIsACreaseOnlyAboveTheCreaseAngle) {
  for (double theta : {15.0, 30.0, 60.0, 70.0}) {
    const TriMesh m = folded_plane(theta);
    const auto s = classify(m, 45.0);
    for (std::size_t v = 0; v < m.n_vertices(); ++v) {
      const Eigen::Vector3d p = m.position(v);
      if (m.is_boundary[v]) continue;
      const bool on_fold = std::abs(p.x()) < 1e-9;
      const Saliency expected = on_fold && theta > 45.0 ? Saliency::crease : Saliency::surface;
      EXPECT_EQ(s[v], expected) << "theta " << theta << " vertex " << v;
    }
  }
  // The same 30° fold is a crease for a crease angle of 20°.
  const TriMesh m = folded_plane(30.0);
  const auto s = classify(m, 20.0);
  for (std::size_t v = 0; v < m.n_vertices(); ++v)
    if (!m.is_boundary[v] && std::abs(m.position(v).x()) < 1e-9) {
      EXPECT_EQ(s[v], Saliency::crease);
    }
}

}  // namespace
}  // namespace fl
