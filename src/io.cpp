// read_mesh (dispatch on the extension), AtomicFile, and the helpers the readers share.
// The whole file is read into memory first: every reader then parses a std::string_view, which
// is what makes "count × record size must fit the remaining bytes" checkable before allocating,
// and what the fuzzers call directly.
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cerrno>
#include <cstring>
#include <fast_float/fast_float.h>
#include <fstream>
#include <memory>
#include <system_error>

#include "detail/io_common.h"
#include "featurelines/errors.h"
#include "featurelines/io.h"

namespace fl {
namespace detail {

void fail(const std::string& name, const std::string& what) {
  throw InvalidInput(name + ": " + what);
}

std::size_t line_of(std::string_view bytes, std::size_t pos) {
  pos = std::min(pos, bytes.size());
  // A lone '\r' ends a line too (old Mac files), but "\r\n" counts once.
  std::size_t line = 1;
  for (std::size_t i = 0; i < pos; ++i) {
    if (bytes[i] == '\n' || (bytes[i] == '\r' && (i + 1 >= bytes.size() || bytes[i + 1] != '\n'))) {
      ++line;
    }
  }
  return line;
}

std::string sniff_format(std::string_view bytes) {
  auto starts = [&](std::string_view magic) { return bytes.substr(0, magic.size()) == magic; };
  if (starts("\x89PNG")) return "PNG";
  if (starts("\xFF\xD8\xFF")) return "JPEG";
  if (starts("GIF8")) return "GIF";
  if (starts("%PDF")) return "PDF";
  if (starts("PK\x03\x04")) return "ZIP";
  if (starts(std::string_view("\x1F\x8B", 2))) return "gzip";
  if (starts("ply\n") || starts("ply\r\n")) return "PLY";
  std::size_t i = 0;
  while (i < bytes.size() && (bytes[i] == ' ' || bytes[i] == '\t' || bytes[i] == '\n' || bytes[i] == '\r')) ++i;
  const std::string_view rest = bytes.substr(i);
  if (rest.substr(0, 5) == "solid") return "ascii STL";
  if (rest.substr(0, 3) == "OFF" || rest.substr(0, 4) == "COFF" || rest.substr(0, 4) == "NOFF") {
    return "OFF";
  }
  if (rest.substr(0, 2) == "v " || rest.substr(0, 2) == "# ") return "OBJ or text";
  if (std::memchr(bytes.data(), '\0', std::min<std::size_t>(bytes.size(), 512)) != nullptr) {
    return "binary data";
  }
  return {};
}

std::string_view skip_utf8_bom(std::string_view bytes, MeshData& data) {
  if (bytes.substr(0, 3) != "\xEF\xBB\xBF") return bytes;
  data.report.warnings.push_back("UTF-8 byte-order mark skipped");
  return bytes.substr(3);
}

std::string quote(std::string_view token) {
  std::string out = "'";
  const std::size_t n = std::min<std::size_t>(token.size(), 32);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(token[i]);
    if (c < 0x20 || c >= 0x7F) {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[c >> 4];
      out += hex[c & 15];
    } else {
      out += static_cast<char>(c);
    }
  }
  if (token.size() > n) out += "...";
  return out + "'";
}

bool parse_double(std::string_view token, double& value) {
  if (token.empty()) return false;
  const char* first = token.data();
  const char* last = first + token.size();
  // fast_float, like from_chars, rejects a leading '+'; some exporters write one.
  if (*first == '+' && token.size() > 1 && first[1] != '-') ++first;
  const auto result = fast_float::from_chars(first, last, value);
  return result.ec == std::errc() && result.ptr == last;
}

bool parse_int64(std::string_view token, std::int64_t& value) {
  if (token.empty()) return false;
  const char* first = token.data();
  const char* last = first + token.size();
  if (*first == '+' && token.size() > 1 && first[1] != '-') ++first;
  const auto result = std::from_chars(first, last, value);
  return result.ec == std::errc() && result.ptr == last;
}

bool parse_uint64(std::string_view token, std::uint64_t& value) {
  if (token.empty() || token[0] == '-') return false;
  const char* first = token.data();
  const char* last = first + token.size();
  if (*first == '+' && token.size() > 1) ++first;
  const auto result = std::from_chars(first, last, value);
  return result.ec == std::errc() && result.ptr == last;
}

void finish_report(MeshData& data) {
  if (data.report.n_polygons_triangulated > 0) {
    data.report.warnings.push_back(std::to_string(data.report.n_polygons_triangulated) +
                                   " polygons with more than 3 corners fan-triangulated");
  }
}

}  // namespace detail

namespace {

std::string lower_extension(const std::filesystem::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// The buffer is allocated uninitialised (std::string would zero it first: a full extra pass over
// a 100+ MB file) and filled with POSIX read(), which also reports errno faithfully.
// Large buffers are 2 MiB aligned and advised for transparent huge pages: page faults, not
// parsing, dominate reading a 100 MB file on virtual machines, and huge pages take 512x fewer.
struct FreeDeleter {
  void operator()(char* p) const { std::free(p); }
};

struct FileBytes {
  std::unique_ptr<char, FreeDeleter> data;
  std::size_t size = 0;
  std::string_view view() const { return {data.get(), size}; }
};

char* allocate_buffer(std::size_t size) {
  constexpr std::size_t kHuge = std::size_t(2) << 20;
  if (size < kHuge) return static_cast<char*>(std::malloc(size + 1));
  const std::size_t rounded = (size + kHuge) / kHuge * kHuge;
  char* p = static_cast<char*>(std::aligned_alloc(kHuge, rounded));
  if (p != nullptr) ::madvise(p, rounded, MADV_HUGEPAGE);  // a hint: failure is harmless
  return p;
}

FileBytes read_whole_file(const std::filesystem::path& path) {
  const std::string name = path.string();
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(name + ": cannot open: " + std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw IoError(name + ": cannot stat: " + std::strerror(errno));
  FileBytes bytes;
  bytes.size = static_cast<std::size_t>(st.st_size);
  bytes.data.reset(allocate_buffer(bytes.size));
  if (!bytes.data) throw IoError(name + ": cannot allocate " + std::to_string(bytes.size) + " bytes");
  std::size_t done = 0;
  while (done < bytes.size) {
    const ssize_t n = ::read(fd, bytes.data.get() + done, bytes.size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) throw IoError(name + ": read failed: " + std::strerror(errno));
    if (n == 0) break;  // the file shrank while we read it: parse what is there
    done += static_cast<std::size_t>(n);
  }
  bytes.size = done;
  return bytes;
}

}  // namespace

MeshData read_mesh(const std::filesystem::path& path, const ReadOptions& options) {
  const std::string name = path.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) {
    throw IoError(name + ": cannot open: " +
                  (ec ? ec.message() : std::string("no such file or directory")));
  }
  if (std::filesystem::is_directory(status)) throw IoError(name + ": is a directory");
  const std::string ext = lower_extension(path);
  if (ext != ".ply" && ext != ".stl" && ext != ".off" && ext != ".obj") {
    throw InvalidInput(name + ": unknown mesh extension " +
                       (ext.empty() ? std::string("(none)") : "'" + ext + "'") +
                       " (expected .ply, .stl, .off or .obj)");
  }
  // Only regular files: a FIFO or a device would block or never end.
  if (!std::filesystem::is_regular_file(status)) throw IoError(name + ": not a regular file");
  const FileBytes file = read_whole_file(path);
  const std::string_view bytes = file.view();
  if (ext == ".ply") return read_ply(bytes, name, options);
  if (ext == ".stl") return read_stl(bytes, name);
  if (ext == ".off") return read_off(bytes, name);
  return read_obj(bytes, name);
}

namespace {
std::atomic<unsigned> g_temporary_counter{0};
}  // namespace

AtomicFile::AtomicFile(std::filesystem::path target, bool binary) : target_(std::move(target)) {
  // The temporary sits in the target's directory so that the final rename never crosses a
  // file system (rename is atomic only within one).
  std::string leaf = ".";
  leaf += target_.filename().string();
  leaf += ".tmp-" + std::to_string(::getpid()) + "-" +
          std::to_string(g_temporary_counter.fetch_add(1));
  temporary_ = target_.parent_path() / leaf;
  std::ios::openmode mode = std::ios::out | std::ios::trunc;
  if (binary) mode |= std::ios::binary;
  out_.open(temporary_, mode);
  if (!out_) {
    const int err = errno;
    const auto dir = target_.parent_path().empty() ? std::filesystem::path(".")
                                                   : target_.parent_path();
    throw IoError(target_.string() + ": cannot create a file in " + dir.string() + ": " +
                  std::strerror(err));
  }
}

AtomicFile::~AtomicFile() {
  if (!committed_) {
    out_.close();
    std::error_code ec;
    std::filesystem::remove(temporary_, ec);  // best effort: a destructor must not throw
  }
}

void AtomicFile::commit() {
  if (committed_) return;
  out_.flush();
  const bool written = static_cast<bool>(out_);
  out_.close();
  if (!written || out_.fail()) {
    std::error_code ec;
    std::filesystem::remove(temporary_, ec);
    committed_ = true;
    throw IoError(target_.string() + ": write failed (disk full?)");
  }
  std::error_code ec;
  std::filesystem::rename(temporary_, target_, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(temporary_, ignored);
    committed_ = true;
    throw IoError(target_.string() + ": cannot rename the temporary file onto it: " +
                  ec.message());
  }
  committed_ = true;
}

}  // namespace fl
