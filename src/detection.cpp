// §3.2: the points on surface-feature lines. The paper gives C0 and C1 in detail and says C2
// and C3 are "formulated in a similar manner"; docs/method.md records how each is read here and
// why (the method notes' §1–§3: curvature ramps, crease-contaminated estimates, undefined
// dominant directions).
#include "featurelines/detection.h"
#include "featurelines/detection_conditions.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>

#include "detail/neighbourhood.h"
#include "featurelines/errors.h"

namespace fl {
namespace {

constexpr std::uint32_t kNone = detail::kNoVertex;
using detail::vec3;
Eigen::Vector3d vec(const std::vector<double>& a, std::size_t v) { return vec3(a, v); }

struct Context {
  const TriMesh& mesh;
  const TensorFrames& frames;
  const std::vector<Saliency>& saliency;
  const Curvatures& curv;
  const DetectionParams& params;
  const RingAdjacency& ring;
  double floor;  // flat-curvature floor, 1/length
  // The estimate whose |k1| the half-step C1 profile reads (gap_curvature of
  // detect_feature_points(); curv where none) and its own flat floor, 1/length.
  const Curvatures* gap_curv = nullptr;
  double gap_floor = 0.0;
  // Half-step C1: 1 where a vertex is, or has in its ring, a crease or corner of a connected
  // piece of at least gap_crease_min_piece such vertices (a crease line, not noise); empty =
  // every crease counts.
  std::vector<std::uint8_t> near_crease_line;
  bool crease_counts(std::uint32_t w) const { return near_crease_line.empty() || near_crease_line[w]; }

  // A curvature value that may be compared: not measuring a crease, not a degenerate fit.
  bool valid(std::uint32_t u) const {
    return !curv.near_sharp[u] && !curv.degenerate[u] && !mesh.is_isolated(u);
  }
  // cos 60°: the edge to a crease within 60° of ±line (a diagonal of a quad row is 45°).
  static constexpr double kAheadCos = 0.5;
  // valid(), or a surface vertex beside a crease whose one-sided fit (exclude_sharp_neighbours
  // left the crease out) may be compared for a C1 line running along `line`: every crease
  // neighbour's E3 is more than gap_crease_crossing_deg off `line` (the fillet boundary runs
  // into the crease, as at a fillet's end on a sharp edge), corners count as junctions. Along a
  // crease (the line parallel to it) the one-sided fits read the crease's turn (docs/method.md,
  // "C1 beside creases"). cos_crossing = 1 (the angle 0) turns it off.
  bool valid_for_gap(std::uint32_t u, const Eigen::Vector3d& line, double cos_crossing) const {
    if (valid(u)) return true;
    if (cos_crossing >= 1.0 || curv.degenerate[u] || mesh.is_isolated(u) || saliency[u] != Saliency::surface)
      return false;
    bool any = false;
    const Eigen::Vector3d p = mesh.position(u);
    for (std::uint32_t c : mesh.neighbours_of(u)) {
      if (saliency[c] == Saliency::surface) continue;
      any = true;
      if (saliency[c] != Saliency::crease) continue;
      // The crease is ahead of u along the line (the edge to it within the angle of ±line), and
      // it crosses the line: not beside it, not along it.
      const Eigen::Vector3d e = mesh.position(c) - p;
      if (std::abs(e.dot(line)) < kAheadCos * e.norm()) return false;
      if (std::abs(vec(frames.e3, c).dot(line)) > cos_crossing) return false;
    }
    // near_sharp from a farther ring member (ring > 1): not a 1-ring crease, not judged here.
    return any;
  }
  bool flat(std::uint32_t u) const { return std::abs(curv.k1[u]) < floor; }
  bool anisotropic(std::uint32_t u) const {
    return std::abs(curv.k2[u]) <= params.anisotropy * std::abs(curv.k1[u]);
  }
  // The dominant direction and the sign of k1 are meaningful here.
  bool reliable(std::uint32_t u) const { return valid(u) && !flat(u) && anisotropic(u); }
  double magnitude(std::uint32_t u) const { return std::max(std::abs(curv.k1[u]), floor); }
  double profile_magnitude(std::uint32_t u) const {
    return gap_curv ? std::max(std::abs(gap_curv->k1[u]), gap_floor) : magnitude(u);
  }
  bool gap(std::uint32_t a, std::uint32_t b) const {
    const double r = magnitude(a) / magnitude(b);
    return r > params.gap_ratio || r < 1.0 / params.gap_ratio;
  }

  // The normal curvatures of u along unit tangent t and across it: k1 cos²θ + k2 sin²θ and
  // k1 sin²θ + k2 cos²θ, θ between u's d1 and t.
  std::array<double, 2> curvatures_along(std::uint32_t u, const Eigen::Vector3d& t) const {
    const double c = vec(curv.d1, u).dot(t), c2 = std::min(c * c, 1.0);
    return {curv.k1[u] * c2 + curv.k2[u] * (1.0 - c2), curv.k1[u] * (1.0 - c2) + curv.k2[u] * c2};
  }
  double curvature_along(std::uint32_t u, const Eigen::Vector3d& t) const { return curvatures_along(u, t)[0]; }

  // The ring vertex of v best aligned with direction dir (projected on v's tangent plane);
  // none unless within 60° of dir. "Nearest neighbour in the direction" of §3.2.
  std::uint32_t along(std::uint32_t v, const Eigen::Vector3d& dir) const {
    return detail::best_aligned(mesh, frames.e1, v, ring.of(v), dir);
  }

  // The direction across which the curvature is compared at v (E2 of the paper). Where v's own
  // estimate is flat or isotropic (e.g. exactly on an inflection line, where k1 ≈ 0), the
  // dominant line field of the reliable 1-ring neighbours stands in. Zero if none.
  Eigen::Vector3d across(std::uint32_t v) const {
    if (reliable(v)) return vec(curv.d1, v);
    Eigen::Matrix3d field = Eigen::Matrix3d::Zero();
    for (std::uint32_t u : mesh.neighbours_of(v))
      if (reliable(u)) {
        const Eigen::Vector3d d = vec(curv.d1, u);
        field.noalias() += std::abs(curv.k1[u]) * d * d.transpose();
      }
    if (field.trace() <= 0.0) return Eigen::Vector3d::Zero();
    const Eigen::Vector3d n = vec(frames.e1, v);
    const Eigen::Matrix3d proj = Eigen::Matrix3d::Identity() - n * n.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(proj * field * proj);
    Eigen::Vector3d t = solver.eigenvectors().col(2);
    return t.normalized();
  }
};

// DetectionParams::gap_profile_beside_crease: a surface vertex beside a crease line (near_sharp,
// within the ring of a crease piece that counts, Context::crease_counts()) that the half-step
// profile may read. Its fit leaves the crease out (exclude_sharp_neighbours), so it reads the
// surface between the crease and the boundary; where the crease's turn leaks into it the profile
// rises towards the crease, which ends that side (past a valley) or, on the high side, rejects
// the point (at_crease). Beside a scattered noise crease the side still ends there.
bool beside_crease_line(const Context& ctx, std::uint32_t w) {
  return ctx.params.gap_profile_beside_crease && ctx.saliency[w] == Saliency::surface && !ctx.curv.degenerate[w] &&
         !ctx.mesh.is_isolated(w) && ctx.crease_counts(w);
}

// C1 on a smoothed estimate (DetectionParams::gap_half_step). The |k1| profile through v along
// ±t, gap_reach 1-ring steps each way, each side cut where it passes a peak or a valley (the
// next feature begins there); where its lowest and highest (floored) values differ by
// a gap, the boundary is where the profile crosses their mean: v is a point if it is on one
// side of that level, a 1-ring neighbour along ±t is on the other, and v is the closer of the
// two. A symmetric blur moves neither the crossing nor the plateaus, so the points sit on the
// boundary in a band one vertex wide instead of over the whole ramp.
//
// *valley is set to the last vertex of the profile's low side where that side ended at a valley past
// which the curvature across the line has the other sign (the zero of a blurred inflection, or a
// narrow flat strip between a convex and a concave fillet, which smoothing makes alike); the
// caller drops the point if that valley is a C3 point (a steep zero crossing, i.e. an inflection).
bool half_step_gap(const Context& ctx, std::uint32_t v, const Eigen::Vector3d& t, std::uint32_t* valley) {
  *valley = kNone;
  const TriMesh& mesh = ctx.mesh;
  const Curvatures& curv = ctx.curv;
  std::array<bool, 2> at_crease{false, false};  // the side's walk ended on a crease's estimates
  int current_side = 0;
  auto next = [&](std::uint32_t u, const Eigen::Vector3d& dir) {
    const std::uint32_t w = detail::best_aligned(mesh, ctx.frames.e1, u, mesh.neighbours_of(u), dir);
    if (w != kNone && (curv.near_sharp[w] || ctx.saliency[w] != Saliency::surface) && ctx.crease_counts(w))
      at_crease[current_side] = true;
    return w != kNone && (ctx.valid(w) || beside_crease_line(ctx, w)) ? w : kNone;
  };
  const int reach = std::clamp(ctx.params.gap_reach, 1, 16);
  double lo = ctx.profile_magnitude(v), hi = lo;
  std::array<double, 2> end{lo, lo};  // the outermost magnitude on each side
  bool positive = false, negative = false;
  auto note_sign = [&](std::uint32_t u) {
    if (!ctx.flat(u)) (curv.k1[u] > 0 ? positive : negative) = true;
  };
  note_sign(v);
  std::array<std::uint32_t, 2> first{kNone, kNone};
  std::array<double, 2> low{lo, lo};                // the lowest magnitude on each side
  std::array<std::uint32_t, 2> into_inflection{kNone, kNone};  // the valley past a sign change
  const int local_steps = std::max(1, reach / 2);
  std::array<double, 2> near{lo, lo};  // the magnitude local_steps out (or the side's last)
  for (int side = 0; side < 2; ++side) {
    current_side = side;
    const Eigen::Vector3d dir = side == 0 ? t : Eigen::Vector3d(-t);
    std::uint32_t u = v;
    double side_lo = ctx.profile_magnitude(v), side_hi = side_lo;
    for (int step = 0; step < reach; ++step) {
      const std::uint32_t w = next(u, dir);
      if (w == kNone || w == v) break;
      if (step == 0) first[side] = w;
      const double m = ctx.profile_magnitude(w);
      // Past a peak or a valley the profile belongs to the next feature: stop there.
      // (Tolerances of 20 % / 25 % pass the ripple that noise leaves after smoothing.)
      if (side_hi > ctx.profile_magnitude(v) && m < 0.8 * side_hi) break;
      if (side_lo < ctx.profile_magnitude(v) && m > 1.25 * side_lo) {
        // Rising again with the other sign: the valley was an inflection's zero crossing.
        // (Signs of the curvature across the line: a cylinder's k1 runs along the boundary.)
        const double kw = ctx.curvature_along(w, t), kv = ctx.curvature_along(v, t);
        if (std::abs(kw) >= ctx.floor && std::abs(kv) >= ctx.floor && (kw > 0) != (kv > 0))
          into_inflection[side] = u;
        break;
      }
      if (step < local_steps) near[side] = m;
      side_lo = std::min(side_lo, m), side_hi = std::max(side_hi, m);
      lo = std::min(lo, m), hi = std::max(hi, m), end[side] = m, low[side] = side_lo;
      note_sign(w);
      u = w;
    }
  }
  if (hi <= ctx.params.gap_ratio * lo) return false;
  // Rising towards a crease is the crease's own curvature leaking through the smoothing (it
  // reaches a few rings past what near_sharp marks), not a fillet boundary.
  if (at_crease[end[0] >= end[1] ? 0 : 1]) return false;
  // Across an inflection |k1| dips to zero although the arcs need not differ: only a gap if
  // the two ends of the profile differ too (as in the ratio test).
  if (positive && negative && !(std::max(end[0], end[1]) > ctx.params.gap_ratio * std::min(end[0], end[1])))
    return false;
  // A step, not a slow variation: the gap must be there within half the reach too (the blur
  // of a smoothed step is that narrow; an oval's curvature rises over its whole quarter).
  // Where the low side reaches the flat floor it is a plane, and a plane meeting a curved
  // surface is a step however wide the smoothing made it.
  const double profile_floor = ctx.gap_curv ? ctx.gap_floor : ctx.floor;
  if (ctx.params.gap_local_ratio > 0.0 && lo > profile_floor &&
      !(std::max(near[0], near[1]) > ctx.params.gap_local_ratio * std::max(std::min(near[0], near[1]), lo)))
    return false;
  const double level = 0.5 * (lo + hi);
  const double here = ctx.profile_magnitude(v) - level;
  for (std::uint32_t w : first) {
    if (w == kNone) continue;
    const double there = ctx.profile_magnitude(w) - level;
    if ((here < 0) != (there < 0) && std::abs(here) <= std::abs(there)) {
      for (int side = 0; side < 2; ++side)
        if (into_inflection[side] != kNone && low[side] <= lo) *valley = into_inflection[side];
      return true;
    }
  }
  return false;
}

// C2 as a zero crossing (DetectionParams::orthogonal_crossing, both paths). In V's frame (t, s)
// the dominance A(u) = |κ_u(t)| − |κ_u(s)| is positive where u's dominant direction is t and
// negative where it is s; an orthogonal turn is a zero crossing of A with a clear side of each
// sign. Walking both ways along dir (t, then s: the line may run along either), each side is
// followed to the vertex after its first one with a clear direction (reliable, d1 within half
// the angle of t or s), or to a flat / invalid vertex; the sides must disagree, and A must change sign between V
// and its neighbour towards the side whose sign V does not share (both vertices of the crossing
// are points: the representative's centroid then sits on it). Where
// the two sides' |k1| differ by a gap the boundary is C1's (a concave fillet's curvature leaks
// onto a convex body and swaps its dominant direction a few edges out).
// Returns the walk direction across which the turn was found (zero if none).
Eigen::Vector3d orthogonal_crossing(const Context& ctx, std::uint32_t v, const Eigen::Vector3d& t,
                                    const Eigen::Vector3d& s, double cos_orthogonal) {
  const TriMesh& mesh = ctx.mesh;
  const Curvatures& curv = ctx.curv;
  auto cos2 = [&](std::uint32_t u) {  // cos 2θ, θ between u's d1 and t
    const double c = vec(curv.d1, u).dot(t);
    return std::clamp(2.0 * c * c - 1.0, -1.0, 1.0);
  };
  auto dominance = [&](std::uint32_t u) {
    const auto [kt, ks] = ctx.curvatures_along(u, t);
    return std::abs(kt) - std::abs(ks);
  };
  // Half the orthogonal angle off t or s: |cos 2θ| ≥ cos(angle).
  auto clear = [&](std::uint32_t u) { return ctx.reliable(u) && std::abs(cos2(u)) >= cos_orthogonal; };
  const int reach = std::clamp(ctx.params.gap_reach, 1, 16);
  const double av = dominance(v);
  Eigen::Vector3d best = Eigen::Vector3d::Zero();
  double best_contrast = -1.0;
  for (const Eigen::Vector3d& dir : {t, s}) {
    std::array<int, 2> sign{0, 0};             // the side's clear dominance: +1 t, −1 s
    std::array<double, 2> mag{0.0, 0.0};       // |k1| of that vertex
    std::array<std::uint32_t, 2> first{kNone, kNone};
    for (int side = 0; side < 2; ++side) {
      const Eigen::Vector3d d = side == 0 ? dir : Eigen::Vector3d(-dir);
      std::uint32_t u = v;
      int beyond = 0;  // vertices read from the side's first clear vertex on
      for (int step = 0; step < reach && beyond < 2; ++step) {
        const std::uint32_t w = detail::best_aligned(mesh, ctx.frames.e1, u, mesh.neighbours_of(u), d);
        if (w == kNone || w == v || !ctx.valid(w) || ctx.flat(w)) break;
        if (step == 0) first[side] = w;
        const double m = std::abs(curv.k1[w]);
        if (sign[side] != 0 && m < 0.8 * mag[side]) break;  // past the side's peak
        if (sign[side] == 0 && clear(w)) sign[side] = cos2(w) > 0 ? 1 : -1;
        // The side's curvature: the higher |k1| of its first clear vertex and the next one —
        // past the mixed estimates next to the boundary (a 1-ring fit beside a small round
        // reads a fraction of it), short of the curvature a nearby crease leaks into the side
        // after smoothing (which made a fillet beside a 45° rim a "gap" at resolution 12).
        if (sign[side] != 0) mag[side] = std::max(mag[side], m), ++beyond;
        u = w;
      }
    }
    if (sign[0] == 0 || sign[1] == 0 || sign[0] == sign[1]) continue;
    if (std::max(mag[0], mag[1]) > ctx.params.gap_ratio * std::min(mag[0], mag[1])) continue;
    bool crossing = false;
    for (int side = 0; side < 2; ++side) {
      const std::uint32_t w = first[side];
      if (w == kNone) continue;
      const double aw = dominance(w);
      // w shares its side's sign, V the other one: the crossing is between them.
      if ((aw > 0) == (sign[side] > 0) && (av > 0) != (aw > 0)) crossing = true;
    }
    // Walking along the line on a ragged row can meet both sides too; across it the dominance
    // changes most between V's two neighbours: that walk gives the line's direction.
    if (!crossing) continue;
    const double contrast = first[0] != kNone && first[1] != kNone
                                ? std::abs(dominance(first[0]) - dominance(first[1]))
                                : 0.0;
    if (contrast > best_contrast) best_contrast = contrast, best = dir;
  }
  return best;
}

// C0, IsSharpVtx: a crease or corner vertex of Eq. (2). Its convexity: on crease vertices k1
// measures the crease and its sign is unreliable after smoothing; the side of the 1-ring
// relative to the tangent plane tells it robustly (method-notes §6): neighbours below the
// plane = convex.
bool sharp_condition(const Context& ctx, std::uint32_t v, std::int8_t* convexity) {
  if (ctx.saliency[v] == Saliency::surface) return false;
  const Eigen::Vector3d n = vec(ctx.frames.e1, v);
  double side = 0.0;
  const Eigen::Vector3d p = ctx.mesh.position(v);
  for (std::uint32_t u : ctx.mesh.neighbours_of(v)) {
    const Eigen::Vector3d d = ctx.mesh.position(u) - p;
    const double len = d.norm();
    if (len > 0) side += d.dot(n) / len;
  }
  *convexity = side < 0 ? 1 : (side > 0 ? -1 : 0);
  return true;
}

// C2 as a zero crossing of the dominance (orthogonal_crossing()), also where V's estimate is
// isotropic (across() finds no reliable 1-ring neighbour inside a blurred turn). Returns the
// walk direction across which the turn was found, zero if none.
Eigen::Vector3d orthogonal_turn(const Context& ctx, std::uint32_t v, double cos_orthogonal) {
  if (!(ctx.params.orthogonal_crossing && ctx.valid(v) && !ctx.flat(v))) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d n = vec(ctx.frames.e1, v);
  // The frame: the axes of the line field d1·d1ᵀ of the reliable ring vertices (a blend
  // of two sides whose directions are orthogonal has their axes, where V's own d1 in the
  // isotropic band is arbitrary); V's own d1 if none. In closed form on the tangent plane.
  Eigen::Vector3d d = vec(ctx.curv.d1, v);
  const Eigen::Vector3d b0 = (d - d.dot(n) * n).normalized(), b1 = n.cross(b0);
  double xx = 0.0, xy = 0.0, yy = 0.0;
  for (std::uint32_t u : ctx.ring.of(v))
    if (ctx.reliable(u)) {
      const Eigen::Vector3d du = vec(ctx.curv.d1, u);
      const double x = du.dot(b0), y = du.dot(b1);
      xx += x * x, xy += x * y, yy += y * y;
    }
  if (xx + yy > 0.0) {
    const double angle = 0.5 * std::atan2(2.0 * xy, xx - yy);
    d = std::cos(angle) * b0 + std::sin(angle) * b1;
  }
  const Eigen::Vector3d tv = (d - d.dot(n) * n).normalized();
  const Eigen::Vector3d across_turn =
      tv.allFinite() ? orthogonal_crossing(ctx, v, tv, n.cross(tv), cos_orthogonal) : Eigen::Vector3d::Zero();
  return across_turn;
}

// The neighbour test of gap_condition(), with `ok` deciding which vertices may be compared;
// `beside` adds the rule for comparisons beside a crease (see below).
template <class Ok>
bool neighbour_gap(const Context& ctx, std::uint32_t v, const Eigen::Vector3d& t, std::uint32_t f, std::uint32_t b,
                   Ok&& ok, bool beside) {
  if (!ok(v)) return false;
  bool c1 = false;
  const std::uint32_t ff = ok(f) ? ctx.along(f, t) : kNone;
  const std::uint32_t bb = ok(b) ? ctx.along(b, -t) : kNone;
  // A side is stable where its next vertex has no gap to it, or (the low side) decays away
  // from V: the leak of the boundary's curvature into a plane's 1-ring fits.
  const double mv = ctx.magnitude(v);
  const bool f_stable = ok(ff) && (!ctx.gap(f, ff) || (ctx.magnitude(ff) <= ctx.magnitude(f) && ctx.magnitude(f) < mv));
  const bool b_stable = ok(bb) && (!ctx.gap(b, bb) || (ctx.magnitude(bb) <= ctx.magnitude(b) && ctx.magnitude(b) < mv));
  // Beside a crease the curved side must be a plateau of ordinary vertices: the more curved of
  // the two compared is f or b, not near_sharp, and so is the next vertex out, without a gap
  // to it. A crease's turn leaking into a one-sided fit reads as high curvature, and a
  // tessellation seam beside a thread's crest does too (ABC 00000049: 0.5/ē on a 0.12/ē cone).
  auto gap = [&](std::uint32_t a, std::uint32_t c) {
    if (!ctx.gap(a, c)) return false;
    if (!beside) return true;
    const std::uint32_t h = ctx.magnitude(a) >= ctx.magnitude(c) ? a : c;
    const std::uint32_t out = h == f ? ff : (h == b ? bb : kNone);
    return out != kNone && ctx.valid(h) && ctx.valid(out) && !ctx.gap(h, out);
  };
  if (ok(f) && gap(v, f) && f_stable) c1 = true;
  if (ok(b) && gap(v, b) && b_stable) c1 = true;
  if (ok(f) && ok(b) && gap(f, b) && (f_stable || b_stable)) c1 = true;
  // Where k1 changes sign along E2 the estimates straddling the inflection are mixed and
  // near zero, so the ratio test fires on both sides of it although the magnitudes of
  // the two arcs need not differ at all. Such a boundary is C3's, not C1's, unless the
  // two outer sides also differ by a gap (docs/method.md).
  if (c1) {
    bool positive = false, negative = false;
    for (std::uint32_t u : {v, f, b, ff, bb})
      if (ok(u) && !ctx.flat(u)) (ctx.curv.k1[u] > 0 ? positive : negative) = true;
    if (positive && negative) {
      // The arcs' own curvatures: three steps out on each side, past the mixed estimates.
      auto outer = [&](std::uint32_t u, const Eigen::Vector3d& dir) {
        std::uint32_t last = kNone;
        for (int step = 0; step < 3 && u != kNone && ctx.valid(u); ++step) {
          if (!ctx.flat(u)) last = u;
          u = ctx.along(u, dir);
        }
        return last;
      };
      const std::uint32_t of = outer(f, t), ob = outer(b, -t);
      c1 = of != kNone && ob != kNone && ctx.gap(of, ob);
    }
  }
  return c1;
}

// A vertex that is not valid() but may be compared by C1 beside a crease (the CAD path's
// neighbour test, gap_crease_crossing_deg): its estimate clearly anisotropic, its E2 its own d1.
bool beside_crease_candidate(const Context& ctx, std::uint32_t v) {
  return !ctx.params.gap_half_step && ctx.params.gap_crease_crossing_deg > 0.0 && !ctx.curv.degenerate[v] &&
         !ctx.mesh.is_isolated(v) && !ctx.flat(v) && ctx.anisotropic(v);
}

// C1, HasCurvatureGap. Literally: a gap between V and V_F (or V_B) and none between V_F
// and the next vertex along E2. Because a 1-ring estimate ramps across a tangent boundary
// (flat → k/4 → k/2 → k), the gap is also looked for across the vertex (V_B against
// V_F), with one side stable, and V itself not flat (method-notes §1).
// f and b are V's neighbours along ±t. With gap_half_step the profile test (half_step_gap(),
// which sets *valley); else the neighbour test on ordinary vertices, then (CAD path,
// gap_crease_crossing_deg) once more with the vertices beside a crease that the line runs
// into (Context::valid_for_gap()): a superset of the first, identical with the angle 0.
bool gap_condition(const Context& ctx, std::uint32_t v, const Eigen::Vector3d& t, std::uint32_t f, std::uint32_t b,
                   std::uint32_t* valley) {
  *valley = kNone;
  if (ctx.params.gap_half_step) return half_step_gap(ctx, v, t, valley);
  if (ctx.flat(v)) return false;
  auto ordinary = [&](std::uint32_t u) { return u != kNone && ctx.valid(u); };
  if (neighbour_gap(ctx, v, t, f, b, ordinary, false)) return true;
  if (!(ctx.params.gap_crease_crossing_deg > 0.0)) return false;
  const Eigen::Vector3d line = vec(ctx.frames.e1, v).cross(t).normalized();
  const double cos_crossing = std::cos(ctx.params.gap_crease_crossing_deg * std::numbers::pi / 180.0);
  auto beside = [&](std::uint32_t u) { return u != kNone && ctx.valid_for_gap(u, line, cos_crossing); };
  return neighbour_gap(ctx, v, t, f, b, beside, true);
}

// C2 and C3 compare the two sides' dominant directions and signs. A 1-ring neighbour
// straddling the boundary has a mixed, unreliable estimate; then the next vertex along
// the same direction stands for that side (the turn is spread over two vertices,
// method-notes §4).
std::uint32_t side_of(const Context& ctx, std::uint32_t v, std::uint32_t first, const Eigen::Vector3d& dir) {
  if (first == kNone) return kNone;
  if (ctx.reliable(first)) return first;
  const std::uint32_t next = ctx.valid(first) ? ctx.along(first, dir) : kNone;
  return next != kNone && next != v && ctx.reliable(next) ? next : kNone;
}

// C2, IsOrthogonal: the two sides' dominant directions turn by more than the angle.
// Checked across E2 and across E3: on the cylinder side of a cylinder–fillet boundary
// E2 runs along the boundary, and the turn is seen across E3.
// (DetectionParams::orthogonal_crossing = false.)
bool orthogonal_sides_condition(const Context& ctx, std::uint32_t v, const Eigen::Vector3d& t,
                                const Eigen::Vector3d& s, double cos_orthogonal) {
  for (const Eigen::Vector3d& dir : {t, s}) {
    const std::uint32_t sf = side_of(ctx, v, ctx.along(v, dir), dir), sb = side_of(ctx, v, ctx.along(v, -dir), -dir);
    if (sf != kNone && sb != kNone &&
        std::abs(vec(ctx.curv.d1, sf).dot(vec(ctx.curv.d1, sb))) < cos_orthogonal)
      return true;
  }
  return false;
}

// C3, IsConvexConcave: the curvature across the line changes sign between V's two sides
// along E2, steeply, with no flat vertex between (docs/method.md: each of the three
// conditions and what it rejects).
// f and b are V's neighbours along ±t.
bool sign_condition(const Context& ctx, std::uint32_t v, const Eigen::Vector3d& t, std::uint32_t f, std::uint32_t b) {
  const std::uint32_t sf = side_of(ctx, v, f, t), sb = side_of(ctx, v, b, -t);
  // The sign that changes is that of the normal curvature across the line, κ(t) =
  // k1 cos²θ + k2 sin²θ with θ between t and the side's d1: where a concave fillet meets
  // a convex cylinder, the cylinder's k1 runs along the boundary and its curvature across
  // it is 0 — a gap (C1), not an inflection.
  auto across_curvature = [&](std::uint32_t u) { return ctx.curvature_along(u, t); };
  if (sf != kNone && sb != kNone && across_curvature(sf) * across_curvature(sb) < 0) {
    // Each side's own curvature: the largest |κ(t)| of the same sign up to three steps out
    // (four on smoothed estimates, whose plateaus lie farther out: across a 5-edge flat
    // strip between two small fillets, smoothed into a ramp through zero, three steps
    // read the ramp and the "inflection" passed as steep — revolved part at resolution 24
    // with noise, precision 0.94 → 0.99).
    const int plateau_steps = ctx.params.gap_half_step ? 4 : 3;
    auto plateau = [&](std::uint32_t u, const Eigen::Vector3d& dir) {
      const double sign = across_curvature(u);
      double best = 0.0;
      for (int step = 0; step < plateau_steps && u != kNone && ctx.valid(u) && across_curvature(u) * sign > 0; ++step) {
        best = std::max(best, std::abs(across_curvature(u)));
        u = ctx.along(u, dir);
      }
      return best;
    };
    const double pf = plateau(sf, t), pb = plateau(sb, -t);
    // A real inflection crosses zero steeply: the jump between the two sides is of the
    // order of the arcs' ctx.curv. Across a narrow flat strip between a convex and a
    // concave fillet the two sides are leaked ramps, small against the fillets.
    const bool steep = std::abs(across_curvature(sf) - across_curvature(sb)) >= 0.5 * std::min(pf, pb);
    // A flat vertex between V and a side (skipped by side_of) is a flat strip, however
    // narrow: two C1 boundaries, not an inflection. (V itself may be flat: it may lie on
    // the inflection line.)
    const bool flat_between = ctx.params.sign_strip_test &&
                              ((sf != f && ctx.valid(f) && ctx.flat(f)) ||
                               (sb != b && ctx.valid(b) && ctx.flat(b)));
    // On the zero crossing itself: V is flat there, or κ(t) changes sign between V and a
    // 1-ring neighbour along ±t and V is the nearer to zero. The sides are compared over
    // the ring (two rings on the noisy path), so without this every vertex within two
    // rings of the line fires: a band four vertices wide whose representatives do not
    // chain (docs/method.md).
    bool on_crossing = !ctx.params.sign_zero_crossing;
    if (!on_crossing) {
      const double kv = across_curvature(v);
      on_crossing = std::abs(kv) < ctx.floor;
      for (const Eigen::Vector3d& dir : {t, Eigen::Vector3d(-t)}) {
        const std::uint32_t w = detail::best_aligned(ctx.mesh, ctx.frames.e1, v, ctx.mesh.neighbours_of(v), dir);
        if (w == kNone || !ctx.valid(w)) continue;
        // CAD path: W's curvature across its own line, as W's own test reads it. Evaluated
        // along V's t, the two vertices straddling the zero crossing could each read the other
        // as the nearer to zero (clean irregular inflection part, seed 4: two rows lost their
        // point, worst curve 0.846). Not on the noisy path: its smoothed neighbours' frames
        // agree, and the own-frame reading only added sign pieces on the revolved part's flat
        // strip (0.3 ē: lines per curve 1.67 → 1.78, p95 0.86 → 1.01 ē).
        const Eigen::Vector3d tw = ctx.params.gap_half_step ? Eigen::Vector3d::Zero() : ctx.across(w);
        const double kw_own = tw.squaredNorm() > 0.0 ? ctx.curvature_along(w, tw) : across_curvature(w);
        const double kw = across_curvature(w);
        if ((kv > 0) != (kw > 0) && std::abs(kv) <= std::abs(kw_own)) on_crossing = true;
      }
    }
    return steep && !flat_between && on_crossing && std::min(pf, pb) >= ctx.params.gap_ratio * ctx.floor;
  }
  return false;
}

// Sizes of the pieces, connected by mesh edges, of the vertices where in_piece(v) holds: each
// such vertex gets its piece's size, every other vertex 0. Grouped sequentially in vertex order
// (a fixed result for any thread count).
template <typename InPiece>
std::vector<std::uint32_t> piece_sizes(const TriMesh& mesh, InPiece in_piece) {
  const std::size_t nv = mesh.n_vertices();
  std::vector<std::uint32_t> piece(nv, kNone), size(nv, 0), members;
  for (std::uint32_t s = 0; s < nv; ++s) {
    if (!in_piece(s) || piece[s] != kNone) continue;
    members.assign(1, s);
    piece[s] = s;
    for (std::size_t i = 0; i < members.size(); ++i)
      for (std::uint32_t u : mesh.neighbours_of(members[i]))
        if (in_piece(u) && piece[u] == kNone) piece[u] = s, members.push_back(u);
    for (std::uint32_t u : members) size[u] = static_cast<std::uint32_t>(members.size());
  }
  return size;
}

}  // namespace

// The crease and corner vertices are grouped into pieces connected by
// mesh edges (sequentially: a fixed order); a piece of at least min_piece vertices is a line.
std::vector<std::uint8_t> near_crease_lines(const TriMesh& mesh, const RingAdjacency& ring,
                                            const std::vector<Saliency>& saliency, int min_piece) {
  const std::size_t nv = mesh.n_vertices();
  const std::vector<std::uint32_t> size =
      piece_sizes(mesh, [&](std::uint32_t v) { return saliency[v] != Saliency::surface; });
  const auto line = [&](std::uint32_t v) { return size[v] > 0 && size[v] >= static_cast<std::uint32_t>(min_piece); };
  std::vector<std::uint8_t> near(nv, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 512), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      bool any = line(static_cast<std::uint32_t>(v));
      for (std::uint32_t u : ring.of(static_cast<std::uint32_t>(v))) any = any || line(u);
      near[v] = any;
    }
  });
  return near;
}

double automatic_flat_floor(const TriMesh& mesh, const std::vector<Saliency>& saliency,
                            const Curvatures& curvature, const DetectionParams& params) {
  // The noise level of the estimate, read off the data: the 10th percentile of |k1|·ē over the
  // surface vertices. Where a tenth of the surface is planar it is the estimate's scatter on
  // those planes (0 on clean CAD planes, about 3e-4 after smoothing at noise 0.1 ē); the factor
  // lifts it above the top of that scatter (≈ 6.6× the 10th percentile of a Rayleigh-like
  // spread), so that the ratios of two noisy flat values are never gaps. Where the surface is
  // curved everywhere (a torus), the percentile is real curvature and the ceiling applies.
  const double ebar = mesh.mean_edge_length > 0 ? mesh.mean_edge_length : 1.0;
  std::vector<double> mags;
  mags.reserve(mesh.n_vertices());
  for (std::uint32_t v = 0; v < mesh.n_vertices(); ++v)
    if (saliency[v] == Saliency::surface && !curvature.near_sharp[v] && !curvature.degenerate[v] &&
        !mesh.is_isolated(v))
      mags.push_back(std::abs(curvature.k1[v]) * ebar);
  if (mags.empty()) return params.flat_floor_max;
  const auto q = mags.begin() + static_cast<std::ptrdiff_t>(mags.size() / 10);
  std::nth_element(mags.begin(), q, mags.end());
  return std::clamp(params.flat_floor_noise_factor * *q, params.flat_floor_min, params.flat_floor_max);
}

std::vector<std::uint8_t> consistency_filter(const TriMesh& mesh, const RingAdjacency& ring,
                                             const TensorFrames& frames, const std::vector<Saliency>& saliency,
                                             const std::vector<std::uint8_t>& raw,
                                             const std::vector<double>& line_direction,
                                             double crease_neighbour_fraction, bool filter_sharp) {
  const std::size_t nv = mesh.n_vertices();
  if (raw.size() != nv || line_direction.size() != 3 * nv || saliency.size() != nv || frames.e1.size() != 3 * nv)
    throw InvalidInput("consistency filter: per-vertex arrays of the wrong size");
  // Isolated points are noise. Corners are kept: their E3 is undefined and they are where
  // lines meet.
  std::vector<std::uint8_t> kept(nv, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 512), [&](const auto& range) {
    for (std::size_t vi = range.begin(); vi != range.end(); ++vi) {
      const auto v = static_cast<std::uint32_t>(vi);
      if (!raw[v]) continue;
      if (saliency[v] == Saliency::corner) {
        kept[v] = raw[v];
        continue;
      }
      if (!filter_sharp && (raw[v] & kFeatureSharp)) {
        // V lies inside a run of crease points, whatever E3 says: two crease neighbours on
        // opposite sides of it. Otherwise the ±E3 test below decides.
        if (detail::has_opposite_neighbours(mesh, v, [&](std::uint32_t u) { return (raw[u] & kFeatureSharp) != 0; })) {
          kept[v] = raw[v];
          continue;
        }
      }
      const Eigen::Vector3d s = vec(line_direction, v);
      // At a crease E1 may be one side's normal: an edge straight across the crease projects to
      // a sliver that can point along E3; only edges that keep enough of their length count.
      const double keep = saliency[v] == Saliency::surface ? 0.0 : crease_neighbour_fraction;
      const std::uint32_t right = detail::best_aligned(mesh, frames.e1, v, ring.of(v), s, keep);
      const std::uint32_t left = detail::best_aligned(mesh, frames.e1, v, ring.of(v), -s, keep);
      if ((right != kNone && raw[right]) || (left != kNone && raw[left])) kept[v] = raw[v];
    }
  });
  return kept;
}

namespace {

// DetectionParams::gap_filter_cone_deg: the C1 bit of a surface vertex that the consistency
// filter removed comes back where at least two other raw C1 points of V's ring lie within
// cone_deg of ±line_direction (projected on V's tangent plane). Two, not one: with one, pairs
// of noise points beside a real line became short lines of their own (fandisk_noisy0.3: 53 →
// 58 lines, over issue 11's 1.5× the clean file's 37). Reads raw and kept as they were before
// any vertex is restored, so the result does not depend on the order (or the threads).
void keep_gap_runs(const TriMesh& mesh, const RingAdjacency& ring, const TensorFrames& frames,
                   const std::vector<Saliency>& saliency, const std::vector<std::uint8_t>& raw,
                   const std::vector<double>& line_direction, double cone_deg, std::vector<std::uint8_t>& kept) {
  constexpr int kSupport = 2;
  const std::size_t nv = mesh.n_vertices();
  const double cos_cone = std::cos(cone_deg * std::numbers::pi / 180.0);
  std::vector<std::uint8_t> restored(nv, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 512), [&](const auto& range) {
    for (std::size_t vi = range.begin(); vi != range.end(); ++vi) {
      const auto v = static_cast<std::uint32_t>(vi);
      if (!(raw[v] & kFeatureGap) || (kept[v] & kFeatureGap) || saliency[v] != Saliency::surface) continue;
      const Eigen::Vector3d s = vec(line_direction, v), n = vec(frames.e1, v), p = mesh.position(v);
      int support = 0;
      for (std::uint32_t u : ring.of(v)) {
        if (u == v || !(raw[u] & kFeatureGap)) continue;
        Eigen::Vector3d e = mesh.position(u) - p;
        e -= e.dot(n) * n;
        const double len = e.norm();
        if (len > 0.0 && std::abs(e.dot(s)) >= cos_cone * len) ++support;
      }
      restored[v] = support >= kSupport;
    }
  });
  for (std::size_t v = 0; v < nv; ++v)
    if (restored[v]) kept[v] |= kFeatureGap;
}

}  // namespace

DetectionResult detect_feature_points(const TriMesh& mesh, const RingAdjacency& ring,
                                      const TensorFrames& frames,
                                      const std::vector<Saliency>& saliency,
                                      const Curvatures& curvature, const DetectionParams& params,
                                      const Curvatures* gap_curvature) {
  if (!(params.gap_ratio > 1.0)) throw InvalidInput("gap ratio e must be > 1");
  if (params.ring < 1 || params.ring > 4) throw InvalidInput("detection ring must be in 1..4");
  if (!(params.flat_curvature >= 0.0)) throw InvalidInput("flat curvature floor must be >= 0 (0 = automatic)");
  if (!(params.flat_floor_min > 0.0 && params.flat_floor_min <= params.flat_floor_max))
    throw InvalidInput("automatic flat floor: need 0 < min <= max");
  if (!(params.orthogonal_angle_deg > 0.0 && params.orthogonal_angle_deg <= 90.0))
    throw InvalidInput("orthogonal angle must be in (0, 90] degrees");
  if (!(params.crease_neighbour_fraction >= 0.0 && params.crease_neighbour_fraction < 1.0))
    throw InvalidInput("crease neighbour fraction must be in [0, 1)");
  if (!(params.gap_crease_crossing_deg >= 0.0 && params.gap_crease_crossing_deg < 90.0))
    throw InvalidInput("gap crease crossing angle must be in [0, 90) degrees");
  const std::size_t nv = mesh.n_vertices();
  const double ebar = mesh.mean_edge_length > 0 ? mesh.mean_edge_length : 1.0;
  if (ring.k != params.ring) throw InvalidInput("detection: ring adjacency of the wrong depth");
  const double floor = params.flat_curvature > 0.0 ? params.flat_curvature
                                                   : automatic_flat_floor(mesh, saliency, curvature, params);
  Context ctx{mesh, frames, saliency, curvature, params, ring, floor / ebar, nullptr, 0.0, {}};
  if (gap_curvature && params.gap_half_step) {
    if (gap_curvature->k1.size() != nv) throw InvalidInput("detection: C1 estimate of the wrong size");
    ctx.gap_curv = gap_curvature;
    ctx.gap_floor = (params.flat_curvature > 0.0 ? params.flat_curvature
                                                 : automatic_flat_floor(mesh, saliency, *gap_curvature, params)) /
                    ebar;
  }
  if (params.gap_half_step && params.gap_crease_min_piece > 1)
    ctx.near_crease_line = near_crease_lines(mesh, ring, saliency, params.gap_crease_min_piece);
  const double cos_orthogonal = std::cos(params.orthogonal_angle_deg * std::numbers::pi / 180.0);

  DetectionResult r;
  r.flat_floor = floor;
  std::vector<std::uint8_t> raw(nv, 0);
  r.convexity.assign(nv, 0);
  r.line_direction.assign(3 * nv, 0.0);
  std::vector<double>& along_e3 = r.line_direction;  // the line direction used by the filter
  std::vector<double> across_e2(3 * nv, 0.0);  // E2 used for V_F / V_B
  std::vector<double> step(nv, 0.0);           // | |k1(V_F)| − |k1(V_B)| |: the step's slope
  // Half-step C1: the inflection-like valley on the profile's low side (kNone if none).
  std::vector<std::uint32_t> valley(params.gap_half_step ? nv : 0, kNone);

  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 512), [&](const auto& range) {
    for (std::size_t vi = range.begin(); vi != range.end(); ++vi) {
      const auto v = static_cast<std::uint32_t>(vi);
      if (mesh.is_isolated(v)) continue;
      const Eigen::Vector3d n = vec(frames.e1, v);
      if (sharp_condition(ctx, v, &r.convexity[v])) {
        raw[v] |= kFeatureSharp;  // C0: IsSharpVtx
        for (int k = 0; k < 3; ++k) along_e3[3 * v + k] = frames.e3[3 * v + k];
        continue;
      }
      if (!ctx.flat(v) && !curvature.degenerate[v])
        r.convexity[v] = curvature.k1[v] > 0 ? 1 : -1;
      // C2 (zero crossing) before across(): it also fires where V's estimate is isotropic.
      const Eigen::Vector3d across_turn = orthogonal_turn(ctx, v, cos_orthogonal);
      if (across_turn.squaredNorm() > 0.0) {
        raw[v] |= kFeatureOrthogonal;
        // The line runs across the walk; kept below (V's own E2 is arbitrary in the band).
        const Eigen::Vector3d line = n.cross(across_turn);
        for (int k = 0; k < 3; ++k) along_e3[3 * v + k] = line[k];
      }
      if (!ctx.valid(v)) {
        // C1 beside a crease (CAD path's neighbour test, Context::valid_for_gap()): V's own
        // one-sided estimate gives E2 where it is clearly anisotropic.
        if (!beside_crease_candidate(ctx, v)) continue;
        const Eigen::Vector3d t = vec(curvature.d1, v);
        const Eigen::Vector3d s = n.cross(t);
        for (int k = 0; k < 3; ++k) across_e2[3 * v + k] = t[k];
        if (!(raw[v] & kFeatureOrthogonal))
          for (int k = 0; k < 3; ++k) along_e3[3 * v + k] = s[k];
        const std::uint32_t f = ctx.along(v, t), b = ctx.along(v, -t);
        std::uint32_t unused = kNone;
        if (f != kNone && b != kNone && gap_condition(ctx, v, t, f, b, &unused)) raw[v] |= kFeatureGap;
        continue;
      }
      const Eigen::Vector3d t = ctx.across(v);
      if (t.squaredNorm() == 0.0) continue;
      const Eigen::Vector3d s = n.cross(t);
      // across_e2 is the E2 the C1 tests used (thin_gap_band reads it); a C2 point keeps the
      // line direction of its turn.
      for (int k = 0; k < 3; ++k) across_e2[3 * v + k] = t[k];
      if (!(raw[v] & kFeatureOrthogonal))
        for (int k = 0; k < 3; ++k) along_e3[3 * v + k] = s[k];
      const std::uint32_t f = ctx.along(v, t), b = ctx.along(v, -t);
      if (f == kNone || b == kNone) continue;
      if (ctx.valid(f) && ctx.valid(b))
        step[v] = std::abs(std::abs(curvature.k1[f]) - std::abs(curvature.k1[b]));
      std::uint32_t low_valley = kNone;
      if (gap_condition(ctx, v, t, f, b, &low_valley)) raw[v] |= kFeatureGap;
      if (params.gap_half_step) valley[v] = low_valley;
      if (!params.orthogonal_crossing && orthogonal_sides_condition(ctx, v, t, s, cos_orthogonal))
        raw[v] |= kFeatureOrthogonal;
      if (sign_condition(ctx, v, t, f, b)) {
        raw[v] |= kFeatureSign;
        r.convexity[v] = 0;  // an inflection point is neither side
      }
    }
  });

  // Thinning of C1 (non-maximum suppression, as in Canny's edge detector): the ratio test fires
  // over the whole width of a curvature step that the 1-ring estimate or the smoothing has
  // spread over several edges, while the boundary itself is where the step is steepest. A gap
  // point is kept only where |k1(V_F)| − |k1(V_B)| is not exceeded by its 1-ring neighbours
  // along ±E2 (docs/method.md).
  if (params.thin_gap_band) {
    std::vector<std::uint8_t> thinned = raw;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 512), [&](const auto& range) {
      for (std::size_t vi = range.begin(); vi != range.end(); ++vi) {
        const auto v = static_cast<std::uint32_t>(vi);
        if (!(raw[v] & kFeatureGap)) continue;
        const Eigen::Vector3d t = vec(across_e2, v);
        for (const Eigen::Vector3d& dir : {t, Eigen::Vector3d(-t)}) {
          const std::uint32_t best = detail::best_aligned(mesh, frames.e1, v, mesh.neighbours_of(v), dir);
          if (best != kNone && step[best] > step[v]) thinned[v] &= std::uint8_t(~kFeatureGap);
        }
      }
    });
    raw.swap(thinned);
  }

  // Consistency filter (§3.2, last paragraph).
  r.feature = params.consistency_filter
                  ? consistency_filter(mesh, ring, frames, saliency, raw, along_e3, params.crease_neighbour_fraction,
                                       params.consistency_filter_sharp)
                  : raw;
  // Half-step C1 points the filter dropped are kept where their line goes on within a cone
  // (DetectionParams::gap_filter_cone_deg): at least two other C1 candidates of V's ring lie
  // within the cone's angle of ±E3. The half-step points are a band one vertex wide, and on an
  // irregular mesh the single ring vertex best aligned with E3 is often its neighbour beside the
  // line, not along it, the more so as noise turns E3 (docs/method.md, "Strong noise: C1 runs
  // through the consistency filter"). Before the flank filter, which reads the result.
  if (params.gap_half_step && params.consistency_filter && params.gap_filter_cone_deg > 0.0)
    keep_gap_runs(mesh, ring, frames, saliency, raw, along_e3, params.gap_filter_cone_deg, r.feature);

  // A half-step C1 point whose profile fell into an inflection is the inflection's blurred flank
  // (|k1| dips to zero there, and the point sits 2–3 ē beside the inflection line): no gap if
  // its valley is on a C3 line — at least three C3 points, after the consistency filter, among
  // the valley vertex and its 1-ring. Across a narrow flat strip between a convex and a concave
  // fillet the smoothed profile looks the same, but its zero crossing is not steep and only
  // scattered C3 points are found there: those gap points stay (docs/method.md).
  // And at least two of those C3 points hold with the flat floor at its lower clamp too: the
  // automatic floor grows with the noise, and from about 0.3 ē it makes the strip's middle flat
  // enough for C3 to fire along it as densely as on a real inflection (docs/method.md, "Strong
  // noise: the flank filter"); the smoothed profiles themselves do not change with the noise.
  if (params.gap_half_step && params.inflection_flank_filter) {
    Context quiet = ctx;
    quiet.floor = std::min(ctx.floor, params.flat_floor_min / ebar);
    const bool same_floor = quiet.floor == ctx.floor;
    auto quiet_inflection_point = [&](std::uint32_t w) {
      if (!(r.feature[w] & kFeatureSign)) return false;
      if (same_floor) return true;
      if (!ctx.valid(w)) return false;
      const Eigen::Vector3d t = quiet.across(w);
      if (t.squaredNorm() == 0.0) return false;
      const std::uint32_t f = quiet.along(w, t), b = quiet.along(w, -t);
      return f != kNone && b != kNone && sign_condition(quiet, w, t, f, b);
    };
    // Or (sign_run_length) the valley vertex or a 1-ring member of it is a C3 point on a run of
    // at least that many C3 points connected by mesh edges. Where the line has a hole or drifts
    // off its rows (the noisy inflection part near its end walls, where the smoothed zero
    // crossing moves up to 1.3 ē towards the convex side) three C3 points rarely meet in one
    // 1-ring, and the flank points left there linked into the C3 line, which the kind split
    // then cut into C1 pieces. A narrow flat strip between a convex and a concave fillet has
    // C3 points in runs of one to seven (the noisy revolved part at 0.1 ē), and its boundaries
    // stay; a wider strip has longer runs (14 on fandisk_noisy0.1's, 6 ē wide), but its
    // boundaries' valleys are 4–5 ē off, an inflection's flanks 1.7–2.5 ē. Only where the flat
    // floor is at most its lower clamp: above it the strip's runs are as long as a line's (11 to
    // 37 on the revolved part at 0.3 ē; docs/method.md, "C3 runs").
    const auto min_run = static_cast<std::uint32_t>(std::max(params.sign_run_length, 0));
    const bool sign_runs = min_run > 0 && same_floor;
    // Each C3 point's run: its piece of C3 points connected by mesh edges.
    const std::vector<std::uint32_t> run =
        sign_runs ? piece_sizes(mesh, [&](std::uint32_t v) { return (r.feature[v] & kFeatureSign) != 0; })
                  : std::vector<std::uint32_t>{};
    auto on_run = [&](std::uint32_t w) { return sign_runs && run[w] >= min_run; };
    std::vector<std::uint8_t> flank(nv, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 512), [&](const auto& range) {
      for (std::size_t vi = range.begin(); vi != range.end(); ++vi) {
        const std::uint32_t u = valley[vi];
        if (u == kNone || !(r.feature[vi] & kFeatureGap)) continue;
        int signs = (r.feature[u] & kFeatureSign) != 0, quiet_signs = quiet_inflection_point(u);
        const bool near_valley = (mesh.position(u) - mesh.position(static_cast<std::uint32_t>(vi))).norm() <= 4.0 * ebar;
        bool run_beside = near_valley && on_run(u);
        for (std::uint32_t w : mesh.neighbours_of(u)) {
          signs += (r.feature[w] & kFeatureSign) != 0;
          quiet_signs += quiet_inflection_point(w);
          run_beside = run_beside || (near_valley && on_run(w));
        }
        flank[vi] = (signs >= 3 && quiet_signs >= 2) || run_beside;
      }
    });
    for (std::size_t v = 0; v < nv; ++v)
      if (flank[v]) {
        r.feature[v] &= std::uint8_t(~kFeatureGap);
        ++r.n_flank_removed;
        if (!r.feature[v]) raw[v] = 0;  // not the consistency filter's
      }
  }

  for (std::size_t v = 0; v < nv; ++v) {
    if (raw[v] && !r.feature[v]) ++r.n_filtered_out;
    const std::uint8_t fb = r.feature[v];
    r.n_points += fb != 0;
    r.n_sharp += (fb & kFeatureSharp) != 0;
    r.n_gap += (fb & kFeatureGap) != 0;
    r.n_orthogonal += (fb & kFeatureOrthogonal) != 0;
    r.n_sign += (fb & kFeatureSign) != 0;
  }
  return r;
}

namespace {

Context context_of(const DetectionInputs& in) {
  const double ebar = in.mesh.mean_edge_length > 0 ? in.mesh.mean_edge_length : 1.0;
  Context ctx{in.mesh, in.frames, in.saliency, in.curvature, in.params, in.ring, in.flat_floor / ebar, nullptr, 0.0, {}};
  if (in.params.gap_half_step && in.params.gap_crease_min_piece > 1)
    ctx.near_crease_line = in.near_crease_line ? *in.near_crease_line
                                               : near_crease_lines(in.mesh, in.ring, in.saliency, in.params.gap_crease_min_piece);
  return ctx;
}

// What detect_feature_points() has at a surface vertex before C1–C3: E2 (t), n × t, and the
// neighbours along ±t; ok = false where it goes no further (no direction, invalid estimate,
// a missing neighbour).
struct Sides {
  Eigen::Vector3d t, s;
  std::uint32_t f = kNone, b = kNone;
  bool ok = false;
};

Sides sides_at(const Context& ctx, std::uint32_t v) {
  Sides x;
  if (ctx.mesh.is_isolated(v) || ctx.saliency[v] != Saliency::surface) return x;
  x.t = ctx.across(v);
  if (x.t.squaredNorm() == 0.0 || !ctx.valid(v)) return x;
  x.s = vec(ctx.frames.e1, v).cross(x.t);
  x.f = ctx.along(v, x.t), x.b = ctx.along(v, -x.t);
  x.ok = x.f != kNone && x.b != kNone;
  return x;
}

double cos_orthogonal_of(const DetectionParams& p) { return std::cos(p.orthogonal_angle_deg * std::numbers::pi / 180.0); }

}  // namespace

bool c0_sharp_point(const DetectionInputs& in, std::uint32_t v, std::int8_t* convexity) {
  if (in.mesh.is_isolated(v)) return false;
  std::int8_t c = 0;
  const bool sharp = sharp_condition(context_of(in), v, &c);
  if (convexity) *convexity = c;
  return sharp;
}

bool c1_gap_point(const DetectionInputs& in, std::uint32_t v) {
  const Context ctx = context_of(in);
  Sides x = sides_at(ctx, v);
  if (!x.ok && beside_crease_candidate(ctx, v) && in.saliency[v] == Saliency::surface) {
    // As detect_feature_points() does beside a crease: V's own E2.
    x.t = vec(in.curvature.d1, v);
    x.f = ctx.along(v, x.t), x.b = ctx.along(v, -x.t);
    x.ok = x.f != kNone && x.b != kNone;
  }
  std::uint32_t valley = kNone;
  return x.ok && gap_condition(ctx, v, x.t, x.f, x.b, &valley);
}

bool c2_orthogonal_point(const DetectionInputs& in, std::uint32_t v) {
  const Context ctx = context_of(in);
  if (in.mesh.is_isolated(v) || in.saliency[v] != Saliency::surface) return false;
  if (in.params.orthogonal_crossing) return orthogonal_turn(ctx, v, cos_orthogonal_of(in.params)).squaredNorm() > 0.0;
  const Sides x = sides_at(ctx, v);
  return x.ok && orthogonal_sides_condition(ctx, v, x.t, x.s, cos_orthogonal_of(in.params));
}

bool c3_sign_point(const DetectionInputs& in, std::uint32_t v) {
  const Context ctx = context_of(in);
  const Sides x = sides_at(ctx, v);
  return x.ok && sign_condition(ctx, v, x.t, x.f, x.b);
}

}  // namespace fl
