// PLY reader (ascii, binary little and big endian). Our own rather than assimp's: see
// docs/io.md for the failures that decided it. The header is parsed into a small schema
// (elements, typed properties); the body is then read straight from the in-memory buffer, with
// memcpy for binary records and fast_float for ascii numbers.
#include <algorithm>
#include <bit>
#include <cstring>
#include <limits>

#include "detail/huge_pages.h"
#include "detail/io_common.h"

namespace fl {
namespace {

using detail::fail;

// A header is a few hundred bytes in practice; 64 KiB allows thousands of comment lines while
// guaranteeing that a file without end_header is rejected after a bounded scan.
constexpr std::size_t kMaxHeaderBytes = 64 * 1024;

enum class Type : std::uint8_t { kI8, kU8, kI16, kU16, kI32, kU32, kF32, kF64 };

std::size_t type_size(Type t) {
  switch (t) {
    case Type::kI8: case Type::kU8: return 1;
    case Type::kI16: case Type::kU16: return 2;
    case Type::kI32: case Type::kU32: case Type::kF32: return 4;
    case Type::kF64: return 8;
  }
  return 1;
}

bool is_integer(Type t) { return t != Type::kF32 && t != Type::kF64; }

bool parse_type(std::string_view s, Type& t) {
  struct Entry { std::string_view a, b; Type t; };
  static constexpr Entry kTypes[] = {
      {"char", "int8", Type::kI8},     {"uchar", "uint8", Type::kU8},
      {"short", "int16", Type::kI16},  {"ushort", "uint16", Type::kU16},
      {"int", "int32", Type::kI32},    {"uint", "uint32", Type::kU32},
      {"float", "float32", Type::kF32}, {"double", "float64", Type::kF64}};
  for (const Entry& e : kTypes) {
    if (s == e.a || s == e.b) {
      t = e.t;
      return true;
    }
  }
  return false;
}

struct Property {
  std::string name;
  Type type = Type::kF32;     // scalar type, or the list's item type
  bool is_list = false;
  Type count_type = Type::kU8;
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

enum class Encoding { kAscii, kBinaryLE, kBinaryBE };

struct Header {
  Encoding encoding = Encoding::kAscii;
  std::vector<Element> elements;
  std::size_t body_start = 0;
  bool crlf = false;
};

std::vector<std::string_view> split_words(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const std::size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

Header parse_header(std::string_view bytes, const std::string& name) {
  Header header;
  if (bytes.substr(0, 3) != "ply" || (bytes.size() > 3 && bytes[3] != '\n' && bytes[3] != '\r')) {
    const std::string kind = detail::sniff_format(bytes);
    fail(name, bytes.empty() ? std::string("empty file")
                             : "not a PLY file (no 'ply' magic line" +
                                   (kind.empty() ? std::string() : "; the content looks like " + kind) + ")");
  }
  std::size_t pos = 0;
  std::size_t line_no = 0;
  bool have_format = false;
  while (true) {
    if (pos >= kMaxHeaderBytes) {
      fail(name, "header does not end within " + std::to_string(kMaxHeaderBytes) +
                     " bytes (no end_header line)");
    }
    const std::size_t limit = std::min(bytes.size(), kMaxHeaderBytes);
    const std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos || eol >= limit) {
      if (bytes.size() < kMaxHeaderBytes) fail(name, "header has no end_header line (truncated file?)");
      fail(name, "header does not end within " + std::to_string(kMaxHeaderBytes) +
                     " bytes (no end_header line)");
    }
    std::string_view line = bytes.substr(pos, eol - pos);
    pos = eol + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') {
      line.remove_suffix(1);
      header.crlf = true;
    }
    const auto words = split_words(line);
    const std::string where = "header line " + std::to_string(line_no) + ": ";
    if (line_no == 1) continue;  // the "ply" magic, checked above
    if (words.empty()) continue;
    const std::string_view key = words[0];
    if (key == "comment" || key == "obj_info") continue;
    if (key == "end_header") {
      if (!have_format) fail(name, "header has no format line");
      header.body_start = pos;
      return header;
    }
    if (key == "format") {
      if (words.size() < 2) fail(name, where + "format line without an encoding");
      if (words[1] == "ascii") {
        header.encoding = Encoding::kAscii;
      } else if (words[1] == "binary_little_endian") {
        header.encoding = Encoding::kBinaryLE;
      } else if (words[1] == "binary_big_endian") {
        header.encoding = Encoding::kBinaryBE;
      } else {
        fail(name, where + "unknown format " + detail::quote(words[1]));
      }
      have_format = true;
    } else if (key == "element") {
      if (words.size() != 3) fail(name, where + "expected 'element <name> <count>'");
      Element element;
      element.name = std::string(words[1]);
      if (!detail::parse_uint64(words[2], element.count)) {
        fail(name, where + "element '" + element.name + "': count " + detail::quote(words[2]) +
                       " is not a non-negative 64-bit integer");
      }
      for (const Element& e : header.elements) {
        if (e.name == element.name) fail(name, where + "element '" + element.name + "' appears twice");
      }
      header.elements.push_back(std::move(element));
    } else if (key == "property") {
      if (header.elements.empty()) fail(name, where + "property before any element");
      Property property;
      if (words.size() >= 2 && words[1] == "list") {
        if (words.size() != 5) fail(name, where + "expected 'property list <count type> <item type> <name>'");
        if (!parse_type(words[2], property.count_type) || !parse_type(words[3], property.type)) {
          fail(name, where + "unknown property type in " + detail::quote(line));
        }
        if (!is_integer(property.count_type)) fail(name, where + "list count type must be an integer type");
        property.is_list = true;
        property.name = std::string(words[4]);
      } else {
        if (words.size() != 3) fail(name, where + "expected 'property <type> <name>'");
        if (!parse_type(words[1], property.type)) {
          fail(name, where + "unknown property type " + detail::quote(words[1]));
        }
        property.name = std::string(words[2]);
      }
      header.elements.back().properties.push_back(std::move(property));
    } else {
      fail(name, where + "unknown header keyword " + detail::quote(key));
    }
  }
}

// Reads one binary scalar. memcpy keeps unaligned access defined; the byte swap handles
// big-endian files on our little-endian targets.
template <typename T>
T load(const char* p, bool swap) {
  T value;
  if (!swap) {
    std::memcpy(&value, p, sizeof(T));
    return value;
  }
  char tmp[sizeof(T)];
  for (std::size_t i = 0; i < sizeof(T); ++i) tmp[i] = p[sizeof(T) - 1 - i];
  std::memcpy(&value, tmp, sizeof(T));
  return value;
}

// The integer types, loaded as R; false for the floating-point ones.
template <class R>
bool load_integer(const char* p, Type t, bool swap, R& out) {
  switch (t) {
    case Type::kI8: out = static_cast<R>(load<std::int8_t>(p, swap)); return true;
    case Type::kU8: out = static_cast<R>(load<std::uint8_t>(p, swap)); return true;
    case Type::kI16: out = static_cast<R>(load<std::int16_t>(p, swap)); return true;
    case Type::kU16: out = static_cast<R>(load<std::uint16_t>(p, swap)); return true;
    case Type::kI32: out = static_cast<R>(load<std::int32_t>(p, swap)); return true;
    case Type::kU32: out = static_cast<R>(load<std::uint32_t>(p, swap)); return true;
    default: return false;
  }
}

double load_double(const char* p, Type t, bool swap) {
  double value = 0.0;
  if (load_integer(p, t, swap, value)) return value;
  return t == Type::kF32 ? double(load<float>(p, swap)) : load<double>(p, swap);
}

// Integers only (counts and indices are checked to have integer types in the header).
std::int64_t load_int(const char* p, Type t, bool swap) {
  std::int64_t value = 0;
  load_integer(p, t, swap, value);
  return value;
}

// What to do with each vertex property: coordinate 0/1/2, a kept property slot, or skip.
constexpr int kSkip = -1;

struct Plan {
  std::size_t vertex_element = SIZE_MAX, face_element = SIZE_MAX;
  std::size_t index_property = SIZE_MAX;       // in the face element
  bool strips = false;  // the faces are an element 'tristrips' (triangle strips, -1 restarts)
  std::vector<int> vertex_target;             // per vertex property: 0..2 coordinate, 3+k kept k
  std::uint64_t n_vertices = 0, n_faces = 0;
};

Plan make_plan(const Header& header, const std::string& name, const ReadOptions& options,
               MeshData& data) {
  Plan plan;
  for (std::size_t e = 0; e < header.elements.size(); ++e) {
    if (header.elements[e].name == "vertex") plan.vertex_element = e;
    if (header.elements[e].name == "face") plan.face_element = e;
  }
  // The PLY description's other face layout: triangle strips ("element tristrips" with a list
  // "vertex_indices", -1 starting a new strip), used by older scanners and exporters.
  if (plan.face_element == SIZE_MAX) {
    for (std::size_t e = 0; e < header.elements.size(); ++e)
      if (header.elements[e].name == "tristrips") plan.face_element = e, plan.strips = true;
  }
  if (plan.vertex_element == SIZE_MAX) fail(name, "no 'element vertex' in the header");
  const Element& vertex = header.elements[plan.vertex_element];
  plan.vertex_target.assign(vertex.properties.size(), kSkip);
  bool have[3] = {false, false, false};
  for (std::size_t p = 0; p < vertex.properties.size(); ++p) {
    const Property& prop = vertex.properties[p];
    const int axis = prop.name == "x" ? 0 : prop.name == "y" ? 1 : prop.name == "z" ? 2 : -1;
    if (axis >= 0 && !have[axis]) {
      if (prop.is_list) fail(name, "vertex property '" + prop.name + "' is a list, expected a scalar");
      have[axis] = true;
      plan.vertex_target[p] = axis;
    } else if (options.keep_vertex_properties && !prop.is_list) {
      plan.vertex_target[p] = 3 + static_cast<int>(data.vertex_properties.size());
      data.vertex_properties.push_back({prop.name, {}});
    }
  }
  for (int axis = 0; axis < 3; ++axis) {
    if (!have[axis]) fail(name, std::string("vertex has no '") + "xyz"[axis] + "' property");
  }
  plan.n_vertices = vertex.count;
  // Triangles store 32-bit indices: the vertex count is checked before anything is narrowed.
  if (plan.n_vertices > std::numeric_limits<std::uint32_t>::max()) {
    fail(name, "vertex count " + std::to_string(plan.n_vertices) + " does not fit 32-bit indices");
  }
  if (plan.face_element == SIZE_MAX) fail(name, "no faces (no 'element face' in the header)");
  const Element& face = header.elements[plan.face_element];
  for (std::size_t p = 0; p < face.properties.size(); ++p) {
    const Property& prop = face.properties[p];
    if (prop.name == "vertex_indices" || prop.name == "vertex_index") {
      if (!prop.is_list) fail(name, "face property '" + prop.name + "' must be a list");
      if (!is_integer(prop.type)) fail(name, "face property '" + prop.name + "' must have an integer item type");
      plan.index_property = p;
      break;
    }
  }
  if (plan.index_property == SIZE_MAX) fail(name, "element " + face.name + " has no 'vertex_indices' list");
  plan.n_faces = face.count;
  if (plan.n_faces == 0) fail(name, "no faces (element " + face.name + " 0)");
  return plan;
}

std::string record_name(const Element& element, std::uint64_t i) {
  if (element.name == "vertex" || element.name == "face") return element.name + " " + std::to_string(i);
  return "element '" + element.name + "' record " + std::to_string(i);
}

// The vertex and face record loops of both encodings, so that the face checks (arity, index
// range) and their messages live in one place. Body supplies what differs between ascii and
// binary: skip_property, list_count, vertex_value (it parses and checks one value, with the
// encoding's own message), begin_corners / corner_index (how a face's indices are read), and
// where() (the ", line N" that ascii errors end with; binary has no lines).
template <typename Body>
class RecordReader {
 protected:
  explicit RecordReader(const std::string& name) : name_(name) {}

  void read_vertices(const Element& element, const Plan& plan, MeshData& data) {
    const std::size_t n = static_cast<std::size_t>(element.count);
    detail::resize_huge(data.positions, 3 * n);
    for (VertexProperty& vp : data.vertex_properties) vp.values.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t k = 0; k < element.properties.size(); ++k) {
        const Property& p = element.properties[k];
        const int target = plan.vertex_target[k];
        if (target == kSkip) {
          body().skip_property(p, element, i);
          continue;
        }
        const double value = body().vertex_value(p, target, element, i);
        if (target < 3) {
          data.positions[3 * i + static_cast<std::size_t>(target)] = value;
        } else {
          data.vertex_properties[static_cast<std::size_t>(target - 3)].values[i] = value;
        }
      }
    }
  }

  // Reads face records `first` to the end (the binary fast path may have read the ones before).
  void read_faces(const Element& element, const Plan& plan, MeshData& data, std::size_t first) {
    const std::size_t n = static_cast<std::size_t>(element.count);
    data.triangles.reserve(3 * n);
    for (std::size_t i = first; i < n; ++i) {
      for (std::size_t k = 0; k < element.properties.size(); ++k) {
        const Property& p = element.properties[k];
        if (k != plan.index_property) {
          body().skip_property(p, element, i);
          continue;
        }
        const std::uint64_t m = body().list_count(p, element, i);
        if (plan.strips) {
          read_strip(p, m, element, i, plan, data);
          continue;
        }
        if (m < 3) {
          fail(name_, "face " + std::to_string(i) + ": " + std::to_string(m) +
                          " vertices, a face needs at least three" + body().where());
        }
        body().begin_corners(p, m, element, i);
        corners_.resize(static_cast<std::size_t>(m));
        for (std::size_t c = 0; c < m; ++c) {
          const std::int64_t index = body().corner_index(p, c, element, i);
          if (index < 0 || static_cast<std::uint64_t>(index) >= plan.n_vertices) {
            fail(name_, "face " + std::to_string(i) + ": vertex index " + std::to_string(index) +
                            " out of range (" + std::to_string(plan.n_vertices) + " vertices)" +
                            body().where());
          }
          corners_[c] = static_cast<std::uint32_t>(index);
        }
        if (m > 3) ++data.report.n_polygons_triangulated;
        detail::append_fan(data.triangles, corners_.data(), corners_.size());
      }
    }
  }

  const std::string& name_;

 private:
  Body& body() { return static_cast<Body&>(*this); }

  // One tristrips record: strips of vertex indices separated by -1; triangle k of a strip is
  // (s[k], s[k+1], s[k+2]), every second one reversed so that all keep the strip's winding.
  // The degenerate triangles strips use to turn are left to build_mesh (dropped and counted).
  void read_strip(const Property& p, std::uint64_t m, const Element& element, std::uint64_t i, const Plan& plan,
                  MeshData& data) {
    body().begin_corners(p, m, element, i);
    std::size_t run = 0;  // vertices in the current strip
    std::uint32_t a = 0, b = 0;
    for (std::size_t c = 0; c < m; ++c) {
      const std::int64_t index = body().corner_index(p, c, element, i);
      if (index == -1) {
        run = 0;
        continue;
      }
      if (index < 0 || static_cast<std::uint64_t>(index) >= plan.n_vertices) {
        fail(name_, record_name(element, i) + ": vertex index " + std::to_string(index) + " out of range (" +
                        std::to_string(plan.n_vertices) + " vertices; -1 separates strips)" + body().where());
      }
      const auto v = static_cast<std::uint32_t>(index);
      if (run >= 2) {
        const bool odd = (run % 2) == 1;
        data.triangles.push_back(odd ? b : a);
        data.triangles.push_back(odd ? a : b);
        data.triangles.push_back(v);
      }
      a = b, b = v, ++run;
    }
  }

  std::vector<std::uint32_t> corners_;
};

class BinaryBody : public RecordReader<BinaryBody> {
 public:
  BinaryBody(std::string_view bytes, std::size_t pos, bool swap, const std::string& name)
      : RecordReader(name), bytes_(bytes), pos_(pos), swap_(swap) {}

  void read(const Header& header, const Plan& plan, MeshData& data) {
    for (std::size_t e = 0; e < header.elements.size(); ++e) {
      const Element& element = header.elements[e];
      if (element.properties.empty()) continue;  // records of zero bytes: nothing to skip
      std::size_t min_record = 0;
      bool fixed = true;
      for (const Property& p : element.properties) {
        min_record += p.is_list ? type_size(p.count_type) : type_size(p.type);
        fixed = fixed && !p.is_list;
      }
      // The count is checked against the bytes left before anything is reserved, so a header
      // claiming 2^40 faces in a small file is an error, not an allocation.
      if (element.count > remaining() / min_record) {
        fail(name_, "element '" + element.name + "': " + std::to_string(element.count) +
                        " records need at least " + std::to_string(min_record) +
                        (min_record == 1 ? " byte" : " bytes") + " each, only " + std::to_string(remaining()) +
                        " bytes remain (truncated file?)");
      }
      if (e == plan.vertex_element) {
        read_vertices(element, plan, data);
      } else if (e == plan.face_element) {
        read_faces(element, plan, data);
      } else if (fixed) {
        pos_ += static_cast<std::size_t>(element.count) * min_record;
      } else {
        for (std::uint64_t i = 0; i < element.count; ++i) {
          for (const Property& p : element.properties) skip_property(p, element, i);
        }
      }
    }
    if (pos_ < bytes_.size()) {
      data.report.warnings.push_back(std::to_string(bytes_.size() - pos_) +
                                     " bytes after the last element ignored");
    }
  }

 private:
  friend class RecordReader<BinaryBody>;

  std::size_t remaining() const { return bytes_.size() - pos_; }

  [[noreturn]] void truncated(const Element& element, std::uint64_t i) {
    fail(name_, record_name(element, i) + ": unexpected end of file (truncated file?)");
  }

  const char* take(std::size_t n, const Element& element, std::uint64_t i) {
    if (n > remaining()) truncated(element, i);
    const char* p = bytes_.data() + pos_;
    pos_ += n;
    return p;
  }

  std::uint64_t list_count(const Property& p, const Element& element, std::uint64_t i) {
    const std::int64_t n = load_int(take(type_size(p.count_type), element, i), p.count_type, swap_);
    if (n < 0) fail(name_, record_name(element, i) + ": negative list length " + std::to_string(n));
    return static_cast<std::uint64_t>(n);
  }

  void skip_property(const Property& p, const Element& element, std::uint64_t i) {
    if (!p.is_list) {
      take(type_size(p.type), element, i);
      return;
    }
    const std::uint64_t n = list_count(p, element, i);
    if (n > remaining() / type_size(p.type)) truncated(element, i);
    pos_ += static_cast<std::size_t>(n) * type_size(p.type);
  }

  double vertex_value(const Property& p, int target, const Element& element, std::uint64_t i) {
    const double value = load_double(take(type_size(p.type), element, i), p.type, swap_);
    if (target < 3 && !std::isfinite(value)) {
      fail(name_, "vertex " + std::to_string(i) + ": coordinate " + "xyz"[target] +
                      " is not a finite number (" + std::to_string(value) + ")");
    }
    return value;
  }

  // The whole index list is bounds-checked at once; corner_index then reads from it.
  void begin_corners(const Property& p, std::uint64_t m, const Element& element, std::uint64_t i) {
    if (m > remaining() / type_size(p.type)) truncated(element, i);
    corners_at_ = bytes_.data() + pos_;
    pos_ += static_cast<std::size_t>(m) * type_size(p.type);
  }

  std::int64_t corner_index(const Property& p, std::size_t c, const Element&, std::uint64_t) {
    return load_int(corners_at_ + c * type_size(p.type), p.type, swap_);
  }

  std::string where() const { return {}; }

  void read_faces(const Element& element, const Plan& plan, MeshData& data) {
    const std::size_t n = static_cast<std::size_t>(element.count);
    const Property& list = element.properties[plan.index_property];
    std::size_t i = 0;
    // Fast path for the layout nearly every writer uses (ours included): a face element with
    // only `list uchar int|uint`, little endian, all triangles. It falls back to the general
    // loop at the first record that is not a triangle.
    if (!plan.strips && element.properties.size() == 1 && list.count_type == Type::kU8 && !swap_ &&
        (list.type == Type::kI32 || list.type == Type::kU32) &&
        plan.n_vertices <= static_cast<std::uint64_t>(std::numeric_limits<std::int32_t>::max())) {
      detail::resize_huge(data.triangles, 3 * n);
      std::uint32_t* out = data.triangles.data();
      for (; i < n && remaining() >= 13 && bytes_[pos_] == 3; ++i) {
        std::uint32_t v[3];
        std::memcpy(v, bytes_.data() + pos_ + 1, 12);
        // A negative int index reads as >= 2^31 here, above the vertex count (checked above),
        // so one unsigned comparison rejects both; the general loop then reports it.
        if (v[0] >= plan.n_vertices || v[1] >= plan.n_vertices || v[2] >= plan.n_vertices) break;
        std::memcpy(out + 3 * i, v, 12);
        pos_ += 13;
      }
      data.triangles.resize(3 * i);
    }
    RecordReader::read_faces(element, plan, data, i);
  }

  std::string_view bytes_;
  std::size_t pos_;
  bool swap_;
  const char* corners_at_ = nullptr;  // the current face's index list, set by begin_corners
};

class AsciiBody : public RecordReader<AsciiBody> {
 public:
  AsciiBody(std::string_view bytes, std::size_t pos, const std::string& name)
      : RecordReader(name), cursor_(bytes, pos, false) {}

  void read(const Header& header, const Plan& plan, MeshData& data) {
    for (std::size_t e = 0; e < header.elements.size(); ++e) {
      const Element& element = header.elements[e];
      if (element.properties.empty()) continue;
      // Every value needs at least one character and one separator (the very last one may end
      // the file without a separator): a count the file cannot hold fails before reserving.
      const std::uint64_t max_values = cursor_.remaining() / 2 + 1;
      if (element.count > max_values / element.properties.size()) {
        fail(name_, "element '" + element.name + "': " + std::to_string(element.count) +
                        " records cannot fit in the remaining " +
                        std::to_string(cursor_.remaining()) + " bytes (truncated file?)");
      }
      if (e == plan.vertex_element) {
        read_vertices(element, plan, data);
      } else if (e == plan.face_element) {
        read_faces(element, plan, data, 0);
      } else {
        for (std::uint64_t i = 0; i < element.count; ++i) {
          for (const Property& p : element.properties) skip_property(p, element, i);
        }
      }
    }
    if (!cursor_.at_end()) data.report.warnings.push_back("data after the last element ignored");
  }

 private:
  friend class RecordReader<AsciiBody>;

  std::string_view token(const Element& element, std::uint64_t i) {
    const std::string_view t = cursor_.next();
    if (t.empty()) fail(name_, record_name(element, i) + ": unexpected end of file (truncated file?)");
    return t;
  }

  std::string where() const { return ", line " + std::to_string(cursor_.last_line()); }

  std::int64_t integer(const Element& element, std::uint64_t i, const char* what) {
    const std::string_view t = token(element, i);
    std::int64_t value = 0;
    if (!detail::parse_int64(t, value)) {
      fail(name_, record_name(element, i) + ": " + what + " " + detail::quote(t) +
                      " is not a 64-bit integer" + where());
    }
    return value;
  }

  std::uint64_t list_count(const Property&, const Element& element, std::uint64_t i) {
    const std::int64_t n = integer(element, i, "list length");
    if (n < 0) fail(name_, record_name(element, i) + ": negative list length " + std::to_string(n) + where());
    if (static_cast<std::uint64_t>(n) > cursor_.remaining() / 2 + 1) {
      fail(name_, record_name(element, i) + ": list length " + std::to_string(n) +
                      " exceeds the remaining file (truncated file?)" + where());
    }
    return static_cast<std::uint64_t>(n);
  }

  void skip_property(const Property& p, const Element& element, std::uint64_t i) {
    if (!p.is_list) {
      token(element, i);
      return;
    }
    const std::uint64_t n = list_count(p, element, i);
    for (std::uint64_t k = 0; k < n; ++k) token(element, i);
  }

  double vertex_value(const Property& p, int target, const Element& element, std::uint64_t i) {
    const std::string_view t = token(element, i);
    double value = 0.0;
    if (!detail::parse_double(t, value)) {
      fail(name_, "vertex " + std::to_string(i) + ": " + p.name + " " + detail::quote(t) +
                      " is not a number" + where());
    }
    if (target < 3 && !std::isfinite(value)) {
      fail(name_, "vertex " + std::to_string(i) + ": coordinate " + p.name + " " +
                      detail::quote(t) + " is not a finite number" + where());
    }
    return value;
  }

  // Indices are tokens read one by one, so there is nothing to check up front.
  void begin_corners(const Property&, std::uint64_t, const Element&, std::uint64_t) {}

  std::int64_t corner_index(const Property&, std::size_t, const Element& element, std::uint64_t i) {
    return integer(element, i, "vertex index");
  }

  detail::Cursor cursor_;
};

}  // namespace

MeshData read_ply(std::string_view bytes, const std::string& name, const ReadOptions& options) {
  MeshData data;
  bytes = detail::skip_utf8_bom(bytes, data);
  const Header header = parse_header(bytes, name);
  const Plan plan = make_plan(header, name, options, data);
  data.report.n_file_vertices = static_cast<std::size_t>(plan.n_vertices);
  data.report.n_file_faces = static_cast<std::size_t>(plan.n_faces);
  if (header.encoding == Encoding::kAscii) {
    data.report.format = "ply-ascii";
    AsciiBody body(bytes, header.body_start, name);
    body.read(header, plan, data);
  } else {
    // Our targets are little endian (checked at compile time below), so only BE files swap.
    static_assert(std::endian::native == std::endian::little, "PLY reader assumes a little-endian host");
    const bool swap = header.encoding == Encoding::kBinaryBE;
    data.report.format = swap ? "ply-binary-be" : "ply-binary-le";
    BinaryBody body(bytes, header.body_start, swap, name);
    body.read(header, plan, data);
  }
  if (header.crlf) data.report.warnings.push_back("CRLF line endings in the header");
  detail::finish_report(data);
  return data;
}

}  // namespace fl
