// Four-lane form of the Eq. (5) weight for smooth_tensors(), selected at run time on CPUs with
// AVX2. Compiled with -mavx2 -mno-fma -ffp-contract=off: every lane performs weight()'s
// operations in the same order without fused multiply-adds, so the weights, and therefore the
// smoothed tensors, are bit-identical to the SSE2 path. Only <immintrin.h> and plain code here
// (see detail/smoothing_avx2.h).
#include <immintrin.h>

#include "detail/smoothing_avx2.h"

namespace fl::detail {
namespace {

// weight() of tensor_smoothing.cpp, for the members left over after the groups of four.
double weight_one(const double* tv, const double* tu, const double* pu, const double* p,
                  const double* n, double floor2) {
  const double dx = pu[0] - p[0], dy = pu[1] - p[1], dz = pu[2] - p[2];
  const double l2 = dx * dx + dy * dy + dz * dz;
  const double dn = dx * n[0] + dy * n[1] + dz * n[2];
  const double lperp2 = l2 - dn * dn;
  const double q0 = (tv[0] + tu[0]) * (dx * (0.5 * dx)) + (tv[2] + tu[2]) * (dx * dz) +
                    (tv[4] + tu[4]) * (dy * dz);
  const double q1 = (tv[1] + tu[1]) * (dx * dy) + (tv[3] + tu[3]) * ((0.5 * dy) * dy) +
                    (tv[5] + tu[5]) * ((0.5 * dz) * dz);
  const double qs = q0 + q1, floor = floor2 * l2;
  const double la2 = qs < floor ? floor : qs;  // std::max(qs, floor)
  const __m128d x = _mm_set_sd(l2 * lperp2 / la2);
  return _mm_cvtsd_f64(_mm_sqrt_sd(x, x));
}

}  // namespace

void ring_weights_avx2(const double* tv, const double* p, const double* n, double floor2,
                       const std::uint32_t* members, std::size_t count, const double* tensors,
                       const double* positions, double* w) {
  const __m256d px = _mm256_set1_pd(p[0]), py = _mm256_set1_pd(p[1]), pz = _mm256_set1_pd(p[2]);
  const __m256d nx = _mm256_set1_pd(n[0]), ny = _mm256_set1_pd(n[1]), nz = _mm256_set1_pd(n[2]);
  const __m256d half = _mm256_set1_pd(0.5), fl2 = _mm256_set1_pd(floor2);
  __m256d t[6];
  for (int k = 0; k < 6; ++k) t[k] = _mm256_set1_pd(tv[k]);
  std::size_t i = 0;
  for (; i + 3 < count; i += 4) {
    const double* q[4];
    const double* u[4];
    for (int j = 0; j < 4; ++j) {
      q[j] = positions + 3 * std::size_t(members[i + j]);
      u[j] = tensors + 6 * std::size_t(members[i + j]);
    }
    // _mm256_set_pd takes the lanes high to low: lane j is member i + j.
    const __m256d dx = _mm256_sub_pd(_mm256_set_pd(q[3][0], q[2][0], q[1][0], q[0][0]), px);
    const __m256d dy = _mm256_sub_pd(_mm256_set_pd(q[3][1], q[2][1], q[1][1], q[0][1]), py);
    const __m256d dz = _mm256_sub_pd(_mm256_set_pd(q[3][2], q[2][2], q[1][2], q[0][2]), pz);
    __m256d s[6];
    for (int k = 0; k < 6; ++k)
      s[k] = _mm256_add_pd(t[k], _mm256_set_pd(u[3][k], u[2][k], u[1][k], u[0][k]));
    const __m256d l2 =
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz));
    const __m256d dn =
        _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, nx), _mm256_mul_pd(dy, ny)), _mm256_mul_pd(dz, nz));
    const __m256d lperp2 = _mm256_sub_pd(l2, _mm256_mul_pd(dn, dn));
    const __m256d q0 = _mm256_add_pd(
        _mm256_add_pd(_mm256_mul_pd(s[0], _mm256_mul_pd(dx, _mm256_mul_pd(half, dx))),
                      _mm256_mul_pd(s[2], _mm256_mul_pd(dx, dz))),
        _mm256_mul_pd(s[4], _mm256_mul_pd(dy, dz)));
    const __m256d q1 = _mm256_add_pd(
        _mm256_add_pd(_mm256_mul_pd(s[1], _mm256_mul_pd(dx, dy)),
                      _mm256_mul_pd(s[3], _mm256_mul_pd(_mm256_mul_pd(half, dy), dy))),
        _mm256_mul_pd(s[5], _mm256_mul_pd(_mm256_mul_pd(half, dz), dz)));
    const __m256d qs = _mm256_add_pd(q0, q1), floor = _mm256_mul_pd(fl2, l2);
    // std::max(qs, floor) = qs < floor ? floor : qs, lane by lane (NaN keeps qs, as std::max).
    const __m256d la2 = _mm256_blendv_pd(qs, floor, _mm256_cmp_pd(qs, floor, _CMP_LT_OQ));
    _mm256_storeu_pd(w + i, _mm256_sqrt_pd(_mm256_div_pd(_mm256_mul_pd(l2, lperp2), la2)));
  }
  for (; i < count; ++i)
    w[i] = weight_one(tv, tensors + 6 * std::size_t(members[i]), positions + 3 * std::size_t(members[i]),
                      p, n, floor2);
}

}  // namespace fl::detail
