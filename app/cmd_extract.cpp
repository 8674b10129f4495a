// `featurelines extract`: read, run the method, write STEM.vertices.ply, STEM.lines.json and
// STEM.lines.obj, print a summary. The method's flags come from the parameter table
// (parameters.h) through add_extract_options().
#include <tbb/global_control.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "commands.h"
#include "extract_run.h"
#include "progress.h"

namespace fl::app {
namespace {

struct ExtractCommand {
  std::string input;
  std::string outdir;
  bool quiet = false;
  bool timings = false;  // --timings: the stage table on stderr
  int threads = 0;
  std::shared_ptr<ExtractOptions> options = std::make_shared<ExtractOptions>();
};

// --timings: lines.json's "timings_ms" as a table in the order the stages ran, with each
// stage's share of the total (the summary's one-line list is hard to read for a dozen stages).
void print_timings(const ExtractRun& run) {
  const auto timings = run_timings_ms(run.result, run.info);
  const double total = timings.back().second;
  std::fprintf(stderr, "%-22s %10s %6s\n", "stage", "ms", "share");
  for (const auto& [name, ms] : timings)
    std::fprintf(stderr, "%-22s %10.1f %5.1f%%\n", name.c_str(), ms, total > 0.0 ? 100.0 * ms / total : 0.0);
}

void run_extract(const ExtractCommand& c) {
  std::unique_ptr<tbb::global_control> threads;
  if (c.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    std::size_t(c.threads));
  Progress progress(!c.quiet);
  const std::string stem = std::filesystem::path(c.input).stem().string();
  const ExtractRun run = extract_file(*c.options, c.input, c.outdir, stem, &progress);
  progress.done();
  if (c.quiet) {
    if (c.timings) print_timings(run);
    return;
  }

  const ExtractResult& result = run.result;
  const RunInfo& info = run.info;
  const DetectionResult& d = result.detection;
  std::size_t kinds[3] = {0, 0, 0}, c0 = 0;
  for (const FeatureLine& l : result.tracing.lines) ++kinds[int(l.kind)], c0 += l.c0;
  std::printf("featurelines: %s: %zu vertices, %zu faces, mean edge %.4g\n", c.input.c_str(),
              run.mesh.n_vertices(), run.mesh.n_faces(), run.mesh.mean_edge_length);
  std::printf("  mode: %s -> %s path", run.mode.requested.c_str(), run.mode.path.c_str());
  if (run.mode.estimated) std::printf(" (noise estimate %.3g mean edges)", run.mode.noise.level);
  if (run.mode.smoothing_iterations > 0)
    std::printf("; tensor smoothing %d iterations, %d-ring", run.mode.smoothing_iterations, run.mode.ring);
  std::printf("\n");
  for (const auto& w : info.warnings) std::printf("  warning: %s\n", w.c_str());
  std::printf("  saliency: %zu surface, %zu crease, %zu corner (crease angle %g deg)\n",
              result.n_surface, result.n_crease, result.n_corner, run.params.saliency.crease_angle_deg);
  std::printf("  points: %zu (C0 sharp %zu, C1 gap %zu, C2 orthogonal %zu, C3 sign %zu; %zu isolated removed;"
              " flat below %.4g/mean edge)\n",
              d.n_points, d.n_sharp, d.n_gap, d.n_orthogonal, d.n_sign, d.n_filtered_out, d.flat_floor);
  std::printf("  lines: %zu (%zu C0, %zu C1; %zu convex, %zu concave, %zu inflection)\n",
              result.tracing.lines.size(), c0, result.tracing.lines.size() - c0, kinds[0], kinds[1],
              kinds[2]);
  if (run.params.segment) {
    const SegmentationResult& sg = result.segmentation;
    std::size_t types[6] = {0, 0, 0, 0, 0, 0}, fillets = 0, chamfers = 0;
    for (const Region& reg : sg.regions)
      ++types[int(reg.fit.primitive.type)], fillets += reg.fillet.has_value(),
          chamfers += reg.chamfer.has_value();
    std::printf("  regions: %zu (%zu plane, %zu cylinder, %zu cone, %zu sphere, %zu torus, %zu "
                "freeform; %zu fillets, %zu chamfers)\n",
                sg.regions.size(), types[0], types[1], types[2], types[3], types[4], types[5],
                fillets, chamfers);
  }
  std::printf("  timings ms:");
  for (const auto& [n, ms] : run_timings_ms(result, info)) std::printf(" %s %.1f", n.c_str(), ms);
  std::printf("\n");
  std::printf("  wrote %s/%s.{vertices.ply,lines.json,lines.obj%s}\n", c.outdir.c_str(), stem.c_str(),
              run.params.segment ? ",regions.json" : "");
  if (c.timings) {
    std::fflush(stdout);  // the table comes after the summary when both go to one terminal
    print_timings(run);
  }
}

}  // namespace

void add_extract_command(CLI::App& app) {
  auto c = std::make_shared<ExtractCommand>();
  CLI::App* cmd = app.add_subcommand(
      "extract", "Extract surface-feature lines from a mesh (PLY, STL, OFF, OBJ).");
  cmd->add_option("input", c->input, "Input mesh (.ply .stl .off .obj)")->required();
  cmd->add_option("-o,--output", c->outdir, "Output directory (created if missing)")->required();
  add_extract_options(cmd, c->options);
#ifdef FL_HAVE_RENDER
  cmd->add_option("--png", c->options->png,
                  "Also render the mesh and its lines to this PNG (offscreen; lines coloured by "
                  "--colors kinds or c0c1, the surface by region with --colors regions; see "
                  "`render` for views and colour maps)");
#endif
  cmd->add_option("--threads", c->threads, "Worker threads [default: all cores]")
      ->check(CLI::Range(1, 1024));
  cmd->add_flag("-q,--quiet", c->quiet, "No progress and no summary");
  cmd->add_flag("--timings", c->timings,
                "After the summary, print the stage times (lines.json \"timings_ms\": read to write, "
                "ms and share of the total) as a table on stderr; also with --quiet");
  cmd->callback([c] { run_extract(*c); });
}

}  // namespace fl::app
