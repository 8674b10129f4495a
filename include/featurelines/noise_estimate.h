#pragma once
//! \file noise_estimate.h
//! \brief How noisy is a mesh? A robust estimate of the vertex noise from the data alone, and the
//! rule of `--mode auto` that turns it into a path (CAD or noisy) and a smoothing scale.
//!
//! The estimate: at sampled vertices, a quadric height field z = ax² + bxy + cy² + dx + ey + f
//! is fitted by least squares to the vertex and its 2-ring, in the frame of the points' own
//! principal plane. A smooth surface is a quadric to second order, so on a clean mesh the
//! residual is (nearly) zero whatever the curvature, and on a noisy one RSS/(n − 6) is an
//! unbiased estimate of the variance of the height noise. Features (creases, curvature steps)
//! are not quadrics and inflate the residual there, so the estimate is a low quantile of the
//! per-vertex variances, divided by the quantile the χ² law gives for pure noise: features and
//! a few outliers cover fewer vertices than the quantile leaves out (docs/method.md, "Mode
//! auto"). On a coarse clean tessellation of a free-form surface (no flat part, no quadric
//! piece) the surface's third-order terms leak into every quadric's residual; a cubic fit over
//! the same points absorbs them. Where the quadric residual is mostly such geometry (its
//! variance ≥ geometry_ratio × the cubic's at the flattest vertices) the cubics' quantile is
//! the estimate; noise leaves the two equal.
#include <cstddef>
#include <cstdint>

#include "featurelines/mesh.h"

namespace fl {

struct NoiseEstimateParams {
  //! Vertices fitted at most (an even stride over the vertex indices): the estimate is a
  //! quantile, and 20000 samples pin it to about 1 % at any mesh size, in a few milliseconds.
  std::size_t max_samples = 20000;
  //! The quantile of the per-vertex variances used. 0.1: on the generated parts at the lowest
  //! resolution (3K faces) up to half the vertices lie within 2 rings of a crease or a
  //! curvature step; 0.25 overestimated noise 0.05 there by 35 %, 0.1 by 22 % (≤ 5 % from 12K
  //! faces up).
  double quantile = 0.1;
  //! The median, over the flattest quarter of the vertices, of quadric / cubic residual
  //! variance at which the residual counts as the surface's own shape and the cubic fits give
  //! the estimate. 2.5: noise measures 0.95–1.01 (every generated part, 0.05–0.5 ē, and the
  //! noisy files), the scans 1.15–1.79 (hammer, sword, rocker arm), the clean free-form
  //! tessellations 3.2–17.5 (hex nut 3.2, sharp sphere 6.0, crank 11.5, octa-flower 17.5).
  double geometry_ratio = 2.5;
};

struct NoiseEstimate {
  //! Standard deviation of the height (normal) noise per coordinate, in units of
  //! clean_edge_length.
  double sigma = 0.0;
  //! The same noise in the generator's convention (`generate --noise F`: displacement uniform in
  //! a ball of radius F·ē, per-axis standard deviation F/3): level = 3·sigma. The number the
  //! auto rule and lines.json's "noise_estimate" use.
  double level = 0.0;
  //! ē with the noise's share removed: mean edge length · sqrt(1 − 6σ²/mean(L²)) (isotropic
  //! noise lengthens every edge on average; sigma and level are relative to this).
  double clean_edge_length = 0.0;
  std::size_t samples = 0;  //!< vertices fitted
  //! Share of the fitted vertices whose quadric fits to rounding (residual < 1e-3 ē): the
  //! signature of a clean tessellation of smooth pieces. Noise never gives it.
  double exact_fraction = 0.0;
  //! Share of the sampled vertices' interior edges whose two faces are coplanar to 1e-3 rad:
  //! the signature of a clean tessellation of planes (and of cylinders' planar quads), also
  //! where every vertex lies on a crease (a hex nut) and no quadric fits.
  double coplanar_fraction = 0.0;
  //! Median quadric / cubic residual variance at the flattest vertices (1 when not measured):
  //! ≈ 1 for noise, large where the quadrics' residual is the surface's third-order terms.
  double cubic_ratio = 1.0;
  //! The estimate is the cubic fits' (cubic_ratio ≥ NoiseEstimateParams::geometry_ratio).
  bool cubic = false;
};

//! \brief Estimates the noise of \p mesh (see the file comment). Deterministic, parallel.
//! Vertices on open boundaries, isolated ones and those whose closed 2-ring has fewer than 10
//! points (or more than 4096) are skipped; a mesh with no usable vertex gets sigma = level = 0.
NoiseEstimate estimate_noise(const TriMesh& mesh, const NoiseEstimateParams& params = {});

}  // namespace fl
