// `featurelines batch`: `extract` over many meshes in one process. Every input is run on its
// own (a bad or hostile file is reported and the batch goes on), writes OUTDIR/STEM/ as
// `extract` does and appends one JSON line to OUTDIR/report.jsonl; --resume skips the inputs
// the report already has as ok. Ctrl-C stops the meshes in flight (their partial outputs are
// removed), keeps every finished one and leaves a valid report.
#include <tbb/global_control.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "commands.h"
#include "extract_run.h"
#include "featurelines/cancel.h"
#include "featurelines/errors.h"
#include "featurelines/io.h"

namespace fl::app {
namespace {
namespace fs = std::filesystem;

struct BatchCommand {
  std::vector<std::string> inputs;
  std::string outdir;
  int jobs = 1;
  int threads = 0;
  bool resume = false;
  bool quiet = false;
  std::shared_ptr<ExtractOptions> options = std::make_shared<ExtractOptions>();
};

bool is_mesh_path(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return ext == ".ply" || ext == ".stl" || ext == ".off" || ext == ".obj";
}

void add_directory(const fs::path& dir, std::vector<std::string>& out) {
  std::vector<std::string> found;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec);
       !ec && it != fs::recursive_directory_iterator(); it.increment(ec))
    if (it->is_regular_file(ec) && is_mesh_path(it->path())) found.push_back(it->path().string());
  if (ec) throw IoError(dir.string() + ": cannot list directory: " + ec.message());
  std::sort(found.begin(), found.end());  // a stable order for the report and --resume
  out.insert(out.end(), found.begin(), found.end());
}

// INPUTS: mesh files (by extension; a missing one is still an input, reported as failed),
// directories (every mesh file below, sorted), or text files listing one path per line (blank
// lines and # comments skipped; relative paths are relative to the list's directory).
std::vector<std::string> expand_inputs(const std::vector<std::string>& args) {
  std::vector<std::string> out;
  for (const std::string& a : args) {
    const fs::path p(a);
    std::error_code ec;
    if (fs::is_directory(p, ec)) {
      add_directory(p, out);
    } else if (is_mesh_path(p) || !fs::is_regular_file(p, ec)) {
      out.push_back(a);
    } else {
      std::ifstream list(p);
      if (!list) throw IoError(a + ": cannot read the list of inputs");
      for (std::string line; std::getline(list, line);) {
        const auto b = line.find_first_not_of(" \t\r"), e = line.find_last_not_of(" \t\r");
        if (b == std::string::npos || line[b] == '#') continue;
        fs::path entry(line.substr(b, e - b + 1));
        if (entry.is_relative()) entry = p.parent_path() / entry;
        if (fs::is_directory(entry, ec)) add_directory(entry, out);
        else out.push_back(entry.string());
      }
    }
  }
  // The same file named twice is run once.
  std::set<std::string> seen;
  std::vector<std::string> unique;
  for (const std::string& s : out)
    if (seen.insert(fs::path(s).lexically_normal().string()).second) unique.push_back(s);
  return unique;
}

// One output directory per input: the file's stem, made unique by -2, -3, ... in input order.
std::vector<std::string> unique_stems(const std::vector<std::string>& inputs) {
  std::map<std::string, int> used;
  std::vector<std::string> stems;
  for (const std::string& in : inputs) {
    std::string stem = fs::path(in).stem().string();
    if (stem.empty()) stem = "mesh";
    const int n = ++used[stem];
    stems.push_back(n == 1 ? stem : stem + "-" + std::to_string(n));
  }
  return stems;
}

// The inputs the report already has as done: their last line says ok and the lines file exists.
std::set<std::string> finished_inputs(const fs::path& report, const fs::path& outdir) {
  std::map<std::string, bool> last;
  std::map<std::string, std::string> where;
  std::ifstream in(report);
  for (std::string line; std::getline(in, line);) {
    const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("input") || !j["input"].is_string()) continue;
    const std::string input = j["input"];  // valid_utf8() of the path: see the comparison below
    last[input] = j.value("status", "") == "ok";
    if (j.contains("stem") && j["stem"].is_string()) where[input] = j["stem"];
  }
  std::set<std::string> done;
  for (const auto& [input, ok] : last) {
    std::error_code ec;
    if (ok && where.count(input) &&
        fs::exists(outdir / where[input] / (where[input] + ".lines.json"), ec))
      done.insert(input);
  }
  return done;
}

std::string clock_text(double seconds) {
  const long s = std::lround(std::max(0.0, seconds));
  char buf[32];
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%ld:%02ld:%02ld", s / 3600, s / 60 % 60, s % 60);
  else std::snprintf(buf, sizeof buf, "%ld:%02ld", s / 60, s % 60);
  return buf;
}

class BatchProgress {
 public:
  BatchProgress(bool enabled, std::size_t total) : enabled_(enabled && isatty(STDERR_FILENO)), total_(total) {}
  void update(std::size_t done, std::size_t failed) {
    if (!enabled_) return;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const int width = 30;
    const int fill = total_ ? int(width * done / total_) : width;
    std::string bar(std::size_t(fill), '=');
    bar.resize(std::size_t(width), ' ');
    std::string eta = done ? "ETA " + clock_text(elapsed / double(done) * double(total_ - done)) : "ETA --:--";
    std::fprintf(stderr, "\r\033[Kfeaturelines batch [%s] %zu/%zu%s  %s elapsed  %s", bar.c_str(), done,
                 total_, failed ? (", " + std::to_string(failed) + " failed").c_str() : "",
                 clock_text(elapsed).c_str(), eta.c_str());
    std::fflush(stderr);
  }
  void done() {
    if (enabled_) std::fprintf(stderr, "\r\033[K");
  }

 private:
  bool enabled_;
  std::size_t total_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

nlohmann::json ok_record(const std::string& input, const std::string& stem, const ExtractRun& run,
                         const std::string& mode) {
  std::size_t c0 = 0;
  for (const FeatureLine& l : run.result.tracing.lines) c0 += l.c0;
  nlohmann::json timings = nlohmann::json::object();  // lines.json's "timings_ms"
  for (const auto& [name, ms] : run_timings_ms(run.result, run.info)) timings[name] = ms;
  return {{"input", valid_utf8(input)},
          {"status", "ok"},
          {"error", nullptr},
          {"stem", stem},
          {"mode", mode},
          {"path", run.mode.path},
          {"noise_estimate", run.mode.estimated ? nlohmann::json(std::round(run.mode.noise.level * 1e6) / 1e6)
                                                : nlohmann::json(nullptr)},
          {"method", run.info.method},
          {"vertices", run.mesh.n_vertices()},
          {"faces", run.mesh.n_faces()},
          {"lines", run.result.tracing.lines.size()},
          {"lines_C0", c0},
          {"lines_C1", run.result.tracing.lines.size() - c0},
          {"points", run.result.detection.n_points},
          {"warnings", run.info.warnings},
          {"timings_ms", timings}};
}

int run_batch(const BatchCommand& c) {
  std::unique_ptr<tbb::global_control> threads;
  if (c.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    std::size_t(c.threads));
  make_params(c.options->mode(), c.options->overrides);  // a bad parameter fails before any work
  const std::vector<std::string> inputs = expand_inputs(c.inputs);
  if (inputs.empty()) throw InvalidInput("batch: no mesh files found in the inputs");
  const std::vector<std::string> stems = unique_stems(inputs);
  const fs::path outdir(c.outdir);
  std::error_code ec;
  fs::create_directories(outdir, ec);
  if (!fs::is_directory(outdir)) throw IoError(c.outdir + ": cannot create output directory");
  const fs::path report_path = outdir / "report.jsonl";
  const std::set<std::string> done_before = c.resume ? finished_inputs(report_path, outdir) : std::set<std::string>{};

  std::vector<std::size_t> todo;
  for (std::size_t i = 0; i < inputs.size(); ++i)
    if (!done_before.count(valid_utf8(inputs[i]))) todo.push_back(i);

  // Append with --resume, start afresh otherwise. Each record is one write of one whole line,
  // flushed at once: an interrupted batch leaves a report of complete lines.
  std::FILE* report = std::fopen(report_path.c_str(), c.resume ? "a" : "w");
  if (!report) throw IoError(report_path.string() + ": cannot open for writing");
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> report_guard(report, &std::fclose);

  std::mutex mutex;
  std::atomic<std::size_t> next{0};
  std::size_t n_done = 0, n_failed = 0;
  BatchProgress progress(!c.quiet, todo.size());
  progress.update(0, 0);
  bool report_failed = false;

  auto record = [&](const nlohmann::json& j, bool ok, const std::string& line_for_stdout) {
    // Paths and error messages may hold non-UTF-8 bytes (file names are bytes): replaced, not
    // thrown, so that one oddly named file cannot end the batch.
    const std::string text = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
    std::lock_guard lock(mutex);
    if (std::fwrite(text.data(), 1, text.size(), report) != text.size() || std::fflush(report) != 0)
      report_failed = true;
    ++n_done;
    n_failed += !ok;
    if (!c.quiet) {
      progress.done();
      std::printf("%s\n", line_for_stdout.c_str());
      std::fflush(stdout);
    }
    progress.update(n_done, n_failed);
  };

  auto worker = [&] {
    for (;;) {
      if (cancel_requested()) return;
      const std::size_t k = next.fetch_add(1);
      if (k >= todo.size()) return;
      const std::size_t i = todo[k];
      const std::string& input = inputs[i];
      const auto t0 = std::chrono::steady_clock::now();
      std::string error;
      try {
        const ExtractRun run = extract_file(*c.options, input, outdir / stems[i], stems[i], nullptr);
        nlohmann::json j = ok_record(input, stems[i], run, c.options->mode());
        const double wall = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        j["wall_ms"] = std::round(wall * 1000) / 1000;
        char line[64];
        std::snprintf(line, sizeof line, " (%zu lines, %.0f ms)", run.result.tracing.lines.size(), wall);
        record(j, true, "ok     " + input + line);
        continue;
      } catch (const Cancelled&) {
        return;  // not recorded: --resume runs it again
      } catch (const InvalidInput& e) {
        error = e.what();
      } catch (const IoError& e) {
        error = e.what();
      } catch (const std::bad_alloc&) {
        error = "out of memory";
      } catch (const std::exception& e) {
        error = std::string("internal error: ") + e.what();
      }
      // A failed run leaves no output directory behind if it wrote nothing.
      std::error_code rm;
      if (fs::is_empty(outdir / stems[i], rm)) fs::remove(outdir / stems[i], rm);
      const nlohmann::json j = {{"input", valid_utf8(input)}, {"status", "error"}, {"error", error},
                                {"stem", stems[i]}, {"mode", c.options->mode()}};
      record(j, false, "error  " + (error.rfind(input, 0) == 0 ? error : input + ": " + error));
    }
  };

  const int jobs = std::max(1, std::min<int>(c.jobs, int(std::max<std::size_t>(todo.size(), 1))));
  std::vector<std::thread> pool;
  for (int j = 1; j < jobs; ++j) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
  progress.done();
  report_guard.reset();
  if (report_failed) throw IoError(report_path.string() + ": write failed");

  const std::size_t skipped = inputs.size() - todo.size();
  if (cancel_requested()) {
    std::fprintf(stderr,
                 "featurelines: interrupted: %zu of %zu inputs done (%zu failed); finished outputs "
                 "and %s kept; rerun with --resume to finish\n",
                 n_done + skipped, inputs.size(), n_failed, report_path.c_str());
    return kExitInterrupted;
  }
  if (!c.quiet)
    std::printf("featurelines batch: %zu inputs: %zu ok, %zu failed%s; report %s\n", inputs.size(),
                n_done - n_failed + skipped, n_failed,
                skipped ? (", " + std::to_string(skipped) + " done before (--resume)").c_str() : "",
                report_path.c_str());
  return n_failed ? kExitBadInput : kExitOk;
}

}  // namespace

void add_batch_command(CLI::App& app) {
  auto c = std::make_shared<BatchCommand>();
  CLI::App* cmd = app.add_subcommand(
      "batch",
      "Extract over many meshes in one process: OUTDIR/STEM/ per input, OUTDIR/report.jsonl.");
  cmd->add_option("inputs", c->inputs,
                  "Mesh files, directories (every .ply .stl .off .obj below) or text files "
                  "listing one path per line")
      ->required();
  cmd->add_option("-o,--output", c->outdir, "Output directory (created if missing)")->required();
  cmd->add_option("-j,--jobs", c->jobs, "Meshes run at the same time [default 1]")
      ->check(CLI::Range(1, 256));
  cmd->add_flag("--resume", c->resume,
                "Skip the inputs report.jsonl already has as ok (their outputs present); append to it");
  add_extract_options(cmd, c->options);
  cmd->add_option("--threads", c->threads, "Worker threads in all [default: all cores]")
      ->check(CLI::Range(1, 1024));
  cmd->add_flag("-q,--quiet", c->quiet, "No progress, no per-input lines and no summary");
  cmd->callback([c] {
    const int code = run_batch(*c);
    if (code != kExitOk) throw CommandExit{code};
  });
}

}  // namespace fl::app
