#include "featurelines/saliency.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "featurelines/errors.h"
#include "featurelines/evaluate.h"
#include "featurelines/generate.h"
#include "featurelines/pipeline.h"
#include "test_util.h"

namespace fl {
namespace {

std::vector<Saliency> classify(const TriMesh& m, double phi) {
  const NormalTensorResult t = normal_tensors(m, face_geometry(m).normals);
  return classify_saliency(decompose_tensors(t.tensors, t.orientation), {phi});
}

TEST(Saliency, EpsilonInvertsEquation3) {
  for (double phi : {3.0, 10.0, 45.0, 90.0, 150.0}) {
    const double eps = saliency_epsilon(phi);
    EXPECT_NEAR(2.0 * std::atan(1.0 / std::sqrt(eps + 1.0)) * 180.0 / std::numbers::pi, phi, 1e-9);
  }
  // The paper: "ε ≈ 100 is correspondent to having set a crease angle to 10 degrees".
  EXPECT_NEAR(saliency_epsilon(10.0), 129.6, 0.1);
  EXPECT_NEAR(saliency_epsilon(45.0), 4.8284, 1e-4);
  EXPECT_THROW(saliency_epsilon(0.0), InvalidInput);
  EXPECT_THROW(saliency_epsilon(180.0), InvalidInput);
}

TEST(Saliency, CubeFacesEdgesCorners) {
  const int n = 5;
  const TriMesh m = test::mesh_of(generate_cube(1.0, n));
  const auto s = classify(m, 45.0);
  int counts[3] = {0, 0, 0};
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    const Eigen::Vector3d p = m.position(v);
    const int on = (std::abs(std::abs(p.x()) - 0.5) < 1e-9) + (std::abs(std::abs(p.y()) - 0.5) < 1e-9) +
                   (std::abs(std::abs(p.z()) - 0.5) < 1e-9);
    const Saliency expected = on == 3 ? Saliency::corner : on == 2 ? Saliency::crease : Saliency::surface;
    EXPECT_EQ(s[v], expected) << "vertex " << v;
    ++counts[int(s[v])];
  }
  EXPECT_EQ(counts[2], 8);
  EXPECT_EQ(counts[1], 12 * (n - 1));
  EXPECT_EQ(counts[0], 6 * (n - 1) * (n - 1));
}

// A plane folded along x = 0 by a turning angle θ (the angle between the two face normals).
TriMesh folded_plane(double theta_deg) {
  GeneratedMesh g = generate_plane(10, 2.0);
  const double t = std::tan(theta_deg * std::numbers::pi / 180.0);
  for (std::size_t v = 0; v < g.n_vertices(); ++v)
    if (g.positions[3 * v] > 0) g.positions[3 * v + 2] = g.positions[3 * v] * t;
  return test::mesh_of(g);
}

TEST(Saliency, FoldIsACreaseOnlyAboveTheCreaseAngle) {
  for (double theta : {15.0, 30.0, 60.0, 70.0}) {
    const TriMesh m = folded_plane(theta);
    const auto s = classify(m, 45.0);
    for (std::size_t v = 0; v < m.n_vertices(); ++v) {
      const Eigen::Vector3d p = m.position(v);
      if (m.is_boundary[v]) continue;
      const bool on_fold = std::abs(p.x()) < 1e-9;
      const Saliency expected = on_fold && theta > 45.0 ? Saliency::crease : Saliency::surface;
      EXPECT_EQ(s[v], expected) << "theta " << theta << " vertex " << v;
    }
  }
  // The same 30° fold is a crease for a crease angle of 20°.
  const TriMesh m = folded_plane(30.0);
  const auto s = classify(m, 20.0);
  for (std::size_t v = 0; v < m.n_vertices(); ++v)
    if (!m.is_boundary[v] && std::abs(m.position(v).x()) < 1e-9) {
      EXPECT_EQ(s[v], Saliency::crease);
    }
}

}  // namespace
}  // namespace fl

namespace fl {
namespace {

// Distance from p to the nearest edge of the cube [-1, 1]³ (the generated part "cube").
double distance_to_cube_edge(const Eigen::Vector3d& p) {
  double best = 1e300;
  for (int axis = 0; axis < 3; ++axis) {
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    for (double sa : {-1.0, 1.0})
      for (double sb : {-1.0, 1.0}) best = std::min(best, std::hypot(p[a] - sa, p[b] - sb));
  }
  return best;
}

TEST(Saliency, DenoisedNormalsRemoveTheCreasesOfStrongNoise) {
  // Noise of 0.3 ē spreads a raw 1-ring's face normals by φ here and there: Eq. (2) on the raw
  // tensor marks crease vertices in the middle of the faces. The smoothed normals tell them
  // from the cube's edges.
  const GeneratedMesh g = test::noisy_part("cube", 0.3, 3);
  const TriMesh m = test::mesh_of(g);
  auto counts = [&](double fraction) {
    ExtractParams p = ExtractParams::noisy();
    p.crease_confirm_fraction = fraction;
    const ExtractResult r = extract(m, p);
    std::size_t on_edges = 0, edge_vertices = 0, off_edges = 0;
    for (std::size_t v = 0; v < m.n_vertices(); ++v) {
      const double d = distance_to_cube_edge(m.position(v)) / m.mean_edge_length;
      const bool sharp = r.saliency[v] != Saliency::surface;
      if (d < 0.5) ++edge_vertices, on_edges += sharp;
      if (d > 2.0) off_edges += sharp;
    }
    return std::array<double, 2>{double(on_edges) / double(edge_vertices), double(off_edges)};
  };
  const auto raw = counts(0.0), confirmed = counts(ExtractParams{}.crease_confirm_fraction);
  EXPECT_GT(raw[1], 50.0);                    // the failure this guards against
  EXPECT_LT(confirmed[1], 0.25 * raw[1]);     // most noise creases are gone
  EXPECT_GT(confirmed[0], 0.95 * raw[0]);     // the edges keep their creases
  EXPECT_GT(confirmed[0], 0.8);
}


TEST(Saliency, HysteresisFillsACreaseNearTheCreaseAngle) {
  // The revolved part's top rim turns by 45° = φ: with noise 0.1 ē the raw turning angle at
  // its vertices scatters around φ and Eq. (2) marks only some of them (sharp recall 0.84).
  // Hysteresis lets a vertex beside a crease join it at 3φ/4, unless the noise itself turns
  // that much (the percentile of weak_creases()).
  const GeneratedMesh g = test::noisy_part("revolved", 0.1, 1);
  const TriMesh m = test::mesh_of(g);
  std::vector<Eigen::Vector3d> rim;
  for (const FeatureLine& c : g.truth)
    if (c.cause == LineCause::sharp && std::abs(std::hypot(c.points[0].x(), c.points[0].y()) - 1.578) < 0.05)
      rim = c.points;
  ASSERT_FALSE(rim.empty());
  auto fraction_on_rim = [&](double hysteresis, std::size_t* off) {
    ExtractParams p = ExtractParams::noisy();
    p.crease_hysteresis_fraction = hysteresis;
    const ExtractResult r = extract(m, p);
    std::size_t on = 0, near = 0;
    *off = 0;
    for (std::size_t v = 0; v < m.n_vertices(); ++v) {
      double d = 1e300;
      for (const Eigen::Vector3d& q : rim) d = std::min(d, (m.position(v) - q).norm());
      d /= m.mean_edge_length;
      if (d < 0.5) ++near, on += r.saliency[v] != Saliency::surface;
      const bool sharp_elsewhere = d > 3.0 && r.saliency[v] != Saliency::surface;
      *off += sharp_elsewhere;
    }
    return double(on) / double(near);
  };
  std::size_t off_without = 0, off_with = 0;
  const double without = fraction_on_rim(0.0, &off_without);
  const double with = fraction_on_rim(ExtractParams{}.crease_hysteresis_fraction, &off_with);
  EXPECT_LT(without, 0.8);
  EXPECT_GT(with, 0.95);
  // Creases elsewhere (the part's 90° edges): the hysteresis widens them by a few vertices only.
  EXPECT_LT(double(off_with), 1.2 * double(off_without));
}

TEST(Saliency, WeakCreasesStayAboveTheNoise) {
  // At 0.3 ē of noise a tenth of the cube's face vertices turn by ≈ 40° in their raw fans: the
  // candidates' angle rises to that percentile, so almost none of them qualify.
  for (const double noise : {0.1, 0.3}) {
    const GeneratedMesh g = test::noisy_part("cube", noise, 3);
    const TriMesh m = test::mesh_of(g);
    const NormalTensorResult t = normal_tensors(m, face_geometry(m).normals);
    TensorFrames raw;
    raw.sigma = tensor_eigenvalues(t.tensors);
    const std::vector<Saliency> s = classify_saliency(raw, {45.0});
    const std::vector<std::uint8_t> weak = weak_creases(raw, s, 0.75 * 45.0);
    std::size_t n_weak = 0, n_surface = 0;
    for (std::size_t v = 0; v < m.n_vertices(); ++v) n_weak += weak[v], n_surface += s[v] == Saliency::surface;
    EXPECT_LE(double(n_weak), 0.1 * double(n_surface) + 1) << noise;  // never above the percentile
    if (noise < 0.2) {
      EXPECT_LT(double(n_weak), 0.05 * double(n_surface)) << noise;
    }
  }
}

// Two normal fields across x on a flat grid: a steady turn (a cylinder of radius 5 ē, the rounded
// box's fillets) and a 30° jump at x = 0 (a shallow crease).
std::vector<double> steady_turn_normals(const TriMesh& m) {
  std::vector<double> n(3 * m.n_vertices());
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    const double a = m.position(v).x() / (5.0 * m.mean_edge_length);
    n[3 * v] = std::sin(a), n[3 * v + 2] = std::cos(a);
  }
  return n;
}
std::vector<double> jump_normals(const TriMesh& m) {
  std::vector<double> n(3 * m.n_vertices());
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    const double x = m.position(v).x(), b = (x < -1e-9 ? -15.0 : (x > 1e-9 ? 15.0 : 0.0)) * std::numbers::pi / 180.0;
    n[3 * v] = std::sin(b), n[3 * v + 2] = std::cos(b);
  }
  return n;
}

TEST(Saliency, RingSpreadsTellASteadyTurnFromAJump) {
  // The steady turn and the jump: their 1-ring spreads are alike; only the growth with the
  // ring differs.
  const TriMesh m = test::mesh_of(generate_plane(20, 20.0));
  const double h = m.mean_edge_length, deg = std::numbers::pi / 180.0;
  const std::vector<double> turn = steady_turn_normals(m), jump = jump_normals(m);
  // The centre vertex (the grid is 21 × 21 and centred).
  std::uint32_t c = 0;
  for (std::size_t v = 0; v < m.n_vertices(); ++v)
    if (m.position(v).norm() < m.position(c).norm()) c = std::uint32_t(v);
  const std::array<double, 3> st = ring_spreads(m, turn, c), sj = ring_spreads(m, jump, c);
  // The grid's rings reach 1, 2, 3 cells along x: spreads 2, 4, 6 cells of 1/5 rad.
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(st[k], 2.0 * (k + 1) / (5.0 * h) / deg, 0.5) << k;
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(sj[k], 30.0, 1e-9) << k;
  EXPECT_TRUE(continuous_turn(st, 45.0));
  EXPECT_FALSE(continuous_turn(sj, 45.0));
  EXPECT_FALSE(continuous_turn(st, 20.0));  // a 1-ring turning by the angle given is a crease
  EXPECT_THROW(ring_spreads(m, std::vector<double>(3), c), InvalidInput);
}

TEST(Saliency, APieceOfCreasesOnASteadyTurnIsDemotedWhole) {
  // A column of "creases" at x = 0 on the flat grid: over the
  // steady turn every member grows like a turn and the piece goes; over the 30° jump none does
  // and it stays, as do the surface vertices around it.
  const TriMesh m = test::mesh_of(generate_plane(20, 20.0));
  const std::vector<double> turn = steady_turn_normals(m), jump = jump_normals(m);
  std::vector<Saliency> column(m.n_vertices(), Saliency::surface);
  std::size_t n_column = 0;
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    const Eigen::Vector3d p = m.position(v);
    // Away from the boundary, where the rings are whole.
    if (std::abs(p.x()) < 1e-9 && std::abs(p.y()) < 6.0) column[v] = Saliency::crease, ++n_column;
  }
  ASSERT_GE(n_column, 10u);
  std::vector<Saliency> s = column;
  EXPECT_EQ(demote_turning_pieces(m, turn, s, 45.0), n_column);
  EXPECT_EQ(std::count(s.begin(), s.end(), Saliency::crease), 0);
  s = column;
  EXPECT_EQ(demote_turning_pieces(m, jump, s, 45.0), 0u);
  EXPECT_EQ(s, column);
  EXPECT_THROW(demote_turning_pieces(m, std::vector<double>(3), s, 45.0), InvalidInput);
}

// The 20 × 20 grid folded by 90° along x = 0 (the side x > 0 turned into the plane x = 0,
// normal x), for the confirm tests below; `flat` is the grid before the fold.
TriMesh folded_grid(const TriMesh& flat) {
  TriMesh m = flat;
  for (std::size_t v = 0; v < m.n_vertices(); ++v)
    if (flat.position(v).x() > 0.0) m.positions[3 * v + 2] = -flat.position(v).x(), m.positions[3 * v] = 0.0;
  return m;
}

// A column of raw creases on the fold (|y| < 6), their number and the vertex nearest the origin.
std::vector<Saliency> fold_column(const TriMesh& flat, std::size_t* n_column, std::uint32_t* centre) {
  std::vector<Saliency> column(flat.n_vertices(), Saliency::surface);
  *n_column = 0, *centre = 0;
  for (std::size_t v = 0; v < flat.n_vertices(); ++v) {
    const Eigen::Vector3d p = flat.position(v);
    if (std::abs(p.x()) < 1e-9 && std::abs(p.y()) < 6.0) column[v] = Saliency::crease, ++*n_column;
    if (p.norm() < flat.position(*centre).norm()) *centre = std::uint32_t(v);
  }
  return column;
}

TEST(Saliency, ConfirmKeepsACreaseWhoseDenoisedJumpIsARingOff) {
  // The grid folded by 90° along x = 0 (the side x > 0 turned into the plane x = 0, normal x)
  // and a column of raw creases on the fold whose denoised normals switch between the columns
  // x = 1 and x = 2 (the smoothing put the jump a ring off, as beside the inflection part's
  // curved side): every closed 1-ring lies on one side, every 2-ring holds the jump.
  const TriMesh flat = test::mesh_of(generate_plane(20, 20.0));
  const TriMesh m = folded_grid(flat);
  std::vector<double> n(3 * m.n_vertices());
  for (std::size_t v = 0; v < m.n_vertices(); ++v) (flat.position(v).x() < 1.5 ? n[3 * v + 2] : n[3 * v]) = 1.0;
  std::size_t n_column = 0;
  std::uint32_t centre = 0;
  const std::vector<Saliency> column = fold_column(flat, &n_column, &centre);
  ASSERT_GE(n_column, 10u);
  std::vector<Saliency> s = column;
  EXPECT_EQ(confirm_creases(m, n, s, 15.0, 45.0), n_column);  // the 1-ring test alone: all go
  s = column;
  // All but the column's two ends, which continue no run (a crease neighbour on one side only).
  EXPECT_EQ(confirm_creases(m, n, s, 15.0, 45.0, 45.0), 2u);
  std::size_t kept = 0;
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    kept += s[v] == Saliency::crease;
    if (s[v] == Saliency::crease) {
      EXPECT_EQ(column[v], Saliency::crease);
    }
    if (column[v] == Saliency::crease && std::abs(m.position(v).y()) < 5.0) {
      EXPECT_EQ(s[v], Saliency::crease);
    }
  }
  EXPECT_EQ(kept, n_column - 2);
  // A jump of less than the angle given is not a crease's.
  std::vector<double> shallow(3 * m.n_vertices());
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    const double b = (flat.position(v).x() < 1.5 ? 0.0 : 40.0) * std::numbers::pi / 180.0;
    shallow[3 * v] = std::sin(b), shallow[3 * v + 2] = std::cos(b);
  }
  s = column;
  EXPECT_EQ(confirm_creases(m, shallow, s, 15.0, 45.0, 45.0), n_column);
  // A crease alone, not continuing a crease line, is the noise's even beside a real jump.
  std::vector<Saliency> lone(m.n_vertices(), Saliency::surface);
  lone[centre] = Saliency::crease;
  EXPECT_EQ(confirm_creases(m, n, lone, 15.0, 45.0, 45.0), 1u);
  // A slow steady turn spreads a 2-ring by far less than φ.
  std::vector<double> slow(3 * m.n_vertices());
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    const double a = flat.position(v).x() / (20.0 * m.mean_edge_length);
    slow[3 * v] = std::sin(a), slow[3 * v + 2] = std::cos(a);
  }
  s = column;
  EXPECT_EQ(confirm_creases(m, slow, s, 15.0, 45.0, 45.0), n_column);
  // A run of noise creases two rings beside the fold, on the flat side, whose 2-rings reach
  // the other side's normal (here on the fold itself; beside fandisk_noisy0.3's edges a ring
  // early, 0.6 ē before the edge): the same jump in its 2-ring, its 1-ring on one side, but it
  // lies 2 rings off the line where the two sides' planes meet, not on it.
  std::vector<double> on_fold(3 * m.n_vertices());
  for (std::size_t v = 0; v < m.n_vertices(); ++v) (flat.position(v).x() < -0.5 ? on_fold[3 * v + 2] : on_fold[3 * v]) = 1.0;
  std::vector<Saliency> beside(m.n_vertices(), Saliency::surface);
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    const Eigen::Vector3d p = flat.position(v);
    if (std::abs(p.x() + 2.0) < 1e-9 && std::abs(p.y()) < 6.0) beside[v] = Saliency::crease;
  }
  s = beside;
  EXPECT_EQ(confirm_creases(m, on_fold, s, 15.0, 45.0, 45.0), n_column);  // n_column - 2 without the planes
  // The fold's own column under that field: the 1-ring test keeps it.
  s = column;
  EXPECT_EQ(confirm_creases(m, on_fold, s, 15.0, 45.0, 45.0), 0u);
}

TEST(Saliency, ConfirmKeepsACreaseTheSmoothingBlurredIntoARamp) {
  // Issues 10/11: along sharpsphere_noisy0.3's 65° slot rims the smoothing turned the jump into
  // a ramp no denoised 1-ring or 2-ring spans (1-ring spreads 11–19°, 2-ring 20–29°): 5–10 ē of
  // rim lost every crease point. The grid folded by 90° along x = 0 (as above), a column of raw
  // creases on the fold, and denoised normals turning steadily from z to x over 16 ē (5.6° per
  // ring): the input's faces still turn by 90° across the fold.
  const TriMesh flat = test::mesh_of(generate_plane(20, 20.0));
  const TriMesh m = folded_grid(flat);
  std::vector<double> ramp(3 * m.n_vertices());
  for (std::size_t v = 0; v < m.n_vertices(); ++v) {
    const double b = std::clamp((flat.position(v).x() + 8.0) / 16.0, 0.0, 1.0) * 0.5 * std::numbers::pi;
    ramp[3 * v] = std::sin(b), ramp[3 * v + 2] = std::cos(b);
  }
  std::size_t n_column = 0;
  std::uint32_t centre = 0;
  const std::vector<Saliency> column = fold_column(flat, &n_column, &centre);
  ASSERT_GE(n_column, 10u);
  std::vector<Saliency> s = column;
  EXPECT_EQ(confirm_creases(m, ramp, s, 15.0, 45.0, 45.0), n_column);  // the denoised tests: all go
  s = column;
  EXPECT_EQ(confirm_creases(m, ramp, s, 15.0, 45.0, 45.0, 45.0), 0u);  // the faces' sides: all stay
  EXPECT_EQ(s, column);
  // On the flat grid the same raw creases are the noise's: the faces' sides do not turn.
  s = column;
  EXPECT_EQ(confirm_creases(flat, ramp, s, 15.0, 45.0, 45.0, 45.0), n_column);
  // A crease alone on the fold, no neighbour kept or passing: the noise's too.
  std::vector<Saliency> lone(m.n_vertices(), Saliency::surface);
  lone[centre] = Saliency::crease;
  EXPECT_EQ(confirm_creases(m, ramp, lone, 15.0, 45.0, 45.0, 45.0), 1u);
  // A fold of less than 0.9 φ does not pass: 30° here.
  TriMesh shallow = flat;
  const double c30 = std::cos(std::numbers::pi / 6.0), s30 = std::sin(std::numbers::pi / 6.0);
  for (std::size_t v = 0; v < m.n_vertices(); ++v)
    if (flat.position(v).x() > 0.0)
      shallow.positions[3 * v] = c30 * flat.position(v).x(), shallow.positions[3 * v + 2] = -s30 * flat.position(v).x();
  s = column;
  EXPECT_EQ(confirm_creases(shallow, ramp, s, 15.0, 45.0, 45.0, 45.0), n_column);
}

TEST(Saliency, NoCreaseHoleWhereTheInflectionProfileIsSteepest) {
  // Issue 10: the inflection part, noise 0.1 ē, seed 1. Where the S-profile is steepest the
  // smoothing gives the S side's first row the front face's normal, the raw creases on the
  // 90° front S edge see one side in their denoised 1-rings and the 1-ring confirm test made
  // 7 ē of that edge surface (its line broke there: integrity 0.506). The jump a ring off
  // keeps them.
  // As `featurelines generate inflection --tess irregular --noise 0.1 --seed 1` makes it.
  const GeneratedMesh g = test::cli_part("inflection", 0.1, 1);
  const TriMesh m = test::mesh_of(g);
  const FeatureLine* edge = nullptr;
  for (const FeatureLine& c : g.truth)
    if (c.cause == LineCause::sharp && std::abs(c.points.front().y()) < 1e-9 && std::abs(c.points.back().y()) < 1e-9 &&
        std::abs(c.points.front().x() - c.points.back().x()) > 1.0 && std::abs(c.points.front().z() - c.points.back().z()) > 0.5)
      edge = &c;
  ASSERT_NE(edge, nullptr);
  const ExtractResult r = extract(m, ExtractParams::noisy());
  std::vector<Eigen::Vector3d> creases;
  for (std::size_t v = 0; v < m.n_vertices(); ++v)
    if (r.saliency[v] != Saliency::surface) creases.push_back(m.position(v));
  // The longest run of the edge (ē) with no crease vertex within 1 ē.
  double hole = 0.0, run = 0.0;
  for (std::size_t i = 0; i < edge->points.size(); ++i) {
    double d = 1e300;
    for (const Eigen::Vector3d& q : creases) d = std::min(d, (q - edge->points[i]).norm());
    if (d < m.mean_edge_length) run = 0.0;
    else if (i > 0) run += (edge->points[i] - edge->points[i - 1]).norm() / m.mean_edge_length;
    hole = std::max(hole, run);
  }
  EXPECT_LT(hole, 1.0) << hole;  // 2.85 ē with the 1-ring test alone
}

TEST(Saliency, ContinuousTurnsKeepTheFilletsOfStrongNoise) {
  // At 0.3 ē the raw tensor marks a third of the rounded box's fillet vertices crease, and their
  // denoised 1-rings spread by ~20°, so confirm_creases() keeps them and the C1 boundaries
  // vanish (recall 0.01–0.11 on these seeds). The continuous-turn test demotes them; the
  // real creases of the cube stay (DenoisedNormalsRemoveTheCreasesOfStrongNoise, Hysteresis...).
  for (std::uint64_t seed : {1, 2}) {
    const GeneratedMesh g = test::noisy_part("rounded-box", 0.3, seed);
    const TriMesh m = test::mesh_of(g);
    ExtractParams p = ExtractParams::noisy();
    // The saliency stage alone: every crease piece vetoes a C1 profile, as before detection's
    // gap_crease_min_piece (which alone lifts the recall without the demotion to 0.42–0.43).
    p.detection.gap_crease_min_piece = 0;
    p.demote_continuous_turns = false;
    const ExtractResult before = extract(m, p);
    p.demote_continuous_turns = true;
    const ExtractResult after = extract(m, p);
    const double r0 = evaluate_lines(g.truth, before.tracing.lines, g.mean_edge_length).recall;
    const double r1 = evaluate_lines(g.truth, after.tracing.lines, g.mean_edge_length).recall;
    EXPECT_LT(r0, 0.2) << seed;  // the failure this guards against
    EXPECT_GT(r1, 0.55) << seed;
    EXPECT_LT(after.n_crease, before.n_crease / 2) << seed;
  }
}

TEST(Saliency, SharpChainsFollowTheEdgesAboveTheNoise) {
  // The noisy cube's edges turn by 90°: at 0.1 ē every edge vertex lies on a chain, with the
  // edge's direction, and nothing off the edges does.
  {
    const TriMesh m = test::mesh_of(test::noisy_part("cube", 0.1, 2));
    const std::vector<SharpChainVertex> c = sharp_chain_vertices(m, face_geometry(m), 45.0, 3.0);
    std::vector<std::uint8_t> on(m.n_vertices(), 0);
    std::size_t along = 0;
    for (const SharpChainVertex& x : c) {
      on[x.vertex] = 1;
      const Eigen::Vector3d p = m.position(x.vertex);
      EXPECT_LT(distance_to_cube_edge(p) / m.mean_edge_length, 1.5) << x.vertex;
      // The edge's axis: the coordinate farthest from ±1.
      int axis = 0;
      for (int k = 1; k < 3; ++k)
        if (std::abs(p[k]) < std::abs(p[axis])) axis = k;
      along += std::abs(x.direction[axis]) > std::cos(30.0 * std::numbers::pi / 180.0);
    }
    std::size_t edge_vertices = 0, found = 0;
    for (std::size_t v = 0; v < m.n_vertices(); ++v)
      if (distance_to_cube_edge(m.position(v)) < 0.3 * m.mean_edge_length) ++edge_vertices, found += on[v];
    EXPECT_GT(double(found), 0.97 * double(edge_vertices));
    EXPECT_GT(double(along), 0.9 * double(c.size()));
    EXPECT_TRUE(sharp_chain_vertices(m, face_geometry(m), 45.0, 0.0).empty());
  }
  // Strong noise folds single faces by 70–120° and chains them; the rounded box has no sharp
  // edge at all. Without the sides' test it had pieces of 3 ē and more at 0.3 and 0.5 ē.
  for (double noise : {0.3, 0.5})
    for (std::uint64_t seed : {1, 2}) {
      const TriMesh m = test::mesh_of(test::noisy_part("rounded-box", noise, seed));
      EXPECT_TRUE(sharp_chain_vertices(m, face_geometry(m), 45.0, 3.0).empty()) << noise << " " << seed;
    }
  // The cube at 0.5 ē: its edges may be found (the threshold is 6 × the median turn, ~112°),
  // but nothing away from them.
  {
    const TriMesh m = test::mesh_of(test::noisy_part("cube", 0.5, 1));
    for (const SharpChainVertex& x : sharp_chain_vertices(m, face_geometry(m), 45.0, 3.0))
      EXPECT_LT(distance_to_cube_edge(m.position(x.vertex)) / m.mean_edge_length, 2.0);
  }
}

// A grid of unit cells folded along x = n/2: the half x > n/2 turned about that line so that the
// surface's normal turns by turn_deg across it (140°: a knife edge with a 40° wedge), with noise F.
GeneratedMesh folded_grid(int n, double turn_deg, double noise, std::uint64_t seed) {
  GeneratedMesh g;
  const double c = 0.5 * n, t = turn_deg * std::numbers::pi / 180.0;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double x = i - c;
      if (x <= 0) g.positions.insert(g.positions.end(), {double(i), double(j), 0.0});
      else g.positions.insert(g.positions.end(), {c + x * std::cos(t), double(j), x * std::sin(t)});
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::uint32_t a = std::uint32_t(i + (n + 1) * j), b = a + 1, d = a + std::uint32_t(n + 1), e = d + 1;
      g.triangles.insert(g.triangles.end(), {a, b, e, a, e, d});
    }
  g.mean_edge_length = build_mesh(g.positions, g.triangles).mean_edge_length;
  if (noise > 0) add_noise(g, noise, seed);
  return g;
}

TEST(Saliency, SharpChainsFindKnifeEdgesUnderStrongNoise) {
  // The normal tensor reads a turn θ > 90° as 180° − θ: a 140° knife edge is a 40° "crease" to
  // Eq. (2), under φ. At F = 0.7 on this grid the median face turn is 26° (sharpsphere_noisy0.3:
  // 28°), so 6× it exceeds 140° and only a few of the knife's edges turn by more; the sides'
  // turn above 120° finds 79 of its 200 vertices over seeds 1–8 (without it 0), and nothing
  // on a plane or a 90° fold under the same noise. (At F = 1.0, median turn 41°, a plane
  // has 11 chain vertices over the 8 seeds: the sides of a dozen faces no longer cancel it.)
  const int n = 24;
  std::size_t on = 0, along = 0, total = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const TriMesh m = test::mesh_of(folded_grid(n, 140.0, 0.7, seed));
    for (const SharpChainVertex& x : sharp_chain_vertices(m, face_geometry(m), 45.0, 3.0)) {
      ++total;
      on += std::abs(int(x.vertex % (n + 1)) - n / 2) <= 1;
      along += std::abs(x.direction.y()) > std::cos(30.0 * std::numbers::pi / 180.0);
    }
    for (double turn : {0.0, 90.0}) {
      const TriMesh other = test::mesh_of(folded_grid(n, turn, 0.7, seed));
      EXPECT_TRUE(sharp_chain_vertices(other, face_geometry(other), 45.0, 3.0).empty()) << turn << " " << seed;
    }
  }
  EXPECT_EQ(on, total);       // all on the edge (its column or the next)
  EXPECT_GE(on, 60u);         // 79 of the 8 × 25 edge vertices
  EXPECT_GE(double(along), 0.75 * double(total));  // 63 of the 79 (noise zig-zags the edges)
}

TEST(Saliency, SharpChainsCloseTheCubesCreaseHoles) {
  // `featurelines generate cube --tess irregular --noise 0.1 --seed 1`: the confirm demoted a
  // stretch of one edge's raw creases (worst curve integrity 0.852); the sharp chains keep them.
  const GeneratedMesh g = test::cli_part("cube", 0.1, 1);
  const TriMesh m = test::mesh_of(g);
  ExtractParams p = ExtractParams::noisy();
  // Linked by mutual nearest neighbours: crease_tree_links alone bridges part of this hole
  // (worst curve 0.909 without the sharp chains), and this test is the chains'.
  p.tracing.crease_tree_links = false;
  p.sharp_chain_length = 0.0;
  const EvaluationResult off = evaluate_lines(g.truth, extract(m, p).tracing.lines, g.mean_edge_length);
  p.sharp_chain_length = ExtractParams{}.sharp_chain_length;
  const EvaluationResult on = evaluate_lines(g.truth, extract(m, p).tracing.lines, g.mean_edge_length);
  EXPECT_LT(off.integrity_worst, 0.88);  // the failure this guards against
  EXPECT_GT(on.integrity_worst, 0.9);
  EXPECT_GE(on.recall, off.recall);
  EXPECT_GE(on.precision, 0.99);
}

}  // namespace
}  // namespace fl
