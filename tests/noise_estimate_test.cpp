// estimate_noise() and the auto-mode rule (noise_estimate.h, auto_mode.h) on generated parts of
// known noise, and resolve_params() with explicit overrides.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "featurelines/auto_mode.h"
#include "featurelines/errors.h"
#include "featurelines/generate.h"
#include "featurelines/noise_estimate.h"
#include "featurelines/parameters.h"

namespace fl {
namespace {

TriMesh part_mesh(const std::string& name, Tessellation tess, double noise, std::uint64_t seed,
                  double resolution = 16.0) {
  PartParams pp;
  pp.tess = tess;
  pp.seed = seed;
  pp.resolution = resolution;
  GeneratedMesh g = generate_part(name, pp);
  add_noise(g, noise, seed * 31 + 7);
  return build_mesh(g.positions, g.triangles);
}

TEST(NoiseEstimate, CleanPartsMeasureZeroAndAreCleanTessellations) {
  for (const std::string part : {"cube", "rounded-box", "revolved"})
    for (Tessellation tess : {Tessellation::aligned, Tessellation::irregular}) {
      const NoiseEstimate e = estimate_noise(part_mesh(part, tess, 0.0, 1));
      EXPECT_LT(e.level, 0.01) << part;
      // A clean tessellation fits exactly at most vertices: the auto rule's signature.
      EXPECT_GT(e.exact_fraction, 0.3) << part;
      EXPECT_EQ(choose_mode(e).path, "cad") << part;
    }
}

TEST(NoiseEstimate, RecoversTheGeneratorsNoiseLevelWithin25Percent) {
  // The generator's --noise F moves every vertex uniformly within a ball of F·ē: per-axis
  // standard deviation F/3, which the estimate reports as level = 3σ = F.
  for (const std::string part : {"cube", "rounded-box", "inflection", "revolved"})
    for (double f : {0.05, 0.1, 0.2, 0.3, 0.5})
      for (std::uint64_t seed : {1u, 2u}) {
        const NoiseEstimate e = estimate_noise(part_mesh(part, Tessellation::irregular, f, seed));
        EXPECT_NEAR(e.level, f, 0.25 * f) << part << " noise " << f << " seed " << seed;
        EXPECT_NEAR(e.sigma, f / 3.0, 0.25 * f / 3.0);
        EXPECT_EQ(e.exact_fraction, 0.0);  // noise never fits exactly
        EXPECT_EQ(choose_mode(e).path, "noisy") << part << " noise " << f;
      }
}

TEST(NoiseEstimate, FlatGridWithGaussianHeightsGivesItsSigma) {
  // A 60×60 grid of unit spacing with heights N(0, 0.02²) per vertex: σ = 0.02 ē (the edge
  // length of the grid is 1 along the axes, √2 on the diagonals: ē from the mesh itself).
  const int n = 60;
  std::vector<double> pos;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) pos.insert(pos.end(), {double(i), double(j), 0.0});
  std::vector<std::uint32_t> tri;
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const std::uint32_t a = j * n + i, b = a + 1, c = a + n, d = c + 1;
      tri.insert(tri.end(), {a, b, d, a, d, c});
    }
  TriMesh clean = build_mesh(pos, tri);
  const double sigma = 0.02 * clean.mean_edge_length;
  for (std::size_t v = 0; v < pos.size() / 3; ++v) pos[3 * v + 2] = sigma * gauss(rng);
  const NoiseEstimate e = estimate_noise(build_mesh(pos, tri));
  EXPECT_NEAR(e.sigma, 0.02, 0.003);
  EXPECT_NEAR(e.level, 0.06, 0.009);
  const NoiseEstimate c = estimate_noise(clean);
  EXPECT_EQ(c.level, 0.0);
  EXPECT_EQ(c.exact_fraction, 1.0);  // every interior vertex of a plane fits exactly
  EXPECT_EQ(c.coplanar_fraction, 1.0);
}

// A clean free-form surface with no flat part and no quadric piece: an icosphere (4
// subdivisions, 5120 faces) pushed radially to r = 1 + 0.2 sin 3θ sin 2φ. Its quadric fits
// leave the third-order terms in every residual (level 0.025, as much as a scan's noise); the
// cubic fits show the residual is geometry.
GeneratedMesh bumpy_sphere(double noise, std::uint64_t seed) {
  GeneratedMesh g = generate_sphere(1.0, 4);
  for (std::size_t v = 0; v < g.positions.size(); v += 3) {
    double* p = &g.positions[v];
    const double theta = std::atan2(p[1], p[0]), phi = std::acos(std::clamp(p[2], -1.0, 1.0));
    const double r = 1.0 + 0.2 * std::sin(3.0 * theta) * std::sin(2.0 * phi);
    for (int k = 0; k < 3; ++k) p[k] *= r;
  }
  add_noise(g, noise, seed);
  return g;
}

TEST(NoiseEstimate, CleanFreeFormSurfaceIsCadAndItsNoisyCopyIsNoisy) {
  const GeneratedMesh clean = bumpy_sphere(0.0, 1);
  NoiseEstimateParams quadric_only;
  quadric_only.geometry_ratio = 1e300;
  const NoiseEstimate q = estimate_noise(build_mesh(clean.positions, clean.triangles), quadric_only);
  EXPECT_GT(q.level, 0.015);  // the quadrics alone would take it for a scan
  EXPECT_LT(q.coplanar_fraction, 0.1);
  EXPECT_LT(q.exact_fraction, 0.1);
  const NoiseEstimate e = estimate_noise(build_mesh(clean.positions, clean.triangles));
  EXPECT_GT(e.cubic_ratio, 10.0);
  EXPECT_TRUE(e.cubic);
  EXPECT_LT(e.level, 0.005);
  EXPECT_EQ(choose_mode(e).path, "cad");
  for (double f : {0.05, 0.1})
    for (std::uint64_t seed : {1u, 2u}) {
      const GeneratedMesh g = bumpy_sphere(f, seed);
      const NoiseEstimate n = estimate_noise(build_mesh(g.positions, g.triangles));
      EXPECT_LT(n.cubic_ratio, 1.5) << f;  // noise: the two fits' variances agree
      EXPECT_NEAR(n.level, f, 0.25 * f) << "noise " << f << " seed " << seed;
      EXPECT_EQ(choose_mode(n).path, "noisy") << f;
    }
}

TEST(NoiseEstimate, SamplesAreCappedAndDeterministic) {
  const TriMesh m = part_mesh("rounded-box", Tessellation::irregular, 0.1, 3, 32.0);
  NoiseEstimateParams p;
  p.max_samples = 500;
  const NoiseEstimate a = estimate_noise(m, p), b = estimate_noise(m, p);
  EXPECT_LE(a.samples, 500u);
  EXPECT_GT(a.samples, 400u);
  EXPECT_EQ(a.level, b.level);
  EXPECT_NEAR(a.level, 0.1, 0.025);  // 500 samples still pin it
}

TEST(AutoMode, ResolveParamsChoosesThePathAndKeepsExplicitOverrides) {
  const TriMesh clean = part_mesh("cube", Tessellation::irregular, 0.0, 1);
  const TriMesh noisy = part_mesh("cube", Tessellation::irregular, 0.2, 1);
  ModeChoice c;
  ExtractParams p = resolve_params("auto", clean, {}, &c);
  EXPECT_EQ(c.path, "cad");
  EXPECT_FALSE(p.smooth);
  EXPECT_EQ(c.smoothing_iterations, 0);
  p = resolve_params("auto", noisy, {}, &c);
  EXPECT_EQ(c.path, "noisy");
  EXPECT_TRUE(p.smooth);
  EXPECT_EQ(c.smoothing_iterations, 10);
  EXPECT_EQ(c.ring, 2);
  // An explicit value wins over the choice, and the record says what ran.
  p = resolve_params("auto", noisy, {{"smooth_iterations", 4}}, &c);
  EXPECT_EQ(p.smoothing.iterations, 4);
  EXPECT_EQ(c.smoothing_iterations, 4);
  // A forced mode does not estimate.
  p = resolve_params("cad", noisy, {}, &c);
  EXPECT_EQ(c.path, "cad");
  EXPECT_FALSE(c.estimated);
  EXPECT_FALSE(p.smooth);
  EXPECT_THROW(resolve_params("fast", noisy, {}, &c), InvalidInput);
  EXPECT_THROW(resolve_params("auto", noisy, {{"ring", 9}}, &c), InvalidInput);
}

// apply_noise_rules(): crease_confirm_fraction and min_side_ratio are linear in the noise estimate between
// strong_noise_from and strong_noise_to, constant outside, and left alone on the CAD path or
// where it was given.
TEST(AutoMode, NoiseRulesAreLinearInTheNoiseEstimate) {
  ModeChoice c;
  c.path = "noisy";
  c.estimated = true;
  auto fraction = [&](double level, bool given = false) {
    ExtractParams p = ExtractParams::noisy();
    c.noise.level = level;
    apply_noise_rules(c, p, {given, false});
    return p.crease_confirm_fraction;
  };
  auto side_ratio = [&](double level, bool given = false) {
    ExtractParams p = ExtractParams::noisy();
    c.noise.level = level;
    apply_noise_rules(c, p, {false, given});
    return p.tracing.min_side_ratio;
  };
  const ExtractParams d = ExtractParams::noisy();
  const double lo = d.crease_confirm_fraction, hi = d.strong_noise_confirm_fraction;
  ASSERT_LT(lo, hi);
  EXPECT_DOUBLE_EQ(fraction(0.1), lo);
  EXPECT_DOUBLE_EQ(fraction(d.strong_noise_from), lo);
  EXPECT_DOUBLE_EQ(fraction(0.5 * (d.strong_noise_from + d.strong_noise_to)), 0.5 * (lo + hi));
  EXPECT_DOUBLE_EQ(fraction(d.strong_noise_to), hi);
  EXPECT_DOUBLE_EQ(fraction(1.2), hi);
  EXPECT_DOUBLE_EQ(fraction(1.2, true), lo);
  // min_side_ratio falls over the same ramp.
  const double side = d.tracing.min_side_ratio, side_strong = d.strong_noise_side_ratio;
  ASSERT_GT(side, side_strong);
  EXPECT_DOUBLE_EQ(side_ratio(0.2), side);
  EXPECT_DOUBLE_EQ(side_ratio(0.5 * (d.strong_noise_from + d.strong_noise_to)), 0.5 * (side + side_strong));
  EXPECT_DOUBLE_EQ(side_ratio(0.9), side_strong);
  EXPECT_DOUBLE_EQ(side_ratio(0.9, true), side);
  // The noisy path's parameters after the rules at a level, with the given overrides.
  auto ruled = [&](double level, NoiseRuleOverrides given) {
    ExtractParams p = ExtractParams::noisy();
    c.noise.level = level;
    apply_noise_rules(c, p, given);
    return p;
  };
  // gap_crease_min_piece rises over the same ramp (an integer: rounded).
  auto piece = [&](double level, bool given = false) {
    NoiseRuleOverrides g;
    g.crease_min_piece = given;
    return ruled(level, g).detection.gap_crease_min_piece;
  };
  const int piece_lo = d.detection.gap_crease_min_piece, piece_hi = d.strong_noise_crease_min_piece;
  ASSERT_LT(piece_lo, piece_hi);
  EXPECT_EQ(piece(0.2), piece_lo);
  EXPECT_EQ(piece(0.5 * (d.strong_noise_from + d.strong_noise_to)), (piece_lo + piece_hi + 1) / 2);
  EXPECT_EQ(piece(0.9), piece_hi);
  EXPECT_EQ(piece(0.9, true), piece_lo);
  // The inflection flank filter stops at flank_filter_max_noise (a step, not a ramp).
  auto flank = [&](double level, bool given = false) {
    NoiseRuleOverrides g;
    g.flank_filter = given;
    return ruled(level, g).detection.inflection_flank_filter;
  };
  ASSERT_TRUE(d.detection.inflection_flank_filter);
  EXPECT_TRUE(flank(0.1));
  EXPECT_TRUE(flank(0.99 * d.flank_filter_max_noise));
  EXPECT_FALSE(flank(d.flank_filter_max_noise));
  EXPECT_FALSE(flank(0.5));
  EXPECT_TRUE(flank(0.5, true));
  c.path = "cad";
  EXPECT_TRUE(flank(0.5));
  EXPECT_DOUBLE_EQ(fraction(1.2), lo);
  EXPECT_DOUBLE_EQ(side_ratio(1.2), side);
  EXPECT_EQ(piece(1.2), piece_lo);
  // Through resolve_params(): the rule runs after the overrides, an explicit fraction wins.
  const TriMesh noisy = part_mesh("cube", Tessellation::irregular, 0.5, 1);
  ModeChoice rc;
  ExtractParams p = resolve_params("auto", noisy, {}, &rc);
  ASSERT_EQ(rc.path, "noisy");
  EXPECT_GT(p.crease_confirm_fraction, lo);
  p = resolve_params("auto", noisy, {{"crease_confirm_fraction", 0.25}}, &rc);
  EXPECT_DOUBLE_EQ(p.crease_confirm_fraction, 0.25);
  p = resolve_params("auto", noisy, {{"strong_noise_confirm_fraction", 0}}, &rc);
  EXPECT_DOUBLE_EQ(p.crease_confirm_fraction, lo);
  p = resolve_params("auto", noisy, {{"min_side_ratio", 3}}, &rc);
  EXPECT_DOUBLE_EQ(p.tracing.min_side_ratio, 3.0);
  p = resolve_params("auto", noisy, {{"gap_crease_min_piece", 5}}, &rc);
  EXPECT_EQ(p.detection.gap_crease_min_piece, 5);
}

}  // namespace
}  // namespace fl

