#pragma once
//! \file tensor_smoothing.h
//! \brief Anisotropic smoothing of the normal tensors, the paper's Eq. (5). Vertices never move.
#include <vector>

#include "featurelines/mesh.h"

namespace fl {

struct SmoothingParams {
  //! t of Eq. (5): number of Jacobi iterations, ≥ 0. The paper uses 10 ("enough for the error
  //! convergence"). More = smoother normals, wider feature bands.
  int iterations = 10;
  //! Neighbourhood of Eq. (5): the r-ring, 1..4. The paper's default is 2 for noisy data.
  int ring = 2;
  //! Floor of the anisotropic length l_A, as a fraction of the edge length l (unitless, > 0).
  //! On a clean plane l_A = 0 for every tangent edge and the weight l·l⊥/l_A is infinite; the
  //! floor caps the ratio between along-surface and across-crease weights at about 0.5/floor.
  double min_anisotropic_ratio = 0.02;
};

//! \brief Runs Eq. (5) in place on the 6·#V tensors: A ← A + Σ w (A' − A) / Σ w over the r-ring,
//! w = l·l⊥ / l_A, l = |V'−V|, l⊥ its length projected on the tangent plane at V (normal = the
//! dominant eigenvector of the current A, refined by power iteration from \p orientation),
//! l_A = sqrt(dᵀ (A+A')/2 d). Deterministic; parallel over vertices; polls cancellation.
//! \param ring the params.ring-ring adjacency (ring_adjacency(mesh, params.ring)).
void smooth_tensors(const TriMesh& mesh, const RingAdjacency& ring, std::vector<double>& tensors,
                    const std::vector<double>& orientation, const SmoothingParams& params = {});

//! The buffers smooth_tensors() works in (the next iterate and the refined normals: 9·#V
//! doubles). A caller that smooths in segments keeps one, so that each segment reuses the
//! memory instead of faulting in fresh pages (120 MB at 1.66M vertices).
struct SmoothingWorkspace {
  std::vector<double> next, normals;
};

//! \brief smooth_tensors() in \p workspace's buffers. The same result: every call starts its
//! normals from \p orientation again.
void smooth_tensors(const TriMesh& mesh, const RingAdjacency& ring, std::vector<double>& tensors,
                    const std::vector<double>& orientation, const SmoothingParams& params,
                    SmoothingWorkspace& workspace);

}  // namespace fl
