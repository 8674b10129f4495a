// The extract flags and one file's run, shared by `extract` and `batch`.
#include "extract_run.h"

#include <chrono>

#include "featurelines/errors.h"
#include "featurelines/io.h"
#include "progress.h"
#ifdef FL_HAVE_RENDER
#include "render.h"
#endif

namespace fl::app {
namespace {

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

// "[default 45]" or "[default 1, 2 with --noisy]", read from the structs themselves.
std::string default_text(const ParameterInfo& p) {
  const std::string cad = format_value(p, p.get(ExtractParams{}));
  const std::string noisy = format_value(p, p.get(ExtractParams::noisy()));
  return "[default " + cad + (noisy == cad ? "" : ", " + noisy + " with --noisy") + "]";
}

}  // namespace

std::string valid_utf8(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  std::size_t i = 0;
  while (i < text.size()) {
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
    const unsigned char c = byte(i);
    // Sequence length and the range of the second byte (RFC 3629 table: no overlongs, no
    // surrogates, nothing above U+10FFFF).
    std::size_t n = 0;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c < 0x80) n = 1;
    else if (c >= 0xC2 && c <= 0xDF) n = 2;
    else if (c == 0xE0) n = 3, lo = 0xA0;
    else if (c == 0xED) n = 3, hi = 0x9F;
    else if (c >= 0xE1 && c <= 0xEF) n = 3;
    else if (c == 0xF0) n = 4, lo = 0x90;
    else if (c >= 0xF1 && c <= 0xF3) n = 4;
    else if (c == 0xF4) n = 4, hi = 0x8F;
    bool ok = n > 0 && i + n <= text.size();
    for (std::size_t k = 1; ok && k < n; ++k) {
      const unsigned char b = byte(i + k);
      ok = k == 1 ? (b >= lo && b <= hi) : (b >= 0x80 && b <= 0xBF);
    }
    if (ok) {
      out.append(text.substr(i, n));
      i += n;
    } else {
      out += "\xEF\xBF\xBD";  // U+FFFD for the one offending byte; the next byte starts afresh
      ++i;
    }
  }
  return out;
}

void add_extract_options(CLI::App* cmd, const std::shared_ptr<ExtractOptions>& o) {
  cmd->add_option("--mode", o->mode_name,
                  "auto: the noise is estimated and a clean tessellation takes the cad path, "
                  "anything noisier the noisy path (recorded in lines.json \"mode\"); cad or noisy "
                  "force a path [default auto]")
      ->check(CLI::IsMember({"auto", "cad", "noisy"}));
  cmd->add_flag("--noisy", o->noisy,
                "The same as --mode noisy: the paper's path for scans, tensor smoothing (Eq. 5, "
                "10 iterations, 2-ring) and 2-ring neighbourhoods");
  for (const ParameterInfo& p : parameters()) {
    // The value is checked here against the table so that a bad flag is a usage error (exit 2)
    // naming the flag, before any file is read.
    CLI::Validator check(
        [&p](std::string& text) -> std::string {
          try {
            const std::string error = check_value(p, parse_value(p, text));
            return error;  // CLI11 prefixes the flag
          } catch (const InvalidInput&) {
            return p.type == ParameterType::boolean ? "expected true or false, got '" + text + "'"
                                                    : "expected a number, got '" + text + "'";
          }
        },
        "");
    CLI::Option* opt = cmd->add_option_function<std::string>(
        p.flag_name(),
        [o, &p](const std::string& text) { o->overrides.emplace_back(p.name, parse_value(p, text)); },
        std::string(p.meaning) + " " + default_text(p));
    opt->check(check)->type_name(p.type == ParameterType::boolean   ? "BOOL"
                                 : p.type == ParameterType::integer ? "INT"
                                                                    : "NUM");
    if (!p.primary) opt->group("Method parameters (lines.json \"parameters\"; docs/formats.md)");
  }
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
  cmd->add_flag("--ascii", o->ascii, "Write the vertex PLY as ascii instead of binary");
}

ExtractRun extract_file(const ExtractOptions& o, const std::string& input,
                        const std::filesystem::path& outdir, const std::string& stem,
                        Progress* progress) {
  ExtractRun run;
  if (o.noisy && o.mode_name != "auto" && o.mode_name != "noisy")
    throw InvalidInput("--noisy contradicts --mode " + o.mode_name);
  make_params(o.mode(), o.overrides);  // a bad parameter fails before the file is read
  ProgressFn callback = progress ? progress->callback() : ProgressFn{};
  RunInfo& info = run.info;
  info.input = valid_utf8(input);  // lines.json / regions.json "input"
  auto t0 = std::chrono::steady_clock::now();
  if (callback) callback("read", 0.0);
  MeshData data = read_mesh(input);
  info.extra_timings_ms.emplace_back("read", ms_since(t0));
  info.warnings = data.report.warnings;
  throw_if_cancelled();

  t0 = std::chrono::steady_clock::now();
  if (callback) callback("adjacency", 0.0);
  try {
    run.mesh = build_mesh(std::move(data.positions), std::move(data.triangles));
  } catch (const InvalidInput& e) {
    throw InvalidInput(input + ": " + e.what());  // every input error names its file
  }
  info.extra_timings_ms.emplace_back("adjacency", ms_since(t0));
  for (auto& w : mesh_warnings(run.mesh.report)) info.warnings.push_back(std::move(w));

  t0 = std::chrono::steady_clock::now();
  if (callback && o.mode() == "auto") callback("noise_estimate", 0.0);
  run.params = resolve_params(o.mode(), run.mesh, o.overrides, &run.mode);
  run.params.segment = o.segment || o.colours == "regions";  // region colours need the regions
  if (o.mode() == "auto") info.extra_timings_ms.emplace_back("noise_estimate", ms_since(t0));
  info.mode = run_info_mode(run.mode);

  ExtractParams method_params = run.params;
  if (o.method == "dihedral") method_params.segment = false;  // segmented below, on the baseline's lines
  run.result = extract(run.mesh, method_params, callback);
  if (o.method == "dihedral") {
    // The baseline replaces only the lines; per-vertex outputs stay the tensor method's.
    const auto t = std::chrono::steady_clock::now();
    DihedralParams dp = o.dihedral;
    dp.min_length = run.params.tracing.min_length;
    run.result.tracing.lines = dihedral_lines(run.mesh, dp);
    run.result.timings_ms.emplace_back("dihedral_lines", ms_since(t));
    info.method = "dihedral";
    info.dihedral_angle_deg = dp.angle_deg;
    if (run.params.segment) {  // regions follow the lines that are written
      const auto ts = std::chrono::steady_clock::now();
      run.result.segmentation = segment_regions(run.mesh, run.result.tracing.lines, run.params.segmentation);
      run.result.timings_ms.emplace_back("segment", ms_since(ts));
    }
  }

  throw_if_cancelled();
  OutputOptions out;
  out.colours = o.colours == "c0c1"      ? ColourScheme::c0c1
                : o.colours == "regions" ? ColourScheme::regions
                                         : ColourScheme::kinds;
  out.ascii = o.ascii;
  // The PNG is rendered before the outputs and removed if they fail, so that a run either
  // leaves all of its files or none (before, a --png into a missing directory failed the run
  // with exit 1 after the three outputs were in place).
#ifdef FL_HAVE_RENDER
  if (!o.png.empty()) {
    if (callback) callback("render", 0.0);
    render::RenderScene scene;
    scene.positions = run.mesh.positions;
    scene.triangles = run.mesh.triangles;
    scene.k1 = run.result.curvature.k1;
    scene.k2 = run.result.curvature.k2;
    scene.feature = run.result.detection.feature;
    scene.convexity = run.result.detection.convexity;
    scene.lines = run.result.tracing.lines;
    // --colors regions colours the surface as `render --regions` does (region_colour() per
    // face); the lines keep their kind colours on top.
    std::vector<std::uint8_t> face_rgb;
    const SegmentationResult& seg = run.result.segmentation;
    if (out.colours == ColourScheme::regions && seg.face_region.size() == run.mesh.n_faces()) {
      face_rgb.resize(3 * seg.face_region.size());
      for (std::size_t f = 0; f < seg.face_region.size(); ++f) {
        const auto c = region_colour(seg.regions[seg.face_region[f]]);
        for (int k = 0; k < 3; ++k) face_rgb[3 * f + k] = c[k];
      }
      scene.face_rgb = face_rgb;
    }
    render::RenderOptions ro;
    ro.colors = out.colours == ColourScheme::c0c1 ? render::LineColors::continuity : render::LineColors::kind;
    render::render_png(scene, ro, o.png);
  }
#endif
  if (callback) callback("write", 0.0);
  try {
    write_outputs(outdir, stem, run.mesh, run.result, run.params, info, out);
  } catch (...) {
    std::error_code ec;
    if (!o.png.empty()) std::filesystem::remove(o.png, ec);
    throw;
  }
  return run;
}

}  // namespace fl::app
