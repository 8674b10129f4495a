#pragma once
// Bulk output of per-vertex / per-face records: a reused block buffer is filled in parallel and
// written in order, so a 100+ MB file costs one pass and no fresh memory (touching new pages is
// what dominates large writes on our VMs). The bytes never depend on the thread count: every
// record has its own slot (binary) or its own chunk, concatenated in index order (ascii).
// Internal to src/io*.cpp.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cstddef>
#include <memory>
#include <ostream>
#include <string>
#include <vector>

namespace fl::detail {

//! Writes records 0..n-1 of exactly \p record_bytes each; fill(i, dst) writes record i at dst.
template <typename Fill>
void write_fixed_records(std::ostream& os, std::size_t n, std::size_t record_bytes, Fill fill) {
  if (n == 0 || record_bytes == 0) return;
  constexpr std::size_t kBlockBytes = std::size_t(4) << 20;
  const std::size_t per_block = std::max<std::size_t>(1, kBlockBytes / record_bytes);
  const std::size_t block = std::min(n, per_block);
  std::unique_ptr<char[]> buffer(new char[block * record_bytes]);
  for (std::size_t first = 0; first < n; first += block) {
    const std::size_t count = std::min(block, n - first);
    char* base = buffer.get();
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, count, 4096), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) fill(first + i, base + i * record_bytes);
    });
    os.write(base, static_cast<std::streamsize>(count * record_bytes));
  }
}

//! Writes text records 0..n-1; append(out, i) appends record i to the string out. Chunks of
//! records are formatted in parallel into separate strings and written in index order.
template <typename Append>
void write_text_records(std::ostream& os, std::size_t n, Append append) {
  constexpr std::size_t kChunk = 8192, kChunksPerBlock = 64;
  std::vector<std::string> chunks(kChunksPerBlock);
  for (std::size_t first = 0; first < n; first += kChunk * kChunksPerBlock) {
    const std::size_t n_chunks = std::min(kChunksPerBlock, (n - first + kChunk - 1) / kChunk);
    tbb::parallel_for(std::size_t(0), n_chunks, [&](std::size_t c) {
      std::string& s = chunks[c];
      s.clear();
      const std::size_t begin = first + c * kChunk, end = std::min(n, begin + kChunk);
      for (std::size_t i = begin; i < end; ++i) append(s, i);
    });
    for (std::size_t c = 0; c < n_chunks; ++c)
      os.write(chunks[c].data(), static_cast<std::streamsize>(chunks[c].size()));
  }
}

}  // namespace fl::detail
