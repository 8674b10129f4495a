// Impulsive-noise outliers (outliers.h): the distance of each vertex to the planes its neighbours
// span without it, and folded faces.
#include "featurelines/outliers.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

namespace fl {
namespace {

bool has_vertex(const TriMesh& mesh, std::uint32_t f, std::uint32_t v) {
  return mesh.corner(f, 0) == v || mesh.corner(f, 1) == v || mesh.corner(f, 2) == v;
}

// u's unit normal from its faces that do not contain v (zero when it has none or they cancel).
Eigen::Vector3d normal_without(const TriMesh& mesh, std::uint32_t u, std::uint32_t v) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (std::uint32_t f : mesh.faces_of(u))
    if (!has_vertex(mesh, f, v)) n += mesh.face_cross(f);
  const double len = n.norm();
  return len > 0.0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
}

// Whether two or more pairs of v's faces that share an edge lie in one plane (normals within
// 1°): v then lies exactly in a plane through three of its neighbours, as a CAD vertex in a
// flat patch does (a corner of abc6_hexnut.stl: 45 faces of its bottom fan and two sides),
// however its neighbours' other faces run; a displaced vertex makes every pair of its faces
// bend (it would have to land in such a plane). Not used for the folded test: a vertex moved
// within a flat patch keeps its unfolded faces coplanar.
bool on_face_planes(const TriMesh& mesh, std::uint32_t v) {
  const auto faces = mesh.faces_of(v);
  const double cos_tol = std::cos(1.0 * 3.14159265358979323846 / 180.0);
  int coplanar = 0;
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const Eigen::Vector3d ni = mesh.face_cross(faces[i]).normalized();
    for (std::size_t j = i + 1; j < faces.size(); ++j) {
      int shared = 0;
      for (int a = 0; a < 3; ++a) shared += has_vertex(mesh, faces[j], mesh.corner(faces[i], a));
      if (shared != 2) continue;  // v and one more: an edge of v
      if (ni.dot(mesh.face_cross(faces[j]).normalized()) > cos_tol && ++coplanar >= 2) return true;
    }
  }
  return false;
}

// Whether v is off its neighbours' planes by more than the distance (the median over them), and
// not in the planes of its own faces (on_face_planes()).
bool off_surface(const TriMesh& mesh, std::uint32_t v, double limit, std::vector<double>& distances) {
  const Eigen::Vector3d pv = mesh.position(v);
  distances.clear();
  for (std::uint32_t u : mesh.neighbours_of(v)) {
    const Eigen::Vector3d n = normal_without(mesh, u, v);
    if (n.squaredNorm() > 0.0) distances.push_back(std::abs((pv - mesh.position(u)).dot(n)));
  }
  if (distances.size() < 3) return false;
  auto mid = distances.begin() + std::ptrdiff_t(distances.size() / 2);
  std::nth_element(distances.begin(), mid, distances.end());
  return *mid > limit && !on_face_planes(mesh, v);
}

// The unit mean of v's neighbours' normals without v: the side the surface faces there.
Eigen::Vector3d neighbours_normal(const TriMesh& mesh, std::uint32_t v) {
  Eigen::Vector3d n = Eigen::Vector3d::Zero();
  for (std::uint32_t u : mesh.neighbours_of(v)) n += normal_without(mesh, u, v);
  const double len = n.norm();
  return len > 0.0 ? Eigen::Vector3d(n / len) : Eigen::Vector3d::Zero();
}

// The faces of v that face away from its neighbours' surface with v at \p at.
int folded_faces(const TriMesh& mesh, std::uint32_t v, const Eigen::Vector3d& at,
                 const Eigen::Vector3d& side) {
  int folded = 0;
  for (std::uint32_t f : mesh.faces_of(v)) {
    Eigen::Vector3d p[3];
    for (int i = 0; i < 3; ++i) p[i] = mesh.corner(f, i) == v ? at : mesh.position(mesh.corner(f, i));
    folded += (p[1] - p[0]).cross(p[2] - p[0]).dot(side) < 0.0;
  }
  return folded;
}

Eigen::Vector3d neighbour_centroid(const TriMesh& mesh, std::uint32_t v) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (std::uint32_t u : mesh.neighbours_of(v)) c += mesh.position(u);
  return c / double(mesh.neighbours_of(v).size());
}

// Whether w is within half of \p limit of v, and how many of v's neighbours are. A vertex
// displaced by about the limit or more is near none of its ring (or one, that moved too), while
// the vertices of CAD sliver fans that fold faces over or lie off their neighbours' sliver
// planes have several (crank.off: rings with neighbours at 0.1-0.4 ē and at 10 ē, 1.6-4.8 ē
// from their centroid); an outlier moved along the surface may come within 1.4 ē of a
// neighbour (revolved, irregular, seed 8). No vertex with two near neighbours is an outlier.
bool near_neighbour(const TriMesh& mesh, std::uint32_t v, std::uint32_t w, double limit) {
  return (mesh.position(w) - mesh.position(v)).squaredNorm() <= 0.25 * limit * limit;
}

int near_neighbours(const TriMesh& mesh, std::uint32_t v, double limit) {
  int near = 0;
  for (std::uint32_t u : mesh.neighbours_of(v)) near += near_neighbour(mesh, v, u, limit);
  return near;
}

// A vertex moved along the surface folds some of its faces over, and with them the neighbours
// sharing those faces; the outlier is the one whose faces all unfold when it moves to the
// centroid of its neighbours (a neighbour's folds stay: the outlier is still out of place).
bool folded_outlier(const TriMesh& mesh, std::uint32_t v, double limit) {
  const Eigen::Vector3d side = neighbours_normal(mesh, v);
  if (side.squaredNorm() == 0.0) return false;
  const Eigen::Vector3d c = neighbour_centroid(mesh, v);
  // An outlier moved along the surface is far from its ring's centre; a vertex of a sliver fan
  // or of a wrongly oriented face is not (its ring is as large as its edges).
  if ((mesh.position(v) - c).norm() <= limit) return false;
  if (folded_faces(mesh, v, mesh.position(v), side) == 0) return false;
  return folded_faces(mesh, v, c, side) == 0;
}

// The centroid of v's neighbours other than \p skip.
Eigen::Vector3d neighbour_centroid_without(const TriMesh& mesh, std::uint32_t v, std::uint32_t skip) {
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  int n = 0;
  for (std::uint32_t u : mesh.neighbours_of(v))
    if (u != skip) c += mesh.position(u), ++n;
  return n ? Eigen::Vector3d(c / double(n)) : mesh.position(v);
}

// Whether v may be one of a pair of outliers side by side: far from its ring's centre, with faces
// folded over.
bool suspect_vertex(const TriMesh& mesh, std::uint32_t v, double limit) {
  const Eigen::Vector3d pv = mesh.position(v);
  if ((pv - neighbour_centroid(mesh, v)).norm() <= limit) return false;  // the cheap test first
  const Eigen::Vector3d side = neighbours_normal(mesh, v);
  return side.squaredNorm() > 0.0 && folded_faces(mesh, v, pv, side) > 0;
}

// Whether v and its neighbour u are a pair of outliers side by side that folded_outlier() cannot
// see: each keeps the faces they share folded while the other stays out of place. Both are far
// from their rings' centres and fold faces (suspect_vertex()); moved together, each to the
// centroid of its other neighbours, every face of both unfolds. Only pairs of which neither is an outlier
// alone are tested: the neighbour of a lone outlier folds the faces they share too, and moving
// it with the outlier would unfold them. Symmetric in v and u.
bool folded_pair(const TriMesh& mesh, std::uint32_t v, std::uint32_t u, double limit_v, double limit_u) {
  const std::uint32_t ab[2] = {v, u};
  const double limit[2] = {limit_v, limit_u};
  Eigen::Vector3d side[2], at[2];
  for (int i = 0; i < 2; ++i) {
    // find_pass() tests no vertex near two of its neighbours; the one may only be the other.
    for (std::uint32_t w : mesh.neighbours_of(ab[i]))
      if (w != ab[1 - i] && near_neighbour(mesh, ab[i], w, limit[i])) return false;
    side[i] = neighbours_normal(mesh, ab[i]);
    if (side[i].squaredNorm() == 0.0) return false;
    at[i] = neighbour_centroid_without(mesh, ab[i], ab[1 - i]);
  }
  for (int i = 0; i < 2; ++i)
    for (std::uint32_t f : mesh.faces_of(ab[i])) {
      Eigen::Vector3d p[3];
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t w = mesh.corner(f, k);
        p[k] = w == v ? at[0] : w == u ? at[1] : mesh.position(w);
      }
      if ((p[1] - p[0]).cross(p[2] - p[0]).dot(side[i]) < 0.0) return false;
    }
  return true;
}

// The median length of the edges opposite v in its faces: the size of its ring without v's
// own edges (an outlier stretches those, not these). The distances are measured against it
// so that the long edges of CAD sliver fans do not look like displacements.
double ring_scale(const TriMesh& mesh, std::uint32_t v, std::vector<double>& lengths) {
  lengths.clear();
  for (std::uint32_t f : mesh.faces_of(v)) {
    std::uint32_t o[2];
    int k = 0;
    for (int i = 0; i < 3; ++i)
      if (mesh.corner(f, i) != v && k < 2) o[k++] = mesh.corner(f, i);
    if (k == 2) lengths.push_back((mesh.position(o[0]) - mesh.position(o[1])).norm());
  }
  if (lengths.empty()) return 0.0;
  // The lower median: two outliers side by side in v's ring stretch three of its six edges (the
  // upper median of 2-3 ē took their neighbour's limit past its displacement).
  auto mid = lengths.begin() + std::ptrdiff_t((lengths.size() - 1) / 2);
  std::nth_element(lengths.begin(), mid, lengths.end());
  return *mid;
}

// Where an outlier goes: the centroid of its other neighbours, or, where they span a crease, the
// midpoint of two opposite neighbours along it. On a plane the centroid is exactly on it; on a
// curved surface inside it by the sagitta (< 0.1 ē where the curvature is below 0.2/ē); on a
// sharp rim the centroid lies inside the solid by ~⅓ ē, a dent that branches the crease into a
// spur. Each candidate is scored by its median distance to the neighbours' planes (the test that
// found the outlier): the rim's midpoint lies on both sides' planes. A small pull towards the
// centroid (0.1 per ē) keeps the centroid wherever it fits as well. Tried and measured worse:
// lifting the centroid onto the neighbours' tangent planes (next to a crease they tilt: up to
// 0.3 ē off a flat face), and the least-squares point of the neighbours' face planes where they
// turn by 45° (on the revolved part 7 spurious spurs instead of 2).
Eigen::Vector3d repaired_position(const TriMesh& mesh, std::uint32_t v, const std::vector<std::uint8_t>& flag) {
  std::vector<Eigen::Vector3d> pts, normals;
  for (std::uint32_t u : mesh.neighbours_of(v))
    if (!flag[u]) {
      pts.push_back(mesh.position(u));
      normals.push_back(normal_without(mesh, u, v));
    }
  if (pts.empty()) return mesh.position(v);
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3d& q : pts) c += q;
  c /= double(pts.size());
  std::vector<double> d;
  auto score = [&](const Eigen::Vector3d& x) {
    d.clear();
    for (std::size_t k = 0; k < pts.size(); ++k)
      if (normals[k].squaredNorm() > 0.0) d.push_back(std::abs((x - pts[k]).dot(normals[k])));
    if (d.empty()) return 0.0;
    auto mid = d.begin() + std::ptrdiff_t(d.size() / 2);
    std::nth_element(d.begin(), mid, d.end());
    return *mid + 0.1 * (x - c).norm();
  };
  Eigen::Vector3d best = c;
  double best_score = score(c);
  for (std::size_t a = 0; a < pts.size(); ++a)
    for (std::size_t b = a + 1; b < pts.size(); ++b) {
      const Eigen::Vector3d da = pts[a] - c, db = pts[b] - c;
      // Opposite across the ring: at least 120° apart seen from its centre.
      if (da.dot(db) > -0.5 * da.norm() * db.norm()) continue;
      const Eigen::Vector3d m = 0.5 * (pts[a] + pts[b]);
      const double s = score(m);
      if (s < best_score) best_score = s, best = m;
    }
  return best;
}

// How far off its neighbours' surface v may be: distance · ē where the ring is of ordinary size,
// distance · the ring's own size inside sliver fans. (A limit continuous in the ring's size,
// distance · max(size, ē), misses outliers: a ring of 1.4 ē is of ordinary size, or ~2 ē when
// stretched by an outlier neighbour.)
double vertex_limit(const TriMesh& mesh, std::uint32_t v, const OutlierParams& params, std::vector<double>& lengths) {
  const double scale = ring_scale(mesh, v, lengths);
  return params.distance * (scale > 2.0 * mesh.mean_edge_length ? scale : mesh.mean_edge_length);
}

// A cheap exact pre-screen of both tests (a clean mesh has no outliers, yet every vertex would
// pay for its neighbours' normals without it): v is no outlier when
// * every neighbour lies within \p floor_limit of it: a distance to a neighbour's plane through
//   that neighbour is at most the distance to the neighbour itself (the relative margin covers
//   the rounding of the unit normal and the dot product), so the median cannot exceed a limit
//   ≥ floor_limit; and
// * v lies within \p floor_limit of its neighbours' centroid, computed as folded_outlier()
//   does, which then returns false.
bool provably_inlier(const TriMesh& mesh, std::uint32_t v, double floor_limit) {
  const Eigen::Vector3d pv = mesh.position(v);
  const double near2 = floor_limit * floor_limit * (1.0 - 1e-9);
  for (std::uint32_t u : mesh.neighbours_of(v))
    if ((pv - mesh.position(u)).squaredNorm() > near2) return false;
  return (pv - neighbour_centroid(mesh, v)).norm() <= floor_limit;
}

}  // namespace

namespace {

// One pass: the outliers of \p mesh as it stands and where they go; only the vertices marked in
// \p candidates are tested when it is given.
OutlierResult find_pass(const TriMesh& mesh, const OutlierParams& params,
                        const std::vector<std::uint8_t>* candidates = nullptr) {
  OutlierResult out;
  const std::size_t nv = mesh.n_vertices();
  std::vector<std::uint8_t> flag(nv, 0);
  auto usable = [&](std::size_t v) {
    return !mesh.is_isolated(v) && !mesh.is_boundary[v] && (!candidates || (*candidates)[v]);
  };
  // Every limit is at least distance · ē (ring_scale() only ever raises it).
  const double floor_limit = params.distance * mesh.mean_edge_length;
  // suspect: not an outlier alone, but far from its ring's centre with faces folded over.
  std::vector<std::uint8_t> suspect(nv, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    std::vector<double> distances, lengths;
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      if (!usable(v)) continue;
      if (provably_inlier(mesh, std::uint32_t(v), floor_limit)) continue;
      const double limit = vertex_limit(mesh, std::uint32_t(v), params, lengths);
      if (near_neighbours(mesh, std::uint32_t(v), limit) > 1) continue;
      flag[v] = off_surface(mesh, std::uint32_t(v), limit, distances) ||
                folded_outlier(mesh, std::uint32_t(v), limit);
      if (!flag[v]) suspect[v] = suspect_vertex(mesh, std::uint32_t(v), limit);
    }
  });
  // Pairs of suspects side by side (reads only suspect, writes only pair: any thread order).
  std::vector<std::uint8_t> pair(nv, 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& range) {
    std::vector<double> lengths;
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      if (!suspect[v]) continue;
      for (std::uint32_t u : mesh.neighbours_of(v))
        if (suspect[u] && folded_pair(mesh, std::min(std::uint32_t(v), u), std::max(std::uint32_t(v), u),
                                      vertex_limit(mesh, std::min(std::uint32_t(v), u), params, lengths),
                                      vertex_limit(mesh, std::max(std::uint32_t(v), u), params, lengths))) {
          pair[v] = 1;
          break;
        }
    }
  });
  for (std::size_t v = 0; v < nv; ++v) flag[v] |= pair[v];
  for (std::size_t v = 0; v < nv; ++v)
    if (flag[v]) out.vertices.push_back(std::uint32_t(v));
  out.repaired.resize(3 * out.vertices.size());
  tbb::parallel_for(std::size_t(0), out.vertices.size(), [&](std::size_t i) {
    const std::uint32_t v = out.vertices[i];
    const Eigen::Vector3d p = repaired_position(mesh, v, flag);
    for (int k = 0; k < 3; ++k) out.repaired[3 * i + k] = p[k];
  });
  return out;
}

}  // namespace

OutlierResult find_outliers(const TriMesh& mesh, const OutlierParams& params) {
  if (!(params.distance > 0.0)) return {};
  OutlierResult first = find_pass(mesh, params);
  if (first.vertices.empty()) return first;
  // Two outliers side by side hide each other: each one's neighbour planes and centroid include
  // the other (at 1 % of the vertices displaced, 2–3 pairs per part). Repeat on the repaired
  // mesh until a pass finds nothing new, at most 3 passes.
  TriMesh work = mesh;
  std::vector<std::uint8_t> moved(mesh.n_vertices(), 0);
  auto apply = [&](const OutlierResult& pass) {
    for (std::size_t i = 0; i < pass.vertices.size(); ++i) {
      moved[pass.vertices[i]] = 1;
      for (int k = 0; k < 3; ++k) work.positions[3 * std::size_t(pass.vertices[i]) + k] = pass.repaired[3 * i + k];
    }
  };
  apply(first);
  // Only what the last pass moved and its 2-ring can change their answer (a test reads the
  // neighbours' faces, which reach the 2-ring).
  std::vector<std::uint8_t> near(mesh.n_vertices(), 0);
  const OutlierResult* last = &first;
  OutlierResult more;
  for (int pass = 1; pass < 3; ++pass) {
    std::fill(near.begin(), near.end(), std::uint8_t(0));
    for (std::uint32_t v : last->vertices) {
      near[v] = 1;
      for (std::uint32_t u : mesh.neighbours_of(v)) {
        near[u] = 1;
        for (std::uint32_t w : mesh.neighbours_of(u)) near[w] = 1;
      }
    }
    more = find_pass(work, params, &near);
    bool anything_new = false;
    for (std::uint32_t v : more.vertices) anything_new |= !moved[v];
    apply(more);
    last = &more;
    if (!anything_new) break;
  }
  OutlierResult out;
  for (std::size_t v = 0; v < moved.size(); ++v)
    if (moved[v]) out.vertices.push_back(std::uint32_t(v));
  out.repaired.resize(3 * out.vertices.size());
  if (out.vertices.size() == first.vertices.size()) {  // no pass found another: as repaired
    for (std::size_t i = 0; i < out.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) out.repaired[3 * i + k] = work.positions[3 * std::size_t(out.vertices[i]) + k];
    return out;
  }
  // A vertex repaired beside an outlier that a later pass found was placed among that outlier's
  // displaced position (by ~½ ē towards it, a bump that traces as a short line); place every
  // moved vertex again among its neighbours that never moved (the others as repaired).
  tbb::parallel_for(std::size_t(0), out.vertices.size(), [&](std::size_t i) {
    const Eigen::Vector3d p = repaired_position(work, out.vertices[i], moved);
    for (int k = 0; k < 3; ++k) out.repaired[3 * i + k] = p[k];
  });
  return out;
}

}  // namespace fl
