#include "featurelines/detection.h"
#include "featurelines/detection_conditions.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "featurelines/errors.h"
#include "featurelines/evaluate.h"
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

TEST(Detection, ConsistencyFilterAloneKeepsPointsWithANeighbourAlongTheLine) {
  // A 10×10 grid of the plane z = 0 (spacing 0.2), E1 = +z, every line direction +x. Points: a
  // row of three along x (kept: each has a point at ±x), one point alone (dropped), one whose
  // only point neighbour is across the line at +y (dropped: V_R / V_L are along ±x), and a
  // corner alone (kept).
  const TriMesh m = test::mesh_of(generate_plane(10, 2.0));
  const std::size_t nv = m.n_vertices();
  auto at = [&](double x, double y) {
    for (std::uint32_t v = 0; v < nv; ++v)
      if ((m.position(v) - Eigen::Vector3d(x, y, 0)).norm() < 1e-9) return v;
    ADD_FAILURE() << "no vertex at " << x << " " << y;
    return std::uint32_t(0);
  };
  TensorFrames frames;
  frames.e1.assign(3 * nv, 0.0);
  for (std::size_t v = 0; v < nv; ++v) frames.e1[3 * v + 2] = 1.0;
  std::vector<double> dir(3 * nv, 0.0);
  for (std::size_t v = 0; v < nv; ++v) dir[3 * v] = 1.0;
  std::vector<Saliency> saliency(nv, Saliency::surface);
  std::vector<std::uint8_t> raw(nv, 0);
  const std::uint32_t row[3] = {at(-0.4, 0.0), at(-0.2, 0.0), at(0.0, 0.0)};
  for (std::uint32_t v : row) raw[v] = kFeatureGap;
  const std::uint32_t alone = at(0.6, 0.6), across = at(-0.2, 0.2), corner = at(-0.6, -0.6);
  raw[alone] = kFeatureGap, raw[across] = kFeatureSign, raw[corner] = kFeatureSharp;
  saliency[corner] = Saliency::corner;
  const RingAdjacency ring = ring_adjacency(m, 1);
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

}  // namespace
}  // namespace fl
