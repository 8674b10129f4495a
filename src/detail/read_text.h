#pragma once
// The whole of a small text file (lines/truth JSON, regions JSON, ABC obj and yml), with the
// project's one-line I/O errors. Internal to src/.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>

#include "featurelines/errors.h"

namespace fl::detail {

//! \throw IoError "<path>: is a directory" / "cannot open for reading" / "read failed".
inline std::string read_text(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw IoError(path.string() + ": is a directory");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(path.string() + ": cannot open for reading");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw IoError(path.string() + ": read failed");
  return ss.str();
}

}  // namespace fl::detail
