// find_outliers() (outliers.h) on generated parts with impulsive noise of known vertices, and
// the whole pipeline's answer to it: no extra line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>

#include "featurelines/evaluate.h"
#include "featurelines/generate.h"
#include "featurelines/io.h"
#include "featurelines/outliers.h"
#include "featurelines/parameters.h"
#include "featurelines/pipeline.h"

namespace fl {
namespace {

GeneratedMesh part(const std::string& name, Tessellation tess, std::uint64_t seed = 1) {
  PartParams pp;
  pp.tess = tess;
  pp.seed = seed;
  return generate_part(name, pp);
}

// The vertices add_outliers() moved: those whose position changed.
std::set<std::uint32_t> moved(const GeneratedMesh& before, const GeneratedMesh& after) {
  std::set<std::uint32_t> out;
  for (std::size_t v = 0; v < before.n_vertices(); ++v)
    for (int k = 0; k < 3; ++k)
      if (before.positions[3 * v + k] != after.positions[3 * v + k]) out.insert(std::uint32_t(v));
  return out;
}

// The normal of the plane v's faces lie in on the clean mesh, if they are coplanar (to 1°).
std::optional<Eigen::Vector3d> flat_normal(const TriMesh& m, std::uint32_t v) {
  std::optional<Eigen::Vector3d> first;
  for (std::uint32_t f : m.faces_of(v)) {
    const Eigen::Vector3d a = m.position(m.corner(f, 0));
    const Eigen::Vector3d n =
        (m.position(m.corner(f, 1)) - a).cross(m.position(m.corner(f, 2)) - a).normalized();
    if (!first) {
      first = n;
    } else if (first->dot(n) < std::cos(1.0 * 3.14159265358979 / 180.0)) {
      return std::nullopt;
    }
  }
  return first;
}

TEST(Outliers, CleanAndNoisyPartsHaveNone) {
  for (const std::string name : {"cube", "rounded-box", "inflection", "revolved"})
    for (Tessellation tess : {Tessellation::aligned, Tessellation::irregular}) {
      const GeneratedMesh g = part(name, tess);
      EXPECT_TRUE(find_outliers(build_mesh(g.positions, g.triangles)).vertices.empty()) << name;
    }
  // Noise of up to 0.3 ē is noise: only the few vertices whose own noise folds a face over are
  // taken (and moved to their neighbours' centroid, a smoothing the noisy path does anyway).
  for (const std::string name : {"cube", "rounded-box"}) {
    GeneratedMesh g = part(name, Tessellation::irregular);
    add_noise(g, 0.3, 4);
    const TriMesh m = build_mesh(g.positions, g.triangles);
    EXPECT_LE(find_outliers(m).vertices.size(), m.n_vertices() / 100) << name;
  }
}

TEST(Outliers, FindsDisplacedVerticesAndPutsThemBack) {
  for (const std::string name : {"cube", "rounded-box", "revolved"}) {
    const GeneratedMesh clean = part(name, Tessellation::irregular);
    GeneratedMesh g = clean;
    add_outliers(g, 0.01, 3.0, 11);
    const std::set<std::uint32_t> truth = moved(clean, g);
    ASSERT_EQ(truth.size(), std::size_t(std::llround(0.01 * double(g.n_vertices()))));
    const OutlierResult r = find_outliers(build_mesh(g.positions, g.triangles));
    const TriMesh cm = build_mesh(clean.positions, clean.triangles);
    std::size_t found = 0;
    for (std::size_t i = 0; i < r.vertices.size(); ++i) {
      const std::uint32_t v = r.vertices[i];
      if (!truth.count(v)) continue;
      ++found;
      // Back near where it was: among its neighbours (the centroid of an irregular ring may
      // lie up to about an edge from the vertex) and, where the clean surface is flat around
      // it, on that plane.
      const Eigen::Vector3d p(&r.repaired[3 * i]), c(&clean.positions[3 * v]);
      EXPECT_LT((p - c).norm(), 1.5 * clean.mean_edge_length) << name << " vertex " << v;
      // (An outlier beside it is left out of its centroid, also when a later pass found it.)
      if (const auto n = flat_normal(cm, v)) {
        EXPECT_LT(std::abs((p - c).dot(*n)), 0.05 * clean.mean_edge_length) << name << " vertex " << v;
      }
    }
    EXPECT_GE(double(found), 0.9 * double(truth.size())) << name;
    // Few false alarms: a neighbour of an outlier may fold too.
    EXPECT_LE(r.vertices.size() - found, truth.size() / 2 + 2) << name;
  }
}

// A generated part with 1 % of its vertices displaced by 3 ē, as `generate PART --tess T --seed S
// --outliers 0.01 --outlier-distance 3` makes it.
GeneratedMesh with_outliers(const std::string& name, Tessellation tess, std::uint64_t seed, GeneratedMesh* clean = nullptr) {
  GeneratedMesh g = part(name, tess, seed);
  if (clean) *clean = g;
  add_outliers(g, 0.01, 3.0, seed ^ 0x632be59bd9b4e019ull);
  return g;
}

TEST(Outliers, ImpulsiveNoiseAddsNoLineLongerThan4MeanEdges) {
  // The target, run with no flags (mode auto). Seed 2 of the inflection part (aligned
  // and irregular) had a spur of 13 ē before pairs of outliers side by side were found
  // (`bench outliers` runs the sweep over seeds).
  for (const std::string name : {"cube", "rounded-box", "inflection", "revolved"})
    for (Tessellation tess : {Tessellation::aligned, Tessellation::irregular}) {
      const GeneratedMesh g = with_outliers(name, tess, 2);
      const TriMesh m = build_mesh(g.positions, g.triangles);
      const ExtractResult r = extract(m, resolve_params("auto", m, {}));
      EXPECT_GT(r.n_outliers, 0u);
      for (const FeatureLine& l : r.tracing.lines) {
        const EvaluationResult e = evaluate_lines(g.truth, {l}, g.mean_edge_length);
        const double unmatched = (1.0 - e.precision) * e.extracted_length / g.mean_edge_length;
        EXPECT_LE(unmatched, 4.0) << name << " " << to_string(tess) << " line " << l.id;
      }
      const EvaluationResult all = evaluate_lines(g.truth, r.tracing.lines, g.mean_edge_length);
      EXPECT_GE(all.recall, 0.95) << name;
    }
}

TEST(Outliers, OutliersSideBySideThatBothFoldAreFound) {
  // Two (or three) neighbouring outliers each keep the faces they share folded while the other
  // stays out of place, and stretch each other's rings: in these runs every pass used to miss
  // them (a pair on inflection seed 2 and on revolved seed 3, a triple on inflection seed 8).
  struct Case {
    const char* name;
    Tessellation tess;
    std::uint64_t seed;
  };
  for (const Case& c : {Case{"inflection", Tessellation::aligned, 2}, Case{"inflection", Tessellation::irregular, 2},
                        Case{"revolved", Tessellation::irregular, 3}, Case{"inflection", Tessellation::aligned, 8}}) {
    GeneratedMesh clean;
    const GeneratedMesh g = with_outliers(c.name, c.tess, c.seed, &clean);
    const std::set<std::uint32_t> truth = moved(clean, g);
    const TriMesh m = build_mesh(g.positions, g.triangles);
    std::size_t pairs = 0;
    for (std::uint32_t v : truth)
      for (std::uint32_t u : m.neighbours_of(v)) pairs += u > v && truth.count(u);
    ASSERT_GE(pairs, 1u) << c.name << " seed " << c.seed;  // the case this guards
    const OutlierResult r = find_outliers(m);
    EXPECT_EQ(std::set<std::uint32_t>(r.vertices.begin(), r.vertices.end()), truth) << c.name << " seed " << c.seed;
  }
}

TEST(Outliers, OutliersSideBySideAreFoundOnTheSecondPass) {
  // Two neighbouring outliers corrupt each other's neighbour planes and centroid: on this cube
  // (aligned, seed 3; outliers seed 6) the first pass finds 59 of the 61, each missed one beside
  // a found one; once that is repaired, the next pass sees the other.
  GeneratedMesh clean = part("cube", Tessellation::aligned, 3);
  GeneratedMesh g = clean;
  add_outliers(g, 0.01, 3.0, 6);
  const std::set<std::uint32_t> truth = moved(clean, g);
  const TriMesh m = build_mesh(g.positions, g.triangles);
  std::size_t pairs = 0;
  for (std::uint32_t v : truth)
    for (std::uint32_t u : m.neighbours_of(v)) pairs += u > v && truth.count(u);
  ASSERT_GE(pairs, 1u);  // the case this guards
  const OutlierResult r = find_outliers(m);
  const std::set<std::uint32_t> found(r.vertices.begin(), r.vertices.end());
  EXPECT_EQ(found, truth);
  // Every repaired vertex is back within an edge of where it was.
  for (std::size_t i = 0; i < r.vertices.size(); ++i) {
    const Eigen::Vector3d p(&r.repaired[3 * i]), c(&clean.positions[3 * std::size_t(r.vertices[i])]);
    EXPECT_LT((p - c).norm(), clean.mean_edge_length) << r.vertices[i];
  }
}

TEST(Outliers, ARimOutlierGoesBackOnTheRim) {
  // An outlier on a sharp edge: its neighbours' centroid lies inside the solid (the dent then
  // branches the crease into a spur); the midpoint of its two neighbours along the edge lies on
  // both faces' planes and is chosen.
  const GeneratedMesh clean = generate_cube(2.0, 8);
  const TriMesh cm = build_mesh(clean.positions, clean.triangles);
  std::uint32_t v = 0;  // a vertex in the middle of the edge y = z = 1
  double best = 1e300;
  for (std::size_t w = 0; w < cm.n_vertices(); ++w) {
    const Eigen::Vector3d p = cm.position(w);
    const double d = std::abs(p.x()) + std::abs(p.y() - 1.0) + std::abs(p.z() - 1.0);
    if (d < best) best = d, v = std::uint32_t(w);
  }
  ASSERT_LT(best, 0.2);
  GeneratedMesh g = clean;
  g.positions[3 * v + 1] += 0.6, g.positions[3 * v + 2] += 0.9;  // 4 ē outwards and off both faces
  const OutlierResult r = find_outliers(build_mesh(g.positions, g.triangles));
  ASSERT_EQ(r.vertices, std::vector<std::uint32_t>{v});
  const Eigen::Vector3d p(&r.repaired[0]), c = cm.position(v);
  EXPECT_LT((p - c).norm(), 1e-9);
}

TEST(Outliers, CadMeshesOfSharedDataKeepTheirVertices) {
  // Clean CAD tessellations whose sliver fans break the neighbours'-planes assumption (a
  // neighbour's other faces leave the surface v is on): the hex nut's bottom corners and chamfer
  // arcs (62 of its 516 vertices were taken, and its lines broke), crank.off's folded fans (232).
  // Displaced vertices on them are still found.
  const std::filesystem::path data = FL_SHARED_DATA_DIR;
  if (!std::filesystem::is_directory(data)) GTEST_SKIP() << "../shared/data not found: CAD outlier test skipped";
  for (const std::string file : {"abc6_hexnut.stl", "fandisk.obj", "crank.off"}) {
    const MeshData d = read_mesh(data / file);
    const TriMesh m = build_mesh(d.positions, d.triangles);
    const OutlierResult r = find_outliers(m);
    if (file == "crank.off") {
      EXPECT_LE(r.vertices.size(), m.n_vertices() / 1000) << file;  // 12 duplicated faces, 284 slivers
    } else {
      EXPECT_TRUE(r.vertices.empty()) << file << ": " << r.vertices.size();
    }
    GeneratedMesh g;
    g.positions = m.positions;
    for (std::size_t f = 0; f < m.n_faces(); ++f)
      for (int k = 0; k < 3; ++k) g.triangles.push_back(m.corner(f, k));
    g.mean_edge_length = m.mean_edge_length;
    GeneratedMesh h = g;
    add_outliers(h, 0.01, 3.0, 1);
    const std::set<std::uint32_t> truth = moved(g, h);
    const OutlierResult rh = find_outliers(build_mesh(h.positions, h.triangles));
    std::size_t found = 0;
    for (std::uint32_t v : rh.vertices) found += truth.count(v);
    EXPECT_GE(double(found), 0.85 * double(truth.size())) << file;
    EXPECT_LE(rh.vertices.size() - found, r.vertices.size() + truth.size() / 50 + 1) << file;
  }
}

}  // namespace
}  // namespace fl
