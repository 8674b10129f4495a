#pragma once
// Internals shared by generate.cpp and generate_parts.cpp (not installed).
#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "featurelines/generate.h"

namespace fl::detail {

// Uniform double in [0, 1) from the top 53 bits: the same stream on every platform, unlike
// std::uniform_real_distribution whose algorithm the standard leaves open.
inline double unit_double(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

// Collects patches (grids of points) and welds coincident points afterwards, so that patches
// computed by different formulas still share their boundary vertices.
class MeshBuilder {
 public:
  std::uint32_t add_point(const Eigen::Vector3d& p);
  // points[j * nu + i], i < nu, j < nv. Cell (i, j) becomes (a,b,c), (a,c,d) with a = (i,j),
  // b = (i+1,j), c = (i+1,j+1), d = (i,j+1), i.e. split along the (i,j)–(i+1,j+1) diagonal;
  // the normal is along ∂u × ∂v (or its opposite when flip).
  void add_grid(const std::vector<Eigen::Vector3d>& points, int nu, int nv, bool wrap_u,
                bool wrap_v, bool flip = false);
  void add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c);
  // Welds points closer than tol, drops faces that became degenerate, compacts the vertices.
  void finish(double tol, std::vector<double>& positions, std::vector<std::uint32_t>& triangles);

 private:
  std::vector<Eigen::Vector3d> points_;
  std::vector<std::uint32_t> triangles_;
};

// Samples a curve c(t), t ∈ [0, 1], whose mesh vertices (aligned mode) sit at t = k/n_mesh:
// n_mesh·m segments with m chosen so that consecutive points are ≤ 0.25 ē apart; the mesh's
// samples are therefore among the truth points.
std::vector<Eigen::Vector3d> sample_curve(const std::function<Eigen::Vector3d(double)>& c,
                                          int n_mesh, double length, double ebar, bool closed);

FeatureLine make_line(int id, LineCause cause, LineKind kind, bool closed,
                      std::vector<Eigen::Vector3d> points);

// Fills mesh.face_truth with classify(centroid) for every triangle (truth faces by centroid).
void label_faces(GeneratedMesh& mesh, const std::function<int(const Eigen::Vector3d&)>& classify);

// Truth-face constructors (model units).
TruthFace plane_face(int id, const Eigen::Vector3d& normal, const Eigen::Vector3d& point);
TruthFace cylinder_face(int id, const Eigen::Vector3d& axis, const Eigen::Vector3d& point, double r);
TruthFace sphere_face(int id, const Eigen::Vector3d& centre, double r);
TruthFace torus_face(int id, const Eigen::Vector3d& axis, const Eigen::Vector3d& centre, double R,
                     double r);

// Fills mean_edge_length (and nothing else) from the arrays.
void finish_common(GeneratedMesh& mesh);

GeneratedMesh generate_rounded_box(const PartParams& params);
GeneratedMesh generate_inflection(const PartParams& params);
GeneratedMesh generate_revolved(const PartParams& params);
GeneratedMesh generate_cube_part(const PartParams& params);

}  // namespace fl::detail
