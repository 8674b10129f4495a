#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "featurelines/errors.h"
#include "featurelines/generate.h"
#include "featurelines/mesh.h"
#include "featurelines/pipeline.h"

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

// The 1-rings against the definition (every other corner of a vertex's faces, sorted, once),
// with and without vertices whose rings are longer than their face count + 1 (three triangles
// meeting only at vertex 9: 3 faces, 6 neighbours); components labelled in order of first
// vertex although the parts' vertices are interleaved.
TEST(Mesh, OneRingsAndComponentsMatchTheirDefinitions) {
  for (bool fan : {false, true}) {
    // An octahedron on vertices 0, 2, 4, 6, 8, 10 and an open strip on 1, 3, 5, 7, 11, 13.
    std::vector<double> p(3 * 16, 0.0);
    const std::uint32_t oct[6] = {0, 2, 4, 6, 8, 10};
    const double op[18] = {1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1, 0, 0, 0, 1, 0, 0, -1};
    for (int i = 0; i < 6; ++i)
      for (int k = 0; k < 3; ++k) p[3 * oct[i] + k] = op[3 * i + k];
    const std::uint32_t strip[6] = {1, 3, 5, 7, 11, 13};
    for (int i = 0; i < 6; ++i) p[3 * strip[i]] = 5.0 + i / 2, p[3 * strip[i] + 1] = i % 2;
    std::vector<std::uint32_t> f;
    const std::uint32_t of[24] = {0, 2, 4, 2, 1, 4, 1, 3, 4, 3, 0, 4, 2, 0, 5, 1, 2, 5, 3, 1, 5, 0, 3, 5};
    for (std::uint32_t c : of) f.push_back(oct[c]);
    for (int i = 0; i + 2 < 6; ++i) f.insert(f.end(), {strip[i], strip[i + 1], strip[i + 2]});
    if (fan) {  // (9, 12, 3), (9, 14, 8), (9, 15, 13): joined at 9 only
      p[3 * 9 + 2] = 10.0;
      const std::uint32_t outer[3] = {12, 14, 15}, other[3] = {3, 8, 13};
      for (int i = 0; i < 3; ++i) {
        p[3 * outer[i]] = 10.0 + i, p[3 * outer[i] + 2] = 10.0;
        f.insert(f.end(), {9u, outer[i], other[i]});
      }
    }
    const TriMesh m = build_mesh(p, f);
    for (std::size_t v = 0; v < m.n_vertices(); ++v) {
      std::vector<std::uint32_t> ring;
      for (std::size_t t = 0; t < f.size(); t += 3)
        for (int i = 0; i < 3; ++i)
          if (f[t + i] == v)
            for (int k = 0; k < 3; ++k)
              if (f[t + k] != v) ring.push_back(f[t + k]);
      std::sort(ring.begin(), ring.end());
      ring.erase(std::unique(ring.begin(), ring.end()), ring.end());
      const auto got = m.neighbours_of(v);
      EXPECT_EQ(std::vector<std::uint32_t>(got.begin(), got.end()), ring) << "vertex " << v << " fan " << fan;
    }
    EXPECT_EQ(m.neighbours_of(9).size(), fan ? 6u : 0u);
    // Fan triangles join vertex 9 to the strip (3, 13) and the octahedron (8): one component.
    EXPECT_EQ(m.report.n_components, fan ? 1u : 2u);
    EXPECT_EQ(m.component[0], 0u);
    EXPECT_EQ(m.component[1], fan ? 0u : 1u);
    EXPECT_EQ(m.component[13], fan ? 0u : 1u);
    EXPECT_EQ(m.component[9], fan ? 0u : std::numeric_limits<std::uint32_t>::max());
  }
}

TEST(Mesh, RejectsBadArrays) {
  EXPECT_THROW(build_mesh({0, 0, 0, 1, 0, 0, 0, 1, 0}, {0, 1, 3}), InvalidInput);
  EXPECT_THROW(build_mesh({0, 0, NAN, 1, 0, 0, 0, 1, 0}, {0, 1, 2}), InvalidInput);
  EXPECT_THROW(build_mesh({0, 0, 0, 1, 0, 0, 2, 0, 0}, {0, 1, 2}), InvalidInput);  // no face left
  EXPECT_THROW(build_mesh({0, 0, 0, 1, 0, 0}, {}), InvalidInput);
}

// The scales the arithmetic holds (session 13 sweep): up to 1e50 in coordinates, down to 1e-50
// in extent. A triangle at either edge still builds, with its area exact to rounding; one step
// beyond is an InvalidInput saying why, not NaN normals or "no usable faces" later.
TEST(Mesh, CoordinateScaleIsCheckedAtBothEnds) {
  for (const double s : {1e50, 1e-50, 1e-49 * 3}) {
    const TriMesh m = build_mesh({0, 0, 0, s, 0, 0, 0, s, 0}, {0, 1, 2});
    ASSERT_EQ(m.n_faces(), 1u) << s;
    EXPECT_NEAR(m.face_cross(0).norm() / (s * s), 1.0, 1e-12) << s;
  }
  // An offset far from the origin is not a small extent: 1e40 + a unit triangle is fine.
  EXPECT_EQ(build_mesh({1e40, 0, 0, 1e40, 1e30, 0, 1e40, 0, 1e30}, {0, 1, 2}).n_faces(), 1u);
  auto message = [](std::vector<double> p) {
    try {
      build_mesh(std::move(p), {0, 1, 2});
    } catch (const InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message({0, 0, 0, 2e50, 0, 0, 0, 1, 0}),
            "coordinates reach 2e+50: beyond 1e50 the method's squared areas overflow a double; rescale the mesh");
  EXPECT_EQ(message({0, 0, 0, -3e60, 0, 0, 0, 1, 0}),
            "coordinates reach 3e+60: beyond 1e50 the method's squared areas overflow a double; rescale the mesh");
  EXPECT_EQ(message({0, 0, 0, 5e-51, 0, 0, 0, 5e-51, 0}),
            "the mesh spans only 5e-51: below 1e-50 the method's squared areas underflow a double; rescale the mesh");
}

TEST(Mesh, FaceGeometryGivesUnitNormalsAndAreas) {
  const TriMesh m = octahedron();
  const FaceGeometry g = face_geometry(m);
  // Face 0 = (x, y, z) corners: normal (1,1,1)/sqrt3, area sqrt3/2.
  EXPECT_NEAR(g.normals[0], 1 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(g.normals[2], 1 / std::sqrt(3.0), 1e-12);
  EXPECT_NEAR(g.areas[0], std::sqrt(3.0) / 2, 1e-12);
}

// Winding: every manifold edge's two faces run along it in opposite directions.
std::size_t disagreeing_edges(const TriMesh& m) {
  std::size_t bad = 0;
  for (std::size_t f = 0; f < m.n_faces(); ++f)
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t a = m.triangles[3 * f + i], b = m.triangles[3 * f + (i + 1) % 3];
      for (std::uint32_t g : m.faces_of(a)) {
        if (g == f) continue;
        for (int j = 0; j < 3; ++j)
          if (m.triangles[3 * g + j] == a && m.triangles[3 * g + (j + 1) % 3] == b) ++bad;
      }
    }
  return bad / 2;
}

double signed_volume(const TriMesh& m) {
  double v = 0.0;
  for (std::size_t f = 0; f < m.n_faces(); ++f)
    v += m.position(m.triangles[3 * f]).dot(m.position(m.triangles[3 * f + 1]).cross(m.position(m.triangles[3 * f + 2])));
  return v / 6.0;
}

// Every k-th face of a generated sphere with its corners swapped (turned over).
std::vector<std::uint32_t> turn_over_every(std::vector<std::uint32_t> t, std::size_t k, std::size_t* n_turned) {
  *n_turned = 0;
  for (std::size_t f = 0; f < t.size() / 3; ++f)
    if (f % k == 0) std::swap(t[3 * f + 1], t[3 * f + 2]), ++*n_turned;
  return t;
}

TEST(Mesh, FacesTurnedOverInASoupAreTurnedBack) {
  const GeneratedMesh g = generate_sphere(1.0, 3);
  const TriMesh good = build_mesh(g.positions, g.triangles);
  ASSERT_EQ(disagreeing_edges(good), 0u);
  EXPECT_EQ(good.report.n_inconsistent_edges, 0u);
  EXPECT_EQ(good.report.n_faces_reoriented, 0u);
  const double volume = signed_volume(good);
  EXPECT_NEAR(volume, 4.0 / 3.0 * std::numbers::pi, 0.1);  // outward, a unit sphere's volume
  // A third of the faces turned over: they are a minority of the one patch and are turned back.
  std::size_t turned = 0;
  const TriMesh soup = build_mesh(g.positions, turn_over_every(g.triangles, 3, &turned));
  EXPECT_GT(soup.report.n_inconsistent_edges, 0u);
  EXPECT_EQ(soup.report.n_faces_reoriented, turned);
  EXPECT_EQ(disagreeing_edges(soup), 0u);
  EXPECT_EQ(soup.triangles, good.triangles);
  EXPECT_NEAR(signed_volume(soup), volume, 1e-9);
}

TEST(Mesh, AConsistentMeshKeepsItsWindingAndAMajorityDecidesAPatch) {
  GeneratedMesh g = generate_sphere(1.0, 3);
  // Inside out, every face: consistent, so nothing is turned (its concave kinds are the input's).
  std::vector<std::uint32_t> inside_out = g.triangles;
  for (std::size_t f = 0; f < inside_out.size() / 3; ++f) std::swap(inside_out[3 * f + 1], inside_out[3 * f + 2]);
  const TriMesh io = build_mesh(g.positions, inside_out);
  EXPECT_EQ(io.report.n_faces_reoriented, 0u);
  EXPECT_EQ(io.triangles, inside_out);
  EXPECT_LT(signed_volume(io), 0.0);
  // All but every third face turned over: the turned faces are most of the area, so the patch
  // ends inside out and the third that was outward is what turns.
  std::size_t kept = 0;
  std::vector<std::uint32_t> t = g.triangles;
  for (std::size_t f = 0; f < t.size() / 3; ++f)
    if (f % 3 != 0) std::swap(t[3 * f + 1], t[3 * f + 2]);
    else ++kept;
  const TriMesh m = build_mesh(g.positions, t);
  EXPECT_EQ(m.report.n_faces_reoriented, kept);
  EXPECT_EQ(disagreeing_edges(m), 0u);
  EXPECT_EQ(m.triangles, inside_out);
}

TEST(Mesh, AMoebiusBandIsWalkedWithoutFailing) {
  // A Möbius band of 12 quads (24 triangles): not orientable, so one edge keeps disagreeing
  // whatever the walk does; build_mesh must still finish and count what it turned.
  std::vector<double> p;
  std::vector<std::uint32_t> t;
  const int n = 12;
  for (int i = 0; i < n; ++i) {
    const double a = 2.0 * std::numbers::pi * i / n, h = a / 2.0;
    for (int s = -1; s <= 1; s += 2) {
      const double r = 2.0 + 0.5 * s * std::cos(h);
      p.insert(p.end(), {r * std::cos(a), r * std::sin(a), 0.5 * s * std::sin(h)});
    }
  }
  for (int i = 0; i < n; ++i) {
    const std::uint32_t a0 = 2 * i, a1 = 2 * i + 1;
    // The last quad joins the first with its two sides exchanged (the half twist).
    const std::uint32_t b0 = i + 1 < n ? 2 * (i + 1) : 1, b1 = i + 1 < n ? 2 * (i + 1) + 1 : 0;
    t.insert(t.end(), {a0, b0, a1, a1, b0, b1});
  }
  const TriMesh m = build_mesh(p, t);
  EXPECT_EQ(m.n_faces(), 24u);
  EXPECT_GE(disagreeing_edges(m), 1u);
  EXPECT_EQ(m.report.n_nonmanifold_edges, 0u);
}

TEST(Mesh, ASoupGivesTheLinesOfTheConsistentMesh) {
  // The rounded box (sharp edges, fillets, corners) with every fourth face turned over gives the
  // same lines as the part itself (before the winding pass: every edge a crease).
  const GeneratedMesh g = generate_part("rounded-box");
  std::size_t turned = 0;
  const ExtractResult good = extract(build_mesh(g.positions, g.triangles), ExtractParams{});
  const ExtractResult soup = extract(build_mesh(g.positions, turn_over_every(g.triangles, 4, &turned)), ExtractParams{});
  ASSERT_GT(turned, 0u);
  ASSERT_EQ(soup.tracing.lines.size(), good.tracing.lines.size());
  for (std::size_t i = 0; i < good.tracing.lines.size(); ++i) {
    EXPECT_EQ(soup.tracing.lines[i].kind, good.tracing.lines[i].kind) << i;
    EXPECT_EQ(soup.tracing.lines[i].points, good.tracing.lines[i].points) << i;
  }
}

// A soup: every face with its own three corners (an exporter writing per-face normals).
GeneratedMesh soup_of(const GeneratedMesh& g) {
  GeneratedMesh s = g;
  s.positions.clear();
  s.triangles.clear();
  for (std::size_t f = 0; f < g.triangles.size() / 3; ++f)
    for (int i = 0; i < 3; ++i) {
      const std::uint32_t v = g.triangles[3 * f + i];
      s.positions.insert(s.positions.end(), {g.positions[3 * v], g.positions[3 * v + 1], g.positions[3 * v + 2]});
      s.triangles.push_back(static_cast<std::uint32_t>(3 * f + i));
    }
  return s;
}

TEST(Mesh, ASoupOfOpenFacesIsWeldedAtItsCoincidentCorners) {
  const GeneratedMesh g = generate_sphere(1.0, 2);
  const TriMesh good = build_mesh(g.positions, g.triangles);
  const GeneratedMesh s = soup_of(g);
  const TriMesh m = build_mesh(s.positions, s.triangles);
  EXPECT_EQ(m.n_vertices(), s.positions.size() / 3);  // vertex i stays vertex i
  EXPECT_EQ(m.report.n_vertices_welded, m.n_vertices() - good.n_vertices());
  EXPECT_EQ(m.report.n_boundary_edges, 0u);
  EXPECT_EQ(m.report.n_components, 1u);
  EXPECT_EQ(m.report.n_isolated_vertices, 0u);  // the welded ones were referenced in the input
  ASSERT_EQ(m.welded_to.size(), m.n_vertices());
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    const std::uint32_t w = m.welded_to[v];
    EXPECT_LE(w, v);
    EXPECT_EQ(m.position(w), m.position(v));
    EXPECT_EQ(m.is_isolated(v), w != v);  // only representatives are referenced
  }
  EXPECT_NEAR(m.mean_edge_length, good.mean_edge_length, 1e-12);
  // A genuinely open surface (a plane: its boundary vertices all differ) is not touched.
  const TriMesh plane = build_mesh(generate_plane(8, 1.0).positions, generate_plane(8, 1.0).triangles);
  EXPECT_GT(plane.report.n_boundary_edges, 0u);
  EXPECT_TRUE(plane.welded_to.empty());
  EXPECT_EQ(plane.report.n_vertices_welded, 0u);
}

TEST(Mesh, ASoupGivesTheLinesOfItsWeldedMeshAndEveryCornerItsValues) {
  const GeneratedMesh g = generate_part("rounded-box");
  const ExtractResult good = extract(build_mesh(g.positions, g.triangles), ExtractParams{});
  const GeneratedMesh s = soup_of(g);
  const TriMesh m = build_mesh(s.positions, s.triangles);
  const ExtractResult soup = extract(m, ExtractParams{});
  ASSERT_EQ(soup.tracing.lines.size(), good.tracing.lines.size());
  auto length = [](const FeatureLine& l) {
    double L = 0.0;
    for (std::size_t i = 1; i < l.points.size(); ++i) L += (l.points[i] - l.points[i - 1]).norm();
    return L;
  };
  double total_good = 0.0, total_soup = 0.0;
  for (const FeatureLine& l : good.tracing.lines) total_good += length(l);
  for (const FeatureLine& l : soup.tracing.lines) total_soup += length(l);
  EXPECT_NEAR(total_soup, total_good, 1e-6 * total_good);
  // Corner 3f+i of the soup is vertex triangles[3f+i] of the part: the same curvature and flags.
  for (std::size_t c = 0; c < s.triangles.size(); ++c) {
    const std::uint32_t v = g.triangles[c];
    ASSERT_NEAR(soup.curvature.k1[c], good.curvature.k1[v], 1e-9) << c;
    ASSERT_EQ(soup.detection.feature[c], good.detection.feature[v]) << c;
  }
}

}  // namespace
}  // namespace fl
