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
#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>

#include "detail/huge_pages.h"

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
      : mesh_(mesh), faces_(faces), p_(p), cos_parallel_(std::cos(p.parallel_angle_deg * kDeg)),
        cos_min_(std::cos(p.min_angle_deg * kDeg)), cos_max_(std::cos(p.max_angle_deg * kDeg)),
        cos_boundary_min_(std::cos(p.boundary_min_angle_deg * kDeg)) {}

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
    std::uint32_t shared[2];
    return edge(a, b, mesh_.faces_of_edge(a, b, shared), shared);
  }
  // The same from the edge's face count and first two faces (TriMesh::faces_of_edge()).
  Edge edge(std::uint32_t a, std::uint32_t b, std::uint32_t n_faces, const std::uint32_t shared[2]) const {
    Edge e;
    e.a = a, e.b = b;
    if (n_faces != 2) return e;
    e.f0 = shared[0], e.f1 = shared[1];
    const Eigen::Vector3d n0 = normal(e.f0), n1 = normal(e.f1);
    e.angle = std::acos(std::clamp(n0.dot(n1), -1.0, 1.0)) / kDeg;
    const std::uint32_t c1 = third(e.f1, a, b);
    e.convex = c1 != kNone && n0.dot(mesh_.position(c1) - mesh_.position(a)) < 0;
    return e;
  }

  // Visits the edges through f's third vertex (not e's) that run parallel to e and have two
  // faces.
  template <class Fn>
  void for_parallel_across(const Edge& e, std::uint32_t f, Fn&& fn) const {
    const std::uint32_t c = third(f, e.a, e.b);
    if (c == kNone) return;
    const Eigen::Vector3d dir = (mesh_.position(e.b) - mesh_.position(e.a)).normalized();
    for (std::uint32_t w : mesh_.neighbours_of(c)) {
      if (w == e.a || w == e.b) continue;
      const Eigen::Vector3d d = (mesh_.position(w) - mesh_.position(c)).normalized();
      if (std::abs(d.dot(dir)) < cos_parallel_) continue;
      const Edge x = edge(c, w);
      if (x.f0 != kNone) fn(x);
    }
  }

  // From edge e towards its face f: the edge through f's third vertex, parallel to e, turning
  // the same way by at least run_fraction of \p angle (the strongest such); a = kNone if none.
  Edge next_across(const Edge& e, std::uint32_t f, double angle) const {
    Edge best;
    for_parallel_across(e, f, [&](const Edge& x) {
      if (x.convex == e.convex && x.angle >= p_.run_fraction * angle && x.angle > best.angle) best = x;
    });
    return best;
  }

  // The face of edge x on the far side from the edge it was reached from (a, b).
  std::uint32_t far_face(const Edge& x, std::uint32_t a, std::uint32_t b) const {
    auto touches = [&](std::uint32_t f) {
      for (int k = 0; k < 3; ++k)
        if (mesh_.corner(f, k) == a || mesh_.corner(f, k) == b) return true;
      return false;
    };
    if (touches(x.f0) && !touches(x.f1)) return x.f1;
    if (touches(x.f1) && !touches(x.f0)) return x.f0;
    // Neither (the parallel edge is past the face's third vertex) or both: the farther face.
    const Eigen::Vector3d m = 0.5 * (mesh_.position(a) + mesh_.position(b));
    const double d0 = (mesh_.position(third(x.f0, x.a, x.b)) - m).norm();
    const double d1 = (mesh_.position(third(x.f1, x.a, x.b)) - m).norm();
    return d0 >= d1 ? x.f0 : x.f1;
  }

  // Turns counted from e across the band towards face f, up to \p limit.
  int run(const Edge& e, std::uint32_t f, int limit) const {
    int n = 0;
    Edge cur = e;
    std::uint32_t face = f;
    while (n < limit) {
      const Edge x = next_across(cur, face, e.angle);
      if (x.a == kNone) break;
      ++n;
      face = far_face(x, cur.a, cur.b);
      cur = x;
    }
    return n;
  }

  // 0: not in the angle range (or not manifold); 1: a shallow crease; 2: a facet of a round
  // (in a run of round_run turns or more); 3: in range, no round, but sides not flat.
  // \p convex receives the turn's sense.
  int classify(std::uint32_t a, std::uint32_t b, bool* convex) const {
    std::uint32_t shared[2];
    const std::uint32_t n = mesh_.faces_of_edge(a, b, shared);
    return classify(a, b, n, shared, convex);
  }
  // The same from the edge's face count and first two faces.
  int classify(std::uint32_t a, std::uint32_t b, std::uint32_t n_faces, const std::uint32_t shared[2],
               bool* convex) const {
    if (n_faces != 2) return 0;
    // Most edges of a CAD mesh are flat (or steeper than the range): the cosine tells, with a
    // margin far above acos()'s rounding, before any acos is taken (the same verdict).
    const double c = normal(shared[0]).dot(normal(shared[1]));
    if (c > cos_min_ + 1e-9 || c < cos_max_ - 1e-9) return 0;
    const Edge e = edge(a, b, n_faces, shared);
    if (e.f0 == kNone || e.angle < p_.min_angle_deg || e.angle > p_.max_angle_deg) return 0;
    *convex = e.convex;
    const int limit = p_.round_run - 1;
    const int r0 = run(e, e.f0, limit);
    const int r1 = r0 >= limit ? 0 : run(e, e.f1, limit - r0);
    if (1 + r0 + r1 >= p_.round_run) return 2;
    return flat_sides(e) ? 1 : 3;
  }

  // Round boundaries by face turns (round_boundaries()): the edges through f's third vertex
  // parallel to e. The strongest that turns e's way by run_fraction of e's angle up to
  // max_angle_deg (the round goes on; 0 if none), and whether any turns by more than
  // max_angle_deg (a crease one face across).
  double round_beyond(const Edge& e, std::uint32_t f, bool* crease) const {
    *crease = false;
    double best = 0.0;
    for_parallel_across(e, f, [&](const Edge& x) {
      if (x.angle > p_.max_angle_deg) *crease = true;
      else if (x.convex == e.convex && x.angle >= p_.run_fraction * e.angle) best = std::max(best, x.angle);
    });
    return best;
  }
  // Flat beyond f: every face around f's third vertex within tol_deg of f's plane.
  bool flat_beyond(const Edge& e, std::uint32_t f, double tol_deg) const {
    const std::uint32_t c = third(f, e.a, e.b);
    if (c == kNone) return false;
    const double cos_tol = std::cos(tol_deg * kDeg);
    const Eigen::Vector3d n = normal(f);
    for (const std::uint32_t g : mesh_.faces_of(c))
      if (normal(g).dot(n) < cos_tol) return false;
    return true;
  }
  // The edge (a, b) is a round's boundary (ShallowCreaseParams::boundary_min_angle_deg): a round
  // on one side, flat faces or a one-row strip ending at a crease on the other. \p convex
  // receives the round's sense.
  bool round_boundary(std::uint32_t a, std::uint32_t b, std::uint32_t n_faces, const std::uint32_t shared[2],
                      bool* convex) const {
    if (n_faces != 2) return false;
    const double c = normal(shared[0]).dot(normal(shared[1]));
    if (c > cos_boundary_min_ + 1e-12 || c < cos_max_ - 1e-9) return false;
    const Edge e = edge(a, b, n_faces, shared);
    if (e.f0 == kNone || e.angle < p_.boundary_min_angle_deg || e.angle > p_.max_angle_deg) return false;
    for (int side = 0; side < 2; ++side) {
      const std::uint32_t round = side == 0 ? e.f0 : e.f1, other = side == 0 ? e.f1 : e.f0;
      bool crease_on_round = false, crease = false;
      const double next = round_beyond(e, round, &crease_on_round);
      if (!(next > 0.0)) continue;
      round_beyond(e, other, &crease);
      if (flat_beyond(e, other, p_.boundary_flat_fraction * e.angle) ||
          (crease && e.angle <= p_.boundary_half_turn * next)) {
        *convex = e.convex;
        return true;
      }
    }
    return false;
  }

  // A crease has flat sides: around one of its ends at least, every face is within
  // side_spread_fraction of the edge's angle of the side it is nearer to (f0's or f1's plane).
  // On a bumpy or scanned surface the faces beside an edge that happens to turn by 15° turn
  // every way by as much (the rocker arm), and on a fillet the faces around its vertices turn
  // step by step. One end suffices: where a chamfer or draft ends at a corner, the corner's
  // ring holds the other planes too.
  bool flat_sides(const Edge& e) const {
    const Eigen::Vector3d n0 = normal(e.f0), n1 = normal(e.f1);
    if (!(p_.side_spread_fraction > 0)) return true;
    const double cos_limit = std::cos(p_.side_spread_fraction * e.angle * kDeg);
    for (const std::uint32_t v : {e.a, e.b}) {
      bool flat = true;
      for (const std::uint32_t g : mesh_.faces_of(v)) {
        const Eigen::Vector3d ng = normal(g);
        if (std::max(ng.dot(n0), ng.dot(n1)) < cos_limit) {
          flat = false;
          break;
        }
      }
      if (flat) return true;
    }
    return false;
  }

 private:
  const TriMesh& mesh_;
  const FaceGeometry& faces_;
  const ShallowCreaseParams& p_;
  double cos_parallel_;
  double cos_min_, cos_max_;  // of min_angle_deg, max_angle_deg
  double cos_boundary_min_;   // of boundary_min_angle_deg (once: a cos per edge was 1/4 of the pass)
};

}  // namespace

namespace {

// shallow_crease_directions(), and with \p sharp_deg > 0 crease_edge_directions(): the sharp
// edges' directions first, the shallow creases' only where a vertex has none.
std::vector<double> edge_directions(const TriMesh& mesh, const FaceGeometry& faces,
                                    const ShallowCreaseParams& params, double sharp_deg) {
  const std::size_t nv = mesh.n_vertices();
  std::vector<double> out(3 * nv, 0.0);
  const bool shallow = params.min_angle_deg > 0.0 && params.min_angle_deg <= params.max_angle_deg;
  const bool sharp = sharp_deg > 0.0;
  if (!shallow && !sharp) return out;
  const Band band(mesh, faces, params);
  const double cos_sharp = std::cos(params.max_angle_deg * kDeg);
  // sharp_edge_directions()'s threshold, computed as there.
  const double cos_sharp_dirs = std::cos(sharp_deg * std::numbers::pi / 180.0);
  // One pass over every vertex's faces finds the first two faces of each of its edges, in face
  // order as TriMesh::faces_of_edge() does (faces_of() is ascending, so the same two in the
  // same order from either end); from them, per half-edge (a slot of vertex_vertices), the
  // edge's class (classify(), taken from the edge's lower end: 1 or 2 kept, else 0), its sense,
  // and per vertex whether a sharp edge (steeper than max_angle_deg) ends there and the sharp
  // edges' direction (sharp_edge_directions()).
  enum : std::uint8_t { kClassMask = 3, kConvex = 4 };
  enum : std::uint8_t { kSharpEnd = 1, kWeak = 2, kTwoWeak = 4 };  // per vertex
  std::vector<std::uint8_t> half(shallow ? mesh.vertex_vertices.size() : 0, 0);
  std::vector<std::uint8_t> ends(shallow ? nv : 0, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    std::vector<std::uint32_t> count, shared;  // per neighbour: faces on the edge, the first two
    for (std::size_t vi = range.begin(); vi != range.end(); ++vi) {
      const auto v = static_cast<std::uint32_t>(vi);
      const auto nbrs = mesh.neighbours_of(v);
      count.assign(nbrs.size(), 0);
      shared.resize(2 * nbrs.size());
      for (std::uint32_t f : mesh.faces_of(v))
        for (int c = 0; c < 3; ++c) {
          const std::uint32_t w = mesh.corner(f, c);
          if (w == v) continue;
          const std::size_t k = std::size_t(std::lower_bound(nbrs.begin(), nbrs.end(), w) - nbrs.begin());
          if (count[k] < 2) shared[2 * k + count[k]] = f;
          ++count[k];
        }
      const std::size_t base = mesh.vv_offsets[v];
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      bool sharp_end = false;
      for (std::size_t k = 0; k < nbrs.size(); ++k) {
        if (count[k] != 2) continue;
        const std::uint32_t u = nbrs[k];
        const double turn = band.normal(shared[2 * k]).dot(band.normal(shared[2 * k + 1]));
        sharp_end |= turn < cos_sharp;
        if (sharp && turn < cos_sharp_dirs) {
          Eigen::Vector3d d = (mesh.position(u) - mesh.position(v)).normalized();
          if (d.dot(sum) < 0) d = -d;  // a line direction: both edges of a through-chain agree
          sum += d;
        }
        if (!shallow) continue;
        bool convex = false;
        const int cls = band.classify(std::min(u, v), std::max(u, v), count[k], &shared[2 * k], &convex);
        if (cls == 1 || cls == 2) half[base + k] = std::uint8_t(cls) | (convex ? kConvex : 0);
      }
      if (shallow) ends[v] = sharp_end ? kSharpEnd : 0;
      const double len = sum.norm();
      if (len > 0)
        for (int k = 0; k < 3; ++k) out[3 * v + k] = sum[k] / len;
    }
  });
  if (!shallow) return out;
  // Per vertex: its edges in the angle range with their class (classify()) in neighbour order,
  // flat (CSR).
  struct Candidate {
    std::uint32_t u;
    std::uint8_t cls;
    bool convex;
  };
  std::vector<std::uint32_t> at_offsets(nv + 1, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      std::uint32_t n = 0;
      for (std::size_t s = mesh.vv_offsets[v]; s < mesh.vv_offsets[v + 1]; ++s) n += half[s] != 0;
      at_offsets[v + 1] = n;
    }
  });
  std::partial_sum(at_offsets.begin(), at_offsets.end(), at_offsets.begin());
  std::vector<Candidate> at(at_offsets[nv]);
  for (std::size_t v = 0, i = 0; v < nv && i < at.size(); ++v)
    for (std::size_t s = mesh.vv_offsets[v]; s < mesh.vv_offsets[v + 1]; ++s)
      if (half[s]) at[i++] = {mesh.vertex_vertices[s], std::uint8_t(half[s] & kClassMask), (half[s] & kConvex) != 0};
  detail::release(half);
  // One line, one verdict: the in-range edges that continue each other (sharing a vertex,
  // within parallel_angle_deg, the same sense) form a line; where a fifth or more of a line's
  // edges are facets of a round (round_share), its crease-like edges are the round's too. A fillet
  // tessellated one facet across here and three facets there (ABC 00000026: a fillet of
  // radius 0.6 ē whose strip alternates every 15–20 edges) is one round; a chamfer or a draft
  // has no round facet along it. Sequential union-find over the edges in vertex order
  // (deterministic).
  std::vector<std::uint32_t> parent;
  std::vector<std::uint32_t> edge_id(at.size(), kNone);  // per at[] entry
  for (std::uint32_t v = 0; v < nv; ++v)
    for (std::uint32_t i = at_offsets[v]; i < at_offsets[v + 1]; ++i) {
      const std::uint32_t u = at[i].u;
      if (u < v) continue;
      const auto id = static_cast<std::uint32_t>(parent.size());
      parent.push_back(id);
      edge_id[i] = id;
      for (std::uint32_t j = at_offsets[u]; j < at_offsets[u + 1]; ++j)
        if (at[j].u == v) edge_id[j] = id;
    }
  auto find = [&](std::uint32_t x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  };
  const double cos_parallel = std::cos(params.parallel_angle_deg * kDeg);
  for (std::uint32_t v = 0; v < nv; ++v)
    for (std::uint32_t i = at_offsets[v]; i < at_offsets[v + 1]; ++i)
      for (std::uint32_t j = i + 1; j < at_offsets[v + 1]; ++j) {
        if (at[i].convex != at[j].convex) continue;
        const Eigen::Vector3d di = (mesh.position(at[i].u) - mesh.position(v)).normalized();
        const Eigen::Vector3d dj = (mesh.position(at[j].u) - mesh.position(v)).normalized();
        if (std::abs(di.dot(dj)) < cos_parallel) continue;
        const std::uint32_t a = find(edge_id[i]), b = find(edge_id[j]);
        if (a != b) parent[std::max(a, b)] = std::min(a, b);
      }
  std::vector<std::uint32_t> n_round(parent.size(), 0), n_all(parent.size(), 0);
  for (std::uint32_t v = 0; v < nv; ++v)
    for (std::uint32_t i = at_offsets[v]; i < at_offsets[v + 1]; ++i)
      if (at[i].u > v) {
        const std::uint32_t r = find(edge_id[i]);
        ++n_all[r];
        n_round[r] += at[i].cls == 2;
      }
  // The weak (shallow-crease) edges among them, and whether one or two end at each vertex.
  std::vector<std::uint8_t> weak(at.size(), 0);
  for (std::uint32_t v = 0; v < nv; ++v)
    for (std::uint32_t i = at_offsets[v]; i < at_offsets[v + 1]; ++i) {
      const std::uint32_t r = find(edge_id[i]);
      weak[i] = at[i].cls == 1 && !(n_round[r] >= params.round_share * n_all[r]);
      if (weak[i]) ends[v] |= (ends[v] & kWeak) ? kTwoWeak : kWeak;
    }
  // Hysteresis along the line: an edge is kept only where each of its ends continues the line
  // (another shallow-crease edge or a sharp edge there) or is an open boundary. A chamfer or
  // draft is a chain of such edges ending at corners; an edge of a jittered fillet tessellation
  // that turns by 15° here and there is alone (irregular rounded box: precision 0.997 → 0.982
  // without this).
  auto continues = [&](std::uint32_t v) { return (ends[v] & (kTwoWeak | kSharpEnd)) || mesh.is_boundary[v]; };
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    for (std::size_t vi = range.begin(); vi != range.end(); ++vi) {
      const auto v = static_cast<std::uint32_t>(vi);
      if (!(ends[v] & kWeak)) continue;
      if (out[3 * v] != 0.0 || out[3 * v + 1] != 0.0 || out[3 * v + 2] != 0.0) continue;  // sharp wins
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (std::uint32_t i = at_offsets[v]; i < at_offsets[v + 1]; ++i) {
        if (!weak[i]) continue;
        const std::uint32_t u = at[i].u;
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

}  // namespace

std::vector<double> shallow_crease_directions(const TriMesh& mesh, const FaceGeometry& faces,
                                              const ShallowCreaseParams& params) {
  return edge_directions(mesh, faces, params, 0.0);
}

RoundBoundaries round_boundaries(const TriMesh& mesh, const FaceGeometry& faces, const ShallowCreaseParams& params) {
  const std::size_t nv = mesh.n_vertices();
  RoundBoundaries r;
  r.direction.assign(3 * nv, 0.0);
  r.convexity.assign(nv, 0);
  if (!(params.boundary_min_angle_deg > 0.0 && params.boundary_min_angle_deg <= params.max_angle_deg)) return r;
  const Band band(mesh, faces, params);
  // Each edge is judged once, from its lower end, and its verdict written to both of its
  // half-edge slots (vertex_vertices), each slot by exactly one edge; the edge's first two
  // faces come from one pass over the lower end's faces, in face order as
  // TriMesh::faces_of_edge() gives them (faces_of() is ascending).
  enum : std::uint8_t { kBoundary = 1, kConvex = 2 };
  std::vector<std::uint8_t> half(mesh.vertex_vertices.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    std::vector<std::uint32_t> n_faces, shared;  // per neighbour: faces on the edge, the first two
    for (std::size_t vi = range.begin(); vi != range.end(); ++vi) {
      const auto v = static_cast<std::uint32_t>(vi);
      const auto nbrs = mesh.neighbours_of(v);
      // Neighbours are sorted: those above v (the edges v judges) are the tail.
      const std::size_t first = std::size_t(std::upper_bound(nbrs.begin(), nbrs.end(), v) - nbrs.begin());
      if (first == nbrs.size()) continue;
      n_faces.assign(nbrs.size(), 0);
      shared.resize(2 * nbrs.size());
      for (std::uint32_t f : mesh.faces_of(v))
        for (int c = 0; c < 3; ++c) {
          const std::uint32_t w = mesh.corner(f, c);
          if (w <= v) continue;
          const std::size_t k = std::size_t(std::lower_bound(nbrs.begin(), nbrs.end(), w) - nbrs.begin());
          if (n_faces[k] < 2) shared[2 * k + n_faces[k]] = f;
          ++n_faces[k];
        }
      for (std::size_t k = first; k < nbrs.size(); ++k) {
        const std::uint32_t u = nbrs[k];
        bool cv = false;
        if (!band.round_boundary(v, u, n_faces[k], &shared[2 * k], &cv)) continue;
        const std::uint8_t verdict = kBoundary | (cv ? kConvex : 0);
        half[mesh.vv_offsets[v] + k] = verdict;
        const auto un = mesh.neighbours_of(u);
        half[mesh.vv_offsets[u] + std::size_t(std::lower_bound(un.begin(), un.end(), v) - un.begin())] = verdict;
      }
    }
  });
  // Per vertex, its boundary edges in neighbour order: their count, one of their far ends (the
  // last), their summed direction and their majority sense.
  std::vector<std::uint8_t> count(nv, 0);
  std::vector<std::uint32_t> other(nv, kNone);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    for (std::size_t vi = range.begin(); vi != range.end(); ++vi) {
      const auto v = static_cast<std::uint32_t>(vi);
      const auto nbrs = mesh.neighbours_of(v);
      const std::uint8_t* h = &half[mesh.vv_offsets[v]];
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      int convex = 0, concave = 0;
      for (std::size_t k = 0; k < nbrs.size(); ++k) {
        if (!(h[k] & kBoundary)) continue;
        const std::uint32_t u = nbrs[k];
        ((h[k] & kConvex) ? convex : concave) += 1;
        other[v] = u;
        Eigen::Vector3d d = (mesh.position(u) - mesh.position(v)).normalized();
        if (d.dot(sum) < 0) d = -d;
        sum += d;
      }
      const double len = sum.norm();
      if (!(len > 0)) continue;
      count[v] = static_cast<std::uint8_t>(std::min(convex + concave, 255));
      for (int k = 0; k < 3; ++k) r.direction[3 * v + k] = sum[k] / len;
      r.convexity[v] = convex >= concave ? 1 : -1;
    }
  });
  // Along the line: a vertex counts where the boundary goes on through it (two boundary edges),
  // or it ends a line that does (its one edge's far end has two). A lone boundary edge is a
  // facet that happens to pass the test (the jitter of a free-form tessellation).
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      if (count[v] == 0 || count[v] >= 2 || count[other[v]] >= 2) continue;
      for (int k = 0; k < 3; ++k) r.direction[3 * v + k] = 0.0;
      r.convexity[v] = 0;
    }
  });
  return r;
}

std::vector<double> crease_edge_directions(const TriMesh& mesh, const FaceGeometry& faces,
                                           double crease_angle_deg, const ShallowCreaseParams& params) {
  ShallowCreaseParams p = params;
  p.max_angle_deg = crease_angle_deg;
  return edge_directions(mesh, faces, p, crease_angle_deg);
}

}  // namespace fl
