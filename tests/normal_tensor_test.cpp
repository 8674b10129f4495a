#include "featurelines/normal_tensor.h"

#include <gtest/gtest.h>

#include <cmath>

#include "featurelines/saliency.h"
#include "test_util.h"

namespace fl {
namespace {
using test::at;

TEST(NormalTensor, ClosedFormEigenvaluesMatchTheDecomposition) {
  // tensor_eigenvalues() feeds Eq. (2) on the noisy path: the same classes, including the
  // triple eigenvalue of cube corners, the double one of cube edges and flat vertices, where
  // the closed form is least accurate (~4e-9 of the trace there, rounding elsewhere).
  GeneratedMesh noisy = generate_part("rounded-box", {});
  add_noise(noisy, 0.1, 2);
  for (const GeneratedMesh& g : {generate_cube(2.0, 6), generate_sphere(1.0, 3), noisy}) {
    const TriMesh m = test::mesh_of(g);
    const NormalTensorResult t = normal_tensors(m, face_geometry(m).normals);
    const TensorFrames f = decompose_tensors(t.tensors, t.orientation);
    TensorFrames direct;
    direct.sigma = tensor_eigenvalues(t.tensors);
    ASSERT_EQ(direct.sigma.size(), f.sigma.size());
    for (std::size_t i = 0; i < f.sigma.size(); ++i) EXPECT_NEAR(direct.sigma[i], f.sigma[i], 1e-7);
    EXPECT_EQ(classify_saliency(direct), classify_saliency(f));
  }
}

TEST(NormalTensor, UnsmoothedFramesAtListedVerticesAreTheWholePassValues) {
  // The noisy path recomputes the unsmoothed frames around its C1 points instead of keeping
  // every tensor: the same bits as the whole mesh's tensors decomposed at those vertices.
  GeneratedMesh noisy = generate_part("rounded-box", {});
  add_noise(noisy, 0.3, 5);
  for (const GeneratedMesh& g : {generate_cube(2.0, 6), noisy}) {
    const TriMesh m = test::mesh_of(g);
    const NormalTensorResult t = normal_tensors(m, face_geometry(m).normals);
    const TensorFrames whole = decompose_tensors(t.tensors, t.orientation);
    std::vector<std::uint32_t> listed;
    for (std::uint32_t v = 3; v < m.n_vertices(); v += 7) listed.push_back(v);
    ASSERT_GT(listed.size(), 20u);
    const TensorFrames part = unsmoothed_frames(m, t.orientation, listed);
    ASSERT_EQ(part.e1.size(), 3 * listed.size());
    for (std::size_t i = 0; i < listed.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const std::size_t w = 3 * std::size_t(listed[i]) + k, p = 3 * i + k;
        EXPECT_EQ(part.sigma[p], whole.sigma[w]);
        EXPECT_EQ(part.e1[p], whole.e1[w]);
        EXPECT_EQ(part.e2[p], whole.e2[w]);
        EXPECT_EQ(part.e3[p], whole.e3[w]);
      }
  }
}

TEST(NormalTensor, PlaneIsRankOneAlongTheNormal) {
  const TriMesh m = test::mesh_of(generate_plane(8, 2.0));
  const NormalTensorResult t = normal_tensors(m, face_geometry(m).normals);
  const TensorFrames f = decompose_tensors(t.tensors, t.orientation);
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    EXPECT_NEAR(f.sigma[3 * v], 1.0, 1e-12);
    EXPECT_NEAR(f.sigma[3 * v + 1], 0.0, 1e-12);
    EXPECT_NEAR(at(f.e1, v).z(), 1.0, 1e-12);  // oriented like the faces (+z)
  }
}

TEST(NormalTensor, CubeEdgesAndCornersSplitTheTraceEvenly) {
  // Max's weights give each side of a cube edge the same total weight (1/h² for a right
  // corner or two 45° corners), so σ = (½, ½, 0) on edges and (⅓, ⅓, ⅓) on corners, whatever
  // the diagonal of the grid cells.
  const int n = 6;
  const GeneratedMesh g = generate_cube(2.0, n);
  const TriMesh m = test::mesh_of(g);
  const NormalTensorResult t = normal_tensors(m, face_geometry(m).normals);
  const TensorFrames f = decompose_tensors(t.tensors, t.orientation);
  int corners = 0, edges = 0;
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    const Eigen::Vector3d p = m.position(v);
    const int on = (std::abs(std::abs(p.x()) - 1) < 1e-9) + (std::abs(std::abs(p.y()) - 1) < 1e-9) +
                   (std::abs(std::abs(p.z()) - 1) < 1e-9);
    if (on == 3) {
      ++corners;
      for (int k = 0; k < 3; ++k) EXPECT_NEAR(f.sigma[3 * v + k], 1.0 / 3.0, 1e-9);
      EXPECT_GT(at(f.e1, v).dot(p), 0.0);
    } else if (on == 2) {
      ++edges;
      EXPECT_NEAR(f.sigma[3 * v], 0.5, 1e-9);
      EXPECT_NEAR(f.sigma[3 * v + 1], 0.5, 1e-9);
      EXPECT_NEAR(f.sigma[3 * v + 2], 0.0, 1e-9);
      // E3 runs along the edge: along the one axis on which the vertex is not extreme.
      const Eigen::Vector3d e3 = at(f.e3, v);
      const int free_axis = std::abs(std::abs(p.x()) - 1) > 1e-9 ? 0 : (std::abs(std::abs(p.y()) - 1) > 1e-9 ? 1 : 2);
      EXPECT_NEAR(std::abs(e3[free_axis]), 1.0, 1e-9);
    }
  }
  EXPECT_EQ(corners, 8);
  EXPECT_EQ(edges, 12 * (n - 1));
}

TEST(NormalTensor, MaxNormalIsExactOnASphereAndE1FollowsOrientation) {
  // Max (1999): the weights sin α/(|a||b|) give the exact normal for vertices on a sphere.
  GeneratedMesh g = generate_sphere(1.5, 3);
  {
    const TriMesh m = test::mesh_of(g);
    const NormalTensorResult t = normal_tensors(m, face_geometry(m).normals);
    const TensorFrames f = decompose_tensors(t.tensors, t.orientation);
    for (std::size_t v = 0; v < m.n_vertices(); ++v) {
      const Eigen::Vector3d radial = m.position(v).normalized();
      EXPECT_NEAR(at(t.orientation, v).dot(radial), 1.0, 1e-9);
      EXPECT_GT(at(f.e1, v).dot(radial), 0.999);
    }
  }
  flip_orientation(g);
  const TriMesh m = test::mesh_of(g);
  const NormalTensorResult t = normal_tensors(m, face_geometry(m).normals);
  const TensorFrames f = decompose_tensors(t.tensors, t.orientation);
  for (std::size_t v = 0; v < m.n_vertices(); ++v)
    EXPECT_LT(at(f.e1, v).dot(m.position(v).normalized()), -0.999);
}

}  // namespace
}  // namespace fl
