#pragma once
// The Eq. (5) weights of a whole ring, four members at a time (AVX2, x86-64 only). Defined in
// src/tensor_smoothing_avx2.cpp, the only file compiled with -mavx2; it includes nothing but
// <immintrin.h> and this header, so no inline library code is compiled twice for two ISAs.
// Internal to src/.
#include <cstddef>
#include <cstdint>

namespace fl::detail {

//! Writes w of smooth_tensors()'s weight() for members[0..count) into w[0..count), with the
//! same operations in the same order in every lane (no FMA), so bit-identical to weight().
//! tv: the vertex's 6 tensor components; p, n: its position and refined normal.
void ring_weights_avx2(const double* tv, const double* p, const double* n, double floor2,
                       const std::uint32_t* members, std::size_t count, const double* tensors,
                       const double* positions, double* w);

}  // namespace fl::detail
