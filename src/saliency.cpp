// Eq. (2)-(3): Medioni's saliencies with Page et al.'s weighting ε, designed from a crease angle.
#include "featurelines/saliency.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "detail/disjoint_sets.h"
#include "detail/neighbourhood.h"
#include "featurelines/errors.h"

namespace fl {

double saliency_epsilon(double crease_angle_deg) {
  if (!(crease_angle_deg > 0.0 && crease_angle_deg < 180.0))
    throw InvalidInput("crease angle must be in (0, 180) degrees, got " +
                       std::to_string(crease_angle_deg));
  const double t = std::tan(0.5 * crease_angle_deg * std::numbers::pi / 180.0);
  return 1.0 / (t * t) - 1.0;
}

std::vector<Saliency> classify_saliency(const TensorFrames& frames, const SaliencyParams& params) {
  const double eps = saliency_epsilon(params.crease_angle_deg);
  const std::size_t nv = frames.sigma.size() / 3;
  std::vector<Saliency> out(nv, Saliency::surface);
  for (std::size_t v = 0; v < nv; ++v) {
    const double s1 = frames.sigma[3 * v], s2 = frames.sigma[3 * v + 1], s3 = frames.sigma[3 * v + 2];
    const double surface = s1 - s2, crease = eps * (s2 - s3), corner = eps * s3;
    // Ties go to the smoother class: a perfectly balanced case is no evidence of a feature.
    if (corner > surface && corner > crease) out[v] = Saliency::corner;
    else if (crease > surface) out[v] = Saliency::crease;
  }
  return out;
}

double crease_angle_of(const TensorFrames& frames, std::size_t v) {
  const double s1 = frames.sigma[3 * v], s2 = frames.sigma[3 * v + 1], s3 = frames.sigma[3 * v + 2];
  if (!(s2 - s3 > 0.0)) return 0.0;
  const double ratio = std::max(s1 - s2, 0.0) / (s2 - s3);
  return 2.0 * std::atan(1.0 / std::sqrt(1.0 + ratio)) * 180.0 / std::numbers::pi;
}

std::vector<std::uint8_t> weak_creases(const TensorFrames& raw, const std::vector<Saliency>& saliency,
                                       double low_angle_deg) {
  const std::size_t nv = saliency.size();
  if (raw.sigma.size() != 3 * nv) throw InvalidInput("weak_creases: arrays do not match");
  std::vector<double> angle(nv, 0.0), surface;
  surface.reserve(nv);
  for (std::size_t v = 0; v < nv; ++v)
    if (saliency[v] == Saliency::surface) surface.push_back(angle[v] = crease_angle_of(raw, v));
  double low = low_angle_deg;
  if (!surface.empty()) {
    const auto q = surface.begin() + static_cast<std::ptrdiff_t>(surface.size() * 9 / 10);
    std::nth_element(surface.begin(), q, surface.end());
    low = std::max(low, *q);
  }
  std::vector<std::uint8_t> out(nv, 0);
  for (std::size_t v = 0; v < nv; ++v) out[v] = saliency[v] == Saliency::surface && angle[v] >= low;
  return out;
}

namespace {
// The cosine of the widest pair of denoised normals in v's closed 1-ring.
double spread_cosine(const TriMesh& mesh, const std::vector<double>& normals, std::uint32_t v,
                     std::vector<Eigen::Vector3d>& ns) {
  ns.assign(1, Eigen::Vector3d(&normals[3 * v]));
  for (std::uint32_t u : mesh.neighbours_of(v)) ns.emplace_back(&normals[3 * u]);
  double min_cos = 1.0;
  for (std::size_t i = 0; i < ns.size(); ++i)
    for (std::size_t j = i + 1; j < ns.size(); ++j) min_cos = std::min(min_cos, ns[i].dot(ns[j]));
  return min_cos;
}
// ring_spreads() with reusable scratch.
std::array<double, 3> ring_spreads(const TriMesh& mesh, const std::vector<double>& normals,
                                   std::uint32_t v, RingScratch& scratch,
                                   std::vector<std::uint32_t>& ring, std::vector<Eigen::Vector3d>& ns) {
  k_ring(mesh, v, 2, scratch, ring);
  const std::size_t n1 = mesh.neighbours_of(v).size(), n2 = ring.size();
  k_ring(mesh, v, 3, scratch, ring);  // the 2-ring's members first, in the same order
  ns.assign(1, Eigen::Vector3d(&normals[3 * v]));
  for (std::uint32_t u : ring) ns.emplace_back(&normals[3 * u]);
  std::array<double, 3> out{};
  const std::size_t ends[3] = {n1 + 1, n2 + 1, ring.size() + 1};
  double min_cos = 1.0;
  int k = 0;
  for (std::size_t i = 1; i < ns.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j) min_cos = std::min(min_cos, ns[i].dot(ns[j]));
    while (k < 3 && i + 1 == ends[k])
      out[k++] = std::acos(std::clamp(min_cos, -1.0, 1.0)) * 180.0 / std::numbers::pi;
  }
  for (; k < 3; ++k) out[k] = std::acos(std::clamp(min_cos, -1.0, 1.0)) * 180.0 / std::numbers::pi;
  return out;
}

// The continuous-turn test's ring-3 growth (s3 / s2). A steady turn grows 1.5×, a jump 1×; but
// the smoothing blurs a crease of ≈ φ into a ramp ±2 rings wide whose ring-3 spread still grows
// ≈ 1.25× (the revolved part's 45° rim at 0.1 ē: spreads 24°, 40°, 50°). A vertex alone is
// demoted above the blurred crease's growth; a connected piece of creases, once hysteresis has
// joined a real crease's pieces, when more than two thirds of its members pass the midpoint
// 1.25 (docs/method.md, "Strong noise": measured).
constexpr double kClearTurnGrowth = 4.0 / 3.0;
constexpr double kLooseTurnGrowth = 1.25;
constexpr double kTurnPieceFraction = 2.0 / 3.0;
// The raw sides' turn a crease needs, as a fraction of φ: the split through a vertex a ring off
// the crease puts the faces between it and the crease on the far side and reads less than the
// whole jump (sharpsphere_noisy0.3: 0.9 φ recall 0.874 with 52 lines; the variants measured,
// φ and 0.7 φ among them, in docs/method.md, "Ramps: the input's sides").
constexpr double kRawSidesFraction = 0.9;
struct RawSidesScratch {
  std::vector<std::uint32_t> fs;
};
// Per-thread scratch of the continuous-turn test.
struct TurnScratch {
  RingScratch rings;
  std::vector<std::uint32_t> ring;
  std::vector<Eigen::Vector3d> ns;
  RawSidesScratch lite;
  bool test(const TriMesh& mesh, const std::vector<double>& normals, std::uint32_t v, double max_deg) {
    return continuous_turn(ring_spreads(mesh, normals, v, rings, ring, ns), max_deg);
  }
};

// A crease's denoised jump a ring off the raw crease (confirm_creases(), jump_deg). A steady
// turn's spread doubles from the 1-ring to the 2-ring (a blurred crease's: 24° → 40°); a jump a
// ring away leaves the closed 1-ring on one side's plateau and the 2-ring spread by the whole
// jump: three times the 1-ring's is clear of both.
constexpr double kJumpGrowth = 3.0;
constexpr double kAlongJumpCos = 0.866;  // cos 30°
// And such a crease lies on the crease: the line where its own plane meets the other side's
// passes within a ring of it (0 on the crease, 1 a ring off). A raw crease of a noise run two
// rings beside an edge, whose denoised switch came a ring early towards it, sees the same jump
// in its 2-ring, but that line 1.6 rings away (fandisk_noisy0.3's two strays).
constexpr double kJumpOffsetRings = 1.5;
// The spreads of the closed 1- and 2-ring as lines (the angle between ±n and ±n', at most
// 90°): in the blurred band E1 may be the other side's normal on a vertex whose orientation
// normal is nearly perpendicular to it, and then its sign is arbitrary (the cube at 0.3 ē: a
// face vertex two rings from an edge with E1 = −(the other face's normal) spreads every 2-ring
// round it by 180°).
// With jump_line, also n × n' of the 2-ring's widest pair, and with far, that pair's member whose
// normal is farther from v's (the other side's).
std::array<double, 2> line_spreads(const TriMesh& mesh, const std::vector<double>& normals, std::uint32_t v,
                                   TurnScratch& t, Eigen::Vector3d* jump_line = nullptr,
                                   std::uint32_t* far = nullptr) {
  k_ring(mesh, v, 2, t.rings, t.ring);  // the 1-ring's members first
  const std::size_t n1 = mesh.neighbours_of(v).size();
  t.ns.assign(1, Eigen::Vector3d(&normals[3 * v]));
  for (std::uint32_t u : t.ring) t.ns.emplace_back(&normals[3 * u]);
  double c1 = 1.0, c2 = 1.0;
  std::size_t a = 0, b = 0;
  for (std::size_t i = 1; i < t.ns.size(); ++i)
    for (std::size_t j = 0; j < i; ++j) {
      const double c = std::abs(t.ns[i].dot(t.ns[j]));
      if (c < c2) c2 = c, a = i, b = j;
      if (i <= n1) c1 = std::min(c1, c);
    }
  if (jump_line) *jump_line = t.ns[a].cross(t.ns[b]).normalized();
  if (far) {
    if (std::abs(t.ns[a].dot(t.ns[0])) > std::abs(t.ns[b].dot(t.ns[0]))) std::swap(a, b);
    *far = a == 0 ? v : t.ring[a - 1];
  }
  auto deg = [](double c) { return std::acos(std::min(c, 1.0)) * 180.0 / std::numbers::pi; };
  return {deg(c1), deg(c2)};
}
// How far v lies, in its 1-ring's mean edge lengths, from the line where its own tangent plane
// (its denoised normal n) meets the plane through u with u's denoised normal n': within v's
// plane, |(p − p_u)·n'| / sin∠(n, n'). Infinite where the two planes are parallel.
double rings_off_jump(const TriMesh& mesh, const std::vector<double>& normals, std::uint32_t v, std::uint32_t u) {
  const Eigen::Vector3d p = mesh.position(v), n(&normals[3 * v]), m(&normals[3 * u]);
  const double sin_jump = n.cross(m).norm();
  double edge = 0.0;
  const auto nb = mesh.neighbours_of(v);
  for (std::uint32_t w : nb) edge += (mesh.position(w) - p).norm();
  edge /= double(nb.size());
  if (!(sin_jump > 1e-6) || !(edge > 0.0)) return std::numeric_limits<double>::infinity();
  return std::abs((p - mesh.position(u)).dot(m)) / sin_jump / edge;
}
// v lies inside a run of raw creases: two crease or corner neighbours on opposite sides of it
// (their edges more than 120° apart), as along a crease line; a crease the noise made alone
// beside a real one is not (the consistency filter's test for crease points). With `along`,
// both edges within 30° of that line.
bool inside_crease_run(const TriMesh& mesh, const std::vector<Saliency>& saliency, std::uint32_t v,
                       const Eigen::Vector3d* along = nullptr) {
  const Eigen::Vector3d p = mesh.position(v);
  return detail::has_opposite_neighbours(mesh, v, [&](std::uint32_t u) {
    return saliency[u] != Saliency::surface &&
           (!along || std::abs((mesh.position(u) - p).normalized().dot(*along)) >= kAlongJumpCos);
  });
}
// The turn between the two sides of a raw crease v, read from the input's faces (not the
// denoised normals): the faces of v's closed 1-ring and of its neighbours' (about 25), split by
// the plane through v along their normal tensor's crease direction (its least eigenvector) and
// their mean normal, each side's area-weighted normals summed. Averaging a dozen faces per side
// cancels most of the noise, not a jump. In degrees; 0 where a side is empty.
double raw_sides_turn(const TriMesh& mesh, std::uint32_t v, RawSidesScratch& s) {
  s.fs.assign(mesh.faces_of(v).begin(), mesh.faces_of(v).end());
  for (std::uint32_t u : mesh.neighbours_of(v))
    for (std::uint32_t f : mesh.faces_of(u)) s.fs.push_back(f);
  std::vector<std::uint32_t>& fs = s.fs;
  std::sort(fs.begin(), fs.end());
  fs.erase(std::unique(fs.begin(), fs.end()), fs.end());
  Eigen::Matrix3d t = Eigen::Matrix3d::Zero();
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();  // the faces' oriented mean normal
  for (std::uint32_t f : fs) {
    const Eigen::Vector3d c = mesh.face_cross(f);
    const double len = c.norm();
    if (len > 0.0) t += c * c.transpose() / len;
    mean += c;
  }
  // Across the crease within the mean tangent plane (the tensor's top eigenvector may be one
  // side's normal, and then that side lies in the split plane).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(t);
  const Eigen::Vector3d across = es.eigenvectors().col(0).cross(mean);
  const Eigen::Vector3d p = mesh.position(v);
  Eigen::Vector3d side[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  for (std::uint32_t f : fs) {
    side[(mesh.face_centroid(f) - p).dot(across) > 0.0 ? 0 : 1] += mesh.face_cross(f);
  }
  if (!(side[0].norm() > 0.0 && side[1].norm() > 0.0)) return 0.0;
  return std::acos(std::clamp(side[0].normalized().dot(side[1].normalized()), -1.0, 1.0)) * 180.0 / std::numbers::pi;
}
}  // namespace

std::array<double, 3> ring_spreads(const TriMesh& mesh, const std::vector<double>& normals,
                                   std::uint32_t v) {
  if (normals.size() != 3 * mesh.n_vertices() || v >= mesh.n_vertices())
    throw InvalidInput("ring_spreads: arrays do not match the mesh");
  TurnScratch t;
  return ring_spreads(mesh, normals, v, t.rings, t.ring, t.ns);
}

bool continuous_turn(const std::array<double, 3>& s, double max_deg) {
  return s[0] < max_deg && s[1] > 1.5 * s[0] && s[2] > kClearTurnGrowth * s[1];
}

std::size_t extend_creases(const TriMesh& mesh, const std::vector<double>& normals,
                           const std::vector<std::uint8_t>& candidate, std::vector<Saliency>& saliency,
                           double min_spread_deg, int iterations, double turn_max_deg) {
  const std::size_t nv = mesh.n_vertices();
  if (normals.size() != 3 * nv || candidate.size() != nv || saliency.size() != nv)
    throw InvalidInput("extend_creases: arrays do not match the mesh");
  const double max_cos = std::cos(min_spread_deg * std::numbers::pi / 180.0);
  std::vector<std::uint8_t> eligible(nv, 0), grow(nv, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    std::vector<Eigen::Vector3d> ns;
    TurnScratch turn;
    for (std::size_t v = range.begin(); v != range.end(); ++v)
      eligible[v] = candidate[v] && saliency[v] == Saliency::surface &&
                    spread_cosine(mesh, normals, static_cast<std::uint32_t>(v), ns) <= max_cos &&
                    !(turn_max_deg > 0.0 && turn.test(mesh, normals, static_cast<std::uint32_t>(v), turn_max_deg));
  });
  std::size_t added = 0;
  for (int it = 0; it < iterations; ++it) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
      for (std::size_t v = range.begin(); v != range.end(); ++v) {
        grow[v] = 0;
        if (!eligible[v] || saliency[v] != Saliency::surface) continue;
        for (std::uint32_t u : mesh.neighbours_of(static_cast<std::uint32_t>(v)))
          if (saliency[u] != Saliency::surface) {
            grow[v] = 1;
            break;
          }
      }
    });
    std::size_t n = 0;
    for (std::size_t v = 0; v < nv; ++v)
      if (grow[v]) saliency[v] = Saliency::crease, ++n;
    added += n;
    if (n == 0) break;
  }
  return added;
}

std::size_t confirm_creases(const TriMesh& mesh, const std::vector<double>& normals,
                            std::vector<Saliency>& saliency, double min_spread_deg,
                            double turn_max_deg, double jump_deg, double sides_crease_deg) {
  if (normals.size() != 3 * mesh.n_vertices() || saliency.size() != mesh.n_vertices())
    throw InvalidInput("confirm_creases: arrays do not match the mesh");
  const double raw_sides_deg = kRawSidesFraction * sides_crease_deg;
  if (!(min_spread_deg > 0.0)) return 0;
  const double max_cos = std::cos(min_spread_deg * std::numbers::pi / 180.0);
  const double strong_cos = std::cos(std::min(2.0 * min_spread_deg, 180.0) * std::numbers::pi / 180.0);
  const std::size_t nv = mesh.n_vertices();
  // The cosine of the widest pair of denoised normals in each raw crease's closed 1-ring.
  std::vector<double> spread_cos(nv, 1.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    std::vector<Eigen::Vector3d> ns;
    for (std::size_t v = range.begin(); v != range.end(); ++v)
      if (saliency[v] != Saliency::surface)
        spread_cos[v] = spread_cosine(mesh, normals, static_cast<std::uint32_t>(v), ns);
  });
  // Demote where the spread is small, unless a neighbour is a clear crease: near a corner the
  // smoothing blends three faces and the normals of a real crease's last vertices converge.
  // A crease whose spread is a steady turn (a fillet) is demoted too, unless a neighbour spreads
  // by turn_max_deg: a real crease's end, where the smoothing bends its normals towards a corner.
  const double turn_cos = std::cos(turn_max_deg * std::numbers::pi / 180.0);
  std::vector<std::uint8_t> demote(nv, 0), sides_pass(nv, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    TurnScratch turn;
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      if (saliency[v] == Saliency::surface) continue;
      if (spread_cos[v] <= max_cos) {
        if (!(turn_max_deg > 0.0) || spread_cos[v] <= turn_cos) continue;
        bool beside_jump = false;
        for (std::uint32_t u : mesh.neighbours_of(static_cast<std::uint32_t>(v)))
          beside_jump |= saliency[u] != Saliency::surface && spread_cos[u] <= turn_cos;
        if (beside_jump) continue;
        demote[v] = turn.test(mesh, normals, static_cast<std::uint32_t>(v), turn_max_deg);
        continue;
      }
      bool beside_clear_crease = false;
      for (std::uint32_t u : mesh.neighbours_of(static_cast<std::uint32_t>(v)))
        beside_clear_crease |= spread_cos[u] <= strong_cos;
      demote[v] = !beside_clear_crease;
      // The smoothing can also blur a real crease into a ramp that no 1-ring spans: along
      // sharpsphere_noisy0.3's 65° slot rims, 5–10 ē stretches whose denoised 1-ring spreads
      // are 11–19° within 3 ē of the rim, the 2-ring's 20–29°. The input's faces still hold the
      // jump: such a crease is kept where its 2-ring's two sides turn by kRawSidesFraction φ
      // and a neighbour is kept or passes too (raw_sides_turn(), docs/method.md).
      if (demote[v] && raw_sides_deg > 0.0)
        sides_pass[v] = raw_sides_turn(mesh, static_cast<std::uint32_t>(v), turn.lite) >= raw_sides_deg;
      // The smoothing blurs a crease over about ±2 rings, and its denoised normals switch sides
      // where the two sides' blended tensors balance, which need not be on the crease: beside a
      // curved side the first row of that side can take the plane's normal (the inflection
      // part's S edge at 0.1 ē, where the profile is steepest: a 1-ring spread of 2.5°, the
      // 2-ring's 89.5°). Such a crease is kept where its 2-ring holds the whole jump, φ at
      // least, and it continues a raw crease line running along that jump (n × n' of the
      // 2-ring's widest pair). Under strong noise raw creases are dense enough to form runs of
      // their own beside a real crease, in any direction: the cube at 0.5 ē kept one 2 ē off an
      // edge, its line broke there (recall 0.974 → 0.962 without the direction).
      if (demote[v] && jump_deg > 0.0 && inside_crease_run(mesh, saliency, static_cast<std::uint32_t>(v))) {
        Eigen::Vector3d line;
        std::uint32_t far = 0;
        const std::array<double, 2> s =
            line_spreads(mesh, normals, static_cast<std::uint32_t>(v), turn, &line, &far);
        demote[v] = !(s[1] >= jump_deg && s[1] >= kJumpGrowth * s[0] &&
                      inside_crease_run(mesh, saliency, static_cast<std::uint32_t>(v), &line) &&
                      rings_off_jump(mesh, normals, static_cast<std::uint32_t>(v), far) <= kJumpOffsetRings);
      }
    }
  });
  // A passing crease alone among demoted ones is noise: under 0.5 ē noise 1–2 % of the noise
  // creases pass (the revolved part: 57 of 3421 more than 1.5 ē from any curve), and alone
  // they broke its fillet boundaries' C1 lines (gap recall 0.84 → 0.71 on one seed).
  if (raw_sides_deg > 0.0) {
    std::vector<std::uint8_t> keep(nv, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
      for (std::size_t v = range.begin(); v != range.end(); ++v) {
        if (!sides_pass[v]) continue;
        for (std::uint32_t u : mesh.neighbours_of(static_cast<std::uint32_t>(v)))
          keep[v] |= sides_pass[u] || (saliency[u] != Saliency::surface && !demote[u]);
      }
    });
    for (std::size_t v = 0; v < nv; ++v)
      if (keep[v]) demote[v] = 0;
  }
  std::size_t n = 0;
  for (std::size_t v = 0; v < demote.size(); ++v)
    if (demote[v]) saliency[v] = Saliency::surface, ++n;
  return n;
}

std::size_t demote_turning_pieces(const TriMesh& mesh, const std::vector<double>& normals,
                                  std::vector<Saliency>& saliency, double max_deg) {
  const std::size_t nv = mesh.n_vertices();
  if (normals.size() != 3 * nv || saliency.size() != nv)
    throw InvalidInput("demote_turning_pieces: arrays do not match the mesh");
  std::vector<std::uint8_t> loose(nv, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    TurnScratch turn;
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      if (saliency[v] == Saliency::surface) continue;
      const std::array<double, 3> s = ring_spreads(mesh, normals, static_cast<std::uint32_t>(v), turn.rings, turn.ring, turn.ns);
      loose[v] = s[0] < max_deg && s[1] > 1.5 * s[0] && s[2] > kLooseTurnGrowth * s[1];
    }
  });
  // Connected pieces in index order of their first member: the result does not depend on
  // the thread count.
  std::vector<std::uint8_t> seen(nv, 0);
  std::vector<std::uint32_t> stack, members;
  std::size_t demoted = 0;
  for (std::size_t s0 = 0; s0 < nv; ++s0) {
    if (saliency[s0] == Saliency::surface || seen[s0]) continue;
    members.clear();
    stack.assign(1, std::uint32_t(s0));
    seen[s0] = 1;
    std::size_t n_loose = 0;
    while (!stack.empty()) {
      const std::uint32_t v = stack.back();
      stack.pop_back();
      members.push_back(v);
      n_loose += loose[v];
      for (std::uint32_t u : mesh.neighbours_of(v))
        if (!seen[u] && saliency[u] != Saliency::surface) seen[u] = 1, stack.push_back(u);
    }
    if (double(n_loose) > kTurnPieceFraction * double(members.size())) {
      for (std::uint32_t v : members) saliency[v] = Saliency::surface;
      demoted += members.size();
    }
  }
  return demoted;
}

}  // namespace fl

namespace fl {

// A sharp chain's edges must turn by this many times the median turning angle of the mesh's
// edges (the noise's scale; most edges lie on smooth surface): the generated parts measure
// median 3.5–4° at 0.1 ē, 11° at 0.3 ē and 19° at 0.5 ē; fandisk_noisy0.1 10°, fandisk_noisy0.3
// 26°, sharpsphere_noisy0.3 28°, the rocker arm 6.6° and the hammer scan 2.2°. Six times keeps φ
// at 0.1 ē and rises above any turn noise makes at 0.3 ē and more (docs/method.md).
constexpr double kSharpChainNoiseFactor = 6.0;
// An edge whose two sides turn by more than this is sharp whatever the noise's scale. The normal
// tensor is blind to the normals' signs: a turn of θ > 90° reads as one of 180° − θ, so a knife
// edge of 140° (sharpsphere_noisy0.3's slot ends near its poles, where the slot wall meets the
// sphere at an acute angle) is a 40° "crease" to Eq. (2), under φ, and the noise (median face
// turn 28° there, so 6× is 168°) hides it from the sharp-chain test too. Measured: 120° changes
// no output but the sphere's among the generated parts (noise 0–0.5 ē) and the public noisy
// meshes; 110° also changes the inflection part at 0.5 ē and fandisk_noisy0.3 (docs/method.md).
constexpr double kKnifeSidesDeg = 120.0;

std::vector<SharpChainVertex> sharp_chain_vertices(const TriMesh& mesh, const FaceGeometry& faces,
                                                   double angle_deg, double min_length) {
  const std::size_t nv = mesh.n_vertices();
  std::vector<SharpChainVertex> out;
  if (!(min_length > 0.0)) return out;
  if (faces.normals.size() != 3 * mesh.n_faces())
    throw InvalidInput("sharp_chain_vertices: face normals do not match the mesh");
  // The turning angle of the interior edge v–u (its two faces in shared), or −1.
  auto turn_of = [&](std::uint32_t v, std::uint32_t u, std::uint32_t shared[2]) {
    if (mesh.faces_of_edge(v, u, shared) != 2) return -1.0;
    const Eigen::Vector3d n0(&faces.normals[3 * std::size_t(shared[0])]);
    const Eigen::Vector3d n1(&faces.normals[3 * std::size_t(shared[1])]);
    return std::acos(std::clamp(n0.dot(n1), -1.0, 1.0)) * 180.0 / std::numbers::pi;
  };
  // The median turn by a histogram of 0.01° bins: integer counts (the same for any thread
  // count) and no array of every edge (10M at 3.3M faces).
  constexpr std::size_t kBins = 18001;
  tbb::enumerable_thread_specific<std::vector<std::uint64_t>> histograms(
      [] { return std::vector<std::uint64_t>(kBins, 0); });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    std::vector<std::uint64_t>& h = histograms.local();
    std::uint32_t shared[2];
    for (std::size_t vi = range.begin(); vi != range.end(); ++vi)
      for (std::uint32_t u : mesh.neighbours_of(vi)) {
        if (u < vi) continue;
        const double deg = turn_of(static_cast<std::uint32_t>(vi), u, shared);
        if (deg >= 0.0) ++h[std::min(kBins - 1, static_cast<std::size_t>(deg * 100.0))];
      }
  });
  std::vector<std::uint64_t> histogram(kBins, 0);
  for (const std::vector<std::uint64_t>& h : histograms)
    for (std::size_t b = 0; b < kBins; ++b) histogram[b] += h[b];
  std::uint64_t total = 0;
  for (std::uint64_t c : histogram) total += c;
  if (total == 0) return out;
  std::size_t median_bin = 0;
  for (std::uint64_t seen = 0; median_bin < kBins; ++median_bin)
    if ((seen += histogram[median_bin]) * 2 > total) break;
  const double high = std::max(angle_deg, kSharpChainNoiseFactor * (double(median_bin) + 0.5) / 100.0);
  // The edges above it (few), in vertex order.
  struct Edge {
    std::uint32_t a, b;
    double deg;
    std::uint32_t f0, f1;
  };
  // Knife edges (kKnifeSidesDeg) need only the face turn of φ, not the noise's multiple.
  const double low = angle_deg;
  std::vector<std::uint8_t> has(nv, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    std::uint32_t shared[2];
    for (std::size_t vi = range.begin(); vi != range.end(); ++vi)
      for (std::uint32_t u : mesh.neighbours_of(vi))
        if (u > vi && turn_of(static_cast<std::uint32_t>(vi), u, shared) > low) has[vi] = 1;
  });
  std::vector<Edge> edges;
  for (std::uint32_t v = 0; v < nv; ++v) {
    if (!has[v]) continue;
    std::uint32_t shared[2];
    for (std::uint32_t u : mesh.neighbours_of(v)) {
      if (u < v) continue;
      const double deg = turn_of(v, u, shared);
      if (deg > low) edges.push_back({v, u, deg, shared[0], shared[1]});
    }
  }
  // And the edge's sides, each the area-weighted normal of the faces round its two ends on that
  // side of it, turn by more than angle_deg too: averaging over a dozen faces cancels most of
  // the noise, not a jump. Noise at 0.3–0.5 ē folds single faces by 70–120° and chains them
  // (the rounded box, which has no sharp edge, at 0.3 ē: 7 pieces ≥ 3 ē; 0 with the sides).
  const double side_cos = std::cos(angle_deg * std::numbers::pi / 180.0);
  auto sides_cos = [&](const Edge& e) {  // the cosine of the sides' turn, 2 where a side is empty
    const Eigen::Vector3d pa = mesh.position(e.a), t = mesh.position(e.b) - pa;
    const Eigen::Vector3d n0(&faces.normals[3 * std::size_t(e.f0)]), n1(&faces.normals[3 * std::size_t(e.f1)]);
    Eigen::Vector3d across = t.cross(n0 + n1);
    if ((mesh.face_centroid(e.f0) - pa).dot(across) < 0) across = -across;  // f0's side positive
    Eigen::Vector3d side[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    for (std::uint32_t v : {e.a, e.b})
      for (std::uint32_t f : mesh.faces_of(v)) {
        if (v == e.b && (mesh.corner(f, 0) == e.a || mesh.corner(f, 1) == e.a || mesh.corner(f, 2) == e.a))
          continue;  // counted from e.a
        const double s = (mesh.face_centroid(f) - pa).dot(across);
        if (s == 0.0) continue;
        side[s > 0 ? 0 : 1] += faces.areas[f] * Eigen::Vector3d(&faces.normals[3 * std::size_t(f)]);
      }
    if (!(side[0].norm() > 0.0 && side[1].norm() > 0.0)) return 2.0;  // no side: not sharp
    return side[0].normalized().dot(side[1].normalized());
  };
  // Or, whatever the noise's scale, the sides turn by more than kKnifeSidesDeg: a knife edge,
  // which Eq. (2) reads as a smaller crease than it is, or not at all.
  const double knife_cos = std::cos(kKnifeSidesDeg * std::numbers::pi / 180.0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, edges.size(), 256), [&](const auto& range) {
    for (std::size_t i = range.begin(); i != range.end(); ++i) {
      Edge& e = edges[i];
      const double c = sides_cos(e);
      e.deg = (e.deg > high && c < side_cos) || c < knife_cos ? 1.0 : 0.0;  // 1 = sharp
    }
  });
  std::erase_if(edges, [&](const Edge& e) { return !(e.deg > 0.0); });
  // Connected pieces of sharp edges: union-find over their vertices, indexed compactly
  // (sequential, so the result does not depend on the thread count).
  std::vector<std::uint32_t> verts;
  for (const Edge& e : edges) verts.push_back(e.a), verts.push_back(e.b);
  std::sort(verts.begin(), verts.end());
  verts.erase(std::unique(verts.begin(), verts.end()), verts.end());
  auto index = [&](std::uint32_t v) {
    return static_cast<std::uint32_t>(std::lower_bound(verts.begin(), verts.end(), v) - verts.begin());
  };
  detail::DisjointSets pieces(verts.size());
  for (const Edge& e : edges) pieces.unite(index(e.a), index(e.b));
  auto find = [&](std::uint32_t k) { return pieces.find(k); };
  std::vector<double> length(verts.size(), 0.0);
  for (const Edge& e : edges) length[find(index(e.a))] += (mesh.position(e.a) - mesh.position(e.b)).norm();
  const double ebar = mesh.mean_edge_length > 0 ? mesh.mean_edge_length : 1.0;
  // A vertex's direction: the sum of its kept edges as lines (oriented to agree), as
  // sharp_edge_directions() does on the CAD path.
  std::vector<Eigen::Vector3d> dir(verts.size(), Eigen::Vector3d::Zero());
  for (const Edge& e : edges)
    if (length[find(index(e.a))] >= min_length * ebar) {
      const Eigen::Vector3d d = (mesh.position(e.b) - mesh.position(e.a)).normalized();
      for (std::uint32_t k : {index(e.a), index(e.b)}) dir[k] += d.dot(dir[k]) < 0 ? -d : d;
    }
  for (std::size_t k = 0; k < verts.size(); ++k)
    if (dir[k].squaredNorm() > 0) out.push_back({verts[k], dir[k].normalized()});
  return out;
}

}  // namespace fl
