// CAD-like parts with exact feature curves (docs/generator.md). Every curve is computed from
// the construction (profile junctions, fillet tangent lines), never from the mesh.
//
// Two constructions cover the parts:
//  * profile sweeps (extrusion along y, revolution about z) of a closed 2D loop of lines and
//    circular arcs, each junction tagged sharp (C0) or with the cause of its C1 feature;
//  * the rounded box, a cube grid mapped by the closest-point projection onto the offset
//    surface of a box, which keeps z on the edge cylinders, so grid lines at ±a land exactly on
//    the plane–cylinder tangent lines.
#include <algorithm>
#include <array>
#include <limits>
#include <stdexcept>
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include "featurelines/errors.h"
#include "featurelines/generate.h"
#include "generate_detail.h"

namespace fl {

namespace detail {

namespace {

constexpr double kPi = std::numbers::pi;
using Eigen::Vector2d;
using Eigen::Vector3d;

// Irregular mode moves samples by up to this fraction of a cell: enough that no row follows a
// curve, small enough that samples never cross each other. When a grid is jittered in two
// directions at once, 0.2 per direction keeps every split quad convex (the corner opposite the
// diagonal stays at least 0.7 − 4·0.2/√2 ≈ 0.14 cells from it), so no triangle folds.
constexpr double kJitter1 = 0.35;
constexpr double kJitter2 = 0.2;

double jitter(std::mt19937_64& rng, double amplitude = kJitter1) {
  return amplitude * (2.0 * unit_double(rng) - 1.0);
}

// A line or a circular arc of a 2D profile, parametrised by arc length.
struct Segment {
  bool arc = false;
  Vector2d p0 = Vector2d::Zero(), p1 = Vector2d::Zero();  // line
  Vector2d c = Vector2d::Zero();                           // arc centre
  double r = 0, a0 = 0, da = 0;  // arc radius, start angle, signed sweep (radians)

  double length() const { return arc ? r * std::abs(da) : (p1 - p0).norm(); }
  Vector2d at(double s) const {
    const double t = length() > 0 ? s / length() : 0.0;
    if (!arc) return p0 + t * (p1 - p0);
    const double a = a0 + t * da;
    return c + r * Vector2d(std::cos(a), std::sin(a));
  }
  Vector2d start() const { return at(0.0); }
  Vector2d end() const { return at(length()); }
  // ½∮(x dz − z dx) contribution (Green): signed area.
  double area_term() const {
    if (!arc) return 0.5 * (p0.x() * p1.y() - p0.y() * p1.x());
    const double b = a0 + da;
    return 0.5 * (c.x() * r * (std::sin(b) - std::sin(a0)) - c.y() * r * (std::cos(b) - std::cos(a0)) +
                  r * r * da);
  }
  // ∫ x² dz along the segment (x = ρ): the volume of revolution is π∮ρ² dz.
  double rho2_dz() const {
    if (!arc) {
      const double p = p0.x(), q = p1.x();
      return (p1.y() - p0.y()) * (p * p + p * q + q * q) / 3.0;
    }
    auto F = [&](double a) {  // antiderivative of (cx + r cos a)² r cos a
      const double s = std::sin(a);
      return r * (c.x() * c.x() * s + 2 * c.x() * r * (a / 2 + std::sin(2 * a) / 4) +
                  r * r * (s - s * s * s / 3));
    };
    return F(a0 + da) - F(a0);
  }
  double distance(const Vector2d& q) const {
    if (!arc) {
      const Vector2d d = p1 - p0;
      const double t = std::clamp((q - p0).dot(d) / d.squaredNorm(), 0.0, 1.0);
      return (p0 + t * d - q).norm();
    }
    // Inside the angular range: radial distance; otherwise the nearer end point.
    const double a = std::atan2(q.y() - c.y(), q.x() - c.x());
    double rel = (a - a0) * (da > 0 ? 1.0 : -1.0);
    rel = std::fmod(rel, 2 * kPi);
    if (rel < 0) rel += 2 * kPi;
    if (rel <= std::abs(da)) return std::abs((q - c).norm() - r);
    return std::min((q - start()).norm(), (q - end()).norm());
  }
};

Segment line(Vector2d a, Vector2d b) {
  Segment s;
  s.p0 = a;
  s.p1 = b;
  return s;
}
Segment arc(Vector2d c, double r, double a0_deg, double a1_deg) {
  Segment s;
  s.arc = true;
  s.c = c;
  s.r = r;
  s.a0 = a0_deg * kPi / 180.0;
  s.da = (a1_deg - a0_deg) * kPi / 180.0;
  return s;
}

// What happens at the start of a segment (its junction with the previous one).
struct Junction {
  bool feature = true;
  LineCause cause = LineCause::sharp;
  LineKind kind = LineKind::convex;
};

// A closed loop of segments with global arc length S ∈ [0, L).
struct Profile {
  std::vector<Segment> segs;
  std::vector<Junction> junctions;  // junctions[k] at the start of segs[k]
  std::vector<double> starts;       // S at the start of each segment

  void finish() {
    starts.clear();
    double s = 0;
    for (const auto& g : segs) {
      starts.push_back(s);
      s += g.length();
    }
    starts.push_back(s);
  }
  double length() const { return starts.back(); }
  Vector2d at(double S) const {
    const double L = length();
    S = std::fmod(S, L);
    if (S < 0) S += L;
    std::size_t k = static_cast<std::size_t>(std::upper_bound(starts.begin(), starts.end(), S) -
                                             starts.begin());
    k = std::clamp<std::size_t>(k, 1, segs.size()) - 1;
    return segs[k].at(S - starts[k]);
  }
  double signed_area() const {
    double a = 0;
    for (const auto& g : segs) a += g.area_term();
    return a;
  }
  double distance(const Vector2d& q) const {
    double d = std::numeric_limits<double>::max();
    for (const auto& g : segs) d = std::min(d, g.distance(q));
    return d;
  }
  // Crossing test against a dense polyline of the exact loop.
  bool inside(const Vector2d& q) const {
    const int n = 4096;
    bool in = false;
    Vector2d prev = at(0.0);
    for (int k = 1; k <= n; ++k) {
      const Vector2d cur = at(length() * k / n);
      if ((cur.y() > q.y()) != (prev.y() > q.y()) &&
          q.x() < prev.x() + (q.y() - prev.y()) * (cur.x() - prev.x()) / (cur.y() - prev.y()))
        in = !in;
      prev = cur;
    }
    return in;
  }
};

// Samples S over the segments [first, last) of a profile: the start point included, the end
// point excluded. Aligned: each segment gets its own uniform samples, so every junction is a
// sample. Irregular: uniform over the whole run, interior samples jittered by up to kJitter of
// a cell, so C1 junctions inside the run are (almost surely) not samples.
std::vector<double> sample_run(const Profile& p, std::size_t first, std::size_t last, double res,
                               bool irregular, std::mt19937_64& rng, double amplitude) {
  std::vector<double> out;
  const double S0 = p.starts[first], S1 = p.starts[last];
  if (!irregular) {
    for (std::size_t k = first; k < last; ++k) {
      const Segment& g = p.segs[k];
      int n = std::max(1, static_cast<int>(std::lround(g.length() * res)));
      if (g.arc) n = std::max(n, static_cast<int>(std::ceil(std::abs(g.da) / (kPi / 8) - 1e-9)));
      for (int i = 0; i < n; ++i) out.push_back(p.starts[k] + g.length() * i / n);
    }
    return out;
  }
  int n = std::max(2, static_cast<int>(std::ceil((S1 - S0) * res)));
  out.push_back(S0);
  for (int i = 1; i < n; ++i) out.push_back(S0 + (S1 - S0) * (i + jitter(rng, amplitude)) / n);
  return out;
}

// Samples the whole loop, runs split at the sharp junctions (which stay samples).
std::vector<double> sample_loop(const Profile& p, double res, bool irregular, std::mt19937_64& rng) {
  std::vector<std::size_t> cuts;
  for (std::size_t k = 0; k < p.segs.size(); ++k)
    if (p.junctions[k].feature && p.junctions[k].cause == LineCause::sharp) cuts.push_back(k);
  std::vector<double> out;
  for (std::size_t c = 0; c < cuts.size(); ++c) {
    const std::size_t last = c + 1 < cuts.size() ? cuts[c + 1] : p.segs.size();
    const auto run = sample_run(p, cuts[c], last, res, irregular, rng, kJitter2);
    out.insert(out.end(), run.begin(), run.end());
  }
  return out;
}

// Truth polyline through the loop samples S (a closed loop), each interval cut in m equal
// parameter steps on the exact profile: the samples are among the points.
std::vector<Vector2d> densify_loop(const Profile& p, const std::vector<double>& S, double ebar) {
  double gap = 0;
  for (std::size_t k = 0; k < S.size(); ++k) {
    const double next = k + 1 < S.size() ? S[k + 1] : S[0] + p.length();
    gap = std::max(gap, next - S[k]);
  }
  const int m = std::max(1, static_cast<int>(std::ceil(gap / (0.25 * ebar) - 1e-9)));
  std::vector<Vector2d> out;
  for (std::size_t k = 0; k < S.size(); ++k) {
    const double next = k + 1 < S.size() ? S[k + 1] : S[0] + p.length();
    for (int q = 0; q < m; ++q) out.push_back(p.at(S[k] + (next - S[k]) * q / m));
  }
  return out;
}

int cells(double length, double res, int at_least = 1) {
  return std::max(at_least, static_cast<int>(std::lround(length * res)));
}

// Adds a grid, choosing the winding so that its first non-degenerate cell faces `outward`
// (used for the planar end walls, whose normal is known).
void add_grid_facing(MeshBuilder& b, const std::vector<Vector3d>& pts, int nu, int nv,
                     const Vector3d& outward) {
  bool flip = false;
  for (int j = 0; j + 1 < nv; ++j) {
    bool done = false;
    for (int i = 0; i + 1 < nu; ++i) {
      const Vector3d& a = pts[j * nu + i];
      const Vector3d n = (pts[j * nu + i + 1] - a).cross(pts[(j + 1) * nu + i + 1] - a);
      if (n.norm() > 1e-12) {
        flip = n.dot(outward) < 0;
        done = true;
        break;
      }
    }
    if (done) break;
  }
  b.add_grid(pts, nu, nv, false, false, flip);
}

// The surface swept by profile segment k: extrusion along y (`revolve` false: lines are planes,
// arcs cylinders) or revolution about z (lines at constant ρ are cylinders, at constant z
// planes, others cones; arcs are tori). Outward normals from the loop's orientation.
TruthFace profile_face(const Profile& p, std::size_t k, bool revolve) {
  const Segment& g = p.segs[k];
  const double orient = p.signed_area() > 0 ? 1.0 : -1.0;
  const int id = static_cast<int>(k);
  if (g.arc) {
    if (!revolve) return cylinder_face(id, Vector3d::UnitY(), Vector3d(g.c.x(), 0, g.c.y()), g.r);
    return torus_face(id, Vector3d::UnitZ(), Vector3d(0, 0, g.c.y()), g.c.x(), g.r);
  }
  const Vector2d d = (g.p1 - g.p0).normalized();
  const Vector2d out = orient * Vector2d(d.y(), -d.x());
  if (!revolve) return plane_face(id, Vector3d(out.x(), 0, out.y()), Vector3d(g.p0.x(), 0, g.p0.y()));
  if (std::abs(d.x()) < 1e-12) return cylinder_face(id, Vector3d::UnitZ(), Vector3d::Zero(), g.p0.x());
  if (std::abs(d.y()) < 1e-12) return plane_face(id, Vector3d(0, 0, out.y()), Vector3d(0, 0, g.p0.y()));
  // A cone: apex where the line meets the axis, half angle from the line's slope.
  TruthFace f;
  f.id = id;
  f.surface.type = PrimitiveType::cone;
  const double z_apex = g.p0.y() - g.p0.x() * d.y() / d.x();
  f.surface.point = Vector3d(0, 0, z_apex);
  const double mid_z = 0.5 * (g.p0.y() + g.p1.y());
  f.surface.axis = Vector3d(0, 0, mid_z > z_apex ? 1.0 : -1.0);
  f.surface.half_angle_deg = std::atan2(std::abs(d.y()) < 1e-300 ? 0.0 : std::abs(d.x()),
                                        std::abs(d.y())) * 180.0 / kPi;
  return f;
}

// Blend radius of a profile face for the fillet rule (+inf for planes and cones).
double profile_radius(const TruthFace& f) { return blend_radius(f.surface); }

// A profile face is a fillet when it is a cylinder or torus reached across feature (C1, not
// sharp) junctions at both ends whose neighbours curve less (larger radius, planes = ∞): the
// rounding blends two faces. The same rule that segmentation applies to extracted regions.
void mark_profile_fillets(const Profile& p, std::vector<TruthFace>& faces, std::size_t first,
                          std::size_t count) {
  for (std::size_t k = first; k < first + count; ++k) {
    TruthFace& f = faces[k];
    if (f.surface.type != PrimitiveType::cylinder && f.surface.type != PrimitiveType::torus) continue;
    const std::size_t kl = k - first, prev = (kl + count - 1) % count, next = (kl + 1) % count;
    const Junction& j0 = p.junctions[kl];
    const Junction& j1 = p.junctions[next];
    if (!j0.feature || j0.cause == LineCause::sharp || !j1.feature || j1.cause == LineCause::sharp)
      continue;
    const double r = profile_radius(f);
    if (!(profile_radius(faces[first + prev]) > r && profile_radius(faces[first + next]) > r)) continue;
    f.fillet = true;
    f.fillet_radius = r;
    f.between = {faces[first + prev].id, faces[first + next].id};
  }
}

}  // namespace

GeneratedMesh generate_cube_part(const PartParams& params) {
  const double size = 2.0, h = 1.0;
  const int n = cells(size, params.resolution, 2);
  GeneratedMesh m = generate_cube(size, n);
  if (params.tess == Tessellation::irregular) {
    // Face vertices move in their face, edge vertices along their edge, corners stay: the
    // surface and its 12 sharp edges are unchanged, no vertex row is straight any more.
    std::mt19937_64 rng(params.seed);
    const double cell = size / n, tol = 1e-9;
    for (std::size_t v = 0; v < m.n_vertices(); ++v) {
      double* p = &m.positions[3 * v];
      int on = 0;
      for (int a = 0; a < 3; ++a) on += std::abs(std::abs(p[a]) - h) < tol;
      for (int a = 0; a < 3; ++a) {
        const double d = jitter(rng, kJitter2) * cell;
        if (on < 3 && std::abs(std::abs(p[a]) - h) >= tol) p[a] += d;
      }
    }
  }
  return m;
}

GeneratedMesh generate_rounded_box(const PartParams& params) {
  const Vector3d a(1.0, 0.7, 0.5);  // half sizes of the inner box
  const double r = 0.3;             // fillet (ball) radius
  const double res = params.resolution;
  const bool irregular = params.tess == Tessellation::irregular;
  std::mt19937_64 rng(params.seed);

  // Grid coordinates of the outer box [−(a+r), a+r] per axis. Aligned: ±a are grid lines, and
  // in the fillet strips a + r·tan φ with φ uniform in [0, 45°] gives uniform angles on the
  // cylinder. Irregular: a uniform grid, jittered in 3D before the projection.
  const int m_arc = cells(kPi * r / 4, res, 2);
  std::array<std::vector<double>, 3> coord;
  std::array<int, 3> n_mid{};
  for (int k = 0; k < 3; ++k) {
    if (irregular) {
      const int n = cells(2 * (a[k] + r) * 0.95, res, 4);  // the map shrinks the strips a little
      for (int i = 0; i <= n; ++i) coord[k].push_back(-(a[k] + r) + 2 * (a[k] + r) * i / n);
      continue;
    }
    n_mid[k] = cells(2 * a[k], res, 1);
    for (int i = m_arc; i > 0; --i) coord[k].push_back(-(a[k] + r * std::tan(kPi / 4 * i / m_arc)));
    for (int i = 0; i <= n_mid[k]; ++i) coord[k].push_back(-a[k] + 2 * a[k] * i / n_mid[k]);
    for (int i = 1; i <= m_arc; ++i) coord[k].push_back(a[k] + r * std::tan(kPi / 4 * i / m_arc));
  }
  MeshBuilder builder;
  for (int A = 0; A < 3; ++A) {
    const int B = (A + 1) % 3, C = (A + 2) % 3;
    for (int s : {1, -1}) {
      std::vector<Vector3d> pts;
      const int nu = static_cast<int>(coord[B].size()), nv = static_cast<int>(coord[C].size());
      for (int j = 0; j < nv; ++j)
        for (int i = 0; i < nu; ++i) {
          Vector3d p;
          p[A] = s * (a[A] + r);
          p[B] = coord[B][i];
          p[C] = coord[C][j];
          pts.push_back(p);
        }
      builder.add_grid(pts, nu, nv, false, false, s < 0);
    }
  }
  GeneratedMesh m;
  m.name = "rounded-box";
  builder.finish(1e-7, m.positions, m.triangles);
  double cell = 1e300;
  for (int k = 0; k < 3; ++k)
    for (std::size_t i = 1; i < coord[k].size(); ++i) cell = std::min(cell, coord[k][i] - coord[k][i - 1]);
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    Vector3d p(m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]);
    if (irregular) {
      Vector3d d;
      do {
        d = Vector3d(2 * unit_double(rng) - 1, 2 * unit_double(rng) - 1, 2 * unit_double(rng) - 1);
      } while (d.squaredNorm() > 1.0);
      p += kJitter2 * std::sqrt(2.0) * cell * d;
    }
    // Closest point on the offset surface {x : dist(x, box) = r}; p is outside the inner box.
    const Vector3d c = p.cwiseMax(-a).cwiseMin(a);
    const Vector3d q = c + r * (p - c).normalized();
    for (int k = 0; k < 3; ++k) m.positions[3 * v + k] = q[k];
  }
  m.closed = true;
  m.euler_characteristic = 2;
  const Vector3d L = 2 * a;
  // Steiner's formula for the parallel body of a box.
  m.exact_volume = L.prod() + 2 * (L.x() * L.y() + L.y() * L.z() + L.z() * L.x()) * r +
                   kPi * L.sum() * r * r + 4.0 / 3.0 * kPi * r * r * r;
  m.surface_distance = [a, r](const Vector3d& p) {
    const Vector3d q = p.cwiseAbs() - a;
    const double sdf = q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0) - r;
    return std::abs(sdf);
  };
  finish_common(m);

  // Truth faces: 6 planes 2A + (s < 0); 12 edge cylinders 6 + 4K + 2(s_B < 0) + (s_C < 0)
  // along axis K, between the planes of B and C; 8 corner spheres 18 + 4(x < 0) + 2(y < 0) +
  // (z < 0). A point is on the plane, cylinder or sphere as 1, 2 or 3 of its |x_k| exceed a_k.
  for (int A = 0; A < 3; ++A)
    for (int s : {1, -1}) {
      Vector3d n = Vector3d::Zero();
      n[A] = s;
      m.faces.push_back(plane_face(2 * A + (s < 0), n, (a[A] + r) * n));
    }
  for (int K = 0; K < 3; ++K) {
    const int B = (K + 1) % 3, C = (K + 2) % 3;
    for (int sb : {1, -1})
      for (int sc : {1, -1}) {
        Vector3d p = Vector3d::Zero();
        p[B] = sb * a[B];
        p[C] = sc * a[C];
        TruthFace f = cylinder_face(6 + 4 * K + 2 * (sb < 0) + (sc < 0), Vector3d::Unit(K), p, r);
        f.fillet = true;
        f.fillet_radius = r;
        f.between = {2 * B + (sb < 0), 2 * C + (sc < 0)};
        m.faces.push_back(f);
      }
  }
  for (int sx : {1, -1})
    for (int sy : {1, -1})
      for (int sz : {1, -1})
        m.faces.push_back(sphere_face(18 + 4 * (sx < 0) + 2 * (sy < 0) + (sz < 0),
                                      Vector3d(sx * a.x(), sy * a.y(), sz * a.z()), r));
  std::sort(m.faces.begin(), m.faces.end(),
            [](const TruthFace& x, const TruthFace& y) { return x.id < y.id; });
  label_faces(m, [a](const Vector3d& c) {
    int out[3], n = 0;
    for (int k = 0; k < 3; ++k)
      if (std::abs(c[k]) > a[k]) out[n++] = k;
    if (n == 3) return 18 + 4 * (c.x() < 0) + 2 * (c.y() < 0) + (c.z() < 0);
    if (n == 2) {
      const int K = 3 - out[0] - out[1], B = (K + 1) % 3, C = (K + 2) % 3;
      return 6 + 4 * K + 2 * (c[B] < 0) + (c[C] < 0);
    }
    int A = 0;
    if (n == 1)
      A = out[0];
    else
      (c.cwiseAbs() - a).maxCoeff(&A);
    return 2 * A + (c[A] < 0);
  });

  // Truth: on each face the boundary of the flat part, |x_B| = a_B or |x_C| = a_C: four
  // plane–cylinder tangent lines joined at the sphere-octant corners, one closed loop per face.
  // The cylinder–sphere boundaries are not curves of the truth (docs/generator.md).
  int id = 0;
  for (int A = 0; A < 3; ++A) {
    const int B = (A + 1) % 3, C = (A + 2) % 3;
    for (int s : {1, -1}) {
      std::vector<Vector3d> loop;
      const std::array<Vector2d, 4> corner = {Vector2d(-a[B], -a[C]), Vector2d(a[B], -a[C]),
                                              Vector2d(a[B], a[C]), Vector2d(-a[B], a[C])};
      for (int e = 0; e < 4; ++e) {
        const Vector2d p0 = corner[e], p1 = corner[(e + 1) % 4];
        const int n_mesh = irregular ? cells((p1 - p0).norm(), res) : n_mid[e % 2 == 0 ? B : C];
        auto curve = [&](double t) {
          Vector3d x;
          x[A] = s * (a[A] + r);
          const Vector2d y = p0 + t * (p1 - p0);
          x[B] = y.x();
          x[C] = y.y();
          return x;
        };
        auto pts = sample_curve(curve, n_mesh, (p1 - p0).norm(), m.mean_edge_length, false);
        loop.insert(loop.end(), pts.begin(), pts.end() - 1);
      }
      m.truth.push_back(make_line(id++, LineCause::gap, LineKind::convex, true, std::move(loop)));
    }
  }
  return m;
}

// The extruded S-step: a block whose top is flat – convex arc – concave arc – flat, extruded
// along y and closed by planar end walls. Profile in (x, z).
GeneratedMesh generate_inflection(const PartParams& params) {
  const double W = 3.4, D = 2.0, h1 = 1.5, R1 = 0.8, R2 = 0.6, alpha = 60.0, x1 = 1.0;
  const double res = params.resolution;
  const bool irregular = params.tess == Tessellation::irregular;
  std::mt19937_64 rng(params.seed);
  const double al = alpha * kPi / 180.0;
  const Vector2d c1(x1, h1 - R1);                                  // convex arc centre
  const Vector2d e1 = c1 + R1 * Vector2d(std::sin(al), std::cos(al));  // inflection point
  const Vector2d c2 = e1 + R2 * Vector2d(std::sin(al), std::cos(al));  // concave arc centre
  const Vector2d e2 = c2 - Vector2d(0, R2);                        // concave arc → flat
  const double h0 = e2.y();

  // The top run, from the low right end to the high left end.
  Profile top;
  top.segs = {line({W, h0}, e2), arc(c2, R2, -90.0, -90.0 - alpha), arc(c1, R1, 90.0 - alpha, 90.0),
              line({x1, h1}, {0.0, h1})};
  top.junctions = {{true, LineCause::sharp, LineKind::convex},
                   {true, LineCause::gap, LineKind::concave},
                   {true, LineCause::sign, LineKind::inflection},
                   {true, LineCause::gap, LineKind::convex}};
  top.finish();
  // The whole loop (bottom, right wall, top run, left wall): its global S parametrises the
  // end-wall truth loops.
  Profile loop;
  loop.segs = {line({0, 0}, {W, 0}), line({W, 0}, {W, h0})};
  for (const auto& g : top.segs) loop.segs.push_back(g);
  loop.segs.push_back(line({0, h1}, {0, 0}));
  loop.junctions.assign(loop.segs.size(), {true, LineCause::sharp, LineKind::convex});
  for (std::size_t k = 1; k < top.segs.size(); ++k) loop.junctions[2 + k] = top.junctions[k];
  loop.finish();
  const double S_top = loop.starts[2], S_left = loop.starts[2 + top.segs.size()];

  const int ny = cells(D, res, 2);
  const int mw = cells(h1, res, 2);  // rows of the walls and end walls
  std::vector<std::vector<double>> rows(ny + 1);  // loop S samples per y row
  std::vector<std::vector<Vector2d>> top_pts(ny + 1);
  std::size_t n_loop = 0;
  for (int j = 0; j <= ny; ++j) {
    std::vector<double> st = sample_run(top, 0, top.segs.size(), res, irregular, rng, kJitter1);
    st.push_back(top.length());
    std::vector<double>& S = rows[j];
    // Bottom: the top samples' x, from x = 0 to W (so that the end walls are column grids).
    std::vector<Vector2d> tp;
    for (double s : st) tp.push_back(top.at(std::min(s, top.length())));
    tp.back() = Vector2d(0.0, h1);
    for (std::size_t k = tp.size() - 1; k > 0; --k) S.push_back(tp[k].x());
    for (int l = 0; l < mw; ++l) S.push_back(W + h0 * l / mw);
    for (std::size_t k = 0; k + 1 < st.size(); ++k) S.push_back(S_top + st[k]);
    for (int l = 0; l < mw; ++l) S.push_back(S_left + h1 * l / mw);
    if (j == 0) n_loop = S.size();
    if (S.size() != n_loop) throw std::logic_error("inflection: uneven rows");
    top_pts[j] = tp;
  }
  MeshBuilder builder;
  std::vector<Vector3d> side;
  for (int j = 0; j <= ny; ++j)
    for (double s : rows[j]) {
      const Vector2d q = loop.at(s);
      side.emplace_back(q.x(), D * j / ny, q.y());
    }
  builder.add_grid(side, static_cast<int>(n_loop), ny + 1, true, false, loop.signed_area() > 0);
  for (int j : {0, ny}) {
    // End wall: columns under the top samples, rows at z = t · top(x).
    const auto& tp = top_pts[j];
    std::vector<Vector3d> wall;
    const int nu = static_cast<int>(tp.size());
    for (int l = 0; l <= mw; ++l)
      for (const auto& q : tp) wall.emplace_back(q.x(), D * j / ny, q.y() * l / mw);
    add_grid_facing(builder, wall, nu, mw + 1, Vector3d(0, j == 0 ? -1.0 : 1.0, 0));
  }
  GeneratedMesh m;
  m.name = "inflection";
  builder.finish(1e-7, m.positions, m.triangles);
  m.closed = true;
  m.euler_characteristic = 2;
  m.exact_volume = D * std::abs(loop.signed_area());
  m.surface_distance = [loop, D](const Vector3d& p) {
    const Vector2d q(p.x(), p.z());
    const double d2 = loop.distance(q);
    const double side = std::hypot(d2, std::max({0.0, -p.y(), p.y() - D}));
    const bool in = loop.inside(q);
    double best = side;
    for (double yw : {0.0, D})
      best = std::min(best, in ? std::abs(p.y() - yw) : std::hypot(p.y() - yw, d2));
    return best;
  };
  finish_common(m);

  int id = 0;
  const double ebar = m.mean_edge_length;
  auto along_y = [&](const Vector2d& q, LineCause cause, LineKind kind) {
    auto curve = [&](double t) { return Vector3d(q.x(), D * t, q.y()); };
    m.truth.push_back(make_line(id++, cause, kind, false, sample_curve(curve, ny, D, ebar, false)));
  };
  for (std::size_t k = 1; k < top.segs.size(); ++k)
    along_y(top.segs[k].start(), top.junctions[k].cause, top.junctions[k].kind);
  for (const Vector2d& q : {Vector2d(0, 0), Vector2d(W, 0), Vector2d(W, h0), Vector2d(0, h1)})
    along_y(q, LineCause::sharp, LineKind::convex);
  // Each end-wall boundary is split at the four block corners, where three sharp edges meet: a
  // line ends at such a junction (issue 10), so one truth curve runs between two of them (the
  // cube's twelve edges the same way). The top run passes the T-junctions of the C1 curves.
  const Vector2d corners[4] = {Vector2d(0, 0), Vector2d(W, 0), Vector2d(W, h0), Vector2d(0, h1)};
  for (int j : {0, ny}) {
    const std::vector<Vector2d> q = densify_loop(loop, rows[j], ebar);
    std::vector<std::size_t> cut;
    for (const Vector2d& c : corners) {
      std::size_t best = 0;
      for (std::size_t k = 1; k < q.size(); ++k)
        if ((q[k] - c).squaredNorm() < (q[best] - c).squaredNorm()) best = k;
      cut.push_back(best);
    }
    std::sort(cut.begin(), cut.end());
    for (std::size_t c = 0; c < cut.size(); ++c) {
      std::vector<Vector3d> pts;
      const std::size_t from = cut[c], to = cut[(c + 1) % cut.size()];
      for (std::size_t k = from;; k = (k + 1) % q.size()) {
        pts.emplace_back(q[k].x(), D * j / ny, q[k].y());
        if (k == to) break;
      }
      m.truth.push_back(make_line(id++, LineCause::sharp, LineKind::convex, false, std::move(pts)));
    }
  }
  // Truth faces: the loop's segments 0..6 (bottom, right wall, low flat, concave arc, convex
  // arc, high flat, left wall) swept along y, then the end walls 7 (y = 0) and 8 (y = D).
  for (std::size_t k = 0; k < loop.segs.size(); ++k) m.faces.push_back(profile_face(loop, k, false));
  mark_profile_fillets(loop, m.faces, 0, loop.segs.size());
  const int n_loop_faces = static_cast<int>(loop.segs.size());
  m.faces.push_back(plane_face(n_loop_faces, -Vector3d::UnitY(), Vector3d::Zero()));
  m.faces.push_back(plane_face(n_loop_faces + 1, Vector3d::UnitY(), Vector3d(0, D, 0)));
  label_faces(m, [loop, D, n_loop_faces](const Vector3d& c) {
    // End-wall triangles lie in y = 0 or D; side triangles span a row, so their centroid does not.
    const double tol = 1e-9 * D;
    if (std::abs(c.y()) < tol) return n_loop_faces;
    if (std::abs(c.y() - D) < tol) return n_loop_faces + 1;
    const Vector2d q(c.x(), c.z());
    int best = 0;
    double d = std::numeric_limits<double>::max();
    for (std::size_t k = 0; k < loop.segs.size(); ++k)
      if (const double e = loop.segs[k].distance(q); e < d) d = e, best = static_cast<int>(k);
    return best;
  });
  return m;
}

// A flanged ring revolved about z. Profile in (ρ, z), counter-clockwise.
GeneratedMesh generate_revolved(const PartParams& params) {
  const double res = params.resolution;
  const bool irregular = params.tess == Tessellation::irregular;
  std::mt19937_64 rng(params.seed);
  const double ri = 1.0, rflange = 2.6, hflange = 0.4, rfl = 0.2;  // bore, flange, flange round
  const double rc = 0.25;                                           // concave fillet
  const double ro = 1.9, zf = 1.3, rf = 1.1, turn = 45.0;           // body, convex fillet
  const Vector2d cf(ro - rf, zf);
  const Vector2d g = cf + rf * Vector2d(std::cos(turn * kPi / 180), std::sin(turn * kPi / 180));
  Profile p;
  const Junction sharp{true, LineCause::sharp, LineKind::convex};
  p.segs = {line({ri, 0}, {rflange, 0}),
            line({rflange, 0}, {rflange, hflange - rfl}),
            arc({rflange - rfl, hflange - rfl}, rfl, 0.0, 90.0),
            line({rflange - rfl, hflange}, {ro + rc, hflange}),
            arc({ro + rc, hflange + rc}, rc, -90.0, -180.0),
            line({ro, hflange + rc}, {ro, zf}),
            arc(cf, rf, 0.0, turn),
            line(g, {ri, g.y()}),
            line({ri, g.y()}, {ri, 0})};
  p.junctions = {sharp,  // bore – bottom
                 sharp,  // bottom – flange rim
                 {true, LineCause::gap, LineKind::convex},     // rim cylinder – round
                 {true, LineCause::gap, LineKind::convex},     // round – flange top
                 {true, LineCause::gap, LineKind::concave},    // flange top – concave fillet
                 {true, LineCause::gap, LineKind::concave},    // fillet (1/0.25) – body (1/1.9)
                 {true, LineCause::orthogonal, LineKind::convex},  // body 1/1.9 – fillet 1/1.1
                 sharp,   // fillet – top plane, 45° rim
                 sharp};  // top plane – bore
  p.finish();
  const int ntheta = cells(2 * kPi * std::sqrt(ri * rflange), res, 8);
  std::vector<Vector3d> pts;
  std::size_t ns = 0;
  for (int j = 0; j < ntheta; ++j) {
    const auto S = sample_loop(p, res, irregular, rng);
    if (j == 0) ns = S.size();
    for (double s : S) {
      const Vector2d q = p.at(s);
      const double th = 2 * kPi * (j + (irregular ? jitter(rng, kJitter2) : 0.0)) / ntheta;
      pts.emplace_back(q.x() * std::cos(th), q.x() * std::sin(th), q.y());
    }
  }
  MeshBuilder builder;
  builder.add_grid(pts, static_cast<int>(ns), ntheta, true, true, p.signed_area() > 0);
  GeneratedMesh m;
  m.name = "revolved";
  builder.finish(1e-9, m.positions, m.triangles);
  m.closed = true;
  m.euler_characteristic = 0;
  double v = 0;
  for (const auto& s : p.segs) v += s.rho2_dz();
  m.exact_volume = std::abs(kPi * v);
  m.surface_distance = [p](const Vector3d& x) {
    return p.distance(Vector2d(std::hypot(x.x(), x.y()), x.z()));
  };
  finish_common(m);
  int id = 0;
  for (std::size_t k = 0; k < p.segs.size(); ++k) {
    const Junction& jn = p.junctions[k];
    if (!jn.feature) continue;
    const Vector2d q = p.segs[k].start();
    auto circle = [&](double t) {
      return Vector3d(q.x() * std::cos(2 * kPi * t), q.x() * std::sin(2 * kPi * t), q.y());
    };
    m.truth.push_back(make_line(id++, jn.cause, jn.kind, true,
                                sample_curve(circle, ntheta, 2 * kPi * q.x(), m.mean_edge_length, true)));
  }
  // Truth faces: one per profile segment (bottom, flange rim, flange round, flange top, concave
  // fillet, body, convex round, top, bore), by the nearest segment of the centroid's (ρ, z).
  for (std::size_t k = 0; k < p.segs.size(); ++k) m.faces.push_back(profile_face(p, k, true));
  mark_profile_fillets(p, m.faces, 0, p.segs.size());
  label_faces(m, [p](const Vector3d& c) {
    const Vector2d q(std::hypot(c.x(), c.y()), c.z());
    int best = 0;
    double d = std::numeric_limits<double>::max();
    for (std::size_t k = 0; k < p.segs.size(); ++k)
      if (const double e = p.segs[k].distance(q); e < d) d = e, best = static_cast<int>(k);
    return best;
  });
  return m;
}

}  // namespace detail

std::vector<std::string> part_names() {
  return {"cube", "rounded-box", "inflection", "revolved", "sample"};
}

GeneratedMesh generate_part(const std::string& name, const PartParams& params) {
  if (!(params.resolution >= 2.0 && params.resolution <= 200.0))
    throw InvalidInput("generate: resolution must be in 2..200");
  GeneratedMesh m;
  if (name == "cube")
    m = detail::generate_cube_part(params);
  else if (name == "rounded-box")
    m = detail::generate_rounded_box(params);
  else if (name == "inflection")
    m = detail::generate_inflection(params);
  else if (name == "revolved" || name == "sample")
    m = detail::generate_revolved(params);
  else
    throw InvalidInput("generate: unknown shape '" + name + "' (expected cube, rounded-box, "
                       "inflection, revolved or sample)");
  m.name = name;
  return m;
}

}  // namespace fl
