// Eq. (5): anisotropic diffusion of the normal tensors (Tsuchie & Higashi, ref. [20]).
// The weight l·l⊥/l_A is large for neighbours lying in the tangent plane of both tensors
// (dᵀ Ā d small) and small for neighbours across a crease, so the tensors of the two sides of a
// sharp edge do not mix, while noise on a smooth patch is averaged away.
#include "featurelines/tensor_smoothing.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Core>
#include <cmath>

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

}  // namespace

void smooth_tensors(const TriMesh& mesh, const RingAdjacency& ring, std::vector<double>& tensors,
                    const std::vector<double>& orientation, const SmoothingParams& params) {
  if (params.iterations < 0) throw InvalidInput("smoothing iterations must be >= 0");
  if (params.ring < 1 || params.ring > 4) throw InvalidInput("smoothing ring must be in 1..4");
  if (!(params.min_anisotropic_ratio > 0.0)) throw InvalidInput("min_anisotropic_ratio must be > 0");
  const std::size_t nv = mesh.n_vertices();
  std::vector<double> next(tensors.size());
  std::vector<double> normals = orientation;  // refined each iteration, used for l⊥
  std::vector<double> next_normals(normals.size());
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
        const Eigen::Vector3d p = mesh.position(v);
        double acc[kTensorStride] = {0, 0, 0, 0, 0, 0};
        double weight_sum = 0.0;
        for (std::uint32_t u : ring.of(v)) {
          if (mesh.is_isolated(u)) continue;
          const double* tu = &tensors[kTensorStride * u];
          const Eigen::Vector3d d = mesh.position(u) - p;
          const double l2 = d.squaredNorm();
          if (l2 == 0.0) continue;  // coincident vertices carry no direction
          const double dn = d.dot(n);
          const double lperp = std::sqrt(std::max(0.0, l2 - dn * dn));
          const Eigen::Matrix3d mean = 0.5 * (av + load(tu));
          const double la2 = std::max(d.dot(mean * d), floor2 * l2);
          const double w = std::sqrt(l2) * lperp / std::sqrt(la2);
          if (!(w > 0.0)) continue;
          for (int k = 0; k < kTensorStride; ++k) acc[k] += w * (tu[k] - tv[k]);
          weight_sum += w;
        }
        for (int k = 0; k < kTensorStride; ++k)
          out[k] = weight_sum > 0.0 ? tv[k] + acc[k] / weight_sum : tv[k];
      }
    });
    tensors.swap(next);
    normals.swap(next_normals);
  }
}

}  // namespace fl
