// `featurelines abc-truth MESH.obj FEATURES.yml -o TRUTH.json`: an ABC model's B-rep curves as a
// truth file (include/featurelines/abc_truth.h; rules in docs/generator.md, "ABC models").
#include <cstdio>
#include <memory>
#include <string>

#include "commands.h"
#include "featurelines/abc_truth.h"
#include "featurelines/io.h"

namespace fl::app {
namespace {

struct AbcTruthOptions {
  std::string obj, yml, out;
  AbcTruthParams params;
};

void run_abc_truth(const AbcTruthOptions& o) {
  const AbcModel m = load_abc_model(o.obj, o.yml, o.params);
  const AbcTruthResult& t = m.truth;
  AtomicFile file(o.out, false);
  file.stream() << abc_truth_json(t, m.mesh.mean_edge_length, "featurelines abc-truth " + o.obj + " " + o.yml);
  file.commit();
  std::fprintf(stderr,
               "abc-truth: %zu curves: %zu sharp, %zu C1, %zu optional; %zu seams and %zu unusable dropped; "
               "%zu required curves whose ABC 'sharp' flag disagrees\n",
               t.n_yaml_curves, t.n_sharp, t.n_c1, t.n_optional, t.n_seams, t.n_unusable, t.n_sharp_disagree);
}

}  // namespace

void add_abc_truth_command(CLI::App& app) {
  auto o = std::make_shared<AbcTruthOptions>();
  CLI::App* cmd = app.add_subcommand(
      "abc-truth", "Truth curves (featurelines.truth/1) of an ABC model from its trimesh obj and features yml.");
  cmd->add_option("mesh", o->obj, "The model's *_trimesh_*.obj")->required()->check(CLI::ExistingFile);
  cmd->add_option("features", o->yml, "The model's *_features_*.yml")->required()->check(CLI::ExistingFile);
  cmd->add_option("-o,--output", o->out, "Truth file to write")->required();
  cmd->add_option("--sharp-angle", o->params.sharp_angle_deg,
                  "Sides' normals differ by at least this: sharp (C0) [degrees, default 15]")
      ->check(CLI::Range(0.1, 179.0));
  cmd->add_option("--tangent-angle", o->params.tangent_angle_deg,
                  "Below this the sides are tangent and judged by curvature; between: optional [degrees, default 3]")
      ->check(CLI::Range(0.0, 179.0));
  cmd->add_flag("--one-facet-blends-required{false}", o->params.one_facet_blends_optional,
                "Keep a fillet boundary required C1 where the mesh has no vertex inside the fillet (one facet "
                "across: a chamfer on the mesh); by default such curves are optional (docs/generator.md)");
  cmd->callback([o] {
    if (o->params.tangent_angle_deg > o->params.sharp_angle_deg)
      throw CLI::ValidationError("--tangent-angle", "must not exceed --sharp-angle");
    run_abc_truth(*o);
  });
}

}  // namespace fl::app
