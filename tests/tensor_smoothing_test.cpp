#include "featurelines/tensor_smoothing.h"

#include <gtest/gtest.h>

#include <cmath>

#include "featurelines/errors.h"
#include "featurelines/pipeline.h"
#include "test_util.h"

namespace fl {
namespace {
using test::at;

// Where a vertex of the [-1,1]^3 cube lies: its exact face normal if it is at least `margin`
// away from every edge, else zero; and whether it sits exactly on an edge (before noise).
struct CubeVertex {
  Eigen::Vector3d face_normal = Eigen::Vector3d::Zero();
  bool on_edge = false;
};
CubeVertex classify_cube_vertex(const Eigen::Vector3d& p, double margin) {
  CubeVertex c;
  int extreme = 0, axis = -1;
  for (int k = 0; k < 3; ++k)
    if (std::abs(std::abs(p[k]) - 1.0) < 1e-9) ++extreme, axis = k;
  c.on_edge = extreme >= 2;
  if (extreme == 1) {
    bool far = true;
    for (int k = 0; k < 3; ++k)
      if (k != axis && std::abs(p[k]) > 1.0 - margin) far = false;
    if (far) c.face_normal[axis] = p[axis] > 0 ? 1.0 : -1.0;
  }
  return c;
}

TEST(TensorSmoothing, NoisyCubeNormalsApproachTheFacesAndEdgesStayCreases) {
  GeneratedMesh clean = generate_cube(2.0, 16);
  GeneratedMesh noisy = clean;
  add_noise(noisy, 0.15, 3);
  const TriMesh m = test::mesh_of(noisy);
  const ExtractResult raw = extract(m, ExtractParams{});
  const ExtractResult smoothed = extract(m, ExtractParams::noisy());
  double raw_err = 0, smooth_err = 0;
  int interior = 0, edge = 0, edge_crease = 0, interior_surface = 0;
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    const CubeVertex c = classify_cube_vertex(test::at(clean.positions, v), 3 * clean.mean_edge_length);
    if (c.on_edge) {
      ++edge;
      edge_crease += smoothed.saliency[v] != Saliency::surface;
    }
    if (c.face_normal.squaredNorm() == 0) continue;
    ++interior;
    raw_err += std::acos(std::min(1.0, at(raw.frames.e1, v).dot(c.face_normal)));
    smooth_err += std::acos(std::min(1.0, at(smoothed.frames.e1, v).dot(c.face_normal)));
    interior_surface += smoothed.saliency[v] == Saliency::surface;
  }
  ASSERT_GT(interior, 400);
  // Face-interior normals: the mean angular error at least halves (measured: about 5x).
  EXPECT_LT(smooth_err, 0.5 * raw_err);
  EXPECT_GT(double(interior_surface) / interior, 0.99);
  // Vertices on the exact edges stay creases (or corners) on the noisy path.
  EXPECT_GT(double(edge_crease) / edge, 0.9);
}

TEST(TensorSmoothing, PlaneIsAFixedPointAndZeroIterationsChangeNothing) {
  const TriMesh m = test::mesh_of(generate_plane(12, 2.0));
  const NormalTensorResult t = normal_tensors(m, face_geometry(m).normals);
  std::vector<double> a = t.tensors;
  const RingAdjacency ring = ring_adjacency(m, 2);
  smooth_tensors(m, ring, a, t.orientation, {0, 2});
  EXPECT_EQ(a, t.tensors);
  smooth_tensors(m, ring, a, t.orientation, {10, 2});
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], t.tensors[i], 1e-12);
}

TEST(TensorSmoothing, RejectsBadParameters) {
  const TriMesh m = test::mesh_of(generate_plane(2, 1.0));
  const NormalTensorResult t = normal_tensors(m, face_geometry(m).normals);
  std::vector<double> a = t.tensors;
  const RingAdjacency ring = ring_adjacency(m, 1);
  EXPECT_THROW(smooth_tensors(m, ring, a, t.orientation, {-1, 2}), InvalidInput);
  EXPECT_THROW(smooth_tensors(m, ring, a, t.orientation, {1, 0}), InvalidInput);
}

}  // namespace
}  // namespace fl
