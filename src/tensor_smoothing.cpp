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
#include <span>
#ifdef __SSE2__
#include <emmintrin.h>
#endif

#include "detail/huge_pages.h"
#include "detail/smoothing_avx2.h"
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

V2 sqrt2(V2 x) {
#ifdef __SSE2__
  return _mm_sqrt_pd(x);  // IEEE square root in both lanes, as std::sqrt
#else
  return V2{std::sqrt(x[0]), std::sqrt(x[1])};
#endif
}

// The Eq. (5) weight w = l·l⊥/l_A of neighbour u (tensor tu, position pu) of a vertex at p with
// normal n and tensor tv; 0 or NaN when it must be skipped. One square root:
// w = sqrt(l²·l⊥²/l_A²), with l_A² = dᵀ Ā d, Ā = (A + A')/2, straight from the 6 stored
// components of both tensors: Σ s_k m_k with s = A + A' and m = (dx²/2, dx dy, dx dz, dy²/2,
// dy dz, dz²/2), summed as components (0 2 4) + (1 3 5). The two-neighbour loop in
// smooth_tensors() does exactly these operations lane by lane.
double weight(const double* tv, const double* tu, const double* pu, double px, double py,
              double pz, double nx, double ny, double nz, double floor2) {
  const double dx = pu[0] - px, dy = pu[1] - py, dz = pu[2] - pz;
  const double l2 = dx * dx + dy * dy + dz * dz;
  const double dn = dx * nx + dy * ny + dz * nz;
  const double lperp2 = l2 - dn * dn;
  const double q0 = (tv[0] + tu[0]) * (dx * (0.5 * dx)) + (tv[2] + tu[2]) * (dx * dz) +
                    (tv[4] + tu[4]) * (dy * dz);
  const double q1 = (tv[1] + tu[1]) * (dx * dy) + (tv[3] + tu[3]) * ((0.5 * dy) * dy) +
                    (tv[5] + tu[5]) * ((0.5 * dz) * dz);
  const double la2 = std::max(q0 + q1, floor2 * l2);
  return std::sqrt(l2 * lperp2 / la2);
}

// Rings up to this size take the AVX2 weights (a 4-ring of a regular mesh has ~60 members);
// larger ones, which only pathological fans reach, the SSE2 loop.
[[maybe_unused]] constexpr std::size_t kMaxAvx2Ring = 256;

}  // namespace

void smooth_tensors(const TriMesh& mesh, const RingAdjacency& ring, std::vector<double>& tensors,
                    const std::vector<double>& orientation, const SmoothingParams& params) {
  SmoothingWorkspace workspace;
  smooth_tensors(mesh, ring, tensors, orientation, params, workspace);
}

void smooth_tensors(const TriMesh& mesh, const RingAdjacency& ring, std::vector<double>& tensors,
                    const std::vector<double>& orientation, const SmoothingParams& params,
                    SmoothingWorkspace& workspace) {
  if (params.iterations < 0) throw InvalidInput("smoothing iterations must be >= 0");
  if (params.ring < 1 || params.ring > 4) throw InvalidInput("smoothing ring must be in 1..4");
  if (!(params.min_anisotropic_ratio > 0.0)) throw InvalidInput("min_anisotropic_ratio must be > 0");
  const std::size_t nv = mesh.n_vertices();
  std::vector<double>& next = workspace.next;
  std::vector<double>& normals = workspace.normals;
  // Every entry of next is written before it is read: only its size matters.
  detail::resize_huge(next, tensors.size());
  // Refined each iteration and used for l⊥. In place: vertex v's normal is read and written
  // by v's own step only.
  detail::reserve_huge(normals, orientation.size());
  normals.assign(orientation.begin(), orientation.end());
  const double floor2 = params.min_anisotropic_ratio * params.min_anisotropic_ratio;
#ifdef FL_HAVE_AVX2_KERNEL
  static const bool use_avx2 = __builtin_cpu_supports("avx2");
#endif

  for (int it = 0; it < params.iterations; ++it) {
    throw_if_cancelled();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
      for (std::size_t v = range.begin(); v != range.end(); ++v) {
        const double* tv = &tensors[kTensorStride * v];
        double* out = &next[kTensorStride * v];
        const Eigen::Matrix3d av = load(tv);
        const Eigen::Vector3d n =
            dominant_direction(av, {normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]});
        for (int k = 0; k < 3; ++k) normals[3 * v + k] = n[k];
        const double* pv = &mesh.positions[3 * v];
        const double px = pv[0], py = pv[1], pz = pv[2];
        const double nx = n[0], ny = n[1], nz = n[2];
        // The 6 components in pairs (t0 t1) (t2 t3) (t4 t5): two-lane vector arithmetic (SSE2 on
        // x86-64, NEON on ARM) halves the instructions of the per-neighbour loop.
        const V2 tv01 = load2(tv), tv23 = load2(tv + 2), tv45 = load2(tv + 4);
        V2 acc01 = {0, 0}, acc23 = {0, 0}, acc45 = {0, 0};
        double weight_sum = 0.0;
        auto accumulate = [&](const double* tu, double w) {
          if (!(w > 0.0)) return;
          const V2 wv = {w, w};
          acc01 += wv * (load2(tu) - tv01);
          acc23 += wv * (load2(tu + 2) - tv23);
          acc45 += wv * (load2(tu + 4) - tv45);
          weight_sum += w;
        };
        // Ring members are never isolated (they are reached through faces), so no check here.
        // Two neighbours per step, one per lane, for everything up to the weight (the division
        // and the square root are the costly part); each lane does the scalar formula's
        // operations in the same order, so w is bit-identical, and the weights are then
        // accumulated in ring order as before. Coincident vertices (l = 0) and d along the
        // normal (l⊥ = 0) give w = NaN or 0 and are skipped by accumulate().
        const std::span<const std::uint32_t> members = ring.of(v);
        std::size_t i = 0;
#ifdef FL_HAVE_AVX2_KERNEL
        if (use_avx2 && members.size() <= kMaxAvx2Ring) {
          double w[kMaxAvx2Ring];
          detail::ring_weights_avx2(tv, pv, n.data(), floor2, members.data(), members.size(),
                                    tensors.data(), mesh.positions.data(), w);
          for (; i < members.size(); ++i) accumulate(&tensors[kTensorStride * members[i]], w[i]);
        }
#endif
        for (; i + 1 < members.size(); i += 2) {
          const double* ta = &tensors[kTensorStride * members[i]];
          const double* tb = &tensors[kTensorStride * members[i + 1]];
          const double* pa = &mesh.positions[3 * std::size_t(members[i])];
          const double* pb = &mesh.positions[3 * std::size_t(members[i + 1])];
          const V2 dx = V2{pa[0], pb[0]} - px, dy = V2{pa[1], pb[1]} - py, dz = V2{pa[2], pb[2]} - pz;
          const V2 l2 = dx * dx + dy * dy + dz * dz;
          const V2 dn = dx * nx + dy * ny + dz * nz;
          const V2 lperp2 = l2 - dn * dn;
          // dᵀ Ā d as in weight(): lane sums q0 (components 0 2 4) and q1 (1 3 5), then q0 + q1.
          const V2 half = {0.5, 0.5};
          const V2 q0 = (tv[0] + V2{ta[0], tb[0]}) * (dx * (half * dx)) +
                        (tv[2] + V2{ta[2], tb[2]}) * (dx * dz) + (tv[4] + V2{ta[4], tb[4]}) * (dy * dz);
          const V2 q1 = (tv[1] + V2{ta[1], tb[1]}) * (dx * dy) +
                        (tv[3] + V2{ta[3], tb[3]}) * ((half * dy) * dy) +
                        (tv[5] + V2{ta[5], tb[5]}) * ((half * dz) * dz);
          const V2 qs = q0 + q1, floor = floor2 * l2;
          const V2 la2 = qs < floor ? floor : qs;  // std::max(qs, floor) lane by lane
          const V2 w = sqrt2(l2 * lperp2 / la2);
          accumulate(ta, w[0]);
          accumulate(tb, w[1]);
        }
        if (i < members.size()) {
          const double* tu = &tensors[kTensorStride * members[i]];
          accumulate(tu, weight(tv, tu, &mesh.positions[3 * std::size_t(members[i])], px, py, pz, nx, ny, nz, floor2));
        }
        const double acc[kTensorStride] = {acc01[0], acc01[1], acc23[0], acc23[1], acc45[0], acc45[1]};
        for (int k = 0; k < kTensorStride; ++k)
          out[k] = weight_sum > 0.0 ? tv[k] + acc[k] / weight_sum : tv[k];
      }
    });
    tensors.swap(next);
  }
}

}  // namespace fl
