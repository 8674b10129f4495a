#pragma once
//! \file shallow_creases.h
//! \brief CAD path: creases of 15–45° (chamfers, drafts) that Eq. (2) with φ = 45° misses, told
//! apart from the facets of a coarsely tessellated round (docs/method.md, "Shallow creases").
#include <cstdint>
#include <vector>

#include "featurelines/mesh.h"

namespace fl {

struct ShallowCreaseParams {
  //! Edges whose faces turn by at least this angle (degrees) and at most max_angle_deg are
  //! candidates. 15°: the shallowest chamfers and drafts of the ABC models (issue 12); 0 = off.
  double min_angle_deg = 15.0;
  //! Steeper edges are the crease angle's (sharp_edge_directions()); the pipeline sets φ here.
  double max_angle_deg = 45.0;
  //! A parallel edge one face across (through the face's third vertex, within
  //! parallel_angle_deg of the edge) that turns the same way by at least this fraction of the
  //! edge's angle continues a run of turns, as on a tessellated cylinder or fillet. 1/3: the
  //! end facets of a round inscribed in its arc turn by half as much as the inner ones (a 90°
  //! fillet in three facets turns 15°, 30°, 30°, 15°), so 1/2 sat exactly on that ratio.
  double run_fraction = 1.0 / 3.0;
  double parallel_angle_deg = 30.0;
  //! An edge in a run of this many parallel turns or more (counted across the band, both ways)
  //! is a facet of a round, not a crease. 3: a chamfer is a run of two (its two creases), the
  //! facets of a round of three or more segments are all in runs of three or more.
  int round_run = 3;
  //! Flat sides: around one end of the edge at least, every face's normal lies within this
  //! fraction of the edge's angle of f0's or f1's normal (0 = no test). Beside a bump of a
  //! scanned surface the faces turn every way by a good part of the angle (rocker arm).
  double side_spread_fraction = 0.5;
  //! One verdict per line: the in-range edges that continue each other form a line, and where
  //! at least this share of its edges are facets of a round (runs of round_run), none of its
  //! edges is a crease (a fillet tessellated one facet across in places and three in others).
  double round_share = 0.2;
  //! Round boundaries by face turns (CAD path, docs/method.md "Round boundaries by face turns"):
  //! an edge turning by at least this angle (degrees) and at most max_angle_deg is a C1
  //! boundary where a round goes on on one side (a parallel edge one face across turning the
  //! same way, by run_fraction of the edge's angle up to max_angle_deg) and the other side is
  //! flat (every face around that face's third vertex within boundary_flat_fraction of the
  //! edge's angle of it). 8°: a round's end edge turns by about half its facet angle, ē/(2r), so
  //! rounds of radius up to about 3.6 ē, where the 1-ring fits have too few vertices across;
  //! 0 = off.
  double boundary_min_angle_deg = 8.0;
  double boundary_flat_fraction = 0.02;
  //! Also beside a one-row strip ending at a crease (a parallel edge one face across steeper
  //! than max_angle_deg): a boundary where the edge turns by at most this fraction of the
  //! round's next edge (a CAD tessellation inscribes the facets with vertices on the tangent
  //! line, so a round's end edge turns half as much as its inner ones, and a facet of the round
  //! beside a crease as much). 0 = off (default: measured to add lines on the crank; docs/method.md).
  double boundary_half_turn = 0.0;
};

//! Round boundaries (ShallowCreaseParams::boundary_min_angle_deg): per vertex, the unit
//! direction of its boundary edges (sign-aligned and averaged), zero where none (3·#V), and the
//! round's sense there (+1 convex, −1 concave, 0 none; #V). Parallel.
struct RoundBoundaries {
  std::vector<double> direction;
  std::vector<std::int8_t> convexity;
};
RoundBoundaries round_boundaries(const TriMesh& mesh, const FaceGeometry& faces, const ShallowCreaseParams& params = {});

//! Per vertex, the unit direction of the shallow-crease edges through it (sign-aligned and
//! averaged, as sharp_edge_directions()), zero where there is none. 3·#V. Parallel. An edge
//! is dropped where its line is a round's (round_share), and counts only where both its ends continue the line (another shallow-crease edge, a sharp
//! edge steeper than max_angle_deg, or an open boundary there): hysteresis along the line.
std::vector<double> shallow_crease_directions(const TriMesh& mesh, const FaceGeometry& faces,
                                              const ShallowCreaseParams& params = {});

//! The CAD path's crease-edge directions: per vertex, the sharp edges' direction
//! (sharp_edge_directions() with \p crease_angle_deg) where it has any, else its shallow
//! creases' (shallow_crease_directions() with max_angle_deg = \p crease_angle_deg), else zero.
//! 3·#V. The same values as those two merged, from one pass over every vertex's edges (both
//! read the same faces and normals, which at 3.3M faces cost more than the arithmetic).
std::vector<double> crease_edge_directions(const TriMesh& mesh, const FaceGeometry& faces,
                                           double crease_angle_deg, const ShallowCreaseParams& params = {});

}  // namespace fl
