// write_mesh: plain positions + triangles in the format named by the extension. Everything goes
// through AtomicFile, so a failed write never leaves a half-written mesh behind. Ascii formats
// print coordinates with std::to_chars shortest round-trip form: exact on read-back, locale
// independent, and stable across runs so that outputs diff.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstring>
#include <limits>

#include "detail/block_writer.h"
#include "detail/io_common.h"

namespace fl {
namespace {

void check_mesh(const std::filesystem::path& path, const std::vector<double>& positions,
                const std::vector<std::uint32_t>& triangles) {
  const std::string name = path.string();
  if (positions.size() % 3 != 0 || triangles.size() % 3 != 0) {
    throw InvalidInput(name + ": positions and triangles must hold multiples of 3 values");
  }
  const std::size_t nv = positions.size() / 3;
  for (std::size_t i = 0; i < triangles.size(); ++i) {
    if (triangles[i] >= nv) {
      throw InvalidInput(name + ": face " + std::to_string(i / 3) + ": vertex index " +
                         std::to_string(triangles[i]) + " out of range (" + std::to_string(nv) +
                         " vertices)");
    }
  }
  if (triangles.size() / 3 > std::numeric_limits<std::uint32_t>::max()) {
    throw InvalidInput(name + ": too many faces for the file formats' 32-bit counts");
  }
}

void append_number(std::string& out, double value) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, r.ptr);
}

void append_number(std::string& out, std::uint64_t value) {
  char buf[24];
  const auto r = std::to_chars(buf, buf + sizeof buf, value);
  out.append(buf, r.ptr);
}

template <typename T>
void append_binary(std::string& out, T value) {
  char buf[sizeof(T)];
  std::memcpy(buf, &value, sizeof(T));  // little-endian host, checked in io_ply.cpp
  out.append(buf, sizeof(T));
}

void write_ply(std::ostream& os, const std::vector<double>& positions,
               const std::vector<std::uint32_t>& triangles) {
  const std::size_t nv = positions.size() / 3, nf = triangles.size() / 3;
  // Double coordinates so that write_mesh → read_mesh is exact.
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment written by featurelines\n";
  out += "element vertex " + std::to_string(nv) + "\n";
  out += "property double x\nproperty double y\nproperty double z\n";
  out += "element face " + std::to_string(nf) + "\n";
  out += "property list uchar int vertex_indices\nend_header\n";
  os.write(out.data(), static_cast<std::streamsize>(out.size()));
  // The positions are already in file layout (little-endian host, checked in io_ply.cpp).
  os.write(reinterpret_cast<const char*>(positions.data()),
           static_cast<std::streamsize>(positions.size() * sizeof(double)));
  detail::write_fixed_records(os, nf, 13, [&](std::size_t f, char* dst) {
    dst[0] = 3;
    for (int c = 0; c < 3; ++c) {
      const auto v = static_cast<std::int32_t>(triangles[3 * f + c]);
      std::memcpy(dst + 1 + 4 * c, &v, 4);
    }
  });
}

void write_stl(std::ostream& os, const std::vector<double>& positions,
               const std::vector<std::uint32_t>& triangles) {
  const std::size_t nf = triangles.size() / 3;
  std::string out(80, ' ');
  // The header must not start with "solid", or naive readers take the file for ascii.
  const char title[] = "featurelines binary STL";
  std::memcpy(out.data(), title, sizeof title - 1);
  append_binary(out, static_cast<std::uint32_t>(nf));
  os.write(out.data(), static_cast<std::streamsize>(out.size()));
  detail::write_fixed_records(os, nf, 50, [&](std::size_t f, char* dst) {
    const double* p[3];
    for (int c = 0; c < 3; ++c) p[c] = positions.data() + 3 * static_cast<std::size_t>(triangles[3 * f + c]);
    const double u[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
    const double v[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
    double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (double& x : n) x = len > 0 ? x / len : 0.0;  // zero normal for a degenerate facet
    float rec[12];
    for (int k = 0; k < 3; ++k) rec[k] = static_cast<float>(n[k]);
    for (int c = 0; c < 3; ++c)
      for (int k = 0; k < 3; ++k) rec[3 + 3 * c + k] = static_cast<float>(p[c][k]);
    std::memcpy(dst, rec, sizeof rec);
    dst[48] = 0;
    dst[49] = 0;
  });
}

void write_off(std::ostream& os, const std::vector<double>& positions,
               const std::vector<std::uint32_t>& triangles) {
  const std::size_t nv = positions.size() / 3, nf = triangles.size() / 3;
  const std::string head = "OFF\n" + std::to_string(nv) + " " + std::to_string(nf) + " 0\n";
  os.write(head.data(), static_cast<std::streamsize>(head.size()));
  detail::write_text_records(os, nv, [&](std::string& out, std::size_t i) {
    for (int k = 0; k < 3; ++k) {
      if (k) out += ' ';
      append_number(out, positions[3 * i + k]);
    }
    out += '\n';
  });
  detail::write_text_records(os, nf, [&](std::string& out, std::size_t f) {
    out += '3';
    for (int c = 0; c < 3; ++c) {
      out += ' ';
      append_number(out, static_cast<std::uint64_t>(triangles[3 * f + c]));
    }
    out += '\n';
  });
}

void write_obj(std::ostream& os, const std::vector<double>& positions,
               const std::vector<std::uint32_t>& triangles) {
  const std::size_t nv = positions.size() / 3, nf = triangles.size() / 3;
  const std::string head = "# written by featurelines\n";
  os.write(head.data(), static_cast<std::streamsize>(head.size()));
  detail::write_text_records(os, nv, [&](std::string& out, std::size_t i) {
    out += 'v';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append_number(out, positions[3 * i + k]);
    }
    out += '\n';
  });
  detail::write_text_records(os, nf, [&](std::string& out, std::size_t f) {
    out += 'f';
    for (int c = 0; c < 3; ++c) {
      out += ' ';
      append_number(out, static_cast<std::uint64_t>(triangles[3 * f + c]) + 1);  // 1-based
    }
    out += '\n';
  });
}

}  // namespace

void write_mesh(const std::filesystem::path& path, const std::vector<double>& positions,
                const std::vector<std::uint32_t>& triangles) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (ext == ".ply" || ext == ".stl" || ext == ".off" || ext == ".obj") {
    check_mesh(path, positions, triangles);
  } else {
    throw InvalidInput(path.string() + ": unknown mesh extension " +
                       (ext.empty() ? std::string("(none)") : "'" + ext + "'") +
                       " (expected .ply, .stl, .off or .obj)");
  }
  AtomicFile file(path);
  if (ext == ".ply") {
    write_ply(file.stream(), positions, triangles);
  } else if (ext == ".stl") {
    write_stl(file.stream(), positions, triangles);
  } else if (ext == ".off") {
    write_off(file.stream(), positions, triangles);
  } else {
    write_obj(file.stream(), positions, triangles);
  }
  file.commit();
}

}  // namespace fl
