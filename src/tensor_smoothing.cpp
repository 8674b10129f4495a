// Eq. (5): anisotropic diffusion of the normal tensors (Tsuchie & Higashi, ref. [20]).
// The weight l·l⊥/l_A is large for neighbours lying in the tangent plane of both tensors
// (dᵀ Ā d small) and small for neighbours across a crease, so the tensors of the two sides of a
// sharp edge do not mix, while noise on a smooth patch is averaged away.
#include "featurelines/tensor_smoothing.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <cstring>

#include "detail/huge_pages.h"
#include "featurelines/cancel.h"
#include "featurelines/errors.h"
#include "featurelines/normal_tensor.h"

namespace fl {
namespace {

Eigen::Matrix3d load(const double* t) {
  Eigen::Matrix3d a;
  a << t[0], t[1], t[2], t[1], t[3], t[4], t[2], t[4], t[5];
  return a;
}

// Dominant eigenvector of a by a few power steps from a nearby start (the previous normal):
// σ1 is well separated from σ2 wherever a tangent plane is meaningful, so two steps suffice, and
// this avoids a full eigen-decomposition per vertex and iteration.
Eigen::Vector3d dominant_direction(const Eigen::Matrix3d& a, Eigen::Vector3d n) {
  for (int i = 0; i < 3; ++i) {
    const Eigen::Vector3d next = a * n;
    const double len = next.norm();
    if (len <= 0.0) break;
    n = next / len;
  }
  return n;
}

using V2 = double __attribute__((vector_size(16)));  // GCC/Clang vector extension

V2 load2(const double* p) {
  V2 v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

}  // namespace

void smooth_tensors(const TriMesh& mesh, const RingAdjacency& ring, std::vector<double>& tensors,
                    const std::vector<double>& orientation, const SmoothingParams& params) {
  if (params.iterations < 0) throw InvalidInput("smoothing iterations must be >= 0");
  if (params.ring < 1 || params.ring > 4) throw InvalidInput("smoothing ring must be in 1..4");
  if (!(params.min_anisotropic_ratio > 0.0)) throw InvalidInput("min_anisotropic_ratio must be > 0");
  const std::size_t nv = mesh.n_vertices();
  std::vector<double> next, normals, next_normals;
  detail::resize_huge(next, tensors.size());
  detail::reserve_huge(normals, orientation.size());
  normals.assign(orientation.begin(), orientation.end());  // refined each iteration, used for l⊥
  detail::resize_huge(next_normals, normals.size());
  const double floor2 = params.min_anisotropic_ratio * params.min_anisotropic_ratio;

  for (int it = 0; it < params.iterations; ++it) {
    throw_if_cancelled();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
      for (std::size_t v = range.begin(); v != range.end(); ++v) {
        const double* tv = &tensors[kTensorStride * v];
        double* out = &next[kTensorStride * v];
        const Eigen::Matrix3d av = load(tv);
        const Eigen::Vector3d n =
            dominant_direction(av, {normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]});
        for (int k = 0; k < 3; ++k) next_normals[3 * v + k] = n[k];
        const double* pv = &mesh.positions[3 * v];
        const double px = pv[0], py = pv[1], pz = pv[2];
        const double nx = n[0], ny = n[1], nz = n[2];
        // The 6 components in pairs (t0 t1) (t2 t3) (t4 t5): two-lane vector arithmetic (SSE2 on
        // x86-64, NEON on ARM) halves the instructions of the per-neighbour loop.
        const V2 tv01 = load2(tv), tv23 = load2(tv + 2), tv45 = load2(tv + 4);
        V2 acc01 = {0, 0}, acc23 = {0, 0}, acc45 = {0, 0};
        double weight_sum = 0.0;
        // Ring members are never isolated (they are reached through faces), so no check here.
        for (std::uint32_t u : ring.of(v)) {
          const double* tu = &tensors[kTensorStride * u];
          const double* pu = &mesh.positions[3 * std::size_t(u)];
          const double dx = pu[0] - px, dy = pu[1] - py, dz = pu[2] - pz;
          const double l2 = dx * dx + dy * dy + dz * dz;
          if (l2 == 0.0) continue;  // coincident vertices carry no direction
          const double dn = dx * nx + dy * ny + dz * nz;
          const double lperp2 = l2 - dn * dn;
          if (!(lperp2 > 0.0)) continue;  // w = 0: d along the normal
          // dᵀ Ā d with Ā = (A + A')/2, straight from the 6 stored components of both tensors:
          // Σ s_k m_k with s = A + A' and m = (dx²/2, dx dy, dx dz, dy²/2, dy dz, dz²/2).
          const V2 du01 = load2(tu), du23 = load2(tu + 2), du45 = load2(tu + 4);
          const V2 m01 = V2{dx, dx} * V2{0.5 * dx, dy};
          const V2 m23 = V2{dx, 0.5 * dy} * V2{dz, dy};
          const V2 m45 = V2{dy, 0.5 * dz} * V2{dz, dz};
          const V2 qs = (tv01 + du01) * m01 + (tv23 + du23) * m23 + (tv45 + du45) * m45;
          const double la2 = std::max(qs[0] + qs[1], floor2 * l2);
          // w = l·l⊥/l_A with one square root.
          const double w = std::sqrt(l2 * lperp2 / la2);
          if (!(w > 0.0)) continue;
          const V2 wv = {w, w};
          acc01 += wv * (du01 - tv01);
          acc23 += wv * (du23 - tv23);
          acc45 += wv * (du45 - tv45);
          weight_sum += w;
        }
        const double acc[kTensorStride] = {acc01[0], acc01[1], acc23[0], acc23[1], acc45[0], acc45[1]};
        for (int k = 0; k < kTensorStride; ++k)
          out[k] = weight_sum > 0.0 ? tv[k] + acc[k] / weight_sum : tv[k];
      }
    });
    tensors.swap(next);
    normals.swap(next_normals);
  }
}

}  // namespace fl
