#pragma once
// Shared pieces of the mesh readers: error messages, an ascii token cursor, number parsing,
// fan triangulation. Internal to src/io*.cpp.
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "featurelines/errors.h"
#include "featurelines/io.h"

namespace fl::detail {

//! Throws InvalidInput "<name>: <what>": the one-line message format of every reader.
[[noreturn]] void fail(const std::string& name, const std::string& what);

//! 1-based line number of byte \p pos, computed only when an error is reported.
std::size_t line_of(std::string_view bytes, std::size_t pos);

//! What the first bytes look like, for "not an OFF file (the content looks like PNG)".
//! Returns an empty string when nothing is recognised.
std::string sniff_format(std::string_view bytes);

//! \p bytes without a leading UTF-8 byte-order mark (EF BB BF), which some Windows editors put
//! in front of text files. It is not part of the first keyword or record: left in, it made
//! "OFF" unknown and silently dropped an OBJ's first 'v' line. A warning says it was skipped.
std::string_view skip_utf8_bom(std::string_view bytes, MeshData& data);

//! Quotes a token for an error message, cut short and with control bytes escaped.
std::string quote(std::string_view token);

//! Parses a whole token as a double (fast_float); false unless every byte was consumed.
bool parse_double(std::string_view token, double& value);

//! Parses a whole token as a signed 64-bit integer; false on junk or overflow.
bool parse_int64(std::string_view token, std::int64_t& value);

//! Parses a whole token as an unsigned 64-bit count; false on junk, sign or overflow.
bool parse_uint64(std::string_view token, std::uint64_t& value);

//! Whitespace-separated tokens over an in-memory buffer. Optionally treats '#' as the start of
//! a comment running to the end of the line (OFF). Never copies the buffer.
class Cursor {
 public:
  Cursor(std::string_view bytes, std::size_t pos, bool hash_comments)
      : bytes_(bytes), pos_(pos), hash_comments_(hash_comments) {}

  //! Next token, or an empty view at the end of the buffer.
  std::string_view next() {
    skip_space(true);
    const std::size_t start = pos_;
    while (pos_ < bytes_.size() && !is_space(bytes_[pos_]) &&
           !(hash_comments_ && bytes_[pos_] == '#')) {
      ++pos_;
    }
    last_start_ = start;
    return bytes_.substr(start, pos_ - start);
  }

  //! Next token only if it is on the current line (comments end the line); else empty.
  std::string_view next_on_line() {
    skip_space(false);
    if (pos_ >= bytes_.size() || bytes_[pos_] == '\n' || bytes_[pos_] == '\r' ||
        (hash_comments_ && bytes_[pos_] == '#')) {
      return {};
    }
    return next();
  }

  //! Discards the rest of the current line including its terminator.
  void skip_line() {
    while (pos_ < bytes_.size() && bytes_[pos_] != '\n' && bytes_[pos_] != '\r') ++pos_;
    if (pos_ < bytes_.size() && bytes_[pos_] == '\r') {
      saw_cr_ = true;
      ++pos_;
    }
    if (pos_ < bytes_.size() && bytes_[pos_] == '\n') ++pos_;
  }

  bool at_end() {
    skip_space(true);
    return pos_ >= bytes_.size();
  }

  std::size_t pos() const { return pos_; }
  std::size_t remaining() const { return bytes_.size() - pos_; }
  //! Line of the token returned last (for error messages).
  std::size_t last_line() const { return line_of(bytes_, last_start_); }
  std::size_t n_comments() const { return n_comments_; }
  bool saw_cr() const { return saw_cr_; }

 private:
  static bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f';
  }
  void skip_space(bool cross_lines) {
    while (pos_ < bytes_.size()) {
      const char c = bytes_[pos_];
      if (c == '\n' || c == '\r') {
        if (!cross_lines) return;
        if (c == '\r') saw_cr_ = true;
        ++pos_;
      } else if (is_space(c)) {
        ++pos_;
      } else if (hash_comments_ && c == '#') {
        if (!cross_lines) return;
        ++n_comments_;
        while (pos_ < bytes_.size() && bytes_[pos_] != '\n' && bytes_[pos_] != '\r') ++pos_;
      } else {
        return;
      }
    }
  }

  std::string_view bytes_;
  std::size_t pos_ = 0;
  std::size_t last_start_ = 0;
  std::size_t n_comments_ = 0;
  bool hash_comments_ = false;
  bool saw_cr_ = false;
};

//! Appends a polygon's fan triangles (c0 c1 c2, c0 c2 c3, ...): the split every reader uses, so
//! polygon handling does not depend on the format.
inline void append_fan(std::vector<std::uint32_t>& triangles, const std::uint32_t* corners,
                       std::size_t n) {
  for (std::size_t k = 1; k + 1 < n; ++k) {
    triangles.push_back(corners[0]);
    triangles.push_back(corners[k]);
    triangles.push_back(corners[k + 1]);
  }
}

//! Adds the closing warnings every reader shares (polygons triangulated).
void finish_report(MeshData& data);

}  // namespace fl::detail
