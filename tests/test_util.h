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

//! A part as `featurelines generate NAME --tess irregular --noise NOISE --seed SEED` makes it:
//! the noise's seed derived from the tessellation's (the same seed would repeat the jitter's
//! random numbers as noise).
inline GeneratedMesh cli_part(const char* name, double noise, std::uint64_t seed) {
  PartParams pp;
  pp.tess = Tessellation::irregular;
  pp.seed = seed;
  GeneratedMesh g = generate_part(name, pp);
  if (noise > 0) add_noise(g, noise, seed ^ 0x9e3779b97f4a7c15ull);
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

// A flat n × n grid of unit cells in z = 0 (ē ≈ 1.14 with the diagonals), vertex (i, j) = i + n·j.
inline TriMesh flat_grid(int n) {
  std::vector<double> p;
  std::vector<std::uint32_t> t;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) p.insert(p.end(), {double(i), double(j), 0.0});
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const std::uint32_t a = std::uint32_t(i + n * j), b = a + 1, c = a + std::uint32_t(n), d = c + 1;
      t.insert(t.end(), {a, b, d, a, d, c});
    }
  return build_mesh(p, t);
}

}  // namespace fl::test
