// The noise estimate of `--mode auto` (noise_estimate.h): quadric fits over sampled 2-rings, a low
// quantile of their residual variances, corrected by the χ² law of pure noise; cubic fits over the
// same points tell the surface's own third-order terms (a clean free-form tessellation) from noise.
#include "featurelines/noise_estimate.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <vector>

namespace fl {
namespace {

struct Sample {
  double variance = -1.0;  // RSS / (n − 6) in model units², < 0 when the vertex was skipped
  int dof = 0;             // n − 6
  double edge_sum = 0.0, edge_sq_sum = 0.0;
  int edges = 0;
  int flat_edges = 0;  // 1-ring edges whose two faces are coplanar to within kCoplanar
  int interior_edges = 0;
  bool exact = false;  // the quadric fits to rounding: a clean tessellation of a smooth piece
  double cubic_variance = -1.0;  // RSS / (n − 10) of the cubic fit, < 0 when it was not made
  int cubic_dof = 0;             // n − 10
};
// Points a cubic fit needs at least: its 10 unknowns and 4 degrees of freedom (a valence-6
// 2-ring has 19 points, 9 degrees of freedom).
constexpr int kCubicPoints = 14;
// Residual standard deviation below which a fit is exact, in local edge lengths: 6-digit
// coordinates round at ~1e-4 ē, noise 0.01 ē (level 0.03) gives ~3e-3 ē.
constexpr double kExact = 1e-3;

// Two faces of a clean tessellation of a plane (or of a cylinder's planar quads) are coplanar
// to rounding; noise of 0.01 ē already turns them by ~0.5°. 1e-3 rad = 0.057°.
constexpr double kCoplanar = 1e-3;

// Least squares of a height field z = coefficients · terms(x, y) over the points of `ring`
// (`local` gives each one's (x, y, z)). Normal equations of fixed size N (no allocation per
// vertex); the residuals are then summed point by point, not from the normal equations, so that
// an exact fit reads 0. Returns the residual sum of squares, −1 where the system is singular.
template <int N, class Local, class Terms>
double height_field_rss(const std::vector<std::uint32_t>& ring, const Local& local, const Terms& terms) {
  using Vector = Eigen::Matrix<double, N, 1>;
  Eigen::Matrix<double, N, N> ata = Eigen::Matrix<double, N, N>::Zero();
  Vector atz = Vector::Zero();
  for (std::uint32_t u : ring) {
    const Eigen::Vector3d p = local(u);
    const Vector r = terms(p.x(), p.y());
    ata.template selfadjointView<Eigen::Lower>().rankUpdate(r);
    atz += p.z() * r;
  }
  ata = ata.template selfadjointView<Eigen::Lower>();
  const Eigen::LDLT<Eigen::Matrix<double, N, N>> ldlt(ata);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive() || ldlt.rcond() < 1e-12) return -1.0;
  const Vector coef = ldlt.solve(atz);
  double rss = 0.0;
  for (std::uint32_t u : ring) {
    const Eigen::Vector3d p = local(u);
    const double e = terms(p.x(), p.y()).dot(coef) - p.z();
    rss += e * e;
  }
  return rss;
}

Sample fit_at(const TriMesh& mesh, std::uint32_t v, std::vector<std::uint32_t>& ring, bool with_cubic) {
  Sample s;
  if (mesh.is_isolated(v) || mesh.is_boundary[v]) return s;
  const Eigen::Vector3d pv = mesh.position(v);
  ring.clear();
  for (std::uint32_t u : mesh.neighbours_of(v)) {
    const double l = (mesh.position(u) - pv).norm();
    s.edge_sum += l, s.edge_sq_sum += l * l, ++s.edges;
    ring.push_back(u);
    std::uint32_t two[2];
    if (mesh.faces_of_edge(v, u, two) == 2) {
      const Eigen::Vector3d n0 = mesh.face_cross(two[0]), n1 = mesh.face_cross(two[1]);
      const double denom = n0.norm() * n1.norm();
      if (denom > 0.0) {
        ++s.interior_edges;
        s.flat_edges += n0.cross(n1).norm() <= kCoplanar * denom && n0.dot(n1) > 0.0;
      }
    }
    for (std::uint32_t w : mesh.neighbours_of(u)) ring.push_back(w);
  }
  std::sort(ring.begin(), ring.end());
  ring.erase(std::unique(ring.begin(), ring.end()), ring.end());  // v itself is in it once
  const int n = int(ring.size());
  if (n < 10 || n > 4096) return s;  // too few for 6 unknowns; a fan of thousands is no surface
  // Principal plane of the points: the frame of the height field (its tilt is absorbed by the
  // linear terms, its centre by the constant).
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (std::uint32_t u : ring) c += mesh.position(u);
  c /= n;
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (std::uint32_t u : ring) {
    const Eigen::Vector3d d = mesh.position(u) - c;
    cov += d * d.transpose();
  }
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig;
  eig.computeDirect(cov);
  const Eigen::Vector3d nz = eig.eigenvectors().col(0);
  const Eigen::Vector3d nx = eig.eigenvectors().col(2);
  const Eigen::Vector3d ny = nz.cross(nx);
  // Coordinates in units of the local edge length: the 6 columns stay of one magnitude.
  const double scale = s.edges > 0 && s.edge_sum > 0.0 ? s.edges / s.edge_sum : 1.0;
  // The height z over the frame's (x, y), in units of the local edge length: the columns stay
  // of one magnitude.
  auto local = [&](std::uint32_t u) {
    const Eigen::Vector3d d = (mesh.position(u) - c) * scale;
    return Eigen::Vector3d(d.dot(nx), d.dot(ny), d.dot(nz));
  };
  const double rss = height_field_rss<6>(ring, local, [](double x, double y) {
    Eigen::Matrix<double, 6, 1> r;
    r << x * x, x * y, y * y, x, y, 1.0;
    return r;
  });
  // Points on a line or a conic leave no height field to fit.
  if (rss < 0.0) return s;
  s.dof = n - 6;
  s.variance = rss / s.dof / (scale * scale);
  s.exact = rss / s.dof <= kExact * kExact;
  // The cubic height field over the same points and frame: on a clean coarse tessellation of a
  // free-form surface the quadric leaves the third-order terms (≈ κ′·(2ē)³, the 2-ring's reach)
  // in its residual, which the cubic absorbs; on noise the two variances agree (both unbiased).
  if (!with_cubic || n < kCubicPoints) return s;
  if (s.exact) {  // the cubic cannot fit better than to rounding: no need to solve it
    s.cubic_dof = n - 10;
    s.cubic_variance = s.variance;
    return s;
  }
  const double rss3 = height_field_rss<10>(ring, local, [](double x, double y) {
    Eigen::Matrix<double, 10, 1> r;
    r << x * x * x, x * x * y, x * y * y, y * y * y, x * x, x * y, y * y, x, y, 1.0;
    return r;
  });
  if (rss3 < 0.0) return s;
  s.cubic_dof = n - 10;
  s.cubic_variance = rss3 / s.cubic_dof / (scale * scale);
  return s;
}

// The q-quantile of χ²_ν / ν (Wilson–Hilferty), what a pure-noise variance estimate with ν
// degrees of freedom has at that quantile relative to the true variance.
double chi2_quantile_over_dof(double q, double dof) {
  // Inverse normal CDF by bisection on erfc: exact enough and dependency-free.
  double lo = -10.0, hi = 10.0;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (0.5 * std::erfc(-mid / std::sqrt(2.0)) < q ? lo : hi) = mid;
  }
  const double z = 0.5 * (lo + hi);
  const double t = 2.0 / (9.0 * dof);
  return std::pow(std::max(0.0, 1.0 - t + z * std::sqrt(t)), 3.0);
}

}  // namespace

NoiseEstimate estimate_noise(const TriMesh& mesh, const NoiseEstimateParams& params) {
  NoiseEstimate out;
  out.clean_edge_length = mesh.mean_edge_length;
  const std::size_t nv = mesh.n_vertices();
  if (nv == 0 || params.max_samples == 0) return out;
  const std::size_t stride = std::max<std::size_t>(1, (nv + params.max_samples - 1) / params.max_samples);
  const std::size_t n_samples = (nv + stride - 1) / stride;
  std::vector<Sample> samples(n_samples);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n_samples, 256), [&](const auto& range) {
    std::vector<std::uint32_t> ring;
    for (std::size_t i = range.begin(); i != range.end(); ++i)
      samples[i] = fit_at(mesh, std::uint32_t(i * stride), ring, false);
  });
  std::vector<double> variances;
  std::vector<int> dofs;
  double edge_sq_sum = 0.0;
  std::size_t exact = 0, flat = 0, interior = 0;
  for (const Sample& s : samples) {
    flat += s.flat_edges, interior += s.interior_edges;
    if (s.variance < 0.0) continue;
    exact += s.exact;
    variances.push_back(s.variance);
    dofs.push_back(s.dof);
    edge_sq_sum += s.edge_sq_sum;
  }
  out.samples = variances.size();
  if (interior > 0) out.coplanar_fraction = double(flat) / double(interior);
  if (variances.empty()) return out;
  out.exact_fraction = double(exact) / double(variances.size());
  const double q = std::clamp(params.quantile, 0.01, 0.99);
  const auto at = variances.begin() + std::ptrdiff_t(q * double(variances.size() - 1));
  std::nth_element(variances.begin(), at, variances.end());
  std::nth_element(dofs.begin(), dofs.begin() + std::ptrdiff_t(dofs.size() / 2), dofs.end());
  double variance = *at / chi2_quantile_over_dof(q, dofs[dofs.size() / 2]);
  // Is the quadrics' residual noise or the surface's third-order terms? Over the flattest
  // quarter of the vertices (by quadric variance), the median of quadric / cubic variance at
  // each: ≈ 1 for noise (0.95–1.01 on every generated part and noisy file), ≥ 3 on clean
  // free-form tessellations (docs/method.md, "Mode auto"). A quarter, not the estimate's
  // quantile: at 0.1 the sharp sphere's vertices nearest to quadrics read 2.8, at 0.25 6.0,
  // while a scan's stay ≤ 1.8; above a half, features enter (a noisy coarse torus reads 3).
  std::vector<double> flattest = variances;
  const auto quarter = flattest.begin() + std::ptrdiff_t(0.25 * double(flattest.size() - 1));
  std::nth_element(flattest.begin(), quarter, flattest.end());
  // The cubics are fitted only where they are read: at the flattest quarter for the ratio, and
  // at every sample only when the ratio makes them the estimate (a free-form mesh).
  auto fit_cubics = [&](auto&& wanted) {
    std::vector<std::size_t> todo;
    for (std::size_t i = 0; i < samples.size(); ++i)
      if (samples[i].variance >= 0.0 && samples[i].cubic_variance < 0.0 && wanted(samples[i])) todo.push_back(i);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, todo.size(), 64), [&](const auto& range) {
      std::vector<std::uint32_t> ring;
      for (std::size_t k = range.begin(); k != range.end(); ++k)
        samples[todo[k]] = fit_at(mesh, std::uint32_t(todo[k] * stride), ring, true);
    });
  };
  fit_cubics([&](const Sample& s) { return s.variance <= *quarter; });
  std::vector<double> ratios;
  for (const Sample& s : samples)
    if (s.variance >= 0.0 && s.variance <= *quarter && s.cubic_variance > 0.0)
      ratios.push_back(s.variance / s.cubic_variance);
  if (!ratios.empty()) {
    const auto mid = ratios.begin() + std::ptrdiff_t(ratios.size() / 2);
    std::nth_element(ratios.begin(), mid, ratios.end());
    out.cubic_ratio = *mid;
  }
  std::vector<double> cubic;
  std::vector<int> cubic_dofs;
  if (out.cubic_ratio >= params.geometry_ratio) {
    fit_cubics([](const Sample&) { return true; });
    for (const Sample& s : samples)
      if (s.cubic_variance >= 0.0) cubic.push_back(s.cubic_variance), cubic_dofs.push_back(s.cubic_dof);
  }
  if (!cubic.empty()) {
    // The residual is geometry: the cubics' own quantile, corrected for their ν = n − 10.
    const auto at3 = cubic.begin() + std::ptrdiff_t(q * double(cubic.size() - 1));
    std::nth_element(cubic.begin(), at3, cubic.end());
    const auto mid3 = cubic_dofs.begin() + std::ptrdiff_t(cubic_dofs.size() / 2);
    std::nth_element(cubic_dofs.begin(), mid3, cubic_dofs.end());
    variance = std::min(variance, *at3 / chi2_quantile_over_dof(q, *mid3));
    out.cubic = true;
  }
  const double sigma_abs = std::sqrt(std::max(0.0, variance));
  // Isotropic noise of per-axis σ adds 6σ² to every squared edge length on average.
  double edges = 0.0;
  for (const Sample& s : samples)
    if (s.variance >= 0.0) edges += s.edges;
  const double mean_l2 = edge_sq_sum / edges;
  const double shrink = std::sqrt(std::max(0.25, 1.0 - 6.0 * sigma_abs * sigma_abs / mean_l2));
  out.clean_edge_length = mesh.mean_edge_length * shrink;
  if (out.clean_edge_length > 0.0) out.sigma = sigma_abs / out.clean_edge_length;
  out.level = 3.0 * out.sigma;
  return out;
}

}  // namespace fl
