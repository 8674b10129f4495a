#pragma once
//! \file tracing.h
//! \brief Line creation of the paper's §3.3: representative points, tracing along ±E3, chains
//! split by kind, joined through corners, closed loops; then the whole-line steps of
//! line_steps.h (bridges, junctions, duplicates, featureless lines), spur removal, smoothing.
#include <vector>

#include "featurelines/detection.h"
#include "featurelines/line_steps.h"
#include "featurelines/lines.h"

namespace fl {

struct TracingParams {
  //! Radius of the centroid of §3.3 ("its 2- or 3-ring"), in rings, 1..4. Larger = smoother,
  //! sparser representative points.
  int centroid_ring = 2;
  //! Points farther than this from the seed point (after recentring), in ē, are not averaged
  //! into its representative even inside the centroid ring (> 0).
  double max_gather = 1.5;
  //! Longest link between two representative points, in mean edge lengths ē (> 0). Larger =
  //! bridges bigger holes in a band of points, at the risk of joining parallel lines.
  double max_link = 3.5;
  //! Longest link between two C1 (non-sharp) representatives, in ē; 0 = max_link. The noisy
  //! path sets 5: its C1 bands have holes a few edges long where noise pushed the estimate
  //! under a test, while its sharp bands are dense (a longer C0 reach cut the cube's corners).
  double max_link_c1 = 0.0;
  //! Half-angle of the cone around ±E3 in which the next representative is searched, degrees.
  double link_angle_deg = 40.0;
  //! Chains shorter than this (in ē) are spurs and dropped; closed loops are always kept.
  double min_length = 4.0;
  //! Runs of fewer representative points than this take the kind of their neighbours before
  //! a chain is split where its kind changes (a flickering kind is noise, not a new line).
  int min_kind_run = 3;
  //! Spacing of the interpolated C1 lines (centripetal Catmull–Rom), in ē (> 0).
  double resample_spacing = 1.0;
  //! Move C1 gap points across the band to where |k1| reaches half of the fillet's plateau
  //! (the centre of a blurred curvature step; method-notes §5). Off = the literal points.
  bool recentre_gap_points = true;
  //! C0 points are their own representatives and C0 lines run through the crease vertices
  //! (on CAD tessellations the mesh edges are the sharp edges). Off (the --noisy path): sharp
  //! points are averaged like the others, since a noisy crease is a band, not a vertex row.
  bool sharp_on_vertices = true;
  //! With sharp_on_vertices: two C0 vertices joined by a mesh edge whose faces turn by more than
  //! this angle (degrees; the CLI and Python set it to --crease-angle unless it is given itself, parameters.h) are linked, whatever
  //! the edge's length and the vertices' E3 (long CAD triangles; junctions of several sharp
  //! edges, where E3 is an average). 0 = off.
  double sharp_edge_link_angle_deg = 45.0;
  //! A C1 line's (any non-sharp line: gap, orthogonal or sign) open end that points at a sharp
  //! (C0) line within this distance (in ē, inside a 30° cone, crossing it at more than 30°) is
  //! extended onto it, so fillet boundaries meet the sharp edges they run into
  //! (near a crease the curvature is not measured and the points stop about two rings short).
  //! 0 = off.
  double junction_reach = 6.0;
  //! Bridge holes between chain ends by direction continuity (bridge_gaps(), line_steps.h).
  bool bridge_gaps = true;
  BridgeParams bridge;
  //! An open end that runs into another line of its class within this reach (ē) ends on it
  //! (connect_ends_to_lines()). 0 = off.
  double end_reach = 4.0;
  //! Parallel duplicates closer than this (ē) to a longer line of their class are cut out
  //! (remove_parallel_duplicates()). 0 = off.
  double duplicate_distance = 1.25;
  //! A C1 gap line beside an inflection line within this distance (ē) is cut out as the
  //! smoothed |k1| valley of the inflection (remove_parallel_duplicates()). 0 = off (default on
  //! both paths): a convex and a concave fillet either side of a narrow strip are two real
  //! boundaries beside a spurious sign line (revolved part, resolution 12: recall 1.00 → 0.86),
  //! and on the noisy inflection part 2 ē cost sign recall 0.85 → 0.83 for kind 0.975 → 0.98.
  double flank_distance = 0.0;
  //! A C1 gap line whose two sides' median |k1| differ by less than this factor is removed
  //! (drop_featureless_lines()). 0 = off (the CAD path: its estimates are noise-free); the
  //! noisy path sets 2 (= e, the gap ratio of C1).
  double min_side_ratio = 0.0;
  //! Smoothing of the emitted polylines (its spacing is resample_spacing).
  LineSmoothingParams smoothing;
};

struct TracingResult {
  std::vector<FeatureLine> lines;
  std::size_t n_representatives = 0;
  std::size_t n_spurs_dropped = 0;
  std::size_t n_junctions = 0;  //!< line ends extended onto another line (or a sharp line)
  std::size_t n_bridges = 0;    //!< holes bridged between chain ends
  std::size_t n_duplicates_removed = 0;  //!< parallel duplicate runs cut out
  std::size_t n_featureless_removed = 0;  //!< C1 gap lines whose two sides agree
};

//! \brief Builds the feature lines from the detected points (DetectionResult::feature).
//! C0 lines follow the crease vertices themselves (mesh edges, no interpolation); C1 lines are
//! interpolated through the centroids of their band and projected onto the surface.
//! \param localisation optional curvatures used only to recentre C1 gap points (the noisy path
//! passes a less-smoothed estimate: detect at the coarse scale, localise at the fine one). Only
//! its k1, near_sharp and degenerate are read, at localisation_vertices().
TracingResult trace_lines(const TriMesh& mesh, const TensorFrames& frames,
                          const std::vector<Saliency>& saliency, const Curvatures& curvature,
                          const DetectionResult& detection, const TracingParams& params = {},
                          const Curvatures* localisation = nullptr);

//! \brief The vertices whose \p localisation curvatures trace_lines() may read with these
//! arguments: the recentred C1 gap points and their profiles across the band (sorted, unique).
//! Computing the localisation estimate on these alone gives the same lines.
std::vector<std::uint32_t> localisation_vertices(const TriMesh& mesh, const TensorFrames& frames,
                                                 const Curvatures& curvature,
                                                 const DetectionResult& detection,
                                                 const TracingParams& params = {});

//! Closest point on the mesh to \p point, searching the faces around the vertex nearest to it,
//! found by greedy descent from \p hint. Returns the point; \p vertex receives the nearest vertex.
Eigen::Vector3d project_to_mesh(const TriMesh& mesh, const Eigen::Vector3d& point,
                                std::uint32_t hint, std::uint32_t* vertex = nullptr);

}  // namespace fl
