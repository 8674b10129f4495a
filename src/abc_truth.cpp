// ABC feature files (YAML) → truth curves. Each B-rep curve is a chain of mesh vertices; the
// faces on its two sides belong to two B-rep surfaces, whose normals (the obj's `vn`, exact
// per surface) and analytic curvatures decide what the curve is (docs/generator.md, "ABC
// models"). ABC's own "sharp" flag is not used: it marks curves sharp that are tangent
// boundaries and the reverse (deep-geometry/abc-dataset discussions), and it has no C1 causes.
#include "featurelines/abc_truth.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <fstream>
#include <optional>
#include <sstream>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "detail/read_text.h"
#include "featurelines/errors.h"
#include "featurelines/io.h"

namespace fl {
namespace {

constexpr std::uint32_t kNoSurface = 0xFFFFFFFFu;
constexpr double kDeg = std::numbers::pi / 180.0;

[[noreturn]] void bad(const std::string& name, const std::string& what) {
  throw InvalidInput(name + ": " + what);
}

Eigen::Vector3d vec3_of(const YAML::Node& n, const std::string& name, const char* key) {
  const YAML::Node v = n[key];
  if (!v || !v.IsSequence() || v.size() != 3) bad(name, std::string("surface without a 3-vector '") + key + "'");
  return {v[0].as<double>(), v[1].as<double>(), v[2].as<double>()};
}

// A B-rep surface as far as the judgement needs it: the principal curvatures at a point with a
// given outward normal. Surfaces of revolution (cylinder, cone, sphere, torus) have their
// principal directions around the axis and along the meridian; the normal curvature around the
// axis is (n·ρ̂)/ρ (ρ = distance from the axis, ρ̂ outward from it; Meusnier), positive = convex.
struct Surface {
  enum Type { plane, cylinder, cone, sphere, torus, other } type = other;
  std::string type_name;
  Eigen::Vector3d location = Eigen::Vector3d::Zero(), axis = Eigen::Vector3d::UnitZ();
  double radius = 0.0, minor = 0.0;  // sphere / cylinder radius; torus tube radius

  // Principal curvatures (signed, convex > 0) and the first direction, at p with normal n;
  // nullopt where unknown (free-form surfaces).
  struct Shape {
    double k_around = 0.0, k_meridian = 0.0;
    Eigen::Vector3d around = Eigen::Vector3d::Zero(), meridian = Eigen::Vector3d::Zero();
  };
  std::optional<Shape> shape(const Eigen::Vector3d& p, const Eigen::Vector3d& n) const {
    Shape s;
    if (type == plane) {
      s.around = n.unitOrthogonal(), s.meridian = n.cross(s.around);
      return s;
    }
    if (type == other) return std::nullopt;
    if (type == sphere) {
      const double sign = n.dot(p - location) >= 0 ? 1.0 : -1.0;
      s.k_around = s.k_meridian = sign / radius;
      s.around = n.unitOrthogonal(), s.meridian = n.cross(s.around);
      return s;
    }
    const Eigen::Vector3d a = axis.normalized();
    Eigen::Vector3d r = (p - location) - (p - location).dot(a) * a;
    const double rho = r.norm();
    if (!(rho > 0)) return std::nullopt;  // on the axis (a cone's apex)
    r /= rho;
    s.around = a.cross(r);
    s.around = (s.around - s.around.dot(n) * n).normalized();
    s.meridian = n.cross(s.around);
    s.k_around = n.dot(r) / rho;
    if (type == torus) {
      const Eigen::Vector3d centre = location + radius * r;  // the tube's centre circle
      s.k_meridian = (n.dot(p - centre) >= 0 ? 1.0 : -1.0) / minor;
    }
    return s;
  }
};

Surface parse_surface(const YAML::Node& n, const std::string& name) {
  Surface s;
  s.type_name = n["type"] ? n["type"].as<std::string>() : "";
  const std::string& t = s.type_name;
  if (t == "Plane") {
    s.type = Surface::plane;
  } else if (t == "Cylinder" || t == "Cone") {
    s.type = t == "Cylinder" ? Surface::cylinder : Surface::cone;
    s.location = vec3_of(n, name, "location"), s.axis = vec3_of(n, name, "z_axis");
    if (s.type == Surface::cylinder) s.radius = n["radius"].as<double>();
  } else if (t == "Sphere") {
    s.type = Surface::sphere;
    s.location = vec3_of(n, name, "location");
    s.radius = n["radius"].as<double>();
    if (!(s.radius > 0)) bad(name, "sphere with radius <= 0");
  } else if (t == "Torus") {
    s.type = Surface::torus;
    s.location = vec3_of(n, name, "location"), s.axis = vec3_of(n, name, "z_axis");
    s.radius = n["max_radius"].as<double>(), s.minor = n["min_radius"].as<double>();
    if (!(s.minor > 0)) bad(name, "torus with min_radius <= 0");
  }
  return s;
}

std::uint64_t edge_key(std::uint32_t a, std::uint32_t b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(a) << 32) | b;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Votes of one curve's edges for a cause.
enum class Verdict { sharp, gap, orthogonal, sign, none, unknown };

}  // namespace

std::vector<double> obj_corner_normals(std::string_view text, const std::string& name) {
  std::vector<double> vn, out;
  auto number = [&](std::string_view t) {
    double v = 0.0;
    const std::string s(t);
    char* end = nullptr;
    v = std::strtod(s.c_str(), &end);
    if (end == s.c_str() || *end != '\0' || !std::isfinite(v)) bad(name, "vn record: '" + s + "' is not a number");
    return v;
  };
  std::size_t pos = 0;
  std::vector<std::int64_t> corner;
  while (pos < text.size()) {
    std::size_t end = text.find_first_of("\r\n", pos);
    if (end == std::string_view::npos) end = text.size();
    std::string_view line = text.substr(pos, end - pos);
    pos = end + 1;
    std::vector<std::string_view> words;
    for (std::size_t i = 0; i < line.size();) {
      while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
      const std::size_t s = i;
      while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
      if (i > s) words.push_back(line.substr(s, i - s));
    }
    if (words.empty()) continue;
    if (words[0] == "vn") {
      if (words.size() < 4) bad(name, "vn record with fewer than three numbers");
      for (int k = 1; k <= 3; ++k) vn.push_back(number(words[k]));
    } else if (words[0] == "f") {
      corner.clear();
      for (std::size_t k = 1; k < words.size(); ++k) {
        const std::string_view w = words[k];
        const std::size_t s1 = w.find('/');
        const std::size_t s2 = s1 == std::string_view::npos ? s1 : w.find('/', s1 + 1);
        if (s2 == std::string_view::npos || s2 + 1 >= w.size()) return {};  // a corner without normal
        const std::string idx(w.substr(s2 + 1));
        char* e = nullptr;
        const long long i = std::strtoll(idx.c_str(), &e, 10);
        if (*e != '\0' || i == 0) bad(name, "face corner '" + std::string(w) + "': bad normal index");
        const std::int64_t n_vn = static_cast<std::int64_t>(vn.size() / 3);
        const std::int64_t r = i < 0 ? n_vn + i : i - 1;
        if (r < 0 || r >= n_vn) bad(name, "face corner '" + std::string(w) + "': normal index out of range");
        corner.push_back(r);
      }
      for (std::size_t k = 1; k + 1 < corner.size(); ++k)
        for (const std::int64_t c : {corner[0], corner[k], corner[k + 1]})
          for (int d = 0; d < 3; ++d) out.push_back(vn[3 * std::size_t(c) + std::size_t(d)]);
    }
  }
  return out;
}

AbcTruthResult abc_truth(const std::vector<double>& positions, const std::vector<std::uint32_t>& triangles,
                         const std::vector<double>& corner_normals, std::string_view yaml_text,
                         const std::string& name, double ebar, const AbcTruthParams& params) {
  if (!(ebar > 0)) throw InvalidInput("abc_truth: mean edge length must be > 0");
  const std::size_t nv = positions.size() / 3, nf = triangles.size() / 3;
  const bool have_vn = corner_normals.size() == 9 * nf && nf > 0;
  YAML::Node doc;
  try {
    doc = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    bad(name, std::string("not valid YAML: ") + e.what());
  }
  if (!doc.IsMap() || !doc["curves"] || !doc["surfaces"])
    bad(name, "not an ABC feature file (no 'curves' and 'surfaces')");
  AbcTruthResult r;
  try {
    // Faces → surfaces, and the surfaces' geometry.
    std::vector<std::uint32_t> face_surface(nf, kNoSurface);
    std::vector<Surface> surfaces;
    for (const YAML::Node& s : doc["surfaces"]) {
      const auto id = static_cast<std::uint32_t>(surfaces.size());
      surfaces.push_back(parse_surface(s, name));
      if (s["face_indices"])
        for (const YAML::Node& f : s["face_indices"]) {
          const auto fi = f.as<long long>();
          if (fi >= 0 && std::size_t(fi) < nf) face_surface[std::size_t(fi)] = id;
        }
    }
    // Vertices on a surface's border (their faces belong to two or more surfaces): a blend's
    // face whose third vertex is one reaches across the blend.
    std::vector<std::uint32_t> vertex_surface(nv, kNoSurface);
    std::vector<std::uint8_t> on_border(nv, 0);
    for (std::size_t f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) {
        const std::uint32_t v = triangles[3 * f + k];
        if (v >= nv) continue;
        if (vertex_surface[v] == kNoSurface) vertex_surface[v] = face_surface[f];
        else if (vertex_surface[v] != face_surface[f]) on_border[v] = 1;
      }
    // The curves' edges and the faces on them (one pass over the faces).
    struct Chain {
      std::vector<std::uint32_t> v;
      bool closed = false;
      bool usable = true;
    };
    std::vector<Chain> chains;
    std::vector<YAML::Node> curve_nodes;
    std::unordered_map<std::uint64_t, std::array<std::uint32_t, 3>> edge_faces;  // up to 2 faces + count
    for (const YAML::Node& c : doc["curves"]) {
      ++r.n_yaml_curves;
      Chain ch;
      if (c["vert_indices"])
        for (const YAML::Node& i : c["vert_indices"]) {
          const auto vi = i.as<long long>();
          if (vi < 0 || std::size_t(vi) >= nv) ch.usable = false;
          else ch.v.push_back(std::uint32_t(vi));
        }
      // A closed curve repeats its first vertex.
      if (ch.v.size() > 2 && ch.v.front() == ch.v.back()) ch.v.pop_back(), ch.closed = true;
      if (ch.v.size() < 2) ch.usable = false;
      if (ch.usable) {
        const std::size_t n_edges = ch.closed ? ch.v.size() : ch.v.size() - 1;
        for (std::size_t k = 0; k < n_edges; ++k)
          edge_faces.emplace(edge_key(ch.v[k], ch.v[(k + 1) % ch.v.size()]), std::array<std::uint32_t, 3>{0, 0, 0});
      }
      chains.push_back(std::move(ch));
      curve_nodes.push_back(c);
    }
    for (std::size_t f = 0; f < nf; ++f)
      for (int e = 0; e < 3; ++e) {
        const auto it = edge_faces.find(edge_key(triangles[3 * f + e], triangles[3 * f + (e + 1) % 3]));
        if (it == edge_faces.end()) continue;
        auto& slot = it->second;
        if (slot[2] < 2) slot[slot[2]] = std::uint32_t(f);
        ++slot[2];
      }
    auto pos = [&](std::uint32_t v) { return Eigen::Vector3d(&positions[3 * std::size_t(v)]); };
    auto face_normal = [&](std::uint32_t f) {
      const Eigen::Vector3d a = pos(triangles[3 * f]), b = pos(triangles[3 * f + 1]), c = pos(triangles[3 * f + 2]);
      return (b - a).cross(c - a).normalized().eval();
    };
    // The normal of face f at its corner v: the obj's vn (turned to the face's side: the
    // winding is the orientation), else the face normal.
    auto normal_at = [&](std::uint32_t f, std::uint32_t v) {
      const Eigen::Vector3d fn = face_normal(f);
      if (!have_vn) return fn;
      for (int k = 0; k < 3; ++k)
        if (triangles[3 * f + k] == v) {
          Eigen::Vector3d n(&corner_normals[9 * std::size_t(f) + 3 * std::size_t(k)]);
          if (!(n.norm() > 0)) return fn;
          n.normalize();
          return fn.dot(n) < 0 ? Eigen::Vector3d(-n) : n;
        }
      return fn;
    };
    const double floor = params.flat_curvature / ebar;
    const double cos_orthogonal = std::cos(params.orthogonal_angle_deg * kDeg);
    for (std::size_t ci = 0; ci < chains.size(); ++ci) {
      const Chain& ch = chains[ci];
      const YAML::Node& node = curve_nodes[ci];
      if (!ch.usable) {
        ++r.n_unusable;
        continue;
      }
      AbcCurve out;
      out.abc_type = node["type"] ? node["type"].as<std::string>() : "";
      out.abc_sharp = node["sharp"] && node["sharp"].as<bool>();
      const std::size_t n_edges = ch.closed ? ch.v.size() : ch.v.size() - 1;
      std::vector<double> angles;
      std::size_t seam = 0, boundary = 0, missing = 0;
      std::array<std::size_t, 6> votes{};
      std::size_t convex = 0, concave = 0;
      std::size_t gap_edges = 0, across_edges = 0;  // gap verdicts / of them, one facet across
      for (std::size_t k = 0; k < n_edges; ++k) {
        const std::uint32_t a = ch.v[k], b = ch.v[(k + 1) % ch.v.size()];
        const auto& slot = edge_faces.at(edge_key(a, b));
        if (slot[2] == 0) {
          ++missing;
          continue;
        }
        if (slot[2] == 1) {
          ++boundary;
          continue;
        }
        const std::uint32_t fa = slot[0], fb = slot[1];
        const std::uint32_t sa = face_surface[fa], sb = face_surface[fb];
        if (sa == kNoSurface && sb == kNoSurface) {
          ++missing;
          continue;
        }
        if (sa == sb) {
          ++seam;
          continue;
        }
        // At both ends of the edge: the angle between the sides' normals, and the verdict.
        bool gap_here = false, curved_a = false;
        for (const std::uint32_t v : {a, b}) {
          const Eigen::Vector3d na = normal_at(fa, v), nb = normal_at(fb, v);
          const double angle = std::acos(std::clamp(na.dot(nb), -1.0, 1.0)) / kDeg;
          angles.push_back(angle);
          // Convex where the other side's face folds away from this side's normal.
          const Eigen::Vector3d pa = pos(a);
          std::uint32_t opposite = triangles[3 * fb];
          for (int j = 0; j < 3; ++j)
            if (triangles[3 * fb + j] != a && triangles[3 * fb + j] != b) opposite = triangles[3 * fb + j];
          (face_normal(fa).dot(pos(opposite) - pa) < 0 ? convex : concave) += 1;
          if (angle >= params.tangent_angle_deg) continue;  // judged by the angle below
          const Eigen::Vector3d n = (na + nb).normalized();
          const Eigen::Vector3d tangent = (pos(b) - pos(a)).normalized();
          Eigen::Vector3d across = n.cross(tangent);
          if (!(across.norm() > 0)) continue;
          across.normalize();
          const bool known = sa < surfaces.size() && sb < surfaces.size();
          const std::optional<Surface::Shape> A = known ? surfaces[sa].shape(pos(v), na) : std::nullopt;
          const std::optional<Surface::Shape> B = known ? surfaces[sb].shape(pos(v), nb) : std::nullopt;
          if (!A || !B) {
            ++votes[std::size_t(Verdict::unknown)];
            continue;
          }
          struct Side {
            double k1, k2, across;
            Eigen::Vector3d d1;
          };
          auto side = [&](const Surface::Shape& s) {
            const double ca = s.around.dot(across), cm = s.meridian.dot(across);
            const bool around_first = std::abs(s.k_around) >= std::abs(s.k_meridian);
            return Side{around_first ? s.k_around : s.k_meridian, around_first ? s.k_meridian : s.k_around,
                        s.k_around * ca * ca + s.k_meridian * cm * cm, around_first ? s.around : s.meridian};
          };
          const Side sA = side(*A), sB = side(*B);
          const double mA = std::max(std::abs(sA.k1), floor), mB = std::max(std::abs(sB.k1), floor);
          Verdict verdict = Verdict::none;
          if (std::max(mA, mB) > params.gap_ratio * std::min(mA, mB)) {
            verdict = Verdict::gap;
          } else if (std::abs(sA.across) >= floor && std::abs(sB.across) >= floor && (sA.across > 0) != (sB.across > 0)) {
            verdict = Verdict::sign;
          } else if (std::abs(sA.k1) >= floor && std::abs(sB.k1) >= floor &&
                     std::abs(sA.k2) <= params.anisotropy * std::abs(sA.k1) &&
                     std::abs(sB.k2) <= params.anisotropy * std::abs(sB.k1)) {
            // The line fields d1 d1ᵀ differ by more than the angle: |cos| of the directions.
            if (std::abs(sA.d1.dot(sB.d1)) < cos_orthogonal) verdict = Verdict::orthogonal;
          }
          ++votes[std::size_t(verdict)];
          if (verdict == Verdict::gap) {
            gap_here = true, curved_a = std::abs(sA.k1) >= std::abs(sB.k1);
            // The kind of a fillet boundary is the curved side's.
            const Side& curved = std::abs(sA.k1) >= std::abs(sB.k1) ? sA : sB;
            (curved.k1 > 0 ? convex : concave) += 2;
          } else if (verdict == Verdict::orthogonal) {
            (sA.k1 + sB.k1 > 0 ? convex : concave) += 2;
          }
        }
        if (gap_here) {
          ++gap_edges;
          const std::uint32_t f = curved_a ? fa : fb;
          for (int j = 0; j < 3; ++j) {
            const std::uint32_t c = triangles[3 * f + j];
            if (c != a && c != b && c < nv && on_border[c]) ++across_edges;
          }
        }
      }
      const std::size_t judged = n_edges - missing - boundary - seam;
      if (seam > 0 && seam >= judged) {
        ++r.n_seams;
        continue;
      }
      if (missing == n_edges) {
        ++r.n_unusable;
        continue;
      }
      out.line.closed = ch.closed && missing == 0;
      for (const std::uint32_t v : ch.v) out.line.points.push_back(pos(v));
      out.angle_deg = median(angles);
      if (judged == 0) {
        out.optional = true, out.reason = "boundary";
      } else if (out.angle_deg >= params.sharp_angle_deg) {
        out.line.c0 = true, out.line.cause = LineCause::sharp;
      } else if (out.angle_deg >= params.tangent_angle_deg) {
        out.optional = true, out.reason = "faint crease";
        out.line.c0 = true, out.line.cause = LineCause::sharp;
      } else {
        // The majority of the vertex verdicts; unknown surfaces (free-form) make it optional.
        std::size_t best = std::size_t(Verdict::none);
        for (std::size_t k = 0; k < votes.size(); ++k)
          if (votes[k] > votes[best]) best = k;
        const auto v = static_cast<Verdict>(best);
        if (v == Verdict::unknown || v == Verdict::none) {
          out.optional = true, out.reason = v == Verdict::unknown ? "free-form side" : "no feature";
        } else if (v == Verdict::gap && params.one_facet_blends_optional && 2 * across_edges > gap_edges) {
          // No mesh vertex inside the blend along most of the curve: the mesh is a chamfer here.
          out.optional = true, out.reason = "blend one facet across";
          out.line.cause = LineCause::gap;
        } else {
          out.line.cause = v == Verdict::gap ? LineCause::gap : v == Verdict::sign ? LineCause::sign : LineCause::orthogonal;
        }
      }
      out.line.kind = out.line.cause == LineCause::sign && !out.line.c0 && !out.optional
                          ? LineKind::inflection
                          : (convex >= concave ? LineKind::convex : LineKind::concave);
      out.line.id = static_cast<int>(r.curves.size());
      if (out.optional) ++r.n_optional;
      else if (out.line.c0) ++r.n_sharp, r.n_sharp_disagree += !out.abc_sharp;
      else ++r.n_c1, r.n_sharp_disagree += out.abc_sharp;
      r.curves.push_back(std::move(out));
    }
  } catch (const YAML::Exception& e) {
    bad(name, std::string("unexpected ABC feature content: ") + e.what());
  }
  return r;
}

AbcModel load_abc_model(const std::filesystem::path& obj, const std::filesystem::path& yml,
                        const AbcTruthParams& params) {
  const std::string text = detail::read_text(obj);
  MeshData data = read_obj(text, obj.string());
  const std::vector<double> normals = obj_corner_normals(text, obj.string());
  AbcModel m;
  m.mesh = build_mesh(data.positions, data.triangles);
  m.truth = abc_truth(data.positions, data.triangles, normals, detail::read_text(yml), yml.string(),
                      m.mesh.mean_edge_length, params);
  return m;
}

std::string abc_truth_json(const AbcTruthResult& truth, double ebar, const std::string& source) {
  nlohmann::json curves = nlohmann::json::array();
  for (const AbcCurve& c : truth.curves) {
    nlohmann::json pts = nlohmann::json::array();
    for (const Eigen::Vector3d& p : c.line.points) pts.push_back({p.x(), p.y(), p.z()});
    nlohmann::json j = {{"id", c.line.id},
                        {"cause", to_string(c.line.cause)},
                        {"continuity", c.line.c0 ? "C0" : "C1"},
                        {"kind", to_string(c.line.kind)},
                        {"closed", c.line.closed},
                        {"abc_type", c.abc_type},
                        {"abc_sharp", c.abc_sharp},
                        {"angle_deg", c.angle_deg}};
    if (c.optional) j["optional"] = true, j["optional_reason"] = c.reason;
    j["points"] = std::move(pts);
    curves.push_back(std::move(j));
  }
  nlohmann::json doc = {{"format", "featurelines.truth/1"},
                        {"source", source},
                        {"mean_edge_length", ebar},
                        {"curves", std::move(curves)}};
  return doc.dump(1) + "\n";
}

}  // namespace fl
