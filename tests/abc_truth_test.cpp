// ABC feature files → truth (abc_truth.h): hand-made YAML on analytic meshes (a cube's twelve
// edges, a capped cylinder's two rims and its seam, a plane meeting a cylinder tangentially),
// and the 22 ABC models of ../shared/data/abc when present.
#include "featurelines/abc_truth.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>
#include <utility>

#include "featurelines/errors.h"
#include "featurelines/evaluate.h"
#include "featurelines/pipeline.h"
#include "featurelines/generate.h"
#include "featurelines/mesh.h"
#include "test_util.h"

namespace fl {
namespace {

namespace fs = std::filesystem;

struct Model {
  std::vector<double> positions;
  std::vector<std::uint32_t> triangles;
  std::vector<double> normals;  // per corner
  std::vector<std::vector<std::uint32_t>> face_sets;  // per surface
  std::vector<std::string> surfaces;  // each surface's keys ("type: Plane"), face_indices added
  std::string curves_yaml;
  double ebar() const { return build_mesh(positions, triangles).mean_edge_length; }
  std::string yaml() const {
    std::ostringstream s;
    s << "curves:\n" << curves_yaml << "surfaces:\n";
    for (std::size_t k = 0; k < surfaces.size(); ++k) {
      s << "- {" << surfaces[k] << ", face_indices: [";
      for (std::size_t i = 0; i < face_sets[k].size(); ++i) s << (i ? ", " : "") << face_sets[k][i];
      s << "]}\n";
    }
    return s.str();
  }
};

std::string curve(const char* type, const std::vector<std::uint32_t>& v, bool sharp = true) {
  std::ostringstream s;
  s << "- type: " << type << "\n  sharp: " << (sharp ? "true" : "false") << "\n  vert_indices: [";
  for (std::size_t i = 0; i < v.size(); ++i) s << (i ? ", " : "") << v[i];
  s << "]\n";
  return s.str();
}

// The generated cube (side 2, 8 segments per edge): six planes, twelve edge curves.
Model cube() {
  const GeneratedMesh g = generate_cube(2.0, 8);
  Model m;
  m.positions = g.positions, m.triangles = g.triangles;
  m.face_sets.resize(6);
  const std::size_t nf = g.n_faces();
  for (std::size_t f = 0; f < nf; ++f) {
    const Eigen::Vector3d a = test::at(g.positions, g.triangles[3 * f]), b = test::at(g.positions, g.triangles[3 * f + 1]),
                          c = test::at(g.positions, g.triangles[3 * f + 2]);
    const Eigen::Vector3d n = (b - a).cross(c - a).normalized();
    int axis = 0;
    n.cwiseAbs().maxCoeff(&axis);
    m.face_sets[std::size_t(2 * axis + (n[axis] > 0))].push_back(std::uint32_t(f));
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d exact = Eigen::Vector3d::Zero();
      exact[axis] = n[axis] > 0 ? 1 : -1;
      m.normals.insert(m.normals.end(), {exact.x(), exact.y(), exact.z()});
    }
  }
  m.surfaces.assign(6, "type: Plane");
  // Edges: vertices with two coordinates at ±1, grouped by which two and their signs, ordered
  // along the third.
  for (int free = 0; free < 3; ++free)
    for (int sa : {-1, 1})
      for (int sb : {-1, 1}) {
        const int a = (free + 1) % 3, b = (free + 2) % 3;
        std::vector<std::pair<double, std::uint32_t>> on;
        for (std::uint32_t v = 0; v < g.n_vertices(); ++v) {
          const Eigen::Vector3d p = test::at(g.positions, v);
          if (std::abs(p[a] - sa) < 1e-12 && std::abs(p[b] - sb) < 1e-12) on.emplace_back(p[free], v);
        }
        std::sort(on.begin(), on.end());
        std::vector<std::uint32_t> ids;
        for (auto& [t, v] : on) ids.push_back(v);
        m.curves_yaml += curve("Line", ids);
      }
  return m;
}

// A cylinder of radius 1 around z, z in [0, 2], n segments around and rows along, with its two
// caps: surfaces 0 = cylinder, 1 = bottom, 2 = top. Curves: the two rims (closed, first vertex
// repeated, as ABC writes them) and the seam at angle 0.
Model capped_cylinder(int n, int rows) {
  Model m;
  const double pi = std::numbers::pi;
  auto add = [&](double x, double y, double z) {
    m.positions.insert(m.positions.end(), {x, y, z});
    return std::uint32_t(m.positions.size() / 3 - 1);
  };
  std::vector<std::vector<std::uint32_t>> ring(rows + 1);
  for (int j = 0; j <= rows; ++j)
    for (int i = 0; i < n; ++i) ring[j].push_back(add(std::cos(2 * pi * i / n), std::sin(2 * pi * i / n), 2.0 * j / rows));
  const std::uint32_t bottom = add(0, 0, 0), top = add(0, 0, 2);
  m.face_sets.resize(3);
  auto tri = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, int surface) {
    m.face_sets[std::size_t(surface)].push_back(std::uint32_t(m.triangles.size() / 3));
    m.triangles.insert(m.triangles.end(), {a, b, c});
    for (std::uint32_t v : {a, b, c}) {
      const Eigen::Vector3d p = test::at(m.positions, v);
      const Eigen::Vector3d nrm = surface == 0 ? Eigen::Vector3d(p.x(), p.y(), 0) : Eigen::Vector3d(0, 0, surface == 1 ? -1 : 1);
      m.normals.insert(m.normals.end(), {nrm.x(), nrm.y(), nrm.z()});
    }
  };
  for (int i = 0; i < n; ++i) {
    const int k = (i + 1) % n;
    for (int j = 0; j < rows; ++j) {
      tri(ring[j][i], ring[j][k], ring[j + 1][k], 0);
      tri(ring[j][i], ring[j + 1][k], ring[j + 1][i], 0);
    }
    tri(bottom, ring[0][k], ring[0][i], 1);
    tri(top, ring[rows][i], ring[rows][k], 2);
  }
  m.surfaces = {"type: Cylinder, location: [0, 0, 0], z_axis: [0, 0, 1], radius: 1.0", "type: Plane", "type: Plane"};
  for (int j : {0, rows}) {
    std::vector<std::uint32_t> rim(ring[j]);
    rim.push_back(rim.front());
    m.curves_yaml += curve("Circle", rim);
  }
  std::vector<std::uint32_t> seam;
  for (int j = 0; j <= rows; ++j) seam.push_back(ring[j][0]);
  m.curves_yaml += curve("Line", seam, false);
  return m;
}

// A plane strip z = 0, x in [-2, 0], continued tangentially at x = 0 by a quarter cylinder of
// radius 1 around the axis y at (0, ·, -side) (side = 1: bends down, convex; -1: bends up,
// concave), n strips along y. Surfaces 0 = plane, 1 = cylinder; one curve: x = 0. The arc
// has \p cols_arc facets across; with \p wall, a plane x = 1 (surface 2) continues it for two
// more units (4 facets).
Model plane_and_cylinder(double side, int n, int cols_arc = 12, bool wall = false) {
  Model m;
  const double pi = std::numbers::pi;
  const int cols_plane = 8, cols_wall = wall ? 4 : 0;
  std::vector<std::vector<std::uint32_t>> col;
  for (int c = 0; c <= cols_plane + cols_arc + cols_wall; ++c) {
    col.emplace_back();
    for (int j = 0; j <= n; ++j) {
      double x, z;
      if (c <= cols_plane) {
        x = -2.0 + 2.0 * c / cols_plane, z = 0;
      } else if (c > cols_plane + cols_arc) {
        x = 1.0, z = side * (-1.0 - 2.0 * (c - cols_plane - cols_arc) / cols_wall);
      } else {
        const double t = 0.5 * pi * (c - cols_plane) / cols_arc;
        x = std::sin(t), z = side * (std::cos(t) - 1);
      }
      m.positions.insert(m.positions.end(), {x, 2.0 * j / n, z});
      col.back().push_back(std::uint32_t(m.positions.size() / 3 - 1));
    }
  }
  m.face_sets.resize(2);
  // Outward: +z on the plane, continued on the cylinder: away from its axis (0, y, -side) when
  // it bends down, towards it when it bends up.
  auto exact_normal = [&](const Eigen::Vector3d& p, int surface) -> Eigen::Vector3d {
    if (surface == 0) return Eigen::Vector3d::UnitZ();
    if (surface == 2) return Eigen::Vector3d(side, 0, 0);
    return (side * (p - Eigen::Vector3d(0, p.y(), -side))).normalized();
  };
  auto tri = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, int surface) {
    const Eigen::Vector3d pa = test::at(m.positions, a), pb = test::at(m.positions, b), pc = test::at(m.positions, c);
    if ((pb - pa).cross(pc - pa).dot(exact_normal((pa + pb + pc) / 3.0, surface)) < 0) std::swap(b, c);
    m.face_sets[std::size_t(surface)].push_back(std::uint32_t(m.triangles.size() / 3));
    m.triangles.insert(m.triangles.end(), {a, b, c});
    for (std::uint32_t v : {a, b, c}) {
      const Eigen::Vector3d nrm = exact_normal(test::at(m.positions, v), surface);
      m.normals.insert(m.normals.end(), {nrm.x(), nrm.y(), nrm.z()});
    }
  };
  m.face_sets.resize(3);
  for (int c = 0; c < cols_plane + cols_arc + cols_wall; ++c)
    for (int j = 0; j < n; ++j) {
      const int surface = c < cols_plane ? 0 : c < cols_plane + cols_arc ? 1 : 2;
      tri(col[c][j], col[c + 1][j], col[c + 1][j + 1], surface);
      tri(col[c][j], col[c + 1][j + 1], col[c][j + 1], surface);
    }
  m.surfaces = {"type: Plane", "type: Cylinder, location: [0, 0, " + std::to_string(-side) + "], z_axis: [0, 1, 0], radius: 1.0"};
  if (wall) m.surfaces.push_back("type: Plane");
  else m.face_sets.pop_back();
  m.curves_yaml = curve("Line", col[cols_plane]);
  return m;
}

AbcTruthResult judge(const Model& m) {
  return abc_truth(m.positions, m.triangles, m.normals, m.yaml(), "test.yml", m.ebar());
}

TEST(AbcTruth, CubeEdgesAreTwelveSharpConvexLines) {
  const Model m = cube();
  const AbcTruthResult r = judge(m);
  EXPECT_EQ(r.n_yaml_curves, 12u);
  ASSERT_EQ(r.curves.size(), 12u);
  EXPECT_EQ(r.n_sharp, 12u);
  for (const AbcCurve& c : r.curves) {
    EXPECT_TRUE(c.line.c0);
    EXPECT_FALSE(c.optional);
    EXPECT_EQ(c.line.cause, LineCause::sharp);
    EXPECT_EQ(c.line.kind, LineKind::convex);
    EXPECT_NEAR(c.angle_deg, 90.0, 1e-9);
    EXPECT_NEAR(polyline_length(c.line), 2.0, 1e-12);
  }
  // Inside out, every edge is concave.
  Model flipped = m;
  for (std::size_t f = 0; f < flipped.triangles.size() / 3; ++f) std::swap(flipped.triangles[3 * f + 1], flipped.triangles[3 * f + 2]);
  for (double& x : flipped.normals) x = -x;
  for (const AbcCurve& c : judge(flipped).curves) EXPECT_EQ(c.line.kind, LineKind::concave);
}

TEST(AbcTruth, CylinderRimsAreClosedSharpCirclesAndTheSeamIsDropped) {
  const AbcTruthResult r = judge(capped_cylinder(32, 6));
  EXPECT_EQ(r.n_yaml_curves, 3u);
  EXPECT_EQ(r.n_seams, 1u);
  ASSERT_EQ(r.curves.size(), 2u);
  for (const AbcCurve& c : r.curves) {
    EXPECT_TRUE(c.line.c0);
    EXPECT_TRUE(c.line.closed);
    EXPECT_EQ(c.line.points.size(), 32u);  // the repeated first vertex removed
    EXPECT_EQ(c.line.kind, LineKind::convex);
    EXPECT_NEAR(c.angle_deg, 90.0, 1e-9);
    EXPECT_NEAR(polyline_length(c.line), 64 * std::sin(std::numbers::pi / 32), 1e-12);
  }
}

TEST(AbcTruth, TangentPlaneCylinderBoundaryIsACurvatureGap) {
  for (const double side : {1.0, -1.0}) {
    const AbcTruthResult r = judge(plane_and_cylinder(side, 10));
    ASSERT_EQ(r.curves.size(), 1u) << side;
    const AbcCurve& c = r.curves[0];
    EXPECT_FALSE(c.optional) << c.reason;
    EXPECT_FALSE(c.line.c0);
    EXPECT_NEAR(c.angle_deg, 0.0, 1e-6);
    EXPECT_EQ(c.line.cause, LineCause::gap);
    EXPECT_EQ(c.line.kind, side > 0 ? LineKind::convex : LineKind::concave) << side;
    EXPECT_EQ(r.n_c1, 1u);
  }
}

TEST(AbcTruth, FilletOneFacetAcrossIsOptionalAndTwoFacetsAreRequired) {
  // A quarter-cylinder fillet between the plane and a wall: in one facet across, the mesh is a
  // 45°/45° chamfer there (no vertex inside the fillet) and the boundary is optional; in two
  // facets the middle row carries the fillet and the boundary is a required C1 gap.
  for (const double side : {1.0, -1.0}) {
    const AbcTruthResult one = judge(plane_and_cylinder(side, 10, 1, true));
    ASSERT_EQ(one.curves.size(), 1u);
    EXPECT_TRUE(one.curves[0].optional) << side;
    EXPECT_EQ(one.curves[0].reason, "blend one facet across");
    EXPECT_EQ(one.n_c1, 0u);
    const AbcTruthResult two = judge(plane_and_cylinder(side, 10, 2, true));
    ASSERT_EQ(two.curves.size(), 1u);
    EXPECT_FALSE(two.curves[0].optional) << two.curves[0].reason;
    EXPECT_EQ(two.curves[0].line.cause, LineCause::gap);
    // The old rule keeps the one-facet boundary required.
    AbcTruthParams old_rule;
    old_rule.one_facet_blends_optional = false;
    const Model m = plane_and_cylinder(side, 10, 1, true);
    const AbcTruthResult kept = abc_truth(m.positions, m.triangles, m.normals, m.yaml(), "test.yml", m.ebar(), old_rule);
    ASSERT_EQ(kept.curves.size(), 1u);
    EXPECT_FALSE(kept.curves[0].optional);
    EXPECT_EQ(kept.n_c1, 1u);
  }
}

TEST(AbcTruth, FaintCreaseIsOptionalAndBadFilesAreRejected) {
  // Lower the sharp angle above 90°: the cube's edges become "faint creases" (optional).
  const Model m = cube();
  AbcTruthParams p;
  p.sharp_angle_deg = 120.0;
  const AbcTruthResult r = abc_truth(m.positions, m.triangles, m.normals, m.yaml(), "t.yml", m.ebar(), p);
  EXPECT_EQ(r.n_optional, 12u);
  EXPECT_EQ(r.n_sharp, 0u);
  EXPECT_THROW(abc_truth(m.positions, m.triangles, m.normals, "curves: [", "t.yml", 1.0), InvalidInput);
  EXPECT_THROW(abc_truth(m.positions, m.triangles, m.normals, "a: 1\n", "t.yml", 1.0), InvalidInput);
  // A curve whose indices leave the mesh is unusable, not a crash.
  const std::string out_of_range = "curves:\n" + curve("Line", {0, 99999}) + "surfaces:\n- {type: Plane, face_indices: [0]}\n";
  EXPECT_EQ(abc_truth(m.positions, m.triangles, m.normals, out_of_range, "t.yml", 1.0).n_unusable, 1u);
}

TEST(AbcTruth, ObjCornerNormalsFollowTheFanSplit) {
  const std::string obj = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 2\nf 1//1 2//2 3//1 4//-1\n";
  const std::vector<double> n = obj_corner_normals(obj, "q.obj");
  // Triangles (1 2 3) and (1 3 4): corners' normals 1 2 1 and 1 1 2 (-1 = the last, vn 2).
  EXPECT_EQ(n, (std::vector<double>{0, 0, 1, 0, 0, 2, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 2}));
  EXPECT_TRUE(obj_corner_normals("v 0 0 0\nf 1 1 1\n", "x.obj").empty());
  EXPECT_THROW(obj_corner_normals("vn 0 0 1\nf 1//7 1//1 1//1\n", "x.obj"), InvalidInput);
}

TEST(AbcTruth, SharedAbcModelsGiveRequiredCurvesOnEveryModel) {
  const fs::path dir = fs::path(FL_SHARED_DATA_DIR) / "abc";
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " not found: ABC model test skipped";
  std::size_t models = 0, required = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    const std::size_t at = name.rfind("_trimesh_");
    if (at == std::string::npos) continue;
    const fs::path yml = dir / (name.substr(0, at) + "_features_" + name.substr(at + 9, name.size() - at - 13) + ".yml");
    const AbcModel m = load_abc_model(e.path(), yml);
    ++models;
    required += m.truth.n_sharp + m.truth.n_c1;
    // Every curve is accounted for: kept, a seam, or unusable (few of those).
    EXPECT_EQ(m.truth.curves.size() + m.truth.n_seams + m.truth.n_unusable, m.truth.n_yaml_curves) << name;
    EXPECT_LE(m.truth.n_unusable, m.truth.n_yaml_curves / 10) << name;
    // 00000691 is a plain torus: its two curves are seams, nothing is a feature.
    if (name.starts_with("00000691")) {
      EXPECT_EQ(m.truth.n_seams, 2u);
      EXPECT_TRUE(m.truth.curves.empty());
    }
  }
  EXPECT_EQ(models, 22u);
  EXPECT_GT(required, 1000u);
}

TEST(AbcTruth, ChamfersDraftsAndCreaseRimsAreC0LinesOnAbcModels) {
  // Issue 12's losses: 00000008 (crease points dropped by the consistency filter, 0.85 before;
  // default parameters), 00001318 and 00007827 (45° chamfers, 0.52 and 0.33), 00003817 (a 31°
  // draft, 0.61): with shallow creases at 15° (off by default, docs/accuracy.md).
  const fs::path dir = fs::path(FL_SHARED_DATA_DIR) / "abc";
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " not found: ABC model test skipped";
  const std::pair<const char*, const char*> models[] = {{"00000008_9b3d6a97e8de4aa193b81000", "000"},
                                                        {"00001318_6a5a7dbad03b4a57b33f2c0d", "001"},
                                                        {"00003817_3ddfbb9694b443d78397f858", "007"},
                                                        {"00007827_bc93fa5ffecd48ffabb1159b", "000"}};
  for (const auto& [id, variant] : models) {
    const std::string obj = std::string(id) + "_trimesh_" + variant + ".obj";
    const AbcModel m = load_abc_model(dir / obj, dir / (std::string(id) + "_features_" + variant + ".yml"));
    std::vector<FeatureLine> sharp, c0;
    for (const AbcCurve& c : m.truth.curves)
      if (!c.optional && c.line.c0) sharp.push_back(c.line);
    ExtractParams p;
    if (std::string(id) != "00000008_9b3d6a97e8de4aa193b81000") p.shallow_creases.min_angle_deg = 15.0;
    for (const FeatureLine& l : extract(m.mesh, p).tracing.lines)
      if (l.c0) c0.push_back(l);
    ASSERT_FALSE(sharp.empty()) << obj;
    EXPECT_GE(evaluate_lines(sharp, c0, m.mesh.mean_edge_length).recall, 0.99) << obj;
  }
}

}  // namespace
}  // namespace fl
