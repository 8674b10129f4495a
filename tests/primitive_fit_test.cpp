// Primitive fitting on exact point sets with exact normals, clean and with noise: the
// recovered parameters must match the construction, and the model choice must name the type.
#include "featurelines/primitive_fit.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>

#include "featurelines/errors.h"

namespace {

using Eigen::Vector3d;
using fl::PointSet;
using fl::PrimitiveType;
constexpr double kPi = std::numbers::pi;

// A rotated, shifted frame so that no fit can profit from axis-aligned data.
struct Frame {
  Eigen::Matrix3d R = (Eigen::AngleAxisd(0.6, Vector3d(1, 2, 3).normalized()) *
                       Eigen::AngleAxisd(-0.9, Vector3d::UnitY()))
                          .toRotationMatrix();
  Vector3d t = Vector3d(0.3, -1.2, 2.5);
  Vector3d p(const Vector3d& x) const { return R * x + t; }
  Vector3d n(const Vector3d& x) const { return R * x; }
};

// Samples (u, v) on a grid, maps them through the surface and its normal; adds noise of
// amplitude `noise` along random directions (deterministic).
template <typename Surface>
PointSet sample(const Surface& s, int nu, int nv, double noise, const Frame& fr = {}) {
  PointSet out;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u01(-1.0, 1.0);
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      const double u = (i + 0.5) / nu, v = (j + 0.5) / nv;
      Vector3d x, n;
      s(u, v, x, n);
      const Vector3d d(u01(rng), u01(rng), u01(rng));
      out.points.push_back(fr.p(x + noise * d));
      out.normals.push_back(fr.n(n));
      out.weights.push_back(1.0);
    }
  return out;
}

double angle_deg(const Vector3d& a, const Vector3d& b) {
  return std::acos(std::min(1.0, std::abs(a.normalized().dot(b.normalized())))) * 180.0 / kPi;
}

// Distance from point x to the line (p, a).
double line_distance(const Vector3d& x, const Vector3d& p, const Vector3d& a) {
  return (x - p).cross(a.normalized()).norm();
}

const Frame kFrame;
const double kUnit = 0.05;  // the "mean edge length" the tolerances refer to

auto plane_patch = [](double u, double v, Vector3d& x, Vector3d& n) {
  x = Vector3d(2 * u - 1, 1.5 * v, 0.0);
  n = Vector3d::UnitZ();
};
// Quarter of a cylinder r = 0.3 (a fillet), axis z, length 2.
auto cylinder_patch = [](double u, double v, Vector3d& x, Vector3d& n) {
  const double a = 0.5 * kPi * u;
  n = Vector3d(std::cos(a), std::sin(a), 0);
  x = 0.3 * n + Vector3d(0, 0, 2 * v);
};
// Cone of half angle 30°, apex at the origin, axis +z, heights 0.5..1.5, half way around.
auto cone_patch = [](double u, double v, Vector3d& x, Vector3d& n) {
  const double a = kPi * u, h = 0.5 + v, t = 30.0 * kPi / 180.0;
  const Vector3d radial(std::cos(a), std::sin(a), 0);
  x = h * Vector3d::UnitZ() + h * std::tan(t) * radial;
  n = (std::cos(t) * radial - std::sin(t) * Vector3d::UnitZ()).normalized();
};
// Sphere octant r = 0.4 (a rounded corner).
auto sphere_patch = [](double u, double v, Vector3d& x, Vector3d& n) {
  const double a = 0.5 * kPi * u, b = 0.5 * kPi * (0.05 + 0.9 * v);
  n = Vector3d(std::cos(a) * std::sin(b), std::sin(a) * std::sin(b), std::cos(b));
  x = 0.4 * n;
};
// Torus R = 2.15, r = 0.25, the concave quarter of the tube (the revolved part's fillet),
// all the way round the axis.
auto torus_patch = [](double u, double v, Vector3d& x, Vector3d& n) {
  const double a = 2 * kPi * u, b = kPi + 0.5 * kPi * v;
  const Vector3d radial(std::cos(a), std::sin(a), 0);
  n = std::cos(b) * radial + std::sin(b) * Vector3d::UnitZ();
  x = 2.15 * radial + 0.25 * n;
};

TEST(PrimitiveFit, ExactPlane) {
  const PointSet s = sample(plane_patch, 30, 20, 0.0, kFrame);
  const fl::PrimitiveFit f = fl::fit_primitive(s, kUnit);
  ASSERT_EQ(f.primitive.type, PrimitiveType::plane);
  EXPECT_LT(angle_deg(f.primitive.axis, kFrame.n(Vector3d::UnitZ())), 1e-6);
  EXPECT_NEAR(fl::primitive_distance(f.primitive, kFrame.t), 0.0, 1e-9);
  EXPECT_LT(f.rms, 1e-9);
}

TEST(PrimitiveFit, ExactCylinder) {
  const PointSet s = sample(cylinder_patch, 24, 40, 0.0, kFrame);
  const fl::PrimitiveFit f = fl::fit_primitive(s, kUnit);
  ASSERT_EQ(f.primitive.type, PrimitiveType::cylinder) << "rms per type " << f.rms_per_type[0];
  EXPECT_NEAR(f.primitive.radius, 0.3, 1e-6);
  EXPECT_LT(angle_deg(f.primitive.axis, kFrame.n(Vector3d::UnitZ())), 1e-4);
  EXPECT_LT(line_distance(kFrame.t, f.primitive.point, f.primitive.axis), 1e-6);
}

// A short cylinder rim (r = 2.6, 0.2 high, the revolved part's flange) is fitted within the
// slack by a sphere through its mid-height as well (RMS ≈ 6e-4 against a slack of 1e-3 at
// unit 0.2): sphere and cylinder are not nested, so the better fit wins, not the type with
// fewer parameters.
TEST(PrimitiveFit, ShortCylinderRimIsNotASphere) {
  auto rim = [](double u, double v, Vector3d& x, Vector3d& n) {
    const double a = 2 * kPi * u;
    n = Vector3d(std::cos(a), std::sin(a), 0);
    x = 2.6 * n + Vector3d(0, 0, 0.2 * v);
  };
  const PointSet s = sample(rim, 120, 4, 0.0, kFrame);
  const double unit = 0.2;
  const fl::PrimitiveFit f = fl::fit_primitive(s, unit);
  const double sphere = f.rms_per_type[static_cast<int>(PrimitiveType::sphere)];
  EXPECT_LT(sphere, 0.005 * unit) << "the sphere is within the slack: the case this test is about";
  ASSERT_EQ(f.primitive.type, PrimitiveType::cylinder) << "sphere rms " << sphere;
  EXPECT_NEAR(f.primitive.radius, 2.6, 1e-6);
}

// Gently curved patches: a band of a cylinder and a cap of a sphere of radius 40, 1 wide, with
// noise 1e-3. The least-squares fit can be no worse than the true surface; getting there means
// walking the valley where centre and radius run off together (40 patch widths), which with
// centre and radius as parameters took more steps than the iteration cap (radius 29.8 and
// 34.9, RMS 12 % and 6 % above the true surface's).
TEST(PrimitiveFit, GentlyCurvedPatchesReachTheLeastSquaresFit) {
  const double R = 40.0;
  auto band = [R](double u, double v, Vector3d& x, Vector3d& n) {
    const double a = (u - 0.5) / R;
    n = Vector3d(std::cos(a), std::sin(a), 0);
    x = R * n + Vector3d(0, 0, v);
  };
  auto cap = [R](double u, double v, Vector3d& x, Vector3d& n) {
    n = Vector3d(u - 0.5, v - 0.5, R).normalized();
    x = R * n;
  };
  auto true_rms = [](const PointSet& s, const fl::Primitive& p) {
    double sum = 0;
    for (const auto& x : s.points) sum += std::pow(fl::primitive_distance(p, x), 2);
    return std::sqrt(sum / static_cast<double>(s.points.size()));
  };
  fl::Primitive truth;
  truth.type = PrimitiveType::cylinder;
  truth.point = kFrame.t;
  truth.axis = kFrame.n(Vector3d::UnitZ());
  truth.radius = R;
  const PointSet sb = sample(band, 30, 30, 1e-3, kFrame);
  double rms = 0;
  const fl::Primitive c = fl::fit_primitive_type(sb, PrimitiveType::cylinder, kUnit, rms);
  EXPECT_LE(rms, true_rms(sb, truth) * (1 + 1e-3));
  EXPECT_NEAR(c.radius, R, 0.05 * R);
  EXPECT_LT(angle_deg(c.axis, truth.axis), 1.0);
  truth.type = PrimitiveType::sphere;
  const PointSet sc = sample(cap, 30, 30, 1e-3, kFrame);
  const fl::Primitive s = fl::fit_primitive_type(sc, PrimitiveType::sphere, kUnit, rms);
  EXPECT_LE(rms, true_rms(sc, truth) * (1 + 1e-3));
  EXPECT_NEAR(s.radius, R, 0.05 * R);
}

TEST(PrimitiveFit, ExactCone) {
  const PointSet s = sample(cone_patch, 40, 20, 0.0, kFrame);
  const fl::PrimitiveFit f = fl::fit_primitive(s, kUnit);
  ASSERT_EQ(f.primitive.type, PrimitiveType::cone);
  EXPECT_NEAR(f.primitive.half_angle_deg, 30.0, 1e-4);
  EXPECT_LT((f.primitive.point - kFrame.t).norm(), 1e-5);
  EXPECT_GT(f.primitive.axis.dot(kFrame.n(Vector3d::UnitZ())), 0.999999);
}

TEST(PrimitiveFit, ExactSphere) {
  const PointSet s = sample(sphere_patch, 20, 20, 0.0, kFrame);
  const fl::PrimitiveFit f = fl::fit_primitive(s, kUnit);
  ASSERT_EQ(f.primitive.type, PrimitiveType::sphere);
  EXPECT_NEAR(f.primitive.radius, 0.4, 1e-9);
  EXPECT_LT((f.primitive.point - kFrame.t).norm(), 1e-9);
}

TEST(PrimitiveFit, ExactTorus) {
  const PointSet s = sample(torus_patch, 120, 12, 0.0, kFrame);
  const fl::PrimitiveFit f = fl::fit_primitive(s, kUnit);
  ASSERT_EQ(f.primitive.type, PrimitiveType::torus);
  EXPECT_NEAR(f.primitive.radius, 2.15, 1e-5);
  EXPECT_NEAR(f.primitive.minor_radius, 0.25, 1e-5);
  EXPECT_LT((f.primitive.point - kFrame.t).norm(), 1e-5);
  EXPECT_LT(angle_deg(f.primitive.axis, kFrame.n(Vector3d::UnitZ())), 1e-3);
}

// Noise of 0.1 ē in every coordinate (the noisy target): radii within 2 %.
TEST(PrimitiveFit, NoisyShapesKeepTypeAndRadius) {
  const double noise = 0.1 * kUnit;
  {
    const fl::PrimitiveFit f = fl::fit_primitive(sample(plane_patch, 30, 20, noise, kFrame), kUnit);
    EXPECT_EQ(f.primitive.type, PrimitiveType::plane);
    EXPECT_LT(angle_deg(f.primitive.axis, kFrame.n(Vector3d::UnitZ())), 0.2);
  }
  {
    const fl::PrimitiveFit f = fl::fit_primitive(sample(cylinder_patch, 24, 40, noise, kFrame), kUnit);
    ASSERT_EQ(f.primitive.type, PrimitiveType::cylinder);
    EXPECT_NEAR(f.primitive.radius, 0.3, 0.02 * 0.3);
  }
  {
    const fl::PrimitiveFit f = fl::fit_primitive(sample(cone_patch, 40, 20, noise, kFrame), kUnit);
    ASSERT_EQ(f.primitive.type, PrimitiveType::cone);
    EXPECT_NEAR(f.primitive.half_angle_deg, 30.0, 0.5);
  }
  {
    const fl::PrimitiveFit f = fl::fit_primitive(sample(sphere_patch, 20, 20, noise, kFrame), kUnit);
    ASSERT_EQ(f.primitive.type, PrimitiveType::sphere);
    EXPECT_NEAR(f.primitive.radius, 0.4, 0.02 * 0.4);
  }
  {
    const fl::PrimitiveFit f = fl::fit_primitive(sample(torus_patch, 120, 12, noise, kFrame), kUnit);
    ASSERT_EQ(f.primitive.type, PrimitiveType::torus);
    EXPECT_NEAR(f.primitive.minor_radius, 0.25, 0.02 * 0.25);
    EXPECT_NEAR(f.primitive.radius, 2.15, 0.01 * 2.15);
  }
}

// The type is chosen on a subsample (choice_points) and only the winner is refitted on every
// point: its parameters and RMS must be those of fitting that type on every point directly
// (the same optimum, reached from the subsample's parameters), and the choice the same as
// choosing on every point.
TEST(PrimitiveFit, ChoiceOnSubsampleRefitsTheWinnerOnAllPoints) {
  const PointSet s = sample(torus_patch, 120, 12, 0.1 * kUnit, kFrame);  // 1440 points
  fl::FitParams sub, all;
  sub.choice_points = 300;
  all.choice_points = all.max_points;
  const fl::PrimitiveFit f = fl::fit_primitive(s, kUnit, sub);
  const fl::PrimitiveFit g = fl::fit_primitive(s, kUnit, all);
  double rms = 0;
  const fl::Primitive direct = fl::fit_primitive_type(s, PrimitiveType::torus, kUnit, rms, all);
  ASSERT_EQ(f.primitive.type, PrimitiveType::torus);
  EXPECT_EQ(g.primitive.type, PrimitiveType::torus);
  EXPECT_EQ(f.rms, f.rms_per_type[static_cast<int>(PrimitiveType::torus)]);
  EXPECT_NEAR(f.rms, rms, 1e-3 * rms);
  EXPECT_NEAR(f.primitive.minor_radius, direct.minor_radius, 1e-4 * 0.25);
  EXPECT_NEAR(f.primitive.radius, direct.radius, 1e-4 * 2.15);
  EXPECT_LT((f.primitive.point - direct.point).norm(), 1e-4);
  EXPECT_LT(angle_deg(f.primitive.axis, direct.axis), 1e-3);
}

// The staged one-type fit (the merge's test): on the choice subsample first, then refined on
// all points from there. The torus of 1440 points: the subsample's RMS is the choice's entry
// for the torus, the refined fit is fit_primitive's chosen torus (the same refit, bit for bit);
// a plane is out at the subsample (RMS far above a bound of one unit) and not refined.
TEST(PrimitiveFit, StagedTypeFitIsTheChoicesRefit) {
  const PointSet s = sample(torus_patch, 120, 12, 0.1 * kUnit, kFrame);  // 1440 points
  fl::FitParams params;
  params.choice_points = 300;
  const fl::PrimitiveFit f = fl::fit_primitive(s, kUnit, params);
  ASSERT_EQ(f.primitive.type, PrimitiveType::torus);
  double rms_sub = 0, rms = 0;
  const fl::Primitive t = fl::fit_primitive_type_staged(s, PrimitiveType::torus, kUnit, 1.0, rms_sub, rms, params);
  EXPECT_EQ(rms, f.rms);
  EXPECT_EQ(t.minor_radius, f.primitive.minor_radius);
  EXPECT_NEAR(t.minor_radius, 0.25, 5e-3 * 0.25);  // noise ±0.005 per coordinate: 2 % of r
  EXPECT_NEAR(t.radius, 2.15, 1e-3 * 2.15);
  EXPECT_LT(rms, 0.1 * kUnit);  // at the noise (uniform ±0.1 ē per coordinate)
  EXPECT_GT(rms_sub, 0.0);
  double plane_sub = 0, plane = 0;
  fl::fit_primitive_type_staged(s, PrimitiveType::plane, kUnit, kUnit, plane_sub, plane, params);
  EXPECT_GT(plane_sub, kUnit);  // a quarter tube of r = 0.25 = 5 units is no plane
  EXPECT_EQ(plane, std::numeric_limits<double>::infinity());
}

// parallel_types fits the types after the plane at once and drops what the one-by-one order
// would have spared: every field must be the same bits, on clean shapes (where the order stops
// after one to four types: the dropped fits must not leak into rms_per_type / per_type) and on
// noisy ones (all five fitted), with a TBB pool of two threads.
TEST(PrimitiveFit, ParallelTypesGiveTheSameFit) {
  tbb::global_control two(tbb::global_control::max_allowed_parallelism, 2);
  auto same = [](const fl::Primitive& a, const fl::Primitive& b) {
    return a.type == b.type && a.point == b.point && a.axis == b.axis && a.radius == b.radius &&
           a.minor_radius == b.minor_radius && a.half_angle_deg == b.half_angle_deg;
  };
  auto bits_equal = [](double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; };
  const std::vector<PointSet> sets = {
      sample(plane_patch, 30, 20, 0.0, kFrame),       sample(cylinder_patch, 24, 40, 0.0, kFrame),
      sample(cone_patch, 40, 20, 0.0, kFrame),        sample(sphere_patch, 20, 20, 0.0, kFrame),
      sample(torus_patch, 120, 12, 0.0, kFrame),      sample(cylinder_patch, 24, 40, 0.3 * kUnit, kFrame),
      sample(torus_patch, 120, 12, 0.3 * kUnit, kFrame)};
  int fitted_all = 0;
  for (const PointSet& s : sets) {
    const fl::PrimitiveFit a = fl::fit_primitive(s, kUnit, {}, false);
    const fl::PrimitiveFit b = fl::fit_primitive(s, kUnit, {}, true);
    EXPECT_TRUE(same(a.primitive, b.primitive));
    EXPECT_EQ(a.rms, b.rms);
    int n_fitted = 0;
    for (int t = 0; t < 5; ++t) {
      EXPECT_TRUE(bits_equal(a.rms_per_type[t], b.rms_per_type[t])) << "type " << t;
      EXPECT_TRUE(same(a.per_type[t], b.per_type[t])) << "type " << t;
      n_fitted += !std::isnan(a.rms_per_type[t]);
    }
    fitted_all += n_fitted == 5;
  }
  EXPECT_EQ(std::isnan(fl::fit_primitive(sets[0], kUnit).rms_per_type[4]), true);  // the order stops early
  EXPECT_GE(fitted_all, 1);  // and somewhere it fits all five
}

// A tenth of the points from another surface (a neighbouring plane left in the region): the
// Huber reweighting keeps the cylinder radius within 2 %.
TEST(PrimitiveFit, OutliersDoNotBendTheCylinder) {
  PointSet s = sample(cylinder_patch, 24, 40, 0.0, kFrame);
  const PointSet wall = sample([](double u, double v, Vector3d& x, Vector3d& n) {
    x = Vector3d(0.3 + 0.2 * u, 0.0, 2 * v);  // the tangent plane y = 0 beyond the fillet
    n = Vector3d(0, -1, 0);
  }, 4, 24, 0.0, kFrame);
  s.points.insert(s.points.end(), wall.points.begin(), wall.points.end());
  s.normals.insert(s.normals.end(), wall.normals.begin(), wall.normals.end());
  s.weights.insert(s.weights.end(), wall.weights.begin(), wall.weights.end());
  double rms = 0;
  const fl::Primitive c = fl::fit_primitive_type(s, PrimitiveType::cylinder, kUnit, rms);
  EXPECT_NEAR(c.radius, 0.3, 0.02 * 0.3);
}

// Model units do not matter: the same cylinder at 1e-3 and 1e3 gives the same relative radius.
TEST(PrimitiveFit, ScaleInvariant) {
  for (double scale : {1e-3, 1e3}) {
    PointSet s = sample(cylinder_patch, 24, 40, 0.0, kFrame);
    for (auto& p : s.points) p *= scale;
    const fl::PrimitiveFit f = fl::fit_primitive(s, kUnit * scale);
    ASSERT_EQ(f.primitive.type, PrimitiveType::cylinder) << scale;
    EXPECT_NEAR(f.primitive.radius / scale, 0.3, 1e-6) << scale;
  }
}

TEST(PrimitiveFit, RejectsEmptyInput) {
  EXPECT_THROW(fl::fit_primitive(PointSet{}, kUnit), fl::InvalidInput);
  const PointSet s = sample(plane_patch, 4, 4, 0.0);
  EXPECT_THROW(fl::fit_primitive(s, 0.0), fl::InvalidInput);
}

TEST(PrimitiveFit, TypeNamesRoundTrip) {
  for (int t = 0; t <= 5; ++t) {
    const auto type = static_cast<PrimitiveType>(t);
    EXPECT_EQ(fl::primitive_type_from_string(fl::to_string(type)), type);
  }
  EXPECT_THROW(fl::primitive_type_from_string("blob"), fl::InvalidInput);
}

}  // namespace
