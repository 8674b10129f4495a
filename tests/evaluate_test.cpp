// The evaluator on lines whose answer is known by construction.
#include "featurelines/evaluate.h"

#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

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

TEST(Evaluate, IdenticalLinesArePerfect) {
  const fl::GeneratedMesh m = fl::generate_part("revolved");
  const auto r = fl::evaluate_lines(m.truth, m.truth, m.mean_edge_length);
  EXPECT_DOUBLE_EQ(r.recall, 1.0);
  EXPECT_DOUBLE_EQ(r.precision, 1.0);
  EXPECT_DOUBLE_EQ(r.f1, 1.0);
  EXPECT_DOUBLE_EQ(r.kind_accuracy, 1.0);
  EXPECT_NEAR(r.mean_distance, 0.0, 1e-12);
  EXPECT_NEAR(r.p95_distance, 0.0, 1e-12);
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
}

}  // namespace
