// Shallow creases (shallow_creases.h): a 30° crease is a C0 line on the CAD path, the 30°
// facets of a coarse 12-sided cylinder are not, and neither are those of a tessellated fillet.
#include "featurelines/shallow_creases.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>

#include "featurelines/dihedral.h"
#include "featurelines/evaluate.h"
#include "featurelines/generate.h"
#include "featurelines/pipeline.h"
#include "test_util.h"

namespace fl {
namespace {

// The extracted lines of one class: C0 (sharp) or C1 (every other).
std::vector<FeatureLine> lines_of_class(const ExtractResult& r, bool c0) {
  std::vector<FeatureLine> out;
  for (const FeatureLine& l : r.tracing.lines)
    if (l.c0 == c0) out.push_back(l);
  return out;
}

constexpr double kPi = std::numbers::pi;

// A grid over a profile curve (x(s), z(s)) swept along y in [0, 2]: rows along the profile,
// n_y columns; triangles oriented with +z-ish up (outward = left of the profile direction).
struct Sheet {
  std::vector<double> positions;
  std::vector<std::uint32_t> triangles;
};
Sheet sweep(const std::vector<Eigen::Vector2d>& profile, int n_y) {
  Sheet s;
  for (const Eigen::Vector2d& p : profile)
    for (int j = 0; j <= n_y; ++j) s.positions.insert(s.positions.end(), {p.x(), 2.0 * j / n_y, p.y()});
  auto id = [&](std::size_t i, int j) { return std::uint32_t(i * std::size_t(n_y + 1) + std::size_t(j)); };
  for (std::size_t i = 0; i + 1 < profile.size(); ++i)
    for (int j = 0; j < n_y; ++j) {
      s.triangles.insert(s.triangles.end(), {id(i, j), id(i, j + 1), id(i + 1, j + 1)});
      s.triangles.insert(s.triangles.end(), {id(i, j), id(i + 1, j + 1), id(i + 1, j)});
    }
  return s;
}

// A closed 12-sided cylinder of radius 1 (30° per facet), 10 rows along y, its seam welded:
// the last profile row is the first.
TriMesh welded_cylinder12() {
  std::vector<Eigen::Vector2d> ring;
  for (int k = 0; k <= 12; ++k) ring.emplace_back(std::cos(2 * kPi * k / 12), std::sin(2 * kPi * k / 12));
  Sheet s = sweep(ring, 10);
  const std::uint32_t per_row = 11, n_rows = 12;
  for (std::uint32_t& t : s.triangles)
    if (t / per_row == n_rows) t -= std::uint32_t(n_rows * per_row);
  s.positions.resize(3 * n_rows * per_row);
  return build_mesh(s.positions, s.triangles);
}

// Plane z = 0 for x in [-2, 0], then turned down by \p angle_deg for 2 more units.
std::vector<Eigen::Vector2d> roof(double angle_deg, int per_side) {
  std::vector<Eigen::Vector2d> p;
  const double a = angle_deg * kPi / 180.0;
  for (int i = -per_side; i <= per_side; ++i) {
    const double s = 2.0 * i / per_side;
    p.emplace_back(i <= 0 ? Eigen::Vector2d(s, 0.0) : Eigen::Vector2d(s * std::cos(a), -s * std::sin(a)));
  }
  return p;
}

// Plane z = 0 for x in [-2, 0], a convex fillet of radius 1 in \p segments facets (90°), and a
// wall going down x = 1 for 2 units.
std::vector<Eigen::Vector2d> filleted_step(int segments, int per_side) {
  std::vector<Eigen::Vector2d> p;
  for (int i = -per_side; i < 0; ++i) p.emplace_back(2.0 * i / per_side, 0.0);
  for (int k = 0; k <= segments; ++k) {
    const double t = 0.5 * kPi * k / segments;
    p.emplace_back(std::sin(t), std::cos(t) - 1.0);
  }
  for (int i = 1; i <= per_side; ++i) p.emplace_back(1.0, -1.0 - 2.0 * i / per_side);
  return p;
}

std::size_t marked(const std::vector<double>& dirs) {
  std::size_t n = 0;
  for (std::size_t i = 0; i < dirs.size(); i += 3) n += dirs[i] != 0 || dirs[i + 1] != 0 || dirs[i + 2] != 0;
  return n;
}

TEST(ShallowCreases, ThirtyDegreeCreaseIsAC0Line) {
  const Sheet s = sweep(roof(30.0, 10), 20);
  const TriMesh m = build_mesh(s.positions, s.triangles);
  // The 21 vertices of the crease line x = 0 and nothing else.
  const std::vector<double> dirs = shallow_crease_directions(m, face_geometry(m));
  EXPECT_EQ(marked(dirs), 21u);
  for (std::uint32_t v = 0; v < m.n_vertices(); ++v)
    if (dirs[3 * v] != 0 || dirs[3 * v + 1] != 0 || dirs[3 * v + 2] != 0) {
      EXPECT_NEAR(m.position(v).x(), 0.0, 1e-12);
      EXPECT_NEAR(std::abs(dirs[3 * v + 1]), 1.0, 1e-12);  // along y
    }
  // Through the pipeline: one C0 line along the crease; without the rule, none.
  FeatureLine crease;
  crease.c0 = true;
  crease.points = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 2, 0)};
  auto c0_recall = [&](double min_angle) {
    ExtractParams p;
    p.shallow_creases.min_angle_deg = min_angle;
    const std::vector<FeatureLine> c0 = lines_of_class(extract(m, p), true);
    return c0.empty() ? 0.0 : evaluate_lines({crease}, c0, m.mean_edge_length).recall;
  };
  EXPECT_GE(c0_recall(15.0), 0.95);
  EXPECT_EQ(c0_recall(0.0), 0.0);
  // 10° is below the default 15°.
  const Sheet gentle = sweep(roof(10.0, 10), 20);
  const TriMesh mg = build_mesh(gentle.positions, gentle.triangles);
  EXPECT_EQ(marked(shallow_crease_directions(mg, face_geometry(mg))), 0u);
}

TEST(ShallowCreases, FacetsOfACoarseCylinderOrFilletAreNotCreases) {
  // A 12-sided closed cylinder (30° per facet): no generator edge is a shallow crease.
  {
    const TriMesh m = welded_cylinder12();
    EXPECT_EQ(m.report.n_boundary_edges, 2u * 12u);  // open ends only: the seam is welded
    EXPECT_EQ(marked(shallow_crease_directions(m, face_geometry(m))), 0u);
    const ExtractResult r = extract(m);
    std::size_t interior_sharp = 0;
    for (std::uint32_t v = 0; v < m.n_vertices(); ++v)
      interior_sharp += !m.is_boundary[v] && (r.detection.feature[v] & kFeatureSharp);
    EXPECT_EQ(interior_sharp, 0u);
  }
  // A 90° fillet in 3, 4 or 6 facets between a plane and a wall: a round, not creases.
  for (int segments : {3, 4, 6}) {
    const Sheet s = sweep(filleted_step(segments, 8), 20);
    const TriMesh m = build_mesh(s.positions, s.triangles);
    EXPECT_EQ(marked(shallow_crease_directions(m, face_geometry(m))), 0u) << segments;
  }
  // One 45° facet between the plane and the wall is a chamfer: its two edges are creases (run
  // of two; 45° is the range's upper end, raised here past rounding).
  const Sheet chamfer = sweep(filleted_step(1, 8), 20);
  const TriMesh mc = build_mesh(chamfer.positions, chamfer.triangles);
  ShallowCreaseParams steep;
  steep.max_angle_deg = 50.0;
  EXPECT_EQ(marked(shallow_crease_directions(mc, face_geometry(mc), steep)), 2u * 21u);
}

// A 70° convex fillet of radius 1 between the plane z = 0 (x ≤ 0) and a wall sloping down,
// 20 columns along y in [0, 2]: the first \p two_facet_columns columns draw it in two facets
// (17.5°, 35°, 17.5° turns: a round), the rest in one (35°, 35°: a chamfer to any local test),
// as a CAD tessellator draws a narrow fillet (ABC 00000026). Windings face outwards.
TriMesh fillet_one_or_two_facets(int two_facet_columns) {
  const int ny = 20;
  const double theta = 70.0 * kPi / 180.0;
  std::vector<double> pos;
  auto add = [&](double x, double y, double z) {
    pos.insert(pos.end(), {x, y, z});
    return std::uint32_t(pos.size() / 3 - 1);
  };
  auto arc = [&](double t, double y) { return add(std::sin(t), y, std::cos(t) - 1.0); };
  // Rows across the profile: plane (x = -2 .. 0, 8 steps), arc rows, wall (4 steps of 0.5).
  std::vector<std::vector<std::uint32_t>> plane(9), wall(5);
  std::vector<std::uint32_t> a0, a1, a2;  // arc at 0, theta / 2, theta
  const Eigen::Vector2d end(std::sin(theta), std::cos(theta) - 1.0), down(std::cos(theta), -std::sin(theta));
  for (int j = 0; j <= ny; ++j) {
    const double y = 2.0 * j / ny;
    for (int i = 0; i < 8; ++i) plane[std::size_t(i)].push_back(add(-2.0 + 0.25 * i, y, 0.0));
    a0.push_back(arc(0.0, y));
    a1.push_back(j <= two_facet_columns && two_facet_columns > 0 ? arc(0.5 * theta, y) : 0xFFFFFFFFu);
    a2.push_back(arc(theta, y));
    for (int i = 1; i <= 4; ++i) {
      const Eigen::Vector2d p = end + 0.5 * i * down;
      wall[std::size_t(i)].push_back(add(p.x(), y, p.y()));
    }
  }
  plane[8] = a0, wall[0] = a2;
  std::vector<std::uint32_t> tri;
  auto quad = [&](const std::vector<std::uint32_t>& r, const std::vector<std::uint32_t>& s, int j) {
    tri.insert(tri.end(), {r[std::size_t(j)], s[std::size_t(j)], s[std::size_t(j + 1)]});
    tri.insert(tri.end(), {r[std::size_t(j)], s[std::size_t(j + 1)], r[std::size_t(j + 1)]});
  };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < 8; ++i) quad(plane[std::size_t(i)], plane[std::size_t(i + 1)], j);
    for (int i = 0; i < 4; ++i) quad(wall[std::size_t(i)], wall[std::size_t(i + 1)], j);
    if (j < two_facet_columns) {
      quad(a0, a1, j), quad(a1, a2, j);
    } else if (j == two_facet_columns && j > 0) {  // the column where the middle row ends
      tri.insert(tri.end(), {a0[std::size_t(j)], a1[std::size_t(j)], a0[std::size_t(j + 1)]});
      tri.insert(tri.end(), {a1[std::size_t(j)], a2[std::size_t(j + 1)], a0[std::size_t(j + 1)]});
      tri.insert(tri.end(), {a1[std::size_t(j)], a2[std::size_t(j)], a2[std::size_t(j + 1)]});
    } else {
      quad(a0, a2, j);
    }
  }
  // Outwards: away from the fillet's axis (0, y, -1) on every part of this convex profile.
  for (std::size_t f = 0; f < tri.size(); f += 3) {
    const Eigen::Vector3d p0(&pos[3 * tri[f]]), p1(&pos[3 * tri[f + 1]]), p2(&pos[3 * tri[f + 2]]);
    const Eigen::Vector3d c = (p0 + p1 + p2) / 3.0;
    const Eigen::Vector3d out = c.x() < 0 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d(c.x(), 0.0, c.z() + 1.0);
    if ((p1 - p0).cross(p2 - p0).dot(out) < 0) std::swap(tri[f + 1], tri[f + 2]);
  }
  return build_mesh(pos, tri);
}

TEST(ShallowCreases, AFilletDrawnOneFacetAcrossInPlacesIsARoundAlongItsWholeLine) {
  // All 20 columns one facet across: the mesh is a chamfer, its two creases are C0 lines (21
  // vertices each).
  const TriMesh chamfer = fillet_one_or_two_facets(0);
  EXPECT_EQ(chamfer.report.n_boundary_edges, 2u * (8 + 1 + 4) + 2u * 20u);
  EXPECT_EQ(marked(shallow_crease_directions(chamfer, face_geometry(chamfer))), 2u * 21u);
  // Two facets across on half of the length: the same line has round facets, so none of it is
  // a crease (with one verdict per edge, the one-facet half's creases were marked).
  const TriMesh mixed = fillet_one_or_two_facets(10);
  EXPECT_EQ(marked(shallow_crease_directions(mixed, face_geometry(mixed))), 0u);
  ShallowCreaseParams per_edge;
  per_edge.round_share = 2.0;  // never reached: the old per-edge verdict
  const std::size_t n = marked(shallow_crease_directions(mixed, face_geometry(mixed), per_edge));
  EXPECT_GE(n, 2u * 9u);  // at least the one-facet half's inner vertices of both creases
  EXPECT_LE(n, 2u * 12u);
}

// crease_edge_directions() is sharp_edge_directions() merged with shallow_crease_directions() (a
// sharp edge's direction wins), value for value, on meshes with sharp edges, shallow creases
// and both.
TEST(ShallowCreases, CreaseEdgeDirectionsAreTheSharpAndShallowDirectionsMerged) {
  std::vector<TriMesh> meshes;
  for (double angle : {30.0, 60.0}) {
    const Sheet s = sweep(roof(angle, 10), 20);
    meshes.push_back(build_mesh(s.positions, s.triangles));
  }
  for (const char* part : {"cube", "revolved", "rounded-box"}) {
    const GeneratedMesh g = generate_part(part, {.tess = Tessellation::irregular});
    meshes.push_back(build_mesh(g.positions, g.triangles));
  }
  std::size_t n_sharp = 0, n_shallow_only = 0;
  for (const TriMesh& m : meshes) {
    const FaceGeometry faces = face_geometry(m);
    std::vector<double> merged = sharp_edge_directions(m, faces, 45.0);
    const std::vector<double> shallow = shallow_crease_directions(m, faces);
    n_sharp += marked(merged);
    for (std::size_t i = 0; i < merged.size(); i += 3)
      if (merged[i] == 0.0 && merged[i + 1] == 0.0 && merged[i + 2] == 0.0) {
        n_shallow_only += shallow[i] != 0.0 || shallow[i + 1] != 0.0 || shallow[i + 2] != 0.0;
        for (int k = 0; k < 3; ++k) merged[i + k] = shallow[i + k];
      }
    EXPECT_EQ(crease_edge_directions(m, faces, 45.0), merged);
  }
  EXPECT_GT(n_sharp, 0u);
  EXPECT_GT(n_shallow_only, 0u);
}

}  // namespace
}  // namespace fl

namespace fl {
namespace {

// Round boundaries by face turns (round_boundaries(), docs/method.md): a 70° fillet drawn one
// vertex row across (two facets: 17.5°, 35°, 17.5°) between a plane and a sloping wall, as a
// CAD tessellator draws a narrow fillet (ABC 00000026). Its boundary vertices' 1-ring fits read
// the fillet's normals on both sides, so §3.2's ratio test sees no step there; the faces turn
// on one side and not on the other.
TEST(RoundBoundaries, AFilletOneVertexRowAcrossHasBothBoundariesAsC1Lines) {
  const TriMesh m = fillet_one_or_two_facets(20);
  const RoundBoundaries rb = round_boundaries(m, face_geometry(m));
  const double theta = 70.0 * kPi / 180.0;
  const Eigen::Vector3d end(std::sin(theta), 0.0, std::cos(theta) - 1.0);
  std::size_t at_start = 0, at_end = 0, elsewhere = 0;
  for (std::uint32_t v = 0; v < m.n_vertices(); ++v) {
    if (rb.convexity[v] == 0) continue;
    const Eigen::Vector3d p = m.position(v);
    if (std::abs(p.x()) < 1e-12 && std::abs(p.z()) < 1e-12) ++at_start;
    else if (std::abs(p.x() - end.x()) < 1e-12 && std::abs(p.z() - end.z()) < 1e-12) ++at_end;
    else ++elsewhere;
    EXPECT_EQ(rb.convexity[v], 1);
    EXPECT_NEAR(std::abs(rb.direction[3 * v + 1]), 1.0, 1e-12);  // along y
  }
  EXPECT_EQ(at_start, 21u);
  EXPECT_EQ(at_end, 21u);
  EXPECT_EQ(elsewhere, 0u);  // not the middle row, not the plane or the wall

  // Through the pipeline: both boundaries are C1 lines, and every C1 line lies on them. (On this
  // regular grid §3.2's ratio test finds them too; on ABC 00000026 it did not, docs/accuracy.md.)
  FeatureLine b0, b1;
  b0.points = {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0, 2, 0)};
  b1.points = {end, end + Eigen::Vector3d(0, 2, 0)};
  auto c1_recall = [&](double angle) {
    ExtractParams p;
    p.shallow_creases.boundary_min_angle_deg = angle;
    const std::vector<FeatureLine> c1 = lines_of_class(extract(m, p), false);
    if (c1.empty()) return std::array<double, 2>{0.0, 0.0};
    const EvaluationResult e = evaluate_lines({b0, b1}, c1, m.mean_edge_length);
    return std::array<double, 2>{e.recall, e.precision};
  };
  const auto with = c1_recall(8.0);
  EXPECT_GE(with[0], 0.9);
  EXPECT_GE(with[1], 0.99);
}

// Each edge is judged once, from its lower-numbered end, and its verdict must reach both ends:
// with the vertex numbers reversed (every edge judged from its other end) the same 2 x 21
// vertices are boundaries, with the same sense and the same direction along the fillet.
TEST(RoundBoundaries, TheSameVerticesWhicheverEndOfAnEdgeIsNumberedFirst) {
  const TriMesh m = fillet_one_or_two_facets(20);
  const std::size_t nv = m.n_vertices();
  std::vector<double> positions(3 * nv);
  for (std::size_t v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k) positions[3 * (nv - 1 - v) + k] = m.positions[3 * v + k];
  std::vector<std::uint32_t> triangles(m.triangles.size());
  for (std::size_t i = 0; i < triangles.size(); ++i) triangles[i] = static_cast<std::uint32_t>(nv - 1 - m.triangles[i]);
  const TriMesh r = build_mesh(positions, triangles);
  ASSERT_EQ(r.n_vertices(), nv);
  const RoundBoundaries a = round_boundaries(m, face_geometry(m));
  const RoundBoundaries b = round_boundaries(r, face_geometry(r));
  std::size_t n = 0;
  for (std::size_t v = 0; v < nv; ++v) {
    const std::size_t w = nv - 1 - v;
    EXPECT_EQ(a.convexity[v], b.convexity[w]) << v;
    if (a.convexity[v] == 0) continue;
    ++n;
    EXPECT_NEAR(std::abs(a.direction[3 * v + 1]), 1.0, 1e-12);
    EXPECT_NEAR(std::abs(b.direction[3 * w + 1]), 1.0, 1e-12);
  }
  EXPECT_EQ(n, 2u * 21u);
}

// Not a boundary: the facets of a coarse cylinder (a round on both sides of every edge), a
// 30° crease (flat on both sides, no round), the inner edges of a fillet in 4 facets; the
// fillet's two ends between the plane and the wall are.
TEST(RoundBoundaries, OnlyTheEndsOfARoundNextToFlatFaces) {
  const TriMesh cylinder = welded_cylinder12();
  auto count = [](const RoundBoundaries& rb) {
    std::size_t n = 0;
    for (std::int8_t c : rb.convexity) n += c != 0;
    return n;
  };
  EXPECT_EQ(count(round_boundaries(cylinder, face_geometry(cylinder))), 0u);
  const Sheet r30 = sweep(roof(30.0, 10), 20);
  const TriMesh crease = build_mesh(r30.positions, r30.triangles);
  EXPECT_EQ(count(round_boundaries(crease, face_geometry(crease))), 0u);
  // 90° in 4 facets: end edges turn 11.25°, inner ones 22.5°.
  const Sheet f4 = sweep(filleted_step(4, 8), 20);
  const TriMesh fillet = build_mesh(f4.positions, f4.triangles);
  const RoundBoundaries rb = round_boundaries(fillet, face_geometry(fillet));
  EXPECT_EQ(count(rb), 2u * 21u);
  for (std::uint32_t v = 0; v < fillet.n_vertices(); ++v)
    if (rb.convexity[v] != 0) {
      const Eigen::Vector3d p = fillet.position(v);
      const bool start = std::abs(p.x()) < 1e-12 && std::abs(p.z()) < 1e-12;
      const bool end = std::abs(p.x() - 1.0) < 1e-12 && std::abs(p.z() + 1.0) < 1e-12;
      EXPECT_TRUE(start || end) << p.transpose();
    }
  // Off: nothing.
  ShallowCreaseParams off;
  off.boundary_min_angle_deg = 0.0;
  EXPECT_EQ(count(round_boundaries(fillet, face_geometry(fillet), off)), 0u);
}

}  // namespace
}  // namespace fl
