// Simple analytic shapes (plane, sphere, cylinder, torus, cube), noise, orientation flip and
// the helpers shared with the CAD-like parts in generate_parts.cpp.
#include "featurelines/generate.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <random>
#include <string>
#include <unordered_map>

#include "featurelines/errors.h"
#include "generate_detail.h"

namespace fl {

namespace {

constexpr double kPi = std::numbers::pi;

void require(bool ok, const std::string& what) {
  if (!ok) throw InvalidInput("generate: " + what);
}

void push(std::vector<double>& positions, const Eigen::Vector3d& p) {
  positions.push_back(p.x());
  positions.push_back(p.y());
  positions.push_back(p.z());
}

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

}  // namespace

namespace detail {

std::uint32_t MeshBuilder::add_point(const Eigen::Vector3d& p) {
  points_.push_back(p);
  return static_cast<std::uint32_t>(points_.size() - 1);
}

void MeshBuilder::add_triangle(std::uint32_t a, std::uint32_t b, std::uint32_t c) {
  triangles_.insert(triangles_.end(), {a, b, c});
}

void MeshBuilder::add_grid(const std::vector<Eigen::Vector3d>& points, int nu, int nv,
                           bool wrap_u, bool wrap_v, bool flip) {
  const auto base = static_cast<std::uint32_t>(points_.size());
  points_.insert(points_.end(), points.begin(), points.end());
  auto id = [&](int i, int j) {
    return base + static_cast<std::uint32_t>((j % nv) * nu + (i % nu));
  };
  const int cu = wrap_u ? nu : nu - 1;
  const int cv = wrap_v ? nv : nv - 1;
  for (int j = 0; j < cv; ++j) {
    for (int i = 0; i < cu; ++i) {
      const std::uint32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      if (flip) {
        add_triangle(a, c, b);
        add_triangle(a, d, c);
      } else {
        add_triangle(a, b, c);
        add_triangle(a, c, d);
      }
    }
  }
}

void MeshBuilder::finish(double tol, std::vector<double>& positions,
                         std::vector<std::uint32_t>& triangles) {
  // Spatial hash of cell size tol; a point joins the first earlier point within tol found in
  // the 27 neighbouring cells. First-come order keeps the result deterministic.
  struct KeyHash {
    std::size_t operator()(const std::array<std::int64_t, 3>& k) const {
      std::uint64_t h = 1469598103934665603ull;
      for (auto v : k) h = (h ^ static_cast<std::uint64_t>(v)) * 1099511628211ull;
      return static_cast<std::size_t>(h);
    }
  };
  std::unordered_map<std::array<std::int64_t, 3>, std::vector<std::uint32_t>, KeyHash> cells;
  std::vector<std::uint32_t> remap(points_.size());
  std::vector<Eigen::Vector3d> kept;
  for (std::size_t p = 0; p < points_.size(); ++p) {
    const Eigen::Vector3d& x = points_[p];
    const std::array<std::int64_t, 3> key{static_cast<std::int64_t>(std::floor(x.x() / tol)),
                                          static_cast<std::int64_t>(std::floor(x.y() / tol)),
                                          static_cast<std::int64_t>(std::floor(x.z() / tol))};
    std::int64_t found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx)
      for (int dy = -1; dy <= 1 && found < 0; ++dy)
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          auto it = cells.find({key[0] + dx, key[1] + dy, key[2] + dz});
          if (it == cells.end()) continue;
          for (std::uint32_t q : it->second)
            if ((kept[q] - x).norm() <= tol) {
              found = q;
              break;
            }
        }
    if (found < 0) {
      found = static_cast<std::int64_t>(kept.size());
      kept.push_back(x);
      cells[key].push_back(static_cast<std::uint32_t>(found));
    }
    remap[p] = static_cast<std::uint32_t>(found);
  }
  positions.clear();
  positions.reserve(3 * kept.size());
  for (const auto& x : kept) push(positions, x);
  triangles.clear();
  for (std::size_t f = 0; f + 2 < triangles_.size(); f += 3) {
    const std::uint32_t a = remap[triangles_[f]], b = remap[triangles_[f + 1]],
                        c = remap[triangles_[f + 2]];
    if (a == b || b == c || a == c) continue;
    triangles.insert(triangles.end(), {a, b, c});
  }
}

std::vector<Eigen::Vector3d> sample_curve(const std::function<Eigen::Vector3d(double)>& c,
                                          int n_mesh, double length, double ebar, bool closed) {
  n_mesh = std::max(n_mesh, 1);
  const double per_segment = length / n_mesh;
  const int m = std::max(4, static_cast<int>(std::ceil(per_segment / (0.25 * ebar) - 1e-9)));
  const int n = n_mesh * m;
  std::vector<Eigen::Vector3d> pts;
  pts.reserve(n + 1);
  for (int k = 0; k < (closed ? n : n + 1); ++k) pts.push_back(c(static_cast<double>(k) / n));
  return pts;
}

FeatureLine make_line(int id, LineCause cause, LineKind kind, bool closed,
                      std::vector<Eigen::Vector3d> points) {
  FeatureLine line;
  line.id = id;
  line.cause = cause;
  line.c0 = cause == LineCause::sharp;
  line.kind = kind;
  line.closed = closed;
  line.points = std::move(points);
  return line;
}

void label_faces(GeneratedMesh& mesh, const std::function<int(const Eigen::Vector3d&)>& classify) {
  mesh.face_truth.resize(mesh.n_faces());
  for (std::size_t f = 0; f < mesh.n_faces(); ++f) {
    Eigen::Vector3d c = Eigen::Vector3d::Zero();
    for (int k = 0; k < 3; ++k) {
      const std::size_t v = mesh.triangles[3 * f + k];
      c += Eigen::Vector3d(mesh.positions[3 * v], mesh.positions[3 * v + 1], mesh.positions[3 * v + 2]);
    }
    mesh.face_truth[f] = classify(c / 3.0);
  }
}

TruthFace plane_face(int id, const Eigen::Vector3d& normal, const Eigen::Vector3d& point) {
  TruthFace f;
  f.id = id;
  f.surface.type = PrimitiveType::plane;
  f.surface.axis = normal.normalized();
  f.surface.point = point;
  return f;
}

TruthFace cylinder_face(int id, const Eigen::Vector3d& axis, const Eigen::Vector3d& point,
                        double r) {
  TruthFace f;
  f.id = id;
  f.surface.type = PrimitiveType::cylinder;
  f.surface.axis = axis.normalized();
  f.surface.point = point;
  f.surface.radius = r;
  return f;
}

TruthFace sphere_face(int id, const Eigen::Vector3d& centre, double r) {
  TruthFace f;
  f.id = id;
  f.surface.type = PrimitiveType::sphere;
  f.surface.point = centre;
  f.surface.radius = r;
  return f;
}

TruthFace torus_face(int id, const Eigen::Vector3d& axis, const Eigen::Vector3d& centre, double R,
                     double r) {
  TruthFace f;
  f.id = id;
  f.surface.type = PrimitiveType::torus;
  f.surface.axis = axis.normalized();
  f.surface.point = centre;
  f.surface.radius = R;
  f.surface.minor_radius = r;
  return f;
}

void finish_common(GeneratedMesh& mesh) {
  mesh.mean_edge_length = mean_edge_length(mesh.positions, mesh.triangles);
}

}  // namespace detail

double mean_edge_length(const std::vector<double>& positions,
                        const std::vector<std::uint32_t>& triangles) {
  std::vector<std::uint64_t> edges;
  edges.reserve(triangles.size());
  for (std::size_t f = 0; f + 2 < triangles.size(); f += 3)
    for (int k = 0; k < 3; ++k) edges.push_back(edge_key(triangles[f + k], triangles[f + (k + 1) % 3]));
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  if (edges.empty()) return 0.0;
  double sum = 0.0;
  for (auto e : edges) {
    const auto a = static_cast<std::size_t>(e >> 32), b = static_cast<std::size_t>(e & 0xffffffffu);
    const Eigen::Vector3d pa(positions[3 * a], positions[3 * a + 1], positions[3 * a + 2]);
    const Eigen::Vector3d pb(positions[3 * b], positions[3 * b + 1], positions[3 * b + 2]);
    sum += (pa - pb).norm();
  }
  return sum / static_cast<double>(edges.size());
}

double enclosed_volume(const std::vector<double>& positions,
                       const std::vector<std::uint32_t>& triangles) {
  // Divergence theorem: V = Σ det(a, b, c) / 6 over outward triangles.
  double v = 0.0;
  for (std::size_t f = 0; f + 2 < triangles.size(); f += 3) {
    auto p = [&](std::size_t k) {
      const std::size_t i = triangles[f + k];
      return Eigen::Vector3d(positions[3 * i], positions[3 * i + 1], positions[3 * i + 2]);
    };
    v += p(0).dot(p(1).cross(p(2)));
  }
  return v / 6.0;
}

GeneratedMesh generate_plane(int n, double size) {
  require(n >= 1 && n <= 4096, "plane: n must be in 1..4096");
  require(size > 0 && std::isfinite(size), "plane: size must be > 0");
  GeneratedMesh m;
  m.name = "plane";
  const int nv = n + 1;
  for (int j = 0; j < nv; ++j)
    for (int i = 0; i < nv; ++i)
      push(m.positions, {size * (static_cast<double>(i) / n - 0.5),
                         size * (static_cast<double>(j) / n - 0.5), 0.0});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto a = static_cast<std::uint32_t>(j * nv + i);
      const std::uint32_t b = a + 1, c = a + 1 + nv, d = a + nv;
      m.triangles.insert(m.triangles.end(), {a, b, c, a, c, d});
    }
  m.mean_curvature.assign(m.n_vertices(), 0.0);
  m.gaussian_curvature.assign(m.n_vertices(), 0.0);
  m.closed = false;
  m.euler_characteristic = 1;
  m.surface_distance = [](const Eigen::Vector3d& p) { return std::abs(p.z()); };
  m.faces = {detail::plane_face(0, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero())};
  m.face_truth.assign(m.n_faces(), 0);
  detail::finish_common(m);
  return m;
}

GeneratedMesh generate_sphere(double radius, int subdivisions) {
  require(radius > 0 && std::isfinite(radius), "sphere: radius must be > 0");
  require(subdivisions >= 0 && subdivisions <= 8, "sphere: subdivisions must be in 0..8");
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Eigen::Vector3d> v = {{-1, t, 0}, {1, t, 0},  {-1, -t, 0}, {1, -t, 0},
                                    {0, -1, t}, {0, 1, t},  {0, -1, -t}, {0, 1, -t},
                                    {t, 0, -1}, {t, 0, 1},  {-t, 0, -1}, {-t, 0, 1}};
  for (auto& p : v) p.normalize();
  std::vector<std::uint32_t> f = {0, 11, 5, 0, 5,  1,  0, 1, 7, 0, 7,  10, 0, 10, 11,
                                  1, 5,  9, 5, 11, 4,  11, 10, 2, 10, 7, 6,  7, 1,  8,
                                  3, 9,  4, 3, 4,  2,  3, 2, 6, 3, 6,  8,  3, 8,  9,
                                  4, 9,  5, 2, 4,  11, 6, 2, 10, 8, 6, 7,  9, 8,  1};
  for (int s = 0; s < subdivisions; ++s) {
    std::unordered_map<std::uint64_t, std::uint32_t> mid;
    auto midpoint = [&](std::uint32_t a, std::uint32_t b) {
      const auto key = edge_key(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]).normalized());
      const auto id = static_cast<std::uint32_t>(v.size() - 1);
      mid.emplace(key, id);
      return id;
    };
    std::vector<std::uint32_t> g;
    g.reserve(4 * f.size());
    for (std::size_t k = 0; k < f.size(); k += 3) {
      const std::uint32_t a = f[k], b = f[k + 1], c = f[k + 2];
      const std::uint32_t ab = midpoint(a, b), bc = midpoint(b, c), ca = midpoint(c, a);
      g.insert(g.end(), {a, ab, ca, b, bc, ab, c, ca, bc, ab, bc, ca});
    }
    f.swap(g);
  }
  GeneratedMesh m;
  m.name = "sphere";
  for (const auto& p : v) push(m.positions, radius * p);
  m.triangles = std::move(f);
  m.mean_curvature.assign(v.size(), 1.0 / radius);
  m.gaussian_curvature.assign(v.size(), 1.0 / (radius * radius));
  m.closed = true;
  m.euler_characteristic = 2;
  m.exact_volume = 4.0 / 3.0 * kPi * radius * radius * radius;
  m.surface_distance = [radius](const Eigen::Vector3d& p) { return std::abs(p.norm() - radius); };
  m.faces = {detail::sphere_face(0, Eigen::Vector3d::Zero(), radius)};
  m.face_truth.assign(m.n_faces(), 0);
  detail::finish_common(m);
  return m;
}

GeneratedMesh generate_cylinder(double radius, double height, int n_around, int n_along) {
  require(radius > 0 && height > 0 && std::isfinite(radius) && std::isfinite(height),
          "cylinder: radius and height must be > 0");
  require(n_around >= 3 && n_around <= 100000 && n_along >= 1 && n_along <= 100000,
          "cylinder: need n_around >= 3 and n_along >= 1");
  GeneratedMesh m;
  m.name = "cylinder";
  for (int j = 0; j <= n_along; ++j)
    for (int i = 0; i < n_around; ++i) {
      const double a = 2.0 * kPi * i / n_around;
      push(m.positions, {radius * std::cos(a), radius * std::sin(a),
                         height * (static_cast<double>(j) / n_along - 0.5)});
    }
  for (int j = 0; j < n_along; ++j)
    for (int i = 0; i < n_around; ++i) {
      auto id = [&](int ii, int jj) {
        return static_cast<std::uint32_t>(jj * n_around + (ii % n_around));
      };
      const auto a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      m.triangles.insert(m.triangles.end(), {a, b, c, a, c, d});
    }
  m.mean_curvature.assign(m.n_vertices(), 0.5 / radius);
  m.gaussian_curvature.assign(m.n_vertices(), 0.0);
  m.closed = false;
  m.euler_characteristic = 0;
  m.surface_distance = [radius](const Eigen::Vector3d& p) {
    return std::abs(std::hypot(p.x(), p.y()) - radius);
  };
  m.faces = {detail::cylinder_face(0, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero(), radius)};
  m.face_truth.assign(m.n_faces(), 0);
  detail::finish_common(m);
  return m;
}

GeneratedMesh generate_torus(const TorusParams& params) {
  const double R = params.major, r = params.minor;
  require(r > 0 && R > r && std::isfinite(R), "torus: need major > minor > 0");
  require(params.nu >= 3 && params.nv >= 3 && params.nu <= 100000 && params.nv <= 100000,
          "torus: nu and nv must be >= 3");
  const int nu = params.nu, nv = params.nv;
  GeneratedMesh m;
  m.name = "torus";
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = 2.0 * kPi * i / nu, v = 2.0 * kPi * j / nv;
      const double w = R + r * std::cos(v);
      push(m.positions, {w * std::cos(u), w * std::sin(u), r * std::sin(v)});
      m.gaussian_curvature.push_back(std::cos(v) / (r * w));
      m.mean_curvature.push_back((R + 2.0 * r * std::cos(v)) / (2.0 * r * w));
    }
  auto id = [&](int i, int j) { return static_cast<std::uint32_t>((i % nu) * nv + (j % nv)); };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      // ∂u × ∂v points outward, so (i,j), (i+1,j), (i+1,j+1) is counter-clockwise from outside.
      const auto a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      m.triangles.insert(m.triangles.end(), {a, b, c, a, c, d});
    }
  m.closed = true;
  m.euler_characteristic = 0;
  m.exact_volume = 2.0 * kPi * kPi * R * r * r;
  m.surface_distance = [R, r](const Eigen::Vector3d& p) {
    return std::abs(std::hypot(std::hypot(p.x(), p.y()) - R, p.z()) - r);
  };
  m.faces = {detail::torus_face(0, Eigen::Vector3d::UnitZ(), Eigen::Vector3d::Zero(), R, r)};
  m.face_truth.assign(m.n_faces(), 0);
  detail::finish_common(m);
  return m;
}

GeneratedMesh generate_cube(double size, int n_per_edge) {
  require(size > 0 && std::isfinite(size), "cube: size must be > 0");
  require(n_per_edge >= 1 && n_per_edge <= 4096, "cube: n_per_edge must be in 1..4096");
  const int n = n_per_edge;
  const double h = size / 2.0;
  detail::MeshBuilder builder;
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;  // e_b × e_c = e_a
    for (int s : {1, -1}) {
      std::vector<Eigen::Vector3d> pts;
      for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
          Eigen::Vector3d p;
          p[a] = s * h;
          p[b] = -h + size * i / n;
          p[c] = -h + size * j / n;
          pts.push_back(p);
        }
      builder.add_grid(pts, n + 1, n + 1, false, false, s < 0);
    }
  }
  GeneratedMesh m;
  m.name = "cube";
  builder.finish(1e-6 * size / n, m.positions, m.triangles);
  m.closed = true;
  m.euler_characteristic = 2;
  m.exact_volume = size * size * size;
  m.surface_distance = [h](const Eigen::Vector3d& p) {
    const Eigen::Vector3d q = p.cwiseAbs() - Eigen::Vector3d::Constant(h);
    const double outside = q.cwiseMax(0.0).norm();
    const double inside = std::min(q.maxCoeff(), 0.0);
    return std::abs(outside + inside);
  };
  // Face 2a + (s < 0) is the side at x_a = s·h: the axis of the centroid's largest |x_a|.
  for (int a = 0; a < 3; ++a)
    for (int s : {1, -1}) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      n[a] = s;
      m.faces.push_back(detail::plane_face(2 * a + (s < 0), n, h * n));
    }
  detail::label_faces(m, [](const Eigen::Vector3d& c) {
    int a = 0;
    c.cwiseAbs().maxCoeff(&a);
    return 2 * a + (c[a] < 0);
  });
  detail::finish_common(m);
  // The 12 edges: along axis a at the four sign combinations of the other two coordinates.
  int id = 0;
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    for (int sb : {-1, 1})
      for (int sc : {-1, 1}) {
        auto curve = [=](double t) {
          Eigen::Vector3d p;
          p[a] = -h + size * t;
          p[b] = sb * h;
          p[c] = sc * h;
          return p;
        };
        m.truth.push_back(detail::make_line(
            id++, LineCause::sharp, LineKind::convex, false,
            detail::sample_curve(curve, n, size, m.mean_edge_length, false)));
      }
  }
  return m;
}

void flip_orientation(GeneratedMesh& mesh) {
  for (std::size_t f = 0; f + 2 < mesh.triangles.size(); f += 3)
    std::swap(mesh.triangles[f + 1], mesh.triangles[f + 2]);
  for (double& h : mesh.mean_curvature) h = -h;
  for (TruthFace& f : mesh.faces)
    if (f.surface.type == PrimitiveType::plane) f.surface.axis = -f.surface.axis;
  for (auto& line : mesh.truth) {
    if (line.kind == LineKind::convex)
      line.kind = LineKind::concave;
    else if (line.kind == LineKind::concave)
      line.kind = LineKind::convex;
  }
  mesh.exact_volume = -mesh.exact_volume;
}

namespace {

// Moves vertex v by len along the unit vector of height z ∈ [−1, 1] and azimuth phi (uniform z
// and phi give a direction uniform on the sphere, by Archimedes).
void displace(GeneratedMesh& mesh, std::size_t v, double z, double phi, double len) {
  const double s = std::sqrt(std::max(0.0, 1.0 - z * z));
  mesh.positions[3 * v] += len * s * std::cos(phi);
  mesh.positions[3 * v + 1] += len * s * std::sin(phi);
  mesh.positions[3 * v + 2] += len * z;
}

}  // namespace

void add_noise(GeneratedMesh& mesh, double fraction, std::uint64_t seed) {
  require(fraction >= 0 && std::isfinite(fraction), "noise: fraction must be >= 0");
  if (fraction == 0.0) return;
  std::mt19937_64 rng(seed);
  const double max_len = fraction * mesh.mean_edge_length;
  for (std::size_t v = 0; v < mesh.n_vertices(); ++v) {
    // Uniform on the sphere by Archimedes: z uniform in [−1, 1], azimuth uniform.
    const double z = 2.0 * detail::unit_double(rng) - 1.0;
    const double phi = 2.0 * kPi * detail::unit_double(rng);
    const double len = max_len * detail::unit_double(rng);
    displace(mesh, v, z, phi, len);
  }
}

void add_outliers(GeneratedMesh& mesh, double share, double distance, std::uint64_t seed) {
  require(share >= 0 && share <= 1, "outliers: share must be in [0, 1]");
  require(distance >= 0 && std::isfinite(distance), "outliers: distance must be >= 0");
  const std::size_t nv = mesh.n_vertices();
  const std::size_t count = std::size_t(std::llround(share * double(nv)));
  if (count == 0 || distance == 0.0) return;
  std::mt19937_64 rng(seed);
  // A partial Fisher–Yates shuffle picks distinct vertices with our own index draw (the
  // standard distributions differ between libraries).
  std::vector<std::uint32_t> order(nv);
  for (std::size_t v = 0; v < nv; ++v) order[v] = std::uint32_t(v);
  const double len = distance * mesh.mean_edge_length;
  for (std::size_t i = 0; i < count; ++i) {
    const std::size_t j = i + std::min(nv - i - 1, std::size_t(detail::unit_double(rng) * double(nv - i)));
    std::swap(order[i], order[j]);
    const std::size_t v = order[i];
    const double z = 2.0 * detail::unit_double(rng) - 1.0;
    const double phi = 2.0 * kPi * detail::unit_double(rng);
    displace(mesh, v, z, phi, len);
  }
}

const char* to_string(Tessellation t) {
  return t == Tessellation::aligned ? "aligned" : "irregular";
}

Tessellation tessellation_from_string(const std::string& s) {
  if (s == "aligned") return Tessellation::aligned;
  if (s == "irregular") return Tessellation::irregular;
  throw InvalidInput("unknown tessellation '" + s + "' (expected aligned or irregular)");
}

TruthFile truth_file(const GeneratedMesh& mesh, const std::string& source) {
  TruthFile t;
  t.source = source;
  t.mean_edge_length = mesh.mean_edge_length;
  t.curves = mesh.truth;
  t.mean_curvature = mesh.mean_curvature;
  t.gaussian_curvature = mesh.gaussian_curvature;
  t.faces = mesh.faces;
  t.face_region = mesh.face_truth;
  return t;
}

}  // namespace fl
