// Eq. (1) of the paper: the normal (voting) tensor of each vertex, with Nelson Max's weights.
// Max's weight sin(α)/(|a||b|) = |a×b| / (|a|²|b|²) is exact for vertices on a sphere and, unlike
// area weights, lets small faces near a vertex count as much as large ones further away.
#include "featurelines/normal_tensor.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>

#include "detail/huge_pages.h"
namespace fl {

namespace {

// Eq. (1) at vertex v into t (6 values) and, when weighted, its Max normal into o (3 values);
// both left as they are (zero) for a vertex without weighted faces. normal(f) is f's unit normal.
template <class FaceNormal>
void tensor_at(const TriMesh& mesh, std::size_t v, FaceNormal&& normal, double* t, double* o) {
  Eigen::Matrix3d a = Eigen::Matrix3d::Zero();
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  double weight_sum = 0.0;
  const Eigen::Vector3d p = mesh.position(v);
  for (std::uint32_t f : mesh.faces_of(v)) {
    int i = 0;
    while (mesh.corner(f, i) != v) ++i;
    const Eigen::Vector3d ea = mesh.position(mesh.corner(f, (i + 1) % 3)) - p;
    const Eigen::Vector3d eb = mesh.position(mesh.corner(f, (i + 2) % 3)) - p;
    const double la2 = ea.squaredNorm(), lb2 = eb.squaredNorm();
    if (la2 == 0.0 || lb2 == 0.0) continue;
    const double w = ea.cross(eb).norm() / (la2 * lb2);
    const Eigen::Vector3d n = normal(f);
    a.noalias() += w * n * n.transpose();
    sum += w * n;
    weight_sum += w;
  }
  if (weight_sum <= 0.0) return;
  a /= weight_sum;
  t[0] = a(0, 0), t[1] = a(0, 1), t[2] = a(0, 2), t[3] = a(1, 1), t[4] = a(1, 2), t[5] = a(2, 2);
  const double len = sum.norm();
  if (len > 0)
    for (int k = 0; k < 3; ++k) o[k] = sum[k] / len;
}

}  // namespace

NormalTensorResult normal_tensors(const TriMesh& mesh, const std::vector<double>& face_normals) {
  const std::size_t nv = mesh.n_vertices();
  NormalTensorResult r;
  detail::assign_huge(r.tensors, kTensorStride * nv, 0.0);
  detail::assign_huge(r.orientation, 3 * nv, 0.0);
  auto normal = [&](std::uint32_t f) {
    return Eigen::Vector3d(face_normals[3 * f], face_normals[3 * f + 1], face_normals[3 * f + 2]);
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v)
      tensor_at(mesh, v, normal, &r.tensors[kTensorStride * v], &r.orientation[3 * v]);
  });
  return r;
}

namespace {

// One vertex of decompose_tensors() (tensor t, orientation entry v), into entry `slot` of fr; the solver is passed in so that it is
// allocated once per task.
void decompose_one(const double* t, const std::vector<double>& orientation,
                   std::size_t v, std::size_t slot,
                   Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>& solver, TensorFrames& fr) {
  Eigen::Matrix3d a;
  a << t[0], t[1], t[2], t[1], t[3], t[4], t[2], t[4], t[5];
  const Eigen::Vector3d o(orientation[3 * v], orientation[3 * v + 1], orientation[3 * v + 2]);
  if (a.trace() <= 0.0) {  // isolated vertex: keep a valid frame so outputs stay finite
    fr.e1[3 * slot + 2] = 1.0, fr.e2[3 * slot] = 1.0, fr.e3[3 * slot + 1] = 1.0;
    return;
  }
  // The iterative solver rather than computeDirect(): the closed form loses accuracy when
  // two eigenvalues nearly coincide (σ2 ≈ σ3 ≈ 0 on every flat vertex).
  solver.compute(a);
  // Eigen sorts eigenvalues in increasing order: column 2 is E1.
  Eigen::Vector3d e1 = solver.eigenvectors().col(2);
  Eigen::Vector3d e2 = solver.eigenvectors().col(1);
  if (e1.dot(o) < 0) e1 = -e1;
  const Eigen::Vector3d e3 = e1.cross(e2);
  for (int k = 0; k < 3; ++k) {
    fr.sigma[3 * slot + k] = std::max(0.0, solver.eigenvalues()[2 - k]);
    fr.e1[3 * slot + k] = e1[k];
    fr.e2[3 * slot + k] = e2[k];
    fr.e3[3 * slot + k] = e3[k];
  }
}

TensorFrames zero_frames(std::size_t nv) {
  TensorFrames fr;
  detail::assign_huge(fr.sigma, 3 * nv, 0.0);
  detail::assign_huge(fr.e1, 3 * nv, 0.0);
  detail::assign_huge(fr.e2, 3 * nv, 0.0);
  detail::assign_huge(fr.e3, 3 * nv, 0.0);
  return fr;
}

}  // namespace

TensorFrames decompose_tensors(const std::vector<double>& tensors,
                               const std::vector<double>& orientation) {
  const std::size_t nv = tensors.size() / kTensorStride;
  TensorFrames fr = zero_frames(nv);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv), [&](const auto& range) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
    for (std::size_t v = range.begin(); v != range.end(); ++v)
      decompose_one(&tensors[kTensorStride * v], orientation, v, v, solver, fr);
  });
  return fr;
}

std::vector<double> tensor_eigenvalues(const std::vector<double>& tensors) {
  const std::size_t nv = tensors.size() / kTensorStride;
  std::vector<double> sigma;
  detail::assign_huge(sigma, 3 * nv, 0.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv), [&](const auto& range) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      const double* t = &tensors[kTensorStride * v];
      Eigen::Matrix3d a;
      a << t[0], t[1], t[2], t[1], t[3], t[4], t[2], t[4], t[5];
      if (a.trace() <= 0.0) continue;
      // The closed form (trigonometric roots of the characteristic cubic), 4-5× faster than
      // the iterative solver. It is accurate to rounding for distinct eigenvalues and loses
      // about half the digits (~4e-9 of the trace) at double or triple ones, which is where
      // Eq. (2) is farthest from a class boundary: σ2 = σ3 (flat: surface wins by σ1 − σ2),
      // σ1 = σ2 (edge: crease by ε σ2), all equal (corner by ε σ3). Tested to classify as the
      // iterative σ does; the eigenvectors, which the closed form gets wrong there, are not
      // computed.
      solver.computeDirect(a, Eigen::EigenvaluesOnly);
      for (int k = 0; k < 3; ++k) sigma[3 * v + k] = std::max(0.0, solver.eigenvalues()[2 - k]);
    }
  });
  return sigma;
}

TensorFrames decompose_tensors(const std::vector<double>& tensors,
                               const std::vector<double>& orientation,
                               std::span<const std::uint32_t> vertices) {
  TensorFrames fr = zero_frames(vertices.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, vertices.size(), 256), [&](const auto& range) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
    for (std::size_t i = range.begin(); i != range.end(); ++i)
      decompose_one(&tensors[kTensorStride * vertices[i]], orientation, vertices[i], i, solver, fr);
  });
  return fr;
}

TensorFrames unsmoothed_frames(const TriMesh& mesh, const std::vector<double>& orientation,
                               std::span<const std::uint32_t> vertices) {
  TensorFrames fr = zero_frames(vertices.size());
  // face_geometry()'s unit normal, by the same operations.
  auto normal = [&](std::uint32_t f) {
    const Eigen::Vector3d n = mesh.face_cross(f);
    const double len = n.norm();
    return len > 0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, vertices.size(), 256), [&](const auto& range) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver;
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      double t[kTensorStride] = {}, unused[3];
      tensor_at(mesh, vertices[i], normal, t, unused);
      decompose_one(t, orientation, vertices[i], i, solver, fr);
    }
  });
  return fr;
}

}  // namespace fl
