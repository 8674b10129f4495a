// Bench-only helpers (see bench_common.h). The error measure follows the paper's Eq. (6)
// literally: the denominator is the largest |exact value| over the mesh, not per vertex, so
// vertices where K crosses zero (the torus' top and bottom circles) do not blow up the ratio.
#include "bench_common.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <unordered_map>

#include "featurelines/curvature.h"
#include "featurelines/errors.h"
#include "featurelines/mesh.h"

namespace fl::bench {

RelativeError relative_error(const std::vector<double>& estimate, const std::vector<double>& truth) {
  if (estimate.size() != truth.size() || truth.empty())
    throw InvalidInput("relative_error: estimate and truth differ in size");
  double scale = 0.0;
  for (double t : truth) scale = std::max(scale, std::abs(t));
  if (!(scale > 0.0)) throw InvalidInput("relative_error: exact values are all zero");
  RelativeError e;
  double sum = 0.0;
  for (std::size_t i = 0; i < truth.size(); ++i) {
    const double d = std::abs(estimate[i] - truth[i]);
    e.max = std::max(e.max, d);
    sum += d;
  }
  e.max /= scale;
  e.mean = sum / double(truth.size()) / scale;
  return e;
}

CurvatureErrors our_curvature_errors(const GeneratedMesh& torus, const ExtractParams& params) {
  const TriMesh mesh = build_mesh(torus.positions, torus.triangles);
  const ExtractResult r = extract(mesh, params);
  const std::size_t n = mesh.n_vertices();
  std::vector<double> h(n), k(n);
  for (std::size_t v = 0; v < n; ++v) {
    h[v] = 0.5 * (r.curvature.k1[v] + r.curvature.k2[v]);
    k[v] = r.curvature.k1[v] * r.curvature.k2[v];
  }
  return {relative_error(h, torus.mean_curvature), relative_error(k, torus.gaussian_curvature)};
}

CurvatureErrors meyer_curvature_errors(const GeneratedMesh& torus) {
  const TriMesh mesh = build_mesh(torus.positions, torus.triangles);
  const MeyerCurvatures m = meyer_curvatures(mesh);
  return {relative_error(m.mean, torus.mean_curvature),
          relative_error(m.gaussian, torus.gaussian_curvature)};
}

GeneratedMesh table2_torus(std::uint64_t noise_seed) {
  GeneratedMesh g = generate_torus(TorusParams{});
  if (noise_seed != 0) add_noise(g, kTable2Noise, noise_seed);
  return g;
}

void subdivide_midpoint(std::vector<double>& positions, std::vector<std::uint32_t>& triangles) {
  const std::size_t nf = triangles.size() / 3;
  std::unordered_map<std::uint64_t, std::uint32_t> midpoint;
  midpoint.reserve(nf * 3 / 2 + 16);
  positions.reserve(positions.size() + 3 * (nf * 3 / 2 + 16));
  auto mid = [&](std::uint32_t a, std::uint32_t b) {
    const std::uint64_t key = (std::uint64_t(std::min(a, b)) << 32) | std::max(a, b);
    auto [it, inserted] = midpoint.try_emplace(key, std::uint32_t(positions.size() / 3));
    if (inserted)
      for (int c = 0; c < 3; ++c)
        positions.push_back(0.5 * (positions[3 * std::size_t(a) + c] + positions[3 * std::size_t(b) + c]));
    return it->second;
  };
  std::vector<std::uint32_t> out;
  out.reserve(12 * nf);
  for (std::size_t f = 0; f < nf; ++f) {
    const std::uint32_t a = triangles[3 * f], b = triangles[3 * f + 1], c = triangles[3 * f + 2];
    const std::uint32_t ab = mid(a, b), bc = mid(b, c), ca = mid(c, a);
    for (std::uint32_t t : {a, ab, ca, ab, b, bc, ca, bc, c, ab, bc, ca}) out.push_back(t);
  }
  triangles = std::move(out);
}

std::string speed_part_name() {
  const std::vector<std::string> names = part_names();
  if (std::find(names.begin(), names.end(), "sample") != names.end()) return "sample";
  return names.front();
}

GeneratedMesh speed_mesh(std::size_t target_faces, bool noisy) {
  const std::string name = speed_part_name();
  constexpr double kMaxResolution = 200.0, kBase = 16.0;
  PartParams p;
  p.resolution = kBase;
  const double base_faces = double(generate_part(name, p).n_faces());
  int subdivisions = 0;
  double target = double(target_faces);
  auto resolution_for = [&](double t) { return kBase * std::sqrt(t / base_faces); };
  while (resolution_for(target) > kMaxResolution) target /= 4.0, ++subdivisions;
  p.resolution = std::clamp(resolution_for(target), 2.0, kMaxResolution);
  GeneratedMesh g = generate_part(name, p);
  // Faces grow like resolution² only roughly (fillets, rounding): one correction step.
  const double corrected = p.resolution * std::sqrt(target / double(g.n_faces()));
  if (std::abs(corrected - p.resolution) > 0.01 * p.resolution) {
    p.resolution = std::clamp(corrected, 2.0, kMaxResolution);
    g = generate_part(name, p);
  }
  for (int s = 0; s < subdivisions; ++s) subdivide_midpoint(g.positions, g.triangles);
  if (subdivisions > 0) {
    g.mean_edge_length = mean_edge_length(g.positions, g.triangles);
    g.truth.clear();  // still exact curves, but the bench does not evaluate them
  }
  if (noisy) add_noise(g, kTable2Noise, 1);
  return g;
}

std::size_t parse_count(const std::string& text) {
  std::string t = text;
  double mult = 1.0;
  if (!t.empty()) {
    const char last = char(std::tolower(static_cast<unsigned char>(t.back())));
    if (last == 'k') mult = 1e3, t.pop_back();
    else if (last == 'm') mult = 1e6, t.pop_back();
  }
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || end != t.c_str() + t.size() || !(v > 0.0) || v * mult > 4e9)
    throw InvalidInput("bad face count '" + text + "' (e.g. 13k, 120k, 3.3m)");
  return std::size_t(std::llround(v * mult));
}

std::uint64_t fnv1a(const void* data, std::size_t bytes, std::uint64_t h) {
  const auto* p = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < bytes; ++i) h = (h ^ p[i]) * 1099511628211ull;
  return h;
}

}  // namespace fl::bench

#include "featurelines/dihedral.h"

namespace fl::bench {

LineAccuracyRow line_accuracy(const LineAccuracyCase& c) {
  PartParams pp;
  pp.resolution = c.resolution;
  pp.seed = c.seed;
  pp.tess = c.mode == "aligned" ? Tessellation::aligned : Tessellation::irregular;
  GeneratedMesh g = generate_part(c.part, pp);
  const bool noisy = c.mode == "noisy";
  // The noise's seed as `featurelines generate` derives it: with the seed itself, add_noise()
  // drew the same random numbers as the irregular tessellation's jitter, a noise that follows
  // the jitter (and the CLI's meshes were not the bench's).
  if (noisy) add_noise(g, 0.1, c.seed ^ 0x9e3779b97f4a7c15ull);
  const TriMesh mesh = build_mesh(g.positions, g.triangles);
  LineAccuracyRow row;
  row.c = c;
  row.faces = mesh.n_faces();
  std::vector<FeatureLine> lines;
  if (c.method == "dihedral") {
    lines = dihedral_lines(mesh, {});
  } else {
    lines = extract(mesh, noisy ? ExtractParams::noisy() : ExtractParams{}).tracing.lines;
  }
  // Distances in units of the clean mesh's mean edge length, as in the truth file.
  row.e = evaluate_lines(g.truth, lines, g.mean_edge_length);
  return row;
}

}  // namespace fl::bench

#include "featurelines/auto_mode.h"
#include "featurelines/io.h"
#include "featurelines/parameters.h"

namespace fl::bench {

PairRow pair_accuracy(const std::filesystem::path& clean, const std::filesystem::path& noisy, double tau,
                      const std::string& mode) {
  if (mode != "forced" && mode != "auto") throw InvalidInput("bench pairs: mode must be forced or auto, got " + mode);
  // forced_path: the path of the "forced" mode ("cad" for the clean file, "noisy" for the other).
  auto lines_of = [&](const std::filesystem::path& file, const std::string& forced_path, double* edge,
                      std::string* path) {
    MeshData data = read_mesh(file);
    const TriMesh mesh = build_mesh(std::move(data.positions), std::move(data.triangles));
    if (edge) *edge = mesh.mean_edge_length;
    ModeChoice choice;
    const ExtractParams params = resolve_params(mode == "auto" ? "auto" : forced_path, mesh, {}, &choice);
    *path = choice.path;
    return extract(mesh, params).tracing.lines;
  };
  PairRow row;
  double e = 0.0;
  const std::vector<FeatureLine> truth = lines_of(clean, "cad", &e, &row.clean_path);
  const std::vector<FeatureLine> lines = lines_of(noisy, "noisy", nullptr, &row.noisy_path);
  row.clean = clean.filename().string();
  row.noisy = noisy.filename().string();
  row.mode = mode;
  row.clean_lines = truth.size();
  row.noisy_lines = lines.size();
  EvaluateParams p;
  p.tau = tau;
  row.e = evaluate_lines(truth, lines, e, p);
  return row;
}

const std::vector<std::pair<std::string, std::string>>& public_pairs() {
  static const std::vector<std::pair<std::string, std::string>> pairs = {
      {"fandisk.obj", "fandisk_noisy0.1.off"},
      {"fandisk.obj", "fandisk_noisy0.3.obj"},
      {"sharpsphere_clean.obj", "sharpsphere_noisy0.3.obj"}};
  return pairs;
}

}  // namespace fl::bench
