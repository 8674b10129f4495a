// `featurelines generate SHAPE -o mesh.ply [--truth truth.json]`: analytic shapes and CAD-like
// parts with exact truth (include/featurelines/generate.h, docs/generator.md).
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>

#include "commands.h"
#include "featurelines/errors.h"
#include "featurelines/generate.h"
#include "featurelines/io.h"

namespace fl::app {

namespace {

struct GenerateOptions {
  std::string shape;
  std::string output, truth;
  TorusParams torus;
  double radius = 1.0;    // sphere
  int subdivisions = 4;   // sphere
  std::string tess = "aligned";
  double resolution = PartParams{}.resolution;
  double noise = 0.0;
  double outliers = 0.0;          // share of vertices moved by outlier_distance
  double outlier_distance = 3.0;  // ē
  std::uint64_t seed = 1;
  bool inside_out = false;
};

std::string source_string(const GenerateOptions& o) {
  std::ostringstream s;
  s.precision(17);
  s << "featurelines generate " << o.shape;
  if (o.shape == "torus")
    s << " --major " << o.torus.major << " --minor " << o.torus.minor << " --nu " << o.torus.nu
      << " --nv " << o.torus.nv;
  else if (o.shape == "sphere")
    s << " --radius " << o.radius << " --subdivisions " << o.subdivisions;
  else
    s << " --tess " << o.tess << " --resolution " << o.resolution;
  if (o.noise > 0) s << " --noise " << o.noise;
  if (o.outliers > 0) s << " --outliers " << o.outliers << " --outlier-distance " << o.outlier_distance;
  s << " --seed " << o.seed;
  if (o.inside_out) s << " --inside-out";
  return s.str();
}

void run_generate(const GenerateOptions& o) {
  GeneratedMesh m;
  if (o.shape == "torus") {
    m = generate_torus(o.torus);
  } else if (o.shape == "sphere") {
    m = generate_sphere(o.radius, o.subdivisions);
  } else {
    PartParams p;
    p.tess = tessellation_from_string(o.tess);
    p.resolution = o.resolution;
    p.seed = o.seed;
    m = generate_part(o.shape, p);
  }
  if (o.inside_out) flip_orientation(m);
  // The noise stream is separate from the irregular-mode jitter stream.
  add_noise(m, o.noise, o.seed ^ 0x9e3779b97f4a7c15ull);
  add_outliers(m, o.outliers, o.outlier_distance, o.seed ^ 0x632be59bd9b4e019ull);
  // Like `extract -o`, missing output directories are created.
  for (const std::string& out : {o.output, o.truth}) {
    const std::filesystem::path parent = std::filesystem::path(out).parent_path();
    std::error_code ec;
    if (!out.empty() && !parent.empty()) std::filesystem::create_directories(parent, ec);
  }
  write_mesh(o.output, m.positions, m.triangles);
  if (!o.truth.empty()) write_truth_json(o.truth, truth_file(m, source_string(o)));
}

}  // namespace

void add_generate_command(CLI::App& app) {
  auto o = std::make_shared<GenerateOptions>();
  CLI::App* cmd = app.add_subcommand(
      "generate", "Write a test shape and its exact truth (feature curves, curvature).");
  std::vector<std::string> shapes = {"torus", "sphere"};
  for (const auto& n : part_names()) shapes.push_back(n);
  cmd->add_option("shape", o->shape, "Shape: torus, sphere, cube, rounded-box, inflection, "
                                     "revolved, sample")
      ->required()
      ->check(CLI::IsMember(shapes));
  cmd->add_option("-o,--output", o->output, "Output mesh (.ply .off .obj .stl)")->required();
  cmd->add_option("--truth", o->truth, "Write the truth JSON (featurelines.truth/1) here");
  cmd->add_option("--major", o->torus.major, "Torus: major radius R [default 2]");
  cmd->add_option("--minor", o->torus.minor, "Torus: minor radius r [default 1]");
  cmd->add_option("--nu", o->torus.nu, "Torus: samples around the axis [default 96]")
      ->check(CLI::Range(3, 100000));
  cmd->add_option("--nv", o->torus.nv, "Torus: samples around the tube [default 48]")
      ->check(CLI::Range(3, 100000));
  cmd->add_option("--radius", o->radius, "Sphere: radius [default 1]");
  cmd->add_option("--subdivisions", o->subdivisions, "Sphere: icosahedron subdivisions [default 4]")
      ->check(CLI::Range(0, 8));
  cmd->add_option("--tess", o->tess,
                  "Parts: aligned (vertices on every truth curve, like CAD) or irregular (smooth "
                  "curves cross triangles, like a scan) [default aligned]")
      ->check(CLI::IsMember({"aligned", "irregular"}));
  cmd->add_option("--resolution", o->resolution,
                  "Parts: samples per unit length (parts are 2-5 units across) [default 16]")
      ->check(CLI::Range(2.0, 200.0));
  cmd->add_option("--noise", o->noise,
                  "Move each vertex by up to F mean edge lengths, uniform direction [default 0]")
      ->check(CLI::Range(0.0, 10.0));
  cmd->add_option("--outliers", o->outliers,
                  "Impulsive noise: move this share of the vertices (0..1) by exactly "
                  "--outlier-distance mean edge lengths, uniform direction [default 0]")
      ->check(CLI::Range(0.0, 1.0));
  cmd->add_option("--outlier-distance", o->outlier_distance,
                  "Distance of the --outliers moves, mean edge lengths [default 3]")
      ->check(CLI::Range(0.0, 100.0));
  cmd->add_option("--seed", o->seed, "Seed of the noise and of the irregular jitter [default 1]");
  cmd->add_flag("--inside-out", o->inside_out,
                "Reverse the orientation (concave truth, negated H)");
  cmd->callback([o] { run_generate(*o); });
}

}  // namespace fl::app
