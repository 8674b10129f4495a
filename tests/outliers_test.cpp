// find_outliers() (outliers.h) on generated parts with impulsive noise of known vertices, and
// the whole pipeline's answer to it: no extra line.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <set>

#include "featurelines/evaluate.h"
#include "featurelines/generate.h"
#include "featurelines/outliers.h"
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
      bool moved_neighbour = false;  // a neighbour that is an outlier too moves the centroid
      for (std::uint32_t u : cm.neighbours_of(v)) moved_neighbour = moved_neighbour || truth.count(u);
      if (const auto n = flat_normal(cm, v); n && !moved_neighbour) {
        EXPECT_LT(std::abs((p - c).dot(*n)), 0.05 * clean.mean_edge_length) << name << " vertex " << v;
      }
    }
    EXPECT_GE(double(found), 0.9 * double(truth.size())) << name;
    // Few false alarms: a neighbour of an outlier may fold too.
    EXPECT_LE(r.vertices.size() - found, truth.size() / 2 + 2) << name;
  }
}

TEST(Outliers, ImpulsiveNoiseAddsNoLineLongerThan4MeanEdges) {
  // The target: a clean part with 1 % of its vertices displaced by 3 ē. Not yet met on
  // the revolved and inflection parts: outliers on their sharp rims leave spurs of 5-12 ē
  // (docs/method.md, "Impulsive noise").
  for (const std::string name : {"cube", "rounded-box"})
    for (Tessellation tess : {Tessellation::aligned, Tessellation::irregular}) {
      GeneratedMesh g = part(name, tess, 2);
      add_outliers(g, 0.01, 3.0, 5);
      const TriMesh m = build_mesh(g.positions, g.triangles);
      const ExtractResult r = extract(m);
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

}  // namespace
}  // namespace fl
