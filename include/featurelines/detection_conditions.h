#pragma once
//! \file detection_conditions.h
//! \brief The conditions of §3.2 one at a time, at one vertex: C0 (IsSharpVtx), C1
//! (HasCurvatureGap), C2 (IsOrthogonal), C3 (IsConvexConcave), exactly as
//! detect_feature_points() evaluates them before the C1 thinning, the consistency filter and
//! the inflection-flank filter. For tests and for reading one condition alone.
#include <cstdint>
#include <vector>

#include "featurelines/curvature.h"
#include "featurelines/detection.h"
#include "featurelines/saliency.h"

namespace fl {

//! What every condition reads: detect_feature_points()'s inputs and the flat floor it used
//! (DetectionResult::flat_floor, in 1/ē: params.flat_curvature, or automatic_flat_floor()).
struct DetectionInputs {
  const TriMesh& mesh;
  const RingAdjacency& ring;  //!< the params.ring-ring adjacency
  const TensorFrames& frames;
  const std::vector<Saliency>& saliency;
  const Curvatures& curvature;
  const DetectionParams& params;
  double flat_floor = 0.0;
  //! near_crease_lines() for params.gap_crease_min_piece (half-step C1); nullptr = computed
  //! on every call (a whole-mesh pass).
  const std::vector<std::uint8_t>* near_crease_line = nullptr;
};

//! C0: v is a crease or corner vertex (Eq. 2). \p convexity, if given, gets the side of the
//! 1-ring against the tangent plane (+1 convex, −1 concave, 0 flat).
bool c0_sharp_point(const DetectionInputs& in, std::uint32_t v, std::int8_t* convexity = nullptr);
//! C1: a curvature gap across v's E2 (the CAD path's neighbour test, or with gap_half_step the
//! profile test, on \p in.curvature: detect_feature_points()'s optional separate C1 estimate
//! is not among the inputs).
bool c1_gap_point(const DetectionInputs& in, std::uint32_t v);
//! C2: the dominant directions turn across v (the zero crossing of the dominance, or with
//! orthogonal_crossing = false the 1-ring side comparison).
bool c2_orthogonal_point(const DetectionInputs& in, std::uint32_t v);
//! C3: the curvature across the line changes sign across v, steeply, on the zero crossing.
bool c3_sign_point(const DetectionInputs& in, std::uint32_t v);

}  // namespace fl
