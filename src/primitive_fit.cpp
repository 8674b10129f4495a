// Primitive fitting (include/featurelines/primitive_fit.h). Each type: a closed-form start that
// needs no guess, then Levenberg–Marquardt on the geometric distance, reweighted by Huber
// weights so that faces of a neighbouring surface left in a region do not bend the fit.
// Fits run on centred, unit-scaled coordinates so that one finite-difference step and one
// damping schedule suit parts of any size (the scale sweep in the tests checks this).
#include "featurelines/primitive_fit.h"

#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "detail/primitive_distance.h"
#include "featurelines/errors.h"

namespace fl {

namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Eigen::VectorXd;
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = std::numbers::pi / 180.0;

// The surfaces as models for the fits: the signed distance of x to the surface with parameter
// vector q (the layouts below), and the same with its gradient with respect to q (analytic:
// one pass over the points per Levenberg–Marquardt step instead of K + 1 finite-difference
// passes). Axes enter unnormalised (the residual divides by |a|), so no constraint is needed.
using Grad = Eigen::Matrix<double, 8, 1>;

// Unit vector of the part of v perpendicular to unit a, its length and v·a.
struct AxisFrame {
  double h, rho;
  Vector3d e;  // zero where rho = 0 (the point is on the axis)
};
inline AxisFrame axis_frame(const Vector3d& v, const Vector3d& a) {
  AxisFrame f;
  f.h = v.dot(a);
  const Vector3d w = v - f.h * a;
  f.rho = w.norm();
  f.e = f.rho > 0 ? Vector3d(w / f.rho) : Vector3d::Zero();
  return f;
}

// Each model is built once per parameter vector (normalised axis, cos/sin of the cone angle
// hoisted out of the per-point loop); r(x) is the residual, rg(x, g) also its gradient.
struct PlaneModel {
  static constexpr int K = 4;  // normal (3), offset: n·x = d
  Vector3d n;
  double m, d;
  explicit PlaneModel(const VectorXd& q) : n(q.head<3>()), m(std::max(n.norm(), 1e-300)), d(q[3]) {}
  static VectorXd retract(const VectorXd& q, const Eigen::Matrix<double, K, 1>& d) { return q + d; }
  double r(const Vector3d& x) const { return (n.dot(x) - d) / m; }
  double rg(const Vector3d& x, Grad& g) const {
    const double res = (n.dot(x) - d) / m;
    g.head<3>() = (x - res * n / m) / m;
    g[3] = -1.0 / m;
    return res;
  }
};

// Curved types with a radius that may be large against the points' extent (a gently curved
// patch) are parametrised by curvature, not by centre and radius: a foot point f on the
// surface near the points, the unit normal u there pointing to the centre (or axis), and the
// signed curvature k, with the residual in the form (k·|y|² − 2·u·y) / (1 + |k·y − u|), y = x − f
// (the distance to the sphere of centre f + u/k, radius 1/|k|), which tends to the plane
// distance −u·y as k → 0. With centre and radius the fit of such a patch crawls along the
// valley where centre and radius run off together (on the subdivided fandisk, 94 % of the
// cylinder and 98 % of the sphere rounds ran to the iteration cap with relative gains of
// 1e-3–1e-6 per step at radii of 10–80 patch sizes). The step is a minimal local perturbation
// of (f, u, k) (retract), so no gauge freedom is left.
struct SphereModel {
  static constexpr int K = 4;  // step: foot point (3), curvature; state q: f (3), u (3), k
  Vector3d f, u;
  double k;
  explicit SphereModel(const VectorXd& q) : f(q.head<3>()), u(q.segment<3>(3)), k(q[6]) {}
  double r(const Vector3d& x) const {
    const Vector3d y = x - f;
    return (k * y.squaredNorm() - 2 * u.dot(y)) / (1 + (k * y - u).norm());
  }
  double rg(const Vector3d& x, Grad& g) const {
    const Vector3d y = x - f, z = k * y - u;
    const double zn = z.norm(), D = 1 + zn, res = (k * y.squaredNorm() - 2 * u.dot(y)) / D;
    const double t = zn > 0 ? res / zn : 0.0;  // r · ∂|z| = t · (z · ∂z)
    // ∂y/∂f = −I: ∂N = 2(u − k·y), z·∂z = −k·z.
    g.head<3>() = (2 * (u - k * y) + t * k * z) / D;
    g[3] = (y.squaredNorm() - t * z.dot(y)) / D;
    return res;
  }
  static VectorXd retract(const VectorXd& q, const Eigen::Matrix<double, K, 1>& d) {
    VectorXd p = q;
    p.head<3>() += d.head<3>();
    p[6] += d[3];
    return p;
  }
};

// The models with an axis: point p, unit axis a from the unnormalised a·m.
struct AxisModel {
  template <int K>
  static VectorXd retract(const VectorXd& q, const Eigen::Matrix<double, K, 1>& d) { return q + d; }
  Vector3d p, a;
  double m;
  explicit AxisModel(const VectorXd& q)
      : p(q.head<3>()), a(q.segment<3>(3)), m(std::max(a.norm(), 1e-300)) {
    a /= m;
  }
};

// The cylinder by curvature (see SphereModel) in the plane across the axis: foot point f, unit
// axis a, unit normal u ⊥ a at f towards the axis, signed curvature k. The step: f moves across
// the axis (along u and v = a × u), a and u turn together about f (about u and v), and k.
struct CylinderModel {
  static constexpr int K = 5;  // step: shift (u, v), turn (about u, about v), curvature
  Vector3d f, a, u, v;         // state q: f (3), a (3), u (3), k
  double k;
  explicit CylinderModel(const VectorXd& q)
      : f(q.head<3>()), a(q.segment<3>(3)), u(q.segment<3>(6)), v(a.cross(u)), k(q[9]) {}
  double r(const Vector3d& x) const {
    const Vector3d y = x - f, yp = y - y.dot(a) * a;
    return (k * yp.squaredNorm() - 2 * u.dot(yp)) / (1 + (k * yp - u).norm());
  }
  double rg(const Vector3d& x, Grad& g) const {
    const Vector3d y = x - f;
    const double h = y.dot(a);
    const Vector3d yp = y - h * a, z = k * yp - u;
    const double zn = z.norm(), D = 1 + zn, yy = yp.squaredNorm();
    const double res = (k * yy - 2 * u.dot(yp)) / D;
    const double t = zn > 0 ? res / zn : 0.0;
    const double su = yp.dot(u), sv = yp.dot(v), s = 1 - k * su;
    // ∂N for the four rigid moves; z·∂z is k/2 of each (derivation: docs/method.md).
    const double c = (1 - 0.5 * t * k) / D;
    g[0] = 2 * s * c;
    g[1] = -2 * k * sv * c;
    g[2] = 2 * k * h * sv * c;
    g[3] = 2 * h * s * c;
    g[4] = (yy - t * (k * yy - su)) / D;
    return res;
  }
  static VectorXd retract(const VectorXd& q, const Eigen::Matrix<double, K, 1>& d) {
    const CylinderModel m(q);
    VectorXd p = q;
    p.head<3>() = m.f + d[0] * m.u + d[1] * m.v;
    const Vector3d w = d[2] * m.u + d[3] * m.v;
    const double angle = w.norm();
    Vector3d a = m.a, u = m.u;
    if (angle > 0) {
      const Eigen::AngleAxisd R(angle, w / angle);
      a = R * a;
      u = R * u;
    }
    a.normalize();
    u = (u - u.dot(a) * a).normalized();  // keep u ⊥ a against rounding drift
    p.segment<3>(3) = a;
    p.segment<3>(6) = u;
    p[9] = m.k + d[4];
    return p;
  }
};

struct ConeModel : AxisModel {
  static constexpr int K = 7;  // apex (3), axis (3), half angle
  double c, s;
  explicit ConeModel(const VectorXd& q) : AxisModel(q), c(std::cos(q[6])), s(std::sin(q[6])) {}
  double r(const Vector3d& x) const {
    const Vector3d v = x - p;
    const double h = v.dot(a);
    return (v - h * a).norm() * c - h * s;
  }
  double rg(const Vector3d& x, Grad& g) const {
    const AxisFrame f = axis_frame(x - p, a);
    g.head<3>() = -(c * f.e - s * a);
    g.segment<3>(3) = -(f.h * c + f.rho * s) / m * f.e;
    g[6] = -f.rho * s - f.h * c;
    return f.rho * c - f.h * s;
  }
};

struct TorusModel : AxisModel {
  static constexpr int K = 8;  // centre (3), axis (3), major radius, minor radius
  double major, minor;
  explicit TorusModel(const VectorXd& q) : AxisModel(q), major(q[6]), minor(q[7]) {}
  double r(const Vector3d& x) const {
    const Vector3d v = x - p;
    const double h = v.dot(a);
    const double d = (v - h * a).norm() - major;
    return std::sqrt(d * d + h * h) - minor;  // not std::hypot: this is the fits' inner loop
  }
  double rg(const Vector3d& x, Grad& g) const {
    const AxisFrame f = axis_frame(x - p, a);
    const double d = f.rho - major, s = std::sqrt(d * d + f.h * f.h);
    if (s > 0) {
      g.head<3>() = -(d * f.e + f.h * a) / s;
      g.segment<3>(3) = f.h * major / (s * m) * f.e;
      g[6] = -d / s;
    } else {
      g.head<7>().setZero();
    }
    g[7] = -1.0;
    return s - minor;
  }
};

struct Work {
  std::vector<Vector3d> x, n;  // centred, scaled points; normals
  std::vector<double> w;       // normalised weights (sum 1)
};

template <typename M>
VectorXd retract_of(const VectorXd& q, const Eigen::Matrix<double, M::K, 1>& d) {
  if constexpr (requires { M::template retract<M::K>(q, d); }) return M::template retract<M::K>(q, d);
  else return M::retract(q, d);
}

// Levenberg–Marquardt with the analytic Jacobian on weights w (fixed during the call); the
// normal equations are accumulated point by point (K ≤ 8), no n × K matrix is formed.
// A round ends at the first accepted step that lowers the cost by less than kGainStop of it
// (session 14; was 1e-10). On surfaces no type fits exactly (the subdivided fandisk's facets)
// the curved types crawl along a valley of near-equivalent fits with relative gains of
// 1e-3–1e-6 per step up to the iteration cap; the next reweighting round starts again from
// where this one stopped, so a crawl is cut short, not a converging fit (the right type on its
// surface gains orders of magnitude more per step). Measured on the fandisk: segment_regions
// CPU −16 % (1e-4: −20 %, 1e-3: −28 % but ABC 00007681 completeness 0.906 → 0.852);
// docs/method.md, "Speed".
constexpr double kGainStop = 1e-5;
// cost0: the cost of q on w when the caller has it (robust_refine: from the residuals it just
// computed for the weights, the same sum in the same order), else NaN.
template <typename M>
void levenberg_marquardt(const Work& s, const std::vector<double>& w, VectorXd& q, int iterations,
                         double cost0 = std::numeric_limits<double>::quiet_NaN()) {
  constexpr int K = M::K;
  using MatK = Eigen::Matrix<double, K, K>;
  using VecK = Eigen::Matrix<double, K, 1>;
  const std::size_t n = s.x.size();
  auto cost_of = [&](const VectorXd& p) {
    const M model(p);
    double c = 0;
    for (std::size_t i = 0; i < n; ++i) {
      if (w[i] == 0) continue;
      const double r = model.r(s.x[i]);
      c += w[i] * r * r;
    }
    return c;
  };
  double cost = std::isnan(cost0) ? cost_of(q) : cost0, lambda = 1e-3;
  Grad gi = Grad::Zero();
  for (int it = 0; it < iterations; ++it) {
    MatK A = MatK::Zero();
    VecK g = VecK::Zero();
    const M model(q);
    for (std::size_t i = 0; i < n; ++i) {
      if (w[i] == 0) continue;
      const double r = model.rg(s.x[i], gi);
      const VecK j = gi.template head<K>();
      const VecK wj = w[i] * j;
      // The lower triangle only: ldlt() reads no other entry, and each entry is the same
      // product (w·j_r)·j_c summed in the same order as the full outer product (the same bits).
      for (int c = 0; c < K; ++c)
        for (int rr = c; rr < K; ++rr) A(rr, c) += wj[rr] * j[c];
      g += (w[i] * r) * j;
    }
    bool improved = false;
    for (int tries = 0; tries < 12; ++tries) {
      MatK B = A;
      for (int j = 0; j < K; ++j) B(j, j) += lambda * A(j, j) + 1e-12;
      const VecK d = B.ldlt().solve(-g);
      if (!d.allFinite()) {
        lambda *= 10;
        continue;
      }
      const VectorXd p = retract_of<M>(q, d);
      const double c = cost_of(p);
      if (std::isfinite(c) && c < cost) {
        const double gain = cost - c;
        q = p;
        cost = c;
        lambda = std::max(lambda / 3, 1e-12);
        improved = gain > kGainStop * std::max(cost, 1e-30) && d.norm() > 1e-12;
        break;
      }
      lambda *= 4;
    }
    if (!improved) break;
  }
}

// Reweighted refinement: rounds of LM, each with weights from the last residuals: Huber first
// (convex, safe from a rough start), then Tukey's biweight, which drops points far off the
// surface entirely (another face's points left in a region).
// Returns the RMS of the result on the set's own weights (√Σ w·r², points in order), from the
// last round's residual pass; that round's weights, for a round that does not follow, are not
// made. Each later round's starting cost is summed from the residuals of the weights' pass
// (session 14: two point passes fewer per type fit, the same numbers).
template <typename M>
double robust_refine(const Work& s, VectorXd& q, const FitParams& params, double unit) {
  std::vector<double> w = s.w, a(s.x.size()), sorted;
  double cost = std::numeric_limits<double>::quiet_NaN();
  for (int round = 0; round < 5; ++round) {
    levenberg_marquardt<M>(s, w, q, params.iterations, cost);
    const M model(q);
    if (round == 4) {
      double sum = 0;
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        const double r = model.r(s.x[i]);
        sum += s.w[i] * r * r;
      }
      return std::sqrt(sum);
    }
    for (std::size_t i = 0; i < s.x.size(); ++i) a[i] = std::abs(model.r(s.x[i]));
    sorted = a;
    std::nth_element(sorted.begin(), sorted.begin() + sorted.size() / 2, sorted.end());
    const double sigma = std::max(1.4826 * sorted[sorted.size() / 2], 1e-3 * unit);
    if (round < 2) {
      const double c = params.huber_k * sigma;
      for (std::size_t i = 0; i < s.x.size(); ++i) w[i] = s.w[i] * (a[i] <= c ? 1.0 : c / a[i]);
    } else {
      const double c = 4.685 * sigma;
      for (std::size_t i = 0; i < s.x.size(); ++i) {
        const double u = a[i] / c;
        w[i] = u < 1 ? s.w[i] * (1 - u * u) * (1 - u * u) : 0.0;
      }
    }
    // The next round's starting cost, as levenberg_marquardt's cost_of sums it (zero weights
    // skipped, (w·r)·r in point order; |r| squares to the same bits).
    cost = 0;
    for (std::size_t i = 0; i < s.x.size(); ++i)
      if (w[i] != 0) cost += w[i] * a[i] * a[i];
  }
  return kInf;  // not reached
}

// Smallest-eigenvalue eigenvector of a symmetric 3×3 matrix.
Vector3d smallest_eigenvector(const Matrix3d& m) {
  Eigen::SelfAdjointEigenSolver<Matrix3d> es(m);
  return es.eigenvectors().col(0);
}

Vector3d weighted_mean(const std::vector<Vector3d>& v, const std::vector<double>& w) {
  Vector3d m = Vector3d::Zero();
  for (std::size_t i = 0; i < v.size(); ++i) m += w[i] * v[i];
  return m;
}

// Kåsa's algebraic circle fit: minimises Σ w (|p − c|² − r²)², linear in (c, r² − |c|²).
bool circle_fit(const std::vector<Eigen::Vector2d>& p, const std::vector<double>& w,
                Eigen::Vector2d& c, double& r) {
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const Eigen::Vector3d row(2 * p[i].x(), 2 * p[i].y(), 1.0);
    A += w[i] * row * row.transpose();
    b += w[i] * row * p[i].squaredNorm();
  }
  const Eigen::Vector3d s = A.ldlt().solve(b);
  if (!s.allFinite()) return false;
  c = s.head<2>();
  const double r2 = s[2] + c.squaredNorm();
  if (!(r2 > 0)) return false;
  r = std::sqrt(r2);
  return true;
}

void frame_of(const Vector3d& a, Vector3d& u, Vector3d& v) {
  u = (std::abs(a.x()) < 0.9 ? Vector3d::UnitX() : Vector3d::UnitY()).cross(a).normalized();
  v = a.cross(u);
}

// The curvature state (SphereModel, CylinderModel) of the sphere or cylinder of centre (axis
// point) c and radius R: the foot point nearest the points' centroid (the origin of the fit's
// frame) and the normal there towards c. axis: the cylinder's unit axis, or zero for a sphere.
void foot_state(const Vector3d& c, const Vector3d& axis, double R, Vector3d& f, Vector3d& u) {
  Vector3d w = -c;
  w -= w.dot(axis) * axis;
  if (w.norm() > 1e-12 * std::max(R, 1.0)) {
    w.normalize();
  } else {  // the centroid on the axis (a closed surface): any direction across the axis
    Vector3d t;
    frame_of(axis.squaredNorm() > 0 ? axis : Vector3d::UnitZ(), w, t);
  }
  f = c + R * w;
  u = -w;
}

// The starts. Each returns false when the data show no such surface.
bool start_plane(const Work& s, VectorXd& q) {
  const Vector3d c = weighted_mean(s.x, s.w);
  Matrix3d C = Matrix3d::Zero();
  for (std::size_t i = 0; i < s.x.size(); ++i) C += s.w[i] * (s.x[i] - c) * (s.x[i] - c).transpose();
  Vector3d n = smallest_eigenvector(C);
  if (n.dot(weighted_mean(s.n, s.w)) < 0) n = -n;
  q.resize(4);
  q << n, n.dot(c);
  return true;
}

bool start_sphere(const Work& s, VectorXd& q) {
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  Eigen::Vector4d b = Eigen::Vector4d::Zero();
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const Eigen::Vector4d row(2 * s.x[i].x(), 2 * s.x[i].y(), 2 * s.x[i].z(), 1.0);
    A += s.w[i] * row * row.transpose();
    b += s.w[i] * row * s.x[i].squaredNorm();
  }
  const Eigen::Vector4d sol = A.ldlt().solve(b);
  if (!sol.allFinite()) return false;
  const Vector3d c = sol.head<3>();
  const double r2 = sol[3] + c.squaredNorm();
  if (!(r2 > 0)) return false;
  const double R = std::sqrt(r2);
  Vector3d f, u;
  foot_state(c, Vector3d::Zero(), R, f, u);
  q.resize(7);
  q << f, u, 1.0 / R;
  return true;
}

// A cylinder's normals are perpendicular to its axis: the axis is the direction the normals
// vary least along (uncentred second moment), the cross-section a circle.
bool start_cylinder(const Work& s, VectorXd& q) {
  Matrix3d M = Matrix3d::Zero();
  for (std::size_t i = 0; i < s.n.size(); ++i) M += s.w[i] * s.n[i] * s.n[i].transpose();
  const Vector3d a = smallest_eigenvector(M);
  Vector3d u, v;
  frame_of(a, u, v);
  std::vector<Eigen::Vector2d> p(s.x.size());
  for (std::size_t i = 0; i < s.x.size(); ++i) p[i] = {s.x[i].dot(u), s.x[i].dot(v)};
  Eigen::Vector2d c;
  double r = 0;
  if (!circle_fit(p, s.w, c, r)) return false;
  Vector3d f, n;
  foot_state(c.x() * u + c.y() * v, a, r, f, n);
  q.resize(10);
  q << f, a, n, 1.0 / r;
  return true;
}

// A cone's normals keep one angle to the axis: they lie on a circle of the unit sphere whose
// plane is perpendicular to the axis (centred second moment); every tangent plane holds the
// apex (linear least squares).
bool start_cone(const Work& s, VectorXd& q) {
  const Vector3d nm = weighted_mean(s.n, s.w);
  Matrix3d C = Matrix3d::Zero(), M = Matrix3d::Zero();
  Vector3d b = Vector3d::Zero();
  for (std::size_t i = 0; i < s.n.size(); ++i) {
    C += s.w[i] * (s.n[i] - nm) * (s.n[i] - nm).transpose();
    const Matrix3d nn = s.n[i] * s.n[i].transpose();
    M += s.w[i] * nn;
    b += s.w[i] * nn * s.x[i];
  }
  Vector3d a = smallest_eigenvector(C);
  const double c = std::abs(nm.dot(a));
  if (c < std::sin(2.0 * kDeg) || c > std::sin(88.0 * kDeg)) return false;
  const Vector3d apex = M.ldlt().solve(b);
  if (!apex.allFinite() || apex.norm() > 1e3) return false;
  if ((weighted_mean(s.x, s.w) - apex).dot(a) < 0) a = -a;
  q.resize(7);
  q << apex, a, std::asin(std::min(c, 1.0));
  return true;
}

// Every normal of a surface of revolution meets its axis. In Plücker coordinates, the line
// (d, m) meets the normal line (n, x × n) when d·(x × n) + n·m = 0: linear in (d, m), so the
// axis is the smallest-eigenvalue eigenvector of a 6×6 moment matrix. The profile in
// (distance from the axis, height) is then a circle.
bool start_torus(const Work& s, VectorXd& q) {
  Eigen::Matrix<double, 6, 6> M = Eigen::Matrix<double, 6, 6>::Zero();
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    Eigen::Matrix<double, 6, 1> row;
    row << s.x[i].cross(s.n[i]), s.n[i];
    M += s.w[i] * row * row.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> es(M);
  const Eigen::Matrix<double, 6, 1> sol = es.eigenvectors().col(0);
  const Vector3d d = sol.head<3>(), m = sol.tail<3>();
  if (d.norm() < 1e-6) return false;
  const Vector3d a = d.normalized();
  const Vector3d p0 = d.cross(m) / d.squaredNorm();  // the axis point nearest the origin
  std::vector<Eigen::Vector2d> prof(s.x.size());
  for (std::size_t i = 0; i < s.x.size(); ++i) {
    const Vector3d v = s.x[i] - p0;
    const double h = v.dot(a);
    prof[i] = {(v - h * a).norm(), h};
  }
  Eigen::Vector2d c;
  double r = 0;
  if (!circle_fit(prof, s.w, c, r)) return false;
  q.resize(8);
  q << p0 + c.y() * a, a, c.x(), r;
  return true;
}

Primitive to_primitive(PrimitiveType type, const VectorXd& q, const Vector3d& centre,
                       double scale) {
  Primitive p;
  p.type = type;
  switch (type) {
    case PrimitiveType::plane: {
      const Vector3d n = q.head<3>().normalized();
      const double d = q[3] / q.head<3>().norm();
      p.axis = n;
      p.point = centre + scale * d * n;
      break;
    }
    case PrimitiveType::sphere:
      p.point = centre + scale * (q.head<3>() + q.segment<3>(3) / q[6]);
      p.radius = scale / std::abs(q[6]);
      break;
    case PrimitiveType::cylinder: {
      const Vector3d a = q.segment<3>(3).normalized();
      // The axis point nearest the data centroid (the origin of the scaled frame).
      const Vector3d c = q.head<3>() + q.segment<3>(6) / q[9];
      const Vector3d x0 = c - c.dot(a) * a;
      p.axis = a;
      p.point = centre + scale * x0;
      p.radius = scale / std::abs(q[9]);
      break;
    }
    case PrimitiveType::cone:
      p.point = centre + scale * q.head<3>();
      p.axis = q.segment<3>(3).normalized();
      p.half_angle_deg = q[6] / kDeg;
      break;
    case PrimitiveType::torus:
      p.point = centre + scale * q.head<3>();
      p.axis = q.segment<3>(3).normalized();
      p.radius = scale * q[6];
      p.minor_radius = scale * std::abs(q[7]);
      break;
    case PrimitiveType::freeform: break;
  }
  return p;
}

// At most max_points of the points (a deterministic stride; each keeps its area weight),
// centred and scaled. With fixed_frame the given centre and scale are used (a refit on more
// points of the same set in the frame of its subsample, so that the subsample's parameter
// vector is a start for it).
Work prepare(const PointSet& pts, int max_points, Vector3d& centre, double& scale, bool fixed_frame = false) {
  const std::size_t n = pts.points.size();
  const std::size_t stride = std::max<std::size_t>(1, (n + max_points - 1) / max_points);
  Work s;
  double wsum = 0;
  for (std::size_t i = 0; i < n; i += stride) {
    s.x.push_back(pts.points[i]);
    s.n.push_back(pts.normals[i]);
    s.w.push_back(pts.weights[i]);
    wsum += pts.weights[i];
  }
  if (!(wsum > 0)) {
    std::fill(s.w.begin(), s.w.end(), 1.0);
    wsum = static_cast<double>(s.w.size());
  }
  for (double& w : s.w) w /= wsum;
  if (!fixed_frame) {
    centre = weighted_mean(s.x, s.w);
    scale = 0;
    for (const auto& x : s.x) scale = std::max(scale, (x - centre).norm());
    if (!(scale > 0)) scale = 1;
  }
  for (auto& x : s.x) x = (x - centre) / scale;
  return s;
}

bool start_of(const Work& s, PrimitiveType type, VectorXd& q) {
  switch (type) {
    case PrimitiveType::plane: return start_plane(s, q);
    case PrimitiveType::sphere: return start_sphere(s, q);
    case PrimitiveType::cylinder: return start_cylinder(s, q);
    case PrimitiveType::cone: return start_cone(s, q);
    case PrimitiveType::torus: return start_torus(s, q);
    case PrimitiveType::freeform: break;
  }
  return false;
}

// Refines q (a start) on s and returns the weighted RMS in model units (+inf on failure).
double refine_type(const Work& s, PrimitiveType type, double unit, double scale, const FitParams& params,
                   VectorXd& q) {
  const double u = unit / scale;
  double rms = kInf;
  switch (type) {
    case PrimitiveType::plane: rms = robust_refine<PlaneModel>(s, q, params, u); break;
    case PrimitiveType::sphere: rms = robust_refine<SphereModel>(s, q, params, u); break;
    case PrimitiveType::cylinder:
      rms = robust_refine<CylinderModel>(s, q, params, u);
      break;
    case PrimitiveType::cone: rms = robust_refine<ConeModel>(s, q, params, u); break;
    case PrimitiveType::torus: rms = robust_refine<TorusModel>(s, q, params, u); break;
    case PrimitiveType::freeform: break;
  }
  rms *= scale;
  // A curvature of (nearly) zero is a plane (the plane's own fit covers it) and has no centre.
  const bool flat = (type == PrimitiveType::sphere && !(std::abs(q[6]) > 1e-9)) ||
                    (type == PrimitiveType::cylinder && !(std::abs(q[9]) > 1e-9));
  return std::isfinite(rms) && q.allFinite() && !flat ? rms : kInf;
}

// One type on a prepared set: the closed-form start, then the robust refinement. q is left
// holding the parameters in the set's frame.
Primitive fit_type_on(const Work& s, const Vector3d& centre, double scale, PrimitiveType type, double unit,
                      const FitParams& params, double& rms, VectorXd& q) {
  if (!start_of(s, type, q)) {
    rms = kInf;
    return Primitive{};
  }
  rms = refine_type(s, type, unit, scale, params, q);
  if (!std::isfinite(rms)) return Primitive{};
  Primitive p = to_primitive(type, q, centre, scale);
  if (type == PrimitiveType::cone && !(p.half_angle_deg > 0.5 && p.half_angle_deg < 89.5)) rms = kInf;
  return p;
}

}  // namespace

const char* to_string(PrimitiveType type) {
  switch (type) {
    case PrimitiveType::plane: return "plane";
    case PrimitiveType::cylinder: return "cylinder";
    case PrimitiveType::cone: return "cone";
    case PrimitiveType::sphere: return "sphere";
    case PrimitiveType::torus: return "torus";
    case PrimitiveType::freeform: return "freeform";
  }
  return "freeform";
}

PrimitiveType primitive_type_from_string(const std::string& s) {
  for (int t = 0; t <= 5; ++t)
    if (s == to_string(static_cast<PrimitiveType>(t))) return static_cast<PrimitiveType>(t);
  throw InvalidInput("unknown primitive type '" + s +
                     "' (expected plane, cylinder, cone, sphere, torus or freeform)");
}

double primitive_distance(const Primitive& p, const Vector3d& x) {
  return detail::primitive_distance_inline(p, x);
}

double blend_radius(const Primitive& p) {
  switch (p.type) {
    case PrimitiveType::cylinder:
    case PrimitiveType::sphere: return p.radius;
    case PrimitiveType::torus: return p.minor_radius;
    case PrimitiveType::plane:
    case PrimitiveType::cone: return kInf;
    case PrimitiveType::freeform: break;
  }
  return std::numeric_limits<double>::quiet_NaN();
}

namespace {

// The checks every fit entry makes of its points and unit.
void check_point_set(const PointSet& pts, double unit) {
  if (pts.points.empty() || pts.normals.size() != pts.points.size() ||
      pts.weights.size() != pts.points.size())
    throw InvalidInput("fit_primitive: empty point set or mismatched normals/weights");
  if (!(unit > 0)) throw InvalidInput("fit_primitive: unit must be > 0");
}

// The model choice's subsample (at most choice_points points, in its own frame) and the full
// fit's point budget, as fit_primitive and fit_primitive_type_staged take them.
Work choice_subsample(const PointSet& pts, const FitParams& params, int& max_points, Vector3d& centre, double& scale) {
  max_points = std::max(params.max_points, 50);
  const int choice_points = std::clamp(params.choice_points, 50, max_points);
  scale = 1;
  return prepare(pts, choice_points, centre, scale);
}

// The chosen type refitted on all (up to max_points) points, in the subsample's frame and from
// its parameters q, as fit_primitive and fit_primitive_type_staged finish: not needed where the
// subsample already holds every point the full set would; failed where the refit is not finite
// or gives a degenerate cone (p and rms are set only when done).
enum class Refit { not_needed, done, failed };
Refit refit_on_all_points(const PointSet& pts, const Work& sub, int max_points, Vector3d centre, double scale,
                          PrimitiveType type, double unit, const FitParams& params, VectorXd q, Primitive& p,
                          double& rms) {
  const std::size_t stride_full = std::max<std::size_t>(1, (pts.points.size() + max_points - 1) / max_points);
  if ((pts.points.size() + stride_full - 1) / stride_full <= sub.x.size()) return Refit::not_needed;
  const Work full = prepare(pts, max_points, centre, scale, true);
  const double r = refine_type(full, type, unit, scale, params, q);
  if (!std::isfinite(r)) return Refit::failed;
  const Primitive pf = to_primitive(type, q, centre, scale);
  if (type == PrimitiveType::cone && !(pf.half_angle_deg > 0.5 && pf.half_angle_deg < 89.5)) return Refit::failed;
  p = pf;
  rms = r;
  return Refit::done;
}

}  // namespace

Primitive fit_primitive_type(const PointSet& pts, PrimitiveType type, double unit, double& rms,
                             const FitParams& params) {
  check_point_set(pts, unit);
  Vector3d centre;
  double scale = 1;
  const Work s = prepare(pts, std::max(params.max_points, 50), centre, scale);
  VectorXd q;
  return fit_type_on(s, centre, scale, type, unit, params, rms, q);
}

Primitive fit_primitive_type_staged(const PointSet& pts, PrimitiveType type, double unit, double sub_bound,
                                    double& rms_sub, double& rms, const FitParams& params) {
  check_point_set(pts, unit);
  int max_points = 0;
  Vector3d centre;
  double scale = 1;
  const Work sub = choice_subsample(pts, params, max_points, centre, scale);
  VectorXd q;
  Primitive p = fit_type_on(sub, centre, scale, type, unit, params, rms_sub, q);
  rms = kInf;
  if (!(rms_sub <= sub_bound)) return p;
  // As fit_primitive refits its chosen type; a failed refit leaves rms infinite.
  Primitive pf;
  switch (refit_on_all_points(pts, sub, max_points, centre, scale, type, unit, params, std::move(q), pf, rms)) {
    case Refit::not_needed: rms = rms_sub; return p;  // the subsample is every point the full fit would see
    case Refit::failed: return p;
    case Refit::done: break;
  }
  return pf;
}

namespace {

// s is a special (or limiting) case of t: a plane of every other type (infinite radius, a
// right-angled cone), a sphere of a torus (major radius 0), a cylinder of a cone (apex at
// infinity) and of a torus (infinite major radius). Sphere and cylinder, sphere and cone, cone
// and torus are not nested: neither is the simpler explanation of the other.
constexpr bool nests(PrimitiveType s, PrimitiveType t) {
  using P = PrimitiveType;
  if (s == t) return false;
  if (s == P::plane) return t != P::freeform;
  if (s == P::sphere) return t == P::torus;
  if (s == P::cylinder) return t == P::cone || t == P::torus;
  return false;
}

// Rank in the order of preference among non-nested candidates (fit_primitive).
constexpr int preference_rank(PrimitiveType t) {
  switch (t) {
    case PrimitiveType::plane: return 0;
    case PrimitiveType::cylinder: return 1;
    case PrimitiveType::cone: return 2;
    case PrimitiveType::sphere: return 3;
    case PrimitiveType::torus: return 4;
    case PrimitiveType::freeform: break;
  }
  return 5;
}

constexpr PrimitiveType kOrder[5] = {PrimitiveType::plane, PrimitiveType::sphere, PrimitiveType::cylinder,
                                     PrimitiveType::cone, PrimitiveType::torus};

}  // namespace

PrimitiveFit fit_primitive(const PointSet& pts, double unit, const FitParams& params, bool parallel_types) {
  // The candidates are the types whose RMS is within complexity_factor × the best + slack. A
  // candidate loses to a candidate nested in it (the simpler explanation of the same points);
  // of the candidates left, which are not nested in each other (a sphere and a cylinder), the
  // better fit wins: a short cylinder rim is fitted as well as the slack allows by a sphere
  // through its mid-height, and preferring the sphere for having fewer parameters made it one
  // (the irregular revolved part, docs/accuracy.md). The loop fits the types in order and stops
  // as soon as no type not yet fitted could change the choice: some fitted type is within the
  // slack alone (a candidate for any best ≥ 0), every type not yet fitted contains such a type,
  // and so does every fitted type that is neither such a type nor already out (a type out for
  // the best so far is out for any lower best). Clean planes cost one fit, clean cylinders
  // three, clean spheres four; the choice and the numbers are those of fitting all five.
  //
  // The choice is made on a subsample of at most choice_points points (a deterministic stride,
  // area weights kept) and only the chosen type is refitted on up to max_points, from the
  // subsample's parameters: the five candidates' fits were most of a segmentation's time (on
  // the rounded box at resolution 60, 70 % of the whole process), and the choice compares RMS
  // values within a factor 1.25, which a few hundred points give as well as 1500.
  check_point_set(pts, unit);
  int max_points = 0;
  Vector3d centre;
  double scale = 1;
  const Work sub = choice_subsample(pts, params, max_points, centre, scale);
  std::array<VectorXd, 5> q;
  PrimitiveFit out;
  out.rms_per_type.fill(std::numeric_limits<double>::quiet_NaN());
  const double slack = params.complexity_slack * unit;
  const double ceiling = params.freeform_rms * unit;
  auto rms_of = [&](PrimitiveType t) { return out.rms_per_type[static_cast<int>(t)]; };
  double best = kInf;
  // With parallel_types the types after the first are fitted at once, and the loop below takes
  // their results in order, stopping where it would have stopped fitting them one by one (the
  // fits of the types after the stop are dropped): the same choice and numbers.
  std::array<Primitive, 5> ahead;
  std::array<double, 5> ahead_rms;
  for (int fitted = 0; fitted < 5; ++fitted) {
    const PrimitiveType t = kOrder[fitted];
    const int ti = static_cast<int>(t);
    if (parallel_types && fitted == 1) {
      tbb::parallel_for(1, 5, [&](int k) {
        const int tk = static_cast<int>(kOrder[k]);
        ahead[tk] = fit_type_on(sub, centre, scale, kOrder[k], unit, params, ahead_rms[tk], q[tk]);
      });
    }
    if (parallel_types && fitted >= 1) out.per_type[ti] = ahead[ti], out.rms_per_type[ti] = ahead_rms[ti];
    else out.per_type[ti] = fit_type_on(sub, centre, scale, t, unit, params, out.rms_per_type[ti], q[ti]);
    best = std::min(best, rms_of(t));
    auto sure_in = [&](PrimitiveType x) { return rms_of(x) <= slack && rms_of(x) <= ceiling; };
    auto contains_sure = [&](PrimitiveType x) {
      for (int k = 0; k <= fitted; ++k)
        if (sure_in(kOrder[k]) && nests(kOrder[k], x)) return true;
      return false;
    };
    auto sure_out = [&](PrimitiveType x) { return !(rms_of(x) <= params.complexity_factor * best + slack); };
    // A type within the slack with every type nested in it already out is a candidate, and a
    // minimal one, whatever the others give; a fitted type that comes after such a one in the
    // preference order (below) and fits no better can never be chosen over it.
    auto outranked = [&](PrimitiveType x) {
      for (int k = 0; k <= fitted; ++k) {
        const PrimitiveType c = kOrder[k];
        if (!sure_in(c) || preference_rank(c) > preference_rank(x) || !(rms_of(x) >= rms_of(c))) continue;
        bool minimal = true;
        for (int j = 0; j <= fitted; ++j) minimal = minimal && !(nests(kOrder[j], c) && !sure_out(kOrder[j]));
        if (minimal) return true;
      }
      return false;
    };
    bool settled = false;
    for (int k = 0; k <= fitted && !settled; ++k) settled = sure_in(kOrder[k]);
    for (int k = 0; k < 5 && settled; ++k) {
      const PrimitiveType x = kOrder[k];
      if (k > fitted) settled = contains_sure(x);
      else settled = sure_in(x) || sure_out(x) || contains_sure(x) || outranked(x);
    }
    if (settled) break;
  }
  out.rms = best;
  if (!(best <= ceiling)) {
    out.primitive = Primitive{};
    return out;
  }
  // Among the minimal candidates the order of preference is plane, cylinder, cone, sphere,
  // torus (how common each is in CAD parts); a later one wins only when it fits clearly better
  // (by complexity_factor and a tenth of the slack): a narrow band of a large cylinder fits a
  // sphere through its mid-height to rounding error, and such ties must not go by the last bit.
  const double bound = params.complexity_factor * best + slack;
  auto candidate = [&](PrimitiveType x) { return rms_of(x) <= bound; };  // NaN (not fitted): no
  constexpr PrimitiveType kPreference[5] = {PrimitiveType::plane, PrimitiveType::cylinder, PrimitiveType::cone,
                                            PrimitiveType::sphere, PrimitiveType::torus};
  int chosen = -1;
  for (const PrimitiveType t : kPreference) {
    if (!candidate(t)) continue;
    bool minimal = true;
    for (const PrimitiveType s : kOrder) minimal = minimal && !(candidate(s) && nests(s, t));
    if (minimal && (chosen < 0 || params.complexity_factor * rms_of(t) + 0.1 * slack < out.rms_per_type[chosen]))
      chosen = static_cast<int>(t);
  }
  // A spindle torus with |R| ≤ r/20 is the sphere of radius r within |R| (5 % of its radius):
  // such a fit is a sphere whose few foreign faces (a row of its blend cylinder) the torus's
  // two extra parameters absorb (measured: a corner sphere of the irregular rounded box, 3.7 %
  // cylinder faces, sphere RMS 0.017 ē against torus 0.009 ē with R = 0.01 r), and a true torus
  // that thin is a sphere too (a fillet at the bottom of a hole of the fillet's radius).
  if (static_cast<PrimitiveType>(chosen) == PrimitiveType::torus && rms_of(PrimitiveType::sphere) <= ceiling) {
    const Primitive& t = out.per_type[chosen];
    if (std::abs(t.radius) <= 0.05 * t.minor_radius) chosen = static_cast<int>(PrimitiveType::sphere);
  }
  // The chosen type on all (up to max_points) points, in the subsample's frame and from its
  // parameters; the other types keep their subsample fits (rms_per_type).
  refit_on_all_points(pts, sub, max_points, centre, scale, static_cast<PrimitiveType>(chosen), unit, params, q[chosen],
                      out.per_type[chosen], out.rms_per_type[chosen]);
  out.primitive = out.per_type[chosen];
  out.rms = out.rms_per_type[chosen];
  if (!(out.rms <= ceiling)) out.primitive = Primitive{};
  return out;
}

}  // namespace fl
