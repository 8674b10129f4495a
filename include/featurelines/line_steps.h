#pragma once
//! \file line_steps.h
//! \brief The named steps of line creation after the representatives are chained (§3.3 and
//! issue 10): bridging holes, connecting ends to junctions and corners, removing parallel
//! duplicates, smoothing and resampling on the surface. Each works on plain polylines
//! (LineChain) and is tested alone; trace_lines() is the driver that calls them in order.
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <vector>

#include "featurelines/lines.h"
#include "featurelines/mesh.h"

namespace fl {

//! A chain of line points between the representative stage and the emitted FeatureLine.
struct LineChain {
  std::vector<Eigen::Vector3d> points;
  //! Per point: a mesh vertex near it (the start of the projection's descent).
  std::vector<std::uint32_t> hints;
  bool c0 = false;
  LineKind kind = LineKind::convex;
  //! Points per condition (sharp, gap, orthogonal, sign) that went into the chain.
  std::array<std::size_t, 4> votes{};
  bool closed = false;
  //! End 0 / end 1 sits on a corner or a junction: smoothing keeps it, bridging ignores it.
  std::array<bool, 2> end_fixed{false, false};
  //! The points are mesh vertices of a sharp edge (CAD path): exact, never smoothed or moved.
  bool on_vertices = false;
  //! Every segment is a sharp mesh edge (CAD path), see trace_lines() on short pieces.
  bool sharp_edges_only = false;
  //! Line direction of a one-point chain (unit); unused otherwise.
  Eigen::Vector3d direction = Eigen::Vector3d::Zero();
};

//! Length of the chain's polyline (with the closing segment when closed).
double chain_length(const LineChain& chain);

struct BridgeParams {
  //! Longest hole bridged between two ends of C0 / C1 chains, in ē (> 0). Holes come from
  //! noise pushing a few band vertices under a test; a longer reach joins more but risks
  //! joining two features that merely line up.
  double reach_c0 = 6.0;
  double reach_c1 = 8.0;
  //! Largest angle (degrees) between an end's outward tangent and the chord to the other end
  //! for a straight bridge.
  double straight_angle_deg = 30.0;
  //! A straight bridge between C0 ends may also bend: one end within straight_angle_deg of the
  //! chord and close to it, the other's tangent within this angle (degrees) of the chord and of
  //! the first's. 0 = off (the CAD path: its sharp lines run on mesh edges, and on ABC 00000026
  //! the bends re-cut pieces into 6 more lines); the noisy path sets 40.
  double bend_angle_deg = 0.0;
  //! An offset bridge between C1 ends: parallel tangents (within 20°), each end looking at the
  //! other (within 45°), the other end up to this far (ē) off its tangent line — two pieces of
  //! one noisy fillet boundary, each drifted to one side of the band. 0 = off (the CAD path);
  //! the noisy path sets 2.5.
  double offset_lateral = 0.0;
  //! Largest turn (degrees) between the two ends' tangents of a bridge around a corner (the
  //! rounded corner of a fillet loop turns by 90°: its isotropic patch has no points).
  double max_turn_deg = 100.0;
  //! Arclength over which an end's tangent is measured, in ē.
  double tangent_length = 3.0;
  //! Both chains of a bridge around a corner must be at least this long, in ē (the paper's
  //! spur length: shorter bits are noise on a blended corner patch, and their tangents are not
  //! measured).
  double corner_min_length = 4.0;
  //! An end whose last points, within this arclength (ē), turn off the straight line before
  //! them (a line run on onto a blended corner patch) is also offered cut back to where it left
  //! that line, with the line's direction. 0 = off.
  double hook_length = 4.0;
  //! Largest hole (ē) between two C1 ends joined whatever their tangents say, and the small
  //! corner hole of the corner rule (a fillet loop's blended corner, where the last points hook
  //! or stop beside the other end). The noisy path sets 2.5, where its C1 bridges also keep the
  //! surface normal (TracingParams::c1_normal_turn_deg), which keeps them off the next face's
  //! loop: the 0.3 ē rounded box's corners were left open 2.2-2.5 ē wide.
  double snap_hole = 2.0;
  //! Passes over the ends: each pass joins what the chains' lengths before it allow, the next
  //! pass sees the joined chains. Stops early when a pass joins nothing.
  int max_passes = 4;
};

//! \brief Joins open chain ends across holes, by direction continuity, not distance alone:
//! two ends of the same class (C0 / C1) and kind are joined when the other end lies ahead of
//! each (straight: within straight_angle_deg of the chord, little lateral offset; or around a
//! corner: the two tangent rays meet ahead of both ends within reach). Pairs are taken best
//! first (shortest, straightest), each end once; a chain whose two ends join is closed.
//! A bridge around a corner gets the corner point (where the rays meet; the boundary of a flat
//! face between blends is a polygon). Every bridge must run on the surface (its midpoint or
//! corner point within ½ ē plus a share of its length of the mesh). Then C1 ends still free are
//! snapped by a chord, nearest first: within 2 ē unless an end turns back from the other (also
//! from the end cut back over up to 2.5 ē of its chain, which closes a loop whose end ran past
//! its start), or within 3.5 ē where both ends look at each other and their angles to the chord
//! add up to their turn (≤ 120°); no snap closes a loop under 16 ē (docs/method.md, §3.3 step 7).
//! With \p normals (3·#V unit surface normals, sign-free) and \p max_normal_turn_deg > 0, two
//! C1 ends are bridged only where the normals at their last points (LineChain::hints) differ
//! by at most that angle (TracingParams::c1_normal_turn_deg).
//! \return the number of bridges.
std::size_t bridge_gaps(const TriMesh& mesh, std::vector<LineChain>& chains, double mean_edge_length,
                        const BridgeParams& params = {}, const std::vector<double>* normals = nullptr,
                        double max_normal_turn_deg = 0.0);

//! \brief An open end that runs into another line of its class (a T-junction, the third edge at
//! a cube's corner) within \p reach ē ahead (30° cone) is extended onto that line's nearest point
//! and marked fixed. \return the number of ends extended.
std::size_t connect_ends_to_lines(const TriMesh& mesh, std::vector<LineChain>& chains, double mean_edge_length,
                                  double reach = 4.0);

//! \brief An unresolved band: two C1 gap lines of one kind, each at least 10 ē long and the
//! shorter at least half the longer, running parallel (30°) at more than \p min_separation and
//! at most \p max_separation ē apart along at least 60 % of the shorter, are the two flanks of
//! one band narrower than the smoothing blur (at 0.3 ē, the noisy revolved part's 45° rim
//! reads as two fillet boundaries 2.3 ē apart, one on either side of it): they become one line
//! on the band's middle — the longer line's points moved halfway to the shorter one and
//! projected onto the surface, the shorter one's run beside it removed (its pieces beyond
//! kept when ≥ 2 ē). \return the bands merged.
std::size_t merge_unresolved_bands(const TriMesh& mesh, std::vector<LineChain>& chains, double mean_edge_length,
                                   double min_separation, double max_separation);

//! \brief Crease branches: a C0 piece shorter than 10 ē with at least 80 % of its points within
//! \p distance ē of a longer C0 line (either kind) is removed. A noisy crease band is several
//! points wide; the spanning tree that links its points (TracingParams::crease_tree_links)
//! leaves side branches that run beside the line 1.25-1.5 ē off, past the duplicate distance,
//! and the band's concave flank beside a convex crease reads as a short concave piece.
//! Pieces are taken shortest first against the lines not removed. \return the pieces removed.
std::size_t drop_crease_branches(std::vector<LineChain>& chains, double mean_edge_length, double distance);

//! \brief Folds: where a polyline turns back (by more than 120°) and runs back along itself
//! (its points within \p distance of the polyline before the tip, the last 1.5·distance of
//! arclength not counted), the doubled stretch is cut out. A return to the line's end is a dead
//! end: it goes, the way out stays up to the tip (and a line that starts with the way out of a
//! dead end starts at the tip; one that is nothing but the fold keeps its longer arm). Inside
//! the line, a step back (a return of at most 3·distance) goes and the tip stays: a corner
//! overshot keeps its tip as the corner, a zigzag runs on from it; a longer return is out
//! along a branch and back, and both arms go. A noisy crease band is several points wide, and
//! its chain can run up one flank and back down the other, or step back a point between two
//! joined pieces; the smoothed line kept the hairpin (fandisk_noisy0.3: 13 of 39 lines, 28 ē
//! run twice). A closed polyline has no ends to cut. \p hints (per point, may be null or
//! empty) are cut with the points; \p ends_cut (may be null) is set for an end cut. Keeps at
//! least two points. \return the folds cut.
std::size_t remove_folds(std::vector<Eigen::Vector3d>& points, std::vector<std::uint32_t>* hints, bool closed,
                         double distance, std::array<bool, 2>* ends_cut = nullptr);

//! \brief Parallel duplicates: a run of a chain that lies within \p distance ē of a longer chain
//! of the same class and runs parallel to it (30°) for at least \p min_run ē is cut out (two rows
//! of representatives in one band become one line). Crossings are kept (not parallel).
//! Chains are split around the removed runs; pieces shorter than 1 ē are dropped. A C1 gap
//! line beside an inflection line within \p flank_distance ē is cut out the same way (the
//! smoothed |k1| valley of an inflection reads as two fillet boundaries beside it). First, a
//! sign line lying (≥ 80 %) along a gap line twice its length, inside that line's length, is
//! removed: the flat side of a round read as a sign change. \return the runs and lines removed.
std::size_t remove_parallel_duplicates(std::vector<LineChain>& chains, double mean_edge_length,
                                       double distance = 1.25, double min_run = 2.0,
                                       double flank_distance = 0.0);

//! \brief A C1 gap line must separate two different curvatures *along its whole length*: the
//! medians over the line of |k1| beside it, on the surface, must differ by \p min_ratio (with
//! \p flat, in 1/length, added to both): on the higher side the larger of the values 1.5 ē and
//! 3 ē away (a narrow fillet), on the lower side the value 3 ē away (past the blur of the step).
//! Noise on a smooth surface (a scanned handle) makes short gap bands whose sides agree; a
//! fillet boundary's sides differ by e or more. Lines that fail are removed.
//! \param normals, k1, near_sharp per-vertex (3·#V, #V, #V); values at near-sharp vertices
//! are not read. \return the number of lines removed.
std::size_t drop_featureless_lines(const TriMesh& mesh, const std::vector<double>& normals,
                                   const std::vector<double>& k1,
                                   const std::vector<std::uint8_t>& near_sharp,
                                   std::vector<LineChain>& chains, double min_ratio, double flat);

//! \brief Whether emit_lines() drops an open chain as a spur: shorter than \p min_length ē,
//! unless a C1 chain with both ends fixed on other lines and at least \p short_c1_length ē
//! (0 = no such exception). Closed chains are never spurs.
bool is_spur(const LineChain& chain, double mean_edge_length, double min_length, double short_c1_length);

//! \brief Two open chains of one class, kind and cause whose ends sit on the same point, with
//! no other line's end there, become one chain (an end meeting its own chain's other end closes
//! it). Spurs (is_spur()) do not count: a corner or a junction where three pieces met, of which
//! one is a spur to be dropped, is a point inside a line, not a junction. Chains entirely of
//! sharp mesh edges (CAD path) count but are not joined: a short one may be kept after the
//! others are emitted. \return the number of joins.
std::size_t join_at_shared_ends(std::vector<LineChain>& chains, double mean_edge_length, double min_length,
                                double short_c1_length);

struct LineSmoothingParams {
  //! Taubin λ|μ passes over the points (no shrinkage of curved lines). 0 = off.
  int iterations = 6;
  //! No point moves farther than this from where it was, in ē (keeps the line on its feature).
  double max_displacement = 0.75;
  //! Output spacing, in ē (> 0).
  double spacing = 1.0;
  //! A point where the line turns by more than this (degrees) between the chords to the points
  //! corner_reach before and after it, and most of it within half that reach, is a corner: it
  //! stays, and the line is interpolated piecewise between corners. 0 = off.
  double corner_angle_deg = 45.0;
  //! Reach of the corner test, in ē.
  double corner_reach = 2.0;
};

//! The corners of a line's points (line_corners() of smooth_on_surface()): indices, sorted.
std::vector<std::size_t> line_corners(const std::vector<Eigen::Vector3d>& pts, bool closed, double ebar,
                                      const LineSmoothingParams& params);

//! \brief Smooths a chain (fixed ends and on_vertices chains stay), interpolates it by
//! centripetal Catmull–Rom, resamples at params.spacing·ē and projects every point onto the
//! mesh (closest point on the faces around the nearest vertex). \return the new points.
std::vector<Eigen::Vector3d> smooth_on_surface(const TriMesh& mesh, const LineChain& chain,
                                               const LineSmoothingParams& params = {});

}  // namespace fl
