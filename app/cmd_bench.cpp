// `featurelines bench`: reproduces the paper's Table 2 (curvature accuracy on the torus) and a
// Table-3-style speed report on generated meshes. `bench speed` measures every run in a fresh
// child process (this executable re-invoked with the hidden `bench speed-one`), so that each
// run starts as a CLI invocation does and the peak resident set size (getrusage ru_maxrss)
// belongs to that size alone.
#include <sys/resource.h>
#include <tbb/global_control.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "../bench/bench_common.h"
#include "commands.h"
#include "extract_run.h"
#include "featurelines/curvature.h"
#include "featurelines/errors.h"
#include "featurelines/io.h"
#include "featurelines/mesh.h"
#include "featurelines/outliers.h"
#include "featurelines/parameters.h"
#include "featurelines/pipeline.h"
#include "featurelines/reorder.h"

namespace fl::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using bench::CurvatureErrors;

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

json to_json(const CurvatureErrors& e) {
  return {{"H_max", e.mean_curvature.max}, {"H_mean", e.mean_curvature.mean},
          {"K_max", e.gaussian_curvature.max}, {"K_mean", e.gaussian_curvature.mean}};
}

// ---------------------------------------------------------------------------------------------
// bench curvature (Table 2)
// ---------------------------------------------------------------------------------------------

struct CurvatureOptions {
  int seeds = 5;
  bool json = false;
};

// Median and worst of each of the four numbers over the seeds, separately.
struct SeedSummary {
  CurvatureErrors median, worst;
};

SeedSummary summarise(const std::vector<CurvatureErrors>& runs) {
  auto pick = [&](auto field) {
    std::vector<double> v;
    for (const auto& r : runs) v.push_back(field(r));
    return std::pair{median(v), *std::max_element(v.begin(), v.end())};
  };
  SeedSummary s;
  auto [a, b] = pick([](const CurvatureErrors& e) { return e.mean_curvature.max; });
  auto [c, d] = pick([](const CurvatureErrors& e) { return e.mean_curvature.mean; });
  auto [e, f] = pick([](const CurvatureErrors& x) { return x.gaussian_curvature.max; });
  auto [g, h] = pick([](const CurvatureErrors& x) { return x.gaussian_curvature.mean; });
  s.median = {{a, c}, {e, g}};
  s.worst = {{b, d}, {f, h}};
  return s;
}

// The run a user gets with no flags: resolve_params("auto") on the mesh itself.
CurvatureErrors auto_curvature_errors(const GeneratedMesh& torus, std::string* path) {
  const TriMesh mesh = build_mesh(torus.positions, torus.triangles);
  ModeChoice choice;
  const ExtractParams p = resolve_params("auto", mesh, {}, &choice);
  if (path) *path = choice.path;
  return bench::our_curvature_errors(torus, p);
}

std::vector<CurvatureErrors> noisy_runs(int seeds, const ExtractParams* params) {
  std::vector<CurvatureErrors> out;
  for (int s = 1; s <= seeds; ++s) {
    const GeneratedMesh t = bench::table2_torus(std::uint64_t(s));
    out.push_back(params ? bench::our_curvature_errors(t, *params) : bench::meyer_curvature_errors(t));
  }
  return out;
}

ExtractParams sweep_params(int ring, int iterations) {
  ExtractParams p = ExtractParams::noisy();
  p.set_ring(ring);
  p.smooth = iterations > 0;
  p.smoothing.iterations = iterations;
  return p;
}

void run_curvature(const CurvatureOptions& o) {
  const GeneratedMesh clean = bench::table2_torus(0);
  const CurvatureErrors ours_clean = bench::our_curvature_errors(clean, ExtractParams{});
  const CurvatureErrors meyer_clean = bench::meyer_curvature_errors(clean);
  const ExtractParams noisy = ExtractParams::noisy();
  const SeedSummary ours_noisy = summarise(noisy_runs(o.seeds, &noisy));
  std::string auto_clean_path, auto_noisy_path;
  const CurvatureErrors auto_clean = auto_curvature_errors(clean, &auto_clean_path);
  std::vector<CurvatureErrors> auto_runs;
  for (int s = 1; s <= o.seeds; ++s) {
    std::string path;
    auto_runs.push_back(auto_curvature_errors(bench::table2_torus(std::uint64_t(s)), &path));
    if (auto_noisy_path.empty() || auto_noisy_path == path) auto_noisy_path = path;
    else auto_noisy_path = "mixed";
  }
  const SeedSummary auto_noisy = summarise(auto_runs);
  const SeedSummary meyer_noisy = summarise(noisy_runs(o.seeds, nullptr));

  struct SweepRow {
    int ring, iterations;
    CurvatureErrors clean;
    SeedSummary noisy;
  };
  std::vector<SweepRow> sweep;
  for (int ring : {1, 2, 3})
    for (int it : {0, 3, 5, 7, 10, 20}) {
      const ExtractParams p = sweep_params(ring, it);
      sweep.push_back({ring, it, bench::our_curvature_errors(clean, p),
                       summarise(noisy_runs(o.seeds, &p))});
    }

  if (o.json) {
    json doc;
    doc["format"] = "featurelines.bench.curvature/1";
    doc["torus"] = {{"R", 2.0}, {"r", 1.0}, {"nu", 96}, {"nv", 48}, {"noise_fraction", bench::kTable2Noise},
                    {"seeds", o.seeds}};
    doc["auto"] = {{"clean", to_json(auto_clean)}, {"clean_path", auto_clean_path},
                   {"noisy_median", to_json(auto_noisy.median)},
                   {"noisy_worst", to_json(auto_noisy.worst)}, {"noisy_path", auto_noisy_path}};
    doc["ours"] = {{"clean", to_json(ours_clean)},
                   {"noisy_median", to_json(ours_noisy.median)},
                   {"noisy_worst", to_json(ours_noisy.worst)}};
    doc["meyer"] = {{"clean", to_json(meyer_clean)},
                    {"noisy_median", to_json(meyer_noisy.median)},
                    {"noisy_worst", to_json(meyer_noisy.worst)}};
    doc["paper"] = {{"meyer", {{"clean", {{"H_max", 0.0318}, {"K_max", 0.147}}},
                               {"noisy", {{"H_max", 9.539}, {"K_max", 57.15}}}}},
                    {"normal_tensor", {{"clean", {{"H_max", 0.0572}, {"K_max", 0.359}}},
                                       {"noisy", {{"H_max", 0.585}, {"K_max", 1.267}}}}}};
    json rows = json::array();
    for (const auto& r : sweep)
      rows.push_back({{"ring", r.ring}, {"smoothing_iterations", r.iterations},
                      {"clean", to_json(r.clean)}, {"noisy_median", to_json(r.noisy.median)},
                      {"noisy_worst", to_json(r.noisy.worst)}});
    doc["sweep"] = rows;
    std::cout << doc.dump(2) << '\n';
    return;
  }

  std::printf("Table 2: torus R=2 r=1 96x48 (%zu vertices); noisy = add_noise F=0.1, seeds 1..%d\n",
              clean.n_vertices(), o.seeds);
  std::printf("Eq. (6) maximum relative error (mean relative error in brackets)\n\n");
  std::printf("%-40s | %-25s | %-25s | %-25s | %-25s\n", "method", "clean H", "clean K",
              "noisy H (median/worst)", "noisy K (median/worst)");
  auto cell = [](double max, double mean) {
    char b[64];
    std::snprintf(b, sizeof b, "%.4f (%.4f)", max, mean);
    return std::string(b);
  };
  auto cell2 = [](double med, double worst) {
    char b[64];
    std::snprintf(b, sizeof b, "%.4f / %.4f", med, worst);
    return std::string(b);
  };
  auto row = [&](const char* name, const CurvatureErrors& c, const SeedSummary& n) {
    std::printf("%-40s | %-25s | %-25s | %-25s | %-25s\n", name,
                cell(c.mean_curvature.max, c.mean_curvature.mean).c_str(),
                cell(c.gaussian_curvature.max, c.gaussian_curvature.mean).c_str(),
                cell2(n.median.mean_curvature.max, n.worst.mean_curvature.max).c_str(),
                cell2(n.median.gaussian_curvature.max, n.worst.gaussian_curvature.max).c_str());
  };
  const std::string auto_name = "ours, no flags (auto: " + auto_clean_path + " / " + auto_noisy_path + ")";
  row(auto_name.c_str(), auto_clean, auto_noisy);
  row("ours (clean: --mode cad; noisy: --noisy)", ours_clean, ours_noisy);
  row("Meyer et al. (meyer_curvatures)", meyer_clean, meyer_noisy);
  std::printf("  noisy mean relative error, median over seeds: ours H %.4f K %.4f; Meyer H %.4f K %.4f\n",
              ours_noisy.median.mean_curvature.mean, ours_noisy.median.gaussian_curvature.mean,
              meyer_noisy.median.mean_curvature.mean, meyer_noisy.median.gaussian_curvature.mean);
  std::printf("\nReference numbers (maximum relative error; not measured here)\n");
  auto ref = [](const char* name, double ch, double ck, double nh, double nk) {
    std::printf("%-40s | %-25.4g | %-25.4g | %-25.4g | %-25.4g\n", name, ch, ck, nh, nk);
  };
  ref("paper: Meyer et al.", 0.0318, 0.147, 9.539, 57.15);
  ref("paper: normal tensor (their method)", 0.0572, 0.359, 0.585, 1.267);
  ref("peer: Meyer via libigl", 0.0024, 0.0024, 7.34, 14.4);
  ref("peer: libigl quadric fit (radius 5)", 0.092, 0.155, 0.41, 0.44);
  ref("peer: CGAL jet fit (5-ring, degree 2)", 0.19, 0.093, 0.26, 0.20);

  std::printf("\nSweep (ours, ExtractParams::noisy() with set_ring + smoothing.iterations;"
              " 0 iterations = smoothing off)\n");
  std::printf("%4s %5s | %-20s | %-25s | %-25s | %s\n", "ring", "iters", "clean H / K max",
              "noisy H max (med/worst)", "noisy K max (med/worst)", "noisy H / K mean (med)");
  for (const auto& r : sweep)
    std::printf("%4d %5d | %8.4f / %-9.4f | %-25s | %-25s | %.4f / %.4f\n", r.ring, r.iterations,
                r.clean.mean_curvature.max, r.clean.gaussian_curvature.max,
                cell2(r.noisy.median.mean_curvature.max, r.noisy.worst.mean_curvature.max).c_str(),
                cell2(r.noisy.median.gaussian_curvature.max, r.noisy.worst.gaussian_curvature.max).c_str(),
                r.noisy.median.mean_curvature.mean, r.noisy.median.gaussian_curvature.mean);
}

// ---------------------------------------------------------------------------------------------
// bench speed-one (child) and bench speed (parent)
// ---------------------------------------------------------------------------------------------

// The stages come from run_timings_ms() (lines.json's "timings_ms": read, adjacency, the noise
// estimate, the pipeline's stages, write), so a new stage shows up as a column without a change
// here.

struct SpeedOneOptions {
  std::string input;
  std::string outdir;
  std::string mode = "auto";  // what `extract --mode` takes; --noisy is --mode noisy
  bool noisy = false;
  std::string reorder = "auto";  // ExtractParams::reorder: off, auto or on
  int runs = 3;
  int threads = 0;
};

// One whole run as `featurelines extract INPUT -o OUTDIR --mode MODE --reorder R` does it
// (extract_file(): read, adjacency, the noise estimate in mode auto, the stages, the three
// output files). Returns stage → ms as lines.json's "timings_ms" records them (write = the vertex
// PLY and the OBJ; total = read to write).
std::map<std::string, double> one_run(const SpeedOneOptions& o, std::uint64_t* hash,
                                      std::vector<std::string>* order, json* mode) {
  ExtractOptions eo;
  eo.mode_name = o.noisy ? "noisy" : o.mode;
  eo.overrides.emplace_back("reorder", o.reorder == "on"    ? double(ExtractParams::Reorder::on)
                                       : o.reorder == "off" ? double(ExtractParams::Reorder::off)
                                                            : double(ExtractParams::Reorder::automatic));
  const ExtractRun run = extract_file(eo, o.input, o.outdir, "bench", nullptr);
  std::map<std::string, double> t;
  for (const auto& [name, ms] : run_timings_ms(run.result, run.info)) {
    t[name] = ms;
    if (order && name != "total") order->push_back(name);
  }
  if (mode)
    *mode = {{"requested", run.mode.requested}, {"path", run.mode.path},
             {"noise_estimate", run.mode.estimated ? json(run.mode.noise.level) : json()},
             {"smoothing_iterations", run.mode.smoothing_iterations}, {"ring", run.mode.ring}};
  if (hash) {
    const ExtractResult& r = run.result;
    std::uint64_t h = bench::fnv1a(r.curvature.k1.data(), r.curvature.k1.size() * sizeof(double));
    h = bench::fnv1a(r.curvature.k2.data(), r.curvature.k2.size() * sizeof(double), h);
    h = bench::fnv1a(r.detection.feature.data(), r.detection.feature.size(), h);
    h = bench::fnv1a(r.saliency.data(), r.saliency.size() * sizeof(Saliency), h);
    *hash = h;
  }
  return t;
}

void run_speed_one(const SpeedOneOptions& o) {
  std::unique_ptr<tbb::global_control> limit;
  if (o.threads > 0)
    limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                  std::size_t(o.threads));
  std::map<std::string, std::vector<double>> samples;
  std::uint64_t hash = 0;
  std::vector<std::string> order;
  json mode;
  for (int i = 0; i < o.runs; ++i) {
    std::uint64_t h = 0;
    for (const auto& [name, ms] : one_run(o, &h, i == 0 ? &order : nullptr, i == 0 ? &mode : nullptr))
      samples[name].push_back(ms);
    if (i > 0 && h != hash) throw std::runtime_error("bench speed-one: outputs differ between runs");
    hash = h;
  }
  rusage ru{};
  getrusage(RUSAGE_SELF, &ru);
  json doc;
  json medians = json::object();
  for (const auto& [name, v] : samples) medians[name] = median(v);
  doc["median_ms"] = medians;
  doc["stages"] = order;
  doc["mode"] = mode;
  // CPU time is less sensitive than wall time to other jobs on a shared machine.
  const double cpu_ms = 1e3 * (double(ru.ru_utime.tv_sec + ru.ru_stime.tv_sec) +
                               1e-6 * double(ru.ru_utime.tv_usec + ru.ru_stime.tv_usec));
  doc["cpu_ms_per_run"] = cpu_ms / o.runs;
  doc["runs"] = o.runs;
  // max_concurrency() ignores a global_control limit: report the smaller of the two.
  doc["threads"] = std::min<std::size_t>(
      std::size_t(tbb::this_task_arena::max_concurrency()),
      tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  doc["peak_rss_mb"] = double(ru.ru_maxrss) / 1024.0;
  char hex[32];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  doc["output_hash"] = hex;
  std::cout << doc.dump() << '\n';
}

struct SpeedOptions {
  std::string sizes = "13k,120k,800k,3.3m";
  int runs = 3;
  bool json = false;
  bool no_threads = false;
  bool no_read = false;
  bool no_orders = false;  // skip the vertex-order rows (subdivided fandisk, shuffled sample)
  std::string data_dir = "../shared/data";
};

std::string self_exe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  if (ec) throw IoError("cannot resolve /proc/self/exe");
  return p.string();
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

json run_child(const std::string& exe, const fs::path& input, const fs::path& outdir, bool noisy,
               int runs, int threads, const std::string& reorder = "auto") {
  std::string cmd = shell_quote(exe) + " bench speed-one --input " + shell_quote(input.string()) +
                    " --outdir " + shell_quote(outdir.string()) + " --runs " + std::to_string(runs);
  if (noisy) cmd += " --noisy";
  cmd += " --reorder " + reorder;
  if (threads > 0) cmd += " --threads " + std::to_string(threads);
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) throw IoError("cannot start " + exe);
  std::string out;
  char buf[4096];
  while (std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int status = pclose(pipe);
  if (status != 0) throw std::runtime_error("bench speed-one failed (status " + std::to_string(status) + ")");
  return json::parse(out);
}

// The children's records gathered over runs: stage times as medians, CPU time as the mean, peak
// memory as the largest, on the first run's record (every run must give the same output).
struct ChildRuns {
  json first;
  std::map<std::string, std::vector<double>> samples;
  double cpu_ms = 0.0, peak_mb = 0.0;
  void add(const json& r) {
    for (const auto& [name, ms] : r["median_ms"].items()) samples[name].push_back(ms.get<double>());
    cpu_ms += r["cpu_ms_per_run"].get<double>();
    peak_mb = std::max(peak_mb, r["peak_rss_mb"].get<double>());
    if (first.is_null()) first = r;
    else if (r["output_hash"] != first["output_hash"])
      throw std::runtime_error("bench speed: outputs differ between runs");
  }
  json result(int runs, const std::string& reorder) const {
    json r = first, medians = json::object();
    for (const auto& [name, v] : samples) medians[name] = median(v);
    r["median_ms"] = medians;
    r["cpu_ms_per_run"] = cpu_ms / runs;
    r["peak_rss_mb"] = peak_mb;
    r["runs"] = runs;
    r["reorder"] = reorder;
    return r;
  }
};

// Every run in its own fresh process, as the CLI runs: a second run inside one process would
// find the heap of the first already faulted in (main() keeps freed memory for reuse), which
// is cheaper than any real invocation.
json run_children(const std::string& exe, const fs::path& input, const fs::path& outdir, bool noisy,
                  int runs, int threads, const std::string& reorder = "auto") {
  ChildRuns all;
  for (int i = 0; i < runs; ++i) all.add(run_child(exe, input, outdir, noisy, 1, threads, reorder));
  return all.result(runs, reorder);
}

// The same mesh with its vertices renumbered by a random permutation and its faces listed in a
// random order (each face keeps its corners' cyclic order): the worst case of a vertex order.
void shuffle_order(std::vector<double>& positions, std::vector<std::uint32_t>& triangles, std::uint64_t seed) {
  const std::size_t nv = positions.size() / 3, nf = triangles.size() / 3;
  std::mt19937_64 rng(seed);
  std::vector<std::uint32_t> to(nv);
  std::iota(to.begin(), to.end(), 0u);
  std::shuffle(to.begin(), to.end(), rng);
  std::vector<double> p(positions.size());
  for (std::size_t v = 0; v < nv; ++v)
    for (int k = 0; k < 3; ++k) p[3 * std::size_t(to[v]) + k] = positions[3 * v + k];
  positions = std::move(p);
  std::vector<std::uint32_t> faces(nf);
  std::iota(faces.begin(), faces.end(), 0u);
  std::shuffle(faces.begin(), faces.end(), rng);
  std::vector<std::uint32_t> t(triangles.size());
  for (std::size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) t[3 * std::size_t(faces[f]) + k] = to[triangles[3 * f + k]];
  triangles = std::move(t);
}

// Reorder on and off alternated run by run (so that machine noise hits both alike), each in its
// own process; per-pair ratios off/on, their median.
std::pair<json, json> run_reorder_pair(const std::string& exe, const fs::path& input, const fs::path& outdir,
                                       bool noisy, int runs, std::vector<double>& ratios) {
  ChildRuns on, off;
  for (int i = 0; i < runs; ++i) {
    const json a = run_child(exe, input, outdir, noisy, 1, 0, "on");
    const json b = run_child(exe, input, outdir, noisy, 1, 0, "off");
    ratios.push_back(b["median_ms"]["total"].get<double>() / a["median_ms"]["total"].get<double>());
    on.add(a), off.add(b);
  }
  return {on.result(runs, "on"), off.result(runs, "off")};
}

double time_read(const fs::path& file, int runs) {
  std::vector<double> v;
  for (int i = 0; i < runs; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const MeshData d = read_mesh(file);
    v.push_back(ms_since(t0));
    if (d.triangles.empty()) throw std::runtime_error("empty read");
  }
  return median(v);
}

// "auto>cad": the mode asked for and, in mode auto, the path it chose.
std::string mode_text(const json& mode) {
  const std::string requested = mode["requested"], path = mode["path"];
  return requested == "auto" ? "auto>" + path : path;
}

void run_speed(const SpeedOptions& o) {
  std::vector<std::size_t> sizes;
  {
    std::stringstream ss(o.sizes);
    std::string item;
    while (std::getline(ss, item, ',')) sizes.push_back(bench::parse_count(item));
  }
  if (sizes.empty()) throw InvalidInput("--sizes: no size given");
  const std::string exe = self_exe();
  const fs::path tmp = fs::temp_directory_path() / ("featurelines-bench-" + std::to_string(getpid()));
  fs::create_directories(tmp / "out");
  struct TmpGuard {
    fs::path p;
    ~TmpGuard() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  } guard{tmp};

  json rows = json::array();
  json extra = json::object();
  const std::size_t largest = *std::max_element(sizes.begin(), sizes.end());
  for (std::size_t target : sizes) {
    for (bool noisy : {false, true}) {
      GeneratedMesh g = bench::speed_mesh(target, noisy);
      const fs::path ply = tmp / (std::string(noisy ? "noisy" : "clean") + ".ply");
      write_mesh(ply, g.positions, g.triangles);
      const std::size_t nf = g.n_faces(), nv = g.n_vertices();
      json read_times;
      if (noisy && !o.no_read) {
        const fs::path stl = tmp / "noisy.stl";
        write_mesh(stl, g.positions, g.triangles);
        g = GeneratedMesh{};
        read_times = {{"faces", nf}, {"ply_ms", time_read(ply, std::max(o.runs, 3))},
                      {"stl_ms", time_read(stl, std::max(o.runs, 3))}};
        extra["read"].push_back(read_times);
        fs::remove(stl);
      }
      g = GeneratedMesh{};
      json r = run_children(exe, ply, tmp / "out", noisy, o.runs, 0);
      r["model"] = bench::speed_part_name() + "-" + std::to_string(target);
      r["faces"] = nf;
      r["vertices"] = nv;
      r["smoothing"] = noisy;
      if (!o.json) {
        std::fprintf(stderr, "  measured %s %zu faces %s: total %.0f ms\n", bench::speed_part_name().c_str(),
                     nf, noisy ? "noisy" : "clean", r["median_ms"]["total"].get<double>());
      }
      rows.push_back(r);
      if (target == largest && noisy && !o.no_threads) {
        // Side by side, alternating, so that machine noise hits both thread counts alike.
        std::vector<double> t1, t2;
        std::string h1, h2;
        for (int i = 0; i < o.runs; ++i) {
          const json a = run_child(exe, ply, tmp / "out", true, 1, 1);
          const json b = run_child(exe, ply, tmp / "out", true, 1, 2);
          t1.push_back(a["median_ms"]["total"].get<double>());
          t2.push_back(b["median_ms"]["total"].get<double>());
          h1 = a["output_hash"], h2 = b["output_hash"];
          if (i == 0) {
            extra["threads_1_stages_ms"] = a["median_ms"];
            extra["threads_2_stages_ms"] = b["median_ms"];
          }
        }
        extra["threads_faces"] = nf;
        extra["threads_1_total_ms"] = median(t1);
        extra["threads_2_total_ms"] = median(t2);
        std::vector<double> ratio;
        for (std::size_t i = 0; i < t1.size(); ++i) ratio.push_back(t1[i] / t2[i]);
        extra["speedup_2_over_1"] = median(ratio);
        extra["identical_outputs"] = h1 == h2;
      }
      fs::remove(ply);
    }
  }

  // Vertex orders (issue 11): the same stages on meshes whose numbering is not the generator's
  // grid order, each with the reorder stage on and off, alternated.
  json orders = json::array();
  if (!o.no_orders) {
    struct OrderMesh {
      std::string model;
      std::vector<double> positions;
      std::vector<std::uint32_t> triangles;
    };
    auto order_meshes = [&](bool noisy) {
      std::vector<OrderMesh> out;
      GeneratedMesh g = bench::speed_mesh(largest, noisy);
      const std::string name = bench::speed_part_name() + "-" + std::to_string(largest);
      out.push_back({name, g.positions, g.triangles});
      shuffle_order(g.positions, g.triangles, 1);
      out.push_back({name + "-shuffled", std::move(g.positions), std::move(g.triangles)});
      const fs::path fandisk = fs::path(o.data_dir) / "fandisk.obj";
      if (fs::exists(fandisk)) {
        MeshData d = read_mesh(fandisk);
        // Midpoint subdivision appends each level's edge midpoints after the older vertices,
        // so a face's corners come from different levels: the order a subdivision tool leaves.
        for (int level = 0; level < 4; ++level) bench::subdivide_midpoint(d.positions, d.triangles);
        out.push_back({"fandisk-sub4", std::move(d.positions), std::move(d.triangles)});
      } else if (!noisy) {
        std::fprintf(stderr, "bench speed: %s not found: subdivided-fandisk rows skipped\n", fandisk.string().c_str());
      }
      return out;
    };
    for (bool noisy : {false, true}) {
      for (OrderMesh& m : order_meshes(noisy)) {
        const fs::path ply = tmp / "order.ply";
        write_mesh(ply, m.positions, m.triangles);
        const std::size_t nf = m.triangles.size() / 3, nv = m.positions.size() / 3;
        const double far = far_edge_fraction(m.triangles, nv);
        m = OrderMesh{m.model, {}, {}};
        std::vector<double> ratios;
        auto [on, off] = run_reorder_pair(exe, ply, tmp / "out", noisy, o.runs, ratios);
        for (json* r : {&on, &off}) {
          (*r)["model"] = m.model;
          (*r)["faces"] = nf;
          (*r)["vertices"] = nv;
          (*r)["smoothing"] = noisy;
        }
        json pair = {{"model", m.model}, {"faces", nf}, {"smoothing", noisy}, {"reorder_on", on},
                     {"reorder_off", off}, {"off_over_on", median(ratios)}, {"far_edge_fraction", far},
                     {"auto_reorders", far > kReorderFarFraction}};
        if (!o.json)
          std::fprintf(stderr, "  measured %s %zu faces %s: reorder on %.0f ms, off %.0f ms\n", m.model.c_str(), nf,
                       noisy ? "noisy" : "clean", on["median_ms"]["total"].get<double>(),
                       off["median_ms"]["total"].get<double>());
        orders.push_back(pair);
        rows.push_back(on);
        rows.push_back(off);
        fs::remove(ply);
      }
    }
  }

  if (o.json) {
    json doc;
    doc["format"] = "featurelines.bench.speed/1";
    doc["rows"] = rows;
    doc["orders"] = orders;
    doc["extra"] = extra;
    std::cout << doc.dump(2) << '\n';
    return;
  }
  std::printf("Table 3 style: part '%s', medians of %d runs, ms (read..write = the CLI's stages)\n",
              bench::speed_part_name().c_str(), o.runs);
  // Union of the rows' stage lists, each new name inserted after its predecessor in its row.
  std::vector<std::string> stages;
  for (const json& r : rows) {
    std::size_t at = 0;
    for (const auto& j : r["stages"]) {
      const std::string name = j.get<std::string>();
      auto it = std::find(stages.begin(), stages.end(), name);
      if (it == stages.end()) it = stages.insert(stages.begin() + std::ptrdiff_t(at), name);
      at = std::size_t(it - stages.begin()) + 1;
    }
  }
  stages.push_back("total");
  std::printf("%-24s %9s %9s %5s", "model", "faces", "mode", "reord");
  for (const auto& s : stages) std::printf(" %9.9s", s.c_str());
  std::printf(" %9s %9s %7s %4s\n", "ns/face", "cpu ms", "peakMB", "thr");
  for (const json& r : rows) {
    std::printf("%-24s %9zu %9s %5s", r["model"].get<std::string>().c_str(), r["faces"].get<std::size_t>(),
                mode_text(r["mode"]).c_str(), r.value("reorder", std::string("auto")).c_str());
    const json& m = r["median_ms"];
    for (const auto& s : stages) std::printf(" %9.1f", m.contains(s) ? m[s].get<double>() : 0.0);
    std::printf(" %9.0f %9.0f %7.0f %4d\n", 1e6 * m["total"].get<double>() / r["faces"].get<double>(),
                r["cpu_ms_per_run"].get<double>(), r["peak_rss_mb"].get<double>(), r["threads"].get<int>());
  }
  if (extra.contains("speedup_2_over_1"))
    std::printf("threads on %zu faces --noisy: 1 thread %.0f ms, 2 threads %.0f ms, speed-up %.2fx, "
                "outputs identical: %s\n",
                extra["threads_faces"].get<std::size_t>(), extra["threads_1_total_ms"].get<double>(),
                extra["threads_2_total_ms"].get<double>(), extra["speedup_2_over_1"].get<double>(),
                extra["identical_outputs"].get<bool>() ? "yes" : "NO");
  if (!orders.empty()) {
    // Ratios from the same run: off/on per alternated pair (median), and each mesh against the
    // generated sample in grid order with the same setting.
    std::printf("\nvertex orders (reorder on/off alternated, %d pairs; total ms, read to write):\n", o.runs);
    std::printf("%-24s %9s %10s %10s %8s %12s %12s %9s %5s\n", "model", "mode", "on", "off", "off/on", "on/grid on",
                "off/grid off", "far edges", "auto");
    for (const json& p : orders) {
      const json* grid = nullptr;  // the first row of each path is the sample in grid order
      for (const json& q : orders)
        if (q["smoothing"] == p["smoothing"]) {
          grid = &q;
          break;
        }
      const double on = p["reorder_on"]["median_ms"]["total"].get<double>();
      const double off = p["reorder_off"]["median_ms"]["total"].get<double>();
      const double gon = (*grid)["reorder_on"]["median_ms"]["total"].get<double>();
      const double goff = (*grid)["reorder_off"]["median_ms"]["total"].get<double>();
      std::printf("%-24s %9s %10.0f %10.0f %8.2f %12.2f %12.2f %9.3f %5s\n", p["model"].get<std::string>().c_str(),
                  mode_text(p["reorder_on"]["mode"]).c_str(), on, off, p["off_over_on"].get<double>(), on / gon,
                  off / goff, p["far_edge_fraction"].get<double>(), p["auto_reorders"].get<bool>() ? "on" : "off");
    }
  }
  if (extra.contains("read"))
    for (const json& r : extra["read"])
      std::printf("read %zu faces (noisy): binary PLY %.1f ms, binary STL %.1f ms\n",
                  r["faces"].get<std::size_t>(), r["ply_ms"].get<double>(), r["stl_ms"].get<double>());
}

struct LinesOptions {
  double resolution = 16.0;
  int seeds = 5;
  bool json = false;
};

// Feature-line accuracy on the generated parts (docs/accuracy.md): every part in every mode,
// by the tensor method and by the dihedral baseline, scored against the exact curves. Irregular
// and noisy meshes are made with seeds 1..N (jitter and noise) and the table shows the mean over
// them and the lowest recall (p50/p95 dist: the mean of the seeds' percentiles; worst integrity:
// the lowest curve over all seeds, like min recall; faces: the last seed's mesh); the aligned
// tessellation does not depend on the seed (one run).
void run_lines(const LinesOptions& o) {
  nlohmann::json rows = nlohmann::json::array();
  if (!o.json)
    std::printf("| part | mode | method | faces | recall | min recall | precision | sharp | gap | orthogonal | sign | kind acc. | p95 dist "
                "| integrity | worst integrity | lines/curve | matched/curves | unmatched | length ratio | p50 dist |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  auto fmt = [](double x) {
    char buf[32];
    if (std::isnan(x)) return std::string("–");
    std::snprintf(buf, sizeof buf, "%.3f", x);
    return std::string(buf);
  };
  auto to_json = [](double x) { return std::isnan(x) ? nlohmann::json() : nlohmann::json(x); };
  // Mean over the values that are defined (a cause with no extracted length is NaN).
  struct Mean {
    double sum = 0.0;
    int n = 0;
    void add(double x) {
      if (!std::isnan(x)) sum += x, ++n;
    }
    double get() const { return n ? sum / n : std::nan(""); }
  };
  for (const std::string part : {"cube", "rounded-box", "inflection", "revolved"})
    for (const std::string mode : {"aligned", "irregular", "noisy"})
      for (const std::string method : {"tensor", "dihedral"}) {
        const int n_seeds = mode == "aligned" ? 1 : o.seeds;
        Mean recall, precision, kind, p95, p50, integrity, lines_mean, lines_per_curve, unmatched, ratio;
        std::array<Mean, 4> cause;
        double min_recall = std::numeric_limits<double>::infinity();
        double worst_integrity = std::numeric_limits<double>::infinity();
        std::size_t faces = 0;
        for (int seed = 1; seed <= n_seeds; ++seed) {
          throw_if_cancelled();
          const bench::LineAccuracyRow r =
              bench::line_accuracy({part, mode, method, o.resolution, static_cast<std::uint64_t>(seed)});
          const EvaluationResult& e = r.e;
          faces = r.faces;
          recall.add(e.recall), precision.add(e.precision), kind.add(e.kind_accuracy), p95.add(e.p95_distance);
          for (int k = 0; k < 4; ++k) cause[k].add(e.per_cause[k].recall);
          if (!std::isnan(e.recall)) min_recall = std::min(min_recall, e.recall);
          p50.add(e.p50_distance), integrity.add(e.integrity), lines_mean.add(e.matched_lines_mean);
          lines_per_curve.add(e.lines_per_curve), ratio.add(e.length_ratio);
          unmatched.add(static_cast<double>(e.unmatched_lines));
          if (!std::isnan(e.integrity_worst)) worst_integrity = std::min(worst_integrity, e.integrity_worst);
        }
        const double worst = std::isinf(worst_integrity) ? std::nan("") : worst_integrity;
        if (o.json) {
          nlohmann::json causes;
          for (int k = 0; k < 4; ++k) causes[to_string(static_cast<LineCause>(k))] = to_json(cause[k].get());
          rows.push_back({{"part", part}, {"mode", mode}, {"method", method}, {"faces", faces},
                          {"seeds", n_seeds}, {"recall", to_json(recall.get())},
                          {"min_recall", std::isinf(min_recall) ? nlohmann::json() : nlohmann::json(min_recall)},
                          {"precision", to_json(precision.get())}, {"kind_accuracy", to_json(kind.get())},
                          {"per_cause_recall", causes}, {"p50_distance", to_json(p50.get())},
                          {"p95_distance", to_json(p95.get())}, {"integrity", to_json(integrity.get())},
                          {"integrity_worst", to_json(worst)}, {"matched_lines_mean", to_json(lines_mean.get())},
                          {"lines_per_curve", to_json(lines_per_curve.get())},
                          {"unmatched_lines", to_json(unmatched.get())}, {"length_ratio", to_json(ratio.get())}});
          continue;
        }
        auto fmt1 = [](double x) {
          char buf[32];
          if (std::isnan(x)) return std::string("–");
          std::snprintf(buf, sizeof buf, "%.1f", x);
          return std::string(buf);
        };
        std::printf("| %s | %s | %s | %zu | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n",
                    part.c_str(), mode.c_str(), method.c_str(), faces, fmt(recall.get()).c_str(),
                    fmt(std::isinf(min_recall) ? std::nan("") : min_recall).c_str(),
                    fmt(precision.get()).c_str(), fmt(cause[0].get()).c_str(), fmt(cause[1].get()).c_str(),
                    fmt(cause[2].get()).c_str(), fmt(cause[3].get()).c_str(), fmt(kind.get()).c_str(),
                    fmt(p95.get()).c_str(), fmt(integrity.get()).c_str(), fmt(worst).c_str(),
                    fmt(lines_mean.get()).c_str(), fmt(lines_per_curve.get()).c_str(),
                    fmt1(unmatched.get()).c_str(), fmt(ratio.get()).c_str(), fmt(p50.get()).c_str());
        std::fflush(stdout);
      }
  if (o.json) std::printf("%s\n", rows.dump(1).c_str());
}

struct PairsOptions {
  std::string data_dir = "../shared/data";
  double tau = 2.0;
  std::string mode = "both";  // forced, auto or both
  bool json = false;
};

// The public noisy/clean pairs (issue 10): is what the noisy path finds on a scan-like mesh what
// the CAD path finds on the clean one? The clean mesh's lines are the truth; the issue's target
// is recall and precision ≥ 0.9 (noise 0.1) / 0.85 (0.3) at 2 ē with at most 1.5× the lines.
void run_pairs(const PairsOptions& o) {
  const fs::path dir(o.data_dir);
  if (!fs::is_directory(dir)) {
    std::fprintf(stderr, "bench pairs: %s not found: skipped\n", o.data_dir.c_str());
    return;
  }
  auto fmt = [](double x) {
    char buf[32];
    if (std::isnan(x)) return std::string("–");
    std::snprintf(buf, sizeof buf, "%.3f", x);
    return std::string(buf);
  };
  auto to_json = [](double x) { return std::isnan(x) ? json() : json(x); };
  json rows = json::array();
  if (!o.json)
    std::printf("| clean (truth) | noisy | mode | paths (clean, noisy) | lines clean | lines noisy | noisy/clean | recall | precision "
                "| integrity | worst integrity | lines/curve | matched/curves | unmatched | length ratio | p50 dist | p95 dist |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  std::vector<std::string> modes;
  if (o.mode != "auto") modes.push_back("forced");
  if (o.mode != "forced") modes.push_back("auto");
  for (const std::string& mode : modes)
  for (const auto& [clean, noisy] : bench::public_pairs()) {
    throw_if_cancelled();
    if (!fs::exists(dir / clean) || !fs::exists(dir / noisy)) {
      std::fprintf(stderr, "bench pairs: %s or %s missing in %s: skipped\n", clean.c_str(), noisy.c_str(),
                   o.data_dir.c_str());
      continue;
    }
    const bench::PairRow r = bench::pair_accuracy(dir / clean, dir / noisy, o.tau, mode);
    const EvaluationResult& e = r.e;
    const double ratio = r.clean_lines ? double(r.noisy_lines) / double(r.clean_lines) : std::nan("");
    if (o.json) {
      rows.push_back({{"clean", r.clean}, {"noisy", r.noisy}, {"mode", r.mode}, {"clean_path", r.clean_path},
                      {"noisy_path", r.noisy_path}, {"tau", o.tau}, {"clean_lines", r.clean_lines},
                      {"noisy_lines", r.noisy_lines}, {"lines_ratio", to_json(ratio)},
                      {"evaluation", json::parse(evaluation_json(e))}});
      continue;
    }
    std::printf("| %s | %s | %s | %s, %s | %zu | %zu | %s | %s | %s | %s | %s | %s | %s | %zu | %s | %s | %s |\n",
                r.clean.c_str(), r.noisy.c_str(), r.mode.c_str(), r.clean_path.c_str(), r.noisy_path.c_str(), r.clean_lines, r.noisy_lines, fmt(ratio).c_str(), fmt(e.recall).c_str(),
                fmt(e.precision).c_str(), fmt(e.integrity).c_str(), fmt(e.integrity_worst).c_str(),
                fmt(e.matched_lines_mean).c_str(), fmt(e.lines_per_curve).c_str(), e.unmatched_lines,
                fmt(e.length_ratio).c_str(), fmt(e.p50_distance).c_str(), fmt(e.p95_distance).c_str());
    std::fflush(stdout);
  }
  if (o.json) {
    json doc;
    doc["format"] = "featurelines.bench.pairs/1";
    doc["rows"] = rows;
    std::cout << doc.dump(2) << '\n';
  }
}

// ---------------------------------------------------------------------------------------------
// bench auto: the generated parts, irregular, at rising noise, run with no flags (--mode auto)

struct AutoOptions {
  double resolution = 16.0;
  int seeds = 3;
  std::vector<double> noise = {0.0, 0.05, 0.1, 0.2, 0.3, 0.5};
  bool json = false;
};

// Issue 11's curve: what a user gets with no flags, per part and noise level (means over the
// seeds, worst seed beside recall and precision), with the estimate against the true level.
void run_auto(const AutoOptions& o) {
  json rows = json::array();
  if (!o.json) {
    std::printf("Mode auto (no flags) on the generated parts, irregular, resolution %g, seeds 1..%d;"
                " tau = 1.5 mean edges. estimate = noise estimate / true level (min-max)\n\n",
                o.resolution, o.seeds);
    std::printf("| part | noise | path (seeds) | estimate | recall mean / worst | precision mean / worst"
                " | integrity | lines per curve | p95 |\n|---|---|---|---|---|---|---|---|---|\n");
  }
  for (const std::string& part : part_names()) {
    if (part == "sample") continue;  // the revolved part is its core
    for (double f : o.noise) {
      double est_min = 1e300, est_max = 0.0, r_sum = 0.0, r_min = 1.0, p_sum = 0.0, p_min = 1.0;
      double integrity = 0.0, lpc = 0.0, p95 = 0.0;
      int noisy_paths = 0;
      for (int seed = 1; seed <= o.seeds; ++seed) {
        PartParams pp;
        pp.tess = Tessellation::irregular;
        pp.resolution = o.resolution;
        pp.seed = std::uint64_t(seed);
        GeneratedMesh g = generate_part(part, pp);
        add_noise(g, f, std::uint64_t(seed) ^ 0x9e3779b97f4a7c15ull);
        const TriMesh mesh = build_mesh(g.positions, g.triangles);
        ModeChoice choice;
        const ExtractParams params = resolve_params("auto", mesh, {}, &choice);
        noisy_paths += choice.path == "noisy";
        const double ratio = f > 0.0 ? choice.noise.level / f : choice.noise.level;
        est_min = std::min(est_min, ratio), est_max = std::max(est_max, ratio);
        const EvaluationResult e = evaluate_lines(g.truth, extract(mesh, params).tracing.lines, g.mean_edge_length);
        const double prec = std::isnan(e.precision) ? 0.0 : e.precision;
        r_sum += e.recall, r_min = std::min(r_min, e.recall);
        p_sum += prec, p_min = std::min(p_min, prec);
        integrity += std::isnan(e.integrity) ? 0.0 : e.integrity;
        lpc += e.lines_per_curve;
        p95 += std::isnan(e.p95_distance) ? 0.0 : e.p95_distance;
      }
      const double n = o.seeds;
      if (o.json) {
        rows.push_back({{"part", part}, {"noise", f}, {"noisy_paths", noisy_paths}, {"seeds", o.seeds},
                        {"estimate_ratio_min", est_min}, {"estimate_ratio_max", est_max},
                        {"recall_mean", r_sum / n}, {"recall_worst", r_min},
                        {"precision_mean", p_sum / n}, {"precision_worst", p_min},
                        {"integrity_mean", integrity / n}, {"lines_per_curve_mean", lpc / n},
                        {"p95_mean", p95 / n}});
        continue;
      }
      const std::string path = noisy_paths == 0 ? "cad" : noisy_paths == o.seeds ? "noisy"
                                                                                  : "mixed";
      char est[64];
      if (f > 0.0) std::snprintf(est, sizeof est, "%.2f-%.2f", est_min, est_max);
      else std::snprintf(est, sizeof est, "level %.3f", est_max);
      std::printf("| %s | %.2f | %s | %s | %.3f / %.3f | %.3f / %.3f | %.3f | %.2f | %.2f |\n", part.c_str(), f,
                  path.c_str(), est, r_sum / n, r_min, p_sum / n, p_min, integrity / n, lpc / n, p95 / n);
      std::fflush(stdout);
    }
  }
  if (o.json) {
    json doc;
    doc["format"] = "featurelines.bench.auto/1";
    doc["resolution"] = o.resolution;
    doc["rows"] = rows;
    std::cout << doc.dump(2) << '\n';
  }
}

// ---------------------------------------------------------------------------------------------
// bench outliers: issue 11's impulsive-noise target on the generated parts, run with no flags

struct OutliersOptions {
  std::vector<int> seeds = {2, 3, 4};
  double share = 0.01;    // of the vertices
  double distance = 3.0;  // ē
  double spur = 4.0;      // ē: an unmatched stretch longer than this counts
  double noise = 0.0;     // ē, Gaussian, before the outliers (as `generate --noise`)
  bool json = false;
};

// Every part × aligned / irregular × seed, made as `generate PART --tess T --seed S --outliers
// 0.01 --outlier-distance 3` makes it, extracted with no flags: the displaced vertices found and
// missed, the other vertices taken for outliers, and the lines' stretches matched to no curve
// (a line's unmatched length, (1 − precision) · length) longer than --spur ē, beside the spurs
// and the recall of the same part without outliers ("clean": with its --noise, if any).
void run_outliers(const OutliersOptions& o) {
  json rows = json::array();
  if (!o.json)
    std::printf("Impulsive noise: %.3g of the vertices displaced by %.3g mean edges (noise %.3g), mode auto (no"
                " flags); spur = a line's unmatched length > %.3g mean edges\n\n"
                "| part | tess | seed | displaced | found | missed | false | spurs | longest | recall | clean spurs | clean recall |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|\n",
                o.share, o.distance, o.noise, o.spur);
  int runs_with = 0, spurs_total = 0, missed_total = 0, false_total = 0, twin_total = 0;
  double longest_total = 0.0;
  for (const std::string part : {"cube", "rounded-box", "inflection", "revolved"})
    for (Tessellation tess : {Tessellation::aligned, Tessellation::irregular})
      for (int seed : o.seeds) {
        throw_if_cancelled();
        PartParams pp;
        pp.tess = tess;
        pp.seed = std::uint64_t(seed);
        const GeneratedMesh clean = generate_part(part, pp);
        GeneratedMesh g = clean;
        add_noise(g, o.noise, std::uint64_t(seed) ^ 0x9e3779b97f4a7c15ull);  // both as `generate`
        const GeneratedMesh noisy = g;
        add_outliers(g, o.share, o.distance, std::uint64_t(seed) ^ 0x632be59bd9b4e019ull);
        std::vector<std::uint8_t> displaced(g.n_vertices(), 0);
        for (std::size_t i = 0; i < g.positions.size(); ++i) displaced[i / 3] |= g.positions[i] != noisy.positions[i];
        const TriMesh mesh = build_mesh(g.positions, g.triangles);
        const ExtractParams params = resolve_params("auto", mesh, {});
        const OutlierResult found = find_outliers(mesh, params.outliers);
        std::size_t n_displaced = 0, hit = 0;
        for (std::uint8_t d : displaced) n_displaced += d;
        for (std::uint32_t v : found.vertices) hit += displaced[v];
        auto count_spurs = [&](const std::vector<FeatureLine>& lines, double* longest) {
          int n = 0;
          for (const FeatureLine& l : lines) {
            const EvaluationResult e = evaluate_lines(g.truth, {l}, g.mean_edge_length);
            const double off = (std::isnan(e.precision) ? 1.0 : 1.0 - e.precision) * e.extracted_length / g.mean_edge_length;
            if (off > o.spur) ++n, *longest = std::max(*longest, off);
          }
          return n;
        };
        const ExtractResult r = extract(mesh, params);
        double longest = 0.0, twin_longest = 0.0;
        const int spurs = count_spurs(r.tracing.lines, &longest);
        const double recall = evaluate_lines(g.truth, r.tracing.lines, g.mean_edge_length).recall;
        // The same part without the outliers (with its noise, if any): what is not theirs.
        const TriMesh clean_mesh = build_mesh(noisy.positions, noisy.triangles);
        const ExtractResult twin = extract(clean_mesh, resolve_params("auto", clean_mesh, {}));
        const int twin_spurs = count_spurs(twin.tracing.lines, &twin_longest);
        const double clean_recall = evaluate_lines(noisy.truth, twin.tracing.lines, noisy.mean_edge_length).recall;
        twin_total += twin_spurs;
        runs_with += spurs > 0, spurs_total += spurs, longest_total = std::max(longest_total, longest);
        missed_total += int(n_displaced - hit), false_total += int(found.vertices.size() - hit);
        if (o.json) {
          rows.push_back({{"part", part}, {"tess", to_string(tess)}, {"seed", seed}, {"displaced", n_displaced},
                          {"found", hit}, {"false_outliers", found.vertices.size() - hit}, {"spurs", spurs},
                          {"longest_spur", longest}, {"recall", recall}, {"clean_spurs", twin_spurs},
                          {"clean_recall", clean_recall}});
          continue;
        }
        std::printf("| %s | %s | %d | %zu | %zu | %zu | %zu | %d | %.1f | %.3f | %d | %.3f |\n", part.c_str(),
                    to_string(tess), seed, n_displaced, hit, n_displaced - hit, found.vertices.size() - hit, spurs,
                    longest, recall, twin_spurs, clean_recall);
        std::fflush(stdout);
      }
  const int n_runs = 8 * int(o.seeds.size());
  if (o.json) {
    json doc;
    doc["format"] = "featurelines.bench.outliers/1";
    doc["share"] = o.share, doc["distance"] = o.distance, doc["spur"] = o.spur, doc["noise"] = o.noise;
    doc["runs"] = n_runs, doc["runs_with_spurs"] = runs_with, doc["spurs"] = spurs_total;
    doc["longest_spur"] = longest_total, doc["missed"] = missed_total, doc["false_outliers"] = false_total;
    doc["clean_spurs"] = twin_total;
    doc["rows"] = rows;
    std::cout << doc.dump(2) << '\n';
    return;
  }
  std::printf("\n%d of %d runs with a spur; %d spurs (%d without the outliers), longest %.1f mean edges; %d displaced"
              " vertices missed, %d others taken\n", runs_with, n_runs, spurs_total, twin_total, longest_total,
              missed_total, false_total);
}

}  // namespace

void add_bench_command(CLI::App& app) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks: curvature accuracy (Table 2), speed (Table 3), line accuracy.");
  bench->require_subcommand(1);

  auto co = std::make_shared<CurvatureOptions>();
  CLI::App* curv = bench->add_subcommand(
      "curvature", "Table 2: Eq. (6) errors of H and K on the clean and noisy torus, ours vs Meyer.");
  curv->add_option("--seeds", co->seeds, "Noise seeds 1..N for the noisy torus [default 5]")
      ->check(CLI::Range(1, 1000));
  curv->add_flag("--json", co->json, "Print JSON instead of the table");
  curv->callback([co] { run_curvature(*co); });

  auto so = std::make_shared<SpeedOptions>();
  CLI::App* speed = bench->add_subcommand(
      "speed",
      "Table 3: per-stage times and peak memory of whole runs on generated parts. Each run is "
      "`extract` in a fresh process (read to write, the stages of lines.json \"timings_ms\"): the "
      "clean rows with no flags (mode auto: the noise estimate, then the path it chooses), the "
      "noisy rows with --noisy.");
  speed->add_option("--sizes", so->sizes, "Comma-separated face counts [default 13k,120k,800k,3.3m]");
  speed->add_option("--runs", so->runs, "Runs per size; medians are reported [default 3]")
      ->check(CLI::Range(1, 100));
  speed->add_flag("--json", so->json, "Print JSON instead of the table");
  speed->add_flag("--no-threads", so->no_threads, "Skip the 1- vs 2-thread comparison");
  speed->add_flag("--no-read", so->no_read, "Skip the PLY/STL read timing");
  speed->add_flag("--no-orders", so->no_orders,
                  "Skip the vertex-order rows: the largest sample shuffled and fandisk subdivided 4 times, "
                  "each with the reorder stage on and off");
  speed->add_option("--data-dir", so->data_dir,
                    "Directory holding fandisk.obj for the subdivided-fandisk rows [default ../shared/data]");
  speed->callback([so] { run_speed(*so); });

  auto lo = std::make_shared<LinesOptions>();
  CLI::App* lines = bench->add_subcommand(
      "lines", "Feature-line accuracy on the generated parts (tau = 1.5 mean edge lengths), tensor method vs dihedral baseline.");
  lines->add_option("--resolution", lo->resolution, "Part resolution [default 16]")->check(CLI::Range(4.0, 64.0));
  lines->add_option("--seeds", lo->seeds, "Seeds 1..N of the irregular jitter and the noise; means are reported [default 5]")
      ->check(CLI::Range(1, 100));
  lines->add_flag("--json", lo->json, "Print JSON instead of the table");
  lines->callback([lo] { run_lines(*lo); });
  add_bench_abc_command(*bench);  // app/cmd_bench_abc.cpp

  auto ao = std::make_shared<AutoOptions>();
  CLI::App* autob = bench->add_subcommand(
      "auto", "Mode auto (no flags) on the generated parts at noise 0..0.5: path, noise estimate, accuracy.");
  autob->add_option("--resolution", ao->resolution, "Part resolution [default 16]")->check(CLI::Range(4.0, 64.0));
  autob->add_option("--seeds", ao->seeds, "Seeds 1..N [default 3]")->check(CLI::Range(1, 100));
  autob->add_option("--noise", ao->noise, "Noise levels [default 0 0.05 0.1 0.2 0.3 0.5]");
  autob->add_flag("--json", ao->json, "Print JSON instead of the table");
  autob->callback([ao] { run_auto(*ao); });

  auto po = std::make_shared<PairsOptions>();
  CLI::App* pairs = bench->add_subcommand(
      "pairs", "Public noisy/clean mesh pairs: the noisy mesh's lines scored against the clean mesh's lines.");
  pairs->add_option("data_dir", po->data_dir, "Directory of the public meshes [default ../shared/data]");
  pairs->add_option("--tau", po->tau, "Match distance in mean edge lengths of the clean mesh [default 2]")
      ->check(CLI::PositiveNumber);
  pairs->add_option("--mode", po->mode,
                    "forced: clean file --mode cad, noisy file --noisy; auto: both with no flags (--mode auto); "
                    "both [default]")
      ->check(CLI::IsMember({"forced", "auto", "both"}));
  pairs->add_flag("--json", po->json, "Print JSON instead of the table");
  pairs->callback([po] { run_pairs(*po); });

  auto oo = std::make_shared<OutliersOptions>();
  CLI::App* outl = bench->add_subcommand(
      "outliers", "Impulsive noise: generated parts with displaced vertices, run with no flags (issue 11)");
  outl->add_option("--seeds", oo->seeds, "Seeds of the tessellation and the outliers [default 2 3 4]");
  outl->add_option("--share", oo->share, "Share of the vertices displaced [default 0.01]")->check(CLI::Range(0.0, 1.0));
  outl->add_option("--distance", oo->distance, "Displacement, mean edge lengths [default 3]")->check(CLI::Range(0.0, 100.0));
  outl->add_option("--spur", oo->spur, "Unmatched length that counts as a spur, mean edges [default 4]")
      ->check(CLI::Range(0.0, 1000.0));
  outl->add_option("--noise", oo->noise, "Gaussian noise under the outliers, mean edge lengths [default 0]; "
                   "clean recall is then the noisy part's without outliers")
      ->check(CLI::Range(0.0, 5.0));
  outl->add_flag("--json", oo->json, "Print JSON instead of the table");
  outl->callback([oo] { run_outliers(*oo); });

  auto one = std::make_shared<SpeedOneOptions>();
  CLI::App* sone = bench->add_subcommand(
      "speed-one",
      "internal: `extract INPUT -o OUTDIR --mode MODE --reorder R` (mode auto by default, as "
      "extract with no flags: the noise estimate is timed) --runs times in this process; prints "
      "the medians of lines.json's \"timings_ms\", CPU time and peak memory as JSON");
  sone->group("");
  sone->add_option("--input", one->input)->required();
  sone->add_option("--outdir", one->outdir)->required();
  sone->add_option("--mode", one->mode)->check(CLI::IsMember({"auto", "cad", "noisy"}));
  sone->add_flag("--noisy", one->noisy);
  sone->add_option("--reorder", one->reorder)->check(CLI::IsMember({"off", "auto", "on"}));
  sone->add_option("--runs", one->runs)->check(CLI::Range(1, 100));
  sone->add_option("--threads", one->threads)->check(CLI::Range(1, 1024));
  sone->callback([one] { run_speed_one(*one); });
}

}  // namespace fl::app
