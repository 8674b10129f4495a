#pragma once
//! \file curvature.h
//! \brief Principal curvatures from the normal tensor's eigenvectors, the paper's Eq. (4).
#include <cstdint>
#include <span>
#include <vector>

#include "featurelines/normal_tensor.h"
#include "featurelines/saliency.h"

namespace fl {

struct CurvatureParams {
  //! Neighbourhood of the least-squares normal gradient: 1-ring on CAD data, 2-ring on noisy.
  int ring = 1;
  //! Leave crease/corner neighbours out of the fit of a surface vertex (their E1 is a bisector
  //! of two faces, not a surface normal: method-notes §2). A vertex whose fit had to drop such a
  //! neighbour is flagged in Curvatures::near_sharp.
  bool exclude_sharp_neighbours = true;
};

//! Per-vertex principal curvatures. Convention: |k1| ≥ |k2|; positive = convex with respect to
//! the outward normal (a sphere of radius R has k1 = k2 = +1/R, an inside-out one −1/R).
struct Curvatures {
  std::vector<double> k1, k2;  //!< #V, 1/length
  //! 3·#V unit tangent directions of k1 and k2 (d2 = E1 × d1). For surface vertices these are
  //! the shape operator's eigenvectors; for crease and corner vertices (whose curvature is not
  //! defined) they are the tensor's E2 and E3 (E3 = the crease tangent).
  std::vector<double> d1, d2;
  //! #V: 1 if the fit had fewer than two independent neighbour directions (k set to 0).
  std::vector<std::uint8_t> degenerate;
  //! #V: 1 if the vertex is not surface, or a neighbour in its ring is (the estimate measures
  //! the crease rather than the surface there; detection C1–C3 ignores such values).
  std::vector<std::uint8_t> near_sharp;
  std::size_t n_degenerate = 0;
};

//! \brief Eq. (4): S = (E2 E3)ᵀ ∇E1ᵀ (E2 E3), with the normal gradient from least squares over
//! the ring, ∇Nᵀ = R Wᵀ (W Wᵀ)⁻¹ of ref. [4] including the condition ∇Nᵀ·N = 0, then
//! symmetrised; k1, k2 its eigenvalues ordered by magnitude. Parallel over vertices.
//! \param ring the params.ring-ring adjacency (ring_adjacency(mesh, params.ring)), shared with
//! the other stages that use the same neighbourhood.
Curvatures principal_curvatures(const TriMesh& mesh, const RingAdjacency& ring,
                                const TensorFrames& frames,
                                const std::vector<Saliency>& saliency,
                                const CurvatureParams& params = {});

//! \brief principal_curvatures() without a stored ring adjacency: each vertex's params.ring-ring
//! is gathered by k_ring() when the pass reaches it (the members ring_adjacency() stores, in the
//! same order), so the values are the same. For a ring no other stage reads, this saves its CSR
//! (the 3-ring of the noisy path's reported estimate: ~240 MB at 1.66M vertices) and the two
//! passes that build it.
Curvatures principal_curvatures(const TriMesh& mesh, const TensorFrames& frames,
                                const std::vector<Saliency>& saliency, const CurvatureParams& params);

//! \brief principal_curvatures() on the listed vertices only, compactly: entry i of the result
//! belongs to vertices[i] and holds the same values as the whole pass's entry vertices[i]. The
//! frames are compact too: entry j belongs to frame_vertices[j] (sorted, unique; it must hold
//! every listed vertex and its ring members, as decompose_tensors() on that list returns them).
//! The noisy path's localisation estimate is needed only around the C1 points.
//! \throw InvalidInput if a needed frame is missing.
Curvatures principal_curvatures(const TriMesh& mesh, const RingAdjacency& ring,
                                const TensorFrames& frames,
                                std::span<const std::uint32_t> frame_vertices,
                                const std::vector<Saliency>& saliency,
                                const CurvatureParams& params,
                                std::span<const std::uint32_t> vertices);

//! Meyer et al.'s discrete operators (ref. [16]): cotangent mean curvature and angle-deficit
//! Gaussian curvature over the mixed area; the baseline of the paper's Table 2. H is signed
//! positive for convex (outward normals). Boundary vertices get H = K = 0.
struct MeyerCurvatures {
  std::vector<double> mean, gaussian;
};
MeyerCurvatures meyer_curvatures(const TriMesh& mesh);

}  // namespace fl
