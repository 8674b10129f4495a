// §3.3: from the band of characteristic points to lines. The paper sketches it in one
// paragraph (representatives = projected centroids of 2- or 3-ring neighbourhoods, traced along
// E3, interpolated); docs/method.md records each step chosen here and why. trace_lines() at the
// end is the driver: it calls the named steps of tracing.h and line_steps.h in order.
#include "featurelines/tracing.h"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>
#include <unordered_map>
#include <unordered_set>

#include "detail/disjoint_sets.h"
#include "detail/neighbourhood.h"
#include "featurelines/cancel.h"
#include "featurelines/errors.h"
#include "featurelines/line_steps.h"

namespace fl {
namespace {

constexpr std::uint32_t kNone = detail::kNoVertex;
// crease_tree_links(): branches shallower than kTreeTwig (ē) are a wide band's side points; a
// branch's direction is read over kTreeArm (ē, past the band's zig-zag).
constexpr double kTreeTwig = 2.0, kTreeArm = 3.0;
// With crease_tree_links: demote_crease_corners() runs until a round demotes none (bounded).
constexpr int kDemoteRounds = 8;
static_assert(kNone == kNoRepresentative);
Eigen::Vector3d vec(const std::vector<double>& a, std::size_t v) { return detail::vec3(a, v); }

double mean_edge_of(const TriMesh& mesh) { return mesh.mean_edge_length > 0 ? mesh.mean_edge_length : 1.0; }

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, §5.1.5).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                                    const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

// The 1-ring vertex of v best aligned with dir in v's tangent plane (within 60°).
std::uint32_t along(const TriMesh& mesh, const std::vector<double>& normals, std::uint32_t v,
                    const Eigen::Vector3d& dir) {
  return detail::best_aligned(mesh, normals, v, mesh.neighbours_of(v), dir);
}

// The C1 recentring profile of locate_points(): from v up to 4 steps along +d1 (side 0) or −d1
// (side 1); visit(next) returns false to stop. Shared with localisation_vertices(), which must
// reach every vertex the profile can read.
template <class Visit>
void walk_across(const TriMesh& mesh, const TensorFrames& frames, const Curvatures& curvature,
                 std::uint32_t v, int side, Visit&& visit) {
  const Eigen::Vector3d t = vec(curvature.d1, v);
  const Eigen::Vector3d dir = side == 0 ? t : Eigen::Vector3d(-t);
  std::uint32_t cur = v;
  for (int step = 0; step < 4; ++step) {
    const std::uint32_t nxt = along(mesh, frames.e1, cur, dir);
    if (nxt == kNone || !visit(nxt)) return;
    cur = nxt;
  }
}

bool is_recentred(std::uint8_t bits, const TracingParams& params) {
  return params.recentre_gap_points && !(bits & kFeatureSharp) && (bits & kFeatureGap);
}

// C2 and C3 points recentred on the crossing of their indicator (recentre_orthogonal_points,
// recentre_sign_points): points neither sharp nor gap (those have their own placement).
enum class Crossing { none, orthogonal, sign };
Crossing crossing_of(std::uint8_t bits, const TracingParams& params) {
  if (bits & (kFeatureSharp | kFeatureGap)) return Crossing::none;
  if (params.recentre_orthogonal_points && (bits & kFeatureOrthogonal)) return Crossing::orthogonal;
  if (params.recentre_sign_points && (bits & kFeatureSign)) return Crossing::sign;
  return Crossing::none;
}

// Where a C2 or C3 boundary crosses the band at v. With t the line direction detection
// evaluated v with and s across it, the indicator is the dominance |κ_u(t)| − |κ_u(s)| (C2:
// it changes sign where the principal direction turns) or the normal curvature across the
// line κ_u(s) (C3: it changes sign at the inflection). The profile is up to 3 vertices each
// way along ±s; the level is halfway between its extremes (the two sides' plateaus, i.e. the
// centre of the blurred step — zero lies towards the side of smaller contrast: the revolved
// part's cylinder 1/1.9 against its fillet 1/1.1, the inflection part's arcs 1/0.8 and 1/0.6);
// the point moves to the level's crossing nearest v, linearly interpolated, if within 2 ē.
// Detection marks the vertices next to the turn on one side only (whichever estimate
// straddles it), up to one edge off the boundary: 0.86 ē on the revolved part's circle, the
// largest distance of any clean line before this step.
Eigen::Vector3d crossing_point(const TriMesh& mesh, const TensorFrames& frames, const Curvatures& curvature,
                               const DetectionResult& detection, std::uint32_t v, Crossing kind, double ebar) {
  const Eigen::Vector3d pv = mesh.position(v);
  const std::size_t nv = mesh.n_vertices();
  if (detection.line_direction.size() != 3 * nv) return pv;
  const Eigen::Vector3d n = vec(frames.e1, v);
  Eigen::Vector3d t = vec(detection.line_direction, v);
  t -= t.dot(n) * n;
  if (!(t.squaredNorm() > 1e-20)) return pv;
  t.normalize();
  const Eigen::Vector3d s = n.cross(t);
  auto usable = [&](std::uint32_t u) { return !curvature.near_sharp[u] && !curvature.degenerate[u]; };
  auto indicator = [&](std::uint32_t u) {
    const Eigen::Vector3d nu = vec(frames.e1, u);
    Eigen::Vector3d tu = t - t.dot(nu) * nu;
    tu = tu.squaredNorm() > 1e-20 ? tu.normalized() : t;  // u's normal along t: keep t
    const double c = vec(curvature.d1, u).dot(tu), c2 = std::min(c * c, 1.0);
    const double kt = curvature.k1[u] * c2 + curvature.k2[u] * (1.0 - c2);
    const double ks = curvature.k1[u] * (1.0 - c2) + curvature.k2[u] * c2;
    return kind == Crossing::orthogonal ? std::abs(kt) - std::abs(ks) : ks;
  };
  if (!usable(v)) return pv;
  // A C2 or C3 point beside a C1 band (a gap point in its 2-ring) is a stray of that band —
  // the blended corners of the rounded box have a few, a noisy fillet's edge has some — and is
  // averaged with the band's points or linked beside them: moved alone, it left the band and
  // split its line (a face loop of the rounded box; the noisy revolved part's flange round).
  for (std::uint32_t u : mesh.neighbours_of(v)) {
    if (detection.feature[u] & kFeatureGap) return pv;
    for (std::uint32_t w : mesh.neighbours_of(u))
      if (detection.feature[w] & kFeatureGap) return pv;
  }
  std::array<std::vector<std::uint32_t>, 2> side;
  for (int k = 0; k < 2; ++k) {
    const Eigen::Vector3d dir = k == 0 ? s : Eigen::Vector3d(-s);
    std::uint32_t cur = v;
    for (int step = 0; step < 3; ++step) {
      const std::uint32_t nxt = along(mesh, frames.e1, cur, dir);
      if (nxt == kNone || nxt == v || !usable(nxt)) break;
      side[k].push_back(nxt);
      cur = nxt;
    }
  }
  double hi = indicator(v), lo = hi;
  for (const auto& sd : side)
    for (std::uint32_t u : sd) hi = std::max(hi, indicator(u)), lo = std::min(lo, indicator(u));
  // Both sides clear, the weaker at least a third of the stronger: where one side is isotropic
  // or flat (a cylinder running into a blended corner's sphere) the "crossing" is a ramp into
  // noise, and moving such stray points along it joined three face loops of the rounded box
  // at a corner into one line.
  if (!(hi > 0.0 && lo < 0.0) || std::min(hi, -lo) < std::max(hi, -lo) / 3.0) return pv;
  const double level = 0.5 * (hi + lo);
  // Nearer vertex pairs first: (v, first of either side), then one step out.
  for (std::size_t step = 0; step < 3; ++step)
    for (int k = 0; k < 2; ++k) {
      if (step >= side[k].size()) continue;
      const std::uint32_t a = step == 0 ? v : side[k][step - 1], b = side[k][step];
      const double da = indicator(a) - level, db = indicator(b) - level;
      if ((da < 0) == (db < 0) || da == db) continue;
      const double frac = da / (da - db);
      const Eigen::Vector3d q = mesh.position(a) + frac * (mesh.position(b) - mesh.position(a));
      return (q - pv).norm() <= 2.0 * ebar ? q : pv;
    }
  return pv;
}

LineKind kind_of(std::uint8_t bits, std::int8_t convexity) {
  if (bits & kFeatureSign) return LineKind::inflection;
  return convexity < 0 ? LineKind::concave : LineKind::convex;
}

// Hashed grids of cubic cells: the key of the cell of p, and the entries of the 27 cells
// around it (a radius of at least one cell).
std::uint64_t cell_key(const Eigen::Vector3d& p, double size, long long dx = 0, long long dy = 0, long long dz = 0) {
  const long long c[3] = {(long long)std::floor(p[0] / size) + dx, (long long)std::floor(p[1] / size) + dy,
                          (long long)std::floor(p[2] / size) + dz};
  return (std::uint64_t(c[0]) * 73856093ull) ^ (std::uint64_t(c[1]) * 19349663ull) ^
         (std::uint64_t(c[2]) * 83492791ull);
}

template <class Cells, class Fn>
void for_cells_around(const Cells& cells, const Eigen::Vector3d& p, double size, Fn&& fn) {
  for (long long dx = -1; dx <= 1; ++dx)
    for (long long dy = -1; dy <= 1; ++dy)
      for (long long dz = -1; dz <= 1; ++dz) {
        const auto it = cells.find(cell_key(p, size, dx, dy, dz));
        if (it == cells.end()) continue;
        for (const auto& e : it->second) fn(e);
      }
}

// The link reaches of TracingParams, in length units. C1 representatives may link farther
// (max_link_c1); the grid's cells are as wide as the longest link, so that for_near() covers it.
struct LinkReach {
  double c0 = 0.0, c1 = 0.0, cell = 0.0, cos_link = 1.0, cos_c1_turn = -1.0;
  LinkReach(const TracingParams& params, double ebar)
      : c0(params.max_link * ebar),
        c1(std::max(params.max_link_c1 > 0.0 ? params.max_link_c1 : params.max_link, 0.0) * ebar),
        cell(std::max(c0, c1)),
        cos_link(std::cos(params.link_angle_deg * std::numbers::pi / 180.0)),
        cos_c1_turn(params.c1_normal_turn_deg > 0.0 ? std::cos(params.c1_normal_turn_deg * std::numbers::pi / 180.0)
                                                     : -1.0) {}
};

// The representatives in a grid of LinkReach::cell cells; for_near(p, fn) visits (at least)
// every representative within one cell of p, in a fixed order (cells, then index).
class RepresentativeGrid {
 public:
  RepresentativeGrid(const std::vector<Representative>& reps, double cell) : cell_(cell) {
    for (std::uint32_t i = 0; i < reps.size(); ++i) cells_[cell_key(reps[i].position, cell_)].push_back(i);
  }
  template <class Fn>
  void for_near(const Eigen::Vector3d& p, Fn&& fn) const {
    for_cells_around(cells_, p, cell_, fn);
  }

 private:
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> cells_;
};

std::uint64_t pair_key(std::uint32_t a, std::uint32_t b) { return (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b); }

double polyline_length_of(const std::vector<Representative>& reps, const std::vector<std::uint32_t>& r) {
  double l = 0.0;
  for (std::size_t k = 0; k + 1 < r.size(); ++k) l += (reps[r[k + 1]].position - reps[r[k]].position).norm();
  return l;
}

}  // namespace

Eigen::Vector3d project_to_mesh(const TriMesh& mesh, const Eigen::Vector3d& point,
                                std::uint32_t hint, std::uint32_t* vertex) {
  std::uint32_t v = hint;
  double best = (mesh.position(v) - point).squaredNorm();
  // Greedy descent to the nearest vertex; bounded so that a pathological mesh cannot hang it.
  for (int step = 0; step < 100000; ++step) {
    std::uint32_t next = v;
    for (std::uint32_t u : mesh.neighbours_of(v)) {
      const double d = (mesh.position(u) - point).squaredNorm();
      if (d < best) best = d, next = u;
    }
    if (next == v) break;
    v = next;
  }
  if (vertex) *vertex = v;
  Eigen::Vector3d closest = mesh.position(v);
  double closest_d = best;
  auto try_faces = [&](std::uint32_t w) {
    for (std::uint32_t f : mesh.faces_of(w)) {
      const Eigen::Vector3d c = closest_on_triangle(point, mesh.position(mesh.corner(f, 0)),
                                                    mesh.position(mesh.corner(f, 1)),
                                                    mesh.position(mesh.corner(f, 2)));
      const double d = (c - point).squaredNorm();
      if (d < closest_d) closest_d = d, closest = c;
    }
  };
  try_faces(v);
  for (std::uint32_t u : mesh.neighbours_of(v)) try_faces(u);
  return closest;
}

std::vector<std::uint32_t> localisation_vertices(const TriMesh& mesh, const TensorFrames& frames,
                                                 const Curvatures& curvature,
                                                 const DetectionResult& detection,
                                                 const TracingParams& params) {
  std::vector<std::uint32_t> out;
  const std::size_t nv = mesh.n_vertices();
  for (std::size_t v = 0; v < nv; ++v) {
    if (!detection.feature[v] || !is_recentred(detection.feature[v], params)) continue;
    out.push_back(static_cast<std::uint32_t>(v));
    // Without the stop on invalid estimates: a superset of what the profile reads.
    for (int s = 0; s < 2; ++s)
      walk_across(mesh, frames, curvature, static_cast<std::uint32_t>(v), s, [&](std::uint32_t nxt) {
        out.push_back(nxt);
        return true;
      });
  }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<Eigen::Vector3d> locate_points(const TriMesh& mesh, const TensorFrames& frames,
                                           const Curvatures& curvature, const Curvatures& fine,
                                           const DetectionResult& detection, const TracingParams& params) {
  const std::size_t nv = mesh.n_vertices();
  const double ebar = mean_edge_of(mesh);
  std::vector<Eigen::Vector3d> point_pos(nv);
  for (std::size_t v = 0; v < nv; ++v) {
    if (!detection.feature[v]) continue;
    point_pos[v] = mesh.position(v);
    const std::uint8_t bits = detection.feature[v];
    if (const Crossing kind = crossing_of(bits, params); kind != Crossing::none) {
      point_pos[v] =
          crossing_point(mesh, frames, curvature, detection, static_cast<std::uint32_t>(v), kind, ebar);
      continue;
    }
    if (!is_recentred(bits, params)) continue;
    // A 1-D profile across the band: up to 4 steps each way, stopping at invalid estimates.
    std::array<std::vector<std::uint32_t>, 2> side;
    for (int s = 0; s < 2; ++s)
      walk_across(mesh, frames, curvature, static_cast<std::uint32_t>(v), s, [&](std::uint32_t nxt) {
        if (fine.near_sharp[nxt] || fine.degenerate[nxt]) return false;
        side[s].push_back(nxt);
        return true;
      });
    auto plateau = [&](const std::vector<std::uint32_t>& s) {
      double m = 0.0;
      for (std::uint32_t u : s) m = std::max(m, std::abs(fine.k1[u]));
      return m;
    };
    const int high = plateau(side[0]) >= plateau(side[1]) ? 0 : 1;
    std::vector<std::uint32_t> profile(side[1 - high].rbegin(), side[1 - high].rend());
    profile.push_back(static_cast<std::uint32_t>(v));
    profile.insert(profile.end(), side[high].begin(), side[high].end());
    // orient_gap_profile: the low end is the one whose two outermost values are lower. On a noisy
    // estimate one spike can make the wrong side "high" (or a side end at v), and the profile
    // then falls from v with no rising crossing: the point stayed where detection put it.
    if (params.orient_gap_profile && profile.size() >= 4) {
      auto m = [&](std::size_t i) { return std::abs(fine.k1[profile[i]]); };
      const std::size_t n = profile.size();
      if (m(0) + m(1) > m(n - 1) + m(n - 2)) std::reverse(profile.begin(), profile.end());
    }
    const double target = 0.5 * std::max(plateau(side[high]), std::abs(fine.k1[v]));
    for (std::size_t i = 1; i < profile.size(); ++i) {
      const double a = std::abs(fine.k1[profile[i - 1]]), b = std::abs(fine.k1[profile[i]]);
      if (b >= target && a < target) {
        const double frac = (target - a) / (b - a);
        const Eigen::Vector3d q = mesh.position(profile[i - 1]) +
                                  frac * (mesh.position(profile[i]) - mesh.position(profile[i - 1]));
        if ((q - mesh.position(v)).norm() <= 3.0 * ebar) point_pos[v] = q;
        break;
      }
    }
  }
  return point_pos;
}

// crease_convexity() (tracing.h): the fit's why is there and in docs/method.md §3.3.
std::vector<float> crease_convexity(const TriMesh& mesh, const TensorFrames& frames,
                                    const std::vector<Saliency>& saliency, const DetectionResult& detection,
                                    double radius, std::vector<float>* kink_share) {
  const std::size_t nv = mesh.n_vertices();
  const double ebar = mean_edge_of(mesh), r = radius * ebar;
  if (kink_share) kink_share->assign(nv, -1.0f);
  const int rings = std::max(1, static_cast<int>(std::ceil(1.5 * radius)));
  std::vector<float> out(nv, 0.0f);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 256), [&](const auto& range) {
    RingScratch scratch;
    std::vector<std::uint32_t> ring;
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      if (!(detection.feature[v] & kFeatureSharp) || saliency[v] == Saliency::corner) continue;
      // The reference plane: the mean of the faces' normals around the crease (both sides'
      // bisector), not E1 — at a crease E1 can be either side's normal (a 90° edge's tensor has
      // two equal eigenvalues), over whose plane one side rises straight up. E3, the crease's
      // direction, is well defined there.
      const Eigen::Vector3d p = mesh.position(static_cast<std::uint32_t>(v));
      k_ring(mesh, static_cast<std::uint32_t>(v), rings, scratch, ring);
      const Eigen::Vector3d t = vec(frames.e3, v);
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      for (std::uint32_t u : ring)
        if ((mesh.position(u) - p).squaredNorm() <= r * r)
          for (std::uint32_t f : mesh.faces_of(u)) n += mesh.face_cross(f);
      n -= n.dot(t) * t;
      if (!(n.norm() > 0)) continue;
      n.normalize();
      const Eigen::Vector3d across = n.cross(t);
      Eigen::Matrix4d ata = Eigen::Matrix4d::Zero();
      Eigen::Vector4d atb = Eigen::Vector4d::Zero();
      double btb = 0.0;
      int count = 0;
      for (std::uint32_t u : ring) {
        const Eigen::Vector3d d = mesh.position(u) - p;
        if (d.squaredNorm() > r * r) continue;
        const double sv = d.dot(across) / ebar, h = d.dot(n) / ebar;
        const Eigen::Vector4d row(1.0, sv, std::abs(sv), sv * sv);
        ata.noalias() += row * row.transpose();
        atb.noalias() += row * h;
        btb += h * h;
        ++count;
      }
      if (count < 8) continue;
      Eigen::LDLT<Eigen::Matrix4d> ldlt(ata);
      if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) continue;
      const Eigen::Vector4d x = ldlt.solve(atb);
      const double rss = std::max(0.0, btb - x.dot(atb));
      const double var_c = rss / (count - 4) * ldlt.solve(Eigen::Vector4d::Unit(2))[2];
      if (!std::isfinite(x[2]) || !(var_c > 0) || !std::isfinite(var_c)) continue;
      out[v] = static_cast<float>(std::clamp(-x[2] / std::sqrt(var_c), -1e3, 1e3));
      if (kink_share) {
        const double kink = std::abs(x[2]), bend = std::abs(x[3]) * radius;
        if (kink + bend > 0.0) (*kink_share)[v] = static_cast<float>(kink / (kink + bend));
      }
    }
  });
  return out;
}

std::vector<Representative> make_representatives(const TriMesh& mesh, const TensorFrames& frames,
                                                  const std::vector<Saliency>& saliency,
                                                  const Curvatures& curvature,
                                                  const DetectionResult& detection,
                                                  const std::vector<Eigen::Vector3d>& point_pos,
                                                  const TracingParams& params) {
  const std::size_t nv = mesh.n_vertices();
  const double ebar = mean_edge_of(mesh);
  // The crease kinds from the surface around the points where asked (crease_convexity()):
  // C0 points are gathered by their fitted kind (a corner, which has no fit, by the 1-ring
  // test), and the representative carries the summed evidence that split_by_kind() reads
  // along the chain.
  const bool fitted_kinds = params.crease_side_radius > 0.0;
  std::vector<float> kink_share;
  const std::vector<float> crease_side =
      fitted_kinds ? crease_convexity(mesh, frames, saliency, detection, params.crease_side_radius, &kink_share)
                   : std::vector<float>{};
  auto convexity = [&](std::uint32_t u) -> std::int8_t {
    if (!fitted_kinds || !(detection.feature[u] & kFeatureSharp) || crease_side[u] == 0.0f)
      return detection.convexity[u];
    return crease_side[u] > 0 ? 1 : -1;
  };
  std::vector<Representative> reps;
  std::vector<std::uint8_t> covered(nv, 0);
  RingScratch scratch;
  std::vector<std::uint32_t> ring, gathered;
  for (std::uint32_t v = 0; v < nv; ++v) {
    if (!detection.feature[v]) continue;
    const bool c0 = detection.feature[v] & kFeatureSharp;
    if (c0 && params.sharp_on_vertices) {
      Representative r;
      r.position = mesh.position(v), r.direction = vec(frames.e3, v), r.vertex = v, r.c0 = true;
      r.normal = vec(frames.e1, v);
      r.corner = saliency[v] == Saliency::corner;
      r.kind = kind_of(detection.feature[v], convexity(v));
      if (fitted_kinds) r.crease_evidence = crease_side[v], r.kink_share = kink_share[v];
      r.bits = detection.feature[v];
      reps.push_back(r);
      continue;
    }
    if (covered[v]) continue;
    k_ring(mesh, v, params.centroid_ring, scratch, ring);
    ring.push_back(v);
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    Eigen::Matrix3d field = Eigen::Matrix3d::Zero();
    std::uint8_t bits = 0;
    int votes[3] = {0, 0, 0};
    double evidence = 0.0, kink_sum = 0.0;
    int count = 0, from_detection = 0, kink_count = 0;
    bool corner = false;
    gathered.clear();
    const LineKind own_kind = kind_of(detection.feature[v], convexity(v));
    for (std::uint32_t u : ring) {
      const std::uint8_t fb = detection.feature[u];
      // Only points of the same class and kind: parallel convex and concave boundaries of a
      // small fillet lie within one centroid ring of each other and must not average.
      if (!fb || bool(fb & kFeatureSharp) != c0 || kind_of(fb, convexity(u)) != own_kind) continue;
      if (covered[u] && u != v) continue;
      // Two boundaries of one small fillet can lie within the centroid ring of each other;
      // after recentring they are apart, and a representative averages one of them only.
      if ((point_pos[u] - point_pos[v]).norm() > params.max_gather * ebar) continue;
      covered[u] = 1;
      gathered.push_back(u);
      centroid += point_pos[u];
      // The line direction: E3 at creases, k2's direction elsewhere — except at C2 and C3
      // points, whose own estimate is isotropic (in a blurred turn) or flat (on an inflection),
      // so that k2's direction is arbitrary there: the direction detection evaluated them with.
      Eigen::Vector3d d = c0 ? vec(frames.e3, u) : vec(curvature.d2, u);
      if (!c0 && (fb & (kFeatureOrthogonal | kFeatureSign)) && detection.line_direction.size() == 3 * nv) {
        const Eigen::Vector3d l = vec(detection.line_direction, u);
        if (l.squaredNorm() > 0.0) d = l, ++from_detection;
      }
      field.noalias() += d * d.transpose();
      bits |= fb;
      ++votes[int(kind_of(fb, convexity(u)))];
      if (c0 && fitted_kinds) {
        evidence += crease_side[u];
        if (kink_share[u] >= 0.0f) kink_sum += kink_share[u], ++kink_count;
      }
      corner = corner || saliency[u] == Saliency::corner;
      ++count;
    }
    centroid /= count;
    std::uint32_t near = v;
    const Eigen::Vector3d q = project_to_mesh(mesh, centroid, v, &near);
    // The line direction: the elongation of the band itself where it is clearly elongated;
    // otherwise the points' k2 (or crease) directions. The band is the better witness: on a
    // cylinder side of a boundary k2 runs along the axis, across the line.
    Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
    for (std::uint32_t u : gathered) {
      const Eigen::Vector3d d = point_pos[u] - centroid;
      spread.noalias() += d * d.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> band(spread);
    // Unless most points carry the direction detection evaluated them with (C2 / C3) and agree
    // on it (the field's top eigenvalue is ≥ 3/4 of its trace): a few points of a band two rows
    // wide can line up diagonally, and that "elongation" turned a representative by 45° and
    // broke the chain (revolved part's orthogonal circle, noisy, resolution 32: recall 0.75 →
    // 0.95). Points' k2 directions alone do not override the band: on the cylinder side of a
    // cylinder–fillet circle they all agree, across the line.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> own(field);
    const bool points_agree =
        2 * from_detection >= count && own.eigenvalues()[2] >= 0.75 * own.eigenvalues().sum();
    if (count >= 3 && band.eigenvalues()[2] > 3.0 * band.eigenvalues()[1] && !points_agree) field = spread;
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(field);
    int kind = int(std::max_element(votes, votes + 3) - votes);
    if (evidence != 0.0) kind = int(evidence > 0 ? LineKind::convex : LineKind::concave);
    Representative r;
    r.position = q, r.direction = solver.eigenvectors().col(2), r.vertex = near, r.c0 = c0;
    r.normal = vec(frames.e1, near);
    r.corner = corner && c0;
    r.kind = static_cast<LineKind>(kind);
    r.crease_evidence = static_cast<float>(evidence);
    if (kink_count > 0) r.kink_share = static_cast<float>(kink_sum / kink_count);
    r.bits = bits;
    reps.push_back(r);
  }
  return reps;
}

std::size_t demote_crease_corners(std::vector<Representative>& reps, double agreement, double radius,
                                  double mean_edge_length, int rounds) {
  if (!(agreement > 0.0) || !(radius > 0.0)) return 0;
  const double r = radius * mean_edge_length;
  const RepresentativeGrid grid(reps, r);
  std::size_t n_demoted = 0;
  for (int round = 0; round < std::max(rounds, 1); ++round) {
    std::vector<std::uint32_t> demoted;
    std::vector<Eigen::Vector3d> directions;
    for (std::uint32_t i = 0; i < reps.size(); ++i) {
      if (!reps[i].corner || !reps[i].c0) continue;
      Eigen::Matrix3d field = Eigen::Matrix3d::Zero();
      int count = 0;
      grid.for_near(reps[i].position, [&](std::uint32_t j) {
        if (j == i || reps[j].corner || !reps[j].c0) return;
        if ((reps[j].position - reps[i].position).norm() > r) return;
        field.noalias() += reps[j].direction * reps[j].direction.transpose();
        ++count;
      });
      if (count < 2) continue;
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(field);
      if (solver.eigenvalues()[2] < agreement * solver.eigenvalues().sum()) continue;
      demoted.push_back(i);
      directions.push_back(solver.eigenvectors().col(2));
    }
    // Demoted after the scan, so that a round reads the corners as the round before left them.
    for (std::size_t k = 0; k < demoted.size(); ++k) {
      reps[demoted[k]].corner = false;
      reps[demoted[k]].direction = directions[k];
    }
    n_demoted += demoted.size();
    if (demoted.empty()) break;
  }
  return n_demoted;
}

namespace {

// TracingParams::crease_tree_links (noisy path): the links of the crease representatives are
// the paths of their spanning forest, not mutual nearest neighbours. tracing.h says why.
void crease_tree_links(const std::vector<Representative>& reps, double reach, double cos_link, double ebar,
                       std::vector<std::vector<std::uint32_t>>& links) {
  const std::size_t n = reps.size();
  // Corners are nodes too: a noise corner left on a crease (fandisk_noisy0.1: three within
  // 3 ē on its 61 ē top edge, their neighbours' E3 agreeing to only 0.66–0.70) otherwise punches
  // a hole the tree routes round along the band's side points, and the line breaks there. A
  // real corner in a path is where join_at_corners() would have joined two chains anyway.
  auto usable = [&](std::uint32_t i) { return reps[i].c0; };
  auto len = [&](std::uint32_t a, std::uint32_t b) { return (reps[a].position - reps[b].position).norm(); };
  // 1. Candidate links: within reach, roughly parallel (not crossing lines), along the pair's
  //    mean direction within the link cone; weighed like link_representatives()' score.
  struct Edge {
    double w;
    std::uint32_t a, b;
  };
  std::vector<Edge> edges;
  const RepresentativeGrid grid(reps, reach);
  for (std::uint32_t i = 0; i < n; ++i) {
    if (!usable(i)) continue;
    grid.for_near(reps[i].position, [&](std::uint32_t j) {
      if (j <= i || !usable(j)) return;
      const Eigen::Vector3d d = reps[j].position - reps[i].position;
      const double l = d.norm();
      if (l <= 1e-12 * ebar || l > reach) return;
      const double dd = reps[i].direction.dot(reps[j].direction);
      if (std::abs(dd) < 0.5) return;
      const Eigen::Vector3d m = (reps[i].direction + (dd < 0 ? -1.0 : 1.0) * reps[j].direction).normalized();
      const double c = std::abs(m.dot(d)) / l;
      if (c < cos_link) return;
      edges.push_back({l * (1.0 + 2.0 * (1.0 - c)), i, j});
    });
  }
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
    return x.w != y.w ? x.w < y.w : (x.a != y.a ? x.a < y.a : x.b < y.b);
  });
  // 2. The minimum spanning forest (Kruskal).
  detail::DisjointSets forest(n);
  std::vector<std::vector<std::uint32_t>> tree(n);
  for (const Edge& e : edges) {
    if (!forest.unite(e.a, e.b)) continue;
    tree[e.a].push_back(e.b);
    tree[e.b].push_back(e.a);
  }
  // 3. The depth of every branch: for x and a tree neighbour y, the longest way from x into
  //    the part of the tree behind y (rooted order; down through the children, up through the
  //    parent).
  std::vector<std::uint32_t> par(n, kNone), order, stack;
  std::vector<std::uint8_t> seen(n, 0);
  for (std::uint32_t s = 0; s < n; ++s) {
    if (seen[s] || tree[s].empty()) continue;
    seen[s] = 1;
    stack.assign(1, s);
    while (!stack.empty()) {
      const std::uint32_t x = stack.back();
      stack.pop_back();
      order.push_back(x);
      for (std::uint32_t y : tree[x])
        if (!seen[y]) seen[y] = 1, par[y] = x, stack.push_back(y);
    }
  }
  std::vector<double> down(n, 0.0), up(n, 0.0);
  for (auto it = order.rbegin(); it != order.rend(); ++it)
    if (par[*it] != kNone) down[par[*it]] = std::max(down[par[*it]], len(*it, par[*it]) + down[*it]);
  for (std::uint32_t x : order)
    for (std::uint32_t y : tree[x]) {
      if (y == par[x]) continue;
      double other = up[x];
      for (std::uint32_t z : tree[x])
        if (z != par[x] && z != y) other = std::max(other, len(x, z) + down[z]);
      up[y] = len(x, y) + other;
    }
  auto depth = [&](std::uint32_t x, std::uint32_t y) { return par[y] == x ? len(x, y) + down[y] : up[x]; };
  // The direction of branch x → y: to the point kArm along its deepest way.
  const double arm = kTreeArm * ebar;
  auto branch_direction = [&](std::uint32_t x, std::uint32_t y) {
    std::uint32_t prev = x, cur = y;
    for (double run = len(x, y); run < arm;) {
      std::uint32_t next = kNone;
      double deepest = -1.0;
      for (std::uint32_t z : tree[cur])
        if (z != prev && depth(cur, z) > deepest) deepest = depth(cur, z), next = z;
      if (next == kNone) break;
      run += len(cur, next);
      prev = cur, cur = next;
    }
    return Eigen::Vector3d((reps[cur].position - reps[x].position).normalized());
  };
  // 4. Paths: a node of three or more branches keeps two — the straightest pair of those at
  //    least kTreeTwig deep (a crossing or T keeps its through line, a wide band's side
  //    points are twigs), or the two deepest; a link stays where both its ends keep it.
  std::vector<std::array<std::uint32_t, 2>> keep(n, {kNone, kNone});
  for (std::uint32_t x = 0; x < n; ++x) {
    if (tree[x].size() <= 2) {
      for (std::size_t k = 0; k < tree[x].size(); ++k) keep[x][k] = tree[x][k];
      continue;
    }
    std::vector<std::uint32_t> deep;
    for (std::uint32_t y : tree[x])
      if (depth(x, y) >= kTreeTwig * ebar) deep.push_back(y);
    if (deep.size() >= 2) {
      double straightest = 2.0;
      for (std::size_t i = 0; i < deep.size(); ++i)
        for (std::size_t j = i + 1; j < deep.size(); ++j) {
          const double c = branch_direction(x, deep[i]).dot(branch_direction(x, deep[j]));  // −1: straight on
          if (c < straightest) straightest = c, keep[x] = {deep[i], deep[j]};
        }
    } else {
      std::vector<std::uint32_t> all = tree[x];
      std::sort(all.begin(), all.end(), [&](std::uint32_t a, std::uint32_t b) {
        const double da = depth(x, a), db = depth(x, b);
        return da != db ? da > db : a < b;
      });
      keep[x] = {all[0], all[1]};
    }
  }
  std::vector<std::vector<std::uint32_t>> path_links(n);
  for (std::uint32_t x = 0; x < n; ++x)
    for (std::uint32_t y : keep[x])
      if (y != kNone && x < y && (keep[y][0] == x || keep[y][1] == x))
        path_links[x].push_back(y), path_links[y].push_back(x);
  for (std::uint32_t i = 0; i < n; ++i)
    if (usable(i)) links[i] = path_links[i];
}

}  // namespace

RepresentativeLinks link_representatives(const TriMesh& mesh, const std::vector<Representative>& reps,
                                         const TracingParams& params) {
  const double ebar = mean_edge_of(mesh);
  const LinkReach reach(params, ebar);
  const RepresentativeGrid grid(reps, reach.cell);
  RepresentativeLinks out;
  std::vector<std::vector<std::uint32_t>>& links = out.links;
  std::vector<std::array<std::uint32_t, 2>> best(reps.size(), {kNone, kNone});
  for (std::uint32_t i = 0; i < reps.size(); ++i) {
    if (reps[i].corner) continue;
    std::array<double, 2> best_score = {std::numeric_limits<double>::infinity(),
                                        std::numeric_limits<double>::infinity()};
    grid.for_near(reps[i].position, [&](std::uint32_t j) {
      if (j == i || reps[j].corner || reps[j].c0 != reps[i].c0) return;
      const Eigen::Vector3d d = reps[j].position - reps[i].position;
      const double len = d.norm();
      if (len <= 1e-12 * ebar || len > (reps[i].c0 ? reach.c0 : reach.c1)) return;
      const double c = reps[i].direction.dot(d) / len;
      if (std::abs(reps[i].direction.dot(reps[j].direction)) < 0.5) return;  // crossing lines
      if (!reps[i].c0 && std::abs(reps[i].normal.dot(reps[j].normal)) < reach.cos_c1_turn) return;
      const int s = c >= 0 ? 0 : 1;
      if (std::abs(c) < reach.cos_link) return;
      const double score = len * (1.0 + 2.0 * (1.0 - std::abs(c)));
      if (score < best_score[s] || (score == best_score[s] && j < best[i][s]))
        best_score[s] = score, best[i][s] = j;
    });
  }
  links.assign(reps.size(), {});
  for (std::uint32_t i = 0; i < reps.size(); ++i)
    for (int s = 0; s < 2; ++s) {
      const std::uint32_t j = best[i][s];
      if (j == kNone || j < i) continue;
      if (best[j][0] == i || best[j][1] == i) {
        links[i].push_back(j);
        links[j].push_back(i);
      }
    }
  if (params.crease_tree_links && !params.sharp_on_vertices) crease_tree_links(reps, reach.c0, reach.cos_link, ebar, links);
  // CAD path: two sharp vertices joined by a sharp mesh edge (its faces turn by more than φ)
  // are linked along it, whatever its length and their E3. The search above misses such edges
  // where they are longer than the link reach (long thin CAD triangles: on crank.off half the
  // length of the 45° sharp edges lies in edges longer than 3.5 ē, because its many short edges
  // make ē small) and at junctions of several sharp edges, where E3 is their average.
  if (params.sharp_on_vertices && params.sharp_edge_link_angle_deg > 0.0) {
    const double cos_sharp = std::cos(params.sharp_edge_link_angle_deg * std::numbers::pi / 180.0);
    out.rep_of_vertex.assign(mesh.n_vertices(), kNone);
    for (std::uint32_t i = 0; i < reps.size(); ++i)
      if (reps[i].c0) out.rep_of_vertex[reps[i].vertex] = i;
    auto face_normal = [&](std::uint32_t f) {
      const Eigen::Vector3d a = mesh.position(mesh.corner(f, 0)), b = mesh.position(mesh.corner(f, 1)),
                            c = mesh.position(mesh.corner(f, 2));
      return Eigen::Vector3d((b - a).cross(c - a).normalized());
    };
    for (std::uint32_t i = 0; i < reps.size(); ++i) {
      if (!reps[i].c0) continue;
      const std::uint32_t v = reps[i].vertex;
      for (std::uint32_t u : mesh.neighbours_of(v)) {
        const std::uint32_t j = out.rep_of_vertex[u];
        if (j == kNone || j <= i) continue;
        // Crease–corner edges are left to join_at_corners(), which ends a chain on the corner.
        if (reps[i].corner != reps[j].corner) continue;
        std::uint32_t shared[2];
        if (mesh.faces_of_edge(v, u, shared) != 2 ||
            face_normal(shared[0]).dot(face_normal(shared[1])) >= cos_sharp)
          continue;
        out.sharp_edges.push_back({i, j});
        if (reps[i].corner) continue;  // corners are joined by join_at_corners()
        links[i].push_back(j);
        links[j].push_back(i);
      }
    }
  }
  // A pair linked from both of i's sides at once would give a duplicate link.
  for (auto& l : links) {
    std::sort(l.begin(), l.end());
    l.erase(std::unique(l.begin(), l.end()), l.end());
  }
  return out;
}

std::vector<RepresentativeChain> chain_representatives(const std::vector<Representative>& reps,
                                                       const std::vector<std::vector<std::uint32_t>>& links) {
  std::vector<RepresentativeChain> chains;
  std::vector<std::uint8_t> used(reps.size(), 0);
  auto walk = [&](std::uint32_t start) {
    RepresentativeChain ch;
    std::uint32_t prev = kNone, cur = start;
    while (cur != kNone && !used[cur]) {
      used[cur] = 1;
      ch.reps.push_back(cur);
      std::uint32_t next = kNone;
      for (std::uint32_t j : links[cur])
        if (j != prev && !used[j]) {
          next = j;
          break;
        }
      if (next == kNone && ch.reps.size() > 2)
        for (std::uint32_t j : links[cur])
          if (j == start && prev != start) ch.closed = true;
      prev = cur;
      cur = next;
    }
    return ch;
  };
  for (std::uint32_t i = 0; i < reps.size(); ++i)
    if (!used[i] && !reps[i].corner && links[i].size() <= 1) chains.push_back(walk(i));
  for (std::uint32_t i = 0; i < reps.size(); ++i)
    if (!used[i] && !reps[i].corner) chains.push_back(walk(i));
  return chains;
}

std::size_t close_gapped_loops(const std::vector<Representative>& reps, std::vector<RepresentativeChain>& chains,
                               const TracingParams& params, double mean_edge_length) {
  const LinkReach reach(params, mean_edge_length);
  const RepresentativeGrid grid(reps, reach.cell);
  std::size_t n_closed = 0;
  for (RepresentativeChain& ch : chains) {
    if (ch.closed || ch.reps.size() < 4) continue;
    const Eigen::Vector3d a = reps[ch.reps.front()].position, b = reps[ch.reps.back()].position;
    const Eigen::Vector3d gap = b - a;
    const double len = gap.norm();
    if (len > 2.0 * reach.c0 || len <= 0.0 || polyline_length_of(reps, ch.reps) < 4.0 * len) continue;
    const Eigen::Vector3d out_a = (a - reps[ch.reps[1]].position).normalized();
    const Eigen::Vector3d out_b = (b - reps[ch.reps[ch.reps.size() - 2]].position).normalized();
    if (!(out_a.dot(gap / len) >= reach.cos_link && out_b.dot(-gap / len) >= reach.cos_link)) continue;
    // Not across a corner: two sharp edges meeting there are joined by join_at_corners().
    bool corner_near = false;
    grid.for_near(0.5 * (a + b), [&](std::uint32_t j) {
      corner_near = corner_near || (reps[j].corner && (reps[j].position - 0.5 * (a + b)).norm() <= reach.c0);
    });
    if (!corner_near) ch.closed = true, ++n_closed;
  }
  return n_closed;
}

void join_at_corners(const TriMesh& mesh, const std::vector<Representative>& reps,
                     const std::vector<std::uint32_t>& rep_of_vertex, std::vector<RepresentativeChain>& chains,
                     const TracingParams& params) {
  const LinkReach reach(params, mean_edge_of(mesh));
  const RepresentativeGrid grid(reps, reach.cell);
  std::vector<std::vector<std::pair<std::uint32_t, int>>> at_corner(reps.size());
  std::vector<std::array<std::uint32_t, 2>> end_corner(chains.size(), {kNone, kNone});
  for (std::uint32_t c = 0; c < chains.size(); ++c) {
    RepresentativeChain& ch = chains[c];
    if (ch.closed || ch.reps.empty() || !reps[ch.reps.front()].c0) continue;
    // The nearest corner ahead of end e (within 60° of its outward direction; a one-point
    // chain has no outward direction, unless `away` gives one), or kNone.
    auto corner_at = [&](int e, const Eigen::Vector3d* away) {
      const std::uint32_t end = e == 0 ? ch.reps.front() : ch.reps.back();
      const std::uint32_t inner = ch.reps.size() > 1 ? (e == 0 ? ch.reps[1] : ch.reps[ch.reps.size() - 2]) : kNone;
      Eigen::Vector3d out_dir = inner != kNone ? Eigen::Vector3d(reps[end].position - reps[inner].position)
                                : away          ? *away
                                                : reps[end].direction;
      if (out_dir.norm() > 0) out_dir.normalize();
      const bool cone = inner != kNone || away;
      // A chain that ends on a corner itself (crease_tree_links links corners) ends there.
      if (reps[end].corner) return end;
      std::uint32_t best_corner = kNone;
      double best_d = reach.c0;
      auto consider = [&](std::uint32_t j, double within) {
        if (!reps[j].corner) return;
        const Eigen::Vector3d d = reps[j].position - reps[end].position;
        const double len = d.norm();
        if (len > within) return;
        if (len > 1e-12 && cone && out_dir.dot(d) / len < 0.5) return;
        best_d = len, best_corner = j;
      };
      grid.for_near(reps[end].position, [&](std::uint32_t j) { consider(j, best_d); });
      // A corner at the far end of a long mesh edge (CAD path, as for the sharp-edge links).
      if (best_corner == kNone && !rep_of_vertex.empty())
        for (std::uint32_t u : mesh.neighbours_of(reps[end].vertex))
          if (rep_of_vertex[u] != kNone && (best_corner == kNone ||
                                            (reps[rep_of_vertex[u]].position - reps[end].position).norm() < best_d))
            consider(rep_of_vertex[u], std::numeric_limits<double>::infinity());
      return best_corner;
    };
    end_corner[c][0] = corner_at(0, nullptr);
    if (ch.reps.size() == 1 && end_corner[c][0] != kNone) {
      // One point between corners (a short CAD sharp edge through one vertex): its other end
      // looks away from the first corner.
      const Eigen::Vector3d away = reps[ch.reps.front()].position - reps[end_corner[c][0]].position;
      end_corner[c][1] = corner_at(1, &away);
    } else {
      end_corner[c][1] = corner_at(1, nullptr);
    }
    // Both ends at one corner. A long chain is a loop through it (a hex nut's bore rim with a
    // corner vertex on it): closed there, as close_gapped_loops() closes a loop across a hole
    // (at least 4 times as long as the way round through the corner, and 2 spur lengths). A
    // short one is a chain curled around an isotropic spot (on a noisy crease, noise makes
    // "corners" of a few vertices): given the corner at both ends it became an open line that
    // started and ended on one point (fandisk_noisy0.3: 26 of its 91 lines, 12 of
    // fandisk_noisy0.1's 40). Only its nearer end joins the corner.
    if (end_corner[c][0] != kNone && end_corner[c][0] == end_corner[c][1]) {
      const Eigen::Vector3d corner = reps[end_corner[c][0]].position;
      const double d_front = (reps[ch.reps.front()].position - corner).norm();
      const double d_back = (reps[ch.reps.back()].position - corner).norm();
      const double length = polyline_length_of(reps, ch.reps);
      if (length >= 4.0 * (d_front + d_back) && length >= 2.0 * params.min_length * mean_edge_of(mesh)) {
        ch.reps.insert(ch.reps.begin(), end_corner[c][0]);
        ch.closed = true;
        end_corner[c] = {kNone, kNone};
      } else {
        end_corner[c][d_front <= d_back ? 1 : 0] = kNone;
      }
    }
    for (int e = 0; e < 2; ++e)
      if (end_corner[c][e] != kNone) at_corner[end_corner[c][e]].push_back({c, e});
  }
  // Add corner points to chain ends, then join pairs through corners.
  for (std::uint32_t c = 0; c < chains.size(); ++c) {
    if (end_corner[c][0] != kNone && end_corner[c][0] != chains[c].reps.front())
      chains[c].reps.insert(chains[c].reps.begin(), end_corner[c][0]);
    if (end_corner[c][1] != kNone && end_corner[c][1] != chains[c].reps.back()) chains[c].reps.push_back(end_corner[c][1]);
  }
  std::vector<std::uint8_t> merged(chains.size(), 0);
  for (std::uint32_t corner = 0; corner < reps.size(); ++corner) {
    const auto& ends = at_corner[corner];
    if (ends.size() != 2 || ends[0].first == ends[1].first) continue;
    auto [a, ea] = ends[0];
    auto [b, eb] = ends[1];
    if (merged[a] || merged[b]) continue;
    if (reps[chains[a].reps[chains[a].reps.size() / 2]].kind != reps[chains[b].reps[chains[b].reps.size() / 2]].kind) continue;
    std::vector<std::uint32_t> ra = chains[a].reps, rb = chains[b].reps;
    if (ea == 0) std::reverse(ra.begin(), ra.end());  // ra now ends at the corner
    if (eb == 1) std::reverse(rb.begin(), rb.end());  // rb now starts at the corner
    ra.insert(ra.end(), rb.begin() + 1, rb.end());
    chains[a].reps = std::move(ra);
    merged[b] = 1;
    if (chains[a].reps.front() == chains[a].reps.back() && chains[a].reps.size() > 3) {
      chains[a].reps.pop_back();
      chains[a].closed = true;
    }
  }
  std::size_t kept = 0;
  for (std::size_t c = 0; c < chains.size(); ++c)
    if (!merged[c]) {
      if (kept != c) chains[kept] = std::move(chains[c]);
      ++kept;
    }
  chains.resize(kept);
}

std::size_t drop_round_creases(const std::vector<Representative>& reps, std::vector<RepresentativeChain>& chains,
                               double min_kink_share) {
  if (!(min_kink_share > 0.0)) return 0;
  std::size_t n_removed = 0;
  std::vector<RepresentativeChain> kept;
  kept.reserve(chains.size());
  for (RepresentativeChain& ch : chains) {
    bool round = false;
    if (ch.reps.size() >= 3 && reps[ch.reps.front()].c0) {
      double sum = 0.0;
      int count = 0;
      for (std::uint32_t r : ch.reps)
        if (reps[r].kink_share >= 0.0f) sum += reps[r].kink_share, ++count;
      round = count > 0 && sum / count < min_kink_share;
    }
    if (round) ++n_removed;
    else kept.push_back(std::move(ch));
  }
  chains = std::move(kept);
  return n_removed;
}

std::size_t end_on_sharp_lines(std::vector<Representative>& reps, std::vector<RepresentativeChain>& chains,
                               const TracingParams& params, double mean_edge_length) {
  if (!(params.junction_reach > 0.0)) return 0;
  const LinkReach links(params, mean_edge_length);
  // Only the representatives before this step: a joint is a copy, never a target.
  const RepresentativeGrid grid(reps, links.cell);
  const std::size_t n_targets = reps.size();
  const double reach = params.junction_reach * mean_edge_length;
  const double cos_cone = std::cos(30.0 * std::numbers::pi / 180.0);
  // A target is on a sharp line: a chain that will be one (closed, or at least a spur's length
  // long), or a corner. Noise makes short crease chains in the middle of a fillet (a 90° turn
  // over a few ē looks like a crease to the smoothed tensor; the rounded box at 0.3 ē), which
  // emit_lines() drops as spurs; a fillet boundary bent onto one ended 3 ē off its feature,
  // and bridging then carried the line onto the next face's loop.
  std::vector<std::uint8_t> on_sharp_line(n_targets, 0), in_chain(n_targets, 0);
  for (const RepresentativeChain& ch : chains) {
    if (ch.reps.empty() || !reps[ch.reps.front()].c0) continue;
    const bool line = ch.closed || polyline_length_of(reps, ch.reps) >= params.min_length * mean_edge_length;
    for (std::uint32_t r : ch.reps) on_sharp_line[r] = line || reps[r].corner, in_chain[r] = 1;
  }
  // Or a crease's fragment: at least kMinSupport crease representatives within a spur's length
  // (a sharp line that long holds about four at the representatives' spacing of 1-2 ē; noise
  // splits the creases of fandisk_noisy0.3 into such fragments before bridging, and its fillet
  // boundaries must still end on them: gap recall 0.75 → 0.64 with the chain length alone).
  constexpr int kMinSupport = 4;
  {
    const double support_r = params.min_length * mean_edge_length;
    const RepresentativeGrid support_grid(reps, support_r);
    for (std::uint32_t i = 0; i < n_targets; ++i) {
      if (on_sharp_line[i] || !in_chain[i]) continue;
      int n = 0;
      support_grid.for_near(reps[i].position, [&](std::uint32_t j) {
        if (in_chain[j] && (reps[j].position - reps[i].position).norm() <= support_r) ++n;
      });
      on_sharp_line[i] = n >= kMinSupport;
    }
  }
  std::size_t n_extended = 0;
  for (RepresentativeChain& ch : chains) {
    // A lone C1 representative (a fillet boundary between two sharp lines closer than a
    // line's length makes one or two) is extended both ways along its direction, and only if
    // both ends reach a sharp line (short_c1_length; emit_lines() keeps such a piece).
    const bool lone = ch.reps.size() == 1 && params.short_c1_length > 0.0;
    if (ch.closed || (ch.reps.size() < 2 && !lone)) continue;
    if (reps[ch.reps.front()].c0) continue;
    std::array<std::uint32_t, 2> lone_joint{kNone, kNone};
    std::array<double, 2> lone_distance{0.0, 0.0};
    for (int e = 0; e < 2; ++e) {
      const std::vector<std::uint32_t>& r = ch.reps;
      const std::uint32_t end = e == 0 ? r.front() : r.back();
      Eigen::Vector3d out_dir = lone ? Eigen::Vector3d(e == 0 ? -reps[end].direction : reps[end].direction)
                                     : Eigen::Vector3d(reps[end].position - reps[e == 0 ? r[1] : r[r.size() - 2]].position);
      if (out_dir.norm() <= 0.0) continue;
      out_dir.normalize();
      std::uint32_t best_sharp = kNone;
      double best_d = reach;
      // The grid's cells are links.cell wide, so for_near() covers at least that around its
      // point: points spaced along the cone's axis cover the whole cone.
      const int n_centres = 1 + static_cast<int>(std::ceil(reach / links.cell));
      for (int k = 0; k <= n_centres; ++k) {
        const Eigen::Vector3d centre = reps[end].position + (reach * k / n_centres) * out_dir;
        grid.for_near(centre, [&](std::uint32_t j) {
          if (j >= n_targets || !reps[j].c0 || !on_sharp_line[j]) return;
          const Eigen::Vector3d d = reps[j].position - reps[end].position;
          const double len = d.norm();
          if (len <= 1e-12 * mean_edge_length || len >= best_d || out_dir.dot(d) < cos_cone * len) return;
          // Into the sharp line, not alongside it (a fillet boundary parallel to a sharp rim
          // two edges away must not be bent onto it); a corner's E3 is undefined.
          if (!reps[j].corner && std::abs(out_dir.dot(reps[j].direction)) > cos_cone) return;
          best_d = len, best_sharp = j;
        });
      }
      if (best_sharp == kNone) continue;
      if (lone) {
        lone_joint[e] = best_sharp, lone_distance[e] = best_d;
        continue;
      }
      Representative joint = reps[best_sharp];
      joint.c0 = false, joint.corner = false, joint.kind = reps[end].kind, joint.bits = 0;
      joint.joint = true;
      reps.push_back(joint);
      const auto idx = static_cast<std::uint32_t>(reps.size() - 1);
      if (e == 0) ch.reps.insert(ch.reps.begin(), idx);
      else ch.reps.push_back(idx);
      ++n_extended;
    }
    // Shorter than a line between the two sharp lines: a longer boundary has more than one
    // representative, and a lone one far from both is not such a piece.
    if (lone && lone_joint[0] != kNone && lone_joint[1] != kNone && lone_joint[0] != lone_joint[1] &&
        lone_distance[0] + lone_distance[1] < params.min_length * mean_edge_length) {
      const std::uint32_t mid = ch.reps.front();
      ch.reps.clear();
      for (int e = 0; e < 2; ++e) {
        Representative joint = reps[lone_joint[e]];
        joint.c0 = false, joint.corner = false, joint.kind = reps[mid].kind, joint.bits = 0;
        joint.joint = true;
        reps.push_back(joint);
        if (e == 1) ch.reps.push_back(mid);
        ch.reps.push_back(static_cast<std::uint32_t>(reps.size() - 1));
      }
      n_extended += 2;
    }
  }
  return n_extended;
}

std::size_t add_untraversed_sharp_edges(const std::vector<std::array<std::uint32_t, 2>>& sharp_edges,
                                        std::vector<RepresentativeChain>& chains) {
  if (sharp_edges.empty()) return 0;
  std::unordered_set<std::uint64_t> traversed;
  for (const RepresentativeChain& ch : chains) {
    const auto& r = ch.reps;
    for (std::size_t k = 0; k + 1 < r.size(); ++k) traversed.insert(pair_key(r[k], r[k + 1]));
    if (ch.closed && r.size() > 2) traversed.insert(pair_key(r.back(), r.front()));
  }
  std::size_t added = 0;
  for (const auto& [i, j] : sharp_edges) {
    if (!traversed.insert(pair_key(i, j)).second) continue;
    RepresentativeChain ch;
    ch.reps = {i, j};
    chains.push_back(std::move(ch));
    ++added;
  }
  return added;
}

std::vector<RepresentativeChain> split_by_kind(std::vector<Representative>& reps,
                                               const std::vector<RepresentativeChain>& chains, int min_kind_run,
                                               int evidence_window) {
  std::vector<RepresentativeChain> pieces;
  for (const RepresentativeChain& ch : chains) {
    const std::size_t n = ch.reps.size();
    std::vector<LineKind> kinds(n);
    for (std::size_t i = 0; i < n; ++i) kinds[i] = reps[ch.reps[i]].kind;
    if (evidence_window > 0) {
      const long w = evidence_window, m = static_cast<long>(n);
      for (long i = 0; i < m; ++i) {
        const Representative& r = reps[ch.reps[std::size_t(i)]];
        if (!r.c0 || r.crease_evidence == 0.0f) continue;
        double sum = 0.0;
        for (long k = i - w; k <= i + w; ++k) {
          // A closed chain's window wraps round; an open one's stops at its ends.
          const long x = ch.closed ? ((k % m) + m) % m : k;
          if (x < 0 || x >= m) continue;
          const Representative& q = reps[ch.reps[std::size_t(x)]];
          if (q.c0) sum += q.crease_evidence;
        }
        if (sum != 0.0) kinds[std::size_t(i)] = sum > 0 ? LineKind::convex : LineKind::concave;
      }
    }
    for (int pass = 0; pass < 2; ++pass) {
      std::size_t i = 0;
      while (i < n) {
        std::size_t j = i;
        while (j < n && kinds[j] == kinds[i]) ++j;
        if (j - i < std::size_t(min_kind_run) && !(i == 0 && j == n)) {
          const std::size_t left_len = i > 0 ? i : 0, right_len = n - j;
          const LineKind k = (i > 0 && (right_len == 0 || left_len >= right_len)) ? kinds[i - 1] : kinds[j < n ? j : i];
          for (std::size_t x = i; x < j; ++x) kinds[x] = k;
        }
        i = j;
      }
    }
    std::size_t start = 0;
    bool split = false;
    for (std::size_t i = 1; i <= n; ++i)
      if (i == n || kinds[i] != kinds[start]) {
        RepresentativeChain piece;
        piece.reps.assign(ch.reps.begin() + long(start), ch.reps.begin() + long(i));
        if (i < n) split = true;
        piece.closed = ch.closed && !split && i == n && start == 0;
        for (std::uint32_t r : piece.reps) reps[r].kind = kinds[start];
        pieces.push_back(std::move(piece));
        start = i;
      }
  }
  return pieces;
}

std::vector<LineChain> to_line_chains(const std::vector<Representative>& reps,
                                      const std::vector<RepresentativeChain>& pieces,
                                      const std::vector<std::array<std::uint32_t, 2>>& sharp_edges,
                                      bool sharp_on_vertices) {
  std::unordered_set<std::uint64_t> sharp_edge_pairs;
  for (const auto& [i, j] : sharp_edges) sharp_edge_pairs.insert(pair_key(i, j));
  std::vector<LineChain> polylines;
  polylines.reserve(pieces.size());
  for (const RepresentativeChain& ch : pieces) {
    if (ch.reps.empty()) continue;
    LineChain pl;
    pl.closed = ch.closed;
    const Representative& mid = reps[ch.reps[ch.reps.size() / 2]];
    pl.c0 = mid.c0;
    pl.kind = mid.kind;
    for (std::uint32_t r : ch.reps) {
      pl.points.push_back(reps[r].position);
      pl.hints.push_back(reps[r].vertex);
      const std::uint8_t b = reps[r].bits;
      pl.votes[0] += (b & kFeatureSharp) != 0;
      pl.votes[1] += (b & kFeatureGap) != 0;
      pl.votes[2] += (b & kFeatureOrthogonal) != 0;
      pl.votes[3] += (b & kFeatureSign) != 0;
    }
    pl.direction = reps[ch.reps.front()].direction;
    if (!pl.closed) {
      const Representative& f = reps[ch.reps.front()];
      const Representative& l = reps[ch.reps.back()];
      pl.end_fixed = {f.corner || f.joint, l.corner || l.joint};
    }
    pl.on_vertices = pl.c0 && sharp_on_vertices;
    bool sharp = ch.reps.size() >= 2 && !sharp_edge_pairs.empty();
    for (std::size_t k = 0; sharp && k + 1 < ch.reps.size(); ++k)
      sharp = sharp_edge_pairs.count(pair_key(ch.reps[k], ch.reps[k + 1])) != 0;
    pl.sharp_edges_only = sharp;
    polylines.push_back(std::move(pl));
  }
  return polylines;
}

std::vector<FeatureLine> emit_lines(const TriMesh& mesh, const std::vector<LineChain>& polylines,
                                    const TracingParams& params, std::size_t* n_spurs_dropped) {
  const double ebar = mean_edge_of(mesh);
  LineSmoothingParams smoothing = params.smoothing;
  smoothing.spacing = params.resample_spacing;
  std::vector<FeatureLine> lines, short_sharp;
  std::vector<std::vector<std::uint32_t>> short_sharp_vertices;
  // The mesh edges the kept C0 lines run along (CAD path: their points are vertices).
  std::unordered_set<std::uint64_t> kept_edges;
  auto add_edges = [&](const std::vector<std::uint32_t>& vs, bool closed) {
    for (std::size_t k = 0; k + 1 < vs.size(); ++k) kept_edges.insert(pair_key(vs[k], vs[k + 1]));
    if (closed && vs.size() > 2) kept_edges.insert(pair_key(vs.back(), vs.front()));
  };
  std::size_t spurs = 0;
  for (const LineChain& pl : polylines) {
    FeatureLine line;
    line.closed = pl.closed;
    line.points = pl.points;
    line.c0 = pl.c0;
    line.kind = pl.kind;
    line.cause = pl.c0 ? LineCause::sharp
                       : static_cast<LineCause>(1 + (std::max_element(pl.votes.begin() + 1, pl.votes.end()) -
                                                     (pl.votes.begin() + 1)));
    // A C1 piece whose both ends are fixed on other lines (end_on_sharp_lines(), the junctions
    // of connect_ends_to_lines()) is a fillet boundary between two sharp edges or junctions,
    // however short: kept down to short_c1_length.
    if (is_spur(pl, ebar, params.min_length, params.short_c1_length)) {
      // A sharp chain on mesh vertices from corner to corner (or junction) is one edge of the
      // part however short (a coarse box: 3.5 ē from corner to corner); it goes with the short
      // sharp pieces below, which keep what covers new ground and meets the other lines.
      const bool corner_to_corner = params.short_c0_length > 0.0 && pl.c0 && pl.on_vertices && pl.end_fixed[0] &&
                                    pl.end_fixed[1] && pl.hints.size() == pl.points.size() &&
                                    chain_length(pl) >= params.short_c0_length * ebar;
      if (pl.sharp_edges_only || corner_to_corner) {
        short_sharp.push_back(std::move(line));
        short_sharp_vertices.push_back(pl.hints);
      } else {
        ++spurs;
      }
      continue;
    }
    if (pl.points.size() < 2) {
      ++spurs;
      continue;
    }
    line.points = smooth_on_surface(mesh, pl, smoothing);
    // Smoothing keeps a corner where a chain stepped back and on (a corner's tip stays).
    if (params.fold_distance > 0.0) remove_folds(line.points, nullptr, line.closed, params.fold_distance * ebar);
    line.id = static_cast<int>(lines.size());
    lines.push_back(std::move(line));
    if (pl.c0 && pl.on_vertices && pl.hints.size() == pl.points.size()) add_edges(pl.hints, pl.closed);
  }
  if (!short_sharp.empty()) {
    // Points of the C0 lines kept so far, every ē/2, in a grid of 1.5 ē cells.
    const double tau = 1.5 * ebar;
    std::unordered_map<std::uint64_t, std::vector<Eigen::Vector3d>> covered_by;
    auto add_samples = [&](const FeatureLine& l, auto&& fn) {
      for (std::size_t k = 0; k + 1 < l.points.size(); ++k) {
        const Eigen::Vector3d a = l.points[k], b = l.points[k + 1];
        const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / (0.5 * ebar))));
        for (int i = 0; i <= n; ++i) fn(Eigen::Vector3d(a + (b - a) * (double(i) / n)));
      }
    };
    auto insert = [&](const FeatureLine& l) {
      add_samples(l, [&](const Eigen::Vector3d& p) { covered_by[cell_key(p, tau)].push_back(p); });
    };
    for (const FeatureLine& l : lines)
      if (l.c0) insert(l);
    auto near_kept = [&](const Eigen::Vector3d& p) {
      bool near = false;
      for_cells_around(covered_by, p, tau, [&](const Eigen::Vector3d& q) { near = near || (q - p).norm() <= tau; });
      return near;
    };
    // Short sharp pieces meeting end to end (at a shared vertex) are a network; one at least as
    // long as a line (min_length) is a feature all along (short_c0_length > 0). On a coarse CAD mesh every edge of a
    // box is a piece shorter than min_length between two corners, and none met a longer line:
    // a cube with four mesh edges per side had no line at all (recall 0; six per side: 1.000).
    std::vector<std::uint8_t> in_long_network(short_sharp.size(), 0);
    {
      std::unordered_map<std::uint32_t, std::vector<std::uint32_t>> at_vertex;  // end vertex -> pieces
      for (std::size_t i = 0; i < short_sharp.size(); ++i) {
        const std::vector<std::uint32_t>& vs = short_sharp_vertices[i];
        if (vs.size() != short_sharp[i].points.size() || vs.empty()) continue;
        at_vertex[vs.front()].push_back(std::uint32_t(i));
        if (vs.back() != vs.front()) at_vertex[vs.back()].push_back(std::uint32_t(i));
      }
      std::vector<std::uint32_t> parent(short_sharp.size());
      std::iota(parent.begin(), parent.end(), 0u);
      auto root = [&](std::uint32_t x) {
        while (parent[x] != x) x = parent[x] = parent[parent[x]];
        return x;
      };
      for (const auto& [v, pieces] : at_vertex)
        for (std::size_t k = 1; k < pieces.size(); ++k) parent[root(pieces[k])] = root(pieces[0]);
      std::vector<double> network_length(short_sharp.size(), 0.0);
      std::vector<std::uint32_t> network_size(short_sharp.size(), 0);
      for (std::size_t i = 0; i < short_sharp.size(); ++i) {
        double len = 0.0;
        for (std::size_t k = 1; k < short_sharp[i].points.size(); ++k)
          len += (short_sharp[i].points[k] - short_sharp[i].points[k - 1]).norm();
        network_length[root(std::uint32_t(i))] += len;
        ++network_size[root(std::uint32_t(i))];
      }
      for (std::size_t i = 0; i < short_sharp.size(); ++i) {
        const std::uint32_t r = root(std::uint32_t(i));
        in_long_network[i] = params.short_c0_length > 0.0 && network_size[r] >= 2 &&
                             network_length[r] >= params.min_length * ebar;
      }
    }
    for (std::size_t i = 0; i < short_sharp.size(); ++i) {
      FeatureLine& l = short_sharp[i];
      const std::vector<std::uint32_t>& vs = short_sharp_vertices[i];
      std::size_t samples = 0, uncovered = 0;
      add_samples(l, [&](const Eigen::Vector3d& p) { ++samples, uncovered += !near_kept(p); });
      // Or most of its length on mesh edges no kept line runs along: a sharp edge shorter than
      // the 1.5 ē tolerance between two kept lines lies within it all along (the hex nut's
      // vertical edges, one 1.5 ē mesh edge each between the top and bottom hexagons).
      double length = 0.0, new_length = 0.0;
      for (std::size_t k = 0; k + 1 < vs.size() && vs.size() == l.points.size(); ++k) {
        const double len = (mesh.position(vs[k + 1]) - mesh.position(vs[k])).norm();
        length += len;
        if (!kept_edges.count(pair_key(vs[k], vs[k + 1]))) new_length += len;
      }
      // Only a piece that meets the kept lines (between junctions), not an isolated one: on a
      // bumpy mesh single edges turn by φ here and there, and such spurs stay dropped.
      const bool front = near_kept(l.points.front()), back = near_kept(l.points.back());
      const bool attached = front || back || in_long_network[i];
      // A bridge across from one kept line to another, at least 1 ē long, not a run along one:
      // its middle stands off the kept lines by at least 0.4 of its chord (the hex nut's edge:
      // 1.5 ē long, 0.5; pieces beside a kept line on crank.off: 0.06-0.2; the sub-ē pieces
      // at ABC 00000026's junctions were 61 new lines that covered nothing new).
      const Eigen::Vector3d middle = 0.5 * (l.points.front() + l.points.back());
      const double chord = (l.points.back() - l.points.front()).norm();
      double off = tau;
      for_cells_around(covered_by, middle, tau, [&](const Eigen::Vector3d& q) { off = std::min(off, (q - middle).norm()); });
      const bool across = chord >= ebar && off >= 0.4 * chord;
      const bool novel = 2 * uncovered > samples || (front && back && across && length > 0.0 && 2.0 * new_length > length);
      if (!novel || !attached) {
        ++spurs;
        continue;
      }
      insert(l);
      add_edges(vs, false);
      l.id = static_cast<int>(lines.size());
      lines.push_back(std::move(l));
    }
  }
  if (n_spurs_dropped) *n_spurs_dropped = spurs;
  return lines;
}

TracingResult trace_lines(const TriMesh& mesh, const TensorFrames& frames,
                          const std::vector<Saliency>& saliency, const Curvatures& curvature,
                          const DetectionResult& detection, const TracingParams& params,
                          const Curvatures* localisation) {
  if (params.centroid_ring < 1 || params.centroid_ring > 4)
    throw InvalidInput("centroid ring must be in 1..4");
  if (!(params.max_link > 0) || !(params.min_length >= 0) || !(params.resample_spacing > 0) ||
      !(params.short_c1_length >= 0))
    throw InvalidInput("tracing lengths must be positive");
  const double ebar = mean_edge_of(mesh);
  TracingResult result;

  // Representatives of the bands of points (§3.3), on the fine curvature where there is one.
  const std::vector<Eigen::Vector3d> positions =
      locate_points(mesh, frames, curvature, localisation ? *localisation : curvature, detection, params);
  throw_if_cancelled();
  std::vector<Representative> reps = make_representatives(mesh, frames, saliency, curvature, detection, positions, params);
  result.n_representatives = reps.size();
  // Noise "corners" on a single crease are crease points (noisy path; off on the CAD path).
  demote_crease_corners(reps, params.corner_direction_agreement, params.corner_check_radius, ebar,
                        params.crease_tree_links ? kDemoteRounds : 1);
  throw_if_cancelled();

  // Chains of representatives: linked along ±E3, closed where a link is missing, joined
  // through corners, rounds read as creases dropped (noisy path), C1 ends on the sharp lines
  // they run into, split where the kind changes.
  const RepresentativeLinks links = link_representatives(mesh, reps, params);
  std::vector<RepresentativeChain> chains = chain_representatives(reps, links.links);
  close_gapped_loops(reps, chains, params, ebar);
  join_at_corners(mesh, reps, links.rep_of_vertex, chains, params);
  if (params.crease_side_radius > 0.0)
    result.n_round_creases = drop_round_creases(reps, chains, params.round_crease_kink);
  result.n_junctions = end_on_sharp_lines(reps, chains, params, ebar);
  add_untraversed_sharp_edges(links.sharp_edges, chains);
  const int evidence_window = params.crease_side_radius > 0.0 ? params.crease_evidence_window : 0;
  const std::vector<RepresentativeChain> pieces = split_by_kind(reps, chains, params.min_kind_run, evidence_window);

  // Whole lines (line_steps.h): holes bridged by direction continuity, open ends connected to
  // the lines they run into, parallel duplicates cut out, featureless gap lines removed.
  std::vector<LineChain> polylines = to_line_chains(reps, pieces, links.sharp_edges, params.sharp_on_vertices);
  if (params.bridge_gaps)
    result.n_bridges = bridge_gaps(mesh, polylines, ebar, params.bridge, &frames.e1, params.c1_normal_turn_deg);
  if (params.end_reach > 0.0) result.n_junctions += connect_ends_to_lines(mesh, polylines, ebar, params.end_reach);
  if (params.duplicate_distance > 0.0)
    result.n_duplicates_removed = remove_parallel_duplicates(polylines, ebar, params.duplicate_distance, 2.0, params.flank_distance);
  if (params.crease_branch_distance > 0.0)
    result.n_duplicates_removed += drop_crease_branches(polylines, ebar, params.crease_branch_distance);
  if (params.min_side_ratio > 0.0)
    result.n_featureless_removed = drop_featureless_lines(mesh, frames.e1, curvature.k1, curvature.near_sharp, polylines,
                                                          params.min_side_ratio, 0.02 / ebar);
  // After the side test: a band's middle has the same curvature on both sides.
  if (params.unresolved_band > 0.0)
    merge_unresolved_bands(mesh, polylines, ebar, params.duplicate_distance, params.unresolved_band);

  // Pieces meeting end to end where nothing else does are one line (a corner or junction
  // whose third piece is a spur); spurs dropped; the rest smoothed, resampled and projected.
  if (params.join_shared_ends)
    result.n_joined = join_at_shared_ends(polylines, ebar, params.min_length, params.short_c1_length);
  if (params.fold_distance > 0.0)
    for (LineChain& c : polylines) {
      if (c.on_vertices) continue;
      std::array<bool, 2> cut{false, false};
      result.n_folds_removed += remove_folds(c.points, &c.hints, c.closed, params.fold_distance * ebar, &cut);
      for (int side = 0; side < 2; ++side)
        if (cut[side]) c.end_fixed[side] = false;
    }
  result.lines = emit_lines(mesh, polylines, params, &result.n_spurs_dropped);
  return result;
}

}  // namespace fl
