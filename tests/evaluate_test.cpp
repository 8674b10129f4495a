// The evaluator on lines whose answer is known by construction.
#include "featurelines/evaluate.h"

#include <gtest/gtest.h>

#include <tbb/global_control.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>

#include "featurelines/errors.h"
#include "featurelines/generate.h"

namespace {

using fl::FeatureLine;
using fl::LineCause;
using fl::LineKind;

FeatureLine straight(Eigen::Vector3d a, Eigen::Vector3d b, int n, LineCause cause = LineCause::sharp,
                     LineKind kind = LineKind::convex) {
  FeatureLine l;
  l.cause = cause;
  l.c0 = cause == LineCause::sharp;
  l.kind = kind;
  for (int k = 0; k <= n; ++k) l.points.push_back(a + (b - a) * (static_cast<double>(k) / n));
  return l;
}

FeatureLine arc(double radius, double from, double to, int n, bool closed = false) {
  FeatureLine l;
  l.closed = closed;
  const int points = closed ? n : n + 1;  // a closed line does not repeat its first point
  for (int k = 0; k < points; ++k) {
    const double t = from + (to - from) * k / n;
    l.points.emplace_back(radius * std::cos(t), radius * std::sin(t), 0.0);
  }
  return l;
}

TEST(Evaluate, IdenticalLinesArePerfect) {
  const fl::GeneratedMesh m = fl::generate_part("revolved");
  const auto r = fl::evaluate_lines(m.truth, m.truth, m.mean_edge_length);
  EXPECT_DOUBLE_EQ(r.recall, 1.0);
  EXPECT_DOUBLE_EQ(r.precision, 1.0);
  EXPECT_DOUBLE_EQ(r.f1, 1.0);
  EXPECT_DOUBLE_EQ(r.kind_accuracy, 1.0);
  EXPECT_NEAR(r.mean_distance, 0.0, 1e-12);
  EXPECT_NEAR(r.p50_distance, 0.0, 1e-12);
  EXPECT_NEAR(r.p95_distance, 0.0, 1e-12);
  // Every curve found whole by its own line, and by no other.
  EXPECT_NEAR(r.integrity, 1.0, 1e-12);
  EXPECT_NEAR(r.integrity_worst, 1.0, 1e-12);
  EXPECT_EQ(r.n_curves, m.truth.size());
  EXPECT_EQ(r.matched_lines, m.truth.size());
  EXPECT_EQ(r.unmatched_lines, 0u);
  EXPECT_DOUBLE_EQ(r.lines_per_curve, 1.0);
  EXPECT_DOUBLE_EQ(r.matched_lines_mean, 1.0);
  EXPECT_NEAR(r.length_ratio, 1.0, 1e-12);
  for (std::size_t k = 0; k < m.truth.size(); ++k) {
    EXPECT_EQ(r.per_curve[k].best_line, static_cast<int>(k));
    EXPECT_EQ(r.per_curve[k].matched_lines, 1);
    EXPECT_NEAR(r.per_curve[k].length_ratio, 1.0, 1e-12);
  }
  double len = 0;
  for (const auto& l : m.truth) len += fl::polyline_length(l);
  EXPECT_NEAR(r.truth_length, len, 1e-9 * len);
  EXPECT_NEAR(r.extracted_length, len, 1e-9 * len);
  for (auto c : {LineCause::sharp, LineCause::gap, LineCause::orthogonal})
    EXPECT_DOUBLE_EQ(r.per_cause[static_cast<int>(c)].recall, 1.0);
  EXPECT_TRUE(std::isnan(r.per_cause[static_cast<int>(LineCause::sign)].recall));
}

TEST(Evaluate, PerCurveRecallNamesTheMissedCurve) {
  // Two truth segments; the lines cover the first fully and the second over 0.4 of its length.
  const double e = 0.1;
  const auto a = straight({0, 0, 0}, {5, 0, 0}, 50), b = straight({0, 3, 0}, {5, 3, 0}, 50);
  const auto la = straight({0, 0, 0}, {5, 0, 0}, 10), lb = straight({0, 3, 0}, {2, 3, 0}, 10);
  const auto r = fl::evaluate_lines({a, b}, {la, lb}, e);
  ASSERT_EQ(r.per_curve.size(), 2u);
  EXPECT_NEAR(r.per_curve[0].recall, 1.0, 1e-9);
  // Found up to τ = 1.5 ē past the end of the partial line: (2 + 0.15) / 5.
  EXPECT_NEAR(r.per_curve[1].recall, 2.15 / 5.0, 0.01);
  EXPECT_NEAR(r.per_curve[1].truth_length, 5.0, 1e-9);
  const auto j = nlohmann::json::parse(fl::evaluation_json(r));
  ASSERT_EQ(j["per_curve"].size(), 2u);
  EXPECT_NEAR(j["per_curve"][1]["recall"].get<double>(), r.per_curve[1].recall, 1e-12);
}

TEST(Evaluate, ShiftedByTwoEdgesIsMissedAtTauOneAndAHalf) {
  const double e = 0.1;
  const auto t = straight({0, 0, 0}, {5, 0, 0}, 50);
  const auto l = straight({0, 2 * e, 0}, {5, 2 * e, 0}, 7);
  const auto r = fl::evaluate_lines({t}, {l}, e);
  EXPECT_DOUBLE_EQ(r.recall, 0.0);
  EXPECT_DOUBLE_EQ(r.precision, 0.0);
  EXPECT_NEAR(r.mean_distance, 2.0, 1e-9);
  EXPECT_NEAR(r.p95_distance, 2.0, 1e-9);
  EXPECT_TRUE(std::isnan(r.kind_accuracy));
  // With τ = 2.5 the same shift is found everywhere.
  fl::EvaluateParams p;
  p.tau = 2.5;
  const auto r2 = fl::evaluate_lines({t}, {l}, e, p);
  EXPECT_DOUBLE_EQ(r2.recall, 1.0);
  EXPECT_DOUBLE_EQ(r2.precision, 1.0);
}

TEST(Evaluate, HalfTheTruthMissingHalvesRecall) {
  const double e = 0.05;
  const auto t = straight({0, 0, 0}, {4, 0, 0}, 80);
  const auto l = straight({0, 0, 0}, {2, 0, 0}, 13);
  const auto r = fl::evaluate_lines({t}, {l}, e);
  // The truth within τ beyond the end point also counts: 2 + 1.5·ē out of 4.
  EXPECT_NEAR(r.recall, (2.0 + 1.5 * e) / 4.0, 0.1 * e / 4.0);
  EXPECT_DOUBLE_EQ(r.precision, 1.0);
  // Two truth curves of which one is found: recall 0.5 by length, per cause.
  const auto g = straight({0, 3, 0}, {4, 3, 0}, 40, LineCause::gap);
  const auto r2 = fl::evaluate_lines({t, g}, {t}, e);
  EXPECT_NEAR(r2.recall, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(r2.per_cause[static_cast<int>(LineCause::sharp)].recall, 1.0);
  EXPECT_DOUBLE_EQ(r2.per_cause[static_cast<int>(LineCause::gap)].recall, 0.0);
  EXPECT_NEAR(r2.per_cause[static_cast<int>(LineCause::gap)].truth_length, 4.0, 1e-12);
}

TEST(Evaluate, WrongKindAndExtraLines) {
  const double e = 0.1;
  const auto t = straight({0, 0, 0}, {3, 0, 0}, 30, LineCause::gap, LineKind::convex);
  auto l = t;
  l.kind = LineKind::concave;
  const auto r = fl::evaluate_lines({t}, {l}, e);
  EXPECT_DOUBLE_EQ(r.recall, 1.0);
  EXPECT_DOUBLE_EQ(r.kind_accuracy, 0.0);
  // A spurious line of the same length far away: precision 0.5, distances split.
  const auto far = straight({0, 10, 0}, {3, 10, 0}, 3);
  const auto r2 = fl::evaluate_lines({t}, {t, far}, e);
  EXPECT_NEAR(r2.precision, 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(r2.kind_accuracy, 1.0);
  EXPECT_NEAR(r2.mean_distance, 50.0, 1e-9);  // half at 0, half at 100 ē
  EXPECT_NEAR(r2.p95_distance, 100.0, 1e-9);
}

TEST(Evaluate, ScaleInvariantAndJson) {
  fl::GeneratedMesh m = fl::generate_part("inflection");
  auto shifted = m.truth;
  for (auto& l : shifted)
    for (auto& p : l.points) p.z() += 1.0 * m.mean_edge_length;
  const auto a = fl::evaluate_lines(m.truth, shifted, m.mean_edge_length);
  auto big_t = m.truth, big_l = shifted;
  for (auto* set : {&big_t, &big_l})
    for (auto& l : *set)
      for (auto& p : l.points) p *= 1000.0;
  const auto b = fl::evaluate_lines(big_t, big_l, 1000.0 * m.mean_edge_length);
  EXPECT_NEAR(a.recall, b.recall, 1e-9);
  EXPECT_NEAR(a.precision, b.precision, 1e-9);
  EXPECT_NEAR(a.mean_distance, b.mean_distance, 1e-9);
  EXPECT_LE(a.mean_distance, 1.0 + 1e-9);
  const auto j = nlohmann::json::parse(fl::evaluation_json(a));
  EXPECT_EQ(j["format"], "featurelines.evaluation/1");
  EXPECT_NEAR(j["recall"].get<double>(), a.recall, 1e-15);
  EXPECT_TRUE(j["per_cause"]["orthogonal"]["recall"].is_null());
  EXPECT_THROW(fl::evaluate_lines(m.truth, shifted, 0.0), fl::InvalidInput);
}

TEST(Evaluate, LinesJsonRoundTrip) {
  const fl::GeneratedMesh m = fl::generate_part("inflection");
  const auto t = fl::parse_lines_json(fl::truth_json_string(fl::truth_file(m, "test")), "mem");
  EXPECT_EQ(t.source, "test");
  EXPECT_DOUBLE_EQ(t.mean_edge_length, m.mean_edge_length);
  ASSERT_EQ(t.curves.size(), m.truth.size());
  for (std::size_t k = 0; k < t.curves.size(); ++k) {
    EXPECT_EQ(t.curves[k].cause, m.truth[k].cause);
    EXPECT_EQ(t.curves[k].kind, m.truth[k].kind);
    EXPECT_EQ(t.curves[k].closed, m.truth[k].closed);
    EXPECT_EQ(t.curves[k].points, m.truth[k].points);  // shortest round-trip doubles
  }
  const auto l = fl::parse_lines_json(fl::lines_json_string(m.truth), "mem");
  EXPECT_EQ(l.curves.size(), m.truth.size());
  const fl::GeneratedMesh torus = fl::generate_torus();
  const auto tt = fl::parse_lines_json(fl::truth_json_string(fl::truth_file(torus, "t")), "mem");
  EXPECT_TRUE(tt.curves.empty());
  EXPECT_EQ(tt.mean_curvature, torus.mean_curvature);
  EXPECT_EQ(tt.gaussian_curvature, torus.gaussian_curvature);
  EXPECT_THROW(fl::parse_lines_json("{\"format\": \"other\"}", "x"), fl::InvalidInput);
  EXPECT_THROW(fl::parse_lines_json("{\"format\": \"featurelines.lines/1\", \"lines\": "
                                    "[{\"points\": [[0, 0]]}]}", "x"),
               fl::InvalidInput);
  EXPECT_THROW(fl::parse_lines_json("not json", "x"), fl::InvalidInput);
  // A number beyond double (nlohmann's out_of_range, not a parse_error) and an unknown kind or
  // cause are bad input naming the file and the curve, not an internal error.
  auto message = [](const std::string& text) {
    try {
      fl::parse_lines_json(text, "f.json");
    } catch (const fl::InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("{\"format\": \"featurelines.lines/1\", \"faces\": 1e999, \"lines\": []}").find("f.json: not valid JSON"),
            std::string::npos);
  const std::string bad_kind = message(
      "{\"format\": \"featurelines.lines/1\", \"lines\": [{\"kind\": \"x\", \"points\": [[0, 0, 0], [1, 0, 0]]}]}");
  EXPECT_NE(bad_kind.find("f.json: curve 0: unknown line kind 'x'"), std::string::npos) << bad_kind;
  const std::string bad_cause = message(
      "{\"format\": \"featurelines.lines/1\", \"lines\": [{\"cause\": \"x\", \"points\": [[0, 0, 0], [1, 0, 0]]}]}");
  EXPECT_NE(bad_cause.find("f.json: curve 0: unknown line cause 'x'"), std::string::npos) << bad_cause;
}

// ---- Integrity, matched lines, length ratio, distance percentiles (issue 10) ----------------
// e = 0.1 and τ = 1.5 ē = 0.15 throughout: a truth segment of length 6 is 60 ē.

TEST(EvaluateIntegrity, OneExactLineIsWhole) {
  const double e = 0.1;
  const auto t = straight({0, 0, 0}, {6, 0, 0}, 60);
  const auto r = fl::evaluate_lines({t}, {straight({0, 0, 0}, {6, 0, 0}, 7)}, e);
  ASSERT_EQ(r.per_curve.size(), 1u);
  EXPECT_NEAR(r.per_curve[0].integrity, 1.0, 1e-12);
  EXPECT_EQ(r.per_curve[0].best_line, 0);
  EXPECT_EQ(r.per_curve[0].matched_lines, 1);
  EXPECT_NEAR(r.per_curve[0].length_ratio, 1.0, 1e-12);
  EXPECT_NEAR(r.integrity, 1.0, 1e-12);
  EXPECT_NEAR(r.integrity_worst, 1.0, 1e-12);
  EXPECT_EQ(r.integrity_worst_curve, 0);
  EXPECT_EQ(r.n_lines, 1u);
  EXPECT_EQ(r.matched_lines, 1u);
  EXPECT_EQ(r.unmatched_lines, 0u);
  EXPECT_DOUBLE_EQ(r.lines_per_curve, 1.0);
  EXPECT_NEAR(r.length_ratio, 1.0, 1e-12);
}

TEST(EvaluateIntegrity, ThreeThirdsCoverAThirdEachWithThreeLines) {
  const double e = 0.1, tau = 1.5 * e;
  const auto t = straight({0, 0, 0}, {6, 0, 0}, 60);
  const auto r = fl::evaluate_lines(
      {t}, {straight({0, 0, 0}, {2, 0, 0}, 5), straight({2, 0, 0}, {4, 0, 0}, 5), straight({4, 0, 0}, {6, 0, 0}, 5)},
      e);
  // Recall is perfect; the best single line is the middle third, which also covers τ of the
  // truth past each of its two ends: (2 + 2τ) / 6. The outer thirds cover (2 + τ) / 6.
  EXPECT_DOUBLE_EQ(r.recall, 1.0);
  EXPECT_NEAR(r.per_curve[0].integrity, (2 + 2 * tau) / 6, 0.002);
  EXPECT_EQ(r.per_curve[0].best_line, 1);
  EXPECT_EQ(r.per_curve[0].matched_lines, 3);
  EXPECT_NEAR(r.per_curve[0].length_ratio, 1.0, 1e-9);
  EXPECT_NEAR(r.integrity, (2 + 2 * tau) / 6, 0.002);
  EXPECT_EQ(r.matched_lines, 3u);
  EXPECT_DOUBLE_EQ(r.lines_per_curve, 3.0);
  EXPECT_DOUBLE_EQ(r.matched_lines_mean, 3.0);
  EXPECT_NEAR(r.length_ratio, 1.0, 1e-9);
}

TEST(EvaluateIntegrity, ParallelDuplicateDoublesTheLengthRatio) {
  const double e = 0.1;
  const auto t = straight({0, 0, 0}, {6, 0, 0}, 60);
  const auto r =
      fl::evaluate_lines({t}, {straight({0, 0, 0}, {6, 0, 0}, 9), straight({0, 0.5 * e, 0}, {6, 0.5 * e, 0}, 11)}, e);
  EXPECT_DOUBLE_EQ(r.recall, 1.0);
  EXPECT_DOUBLE_EQ(r.precision, 1.0);  // both lines are within τ: precision cannot see it
  EXPECT_NEAR(r.per_curve[0].integrity, 1.0, 1e-12);
  EXPECT_EQ(r.per_curve[0].matched_lines, 2);
  EXPECT_NEAR(r.per_curve[0].length_ratio, 2.0, 1e-9);
  EXPECT_NEAR(r.length_ratio, 2.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.lines_per_curve, 2.0);
  EXPECT_NEAR(r.p95_distance, 0.5, 1e-9);
}

// A zig-zag between y = ±a with vertices every dx: each piece is sqrt(dx² + 4a²) long for dx
// of truth, and its distance to the truth is uniform in [0, a] along its length.
FeatureLine zigzag(double length, double dx, double a) {
  FeatureLine l;
  const int n = static_cast<int>(std::lround(length / dx));
  for (int k = 0; k <= n; ++k) l.points.emplace_back(k * dx, k % 2 ? -a : a, 0.0);
  return l;
}

TEST(EvaluateIntegrity, ZigZagLengthRatioAndDistances) {
  const double e = 0.1;
  fl::EvaluateParams p;
  p.step = 0.02;  // finer samples for the percentiles
  const auto t = straight({0, 0, 0}, {6, 0, 0}, 60);
  for (const double dx : {1.0 * e, 0.5 * e}) {
    const double a = 0.5 * e;
    const auto r = fl::evaluate_lines({t}, {zigzag(6, dx, a)}, e, p);
    const double ratio = std::sqrt(dx * dx + 4 * a * a) / dx;  // √2 and √5
    EXPECT_NEAR(r.per_curve[0].length_ratio, ratio, 1e-9) << dx;
    EXPECT_NEAR(r.length_ratio, ratio, 1e-9) << dx;
    EXPECT_NEAR(r.per_curve[0].integrity, 1.0, 1e-12) << dx;
    EXPECT_EQ(r.per_curve[0].matched_lines, 1) << dx;  // it runs along the truth, however ragged
    EXPECT_DOUBLE_EQ(r.precision, 1.0);
    // Quantiles of a sampled distance: within a sample's spread (a/50) of the exact ones.
    EXPECT_NEAR(r.mean_distance, 0.25, 0.002) << dx;  // a/2 in ē
    EXPECT_NEAR(r.p50_distance, 0.25, 0.01) << dx;
    EXPECT_NEAR(r.p95_distance, 0.475, 0.01) << dx;  // 0.95 a
  }
}

TEST(EvaluateIntegrity, ClosedCircle) {
  const double e = 0.1, tau = 1.5 * e, pi = std::numbers::pi;
  const auto t = arc(1.0, 0, 2 * pi, 240, true);  // circumference 2π = 62.8 ē
  const double t_len = 240 * 2 * std::sin(pi / 240);
  // One closed line with other vertices and another start: whole.
  auto whole = arc(1.0, 0.37, 0.37 + 2 * pi, 170, true);
  const auto r = fl::evaluate_lines({t}, {whole}, e);
  EXPECT_NEAR(r.per_curve[0].integrity, 1.0, 1e-12);
  EXPECT_EQ(r.per_curve[0].matched_lines, 1);
  EXPECT_NEAR(r.per_curve[0].length_ratio, 170 * 2 * std::sin(pi / 170) / t_len, 1e-9);
  // The same line open (its closing segment missing) leaves a gap of one segment, 2π/170 =
  // 0.37 ē: shorter than 2τ, so still covered from its two ends.
  whole.closed = false;
  const auto open = fl::evaluate_lines({t}, {whole}, e);
  EXPECT_NEAR(open.per_curve[0].integrity, 1.0, 1e-12);
  EXPECT_EQ(open.per_curve[0].matched_lines, 1);
  // An open arc with a gap of 0.5 (5 ē): covers 2π − 0.5 + 2τ.
  const auto gapped = fl::evaluate_lines({t}, {arc(1.0, 1.0, 1.0 + 2 * pi - 0.5, 200)}, e);
  EXPECT_NEAR(gapped.per_curve[0].integrity, (2 * pi - 0.5 + 2 * tau) / (2 * pi), 0.002);
  EXPECT_NEAR(gapped.per_curve[0].recall, (2 * pi - 0.5 + 2 * tau) / (2 * pi), 0.002);
  EXPECT_EQ(gapped.per_curve[0].matched_lines, 1);
  // Two halves meeting end to end: the best covers π + 2τ, two lines.
  const auto halves = fl::evaluate_lines({t}, {arc(1.0, 0, pi, 100), arc(1.0, pi, 2 * pi, 100)}, e);
  EXPECT_NEAR(halves.per_curve[0].integrity, (pi + 2 * tau) / (2 * pi), 0.002);
  EXPECT_DOUBLE_EQ(halves.per_curve[0].recall, 1.0);
  EXPECT_EQ(halves.per_curve[0].matched_lines, 2);
  EXPECT_NEAR(halves.per_curve[0].length_ratio, 1.0, 1e-4);
}

TEST(EvaluateIntegrity, OneLineThroughACornerCoversBothCurves) {
  const double e = 0.1;
  const auto a = straight({0, 0, 0}, {5, 0, 0}, 50), b = straight({5, 0, 0}, {5, 5, 0}, 50);
  FeatureLine l = straight({0, 0, 0}, {5, 0, 0}, 4);
  for (const auto& q : straight({5, 0, 0}, {5, 5, 0}, 3).points)
    if (q != l.points.back()) l.points.push_back(q);
  const auto r = fl::evaluate_lines({a, b}, {l}, e);
  for (int k = 0; k < 2; ++k) {
    EXPECT_NEAR(r.per_curve[k].integrity, 1.0, 1e-12) << k;
    EXPECT_EQ(r.per_curve[k].best_line, 0) << k;
    EXPECT_EQ(r.per_curve[k].matched_lines, 1) << k;
    EXPECT_NEAR(r.per_curve[k].length_ratio, 1.0, 1e-9) << k;
  }
  EXPECT_EQ(r.matched_lines, 1u);               // one line ...
  EXPECT_DOUBLE_EQ(r.lines_per_curve, 0.5);     // ... for two curves
  EXPECT_DOUBLE_EQ(r.matched_lines_mean, 1.0);  // each curve has one line on it
  EXPECT_NEAR(r.length_ratio, 1.0, 1e-9);
}

TEST(EvaluateIntegrity, LineThroughAJunctionMatchesOnlyItsOwnCurve) {
  // A T junction: truth A along x, truth B up from A's middle. The line of B is 0.2 ē beside it
  // and runs on 1 ē across A; A's line is exact. Each curve has exactly its own line.
  const double e = 0.1;
  const auto a = straight({0, 0, 0}, {10, 0, 0}, 100), b = straight({5, 0, 0}, {5, 5, 0}, 50);
  const auto la = straight({0, 0, 0}, {10, 0, 0}, 10), lb = straight({5.02, -0.1, 0}, {5.02, 5, 0}, 10);
  const auto r = fl::evaluate_lines({a, b}, {la, lb}, e);
  EXPECT_EQ(r.per_curve[0].matched_lines, 1);
  EXPECT_EQ(r.per_curve[0].best_line, 0);
  EXPECT_EQ(r.per_curve[1].matched_lines, 1);
  EXPECT_EQ(r.per_curve[1].best_line, 1);
  EXPECT_NEAR(r.per_curve[0].integrity, 1.0, 1e-12);
  // B's line covers B from its foot (within τ of the line's side, 0.2 ē away) to the top.
  EXPECT_NEAR(r.per_curve[1].integrity, 1.0, 1e-12);
  EXPECT_EQ(r.matched_lines, 2u);
  EXPECT_EQ(r.unmatched_lines, 0u);
}

TEST(EvaluateIntegrity, TinyFragmentAndCrossingLineAreNotMatched) {
  const double e = 0.1, tau = 1.5 * e, pi = std::numbers::pi;
  const auto t = straight({0, 0, 0}, {6, 0, 0}, 60);
  const auto exact = straight({0, 0, 0}, {6, 0, 0}, 6);
  // A stray fragment of 1 ē lying 0.3 ē beside the truth, and a spurious line of 2 crossing it
  // at 60°: 2τ/sin 60° = 1.15·2τ of it lies within τ, but it runs along the truth for only
  // 2τ/tan 60° = 0.58·2τ.
  const auto fragment = straight({2, 0.3 * e, 0}, {2 + e, 0.3 * e, 0}, 1);
  const double c = std::cos(pi / 3), s = std::sin(pi / 3);
  const auto crossing = straight({4 - c, -s, 0}, {4 + c, s, 0}, 8);
  const auto r = fl::evaluate_lines({t}, {exact, fragment, crossing}, e);
  EXPECT_EQ(r.per_curve[0].matched_lines, 1);
  EXPECT_EQ(r.matched_lines, 1u);
  EXPECT_EQ(r.unmatched_lines, 2u);
  EXPECT_EQ(r.n_lines, 3u);
  EXPECT_DOUBLE_EQ(r.lines_per_curve, 1.0);
  EXPECT_NEAR(r.per_curve[0].integrity, 1.0, 1e-12);
  // Their length within τ still shows in the length ratio: (6 + e + 2τ/sin 60°) / 6.
  // (Sampled every 0.1 ē along the crossing line: ±0.02 of length at the two edges of the band.)
  EXPECT_NEAR(r.per_curve[0].length_ratio, (6 + e + 2 * tau / s) / 6, 0.004);
  // A fragment of 4 ē (> 2τ = 3 ē) along the truth is a second line on it.
  const auto piece = straight({2, 0.3 * e, 0}, {2 + 4 * e, 0.3 * e, 0}, 2);
  const auto r2 = fl::evaluate_lines({t}, {exact, piece}, e);
  EXPECT_EQ(r2.per_curve[0].matched_lines, 2);
  EXPECT_EQ(r2.unmatched_lines, 0u);
  // A truth curve shorter than 4τ is matched by a line along half of it.
  const auto shorty = straight({0, 0, 0}, {2 * e, 0, 0}, 2);
  const auto r3 = fl::evaluate_lines({shorty}, {straight({0, 0, 0}, {1.2 * e, 0, 0}, 1)}, e);
  EXPECT_EQ(r3.per_curve[0].matched_lines, 1);
}

TEST(EvaluateIntegrity, DistancePercentilesOfOffsetLines) {
  const double e = 0.1;
  const auto t = straight({0, 0, 0}, {5, 0, 0}, 50);
  const auto r = fl::evaluate_lines({t}, {straight({0, 0.7 * e, 0}, {5, 0.7 * e, 0}, 5)}, e);
  EXPECT_NEAR(r.p50_distance, 0.7, 1e-9);
  EXPECT_NEAR(r.p95_distance, 0.7, 1e-9);
  EXPECT_NEAR(r.mean_distance, 0.7, 1e-9);
  // 3/5 of the length at 0.4 ē, 2/5 at 1.0 ē: median 0.4, p95 1.0, mean 0.64.
  const auto r2 = fl::evaluate_lines(
      {t}, {straight({0, 0.4 * e, 0}, {3, 0.4 * e, 0}, 3), straight({3, -1.0 * e, 0}, {5, -1.0 * e, 0}, 2)}, e);
  EXPECT_NEAR(r2.p50_distance, 0.4, 1e-9);
  EXPECT_NEAR(r2.p95_distance, 1.0, 1e-9);
  EXPECT_NEAR(r2.mean_distance, 0.64, 1e-9);
}

TEST(EvaluateIntegrity, WorstCurveAndUndefinedValues) {
  const double e = 0.1, tau = 1.5 * e;
  const auto a = straight({0, 0, 0}, {6, 0, 0}, 60), b = straight({0, 3, 0}, {4, 3, 0}, 40);
  // A whole, B in two halves; length-weighted mean (6·1 + 4·(2 + τ)/4) / 10.
  const auto r = fl::evaluate_lines(
      {a, b}, {a, straight({0, 3, 0}, {2, 3, 0}, 2), straight({2, 3, 0}, {4, 3, 0}, 2)}, e);
  EXPECT_EQ(r.integrity_worst_curve, 1);
  EXPECT_NEAR(r.integrity_worst, (2 + tau) / 4, 0.002);
  EXPECT_NEAR(r.integrity, (6 + 2 + tau) / 10, 0.002);
  EXPECT_DOUBLE_EQ(r.matched_lines_mean, 1.5);
  EXPECT_DOUBLE_EQ(r.lines_per_curve, 1.5);
  // Nothing extracted: integrity 0, no lines; no truth: undefined.
  const auto none = fl::evaluate_lines({a}, {}, e);
  EXPECT_DOUBLE_EQ(none.integrity, 0.0);
  EXPECT_EQ(none.per_curve[0].best_line, -1);
  EXPECT_EQ(none.per_curve[0].matched_lines, 0);
  EXPECT_DOUBLE_EQ(none.length_ratio, 0.0);
  EXPECT_TRUE(std::isnan(none.p50_distance));
  const auto no_truth = fl::evaluate_lines({}, {a}, e);
  EXPECT_TRUE(std::isnan(no_truth.integrity));
  EXPECT_TRUE(std::isnan(no_truth.integrity_worst));
  EXPECT_EQ(no_truth.integrity_worst_curve, -1);
  EXPECT_TRUE(std::isnan(no_truth.length_ratio));
  EXPECT_EQ(no_truth.unmatched_lines, 1u);
  const auto j = nlohmann::json::parse(fl::evaluation_json(no_truth));
  EXPECT_TRUE(j["integrity"].is_null());
  EXPECT_TRUE(j["integrity_worst_curve"].is_null());
  EXPECT_EQ(j["unmatched_lines"], 1);
}

TEST(EvaluateIntegrity, JsonKeys) {
  const double e = 0.1;
  const auto t = straight({0, 0, 0}, {6, 0, 0}, 60);
  const auto r = fl::evaluate_lines({t}, {straight({0, 0, 0}, {3, 0, 0}, 3), straight({3, 0, 0}, {6, 0, 0}, 3)}, e);
  const auto j = nlohmann::json::parse(fl::evaluation_json(r));
  EXPECT_NEAR(j["integrity"].get<double>(), r.integrity, 1e-15);
  EXPECT_NEAR(j["integrity"].get<double>(), (3 + 1.5 * e) / 6, 0.002);
  EXPECT_NEAR(j["integrity_worst"].get<double>(), r.integrity_worst, 1e-15);
  EXPECT_EQ(j["integrity_worst_curve"], 0);
  EXPECT_EQ(j["curves"], 1);
  EXPECT_EQ(j["lines"], 2);
  EXPECT_EQ(j["matched_lines"], 2);
  EXPECT_EQ(j["unmatched_lines"], 0);
  EXPECT_DOUBLE_EQ(j["matched_lines_mean"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j["lines_per_curve"].get<double>(), 2.0);
  EXPECT_NEAR(j["length_ratio"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(j["p50_distance"].get<double>(), 0.0, 1e-12);
  const auto& c = j["per_curve"][0];
  EXPECT_NEAR(c["integrity"].get<double>(), r.per_curve[0].integrity, 1e-15);
  EXPECT_EQ(c["best_line"], r.per_curve[0].best_line);
  EXPECT_EQ(c["matched_lines"], 2);
  EXPECT_NEAR(c["length_ratio"].get<double>(), 1.0, 1e-9);
}

TEST(EvaluateIntegrity, SameForAnyThreadCount) {
  // Truth of a generated part against a jittered copy split into pieces: every new number is
  // bit-identical with one thread and with all.
  const fl::GeneratedMesh m = fl::generate_part("revolved");
  std::vector<FeatureLine> lines;
  for (const auto& c : m.truth) {
    FeatureLine piece = c;
    piece.closed = false;
    piece.points.clear();
    for (std::size_t k = 0; k < c.points.size(); ++k) {
      Eigen::Vector3d p = c.points[k];
      p.z() += 0.3 * m.mean_edge_length * std::sin(static_cast<double>(k));
      piece.points.push_back(p);
      if (k % 17 == 16) lines.push_back(piece), piece.points = {p};
    }
    if (piece.points.size() > 1) lines.push_back(piece);
  }
  auto run = [&] { return fl::evaluate_lines(m.truth, lines, m.mean_edge_length); };
  const auto all = run();
  fl::EvaluationResult one;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    one = run();
  }
  EXPECT_EQ(fl::evaluation_json(all), fl::evaluation_json(one));
  EXPECT_GT(all.lines_per_curve, 1.0);
  EXPECT_LT(all.integrity, 1.0);
}

}  // namespace
