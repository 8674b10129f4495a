// write_vertex_ply: the per-vertex result file read back by the renderer and the viewer.
// Standard PLY 1.0 (MeshLab, CloudCompare and Open3D open it); the property list is part of
// the output contract documented in io.h. Missing attributes are written as zeros so that a
// partial result can still be inspected.
#include <charconv>
#include <cstring>

#include "detail/io_common.h"
#include "featurelines/mesh.h"

namespace fl {
namespace {

constexpr const char* kFloatNames[14] = {"x",   "y",   "z",   "nx",  "ny",  "nz",  "k1",
                                         "k2",  "e2x", "e2y", "e2z", "e3x", "e3y", "e3z"};

template <typename T>
void check_size(const std::filesystem::path& path, const std::vector<T>& v, std::size_t expected,
                const char* what) {
  if (!v.empty() && v.size() != expected) {
    throw InvalidInput(path.string() + ": attribute " + what + " has " + std::to_string(v.size()) +
                       " values, expected " + std::to_string(expected) + " (or none)");
  }
}

template <typename T>
T value_or_zero(const std::vector<T>& v, std::size_t i) {
  return v.empty() ? T(0) : v[i];
}

template <typename T>
void append_binary(std::string& out, T value) {
  char buf[sizeof(T)];
  std::memcpy(buf, &value, sizeof(T));  // little-endian host, checked in io_ply.cpp
  out.append(buf, sizeof(T));
}

// %.7g-equivalent through to_chars: locale independent; 7 significant digits keep float
// outputs stable to diff without pretending to more precision than the values have.
void append_float(std::string& out, float value) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, value, std::chars_format::general, 7);
  out.append(buf, r.ptr);
}

void append_int(std::string& out, long value) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, r.ptr);
}

}  // namespace

void write_vertex_ply(const std::filesystem::path& path, const TriMesh& mesh,
                      const VertexPlyAttributes& a, bool ascii) {
  const std::size_t nv = mesh.n_vertices(), nf = mesh.n_faces();
  check_size(path, a.normals, 3 * nv, "normals");
  check_size(path, a.k1, nv, "k1");
  check_size(path, a.k2, nv, "k2");
  check_size(path, a.e2, 3 * nv, "e2");
  check_size(path, a.e3, 3 * nv, "e3");
  check_size(path, a.saliency, nv, "saliency");
  check_size(path, a.feature, nv, "feature");
  check_size(path, a.convexity, nv, "convexity");
  check_size(path, a.rgb, 3 * nv, "rgb");

  std::string out = "ply\n";
  out += ascii ? "format ascii 1.0\n" : "format binary_little_endian 1.0\n";
  out += "comment written by featurelines " FL_VERSION "\n";
  out += "element vertex " + std::to_string(nv) + "\n";
  for (const char* n : kFloatNames) out += std::string("property float ") + n + "\n";
  out += "property uchar saliency\nproperty uchar feature\nproperty char convexity\n";
  out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out += "element face " + std::to_string(nf) + "\n";
  out += "property list uchar int vertex_indices\nend_header\n";
  out.reserve(out.size() + (ascii ? 120 : 62) * nv + (ascii ? 24 : 13) * nf);

  for (std::size_t i = 0; i < nv; ++i) {
    float f[14];
    for (int k = 0; k < 3; ++k) {
      f[k] = static_cast<float>(mesh.positions[3 * i + k]);
      f[3 + k] = value_or_zero(a.normals, 3 * i + k);
      f[8 + k] = value_or_zero(a.e2, 3 * i + k);
      f[11 + k] = value_or_zero(a.e3, 3 * i + k);
    }
    f[6] = value_or_zero(a.k1, i);
    f[7] = value_or_zero(a.k2, i);
    const std::uint8_t saliency = value_or_zero(a.saliency, i);
    const std::uint8_t feature = value_or_zero(a.feature, i);
    const std::int8_t convexity = value_or_zero(a.convexity, i);
    const std::uint8_t rgb[3] = {value_or_zero(a.rgb, 3 * i), value_or_zero(a.rgb, 3 * i + 1),
                                 value_or_zero(a.rgb, 3 * i + 2)};
    if (ascii) {
      for (int k = 0; k < 14; ++k) {
        if (k) out += ' ';
        append_float(out, f[k]);
      }
      for (long v : {long(saliency), long(feature), long(convexity), long(rgb[0]), long(rgb[1]), long(rgb[2])}) {
        out += ' ';
        append_int(out, v);
      }
      out += '\n';
    } else {
      for (float v : f) append_binary(out, v);
      append_binary(out, saliency);
      append_binary(out, feature);
      append_binary(out, convexity);
      for (std::uint8_t c : rgb) append_binary(out, c);
    }
  }
  for (std::size_t t = 0; t < nf; ++t) {
    if (ascii) {
      out += '3';
      for (int c = 0; c < 3; ++c) {
        out += ' ';
        append_int(out, static_cast<long>(mesh.triangles[3 * t + c]));
      }
      out += '\n';
    } else {
      append_binary<std::uint8_t>(out, 3);
      for (int c = 0; c < 3; ++c) append_binary(out, static_cast<std::int32_t>(mesh.triangles[3 * t + c]));
    }
  }
  AtomicFile file(path, true);
  file.stream().write(out.data(), static_cast<std::streamsize>(out.size()));
  file.commit();
}

}  // namespace fl
