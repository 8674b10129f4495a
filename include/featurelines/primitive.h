#pragma once
//! \file primitive.h
//! \brief The analytic surface types of CAD faces (plane, cylinder, cone, sphere, torus) and
//! their parameters, shared by the generator's truth faces, primitive fitting and the
//! segmentation output (featurelines.regions/1, featurelines.truth/1 "faces").
#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>

namespace fl {

//! Pinned values: they index per-type arrays (PrimitiveFit::rms_per_type) and the JSON names.
enum class PrimitiveType : std::uint8_t {
  plane = 0,
  cylinder = 1,
  cone = 2,
  sphere = 3,
  torus = 4,
  freeform = 5  //!< no analytic type fits within tolerance
};
const char* to_string(PrimitiveType type);
PrimitiveType primitive_type_from_string(const std::string& s);  //!< throws InvalidInput

//! One analytic surface in model units. Which fields mean what depends on the type:
//! | type     | point            | axis                      | radius     | minor_radius | half_angle_deg |
//! |----------|------------------|---------------------------|------------|--------------|----------------|
//! | plane    | a point on it    | unit normal (outward)     | –          | –            | –              |
//! | cylinder | a point on axis  | unit axis                 | r          | –            | –              |
//! | cone     | apex             | unit axis, apex → opening | –          | –            | θ (0, 90)      |
//! | sphere   | centre           | –                         | r          | –            | –              |
//! | torus    | centre           | unit axis                 | R (major)  | r (minor)    | –              |
struct Primitive {
  PrimitiveType type = PrimitiveType::freeform;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  double radius = 0.0;
  double minor_radius = 0.0;
  double half_angle_deg = 0.0;
};

//! Unsigned distance from \p x to the (unbounded) surface; +inf for freeform.
double primitive_distance(const Primitive& p, const Eigen::Vector3d& x);

//! The radius a fillet test compares: cylinder r, torus minor r, sphere r; +inf for planes and
//! cones (they never curve in the cross direction by a fixed radius), NaN for freeform.
double blend_radius(const Primitive& p);

}  // namespace fl

namespace fl {

//! A face of an exact part as CAD would store it: its surface and, for a fillet, the radius and
//! the two faces it blends (docs/generator.md, "Truth faces").
struct TruthFace {
  int id = 0;
  Primitive surface;
  bool fillet = false;                 //!< a cylinder/torus rounding between two C1 lines
  double fillet_radius = 0.0;          //!< model units, when fillet
  std::array<int, 2> between{-1, -1};  //!< the blended faces' ids, when fillet
};

}  // namespace fl
