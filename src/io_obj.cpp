// OBJ reader on top of tinyobjloader. We use its callback API rather than LoadObj(): LoadObj
// silently resolves negative (relative) indices, drops faces with fewer than three corners,
// and hands back per-shape index lists, whereas the callback sees every `v` in file order
// (vertex i stays vertex i) and every `f` with its raw indices, so we can reject what our
// contract forbids.
//
// Negative indices are relative (OBJ spec: -1 is the most recent vertex); they are resolved
// against the vertices read before the face record.
//
// tinyobjloader cannot report two things we must reject, so a light validating pass over the
// `v` and `f` lines runs first: it turns an unparsable coordinate ("nan", "abc", a missing z)
// into 0.0 without a word, and it reads indices with atoi, which wraps values beyond 32 bits.
// The coordinates are taken from that pass (fast_float, correctly rounded): tinyobjloader's own
// number parser is not, e.g. "1.25" comes back as 1.2500000000000002, which would break exact
// round trips. tinyobjloader's values are still compared with ours, as a cross-check that both
// passes saw the same records.
#include <tiny_obj_loader.h>

#include <algorithm>
#include <istream>
#include <limits>
#include <streambuf>

#include "detail/io_common.h"

namespace fl {
namespace {

using detail::fail;

static_assert(sizeof(tinyobj::real_t) == sizeof(double),
              "link tinyobjloader::tinyobjloader_double: float coordinates would lose precision");

// An istream over the in-memory buffer, so that tinyobjloader does not need a copy of it.
class ViewBuf : public std::streambuf {
 public:
  explicit ViewBuf(std::string_view bytes) {
    char* p = const_cast<char*>(bytes.data());  // read only: the get area is never written
    setg(p, p, p + bytes.size());
  }
};

bool is_blank(char c) { return c == ' ' || c == '\t'; }

std::string_view next_word(std::string_view line, std::size_t& i) {
  while (i < line.size() && is_blank(line[i])) ++i;
  const std::size_t start = i;
  while (i < line.size() && !is_blank(line[i])) ++i;
  return line.substr(start, i - start);
}

struct Scan {
  std::size_t n_vertices = 0, n_faces = 0;
  bool crlf = false;
};

// Checks the `v` and `f` records the way tinyobjloader splits them (lines end at '\n', '\r' or
// "\r\n"; a record starts with its letter and a blank after optional leading blanks).
Scan validate(std::string_view bytes, const std::string& name, std::vector<double>& positions) {
  Scan scan;
  std::size_t pos = 0, line_no = 0;
  while (pos < bytes.size()) {
    std::size_t end = pos;
    while (end < bytes.size() && bytes[end] != '\n' && bytes[end] != '\r') ++end;
    std::string_view line = bytes.substr(pos, end - pos);
    ++line_no;
    if (end < bytes.size() && bytes[end] == '\r') {
      scan.crlf = true;
      if (end + 1 < bytes.size() && bytes[end + 1] == '\n') ++end;
    }
    pos = end + 1;
    std::size_t i = 0;
    while (i < line.size() && is_blank(line[i])) ++i;
    if (i + 1 >= line.size() || !is_blank(line[i + 1])) continue;
    const std::string at = ", line " + std::to_string(line_no);
    if (line[i] == 'v') {
      i += 2;
      for (int c = 0; c < 3; ++c) {
        const std::string_view t = next_word(line, i);
        if (t.empty()) {
          fail(name, "vertex " + std::to_string(scan.n_vertices) + ": fewer than three coordinates" + at);
        }
        double value = 0.0;
        if (!detail::parse_double(t, value)) {
          fail(name, "vertex " + std::to_string(scan.n_vertices) + ": " + detail::quote(t) + " is not a number" + at);
        }
        if (!std::isfinite(value)) {
          fail(name, "vertex " + std::to_string(scan.n_vertices) + ": coordinate " + detail::quote(t) + " is not a finite number" + at);
        }
        positions.push_back(value);
      }
      ++scan.n_vertices;
    } else if (line[i] == 'f') {
      i += 2;
      std::size_t corners = 0;
      for (std::string_view t = next_word(line, i); !t.empty(); t = next_word(line, i)) {
        const std::string_view v = t.substr(0, t.find('/'));
        std::int64_t index = 0;
        const std::string face = "face " + std::to_string(scan.n_faces) + ": ";
        if (!detail::parse_int64(v, index)) {
          fail(name, face + "vertex index " + detail::quote(v) + " is not an integer" + at);
        }
        // A negative index is relative: -1 is the last vertex defined before this record.
        if (index < -static_cast<std::int64_t>(scan.n_vertices)) {
          fail(name, face + "relative vertex index " + std::to_string(index) + " reaches before the first vertex (" +
                         std::to_string(scan.n_vertices) + " vertices defined so far)" + at);
        }
        if (index == 0 || index > std::numeric_limits<std::int32_t>::max()) {
          fail(name, face + "vertex index " + std::to_string(index) + " out of range (OBJ indices start at 1)" + at);
        }
        ++corners;
      }
      if (corners < 3) {
        fail(name, "face " + std::to_string(scan.n_faces) + ": " + std::to_string(corners) + " vertices, a face needs at least three" + at);
      }
      ++scan.n_faces;
    }
  }
  return scan;
}

struct Collector {
  MeshData* data;
  std::size_t n_vertices;  // from the validating pass: indices may refer forward
  std::size_t n_seen_vertices = 0;
  std::size_t n_disagreements = 0;
  std::size_t n_faces = 0;
  const std::string* name;
  std::string error;  // set inside a callback; thrown after tinyobjloader returns
  std::vector<std::uint32_t> corners;
};

void on_vertex(void* user, tinyobj::real_t x, tinyobj::real_t y, tinyobj::real_t z, tinyobj::real_t) {
  auto& c = *static_cast<Collector*>(user);
  const std::size_t i = c.n_seen_vertices++;
  if (i >= c.n_vertices) return;
  const double theirs[3] = {x, y, z};
  for (int k = 0; k < 3; ++k) {
    const double ours = c.data->positions[3 * i + static_cast<std::size_t>(k)];
    // Their parser is off by a few ulps at most; anything bigger means a different token.
    if (!(std::abs(theirs[k] - ours) <= 1e-9 * std::max(1.0, std::abs(ours)))) ++c.n_disagreements;
  }
}

void on_face(void* user, tinyobj::index_t* indices, int n) {
  auto& c = *static_cast<Collector*>(user);
  const std::size_t face = c.n_faces++;
  if (!c.error.empty()) return;
  c.corners.clear();
  for (int k = 0; k < n; ++k) {
    // Raw as written in the file: 1-based, or negative = relative to the vertices read so far
    // (the validating pass checked that it reaches a vertex).
    const std::int64_t raw = indices[k].vertex_index;
    const std::int64_t index = raw < 0 ? static_cast<std::int64_t>(c.n_seen_vertices) + raw + 1 : raw;
    if (index < 1 || static_cast<std::size_t>(index) > c.n_vertices) {
      c.error = "face " + std::to_string(face) + ": vertex index " + std::to_string(raw) +
                " out of range (" + std::to_string(c.n_vertices) + " vertices, OBJ indices start at 1)";
      return;
    }
    c.corners.push_back(static_cast<std::uint32_t>(index - 1));
  }
  if (c.corners.size() < 3) {
    c.error = "face " + std::to_string(face) + ": " + std::to_string(c.corners.size()) + " vertices, a face needs at least three";
    return;
  }
  if (c.corners.size() > 3) ++c.data->report.n_polygons_triangulated;
  detail::append_fan(c.data->triangles, c.corners.data(), c.corners.size());
}

}  // namespace

MeshData read_obj(std::string_view bytes, const std::string& name) {
  MeshData data;
  data.report.format = "obj";
  bytes = detail::skip_utf8_bom(bytes, data);
  if (bytes.empty()) fail(name, "empty file");
  // tinyobjloader works on C strings: a NUL would silently cut a line short.
  if (std::memchr(bytes.data(), '\0', bytes.size()) != nullptr) {
    const std::string kind = detail::sniff_format(bytes);
    fail(name, "not a text OBJ file (contains NUL bytes" +
                   (kind.empty() ? std::string() : "; the content looks like " + kind) + ")");
  }
  const Scan scan = validate(bytes, name, data.positions);
  if (scan.n_faces == 0) {
    const std::string kind = detail::sniff_format(bytes);
    fail(name, "no faces (no 'f' records" +
                   (kind.empty() || kind == "OBJ or text" ? std::string() : "; the content looks like " + kind) + ")");
  }
  data.triangles.reserve(3 * scan.n_faces);
  Collector collector{&data, scan.n_vertices, 0, 0, 0, &name, {}, {}};
  tinyobj::callback_t callbacks;
  callbacks.vertex_cb = on_vertex;
  callbacks.index_cb = on_face;
  ViewBuf buffer(bytes);
  std::istream in(&buffer);
  std::string warn, err;
  // No MaterialReader: materials are irrelevant here and must not open other files.
  const bool ok = tinyobj::LoadObjWithCallback(in, callbacks, &collector, nullptr, &warn, &err);
  if (!collector.error.empty()) fail(name, collector.error);
  if (!ok) fail(name, "tinyobjloader: " + (err.empty() ? std::string("parse failed") : err.substr(0, err.find('\n'))));
  // The validating pass and tinyobjloader must agree on what the records are.
  if (collector.n_seen_vertices != scan.n_vertices || collector.n_faces != scan.n_faces ||
      collector.n_disagreements > 0) {
    fail(name, "internal: tinyobjloader read " + std::to_string(collector.n_seen_vertices) +
                   " vertices and " + std::to_string(collector.n_faces) + " faces, expected " +
                   std::to_string(scan.n_vertices) + " and " + std::to_string(scan.n_faces) + " (" +
                   std::to_string(collector.n_disagreements) + " coordinates disagree)");
  }
  data.report.n_file_vertices = scan.n_vertices;
  data.report.n_file_faces = scan.n_faces;
  if (scan.crlf) data.report.warnings.push_back("CRLF line endings");
  detail::finish_report(data);
  return data;
}

}  // namespace fl
