// Disjoint sets (union-find with path halving) over 0..n-1, for connected pieces found
// sequentially (the roots, and so every result read through them, do not depend on threads).
#pragma once

#include <algorithm>
#include <cstdint>
#include <numeric>
#include <vector>

namespace fl::detail {

class DisjointSets {
 public:
  explicit DisjointSets(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), 0u); }
  std::uint32_t find(std::uint32_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  //! Joins the sets of a and b (the smaller root stays); false when they were one already.
  bool unite(std::uint32_t a, std::uint32_t b) {
    a = find(a), b = find(b);
    if (a == b) return false;
    parent_[std::max(a, b)] = std::min(a, b);
    return true;
  }

 private:
  std::vector<std::uint32_t> parent_;
};

}  // namespace fl::detail
