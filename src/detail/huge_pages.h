#pragma once
// Transparent huge pages for the big per-vertex and per-face arrays. On the virtual machines we
// measure on, the first touch of fresh memory costs about 3 ms per MiB with 4 KiB pages; the
// kernel's THP mode there is "madvise", so a large buffer only gets 2 MiB pages when it is
// advised before it is first written. Internal to src/.
#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace fl::detail {

//! Advises the 2 MiB-aligned interior of [p, p + bytes) for transparent huge pages. A hint:
//! failure (or a kernel without THP) is harmless, and small buffers are left alone.
inline void advise_huge_pages(const void* p, std::size_t bytes) {
  constexpr std::uintptr_t kHuge = std::uintptr_t(2) << 20;
  if (p == nullptr || bytes < 2 * kHuge) return;
  const std::uintptr_t begin = (reinterpret_cast<std::uintptr_t>(p) + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kHuge - 1);
  if (end > begin) ::madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
}

//! Reserves room for \p n elements and advises it for huge pages before anything touches it;
//! follow with resize()/assign(), which then fault the memory in 2 MiB steps.
template <typename T>
void reserve_huge(std::vector<T>& v, std::size_t n) {
  if (v.capacity() >= n) return;
  v.reserve(n);
  advise_huge_pages(v.data(), n * sizeof(T));
}

//! resize() after reserve_huge().
template <typename T>
void resize_huge(std::vector<T>& v, std::size_t n) {
  reserve_huge(v, n);
  v.resize(n);
}

//! assign() after reserve_huge().
template <typename T>
void assign_huge(std::vector<T>& v, std::size_t n, const T& value) {
  reserve_huge(v, n);
  v.assign(n, value);
}

//! Frees a vector's memory. `v = {}` does not: it picks the initializer_list assignment, which
//! only clears (the capacity stays allocated).
template <typename T>
void release(std::vector<T>& v) {
  std::vector<T>().swap(v);
}

}  // namespace fl::detail
