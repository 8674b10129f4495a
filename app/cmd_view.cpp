// `featurelines view`: one self-contained HTML file (three.js embedded) for a vertices.ply and
// its lines; opens offline from file://.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "commands.h"
#include "featurelines/errors.h"
#include "scene_files.h"
#include "viewer_html.h"

namespace fl::app {
namespace {

struct ViewParams {
  std::string input, lines, regions, output, three, title, up = "z";
  bool quiet = false;
};

// The directory of the running executable (for a three.js installed next to it).
std::filesystem::path exe_dir() {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::filesystem::path() : p.parent_path();
}

void run_view(const ViewParams& p) {
  viewer::ViewerOptions o;
  // Locate three.js first: a missing install is reported before any mesh is read.
  o.three_dir = viewer::find_three(
      p.three.empty() ? std::nullopt : std::optional<std::filesystem::path>(p.three), exe_dir());
  o.up = p.up[0];
  const render::SceneFiles files = render::load_scene_files(
      p.input, p.lines.empty() ? std::nullopt : std::optional<std::filesystem::path>(p.lines),
      p.regions.empty() ? std::nullopt : std::optional<std::filesystem::path>(p.regions));
  o.title = p.title.empty() ? files.name : p.title;
  const render::RenderScene scene = render::scene_of(files);
  try {
    viewer::write_viewer_html(scene, o, p.output);
  } catch (const InvalidInput& e) {
    throw InvalidInput(p.input + ": " + e.what());
  }
  // Which three.js was embedded: an installed binary uses <prefix>/share/featurelines/three.
  if (!p.quiet)
    std::printf("featurelines: wrote %s (three.js from %s)\n", p.output.c_str(),
                std::filesystem::weakly_canonical(o.three_dir).c_str());
}

}  // namespace

void add_view_command(CLI::App& app) {
  auto params = std::make_shared<ViewParams>();
  CLI::App* cmd = app.add_subcommand(
      "view", "Self-contained interactive HTML viewer (three.js) of a mesh and its feature lines");
  cmd->add_option("input", params->input, "Mesh: STEM.vertices.ply, or any .ply/.obj/.off/.stl")
      ->required();
  cmd->add_option("--lines", params->lines, "Lines file STEM.lines.json (or a truth file)");
  cmd->add_option("--regions", params->regions,
                  "Regions file STEM.regions.json (extract --segment): surface colours per region");
  cmd->add_option("-o,--output", params->output, "Output HTML file")->required();
  cmd->add_option("--up", params->up, "Up axis of the model")
      ->check(CLI::IsMember({"x", "y", "z"}))
      ->capture_default_str();
  cmd->add_option("--title", params->title, "Page title (default: the mesh file name)");
  cmd->add_option("--three", params->three,
                  "The three.js npm package folder (default: $FEATURELINES_THREE_DIR, then "
                  "<exe dir>/viewer/node_modules/three, then <exe dir>/../share/featurelines/three (an "
                  "installed copy), then the source tree's viewer/node_modules/three)");
  cmd->add_flag("-q,--quiet", params->quiet, "Print nothing on success");
  cmd->callback([params] { run_view(*params); });
}

}  // namespace fl::app
