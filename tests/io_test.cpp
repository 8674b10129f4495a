// Readers and writers: round trips for every format, every malformed-input case of the
// contract in docs/io.md (each must be one InvalidInput/IoError line naming file and element),
// and the public meshes of ../shared/data when present.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>

#include "featurelines/errors.h"
#include "featurelines/io.h"
#include "featurelines/mesh.h"

namespace fs = std::filesystem;

namespace {

// Octahedron whose faces introduce the vertices in order 0..5, so that STL welding (first
// occurrence order) must give back exactly the original vertex order. Coordinates are exact in
// float so that the float-only STL round-trips bit for bit.
const std::vector<double> kOctaPositions = {1.25, 0, 0,  0, 1.5, 0,  0, 0, 0.75,
                                            -1.25, 0, 0, 0, -1.5, 0, 0, 0, -0.75};
const std::vector<std::uint32_t> kOctaTriangles = {0, 1, 2, 1, 3, 2, 3, 4, 2, 4, 0, 2,
                                                   1, 0, 5, 3, 1, 5, 4, 3, 5, 0, 4, 5};

class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("fl_io_test_" + std::to_string(::getpid()) + "_" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add, ec);
    fs::remove_all(dir_, ec);
  }

  fs::path write(const std::string& name, const std::string& bytes) {
    const fs::path p = dir_ / name;
    std::ofstream out(p, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return p;
  }

  // Reads \p name and returns the InvalidInput message; fails the test if nothing is thrown.
  std::string invalid(const std::string& name, const std::string& bytes) {
    const fs::path p = write(name, bytes);
    try {
      fl::read_mesh(p);
    } catch (const fl::InvalidInput& e) {
      const std::string what = e.what();
      EXPECT_EQ(what.find('\n'), std::string::npos) << "not one line: " << what;
      EXPECT_EQ(what.rfind(p.string() + ": ", 0), 0u) << "does not name the file: " << what;
      return what;
    } catch (const std::exception& e) {
      ADD_FAILURE() << "wrong exception type: " << e.what();
      return {};
    }
    ADD_FAILURE() << name << " was accepted";
    return {};
  }

  fs::path dir_;
};

#define EXPECT_CONTAINS(haystack, needle) \
  EXPECT_NE(std::string(haystack).find(needle), std::string::npos) << (haystack)

std::string le32(std::uint32_t v) { return std::string(reinterpret_cast<const char*>(&v), 4); }
std::string lef(float v) { return std::string(reinterpret_cast<const char*>(&v), 4); }
std::string be32(std::uint32_t v) {
  const char b[4] = {char(v >> 24), char(v >> 16), char(v >> 8), char(v)};
  return std::string(b, 4);
}
std::string bef(float v) { return be32(std::bit_cast<std::uint32_t>(v)); }

const std::string kTetraAsciiPly =
    "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\n"
    "property float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n"
    "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

const std::string kTetraOff = "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";

const std::string kTetraObj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";

const std::vector<std::uint32_t> kTetraTriangles = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3};
const std::vector<double> kTetraPositions = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};

std::string binary_stl(const std::string& header80, const std::vector<double>& p,
                       const std::vector<std::uint32_t>& t) {
  std::string out = header80;
  out.resize(80, ' ');
  out += le32(static_cast<std::uint32_t>(t.size() / 3));
  for (std::size_t f = 0; f < t.size() / 3; ++f) {
    out += lef(0) + lef(0) + lef(0);
    for (int c = 0; c < 3; ++c) {
      for (int k = 0; k < 3; ++k) out += lef(static_cast<float>(p[3 * t[3 * f + c] + k]));
    }
    out += std::string(2, '\0');
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Round trips

TEST_F(IoTest, RoundTripEveryFormatKeepsPositionsAndOrder) {
  for (const char* ext : {".ply", ".stl", ".off", ".obj", ".PLY"}) {
    const fs::path p = dir_ / (std::string("octa") + ext);
    fl::write_mesh(p, kOctaPositions, kOctaTriangles);
    const fl::MeshData m = fl::read_mesh(p);
    EXPECT_EQ(m.positions, kOctaPositions) << ext;
    EXPECT_EQ(m.triangles, kOctaTriangles) << ext;
    EXPECT_TRUE(m.report.warnings.empty()) << ext << ": " << m.report.warnings.front();
  }
}

TEST_F(IoTest, StlWeldingRestoresSharedVertexCount) {
  const fs::path p = dir_ / "octa.stl";
  fl::write_mesh(p, kOctaPositions, kOctaTriangles);
  const fl::MeshData m = fl::read_mesh(p);
  EXPECT_EQ(m.report.format, "stl-binary");
  EXPECT_EQ(m.report.n_file_vertices, 24u);
  EXPECT_EQ(m.positions.size() / 3, 6u);
  EXPECT_EQ(m.report.n_welded_vertices, 18u);
}

TEST_F(IoTest, AsciiRoundTripIsExactForArbitraryDoubles) {
  // to_chars shortest form must read back bit for bit (OFF: fast_float, OBJ: tinyobjloader).
  std::vector<double> p = kOctaPositions;
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = p[i] / 3.0 + 0.1 * static_cast<double>(i) + 1e-7;
  for (const char* ext : {".off", ".ply"}) {
    const fs::path path = dir_ / (std::string("octa") + ext);
    fl::write_mesh(path, p, kOctaTriangles);
    EXPECT_EQ(fl::read_mesh(path).positions, p) << ext;
  }
  // tinyobjloader's own number parser is not correctly rounded: allow a few ulps.
  const fs::path obj = dir_ / "octa.obj";
  fl::write_mesh(obj, p, kOctaTriangles);
  const auto m = fl::read_mesh(obj);
  ASSERT_EQ(m.positions.size(), p.size());
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_DOUBLE_EQ(m.positions[i], p[i]);
}

fl::VertexPlyAttributes sample_attributes(std::size_t nv) {
  fl::VertexPlyAttributes a;
  for (std::size_t i = 0; i < nv; ++i) {
    const float s = static_cast<float>(i);
    for (int k = 0; k < 3; ++k) {
      a.normals.push_back(0.125f * s + static_cast<float>(k) * 0.3333333f);
      a.e2.push_back(-0.1f * s - static_cast<float>(k));
      a.e3.push_back(1.0f / (s + 1.0f + static_cast<float>(k)));
      a.rgb.push_back(static_cast<std::uint8_t>(40 * i + static_cast<std::size_t>(k)));
    }
    a.k1.push_back(3.14159265f * s);
    a.k2.push_back(-1e-5f * s);
    a.saliency.push_back(static_cast<std::uint8_t>(i % 3));
    a.feature.push_back(static_cast<std::uint8_t>(1u << (i % 4)));
    a.convexity.push_back(static_cast<std::int8_t>(static_cast<int>(i % 3) - 1));
  }
  return a;
}

void check_vertex_ply(const fl::MeshData& m, const fl::VertexPlyAttributes& a, double rel) {
  const char* names[] = {"nx",  "ny",  "nz",  "k1",       "k2",      "e2x",       "e2y",
                         "e2z", "e3x", "e3y", "e3z",      "saliency", "feature", "convexity",
                         "red", "green", "blue"};
  ASSERT_EQ(m.vertex_properties.size(), std::size(names));
  const std::size_t nv = m.positions.size() / 3;
  for (std::size_t k = 0; k < std::size(names); ++k) {
    EXPECT_EQ(m.vertex_properties[k].name, names[k]);
    ASSERT_EQ(m.vertex_properties[k].values.size(), nv);
  }
  auto near = [&](double got, double want, const std::string& what) {
    EXPECT_NEAR(got, want, rel * std::max(1.0, std::abs(want))) << what;
  };
  for (std::size_t i = 0; i < nv; ++i) {
    for (int c = 0; c < 3; ++c) {
      near(m.vertex_properties[0 + c].values[i], a.normals[3 * i + c], "normal");
      near(m.vertex_properties[5 + c].values[i], a.e2[3 * i + c], "e2");
      near(m.vertex_properties[8 + c].values[i], a.e3[3 * i + c], "e3");
      EXPECT_EQ(m.vertex_properties[14 + c].values[i], a.rgb[3 * i + c]);
    }
    near(m.vertex_properties[3].values[i], a.k1[i], "k1");
    near(m.vertex_properties[4].values[i], a.k2[i], "k2");
    EXPECT_EQ(m.vertex_properties[11].values[i], a.saliency[i]);
    EXPECT_EQ(m.vertex_properties[12].values[i], a.feature[i]);
    EXPECT_EQ(m.vertex_properties[13].values[i], a.convexity[i]);
  }
}

TEST_F(IoTest, VertexPlyRoundTripBinaryAndAscii) {
  fl::TriMesh mesh;
  mesh.positions = kOctaPositions;
  mesh.triangles = kOctaTriangles;
  const auto a = sample_attributes(6);
  fl::ReadOptions keep;
  keep.keep_vertex_properties = true;
  for (bool ascii : {false, true}) {
    const fs::path p = dir_ / (ascii ? "a.vertices.ply" : "b.vertices.ply");
    fl::write_vertex_ply(p, mesh, a, ascii);
    const auto m = fl::read_mesh(p, keep);
    EXPECT_EQ(m.report.format, ascii ? "ply-ascii" : "ply-binary-le");
    EXPECT_EQ(m.positions, kOctaPositions);
    EXPECT_EQ(m.triangles, kOctaTriangles);
    check_vertex_ply(m, a, ascii ? 1e-6 : 0.0);
  }
}

TEST_F(IoTest, VertexPlyHeaderIsTheDocumentedLayout) {
  fl::TriMesh mesh;
  mesh.positions = kOctaPositions;
  mesh.triangles = kOctaTriangles;
  const fs::path p = dir_ / "h.vertices.ply";
  fl::write_vertex_ply(p, mesh, {});
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string bytes = ss.str();
  const std::string header = bytes.substr(0, bytes.find("end_header\n") + 11);
  std::string expected = "ply\nformat binary_little_endian 1.0\ncomment written by featurelines " FL_VERSION "\nelement vertex 6\n";
  for (const char* n : {"x", "y", "z", "nx", "ny", "nz", "k1", "k2", "e2x", "e2y", "e2z", "e3x", "e3y", "e3z"}) {
    expected += std::string("property float ") + n + "\n";
  }
  expected += "property uchar saliency\nproperty uchar feature\nproperty char convexity\n"
              "property uchar red\nproperty uchar green\nproperty uchar blue\nelement face 8\n"
              "property list uchar int vertex_indices\nend_header\n";
  EXPECT_EQ(header, expected);
  EXPECT_EQ(bytes.size(), header.size() + 6 * 62 + 8 * 13);
}

TEST_F(IoTest, VertexPlyWithEmptyAttributesWritesZeros) {
  fl::TriMesh mesh;
  mesh.positions = kOctaPositions;
  mesh.triangles = kOctaTriangles;
  fl::VertexPlyAttributes a;
  a.k1.assign(6, 2.5f);  // only one attribute present: a partial result
  const fs::path p = dir_ / "z.vertices.ply";
  fl::write_vertex_ply(p, mesh, a, true);
  fl::ReadOptions keep;
  keep.keep_vertex_properties = true;
  const auto m = fl::read_mesh(p, keep);
  ASSERT_EQ(m.vertex_properties.size(), 17u);
  for (const auto& vp : m.vertex_properties) {
    for (double v : vp.values) EXPECT_EQ(v, vp.name == "k1" ? 2.5 : 0.0) << vp.name;
  }
  a.k2.assign(5, 1.0f);  // wrong length: refused rather than written misaligned
  EXPECT_THROW(fl::write_vertex_ply(p, mesh, a), fl::InvalidInput);
}

// ---------------------------------------------------------------------------------------------
// AtomicFile and writers

TEST_F(IoTest, AtomicFileLeavesNoTemporary) {
  const fs::path target = dir_ / "out.txt";
  {
    fl::AtomicFile f(target, false);
    f.stream() << "hello\n";
    f.commit();
  }
  {
    fl::AtomicFile f(dir_ / "never.txt", false);
    f.stream() << "partial";
    // no commit: the destructor must remove the temporary and never create the target
  }
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir_)) names.push_back(e.path().filename().string());
  ASSERT_EQ(names.size(), 1u) << names.back();
  EXPECT_EQ(names[0], "out.txt");
}

TEST_F(IoTest, AtomicFileThrowsIoErrorForMissingDirectory) {
  const fs::path target = dir_ / "no" / "such" / "dir" / "out.ply";
  try {
    fl::write_mesh(target, kOctaPositions, kOctaTriangles);
    FAIL() << "no error";
  } catch (const fl::IoError& e) {
    EXPECT_CONTAINS(e.what(), target.string());
  }
}

TEST_F(IoTest, AtomicFileThrowsIoErrorForReadOnlyDirectory) {
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: directory permissions are not enforced";
  const fs::path ro = dir_ / "ro";
  fs::create_directory(ro);
  fs::permissions(ro, fs::perms::owner_read | fs::perms::owner_exec);
  EXPECT_THROW(fl::write_mesh(ro / "out.off", kOctaPositions, kOctaTriangles), fl::IoError);
}

TEST_F(IoTest, AtomicFileThrowsIoErrorWhenParentIsAFileOrRenameFails) {
  // Both fail for root too, unlike permission bits.
  write("plain", "x");
  EXPECT_THROW(fl::write_mesh(dir_ / "plain" / "out.ply", kOctaPositions, kOctaTriangles), fl::IoError);
  fs::create_directory(dir_ / "target.ply");  // rename of a file onto a directory fails
  try {
    fl::write_mesh(dir_ / "target.ply", kOctaPositions, kOctaTriangles);
    ADD_FAILURE() << "no error";
  } catch (const fl::IoError& e) {
    EXPECT_CONTAINS(e.what(), "cannot rename");
  }
  std::size_t n = 0;
  for (const auto& e : fs::directory_iterator(dir_)) n += e.path().filename().string().find(".tmp-") != std::string::npos;
  EXPECT_EQ(n, 0u) << "temporary left behind";
}

TEST_F(IoTest, WriteMeshRejectsUnknownExtensionAndBadIndices) {
  EXPECT_THROW(fl::write_mesh(dir_ / "out.xyz", kOctaPositions, kOctaTriangles), fl::InvalidInput);
  EXPECT_THROW(fl::write_mesh(dir_ / "out.ply", kOctaPositions, {0, 1, 6}), fl::InvalidInput);
  EXPECT_FALSE(fs::exists(dir_ / "out.ply"));
}

// ---------------------------------------------------------------------------------------------
// read_mesh: the file itself

TEST_F(IoTest, MissingFileIsIoError) {
  EXPECT_THROW(fl::read_mesh(dir_ / "missing.ply"), fl::IoError);
}

TEST_F(IoTest, DirectoryIsIoError) {
  fs::create_directory(dir_ / "d.ply");
  try {
    fl::read_mesh(dir_ / "d.ply");
    FAIL();
  } catch (const fl::IoError& e) {
    EXPECT_CONTAINS(e.what(), "is a directory");
  }
}

TEST_F(IoTest, UnreadableFileIsIoError) {
  if (::geteuid() == 0) GTEST_SKIP() << "running as root: file permissions are not enforced";
  const fs::path p = write("secret.off", kTetraOff);
  fs::permissions(p, fs::perms::none);
  EXPECT_THROW(fl::read_mesh(p), fl::IoError);
}

TEST_F(IoTest, UnknownExtensionIsInvalidInput) {
  EXPECT_CONTAINS(invalid("mesh.xyz", kTetraOff), "unknown mesh extension '.xyz'");
  EXPECT_CONTAINS(invalid("mesh", kTetraOff), "unknown mesh extension (none)");
}

TEST_F(IoTest, ExtensionIsCaseInsensitive) {
  EXPECT_EQ(fl::read_mesh(write("t.OFF", kTetraOff)).triangles, kTetraTriangles);
  EXPECT_EQ(fl::read_mesh(write("t.Obj", kTetraObj)).triangles, kTetraTriangles);
}

TEST_F(IoTest, EmptyFileIsInvalidForEveryFormat) {
  for (const char* ext : {".ply", ".stl", ".off", ".obj"}) {
    EXPECT_CONTAINS(invalid(std::string("empty") + ext, ""), "empty file");
  }
}

TEST_F(IoTest, OtherFileKindsUnderMeshExtensions) {
  const std::string png = std::string("\x89PNG\r\n\x1a\n", 8) + std::string(200, '\0');
  for (const char* ext : {".ply", ".stl", ".off", ".obj"}) {
    EXPECT_CONTAINS(invalid(std::string("image") + ext, png), "PNG");
  }
  EXPECT_CONTAINS(invalid("mesh.off", kTetraAsciiPly), "looks like PLY");
  EXPECT_CONTAINS(invalid("mesh.obj", kTetraOff), "no faces");
  EXPECT_CONTAINS(invalid("mesh.ply", kTetraOff), "not a PLY file");
}

// ---------------------------------------------------------------------------------------------
// PLY

std::string ply_header(const std::string& format, const std::string& nv, const std::string& nf,
                       const std::string& face_list = "list uchar int vertex_indices") {
  return "ply\nformat " + format + " 1.0\nelement vertex " + nv +
         "\nproperty float x\nproperty float y\nproperty float z\nelement face " + nf +
         "\nproperty " + face_list + "\nend_header\n";
}

std::string ply_ascii(const std::string& body, const std::string& nv = "4", const std::string& nf = "1") {
  return ply_header("ascii", nv, nf) + body;
}

std::string ply_binary_le(std::uint32_t nf_header, const std::vector<float>& xyz,
                          const std::vector<std::vector<std::int32_t>>& faces) {
  std::string out = ply_header("binary_little_endian", std::to_string(xyz.size() / 3), std::to_string(nf_header));
  for (float v : xyz) out += lef(v);
  for (const auto& f : faces) {
    out += static_cast<char>(f.size());
    for (std::int32_t i : f) out += le32(static_cast<std::uint32_t>(i));
  }
  return out;
}

const std::vector<float> kTetraXyz = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
const std::vector<std::vector<std::int32_t>> kTetraFaces = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};

TEST_F(IoTest, PlyAsciiAndBinaryLittleEndian) {
  auto a = fl::read_mesh(write("a.ply", kTetraAsciiPly));
  EXPECT_EQ(a.report.format, "ply-ascii");
  EXPECT_EQ(a.positions, kTetraPositions);
  EXPECT_EQ(a.triangles, kTetraTriangles);
  auto b = fl::read_mesh(write("b.ply", ply_binary_le(4, kTetraXyz, kTetraFaces)));
  EXPECT_EQ(b.report.format, "ply-binary-le");
  EXPECT_EQ(b.positions, kTetraPositions);
  EXPECT_EQ(b.triangles, kTetraTriangles);
}

TEST_F(IoTest, PlyBinaryBigEndianWithMixedTypesAndExtraElements) {
  // double x, ushort y, char z, an extra list in the vertex, face with uint count and a flag,
  // and an edge element with a list: everything not needed must be skipped exactly.
  std::string h =
      "ply\r\nformat binary_big_endian 1.0\r\ncomment made by hand\r\nobj_info test\r\n"
      "element vertex 4\r\nproperty double x\r\nproperty list uchar short junk\r\n"
      "property ushort y\r\nproperty char z\r\nproperty float quality\r\n"
      "element face 4\r\nproperty uchar flags\r\nproperty list uint uint vertex_index\r\n"
      "element edge 2\r\nproperty list uchar int vertex_indices\r\nproperty uchar a\r\n"
      "end_header\r\n";
  auto be64 = [](double d) {
    const auto u = std::bit_cast<std::uint64_t>(d);
    std::string s;
    for (int k = 7; k >= 0; --k) s += static_cast<char>(u >> (8 * k));
    return s;
  };
  std::string body;
  for (int i = 0; i < 4; ++i) {
    body += be64(kTetraPositions[3 * i]);
    body += std::string(1, char(2)) + std::string(4, '\x7f');  // junk list of two shorts
    const auto y = static_cast<std::uint16_t>(kTetraPositions[3 * i + 1]);
    body += std::string(1, char(y >> 8)) + std::string(1, char(y & 0xff));
    body += static_cast<char>(kTetraPositions[3 * i + 2]);
    body += bef(0.5f * static_cast<float>(i));
  }
  for (const auto& f : kTetraFaces) {
    body += '\x01' + be32(3);
    for (auto i : f) body += be32(static_cast<std::uint32_t>(i));
  }
  for (int e = 0; e < 2; ++e) body += std::string(1, char(2)) + be32(0) + be32(1) + "\x05";
  fl::ReadOptions keep;
  keep.keep_vertex_properties = true;
  const auto m = fl::read_mesh(write("be.ply", h + body), keep);
  EXPECT_EQ(m.report.format, "ply-binary-be");
  EXPECT_EQ(m.positions, kTetraPositions);
  EXPECT_EQ(m.triangles, kTetraTriangles);
  ASSERT_EQ(m.vertex_properties.size(), 1u);  // lists are not returned
  EXPECT_EQ(m.vertex_properties[0].name, "quality");
  EXPECT_EQ(m.vertex_properties[0].values, (std::vector<double>{0, 0.5, 1, 1.5}));
  EXPECT_FALSE(m.report.warnings.empty());  // CRLF
}

// The PLY description's triangle strips: "element tristrips" with a vertex_indices list, -1
// starting a new strip, every second triangle reversed so that all keep the strip's winding.
TEST_F(IoTest, PlyTriangleStrips) {
  const std::string head = "ply\nformat ascii 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
                           "property float z\nelement tristrips 1\nproperty list int int vertex_indices\nend_header\n"
                           "0 0 0\n1 0 0\n0 1 0\n1 1 0\n0 0 1\n";
  // Strip 0 1 2 3: (0 1 2), (2 1 3); then -1 and the strip 0 1 4: (0 1 4).
  const auto m = fl::read_mesh(write("strip.ply", head + "8 0 1 2 3 -1 0 1 4\n"));
  EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>{0, 1, 2, 2, 1, 3, 0, 1, 4}));
  // Binary, little endian, int count: the same triangles.
  std::string bin = "ply\nformat binary_little_endian 1.0\nelement vertex 5\nproperty float x\nproperty float y\n"
                    "property float z\nelement tristrips 1\nproperty list int int vertex_indices\nend_header\n";
  for (float v : {0.f, 0.f, 0.f, 1.f, 0.f, 0.f, 0.f, 1.f, 0.f, 1.f, 1.f, 0.f, 0.f, 0.f, 1.f}) bin += lef(v);
  bin += le32(8);
  for (std::int32_t i : {0, 1, 2, 3, -1, 0, 1, 4}) bin += le32(static_cast<std::uint32_t>(i));
  EXPECT_EQ(fl::read_mesh(write("strip_bin.ply", bin)).triangles, m.triangles);
  EXPECT_CONTAINS(invalid("strip_bad.ply", head + "4 0 1 2 -2\n"), "vertex index -2 out of range");
  EXPECT_CONTAINS(invalid("strip_oor.ply", head + "3 0 1 9\n"), "vertex index 9 out of range");
}

// Header lines the description allows anywhere: comments and obj_info between property lines
// and after the last element; list counts of any integer type.
TEST_F(IoTest, PlyCommentsAnywhereAndAnyListCountType) {
  for (const char* count : {"uchar", "char", "ushort", "short", "int", "uint", "uint8", "int32"}) {
    const std::string text = std::string("ply\ncomment first\nformat ascii 1.0\nobj_info before the elements\n") +
                             "element vertex 4\nproperty float x\ncomment between properties\nproperty float y\n"
                             "obj_info between properties\nproperty float z\nelement face 4\ncomment after an element line\n"
                             "property list " + count + " int vertex_indices\ncomment last\nend_header\n"
                             "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    const auto m = fl::read_mesh(write("c.ply", text));
    EXPECT_EQ(m.positions, kTetraPositions) << count;
    EXPECT_EQ(m.triangles, kTetraTriangles) << count;
  }
}

TEST_F(IoTest, PlyPolygonsAreFanTriangulatedAndCounted) {
  const std::string text = ply_header("ascii", "5", "2") + "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0.5 2 0\n4 0 1 2 3\n5 0 1 2 4 3\n";
  const auto m = fl::read_mesh(write("poly.ply", text));
  EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3, 0, 1, 2, 0, 2, 4, 0, 4, 3}));
  EXPECT_EQ(m.report.n_polygons_triangulated, 2u);
  EXPECT_EQ(m.report.warnings.size(), 1u);
}

TEST_F(IoTest, PlyHeaderThatNeverEnds) {
  std::string text = "ply\nformat ascii 1.0\n";
  while (text.size() < 100000) text += "comment this header goes on and on\n";
  EXPECT_CONTAINS(invalid("endless.ply", text), "header does not end within 65536 bytes");
  EXPECT_CONTAINS(invalid("short.ply", "ply\nformat ascii 1.0\nelement vertex 3\n"), "no end_header");
  EXPECT_CONTAINS(invalid("noline.ply", std::string("ply\n") + std::string(70000, 'x')), "header does not end");
}

TEST_F(IoTest, PlyMalformedHeaders) {
  EXPECT_CONTAINS(invalid("h1.ply", "ply\nformat ascii 1.0\nproperty float x\nend_header\n"), "property before any element");
  EXPECT_CONTAINS(invalid("h2.ply", "ply\nformat ascii 1.0\nelement vertex -3\nend_header\n"), "count '-3'");
  EXPECT_CONTAINS(invalid("h3.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n"), "unknown property type 'quad'");
  EXPECT_CONTAINS(invalid("h4.ply", "ply\nformat utf8 1.0\nend_header\n"), "unknown format");
  EXPECT_CONTAINS(invalid("h5.ply", "ply\nelement vertex 1\nend_header\n"), "no format line");
  EXPECT_CONTAINS(invalid("h6.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n"), "no 'z'");
  EXPECT_CONTAINS(invalid("h7.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n1 0 0\n0 1 0\n"), "no faces");
  EXPECT_CONTAINS(invalid("h8.ply", ply_header("ascii", "3", "0")), "no faces");
  EXPECT_CONTAINS(invalid("h9.ply", ply_header("ascii", "3", "1", "list float int vertex_indices")), "count type must be an integer");
  EXPECT_CONTAINS(invalid("h10.ply", ply_header("ascii", "3", "1", "list uchar float vertex_indices")), "integer item type");
  EXPECT_CONTAINS(invalid("h11.ply", "ply\nformat ascii 1.0\nfrobnicate\nend_header\n"), "unknown header keyword 'frobnicate'");
}

TEST_F(IoTest, PlyCountsBeyondTheFileFailBeforeAllocating) {
  // 10^12 faces in a few hundred bytes: must be rejected from the size, not by bad_alloc.
  EXPECT_CONTAINS(invalid("big.ply", ply_binary_le(0, kTetraXyz, kTetraFaces).replace(
                                         ply_binary_le(0, kTetraXyz, kTetraFaces).find("face 0"), 6, "face 1000000000000")),
                  "element 'face': 1000000000000 records need at least 1 byte each, only 52 bytes remain");
  EXPECT_CONTAINS(invalid("bigv.ply", ply_header("binary_little_endian", "1000000000", "1")), "element 'vertex': 1000000000 records need at least 12 bytes each");
  EXPECT_CONTAINS(invalid("biga.ply", ply_ascii("0 0 0\n", "1000000", "1")), "cannot fit");
  // 2^32 + 3 vertices must not wrap to 3.
  EXPECT_CONTAINS(invalid("wrap.ply", ply_ascii("0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n", "4294967299", "1")),
                  "vertex count 4294967299 does not fit 32-bit indices");
  EXPECT_CONTAINS(invalid("wrapc.ply", ply_ascii("0 0 0\n", "18446744073709551616", "1")), "not a non-negative 64-bit integer");
  // Same for a list length that wraps or exceeds the file.
  EXPECT_CONTAINS(invalid("wrapl.ply", ply_ascii("0 0 0\n1 0 0\n0 1 0\n0 0 1\n4294967299 0 1 2\n")), "exceeds the remaining file");
}

TEST_F(IoTest, PlyTruncated) {
  EXPECT_CONTAINS(invalid("ta.ply", kTetraAsciiPly.substr(0, kTetraAsciiPly.size() - 7)), "face 3: list length 3 exceeds the remaining file (truncated file?), line 17");
  std::string bin = ply_binary_le(4, kTetraXyz, kTetraFaces);
  EXPECT_CONTAINS(invalid("tb.ply", bin.substr(0, bin.size() - 5)), "face 3: unexpected end of file");
  EXPECT_CONTAINS(invalid("tv.ply", bin.substr(0, bin.find("end_header") + 11 + 20)), "truncated");
}

TEST_F(IoTest, PlyIndicesOutOfRangeNegativeAndShortFaces) {
  EXPECT_EQ(invalid("oor.ply", ply_binary_le(2, kTetraXyz, {{0, 1, 2}, {0, 99, 3}})),
            (dir_ / "oor.ply").string() + ": face 1: vertex index 99 out of range (4 vertices)");
  EXPECT_CONTAINS(invalid("neg.ply", ply_binary_le(1, kTetraXyz, {{0, -1, 2}})), "face 0: vertex index -1 out of range");
  EXPECT_CONTAINS(invalid("two.ply", ply_binary_le(1, kTetraXyz, {{0, 1}})), "face 0: 2 vertices, a face needs at least three");
  EXPECT_CONTAINS(invalid("zero.ply", ply_binary_le(1, kTetraXyz, {{}})), "face 0: 0 vertices");
  EXPECT_CONTAINS(invalid("oora.ply", ply_ascii("0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 4\n")), "face 0: vertex index 4 out of range (4 vertices), line 14");
  EXPECT_CONTAINS(invalid("nega.ply", ply_ascii("0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 -1 2\n")), "vertex index -1 out of range");
  EXPECT_CONTAINS(invalid("big.ply", ply_ascii("0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 4294967296\n")), "vertex index 4294967296 out of range");
  EXPECT_CONTAINS(invalid("flt.ply", ply_ascii("0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2.5\n")), "'2.5' is not a 64-bit integer");
  EXPECT_CONTAINS(invalid("twoa.ply", ply_ascii("0 0 0\n1 0 0\n0 1 0\n0 0 1\n2 0 1\n")), "face 0: 2 vertices");
}

TEST_F(IoTest, PlyNonFiniteCoordinates) {
  EXPECT_CONTAINS(invalid("nan.ply", ply_ascii("0 0 0\n1 nan 0\n0 1 0\n0 0 1\n3 0 1 2\n")), "vertex 1: coordinate y 'nan' is not a finite number");
  EXPECT_CONTAINS(invalid("inf.ply", ply_ascii("0 0 0\n1 0 0\n0 1 -inf\n0 0 1\n3 0 1 2\n")), "vertex 2: coordinate z");
  EXPECT_CONTAINS(invalid("ovf.ply", ply_ascii("1e400 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 1 2\n")), "vertex 0: coordinate x '1e400'");
  EXPECT_CONTAINS(invalid("junk.ply", ply_ascii("0 0 0\n1 0 abc\n0 1 0\n0 0 1\n3 0 1 2\n")), "vertex 1: z 'abc' is not a number");
  std::vector<float> xyz = kTetraXyz;
  xyz[4] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_CONTAINS(invalid("nanb.ply", ply_binary_le(4, xyz, kTetraFaces)), "vertex 1: coordinate y is not a finite number");
  xyz[4] = std::numeric_limits<float>::infinity();
  EXPECT_CONTAINS(invalid("infb.ply", ply_binary_le(4, xyz, kTetraFaces)), "vertex 1: coordinate y");
}

// ---------------------------------------------------------------------------------------------
// STL

TEST_F(IoTest, StlBinaryWhoseHeaderSaysSolid) {
  const auto m = fl::read_mesh(write("solid.stl", binary_stl("solid exported by some CAD tool", kOctaPositions, kOctaTriangles)));
  EXPECT_EQ(m.report.format, "stl-binary");
  EXPECT_EQ(m.positions, kOctaPositions);
  EXPECT_EQ(m.triangles, kOctaTriangles);
  ASSERT_EQ(m.report.warnings.size(), 1u);
  EXPECT_CONTAINS(m.report.warnings[0], "starts with 'solid'");
}

TEST_F(IoTest, StlAsciiWithCrlfAndNegativeZeroWelding) {
  const std::string text =
      "solid tetra\r\n"
      " facet normal 0 0 -1\r\n  outer loop\r\n   vertex 0 0 0\r\n   vertex 0 1 0\r\n   vertex 1 0 0\r\n  endloop\r\n endfacet\r\n"
      " facet normal 0 -1 0\r\n  outer loop\r\n   vertex -0 0 0\r\n   vertex 1 0 0\r\n   vertex 0 0 1\r\n  endloop\r\n endfacet\r\n"
      " FACET NORMAL -1 0 0\r\n  OUTER LOOP\r\n   VERTEX 0 0 0\r\n   VERTEX 0 0 1\r\n   VERTEX 0 1 0\r\n  ENDLOOP\r\n ENDFACET\r\n"
      " facet normal nan nan nan\r\n  outer loop\r\n   vertex 1 0 0\r\n   vertex 0 1 0\r\n   vertex 0 0 1e0\r\n  endloop\r\n endfacet\r\n"
      "endsolid tetra\r\n";
  const auto m = fl::read_mesh(write("t.stl", text));
  EXPECT_EQ(m.report.format, "stl-ascii");
  // First-occurrence order: (0,0,0) (0,1,0) (1,0,0) (0,0,1); -0 welds with 0.
  EXPECT_EQ(m.positions, (std::vector<double>{0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1}));
  EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3, 0, 3, 1, 2, 1, 3}));
  EXPECT_EQ(m.report.n_welded_vertices, 8u);
  EXPECT_EQ(m.report.n_file_vertices, 12u);
  EXPECT_FALSE(m.report.warnings.empty());
}

TEST_F(IoTest, StlBinaryNegativeZeroWeldsWithPositiveZero) {
  std::vector<double> p = kOctaPositions;
  std::string bytes = binary_stl("x", p, kOctaTriangles);
  // Flip the sign bit of a zero coordinate of one corner: still the same vertex.
  const float negzero = -0.0f;
  std::memcpy(bytes.data() + 84 + 12 + 4, &negzero, 4);  // face 0, corner 0, y
  const auto m = fl::read_mesh(write("nz.stl", bytes));
  EXPECT_EQ(m.positions.size(), 18u);
  EXPECT_EQ(m.triangles, kOctaTriangles);
}

TEST_F(IoTest, StlMalformed) {
  const std::string good = binary_stl("x", kOctaPositions, kOctaTriangles);
  EXPECT_CONTAINS(invalid("trunc.stl", good.substr(0, good.size() - 10)), "truncated binary STL: the header says 8 triangles (484 bytes), the file has 474 bytes");
  EXPECT_CONTAINS(invalid("zero.stl", binary_stl("x", {}, {})), "no faces");
  EXPECT_CONTAINS(invalid("tiny.stl", "abc"), "not an STL file");
  std::string huge = good.substr(0, 84);
  huge.replace(80, 4, le32(0xFFFFFFFFu));
  EXPECT_CONTAINS(invalid("huge.stl", huge), "4294967295 triangles");
  std::string nan = good;
  const float qnan = std::numeric_limits<float>::quiet_NaN();
  std::memcpy(nan.data() + 84 + 50 * 3 + 12 + 8, &qnan, 4);
  EXPECT_CONTAINS(invalid("nan.stl", nan), "facet 3: vertex coordinate is not a finite number");
  const std::string facet = "facet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\nendloop\nendfacet\n";
  EXPECT_CONTAINS(invalid("ta.stl", "solid t\n" + facet + facet.substr(0, 40)), "facet 1: unexpected end of file");
  EXPECT_CONTAINS(invalid("noend.stl", "solid t\n" + facet), "no 'endsolid'");
  EXPECT_CONTAINS(invalid("two.stl", "solid t\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nendloop\nendfacet\nendsolid\n"), "facet 0: 2 vertices");
  EXPECT_CONTAINS(invalid("nana.stl", "solid t\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex nan 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n"), "facet 0: coordinate 'nan' is not a finite number, line 5");
  EXPECT_CONTAINS(invalid("ovf.stl", "solid t\nfacet normal 0 0 0\nouter loop\nvertex 0 0 0\nvertex 1e400 0 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid\n"), "'1e400' is not a finite");
  EXPECT_CONTAINS(invalid("empty.stl", "solid t\nendsolid t\n"), "no faces");
  EXPECT_CONTAINS(invalid("ply.stl", kTetraAsciiPly), "looks like PLY");
}

TEST_F(IoTest, StlAsciiLineBreaksAreNotSignificant) {
  // The ascii grammar is whitespace-separated tokens: a facet on one line, tabs, the whole file
  // on one line, a facet without its normal, a multi-word name, two solids.
  const std::string f1 = "facet normal 0 0 -1 outer loop vertex 0 0 0 vertex 0 1 0 vertex 1 0 0 endloop endfacet";
  const std::string f2 = "facet\tnormal 0 -1 0\touter loop\tvertex 0 0 0 vertex 1 0 0 vertex 0 0 1 endloop endfacet";
  const std::string f3 = "facet normal -1 0 0\nouter loop vertex 0 0 0\nvertex 0 0 1 vertex 0 1 0\nendloop endfacet";
  const std::string f4 = "facet outer loop vertex 1 0 0 vertex 0 1 0 vertex 0 0 1 endloop endfacet";
  const std::vector<double> p = {0, 0, 0, 0, 1, 0, 1, 0, 0, 0, 0, 1};
  const std::vector<std::uint32_t> t = {0, 1, 2, 0, 2, 3, 0, 3, 1, 2, 1, 3};
  for (const std::string& text :
       {"solid part one\n" + f1 + "\n" + f2 + "\n" + f3 + "\n" + f4 + "\nendsolid part one\n",
        "solid t " + f1 + " " + f2 + " " + f3 + " " + f4 + " endsolid t",
        "solid " + f1 + " " + f2 + " endsolid solid b\n" + f3 + " " + f4 + " endsolid b\n",
        "solid\n" + f1 + " " + f2 + " endsolid\nsolid\n" + f3 + " " + f4 + "\nendsolid"}) {
    const auto m = fl::read_mesh(write("one.stl", text));
    EXPECT_EQ(m.report.format, "stl-ascii") << text;
    EXPECT_EQ(m.positions, p) << text;
    EXPECT_EQ(m.triangles, t) << text;
  }
  // Still strict where the grammar is: a normal needs three numbers before "outer".
  EXPECT_CONTAINS(invalid("norm.stl", "solid t facet normal 0 0 outer loop vertex 0 0 0 vertex 1 0 0 vertex 0 1 0 endloop endfacet endsolid"),
                  "facet 0: expected 'normal' and three numbers, then 'outer', found 'loop'");
  EXPECT_CONTAINS(invalid("noouter.stl", "solid t facet normal 0 0 1 loop vertex 0 0 0 endloop endfacet endsolid"),
                  "facet 0: expected 'normal' and three numbers, then 'outer', found 'loop'");
}

TEST_F(IoTest, StlAsciiPolygonLoopIsTriangulated) {
  const auto m = fl::read_mesh(write("quad.stl",
      "solid q\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 1 1 0\nvertex 0 1 0\nendloop\nendfacet\nendsolid q\n"));
  EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(m.report.n_polygons_triangulated, 1u);
}

// ---------------------------------------------------------------------------------------------
// OFF

TEST_F(IoTest, OffMessyButUsable) {
  const std::string messy =
      "# leading comment\r\nOFF   \t\r\n# counts follow\r\n4 4 6 # trailing comment\r\n"
      "0 0 0\r\n\r\n# a comment between vertices\r\n1 0 0 # after a vertex\r\n0 1 0\r\n0 0 1\r\n"
      "3 0 2 1 255 0 0\r\n3 0 1 3\r\n# between faces\r\n3 0 3 2 0.5 0.5 0.5 1\r\n3 1 2 3\r\n";
  const auto m = fl::read_mesh(write("messy.off", messy));
  EXPECT_EQ(m.positions, kTetraPositions);
  EXPECT_EQ(m.triangles, kTetraTriangles);
  EXPECT_GE(m.report.warnings.size(), 2u);  // comments, CRLF
  // Counts on the same line as OFF, no edge count, no final newline.
  const auto same = fl::read_mesh(write("same.off", "OFF 4 4\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3"));
  EXPECT_EQ(same.triangles, kTetraTriangles);
}

TEST_F(IoTest, OffVariantsAndPolygons) {
  const auto c = fl::read_mesh(write("c.off", "COFF\n4 2 0\n0 0 0 1 0 0 1\n1 0 0 1 0 0 1\n1 1 0 1 0 0 1\n0 1 0 1 0 0 1\n4 0 1 2 3\n3 0 1 3\n"));
  EXPECT_EQ(c.triangles, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3, 0, 1, 3}));
  EXPECT_EQ(c.report.n_polygons_triangulated, 1u);
  const auto n = fl::read_mesh(write("n.off", "NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n"));
  EXPECT_EQ(n.positions.size(), 9u);
  EXPECT_CONTAINS(invalid("b.off", "OFF BINARY\n"), "binary OFF is not supported");
  EXPECT_CONTAINS(invalid("x.off", "XOFF\n3 1 0\n"), "unknown OFF variant 'XOFF'");
}

// Geomview's OFF (docs/formats.md, "Input formats"): valid files that were refused before.
TEST_F(IoTest, OffGeomviewHeaderForms) {
  // 4OFF: a final homogeneous component, the point is (x/w, y/w, z/w).
  const auto h = fl::read_mesh(write("h.off", "4OFF\n4 4 6\n0 0 0 2\n2 0 0 2\n0 0.5 0 0.5\n0 0 -3 -3\n"
                                             "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n"));
  EXPECT_EQ(h.positions, kTetraPositions);
  EXPECT_EQ(h.triangles, kTetraTriangles);
  EXPECT_CONTAINS(invalid("w0.off", "4OFF\n3 1 0\n0 0 0 1\n1 0 0 0\n0 1 0 1\n3 0 1 2\n"),
                  "vertex 1: homogeneous w = 0");
  // nOFF with its dimension line (3: plain vertices; 4nOFF: Ndim + 1 components), with the
  // prefixes before it (STCN: texture, colour, normal columns after the coordinates).
  const std::string v = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  const std::string f = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  EXPECT_EQ(fl::read_mesh(write("n3.off", "nOFF\n3\n4 4 6\n" + v + f)).positions, kTetraPositions);
  EXPECT_EQ(fl::read_mesh(write("n3w.off", "4nOFF 3\n4 4 6\n0 0 0 1\n1 0 0 1\n0 1 0 1\n0 0 1 1\n" + f)).positions,
            kTetraPositions);
  EXPECT_EQ(fl::read_mesh(write("stcn.off", "STCNOFF\n4 4 6\n0 0 0 0 0 1 1 0 0 1 0 0\n1 0 0 0 0 1 1 0 0 1 1 0\n"
                                            "0 1 0 0 0 1 1 0 0 1 0 1\n0 0 1 0 0 1 1 0 0 1 1 1\n" + f)).positions,
            kTetraPositions);
  EXPECT_CONTAINS(invalid("n4.off", "nOFF\n4\n4 4 6\n"), "4-dimensional vertices");
  // No keyword at all ("recommended but optional"): the file starts with its counts.
  const auto bare = fl::read_mesh(write("bare.off", "# a tetrahedron\n4 4 6\n" + v + f));
  EXPECT_EQ(bare.positions, kTetraPositions);
  EXPECT_EQ(bare.triangles, kTetraTriangles);
  EXPECT_CONTAINS(bare.report.warnings.front(), "no OFF keyword");
}

TEST_F(IoTest, OffMalformed) {
  const std::string v4 = "0 0 0\n1 0 0\n0 1 0\n0 0 1\n";
  EXPECT_EQ(invalid("oor.off", "OFF\n4 1 0\n" + v4 + "3 0 1 99\n"),
            (dir_ / "oor.off").string() + ": face 0: vertex index 99 out of range (4 vertices), line 7");
  EXPECT_CONTAINS(invalid("neg.off", "OFF\n4 1 0\n" + v4 + "3 0 -1 2\n"), "vertex index -1 out of range");
  EXPECT_CONTAINS(invalid("two.off", "OFF\n4 1 0\n" + v4 + "2 0 1\n"), "face 0: 2 vertices, a face needs at least three");
  EXPECT_CONTAINS(invalid("nan.off", "OFF\n4 1 0\n0 0 0\n1 NaN 0\n0 1 0\n0 0 1\n3 0 1 2\n"), "vertex 1: coordinate 'NaN' is not a finite number");
  EXPECT_CONTAINS(invalid("ovf.off", "OFF\n4 1 0\n0 0 0\n1 0 1e400\n0 1 0\n0 0 1\n3 0 1 2\n"), "vertex 1: coordinate '1e400'");
  EXPECT_CONTAINS(invalid("junk.off", "OFF\n4 1 0\n0 0 0\n1 0 x\n0 1 0\n0 0 1\n3 0 1 2\n"), "vertex 1: 'x' is not a number");
  EXPECT_CONTAINS(invalid("tr.off", "OFF\n4 2 0\n" + v4 + "3 0 1 2\n3 0 1"), "face 1: unexpected end of file");
  EXPECT_CONTAINS(invalid("trv.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n0 1 0\n0 0"), "truncated");
  EXPECT_CONTAINS(invalid("big.off", "OFF\n1000000 2000000 0\n" + v4 + "3 0 1 2\n"), "more than the remaining");
  EXPECT_CONTAINS(invalid("wrap.off", "OFF\n4294967300 1 0\n" + v4 + "3 0 1 2\n"), "vertex count 4294967300 does not fit 32-bit indices");
  EXPECT_CONTAINS(invalid("wrapf.off", "OFF\n4 1 0\n" + v4 + "4294967299 0 1 2\n"), "corners cannot fit");
  EXPECT_CONTAINS(invalid("nof.off", "OFF\n4 0 0\n" + v4), "no faces");
  EXPECT_CONTAINS(invalid("hdr.off", "OFF\n4\n"), "missing face count");
  EXPECT_CONTAINS(invalid("cnt.off", "OFF\n-4 1 0\n"), "vertex count '-4'");
  EXPECT_CONTAINS(invalid("onlyc.off", "# nothing\n# here\n"), "no OFF header");
  EXPECT_CONTAINS(invalid("fidx.off", "OFF\n4 1 0\n" + v4 + "3 0 1 2.0\n"), "'2.0' is not an integer");
}

// ---------------------------------------------------------------------------------------------
// OBJ

TEST_F(IoTest, ObjKeepsVertexOrderAndIgnoresTexturesNormalsLines) {
  const std::string text =
      "# comment\r\nmtllib missing.mtl\r\no thing\r\nv 0 0 0\r\nv 1 0 0 0.5 0.5 0.5\r\nvt 0 0\r\nvn 0 0 1\r\n"
      "v 0 1 0\r\nv 0 0 1\r\ng part\r\nusemtl none\r\nf 1/1/1 3/1/1 2/1/1\r\nf 1//1 2//1 4//1\r\n"
      "l 1 2\r\nf 1/1 4/1 3/1\r\n  f 2 3 4\r\n";
  const auto m = fl::read_mesh(write("t.obj", text));
  EXPECT_EQ(m.report.format, "obj");
  EXPECT_EQ(m.positions, kTetraPositions);
  EXPECT_EQ(m.triangles, kTetraTriangles);
  EXPECT_FALSE(m.report.warnings.empty());  // CRLF
}

TEST_F(IoTest, ObjPolygonsFanTriangulated) {
  const auto m = fl::read_mesh(write("q.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n"));
  EXPECT_EQ(m.triangles, (std::vector<std::uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(m.report.n_polygons_triangulated, 1u);
}

TEST_F(IoTest, ObjNegativeIndicesAreRelativeToTheVerticesSoFar) {
  // OBJ spec: -1 is the most recent vertex. "f -4 -2 -3" after four vertices is "f 1 3 2".
  const auto all = fl::read_mesh(write("rel.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
                                                  "f -4 -2 -3\nf -4/1/1 -3//1 -1\nf 1 -1 3\nf -3 -2 -1\n"));
  EXPECT_EQ(all.positions, kTetraPositions);
  EXPECT_EQ(all.triangles, kTetraTriangles);
  // Interleaved: each face refers to the vertices written just before it.
  const auto inter = fl::read_mesh(write("inter.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -1 -2\nv 0 0 1\n"
                                                      "f -4 -3 -1\nf 1 4 3\nf -3 -2 -1\n"));
  EXPECT_EQ(inter.triangles, kTetraTriangles);
}

TEST_F(IoTest, ObjMalformed) {
  const std::string v4 = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n";
  EXPECT_CONTAINS(invalid("oor.obj", v4 + "f 1 2 3\nf 1 2 9\n"), "face 1: vertex index 9 out of range (4 vertices, OBJ indices start at 1)");
  EXPECT_CONTAINS(invalid("rel.obj", v4 + "f -1 -2 -5\n"), "face 0: relative vertex index -5 reaches before the first vertex (4 vertices defined so far), line 5");
  // Relative indices count the vertices before the face, not all of the file's.
  EXPECT_CONTAINS(invalid("relfwd.obj", "v 0 0 0\nv 1 0 0\nf -1 -2 -3\nv 0 1 0\n"), "face 0: relative vertex index -3 reaches before");
  EXPECT_CONTAINS(invalid("zero.obj", v4 + "f 0 1 2\n"), "face 0: vertex index 0 out of range");
  EXPECT_CONTAINS(invalid("wrap.obj", v4 + "f 1 2 4294967297\n"), "vertex index 4294967297 out of range");
  EXPECT_CONTAINS(invalid("two.obj", v4 + "f 1 2\n"), "face 0: 2 vertices, a face needs at least three");
  EXPECT_CONTAINS(invalid("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), "vertex 1: coordinate 'nan' is not a finite number, line 2");
  EXPECT_CONTAINS(invalid("ovf.obj", "v 0 0 0\nv 1 1e400 0\nv 0 1 0\nf 1 2 3\n"), "vertex 1: coordinate '1e400'");
  EXPECT_CONTAINS(invalid("short.obj", "v 0 0 0\nv 1 0\nv 0 1 0\nf 1 2 3\n"), "vertex 1: fewer than three coordinates");
  EXPECT_CONTAINS(invalid("junk.obj", "v 0 0 0\nv 1 0 zz\nv 0 1 0\nf 1 2 3\n"), "vertex 1: 'zz' is not a number");
  EXPECT_CONTAINS(invalid("fjunk.obj", v4 + "f 1 2 x\n"), "vertex index 'x' is not an integer");
  EXPECT_CONTAINS(invalid("trunc.obj", v4 + "f 1 2 3\nf 1 2"), "face 1: 2 vertices");
  EXPECT_CONTAINS(invalid("nof.obj", v4), "no faces");
}

// A UTF-8 byte-order mark in front of a text file (session 13 sweep): it made OFF's keyword
// "unknown", sent ascii STL to the binary branch ("truncated binary STL"), and silently dropped
// an OBJ's first vertex (its 'v' became an unknown record), so a later index was out of range.
TEST_F(IoTest, Utf8ByteOrderMarkIsSkippedInEveryTextFormat) {
  const std::string bom = "\xEF\xBB\xBF";
  auto expect_tetra = [&](const fl::MeshData& m) {
    EXPECT_EQ(m.positions, kTetraPositions);
    EXPECT_EQ(m.triangles, kTetraTriangles);
    EXPECT_EQ(std::count(m.report.warnings.begin(), m.report.warnings.end(), "UTF-8 byte-order mark skipped"), 1);
  };
  expect_tetra(fl::read_mesh(write("bom.obj", bom + kTetraObj)));
  expect_tetra(fl::read_mesh(write("bom.off", bom + kTetraOff)));
  expect_tetra(fl::read_mesh(write("bom.ply", bom + kTetraAsciiPly)));
  const std::string stl =
      "solid t\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 1 0\n"
      "endloop\nendfacet\nendsolid t\n";
  const auto s = fl::read_mesh(write("bom.stl", bom + stl));
  EXPECT_EQ(s.report.format, "stl-ascii");
  EXPECT_EQ(s.positions, (std::vector<double>{0, 0, 0, 1, 0, 0, 0, 1, 0}));
  EXPECT_EQ(s.triangles, (std::vector<std::uint32_t>{0, 1, 2}));
  // Only a mark at the very start is skipped: one inside the keyword is still an error.
  EXPECT_CONTAINS(invalid("mid.off", "O" + bom + "FF\n3 1 0\n"), "not an OFF file");
  EXPECT_CONTAINS(invalid("only.off", bom), "empty file");
}

// ---------------------------------------------------------------------------------------------
// Public meshes (../shared/data): counts from SOURCES.md.

TEST(IoSharedData, CountsMatchSources) {
#ifndef FL_SHARED_DATA_DIR
  GTEST_SKIP() << "FL_SHARED_DATA_DIR not defined";
#else
  const fs::path dir = FL_SHARED_DATA_DIR;
  if (!fs::is_directory(dir)) GTEST_SKIP() << "../shared/data not found";
  struct Expected { const char* file; std::size_t nv, nf; };
  const Expected expected[] = {
      {"fandisk.obj", 6475, 12946},         {"fandisk_noisy0.1.off", 6475, 12946},
      {"fandisk_noisy0.3.obj", 6475, 12946}, {"rocker-arm.obj", 10044, 20088},
      {"smooth_feature.off", 6177, 12350},  {"octa-flower.off", 7919, 15834},
      {"sharpsphere_clean.obj", 10443, 20882}, {"sharpsphere_noisy0.3.obj", 10443, 20882},
      {"anchor_dense.off", 3793, 7598},     {"cup.off", 5668, 11340},
      {"crank.off", 49986, 100028},         {"abc6_hexnut.stl", 516, 1032}};
  for (const Expected& e : expected) {
    SCOPED_TRACE(e.file);
    ASSERT_TRUE(fs::exists(dir / e.file)) << "listed in SOURCES.md but missing";
    const fl::MeshData m = fl::read_mesh(dir / e.file);
    EXPECT_EQ(m.positions.size() / 3, e.nv);
    EXPECT_EQ(m.triangles.size() / 3, e.nf);
    EXPECT_EQ(m.report.n_polygons_triangulated, 0u);  // all faces in these files are triangles
  }
  const auto stl = fl::read_mesh(dir / "abc6_hexnut.stl");
  EXPECT_EQ(stl.report.n_file_vertices, 3096u);
  EXPECT_EQ(stl.report.n_welded_vertices, 3096u - 516u);
#endif
}

}  // namespace
