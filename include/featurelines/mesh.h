#pragma once
//! \file mesh.h
//! \brief The compact indexed triangle mesh with CSR adjacency that every stage reads.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <span>
#include <vector>

namespace fl {

//! What build_mesh found and did while cleaning the face list (never fatal).
struct MeshReport {
  std::size_t n_degenerate_faces_dropped = 0;  //!< faces with a repeated index or zero area
  std::size_t n_duplicate_faces_dropped = 0;   //!< faces with the same vertex set as an earlier one
  std::size_t n_boundary_edges = 0;            //!< edges with exactly one incident face
  std::size_t n_nonmanifold_edges = 0;         //!< edges with three or more incident faces
  std::size_t n_nonmanifold_vertices = 0;      //!< vertices whose faces form more than one fan
  std::size_t n_isolated_vertices = 0;         //!< vertices referenced by no face (kept, ignored)
  std::size_t n_components = 0;                //!< connected components of the face graph
  //! Manifold edges whose two faces ran along it the same way, in the input (a face soup
  //! exported with some faces' corners in the other order).
  std::size_t n_inconsistent_edges = 0;
  //! Faces whose corners build_mesh put in the other order so that every manifold edge's two
  //! faces agree (each patch keeps the winding of most of its area; orient_faces()).
  std::size_t n_faces_reoriented = 0;
  //! Vertices on open boundaries at exactly the position of another boundary vertex, merged
  //! into it (a soup written with each face's or each patch's own corners; weld_boundary()).
  std::size_t n_vertices_welded = 0;
};

//! Indexed triangle mesh: positions (#V×3 double, row-major flat) and triangles (#F×3 uint32),
//! plus CSR adjacency built once by build_mesh(). Vertex i is the input's vertex i.
struct TriMesh {
  std::vector<double> positions;         //!< 3·#V, x y z per vertex
  std::vector<std::uint32_t> triangles;  //!< 3·#F, counter-clockwise seen from outside

  // CSR adjacency. vertex_faces[vf_offsets[v] .. vf_offsets[v+1]) are the faces around v;
  // vertex_vertices[vv_offsets[v] .. vv_offsets[v+1]) its 1-ring neighbours, sorted by index.
  std::vector<std::uint32_t> vf_offsets, vertex_faces;
  std::vector<std::uint32_t> vv_offsets, vertex_vertices;
  std::vector<std::uint8_t> is_boundary;   //!< #V; 1 where the vertex lies on an open boundary
  std::vector<std::uint32_t> component;    //!< #V; component id (isolated vertices: UINT32_MAX)
  double mean_edge_length = 0.0;           //!< ē over the unique edges; the unit of lengths
  //! #V where build_mesh welded vertices (else empty): the vertex a vertex was merged into,
  //! itself for the rest. A welded vertex is referenced by no face; its outputs are its
  //! representative's (copy_to_welded(), pipeline.h).
  std::vector<std::uint32_t> welded_to;
  MeshReport report;

  std::size_t n_vertices() const { return positions.size() / 3; }
  std::size_t n_faces() const { return triangles.size() / 3; }
  Eigen::Vector3d position(std::size_t v) const {
    return {positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]};
  }
  std::span<const std::uint32_t> faces_of(std::size_t v) const {
    return {vertex_faces.data() + vf_offsets[v], vertex_faces.data() + vf_offsets[v + 1]};
  }
  std::span<const std::uint32_t> neighbours_of(std::size_t v) const {
    return {vertex_vertices.data() + vv_offsets[v], vertex_vertices.data() + vv_offsets[v + 1]};
  }
  std::uint32_t corner(std::size_t f, int i) const { return triangles[3 * f + i]; }
  //! (b − a) × (c − a) of face f: its normal times twice its area (zero for a degenerate face).
  Eigen::Vector3d face_cross(std::size_t f) const {
    const Eigen::Vector3d a = position(corner(f, 0));
    return (position(corner(f, 1)) - a).cross(position(corner(f, 2)) - a);
  }
  //! The mean of face f's three corners.
  Eigen::Vector3d face_centroid(std::size_t f) const {
    return (position(corner(f, 0)) + position(corner(f, 1)) + position(corner(f, 2))) / 3.0;
  }
  bool is_isolated(std::size_t v) const { return vf_offsets[v] == vf_offsets[v + 1]; }
  //! The number of faces on the edge (v, u) (2 on a manifold edge); the first two go to shared.
  std::uint32_t faces_of_edge(std::uint32_t v, std::uint32_t u, std::uint32_t shared[2]) const {
    std::uint32_t n = 0;
    for (std::uint32_t f : faces_of(v)) {
      const std::uint32_t* t = &triangles[3 * std::size_t(f)];
      if (t[0] == u || t[1] == u || t[2] == u) {
        if (n < 2) shared[n] = f;
        ++n;
      }
    }
    return n;
  }
};

//! \brief Builds the mesh: drops degenerate and duplicate faces (counted in report), builds the
//! CSR adjacency, boundary flags, components, non-manifold counts and ē; where boundary
//! vertices share a position, welds them (weld_boundary()) and builds again; and where two
//! faces run along a manifold edge the same way, orients the faces consistently
//! (orient_faces()).
//! \param positions 3·#V coordinates, all finite (checked: throws InvalidInput otherwise).
//! \param triangles 3·#F indices < #V (checked: throws InvalidInput otherwise).
//! \throw InvalidInput when no face survives cleaning (empty mesh).
TriMesh build_mesh(std::vector<double> positions, std::vector<std::uint32_t> triangles);

//! \brief Consistent winding: faces reached from one another across manifold edges (exactly two
//! faces) form a patch, walked breadth-first from its lowest face; a face whose corners run
//! along the shared edge the same way as its (already walked) neighbour's is turned over. Each
//! patch then keeps the winding of most of its input area, so a mesh that was consistent is
//! never changed and an inside-out one stays inside-out (its concave kinds are the input's).
//! A non-orientable patch (a Möbius band) keeps the edges the walk could not make agree.
//! Needs the adjacency of build_mesh (which calls it when an edge disagrees). \return the faces
//! turned over.
std::size_t orient_faces(TriMesh& mesh);

//! \brief Open-boundary vertices with exactly the same coordinates (bitwise, as the STL reader
//! welds) as one vertex: each group's lowest index. A mesh exported with each face's own
//! corners (or each patch's: split at its sharp edges) is a soup of open pieces whose features
//! are cracks; the interior and the genuinely open boundaries have no such twins, so nothing
//! else moves. \return #V, the vertex each vertex merges into (itself for most), or empty when
//! no two boundary vertices coincide.
std::vector<std::uint32_t> weld_boundary(const TriMesh& mesh);

//! Reusable scratch for k_ring(): a visit stamp per vertex, so that a query costs O(ring size).
struct RingScratch {
  std::vector<std::uint32_t> stamp;
  std::uint32_t current = 0;
};

//! \brief The vertices within \p k edges of \p v, excluding v itself, in breadth-first order
//! (1-ring first, each ring sorted by index so that results never depend on scheduling).
void k_ring(const TriMesh& mesh, std::uint32_t v, int k, RingScratch& scratch,
            std::vector<std::uint32_t>& out);

//! The k-ring of every vertex in CSR form (same order as k_ring()), built once and shared by the
//! stages that use the same neighbourhood.
struct RingAdjacency {
  int k = 0;
  std::vector<std::uint32_t> offsets;   //!< #V+1
  std::vector<std::uint32_t> vertices;  //!< ring members, 1-ring first
  std::span<const std::uint32_t> of(std::size_t v) const {
    return {vertices.data() + offsets[v], vertices.data() + offsets[v + 1]};
  }
};
//! \brief k-rings of all vertices (k ≥ 1). For k = 1 this copies the 1-ring CSR. Parallel.
RingAdjacency ring_adjacency(const TriMesh& mesh, int k);

//! Unit face normals (#F×3 flat) and the corner angles (#F×3), computed once and shared.
struct FaceGeometry {
  std::vector<double> normals;  //!< 3·#F unit normals (zero for zero-area faces)
  std::vector<double> areas;    //!< #F
};
FaceGeometry face_geometry(const TriMesh& mesh);

}  // namespace fl
