// libFuzzer entry for read_ply: any input must either parse or throw fl::InvalidInput. Any
// other exception, a crash, a sanitizer report, a hang or unbounded memory is a bug.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "featurelines/errors.h"
#include "featurelines/io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  try {
    fl::ReadOptions options;
    options.keep_vertex_properties = (size % 2) == 1;  // exercise both paths
    fl::read_ply(bytes, "fuzz.ply", options);
  } catch (const fl::InvalidInput&) {
    // rejected cleanly: the contract
  }
  return 0;
}
