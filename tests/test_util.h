#pragma once
// Small helpers shared by the stage tests: meshes from the generator, rotations, thread control.
#include <Eigen/Geometry>
#include <vector>

#include "featurelines/generate.h"
#include "featurelines/mesh.h"

namespace fl::test {

inline TriMesh mesh_of(const GeneratedMesh& g) { return build_mesh(g.positions, g.triangles); }

//! A generated part on the irregular tessellation ("like a scan") with noise F = \p noise.
inline GeneratedMesh noisy_part(const char* name, double noise, std::uint64_t seed,
                                double resolution = 16.0) {
  PartParams pp;
  pp.tess = Tessellation::irregular;
  pp.resolution = resolution;
  GeneratedMesh g = generate_part(name, pp);
  if (noise > 0) add_noise(g, noise, seed);
  return g;
}

inline Eigen::Vector3d at(const std::vector<double>& a, std::size_t v) {
  return {a[3 * v], a[3 * v + 1], a[3 * v + 2]};
}

//! Applies p ↦ s·R·p + t to every position.
inline void transform(GeneratedMesh& g, const Eigen::Matrix3d& r, double scale,
                      const Eigen::Vector3d& shift = Eigen::Vector3d::Zero()) {
  for (std::size_t v = 0; v < g.n_vertices(); ++v) {
    const Eigen::Vector3d p = scale * (r * at(g.positions, v)) + shift;
    for (int k = 0; k < 3; ++k) g.positions[3 * v + k] = p[k];
  }
  g.mean_edge_length *= scale;
}

inline Eigen::Matrix3d some_rotation() {
  return (Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()) *
          Eigen::AngleAxisd(-1.1, Eigen::Vector3d::UnitY()))
      .toRotationMatrix();
}

}  // namespace fl::test
