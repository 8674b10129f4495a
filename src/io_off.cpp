// OFF reader. Our own rather than assimp's: see docs/io.md (assimp clamps out-of-range indices
// and loses faces after comments). The format is read as whitespace-separated tokens with '#'
// comments anywhere; each vertex and face record ends its line, so extra columns (COFF/NOFF
// colours and normals, per-face colours) are skipped without having to know their count.
// docs/formats.md, "Input formats", lists what was checked against Geomview's description.
#include "detail/io_common.h"

#include <limits>

namespace fl {
namespace {

using detail::fail;

// The header keyword of Geomview's OFF: [ST][C][N][4][n]OFF. ST, C and N only add per-vertex
// columns after the coordinates, which each vertex record's skip_line drops; 4 adds a final
// homogeneous component; n says the space dimension follows the keyword.
struct OffKeyword {
  bool ok = false;
  bool homogeneous = false;  // 4: x y z w
  bool dimension = false;    // n: Ndim follows
};

OffKeyword parse_off_keyword(std::string_view t) {
  OffKeyword k;
  if (t.size() < 3 || t.substr(t.size() - 3) != "OFF") return k;
  std::string_view prefix = t.substr(0, t.size() - 3);
  auto take = [&](std::string_view p) {
    if (prefix.substr(0, p.size()) != p) return false;
    prefix.remove_prefix(p.size());
    return true;
  };
  take("ST");
  take("C");
  take("N");
  k.homogeneous = take("4");
  k.dimension = take("n");
  k.ok = prefix.empty();
  return k;
}

}  // namespace

MeshData read_off(std::string_view bytes, const std::string& name) {
  MeshData data;
  data.report.format = "off";
  bytes = detail::skip_utf8_bom(bytes, data);
  detail::Cursor cursor(bytes, 0, true);
  auto line = [&] { return ", line " + std::to_string(cursor.last_line()); };
  const std::string_view keyword = cursor.next();
  if (keyword.empty()) fail(name, bytes.empty() ? "empty file" : "no OFF header (only comments or blanks)");
  const OffKeyword kw = parse_off_keyword(keyword);
  std::uint64_t first_count = 0;
  // Geomview: "An OFF file may begin with the keyword OFF; it's recommended but optional": a
  // file that starts with its vertex count is an OFF file without the keyword.
  const bool no_keyword = !kw.ok && detail::parse_uint64(keyword, first_count);
  if (!kw.ok && !no_keyword) {
    const std::string kind = detail::sniff_format(bytes);
    std::string what = "not an OFF file (expected 'OFF', found " + detail::quote(keyword);
    if (keyword.size() > 3 && keyword.substr(keyword.size() - 3) == "OFF")
      what = "unknown OFF variant " + detail::quote(keyword) + " (the keyword is [ST][C][N][4][n]OFF)";
    else if (!kind.empty()) what += "; the content looks like " + kind + ")";
    else what += ")";
    fail(name, what);
  }
  if (no_keyword) data.report.warnings.push_back("no OFF keyword (optional in Geomview's format)");
  std::string_view pending = no_keyword ? keyword : cursor.next_on_line();  // the vertex count, if read
  if (pending == "BINARY") fail(name, "binary OFF is not supported");
  if (kw.dimension) {
    // nOFF: the space dimension comes first. Only 3-D vertices make a surface mesh.
    const std::string_view t = pending.empty() ? cursor.next() : pending;
    pending = {};
    std::uint64_t dim = 0;
    if (!detail::parse_uint64(t, dim)) {
      fail(name, "header: dimension " + detail::quote(t) + " of " + detail::quote(keyword) + " is not a non-negative integer" + line());
    }
    if (dim != 3) fail(name, "header: " + std::to_string(dim) + "-dimensional vertices (" + std::string(keyword) + "); only 3-D is read");
  }
  const std::size_t n_coords = kw.homogeneous ? 4 : 3;

  std::uint64_t counts[2] = {0, 0};
  const char* count_names[2] = {"vertex count", "face count"};
  for (int k = 0; k < 2; ++k) {
    const std::string_view t = (k == 0 && !pending.empty()) ? pending : cursor.next();
    if (t.empty()) fail(name, std::string("header: missing ") + count_names[k] + " (truncated file?)");
    if (!detail::parse_uint64(t, counts[k])) {
      fail(name, std::string("header: ") + count_names[k] + " " + detail::quote(t) +
                     " is not a non-negative 64-bit integer" + line());
    }
  }
  // The edge count is informative only and some writers leave it out.
  const std::string_view edges = cursor.next_on_line();
  std::uint64_t n_edges = 0;
  if (edges.empty()) {
    data.report.warnings.push_back("header has no edge count");
  } else if (!detail::parse_uint64(edges, n_edges)) {
    fail(name, "header: edge count " + detail::quote(edges) + " is not a non-negative integer" + line());
  }
  cursor.skip_line();
  const std::uint64_t nv = counts[0], nf = counts[1];
  if (nv > std::numeric_limits<std::uint32_t>::max()) {
    fail(name, "vertex count " + std::to_string(nv) + " does not fit 32-bit indices");
  }
  if (nf == 0) fail(name, "no faces (face count 0)");
  // A vertex record needs at least 6 bytes ("\n0 0 0") and any face record 2 ("\n3", which then
  // fails on its own): counts the file cannot hold are rejected here, before anything is reserved.
  const std::uint64_t rem = cursor.remaining() + 1;
  if (nv > rem / 6 || nf > (rem - 6 * nv) / 2) {
    fail(name, "header claims " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                   " faces, more than the remaining " + std::to_string(cursor.remaining()) +
                   " bytes can hold (truncated file?)");
  }
  data.report.n_file_vertices = static_cast<std::size_t>(nv);
  data.report.n_file_faces = static_cast<std::size_t>(nf);
  data.positions.resize(static_cast<std::size_t>(3 * nv));
  for (std::size_t i = 0; i < nv; ++i) {
    double xyzw[4] = {0.0, 0.0, 0.0, 1.0};
    for (std::size_t c = 0; c < n_coords; ++c) {
      const std::string_view t = cursor.next();
      if (t.empty()) fail(name, "vertex " + std::to_string(i) + ": unexpected end of file (truncated file?)");
      double value = 0.0;
      if (!detail::parse_double(t, value)) {
        fail(name, "vertex " + std::to_string(i) + ": " + detail::quote(t) + " is not a number" + line());
      }
      if (!std::isfinite(value)) {
        fail(name, "vertex " + std::to_string(i) + ": coordinate " + detail::quote(t) + " is not a finite number" + line());
      }
      xyzw[c] = value;
    }
    // 4OFF: homogeneous coordinates, the point is (x/w, y/w, z/w).
    if (xyzw[3] == 0.0) fail(name, "vertex " + std::to_string(i) + ": homogeneous w = 0 (a point at infinity)" + line());
    for (std::size_t c = 0; c < 3; ++c) {
      const double value = xyzw[c] / xyzw[3];
      if (!std::isfinite(value)) {
        fail(name, "vertex " + std::to_string(i) + ": x/w, y/w or z/w is not a finite number" + line());
      }
      data.positions[3 * i + c] = value;
    }
    cursor.skip_line();
  }
  data.triangles.reserve(static_cast<std::size_t>(3 * nf));
  for (std::size_t f = 0; f < nf; ++f) {
    const std::string_view t = cursor.next();
    if (t.empty()) fail(name, "face " + std::to_string(f) + ": unexpected end of file (truncated file?)");
    std::int64_t n = 0;
    if (!detail::parse_int64(t, n)) {
      fail(name, "face " + std::to_string(f) + ": corner count " + detail::quote(t) + " is not an integer" + line());
    }
    if (n < 3) {
      fail(name, "face " + std::to_string(f) + ": " + std::to_string(n) + " vertices, a face needs at least three" + line());
    }
    if (static_cast<std::uint64_t>(n) > cursor.remaining() / 2 + 1) {
      fail(name, "face " + std::to_string(f) + ": " + std::to_string(n) + " corners cannot fit in the rest of the file (truncated file?)" + line());
    }
    // Fan-triangulate on the fly (c0, c_{k-1}, c_k): no per-face buffer.
    std::uint32_t first = 0, previous = 0;
    for (std::int64_t k = 0; k < n; ++k) {
      const std::string_view s = cursor.next();
      if (s.empty()) fail(name, "face " + std::to_string(f) + ": unexpected end of file (truncated file?)");
      std::int64_t index = 0;
      if (!detail::parse_int64(s, index)) {
        fail(name, "face " + std::to_string(f) + ": vertex index " + detail::quote(s) + " is not an integer" + line());
      }
      if (index < 0 || static_cast<std::uint64_t>(index) >= nv) {
        fail(name, "face " + std::to_string(f) + ": vertex index " + std::to_string(index) +
                       " out of range (" + std::to_string(nv) + " vertices)" + line());
      }
      const auto v = static_cast<std::uint32_t>(index);
      if (k == 0) {
        first = v;
      } else if (k >= 2) {
        data.triangles.push_back(first);
        data.triangles.push_back(previous);
        data.triangles.push_back(v);
      }
      previous = v;
    }
    if (n > 3) ++data.report.n_polygons_triangulated;
    cursor.skip_line();  // optional per-face colour
  }
  if (!cursor.at_end()) data.report.warnings.push_back("data after the last face ignored");
  if (cursor.n_comments() > 0) {
    data.report.warnings.push_back(std::to_string(cursor.n_comments()) + " comments skipped");
  }
  if (cursor.saw_cr()) data.report.warnings.push_back("CRLF line endings");
  detail::finish_report(data);
  return data;
}

}  // namespace fl
