#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "featurelines/errors.h"
#include "featurelines/mesh.h"

namespace fl {
namespace {

// Octahedron with unit vertices: 6 vertices, 12 edges of length sqrt(2), 8 faces, outward.
TriMesh octahedron() {
  std::vector<double> p = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
  std::vector<std::uint32_t> f = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4,
                                  2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
  return build_mesh(p, f);
}

TEST(Mesh, OctahedronAdjacency) {
  const TriMesh m = octahedron();
  EXPECT_EQ(m.n_vertices(), 6u);
  EXPECT_EQ(m.n_faces(), 8u);
  for (std::size_t v = 0; v < 6; ++v) {
    EXPECT_EQ(m.faces_of(v).size(), 4u);
    EXPECT_EQ(m.neighbours_of(v).size(), 4u);
    EXPECT_FALSE(m.is_boundary[v]);
  }
  // Vertex 4 (top) is adjacent to the four equator vertices 0..3, sorted.
  const auto n4 = m.neighbours_of(4);
  EXPECT_TRUE(std::equal(n4.begin(), n4.end(), std::vector<std::uint32_t>{0, 1, 2, 3}.begin()));
  EXPECT_NEAR(m.mean_edge_length, std::sqrt(2.0), 1e-12);
  EXPECT_EQ(m.report.n_boundary_edges, 0u);
  EXPECT_EQ(m.report.n_nonmanifold_edges, 0u);
  EXPECT_EQ(m.report.n_nonmanifold_vertices, 0u);
  EXPECT_EQ(m.report.n_components, 1u);
}

TEST(Mesh, KRingsGrowByBreadthFirstLayers) {
  const TriMesh m = octahedron();
  RingScratch scratch;
  std::vector<std::uint32_t> ring;
  k_ring(m, 4, 1, scratch, ring);
  EXPECT_EQ(ring.size(), 4u);
  k_ring(m, 4, 2, scratch, ring);
  ASSERT_EQ(ring.size(), 5u);  // everything but the vertex itself
  EXPECT_EQ(ring.back(), 5u);  // the antipode is the only 2-ring vertex
  const RingAdjacency r2 = ring_adjacency(m, 2);
  for (std::size_t v = 0; v < 6; ++v) EXPECT_EQ(r2.of(v).size(), 5u);
}

TEST(Mesh, DropsDegenerateAndDuplicateFacesAndCountsThem) {
  std::vector<double> p = {0, 0, 0, 1, 0, 0, 0, 1, 0, 2, 0, 0, 9, 9, 9};
  // face 1 repeats an index, face 2 is collinear (zero area), face 3 duplicates face 0 reversed.
  std::vector<std::uint32_t> f = {0, 1, 2, 0, 0, 1, 0, 1, 3, 2, 1, 0};
  const TriMesh m = build_mesh(p, f);
  EXPECT_EQ(m.n_faces(), 1u);
  EXPECT_EQ(m.report.n_degenerate_faces_dropped, 2u);
  EXPECT_EQ(m.report.n_duplicate_faces_dropped, 1u);
  // Vertices 3 and 4 are isolated but kept, so vertex i stays vertex i.
  EXPECT_EQ(m.n_vertices(), 5u);
  EXPECT_EQ(m.report.n_isolated_vertices, 2u);
  EXPECT_EQ(m.report.n_boundary_edges, 3u);
  EXPECT_TRUE(m.is_boundary[0] && m.is_boundary[1] && m.is_boundary[2]);
}

TEST(Mesh, CountsNonManifoldEdgesVerticesAndComponents) {
  // Three triangles sharing edge 0-1 (non-manifold edge), plus a separate triangle.
  std::vector<double> p = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1,
                           5, 5, 5, 6, 5, 5, 5, 6, 5};
  std::vector<std::uint32_t> f = {0, 1, 2, 1, 0, 3, 0, 1, 4, 5, 6, 7};
  const TriMesh m = build_mesh(p, f);
  EXPECT_EQ(m.report.n_nonmanifold_edges, 1u);
  EXPECT_EQ(m.report.n_components, 2u);
  EXPECT_EQ(m.component[0], 0u);
  EXPECT_EQ(m.component[5], 1u);

  // Two tetrahedra touching at one vertex: that vertex has two fans.
  std::vector<double> q = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, -1, 0, 0, 0, -1, 0, 0, 0, -1};
  std::vector<std::uint32_t> g = {0, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3,
                                  0, 4, 5, 0, 6, 4, 0, 5, 6, 4, 6, 5};
  const TriMesh bowtie = build_mesh(q, g);
  EXPECT_EQ(bowtie.report.n_nonmanifold_vertices, 1u);
  EXPECT_EQ(bowtie.report.n_nonmanifold_edges, 0u);
  EXPECT_EQ(bowtie.report.n_components, 1u);
}

TEST(Mesh, RejectsBadArrays) {
  EXPECT_THROW(build_mesh({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 3}), InvalidInput);
  EXPECT_THROW(build_mesh({0, 0, NAN, 1, 0, 0, 0, 1, 0}, {0, 1, 2}), InvalidInput);
  EXPECT_THROW(build_mesh({0, 0, 0, 1, 0, 0, 2, 0, 0}, {0, 1, 2}), InvalidInput);  // no face left
  EXPECT_THROW(build_mesh({0, 0, 0, 1, 0, 0}, {}), InvalidInput);
}

TEST(Mesh, FaceGeometryGivesUnitNormalsAndAreas) {
  const TriMesh m = octahedron();
  const FaceGeometry g = face_geometry(m);
  // Face 0 = (x, y, z) corners: normal (1,1,1)/sqrt3, area sqrt3/2.
  EXPECT_NEAR(g.normals[0], 1 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(g.normals[2], 1 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(g.areas[0], std::sqrt(3.0) / 2, 1e-12);
}

}  // namespace
}  // namespace fl
