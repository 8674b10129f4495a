#pragma once
// primitive_distance() inline, for the loops that call it per face (the segmentation's region
// grows and boundary settling, several million calls on a 3.3M-face part): the out-of-line call
// and its switch were a good part of their time. primitive_distance() is defined by this, so
// the two always give the same bits. Internal to src/.
#include <Eigen/Geometry>
#include <cmath>
#include <limits>
#include <numbers>

#include "featurelines/primitive.h"

namespace fl::detail {

inline double primitive_distance_inline(const Primitive& p, const Eigen::Vector3d& x) {
  const Eigen::Vector3d v = x - p.point;
  switch (p.type) {
    case PrimitiveType::plane: return std::abs(v.dot(p.axis));
    case PrimitiveType::sphere: return std::abs(v.norm() - p.radius);
    case PrimitiveType::cylinder: return std::abs(v.cross(p.axis).norm() - p.radius);
    case PrimitiveType::cone: {
      const double h = v.dot(p.axis), rho = (v - h * p.axis).norm(),
                   t = p.half_angle_deg * (std::numbers::pi / 180.0);
      return std::abs(rho * std::cos(t) - h * std::sin(t));
    }
    case PrimitiveType::torus: {
      const double h = v.dot(p.axis), rho = (v - h * p.axis).norm();
      const double d = rho - p.radius;
      return std::abs(std::sqrt(d * d + h * h) - p.minor_radius);  // not std::hypot: called per face
    }
    case PrimitiveType::freeform: break;
  }
  return std::numeric_limits<double>::infinity();
}

}  // namespace fl::detail
