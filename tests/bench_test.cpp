// Smoke test of the bench code (bench/bench_common.h): Eq. (6) on the Table-2 torus with loose
// analytic bounds, and midpoint subdivision keeping the geometry. CI runs only this.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "../bench/bench_common.h"
#include "featurelines/curvature.h"
#include "featurelines/errors.h"
#include "featurelines/generate.h"
#include "featurelines/io.h"
#include "featurelines/pipeline.h"

namespace fl {
namespace {

TEST(BenchRelativeError, IsEquationSix) {
  const bench::RelativeError e = bench::relative_error({1.0, 2.5, -1.0}, {1.0, 2.0, -2.0});
  EXPECT_DOUBLE_EQ(e.max, 0.5);             // max |d| = 1 over max |truth| = 2
  EXPECT_DOUBLE_EQ(e.mean, 1.5 / 3.0 / 2.0);
  EXPECT_THROW(bench::relative_error({1.0}, {0.0}), InvalidInput);
}

TEST(BenchCurvature, CleanTorusWithinLooseBounds) {
  const GeneratedMesh torus = bench::table2_torus(0);
  const bench::CurvatureErrors ours = bench::our_curvature_errors(torus, ExtractParams{});
  // The paper's own method: 0.0572 / 0.359 (Table 2); loose bounds, a smoke test only.
  EXPECT_LT(ours.mean_curvature.max, 0.1);
  EXPECT_LT(ours.gaussian_curvature.max, 0.5);
  const bench::CurvatureErrors meyer = bench::meyer_curvature_errors(torus);
  EXPECT_LT(meyer.mean_curvature.max, 0.05);
  EXPECT_LT(meyer.gaussian_curvature.max, 0.2);
}

TEST(BenchCurvature, NoisyTorusOursBeatsMeyer) {
  const GeneratedMesh torus = bench::table2_torus(1);
  const bench::CurvatureErrors ours = bench::our_curvature_errors(torus, ExtractParams::noisy());
  const bench::CurvatureErrors meyer = bench::meyer_curvature_errors(torus);
  EXPECT_LT(ours.mean_curvature.max, 1.0);
  EXPECT_LT(ours.mean_curvature.max, meyer.mean_curvature.max);
  EXPECT_LT(ours.gaussian_curvature.max, meyer.gaussian_curvature.max);
}

TEST(BenchSubdivision, QuadruplesFacesKeepsVolume) {
  GeneratedMesh s = generate_sphere(1.0, 2);
  const double volume = enclosed_volume(s.positions, s.triangles);
  const std::size_t nv = s.n_vertices(), nf = s.n_faces();
  bench::subdivide_midpoint(s.positions, s.triangles);
  EXPECT_EQ(s.n_faces(), 4 * nf);
  EXPECT_EQ(s.n_vertices(), nv + 3 * nf / 2);  // one new vertex per edge of a closed mesh
  EXPECT_NEAR(enclosed_volume(s.positions, s.triangles), volume, 1e-12 * std::abs(volume) + 1e-12);
}

TEST(BenchSpeedMesh, HitsTheFaceCountRoughly) {
  const GeneratedMesh g = bench::speed_mesh(5000, false);
  EXPECT_GT(g.n_faces(), 3500u);
  EXPECT_LT(g.n_faces(), 6500u);
  EXPECT_EQ(bench::parse_count("13k"), 13000u);
  EXPECT_EQ(bench::parse_count("3.3M"), 3300000u);
  EXPECT_THROW(bench::parse_count("x"), InvalidInput);
}

// `bench speed` times `bench speed-one`: it must time what `extract` runs with the same flags,
// stage for stage (with no flags: mode auto, the noise estimate included).
TEST(BenchSpeedOne, TimesTheStagesOfExtract) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("fl_bench_speed_one_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const GeneratedMesh part = generate_part("rounded-box", {.resolution = 8.0});
  write_mesh(dir / "part.ply", part.positions, part.triangles);
  auto cli = [&](const std::string& args) {
    std::ostringstream cmd;
    cmd << FL_CLI_PATH << ' ' << args << " >" << (dir / "stdout").string() << " 2>" << (dir / "stderr").string();
    const int status = std::system(cmd.str().c_str());
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << args;
    std::ifstream in(dir / "stdout");
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  auto read_json = [](const fs::path& p) {
    std::ifstream in(p);
    return nlohmann::json::parse(in);
  };
  for (const std::string flags : {"", "--noisy"}) {
    const nlohmann::json one = nlohmann::json::parse(cli("bench speed-one --input " + (dir / "part.ply").string() +
                                                         " --outdir " + (dir / "one").string() + " --runs 1 " + flags));
    cli("extract " + (dir / "part.ply").string() + " -q -o " + (dir / "ext").string() + " " + flags);
    const nlohmann::json lines = read_json(dir / "ext/part.lines.json");
    std::vector<std::string> expected, stages, timed;
    for (const auto& [name, ms] : lines["timings_ms"].items()) expected.push_back(name);
    for (const auto& name : one["stages"]) stages.push_back(name);
    stages.push_back("total");
    for (const auto& [name, ms] : one["median_ms"].items()) timed.push_back(name);
    std::sort(stages.begin(), stages.end());
    EXPECT_EQ(stages, expected) << flags;  // both sorted: json objects keep their keys sorted
    EXPECT_EQ(timed, expected) << flags;
    EXPECT_EQ(one["mode"]["requested"], lines["mode"]["requested"]) << flags;
    EXPECT_EQ(one["mode"]["path"], lines["mode"]["path"]) << flags;
    EXPECT_EQ(one["median_ms"].contains("noise_estimate"), flags.empty()) << one.dump();
    EXPECT_EQ(one["mode"]["requested"], flags.empty() ? "auto" : "noisy");
    // The child wrote what extract writes.
    EXPECT_EQ(read_json(dir / "one/bench.lines.json")["lines"], lines["lines"]) << flags;
  }
  fs::remove_all(dir);
}

TEST(BenchPairs, NoisyPublicMeshesAgainstTheirCleanLines) {
  const std::filesystem::path data = FL_SHARED_DATA_DIR;
  if (!std::filesystem::is_directory(data)) GTEST_SKIP() << "../shared/data not found: bench pairs test skipped";
  // The floors are below the levels measured before the issue-10 rebuild of line creation
  // (docs/accuracy.md: recall 0.71-0.82, precision 0.92-0.94, integrity 0.33-0.67); the issue's
  // targets (recall and precision >= 0.85-0.9, at most 1.5x the lines) are above them.
  for (const std::string mode : {"forced", "auto"})
  for (const auto& [clean, noisy] : bench::public_pairs()) {
    const bench::PairRow r = bench::pair_accuracy(data / clean, data / noisy, 2.0, mode);
    EXPECT_EQ(r.mode, mode);
    // Forced: each file on the path meant for it. Auto: every noisy file measures noisy (its
    // estimate is 0.3-1.2 ē, docs/accuracy.md); the clean fandisk has CAD structure.
    EXPECT_EQ(r.noisy_path, "noisy") << noisy;
    if (mode == "forced" || clean == "fandisk.obj") {
      EXPECT_EQ(r.clean_path, "cad") << clean;
    }
    EXPECT_EQ(r.e.tau, 2.0);
    EXPECT_EQ(r.e.n_lines, r.noisy_lines) << noisy;
    EXPECT_EQ(r.e.n_curves, r.clean_lines) << noisy;  // every clean line is a truth curve
    EXPECT_EQ(r.e.matched_lines + r.e.unmatched_lines, r.noisy_lines) << noisy;
    EXPECT_GE(r.e.recall, 0.65) << noisy;
    // Auto: sharpsphere_clean has no CAD signature and takes the noisy path, so its own lines
    // (the truth here) are noisy-path lines too (precision 0.81-0.83 measured, session 6).
    EXPECT_GE(r.e.precision, mode == "forced" || clean == "fandisk.obj" ? 0.85 : 0.75) << noisy;
    // The clean mesh's own lines are the truth here; since the issue-10 line creation they are
    // whole (sharpsphere_clean: 57 → 29 lines), so each noisy piece covers a smaller share of
    // its truth line than of the old fragments (0.33 → 0.24 at noise 0.3).
    EXPECT_GE(r.e.integrity, 0.2) << noisy;
    // With no flags every pair meets issues 10 and 11 (session 13: recall 0.904-0.924,
    // precision 0.963-0.973, 0.81-1.22x the clean file's lines; docs/accuracy.md).
    if (mode == "auto") {
      EXPECT_GE(r.e.recall, 0.9) << noisy;
      EXPECT_GE(r.e.precision, 0.9) << noisy;
      EXPECT_LE(r.noisy_lines, 1.5 * r.clean_lines) << noisy;
    }
  }
  EXPECT_THROW(bench::pair_accuracy(data / "fandisk.obj", data / "fandisk_noisy0.1.off", 2.0, "cad"), InvalidInput);
}

}  // namespace
}  // namespace fl
