// `featurelines extract`: read, run the method, write STEM.vertices.ply, STEM.lines.json and
// STEM.lines.obj, print a summary. Flags bind straight to the library's parameter structs.
#include <tbb/global_control.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "commands.h"
#include "featurelines/dihedral.h"
#include "featurelines/errors.h"
#include "featurelines/io.h"
#include "featurelines/mesh.h"
#include "featurelines/pipeline.h"
#include "progress.h"
#ifdef FL_HAVE_RENDER
#include "render.h"
#endif

namespace fl::app {
namespace {

struct ExtractOptions {
  std::string input;
  std::string outdir;
  bool noisy = false;
  bool ascii = false;
  bool quiet = false;
  int threads = 0;
  std::string colours = "kinds";
  bool segment = false;  // --segment: regions, primitives, fillets (segmentation.h)
  std::string method = "tensor";
  std::string png;  // --png: render the result (flat-shaded mesh + lines) to this file
  DihedralParams dihedral;
  std::optional<int> ring;
  std::optional<int> smooth_iterations;
  ExtractParams params;  // CAD defaults; --noisy swaps in ExtractParams::noisy() before overrides
  std::optional<double> crease_angle, gap_ratio, flat_curvature, min_length;
};

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

void run_extract(const ExtractOptions& o) {
  std::unique_ptr<tbb::global_control> threads;
  if (o.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    std::size_t(o.threads));
  ExtractParams params = o.noisy ? ExtractParams::noisy() : ExtractParams{};
  if (o.ring) params.set_ring(*o.ring);
  if (o.smooth_iterations) {
    params.smooth = *o.smooth_iterations > 0;
    params.smoothing.iterations = *o.smooth_iterations;
  }
  if (o.crease_angle) params.saliency.crease_angle_deg = *o.crease_angle;
  if (o.gap_ratio) params.detection.gap_ratio = *o.gap_ratio;
  if (o.flat_curvature) params.detection.flat_curvature = *o.flat_curvature;
  if (o.min_length) params.tracing.min_length = *o.min_length;
  params.segment = o.segment || o.colours == "regions";  // region colours need the regions
  saliency_epsilon(params.saliency.crease_angle_deg);  // validates φ before any work

  Progress progress(!o.quiet);
  RunInfo info;
  info.input = o.input;
  auto t0 = std::chrono::steady_clock::now();
  progress("read", 0.0);
  MeshData data = read_mesh(o.input);
  info.extra_timings_ms.emplace_back("read", ms_since(t0));
  info.warnings = data.report.warnings;
  throw_if_cancelled();

  t0 = std::chrono::steady_clock::now();
  progress("adjacency", 0.0);
  const TriMesh mesh = build_mesh(std::move(data.positions), std::move(data.triangles));
  info.extra_timings_ms.emplace_back("adjacency", ms_since(t0));
  for (auto& w : mesh_warnings(mesh.report)) info.warnings.push_back(std::move(w));

  ExtractParams run = params;
  if (o.method == "dihedral") run.segment = false;  // segmented below, on the baseline's lines
  ExtractResult result = extract(mesh, run, progress.callback());
  if (o.method == "dihedral") {
    // The baseline replaces only the lines; per-vertex outputs stay the tensor method's.
    auto t = std::chrono::steady_clock::now();
    DihedralParams dp = o.dihedral;
    dp.min_length = params.tracing.min_length;
    result.tracing.lines = dihedral_lines(mesh, dp);
    result.timings_ms.emplace_back("dihedral_lines", ms_since(t));
    info.method = "dihedral";
    info.dihedral_angle_deg = dp.angle_deg;
    if (params.segment) {  // regions follow the lines that are written
      t = std::chrono::steady_clock::now();
      result.segmentation = segment_regions(mesh, result.tracing.lines, params.segmentation);
      result.timings_ms.emplace_back("segment", ms_since(t));
    }
  }

  throw_if_cancelled();
  t0 = std::chrono::steady_clock::now();
  progress("write", 0.0);
  namespace fs = std::filesystem;
  const fs::path outdir(o.outdir);
  std::error_code ec;
  fs::create_directories(outdir, ec);
  if (!fs::is_directory(outdir)) throw IoError(o.outdir + ": cannot create output directory");
  const std::string stem = fs::path(o.input).stem().string();
  const ColourScheme colours = o.colours == "c0c1"      ? ColourScheme::c0c1
                               : o.colours == "regions" ? ColourScheme::regions
                                                        : ColourScheme::kinds;
  // Each file is atomic; a Ctrl-C between two of them removes the ones already written, so an
  // interrupted run leaves no output at all rather than a mismatched set.
  std::vector<fs::path> written;
  auto between_files = [&] {
    if (!cancel_requested()) return;
    for (const fs::path& p : written) fs::remove(p, ec);
    throw Cancelled();
  };
  write_vertex_ply(outdir / (stem + ".vertices.ply"), mesh, vertex_attributes(mesh, result, colours),
                   o.ascii);
  written.push_back(outdir / (stem + ".vertices.ply"));
  between_files();
  write_lines_obj(outdir / (stem + ".lines.obj"), result.tracing.lines);
  written.push_back(outdir / (stem + ".lines.obj"));
  between_files();
  const double write_ms = ms_since(t0);
  info.extra_timings_ms.emplace_back("write", write_ms);
  write_lines_json(outdir / (stem + ".lines.json"), mesh, result, params, info);
  written.push_back(outdir / (stem + ".lines.json"));
  between_files();
  if (params.segment) {
    write_regions_json(outdir / (stem + ".regions.json"), result.segmentation, mesh,
                       params.segmentation, o.input);
    written.push_back(outdir / (stem + ".regions.json"));
    between_files();
  }
#ifdef FL_HAVE_RENDER
  if (!o.png.empty()) {
    progress("render", 0.0);
    render::RenderScene scene;
    scene.positions = mesh.positions;
    scene.triangles = mesh.triangles;
    scene.k1 = result.curvature.k1;
    scene.k2 = result.curvature.k2;
    scene.feature = result.detection.feature;
    scene.convexity = result.detection.convexity;
    scene.lines = result.tracing.lines;
    render::RenderOptions ro;
    ro.colors = colours == ColourScheme::c0c1 ? render::LineColors::continuity : render::LineColors::kind;
    render::render_png(scene, ro, o.png);
  }
#endif
  progress.done();

  if (o.quiet) return;
  double total = 0.0;
  for (const auto& [n, ms] : info.extra_timings_ms) total += ms;
  for (const auto& [n, ms] : result.timings_ms) total += ms;
  const DetectionResult& d = result.detection;
  std::size_t kinds[3] = {0, 0, 0}, c0 = 0;
  for (const FeatureLine& l : result.tracing.lines) ++kinds[int(l.kind)], c0 += l.c0;
  std::printf("featurelines: %s: %zu vertices, %zu faces, mean edge %.4g%s\n", o.input.c_str(),
              mesh.n_vertices(), mesh.n_faces(), mesh.mean_edge_length,
              params.smooth ? " (noisy path: tensor smoothing)" : "");
  for (const auto& w : info.warnings) std::printf("  warning: %s\n", w.c_str());
  std::printf("  saliency: %zu surface, %zu crease, %zu corner (crease angle %g deg)\n",
              result.n_surface, result.n_crease, result.n_corner, params.saliency.crease_angle_deg);
  std::printf("  points: %zu (C0 sharp %zu, C1 gap %zu, C2 orthogonal %zu, C3 sign %zu; %zu isolated removed;"
              " flat below %.4g/mean edge)\n",
              d.n_points, d.n_sharp, d.n_gap, d.n_orthogonal, d.n_sign, d.n_filtered_out, d.flat_floor);
  std::printf("  lines: %zu (%zu C0, %zu C1; %zu convex, %zu concave, %zu inflection)\n",
              result.tracing.lines.size(), c0, result.tracing.lines.size() - c0, kinds[0], kinds[1],
              kinds[2]);
  if (params.segment) {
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
  for (const auto& [n, ms] : info.extra_timings_ms) if (n != "write") std::printf(" %s %.1f", n.c_str(), ms);
  for (const auto& [n, ms] : result.timings_ms) std::printf(" %s %.1f", n.c_str(), ms);
  std::printf(" write %.1f total %.1f\n", write_ms, total);
  std::printf("  wrote %s/%s.{vertices.ply,lines.json,lines.obj%s}\n", o.outdir.c_str(), stem.c_str(),
              params.segment ? ",regions.json" : "");
}

}  // namespace

void add_extract_command(CLI::App& app) {
  auto o = std::make_shared<ExtractOptions>();
  CLI::App* cmd = app.add_subcommand(
      "extract", "Extract surface-feature lines from a mesh (PLY, STL, OFF, OBJ).");
  cmd->add_option("input", o->input, "Input mesh (.ply .stl .off .obj)")->required();
  cmd->add_option("-o,--output", o->outdir, "Output directory (created if missing)")->required();
  cmd->add_flag("--noisy", o->noisy,
                "Noisy-scan path of the paper: tensor smoothing (Eq. 5, 10 iterations, 2-ring) "
                "and 2-ring neighbourhoods");
  cmd->add_option("--crease-angle", o->crease_angle,
                  "Crease angle phi of Eq. (3), degrees in (0,180) [default 45]");
  cmd->add_option("--smooth-iterations", o->smooth_iterations,
                  "Iterations of tensor smoothing, Eq. (5); > 0 turns smoothing on [default 10 "
                  "with --noisy, off otherwise]")
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--ring", o->ring,
                  "Neighbourhood ring for smoothing, curvature and neighbour search [default 1, "
                  "2 with --noisy]")
      ->check(CLI::Range(1, 4));
  cmd->add_option("--gap-ratio", o->gap_ratio, "Curvature gap threshold e of C1 [default 2]")
      ->check(CLI::Range(1.0001, 1000.0));
  cmd->add_option("--flat-curvature", o->flat_curvature,
                  "Curvature below this many 1/(mean edge length) counts as flat [default: automatic, "
                  "8 x the 10th percentile of |k1|, clamped to 0.01..0.03]")
      ->check(CLI::Range(1e-6, 1.0));
  cmd->add_option("--min-length", o->min_length,
                  "Drop open lines shorter than this many mean edge lengths [default 4]")
      ->check(CLI::Range(0.0, 1e6));
  cmd->add_option("--colors", o->colours,
                  "Vertex colours: kinds (red convex, blue concave, green inflection), c0c1 "
                  "(red C0, yellow C1) or regions (one colour per region, fillets orange; implies "
                  "--segment)")
      ->check(CLI::IsMember({"kinds", "c0c1", "regions"}));
  cmd->add_flag("--segment", o->segment,
                "Also segment into regions bounded by the lines, fit plane/cylinder/cone/sphere/"
                "torus per region, report fillets and chamfers: writes STEM.regions.json and the "
                "face property 'region' in STEM.vertices.ply");
  cmd->add_option("--method", o->method,
                  "Line method: tensor (the paper's) or dihedral (baseline: edges whose normals "
                  "turn by more than --dihedral-angle, chained)")
      ->check(CLI::IsMember({"tensor", "dihedral"}));
  cmd->add_option("--dihedral-angle", o->dihedral.angle_deg,
                  "Threshold of --method dihedral, degrees [default 45]")
      ->check(CLI::Range(0.001, 179.999));
#ifdef FL_HAVE_RENDER
  cmd->add_option("--png", o->png,
                  "Also render the mesh and its lines to this PNG (offscreen; see `render` for "
                  "views and colour maps)");
#endif
  cmd->add_flag("--ascii", o->ascii, "Write the vertex PLY as ascii instead of binary");
  cmd->add_option("--threads", o->threads, "Worker threads [default: all cores]")
      ->check(CLI::Range(1, 1024));
  cmd->add_flag("-q,--quiet", o->quiet, "No progress and no summary");
  cmd->callback([o] { run_extract(*o); });
}

}  // namespace fl::app
