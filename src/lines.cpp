// Feature lines and truth curves in JSON (featurelines.lines/1 and featurelines.truth/1).
// Both documents share one curve record; the reader accepts either so that `evaluate` can
// compare a truth file against a truth file (the identity check) as well as against lines.
#include "featurelines/lines.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "detail/read_text.h"
#include "featurelines/errors.h"
#include "featurelines/io.h"
#include "detail/primitive_json.h"

namespace fl {

namespace {

using nlohmann::json;

constexpr const char* kLinesFormat = "featurelines.lines/1";
constexpr const char* kTruthFormat = "featurelines.truth/1";

json curve_json(const FeatureLine& line, bool with_cause) {
  json pts = json::array();
  for (const auto& p : line.points) pts.push_back({p.x(), p.y(), p.z()});
  json j;
  j["id"] = line.id;
  if (with_cause) j["cause"] = to_string(line.cause);
  j["continuity"] = line.c0 ? "C0" : "C1";
  j["kind"] = to_string(line.kind);
  j["closed"] = line.closed;
  j["points"] = std::move(pts);
  return j;
}

[[noreturn]] void bad(const std::string& name, const std::string& what) {
  throw InvalidInput(name + ": " + what);
}

FeatureLine parse_curve(const json& j, const std::string& name, std::size_t index) {
  const std::string where = name + ": curve " + std::to_string(index);
  if (!j.is_object()) throw InvalidInput(where + ": not an object");
  FeatureLine line;
  if (j.contains("id")) {
    if (!j["id"].is_number_integer()) throw InvalidInput(where + ": 'id' is not an integer");
    line.id = j["id"].get<int>();
  } else {
    line.id = static_cast<int>(index);
  }
  if (j.contains("continuity")) {
    const auto& c = j["continuity"];
    if (!c.is_string() || (c != "C0" && c != "C1"))
      throw InvalidInput(where + ": 'continuity' must be \"C0\" or \"C1\"");
    line.c0 = c == "C0";
  }
  if (j.contains("kind")) {
    if (!j["kind"].is_string()) throw InvalidInput(where + ": 'kind' is not a string");
    try {
      line.kind = line_kind_from_string(j["kind"].get<std::string>());
    } catch (const InvalidInput& e) {
      throw InvalidInput(where + ": " + e.what());  // the file and the curve, not the bare word
    }
  }
  if (j.contains("cause")) {
    if (!j["cause"].is_string()) throw InvalidInput(where + ": 'cause' is not a string");
    try {
      line.cause = line_cause_from_string(j["cause"].get<std::string>());
    } catch (const InvalidInput& e) {
      throw InvalidInput(where + ": " + e.what());
    }
  } else {
    line.cause = line.c0 ? LineCause::sharp : LineCause::gap;
  }
  if (j.contains("closed")) {
    if (!j["closed"].is_boolean()) throw InvalidInput(where + ": 'closed' is not a boolean");
    line.closed = j["closed"].get<bool>();
  }
  if (!j.contains("points") || !j["points"].is_array())
    throw InvalidInput(where + ": missing 'points' array");
  const auto& pts = j["points"];
  line.points.reserve(pts.size());
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const auto& p = pts[k];
    if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() ||
        !p[2].is_number())
      throw InvalidInput(where + ": point " + std::to_string(k) + " is not [x, y, z]");
    Eigen::Vector3d x(p[0].get<double>(), p[1].get<double>(), p[2].get<double>());
    if (!x.allFinite())
      throw InvalidInput(where + ": point " + std::to_string(k) + " is not finite");
    line.points.push_back(x);
  }
  return line;
}

std::vector<double> parse_numbers(const json& j, const std::string& where) {
  if (!j.is_array()) throw InvalidInput(where + " is not an array");
  std::vector<double> out;
  out.reserve(j.size());
  for (const auto& v : j) {
    if (!v.is_number()) throw InvalidInput(where + " holds a non-number");
    out.push_back(v.get<double>());
  }
  return out;
}

void write_text(const std::filesystem::path& path, const std::string& text) {
  AtomicFile file(path, true);
  file.stream() << text;
  file.commit();
}

// "faces": {"region": [#F ids], "surfaces": [{id, type, params, fillet}]}; every region id
// must name a surface, so that scoring never indexes out of range.
void parse_truth_faces(const json& j, const std::string& name, TruthFile& t) {
  if (!j.is_object() || !j.contains("region") || !j["region"].is_array() ||
      !j.contains("surfaces") || !j["surfaces"].is_array())
    bad(name, "'faces' must be an object with arrays 'region' and 'surfaces'");
  std::vector<int> known;
  for (std::size_t k = 0; k < j["surfaces"].size(); ++k) {
    const json& s = j["surfaces"][k];
    const std::string where = name + ": faces.surfaces " + std::to_string(k);
    if (!s.is_object() || !s.contains("id") || !s["id"].is_number_integer())
      throw InvalidInput(where + ": missing integer 'id'");
    TruthFace f;
    f.id = s["id"].get<int>();
    f.surface = detail::parse_primitive(s, where);
    if (s.contains("fillet") && s["fillet"].is_object()) {
      f.fillet = true;
      f.fillet_radius = detail::parse_number(s["fillet"], "radius", where + ": fillet");
      const json& b = s["fillet"].contains("between") ? s["fillet"]["between"] : json();
      if (!b.is_array() || b.size() != 2 || !b[0].is_number_integer() || !b[1].is_number_integer())
        throw InvalidInput(where + ": fillet.between must be two ids");
      f.between = {b[0].get<int>(), b[1].get<int>()};
    }
    known.push_back(f.id);
    t.faces.push_back(f);
  }
  std::sort(known.begin(), known.end());
  t.face_region.reserve(j["region"].size());
  for (const json& v : j["region"]) {
    if (!v.is_number_integer()) bad(name, "faces.region holds a non-integer");
    const auto id = v.get<std::int64_t>();
    if (!std::binary_search(known.begin(), known.end(), id))
      bad(name, "faces.region names surface " + std::to_string(id) + ", which is not listed");
    t.face_region.push_back(static_cast<std::int32_t>(id));
  }
}

}  // namespace

const char* to_string(LineKind kind) {
  switch (kind) {
    case LineKind::convex: return "convex";
    case LineKind::concave: return "concave";
    case LineKind::inflection: return "inflection";
  }
  return "convex";
}

const char* to_string(LineCause cause) {
  switch (cause) {
    case LineCause::sharp: return "sharp";
    case LineCause::gap: return "gap";
    case LineCause::orthogonal: return "orthogonal";
    case LineCause::sign: return "sign";
  }
  return "sharp";
}

LineKind line_kind_from_string(const std::string& s) {
  if (s == "convex") return LineKind::convex;
  if (s == "concave") return LineKind::concave;
  if (s == "inflection") return LineKind::inflection;
  throw InvalidInput("unknown line kind '" + s + "' (expected convex, concave or inflection)");
}

LineCause line_cause_from_string(const std::string& s) {
  if (s == "sharp") return LineCause::sharp;
  if (s == "gap") return LineCause::gap;
  if (s == "orthogonal") return LineCause::orthogonal;
  if (s == "sign") return LineCause::sign;
  throw InvalidInput("unknown line cause '" + s + "' (expected sharp, gap, orthogonal or sign)");
}

double polyline_length(const FeatureLine& line) {
  double len = 0.0;
  for (std::size_t k = 1; k < line.points.size(); ++k)
    len += (line.points[k] - line.points[k - 1]).norm();
  if (line.closed && line.points.size() > 2) len += (line.points.front() - line.points.back()).norm();
  return len;
}

std::string truth_json_string(const TruthFile& truth) {
  json doc;
  doc["format"] = kTruthFormat;
  doc["source"] = truth.source;
  if (truth.mean_edge_length > 0) doc["mean_edge_length"] = truth.mean_edge_length;
  json curves = json::array();
  for (const auto& c : truth.curves) curves.push_back(curve_json(c, true));
  doc["curves"] = std::move(curves);
  if (!truth.mean_curvature.empty() || !truth.gaussian_curvature.empty())
    doc["vertex_curvature"] = {{"H", truth.mean_curvature}, {"K", truth.gaussian_curvature}};
  if (!truth.faces.empty()) {
    json surfaces = json::array();
    for (const TruthFace& f : truth.faces) {
      json s = {{"id", f.id}, {"type", to_string(f.surface.type)},
                {"params", detail::primitive_params_json(f.surface)}};
      s["fillet"] = f.fillet ? json{{"radius", f.fillet_radius},
                                    {"between", {f.between[0], f.between[1]}}}
                             : json(nullptr);
      surfaces.push_back(std::move(s));
    }
    doc["faces"] = {{"region", truth.face_region}, {"surfaces", std::move(surfaces)}};
  }
  // nlohmann prints doubles with the shortest round-trip form: exact and diffable.
  return doc.dump(1) + "\n";
}

std::string lines_json_string(const std::vector<FeatureLine>& lines) {
  json doc;
  doc["format"] = kLinesFormat;
  json arr = json::array();
  for (const auto& l : lines) arr.push_back(curve_json(l, true));
  doc["lines"] = std::move(arr);
  return doc.dump(1) + "\n";
}

void write_truth_json(const std::filesystem::path& path, const TruthFile& truth) {
  write_text(path, truth_json_string(truth));
}

void write_truth_json(const std::filesystem::path& path, const std::vector<FeatureLine>& curves,
                      const std::string& source) {
  TruthFile t;
  t.source = source;
  t.curves = curves;
  write_truth_json(path, t);
}

TruthFile parse_lines_json(std::string_view text, const std::string& name) {
  json doc;
  try {
    doc = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    // parse_error, and out_of_range for a number beyond double (1e999).
    bad(name, std::string("not valid JSON (") + e.what() + ")");
  }
  if (!doc.is_object()) bad(name, "not a JSON object");
  if (!doc.contains("format") || !doc["format"].is_string()) bad(name, "missing 'format'");
  const std::string format = doc["format"].get<std::string>();
  const char* key = nullptr;
  if (format == kLinesFormat)
    key = "lines";
  else if (format == kTruthFormat)
    key = "curves";
  else
    bad(name, "unknown format '" + format + "' (expected " + kLinesFormat + " or " +
                  kTruthFormat + ")");
  if (!doc.contains(key) || !doc[key].is_array()) bad(name, std::string("missing '") + key + "'");
  TruthFile t;
  if (doc.contains("source") && doc["source"].is_string()) t.source = doc["source"];
  if (doc.contains("mean_edge_length")) {
    const auto& e = doc["mean_edge_length"];
    if (!e.is_number() || !(e.get<double>() > 0) || !std::isfinite(e.get<double>()))
      bad(name, "'mean_edge_length' must be a positive number");
    t.mean_edge_length = e.get<double>();
  }
  const auto& arr = doc[key];
  t.curves.reserve(arr.size());
  for (std::size_t k = 0; k < arr.size(); ++k) t.curves.push_back(parse_curve(arr[k], name, k));
  if (doc.contains("vertex_curvature")) {
    const auto& vc = doc["vertex_curvature"];
    if (!vc.is_object()) bad(name, "'vertex_curvature' is not an object");
    if (vc.contains("H")) t.mean_curvature = parse_numbers(vc["H"], name + ": vertex_curvature.H");
    if (vc.contains("K"))
      t.gaussian_curvature = parse_numbers(vc["K"], name + ": vertex_curvature.K");
  }
  // lines.json has "faces" too: the face count. Only truth files carry truth faces.
  if (format == kTruthFormat && doc.contains("faces")) parse_truth_faces(doc["faces"], name, t);
  return t;
}

TruthFile read_truth_json(const std::filesystem::path& path) {
  return parse_lines_json(detail::read_text(path), path.string());
}

std::vector<FeatureLine> read_lines_json(const std::filesystem::path& path) {
  return read_truth_json(path).curves;
}

}  // namespace fl
