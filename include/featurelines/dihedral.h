#pragma once
//! \file dihedral.h
//! \brief The dihedral-angle baseline (what CGAL's detect_sharp_edges or MeshLab's crease
//! selection do): edges whose face normals turn by more than a threshold, chained into lines.
//! It is the yardstick for the C1 lines that the paper's method adds; it sees no fillet boundary.
#include <vector>

#include "featurelines/lines.h"
#include "featurelines/mesh.h"

namespace fl {

struct DihedralParams {
  //! Edges whose two face normals differ by more than this angle (degrees, (0, 180)) are sharp.
  double angle_deg = 45.0;
  //! Open chains shorter than this (in ē) are dropped, as in TracingParams::min_length.
  double min_length = 4.0;
};

//! Sharp edges chained at vertices where exactly two sharp edges meet (elsewhere a chain ends);
//! every line is C0, cause "sharp", kind convex or concave by the majority of its edges.
std::vector<FeatureLine> dihedral_lines(const TriMesh& mesh, const DihedralParams& params = {});

//! Per vertex, the unit direction of the sharp edges through it (edges whose face normals turn
//! by more than \p angle_deg; directions sign-aligned and averaged), or zero where there is none.
//! 3·#V. Used by the CAD path to make C0 cover every sharp edge (docs/method.md).
std::vector<double> sharp_edge_directions(const TriMesh& mesh, const FaceGeometry& faces,
                                          double angle_deg);

}  // namespace fl
