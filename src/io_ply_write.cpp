// write_vertex_ply: the per-vertex result file read back by the renderer and the viewer.
// Standard PLY 1.0 (MeshLab, CloudCompare and Open3D open it); the property list is part of
// the output contract documented in io.h. Missing attributes are written as zeros so that a
// partial result can still be inspected.
#include <charconv>
#include <cstring>

#include "detail/block_writer.h"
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
  check_size(path, a.face_region, nf, "face_region");
  const bool regions = !a.face_region.empty();

  std::string out = "ply\n";
  out += ascii ? "format ascii 1.0\n" : "format binary_little_endian 1.0\n";
  out += "comment written by featurelines " FL_VERSION "\n";
  out += "element vertex " + std::to_string(nv) + "\n";
  for (const char* n : kFloatNames) out += std::string("property float ") + n + "\n";
  out += "property uchar saliency\nproperty uchar feature\nproperty char convexity\n";
  out += "property uchar red\nproperty uchar green\nproperty uchar blue\n";
  out += "element face " + std::to_string(nf) + "\n";
  out += "property list uchar int vertex_indices\n";
  if (regions) out += "property int region\n";
  out += "end_header\n";

  // One vertex's 14 floats and 6 bytes; missing attributes are zeros.
  struct Record {
    float f[14];
    std::uint8_t b[6];  // saliency, feature, convexity (as char), red, green, blue
  };
  auto record = [&](std::size_t i) {
    Record r;
    for (int k = 0; k < 3; ++k) {
      r.f[k] = static_cast<float>(mesh.positions[3 * i + k]);
      r.f[3 + k] = value_or_zero(a.normals, 3 * i + k);
      r.f[8 + k] = value_or_zero(a.e2, 3 * i + k);
      r.f[11 + k] = value_or_zero(a.e3, 3 * i + k);
    }
    r.f[6] = value_or_zero(a.k1, i);
    r.f[7] = value_or_zero(a.k2, i);
    r.b[0] = value_or_zero(a.saliency, i);
    r.b[1] = value_or_zero(a.feature, i);
    r.b[2] = static_cast<std::uint8_t>(value_or_zero(a.convexity, i));
    for (int k = 0; k < 3; ++k) r.b[3 + k] = value_or_zero(a.rgb, 3 * i + k);
    return r;
  };

  AtomicFile file(path, true);
  std::ostream& os = file.stream();
  os.write(out.data(), static_cast<std::streamsize>(out.size()));
  if (ascii) {
    detail::write_text_records(os, nv, [&](std::string& s, std::size_t i) {
      const Record r = record(i);
      for (int k = 0; k < 14; ++k) {
        if (k) s += ' ';
        append_float(s, r.f[k]);
      }
      const long ints[6] = {long(r.b[0]), long(r.b[1]), long(static_cast<std::int8_t>(r.b[2])),
                            long(r.b[3]), long(r.b[4]), long(r.b[5])};
      for (long v : ints) {
        s += ' ';
        append_int(s, v);
      }
      s += '\n';
    });
    detail::write_text_records(os, nf, [&](std::string& s, std::size_t t) {
      s += '3';
      for (int c = 0; c < 3; ++c) {
        s += ' ';
        append_int(s, static_cast<long>(mesh.triangles[3 * t + c]));
      }
      if (regions) {
        s += ' ';
        append_int(s, static_cast<long>(a.face_region[t]));
      }
      s += '\n';
    });
  } else {
    // Fixed layout, little-endian host (checked in io_ply.cpp): 14 floats then 6 bytes.
    detail::write_fixed_records(os, nv, 62, [&](std::size_t i, char* dst) {
      const Record r = record(i);
      std::memcpy(dst, r.f, sizeof r.f);
      std::memcpy(dst + sizeof r.f, r.b, sizeof r.b);
    });
    detail::write_fixed_records(os, nf, regions ? 17 : 13, [&](std::size_t t, char* dst) {
      dst[0] = 3;
      for (int c = 0; c < 3; ++c) {
        const auto v = static_cast<std::int32_t>(mesh.triangles[3 * t + c]);
        std::memcpy(dst + 1 + 4 * c, &v, 4);
      }
      if (regions) std::memcpy(dst + 13, &a.face_region[t], 4);
    });
  }
  file.commit();
}

}  // namespace fl
