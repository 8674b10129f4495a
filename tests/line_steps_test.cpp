// The named steps of line creation (line_steps.h), each alone, on a flat grid where every answer
// is known exactly: holes bridged straight and around corners, loops closed, duplicates cut and
// crossings kept, sharp ends extended onto the line they run into, smoothing that stays on the
// surface, and the side test of a gap line.
#include "featurelines/line_steps.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace fl {
namespace {

// A flat n × n grid of unit cells in z = 0 (ē ≈ 1.14 with the diagonals), vertex (i, j) = i + n·j.
TriMesh grid(int n) { return fl::test::flat_grid(n); }

// A C1 gap chain through the given points (hints: the nearest grid vertex of a 40-grid).
LineChain chain(const std::vector<Eigen::Vector2d>& pts, bool c0 = false, int n = 40) {
  LineChain c;
  c.c0 = c0;
  c.votes = c0 ? std::array<std::size_t, 4>{pts.size(), 0, 0, 0} : std::array<std::size_t, 4>{0, pts.size(), 0, 0};
  for (const auto& q : pts) {
    c.points.emplace_back(q.x(), q.y(), 0.0);
    c.hints.push_back(static_cast<std::uint32_t>(std::lround(q.x()) + n * std::lround(q.y())));
  }
  return c;
}

// Points from a to b every `step`.
std::vector<Eigen::Vector2d> run(Eigen::Vector2d a, Eigen::Vector2d b, double step = 1.0) {
  std::vector<Eigen::Vector2d> out;
  const int k = static_cast<int>(std::round((b - a).norm() / step));
  for (int i = 0; i <= k; ++i) out.push_back(a + (b - a) * (double(i) / k));
  return out;
}

TEST(LineSteps, CollinearPiecesAcrossAHoleBecomeOneLine) {
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  std::vector<LineChain> c = {chain(run({5, 20}, {15, 20})), chain(run({15 + 4 * e, 20}, {30, 20}))};
  EXPECT_EQ(bridge_gaps(m, c, e), 1u);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(chain_length(c[0]), 25.0, 1e-9);  // straight bridge: no point inserted
  EXPECT_FALSE(c[0].closed);
}

TEST(LineSteps, ParallelOffsetPiecesAndFarPiecesAreNotBridged) {
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  // 3 ē to the side (two features that merely overlap), and 12 ē along (beyond the C1 reach).
  std::vector<LineChain> c = {chain(run({5, 20}, {15, 20})), chain(run({17, 20 + 3 * e}, {30, 20 + 3 * e})),
                              chain(run({15 + 12 * e, 10}, {38, 10})), chain(run({5, 10}, {15, 10}))};
  EXPECT_EQ(bridge_gaps(m, c, e), 0u);
  EXPECT_EQ(c.size(), 4u);
}

TEST(LineSteps, C1EndsWhoseSurfaceNormalsDifferAreNotBridged) {
  // Two collinear C1 pieces across a 4 ē hole (bridged above). Where the normals at their ends
  // differ by 90° (the loops of two faces of a rounded box meeting at a blended corner) they
  // are two lines with c1_normal_turn_deg 45; by 30° (a boundary on a curved surface) one.
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  auto normals_turning_by = [&](double deg) {
    std::vector<double> n(3 * m.n_vertices(), 0.0);
    const double a = deg * std::numbers::pi / 180.0;
    for (std::uint32_t v = 0; v < m.n_vertices(); ++v) {
      const bool right = m.position(v).x() > 17.0;
      n[3 * v] = right ? std::sin(a) : 0.0;
      n[3 * v + 2] = right ? -std::cos(a) : 1.0;  // sign-free: the test takes |n·n'|
    }
    return n;
  };
  for (double turn : {90.0, 30.0}) {
    const std::vector<double> normals = normals_turning_by(turn);
    std::vector<LineChain> c = {chain(run({5, 20}, {15, 20})), chain(run({15 + 4 * e, 20}, {30, 20}))};
    EXPECT_EQ(bridge_gaps(m, c, e, BridgeParams{}, &normals, 45.0), turn > 45.0 ? 0u : 1u) << turn;
    c = {chain(run({5, 20}, {15, 20})), chain(run({15 + 4 * e, 20}, {30, 20}))};
    EXPECT_EQ(bridge_gaps(m, c, e, BridgeParams{}, &normals, 0.0), 1u) << "off";  // 0 = off
  }
  // Sharp (C0) ends are not tested: a crease's normal is not continuous across it.
  const std::vector<double> normals = normals_turning_by(90.0);
  std::vector<LineChain> c = {chain(run({5, 20}, {15, 20}), true), chain(run({15 + 4 * e, 20}, {30, 20}), true)};
  EXPECT_EQ(bridge_gaps(m, c, e, BridgeParams{}, &normals, 45.0), 1u);
}

TEST(LineSteps, TheSnapHoleJoinsHookedEndsButNotLinesSideBySide) {
  // A C1 end at (15, 20) running along +x, and another end 2.6 above it (2.28 ē) arriving along
  // (0.8, -0.6): the tangents turn by 143°, so no straight or corner bridge takes them (a noisy
  // fillet loop's corner, where the last points hook). A snap does with snap_hole 2.5 ē (the
  // noisy path), not with the default 2 ē. Two parallel lines side by side 2.4 apart (two
  // boundaries of one narrow fillet, ends 2.1 and 2.28 ē apart) are not snapped either way.
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  for (double hole : {2.0, 2.5}) {
    BridgeParams params;
    params.snap_hole = hole;
    std::vector<LineChain> c = {chain(run({5, 20}, {15, 20})), chain(run({7, 28.6}, {15, 22.6}))};
    EXPECT_EQ(bridge_gaps(m, c, e, params), hole > 2.3 ? 1u : 0u) << hole;
    c = {chain(run({5, 20}, {15, 20})), chain(run({5, 22.4}, {14, 22.4}))};
    EXPECT_EQ(bridge_gaps(m, c, e, params), 0u) << hole;
  }
}

TEST(LineSteps, AnOffsetBridgeJoinsPiecesDriftedApartButNotLinesSideBySide) {
  // Two C1 pieces along +x, the second starting 4 ē beyond the first's end and 1.5 ē to its
  // side (one noisy fillet boundary in a wide band, each piece drifted to one side): the lateral
  // offset is beyond the straight rule's max(¾ ē, 15 % of the hole), so only the offset bridge
  // joins them (the noisy path's 2.5 ē; off by default, the CAD path).
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  auto pieces = [&](double lateral) {
    return std::vector<LineChain>{chain(run({5, 20}, {15, 20})),
                                  chain(run({15 + 4 * e, 20 + lateral * e}, {32, 20 + lateral * e}))};
  };
  BridgeParams offset;
  offset.offset_lateral = 2.5;
  std::vector<LineChain> c = pieces(1.5);
  EXPECT_EQ(bridge_gaps(m, c, e, offset), 1u);
  EXPECT_EQ(c.size(), 1u);
  std::vector<LineChain> d = pieces(1.5);
  EXPECT_EQ(bridge_gaps(m, d, e), 0u);
  std::vector<LineChain> far = pieces(3.0);  // beyond 2.5 ē to the side
  EXPECT_EQ(bridge_gaps(m, far, e, offset), 0u);
  // Two lines side by side 2 ē apart whose ends overlap (two boundaries of a narrow fillet):
  // neither end looks at the other.
  std::vector<LineChain> side = {chain(run({5, 20}, {15, 20})), chain(run({13, 20 + 2 * e}, {30, 20 + 2 * e}))};
  EXPECT_EQ(bridge_gaps(m, side, e, offset), 0u);
  // A piece with no tangent of its own (one point) is not joined by it.
  std::vector<LineChain> dot = {chain(run({5, 20}, {15, 20})), chain({{15 + 4 * e, 20 + 1.5 * e}})};
  dot[1].direction = Eigen::Vector3d::UnitX();
  EXPECT_EQ(bridge_gaps(m, dot, e, offset), 0u);
}

TEST(LineSteps, ASharpLineBendingIntoAHoleIsBridgedToTheOneLookingAtIt) {
  // C0 pieces: one along +x ending at (15, 20), looking straight at the other's end 5 ē ahead;
  // the other leaves that end at 33° to the chord (a crease that bends across a detection hole,
  // as on the inflection part's S edge): beyond the straight rule's 30°, within the 40° bend.
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  const double a = 33.0 * std::numbers::pi / 180.0;
  const Eigen::Vector2d end(15 + 5 * e, 20), dir(std::cos(a), std::sin(a));
  auto pieces = [&] {
    return std::vector<LineChain>{chain(run({5, 20}, {15, 20}), true), chain(run(end, end + 10.0 * dir), true)};
  };
  BridgeParams bend;
  bend.bend_angle_deg = 40.0;  // the noisy path's
  std::vector<LineChain> c = pieces();
  EXPECT_EQ(bridge_gaps(m, c, e, bend), 1u);
  EXPECT_EQ(c.size(), 1u);
  std::vector<LineChain> d = pieces();
  EXPECT_EQ(bridge_gaps(m, d, e), 0u);  // the straight rule alone (the default, CAD path)
  // C1 pieces the same: the bend is for sharp lines only (fillet boundaries bending into the
  // hole at a rounded corner joined the wrong loop on the noisy rounded box).
  std::vector<LineChain> g = {chain(run({5, 20}, {15, 20})), chain(run(end, end + 10.0 * dir))};
  EXPECT_EQ(bridge_gaps(m, g, e, bend), 0u);
  // Two parallel sharp pieces 2 apart, overlapping by nothing: each end is off the other's
  // tangent line by the same 2 (symmetric), so neither looks straight at the other.
  std::vector<LineChain> p = {chain(run({5, 20}, {15, 20}), true), chain(run({20, 22}, {30, 22}), true)};
  EXPECT_EQ(bridge_gaps(m, p, e, bend), 0u);
}

TEST(LineSteps, PiecesMeetingAtACornerGetTheCornerPoint) {
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  // Horizontal piece ending 2 ē before (20, 20), vertical one starting 2 ē above it.
  std::vector<LineChain> c = {chain(run({8, 20}, {20 - 2 * e, 20})), chain(run({20, 20 + 2 * e}, {20, 32}))};
  EXPECT_EQ(bridge_gaps(m, c, e), 1u);
  ASSERT_EQ(c.size(), 1u);
  double best = 1e9;
  for (const auto& p : c[0].points) best = std::min(best, (p - Eigen::Vector3d(20, 20, 0)).norm());
  EXPECT_LT(best, 1e-9);  // the corner of the two tangent rays, on the surface
}

TEST(LineSteps, AnEndHookedOntoACornerPatchIsCutBackToItsLine) {
  // A horizontal piece reaching the corner (20, 20) that then runs on diagonally for 3 ē (onto
  // a blended corner patch, as a rounded box's fillet boundaries do), and a vertical piece
  // starting 1.5 ē above the corner. The hook turns the end's tangent by ~30°: without the
  // hooked variant the corner bridge misses; with it the hook is cut and the corner kept.
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  auto pieces = [&] {
    std::vector<Eigen::Vector2d> a = run({6, 20}, {20, 20});
    for (const auto& q : run({20, 20}, {20 + 2.1 * e, 20 - 2.1 * e}, 0.75 * e)) a.push_back(q);
    a.erase(a.begin() + 15);  // (20, 20) twice
    return std::vector<LineChain>{chain(a), chain(run({20, 20 + 1.5 * e}, {20, 34}))};
  };
  std::vector<LineChain> c = pieces();
  BridgeParams off;
  off.hook_length = 0.0;
  EXPECT_EQ(bridge_gaps(m, c, e, off), 0u);
  c = pieces();
  EXPECT_EQ(bridge_gaps(m, c, e), 1u);
  ASSERT_EQ(c.size(), 1u);
  double corner = 1e9;
  for (const auto& p : c[0].points) {
    corner = std::min(corner, (p - Eigen::Vector3d(20, 20, 0)).norm());
    EXPECT_GE(p.y(), 20.0 - 0.5 * e);  // the hook is gone
  }
  EXPECT_LT(corner, 0.5 * e);
}

TEST(LineSteps, ASmallHoleAtACornerIsBridgedWhateverTheTurn) {
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  // A turns by 110° into B (beyond the corner rule's 100°) across a hole of under 1 ē: a
  // fillet loop's blended corner where noise bent the last points.
  const Eigen::Vector2d s(15.6, 20.9), dir(std::cos(110.0 * std::numbers::pi / 180.0),
                                           std::sin(110.0 * std::numbers::pi / 180.0));
  std::vector<LineChain> c = {chain(run({5, 20}, {15, 20})), chain(run(s, s + 10.0 * dir))};
  EXPECT_EQ(bridge_gaps(m, c, e), 1u);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(chain_length(c[0]), 10.0 + 10.0 + std::hypot(0.6, 0.9), 1e-9);  // the chord, no point added
  // A turn of 130° across 2.5 ē (each end 65° off the chord) is not a small hole, and beyond
  // 2 ē a join turns by at most 120°: two pieces.
  const Eigen::Vector2d dir130(std::cos(130.0 * std::numbers::pi / 180.0), std::sin(130.0 * std::numbers::pi / 180.0));
  const Eigen::Vector2d u65(std::cos(65.0 * std::numbers::pi / 180.0), std::sin(65.0 * std::numbers::pi / 180.0));
  const Eigen::Vector2d far = Eigen::Vector2d(15, 20) + 2.5 * e * u65;
  c = {chain(run({5, 20}, {15, 20})), chain(run(far, far + 10.0 * dir130))};
  EXPECT_EQ(bridge_gaps(m, c, e), 0u);
  EXPECT_EQ(c.size(), 2u);
  // The same at 110° (each end 55° off the chord) is a corner whose ends look at each other.
  const Eigen::Vector2d u55(std::cos(55.0 * std::numbers::pi / 180.0), std::sin(55.0 * std::numbers::pi / 180.0));
  const Eigen::Vector2d far110 = Eigen::Vector2d(15, 20) + 2.5 * e * u55;
  c = {chain(run({5, 20}, {15, 20})), chain(run(far110, far110 + 10.0 * dir))};
  EXPECT_EQ(bridge_gaps(m, c, e), 1u);
  EXPECT_EQ(c.size(), 1u);
}

TEST(LineSteps, AWideCornerHoleIsBridgedWhenBothEndsLookAtEachOther) {
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  // A corner 3 ē across, A's last points bent 20° towards B: both ends look at each other and
  // their angles to the chord add up to the turn. One line.
  std::vector<Eigen::Vector2d> a = run({5, 20}, {14, 20});
  a.push_back({14.0 + std::cos(0.35), 20.0 + std::sin(0.35)});
  a.push_back({14.0 + 2.0 * std::cos(0.35), 20.0 + 2.0 * std::sin(0.35)});
  const Eigen::Vector2d b0 = a.back() + 3.0 * e * Eigen::Vector2d(std::cos(0.9), std::sin(0.9));
  std::vector<LineChain> c = {chain(a), chain(run(b0, {b0.x(), b0.y() + 10.0}))};
  EXPECT_EQ(bridge_gaps(m, c, e), 1u);
  EXPECT_EQ(c.size(), 1u);
}

TEST(LineSteps, ALoopWhoseEndRanPastItsStartIsClosedWhereTheyMeet) {
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  // A 20 × 15 rectangle traced from (10, 10) round to (10, 8): the last side ran 2 past the
  // start, so the end points away from it and no bridge closes the loop. The end cut back to
  // (10, 11), level with the start, snaps to it: one closed loop of the rectangle's perimeter.
  std::vector<Eigen::Vector2d> pts = run({10, 10}, {30, 10});
  for (const auto& side : {run({30, 11}, {30, 25}), run({29, 25}, {10, 25}), run({10, 24}, {10, 8})})
    pts.insert(pts.end(), side.begin(), side.end());
  std::vector<LineChain> c = {chain(pts)};
  EXPECT_EQ(bridge_gaps(m, c, e), 1u);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_TRUE(c[0].closed);
  EXPECT_NEAR(chain_length(c[0]), 70.0, 1e-9);
  for (const Eigen::Vector3d& p : c[0].points) EXPECT_GE(p.y(), 10.0 - 1e-12);  // the overshoot is cut
}

TEST(LineSteps, ARectangleWithOpenCornersBecomesOneClosedLoop) {
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  const double g = 1.5 * e;  // each side stops 1.5 ē short of its corners
  std::vector<LineChain> c = {chain(run({10 + g, 10}, {30 - g, 10})), chain(run({30, 10 + g}, {30, 25 - g})),
                              chain(run({30 - g, 25}, {10 + g, 25})), chain(run({10, 25 - g}, {10, 10 + g}))};
  EXPECT_EQ(bridge_gaps(m, c, e), 4u);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_TRUE(c[0].closed);
  EXPECT_NEAR(chain_length(c[0]), 2 * 20 + 2 * 15, 1e-9);  // the exact rectangle
}

TEST(LineSteps, DifferentKindsOrClassesAreNeverBridged) {
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  std::vector<LineChain> c = {chain(run({5, 20}, {15, 20})), chain(run({15 + 2 * e, 20}, {30, 20}))};
  c[1].kind = LineKind::concave;
  EXPECT_EQ(bridge_gaps(m, c, e), 0u);
  std::vector<LineChain> d = {chain(run({5, 20}, {15, 20})), chain(run({15 + 2 * e, 20}, {30, 20}), true)};
  EXPECT_EQ(bridge_gaps(m, d, e), 0u);
}

TEST(LineSteps, AParallelDuplicateIsCutAndACrossingIsKept) {
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  std::vector<LineChain> c = {chain(run({5, 20}, {30, 20})), chain(run({10, 20 + 0.5 * e}, {20, 20 + 0.5 * e})),
                              chain(run({18, 8}, {18, 32}))};
  EXPECT_EQ(remove_parallel_duplicates(c, e), 1u);
  ASSERT_EQ(c.size(), 2u);  // the long line and the crossing, whole
  EXPECT_NEAR(chain_length(c[0]) + chain_length(c[1]), 25.0 + 24.0, 1e-9);
  // Two real boundaries 3 ē apart both stay.
  std::vector<LineChain> d = {chain(run({5, 20}, {30, 20})), chain(run({5, 20 + 3 * e}, {30, 20 + 3 * e}))};
  EXPECT_EQ(remove_parallel_duplicates(d, e), 0u);
  EXPECT_EQ(d.size(), 2u);
}

TEST(LineSteps, AShortCreaseBranchBesideALineGoesAFarOrLongOneStays) {
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  const double off = 1.3 * e;  // past the 1.25 ē duplicate distance, within the 1.5 ē branch distance
  std::vector<LineChain> c = {chain(run({5, 20}, {32, 20}), true),
                              chain(run({10, 20 + off}, {16, 20 + off}, 0.5), true),   // 6 ≈ 5.3 ē branch
                              chain(run({10, 20 + 3 * e}, {16, 20 + 3 * e}, 0.5), true),  // 3 ē off: a line
                              chain(run({8, 20 - off}, {22, 20 - off}, 0.5), true),    // 14 ≈ 12 ē: a line
                              chain(run({24, 20 + off}, {30, 20 + off}, 0.5))};        // C1: not a crease
  EXPECT_EQ(drop_crease_branches(c, e, 1.5), 1u);
  ASSERT_EQ(c.size(), 4u);
  for (const LineChain& k : c) EXPECT_FALSE(k.c0 && std::abs(k.points.front().y() - (20 + off)) < 1e-9);
  // A piece only partly beside the line (its far half runs off at 45°) stays.
  std::vector<LineChain> d = {chain(run({5, 20}, {32, 20}), true), chain(run({10, 20 + off}, {14, 20 + off}, 0.5), true)};
  for (const auto& q : run({14, 20 + off}, {18, 24 + off}, 0.5)) {
    d[1].points.emplace_back(q.x(), q.y(), 0.0);
    d[1].hints.push_back(d[1].hints.back());
  }
  EXPECT_EQ(drop_crease_branches(d, e, 1.5), 0u);
  EXPECT_EQ(d.size(), 2u);
  EXPECT_EQ(drop_crease_branches(d, e, 0.0), 0u);  // off
}

TEST(LineSteps, AShortSignLineAlongAGapLineGoesNotTheGapLine) {
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  auto sign = [](LineChain c) {
    c.kind = LineKind::inflection;
    c.votes = {0, 0, 0, c.points.size()};
    return c;
  };
  // A 7-long sign line 0.6 ē beside a 25-long fillet boundary, inside its length (a flat strip's
  // noisy sign change beside a round): the sign line goes, the boundary stays whole.
  std::vector<LineChain> c = {chain(run({5, 20}, {30, 20})), sign(chain(run({15, 20 + 0.6 * e}, {22, 20 + 0.6 * e})))};
  EXPECT_EQ(remove_parallel_duplicates(c, e), 1u);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_EQ(c[0].kind, LineKind::convex);
  EXPECT_NEAR(chain_length(c[0]), 25.0, 1e-9);
  // A gap piece beside a long sign line (the flank of a real inflection): the piece is cut, the
  // sign line stays whole.
  std::vector<LineChain> d = {sign(chain(run({5, 20}, {30, 20}))), chain(run({15, 20 + 0.6 * e}, {22, 20 + 0.6 * e}))};
  EXPECT_EQ(remove_parallel_duplicates(d, e), 1u);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].kind, LineKind::inflection);
  // A sign line that runs on past the boundary's end is not inside it: both stay in part.
  std::vector<LineChain> f = {chain(run({5, 20}, {20, 20})), sign(chain(run({14, 20 + 0.6 * e}, {21, 20 + 0.6 * e})))};
  remove_parallel_duplicates(f, e);
  bool sign_kept = false;
  for (const LineChain& x : f) sign_kept |= x.kind == LineKind::inflection;
  EXPECT_TRUE(sign_kept);
}

TEST(LineSteps, ASignLineBetweenAConvexAndAConcaveBoundaryGoes) {
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  auto kind = [](LineChain c, LineKind k) {
    c.kind = k;
    if (k == LineKind::inflection) c.votes = {0, 0, 0, c.points.size()};
    return c;
  };
  auto has_sign = [](const std::vector<LineChain>& lines) {
    return std::any_of(lines.begin(), lines.end(), [](const LineChain& x) { return x.kind == LineKind::inflection; });
  };
  // A flat strip 3.5 ē wide between a convex round's boundary and a concave fillet's: the sign
  // line in its middle (1.75 ē from each, beyond the 1.25 ē duplicate distance) goes, both
  // boundaries stay whole.
  const double h = 1.75 * e;
  std::vector<LineChain> c = {kind(chain(run({5, 20 - h}, {30, 20 - h})), LineKind::convex),
                              kind(chain(run({5, 20 + h}, {30, 20 + h})), LineKind::concave),
                              kind(chain(run({8, 20}, {27, 20})), LineKind::inflection)};
  EXPECT_EQ(remove_parallel_duplicates(c, e), 1u);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_FALSE(has_sign(c));
  EXPECT_NEAR(chain_length(c[0]) + chain_length(c[1]), 50.0, 1e-9);
  // Both boundaries on the same side: no strip between them, the sign line stays.
  std::vector<LineChain> d = {kind(chain(run({5, 20 + h}, {30, 20 + h})), LineKind::convex),
                              kind(chain(run({5, 20 + 3.2 * e}, {30, 20 + 3.2 * e})), LineKind::concave),
                              kind(chain(run({8, 20}, {27, 20})), LineKind::inflection)};
  remove_parallel_duplicates(d, e);
  EXPECT_TRUE(has_sign(d));
  // Two convex boundaries either side (a round's two boundaries): no sign change, it stays.
  std::vector<LineChain> f = {kind(chain(run({5, 20 - h}, {30, 20 - h})), LineKind::convex),
                              kind(chain(run({5, 20 + h}, {30, 20 + h})), LineKind::convex),
                              kind(chain(run({8, 20}, {27, 20})), LineKind::inflection)};
  remove_parallel_duplicates(f, e);
  EXPECT_TRUE(has_sign(f));
  // A real inflection's flanks, 0.9 ē either side (within the duplicate distance): the flanks
  // are cut and the sign line stays whole.
  std::vector<LineChain> g = {kind(chain(run({10, 20 - 0.9 * e}, {25, 20 - 0.9 * e})), LineKind::convex),
                              kind(chain(run({10, 20 + 0.9 * e}, {25, 20 + 0.9 * e})), LineKind::concave),
                              kind(chain(run({8, 20}, {27, 20})), LineKind::inflection)};
  remove_parallel_duplicates(g, e);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0].kind, LineKind::inflection);
  EXPECT_NEAR(chain_length(g[0]), 19.0, 1e-9);
}

TEST(LineSteps, TwoFlanksOfAnUnresolvedBandBecomeOneLineOnItsMiddle) {
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  // Two convex fillet-boundary lines 2.3 ē apart (a noisy crease read as its band's two flanks),
  // 24 and 16 long: one line on the middle, as long as the longer one, its part beyond the
  // shorter one's end carried over by the same offset.
  const double h = 1.15 * e;
  std::vector<LineChain> c = {chain(run({5, 20 - h}, {29, 20 - h})), chain(run({8, 20 + h}, {24, 20 + h}))};
  EXPECT_EQ(merge_unresolved_bands(m, c, e, 1.25, 2.5), 1u);
  ASSERT_EQ(c.size(), 1u);
  EXPECT_NEAR(chain_length(c[0]), 24.0, 1e-6);
  for (const Eigen::Vector3d& p : c[0].points) {
    EXPECT_NEAR(p.y(), 20.0, 1e-6);
    EXPECT_NEAR(p.z(), 0.0, 1e-9);
  }
  // Farther apart than 2.5 ē: two boundaries of a fillet, both stay where they are.
  std::vector<LineChain> d = {chain(run({5, 20 - 1.6 * e}, {29, 20 - 1.6 * e})), chain(run({8, 20 + 1.6 * e}, {24, 20 + 1.6 * e}))};
  EXPECT_EQ(merge_unresolved_bands(m, d, e, 1.25, 2.5), 0u);
  EXPECT_EQ(d.size(), 2u);
  EXPECT_NEAR(d[0].points.front().y(), 20 - 1.6 * e, 1e-12);
  // A short piece beside a long line (under half its length) and a line of the other kind are
  // not a band's two flanks.
  std::vector<LineChain> f = {chain(run({5, 20 - h}, {29, 20 - h})), chain(run({12, 20 + h}, {22, 20 + h}))};
  EXPECT_EQ(merge_unresolved_bands(m, f, e, 1.25, 2.5), 0u);
  std::vector<LineChain> g = {chain(run({5, 20 - h}, {29, 20 - h})), chain(run({8, 20 + h}, {24, 20 + h}))};
  g[1].kind = LineKind::concave;
  EXPECT_EQ(merge_unresolved_bands(m, g, e, 1.25, 2.5), 0u);
}

TEST(LineSteps, ASharpEndRunningIntoASharpLineEndsOnIt) {
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  std::vector<LineChain> c = {chain(run({20, 5}, {20, 35}), true), chain(run({8, 12}, {20 - 2.5 * e, 12}), true)};
  EXPECT_EQ(connect_ends_to_lines(m, c, e), 1u);
  EXPECT_NEAR((c[1].points.back() - Eigen::Vector3d(20, 12, 0)).norm(), 0.0, 1e-9);
  EXPECT_TRUE(c[1].end_fixed[1]);
  EXPECT_FALSE(c[1].end_fixed[0]);
  // A C1 end is left alone (C1 ends meet sharp lines in trace_lines()).
  std::vector<LineChain> d = {chain(run({20, 5}, {20, 35})), chain(run({8, 12}, {20 - 2.5 * e, 12}))};
  EXPECT_EQ(connect_ends_to_lines(m, d, e), 0u);
}

TEST(LineSteps, ARunOfShortPiecesInAHoleIsBridgedOverSeveralPasses) {
  // Two lines with two short C1 pieces (1 long, under the 4-ē line a snap needs at one end)
  // between them, a staircase of steps 0.8 along and 0.7 up (ends 1.06 apart, no straight
  // bridge): one pass joins each outer piece to its line only; the next pass joins the two.
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  auto pieces = [] {
    return std::vector<LineChain>{chain(run({5, 20}, {15, 20})), chain({{15.8, 20.7}, {16.8, 20.7}}),
                                  chain({{17.6, 21.4}, {18.6, 21.4}}), chain(run({19.4, 22.1}, {30, 22.1}))};
  };
  BridgeParams one;
  one.max_passes = 1;
  std::vector<LineChain> c = pieces();
  EXPECT_EQ(bridge_gaps(m, c, e, one), 2u);
  EXPECT_EQ(c.size(), 2u);
  std::vector<LineChain> d = pieces();
  EXPECT_EQ(bridge_gaps(m, d, e), 3u);
  ASSERT_EQ(d.size(), 1u);
  EXPECT_EQ(d[0].points.size(), 11u + 2 + 2 + 12);
  EXPECT_FALSE(d[0].closed);
}

TEST(LineSteps, PiecesMeetingEndToEndAloneBecomeOneLine) {
  // Ē = 1 here (lengths in model units). An L of two C0 pieces of 10 and 8 meeting at (10, 10)
  // becomes one line of 18 through that point; a spur of 2 there (under min_length 4) does not
  // make it a junction.
  auto l_shape = [] {
    return std::vector<LineChain>{chain(run({0, 10}, {10, 10}), true), chain(run({10, 18}, {10, 10}), true)};
  };
  std::vector<LineChain> c = l_shape();
  c.push_back(chain(run({10, 10}, {12, 8}), true));
  EXPECT_EQ(join_at_shared_ends(c, 1.0, 4.0, 0.0), 1u);
  ASSERT_EQ(c.size(), 2u);
  EXPECT_NEAR(chain_length(c[0]), 18.0, 1e-9);
  EXPECT_EQ(c[0].points.size(), 19u);  // the shared point once
  EXPECT_FALSE(c[0].closed);
  // A third line there (a T of three lines) is a junction: nothing joins.
  std::vector<LineChain> t = l_shape();
  t.push_back(chain(run({10, 10}, {10, 2}), true));
  EXPECT_EQ(join_at_shared_ends(t, 1.0, 4.0, 0.0), 0u);
  EXPECT_EQ(t.size(), 3u);
  // Different kinds, or a C0 and a C1 piece, are two lines.
  std::vector<LineChain> k = l_shape();
  k[1].kind = LineKind::concave;
  EXPECT_EQ(join_at_shared_ends(k, 1.0, 4.0, 0.0), 0u);
  std::vector<LineChain> m = {chain(run({0, 10}, {10, 10}), true), chain(run({10, 18}, {10, 10}))};
  EXPECT_EQ(join_at_shared_ends(m, 1.0, 4.0, 0.0), 0u);
  // A piece whose two ends meet is closed.
  std::vector<Eigen::Vector2d> square = run({0, 0}, {5, 0});
  for (auto& p : run({5, 0}, {5, 5})) square.push_back(p);
  for (auto& p : run({5, 5}, {0, 5})) square.push_back(p);
  for (auto& p : run({0, 5}, {0, 0})) square.push_back(p);
  square.erase(std::unique(square.begin(), square.end()), square.end());
  std::vector<LineChain> sq = {chain(square, true)};
  EXPECT_EQ(join_at_shared_ends(sq, 1.0, 4.0, 0.0), 1u);
  ASSERT_EQ(sq.size(), 1u);
  EXPECT_TRUE(sq[0].closed);
  EXPECT_NEAR(chain_length(sq[0]), 20.0, 1e-9);
}

TEST(LineSteps, SmoothingRemovesAZigZagAndStaysOnTheSurface) {
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  std::vector<Eigen::Vector2d> zig;
  for (int i = 0; i <= 20; ++i) zig.emplace_back(10 + i, 20 + (i % 2 ? 0.3 * e : -0.3 * e));
  zig.front().y() = 20, zig.back().y() = 20;
  const LineChain c = chain(zig);
  const std::vector<Eigen::Vector3d> out = smooth_on_surface(m, c);
  ASSERT_GE(out.size(), 15u);
  double worst = 0.0;
  for (const auto& p : out) {
    EXPECT_NEAR(p.z(), 0.0, 1e-12);  // on the plane
    if (p.x() > 12 && p.x() < 28) worst = std::max(worst, std::abs(p.y() - 20));
  }
  EXPECT_LT(worst, 0.1 * e);  // was 0.3 ē
  EXPECT_NEAR((out.front() - Eigen::Vector3d(10, 20, 0)).norm(), 0.0, 1e-9);  // ends kept
  EXPECT_NEAR((out.back() - Eigen::Vector3d(30, 20, 0)).norm(), 0.0, 1e-9);
  for (std::size_t k = 1; k < out.size(); ++k) EXPECT_NEAR((out[k] - out[k - 1]).norm(), e, 0.2 * e);
}

// A strip folded into a U: sheet A (z = 0) and sheet B (z = 2) over x in [0, 6], joined by a
// half cylinder of radius 1 beyond x = 6; y in [0, 5]; spacing 0.5.
TriMesh folded_strip() {
  std::vector<Eigen::Vector2d> profile;  // (x, z) along the fold
  for (int i = 0; i <= 12; ++i) profile.emplace_back(0.5 * i, 0.0);
  for (int i = 1; i < 6; ++i) {
    const double a = -0.5 * std::numbers::pi + std::numbers::pi * i / 6.0;
    profile.emplace_back(6.0 + std::cos(a), 1.0 + std::sin(a));
  }
  for (int i = 12; i >= 0; --i) profile.emplace_back(0.5 * i, 2.0);
  const int nu = static_cast<int>(profile.size()), ny = 11;
  std::vector<double> pos;
  std::vector<std::uint32_t> tri;
  for (int j = 0; j < ny; ++j)
    for (const auto& q : profile) pos.insert(pos.end(), {q.x(), 0.5 * j, q.y()});
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nu; ++i) {
      const std::uint32_t a = i + nu * j, b = a + 1, c = a + nu, d = c + 1;
      tri.insert(tri.end(), {a, b, d, a, d, c});
    }
  return build_mesh(pos, tri);
}

TEST(LineSteps, AProjectedPointAcrossAHoleLandsOnItsOwnSheet) {
  // A line on sheet A for y in [0, 2], then (across a hole: the chord runs through the air) on
  // sheet B for y in [3, 5], x = 3. From A's last vertex a greedy descent towards a point above
  // it on B stops on A, 2 below it; the chain point's own vertex on B brings it there.
  const TriMesh m = folded_strip();
  LineChain c;
  c.c0 = true;
  c.votes = {8, 0, 0, 0};
  for (double y : {0.0, 0.5, 1.0, 1.5, 2.0}) c.points.emplace_back(3.0, y, 0.0);
  for (double y : {3.0, 3.5, 4.0, 4.5, 5.0}) c.points.emplace_back(3.0, y, 2.0);
  for (const auto& p : c.points) {
    std::uint32_t best = 0;
    for (std::uint32_t v = 0; v < m.n_vertices(); ++v)
      if ((m.position(v) - p).squaredNorm() < (m.position(best) - p).squaredNorm()) best = v;
    c.hints.push_back(best);
  }
  LineSmoothingParams no_smoothing;
  no_smoothing.iterations = 0;
  const std::vector<Eigen::Vector3d> out = smooth_on_surface(m, c, no_smoothing);
  std::size_t on_a = 0, on_b = 0;
  for (const auto& p : out) {
    if (p.y() <= 1.5) {
      EXPECT_NEAR(p.z(), 0.0, 1e-9) << p.transpose();
      ++on_a;
    }
    if (p.y() >= 3.5) {
      EXPECT_NEAR(p.z(), 2.0, 1e-9) << p.transpose();
      ++on_b;
    }
  }
  EXPECT_GE(on_a, 2u);
  EXPECT_GE(on_b, 2u);
}

TEST(LineSteps, SmoothingKeepsTheCornersOfASquareLoopAndRoundsNoCircle) {
  const TriMesh m = grid(40);
  const double e = m.mean_edge_length;
  // A closed 20 × 20 square through points 1 apart (the face loop of a box).
  std::vector<Eigen::Vector2d> square;
  for (const auto& [a, b] : {std::pair{Eigen::Vector2d(10, 10), Eigen::Vector2d(30, 10)},
                             std::pair{Eigen::Vector2d(30, 10), Eigen::Vector2d(30, 30)},
                             std::pair{Eigen::Vector2d(30, 30), Eigen::Vector2d(10, 30)},
                             std::pair{Eigen::Vector2d(10, 30), Eigen::Vector2d(10, 10)}}) {
    std::vector<Eigen::Vector2d> side = run(a, b);
    square.insert(square.end(), side.begin(), side.end() - 1);
  }
  LineChain c = chain(square);
  c.closed = true;
  const std::vector<std::size_t> corners = line_corners(c.points, true, e, {});
  EXPECT_EQ(corners, (std::vector<std::size_t>{0, 20, 40, 60}));
  const std::vector<Eigen::Vector3d> out = smooth_on_surface(m, c);
  for (const Eigen::Vector2d& q : {Eigen::Vector2d(10, 10), Eigen::Vector2d(30, 10), Eigen::Vector2d(30, 30),
                                  Eigen::Vector2d(10, 30)}) {
    double nearest = 1e9;
    for (const auto& p : out) nearest = std::min(nearest, (p - Eigen::Vector3d(q.x(), q.y(), 0)).norm());
    EXPECT_LT(nearest, 1e-9) << q.transpose();  // the corner itself is a point of the line
  }
  double length = 0.0;
  for (std::size_t k = 0; k < out.size(); ++k) length += (out[(k + 1) % out.size()] - out[k]).norm();
  EXPECT_NEAR(length, 80.0, 1e-6);  // straight sides, nothing cut off
  // Without the corner rule the spline and the smoothing cut every corner.
  LineSmoothingParams off;
  off.corner_angle_deg = 0.0;
  const std::vector<Eigen::Vector3d> rounded = smooth_on_surface(m, c, off);
  double rounded_length = 0.0;
  for (std::size_t k = 0; k < rounded.size(); ++k)
    rounded_length += (rounded[(k + 1) % rounded.size()] - rounded[k]).norm();
  EXPECT_LT(rounded_length, 79.0);
  // A circle of radius 3 ē turns by 40° per 2 ē — evenly, not at a corner: none.
  std::vector<Eigen::Vector2d> circle;
  const double r = 3.0 * e;
  for (int i = 0; i < 24; ++i) {
    const double a = 2.0 * std::numbers::pi * i / 24;
    circle.emplace_back(20 + r * std::cos(a), 20 + r * std::sin(a));
  }
  EXPECT_TRUE(line_corners(chain(circle).points, true, e, {}).empty());
}

TEST(LineSteps, AClosedLineWithCornersIsProjectedFromItsFirstCornersVertex) {
  // The revolved part's body cylinder (ρ = 1.9, z ∈ [0.65, 1.3]) around its bore (ρ = 1): a
  // loop at z = 1.25, by the fillet that turns inwards, with a notch down to z = 1.0 half a turn
  // from its point 0. The dense line starts at the
  // notch's first corner; projected from point 0's vertex, the descent towards a point across
  // the hole stopped on the bore, and the whole loop followed it there (a noisy revolved
  // part's C2 circle, drawn 12 ē inside the wall). The noisy mesh: on the clean one the
  // descent happens to go round.
  const GeneratedMesh g = test::noisy_part("revolved", 0.1, 4);
  const TriMesh m = test::mesh_of(g);
  const double e = m.mean_edge_length;
  auto on_body = [](double theta, double z) {
    return Eigen::Vector3d(1.9 * std::cos(theta), 1.9 * std::sin(theta), z);
  };
  const double step = e / 1.9, notch_from = std::numbers::pi - 0.2, notch_to = std::numbers::pi + 0.2;
  std::vector<Eigen::Vector3d> pts;
  for (double t = 0.0; t < notch_from; t += step) pts.push_back(on_body(t, 1.25));
  for (double z = 1.25; z > 1.0; z -= e) pts.push_back(on_body(notch_from, z));
  for (double t = notch_from; t < notch_to; t += step) pts.push_back(on_body(t, 1.0));
  for (double z = 1.0; z < 1.25; z += e) pts.push_back(on_body(notch_to, z));
  for (double t = notch_to; t < 2.0 * std::numbers::pi - 0.5 * step; t += step) pts.push_back(on_body(t, 1.25));
  LineChain c;
  c.closed = true;
  c.points = pts;
  for (const Eigen::Vector3d& p : pts) {
    std::uint32_t nearest = 0;
    for (std::uint32_t v = 0; v < m.n_vertices(); ++v)
      if ((m.position(v) - p).squaredNorm() < (m.position(nearest) - p).squaredNorm()) nearest = v;
    c.hints.push_back(nearest);
  }
  const std::vector<std::size_t> corners = line_corners(c.points, true, e, {});
  ASSERT_EQ(corners.size(), 4u);
  EXPECT_GT(corners.front(), pts.size() / 3);  // the first corner is far from point 0
  const std::vector<Eigen::Vector3d> out = smooth_on_surface(m, c);
  ASSERT_GT(out.size(), pts.size() / 2);
  double worst = 0.0;
  for (const Eigen::Vector3d& p : out) worst = std::max(worst, std::abs(std::hypot(p.x(), p.y()) - 1.9));
  EXPECT_LT(worst, 0.5 * e);  // on the body cylinder, not on the bore 0.9 away
}

TEST(LineSteps, AGapLineMustSeparateTwoCurvatures) {
  const TriMesh m = grid(40);
  std::vector<double> normals(3 * m.n_vertices(), 0.0), k1(m.n_vertices(), 0.0);
  for (std::size_t v = 0; v < m.n_vertices(); ++v) normals[3 * v + 2] = 1.0;
  const std::vector<std::uint8_t> near_sharp(m.n_vertices(), 0);
  for (std::size_t v = 0; v < m.n_vertices(); ++v) k1[v] = m.position(v).x() > 20 ? 0.5 : 0.0;
  // Along x = 20: one side curved, the other flat: a boundary.
  std::vector<LineChain> c = {chain(run({20, 5}, {20, 35}))};
  EXPECT_EQ(drop_featureless_lines(m, normals, k1, near_sharp, c, 2.0, 0.01), 0u);
  EXPECT_EQ(c.size(), 1u);
  // Along x = 30, inside the curved half: both sides agree, no feature.
  std::vector<LineChain> d = {chain(run({30, 5}, {30, 35}))};
  EXPECT_EQ(drop_featureless_lines(m, normals, k1, near_sharp, d, 2.0, 0.01), 1u);
  EXPECT_TRUE(d.empty());
  // Sharp lines are not judged by curvature.
  std::vector<LineChain> s = {chain(run({30, 5}, {30, 35}), true)};
  EXPECT_EQ(drop_featureless_lines(m, normals, k1, near_sharp, s, 2.0, 0.01), 0u);
}

// remove_folds() on polylines of unit steps, distance 1: what a fold is and what stays.
std::vector<Eigen::Vector3d> poly(std::initializer_list<std::vector<Eigen::Vector2d>> runs) {
  std::vector<Eigen::Vector3d> out;
  for (const auto& r : runs)
    for (const auto& q : r) {
      const Eigen::Vector3d p(q.x(), q.y(), 0.0);
      if (out.empty() || (out.back() - p).norm() > 1e-9) out.push_back(p);
    }
  return out;
}

TEST(LineSteps, AHairpinAtALinesEndIsCutAtItsTip) {
  // Out along y = 0 to x = 10, then back along y = 0.4 to x = 5: the return goes, the tip stays.
  std::vector<Eigen::Vector3d> p = poly({run({0, 0}, {10, 0}), run({9.5, 0.4}, {5.5, 0.4})});
  std::vector<std::uint32_t> hints(p.size());
  for (std::size_t i = 0; i < hints.size(); ++i) hints[i] = std::uint32_t(i);
  std::array<bool, 2> cut{false, false};
  EXPECT_EQ(remove_folds(p, &hints, false, 1.0, &cut), 1u);
  ASSERT_EQ(p.size(), 11u);
  EXPECT_NEAR((p.back() - Eigen::Vector3d(10, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(hints.size(), 11u);
  EXPECT_EQ(hints.back(), 10u);
  EXPECT_FALSE(cut[0]);
  EXPECT_TRUE(cut[1]);
  // The same reversed: the line starts with the way out of the dead end and now starts at the tip.
  std::vector<Eigen::Vector3d> q = poly({run({5.5, 0.4}, {9.5, 0.4}), run({10, 0}, {0, 0})});
  EXPECT_EQ(remove_folds(q, nullptr, false, 1.0), 1u);
  ASSERT_EQ(q.size(), 11u);
  EXPECT_NEAR((q.front() - Eigen::Vector3d(10, 0, 0)).norm(), 0.0, 1e-12);
}

TEST(LineSteps, AZigZagAndAnOvershotCornerLoseTheirStepBack) {
  // Forward to x = 5, one step back to x = 4.2 beside it, forward on to x = 10.
  std::vector<Eigen::Vector3d> z = poly({run({0, 0}, {5, 0}), {{4.2, 0.3}}, run({5.5, 0.2}, {10.5, 0.2})});
  EXPECT_EQ(remove_folds(z, nullptr, false, 1.0), 1u);
  for (std::size_t i = 1; i < z.size(); ++i) EXPECT_GT(z[i].x(), z[i - 1].x()) << i;  // no step back
  // Along x to 5, past the corner to 6, back to 5.1 and up along x = 5: the corner at the tip
  // (6, 0) stays, the step back goes.
  std::vector<Eigen::Vector3d> c = poly({run({0, 0}, {6, 0}), {{5.1, 0.3}}, run({5, 1.2}, {5, 6.2})});
  const std::size_t n = c.size();
  EXPECT_EQ(remove_folds(c, nullptr, false, 1.0), 1u);
  EXPECT_EQ(c.size(), n - 1);
  EXPECT_NEAR((c[6] - Eigen::Vector3d(6, 0, 0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((c[7] - Eigen::Vector3d(5, 1.2, 0)).norm(), 0.0, 1e-12);
}

TEST(LineSteps, OutAlongABranchAndBackIsCutOutWhole) {
  // Along y = 0 to x = 5, up a branch to y = 5, back down beside it (x = 5.4), on along y = 0.
  std::vector<Eigen::Vector3d> p =
      poly({run({0, 0}, {5, 0}), run({5, 1}, {5, 5}), run({5.4, 4.5}, {5.4, 0.5}), run({6.4, 0}, {10.4, 0})});
  EXPECT_EQ(remove_folds(p, nullptr, false, 1.0), 1u);
  for (const Eigen::Vector3d& q : p) EXPECT_LT(q.y(), 1.0) << q.transpose();  // the branch is gone
  EXPECT_NEAR(p.front().x(), 0.0, 1e-12);
  EXPECT_NEAR(p.back().x(), 10.4, 1e-12);
}

TEST(LineSteps, NoFoldInStraightLinesCornersCirclesOrLoops) {
  auto unchanged = [](std::vector<Eigen::Vector3d> p, bool closed) {
    const std::vector<Eigen::Vector3d> before = p;
    EXPECT_EQ(remove_folds(p, nullptr, closed, 1.0), 0u);
    EXPECT_EQ(p, before);
  };
  unchanged(poly({run({0, 0}, {10, 0})}), false);
  unchanged(poly({run({0, 0}, {5, 0}), run({5, 0}, {5, 5})}), false);  // 90°
  // A 143° corner: its two arms lie within 1 of each other for 1.5 past it; what goes of
  // them is a point on the straight arm, and the line's shape stays.
  std::vector<Eigen::Vector3d> wedge = poly({run({0, 0}, {5, 0}), run({5, 0}, {1, 3})});
  const std::vector<Eigen::Vector3d> before = wedge;
  remove_folds(wedge, nullptr, false, 1.0);
  EXPECT_EQ(wedge.front(), before.front());
  EXPECT_EQ(wedge.back(), before.back());
  EXPECT_NE(std::find(wedge.begin(), wedge.end(), Eigen::Vector3d(5, 0, 0)), wedge.end());
  for (const Eigen::Vector3d& q : before) {
    double d = 1e9;
    for (std::size_t i = 1; i < wedge.size(); ++i) {
      const Eigen::Vector3d ab = wedge[i] - wedge[i - 1];
      const double t = std::clamp((q - wedge[i - 1]).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
      d = std::min(d, (wedge[i - 1] + t * ab - q).norm());
    }
    EXPECT_LT(d, 1e-9) << q.transpose();
  }
  // A circle of radius 2 in unit steps, open and ending 0.5 past its start (a line coming back
  // round to itself does not turn back), and a closed square.
  std::vector<Eigen::Vector3d> circle;
  for (int k = 0; k <= 13; ++k) {
    const double a = k * (2.0 * std::numbers::pi + 0.25) / 13;
    circle.emplace_back(2 * std::cos(a), 2 * std::sin(a), 0);
  }
  unchanged(circle, false);
  unchanged(poly({run({0, 0}, {5, 0}), run({5, 1}, {5, 5}), run({4, 5}, {0, 5}), run({0, 4}, {0, 1})}), true);
  // Off: distance 0.
  std::vector<Eigen::Vector3d> p = poly({run({0, 0}, {10, 0}), run({9.5, 0.4}, {5.5, 0.4})});
  EXPECT_EQ(remove_folds(p, nullptr, false, 0.0), 0u);
}

}  // namespace
}  // namespace fl
