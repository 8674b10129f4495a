// Analytic facts about the generated shapes: topology, enclosed volume, vertices on the exact
// surface, exact curvature, truth curves on the surface, tessellation modes and noise.
#include "featurelines/generate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <limits>
#include <set>
#include <string>

#include "featurelines/errors.h"

namespace {

using fl::GeneratedMesh;
constexpr double kPi = std::numbers::pi;

Eigen::Vector3d vertex(const GeneratedMesh& m, std::size_t v) {
  return {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
}

struct Topology {
  std::size_t n_edges = 0, n_boundary = 0, n_nonmanifold = 0;
  bool consistently_oriented = true;  // every interior edge used once in each direction
};

Topology topology(const GeneratedMesh& m) {
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> directed;
  for (std::size_t f = 0; f < m.n_faces(); ++f)
    for (int k = 0; k < 3; ++k)
      ++directed[{m.triangles[3 * f + k], m.triangles[3 * f + (k + 1) % 3]}];
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> undirected;
  Topology t;
  for (const auto& [e, n] : directed) {
    if (n != 1) t.consistently_oriented = false;
    undirected[{std::min(e.first, e.second), std::max(e.first, e.second)}] += n;
  }
  for (const auto& [e, n] : undirected) {
    if (n == 1) ++t.n_boundary;
    if (n > 2) ++t.n_nonmanifold;
    if (n == 2 && !(directed.count({e.second, e.first}) && directed.count(e)))
      t.consistently_oriented = false;
  }
  t.n_edges = undirected.size();
  return t;
}

long euler(const GeneratedMesh& m) {
  return static_cast<long>(m.n_vertices()) - static_cast<long>(topology(m).n_edges) +
         static_cast<long>(m.n_faces());
}

void expect_closed_manifold(const GeneratedMesh& m) {
  const Topology t = topology(m);
  EXPECT_EQ(t.n_boundary, 0u) << m.name;
  EXPECT_EQ(t.n_nonmanifold, 0u) << m.name;
  EXPECT_TRUE(t.consistently_oriented) << m.name;
  EXPECT_EQ(euler(m), m.euler_characteristic) << m.name;
}

double max_vertex_distance(const GeneratedMesh& m) {
  double d = 0.0;
  for (std::size_t v = 0; v < m.n_vertices(); ++v) d = std::max(d, m.surface_distance(vertex(m, v)));
  return d;
}

TEST(Generate, PlaneIsFlatWithOpenBoundary) {
  const GeneratedMesh m = fl::generate_plane(10, 2.0);
  EXPECT_EQ(m.n_vertices(), 121u);
  EXPECT_EQ(m.n_faces(), 200u);
  const Topology t = topology(m);
  EXPECT_EQ(t.n_boundary, 40u);  // 4 sides × 10 edges
  EXPECT_EQ(euler(m), 1);
  EXPECT_EQ(max_vertex_distance(m), 0.0);
  // Mean edge length: 220 axis edges of 0.2 and 100 diagonals of 0.2√2.
  EXPECT_NEAR(m.mean_edge_length, (220 * 0.2 + 100 * 0.2 * std::sqrt(2.0)) / 320.0, 1e-12);
  // Normals +z: every triangle counter-clockwise seen from above.
  for (std::size_t f = 0; f < m.n_faces(); ++f) {
    const Eigen::Vector3d a = vertex(m, m.triangles[3 * f]), b = vertex(m, m.triangles[3 * f + 1]),
                          c = vertex(m, m.triangles[3 * f + 2]);
    EXPECT_GT((b - a).cross(c - a).z(), 0.0);
  }
}

TEST(Generate, SphereIsClosedOutwardAndOnTheSphere) {
  for (double r : {0.01, 1.0, 100.0}) {
    const GeneratedMesh m = fl::generate_sphere(r, 3);
    EXPECT_EQ(m.n_faces(), 20u * 64u);
    EXPECT_EQ(m.n_vertices(), 10u * 64u + 2u);
    expect_closed_manifold(m);
    EXPECT_LT(max_vertex_distance(m), 1e-12 * r);
    // An inscribed polyhedron: volume below the sphere's, approaching it as O(ē²/r²).
    const double vol = fl::enclosed_volume(m.positions, m.triangles);
    const double rel = (m.exact_volume - vol) / m.exact_volume;
    EXPECT_GT(rel, 0.0);
    EXPECT_LT(rel, 1.5 * std::pow(m.mean_edge_length / r, 2));
    for (std::size_t v = 0; v < m.n_vertices(); v += 37) {
      EXPECT_DOUBLE_EQ(m.mean_curvature[v], 1.0 / r);
      EXPECT_DOUBLE_EQ(m.gaussian_curvature[v], 1.0 / (r * r));
    }
  }
}

TEST(Generate, CylinderIsAnOpenTube) {
  const GeneratedMesh m = fl::generate_cylinder(0.5, 3.0, 32, 12);
  EXPECT_EQ(m.n_vertices(), 32u * 13u);
  const Topology t = topology(m);
  EXPECT_EQ(t.n_boundary, 64u);
  EXPECT_EQ(t.n_nonmanifold, 0u);
  EXPECT_TRUE(t.consistently_oriented);
  EXPECT_EQ(euler(m), 0);
  EXPECT_LT(max_vertex_distance(m), 1e-14);
  EXPECT_DOUBLE_EQ(m.mean_curvature[5], 1.0);
  EXPECT_DOUBLE_EQ(m.gaussian_curvature[5], 0.0);
  // Outward: the normal of each face points away from the axis.
  for (std::size_t f = 0; f < m.n_faces(); f += 7) {
    const Eigen::Vector3d a = vertex(m, m.triangles[3 * f]), b = vertex(m, m.triangles[3 * f + 1]),
                          c = vertex(m, m.triangles[3 * f + 2]);
    const Eigen::Vector3d centre = (a + b + c) / 3.0;
    EXPECT_GT((b - a).cross(c - a).dot(Eigen::Vector3d(centre.x(), centre.y(), 0.0)), 0.0);
  }
}

TEST(Generate, TorusTable2LayoutAndCurvature) {
  const fl::TorusParams p;  // R 2, r 1, 96 × 48
  const GeneratedMesh m = fl::generate_torus(p);
  EXPECT_EQ(m.n_vertices(), 96u * 48u);
  EXPECT_EQ(m.n_faces(), 2u * 96u * 48u);
  expect_closed_manifold(m);
  EXPECT_EQ(m.euler_characteristic, 0);
  EXPECT_LT(max_vertex_distance(m), 1e-12);
  // Vertex (i, j) = index i·nv + j at u = 2πi/nu, v = 2πj/nv.
  for (int i : {0, 17, 95})
    for (int j : {0, 12, 24, 31}) {
      const std::size_t v = static_cast<std::size_t>(i * 48 + j);
      const double u = 2 * kPi * i / 96, w = 2 * kPi * j / 48;
      const Eigen::Vector3d expect((2 + std::cos(w)) * std::cos(u), (2 + std::cos(w)) * std::sin(u),
                                   std::sin(w));
      EXPECT_LT((vertex(m, v) - expect).norm(), 1e-14);
      EXPECT_NEAR(m.gaussian_curvature[v], std::cos(w) / (2 + std::cos(w)), 1e-14);
      EXPECT_NEAR(m.mean_curvature[v], (2 + 2 * std::cos(w)) / (2 * (2 + std::cos(w))), 1e-14);
    }
  // Outer equator: H = (R + 2r)/(2r(R + r)) = 2/3, K = 1/3; inner: H = 0, K = −1.
  EXPECT_NEAR(m.mean_curvature[0], 2.0 / 3.0, 1e-14);
  EXPECT_NEAR(m.gaussian_curvature[24], -1.0, 1e-14);
  EXPECT_NEAR(m.mean_curvature[24], 0.0, 1e-14);
  // The split diagonal of quad (0,0) is (0,0)–(1,1): the first face holds vertices 0, 48, 49.
  EXPECT_EQ(std::set<std::uint32_t>(m.triangles.begin(), m.triangles.begin() + 3),
            (std::set<std::uint32_t>{0, 48, 49}));
  const double vol = fl::enclosed_volume(m.positions, m.triangles);
  EXPECT_NEAR(vol / m.exact_volume, 1.0, 2.0 * std::pow(m.mean_edge_length, 2));
  EXPECT_LT(vol, m.exact_volume);
  // Gauss–Bonnet on the exact K: the area-weighted sum vanishes on a torus; the per-vertex
  // samples over a uniform (u, v) grid weighted by the area element r(R + r cos v) do too.
  double gb = 0.0;
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    const double w = 2 * kPi * static_cast<double>(v % 48) / 48;
    gb += m.gaussian_curvature[v] * (2 + std::cos(w));
  }
  EXPECT_NEAR(gb, 0.0, 1e-9);
}

TEST(Generate, CubeIsClosedWithTwelveSharpEdges) {
  const GeneratedMesh m = fl::generate_cube(2.0, 5);
  EXPECT_EQ(m.n_vertices(), 6u * 5u * 5u + 2u);
  EXPECT_EQ(m.n_faces(), 6u * 2u * 25u);
  expect_closed_manifold(m);
  EXPECT_NEAR(fl::enclosed_volume(m.positions, m.triangles), 8.0, 1e-12);
  EXPECT_EQ(max_vertex_distance(m), 0.0);
  ASSERT_EQ(m.truth.size(), 12u);
  for (const auto& line : m.truth) {
    EXPECT_TRUE(line.c0);
    EXPECT_EQ(line.cause, fl::LineCause::sharp);
    EXPECT_EQ(line.kind, fl::LineKind::convex);
    EXPECT_NEAR(fl::polyline_length(line), 2.0, 1e-12);
    for (std::size_t k = 1; k < line.points.size(); ++k)
      EXPECT_LE((line.points[k] - line.points[k - 1]).norm(), 0.25 * m.mean_edge_length + 1e-12);
    for (const auto& p : line.points) {
      EXPECT_LT(m.surface_distance(p), 1e-12);
      // On an edge: two coordinates at ±1.
      int n_at_face = 0;
      for (int a = 0; a < 3; ++a) n_at_face += std::abs(std::abs(p[a]) - 1.0) < 1e-12;
      EXPECT_GE(n_at_face, 2);
    }
  }
}

TEST(Generate, FlipTurnsInsideOut) {
  GeneratedMesh m = fl::generate_cube(1.0, 3);
  GeneratedMesh s = fl::generate_sphere(2.0, 2);
  fl::flip_orientation(m);
  fl::flip_orientation(s);
  EXPECT_NEAR(fl::enclosed_volume(m.positions, m.triangles), -1.0, 1e-12);
  EXPECT_LT(fl::enclosed_volume(s.positions, s.triangles), 0.0);
  EXPECT_DOUBLE_EQ(s.mean_curvature[0], -0.5);
  EXPECT_DOUBLE_EQ(s.gaussian_curvature[0], 0.25);
  for (const auto& line : m.truth) EXPECT_EQ(line.kind, fl::LineKind::concave);
  EXPECT_TRUE(topology(m).consistently_oriented);
}

TEST(Generate, NoiseIsBoundedAndDeterministic) {
  const GeneratedMesh clean = fl::generate_torus({2.0, 1.0, 48, 24});
  GeneratedMesh a = clean, b = clean, c = clean;
  const double F = 0.3;
  fl::add_noise(a, F, 7);
  fl::add_noise(b, F, 7);
  fl::add_noise(c, F, 8);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_NE(a.positions, c.positions);
  double max_d = 0.0, mean_d = 0.0;
  Eigen::Vector3d mean_dir = Eigen::Vector3d::Zero();
  for (std::size_t v = 0; v < clean.n_vertices(); ++v) {
    const Eigen::Vector3d d = vertex(a, v) - vertex(clean, v);
    max_d = std::max(max_d, d.norm());
    mean_d += d.norm();
    mean_dir += d;
  }
  const double n = static_cast<double>(clean.n_vertices());
  const double bound = F * clean.mean_edge_length;
  EXPECT_LE(max_d, bound * (1 + 1e-12));
  EXPECT_GT(max_d, 0.95 * bound);
  // L uniform on [0, F·ē]: mean F·ē/2 (±5 standard errors).
  EXPECT_NEAR(mean_d / n, bound / 2, 5 * bound / std::sqrt(12.0 * n));
  // Isotropic: the mean displacement vector is near zero.
  EXPECT_LT((mean_dir / n).norm(), 5 * bound / std::sqrt(3.0 * n));
  EXPECT_EQ(a.mean_edge_length, clean.mean_edge_length);
  GeneratedMesh z = clean;
  fl::add_noise(z, 0.0, 7);
  EXPECT_EQ(z.positions, clean.positions);
}

TEST(Generate, RejectsBadParameters) {
  EXPECT_THROW(fl::generate_plane(0, 1.0), fl::InvalidInput);
  EXPECT_THROW(fl::generate_sphere(-1.0, 2), fl::InvalidInput);
  EXPECT_THROW(fl::generate_torus({1.0, 1.0, 10, 10}), fl::InvalidInput);
  EXPECT_THROW(fl::generate_cube(1.0, 0), fl::InvalidInput);
  EXPECT_THROW(fl::generate_part("teapot"), fl::InvalidInput);
  EXPECT_THROW(fl::tessellation_from_string("random"), fl::InvalidInput);
  GeneratedMesh m = fl::generate_sphere(1.0, 1);
  EXPECT_THROW(fl::add_noise(m, -0.1, 1), fl::InvalidInput);
}


// ---------------------------------------------------------------------------------------------
// CAD-like parts
// ---------------------------------------------------------------------------------------------

double point_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double t = d.squaredNorm() > 0 ? std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

double point_polyline(const Eigen::Vector3d& p, const fl::FeatureLine& l) {
  double d = std::numeric_limits<double>::max();
  const std::size_t n = l.points.size();
  for (std::size_t k = 0; k + 1 < n + (l.closed ? 1 : 0); ++k)
    d = std::min(d, point_segment(p, l.points[k], l.points[(k + 1) % n]));
  return d;
}

// Vertices within tol of the curve.
std::size_t vertices_on(const GeneratedMesh& m, const fl::FeatureLine& l, double tol) {
  std::size_t n = 0;
  for (std::size_t v = 0; v < m.n_vertices(); ++v) n += point_polyline(vertex(m, v), l) <= tol;
  return n;
}

double min_angle_deg(const GeneratedMesh& m) {
  double best = 180.0;
  for (std::size_t f = 0; f < m.n_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d a = vertex(m, m.triangles[3 * f + k]);
      const Eigen::Vector3d b = vertex(m, m.triangles[3 * f + (k + 1) % 3]);
      const Eigen::Vector3d c = vertex(m, m.triangles[3 * f + (k + 2) % 3]);
      const double cosang = (b - a).normalized().dot((c - a).normalized());
      best = std::min(best, std::acos(std::clamp(cosang, -1.0, 1.0)) * 180.0 / kPi);
    }
  return best;
}

struct PartCase {
  std::string name;
  fl::Tessellation tess;
};

class PartTest : public ::testing::TestWithParam<PartCase> {};

TEST_P(PartTest, ClosedOutwardOnTheSurfaceWithExactTruth) {
  const auto& c = GetParam();
  fl::PartParams p;
  p.tess = c.tess;
  p.resolution = 8;
  const GeneratedMesh m = fl::generate_part(c.name, p);
  SCOPED_TRACE(c.name + " " + fl::to_string(c.tess));
  EXPECT_GT(m.n_faces(), 1000u);
  EXPECT_LT(m.n_faces(), 20000u);
  expect_closed_manifold(m);
  const double ebar = m.mean_edge_length;
  EXPECT_LT(max_vertex_distance(m), 1e-9 * ebar);
  // Inscribed polyhedron: volume error of order ē² × curvature × area, far below ē × area.
  const double vol = fl::enclosed_volume(m.positions, m.triangles);
  EXPECT_GT(vol, 0.0);
  EXPECT_NEAR(vol / m.exact_volume, 1.0, 0.5 * ebar * ebar);
  if (c.tess == fl::Tessellation::aligned) {
    EXPECT_GT(min_angle_deg(m), 10.0);
  } else {
    EXPECT_GT(min_angle_deg(m), 4.0);
  }
  ASSERT_FALSE(m.truth.empty());
  for (const auto& l : m.truth) {
    EXPECT_EQ(l.c0, l.cause == fl::LineCause::sharp);
    const std::size_t n = l.points.size();
    for (std::size_t k = 0; k < n; ++k) {
      EXPECT_LT(m.surface_distance(l.points[k]), 1e-9 * ebar);
      if (k + 1 < n || l.closed) {
        EXPECT_LE((l.points[(k + 1) % n] - l.points[k]).norm(), 0.25 * ebar * (1 + 1e-9));
      }
    }
    const double len = fl::polyline_length(l);
    // Irregular C0 vertices slide along the exact curve, off the truth chords by their sagitta.
    const double tol = c.tess == fl::Tessellation::aligned ? 1e-9 * ebar : 1e-2 * ebar;
    const std::size_t on = vertices_on(m, l, tol);
    if (c.tess == fl::Tessellation::aligned || l.c0) {
      // A vertex every edge length or so along the curve.
      EXPECT_GE(static_cast<double>(on), 0.5 * len / ebar) << "curve " << l.id;
    } else {
      // Irregular: C1 curves cross triangles; a vertex lands near one only by chance.
      EXPECT_LE(static_cast<double>(vertices_on(m, l, 1e-3 * ebar)), 0.05 * len / ebar)
          << "curve " << l.id;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(
    Parts, PartTest,
    ::testing::Values(PartCase{"cube", fl::Tessellation::aligned},
                      PartCase{"cube", fl::Tessellation::irregular},
                      PartCase{"rounded-box", fl::Tessellation::aligned},
                      PartCase{"rounded-box", fl::Tessellation::irregular},
                      PartCase{"inflection", fl::Tessellation::aligned},
                      PartCase{"inflection", fl::Tessellation::irregular},
                      PartCase{"revolved", fl::Tessellation::aligned},
                      PartCase{"revolved", fl::Tessellation::irregular}),
    [](const auto& info) {
      std::string n = info.param.name + "_" + fl::to_string(info.param.tess);
      std::replace(n.begin(), n.end(), '-', '_');
      return n;
    });

std::map<fl::LineCause, int> count_causes(const GeneratedMesh& m) {
  std::map<fl::LineCause, int> n;
  for (const auto& l : m.truth) ++n[l.cause];
  return n;
}

TEST(GenerateParts, CurveInventory) {
  using fl::LineCause;
  using fl::LineKind;
  // Rounded box: one closed tangent-line loop per face, convex gap; the loop of face ±x is the
  // rectangle |y| = 0.7, |z| = 0.5 at x = ±1.3: perimeter 4·(0.7 + 0.5).
  const GeneratedMesh rb = fl::generate_part("rounded-box");
  ASSERT_EQ(rb.truth.size(), 6u);
  for (const auto& l : rb.truth) {
    EXPECT_TRUE(l.closed);
    EXPECT_EQ(l.cause, LineCause::gap);
    EXPECT_EQ(l.kind, LineKind::convex);
  }
  EXPECT_NEAR(fl::polyline_length(rb.truth[0]), 4.0 * (0.7 + 0.5), 1e-12);
  // Inflection: one sign line, two gap lines (convex, concave), four sharp edges along y and
  // each end wall's boundary as four sharp curves between the block corners.
  const GeneratedMesh in = fl::generate_part("inflection");
  auto n = count_causes(in);
  EXPECT_EQ(n[LineCause::sign], 1);
  EXPECT_EQ(n[LineCause::gap], 2);
  EXPECT_EQ(n[LineCause::sharp], 12);
  int n_inflection = 0, n_concave = 0, n_wall = 0;
  // The end-wall pieces: bottom 3.4, right wall 0.8, left wall 1.5, and the top run: flat 1,
  // arcs of 60° with radii 0.8 and 0.6, and the low flat up to x = 3.4.
  const double kPi = 3.14159265358979323846;
  const double top = 1.0 + 1.4 * kPi / 3 + (3.4 - 1.0 - 1.4 * std::sin(kPi / 3));
  std::vector<double> wall_lengths;
  for (const auto& l : in.truth) {
    n_inflection += l.kind == LineKind::inflection;
    n_concave += l.kind == LineKind::concave;
    EXPECT_FALSE(l.closed);
    const bool along_y = std::abs(l.points.front().y() - l.points.back().y()) > 1.0;
    if (along_y) {
      EXPECT_NEAR(fl::polyline_length(l), 2.0, 1e-12);
    } else {
      ++n_wall;
      wall_lengths.push_back(fl::polyline_length(l));
    }
  }
  EXPECT_EQ(n_wall, 8);
  std::sort(wall_lengths.begin(), wall_lengths.end());
  const double expected[8] = {0.8, 0.8, 1.5, 1.5, 3.4, 3.4, top, top};
  for (int k = 0; k < 8 && k < int(wall_lengths.size()); ++k) EXPECT_NEAR(wall_lengths[k], expected[k], 2e-3) << k;
  EXPECT_EQ(n_inflection, 1);
  EXPECT_EQ(n_concave, 1);
  // The inflection line lies where both arcs meet: x = 1 + 0.8 sin 60°, z = 1.5 − 0.8(1 − cos 60°).
  for (const auto& l : in.truth) {
    if (l.cause != LineCause::sign) continue;
    EXPECT_NEAR(l.points[0].x(), 1.0 + 0.8 * std::sin(kPi / 3), 1e-12);
    EXPECT_NEAR(l.points[0].z(), 1.5 - 0.4, 1e-12);
  }
  // Revolved: four sharp rims, four gap circles, one orthogonal circle (ρ = 1.9, z = 1.3).
  const GeneratedMesh rv = fl::generate_part("revolved");
  n = count_causes(rv);
  EXPECT_EQ(n[LineCause::sharp], 4);
  EXPECT_EQ(n[LineCause::gap], 4);
  EXPECT_EQ(n[LineCause::orthogonal], 1);
  for (const auto& l : rv.truth) {
    if (l.cause != LineCause::orthogonal) continue;
    {
      EXPECT_NEAR(std::hypot(l.points[3].x(), l.points[3].y()), 1.9, 1e-12);
      EXPECT_NEAR(l.points[3].z(), 1.3, 1e-12);
      EXPECT_NEAR(fl::polyline_length(l), 2 * kPi * 1.9, 0.01);
    }
  }
  // The sample part has sharp edges and both convex and concave fillets.
  const GeneratedMesh sm = fl::generate_part("sample");
  std::set<fl::LineKind> kinds;
  for (const auto& l : sm.truth)
    if (!l.c0) kinds.insert(l.kind);
  EXPECT_TRUE(kinds.count(LineKind::convex) && kinds.count(LineKind::concave));
  EXPECT_GT(count_causes(sm)[LineCause::sharp], 0);
}

TEST(GenerateParts, ResolutionScalesSizeAndVolumeConverges) {
  for (const std::string name : {"rounded-box", "inflection", "revolved"}) {
    fl::PartParams lo, hi;
    lo.resolution = 6;
    hi.resolution = 24;
    const GeneratedMesh a = fl::generate_part(name, lo), b = fl::generate_part(name, hi);
    const double ratio = static_cast<double>(b.n_faces()) / static_cast<double>(a.n_faces());
    EXPECT_GT(ratio, 10.0) << name;  // ~16 = (24/6)²
    EXPECT_LT(ratio, 22.0) << name;
    EXPECT_NEAR(b.mean_edge_length * 24, a.mean_edge_length * 6, 0.3 * a.mean_edge_length * 6);
    const double ea = std::abs(fl::enclosed_volume(a.positions, a.triangles) - a.exact_volume);
    const double eb = std::abs(fl::enclosed_volume(b.positions, b.triangles) - b.exact_volume);
    EXPECT_LT(eb, ea / 8.0) << name;  // second order: ~1/16
  }
}

TEST(GenerateParts, DeterministicPerSeedAndIrregularDiffers) {
  fl::PartParams p;
  p.tess = fl::Tessellation::irregular;
  p.seed = 3;
  const GeneratedMesh a = fl::generate_part("revolved", p), b = fl::generate_part("revolved", p);
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.triangles, b.triangles);
  p.seed = 4;
  EXPECT_NE(fl::generate_part("revolved", p).positions, a.positions);
}

TEST(GenerateParts, FlippedPartHasConcaveTruth) {
  GeneratedMesh m = fl::generate_part("rounded-box");
  fl::flip_orientation(m);
  EXPECT_LT(fl::enclosed_volume(m.positions, m.triangles), 0.0);
  for (const auto& l : m.truth) EXPECT_EQ(l.kind, fl::LineKind::concave);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Truth faces (issue 14): every triangle names the exact CAD face it lies on.
// ---------------------------------------------------------------------------------------------

namespace {

double triangle_area(const GeneratedMesh& m, std::size_t f) {
  const Eigen::Vector3d a = vertex(m, m.triangles[3 * f]), b = vertex(m, m.triangles[3 * f + 1]),
                        c = vertex(m, m.triangles[3 * f + 2]);
  return 0.5 * (b - a).cross(c - a).norm();
}

// Area per truth face id.
std::map<int, double> face_areas(const GeneratedMesh& m) {
  std::map<int, double> out;
  for (std::size_t f = 0; f < m.n_faces(); ++f) out[m.face_truth[f]] += triangle_area(m, f);
  return out;
}

}  // namespace

// Aligned parts have mesh edges along every face boundary, so every vertex of every triangle
// lies on the surface of the face the triangle is labelled with.
TEST(GenerateParts, AlignedTrianglesLieOnTheirTruthFace) {
  for (const std::string name : {"cube", "rounded-box", "inflection", "revolved"}) {
    const GeneratedMesh m = fl::generate_part(name);
    ASSERT_EQ(m.face_truth.size(), m.n_faces()) << name;
    std::set<int> ids;
    for (const auto& f : m.faces) ids.insert(f.id);
    ASSERT_EQ(ids.size(), m.faces.size()) << name;
    double worst = 0;
    std::set<int> used;
    for (std::size_t f = 0; f < m.n_faces(); ++f) {
      const int id = m.face_truth[f];
      ASSERT_TRUE(ids.count(id)) << name;
      used.insert(id);
      const auto it = std::find_if(m.faces.begin(), m.faces.end(),
                                   [id](const fl::TruthFace& t) { return t.id == id; });
      for (int k = 0; k < 3; ++k)
        worst = std::max(worst, fl::primitive_distance(it->surface, vertex(m, m.triangles[3 * f + k])));
    }
    EXPECT_LT(worst, 1e-9) << name;
    EXPECT_EQ(used.size(), m.faces.size()) << name << ": a truth face has no triangle";
  }
}

TEST(GenerateParts, TruthFaceInventory) {
  const GeneratedMesh box = fl::generate_part("rounded-box");
  ASSERT_EQ(box.faces.size(), 26u);  // 6 planes, 12 edge cylinders, 8 corner spheres
  int fillets = 0;
  for (const auto& f : box.faces) {
    if (!f.fillet) continue;
    ++fillets;
    EXPECT_EQ(f.surface.type, fl::PrimitiveType::cylinder);
    EXPECT_DOUBLE_EQ(f.fillet_radius, 0.3);
    EXPECT_EQ(box.faces[f.between[0]].surface.type, fl::PrimitiveType::plane);
    EXPECT_EQ(box.faces[f.between[1]].surface.type, fl::PrimitiveType::plane);
  }
  EXPECT_EQ(fillets, 12);
  // The flat parts of the faces are exactly triangulated: 2(LxLy + LyLz + LzLx), L = 2a.
  double plane_area = 0;
  for (const auto& [id, area] : face_areas(box)) plane_area += id < 6 ? area : 0.0;
  EXPECT_NEAR(plane_area, 2 * (2.0 * 1.4 + 1.4 * 1.0 + 1.0 * 2.0), 1e-9);

  const GeneratedMesh rev = fl::generate_part("revolved");
  ASSERT_EQ(rev.faces.size(), 9u);
  const fl::PrimitiveType expected[9] = {
      fl::PrimitiveType::plane, fl::PrimitiveType::cylinder, fl::PrimitiveType::torus,
      fl::PrimitiveType::plane, fl::PrimitiveType::torus,    fl::PrimitiveType::cylinder,
      fl::PrimitiveType::torus, fl::PrimitiveType::plane,    fl::PrimitiveType::cylinder};
  for (int k = 0; k < 9; ++k) EXPECT_EQ(rev.faces[k].surface.type, expected[k]) << k;
  // The flange round (r 0.2, rim ↔ flange top) and the concave fillet (r 0.25, flange top ↔
  // body) are fillets; the 45° round ends in a sharp edge and is not.
  EXPECT_TRUE(rev.faces[2].fillet && rev.faces[4].fillet && !rev.faces[6].fillet);
  EXPECT_DOUBLE_EQ(rev.faces[2].fillet_radius, 0.2);
  EXPECT_EQ(rev.faces[2].between, (std::array<int, 2>{1, 3}));
  EXPECT_DOUBLE_EQ(rev.faces[4].fillet_radius, 0.25);
  EXPECT_EQ(rev.faces[4].between, (std::array<int, 2>{3, 5}));
  EXPECT_DOUBLE_EQ(rev.faces[8].surface.radius, 1.0);  // the bore
  // The bottom annulus between the bore (ρ 1) and the flange (ρ 2.6) is exactly flat.
  EXPECT_NEAR(face_areas(rev)[0], kPi * (2.6 * 2.6 - 1.0), 0.01 * kPi * (2.6 * 2.6 - 1.0));

  const GeneratedMesh inf = fl::generate_part("inflection");
  ASSERT_EQ(inf.faces.size(), 9u);
  EXPECT_EQ(inf.faces[3].surface.type, fl::PrimitiveType::cylinder);
  EXPECT_DOUBLE_EQ(inf.faces[3].surface.radius, 0.6);
  EXPECT_TRUE(inf.faces[3].fillet);
  EXPECT_EQ(inf.faces[4].surface.type, fl::PrimitiveType::cylinder);
  EXPECT_DOUBLE_EQ(inf.faces[4].surface.radius, 0.8);
  EXPECT_FALSE(inf.faces[4].fillet);
  // The end walls' area is the profile's area.
  const auto areas = face_areas(inf);
  EXPECT_GT(areas.at(7), 0.0);
  EXPECT_NEAR(areas.at(7), areas.at(8), 1e-9);
}

// Irregular parts: triangles straddling a C1 boundary go by their centroid, so face areas
// converge to the aligned ones (at resolution 32 the narrowest face, the flange rim 3 cells
// high at 16, is within 5 %).
TEST(GenerateParts, IrregularTruthFaceAreasMatchAligned) {
  for (const std::string name : {"rounded-box", "revolved"}) {
    fl::PartParams pp;
    pp.resolution = 32;
    const auto aligned = face_areas(fl::generate_part(name, pp));
    pp.tess = fl::Tessellation::irregular;
    const auto irregular = face_areas(fl::generate_part(name, pp));
    ASSERT_EQ(aligned.size(), irregular.size()) << name;
    for (const auto& [id, area] : aligned) EXPECT_NEAR(irregular.at(id), area, 0.05 * area + 0.01) << name << " " << id;
  }
}

TEST(GenerateParts, TruthFacesRoundTripThroughTheTruthFile) {
  const GeneratedMesh m = fl::generate_part("revolved");
  const fl::TruthFile t = fl::parse_lines_json(fl::truth_json_string(fl::truth_file(m, "t")), "mem");
  ASSERT_EQ(t.face_region, m.face_truth);
  ASSERT_EQ(t.faces.size(), m.faces.size());
  for (std::size_t k = 0; k < t.faces.size(); ++k) {
    EXPECT_EQ(t.faces[k].surface.type, m.faces[k].surface.type);
    EXPECT_DOUBLE_EQ(t.faces[k].surface.radius, m.faces[k].surface.radius);
    EXPECT_DOUBLE_EQ(t.faces[k].surface.minor_radius, m.faces[k].surface.minor_radius);
    EXPECT_EQ(t.faces[k].fillet, m.faces[k].fillet);
    EXPECT_EQ(t.faces[k].between, m.faces[k].between);
  }
  // A region id that names no surface is rejected with the file name.
  std::string bad = fl::truth_json_string(fl::truth_file(fl::generate_part("cube"), "t"));
  const auto pos = bad.find("\"region\": [");
  ASSERT_NE(pos, std::string::npos);
  bad.replace(pos, 11, "\"region\": [99,");
  EXPECT_THROW(fl::parse_lines_json(bad, "mem"), fl::InvalidInput);
}
