// Line recall / precision / integrity against exact truth curves. Both sets are resampled at a
// fixed step so that every measure is a length integral (a line with many short segments does
// not weigh more than one with few long ones); nearest-segment queries go through a uniform
// bucket grid.
#include "featurelines/evaluate.h"

#include <tbb/parallel_for.h>

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <unordered_map>

#include "featurelines/errors.h"

namespace fl {

namespace {

struct Segment {
  Eigen::Vector3d a, b;
  std::uint32_t line;  // index of the polyline it belongs to
};

struct Sample {
  Eigen::Vector3d p;
  double weight;  // length it stands for
  std::uint32_t line;
  std::uint32_t segment;  // index of the segment it lies on
};

std::vector<Segment> segments_of(const std::vector<FeatureLine>& lines) {
  std::vector<Segment> out;
  for (std::size_t l = 0; l < lines.size(); ++l) {
    const auto& pts = lines[l].points;
    const auto id = static_cast<std::uint32_t>(l);
    if (pts.size() == 1) out.push_back({pts[0], pts[0], id});
    for (std::size_t k = 1; k < pts.size(); ++k) out.push_back({pts[k - 1], pts[k], id});
    if (lines[l].closed && pts.size() > 2) out.push_back({pts.back(), pts.front(), id});
  }
  return out;
}

// Midpoints of equal pieces no longer than step, each weighted by its piece length.
std::vector<Sample> samples_of(const std::vector<Segment>& segs, double step) {
  std::vector<Sample> out;
  for (std::size_t i = 0; i < segs.size(); ++i) {
    const Segment& s = segs[i];
    const double len = (s.b - s.a).norm();
    if (len == 0) continue;
    const auto n = static_cast<std::size_t>(std::max(1.0, std::ceil(len / step)));
    for (std::size_t k = 0; k < n; ++k)
      out.push_back({s.a + (s.b - s.a) * ((k + 0.5) / static_cast<double>(n)), len / n, s.line,
                     static_cast<std::uint32_t>(i)});
  }
  return out;
}

double point_segment(const Eigen::Vector3d& p, const Segment& s) {
  const Eigen::Vector3d d = s.b - s.a;
  const double dd = d.squaredNorm();
  const double t = dd > 0 ? std::clamp((p - s.a).dot(d) / dd, 0.0, 1.0) : 0.0;
  return (s.a + t * d - p).norm();
}

// Uniform grid of cell h; a segment is listed in every cell its bounding box touches.
class SegmentGrid {
 public:
  SegmentGrid(const std::vector<Segment>& segs, double h) : segs_(segs), h_(h) {
    lo_ = Eigen::Vector3d::Constant(std::numeric_limits<double>::max());
    hi_ = -lo_;
    for (const auto& s : segs) {
      lo_ = lo_.cwiseMin(s.a).cwiseMin(s.b);
      hi_ = hi_.cwiseMax(s.a).cwiseMax(s.b);
    }
    // Keep the cell count bounded for sets much larger than τ.
    if (!segs.empty()) {
      const Eigen::Vector3d ext = hi_ - lo_;
      while ((ext / h_).array().ceil().prod() > 8.0e6) h_ *= 2;
    }
    for (std::size_t i = 0; i < segs.size(); ++i) {
      const auto c0 = cell(segs[i].a.cwiseMin(segs[i].b)), c1 = cell(segs[i].a.cwiseMax(segs[i].b));
      for (auto x = c0[0]; x <= c1[0]; ++x)
        for (auto y = c0[1]; y <= c1[1]; ++y)
          for (auto z = c0[2]; z <= c1[2]; ++z) cells_[key({x, y, z})].push_back(static_cast<std::uint32_t>(i));
    }
  }

  // Distance to and index of the nearest segment (max() and UINT32_MAX when empty). With
  // max_ring ≥ 0 the search gives up after that ring and returns exact = false unless the
  // answer was already certain. With a radius > 0, the search also reaches every segment within
  // that radius and calls within(i) for each (possibly more than once: a segment is listed in
  // every cell its box touches) — integrity's "all lines within τ" at almost no extra cost,
  // since the nearest search visits the same cells anyway.
  struct Hit {
    double distance = std::numeric_limits<double>::max();
    std::uint32_t index = UINT32_MAX;
    bool exact = true;
  };
  Hit nearest(const Eigen::Vector3d& p, std::int64_t max_ring = -1) const {
    return nearest(p, max_ring, 0.0, [](std::uint32_t) {});
  }
  template <class F>
  Hit nearest(const Eigen::Vector3d& p, std::int64_t max_ring, double radius, F&& within) const {
    Hit h;
    if (segs_.empty()) return h;
    const auto c = cell(p);
    const auto lo = cell(lo_), hi = cell(hi_);
    // Rings before r0 hold no cell of the bounding box; rings after r1 hold none either.
    std::int64_t r0 = 0, r1 = 0;
    for (int k = 0; k < 3; ++k) {
      r0 = std::max({r0, lo[k] - c[k], c[k] - hi[k]});
      r1 = std::max({r1, c[k] - lo[k], hi[k] - c[k]});
    }
    auto visit = [&](std::int64_t x, std::int64_t y, std::int64_t z) {
      auto it = cells_.find(key({x, y, z}));
      if (it == cells_.end()) return;
      for (auto i : it->second) {
        const double d = point_segment(p, segs_[i]);
        if (d <= radius) within(i);
        if (d < h.distance || (d == h.distance && i < h.index)) {
          h.distance = d;
          h.index = i;
        }
      }
    };
    for (std::int64_t r = r0; r <= r1; ++r) {
      if (max_ring >= 0 && r > r0 + max_ring) {
        h.exact = false;
        return h;
      }
      const auto x0 = std::max(c[0] - r, lo[0]), x1 = std::min(c[0] + r, hi[0]);
      const auto y0 = std::max(c[1] - r, lo[1]), y1 = std::min(c[1] + r, hi[1]);
      const auto z0 = std::max(c[2] - r, lo[2]), z1 = std::min(c[2] + r, hi[2]);
      // Only the shell of ring r: whole z columns where x or y is on the shell, else its two
      // z faces.
      for (auto x = x0; x <= x1; ++x)
        for (auto y = y0; y <= y1; ++y) {
          if (std::abs(x - c[0]) == r || std::abs(y - c[1]) == r) {
            for (auto z = z0; z <= z1; ++z) visit(x, y, z);
          } else {
            if (c[2] - r >= z0) visit(x, y, c[2] - r);
            if (r > 0 && c[2] + r <= z1) visit(x, y, c[2] + r);
          }
        }
      // Cells beyond ring r are at least r·h away from p.
      const double reach = static_cast<double>(r) * h_;
      if (h.distance <= reach && reach >= radius) break;
    }
    return h;
  }

 private:
  std::array<std::int64_t, 3> cell(const Eigen::Vector3d& p) const {
    return {static_cast<std::int64_t>(std::floor(p.x() / h_)),
            static_cast<std::int64_t>(std::floor(p.y() / h_)),
            static_cast<std::int64_t>(std::floor(p.z() / h_))};
  }
  static std::uint64_t key(const std::array<std::int64_t, 3>& c) {
    // 21 bits per axis: ample for 8e6 cells around any origin.
    auto u = [](std::int64_t v) { return static_cast<std::uint64_t>(v) & 0x1fffffu; };
    return (u(c[0]) << 42) | (u(c[1]) << 21) | u(c[2]);
  }
  const std::vector<Segment>& segs_;
  double h_;
  Eigen::Vector3d lo_, hi_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

struct Match {
  double distance;        // in model units
  std::uint32_t nearest;  // line index in the other set (UINT32_MAX: none)
  std::uint32_t segment;  // segment index in the other set (UINT32_MAX: none)
};

// Fine grid (cell τ) for the near answers that decide recall and precision, coarse grid
// (cell 16τ) for far points, so that a spurious line far from the truth stays cheap.
struct SegmentIndex {
  SegmentIndex(const std::vector<Segment>& s, double tau) : segs(s), fine(s, tau), coarse(s, 16 * tau) {}
  const std::vector<Segment>& segs;
  SegmentGrid fine, coarse;
};

// With \p within, also lists for every sample the lines (of the other set) within tau of it.
std::vector<Match> match(const std::vector<Sample>& from, const SegmentIndex& to, double tau,
                         std::vector<std::vector<std::uint32_t>>* within = nullptr) {
  std::vector<Match> out(from.size());
  if (within) within->assign(from.size(), {});
  tbb::parallel_for(std::size_t{0}, from.size(), [&](std::size_t i) {
    std::vector<std::uint32_t>* v = within ? &(*within)[i] : nullptr;
    auto h = to.fine.nearest(from[i].p, 16, v ? tau : 0.0, [&](std::uint32_t s) {
      const std::uint32_t l = to.segs[s].line;
      if (v && std::find(v->begin(), v->end(), l) == v->end()) v->push_back(l);
    });
    // Not found within 16 rings of the fine grid: farther than τ, so nothing is within τ.
    if (!h.exact) h = to.coarse.nearest(from[i].p);
    out[i] = {h.distance, h.index == UINT32_MAX ? UINT32_MAX : to.segs[h.index].line, h.index};
  });
  return out;
}

// Smallest d whose cumulative weight reaches q of the total (pairs sorted by d, not empty).
double weighted_quantile(const std::vector<std::pair<double, double>>& sorted, double total, double q) {
  double acc = 0;
  for (const auto& [d, w] : sorted) {
    acc += w;
    if (acc >= q * total) return d;
  }
  return sorted.back().first;
}

std::uint64_t pair_key(std::uint32_t curve, std::uint32_t line) {
  return (static_cast<std::uint64_t>(curve) << 32) | line;
}

// |cos| of the angle between two segments; 1 when one has no direction (a truth curve with a
// repeated point), so that such a point never stops a line from matching.
double abs_cos(const Segment& s, const Segment& t) {
  const Eigen::Vector3d a = s.b - s.a, b = t.b - t.a;
  const double n = a.norm() * b.norm();
  return n > 0 ? std::abs(a.dot(b)) / n : 1.0;
}

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

}  // namespace

EvaluationResult evaluate_lines(const std::vector<FeatureLine>& truth,
                                const std::vector<FeatureLine>& lines, double mean_edge_length,
                                const EvaluateParams& params) {
  if (!(mean_edge_length > 0) || !std::isfinite(mean_edge_length))
    throw InvalidInput("evaluate: the mean edge length must be > 0 (store it in the truth file "
                       "or pass --edge-length)");
  if (!(params.tau > 0) || !std::isfinite(params.tau))
    throw InvalidInput("evaluate: tau must be > 0");
  if (!(params.step > 0) || !std::isfinite(params.step))
    throw InvalidInput("evaluate: step must be > 0");
  const double e = mean_edge_length, tau = params.tau * e;
  const double nan = std::numeric_limits<double>::quiet_NaN();

  const auto tseg = segments_of(truth), lseg = segments_of(lines);
  const auto tsam = samples_of(tseg, params.step * e), lsam = samples_of(lseg, params.step * e);
  const SegmentIndex tindex(tseg, tau), lindex(lseg, tau);
  // Integrity needs every line within τ of a truth sample, not only the nearest: where two
  // lines lie on one stretch (a duplicate, an overlap at a break) both cover it.
  std::vector<std::vector<std::uint32_t>> near_lines;
  const auto t2l = match(tsam, lindex, tau, &near_lines);
  const auto l2t = match(lsam, tindex, tau);

  EvaluationResult r;
  r.mean_edge_length = e;
  r.tau = params.tau;
  // Fixed-order sums: the same result for any thread count.
  double found = 0;
  std::array<double, 4> cause_len{}, cause_found{};
  std::vector<double> curve_len(truth.size(), 0.0), curve_found(truth.size(), 0.0);
  for (std::size_t i = 0; i < tsam.size(); ++i) {
    const auto c = static_cast<std::size_t>(truth[tsam[i].line].cause);
    r.truth_length += tsam[i].weight;
    cause_len[c] += tsam[i].weight;
    curve_len[tsam[i].line] += tsam[i].weight;
    if (t2l[i].distance <= tau) {
      found += tsam[i].weight;
      cause_found[c] += tsam[i].weight;
      curve_found[tsam[i].line] += tsam[i].weight;
    }
  }

  // (curve, line) → truth length of the curve within τ of the line; sums in sample order.
  std::unordered_map<std::uint64_t, double> cover;
  for (std::size_t i = 0; i < tsam.size(); ++i)
    for (const std::uint32_t l : near_lines[i]) cover[pair_key(tsam[i].line, l)] += tsam[i].weight;

  double correct = 0, kind_ok = 0, dist_sum = 0;
  // (curve, line) → the line's length within τ and nearest to the curve, projected on the
  // curve's direction: how far the line runs along the curve. A line crossing the curve at θ
  // has 2τ/sin θ of length within τ but only 2τ/tan θ along it.
  std::unordered_map<std::uint64_t, double> along;
  std::vector<double> curve_matched(truth.size(), 0.0);
  std::vector<std::pair<double, double>> dist;  // (distance in ē, weight)
  dist.reserve(lsam.size());
  for (std::size_t i = 0; i < lsam.size(); ++i) {
    const double w = lsam[i].weight;
    r.extracted_length += w;
    if (l2t[i].nearest == UINT32_MAX) continue;
    const double d = l2t[i].distance / e;
    dist.emplace_back(d, w);
    dist_sum += d * w;
    if (l2t[i].distance <= tau) {
      correct += w;
      if (lines[lsam[i].line].kind == truth[l2t[i].nearest].kind) kind_ok += w;
      curve_matched[l2t[i].nearest] += w;
      along[pair_key(l2t[i].nearest, lsam[i].line)] +=
          w * abs_cos(lseg[lsam[i].segment], tseg[l2t[i].segment]);
    }
  }
  r.recall = r.truth_length > 0 ? found / r.truth_length : nan;
  r.precision = r.extracted_length > 0 ? correct / r.extracted_length : nan;
  r.f1 = (std::isfinite(r.recall) && std::isfinite(r.precision) && r.recall + r.precision > 0)
             ? 2 * r.recall * r.precision / (r.recall + r.precision)
             : 0.0;
  r.kind_accuracy = correct > 0 ? kind_ok / correct : nan;
  for (std::size_t c = 0; c < 4; ++c)
    r.per_cause[c] = {cause_len[c], cause_len[c] > 0 ? cause_found[c] / cause_len[c] : nan};
  if (dist.empty() || r.extracted_length <= 0) {
    r.mean_distance = r.p50_distance = r.p95_distance = nan;
  } else {
    double total = 0;
    for (const auto& [d, w] : dist) total += w;
    r.mean_distance = dist_sum / total;
    std::sort(dist.begin(), dist.end());
    r.p50_distance = weighted_quantile(dist, total, 0.50);
    r.p95_distance = weighted_quantile(dist, total, 0.95);
  }

  // Per curve. The maps are read in any order, but every choice below is order-free (the
  // largest cover, ties to the lowest line index; counts).
  r.per_curve.resize(truth.size());
  std::vector<double> best_cover(truth.size(), 0.0);
  std::vector<std::uint32_t> best_line(truth.size(), UINT32_MAX);
  for (const auto& [k, len] : cover) {
    const auto c = static_cast<std::size_t>(k >> 32);
    const auto l = static_cast<std::uint32_t>(k & 0xffffffffu);
    if (len > best_cover[c] || (len == best_cover[c] && l < best_line[c])) best_cover[c] = len, best_line[c] = l;
  }
  // A line matches a curve when it runs along it for 2τ: a shorter fragment, or a line through
  // a junction or across the curve, does not make the curve "broken". Curves shorter than 4τ
  // (a short piece between two corners) need half their length.
  std::vector<int> matched(truth.size(), 0);
  std::vector<char> line_matched(lines.size(), 0);
  for (const auto& [k, len] : along) {
    const auto c = static_cast<std::size_t>(k >> 32);
    if (curve_len[c] > 0 && len >= std::min(2 * tau, 0.5 * curve_len[c])) {
      ++matched[c];
      line_matched[k & 0xffffffffu] = 1;
    }
  }
  // Σ best cover / Σ length over the curves in one order: exactly 1 when every curve is whole.
  double weighted_integrity = 0, integrity_length = 0;
  r.integrity_worst = nan;
  for (std::size_t k = 0; k < truth.size(); ++k) {
    CurveEvaluation& c = r.per_curve[k];
    c.truth_length = curve_len[k];
    if (!(curve_len[k] > 0)) {
      c.recall = c.integrity = c.length_ratio = nan;
      continue;
    }
    c.recall = curve_found[k] / curve_len[k];
    c.integrity = best_cover[k] / curve_len[k];
    c.best_line = best_line[k] == UINT32_MAX ? -1 : static_cast<int>(best_line[k]);
    c.matched_lines = matched[k];
    c.length_ratio = curve_matched[k] / curve_len[k];
    ++r.n_curves;
    weighted_integrity += best_cover[k];
    integrity_length += curve_len[k];
    r.matched_lines_mean += matched[k];
    if (!(c.integrity >= r.integrity_worst)) {  // also takes the first (NaN) value
      r.integrity_worst = c.integrity;
      r.integrity_worst_curve = static_cast<int>(k);
    }
  }
  r.n_lines = lines.size();
  r.matched_lines = static_cast<std::size_t>(std::count(line_matched.begin(), line_matched.end(), 1));
  r.unmatched_lines = r.n_lines - r.matched_lines;
  if (r.n_curves > 0) {
    r.integrity = weighted_integrity / integrity_length;
    r.matched_lines_mean /= static_cast<double>(r.n_curves);
    r.lines_per_curve = static_cast<double>(r.matched_lines) / static_cast<double>(r.n_curves);
    r.length_ratio = correct / r.truth_length;
  } else {
    r.integrity = r.matched_lines_mean = r.lines_per_curve = r.length_ratio = nan;
  }
  return r;
}

std::string evaluation_json(const EvaluationResult& r) {
  nlohmann::json j;
  j["format"] = "featurelines.evaluation/1";
  j["mean_edge_length"] = r.mean_edge_length;
  j["tau"] = r.tau;
  j["truth_length"] = r.truth_length;
  j["extracted_length"] = r.extracted_length;
  j["recall"] = number_or_null(r.recall);
  j["precision"] = number_or_null(r.precision);
  j["f1"] = number_or_null(r.f1);
  j["kind_accuracy"] = number_or_null(r.kind_accuracy);
  j["mean_distance"] = number_or_null(r.mean_distance);
  j["p50_distance"] = number_or_null(r.p50_distance);
  j["p95_distance"] = number_or_null(r.p95_distance);
  j["integrity"] = number_or_null(r.integrity);
  j["integrity_worst"] = number_or_null(r.integrity_worst);
  j["integrity_worst_curve"] =
      r.integrity_worst_curve >= 0 ? nlohmann::json(r.integrity_worst_curve) : nlohmann::json(nullptr);
  j["curves"] = r.n_curves;
  j["lines"] = r.n_lines;
  j["matched_lines"] = r.matched_lines;
  j["unmatched_lines"] = r.unmatched_lines;
  j["matched_lines_mean"] = number_or_null(r.matched_lines_mean);
  j["lines_per_curve"] = number_or_null(r.lines_per_curve);
  j["length_ratio"] = number_or_null(r.length_ratio);
  nlohmann::json pc = nlohmann::json::object();
  for (std::size_t c = 0; c < 4; ++c)
    pc[to_string(static_cast<LineCause>(c))] = {{"truth_length", r.per_cause[c].truth_length},
                                                {"recall", number_or_null(r.per_cause[c].recall)}};
  j["per_cause"] = std::move(pc);
  nlohmann::json curves = nlohmann::json::array();
  for (const CurveEvaluation& c : r.per_curve)
    curves.push_back({{"truth_length", c.truth_length},
                      {"recall", number_or_null(c.recall)},
                      {"integrity", number_or_null(c.integrity)},
                      {"best_line", c.best_line >= 0 ? nlohmann::json(c.best_line) : nlohmann::json(nullptr)},
                      {"matched_lines", c.matched_lines},
                      {"length_ratio", number_or_null(c.length_ratio)}});
  j["per_curve"] = std::move(curves);
  return j.dump(2) + "\n";
}

}  // namespace fl
