#pragma once
//! \file reorder.h
//! \brief A locality order of a mesh's vertices and faces, the mesh in that order, and the way
//! back: extract() runs every stage on the reordered mesh and returns its results in the input's
//! order (ExtractParams::reorder).
//!
//! Why: a mesh made by a tool (subdivision, a scanner's merge, a CAD exporter) often numbers
//! its vertices so that a vertex's rings are spread over the whole index range; every stage
//! then gathers its neighbours from all over memory (3.3M faces of subdivided fandisk: 2-ring
//! smoothing 1.7× slower than in grid order). In a space-filling-curve order a vertex's rings
//! lie mostly in the same few pages.
#include <cstdint>
#include <vector>

#include "featurelines/mesh.h"

namespace fl {

//! A window of 2^16 vertices holds their positions (1.5 MB) and tensors (3 MB) in the caches of
//! the machines we measure on: edges within it are cheap to follow, edges beyond it miss.
inline constexpr std::uint32_t kReorderWindow = 1u << 16;
//! needs_reorder() reorders above this fraction of far edges: between the semi-local orders
//! where reordering was measured neutral (≤ 0.50) and a random numbering (0.92), where it pays.
inline constexpr double kReorderFarFraction = 0.7;

struct SegmentationResult;
struct ExtractResult;

//! A permutation of the vertices and of the faces, both ways. The restore functions read only
//! vertex_new and face_new (extract() frees the other two once the mesh is rebuilt).
struct MeshOrder {
  std::vector<std::uint32_t> vertex_old;  //!< #V: new index → input index
  std::vector<std::uint32_t> vertex_new;  //!< #V: input index → new index
  std::vector<std::uint32_t> face_old;    //!< #F: new index → input index
  std::vector<std::uint32_t> face_new;    //!< #F: input index → new index
};

//! \brief The fraction of the faces' edges (u, v) whose ends are more than \p window indices
//! apart: how scattered a face's corners are in memory. At 3.3M faces: 0.0004 for the generated
//! sample's grid order, 0.50 for fandisk subdivided four times (each level's midpoints come
//! after the older vertices), 0.92 for a random numbering (1 − 2·window/#V); 0 when the mesh
//! has no more than \p window vertices.
//! Parallel, exact integer counts (no dependence on the thread count).
double far_edge_fraction(const std::vector<std::uint32_t>& triangles, std::size_t n_vertices,
                         std::uint32_t window = kReorderWindow);

//! \brief ExtractParams::reorder's automatic rule: reorder when more than kReorderFarFraction of
//! the edges are far (far_edge_fraction()). Measured (docs/performance.md, "Vertex orders"):
//! the reorder costs about as much as it saves on semi-local orders (fandisk subdivided four
//! times: 0.93× / 1.02× on the CAD / noisy path; a grid order: 0.5–0.8×) and pays on scrambled
//! ones (a shuffled 3.3M sample: 1.5× / 2.6×). Thresholds: kReorderWindow, kReorderFarFraction.
bool needs_reorder(const TriMesh& mesh);

//! \brief The locality order: vertices by the Morton (Z-order) code of their position,
//! quantised to 2^21 cells per axis of the bounding cube, ties broken by the position itself,
//! then by input index; faces by the new indices of their corners (smallest first, then the
//! other two in the face's own cyclic order). The order depends only on the positions and on
//! each face's cyclic corner order, not on how the input numbers them: a vertex- or
//! face-shuffled copy of a mesh gets the same reordered mesh. Parallel (TBB), and the same for
//! any thread count (strict total orders).
MeshOrder locality_order(const TriMesh& mesh);

//! \brief The mesh in \p order: positions and triangles permuted (each face keeps its corner
//! order) and the adjacency, boundary flags, components and ē rebuilt exactly as build_mesh()
//! builds them for these arrays (faces around a vertex and 1-rings sorted by new index,
//! components labelled in new vertex order, ē summed in new vertex order). The report is copied.
//! Parallel; much cheaper than build_mesh() (no validation, no duplicate search).
TriMesh reordered_mesh(const TriMesh& mesh, const MeshOrder& order);

//! \brief Puts a per-vertex array of \p stride values per vertex, indexed by new vertex, back in
//! input order (entry v ← entry vertex_new[v]). Empty arrays stay empty.
//! \throw std::logic_error if the size is neither 0 nor stride·#V.
template <class T>
void restore_vertex_order(std::vector<T>& values, const MeshOrder& order, std::size_t stride = 1);

//! \brief face_region back in input face order, and the regions renumbered so that ids are
//! again ordered by the first face in input order (Region::id, neighbours (re-sorted by id),
//! fillet and chamfer sides).
void restore_face_order(SegmentationResult& segmentation, const MeshOrder& order);

//! \brief Every per-vertex and per-face array of an extract() result computed on the reordered
//! mesh, back in input order (frames, saliency, curvatures, detection, segmentation). The lines
//! hold positions only and need nothing. A new per-vertex field of ExtractResult must be added
//! here.
void restore_input_order(ExtractResult& result, const MeshOrder& order);

}  // namespace fl
