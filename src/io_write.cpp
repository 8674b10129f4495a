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

std::string ply_bytes(const std::vector<double>& positions, const std::vector<std::uint32_t>& triangles) {
  const std::size_t nv = positions.size() / 3, nf = triangles.size() / 3;
  // Double coordinates so that write_mesh → read_mesh is exact.
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment written by featurelines\n";
  out += "element vertex " + std::to_string(nv) + "\n";
  out += "property double x\nproperty double y\nproperty double z\n";
  out += "element face " + std::to_string(nf) + "\n";
  out += "property list uchar int vertex_indices\nend_header\n";
  out.reserve(out.size() + 24 * nv + 13 * nf);
  for (double v : positions) append_binary(out, v);
  for (std::size_t f = 0; f < nf; ++f) {
    append_binary<std::uint8_t>(out, 3);
    for (int c = 0; c < 3; ++c) append_binary(out, static_cast<std::int32_t>(triangles[3 * f + c]));
  }
  return out;
}

std::string stl_bytes(const std::vector<double>& positions, const std::vector<std::uint32_t>& triangles) {
  const std::size_t nf = triangles.size() / 3;
  std::string out(80, ' ');
  // The header must not start with "solid", or naive readers take the file for ascii.
  const char title[] = "featurelines binary STL";
  std::memcpy(out.data(), title, sizeof title - 1);
  append_binary(out, static_cast<std::uint32_t>(nf));
  out.reserve(84 + 50 * nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const double* p[3];
    for (int c = 0; c < 3; ++c) p[c] = positions.data() + 3 * static_cast<std::size_t>(triangles[3 * f + c]);
    const double u[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
    const double v[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
    double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double len = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    for (double& x : n) x = len > 0 ? x / len : 0.0;  // zero normal for a degenerate facet
    for (double x : n) append_binary(out, static_cast<float>(x));
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < 3; ++k) append_binary(out, static_cast<float>(p[c][k]));
    }
    append_binary<std::uint16_t>(out, 0);
  }
  return out;
}

std::string off_bytes(const std::vector<double>& positions, const std::vector<std::uint32_t>& triangles) {
  const std::size_t nv = positions.size() / 3, nf = triangles.size() / 3;
  std::string out = "OFF\n" + std::to_string(nv) + " " + std::to_string(nf) + " 0\n";
  for (std::size_t i = 0; i < nv; ++i) {
    for (int k = 0; k < 3; ++k) {
      if (k) out += ' ';
      append_number(out, positions[3 * i + k]);
    }
    out += '\n';
  }
  for (std::size_t f = 0; f < nf; ++f) {
    out += '3';
    for (int c = 0; c < 3; ++c) {
      out += ' ';
      append_number(out, static_cast<std::uint64_t>(triangles[3 * f + c]));
    }
    out += '\n';
  }
  return out;
}

std::string obj_bytes(const std::vector<double>& positions, const std::vector<std::uint32_t>& triangles) {
  const std::size_t nv = positions.size() / 3, nf = triangles.size() / 3;
  std::string out = "# written by featurelines\n";
  for (std::size_t i = 0; i < nv; ++i) {
    out += 'v';
    for (int k = 0; k < 3; ++k) {
      out += ' ';
      append_number(out, positions[3 * i + k]);
    }
    out += '\n';
  }
  for (std::size_t f = 0; f < nf; ++f) {
    out += 'f';
    for (int c = 0; c < 3; ++c) {
      out += ' ';
      append_number(out, static_cast<std::uint64_t>(triangles[3 * f + c]) + 1);  // 1-based
    }
    out += '\n';
  }
  return out;
}

}  // namespace

void write_mesh(const std::filesystem::path& path, const std::vector<double>& positions,
                const std::vector<std::uint32_t>& triangles) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  std::string bytes;
  if (ext == ".ply" || ext == ".stl" || ext == ".off" || ext == ".obj") {
    check_mesh(path, positions, triangles);
  }
  if (ext == ".ply") {
    bytes = ply_bytes(positions, triangles);
  } else if (ext == ".stl") {
    bytes = stl_bytes(positions, triangles);
  } else if (ext == ".off") {
    bytes = off_bytes(positions, triangles);
  } else if (ext == ".obj") {
    bytes = obj_bytes(positions, triangles);
  } else {
    throw InvalidInput(path.string() + ": unknown mesh extension " +
                       (ext.empty() ? std::string("(none)") : "'" + ext + "'") +
                       " (expected .ply, .stl, .off or .obj)");
  }
  AtomicFile file(path);
  file.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  file.commit();
}

}  // namespace fl
