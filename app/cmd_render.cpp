// `featurelines render`: a PNG of a vertices.ply (or any mesh) and its lines, offscreen.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <string>

#include "commands.h"
#include "featurelines/errors.h"
#include "render.h"
#include "scene_files.h"

namespace fl::app {
namespace {

// Flags as they are typed; converted to render::RenderOptions by run_render().
struct RenderParams {
  std::string input, lines, regions, output;
  std::string size = "1024x768";
  std::string view = "iso";
  std::string colors = "kind";
  std::string field = "none";
  std::string up = "z";
  double azimuth = 0, elevation = 0;
  bool points = false, sheet = false, no_lines = false, no_legend = false;
  double field_range = 0, line_width = 0;
  int supersample = 2;
};

void parse_size(const std::string& s, int& w, int& h) {
  unsigned a = 0, b = 0;
  char x = 0, extra = 0;
  if (std::sscanf(s.c_str(), "%u%c%u%c", &a, &x, &b, &extra) != 3 || (x != 'x' && x != 'X'))
    throw InvalidInput("--size '" + s + "': expected WxH, e.g. 1024x768");
  w = static_cast<int>(std::min(a, 100000u));
  h = static_cast<int>(std::min(b, 100000u));
}

void run_render(const RenderParams& p, const CLI::App& cmd) {
  render::RenderOptions o;
  parse_size(p.size, o.width, o.height);
  o.view = render::view_from_string(p.view);
  if (cmd.count("--azimuth")) o.azimuth = p.azimuth;
  if (cmd.count("--elevation")) o.elevation = p.elevation;
  o.up = p.up[0];
  o.colors = render::line_colors_from_string(p.colors);
  o.field = render::field_from_string(p.field);
  o.field_range = p.field_range;
  o.points = p.points;
  o.sheet = p.sheet;
  o.draw_lines = !p.no_lines;
  o.legend = !p.no_legend;
  o.line_width = p.line_width;
  o.supersample = p.supersample;

  const render::SceneFiles files = render::load_scene_files(
      p.input, p.lines.empty() ? std::nullopt : std::optional<std::filesystem::path>(p.lines),
      p.regions.empty() ? std::nullopt : std::optional<std::filesystem::path>(p.regions));
  if (!files.face_rgb.empty() && o.field != render::Field::none)
    throw InvalidInput("--regions and --field cannot be combined (both colour the surface)");
  if (o.points && files.feature.empty())
    throw InvalidInput(p.input + ": --points needs the per-vertex 'feature' property (a vertices.ply)");
  const render::RenderScene scene = render::scene_of(files);
  try {
    render::render_png(scene, o, p.output);
  } catch (const InvalidInput& e) {
    throw InvalidInput(p.input + ": " + e.what());
  }
}

}  // namespace

void add_render_command(CLI::App& app) {
  auto params = std::make_shared<RenderParams>();
  CLI::App* cmd = app.add_subcommand(
      "render", "Offscreen PNG of a mesh (e.g. OUTDIR/STEM.vertices.ply) and its feature lines");
  cmd->add_option("input", params->input, "Mesh: STEM.vertices.ply, or any .ply/.obj/.off/.stl")
      ->required();
  cmd->add_option("--lines", params->lines, "Lines file STEM.lines.json (or a truth file) to draw");
  cmd->add_option("--regions", params->regions,
                  "Regions file STEM.regions.json (extract --segment): a colour per region, "
                  "fillets in oranges, chamfers in violets");
  cmd->add_option("-o,--output", params->output, "Output PNG")->required();
  cmd->add_option("--size", params->size, "Picture size WxH in pixels (16..8192)")
      ->capture_default_str();
  cmd->add_option("--view", params->view, "Camera direction")
      ->check(CLI::IsMember({"iso", "front", "back", "left", "right", "top", "bottom"}))
      ->capture_default_str();
  cmd->add_option("--azimuth", params->azimuth,
                  "Degrees about the up axis from the front (0) towards the right (90); overrides --view");
  cmd->add_option("--elevation", params->elevation,
                  "Degrees above the horizon (90 = from the top); overrides --view");
  cmd->add_option("--up", params->up, "Up axis of the model (front is -y for z, +z for y)")
      ->check(CLI::IsMember({"x", "y", "z"}))
      ->capture_default_str();
  cmd->add_option("--colors", params->colors,
                  "Line colours: kind = red convex / blue concave / green inflection; "
                  "c0c1 = red C0 / yellow C1 (paper Fig. 2); lines = one colour per line (shows broken lines)")
      ->check(CLI::IsMember({"kind", "c0c1", "lines"}))
      ->capture_default_str();
  cmd->add_flag("--points", params->points,
                "Dots at characteristic points (feature != 0), red convex / blue concave");
  cmd->add_option("--field", params->field,
                  "Curvature colour map: k1, mean = (k1+k2)/2, gaussian = k1*k2 (blue-white-red)")
      ->check(CLI::IsMember({"none", "k1", "mean", "gaussian"}))
      ->capture_default_str();
  cmd->add_option("--field-range", params->field_range,
                  "Colour range +-R of the field; 0 = the 98th percentile of |value|")
      ->check(CLI::NonNegativeNumber);
  cmd->add_flag("--sheet", params->sheet, "2x2 sheet: iso, front, right, top");
  cmd->add_flag("--no-lines", params->no_lines, "Do not draw the lines");
  cmd->add_flag("--no-legend", params->no_legend, "No colour bar with --field");
  cmd->add_option("--line-width", params->line_width,
                  "Line width in pixels; 0 = automatic (min(W,H)/192, at least 2)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--supersample", params->supersample, "Anti-aliasing factor 1..4")
      ->check(CLI::Range(1, 4))
      ->capture_default_str();
  cmd->callback([params, cmd] { run_render(*params, *cmd); });
}

}  // namespace fl::app
