// The polyline steps of line creation (issue 10): what turns chained representatives into one
// whole, smooth line per feature. docs/method.md (§3.3: lines) records each rule and its
// measured effect.
#include "featurelines/line_steps.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "detail/neighbourhood.h"
#include "featurelines/tracing.h"

namespace fl {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
// The largest hole (ē) bridge_gaps() joins between two C1 ends whatever their tangents, and the
// small corner hole of its corner rule: BridgeParams::snap_hole.
// Between two ends that look at each other (the representatives' link reach):
constexpr double kSnapReach = 3.5;
// An offset bridge (BridgeParams::offset_lateral): tangents parallel within 20°, each end
// looking at the other within 45°.
const double kOffsetCosFacing = std::cos(20.0 * std::numbers::pi / 180.0);
const double kOffsetCosAhead = std::cos(45.0 * std::numbers::pi / 180.0);
// A sign line between a convex and a concave gap line (drop_sign_lines_inside_gap_lines()):
// the farthest either boundary may lie, ē (a strip up to about twice as wide), and the share
// of the sign line's points that must lie between the two.
constexpr double kSandwichDistance = 2.5;
constexpr double kSandwichShare = 0.3;
// merge_unresolved_bands(): the longer line's points beyond the shorter one's ends or holes
// take the nearest moved point's offset up to this far along it (ē).
constexpr double kBandCarry = 10.0;
// ... turning by at most 120° (a right-angle corner reads up to ~105° on a noisy fillet loop;
// the corner rule of bridge_gaps() stops at max_turn_deg = 100°).
constexpr double kSnapCosTurn = -0.5;
// Overlap variants of an end reach back this far along its chain (ē).
constexpr double kOverlap = 2.5;

// One open chain end: its point and its outward unit tangent. A hooked end (hooked_ends())
// is the same end cut back by `cut` points to where it left its line.
struct End {
  std::uint32_t chain;
  int side;  // 0 = front, 1 = back
  Eigen::Vector3d point, tangent;
  std::size_t cut = 0;
  bool overlap = false;  // an overlap variant (bridge_gaps()): offered to the snaps only
};

// The outward tangent at one end: the principal direction of the points within `length` of
// arclength of it (a least-squares line, not the last segment, which noise turns), oriented
// from the inner points towards the end.
Eigen::Vector3d end_tangent(const LineChain& c, int side, double length) {
  const std::size_t n = c.points.size();
  if (n < 2) return side == 0 ? Eigen::Vector3d(-c.direction) : c.direction;
  auto at = [&](std::size_t k) -> const Eigen::Vector3d& { return side == 0 ? c.points[k] : c.points[n - 1 - k]; };
  std::size_t m = 1;
  double run = 0.0;
  while (m < n && run < length) run += (at(m) - at(m - 1)).norm(), ++m;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t k = 0; k < m; ++k) mean += at(k);
  mean /= double(m);
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < m; ++k) cov.noalias() += (at(k) - mean) * (at(k) - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  Eigen::Vector3d t = eig.eigenvectors().col(2);
  const Eigen::Vector3d outward = at(0) - at(m - 1);
  if (outward.squaredNorm() == 0.0) return c.direction;
  if (t.dot(outward) < 0.0) t = -t;
  return t.normalized();
}

std::vector<End> open_ends(const std::vector<LineChain>& chains, double tangent_length) {
  std::vector<End> ends;
  for (std::uint32_t i = 0; i < chains.size(); ++i) {
    const LineChain& c = chains[i];
    if (c.closed || c.points.empty()) continue;
    for (int s = 0; s < 2; ++s) {
      if (c.end_fixed[s]) continue;
      const Eigen::Vector3d t = end_tangent(c, s, tangent_length);
      if (t.squaredNorm() == 0.0) continue;
      ends.push_back({i, s, s == 0 ? c.points.front() : c.points.back(), t});
    }
  }
  return ends;
}

// The condition most of a chain's points satisfy (0 sharp, 1 gap, 2 orthogonal, 3 sign).
int dominant_cause(const LineChain& c) {
  if (c.c0) return 0;
  return 1 + static_cast<int>(std::max_element(c.votes.begin() + 1, c.votes.end()) - (c.votes.begin() + 1));
}

// Hashed grid of cubic cells for near-point queries (27 cells around a point).
class PointGrid {
 public:
  explicit PointGrid(double cell) : cell_(cell) {}
  void insert(const Eigen::Vector3d& p, std::uint32_t id) { cells_[key(p, 0, 0, 0)].push_back(id); }
  template <class Fn>
  void for_near(const Eigen::Vector3d& p, Fn&& fn) const {
    for (int dx = -1; dx <= 1; ++dx)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dz = -1; dz <= 1; ++dz) {
          const auto it = cells_.find(key(p, dx, dy, dz));
          if (it == cells_.end()) continue;
          for (std::uint32_t id : it->second) fn(id);
        }
  }

 private:
  std::uint64_t key(const Eigen::Vector3d& p, int dx, int dy, int dz) const {
    const auto c = [&](int k, int d) { return std::uint64_t(std::int64_t(std::floor(p[k] / cell_)) + d); };
    return (c(0, dx) * 73856093ull) ^ (c(1, dy) * 19349663ull) ^ (c(2, dz) * 83492791ull);
  }
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

// Inserts segment ab into a grid of cell `cell` as sample points at most cell/2 apart, so that
// a segment whose closest point lies within 0.75·cell of a query is found by for_near(): long
// segments (CAD tessellations) do not widen the cells of the whole grid.
void insert_segment(PointGrid& grid, const Eigen::Vector3d& a, const Eigen::Vector3d& b, double cell,
                    std::uint32_t id) {
  const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (0.5 * cell))));
  for (int i = 0; i <= n; ++i) grid.insert(a + (b - a) * (double(i) / n), id);
}

// A segment of a chain, by the chain's index.
struct ChainSegment {
  std::uint32_t chain;
  Eigen::Vector3d a, b;
};

// The segments of every chain that `take(index)` accepts (a closed chain with its closing
// segment), inserted into `grid` (cell size `cell`) by their index in the returned list.
template <class Take>
std::vector<ChainSegment> chain_segments(const std::vector<LineChain>& chains, PointGrid& grid, double cell,
                                         Take&& take) {
  std::vector<ChainSegment> segments;
  for (std::uint32_t g = 0; g < chains.size(); ++g) {
    if (!take(g)) continue;
    const LineChain& c = chains[g];
    const std::size_t n = c.points.size(), m = c.closed ? n : n - 1;
    for (std::size_t k = 0; k < m; ++k) {
      insert_segment(grid, c.points[k], c.points[(k + 1) % n], cell, static_cast<std::uint32_t>(segments.size()));
      segments.push_back({g, c.points[k], c.points[(k + 1) % n]});
    }
  }
  return segments;
}

// Closest point of segment ab to p, and its parameter.
Eigen::Vector3d closest_on_segment(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                   const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double dd = d.squaredNorm();
  const double t = dd > 0 ? std::clamp((p - a).dot(d) / dd, 0.0, 1.0) : 0.0;
  return a + t * d;
}

// Centripetal Catmull–Rom (α = 1/2) through pts, sampled densely.
std::vector<Eigen::Vector3d> catmull_rom(const std::vector<Eigen::Vector3d>& pts, bool closed,
                                         int samples_per_segment) {
  const std::size_t n = pts.size();
  if (n < 3) return pts;
  auto at = [&](long i) -> const Eigen::Vector3d& {
    if (closed) return pts[static_cast<std::size_t>((i % long(n) + long(n)) % long(n))];
    return pts[static_cast<std::size_t>(std::clamp(i, 0L, long(n) - 1))];
  };
  std::vector<Eigen::Vector3d> out;
  const long segments = closed ? long(n) : long(n) - 1;
  for (long i = 0; i < segments; ++i) {
    Eigen::Vector3d p0 = at(i - 1), p1 = at(i), p2 = at(i + 1), p3 = at(i + 2);
    if (!closed && i == 0) p0 = p1 + (p1 - p2);  // mirror the missing end point
    if (!closed && i == segments - 1) p3 = p2 + (p2 - p1);
    const double t0 = 0.0;
    const double t1 = t0 + std::sqrt(std::max((p1 - p0).norm(), 1e-12));
    const double t2 = t1 + std::sqrt(std::max((p2 - p1).norm(), 1e-12));
    const double t3 = t2 + std::sqrt(std::max((p3 - p2).norm(), 1e-12));
    for (int s = 0; s < samples_per_segment; ++s) {
      const double t = t1 + (t2 - t1) * s / samples_per_segment;
      const Eigen::Vector3d a1 = (t1 - t) / (t1 - t0) * p0 + (t - t0) / (t1 - t0) * p1;
      const Eigen::Vector3d a2 = (t2 - t) / (t2 - t1) * p1 + (t - t1) / (t2 - t1) * p2;
      const Eigen::Vector3d a3 = (t3 - t) / (t3 - t2) * p2 + (t - t2) / (t3 - t2) * p3;
      const Eigen::Vector3d b1 = (t2 - t) / (t2 - t0) * a1 + (t - t0) / (t2 - t0) * a2;
      const Eigen::Vector3d b2 = (t3 - t) / (t3 - t1) * a2 + (t - t1) / (t3 - t1) * a3;
      out.push_back((t2 - t) / (t2 - t1) * b1 + (t - t1) / (t2 - t1) * b2);
    }
  }
  if (!closed) out.push_back(pts.back());
  return out;
}

// Resamples a polyline at (about) equal arclength steps, keeping both end points.
std::vector<Eigen::Vector3d> resample(const std::vector<Eigen::Vector3d>& pts, bool closed,
                                      double spacing) {
  std::vector<Eigen::Vector3d> path = pts;
  if (closed && !pts.empty()) path.push_back(pts.front());
  double total = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) total += (path[i] - path[i - 1]).norm();
  if (path.size() < 2 || total <= 0.0) return pts;
  const int steps = std::max(closed ? 3 : 1, int(std::round(total / spacing)));
  const double step = total / steps;
  std::vector<Eigen::Vector3d> out{path.front()};
  double travelled = 0.0, next = step;
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double seg = (path[i] - path[i - 1]).norm();
    while (seg > 0 && next <= travelled + seg + 1e-12 && int(out.size()) < steps) {
      out.push_back(path[i - 1] + (path[i] - path[i - 1]) * ((next - travelled) / seg));
      next += step;
    }
    travelled += seg;
  }
  if (!closed) out.push_back(path.back());
  return out;
}

// Appends b to a (a's back meets b's front), with `between` inserted.
void append_chain(LineChain& a, const LineChain& b, const std::vector<Eigen::Vector3d>& between,
                  std::uint32_t between_hint) {
  for (const auto& p : between) a.points.push_back(p), a.hints.push_back(between_hint);
  a.points.insert(a.points.end(), b.points.begin(), b.points.end());
  a.hints.insert(a.hints.end(), b.hints.begin(), b.hints.end());
  for (int k = 0; k < 4; ++k) a.votes[k] += b.votes[k];
  a.end_fixed[1] = b.end_fixed[1];
  a.on_vertices = a.on_vertices && b.on_vertices;  // a corner point between lies on the surface
  a.sharp_edges_only = a.sharp_edges_only && b.sharp_edges_only;
}

void reverse_chain(LineChain& c) {
  std::reverse(c.points.begin(), c.points.end());
  std::reverse(c.hints.begin(), c.hints.end());
  std::swap(c.end_fixed[0], c.end_fixed[1]);
}

}  // namespace

double chain_length(const LineChain& chain) {
  double l = 0.0;
  for (std::size_t k = 1; k < chain.points.size(); ++k) l += (chain.points[k] - chain.points[k - 1]).norm();
  if (chain.closed && chain.points.size() > 2) l += (chain.points.front() - chain.points.back()).norm();
  return l;
}

// Ends that turn off their line just before they stop: a line that ran on along the band onto
// a blended corner patch (a rounded box's spherical corner, where the fillet boundaries' points
// continue diagonally for a few edges). Its tangent over the last few ē is the hook's, so its
// corner bridge is missed or goes through a wrong corner. For each open end whose points within
// hook_length of it leave the straight line fitted to the tangent_length before them (by more
// than ¾ ē at the end, turning by more than 10°), the end cut back to the last point on that
// line, with that line's direction, is offered as well. On the noisy rounded box the line runs
// on ~3 ē past the corner and drifts ~1 ē off its line onto the sphere (≈ 11°): with 1 ē and
// 25° integrity was 0.88 / worst 0.47 (5 seeds), with ¾ ē and 10° 0.95 / 0.68.
std::vector<End> hooked_ends(const std::vector<LineChain>& chains, double hook_length, double tangent_length,
                             double ebar) {
  std::vector<End> out;
  if (!(hook_length > 0.0)) return out;
  const double cos_hook = std::cos(10.0 * kDeg);
  for (std::uint32_t i = 0; i < chains.size(); ++i) {
    const LineChain& c = chains[i];
    if (c.closed || c.on_vertices) continue;
    const std::size_t n = c.points.size();
    for (int side = 0; side < 2; ++side) {
      if (c.end_fixed[side]) continue;
      auto at = [&](std::size_t k) -> const Eigen::Vector3d& { return side == 0 ? c.points[k] : c.points[n - 1 - k]; };
      // Arclength from the end; the window: from hook_length on, tangent_length long and at
      // least three points (representatives of an aligned mesh are ~2 ē apart).
      std::vector<double> acc(n, 0.0);
      for (std::size_t k = 1; k < n; ++k) acc[k] = acc[k - 1] + (at(k) - at(k - 1)).norm();
      std::size_t w0 = 0;
      while (w0 < n && acc[w0] < hook_length) ++w0;
      std::size_t w1 = w0;
      while (w1 < n && (acc[w1] <= hook_length + tangent_length || w1 - w0 < 3)) ++w1;
      if (w0 == 0 || w1 - w0 < 3) continue;
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (std::size_t k = w0; k < w1; ++k) mean += at(k);
      mean /= double(w1 - w0);
      Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
      for (std::size_t k = w0; k < w1; ++k) cov.noalias() += (at(k) - mean) * (at(k) - mean).transpose();
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
      Eigen::Vector3d t = eig.eigenvectors().col(2);
      if (t.dot(at(w0) - at(w1 - 1)) < 0.0) t = -t;
      auto lateral = [&](const Eigen::Vector3d& p) {
        const Eigen::Vector3d d = p - mean;
        return (d - d.dot(t) * t).norm();
      };
      // The window itself must be straight (a line, not a turn).
      bool straight = true;
      for (std::size_t k = w0; k < w1 && straight; ++k) straight = lateral(at(k)) <= 0.5 * ebar;
      if (!straight || lateral(at(0)) <= 0.75 * ebar) continue;
      // The last point, walking out from the window, still on the line.
      std::size_t k0 = w0;
      while (k0 > 0 && lateral(at(k0 - 1)) <= 0.5 * ebar) --k0;
      if (k0 == 0) continue;
      const Eigen::Vector3d hook = at(0) - at(k0);
      if (hook.norm() <= 0.0 || hook.normalized().dot(t) > cos_hook) continue;
      out.push_back({i, side, at(k0), t, k0});
    }
  }
  return out;
}

namespace {

// One pass of bridge_gaps(): every end is matched at most once, on the lengths the chains
// had before the pass.
std::size_t bridge_gaps_once(const TriMesh& mesh, std::vector<LineChain>& chains, double mean_edge_length,
                             const BridgeParams& params, const std::vector<double>* normals,
                             double max_normal_turn_deg) {
  const double ebar = mean_edge_length > 0 ? mean_edge_length : 1.0;
  std::vector<End> ends = open_ends(chains, params.tangent_length * ebar);
  if (ends.size() < 2) return 0;
  // Slots: one per open end; a hooked variant shares its end's slot (each end bridged once).
  const std::size_t n_slots = ends.size();
  std::vector<std::uint32_t> slot(ends.size());
  for (std::uint32_t i = 0; i < ends.size(); ++i) slot[i] = i;
  {
    std::vector<std::array<std::int64_t, 2>> slot_of(chains.size(), {-1, -1});
    for (std::uint32_t i = 0; i < ends.size(); ++i) slot_of[ends[i].chain][ends[i].side] = i;
    for (const End& h : hooked_ends(chains, params.hook_length * ebar, params.tangent_length * ebar, ebar)) {
      if (slot_of[h.chain][h.side] < 0) continue;
      ends.push_back(h);
      slot.push_back(static_cast<std::uint32_t>(slot_of[h.chain][h.side]));
    }
    // Overlap variants: every open C1 end of a chain ≥ corner_min_length, cut back point by
    // point over up to kOverlap of arclength (the end as if it had stopped there). A loop's
    // end that ran past its other end, or past the end of the next piece, snaps from where
    // it was level with it instead of turning back (noisy rounded box: loops whose two ends
    // lay 1.5-2.3 ē apart, one pointing away from the other).
    for (std::uint32_t i = 0; i < n_slots; ++i) {
      const End e = ends[i];
      const LineChain& c = chains[e.chain];
      if (c.c0 || chain_length(c) < params.corner_min_length * ebar) continue;
      LineChain trimmed = c;
      double run = 0.0;
      for (std::size_t k = 1; trimmed.points.size() > 3; ++k) {
        const Eigen::Vector3d gone = e.side == 0 ? trimmed.points.front() : trimmed.points.back();
        if (e.side == 0) trimmed.points.erase(trimmed.points.begin());
        else trimmed.points.pop_back();
        const Eigen::Vector3d now = e.side == 0 ? trimmed.points.front() : trimmed.points.back();
        run += (gone - now).norm();
        if (run > kOverlap * ebar) break;
        End v{e.chain, e.side, now, end_tangent(trimmed, e.side, params.tangent_length * ebar), k, true};
        if (v.tangent.squaredNorm() == 0.0) continue;
        ends.push_back(v);
        slot.push_back(i);
      }
    }
  }
  const double reach_max = std::max(params.reach_c0, params.reach_c1) * ebar;
  const double cos_straight = std::cos(params.straight_angle_deg * kDeg);
  const double cos_bend = std::cos(std::max(params.bend_angle_deg, params.straight_angle_deg) * kDeg);
  const double cos_turn = std::cos(params.max_turn_deg * kDeg);
  // C1 lines lie on a tangent-continuous surface: their normal turns smoothly along them
  // (TracingParams::c1_normal_turn_deg).
  const double cos_normal_turn =
      normals && max_normal_turn_deg > 0.0 ? std::cos(max_normal_turn_deg * kDeg) : -1.0;

  struct Candidate {
    double score;
    std::uint32_t a, b;           // indices into ends
    bool corner;
    Eigen::Vector3d corner_point = Eigen::Vector3d::Zero();  // where the two tangent rays meet
  };
  std::vector<Candidate> candidates;
  // Snaps: two C1 ends at most snap_hole apart that no straight or corner bridge joins (see
  // below), matched after those.
  std::vector<Candidate> snaps;
  // Offset bridges (BridgeParams::offset_lateral), matched last.
  std::vector<Candidate> offsets;
  PointGrid grid(reach_max);
  for (std::uint32_t i = 0; i < ends.size(); ++i) grid.insert(ends[i].point, i);
  std::vector<double> lengths(chains.size());
  for (std::size_t c = 0; c < chains.size(); ++c) lengths[c] = chain_length(chains[c]);
  // A bridge must run on the surface, not through the solid (a chord across a blended
  // corner, two lines on the two sides of a thin wall).
  auto on_surface = [&](const Eigen::Vector3d& p, std::uint32_t hint, double tolerance) {
    return (project_to_mesh(mesh, p, hint) - p).norm() <= tolerance;
  };
  auto hint_of = [&](const End& e) {
    const LineChain& c = chains[e.chain];
    return c.hints.empty() ? 0u : (e.side == 0 ? c.hints.front() : c.hints.back());
  };
  for (std::uint32_t ia = 0; ia < ends.size(); ++ia) {
    const End& a = ends[ia];
    grid.for_near(a.point, [&](std::uint32_t ib) {
      if (ib <= ia || slot[ib] == slot[ia]) return;
      const End& b = ends[ib];
      const LineChain& ca = chains[a.chain];
      const LineChain& cb = chains[b.chain];
      if (ca.c0 != cb.c0 || ca.kind != cb.kind || dominant_cause(ca) != dominant_cause(cb)) return;
      if (!ca.c0 && cos_normal_turn > -1.0 &&
          std::abs(detail::vec3(*normals, hint_of(a)).dot(detail::vec3(*normals, hint_of(b)))) < cos_normal_turn)
        return;
      const Eigen::Vector3d gap = b.point - a.point;
      const double d = gap.norm();
      const double reach = (ca.c0 ? params.reach_c0 : params.reach_c1) * ebar;
      if (d > reach) return;
      if (a.chain == b.chain) {
        // Closing a loop: only a chain much longer than the hole, and never a one-point chain.
        if (ca.points.size() < 4 || lengths[a.chain] < 4.0 * d) return;
      }
      if (d <= 1e-9 * ebar) {
        if (a.overlap || b.overlap) return;
        candidates.push_back({0.0, ia, ib, false, Eigen::Vector3d::Zero()});
        return;
      }
      const Eigen::Vector3d u = gap / d;
      const double ca_cos = a.tangent.dot(u), cb_cos = -b.tangent.dot(u);
      const double facing = -a.tangent.dot(b.tangent);
      // A hole of at most snap_hole between two C1 ends is a hole whatever the ends' tangents
      // say: at a fillet loop's blended corner the last points hook, overshoot or stop beside
      // the other line's end, and the tangents over 3 ē are the hook's (noisy rounded box: the
      // loops stayed in 2-5 pieces with ends 0.4-2 ē apart). Only where neither end turns back
      // from the other (a one-point chain has no tangent to turn), one of the two is a line (≥
      // corner_min_length: two spurs snapped together made a 3.8 ē line on fandisk) and the
      // chord is on the surface.
      // Up to kSnapReach, between two measured lines (≥ corner_min_length) whose ends both
      // look towards each other (within 72°) and whose angles to the chord add up to their turn
      // (within 25°: the two tangents and the chord make a corner, not two parallel lines side by
      // side): a corner whose rays miss each other because one line drifted off its plane onto
      // the blend (beyond the corner rule's 0.5 ē + 20 % tolerance).
      // Beyond 2 ē (snap_hole on the noisy path) not between two lines side by side (parallel
      // tangents, the chord across both): two boundaries of one narrow fillet.
      const bool side_by_side = ca.points.size() >= 2 && cb.points.size() >= 2 && std::abs(facing) > 0.9 &&
                                std::abs(ca_cos) < 0.5 && std::abs(cb_cos) < 0.5;
      const double snap_hole = (side_by_side ? std::min(params.snap_hole, 2.0) : params.snap_hole) * ebar;
      const bool snap_near = d <= snap_hole && (ca.points.size() < 2 || ca_cos > -0.5) &&
                             (cb.points.size() < 2 || cb_cos > -0.5) &&
                             std::max(lengths[a.chain], lengths[b.chain]) >= params.corner_min_length * ebar;
      auto angle = [](double c) { return std::acos(std::clamp(c, -1.0, 1.0)); };
      const bool snap_far =
          d <= kSnapReach * ebar && ca_cos >= 0.3 && cb_cos >= 0.3 && facing >= kSnapCosTurn &&
          std::abs(angle(ca_cos) + angle(cb_cos) - angle(facing)) <= 25.0 * kDeg &&
          std::min(lengths[a.chain], lengths[b.chain]) >= params.corner_min_length * ebar;
      // One chain's two ends (a loop): only through an overlap variant (the ends that merely
      // face each other are closed by the bridges below).
      const bool self_ok = a.chain != b.chain || a.overlap || b.overlap;
      if (!ca.c0 && self_ok && (snap_near || (snap_far && !a.overlap && !b.overlap)) &&
          on_surface(0.5 * (a.point + b.point), hint_of(a), 0.5 * ebar))
        snaps.push_back({d, ia, ib, false, Eigen::Vector3d::Zero()});
      if (a.overlap || b.overlap) return;
      // Straight: each end looks at the other, and the other lies close to its tangent line. Or
      // bending: one end looks straight at the other, whose own tangent turns by up to
      // bend_angle_deg (a line curving into a hole: the inflection part's S edge, where the
      // crease bends by 33° across a 7 ē detection hole). Two parallel lines side by side are
      // symmetric — both ends off by the same lateral — and stay apart.
      const double lateral_a = (gap - gap.dot(a.tangent) * a.tangent).norm();
      const double lateral_b = (gap - gap.dot(b.tangent) * b.tangent).norm();
      const double lateral_max = std::max(0.75 * ebar, 0.15 * d);
      const bool straight = ca_cos >= cos_straight && cb_cos >= cos_straight && facing >= cos_straight &&
                            std::max(lateral_a, lateral_b) <= lateral_max;
      const bool bending = ca.c0 && params.bend_angle_deg > params.straight_angle_deg && facing >= cos_bend &&
                           ((ca_cos >= cos_straight && lateral_a <= lateral_max && cb_cos >= cos_bend) ||
                            (cb_cos >= cos_straight && lateral_b <= lateral_max && ca_cos >= cos_bend));
      // Offset: two pieces of one C1 line in a band wider than the line, each drifted to its
      // own side (noisy revolved part: the flange round's boundary in pieces 1-2 ē apart
      // laterally, 4-8 ē end to end). The tangents parallel and each end ahead of the other
      // keep apart two lines side by side, whose ends do not look at each other. Both pieces
      // have a tangent and one is a line (two one-point sign chains 5.5 ē apart made a false
      // piece).
      const bool offset = !ca.c0 && params.offset_lateral > 0.0 && facing >= kOffsetCosFacing &&
                          ca_cos >= kOffsetCosAhead && cb_cos >= kOffsetCosAhead &&
                          std::max(lateral_a, lateral_b) <= params.offset_lateral * ebar &&
                          ca.points.size() >= 2 && cb.points.size() >= 2 &&
                          std::max(lengths[a.chain], lengths[b.chain]) >= params.corner_min_length * ebar;
      if (straight || bending || offset) {
        if (on_surface(0.5 * (a.point + b.point), hint_of(a), 0.5 * ebar + 0.05 * d)) {
          const double score = d * (1.0 + 2.0 * (1.0 - ca_cos) + 2.0 * (1.0 - cb_cos));
          // Offset bridges come last, after the snaps: an end that has its own piece's other
          // half within a snap must not be taken by a parallel piece first.
          (straight || bending ? candidates : offsets).push_back({score, ia, ib, false, Eigen::Vector3d::Zero()});
          if (straight || bending) return;
        }
      }
      // Around a corner: the two tangent rays meet ahead of both ends. Only between chains of
      // some length (their tangents are measured, and the short bits that noise leaves on a
      // blended corner patch are not lines to turn onto).
      if (facing < cos_turn) return;
      if (std::min(lengths[a.chain], lengths[b.chain]) < params.corner_min_length * ebar) return;
      const double bt = a.tangent.dot(b.tangent);
      const double denom = 1.0 - bt * bt;
      if (denom < 1e-4) return;  // parallel rays: not a corner
      const Eigen::Vector3d w0 = a.point - b.point;
      const double da = a.tangent.dot(w0), eb = b.tangent.dot(w0);
      const double s = (bt * eb - da) / denom, t = (eb - bt * da) / denom;
      // A line may have run up to 2.5 ē past the corner (onto the blend beyond it): it is cut
      // back when the bridge is made.
      const double overshoot = 2.5 * ebar;
      if (s < -overshoot || t < -overshoot || s > reach || t > reach || s + t <= 0.0) return;
      const Eigen::Vector3d pa = a.point + s * a.tangent, pb = b.point + t * b.tangent;
      if ((pa - pb).norm() > 0.5 * ebar + 0.2 * std::max(std::abs(s), std::abs(t))) return;
      // The corner is roughly as far from both ends (a fillet loop's rounded corner), not a
      // line that passes by the other's end; but a hole of at most 2 ē each way is bridged
      // whatever its shape (an end at or just past the corner, the other a representative's
      // spacing short of it: the aligned rounded box's loops stayed open there). Adding 2 ē of
      // slack to the ratio rule instead joined wrong corners on the noisy rounded box at
      // resolution 24 (recall 0.99 → 0.69).
      // C1 only: on the CAD path the rule re-routed one sharp line of crank.off at a junction
      // into three pieces (375 → 377 lines) for no gain.
      const double sa = std::abs(s), ta = std::abs(t);
      const double small_hole = ca.c0 ? 0.0 : params.snap_hole * ebar;
      if (std::max(sa, ta) > std::max(3.0 * std::min(sa, ta) + 1.0 * ebar, small_hole)) return;
      const Eigen::Vector3d corner = 0.5 * (pa + pb);
      if (!on_surface(corner, hint_of(a), 0.5 * ebar + 0.1 * (sa + ta))) return;
      candidates.push_back({sa + ta, ia, ib, true, corner});
    });
  }
  std::sort(candidates.begin(), candidates.end(), [](const Candidate& x, const Candidate& y) {
    if (x.score != y.score) return x.score < y.score;
    return std::make_pair(x.a, x.b) < std::make_pair(y.a, y.b);
  });

  // Greedy matching, each slot once; partner[slot] = the other end (variant) of its bridge,
  // used[slot] = its own variant, via[slot] = the candidate.
  std::vector<std::int64_t> partner(n_slots, -1), used(n_slots, -1), via(n_slots, -1);
  std::size_t n_bridges = 0;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    const Candidate& c = candidates[k];
    if (partner[slot[c.a]] >= 0 || partner[slot[c.b]] >= 0) continue;
    partner[slot[c.a]] = c.b, partner[slot[c.b]] = c.a;
    used[slot[c.a]] = c.a, used[slot[c.b]] = c.b;
    via[slot[c.a]] = via[slot[c.b]] = static_cast<std::int64_t>(k);
    ++n_bridges;
  }
  // Then the snaps, nearest first, between ends still free. Not between the two ends of one
  // chain: a loop closes by a bridge above (its ends face each other).
  std::sort(snaps.begin(), snaps.end(), [](const Candidate& x, const Candidate& y) {
    if (x.score != y.score) return x.score < y.score;
    return std::make_pair(x.a, x.b) < std::make_pair(y.a, y.b);
  });
  // Chains joined so far (union-find with the joined length): a snap that would close a loop
  // needs one of at least 4 × corner_min_length — two bits of a blended corner patch snapped
  // end to end made loops of 2-4 ē, which are not features (they survive as closed lines).
  std::vector<std::uint32_t> root(chains.size());
  for (std::uint32_t c = 0; c < chains.size(); ++c) root[c] = c;
  std::vector<double> joined(lengths);
  auto find = [&](std::uint32_t c) {
    while (root[c] != c) c = root[c] = root[root[c]];
    return c;
  };
  auto unite = [&](std::uint32_t x, std::uint32_t y, double extra) {
    x = find(x), y = find(y);
    if (x == y) return;
    root[y] = x, joined[x] += joined[y] + extra;
  };
  for (std::size_t k = 0; k < candidates.size(); ++k)
    if (partner[slot[candidates[k].a]] == candidates[k].b)
      unite(ends[candidates[k].a].chain, ends[candidates[k].b].chain, 0.0);
  std::sort(offsets.begin(), offsets.end(), [](const Candidate& x, const Candidate& y) {
    if (x.score != y.score) return x.score < y.score;
    return std::make_pair(x.a, x.b) < std::make_pair(y.a, y.b);
  });
  snaps.insert(snaps.end(), offsets.begin(), offsets.end());
  for (const Candidate& c : snaps) {
    if (partner[slot[c.a]] >= 0 || partner[slot[c.b]] >= 0) continue;
    const std::uint32_t ra = find(ends[c.a].chain), rb = find(ends[c.b].chain);
    if (ra == rb && joined[ra] + c.score < 4.0 * params.corner_min_length * ebar) continue;
    unite(ra, rb, c.score);
    candidates.push_back(c);
    partner[slot[c.a]] = c.b, partner[slot[c.b]] = c.a;
    used[slot[c.a]] = c.a, used[slot[c.b]] = c.b;
    via[slot[c.a]] = via[slot[c.b]] = static_cast<std::int64_t>(candidates.size() - 1);
    ++n_bridges;
  }
  if (n_bridges == 0) return 0;

  // Slot of (chain, side), or -1.
  std::vector<std::array<std::int64_t, 2>> end_of(chains.size(), {-1, -1});
  for (std::uint32_t i = 0; i < n_slots; ++i) end_of[ends[i].chain][ends[i].side] = i;
  // A hooked variant's points beyond the line are cut before the bridge (from the back of a
  // chain that leaves through it, the front of one entered through it).
  auto cut_back = [](LineChain& l, std::size_t k) {
    k = std::min(k, l.points.size() > 2 ? l.points.size() - 2 : 0);
    l.points.resize(l.points.size() - k), l.hints.resize(l.hints.size() - k);
  };
  auto cut_front = [](LineChain& l, std::size_t k) {
    k = std::min(k, l.points.size() > 2 ? l.points.size() - 2 : 0);
    l.points.erase(l.points.begin(), l.points.begin() + long(k));
    l.hints.erase(l.hints.begin(), l.hints.begin() + long(k));
  };
  // The corner point of a bridge around a corner, projected onto the surface; none for a
  // straight bridge.
  auto bridge_points = [&](const Candidate& c, const End& from) {
    std::vector<Eigen::Vector3d> pts;
    if (!c.corner) return pts;
    // The rays' meeting point, for C1 lines too: the boundary of a flat face between blends
    // is a polygon with sharp corners (a rounded box's faces are rectangles).
    std::uint32_t hint = chains[from.chain].hints.empty() ? 0 : (from.side == 0 ? chains[from.chain].hints.front()
                                                                                 : chains[from.chain].hints.back());
    pts.push_back(project_to_mesh(mesh, c.corner_point, hint));
    return pts;
  };
  // A line that ran past the corner (onto the blend beyond it) is cut back to the corner.
  auto trim_back = [&](LineChain& l, const Candidate& c, const End& e) {
    if (!c.corner) return;
    while (l.points.size() > 2 && (l.points.back() - c.corner_point).dot(e.tangent) > 0.0)
      l.points.pop_back(), l.hints.pop_back();
  };
  auto trim_front = [&](LineChain& l, const Candidate& c, const End& e) {
    if (!c.corner) return;
    std::size_t k = 0;
    while (l.points.size() - k > 2 && (l.points[k] - c.corner_point).dot(e.tangent) > 0.0) ++k;
    l.points.erase(l.points.begin(), l.points.begin() + long(k));
    l.hints.erase(l.hints.begin(), l.hints.begin() + long(k));
  };

  std::vector<std::uint8_t> visited(chains.size(), 0);
  std::vector<LineChain> out;
  // Walk from chain `start` entering at side `enter` (its points run away from it).
  auto walk = [&](std::uint32_t start, int enter) {
    LineChain merged = chains[start];
    if (enter == 1) reverse_chain(merged);
    visited[start] = 1;
    std::uint32_t cur = start;
    int exit_side = 1 - enter;
    while (true) {
      const std::int64_t e = end_of[cur][exit_side];
      if (e < 0 || partner[e] < 0) break;
      const End& from = ends[used[e]];
      const End& to = ends[partner[e]];
      const Candidate& c = candidates[via[e]];
      if (to.chain == start && visited[to.chain]) {
        // Back at the start: a closed loop (the bridge points close it).
        cut_back(merged, from.cut);
        cut_front(merged, to.cut);
        trim_back(merged, c, from);
        trim_front(merged, c, to);
        for (const auto& p : bridge_points(c, from)) merged.points.push_back(p), merged.hints.push_back(merged.hints.back());
        merged.closed = true;
        merged.end_fixed = {false, false};
        merged.sharp_edges_only = false;
        break;
      }
      if (visited[to.chain]) break;
      LineChain next = chains[to.chain];
      if (to.side == 1) reverse_chain(next);
      cut_back(merged, from.cut);
      cut_front(next, to.cut);
      trim_back(merged, c, from);
      trim_front(next, c, to);
      append_chain(merged, next, bridge_points(c, from), merged.hints.empty() ? 0 : merged.hints.back());
      visited[to.chain] = 1;
      cur = to.chain;
      exit_side = 1 - to.side;
    }
    out.push_back(std::move(merged));
  };
  auto bridged = [&](std::uint32_t c, int side) {
    const std::int64_t e = end_of[c][side];
    return e >= 0 && partner[e] >= 0;
  };
  for (std::uint32_t c = 0; c < chains.size(); ++c)
    if (!visited[c] && (chains[c].closed || !bridged(c, 0) || !bridged(c, 1))) {
      if (chains[c].closed || !bridged(c, 0)) walk(c, 0);
      else walk(c, 1);
    }
  for (std::uint32_t c = 0; c < chains.size(); ++c)
    if (!visited[c]) walk(c, 0);  // loops made only of bridged chains
  chains = std::move(out);
  return n_bridges;
}

}  // namespace

std::size_t bridge_gaps(const TriMesh& mesh, std::vector<LineChain>& chains, double mean_edge_length,
                        const BridgeParams& params, const std::vector<double>* normals,
                        double max_normal_turn_deg) {
  // Passes until nothing more joins (at most max_passes): the rules that ask for a line of
  // some length at one end (the snaps, the corner bridges) read the chains' lengths before a
  // pass, so a run of short pieces in a hole (a noisy fillet loop's band: 43 ē, 1.8, 2.2, 7.3
  // ē, ends about 1 ē apart) joined only its outer pieces to the lines beside it.
  std::size_t n_bridges = 0;
  for (int pass = 0; pass < std::max(1, params.max_passes); ++pass) {
    const std::size_t n = bridge_gaps_once(mesh, chains, mean_edge_length, params, normals, max_normal_turn_deg);
    n_bridges += n;
    if (n == 0) break;
  }
  return n_bridges;
}

std::size_t connect_ends_to_lines(const TriMesh& mesh, std::vector<LineChain>& chains,
                                  double mean_edge_length, double reach) {
  const double ebar = mean_edge_length > 0 ? mean_edge_length : 1.0;
  const double r = reach * ebar;
  const double cos_cone = std::cos(30.0 * kDeg);
  // Segments of every chain, indexed by samples along them (insert_segment()).
  struct Seg {
    std::uint32_t chain;
    std::uint32_t k;  // points[k] → points[k + 1 (mod n)]
  };
  std::vector<Seg> segs;
  for (std::uint32_t c = 0; c < chains.size(); ++c) {
    const std::size_t n = chains[c].points.size();
    const std::size_t m = chains[c].closed && n > 2 ? n : (n > 0 ? n - 1 : 0);
    for (std::uint32_t k = 0; k < m; ++k) segs.push_back({c, k});
  }
  const double cell = r / 0.75;
  PointGrid grid(cell);
  auto seg_a = [&](const Seg& s) -> const Eigen::Vector3d& { return chains[s.chain].points[s.k]; };
  auto seg_b = [&](const Seg& s) -> const Eigen::Vector3d& {
    const auto& p = chains[s.chain].points;
    return p[(s.k + 1) % p.size()];
  };
  for (std::uint32_t i = 0; i < segs.size(); ++i) insert_segment(grid, seg_a(segs[i]), seg_b(segs[i]), cell, i);

  const std::vector<End> ends = open_ends(chains, 3.0 * ebar);
  struct Extension {
    std::uint32_t chain;
    int side;
    Eigen::Vector3d point;
  };
  std::vector<Extension> extensions;
  for (const End& e : ends) {
    const LineChain& own = chains[e.chain];
    double best = r;
    Eigen::Vector3d best_point = Eigen::Vector3d::Zero();
    bool found = false;
    grid.for_near(e.point, [&](std::uint32_t si) {
      const Seg& s = segs[si];
      if (s.chain == e.chain) return;
      const LineChain& other = chains[s.chain];
      // Sharp lines only: a C1 end already met the sharp line it runs into (trace_lines'
      // junction_reach), and near a box's blended corner three fillet loops pass within a
      // few ē of each other, so a C1 end would run into the wrong loop.
      if (!other.c0 || !own.c0) return;
      const Eigen::Vector3d q = closest_on_segment(e.point, seg_a(s), seg_b(s));
      const Eigen::Vector3d d = q - e.point;
      const double len = d.norm();
      if (len >= best) return;
      if (len > 0.5 * ebar && e.tangent.dot(d) < cos_cone * len) return;  // not ahead
      const Eigen::Vector3d sd = seg_b(s) - seg_a(s);
      const double sl = sd.norm();
      if (sl > 0.0 && std::abs(e.tangent.dot(sd / sl)) > cos_cone) return;  // alongside, not into
      best = len, best_point = q, found = true;
    });
    if (found) extensions.push_back({e.chain, e.side, best_point});
  }
  for (const Extension& x : extensions) {
    LineChain& c = chains[x.chain];
    std::uint32_t hint = c.hints.empty() ? 0 : (x.side == 0 ? c.hints.front() : c.hints.back());
    const Eigen::Vector3d p = project_to_mesh(mesh, x.point, hint, &hint);
    if (x.side == 0) {
      c.points.insert(c.points.begin(), p);
      c.hints.insert(c.hints.begin(), hint);
    } else {
      c.points.push_back(p);
      c.hints.push_back(hint);
    }
    // The new end point lies on the surface, on the line it meets: an on-vertices chain stays
    // one (it is emitted as it is, not smoothed).
    c.end_fixed[x.side] = true;
  }
  return extensions.size();
}

namespace {

//! A short sign line lying along a much longer gap line, inside its length, is a flank of that
//! fillet boundary read as a sign change (a flat strip beside a round, whose noisy k1 changes
//! sign), not an inflection: removed before remove_parallel_duplicates() would cut the gap line
//! beside it (inflection lines go first there, for the opposite case: gap flanks beside a real
//! inflection, which run beside it but not past both its ends).
//! A sign line *between* a convex and a concave gap line is removed too: where at least
//! kSandwichShare of its points have a parallel convex gap line within kSandwichDistance on one
//! side and a parallel concave one on the other, both farther than \p dist (nearer, a gap line
//! is the sign line's flank, which remove_parallel_duplicates() cuts). That is a flat strip between a convex round
//! and a concave fillet: the two boundaries bound it, and the sign line is the smoothed
//! curvature's zero crossing in the strip's middle, a boundary no surface has (noisy revolved
//! part at 0.3 ē, the flange's strip between its round and its fillet). A real inflection's
//! flank lines lie nearer than the duplicate distance or on one side of it only (the noisy
//! inflection part: 0.9 ē both sides at 0.1 ē; 1.6-1.9 ē on its concave side at 0.3 ē).
//! \return lines removed.
std::size_t drop_sign_lines_inside_gap_lines(std::vector<LineChain>& chains, double dist, double ebar) {
  auto is_sign = [](const LineChain& c) { return !c.c0 && dominant_cause(c) == 3 && c.points.size() >= 2; };
  auto is_gap = [](const LineChain& c) { return !c.c0 && dominant_cause(c) == 1 && c.points.size() >= 2; };
  if (!(dist > 0.0) || std::none_of(chains.begin(), chains.end(), is_sign)) return 0;
  std::vector<double> lengths(chains.size());
  for (std::size_t i = 0; i < chains.size(); ++i) lengths[i] = chain_length(chains[i]);
  // The gap lines' segments with their arclength from the line's start, found near a point by
  // a grid as in the duplicate cut (a segment within dist of a query is reported).
  struct GapSegment {
    std::uint32_t chain;
    Eigen::Vector3d a, b;
    double arc;
  };
  std::vector<GapSegment> segments;
  const double sandwich = kSandwichDistance * ebar;
  const double cell = std::max(dist, sandwich) / 0.75;
  PointGrid grid(cell);
  for (std::uint32_t g = 0; g < chains.size(); ++g) {
    if (!is_gap(chains[g])) continue;
    const LineChain& c = chains[g];
    const std::size_t n = c.points.size(), m = c.closed ? n : n - 1;
    double arc = 0.0;
    for (std::size_t k = 0; k < m; ++k) {
      const Eigen::Vector3d& a = c.points[k];
      const Eigen::Vector3d& b = c.points[(k + 1) % n];
      insert_segment(grid, a, b, cell, static_cast<std::uint32_t>(segments.size()));
      segments.push_back({g, a, b, arc});
      arc += (b - a).norm();
    }
  }
  std::vector<std::uint8_t> drop(chains.size(), 0);
  struct Along {
    std::size_t within = 0;
    double lo = std::numeric_limits<double>::infinity(), hi = -std::numeric_limits<double>::infinity();
  };
  std::unordered_map<std::uint32_t, Along> along;                     // per gap line, for one sign line
  std::unordered_map<std::uint32_t, std::pair<double, double>> nearest;  // per gap line: distance, arclength
  const double cos_parallel = std::cos(30.0 * kDeg);
  for (std::size_t si = 0; si < chains.size(); ++si) {
    if (!is_sign(chains[si])) continue;
    along.clear();
    const std::vector<Eigen::Vector3d>& pts = chains[si].points;
    const std::size_t n = pts.size();
    std::size_t sandwiched = 0;
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d& p = pts[k];
      const Eigen::Vector3d t = (pts[std::min(k + 1, n - 1)] - pts[k > 0 ? k - 1 : 0]).normalized();
      nearest.clear();
      // The nearest parallel convex [0] and concave [1] gap segment within the sandwich distance.
      std::array<Eigen::Vector3d, 2> side{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
      std::array<double, 2> side_d{sandwich, sandwich};
      grid.for_near(p, [&](std::uint32_t id) {
        const GapSegment& s = segments[id];
        const Eigen::Vector3d q = closest_on_segment(p, s.a, s.b);
        const double d = (q - p).norm();
        const Eigen::Vector3d sd = s.b - s.a;
        const LineKind kind = chains[s.chain].kind;
        const int k2 = kind == LineKind::convex ? 0 : (kind == LineKind::concave ? 1 : -1);
        if (k2 >= 0 && d <= side_d[k2] && std::abs(t.dot(sd)) >= cos_parallel * sd.norm())
          side_d[k2] = d, side[k2] = q - p;
        if (lengths[s.chain] < 2.0 * lengths[si]) return;
        auto [it, fresh] = nearest.try_emplace(s.chain, std::numeric_limits<double>::infinity(), 0.0);
        if (d < it->second.first) it->second = {d, s.arc + (q - s.a).norm()};
      });
      // Both found, on opposite sides, and neither a flank.
      if (side[0].dot(side[1]) < 0.0 && side_d[0] > dist && side_d[1] > dist) ++sandwiched;
      for (const auto& [g, at] : nearest)
        if (at.first <= dist) {
          Along& x = along[g];
          ++x.within, x.lo = std::min(x.lo, at.second), x.hi = std::max(x.hi, at.second);
        }
    }
    for (const auto& [g, x] : along) {
      const bool inside = chains[g].closed || (x.lo >= 2.0 * ebar && x.hi <= lengths[g] - 2.0 * ebar);
      if (x.within >= 0.8 * double(n) && inside) drop[si] = 1;
    }
    if (double(sandwiched) >= kSandwichShare * double(n)) drop[si] = 1;
  }
  std::size_t removed = 0;
  std::vector<LineChain> kept;
  for (std::size_t i = 0; i < chains.size(); ++i)
    if (drop[i]) ++removed;
    else kept.push_back(std::move(chains[i]));
  chains = std::move(kept);
  return removed;
}

}  // namespace

std::size_t merge_unresolved_bands(const TriMesh& mesh, std::vector<LineChain>& chains, double mean_edge_length,
                                   double min_separation, double max_separation) {
  const double ebar = mean_edge_length > 0 ? mean_edge_length : 1.0;
  const double lo = min_separation * ebar, hi = max_separation * ebar;
  if (!(hi > lo)) return 0;
  const double cos_parallel = std::cos(30.0 * kDeg);
  std::vector<double> lengths(chains.size());
  for (std::size_t i = 0; i < chains.size(); ++i) lengths[i] = chain_length(chains[i]);
  auto eligible = [&](std::size_t i) {
    const LineChain& c = chains[i];
    return !c.c0 && !c.on_vertices && dominant_cause(c) == 1 && c.points.size() >= 3 && lengths[i] >= 10.0 * ebar;
  };
  const double cell = hi / 0.75;
  PointGrid grid(cell);
  const std::vector<ChainSegment> segments = chain_segments(chains, grid, cell, eligible);
  if (segments.empty()) return 0;
  // The nearest parallel point of each other eligible line of the same kind, within hi.
  auto nearest_on_others = [&](std::uint32_t self, std::size_t k, std::unordered_map<std::uint32_t, Eigen::Vector3d>& out,
                               std::unordered_map<std::uint32_t, double>& dist_out) {
    const LineChain& c = chains[self];
    const std::size_t n = c.points.size();
    const Eigen::Vector3d& p = c.points[k];
    const std::size_t kp = k > 0 ? k - 1 : (c.closed ? n - 1 : 0), kn = k + 1 < n ? k + 1 : (c.closed ? 0 : n - 1);
    const Eigen::Vector3d t = (c.points[kn] - c.points[kp]).normalized();
    out.clear(), dist_out.clear();
    grid.for_near(p, [&](std::uint32_t id) {
      const ChainSegment& s = segments[id];
      if (s.chain == self || chains[s.chain].kind != c.kind) return;
      const Eigen::Vector3d sd = s.b - s.a;
      if (std::abs(t.dot(sd)) < cos_parallel * sd.norm()) return;
      const Eigen::Vector3d q = closest_on_segment(p, s.a, s.b);
      const double d = (q - p).norm();
      if (d > hi) return;
      auto it = dist_out.find(s.chain);
      if (it == dist_out.end() || d < it->second) dist_out[s.chain] = d, out[s.chain] = q;
    });
  };
  // Pairs (shorter, longer), longest shorter line first; each line in one pair at most.
  std::vector<std::uint32_t> order;
  for (std::uint32_t i = 0; i < chains.size(); ++i)
    if (eligible(i)) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return lengths[a] > lengths[b]; });
  std::vector<std::uint8_t> taken(chains.size(), 0);
  std::unordered_map<std::uint32_t, Eigen::Vector3d> q_of;
  std::unordered_map<std::uint32_t, double> d_of;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> bands;
  for (std::uint32_t s : order) {
    if (taken[s]) continue;
    std::unordered_map<std::uint32_t, std::size_t> beside;
    for (std::size_t k = 0; k < chains[s].points.size(); ++k) {
      nearest_on_others(s, k, q_of, d_of);
      for (const auto& [g, d] : d_of)
        if (d > lo && !taken[g] && lengths[g] >= lengths[s] && lengths[s] >= 0.5 * lengths[g]) ++beside[g];
    }
    std::int64_t best = -1;
    std::size_t best_count = 0;
    for (const auto& [g, count] : beside)
      if (count > best_count || (count == best_count && best >= 0 && g < std::uint32_t(best))) best = g, best_count = count;
    if (best < 0 || double(best_count) < 0.6 * double(chains[s].points.size())) continue;
    taken[s] = taken[best] = 1;
    bands.emplace_back(s, static_cast<std::uint32_t>(best));
  }
  if (bands.empty()) return 0;
  std::vector<std::uint8_t> drop(chains.size(), 0);
  std::vector<LineChain> extra;
  for (const auto& [s, l] : bands) {
    // The shorter line's points beside the longer one (before it moves) go.
    std::vector<std::uint8_t> beside(chains[s].points.size(), 0);
    for (std::size_t k = 0; k < chains[s].points.size(); ++k) {
      nearest_on_others(s, k, q_of, d_of);
      beside[k] = d_of.count(l) ? 1 : 0;
    }
    // The longer line moves halfway to the shorter one where that one runs beside it.
    LineChain& c = chains[l];
    const std::size_t n = c.points.size();
    std::vector<Eigen::Vector3d> offset(n, Eigen::Vector3d::Zero());
    std::vector<std::uint8_t> has(n, 0);
    for (std::size_t k = 0; k < n; ++k) {
      nearest_on_others(l, k, q_of, d_of);
      const auto it = q_of.find(s);
      if (it == q_of.end()) continue;
      // Across the line only: the nearest point past the shorter line's end lies ahead.
      const std::size_t kp = k > 0 ? k - 1 : (c.closed ? n - 1 : 0), kn = k + 1 < n ? k + 1 : (c.closed ? 0 : n - 1);
      const Eigen::Vector3d t = (c.points[kn] - c.points[kp]).normalized();
      const Eigen::Vector3d v = it->second - c.points[k];
      offset[k] = 0.5 * (v - v.dot(t) * t), has[k] = 1;
    }
    // Where the shorter line has a hole (or has ended) the band goes on: the longer line's
    // points there take the offset of the nearest moved point within kBandCarry ē along it.
    std::vector<Eigen::Vector3d> carried = offset;
    std::vector<double> carried_run(n, std::numeric_limits<double>::infinity());
    for (int pass = 0; pass < 2; ++pass) {  // forward, then backward
      double run = std::numeric_limits<double>::infinity();
      Eigen::Vector3d last = Eigen::Vector3d::Zero();
      const std::size_t laps = c.closed ? 2 : 1;  // a loop carries across its seam
      for (std::size_t step = 0; step < laps * n; ++step) {
        const std::size_t k = pass == 0 ? step % n : n - 1 - step % n;
        if (step > 0) {
          const std::size_t prev = pass == 0 ? (k + n - 1) % n : (k + 1) % n;
          run += (c.points[k] - c.points[prev]).norm();
        }
        if (has[k]) {
          run = 0.0, last = offset[k];
          continue;
        }
        if (run < carried_run[k] && run <= kBandCarry * ebar) carried_run[k] = run, carried[k] = last;
      }
    }
    for (std::size_t k = 0; k < n; ++k) {
      if (!has[k] && !(carried_run[k] <= kBandCarry * ebar)) continue;
      std::uint32_t hint = k < c.hints.size() ? c.hints[k] : 0;
      c.points[k] = project_to_mesh(mesh, c.points[k] + carried[k], hint, &hint);
      if (k < c.hints.size()) c.hints[k] = hint;
    }
    for (int v = 0; v < 4; ++v) c.votes[v] += chains[s].votes[v];
    // ... and the shorter line's points beside the moved line (where the carried offset moved
    // it beside the shorter line's pieces beyond the first run).
    {
      const LineChain& sc = chains[s];
      const std::size_t m = c.closed ? n : n - 1;
      for (std::size_t k = 0; k < sc.points.size(); ++k)
        for (std::size_t j = 0; j < m && !beside[k]; ++j)
          if ((closest_on_segment(sc.points[k], c.points[j], c.points[(j + 1) % n]) - sc.points[k]).norm() <= hi)
            beside[k] = 1;
    }
    // The shorter line's pieces beyond the band stay (≥ 2 ē).
    const LineChain& sc = chains[s];
    LineChain piece;
    auto flush = [&]() {
      if (piece.points.size() >= 2 && chain_length(piece) >= 2.0 * ebar) extra.push_back(piece);
      piece.points.clear(), piece.hints.clear();
    };
    auto fresh = [&]() {
      piece = LineChain{};
      piece.c0 = sc.c0, piece.kind = sc.kind, piece.votes = sc.votes, piece.direction = sc.direction;
    };
    fresh();
    for (std::size_t k = 0; k < sc.points.size(); ++k) {
      if (beside[k]) {
        flush();
        fresh();
        continue;
      }
      piece.points.push_back(sc.points[k]);
      piece.hints.push_back(k < sc.hints.size() ? sc.hints[k] : 0);
    }
    flush();
    drop[s] = 1;
  }
  std::vector<LineChain> kept;
  for (std::size_t i = 0; i < chains.size(); ++i)
    if (!drop[i]) kept.push_back(std::move(chains[i]));
  for (LineChain& p : extra) kept.push_back(std::move(p));
  chains = std::move(kept);
  return bands.size();
}

std::size_t remove_parallel_duplicates(std::vector<LineChain>& chains, double mean_edge_length,
                                       double distance, double min_run, double flank_distance) {
  const double ebar = mean_edge_length > 0 ? mean_edge_length : 1.0;
  const double dist = distance * ebar;
  const double cos_parallel = std::cos(30.0 * kDeg);
  std::size_t removed = drop_sign_lines_inside_gap_lines(chains, dist, ebar);
  std::vector<std::uint32_t> order(chains.size());
  std::vector<double> lengths(chains.size());
  for (std::uint32_t i = 0; i < chains.size(); ++i) order[i] = i, lengths[i] = chain_length(chains[i]);
  // Inflection lines first: a fillet-boundary line beside one is the flank artefact below.
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) {
    const bool sa = dominant_cause(chains[a]) == 3, sb = dominant_cause(chains[b]) == 3;
    if (sa != sb) return sa;
    return lengths[a] > lengths[b];
  });

  struct Seg {
    Eigen::Vector3d a, b;
    bool c0;
    int cause;
  };
  std::vector<Seg> accepted;
  // A C1 gap line running beside an inflection line within flank_distance is the smoothed
  // |k1| valley of the inflection read as a fillet boundary (detection's flank filter misses
  // some on noisy meshes): cut out like a duplicate.
  const double flank = std::max(dist, flank_distance * ebar);
  const double cell = flank / 0.75;
  PointGrid grid(cell);
  auto accept = [&](const LineChain& c) {
    const std::size_t n = c.points.size();
    const std::size_t m = c.closed && n > 2 ? n : (n > 0 ? n - 1 : 0);
    for (std::size_t k = 0; k < m; ++k) {
      const Seg s{c.points[k], c.points[(k + 1) % n], c.c0, dominant_cause(c)};
      insert_segment(grid, s.a, s.b, cell, static_cast<std::uint32_t>(accepted.size()));
      accepted.push_back(s);
    }
  };

  std::vector<LineChain> out;
  for (std::uint32_t idx : order) {
    LineChain& c = chains[idx];
    const std::size_t n = c.points.size();
    // Exact sharp mesh edges are never a duplicate band; inflection lines are kept whole (a
    // sign band's two rows are a zero crossing read twice, and cutting one split the line into
    // spurs: noisy inflection part, sign recall 0.85 → 0.83).
    if (n < 2 || c.on_vertices || c.sharp_edges_only || dominant_cause(c) == 3) {
      accept(c);
      out.push_back(std::move(c));
      continue;
    }
    std::vector<std::uint8_t> covered(n, 0);
    const int own_cause = dominant_cause(c);
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d& p = c.points[k];
      const Eigen::Vector3d prev = c.points[k > 0 ? k - 1 : (c.closed ? n - 1 : 0)];
      const Eigen::Vector3d next = c.points[k + 1 < n ? k + 1 : (c.closed ? 0 : n - 1)];
      Eigen::Vector3d t = next - prev;
      if (t.norm() == 0.0) continue;
      t.normalize();
      grid.for_near(p, [&](std::uint32_t si) {
        if (covered[k]) return;
        const Seg& s = accepted[si];
        if (s.c0 != c.c0) return;
        const Eigen::Vector3d sd = s.b - s.a;
        const double sl = sd.norm();
        if (sl == 0.0 || std::abs(t.dot(sd / sl)) < cos_parallel) return;
        const bool beside_inflection = !c.c0 && s.cause == 3 && own_cause == 1;
        if ((closest_on_segment(p, s.a, s.b) - p).norm() <= (beside_inflection ? flank : dist)) covered[k] = 1;
      });
    }
    // Runs of covered points at least min_run long are cut out.
    std::vector<std::uint8_t> cut(n, 0);
    bool any_cut = false;
    for (std::size_t i = 0; i < n;) {
      if (!covered[i]) {
        ++i;
        continue;
      }
      std::size_t j = i;
      double run = 0.0;
      while (j + 1 < n && covered[j + 1]) run += (c.points[j + 1] - c.points[j]).norm(), ++j;
      if (run >= min_run * ebar || (i == 0 && j == n - 1)) {
        for (std::size_t x = i; x <= j; ++x) cut[x] = 1;
        any_cut = true;
        ++removed;
      }
      i = j + 1;
    }
    if (!any_cut) {
      accept(c);
      out.push_back(std::move(c));
      continue;
    }
    // Split into the uncut pieces (a closed chain is unrolled at its first cut point).
    std::size_t start = 0;
    if (c.closed)
      while (start < n && !cut[start]) ++start;
    std::vector<LineChain> pieces;
    LineChain piece;
    auto flush = [&](bool fixed_front, bool fixed_back) {
      if (piece.points.size() >= 2 && chain_length(piece) >= 1.0 * ebar) {
        piece.end_fixed = {fixed_front, fixed_back};
        pieces.push_back(piece);
      }
      piece.points.clear(), piece.hints.clear();
    };
    auto fresh = [&]() {
      piece = LineChain{};
      piece.c0 = c.c0, piece.kind = c.kind, piece.votes = c.votes, piece.direction = c.direction;
    };
    fresh();
    bool front_fixed = !c.closed && c.end_fixed[0];
    for (std::size_t s = 0; s < n; ++s) {
      const std::size_t k = (start + s) % n;
      if (cut[k]) {
        flush(front_fixed, false);
        fresh();
        front_fixed = false;
        continue;
      }
      piece.points.push_back(c.points[k]);
      piece.hints.push_back(c.hints[k]);
    }
    flush(front_fixed, !c.closed && c.end_fixed[1]);
    for (LineChain& p : pieces) {
      accept(p);
      out.push_back(std::move(p));
    }
  }
  chains = std::move(out);
  return removed;
}

std::size_t drop_crease_branches(std::vector<LineChain>& chains, double mean_edge_length, double distance) {
  const double ebar = mean_edge_length > 0 ? mean_edge_length : 1.0;
  const double dist = distance * ebar;
  if (!(dist > 0.0)) return 0;
  // A branch is short: the lines a user sees as features are longer than the 10 ē over which
  // a band's side branch keeps within 1.5 ē of its line (sharp sphere at 0.3 ē: 4-8 ē).
  constexpr double kBranchMaxLength = 10.0, kBranchShare = 0.8;
  std::vector<double> lengths(chains.size());
  std::vector<std::uint32_t> order;
  for (std::uint32_t i = 0; i < chains.size(); ++i) {
    lengths[i] = chain_length(chains[i]);
    if (chains[i].c0 && !chains[i].on_vertices && chains[i].points.size() >= 2 &&
        lengths[i] < kBranchMaxLength * ebar)
      order.push_back(i);
  }
  if (order.empty()) return 0;
  const double cell = dist / 0.75;
  PointGrid grid(cell);
  const std::vector<ChainSegment> segments =
      chain_segments(chains, grid, cell, [&](std::uint32_t g) { return chains[g].c0 && chains[g].points.size() >= 2; });
  std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return lengths[a] < lengths[b]; });
  std::vector<std::uint8_t> drop(chains.size(), 0);
  std::size_t removed = 0;
  for (const std::uint32_t i : order) {
    const LineChain& c = chains[i];
    std::size_t near = 0;
    for (const Eigen::Vector3d& p : c.points) {
      bool hit = false;
      grid.for_near(p, [&](std::uint32_t id) {
        const ChainSegment& s = segments[id];
        if (hit || s.chain == i || drop[s.chain] || !(lengths[s.chain] > lengths[i])) return;
        hit = (closest_on_segment(p, s.a, s.b) - p).norm() <= dist;
      });
      near += hit ? 1 : 0;
    }
    if (double(near) >= kBranchShare * double(c.points.size())) drop[i] = 1, ++removed;
  }
  if (removed == 0) return 0;
  std::vector<LineChain> kept;
  for (std::size_t i = 0; i < chains.size(); ++i)
    if (!drop[i]) kept.push_back(std::move(chains[i]));
  chains = std::move(kept);
  return removed;
}

std::size_t remove_folds(std::vector<Eigen::Vector3d>& pts, std::vector<std::uint32_t>* hints, bool closed,
                         double distance, std::array<bool, 2>* ends_cut) {
  if (!(distance > 0.0)) return 0;
  const bool with_hints = hints && hints->size() == pts.size();
  // How far back a return is looked for, and the reversal at its tip: the line turns by more
  // than 120° there, between its neighbours or over `distance` (a rounded hairpin) before and
  // after it (a line coming round a small loop to near its own start does not turn back). A
  // point runs back where it lies within `distance` of the line at least 1.5·distance behind
  // it: never on a straight line or round a 90° corner (the nearest such points are
  // 1.06·distance apart).
  const double window = 20.0 * distance, reach = distance, skip = 1.5 * distance;
  const double cos_reversal = std::cos(120.0 * kDeg);
  auto erase = [&](std::size_t from, std::size_t to) {
    pts.erase(pts.begin() + long(from), pts.begin() + long(to));
    if (with_hints) hints->erase(hints->begin() + long(from), hints->begin() + long(to));
  };
  std::size_t cut = 0;
  // Each round scans on from the last cut: the points before it, and the line before them,
  // are as they were, so no scan is repeated (a line of n points costs n·window, not n²).
  std::size_t start = 2;
  while (pts.size() > 2) {
    const std::size_t n = pts.size();
    std::vector<double> acc(n, 0.0);
    for (std::size_t k = 1; k < n; ++k) acc[k] = acc[k - 1] + (pts[k] - pts[k - 1]).norm();
    // Is point k near a segment (j-1, j) with j <= hi, at a point at least `skip` and at most
    // `window` behind it along the line?
    auto near_before = [&](std::size_t k, std::size_t hi, double skip) {
      for (std::size_t j = hi; j >= 1; --j) {
        if (acc[k] - acc[j - 1] > window) break;
        if (acc[k] - acc[j - 1] < skip) continue;
        const Eigen::Vector3d q = closest_on_segment(pts[k], pts[j - 1], pts[j]);
        if ((q - pts[k]).norm() < distance && acc[k] - (acc[j - 1] + (q - pts[j - 1]).norm()) >= skip) return true;
      }
      return false;
    };
    auto at_arclength = [&](std::size_t from, double s) {  // the first point at least s away along the line
      std::size_t k = from;
      if (s > 0) while (k + 1 < n && acc[k] - acc[from] < s) ++k;
      else while (k > 0 && acc[from] - acc[k] < -s) --k;
      return k;
    };
    bool changed = false;
    for (std::size_t k0 = std::max<std::size_t>(start, 2); k0 < n && !changed; ++k0) {
      if (!near_before(k0, k0 - 1, skip)) continue;
      // The tip: of the points since the stretch it runs back beside, the one farthest from it.
      std::size_t first = k0 - 1;
      while (first >= 1 && acc[k0] - acc[first - 1] <= skip + 1e-12) --first;
      std::size_t tip = k0 - 1;
      for (std::size_t m = first; m < k0; ++m)
        if ((pts[m] - pts[k0]).squaredNorm() > (pts[tip] - pts[k0]).squaredNorm()) tip = m;
      if (tip == 0) continue;
      auto reverses = [&](const Eigen::Vector3d& out, const Eigen::Vector3d& back) {
        return out.norm() > 0.0 && back.norm() > 0.0 && out.normalized().dot(back.normalized()) <= cos_reversal;
      };
      if (!reverses(pts[tip] - pts[tip - 1], pts[tip + 1] - pts[tip]) &&
          !reverses(pts[tip] - pts[at_arclength(tip, -reach)], pts[at_arclength(tip, reach)] - pts[tip]))
        continue;
      // The return: the points after the tip near the line before it.
      std::size_t k1 = tip + 1;
      while (k1 < n && near_before(k1, tip, 0.0)) ++k1;
      // The way out: the points before the tip near the return.
      long j0 = long(tip) - 1;
      auto near_return = [&](std::size_t j) {
        for (std::size_t m = tip + 1; m < k1; ++m)
          if ((closest_on_segment(pts[j], pts[m - 1], pts[m]) - pts[j]).norm() < distance) return true;
        return false;
      };
      while (j0 >= 0 && near_return(std::size_t(j0))) --j0;
      std::size_t from, to;
      if (k1 == n && j0 < 0) {  // nothing but the fold: keep the longer arm
        if (acc[tip] >= acc[n - 1] - acc[tip]) from = tip + 1, to = n;
        else from = 0, to = tip;
      } else if (k1 == n) {
        from = tip + 1, to = n;  // a dead end: the way out stays, up to the tip
      } else if (j0 < 0) {
        from = 0, to = tip;  // the line starts with the way out of a dead end: it starts at the tip
      } else if (acc[k1 - 1] - acc[tip] > 3.0 * distance) {
        from = std::size_t(j0) + 1, to = k1;  // out along a branch and back: both arms go
      } else {
        from = tip + 1, to = k1;  // a step back: a corner overshot keeps its tip, a zigzag runs on
      }
      if (n - (to - from) < 2 || to <= from) continue;
      if (closed && (from == 0 || to == n)) continue;  // a loop has no dead end
      if (ends_cut) {
        if (from == 0) (*ends_cut)[0] = true;
        if (to == n) (*ends_cut)[1] = true;
      }
      erase(from, to);
      ++cut;
      changed = true;
      start = from;
    }
    if (!changed) break;
  }
  return cut;
}

std::size_t drop_featureless_lines(const TriMesh& mesh, const std::vector<double>& normals,
                                   const std::vector<double>& k1,
                                   const std::vector<std::uint8_t>& near_sharp,
                                   std::vector<LineChain>& chains, double min_ratio, double flat) {
  const double ebar = mesh.mean_edge_length > 0 ? mesh.mean_edge_length : 1.0;
  std::size_t removed = 0;
  std::vector<LineChain> kept;
  kept.reserve(chains.size());
  std::array<std::vector<double>, 4> side;  // near / far values of side +b, then of side −b
  for (LineChain& c : chains) {
    if (c.c0 || dominant_cause(c) != 1 || c.points.size() < 2) {
      kept.push_back(std::move(c));
      continue;
    }
    const std::size_t n = c.points.size();
    // Per side: the larger of the values at 1.5 ē and 3 ē (the curved side of a narrow fillet)
    // and the value at 3 ē alone (the flat side, past the smoothing's blur of the step).
    for (auto& v : side) v.clear();
    for (std::size_t k = 0; k < n; ++k) {
      const Eigen::Vector3d t = c.points[std::min(k + 1, n - 1)] - c.points[k > 0 ? k - 1 : 0];
      const std::uint32_t v = c.hints[k];
      const Eigen::Vector3d nv(normals[3 * v], normals[3 * v + 1], normals[3 * v + 2]);
      Eigen::Vector3d b = nv.cross(t);
      if (b.norm() == 0.0) continue;
      b.normalize();
      for (int s = 0; s < 2; ++s) {
        double at[2] = {-1.0, -1.0};
        for (int o = 0; o < 2; ++o) {
          const double off = o == 0 ? 1.5 : 3.0;
          std::uint32_t u = v;
          project_to_mesh(mesh, c.points[k] + (s == 0 ? off : -off) * ebar * b, v, &u);
          if (!near_sharp[u]) at[o] = std::abs(k1[u]);
        }
        if (at[1] >= 0.0) side[2 * s + 1].push_back(at[1]);
        const double best = std::max(at[0], at[1]);
        if (best >= 0.0) side[2 * s].push_back(best);
      }
    }
    auto median = [](std::vector<double>& x) {
      if (x.empty()) return -1.0;
      std::nth_element(x.begin(), x.begin() + long(x.size() / 2), x.end());
      return x[x.size() / 2];
    };
    const double near_a = median(side[0]), far_a = median(side[1]);
    const double near_b = median(side[2]), far_b = median(side[3]);
    const bool a_high = near_a >= near_b;
    const double a = a_high ? near_a : far_a, b = a_high ? far_b : near_b;
    // A side with no readable value (a sharp edge beside it) says nothing: keep the line.
    if (a < 0.0 || b < 0.0 || (std::max(a, b) + flat) >= min_ratio * (std::min(a, b) + flat)) {
      kept.push_back(std::move(c));
    } else {
      ++removed;
    }
  }
  chains = std::move(kept);
  return removed;
}

bool is_spur(const LineChain& chain, double mean_edge_length, double min_length, double short_c1_length) {
  if (chain.closed) return false;
  const double length = chain_length(chain);
  if (length >= min_length * mean_edge_length) return false;
  const bool short_c1 = !chain.c0 && short_c1_length > 0.0 && chain.end_fixed[0] && chain.end_fixed[1] &&
                        length >= short_c1_length * mean_edge_length;
  return !short_c1;
}

std::size_t join_at_shared_ends(std::vector<LineChain>& chains, double mean_edge_length, double min_length,
                                double short_c1_length) {
  const double ebar = mean_edge_length > 0 ? mean_edge_length : 1.0;
  // A shared end is one point inserted in both chains (a corner representative, a junction's
  // copy): ends within 1e-6 ē of each other are one point.
  const double same = 1e-6 * ebar;
  std::size_t joins = 0;
  for (bool changed = true; changed;) {
    changed = false;
    // Per shared point, in the order of its first end: the ends there (chain, side), spurs
    // left out.
    std::vector<std::pair<std::uint32_t, int>> ends;
    std::vector<Eigen::Vector3d> where;
    for (std::uint32_t c = 0; c < chains.size(); ++c) {
      const LineChain& ch = chains[c];
      if (ch.closed || ch.points.size() < 2 || is_spur(ch, ebar, min_length, short_c1_length)) continue;
      for (int side = 0; side < 2; ++side) {
        ends.push_back({c, side});
        where.push_back(side == 0 ? ch.points.front() : ch.points.back());
      }
    }
    PointGrid grid(1e3 * same);
    for (std::uint32_t i = 0; i < ends.size(); ++i) grid.insert(where[i], i);
    std::vector<std::uint8_t> grouped(ends.size(), 0);
    std::vector<std::vector<std::pair<std::uint32_t, int>>> order;
    for (std::uint32_t i = 0; i < ends.size(); ++i) {
      if (grouped[i]) continue;
      std::vector<std::uint32_t> members;
      grid.for_near(where[i], [&](std::uint32_t j) {
        if (!grouped[j] && (where[j] - where[i]).norm() <= same) grouped[j] = 1, members.push_back(j);
      });
      std::sort(members.begin(), members.end());
      auto& group = order.emplace_back();
      for (std::uint32_t j : members) group.push_back(ends[j]);
    }
    std::vector<std::uint8_t> touched(chains.size(), 0), gone(chains.size(), 0);
    for (const auto& at : order) {
      if (at.size() != 2) continue;
      auto [a, sa] = at[0];
      auto [b, sb] = at[1];
      if (touched[a] || touched[b]) continue;
      LineChain& ca = chains[a];
      const LineChain& cb = chains[b];
      if (ca.c0 != cb.c0 || ca.kind != cb.kind || dominant_cause(ca) != dominant_cause(cb) ||
          ca.sharp_edges_only || cb.sharp_edges_only)
        continue;
      touched[a] = touched[b] = 1;
      if (a == b) {
        if (ca.points.size() < 4) continue;
        ca.points.pop_back();
        if (ca.hints.size() > ca.points.size()) ca.hints.pop_back();
        ca.closed = true;
        ca.end_fixed = {false, false};
      } else {
        LineChain tail = cb;
        if (sa == 0) reverse_chain(ca);    // ca now ends at the shared point
        if (sb == 1) reverse_chain(tail);  // tail now starts there
        tail.points.erase(tail.points.begin());
        if (!tail.hints.empty()) tail.hints.erase(tail.hints.begin());
        append_chain(ca, tail, {}, 0);
        gone[b] = 1;
      }
      ++joins;
      changed = true;
    }
    std::size_t kept = 0;
    for (std::size_t c = 0; c < chains.size(); ++c)
      if (!gone[c]) {
        if (kept != c) chains[kept] = std::move(chains[c]);
        ++kept;
      }
    chains.resize(kept);
  }
  return joins;
}

std::vector<std::size_t> line_corners(const std::vector<Eigen::Vector3d>& pts, bool closed, double ebar,
                                      const LineSmoothingParams& params) {
  std::vector<std::size_t> corners;
  const std::size_t n = pts.size();
  if (!(params.corner_angle_deg > 0.0) || n < 5) return corners;
  const double cos_corner = std::cos(params.corner_angle_deg * std::numbers::pi / 180.0);
  // The point reached from k walking `reach` of arclength backwards (dir −1) or forwards (+1);
  // none (n) if the open line ends first or a closed one comes back round.
  auto walk = [&](std::size_t k, int dir, double reach) {
    double travelled = 0.0;
    std::size_t i = k;
    for (std::size_t step = 0; step + 1 < n; ++step) {
      const long j = long(i) + dir;
      if (!closed && (j < 0 || j >= long(n))) return n;
      const std::size_t next = static_cast<std::size_t>((j + long(n)) % long(n));
      travelled += (pts[next] - pts[i]).norm();
      i = next;
      if (travelled >= reach) return i;
    }
    return n;
  };
  // cos of the turn at k between the chords to the points `reach` before and after it.
  auto turn_cos = [&](std::size_t k, double reach) {
    const std::size_t a = walk(k, -1, reach), b = walk(k, +1, reach);
    if (a == n || b == n || a == b) return 1.0;
    const Eigen::Vector3d in = pts[k] - pts[a], out = pts[b] - pts[k];
    if (in.norm() == 0.0 || out.norm() == 0.0) return 1.0;
    return in.normalized().dot(out.normalized());
  };
  const double far = params.corner_reach * ebar, near = 0.5 * far;
  std::vector<double> turn(n, 1.0);
  for (std::size_t k = 0; k < n; ++k) {
    const double c_far = turn_cos(k, far);
    if (c_far > cos_corner) continue;
    // Concentrated: the turn over half the reach is most of the turn over the reach (a corner),
    // not half of it (a round of radius ~reach turns in proportion to the arclength).
    const double a_far = std::acos(std::clamp(c_far, -1.0, 1.0));
    const double a_near = std::acos(std::clamp(turn_cos(k, near), -1.0, 1.0));
    if (a_near >= 0.75 * a_far) turn[k] = c_far;
  }
  // One corner per turn: the sharpest point, none other within the reach of it (arclength).
  std::vector<double> at(n, 0.0);
  for (std::size_t k = 1; k < n; ++k) at[k] = at[k - 1] + (pts[k] - pts[k - 1]).norm();
  const double total = at[n - 1] + (closed ? (pts[0] - pts[n - 1]).norm() : 0.0);
  auto apart = [&](std::size_t a, std::size_t b) {
    const double d = std::abs(at[a] - at[b]);
    return closed ? std::min(d, total - d) : d;
  };
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < n; ++k)
    if (turn[k] < 1.0) order.push_back(k);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return turn[a] < turn[b]; });
  for (std::size_t k : order)
    if (std::none_of(corners.begin(), corners.end(), [&](std::size_t c) { return apart(k, c) < far; }))
      corners.push_back(k);
  std::sort(corners.begin(), corners.end());
  return corners;
}

std::vector<Eigen::Vector3d> smooth_on_surface(const TriMesh& mesh, const LineChain& chain,
                                               const LineSmoothingParams& params) {
  if (chain.on_vertices || chain.points.size() < 2) return chain.points;
  const double ebar = mesh.mean_edge_length > 0 ? mesh.mean_edge_length : 1.0;
  const std::size_t n = chain.points.size();
  std::vector<Eigen::Vector3d> pts = chain.points, next = pts;
  const double bound = params.max_displacement * ebar;
  // Corners of the line (the corner of a face loop where two fillets meet a blended corner)
  // stay where they are, and the curve is interpolated piecewise between them: smoothing and
  // a spline through a corner round it off (aligned rounded box: length ratio 0.979).
  const std::vector<std::size_t> corners = line_corners(chain.points, chain.closed, ebar, params);
  std::vector<std::uint8_t> fixed(n, 0);
  for (std::size_t c : corners) fixed[c] = 1;
  // Taubin's λ|μ: a shrinking pass then an inflating one, so a curved line keeps its radius.
  const double factors[2] = {0.5, -0.53};
  for (int it = 0; it < params.iterations && n >= 3; ++it)
    for (double f : factors) {
      for (std::size_t k = 0; k < n; ++k) {
        const bool end = !chain.closed && (k == 0 || k + 1 == n);
        if (end || fixed[k]) {
          next[k] = pts[k];
          continue;
        }
        const Eigen::Vector3d& a = pts[(k + n - 1) % n];
        const Eigen::Vector3d& b = pts[(k + 1) % n];
        Eigen::Vector3d q = pts[k] + f * (0.5 * (a + b) - pts[k]);
        const Eigen::Vector3d off = q - chain.points[k];
        if (off.norm() > bound) q = chain.points[k] + off * (bound / off.norm());
        next[k] = q;
      }
      std::swap(pts, next);
    }
  std::vector<Eigen::Vector3d> dense;
  if (corners.empty()) {
    dense = catmull_rom(pts, chain.closed, 8);
    dense = resample(dense, chain.closed, params.spacing * ebar);
  } else {
    // Open pieces from corner to corner (a closed line: round from the last corner to the
    // first), each interpolated and resampled with its two corners kept.
    std::vector<std::pair<std::size_t, std::size_t>> pieces;
    if (chain.closed) {
      for (std::size_t i = 0; i < corners.size(); ++i)
        pieces.push_back({corners[i], corners[(i + 1) % corners.size()]});
    } else {
      std::size_t from = 0;
      for (std::size_t c : corners) {
        if (c == 0 || c + 1 == n) continue;
        pieces.push_back({from, c});
        from = c;
      }
      pieces.push_back({from, n - 1});
    }
    for (const auto& [a, b] : pieces) {
      std::vector<Eigen::Vector3d> piece;
      for (std::size_t k = a;; k = (k + 1) % n) {
        piece.push_back(pts[k]);
        if (k == b && piece.size() > 1) break;
      }
      std::vector<Eigen::Vector3d> part = resample(catmull_rom(piece, false, 8), false, params.spacing * ebar);
      if (!dense.empty()) part.erase(part.begin());  // the shared corner
      dense.insert(dense.end(), part.begin(), part.end());
    }
    if (chain.closed && dense.size() > 1) dense.pop_back();  // the first corner again
  }
  // The descent starts from the vertex of the chain point the dense line starts at: a closed
  // line with corners starts at its first corner, and a descent from point 0's vertex towards
  // a point half a loop away can stop on another sheet (the revolved part's bore, 12 ē across
  // the wall: a whole C2 circle drawn on it), every later point following it there.
  const std::size_t first = chain.closed && !corners.empty() ? corners.front() : 0;
  const bool own_hints = chain.hints.size() == n;
  std::uint32_t hint = own_hints ? chain.hints[first] : (chain.hints.empty() ? 0 : chain.hints.front());
  // Each point's descent also starts from the vertex of the chain point nearest it, and the
  // nearer of the two projections is kept: a greedy descent from the previous point's vertex
  // stops in a local minimum where the line crosses a hole several ē long (the chord runs
  // across a groove of a noisy sphere), and every later point followed it there, piling up
  // on one vertex: the line ended 2 ē short.
  std::size_t near = first;
  for (auto& p : dense) {
    if (own_hints)
      for (std::size_t step = 0; step + 1 < n; ++step) {
        const std::size_t next = chain.closed ? (near + 1) % n : std::min(near + 1, n - 1);
        if (next == near || (pts[next] - p).squaredNorm() >= (pts[near] - p).squaredNorm()) break;
        near = next;
      }
    const Eigen::Vector3d target = p;
    p = project_to_mesh(mesh, target, hint, &hint);
    if (own_hints && chain.hints[near] != hint) {
      std::uint32_t own = chain.hints[near];
      const Eigen::Vector3d q = project_to_mesh(mesh, target, own, &own);
      if ((q - target).squaredNorm() < (p - target).squaredNorm()) p = q, hint = own;
    }
  }
  return dense;
}

}  // namespace fl
