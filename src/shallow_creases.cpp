// Shallow creases (issue 12, docs/method.md "Shallow creases"). A CAD chamfer or draft turns the
// surface by 15–45° along one edge chain: below the paper's φ, so Eq. (2) calls its vertices
// surface, but a C0 line on a CAD mesh. The facets of a coarsely tessellated cylinder or fillet
// turn by as much (360°/n), so the angle alone cannot tell them apart; what does is the band
// across the edge: a round turns again one face further on, parallel to the edge and the same
// way, and again after that, while a crease has flat faces beside it (a chamfer: one more turn,
// its other crease, then flat).
#include "featurelines/shallow_creases.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

namespace fl {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::uint32_t kNone = 0xFFFFFFFFu;

struct Edge {
  std::uint32_t a = kNone, b = kNone, f0 = kNone, f1 = kNone;
  double angle = 0.0;  // degrees
  bool convex = false;
};

class Band {
 public:
  Band(const TriMesh& mesh, const FaceGeometry& faces, const ShallowCreaseParams& p)
      : mesh_(mesh), faces_(faces), p_(p), cos_parallel_(std::cos(p.parallel_angle_deg * kDeg)) {}

  Eigen::Vector3d normal(std::uint32_t f) const { return Eigen::Vector3d(&faces_.normals[3 * std::size_t(f)]); }

  std::uint32_t third(std::uint32_t f, std::uint32_t a, std::uint32_t b) const {
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t c = mesh_.corner(f, k);
      if (c != a && c != b) return c;
    }
    return kNone;
  }

  // The manifold edge (a, b) with its turn; angle 0 on boundary / non-manifold edges.
  Edge edge(std::uint32_t a, std::uint32_t b) const {
    Edge e;
    e.a = a, e.b = b;
    std::uint32_t shared[2];
    if (mesh_.faces_of_edge(a, b, shared) != 2) return e;
    e.f0 = shared[0], e.f1 = shared[1];
    const Eigen::Vector3d n0 = normal(e.f0), n1 = normal(e.f1);
    e.angle = std::acos(std::clamp(n0.dot(n1), -1.0, 1.0)) / kDeg;
    const std::uint32_t c1 = third(e.f1, a, b);
    e.convex = c1 != kNone && n0.dot(mesh_.position(c1) - mesh_.position(a)) < 0;
    return e;
  }

  Eigen::Vector3d centroid(std::uint32_t f) const {
    return (mesh_.position(mesh_.corner(f, 0)) + mesh_.position(mesh_.corner(f, 1)) + mesh_.position(mesh_.corner(f, 2))) / 3.0;
  }

  // Turns counted from edge e across the band into its face f (and on), up to \p limit. One
  // step: from the current face, the faces around its vertex farthest from e (across the band,
  // perpendicular to e's direction t) that lie farther out; the one whose normal turns the most
  // from the current face's — the same way as e, by at least run_fraction of e's angle, about an
  // axis within parallel_angle_deg of t — is the next turn. Faces, not edges: on an irregular
  // tessellation of a fillet the rows zig-zag, and the edge that carries the next turn is often
  // oblique to e (ABC 00000026: a fillet of radius 0.6 ē whose rows are staggered passed the
  // old parallel-edge test as a chamfer), while the normals of any two faces of a round still
  // differ by a rotation about its axis.
  int run(const Edge& e, std::uint32_t f, int limit) const {
    const Eigen::Vector3d pa = mesh_.position(e.a);
    const Eigen::Vector3d t = (mesh_.position(e.b) - pa).normalized();
    auto across = [&](std::uint32_t face, const Eigen::Vector3d& towards) {
      Eigen::Vector3d d = normal(face).cross(t);
      return d.dot(towards) < 0 ? Eigen::Vector3d(-d) : d;
    };
    const std::uint32_t c = third(f, e.a, e.b);
    if (c == kNone) return 0;
    Eigen::Vector3d d = across(f, mesh_.position(c) - pa);
    const double min_turn = std::cos(p_.run_fraction * e.angle * kDeg);
    int n = 0;
    std::uint32_t face = f;
    while (n < limit) {
      const Eigen::Vector3d nf = normal(face), cf = centroid(face);
      // The far vertex of the current face (for the first face: the one off e).
      std::uint32_t far = kNone;
      double best_adv = -1e300;
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = mesh_.corner(face, k);
        if (v == e.a || v == e.b) continue;
        const double adv = (mesh_.position(v) - cf).dot(d);
        if (adv > best_adv) best_adv = adv, far = v;
      }
      if (far == kNone) break;
      std::uint32_t next = kNone;
      double best_cos = min_turn;
      for (std::uint32_t g : mesh_.faces_of(far)) {
        if (g == face || (centroid(g) - cf).dot(d) <= 0) continue;
        const Eigen::Vector3d ng = normal(g);
        const double cos_turn = nf.dot(ng);
        if (cos_turn > best_cos) continue;  // too small a turn, or a smaller one than found
        const bool convex = (ng - nf).dot(d) > 0;
        if (convex != e.convex) continue;
        const Eigen::Vector3d axis = nf.cross(ng);
        if (std::abs(axis.dot(t)) < cos_parallel_ * axis.norm()) continue;
        best_cos = cos_turn, next = g;
      }
      if (next == kNone) break;
      ++n;
      d = across(next, d);
      face = next;
    }
    return n;
  }

  bool is_shallow_crease(std::uint32_t a, std::uint32_t b) const {
    const Edge e = edge(a, b);
    if (e.f0 == kNone || e.angle < p_.min_angle_deg || e.angle > p_.max_angle_deg) return false;
    const int limit = p_.round_run - 1;
    const int r0 = run(e, e.f0, limit);
    const int r1 = r0 >= limit ? 0 : run(e, e.f1, limit - r0);
    return 1 + r0 + r1 < p_.round_run;
  }

 private:
  const TriMesh& mesh_;
  const FaceGeometry& faces_;
  const ShallowCreaseParams& p_;
  double cos_parallel_;
};

}  // namespace

std::vector<double> shallow_crease_directions(const TriMesh& mesh, const FaceGeometry& faces,
                                              const ShallowCreaseParams& params) {
  const std::size_t nv = mesh.n_vertices();
  std::vector<double> out(3 * nv, 0.0);
  if (!(params.min_angle_deg > 0.0) || params.min_angle_deg > params.max_angle_deg) return out;
  const Band band(mesh, faces, params);
  const double cos_sharp = std::cos(params.max_angle_deg * kDeg);
  // Per vertex: its shallow-crease edges (neighbour ids), and whether a sharp edge (> max
  // angle) ends there. Parallel over vertices, each writing only its own slot; an edge is
  // judged from both ends, identically.
  std::vector<std::vector<std::uint32_t>> weak(nv);
  std::vector<std::uint8_t> sharp_end(nv, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    for (std::size_t vi = range.begin(); vi != range.end(); ++vi) {
      const auto v = static_cast<std::uint32_t>(vi);
      for (std::uint32_t u : mesh.neighbours_of(v)) {
        std::uint32_t shared[2];
        if (mesh.faces_of_edge(v, u, shared) == 2 &&
            band.normal(shared[0]).dot(band.normal(shared[1])) < cos_sharp)
          sharp_end[v] = 1;
        if (band.is_shallow_crease(std::min(u, v), std::max(u, v))) weak[v].push_back(u);
      }
    }
  });
  // Hysteresis along the line: an edge is kept only where each of its ends continues the line
  // (another shallow-crease edge or a sharp edge there) or is an open boundary. A chamfer or
  // draft is a chain of such edges ending at corners; an edge of a jittered fillet tessellation
  // that turns by 15° here and there is alone (irregular rounded box: precision 0.997 → 0.982
  // without this).
  auto continues = [&](std::uint32_t v) { return weak[v].size() >= 2 || sharp_end[v] || mesh.is_boundary[v]; };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    for (std::size_t vi = range.begin(); vi != range.end(); ++vi) {
      const auto v = static_cast<std::uint32_t>(vi);
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (std::uint32_t u : weak[v]) {
        if (!continues(v) || !continues(u)) continue;
        Eigen::Vector3d d = (mesh.position(u) - mesh.position(v)).normalized();
        if (d.dot(sum) < 0) d = -d;
        sum += d;
      }
      const double len = sum.norm();
      if (len > 0)
        for (int k = 0; k < 3; ++k) out[3 * v + k] = sum[k] / len;
    }
  });
  return out;
}

}  // namespace fl
