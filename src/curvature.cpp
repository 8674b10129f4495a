// Eq. (4): principal curvatures from the normal tensor's eigenvectors.
//
// The normal gradient comes from least squares over the ring (ref. [4]): every neighbour n'
// gives one equation ∇Nᵀ·d̂ = ΔN/|d|, with d the edge V_n' − V_n projected on the tangent plane
// and both sides divided by |d| (the "normalised difference vectors", so near and far
// neighbours count alike). The additional condition ∇Nᵀ·N = 0 makes the 3×3 normal equations
// regular; since every projected d is orthogonal to N it decouples exactly, which lets us solve
// the equivalent 2×2 problem directly in the tangent basis (E2, E3): S = C M⁻¹ with
// M = Σ a aᵀ, C = Σ b aᵀ, a = (d̂·E2, d̂·E3), b = (ΔN̂·E2, ΔN̂·E3). That is Eq. (4) without
// forming the 3×3 gradient.
#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "detail/huge_pages.h"
#include "featurelines/curvature.h"
#include "featurelines/errors.h"

namespace fl {
namespace {

Eigen::Vector3d vec(const std::vector<double>& a, std::size_t v) {
  return {a[3 * v], a[3 * v + 1], a[3 * v + 2]};
}
void store(std::vector<double>& a, std::size_t v, const Eigen::Vector3d& x) {
  a[3 * v] = x[0], a[3 * v + 1] = x[1], a[3 * v + 2] = x[2];
}

// Eq. (4) at vertex v; writes only entry o of c. slot(u) is u's entry in frames (the identity
// for the whole pass); ring.of(v) is v's ring (a RingAdjacency, or one gathered ring).
template <class Ring, class Slot>
void curvature_at(const TriMesh& mesh, const Ring& ring, const TensorFrames& frames,
                  Slot&& slot, const std::vector<Saliency>& saliency,
                  const CurvatureParams& params, std::size_t v, std::size_t o, Curvatures& c) {
  const std::size_t fv = slot(v);
  const Eigen::Vector3d n = vec(frames.e1, fv), t = vec(frames.e2, fv), b = vec(frames.e3, fv);
  store(c.d1, o, t);
  store(c.d2, o, b);
  if (mesh.is_isolated(v)) {
    c.degenerate[o] = 1;
    return;
  }
  const bool surface = saliency[v] == Saliency::surface;
  if (!surface) c.near_sharp[o] = 1;
  const Eigen::Vector3d p = mesh.position(v);
  Eigen::Matrix2d m = Eigen::Matrix2d::Zero(), cb = Eigen::Matrix2d::Zero();
  for (std::uint32_t u : ring.of(v)) {
    if (mesh.is_isolated(u)) continue;
    if (saliency[u] != Saliency::surface) {
      c.near_sharp[o] = 1;
      if (surface && params.exclude_sharp_neighbours) continue;
    }
    const Eigen::Vector3d d = mesh.position(u) - p;
    const double len = d.norm();
    if (len == 0.0) continue;
    const Eigen::Vector3d dn = vec(frames.e1, slot(u)) - n;
    const Eigen::Vector2d a(d.dot(t) / len, d.dot(b) / len);
    const Eigen::Vector2d g(dn.dot(t) / len, dn.dot(b) / len);
    m.noalias() += a * a.transpose();
    cb.noalias() += g * a.transpose();
  }
  // Fewer than two independent directions: the gradient is not determined.
  const double det = m.determinant(), tr = m.trace();
  if (!(tr > 0.0) || det <= 1e-6 * tr * tr) {
    c.degenerate[o] = 1;
    return;
  }
  Eigen::Matrix2d s = cb * m.inverse();
  s = 0.5 * (s + s.transpose()).eval();
  // Closed-form eigen-decomposition of the symmetric 2×2 shape operator.
  const double mean = 0.5 * (s(0, 0) + s(1, 1));
  const double half_diff = 0.5 * (s(0, 0) - s(1, 1));
  const double radius = std::hypot(half_diff, s(0, 1));
  const double ka = mean + radius, kb = mean - radius;
  const double angle = 0.5 * std::atan2(2.0 * s(0, 1), s(0, 0) - s(1, 1));  // direction of ka
  Eigen::Vector3d da = std::cos(angle) * t + std::sin(angle) * b;
  const bool a_dominant = std::abs(ka) >= std::abs(kb);
  c.k1[o] = a_dominant ? ka : kb;
  c.k2[o] = a_dominant ? kb : ka;
  if (surface) {
    const Eigen::Vector3d dir1 = a_dominant ? da : Eigen::Vector3d(n.cross(da));
    store(c.d1, o, dir1);
    store(c.d2, o, n.cross(dir1));
  }
}

Curvatures zero_curvatures(std::size_t nv) {
  Curvatures c;
  detail::assign_huge(c.k1, nv, 0.0);
  detail::assign_huge(c.k2, nv, 0.0);
  detail::assign_huge(c.d1, 3 * nv, 0.0);
  detail::assign_huge(c.d2, 3 * nv, 0.0);
  c.degenerate.assign(nv, 0);
  c.near_sharp.assign(nv, 0);
  return c;
}

void check(const RingAdjacency& ring, const CurvatureParams& params) {
  if (params.ring < 1 || params.ring > 4) throw InvalidInput("curvature ring must be in 1..4");
  if (ring.k != params.ring) throw InvalidInput("curvature: ring adjacency of the wrong depth");
}

}  // namespace

Curvatures principal_curvatures(const TriMesh& mesh, const RingAdjacency& ring,
                                const TensorFrames& frames,
                                const std::vector<Saliency>& saliency,
                                const CurvatureParams& params) {
  check(ring, params);
  const std::size_t nv = mesh.n_vertices();
  Curvatures c = zero_curvatures(nv);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v)
      curvature_at(mesh, ring, frames, [](std::size_t u) { return u; }, saliency, params, v, v, c);
  });
  for (std::size_t v = 0; v < nv; ++v) c.n_degenerate += c.degenerate[v] && !mesh.is_isolated(v);
  return c;
}

Curvatures principal_curvatures(const TriMesh& mesh, const TensorFrames& frames,
                                const std::vector<Saliency>& saliency,
                                const CurvatureParams& params) {
  if (params.ring < 1 || params.ring > 4) throw InvalidInput("curvature ring must be in 1..4");
  const std::size_t nv = mesh.n_vertices();
  Curvatures c = zero_curvatures(nv);
  // One ring buffer and one visit-stamp array per thread (a per-task stamp array would zero
  // #V entries for every TBB task).
  struct Local {
    RingScratch scratch;
    std::vector<std::uint32_t> members;
  };
  struct Gathered {
    const std::vector<std::uint32_t>& members;
    std::span<const std::uint32_t> of(std::size_t) const { return members; }
  };
  tbb::enumerable_thread_specific<Local> locals;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    Local& local = locals.local();
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      k_ring(mesh, static_cast<std::uint32_t>(v), params.ring, local.scratch, local.members);
      curvature_at(mesh, Gathered{local.members}, frames, [](std::size_t u) { return u; }, saliency,
                   params, v, v, c);
    }
  });
  for (std::size_t v = 0; v < nv; ++v) c.n_degenerate += c.degenerate[v] && !mesh.is_isolated(v);
  return c;
}

Curvatures principal_curvatures(const TriMesh& mesh, const RingAdjacency& ring,
                                const TensorFrames& frames,
                                std::span<const std::uint32_t> frame_vertices,
                                const std::vector<Saliency>& saliency,
                                const CurvatureParams& params,
                                std::span<const std::uint32_t> vertices) {
  check(ring, params);
  const std::size_t n = vertices.size();
  Curvatures c = zero_curvatures(n);
  auto slot = [&](std::size_t u) {
    const auto it = std::lower_bound(frame_vertices.begin(), frame_vertices.end(), u);
    if (it == frame_vertices.end() || *it != u)
      throw InvalidInput("curvature: a ring member has no frame");
    return std::size_t(it - frame_vertices.begin());
  };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 256), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i)
      curvature_at(mesh, ring, frames, slot, saliency, params, vertices[i], i, c);
  });
  for (std::size_t i = 0; i < n; ++i) c.n_degenerate += c.degenerate[i] && !mesh.is_isolated(vertices[i]);
  return c;
}

MeyerCurvatures meyer_curvatures(const TriMesh& mesh) {
  const std::size_t nv = mesh.n_vertices();
  MeyerCurvatures r;
  r.mean.assign(nv, 0.0);
  r.gaussian.assign(nv, 0.0);
  const FaceGeometry faces = face_geometry(mesh);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      if (mesh.is_isolated(v) || mesh.is_boundary[v]) continue;
      const Eigen::Vector3d p = mesh.position(v);
      Eigen::Vector3d laplace = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
      double area = 0.0, angle_sum = 0.0;
      for (std::uint32_t f : mesh.faces_of(v)) {
        int i = 0;
        while (mesh.corner(f, i) != v) ++i;
        const Eigen::Vector3d pa = mesh.position(mesh.corner(f, (i + 1) % 3));
        const Eigen::Vector3d pb = mesh.position(mesh.corner(f, (i + 2) % 3));
        const Eigen::Vector3d va = pa - p, vb = pb - p, ab = pb - pa;
        const double twice_area = va.cross(vb).norm();
        if (twice_area <= 0.0) continue;
        // cot of the angle at a (opposite edge v-b) and at b (opposite edge v-a).
        const double cot_a = (-va).dot(ab) / twice_area;
        const double cot_b = (-vb).dot(-ab) / twice_area;
        const double angle_v = std::atan2(twice_area, va.dot(vb));
        laplace += cot_b * (p - pa) + cot_a * (p - pb);
        angle_sum += angle_v;
        normal += faces.areas[f] * Eigen::Vector3d(faces.normals[3 * f], faces.normals[3 * f + 1],
                                                   faces.normals[3 * f + 2]);
        const double face_area = 0.5 * twice_area;
        const bool obtuse_v = va.dot(vb) < 0, obtuse_a = (-va).dot(ab) < 0,
                   obtuse_b = (-vb).dot(-ab) < 0;
        if (!obtuse_v && !obtuse_a && !obtuse_b)
          area += (va.squaredNorm() * cot_b + vb.squaredNorm() * cot_a) / 8.0;
        else
          area += obtuse_v ? face_area / 2.0 : face_area / 4.0;
      }
      if (area <= 0.0) continue;
      const Eigen::Vector3d k = laplace / (2.0 * area);  // mean curvature normal, = 2H·n
      r.mean[v] = 0.5 * k.norm() * (k.dot(normal) >= 0 ? 1.0 : -1.0);
      r.gaussian[v] = (2.0 * std::numbers::pi - angle_sum) / area;
    }
  });
  return r;
}

}  // namespace fl
