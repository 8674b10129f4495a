#pragma once
//! \file io.h
//! \brief Mesh readers (PLY, STL, OFF, OBJ), the mesh and vertex-PLY writers, and atomic output
//! files.
//!
//! | format | read                                  | write (write_mesh) | reader             |
//! |--------|---------------------------------------|--------------------|--------------------|
//! | .ply   | ascii, binary little/big endian       | binary LE          | ours (src/io_ply)  |
//! | .stl   | ascii, binary (welded exactly)        | binary             | ours (src/io_stl)  |
//! | .off   | OFF (ascii), comments, polygons       | ascii              | ours (src/io_off)  |
//! | .obj   | v / f records, polygons               | ascii v / f        | tinyobjloader      |
//!
//! The other writers: write_vertex_ply() (below) writes the vertex PLY, binary LE or ascii;
//! write_lines_obj() (pipeline.h) writes the feature lines as an OBJ of `v` and `l` records.
//!
//! Every reader checks everything at the boundary and throws InvalidInput naming the file and
//! the element: truncation, counts that the file cannot hold (checked before allocating),
//! counts/indices that do not fit 32 bits, NaN/Inf coordinates, indices out of range (never
//! clamped), faces with fewer than three vertices. Polygons are fan-triangulated and counted.
//! Vertex i of an indexed format (PLY, OFF, OBJ) is vertex i of the result.
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

namespace fl {

struct TriMesh;

//! What a reader saw that is worth a warning (messy but usable input).
struct ReadReport {
  std::string format;                     //!< "ply-ascii", "ply-binary-le", "stl-binary", ...
  std::size_t n_file_vertices = 0;        //!< vertex records in the file (STL: corners)
  std::size_t n_file_faces = 0;           //!< face records in the file
  std::size_t n_polygons_triangulated = 0;  //!< faces with more than 3 corners, fan-split
  std::size_t n_welded_vertices = 0;      //!< STL: corners merged into an earlier equal position
  std::vector<std::string> warnings;      //!< one human line each
};

//! A named per-vertex property read from a PLY file besides x y z (e.g. our own k1, saliency).
struct VertexProperty {
  std::string name;
  std::vector<double> values;  //!< #V values
};

//! What a reader returns: plain arrays, not yet a TriMesh (see build_mesh()).
struct MeshData {
  std::vector<double> positions;         //!< 3·#V
  std::vector<std::uint32_t> triangles;  //!< 3·#F
  std::vector<VertexProperty> vertex_properties;  //!< PLY only, when asked for
  ReadReport report;
};

struct ReadOptions {
  bool keep_vertex_properties = false;  //!< PLY: also return every vertex property but x y z
};

//! \brief Reads a mesh, dispatching on the (case-insensitive) extension.
//! \throw IoError when the file cannot be opened or is a directory; InvalidInput for an unknown
//! extension or any malformed content.
MeshData read_mesh(const std::filesystem::path& path, const ReadOptions& options = {});

//! Format-specific entry points over an in-memory buffer (used by read_mesh and the fuzzers).
//! \p name is only used in error messages.
MeshData read_ply(std::string_view bytes, const std::string& name, const ReadOptions& options = {});
MeshData read_stl(std::string_view bytes, const std::string& name);
MeshData read_off(std::string_view bytes, const std::string& name);
MeshData read_obj(std::string_view bytes, const std::string& name);

//! Writes a plain mesh (positions + triangles) in the format given by the extension
//! (.ply binary LE, .stl binary, .off, .obj). Atomic: a temporary file renamed on success.
void write_mesh(const std::filesystem::path& path, const std::vector<double>& positions,
                const std::vector<std::uint32_t>& triangles);

//! Per-vertex results written to STEM.vertices.ply (see docs/formats.md for the layout).
struct VertexPlyAttributes {
  std::vector<float> normals;        //!< 3·#V, nx ny nz (E1)
  std::vector<float> k1, k2;         //!< #V each
  std::vector<float> e2, e3;         //!< 3·#V each
  std::vector<std::uint8_t> saliency;   //!< #V: 0 surface, 1 crease, 2 corner
  std::vector<std::uint8_t> feature;    //!< #V: bits 1 C0, 2 C1, 4 C2, 8 C3
  std::vector<std::int8_t> convexity;   //!< #V: +1 convex, -1 concave, 0 flat/undefined
  std::vector<std::uint8_t> rgb;        //!< 3·#V
  //! #F segmentation region per face (`extract --segment`); written as the face property
  //! `int region` when non-empty.
  std::vector<std::int32_t> face_region;
};

//! \brief Writes the vertex PLY: element vertex `x y z nx ny nz k1 k2 e2x e2y e2z e3x e3y e3z`
//! (float) `saliency feature` (uchar) `convexity` (char) `red green blue` (uchar), element face
//! `list uchar int vertex_indices` (then `int region` when attributes.face_region is set). Binary little endian unless \p ascii. Atomic.
void write_vertex_ply(const std::filesystem::path& path, const TriMesh& mesh,
                      const VertexPlyAttributes& attributes, bool ascii = false);

//! \brief An output file written to a temporary name beside the target and renamed onto it by
//! commit(). If commit() is never reached (exception, Ctrl-C), the destructor removes the
//! temporary, so a failed run leaves no half-written output behind.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path target, bool binary = true);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  std::ostream& stream() { return out_; }
  //! Flushes, checks the stream, closes and renames. \throw IoError on any failure.
  void commit();

 private:
  std::filesystem::path target_, temporary_;
  std::ofstream out_;
  bool committed_ = false;
};

}  // namespace fl
