#pragma once
// JSON form of a Primitive's parameters, shared by the truth file (lines.cpp) and
// regions.json (segmentation.cpp) so that the two always agree (docs/formats.md).
#include <cmath>
#include <nlohmann/json.hpp>
#include <string>

#include "featurelines/errors.h"
#include "featurelines/primitive.h"

namespace fl::detail {

inline nlohmann::json vec_json(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }

//! plane {normal, point}; cylinder {axis, point, radius}; cone {axis, apex, half_angle_deg};
//! sphere {centre, radius}; torus {axis, centre, major_radius, minor_radius}; freeform {}.
inline nlohmann::json primitive_params_json(const Primitive& p) {
  nlohmann::json j = nlohmann::json::object();
  switch (p.type) {
    case PrimitiveType::plane: j["normal"] = vec_json(p.axis), j["point"] = vec_json(p.point); break;
    case PrimitiveType::cylinder:
      j["axis"] = vec_json(p.axis), j["point"] = vec_json(p.point), j["radius"] = p.radius;
      break;
    case PrimitiveType::cone:
      j["axis"] = vec_json(p.axis), j["apex"] = vec_json(p.point);
      j["half_angle_deg"] = p.half_angle_deg;
      break;
    case PrimitiveType::sphere: j["centre"] = vec_json(p.point), j["radius"] = p.radius; break;
    case PrimitiveType::torus:
      j["axis"] = vec_json(p.axis), j["centre"] = vec_json(p.point);
      j["major_radius"] = p.radius, j["minor_radius"] = p.minor_radius;
      break;
    case PrimitiveType::freeform: break;
  }
  return j;
}

inline Eigen::Vector3d parse_vec(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3 || !j[0].is_number() || !j[1].is_number() ||
      !j[2].is_number())
    throw InvalidInput(where + " is not [x, y, z]");
  const Eigen::Vector3d v(j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
  if (!v.allFinite()) throw InvalidInput(where + " is not finite");
  return v;
}

inline double parse_number(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_number() || !std::isfinite(j[key].get<double>()))
    throw InvalidInput(where + ": '" + key + "' is missing or not a number");
  return j[key].get<double>();
}

//! Reads {"type": ..., "params": {...}} as written by primitive_params_json.
inline Primitive parse_primitive(const nlohmann::json& j, const std::string& where) {
  if (!j.contains("type") || !j["type"].is_string())
    throw InvalidInput(where + ": 'type' is missing or not a string");
  Primitive p;
  try {
    p.type = primitive_type_from_string(j["type"].get<std::string>());
  } catch (const InvalidInput& e) {
    throw InvalidInput(where + ": " + e.what());  // the file and the face, not the bare word
  }
  if (p.type == PrimitiveType::freeform) return p;
  if (!j.contains("params") || !j["params"].is_object())
    throw InvalidInput(where + ": 'params' is missing or not an object");
  const nlohmann::json& q = j["params"];
  auto vec = [&](const char* key) {
    if (!q.contains(key)) throw InvalidInput(where + ": params." + key + " is missing");
    return parse_vec(q[key], where + ": params." + key);
  };
  switch (p.type) {
    case PrimitiveType::plane: p.axis = vec("normal"), p.point = vec("point"); break;
    case PrimitiveType::cylinder:
      p.axis = vec("axis"), p.point = vec("point"), p.radius = parse_number(q, "radius", where);
      break;
    case PrimitiveType::cone:
      p.axis = vec("axis"), p.point = vec("apex");
      p.half_angle_deg = parse_number(q, "half_angle_deg", where);
      break;
    case PrimitiveType::sphere:
      p.point = vec("centre"), p.radius = parse_number(q, "radius", where);
      break;
    case PrimitiveType::torus:
      p.axis = vec("axis"), p.point = vec("centre");
      p.radius = parse_number(q, "major_radius", where);
      p.minor_radius = parse_number(q, "minor_radius", where);
      break;
    case PrimitiveType::freeform: break;
  }
  if (p.type != PrimitiveType::sphere) {
    if (!(p.axis.norm() > 0)) throw InvalidInput(where + ": zero axis/normal");
    p.axis.normalize();
  }
  return p;
}

}  // namespace fl::detail
