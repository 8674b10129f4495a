// `featurelines bench abc DIR`: every ABC model pair of a folder (*_trimesh_*.obj with its
// *_features_*.yml) scored against its truth (abc_truth.h), by the tensor method (CAD path,
// default parameters) and by the dihedral baseline, in one table with medians. With --segment:
// the segmentation (extract --segment) scored against the YAML's surfaces instead
// (evaluate_regions.h: purity, completeness, type accuracy, radius errors).
#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "commands.h"
#include "featurelines/abc_truth.h"
#include "featurelines/cancel.h"
#include "featurelines/dihedral.h"
#include "featurelines/errors.h"
#include "featurelines/evaluate.h"
#include "featurelines/evaluate_regions.h"
#include "featurelines/parameters.h"
#include "featurelines/pipeline.h"

namespace fl::app {
namespace {

namespace fs = std::filesystem;

struct BenchAbcOptions {
  std::string dir;
  double dihedral_angle = 30.0;
  double tau = 1.5;
  bool json = false;
  bool segment = false;
  AbcTruthParams truth;           // --one-facet-blends-required: the old truth rule
  std::vector<std::string> set;   // --set NAME=VALUE: parameters() overrides for the tensor method
  ExtractParams params() const {  // the CAD path with the overrides (a bad one throws first)
    ParameterOverrides overrides;
    for (const std::string& kv : set) {
      const std::size_t eq = kv.find('=');
      if (eq == std::string::npos) throw InvalidInput("--set " + kv + ": expected NAME=VALUE");
      const ParameterInfo& p = parameter(kv.substr(0, eq));
      overrides.emplace_back(p.name, parse_value(p, kv.substr(eq + 1)));
    }
    return make_params("cad", overrides);
  }
};

// The pairs of a folder: "<id>_<hash>_trimesh_<k>.obj" with "<id>_<hash>_features_<k>.yml",
// sorted by name so that the table's order does not depend on the file system.
std::vector<std::pair<fs::path, fs::path>> abc_pairs(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw IoError(dir.string() + ": not a directory");
  std::vector<std::pair<fs::path, fs::path>> pairs;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const std::size_t at = name.rfind("_trimesh_");
    if (at == std::string::npos || entry.path().extension() != ".obj") continue;
    const std::string yml = name.substr(0, at) + "_features_" +
                            name.substr(at + 9, name.size() - at - 9 - 4) + ".yml";
    if (fs::exists(dir / yml)) pairs.emplace_back(entry.path(), dir / yml);
  }
  std::sort(pairs.begin(), pairs.end());
  if (pairs.empty()) throw InvalidInput(dir.string() + ": no ABC model pairs (*_trimesh_*.obj with *_features_*.yml)");
  return pairs;
}

double median_of(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

struct Scores {
  double sharp = std::nan(""), c1 = std::nan(""), precision = std::nan(""), integrity = std::nan("");
  std::size_t lines = 0;
};

// sharp: recall of the required sharp curves by C0 lines; c1: recall of the required C1 curves
// by C1 lines only ("strict": a fillet boundary found as a sharp line does not count);
// precision: line length within τ of any kept truth curve, required or optional; integrity:
// the length-weighted mean share of a required curve covered by its best single line (any
// class: a whole edge drawn as one line is 1, in three pieces about 1/3; evaluate.h).
Scores score(const std::vector<FeatureLine>& lines, const AbcTruthResult& truth, double ebar, double tau) {
  std::vector<FeatureLine> sharp, c1, all, c0_lines, c1_lines;
  for (const AbcCurve& c : truth.curves) {
    all.push_back(c.line);
    if (c.optional) continue;
    (c.line.c0 ? sharp : c1).push_back(c.line);
  }
  for (const FeatureLine& l : lines) (l.c0 ? c0_lines : c1_lines).push_back(l);
  EvaluateParams p;
  p.tau = tau;
  Scores s;
  s.lines = lines.size();
  if (!sharp.empty()) s.sharp = evaluate_lines(sharp, c0_lines, ebar, p).recall;
  if (!c1.empty()) s.c1 = evaluate_lines(c1, c1_lines, ebar, p).recall;
  if (!lines.empty() && !all.empty()) s.precision = evaluate_lines(all, lines, ebar, p).precision;
  std::vector<FeatureLine> required = sharp;
  required.insert(required.end(), c1.begin(), c1.end());
  if (!required.empty()) s.integrity = evaluate_lines(required, lines, ebar, p).integrity;
  return s;
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw IoError(p.string() + ": cannot read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A table cell: the number in format f, or "–" where there is nothing to measure (NaN).
std::string fmt(double x, const char* f = "%.3f") {
  if (std::isnan(x)) return std::string("–");
  char buf[32];
  std::snprintf(buf, sizeof buf, f, x);
  return std::string(buf);
}

// --segment: every model segmented with the default parameters and scored on the faces of its
// analytic surfaces (planes, cylinders, cones, spheres, tori; the ABC targets).
void run_bench_abc_segment(const BenchAbcOptions& o, const std::vector<std::pair<fs::path, fs::path>>& pairs) {
  if (!o.json)
    std::printf("| model | faces | analytic surfaces / area | regions | purity | completeness | type acc. "
                "| radius err. median / worst | fillets on cyl./tori, radius err. median | extract / segment s |\n"
                "|---|---|---|---|---|---|---|---|---|---|\n");
  nlohmann::json rows = nlohmann::json::array();
  std::vector<double> pu, co, ty, re, fe;
  std::size_t failed = 0;
  for (const auto& [obj, yml] : pairs) {
    throw_if_cancelled();
    const std::string model = obj.filename().string().substr(0, 8);
    try {
      const AbcModel m = load_abc_model(obj, yml);
      const std::size_t nf = m.mesh.n_faces();
      const AbcTruthFaces truth = abc_truth_faces(read_file(yml), nf, yml.string());
      ExtractParams params = o.params();
      params.segment = true;
      const auto t0 = std::chrono::steady_clock::now();
      const ExtractResult r = extract(m.mesh, params);
      const double total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      double seg_ms = 0;
      for (const auto& [stage, ms] : r.timings_ms)
        if (stage == "segment") seg_ms = ms;
      std::vector<double> weight = face_geometry(m.mesh).areas;
      double analytic_area = 0, area = 0;
      for (std::size_t f = 0; f < nf; ++f) {
        area += weight[f];
        weight[f] *= truth.analytic[f];
        analytic_area += weight[f];
      }
      std::size_t n_analytic = 0;
      for (const TruthFace& tf : truth.faces) n_analytic += tf.surface.type != PrimitiveType::freeform;
      if (!(analytic_area > 0)) throw InvalidInput("no face lies on an analytic surface");
      const RegionEvaluation e =
          evaluate_regions(truth.face_truth, truth.faces, to_regions_file(r.segmentation), weight);
      pu.push_back(e.purity), co.push_back(e.completeness), ty.push_back(e.type_accuracy);
      re.push_back(e.radius_error_median), fe.push_back(e.fillet_radius_error_median);
      auto j = [](double x) { return std::isnan(x) ? nlohmann::json() : nlohmann::json(x); };
      rows.push_back({{"model", obj.filename().string()}, {"faces", nf}, {"analytic_surfaces", n_analytic},
                      {"analytic_area_share", analytic_area / area}, {"regions", e.n_regions},
                      {"purity", j(e.purity)}, {"completeness", j(e.completeness)},
                      {"type_accuracy", j(e.type_accuracy)},
                      {"radius_error", {{"median", j(e.radius_error_median)}, {"max", j(e.radius_error_max)}}},
                      {"fillets", {{"found", e.n_fillets_found}, {"radius_error_median", j(e.fillet_radius_error_median)}}},
                      {"extract_s", total_s}, {"segment_s", seg_ms / 1000}});
      if (!o.json)
        std::printf("| %s | %zu | %zu / %.0f %% | %zu | %s | %s | %s | %s / %s %% | %zu, %s %% | %.2f / %.2f |\n",
                    model.c_str(), nf, n_analytic, 100 * analytic_area / area, e.n_regions, fmt(e.purity).c_str(),
                    fmt(e.completeness).c_str(), fmt(e.type_accuracy).c_str(),
                    fmt(100 * e.radius_error_median, "%.2f").c_str(), fmt(100 * e.radius_error_max, "%.1f").c_str(),
                    e.n_fillets_found, fmt(100 * e.fillet_radius_error_median, "%.2f").c_str(), total_s, seg_ms / 1000);
      std::fflush(stdout);
    } catch (const InvalidInput& e) {
      ++failed;
      rows.push_back({{"model", obj.filename().string()}, {"error", e.what()}});
      if (!o.json) std::printf("| %s | failed: %s |\n", model.c_str(), e.what());
    }
  }
  if (o.json) {
    nlohmann::json doc = {{"format", "featurelines.bench.abc_segment/1"}, {"rows", rows}, {"failed", failed}};
    std::printf("%s\n", doc.dump(1).c_str());
    return;
  }
  std::printf("| **median** (%zu models, %zu failed) | | | | %s | %s | %s | %s %% | %s %% | |\n", pairs.size() - failed,
              failed, fmt(median_of(pu)).c_str(), fmt(median_of(co)).c_str(), fmt(median_of(ty)).c_str(),
              fmt(100 * median_of(re), "%.2f").c_str(), fmt(100 * median_of(fe), "%.2f").c_str());
}

void run_bench_abc(const BenchAbcOptions& o) {
  const ExtractParams params = o.params();
  const auto pairs = abc_pairs(o.dir);
  if (o.segment) {
    run_bench_abc_segment(o, pairs);
    return;
  }
  if (!o.json)
    std::printf("| model | faces | truth sharp / C1 / optional (ē) | sharp recall | C1 recall (strict) | precision "
                "| integrity | lines | dihedral %g°: sharp recall | precision | integrity | lines |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|\n",
                o.dihedral_angle);
  nlohmann::json rows = nlohmann::json::array();
  std::vector<double> ts, tc, tp, ti, ds, dp, di;
  std::size_t failed = 0;
  for (const auto& [obj, yml] : pairs) {
    throw_if_cancelled();
    const std::string model = obj.filename().string().substr(0, 8);
    try {
      const AbcModel m = load_abc_model(obj, yml, o.truth);
      const double ebar = m.mesh.mean_edge_length;
      double len[3] = {0, 0, 0};
      for (const AbcCurve& c : m.truth.curves)
        len[c.optional ? 2 : (c.line.c0 ? 0 : 1)] += polyline_length(c.line) / ebar;
      const ExtractResult r = extract(m.mesh, params);
      const Scores ours = score(r.tracing.lines, m.truth, ebar, o.tau);
      const Scores base = score(dihedral_lines(m.mesh, {o.dihedral_angle}), m.truth, ebar, o.tau);
      ts.push_back(ours.sharp), tc.push_back(ours.c1), tp.push_back(ours.precision), ti.push_back(ours.integrity);
      ds.push_back(base.sharp), dp.push_back(base.precision), di.push_back(base.integrity);
      auto j = [](double x) { return std::isnan(x) ? nlohmann::json() : nlohmann::json(x); };
      rows.push_back({{"model", obj.filename().string()}, {"faces", m.mesh.n_faces()},
                      {"truth_length", {{"sharp", len[0]}, {"c1", len[1]}, {"optional", len[2]}}},
                      {"tensor", {{"sharp_recall", j(ours.sharp)}, {"c1_recall", j(ours.c1)},
                                  {"precision", j(ours.precision)}, {"integrity", j(ours.integrity)},
                                  {"lines", ours.lines}}},
                      {"dihedral", {{"sharp_recall", j(base.sharp)}, {"precision", j(base.precision)},
                                    {"integrity", j(base.integrity)}, {"lines", base.lines}}}});
      if (!o.json)
        std::printf("| %s | %zu | %.0f / %.0f / %.0f | %s | %s | %s | %s | %zu | %s | %s | %s | %zu |\n", model.c_str(),
                    m.mesh.n_faces(), len[0], len[1], len[2], fmt(ours.sharp).c_str(), fmt(ours.c1).c_str(),
                    fmt(ours.precision).c_str(), fmt(ours.integrity).c_str(), ours.lines, fmt(base.sharp).c_str(),
                    fmt(base.precision).c_str(), fmt(base.integrity).c_str(), base.lines);
      std::fflush(stdout);
    } catch (const InvalidInput& e) {
      // One bad model must not hide the others' scores: it is listed and counted as failed.
      ++failed;
      rows.push_back({{"model", obj.filename().string()}, {"error", e.what()}});
      if (!o.json) std::printf("| %s | failed: %s |\n", model.c_str(), e.what());
    }
  }
  if (o.json) {
    nlohmann::json doc = {{"format", "featurelines.bench.abc/1"}, {"dihedral_angle_deg", o.dihedral_angle},
                          {"tau", o.tau}, {"rows", rows}, {"failed", failed}};
    std::printf("%s\n", doc.dump(1).c_str());
    return;
  }
  std::printf("| **median** (%zu models, %zu failed) | | | %s | %s | %s | %s | | %s | %s | %s | |\n", pairs.size() - failed,
              failed, fmt(median_of(ts)).c_str(), fmt(median_of(tc)).c_str(), fmt(median_of(tp)).c_str(),
              fmt(median_of(ti)).c_str(), fmt(median_of(ds)).c_str(), fmt(median_of(dp)).c_str(),
              fmt(median_of(di)).c_str());
  auto lowest = [](const std::vector<double>& v) {
    double m = std::nan("");
    for (double x : v)
      if (!std::isnan(x) && !(x >= m)) m = x;
    return m;
  };
  std::printf("| **lowest** | | | %s | %s | %s | %s | | %s | %s | %s | |\n", fmt(lowest(ts)).c_str(),
              fmt(lowest(tc)).c_str(), fmt(lowest(tp)).c_str(), fmt(lowest(ti)).c_str(), fmt(lowest(ds)).c_str(),
              fmt(lowest(dp)).c_str(), fmt(lowest(di)).c_str());
}

}  // namespace

void add_bench_abc_command(CLI::App& bench) {
  auto o = std::make_shared<BenchAbcOptions>();
  CLI::App* cmd = bench.add_subcommand(
      "abc", "Feature lines on ABC models (a folder of *_trimesh_*.obj + *_features_*.yml): tensor method vs dihedral baseline.");
  cmd->add_option("dir", o->dir, "Folder of ABC model pairs")->required();
  cmd->add_option("--dihedral-angle", o->dihedral_angle, "Threshold of the dihedral baseline [degrees, default 30]")
      ->check(CLI::Range(1.0, 179.0));
  cmd->add_option("--tau", o->tau, "Match distance in mean edge lengths [default 1.5]")->check(CLI::PositiveNumber);
  cmd->add_flag("--json", o->json, "Print JSON instead of the table");
  cmd->add_option("--set", o->set,
                  "NAME=VALUE: a method parameter of the tensor method (any of extract's, by its "
                  "snake_case name, e.g. shallow_crease_angle_deg=15); repeatable")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_flag("--one-facet-blends-required{false}", o->truth.one_facet_blends_optional,
                "Truth: keep fillet boundaries required C1 where the mesh has no vertex inside the fillet (the old "
                "rule; docs/generator.md)");
  cmd->add_flag("--segment", o->segment,
                "Score the segmentation (extract --segment) against the YAML surfaces instead: purity, "
                "completeness, type accuracy, radius errors over the analytic surfaces");
  cmd->callback([o] { run_bench_abc(*o); });
}

}  // namespace fl::app
