// Segmentation scores against truth faces (include/featurelines/evaluate_regions.h). The
// overlap of truth faces and regions is one sparse area table; purity reads it by region,
// completeness by truth face, so the two are exactly dual.
#include "featurelines/evaluate_regions.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "featurelines/errors.h"

namespace fl {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

double relative(double got, double want) { return std::abs(got - want) / std::abs(want); }

void median_max(std::vector<double> v, double& median, double& worst) {
  if (v.empty()) {
    median = worst = kNaN;
    return;
  }
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  median = n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  worst = v.back();
}

}  // namespace

RegionEvaluation evaluate_regions(const std::vector<std::int32_t>& truth_face_region,
                                  const std::vector<TruthFace>& truth_faces,
                                  const RegionsFile& regions, const std::vector<double>& face_area) {
  const std::size_t nf = truth_face_region.size();
  if (regions.face_region.size() != nf || face_area.size() != nf)
    throw InvalidInput("evaluate regions: the truth has " + std::to_string(nf) +
                       " faces, the regions file " + std::to_string(regions.face_region.size()) +
                       ", the mesh " + std::to_string(face_area.size()) + " (not the same mesh?)");
  std::map<int, std::size_t> truth_index;
  for (std::size_t k = 0; k < truth_faces.size(); ++k) truth_index[truth_faces[k].id] = k;
  const std::size_t nt = truth_faces.size(), nr = regions.regions.size();
  std::map<std::pair<std::size_t, std::size_t>, double> overlap;  // (truth, region) → area
  std::vector<double> truth_area(nt, 0.0), region_area(nr, 0.0);
  double total = 0;
  for (std::size_t f = 0; f < nf; ++f) {
    const auto it = truth_index.find(truth_face_region[f]);
    const std::int32_t r = regions.face_region[f];
    if (it == truth_index.end() || r < 0 || static_cast<std::size_t>(r) >= nr)
      throw InvalidInput("evaluate regions: face " + std::to_string(f) + " has an unknown id");
    overlap[{it->second, static_cast<std::size_t>(r)}] += face_area[f];
    truth_area[it->second] += face_area[f];
    region_area[r] += face_area[f];
    total += face_area[f];
  }
  RegionEvaluation e;
  e.n_truth_faces = nt;
  e.n_regions = nr;
  std::vector<double> best_by_region(nr, 0.0);
  std::vector<std::pair<double, std::size_t>> best_by_truth(nt, {0.0, 0});
  for (const auto& [key, a] : overlap) {
    best_by_region[key.second] = std::max(best_by_region[key.second], a);
    auto& b = best_by_truth[key.first];
    if (a > b.first) b = {a, key.second};
  }
  double pure = 0, complete = 0, typed_area = 0, typed_ok = 0;
  for (double a : best_by_region) pure += a;
  std::vector<double> radius_errors, fillet_errors;
  for (std::size_t t = 0; t < nt; ++t) {
    const TruthFace& tf = truth_faces[t];
    TruthFaceScore s;
    s.truth_id = tf.id;
    s.truth_type = tf.surface.type;
    s.fillet = tf.fillet;
    complete += best_by_truth[t].first;
    if (truth_area[t] > 0) {
      s.region = static_cast<int>(best_by_truth[t].second);
      s.share = best_by_truth[t].first / truth_area[t];
      const Region& reg = regions.regions[s.region];
      const Primitive& p = reg.fit.primitive;
      s.region_type = p.type;
      if (tf.surface.type != PrimitiveType::freeform) {
        typed_area += truth_area[t];
        if (p.type == tf.surface.type) typed_ok += truth_area[t];
      }
      if (p.type == tf.surface.type) {
        switch (p.type) {
          case PrimitiveType::cylinder:
          case PrimitiveType::sphere:
            s.radius_error = relative(p.radius, tf.surface.radius);
            radius_errors.push_back(s.radius_error);
            break;
          case PrimitiveType::torus:
            // The minor radius is the fillet's; the major locates it. Both count.
            s.radius_error = std::max(relative(p.minor_radius, tf.surface.minor_radius),
                                      relative(p.radius, tf.surface.radius));
            radius_errors.push_back(relative(p.minor_radius, tf.surface.minor_radius));
            radius_errors.push_back(relative(p.radius, tf.surface.radius));
            break;
          default: break;
        }
      }
      if (tf.fillet) {
        ++e.n_fillets;
        if (reg.fillet) {
          s.fillet_found = true;
          ++e.n_fillets_found;
          s.fillet_radius_error = relative(reg.fillet->radius, tf.fillet_radius);
          fillet_errors.push_back(s.fillet_radius_error);
        }
      }
    } else if (tf.fillet) {
      ++e.n_fillets;
    }
    e.per_face.push_back(s);
  }
  e.purity = total > 0 ? pure / total : kNaN;
  e.completeness = total > 0 ? complete / total : kNaN;
  e.type_accuracy = typed_area > 0 ? typed_ok / typed_area : kNaN;
  e.n_radius = radius_errors.size();
  median_max(radius_errors, e.radius_error_median, e.radius_error_max);
  median_max(fillet_errors, e.fillet_radius_error_median, e.fillet_radius_error_max);
  return e;
}

AbcTruthFaces abc_truth_faces(std::string_view yaml_text, std::size_t n_faces, const std::string& name) {
  YAML::Node doc;
  try {
    doc = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    throw InvalidInput(name + ": not valid YAML: " + e.what());
  }
  if (!doc.IsMap() || !doc["surfaces"] || !doc["surfaces"].IsSequence())
    throw InvalidInput(name + ": not an ABC feature file (no 'surfaces')");
  AbcTruthFaces out;
  const auto n_surf = static_cast<std::int32_t>(doc["surfaces"].size());
  out.face_truth.assign(n_faces, n_surf);
  out.analytic.assign(n_faces, 0.0);
  try {
    auto vec3 = [&](const YAML::Node& n, const char* key) {
      const YAML::Node v = n[key];
      if (!v || !v.IsSequence() || v.size() != 3)
        throw InvalidInput(name + ": surface without a 3-vector '" + key + "'");
      return Eigen::Vector3d(v[0].as<double>(), v[1].as<double>(), v[2].as<double>());
    };
    for (std::int32_t id = 0; id < n_surf; ++id) {
      const YAML::Node s = doc["surfaces"][static_cast<std::size_t>(id)];
      TruthFace tf;
      tf.id = id;
      const std::string t = s["type"] ? s["type"].as<std::string>() : "";
      Primitive& p = tf.surface;
      if (t == "Plane") {
        p.type = PrimitiveType::plane, p.point = vec3(s, "location"), p.axis = vec3(s, "z_axis").normalized();
      } else if (t == "Cylinder") {
        p.type = PrimitiveType::cylinder, p.point = vec3(s, "location"), p.axis = vec3(s, "z_axis").normalized();
        p.radius = s["radius"].as<double>();
      } else if (t == "Cone") {
        // Only the type and the half angle are scored (evaluate_regions compares no apex).
        p.type = PrimitiveType::cone, p.point = vec3(s, "location"), p.axis = vec3(s, "z_axis").normalized();
        p.half_angle_deg = std::abs(s["angle"].as<double>()) * 180.0 / 3.14159265358979323846;
      } else if (t == "Sphere") {
        p.type = PrimitiveType::sphere, p.point = vec3(s, "location"), p.radius = s["radius"].as<double>();
      } else if (t == "Torus") {
        p.type = PrimitiveType::torus, p.point = vec3(s, "location"), p.axis = vec3(s, "z_axis").normalized();
        p.radius = s["max_radius"].as<double>(), p.minor_radius = s["min_radius"].as<double>();
      }
      if (p.type == PrimitiveType::cylinder || p.type == PrimitiveType::torus) {
        tf.fillet = true;
        tf.fillet_radius = blend_radius(p);
      }
      if (s["face_indices"])
        for (const YAML::Node& f : s["face_indices"]) {
          const auto fi = f.as<long long>();
          if (fi < 0 || static_cast<std::size_t>(fi) >= n_faces) continue;
          out.face_truth[static_cast<std::size_t>(fi)] = id;
          out.analytic[static_cast<std::size_t>(fi)] = p.type == PrimitiveType::freeform ? 0.0 : 1.0;
        }
      out.faces.push_back(tf);
    }
  } catch (const YAML::Exception& e) {
    throw InvalidInput(name + ": unexpected ABC surface content: " + e.what());
  }
  TruthFace none;
  none.id = n_surf;
  out.faces.push_back(none);
  return out;
}

namespace {
nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
}  // namespace

std::string region_evaluation_json(const RegionEvaluation& e) {
  nlohmann::json j;
  j["format"] = "featurelines.region_evaluation/1";
  j["truth_faces"] = e.n_truth_faces;
  j["regions"] = e.n_regions;
  j["purity"] = num(e.purity);
  j["completeness"] = num(e.completeness);
  j["type_accuracy"] = num(e.type_accuracy);
  j["radius_error"] = {{"count", e.n_radius}, {"median", num(e.radius_error_median)},
                       {"max", num(e.radius_error_max)}};
  j["fillets"] = {{"truth", e.n_fillets}, {"found", e.n_fillets_found},
                  {"radius_error_median", num(e.fillet_radius_error_median)},
                  {"radius_error_max", num(e.fillet_radius_error_max)}};
  nlohmann::json per = nlohmann::json::array();
  for (const auto& s : e.per_face)
    per.push_back({{"truth_id", s.truth_id},
                   {"truth_type", to_string(s.truth_type)},
                   {"region", s.region},
                   {"share", num(s.share)},
                   {"region_type", to_string(s.region_type)},
                   {"radius_error", s.radius_error >= 0 ? num(s.radius_error) : nullptr},
                   {"fillet", s.fillet},
                   {"fillet_found", s.fillet_found},
                   {"fillet_radius_error",
                    s.fillet_radius_error >= 0 ? num(s.fillet_radius_error) : nullptr}});
  j["per_face"] = std::move(per);
  return j.dump(1) + "\n";
}

std::string region_evaluation_text(const RegionEvaluation& e) {
  auto pct = [](double v) {
    if (!std::isfinite(v)) return std::string("n/a");
    char b[32];
    std::snprintf(b, sizeof b, "%.1f%%", 100 * v);
    return std::string(b);
  };
  std::ostringstream o;
  o << "regions       " << e.n_regions << " extracted, " << e.n_truth_faces << " truth faces\n"
    << "purity        " << pct(e.purity) << "\n"
    << "completeness  " << pct(e.completeness) << "\n"
    << "type accuracy " << pct(e.type_accuracy) << "\n"
    << "radius error  median " << pct(e.radius_error_median) << ", worst "
    << pct(e.radius_error_max) << " (" << e.n_radius << " radii)\n"
    << "fillets       " << e.n_fillets_found << " of " << e.n_fillets << " found, radius error median "
    << pct(e.fillet_radius_error_median) << ", worst " << pct(e.fillet_radius_error_max) << "\n";
  return o.str();
}

}  // namespace fl
