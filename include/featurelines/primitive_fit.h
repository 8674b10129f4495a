#pragma once
//! \file primitive_fit.h
//! \brief Robust least-squares fits of planes, cylinders, cones, spheres and tori to weighted
//! point sets with normals, and the choice of the type (docs/method.md, "Segmentation").
//!
//! Every fit starts from a closed-form estimate that needs no initial guess (PCA for planes,
//! the algebraic sphere, the normal-cone axis for cylinders and cones, the Plücker axis of
//! revolution for tori), then refines the geometric distance by Levenberg–Marquardt (analytic
//! Jacobians) with Huber, then Tukey weights (iteratively reweighted), so that a few points of
//! a neighbouring face do not bend the result.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "featurelines/primitive.h"

namespace fl {

struct FitParams {
  //! Above this RMS residual, in units of `unit` (ē), no type fits and the region is
  //! freeform. Default 0.1 ē: well above the RMS normal offset of uniform 0.1 ē noise
  //! (≈ 0.033 ē) and of the chord error of fillets sampled at ≥ 4 faces per quarter turn.
  double freeform_rms = 0.1;
  //! A simpler type is kept when its RMS is at most this factor times the best type's RMS
  //! (plus complexity_slack). > 1; larger = prefer simpler types more.
  double complexity_factor = 1.25;
  //! Absolute slack of the comparison above, in `unit` (ē): on clean data every good fit has
  //! RMS ≈ 0 and the simplest must win. Default 0.005 ē.
  double complexity_slack = 0.005;
  //! At most this many points enter a fit (a deterministic stride over the input). ≥ 50.
  //! The fit's cost is proportional; 1500 keeps radii of clean fillets within 1e-6.
  int max_points = 1500;
  //! The model choice (fit_primitive) fits the five types on at most this many of those
  //! points (a deterministic stride, area weights kept), then refits only the chosen type on
  //! up to max_points from the subsample's parameters. [50, max_points]; 300.
  int choice_points = 300;
  //! Levenberg–Marquardt iterations per robust reweighting round (≥ 1; the loop stops earlier
  //! when the cost no longer falls). 10 (was 20 until session 11): fits of the right type
  //! converge in a few; the rounds that ran to 20 were the wrong types on surfaces no type fits
  //! exactly (a subdivided fandisk: half its 3.3M-face segmentation time), whose RMS only has to
  //! lose the choice (docs/method.md, "Speed").
  int iterations = 10;
  //! Huber threshold in robust standard deviations (1.4826·MAD of the residuals). > 0.
  double huber_k = 2.0;
};

//! A fit and its quality.
struct PrimitiveFit {
  Primitive primitive;          //!< the chosen type (freeform when nothing fits)
  double rms = 0.0;             //!< weighted RMS distance of the points to it, model units
  //! RMS of every type's best fit, indexed by PrimitiveType (plane..torus); +inf when the
  //! closed-form start failed (e.g. a cone whose normals show no opening angle); NaN when the
  //! type was not fitted because a simpler one had already won for certain (fit_primitive).
  //! The chosen type's entry is its fit on all points, the others' on the choice subsample.
  std::array<double, 5> rms_per_type{};
  std::array<Primitive, 5> per_type{};  //!< every fitted type's fit
};

//! Input of a fit: points (model units), unit normals (outward, for the starts) and weights
//! (area represented; all ≥ 0). The three vectors have the same length.
struct PointSet {
  std::vector<Eigen::Vector3d> points;
  std::vector<Eigen::Vector3d> normals;
  std::vector<double> weights;
};

//! \brief Fits one type. Returns the primitive and its weighted RMS (model units) in \p rms
//! (+inf when the start failed). \param unit the length scale (ē) that the tolerances use.
Primitive fit_primitive_type(const PointSet& pts, PrimitiveType type, double unit, double& rms,
                             const FitParams& params = {});

//! \brief One type in two stages, as fit_primitive() refits its chosen type: first on at most
//! params.choice_points of the points (its RMS in \p rms_sub, model units); when that is at
//! most \p sub_bound, refined on up to params.max_points from the subsample's parameters (its
//! RMS in \p rms; +inf when the subsample's fit is above the bound or a fit failed). A pre-test
//! that rejects most candidates cheaply, then the full fit without a second closed-form start.
Primitive fit_primitive_type_staged(const PointSet& pts, PrimitiveType type, double unit, double sub_bound,
                                    double& rms_sub, double& rms, const FitParams& params = {});

//! \brief Fits plane, sphere, cylinder, cone, torus; of the types within tolerance of the best
//! keeps one no other nested in it (a plane in all, sphere in torus, cylinder in cone/torus),
//! by preference plane, cylinder, cone, sphere, torus unless a later one fits clearly better;
//! freeform when even the best RMS exceeds params.freeform_rms·unit. Stops once the choice cannot
//! change (same choice as fitting all five). The choice is made on at most params.choice_points
//! of the points; the chosen type is then refitted on up to params.max_points (its primitive and
//! rms are that fit's). \p parallel_types: the types after the plane are fitted in parallel
//! (TBB) and the fits the one-by-one order would have spared are dropped — the same result,
//! less wall time for a fit outside a parallel loop, more CPU where the order stops early.
//! \throw InvalidInput on an empty set or unit ≤ 0.
PrimitiveFit fit_primitive(const PointSet& pts, double unit, const FitParams& params = {},
                           bool parallel_types = false);

}  // namespace fl
