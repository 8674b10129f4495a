#include "featurelines/detection.h"
#include "featurelines/detection_conditions.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include "featurelines/errors.h"
#include "featurelines/evaluate.h"
#include "featurelines/parameters.h"
#include "featurelines/pipeline.h"
#include "test_util.h"

namespace fl {
namespace {

// Distance from p to the nearest truth curve (polyline).
double distance_to_truth(const std::vector<FeatureLine>& truth, const Eigen::Vector3d& p) {
  double best = 1e300;
  for (const FeatureLine& c : truth)
    for (std::size_t i = 0; i + 1 < c.points.size(); ++i) {
      const Eigen::Vector3d a = c.points[i], b = c.points[i + 1];
      const double t = std::clamp((p - a).dot(b - a) / std::max((b - a).squaredNorm(), 1e-300), 0.0, 1.0);
      best = std::min(best, (a + t * (b - a) - p).norm());
    }
  return best;
}

TEST(Detection, SmoothShapesHaveNoFeaturePoints) {
  for (const GeneratedMesh& g : {generate_sphere(1.0, 4), generate_torus(), generate_plane(10, 2.0)}) {
    const ExtractResult r = extract(test::mesh_of(g));
    std::size_t interior_points = 0;
    const TriMesh m = test::mesh_of(g);
    for (std::size_t v = 0; v < m.n_vertices(); ++v)
      interior_points += r.detection.feature[v] && !m.is_boundary[v];
    EXPECT_EQ(interior_points, 0u) << g.name;
  }
}

TEST(Detection, CubePointsAreExactlyTheEdgesWithTheirConvexity) {
  for (bool inside_out : {false, true}) {
    GeneratedMesh g = generate_cube(2.0, 8);
    if (inside_out) flip_orientation(g);
    const TriMesh m = test::mesh_of(g);
    const ExtractResult r = extract(m);
    for (std::size_t v = 0; v < m.n_vertices(); ++v) {
      const Eigen::Vector3d p = m.position(v);
      const int on = (std::abs(std::abs(p.x()) - 1) < 1e-9) + (std::abs(std::abs(p.y()) - 1) < 1e-9) +
                     (std::abs(std::abs(p.z()) - 1) < 1e-9);
      if (on >= 2) {
        EXPECT_EQ(r.detection.feature[v], kFeatureSharp) << v;
        EXPECT_EQ(r.detection.convexity[v], inside_out ? -1 : 1) << v;
      } else {
        EXPECT_EQ(r.detection.feature[v], 0) << v;
      }
    }
    EXPECT_EQ(r.detection.n_sharp, 8u + 12u * 7u);
  }
}

TEST(Detection, FilletBoundariesAreFoundByTheCurvatureGap) {
  // The rounded box has no sharp edge at all: only C1 boundaries where its flat faces meet the
  // fillets. A dihedral-angle detector sees nothing here.
  const GeneratedMesh g = generate_part("rounded-box", {});
  const TriMesh m = test::mesh_of(g);
  const ExtractResult r = extract(m);
  EXPECT_EQ(r.detection.n_sharp, 0u);
  ASSERT_GT(r.detection.n_gap, 100u);
  // Every gap point lies within 1.5 mean edge lengths of an exact plane–fillet boundary.
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    if (r.detection.feature[v] & kFeatureGap) {
      EXPECT_LT(distance_to_truth(g.truth, m.position(v)), 1.5 * m.mean_edge_length) << v;
    }
  }
}

TEST(Detection, InflectionLineIsFoundByTheSignChange) {
  const GeneratedMesh g = generate_part("inflection", {});
  const TriMesh m = test::mesh_of(g);
  const ExtractResult r = extract(m);
  std::vector<FeatureLine> sign_truth;
  for (const FeatureLine& c : g.truth)
    if (c.cause == LineCause::sign) sign_truth.push_back(c);
  ASSERT_FALSE(sign_truth.empty());
  std::size_t near = 0;
  for (std::size_t v = 0; v < m.n_vertices(); ++v)
    if (r.detection.feature[v] & kFeatureSign) {
      EXPECT_EQ(r.detection.convexity[v], 0);
      near += distance_to_truth(sign_truth, m.position(v)) < 1.5 * m.mean_edge_length;
    }
  EXPECT_GT(near, 10u);
}

// Fraction of the truth curves' vertices (of the given cause) that have a point with the given
// bit within 1.5 mean edge lengths.
double covered(const TriMesh& m, const ExtractResult& r, const std::vector<FeatureLine>& truth,
               LineCause cause, std::uint8_t bit) {
  std::vector<FeatureLine> curves;
  for (const FeatureLine& c : truth)
    if (c.cause == cause) curves.push_back(c);
  std::size_t samples = 0, found = 0;
  for (const FeatureLine& c : curves)
    for (const Eigen::Vector3d& q : c.points) {
      ++samples;
      for (std::size_t v = 0; v < m.n_vertices(); ++v)
        if ((r.detection.feature[v] & bit) && (m.position(v) - q).norm() < 1.5 * m.mean_edge_length) {
          ++found;
          break;
        }
    }
  return samples ? double(found) / double(samples) : 0.0;
}

TEST(Detection, AutomaticFlatFloorFollowsTheData) {
  // Exact planes: no scatter, so the minimum. A torus is curved everywhere: the maximum.
  const ExtractResult cube = extract(test::mesh_of(generate_cube(2.0, 8)));
  EXPECT_DOUBLE_EQ(cube.detection.flat_floor, DetectionParams{}.flat_floor_min);
  const ExtractResult torus = extract(test::mesh_of(generate_torus()));
  EXPECT_DOUBLE_EQ(torus.detection.flat_floor, DetectionParams{}.flat_floor_max);
  // A fixed value is used as given.
  ExtractParams fixed;
  fixed.detection.flat_curvature = 0.05;
  EXPECT_DOUBLE_EQ(extract(test::mesh_of(generate_cube(2.0, 8)), fixed).detection.flat_floor, 0.05);
  // The percentile measures the scatter of the estimate on planes: none on the clean cube,
  // more at noise 0.3 ē than at 0.1 ē (with the minimum out of the way).
  DetectionParams low;
  low.flat_floor_min = 1e-6;
  auto floor_at = [&](double noise) {
    GeneratedMesh g = generate_part("cube", {});
    if (noise > 0) add_noise(g, noise, 1);
    const TriMesh m = test::mesh_of(g);
    const ExtractResult r = extract(m, noise > 0 ? ExtractParams::noisy() : ExtractParams{});
    return automatic_flat_floor(m, r.saliency, r.curvature, low);
  };
  const double clean = floor_at(0.0), weak = floor_at(0.1), strong = floor_at(0.3);
  EXPECT_LT(clean, 1e-5);
  EXPECT_GT(weak, 10 * clean);
  EXPECT_GT(strong, 1.5 * weak);
  EXPECT_LT(strong, DetectionParams{}.flat_floor_max);
}

TEST(Detection, WeakFilletCurvatureOnFineMeshesIsStillAGap) {
  // At resolution 32 the inflection part's arcs (R = 0.6 and 0.8) have |k1|·ē ≈ 0.05 and 0.04:
  // a fixed floor of 0.03/ē hid both plane–arc boundaries (5% found).
  PartParams pp;
  pp.resolution = 32;
  const GeneratedMesh g = generate_part("inflection", pp);
  const TriMesh m = test::mesh_of(g);
  const ExtractResult r = extract(m);
  EXPECT_GT(covered(m, r, g.truth, LineCause::gap, kFeatureGap), 0.95);
  EXPECT_GT(covered(m, r, g.truth, LineCause::sign, kFeatureSign), 0.95);
}

TEST(Detection, AnInflectionIsNotACurvatureGap) {
  // The two arcs meet with |k| 1.25 and 1.67 (ratio 1.33 < e): no gap on either side of the
  // inflection line, although the mixed estimates next to it are near zero.
  for (double res : {10.0, 16.0, 24.0}) {
    PartParams pp;
    pp.resolution = res;
    const GeneratedMesh g = generate_part("inflection", pp);
    const TriMesh m = test::mesh_of(g);
    const ExtractResult r = extract(m);
    std::vector<FeatureLine> sign_truth;
    for (const FeatureLine& c : g.truth)
      if (c.cause == LineCause::sign) sign_truth.push_back(c);
    std::size_t gap_near_inflection = 0;
    for (std::size_t v = 0; v < m.n_vertices(); ++v)
      if (r.detection.feature[v] & kFeatureGap)
        gap_near_inflection += distance_to_truth(sign_truth, m.position(v)) < 2.5 * m.mean_edge_length;
    EXPECT_EQ(gap_near_inflection, 0u) << "resolution " << res;
  }
}

TEST(Detection, HalfStepGapPointsSitOnTheBoundaryOfANoisyFillet) {
  // After 10 smoothing iterations the curvature step at a plane–fillet boundary is a ramp
  // several edges wide: the neighbour ratio test fires over all of it, the half-step test only
  // where the profile crosses halfway (--noisy). On a fillet this narrow (radius ≈ 5 ē) against
  // the smoothing's reach the crossing sits about 2.5 ē out on the plane; the lines are
  // recentred on the 3-iteration estimate (tracing), so the band is asserted within 3.5 ē.
  const GeneratedMesh g = test::noisy_part("rounded-box", 0.1, 1, 24.0);
  const TriMesh m = test::mesh_of(g);
  auto near_fraction = [&](bool half_step, std::size_t* count) {
    ExtractParams p = ExtractParams::noisy();
    p.detection.gap_half_step = half_step;
    const ExtractResult r = extract(m, p);
    std::size_t n = 0, near = 0;
    for (std::size_t v = 0; v < m.n_vertices(); ++v)
      if (r.detection.feature[v] & kFeatureGap) {
        ++n;
        near += distance_to_truth(g.truth, m.position(v)) < 3.5 * m.mean_edge_length;
      }
    *count = n;
    return n ? double(near) / double(n) : 0.0;
  };
  std::size_t n_half = 0, n_ratio = 0;
  const double half = near_fraction(true, &n_half), ratio = near_fraction(false, &n_ratio);
  EXPECT_GT(half, 0.9);
  EXPECT_GT(ratio, 0.9);  // both bands hug the boundary; the ratio band is over twice as wide
  EXPECT_LT(n_half, n_ratio / 2);
  // Still a band along the whole boundary: about one point per edge length of truth or more.
  double truth_length = 0;
  for (const FeatureLine& c : g.truth) truth_length += polyline_length(c);
  EXPECT_GT(double(n_half), 0.8 * truth_length / m.mean_edge_length);
}

TEST(Detection, OrthogonalTurnIsAZeroCrossingOfTheDominantDirection) {
  // The revolved part's body cylinder (k = 1/1.9 around the axis) meets a convex fillet
  // (k = 1/1.1 along the profile, ≈ 1/1.9 around): no curvature gap, the dominant direction
  // turns by 90°. The fillet's k2/k1 ≈ 0.58, so beside the turn the estimates are isotropic
  // for several edges (1-ring mixing; smoothing on the noisy path) and neither 1-ring side is
  // reliable: the 1-ring comparison found 0.83 (clean, irregular) and 0.33 (noisy) of the circle.
  for (const double noise : {0.0, 0.1}) {
    const GeneratedMesh g = test::noisy_part("revolved", noise, 1, 16.0);
    const TriMesh m = test::mesh_of(g);
    std::vector<FeatureLine> turn, others;
    for (const FeatureLine& c : g.truth) (c.cause == LineCause::orthogonal ? turn : others).push_back(c);
    ASSERT_EQ(turn.size(), 1u);
    const double circle = polyline_length(turn[0]) / m.mean_edge_length;  // in edge lengths
    auto count = [&](bool crossing, std::size_t* near_turn, std::size_t* far) {
      ExtractParams p = noise > 0 ? ExtractParams::noisy() : ExtractParams{};
      p.detection.orthogonal_crossing = crossing;
      const ExtractResult r = extract(m, p);
      *near_turn = *far = 0;
      for (std::size_t v = 0; v < m.n_vertices(); ++v)
        if (r.detection.feature[v] & kFeatureOrthogonal) {
          const double d = distance_to_truth(turn, m.position(v)) / m.mean_edge_length;
          if (d < 2.0) ++*near_turn;
          else if (distance_to_truth(others, m.position(v)) / m.mean_edge_length >= 2.0) ++*far;
        }
    };
    std::size_t near_new, far_new, near_old, far_old;
    count(true, &near_new, &far_new);
    count(false, &near_old, &far_old);
    // A band along the whole circle (≥ one point per edge length), nothing away from the truth.
    EXPECT_GE(double(near_new), circle) << noise;
    EXPECT_LE(far_new, near_new / 50) << noise;
    if (noise > 0) {
      // The 1-ring comparison on the smoothed estimate: a few points on the circle, hundreds on
      // the body where a concave fillet's leaked curvature swaps its dominant direction.
      EXPECT_GT(near_new, 3 * near_old);
      EXPECT_GT(far_old, near_new);
    }
  }
}

TEST(Detection, NoisyInflectionGivesOneThinLineAndNoGapFlanks) {
  // The inflection part with noise 0.1, --noisy: the sides of C3 are compared two rings out, so
  // without the zero-crossing rule every vertex within two rings of the line fires; and the
  // smoothed |k1| dips to zero across the inflection, which the half-step C1 test read as two
  // fillet boundaries 2–3 ē either side of it.
  const GeneratedMesh g = test::noisy_part("inflection", 0.1, 2, 16.0);
  const TriMesh m = test::mesh_of(g);
  std::vector<FeatureLine> sign, others;
  for (const FeatureLine& c : g.truth) (c.cause == LineCause::sign ? sign : others).push_back(c);
  ASSERT_EQ(sign.size(), 1u);
  const double ebar = m.mean_edge_length;
  struct Counts {
    std::size_t sign_points = 0, sign_near = 0, gap_flank = 0;
  };
  auto count = [&](bool zero_crossing, bool flank_filter) {
    ExtractParams p = ExtractParams::noisy();
    p.detection.sign_zero_crossing = zero_crossing;
    p.detection.inflection_flank_filter = flank_filter;
    const ExtractResult r = extract(m, p);
    Counts c;
    for (std::size_t v = 0; v < m.n_vertices(); ++v) {
      const std::uint8_t fb = r.detection.feature[v];
      const double to_sign = distance_to_truth(sign, m.position(v)) / ebar;
      if (fb & kFeatureSign) ++c.sign_points, c.sign_near += to_sign < 1.5;
      // A gap point nearer the inflection than any real boundary, and within 4 ē of it.
      if ((fb & kFeatureGap) && to_sign < 4.0 && to_sign < distance_to_truth(others, m.position(v)) / ebar)
        ++c.gap_flank;
    }
    return c;
  };
  const Counts now = count(true, true), wide = count(false, true), flanked = count(true, false);
  const double line = polyline_length(sign[0]) / ebar;
  // A thin band on the line (measured: 24 points along 30 ē, 23 within 1.5 ē), against 103
  // points of which 76 near without the zero-crossing rule.
  EXPECT_GE(double(now.sign_points), 0.6 * line);
  EXPECT_GE(double(now.sign_near), 0.9 * double(now.sign_points));
  EXPECT_LT(double(now.sign_points), 0.4 * double(wide.sign_points));
  // Flank gap points: 39 without the filter, 14 with it.
  EXPECT_GT(double(flanked.gap_flank), line);
  EXPECT_LE(now.gap_flank, flanked.gap_flank / 2);
}

// A plate with a round bore, as on the ABC hex nut: the top (z = 0, annulus 1 ≤ r ≤ 3) has
// narrow rings of quads next to the rim (radial step \p top_step) and long ones out to r = 3;
// the bore wall (r = 1, z ≤ 0) has \p rows rows of height \p row_height, each turned by half
// a step against the one above. With the top's faces small at the rim, Max's weights give the
// rim vertices the top's normal as E1 (the hex nut's case). The n rim vertices come first.
GeneratedMesh bore_plate(int n, double top_step, int rows, double row_height) {
  GeneratedMesh g;
  g.name = "bore-plate";
  const double pi = std::numbers::pi, step = 2 * pi / n;
  auto add = [&](double r, double angle, double z) {
    g.positions.insert(g.positions.end(), {r * std::cos(angle), r * std::sin(angle), z});
    return static_cast<std::uint32_t>(g.positions.size() / 3 - 1);
  };
  std::vector<std::vector<std::uint32_t>> wall(rows + 1), top;
  for (int j = 0; j <= rows; ++j)
    for (int i = 0; i < n; ++i) wall[j].push_back(add(1.0, (i + 0.5 * (j % 2)) * step, -j * row_height));
  top.push_back(wall[0]);
  for (double r : {1.0 + top_step, 1.0 + 2 * top_step, 3.0}) {
    top.emplace_back();
    for (int i = 0; i < n; ++i) top.back().push_back(add(r, i * step, 0.0));
  }
  // Each triangle is oriented by its expected outward normal: +z on the top, towards the axis
  // on the wall (the material is outside the bore).
  auto tri = [&](std::uint32_t a, std::uint32_t b, std::uint32_t c, bool on_top) {
    const Eigen::Vector3d pa = test::at(g.positions, a), pb = test::at(g.positions, b), pc = test::at(g.positions, c);
    const Eigen::Vector3d normal = (pb - pa).cross(pc - pa), centre = (pa + pb + pc) / 3.0;
    const Eigen::Vector3d out = on_top ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d(-centre.x(), -centre.y(), 0.0);
    if (normal.dot(out) < 0) std::swap(b, c);
    g.triangles.insert(g.triangles.end(), {a, b, c});
  };
  for (int i = 0; i < n; ++i) {
    const int k = (i + 1) % n;
    for (std::size_t j = 0; j + 1 < top.size(); ++j) {
      tri(top[j][i], top[j][k], top[j + 1][k], true);
      tri(top[j][i], top[j + 1][k], top[j + 1][i], true);
    }
    for (int j = 0; j < rows; ++j) {
      // Row j + 1 is turned by +half a step if j is even, back by half a step if j is odd.
      const auto& up = wall[j];
      const auto& down = wall[j + 1];
      if (j % 2 == 0) {
        tri(up[i], up[k], down[i], false);
        tri(up[k], down[k], down[i], false);
      } else {
        tri(down[i], down[k], up[i], false);
        tri(up[i], down[k], up[k], false);
      }
    }
  }
  return g;
}

TEST(Detection, CreaseNeighboursAreAlongTheRimNotAcrossIt) {
  // The hex nut's failure (issue 12): at a rim vertex the nearest neighbour "in the direction
  // E3", with the edges projected on E1's tangent plane, was a wall vertex half a step along the
  // rim and a short row below: its edge projects to a short vector tangent to the circle, better
  // aligned than the rim's own chords (δ/4 off the tangent against δ/2). Every rim vertex then
  // saw only surface vertices along ±E3 and the consistency filter dropped the whole rim.
  const int n = 64;
  const TriMesh m = test::mesh_of(bore_plate(n, 0.1 * 2 * std::numbers::pi / n, 2, 0.3));
  const ExtractResult r = extract(m);
  std::size_t kept = 0;
  for (std::uint32_t v = 0; v < std::uint32_t(n); ++v) kept += (r.detection.feature[v] & kFeatureSharp) != 0;
  EXPECT_EQ(kept, std::size_t(n));
  // Nothing else on the plate is a feature but the open boundaries (outer circle, lowest row).
  for (std::uint32_t v = n; v < m.n_vertices(); ++v) {
    if (!m.is_boundary[v]) {
      EXPECT_EQ(r.detection.feature[v], 0) << v;
    }
  }
  // And the rim is one closed C0 line.
  FeatureLine circle;
  circle.c0 = true, circle.closed = true;
  for (std::uint32_t v = 0; v < std::uint32_t(n); ++v) circle.points.push_back(m.position(v));
  std::vector<FeatureLine> c0;
  for (const FeatureLine& l : r.tracing.lines)
    if (l.c0) c0.push_back(l);
  EXPECT_GE(evaluate_lines({circle}, c0, m.mean_edge_length).recall, 0.99);
}

// The consistency filter's inputs on a 10×10 grid of the plane z = 0 (spacing 0.2): E1 = +z,
// no points, every vertex surface, line directions zero; at(x, y) is the vertex there.
struct FilterGrid {
  TriMesh m = test::mesh_of(generate_plane(10, 2.0));
  std::size_t nv = m.n_vertices();
  TensorFrames frames;
  std::vector<double> dir = std::vector<double>(3 * nv, 0.0);
  std::vector<Saliency> saliency = std::vector<Saliency>(nv, Saliency::surface);
  std::vector<std::uint8_t> raw = std::vector<std::uint8_t>(nv, 0);
  RingAdjacency ring = ring_adjacency(m, 1);
  FilterGrid() {
    frames.e1.assign(3 * nv, 0.0);
    for (std::size_t v = 0; v < nv; ++v) frames.e1[3 * v + 2] = 1.0;
  }
  std::uint32_t at(double x, double y) const {
    for (std::uint32_t v = 0; v < nv; ++v)
      if ((m.position(v) - Eigen::Vector3d(x, y, 0)).norm() < 1e-9) return v;
    ADD_FAILURE() << "no vertex at " << x << " " << y;
    return 0;
  }
};

TEST(Detection, ConsistencyFilterAloneKeepsPointsWithANeighbourAlongTheLine) {
  // Every line direction +x. Points: a row of three along x (kept: each has a point at ±x), one
  // point alone (dropped), one whose only point neighbour is across the line at +y (dropped:
  // V_R / V_L are along ±x), and a corner alone (kept).
  FilterGrid g;
  const TriMesh& m = g.m;
  const std::size_t nv = g.nv;
  auto at = [&](double x, double y) { return g.at(x, y); };
  const TensorFrames& frames = g.frames;
  std::vector<double>& dir = g.dir;
  for (std::size_t v = 0; v < nv; ++v) dir[3 * v] = 1.0;
  std::vector<Saliency>& saliency = g.saliency;
  std::vector<std::uint8_t>& raw = g.raw;
  const std::uint32_t row[3] = {at(-0.4, 0.0), at(-0.2, 0.0), at(0.0, 0.0)};
  for (std::uint32_t v : row) raw[v] = kFeatureGap;
  const std::uint32_t alone = at(0.6, 0.6), across = at(-0.2, 0.2), corner = at(-0.6, -0.6);
  raw[alone] = kFeatureGap, raw[across] = kFeatureSign, raw[corner] = kFeatureSharp;
  saliency[corner] = Saliency::corner;
  const RingAdjacency& ring = g.ring;
  const std::vector<std::uint8_t> kept = consistency_filter(m, ring, frames, saliency, raw, dir);
  for (std::uint32_t v : row) EXPECT_EQ(kept[v], kFeatureGap) << v;
  EXPECT_EQ(kept[alone], 0);
  EXPECT_EQ(kept[across], 0);
  EXPECT_EQ(kept[corner], kFeatureSharp);
  std::size_t n = 0;
  for (std::uint8_t b : kept) n += b != 0;
  EXPECT_EQ(n, 4u);
  // Along +y instead, the point across the row has the row's middle as V_L.
  for (std::size_t v = 0; v < nv; ++v) dir[3 * v] = 0.0, dir[3 * v + 1] = 1.0;
  EXPECT_EQ(consistency_filter(m, ring, frames, saliency, raw, dir)[across], kFeatureSign);
  EXPECT_THROW(consistency_filter(m, ring, frames, saliency, raw, {}), InvalidInput);
}

TEST(Detection, ConsistencyFilterKeepsARunOfCreasePointsWhateverE3SaysWhenAskedTo) {
  // The same plane grid: a run of three crease points along x, but their line direction says
  // y (the smoothed E3 of a curved crease can turn off the crease): the paper's filter drops
  // them; with filter_sharp off, each point with crease neighbours on opposite sides (the
  // middle one) or one along ±E3 stays. A lone crease point and two side by side across y
  // whose direction is x are dropped either way.
  FilterGrid g;
  auto at = [&](double x, double y) { return g.at(x, y); };
  std::vector<double>& dir = g.dir;
  std::vector<Saliency>& saliency = g.saliency;
  std::vector<std::uint8_t>& raw = g.raw;
  const std::uint32_t row[3] = {at(-0.4, 0.0), at(-0.2, 0.0), at(0.0, 0.0)};
  for (std::uint32_t v : row) raw[v] = kFeatureSharp, saliency[v] = Saliency::crease, dir[3 * v + 1] = 1.0;
  const std::uint32_t alone = at(0.6, 0.6), pair[2] = {at(0.6, -0.6), at(0.6, -0.4)};
  for (std::uint32_t v : {alone, pair[0], pair[1]})
    raw[v] = kFeatureSharp, saliency[v] = Saliency::crease, dir[3 * v] = 1.0;
  const std::vector<std::uint8_t> paper = consistency_filter(g.m, g.ring, g.frames, saliency, raw, dir, 0.0, true);
  for (std::uint8_t b : paper) EXPECT_EQ(b, 0);
  const std::vector<std::uint8_t> kept = consistency_filter(g.m, g.ring, g.frames, saliency, raw, dir, 0.0, false);
  EXPECT_EQ(kept[row[1]], kFeatureSharp);  // crease neighbours at −x and +x
  EXPECT_EQ(kept[row[0]], 0);              // an end: one crease neighbour, none along ±E3 (y)
  EXPECT_EQ(kept[row[2]], 0);
  EXPECT_EQ(kept[alone], 0);
  EXPECT_EQ(kept[pair[0]], 0);
  EXPECT_EQ(kept[pair[1]], 0);
}

// §3.2's conditions one at a time (detection_conditions.h). On every vertex of parts with
// sharp edges, fillets, turns and inflections, on both paths and with the 1-ring C2, the bits
// detect_feature_points() sets before its filters are exactly the four conditions' answers.
TEST(DetectionConditions, TogetherTheyAreDetectionBeforeItsFilters) {
  for (const char* part : {"rounded-box", "inflection", "revolved", "cube"})
    for (int mode = 0; mode < 3; ++mode) {
      const TriMesh m = test::mesh_of(generate_part(part, {}));
      const ExtractParams p = mode == 1 ? ExtractParams::noisy() : ExtractParams{};
      const ExtractResult r = extract(m, p);
      DetectionParams dp = p.detection;
      dp.consistency_filter = false, dp.thin_gap_band = false, dp.inflection_flank_filter = false;
      if (mode == 2) dp.orthogonal_crossing = false;
      const RingAdjacency ring = ring_adjacency(m, dp.ring);
      const DetectionResult d = detect_feature_points(m, ring, r.frames, r.saliency, r.curvature, dp);
      const std::vector<std::uint8_t> lines = near_crease_lines(m, ring, r.saliency, dp.gap_crease_min_piece);
      const DetectionInputs in{m, ring, r.frames, r.saliency, r.curvature, dp, d.flat_floor, &lines};
      std::size_t n[4] = {0, 0, 0, 0};
      for (std::uint32_t v = 0; v < m.n_vertices(); ++v) {
        const bool c[4] = {c0_sharp_point(in, v), c1_gap_point(in, v), c2_orthogonal_point(in, v), c3_sign_point(in, v)};
        const std::uint8_t bits = (c[0] ? kFeatureSharp : 0) | (c[1] ? kFeatureGap : 0) |
                                  (c[2] ? kFeatureOrthogonal : 0) | (c[3] ? kFeatureSign : 0);
        ASSERT_EQ(bits, d.feature[v]) << part << " mode " << mode << " vertex " << v;
        for (int k = 0; k < 4; ++k) n[k] += c[k];
      }
      // Each part exercises the conditions it is made of.
      const std::string name = part;
      if (name == "cube") { EXPECT_GT(n[0], 0u); }
      if (name == "rounded-box") { EXPECT_GT(n[1], 100u) << mode; }
      if (name == "inflection") { EXPECT_GT(n[3], 10u) << mode; }
      if (name == "revolved") { EXPECT_GT(n[2], 10u) << mode; }
    }
}

TEST(DetectionConditions, EachAloneOnItsShape) {
  // C0: exactly the cube's edge vertices, convex (concave inside out).
  for (bool inside_out : {false, true}) {
    GeneratedMesh g = generate_cube(2.0, 8);
    if (inside_out) flip_orientation(g);
    const TriMesh m = test::mesh_of(g);
    const ExtractResult r = extract(m);
    const RingAdjacency ring = ring_adjacency(m, 1);
    const DetectionParams dp;
    const DetectionInputs in{m, ring, r.frames, r.saliency, r.curvature, dp, r.detection.flat_floor};
    for (std::uint32_t v = 0; v < m.n_vertices(); ++v) {
      const Eigen::Vector3d q = m.position(v);
      const int on = (std::abs(std::abs(q.x()) - 1) < 1e-9) + (std::abs(std::abs(q.y()) - 1) < 1e-9) +
                     (std::abs(std::abs(q.z()) - 1) < 1e-9);
      std::int8_t convexity = 0;
      EXPECT_EQ(c0_sharp_point(in, v, &convexity), on >= 2) << v;
      if (on >= 2) { EXPECT_EQ(convexity, inside_out ? -1 : 1) << v; }
      EXPECT_FALSE(c1_gap_point(in, v) || c2_orthogonal_point(in, v) || c3_sign_point(in, v)) << v;
    }
  }
  // C1 on the rounded box (no sharp edge): within 1.5 ē of a plane–fillet boundary; C3 on the
  // inflection part: within 1.5 ē of its inflection line.
  for (const char* part : {"rounded-box", "inflection"}) {
    const GeneratedMesh g = generate_part(part, {});
    const TriMesh m = test::mesh_of(g);
    const ExtractResult r = extract(m);
    const RingAdjacency ring = ring_adjacency(m, 1);
    const DetectionParams dp;
    const DetectionInputs in{m, ring, r.frames, r.saliency, r.curvature, dp, r.detection.flat_floor};
    const bool gap = std::string(part) == "rounded-box";
    std::vector<FeatureLine> truth;
    for (const FeatureLine& c : g.truth)
      if (c.cause == (gap ? LineCause::gap : LineCause::sign)) truth.push_back(c);
    ASSERT_FALSE(truth.empty());
    std::size_t points = 0;
    for (std::uint32_t v = 0; v < m.n_vertices(); ++v)
      if (gap ? c1_gap_point(in, v) : c3_sign_point(in, v)) {
        ++points;
        EXPECT_LT(distance_to_truth(truth, m.position(v)), 1.5 * m.mean_edge_length) << part << " " << v;
      }
    EXPECT_GT(points, gap ? 100u : 10u) << part;
  }
}

// A tangent plane–fillet boundary along x = 6 on a flat 14 × 14 grid, as C1 reads it: |k1| 0
// left of it, 0.25 on it (the 1-ring ramp), 0.5 right of it, d1 across (x), E1 = z; creases
// given by `crease` (saliency crease, E3 = crease_e3) and near_sharp set as the curvature fit
// sets it: on every surface vertex with a crease neighbour.
struct SyntheticBoundary {
  TriMesh mesh = test::flat_grid(14);
  RingAdjacency ring = ring_adjacency(mesh, 1);
  TensorFrames frames;
  std::vector<Saliency> saliency;
  Curvatures curvature;
  static std::uint32_t at(int i, int j) { return static_cast<std::uint32_t>(i + 14 * j); }
  template <class Crease, class Profile = double (*)(int)>
  SyntheticBoundary(Crease&& crease, const Eigen::Vector3d& crease_e3,
                    Profile&& k1_of_column = [](int i) { return i < 6 ? 0.0 : (i == 6 ? 0.25 : 0.5); }) {
    const std::size_t nv = mesh.n_vertices();
    saliency.assign(nv, Saliency::surface);
    frames.sigma.assign(3 * nv, 0.0);
    for (auto* a : {&frames.e1, &frames.e2, &frames.e3, &curvature.d1, &curvature.d2}) a->assign(3 * nv, 0.0);
    curvature.k1.assign(nv, 0.0), curvature.k2.assign(nv, 0.0);
    curvature.degenerate.assign(nv, 0), curvature.near_sharp.assign(nv, 0);
    for (std::uint32_t v = 0; v < nv; ++v) {
      const int i = int(v % 14), j = int(v / 14);
      if (crease(i, j)) saliency[v] = Saliency::crease;
      const Eigen::Vector3d e3 = crease(i, j) ? crease_e3 : Eigen::Vector3d::UnitY();
      const Eigen::Vector3d e2 = Eigen::Vector3d::UnitZ().cross(e3);
      for (int k = 0; k < 3; ++k) {
        frames.e1[3 * v + k] = Eigen::Vector3d::UnitZ()[k];
        frames.e2[3 * v + k] = e2[k], frames.e3[3 * v + k] = e3[k];
        curvature.d1[3 * v + k] = Eigen::Vector3d::UnitX()[k], curvature.d2[3 * v + k] = Eigen::Vector3d::UnitY()[k];
      }
      curvature.k1[v] = k1_of_column(i);
    }
    for (std::uint32_t v = 0; v < nv; ++v) {
      curvature.near_sharp[v] = saliency[v] != Saliency::surface;
      for (std::uint32_t u : mesh.neighbours_of(v)) curvature.near_sharp[v] |= saliency[u] != Saliency::surface;
    }
  }
  bool gap_at(int i, int j, double crossing_deg) const {
    DetectionParams dp;
    dp.gap_crease_crossing_deg = crossing_deg;
    dp.flat_curvature = 0.05;
    const DetectionInputs in{mesh, ring, frames, saliency, curvature, dp, 0.05};
    return c1_gap_point(in, at(i, j));
  }
};

TEST(DetectionConditions, GapBesideACreaseTheLineRunsInto) {
  // A sharp edge along y = 0 that the flat side ends on (x ≤ 5), crossing the boundary's line
  // at 90°: the boundary vertex (6, 1) beside it is near_sharp, its curved side (7, 1) and (8, 1)
  // are not. Compared with the rule, not without it; two rows up the ordinary test finds it.
  const SyntheticBoundary end([](int i, int j) { return j == 0 && i <= 5; }, Eigen::Vector3d::UnitX());
  ASSERT_TRUE(end.curvature.near_sharp[SyntheticBoundary::at(6, 1)]);
  ASSERT_FALSE(end.curvature.near_sharp[SyntheticBoundary::at(7, 1)]);
  EXPECT_TRUE(end.gap_at(6, 1, 45.0));
  EXPECT_FALSE(end.gap_at(6, 1, 0.0));
  EXPECT_TRUE(end.gap_at(6, 3, 0.0));
  EXPECT_FALSE(end.gap_at(3, 1, 45.0));  // flat side, no step there
  // The same edge reaching under the curved side (x ≤ 8): (7, 1) is near_sharp too, and the
  // curved side's curvature is not trusted beside a crease (a crease's turn leaks into it).
  const SyntheticBoundary under([](int i, int j) { return j == 0 && i <= 8; }, Eigen::Vector3d::UnitX());
  EXPECT_FALSE(under.gap_at(6, 1, 45.0));
  // A crease along the line (the column x = 5, E3 = y): beside it, not into it — never.
  const SyntheticBoundary along([](int i, int) { return i == 5; }, Eigen::Vector3d::UnitY());
  for (int j = 1; j < 13; ++j) EXPECT_FALSE(along.gap_at(6, j, 45.0)) << j;
}

TEST(DetectionConditions, GapWhereTheFlatSideDecaysAwayFromTheBoundary) {
  // A fillet one vertex row across (|k1| 1.8 on its middle row, 0.6 on its far boundary, 0.165
  // on the cylinder beyond: the curved side is no plateau) beside a plane whose 1-ring fits read
  // the fillet's leak, 0.095 then 0.02 (under the floor 0.05 / ē): a gap, as ABC 00000026's
  // one-row fillets read. The low side counts as stable where it decays away from V.
  auto no_crease = [](int, int) { return false; };
  const SyntheticBoundary leak(no_crease, Eigen::Vector3d::UnitX(), [](int i) {
    const double k[] = {0, 0, 0, 0, 0.02, 0.095, 0.45, 1.8, 0.6};
    return i < 9 ? k[i] : 0.165;
  });
  EXPECT_TRUE(leak.gap_at(6, 7, 45.0));
  EXPECT_TRUE(leak.gap_at(6, 7, 0.0));  // the ordinary test, no crease anywhere
  // Rising again past the low side (0.095 then 0.3): a valley between two curved bands, not a
  // boundary's leak.
  const SyntheticBoundary valley(no_crease, Eigen::Vector3d::UnitX(), [](int i) {
    const double k[] = {0.3, 0.3, 0.3, 0.3, 0.3, 0.095, 0.45, 1.8, 0.6};
    return i < 9 ? k[i] : 0.165;
  });
  EXPECT_FALSE(valley.gap_at(6, 7, 45.0));
}

// An extruded bar (along x, 5 rows of length 1) whose profile is a 10 × 10 square with one
// corner rounded (radius 4, 8 facets), capped by two flat ends: the fillet's two tangent
// boundaries run 5 units (about 3 ē, under min_length) from one cap's sharp rim to the other's.
TriMesh short_fillet_bar(int rows = 5) {
  std::vector<Eigen::Vector2d> profile;
  auto straight = [&](Eigen::Vector2d a, Eigen::Vector2d b) {
    const int n = std::max(1, static_cast<int>(std::lround((b - a).norm())));
    for (int k = 0; k < n; ++k) profile.push_back(a + (b - a) * (double(k) / n));
  };
  const double r = 4.0, side = 10.0;
  straight({0, 0}, {side, 0});
  straight({side, 0}, {side, side - r});
  for (int k = 0; k < 8; ++k) {
    const double a = 0.5 * std::numbers::pi * k / 8;
    profile.emplace_back(side - r + r * std::cos(a), side - r + r * std::sin(a));
  }
  straight({side - r, side}, {0, side});
  straight({0, side}, {0, 0});
  const auto n = static_cast<std::uint32_t>(profile.size());
  std::vector<double> p;
  std::vector<std::uint32_t> t;
  for (int i = 0; i <= rows; ++i)
    for (const Eigen::Vector2d& q : profile) p.insert(p.end(), {double(i), q.x(), q.y()});
  for (std::uint32_t i = 0; i < std::uint32_t(rows); ++i)
    for (std::uint32_t j = 0; j < n; ++j) {
      const std::uint32_t a = i * n + j, b = i * n + (j + 1) % n, c = a + n, d = b + n;
      t.insert(t.end(), {a, b, d, a, d, c});
    }
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& q : profile) centre += q / double(n);
  for (int end = 0; end < 2; ++end) {
    const auto c = static_cast<std::uint32_t>(p.size() / 3);
    const std::uint32_t base = end == 0 ? 0 : std::uint32_t(rows) * n;
    p.insert(p.end(), {end == 0 ? 0.0 : double(rows), centre.x(), centre.y()});
    for (std::uint32_t j = 0; j < n; ++j) {
      const std::uint32_t a = base + j, b = base + (j + 1) % n;
      if (end == 0) t.insert(t.end(), {c, b, a});
      else t.insert(t.end(), {c, a, b});
    }
  }
  return build_mesh(p, t);
}

TEST(Detection, ShortFilletBoundaryBetweenTwoSharpRimsIsKept) {
  const TriMesh m = short_fillet_bar();
  const double ebar = m.mean_edge_length;
  ASSERT_LT(5.0, 4.0 * ebar);  // shorter than a line
  auto c1_lines = [&](const ExtractParams& p) {
    std::vector<FeatureLine> out;
    for (const FeatureLine& l : extract(m, p).tracing.lines)
      if (!l.c0) out.push_back(l);
    return out;
  };
  const std::vector<FeatureLine> kept = c1_lines(ExtractParams{});
  ASSERT_EQ(kept.size(), 2u);
  for (const FeatureLine& l : kept) {
    // From rim to rim (x = 0 to 5) on one of the two tangent lines (y = 6, z = 10 on the top;
    // y = 10, z = 6 on the side), convex.
    double lo = 1e9, hi = -1e9;
    for (const Eigen::Vector3d& q : l.points) {
      lo = std::min(lo, q.x()), hi = std::max(hi, q.x());
      const double top = std::hypot(q.y() - 6.0, q.z() - 10.0), wall = std::hypot(q.y() - 10.0, q.z() - 6.0);
      EXPECT_LT(std::min(top, wall), 0.25 * ebar) << q.transpose();
    }
    EXPECT_LT(lo, 0.01);
    EXPECT_GT(hi, 4.99);
    EXPECT_EQ(l.kind, LineKind::convex);
  }
  ExtractParams off;
  off.tracing.short_c1_length = 0.0;
  EXPECT_TRUE(c1_lines(off).empty());
  // The noisy path keeps its spur rule.
  EXPECT_DOUBLE_EQ(ExtractParams::noisy().tracing.short_c1_length, 0.0);
}

TEST(Detection, RejectsBadParameters) {
  const TriMesh m = test::mesh_of(generate_plane(3, 1.0));
  ExtractParams p;
  p.detection.gap_ratio = 1.0;
  EXPECT_THROW(extract(m, p), InvalidInput);
}


// Strong noise leaves scattered raw creases of a few vertices on a fillet; a half-step profile
// that met one was taken for a crease's leak and rejected, so the fillet boundaries of the
// rounded box at 0.3 ē lost most of their points. Only a crease line (a connected piece of
// gap_crease_min_piece crease vertices) vetoes now.
TEST(Detection, NoiseCreasesOnAFilletDoNotVetoItsBoundary) {
  const GeneratedMesh g = test::noisy_part("rounded-box", 0.3, 1);
  const TriMesh m = test::mesh_of(g);
  auto run = [&](int min_piece, double* recall) {
    ExtractParams p = ExtractParams::noisy();
    p.detection.gap_crease_min_piece = min_piece;
    const ExtractResult r = extract(m, p);
    std::size_t near = 0;
    for (std::size_t v = 0; v < m.n_vertices(); ++v)
      near += (r.detection.feature[v] & kFeatureGap) && distance_to_truth(g.truth, m.position(v)) < 3.5 * m.mean_edge_length;
    *recall = evaluate_lines(g.truth, r.tracing.lines, m.mean_edge_length).recall;
    return near;
  };
  double recall_on = 0, recall_off = 0;
  const std::size_t on = run(ExtractParams::noisy().detection.gap_crease_min_piece, &recall_on);
  const std::size_t off = run(0, &recall_off);
  // Measured: 452 vs 418 points within 3.5 ē, recall 0.82 vs 0.74.
  EXPECT_GT(double(on), 1.05 * double(off));
  EXPECT_GT(recall_on, 0.8);
  EXPECT_GT(recall_on, recall_off + 0.05);
}

TEST(Detection, NearCreaseLinesMarksOnlyPiecesOfTheGivenSize) {
  // A 9 × 9 grid: a row of 8 creases (a line) and one isolated crease far from it.
  const TriMesh m = test::flat_grid(9);
  std::vector<Saliency> s(m.n_vertices(), Saliency::surface);
  for (int i = 0; i < 8; ++i) s[std::size_t(i + 9 * 1)] = Saliency::crease;
  s[std::size_t(4 + 9 * 7)] = Saliency::crease;
  const RingAdjacency ring = ring_adjacency(m, 1);
  const std::vector<std::uint8_t> near = near_crease_lines(m, ring, s, 8);
  EXPECT_TRUE(near[3 + 9 * 1]);   // on the line
  EXPECT_TRUE(near[3 + 9 * 2]);   // beside it
  EXPECT_FALSE(near[3 + 9 * 4]);  // two rows off
  EXPECT_FALSE(near[4 + 9 * 7]);  // the isolated crease
  EXPECT_FALSE(near[4 + 9 * 6]);
  EXPECT_TRUE(near_crease_lines(m, ring, s, 1)[4 + 9 * 7]);  // every piece counts at 1
  EXPECT_FALSE(near_crease_lines(m, ring, s, 9)[3 + 9 * 1]);
}

// A smooth elliptic tube (the cross-section of a scanned handle: semi-axes 1.5 and 1, its
// curvature rising 3.4× from the flat sides to the narrow ends over a quarter of the section)
// with noise has no feature: no C1 line may appear. The half-step test alone (profile ratio
// over 6 steps > 2) draws gap lines along its flanks; the local step test removes them.
TEST(Detection, NoGapLinesOnANoisyEllipticTube) {
  GeneratedMesh g;
  const double big = 8.0, a = 1.5, b = 1.0;
  const int nphi = 64, ntheta = 400;
  for (int i = 0; i < ntheta; ++i)
    for (int j = 0; j < nphi; ++j) {
      const double th = 2 * std::numbers::pi * (i + 0.5 * (j % 2)) / ntheta, ph = 2 * std::numbers::pi * j / nphi;
      const double rr = big + a * std::cos(ph);
      g.positions.insert(g.positions.end(), {rr * std::cos(th), rr * std::sin(th), b * std::sin(ph)});
    }
  auto id = [&](int i, int j) { return std::uint32_t(((i + ntheta) % ntheta) * nphi + (j + nphi) % nphi); };
  for (int i = 0; i < ntheta; ++i)
    for (int j = 0; j < nphi; ++j)
      g.triangles.insert(g.triangles.end(), {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j), id(i + 1, j + 1), id(i, j + 1)});
  const TriMesh clean = test::mesh_of(g);
  g.mean_edge_length = clean.mean_edge_length;
  add_noise(g, 0.1, 3);
  const TriMesh m = test::mesh_of(g);
  auto gap_length = [&](double local_ratio) {
    ExtractParams p = ExtractParams::noisy();
    p.detection.gap_local_ratio = local_ratio;
    const ExtractResult r = extract(m, p);
    double length = 0;
    for (const FeatureLine& l : r.tracing.lines)
      if (!l.c0) length += polyline_length(l);
    return length / m.mean_edge_length;
  };
  EXPECT_EQ(gap_length(ExtractParams::noisy().detection.gap_local_ratio), 0.0);
  EXPECT_GT(gap_length(0.0), 20.0);
}


// ExtractParams::area_orientation: a planar fan (z = 0, faces counter-clockwise seen from +z)
// whose one ring vertex the "noise" moved to 0.05 from the centre, behind it (at 200°). Its two
// faces fold over (normal −z) and, with edges 0.05 long, carry Max's weights sin α / (|a||b|) of
// 6.8 and 19.7 against 4 × sin 60° = 3.46 for the four unfolded faces, so Max's normal points
// down; their areas are 0.009 and 0.025 against 4 × 0.433, so the area-weighted normal points
// up. Every face normal is ±z: the denoised E1 is exactly ±z, its sign the orientation's.
TEST(Detection, AreaOrientationKeepsTheNormalOfAFoldedFanOutward) {
  std::vector<double> pos{0, 0, 0};
  for (int i = 0; i < 6; ++i) {
    const double a = (i == 1 ? 200.0 : 60.0 * i) * std::numbers::pi / 180.0, r = i == 1 ? 0.05 : 1.0;
    pos.insert(pos.end(), {r * std::cos(a), r * std::sin(a), 0.0});
  }
  std::vector<std::uint32_t> tri;
  for (std::uint32_t i = 0; i < 6; ++i) tri.insert(tri.end(), {0u, 1 + i, 1 + (i + 1) % 6});
  const TriMesh m = build_mesh(pos, tri);
  ASSERT_EQ(m.n_vertices(), 7u);
  auto e1z = [&](bool area) {
    ExtractParams p = ExtractParams::noisy();
    p.outliers.distance = 0.0;  // the fold is what is tested, not its repair
    p.area_orientation = area;
    return extract(m, p).frames.e1[2];
  };
  EXPECT_TRUE(ExtractParams::noisy().area_orientation);
  EXPECT_FALSE(ExtractParams{}.area_orientation);
  EXPECT_NEAR(e1z(true), 1.0, 1e-9);
  EXPECT_NEAR(e1z(false), -1.0, 1e-9);
}

// Strong noise, the revolved flange (docs/method.md, "Strong noise: the flank filter"): between
// the convex round (r 0.2) and the concave fillet (r 0.25) lies a flat strip 3.5 ē wide. From
// about 0.3 ē the noise-driven flat floor lets C3 fire along its middle as on a real inflection,
// and the inflection-flank filter, counting those C3 points, dropped the strip's real C1
// boundaries. It now also needs two of them to hold at the floor's lower clamp; the inflection
// part's flanks are still removed.
TEST(Detection, StrongNoiseKeepsTheBoundariesOfANarrowFlatStrip) {
  auto run = [](const char* part, EvaluationResult* e) {
    const GeneratedMesh g = test::noisy_part(part, 0.3, 2);
    const TriMesh m = test::mesh_of(g);
    ModeChoice c;
    const ExtractParams p = resolve_params("auto", m, {}, &c);
    EXPECT_EQ(c.path, "noisy") << part;
    const ExtractResult r = extract(m, p);
    *e = evaluate_lines(g.truth, r.tracing.lines, m.mean_edge_length);
    return r.detection.n_flank_removed;
  };
  EvaluationResult revolved, inflection;
  // From flank_filter_max_noise (0.2 ē) auto mode runs no flank filter: at 0.3 ē it dropped
  // the strip's boundaries as an inflection's flanks once the sign line between them, which
  // had been credited to both, was removed at the line stage (session 12; docs/method.md,
  // "Strong noise: the flank filter off").
  EXPECT_EQ(run("revolved", &revolved), 0u);
  // The strip's two boundaries: round – flange top (truth curve 3), flange top – concave
  // fillet (4); docs/generator.md. Measured: 0.953 / 0.964, recall 0.922 over the part; with
  // the flank filter (session 11's rule) 0.687 / 0.911, recall 0.879.
  EXPECT_GT(std::min(revolved.per_curve.at(3).recall, revolved.per_curve.at(4).recall), 0.9);
  EXPECT_GT(revolved.recall, 0.9);
  // The price on the inflection part: one flank line beside its sign line. Measured: precision
  // 0.937 (0.992 with the filter), recall unchanged.
  EXPECT_EQ(run("inflection", &inflection), 0u);
  EXPECT_GT(inflection.precision, 0.9);
  EXPECT_GT(inflection.recall, 0.95);
}

TEST(Detection, StrongNoiseKeepsC1RunsTheConsistencyFilterBroke) {
  // At 0.5 ē the paper's consistency filter (the one ring vertex best aligned with E3 must be a
  // point) dropped about a third of the C1 points, nearly all on the boundaries: beside a
  // half-step band one vertex wide that vertex is often beside the line. gap_filter_cone_deg
  // keeps a dropped point with two C1 candidates of its ring within 30° of ±E3.
  auto run = [](const char* part, double cone, std::size_t* near, std::size_t* far) {
    const GeneratedMesh g = test::noisy_part(part, 0.5, 1);
    const TriMesh m = test::mesh_of(g);
    ModeChoice c;
    ExtractParams p = resolve_params("auto", m, {}, &c);
    EXPECT_EQ(c.path, "noisy") << part;
    p.detection.gap_filter_cone_deg = cone;
    const ExtractResult r = extract(m, p);
    *near = *far = 0;
    for (std::size_t v = 0; v < m.n_vertices(); ++v) {
      if (!(r.detection.feature[v] & kFeatureGap)) continue;
      const double d = distance_to_truth(g.truth, m.position(v)) / m.mean_edge_length;
      *near += d < 3.5;
      *far += d > 5.0;
    }
    return evaluate_lines(g.truth, r.tracing.lines, m.mean_edge_length);
  };
  for (const char* part : {"rounded-box", "revolved"}) {
    std::size_t near_on = 0, far_on = 0, near_off = 0, far_off = 0;
    const EvaluationResult on = run(part, ExtractParams::noisy().detection.gap_filter_cone_deg, &near_on, &far_on);
    const EvaluationResult off = run(part, 0.0, &near_off, &far_off);
    // Measured (seed 1): rounded box 414 / 344 points within 3.5 ē, none beyond 5 ē either way,
    // recall 0.734 / 0.649, precision 0.802 / 0.840; revolved 590 / 505, recall 0.754 / 0.723,
    // precision 0.899 / 0.890.
    EXPECT_GT(double(near_on), 1.1 * double(near_off)) << part;
    EXPECT_LE(far_on, far_off + 5) << part;
    EXPECT_GT(on.recall, off.recall + 0.02) << part;
    EXPECT_GT(on.precision, 0.75) << part;
  }
}

// The zero crossing of C3 on the CAD path: V is on it where κ across the line changes sign
// between V and its neighbour W along ±t and V is the nearer to zero. Read along V's own t for
// both, the two vertices straddling the crossing could each find the other nearer (their E2s
// differ on an irregular mesh), and the row lost its point: on the clean irregular inflection
// part, seed 4, rows 3 and 5 of the sign curve, which the consistency filter then broke
// further (sign curve 0.846 of its length in one line). W is now read along its own line.
TEST(Detection, CleanSignCurveKeepsEveryRowWhereTwoVerticesStraddleTheCrossing) {
  const GeneratedMesh g = test::cli_part("inflection", 0.0, 4);
  const TriMesh m = test::mesh_of(g);
  ModeChoice c;
  const ExtractParams p = resolve_params("auto", m, {}, &c);
  ASSERT_EQ(c.path, "cad");
  const ExtractResult r = extract(m, p);
  const EvaluationResult e = evaluate_lines(g.truth, r.tracing.lines, m.mean_edge_length);
  int sign_curve = -1;
  for (std::size_t k = 0; k < g.truth.size(); ++k)
    if (g.truth[k].cause == LineCause::sign) sign_curve = static_cast<int>(k);
  ASSERT_GE(sign_curve, 0);
  // Measured: integrity 1.000 (0.846 before), recall 1.000 over the part.
  EXPECT_GE(e.per_curve.at(sign_curve).integrity, 0.99);
  EXPECT_GE(e.recall, 0.999);
}

// C3 runs (sign_run_length, docs/method.md "C3 runs"): near the end walls of the noisy
// inflection part the C3 line has holes and drifts, three C3 points rarely meet in one 1-ring,
// and the C1 flank points left there linked into the inflection line, which the kind split then
// cut. A valley touching a run of C3 points marks them as flanks too: the sign curve is one line
// over more of its length. Across the revolved part's narrow flat strip (runs of one to seven C3
// points at 0.1 ē) nothing changes.
TEST(Detection, NoisyInflectionLineStaysWholeWithSignRuns) {
  auto run = [](const TriMesh& m, int run_length, EvaluationResult* e, const std::vector<FeatureLine>& truth) {
    ModeChoice c;
    ExtractParams p = resolve_params("auto", m, {}, &c);
    EXPECT_EQ(c.path, "noisy");
    p.detection.sign_run_length = run_length;
    ExtractResult r = extract(m, p);
    if (e) *e = evaluate_lines(truth, r.tracing.lines, m.mean_edge_length);
    return r;
  };
  // As `featurelines generate inflection --tess irregular --noise 0.1 --seed S` (docs/accuracy.md).
  auto part = [](const char* name, std::uint64_t seed) { return test::cli_part(name, 0.1, seed); };
  double with_runs = 0.0, without = 0.0;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const GeneratedMesh g = part("inflection", seed);
    const TriMesh m = test::mesh_of(g);
    std::size_t sign_curve = 0;
    while (g.truth[sign_curve].cause != LineCause::sign) ++sign_curve;
    EvaluationResult a, b;
    const ExtractResult ra = run(m, 8, &a, g.truth), rb = run(m, 0, &b, g.truth);
    std::printf("seed %d: sign curve integrity %.3f with runs, %.3f without\n", int(seed),
                a.per_curve.at(sign_curve).integrity, b.per_curve.at(sign_curve).integrity);
    with_runs += a.per_curve.at(sign_curve).integrity / 3.0;
    without += b.per_curve.at(sign_curve).integrity / 3.0;
    EXPECT_GE(ra.detection.n_flank_removed, rb.detection.n_flank_removed) << seed;
    EXPECT_GE(a.precision, b.precision) << seed;  // measured 1.000 on every seed, as before
  }
  RecordProperty("sign_integrity_with_runs", std::to_string(with_runs));
  RecordProperty("sign_integrity_without", std::to_string(without));
  std::printf("sign curve integrity, mean of 3 seeds: %.3f with runs, %.3f without\n", with_runs, without);
  // Measured: 0.578 / 0.844 / 0.565 → 0.578 / 0.844 / 1.000 (mean 0.662 → 0.807).
  EXPECT_GT(with_runs, without + 0.1);
  EXPECT_GT(with_runs, 0.78);
  const GeneratedMesh g = part("revolved", 3);
  const TriMesh m = test::mesh_of(g);
  EXPECT_EQ(run(m, 8, nullptr, g.truth).detection.feature, run(m, 0, nullptr, g.truth).detection.feature);
}

// C1 profiles beside creases (gap_profile_beside_crease, docs/method.md): the revolved part's
// rim cylinder is 0.2 tall, so its boundary with the flange round (truth curve 2) lies 2.6 ē
// above the sharp bottom rim. On the noisy path the near_sharp band reaches two rings from the
// crease band, and the half-step profile ended at its first vertex: the boundary's low side
// (the cylinder) was never read and most of the boundary had no C1 point. The profile now reads
// those one-sided fits; rising into the crease's leak still ends a side, and a high side running
// into a crease still rejects the point.
TEST(Detection, NoisyFilletBoundaryBesideACreaseHasItsPoints) {
  auto run = [](const GeneratedMesh& g, bool beside, std::size_t* near, std::size_t* far) {
    const TriMesh m = test::mesh_of(g);
    ModeChoice c;
    ExtractParams p = resolve_params("auto", m, {}, &c);
    EXPECT_EQ(c.path, "noisy");
    EXPECT_TRUE(p.detection.gap_profile_beside_crease);  // the default
    p.detection.gap_profile_beside_crease = beside;
    const ExtractResult r = extract(m, p);
    *near = *far = 0;
    const std::vector<FeatureLine> boundary{g.truth.at(2)};
    for (std::size_t v = 0; v < m.n_vertices(); ++v) {
      if (!(r.detection.feature[v] & kFeatureGap)) continue;
      *near += distance_to_truth(boundary, m.position(v)) < 1.5 * m.mean_edge_length;
      *far += distance_to_truth(g.truth, m.position(v)) > 5.0 * m.mean_edge_length;
    }
    return evaluate_lines(g.truth, r.tracing.lines, m.mean_edge_length);
  };
  // As `featurelines generate revolved --tess irregular --noise 0.5 --seed S`.
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    const GeneratedMesh g = test::cli_part("revolved", 0.5, seed);
    ASSERT_EQ(g.truth.at(2).cause, LineCause::gap);
    std::size_t near_on = 0, far_on = 0, near_off = 0, far_off = 0;
    const EvaluationResult on = run(g, true, &near_on, &far_on);
    const EvaluationResult off = run(g, false, &near_off, &far_off);
    std::printf("seed %d: boundary points %zu / %zu, recall %.3f / %.3f, part recall %.3f / %.3f, precision %.3f / %.3f\n",
                int(seed), near_on, near_off, on.per_curve.at(2).recall, off.per_curve.at(2).recall, on.recall,
                off.recall, on.precision, off.precision);
    // Measured (seeds 1, 2): C1 points within 1.5 ē of the boundary 117 / 117 (67 / 77 before),
    // its recall 0.83 / 0.84 (0.34 / 0.38); the part's recall 0.83 / 0.81 (0.75 / 0.74),
    // precision 0.89 / 0.88 (0.89 / 0.87).
    EXPECT_GT(double(near_on), 1.4 * double(near_off)) << seed;
    EXPECT_LE(far_on, far_off + 5) << seed;
    EXPECT_GT(on.per_curve.at(2).recall, 0.75) << seed;
    EXPECT_GT(on.recall, off.recall + 0.03) << seed;
    EXPECT_GT(on.precision, off.precision - 0.02) << seed;
  }
}

}  // namespace
}  // namespace fl
