// STL reader (binary and ascii) with exact vertex welding. Our own rather than assimp's: see
// docs/io.md. STL stores every triangle corner separately, so corners with bitwise-equal
// coordinates are merged (first occurrence order) to recover the shared-vertex mesh; nothing
// is snapped to a tolerance, because a tolerance would weld distinct CAD vertices.
#include <algorithm>
#include <array>
#include <bit>
#include <cstring>

#include "detail/huge_pages.h"
#include "detail/io_common.h"

namespace fl {
namespace {

using detail::fail;

// Open-addressing table from exact positions to vertex ids. std::unordered_map costs a node
// allocation per unique vertex; a flat table of ids into `positions` is several times faster
// on the ten million corners of a large binary STL.
class Welder {
 public:
  //! \p expected_vertices sizes the table up front (a closed mesh has about half as many
  //! vertices as triangles), so that a large file does not rehash a dozen times.
  Welder(std::vector<double>& positions, std::size_t expected_vertices) : positions_(positions) {
    std::size_t slots = 1024;
    while (slots < 2 * expected_vertices) slots *= 2;
    rehash(slots);
  }

  std::uint32_t insert(double x, double y, double z, bool& welded) {
    // -0.0 and +0.0 compare equal but differ in bits; adding 0.0 maps -0.0 to +0.0.
    x += 0.0;
    y += 0.0;
    z += 0.0;
    if (2 * (count_ + 1) > slots_.size()) rehash(2 * slots_.size());
    std::size_t s = hash(x, y, z) & (slots_.size() - 1);
    while (slots_[s] != kEmpty) {
      const std::uint32_t id = slots_[s];
      const double* p = positions_.data() + 3 * static_cast<std::size_t>(id);
      if (p[0] == x && p[1] == y && p[2] == z) {
        welded = true;
        return id;
      }
      s = (s + 1) & (slots_.size() - 1);
    }
    const auto id = static_cast<std::uint32_t>(count_++);
    slots_[s] = id;
    positions_.push_back(x);
    positions_.push_back(y);
    positions_.push_back(z);
    welded = false;
    return id;
  }

 private:
  static constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;

  static std::size_t hash(double x, double y, double z) {
    std::uint64_t h = std::bit_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull;
    h ^= std::bit_cast<std::uint64_t>(y) + 0x7F4A7C159E3779B9ull + (h << 6) + (h >> 2);
    h ^= std::bit_cast<std::uint64_t>(z) + 0x94D049BB133111EBull + (h << 6) + (h >> 2);
    h ^= h >> 31;
    h *= 0xBF58476D1CE4E5B9ull;
    h ^= h >> 29;
    return static_cast<std::size_t>(h);
  }

  void rehash(std::size_t n_slots) {
    slots_.assign(n_slots, kEmpty);
    for (std::size_t id = 0; id < count_; ++id) {
      const double* p = positions_.data() + 3 * id;
      std::size_t s = hash(p[0], p[1], p[2]) & (n_slots - 1);
      while (slots_[s] != kEmpty) s = (s + 1) & (n_slots - 1);
      slots_[s] = static_cast<std::uint32_t>(id);
    }
  }

  std::vector<double>& positions_;
  std::vector<std::uint32_t> slots_;
  std::size_t count_ = 0;
};

// The binary reader's welder: STL stores floats, and double(float) is exact, so two corners weld
// exactly when their float bit patterns agree once -0 is mapped to +0 (the same equality as the
// doubles' ==; NaN and infinities are rejected before). Each slot holds the key inline next to
// the id, so a probe is a single cache miss, and the slot of a later corner is prefetched
// while the current one is resolved: on ten million corners the table (tens of MB) is far
// outside the caches and latency, not work, is the cost.
class FloatWelder {
 public:
  FloatWelder(std::vector<double>& positions, std::size_t expected_vertices)
      : positions_(positions) {
    std::size_t slots = 1024;
    while (slots < 2 * expected_vertices) slots *= 2;
    rehash(slots);
  }

  static std::array<std::uint32_t, 3> key(const float* xyz) {
    std::array<std::uint32_t, 3> k;
    for (int i = 0; i < 3; ++i) {
      k[i] = std::bit_cast<std::uint32_t>(xyz[i]);
      if (k[i] == 0x80000000u) k[i] = 0;  // -0 welds with +0
    }
    return k;
  }

  static std::uint64_t hash(const std::array<std::uint32_t, 3>& k) {
    std::uint64_t h = (std::uint64_t(k[0]) | (std::uint64_t(k[1]) << 32)) * 0x9E3779B97F4A7C15ull;
    h ^= (std::uint64_t(k[2]) + 0x7F4A7C159E3779B9ull) * 0xBF58476D1CE4E5B9ull;
    h ^= h >> 31;
    h *= 0x94D049BB133111EBull;
    h ^= h >> 29;
    return h;
  }

  void prefetch(std::uint64_t h) const { __builtin_prefetch(&slots_[h & mask_]); }

  std::uint32_t insert(const std::array<std::uint32_t, 3>& k, std::uint64_t h, bool& welded) {
    if (2 * (count_ + 1) > slots_.size()) rehash(2 * slots_.size());
    std::size_t s = h & mask_;
    while (slots_[s].id != kEmpty) {
      const Slot& slot = slots_[s];
      if (slot.k == k) {
        welded = true;
        return slot.id;
      }
      s = (s + 1) & mask_;
    }
    const auto id = static_cast<std::uint32_t>(count_++);
    slots_[s] = {k, id};
    for (int i = 0; i < 3; ++i) positions_.push_back(double(std::bit_cast<float>(k[i])));
    welded = false;
    return id;
  }

 private:
  static constexpr std::uint32_t kEmpty = 0xFFFFFFFFu;
  struct Slot {
    std::array<std::uint32_t, 3> k;
    std::uint32_t id;
  };

  void rehash(std::size_t n_slots) {
    std::vector<Slot> old;
    old.swap(slots_);
    detail::assign_huge(slots_, n_slots, Slot{{0, 0, 0}, kEmpty});
    mask_ = n_slots - 1;
    for (const Slot& slot : old) {
      if (slot.id == kEmpty) continue;
      std::size_t s = hash(slot.k) & mask_;
      while (slots_[s].id != kEmpty) s = (s + 1) & mask_;
      slots_[s] = slot;
    }
  }

  std::vector<double>& positions_;
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
  std::size_t count_ = 0;
};

void check_finite(const std::string& name, std::size_t facet, double x, double y, double z) {
  if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z)) {
    fail(name, "facet " + std::to_string(facet) + ": vertex coordinate is not a finite number");
  }
}

MeshData read_binary(std::string_view bytes, const std::string& name, std::uint64_t n) {
  MeshData data;
  data.report.format = "stl-binary";
  if (n == 0) fail(name, "no faces (binary STL with 0 triangles)");
  // 2^32 triangles would need 200 GiB; the size check above already bounds n by the file.
  data.report.n_file_faces = static_cast<std::size_t>(n);
  data.report.n_file_vertices = static_cast<std::size_t>(3 * n);
  const std::size_t n_corners = static_cast<std::size_t>(3 * n);
  detail::resize_huge(data.triangles, n_corners);
  // A closed mesh has about half as many vertices as faces.
  detail::reserve_huge(data.positions, static_cast<std::size_t>(n / 2 + 3) * 3);
  FloatWelder welder(data.positions, static_cast<std::size_t>(n / 2));
  std::size_t welded = 0;
  const char* base = bytes.data() + 84;
  // Corner c's coordinates: 12 bytes at facet c/3, after its 12-byte normal (recomputed
  // downstream, so skipped).
  auto corner_key = [&](std::size_t c) {
    float v[3];
    std::memcpy(v, base + 50 * (c / 3) + 12 + 12 * (c % 3), sizeof v);
    return FloatWelder::key(v);
  };
  constexpr std::size_t kAhead = 16;  // prefetch distance in corners
  std::array<std::uint64_t, kAhead> ahead{};
  for (std::size_t c = 0; c < std::min(kAhead, n_corners); ++c) {
    ahead[c] = FloatWelder::hash(corner_key(c));
    welder.prefetch(ahead[c]);
  }
  for (std::size_t f = 0; f < n; ++f) {
    float v[9];
    std::memcpy(v, base + 50 * f + 12, sizeof v);
    for (int c = 0; c < 3; ++c) check_finite(name, f, v[3 * c], v[3 * c + 1], v[3 * c + 2]);
    for (int c = 0; c < 3; ++c) {
      const std::size_t corner = 3 * f + static_cast<std::size_t>(c);
      const std::uint64_t h = ahead[corner % kAhead];
      if (corner + kAhead < n_corners) {
        const std::uint64_t next = FloatWelder::hash(corner_key(corner + kAhead));
        ahead[corner % kAhead] = next;
        welder.prefetch(next);
      }
      bool w = false;
      data.triangles[corner] = welder.insert(FloatWelder::key(v + 3 * c), h, w);
      welded += w;
    }
  }
  data.report.n_welded_vertices = welded;
  return data;
}

bool equals_nocase(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(a[i])) != b[i]) return false;
  }
  return true;
}

MeshData read_ascii(std::string_view bytes, const std::string& name) {
  MeshData data;
  data.report.format = "stl-ascii";
  bytes = detail::skip_utf8_bom(bytes, data);
  detail::Cursor cursor(bytes, 0, false);
  Welder welder(data.positions, 0);
  std::size_t welded = 0, facet = 0;
  std::vector<std::uint32_t> corners;
  auto where = [&] { return ", line " + std::to_string(cursor.last_line()); };
  auto expect = [&](std::string_view keyword) {
    const std::string_view t = cursor.next();
    if (t.empty()) fail(name, "facet " + std::to_string(facet) + ": unexpected end of file, expected '" + std::string(keyword) + "' (truncated file?)");
    if (!equals_nocase(t, keyword)) {
      fail(name, "facet " + std::to_string(facet) + ": expected '" + std::string(keyword) + "', found " + detail::quote(t) + where());
    }
  };
  // The grammar is whitespace-separated tokens: line breaks are not significant, so a facet
  // may be written on one line ("facet normal 0 0 1 outer loop vertex ... endloop endfacet").
  // Only the names after `solid` and `endsolid` are line-bound: they run to the end of their
  // line, unless a keyword that can follow them appears on that line first (a file written on
  // a single line), so a solid cannot be named "facet" or "endsolid".
  auto after_name = [&](std::string_view next_a, std::string_view next_b) {
    for (std::string_view w = cursor.next_on_line(); !w.empty(); w = cursor.next_on_line())
      if (equals_nocase(w, next_a) || equals_nocase(w, next_b)) return w;
    return cursor.next();
  };
  std::string_view t = cursor.next();
  // A file may hold several solids one after another.
  while (!t.empty()) {
    if (!equals_nocase(t, "solid")) fail(name, "expected 'solid', found " + detail::quote(t) + where());
    t = after_name("facet", "endsolid");
    while (true) {
      if (t.empty()) fail(name, "no 'endsolid' (truncated file?)");
      if (equals_nocase(t, "endsolid")) {
        t = after_name("solid", "solid");
        break;
      }
      if (!equals_nocase(t, "facet")) {
        fail(name, "facet " + std::to_string(facet) + ": expected 'facet' or 'endsolid', found " + detail::quote(t) + where());
      }
      // "normal ni nj nk": ignored (normals are recomputed downstream, and exporters write
      // "nan" or zeros there), but exactly three tokens so that "outer" is found after them.
      t = cursor.next();
      if (equals_nocase(t, "normal")) {
        for (int k = 0; k < 3; ++k)
          if (cursor.next().empty()) fail(name, "facet " + std::to_string(facet) + ": unexpected end of file in its normal (truncated file?)");
        t = cursor.next();
      }
      if (t.empty()) fail(name, "facet " + std::to_string(facet) + ": unexpected end of file, expected 'outer' (truncated file?)");
      if (!equals_nocase(t, "outer")) {
        fail(name, "facet " + std::to_string(facet) + ": expected 'normal' and three numbers, then 'outer', found " + detail::quote(t) + where());
      }
      expect("loop");
      corners.clear();
      while (true) {
        t = cursor.next();
        if (t.empty()) fail(name, "facet " + std::to_string(facet) + ": unexpected end of file (truncated file?)");
        if (equals_nocase(t, "endloop")) break;
        if (!equals_nocase(t, "vertex")) fail(name, "facet " + std::to_string(facet) + ": expected 'vertex' or 'endloop', found " + detail::quote(t) + where());
        double xyz[3];
        for (double& value : xyz) {
          const std::string_view number = cursor.next();
          if (number.empty()) fail(name, "facet " + std::to_string(facet) + ": unexpected end of file (truncated file?)");
          if (!detail::parse_double(number, value)) {
            fail(name, "facet " + std::to_string(facet) + ": " + detail::quote(number) + " is not a number" + where());
          }
          if (!std::isfinite(value)) {
            fail(name, "facet " + std::to_string(facet) + ": coordinate " + detail::quote(number) + " is not a finite number" + where());
          }
        }
        bool w = false;
        corners.push_back(welder.insert(xyz[0], xyz[1], xyz[2], w));
        welded += w;
      }
      if (corners.size() < 3) {
        fail(name, "facet " + std::to_string(facet) + ": " + std::to_string(corners.size()) + " vertices, a face needs at least three" + where());
      }
      if (corners.size() > 3) ++data.report.n_polygons_triangulated;
      data.report.n_file_vertices += corners.size();
      detail::append_fan(data.triangles, corners.data(), corners.size());
      expect("endfacet");
      ++facet;
      t = cursor.next();
    }
  }
  if (facet == 0) fail(name, "no faces (ascii STL without facets)");
  if (cursor.saw_cr()) data.report.warnings.push_back("CRLF line endings");
  data.report.n_file_faces = facet;
  data.report.n_welded_vertices = welded;
  return data;
}

}  // namespace

MeshData read_stl(std::string_view bytes, const std::string& name) {
  if (bytes.empty()) fail(name, "empty file");
  // Binary vs ascii: the size rule decides first. Many exporters write binary files whose
  // 80-byte header begins with "solid", so the text prefix alone cannot be trusted.
  std::uint64_t n = 0;
  if (bytes.size() >= 84) {
    std::uint32_t n32 = 0;
    std::memcpy(&n32, bytes.data() + 80, 4);
    n = n32;
  }
  const std::uint64_t expected = 84 + 50 * n;
  std::size_t lead = bytes.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;  // see skip_utf8_bom
  while (lead < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[lead]))) ++lead;
  const bool says_solid = equals_nocase(bytes.substr(lead, 5), "solid");
  // Ascii STL never contains a NUL byte; binary headers and float data nearly always do.
  const bool has_nul = std::memchr(bytes.data(), '\0', bytes.size()) != nullptr;
  MeshData data;
  if (bytes.size() >= 84 && bytes.size() == expected) {
    data = read_binary(bytes, name, n);
    if (says_solid) {
      data.report.warnings.push_back("binary STL whose header starts with 'solid' (read as binary: the size matches 84 + 50 * triangles)");
    }
  } else if (says_solid && !has_nul) {
    data = read_ascii(bytes, name);
  } else if (const std::string kind = detail::sniff_format(bytes);
             !kind.empty() && kind != "binary data" && kind != "ascii STL") {
    fail(name, "not an STL file (the content looks like " + kind + ")");
  } else if (bytes.size() >= 84 && bytes.size() > expected) {
    data = read_binary(bytes, name, n);
    data.report.warnings.push_back(std::to_string(bytes.size() - expected) + " bytes after the last triangle ignored");
  } else {
    const std::string kind = detail::sniff_format(bytes);
    std::string what = bytes.size() < 84
        ? "not an STL file (" + std::to_string(bytes.size()) + " bytes: too short for binary, no 'solid' for ascii)"
        : "truncated binary STL: the header says " + std::to_string(n) + " triangles (" +
              std::to_string(expected) + " bytes), the file has " + std::to_string(bytes.size()) + " bytes";
    if (!kind.empty()) what += "; the content looks like " + kind;
    fail(name, what);
  }
  detail::finish_report(data);
  return data;
}

}  // namespace fl
