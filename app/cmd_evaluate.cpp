// `featurelines evaluate TRUTH LINES`: recall, precision, kind accuracy, integrity and distances
// of extracted lines against exact truth (include/featurelines/evaluate.h).
#include <cmath>
#include <cstdio>
#include <iostream>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "commands.h"
#include "featurelines/errors.h"
#include "featurelines/evaluate.h"
#include "featurelines/evaluate_regions.h"
#include "featurelines/io.h"
#include "featurelines/mesh.h"
#include "featurelines/lines.h"

namespace fl::app {

namespace {

struct EvaluateOptions {
  std::string truth, lines;
  EvaluateParams params;
  double edge_length = 0.0;  // 0: from the truth file
  bool json = false;
  bool per_curve = false;
  std::string regions, mesh;  // --regions R.json [--mesh M]: score a segmentation too
};

// Segmentation scores (issue 14): truth faces vs STEM.regions.json, weighted by the areas of
// the mesh (--mesh, else STEM.vertices.ply beside the regions file, else face counts).
RegionEvaluation score_regions(const EvaluateOptions& o, const TruthFile& truth) {
  if (truth.faces.empty()) throw InvalidInput(o.truth + ": no truth \"faces\" to score --regions against");
  const RegionsFile regions = read_regions_json(o.regions);
  std::string mesh_path = o.mesh;
  const std::string suffix = ".regions.json";
  if (mesh_path.empty() && o.regions.size() > suffix.size() &&
      o.regions.compare(o.regions.size() - suffix.size(), suffix.size(), suffix) == 0) {
    const std::string sibling = o.regions.substr(0, o.regions.size() - suffix.size()) + ".vertices.ply";
    std::error_code ec;
    if (std::filesystem::exists(sibling, ec)) mesh_path = sibling;
  }
  std::vector<double> area(truth.face_region.size(), 1.0);
  if (!mesh_path.empty()) {
    MeshData data = read_mesh(mesh_path);
    const TriMesh mesh = build_mesh(std::move(data.positions), std::move(data.triangles));
    if (mesh.n_faces() != area.size())
      throw InvalidInput(mesh_path + ": " + std::to_string(mesh.n_faces()) + " faces, the truth has " +
                         std::to_string(area.size()));
    area = face_geometry(mesh).areas;
  }
  return evaluate_regions(truth.face_region, truth.faces, regions, area);
}

std::string pct(double v) {
  if (!std::isfinite(v)) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f%%", 100.0 * v);
  return buf;
}

std::string num(double v) {
  if (!std::isfinite(v)) return "n/a";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

void run_evaluate(const EvaluateOptions& o) {
  const TruthFile truth = read_truth_json(o.truth);
  const TruthFile lines = read_truth_json(o.lines);
  double e = o.edge_length > 0 ? o.edge_length : truth.mean_edge_length;
  if (!(e > 0)) e = lines.mean_edge_length;
  if (!(e > 0))
    throw InvalidInput(o.truth + ": no \"mean_edge_length\"; pass --edge-length");
  const EvaluationResult r = evaluate_lines(truth.curves, lines.curves, e, o.params);
  std::optional<RegionEvaluation> seg;
  if (!o.regions.empty()) seg = score_regions(o, truth);
  if (o.json) {
    if (!seg) {
      std::cout << evaluation_json(r);
      return;
    }
    nlohmann::json doc = nlohmann::json::parse(evaluation_json(r));
    doc["regions"] = nlohmann::json::parse(region_evaluation_json(*seg));
    std::cout << doc.dump(1) << "\n";
    return;
  }

  std::cout << "tau " << num(r.tau) << " mean edge lengths (mean edge length " << r.mean_edge_length
            << ")\n"
            << "recall        " << pct(r.recall) << " of " << num(r.truth_length / e)
            << " edge lengths of truth\n"
            << "precision     " << pct(r.precision) << " of " << num(r.extracted_length / e)
            << " edge lengths extracted\n"
            << "f1            " << num(r.f1) << "\n"
            << "kind accuracy " << pct(r.kind_accuracy) << "\n"
            << "distance      mean " << num(r.mean_distance) << ", p50 " << num(r.p50_distance)
            << ", p95 " << num(r.p95_distance) << " edge lengths (extracted -> truth)\n"
            << "integrity     mean " << num(r.integrity) << ", worst " << num(r.integrity_worst);
  if (r.integrity_worst_curve >= 0)
    std::cout << " (curve " << truth.curves[std::size_t(r.integrity_worst_curve)].id << ")";
  std::cout << " (share of a curve covered by its best single line)\n"
            << "lines         " << r.n_lines << " extracted, " << r.n_curves << " truth curves: "
            << r.matched_lines << " matched to a curve (" << num(r.lines_per_curve) << " per curve), "
            << r.unmatched_lines << " to none; a curve has " << num(r.matched_lines_mean)
            << " matched lines on average\n"
            << "length ratio  " << num(r.length_ratio) << " (extracted length within tau / truth length)\n";
  for (int c = 0; c < 4; ++c)
    if (r.per_cause[c].truth_length > 0)
      std::cout << "recall " << to_string(static_cast<LineCause>(c)) << std::string(11 - std::string(to_string(static_cast<LineCause>(c))).size(), ' ')
                << pct(r.per_cause[c].recall) << "\n";
  if (o.per_curve) {
    std::cout << "per truth curve (id cause kind length: recall, integrity, matched lines, "
                 "length ratio):\n";
    for (std::size_t k = 0; k < r.per_curve.size(); ++k) {
      const FeatureLine& c = truth.curves[k];
      const CurveEvaluation& v = r.per_curve[k];
      std::cout << "  " << c.id << " " << to_string(c.cause) << " " << to_string(c.kind) << " "
                << num(v.truth_length / e) << ": " << pct(v.recall) << "  " << num(v.integrity) << "  "
                << v.matched_lines << "  " << num(v.length_ratio) << "\n";
    }
  }
  if (seg) std::cout << region_evaluation_text(*seg);
}

}  // namespace

void add_evaluate_command(CLI::App& app) {
  auto o = std::make_shared<EvaluateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "evaluate", "Compare extracted lines (lines.json) with exact truth curves (truth.json).");
  cmd->add_option("truth", o->truth, "Truth file (featurelines.truth/1)")->required();
  cmd->add_option("lines", o->lines, "Lines file (featurelines.lines/1 or truth/1)")->required();
  cmd->add_option("--tau", o->params.tau, "Match distance in mean edge lengths [default 1.5]")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--edge-length", o->edge_length,
                  "Mean edge length in model units [default: the truth file's]")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--per-curve", o->per_curve, "Also list every truth curve's recall, integrity, matched lines and length ratio");
  cmd->add_option("--regions", o->regions,
                  "Also score a segmentation (STEM.regions.json of extract --segment) against the "
                  "truth faces: purity, completeness, type accuracy, radius errors");
  cmd->add_option("--mesh", o->mesh,
                  "Mesh whose face areas weight --regions [default: STEM.vertices.ply beside it, "
                  "else face counts]");
  cmd->add_flag("--json", o->json, "Print the report as JSON (featurelines.evaluation/1)");
  cmd->callback([o] { run_evaluate(*o); });
}

}  // namespace fl::app
