// The command-line contract: exit codes, one-line errors, no partial outputs.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "featurelines/generate.h"
#include "featurelines/io.h"
#include "featurelines/lines.h"
#include "featurelines/parameters.h"

namespace fl {
namespace {
namespace fs = std::filesystem;

struct CliRun {
  int code;
  std::string out, err;
};

CliRun run(const std::string& args) {
  static int counter = 0;
  const fs::path dir = fs::temp_directory_path() / ("fl_cli_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const fs::path out = dir / ("out" + std::to_string(counter)), err = dir / ("err" + std::to_string(counter++));
  // Built with a stream: GCC 12 warns falsely (-Wrestrict) on long operator+ chains.
  std::ostringstream cmd_stream;
  cmd_stream << FL_CLI_PATH << ' ' << args << " >" << out.string() << " 2>" << err.string();
  const std::string cmd = cmd_stream.str();
  const int status = std::system(cmd.c_str());
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

class CliTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fl_cli_case_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(CliTest, ExtractWritesAllThreeOutputsAndASummary) {
  const GeneratedMesh cube = generate_cube(2.0, 6);
  write_mesh(dir_ / "cube.ply", cube.positions, cube.triangles);
  const CliRun r = run("extract " + (dir_ / "cube.ply").string() + " -o " + (dir_ / "out").string());
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("8 corner"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("lines: 12"), std::string::npos) << r.out;
  EXPECT_TRUE(fs::exists(dir_ / "out/cube.vertices.ply"));
  EXPECT_TRUE(fs::exists(dir_ / "out/cube.lines.obj"));
  const std::vector<FeatureLine> lines = read_lines_json(dir_ / "out/cube.lines.json");
  EXPECT_EQ(lines.size(), 12u);
  std::ifstream in(dir_ / "out/cube.lines.json");
  const nlohmann::json doc = nlohmann::json::parse(in);
  EXPECT_EQ(doc["format"], "featurelines.lines/1");
  EXPECT_EQ(doc["vertices"], cube.n_vertices());
  EXPECT_EQ(doc["faces"], cube.n_faces());
  EXPECT_EQ(doc["parameters"]["crease_angle_deg"], 45.0);
  EXPECT_TRUE(doc["timings_ms"].contains("total"));
  // The vertex PLY reads back with our properties, vertex i = vertex i.
  const MeshData ply = read_mesh(dir_ / "out/cube.vertices.ply", {.keep_vertex_properties = true});
  ASSERT_EQ(ply.positions.size(), cube.positions.size());
  for (std::size_t i = 0; i < ply.positions.size(); ++i)  // stored as float
    EXPECT_NEAR(ply.positions[i], cube.positions[i], 1e-6);
  bool has_saliency = false;
  for (const auto& p : ply.vertex_properties) has_saliency |= p.name == "saliency";
  EXPECT_TRUE(has_saliency);
  // OBJ polylines: 12 `l` records.
  std::ifstream obj(dir_ / "out/cube.lines.obj");
  int l_records = 0;
  for (std::string line; std::getline(obj, line);) l_records += line.rfind("l ", 0) == 0;
  EXPECT_EQ(l_records, 12);
}

nlohmann::json read_json(const fs::path& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST_F(CliTest, ParametersListTheSegmentationsOnlyWhenItRan) {
  const GeneratedMesh cube = generate_cube(2.0, 6);
  write_mesh(dir_ / "cube.ply", cube.positions, cube.triangles);
  ASSERT_EQ(run("extract " + (dir_ / "cube.ply").string() + " -q -o " + (dir_ / "plain").string()).code, 0);
  ASSERT_EQ(run("extract " + (dir_ / "cube.ply").string() + " -q --segment -o " + (dir_ / "seg").string()).code, 0);
  const nlohmann::json plain = read_json(dir_ / "plain/cube.lines.json")["parameters"];
  const nlohmann::json seg = read_json(dir_ / "seg/cube.lines.json")["parameters"];
  for (const char* name : {"segment_band_width", "chamfer_aspect", "split_freeform", "fit_huber_k"}) {
    EXPECT_FALSE(plain.contains(name)) << name;
    EXPECT_TRUE(seg.contains(name)) << name;
  }
  EXPECT_EQ(seg["segment_band_width"], 0.35);  // SegmentationParams' default
  EXPECT_EQ(seg["chamfer_aspect"], 0.25);
  // Everything else is listed either way, with the same values.
  EXPECT_EQ(plain["crease_angle_deg"], 45.0);
  for (const auto& [name, value] : plain.items()) EXPECT_EQ(seg[name], value) << name;
  // The table's entries: the segmentation's ones only with --segment, the others always.
  std::size_t n_segmentation = 0;
  for (const ParameterInfo& p : parameters()) {
    if (!p.dumped) continue;
    const std::string name(p.name);
    n_segmentation += is_segmentation_parameter(p);
    EXPECT_EQ(plain.contains(name), !is_segmentation_parameter(p)) << name;
    EXPECT_TRUE(seg.contains(name)) << name;
  }
  EXPECT_GE(n_segmentation, 4u);
  EXPECT_EQ(seg.size(), plain.size() + n_segmentation);
}

// --timings: the stage table on stderr holds exactly lines.json's "timings_ms", in run order
// (read first, write then total last), with or without --quiet.
TEST_F(CliTest, TimingsPrintTheLinesJsonStagesOnStderr) {
  const GeneratedMesh cube = generate_cube(2.0, 6);
  write_mesh(dir_ / "cube.ply", cube.positions, cube.triangles);
  int case_number = 0;
  for (const std::string flags : {"--timings", "--timings -q", "--timings --segment"}) {
    const fs::path out = dir_ / ("out" + std::to_string(case_number++));
    const CliRun r = run("extract " + (dir_ / "cube.ply").string() + " " + flags + " -o " + out.string());
    ASSERT_EQ(r.code, 0) << flags << ": " << r.err;
    EXPECT_EQ(r.out.empty(), flags.find("-q") != std::string::npos) << flags << ": " << r.out;
    const nlohmann::json timings = read_json(out / "cube.lines.json")["timings_ms"];
    std::istringstream table(r.err);
    std::string header;
    std::getline(table, header);
    EXPECT_EQ(header.rfind("stage", 0), 0u) << r.err;
    std::vector<std::string> names;
    for (std::string line; std::getline(table, line);) {
      std::istringstream row(line);
      std::string name, share;
      double ms = -1.0;
      row >> name >> ms >> share;
      ASSERT_TRUE(timings.contains(name)) << flags << ": " << line;
      EXPECT_NEAR(ms, timings[name].get<double>(), 0.051) << name;  // printed to 0.1 ms
      EXPECT_EQ(share.back(), '%') << line;
      names.push_back(name);
    }
    EXPECT_EQ(names.size(), timings.size()) << r.err;
    ASSERT_GE(names.size(), 4u);
    EXPECT_EQ(names.front(), "read");
    EXPECT_EQ(names[names.size() - 2], "write");
    EXPECT_EQ(names.back(), "total");
    EXPECT_EQ(std::count(names.begin(), names.end(), "segment"), flags.find("--segment") != std::string::npos);
  }
  const CliRun plain = run("extract " + (dir_ / "cube.ply").string() + " -o " + (dir_ / "plain").string());
  ASSERT_EQ(plain.code, 0);
  EXPECT_EQ(plain.err.find("stage"), std::string::npos) << "no table without --timings: " << plain.err;
}

TEST_F(CliTest, BadInputGivesOneLineErrorExitOneAndNoOutput) {
  std::ofstream(dir_ / "broken.off") << "OFF\n4 2 0\n0 0 0\n1 0 0\n";  // truncated
  std::ofstream(dir_ / "mesh.xyz") << "1 2 3\n";
  fs::create_directories(dir_ / "adir.ply");
  for (const std::string input : {"missing.ply", "broken.off", "mesh.xyz", "adir.ply"}) {
    const CliRun r = run("extract " + (dir_ / input).string() + " -o " + (dir_ / "out").string());
    EXPECT_EQ(r.code, 1) << input << ": " << r.err;
    EXPECT_EQ(r.err.rfind("featurelines: error: ", 0), 0u) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    if (fs::exists(dir_ / "out")) {
      EXPECT_TRUE(fs::is_empty(dir_ / "out")) << input;
    }
  }
}

// Session 13 sweep: a readable mesh whose every face is degenerate was "mesh has no usable
// faces", naming neither the file nor why; a cube scaled by 1e100 gave 0 lines and exit 0 (NaN
// normals), one scaled by 1e-100 "no usable faces". Each now fails naming the file and the cause.
TEST_F(CliTest, MeshWithoutUsableFacesOrOutOfScaleNamesTheFileAndTheReason) {
  const std::string tet = "3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
  std::ofstream(dir_ / "point.off") << "OFF\n4 4 0\n1 2 3\n1 2 3\n1 2 3\n1 2 3\n" << tet;
  std::ofstream(dir_ / "huge.off") << "OFF\n4 4 0\n0 0 0\n1e100 0 0\n0 1e100 0\n0 0 1e100\n" << tet;
  std::ofstream(dir_ / "tiny.off") << "OFF\n4 4 0\n0 0 0\n1e-100 0 0\n0 1e-100 0\n0 0 1e-100\n" << tet;
  const std::pair<const char*, const char*> cases[] = {
      {"point.off", "mesh has no usable faces: all 4 faces are degenerate (a repeated corner or zero area); all vertices are at one point"},
      {"huge.off", "coordinates reach 1e+100: beyond 1e50 the method's squared areas overflow a double; rescale the mesh"},
      {"tiny.off", "the mesh spans only 1e-100: below 1e-50 the method's squared areas underflow a double; rescale the mesh"}};
  for (const auto& [name, reason] : cases) {
    const fs::path input = dir_ / name;
    const CliRun r = run("extract " + input.string() + " -o " + (dir_ / "out").string());
    EXPECT_EQ(r.code, 1) << r.err;
    EXPECT_EQ(r.err, "featurelines: error: " + input.string() + ": " + reason + "\n");
    EXPECT_FALSE(fs::exists(dir_ / "out") && !fs::is_empty(dir_ / "out")) << name;
  }
}

// Session 13 sweep: a Linux file name is bytes, a JSON string is UTF-8. Extract on a Latin-1
// "caf\xe9.off" was an internal error (nlohmann type_error 316 in the lines.json writer, exit 3)
// after vertices.ply and lines.obj were written; batch ended on it. The name's bad byte is now
// U+FFFD in the JSON "input", and every output is written.
TEST_F(CliTest, NonUtf8InputNameIsReplacedInTheJsonNotFatal) {
  const GeneratedMesh cube = generate_cube(2.0, 4);
  const fs::path input = dir_ / "caf\xe9.ply";
  write_mesh(input, cube.positions, cube.triangles);
  const CliRun r = run("extract '" + input.string() + "' -q --segment -o " + (dir_ / "out").string());
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string expected = (dir_ / "caf\xEF\xBF\xBD.ply").string();  // U+FFFD for the byte 0xE9
  for (const char* suffix : {".lines.json", ".regions.json"}) {
    std::ifstream in(dir_ / "out" / (std::string("caf\xe9") + suffix));
    ASSERT_TRUE(in) << suffix;
    EXPECT_EQ(nlohmann::json::parse(in)["input"], expected) << suffix;
  }
  EXPECT_TRUE(fs::exists(dir_ / "out" / "caf\xe9.vertices.ply"));
  EXPECT_TRUE(fs::exists(dir_ / "out" / "caf\xe9.lines.obj"));
  const CliRun b = run("batch '" + input.string() + "' -q -o " + (dir_ / "batch").string());
  ASSERT_EQ(b.code, 0) << b.err;
  std::ifstream report(dir_ / "batch" / "report.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(report, line));
  const nlohmann::json j = nlohmann::json::parse(line);
  EXPECT_EQ(j["status"], "ok");
  EXPECT_EQ(j["input"], expected);
}

// A run that fails while writing leaves none of its files: each file is atomic, and the set is
// made so by removing the ones already in place (the lines.json target is a non-empty directory
// here, so its rename fails after vertices.ply and lines.obj were written); and a --png that
// cannot be written fails before any output is (session 13: exit 1 with all three outputs left).
TEST_F(CliTest, FailedWriteLeavesNoOutputsOfTheRun) {
  const GeneratedMesh cube = generate_cube(2.0, 4);
  write_mesh(dir_ / "cube.ply", cube.positions, cube.triangles);
  fs::create_directories(dir_ / "out" / "cube.lines.json" / "blocker");
  const CliRun r = run("extract " + (dir_ / "cube.ply").string() + " -q -o " + (dir_ / "out").string());
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("cube.lines.json: cannot rename the temporary file onto it"), std::string::npos) << r.err;
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir_ / "out")) left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"cube.lines.json"}) << "only the blocking directory";
  const CliRun p = run("extract " + (dir_ / "cube.ply").string() + " -q -o " + (dir_ / "png_out").string() +
                       " --png " + (dir_ / "missing" / "x.png").string());
  if (p.err.find("--png") != std::string::npos && p.code == 2) GTEST_SKIP() << "built without the renderer";
  EXPECT_EQ(p.code, 1) << p.err;
  EXPECT_NE(p.err.find("x.png: cannot open for writing"), std::string::npos) << p.err;
  EXPECT_TRUE(!fs::exists(dir_ / "png_out") || fs::is_empty(dir_ / "png_out"));
}

TEST_F(CliTest, UsageErrorsExitTwoAndHelpExitsZero) {
  EXPECT_EQ(run("").code, 2);
  EXPECT_EQ(run("extract").code, 2);
  EXPECT_EQ(run("extract x.ply -o out --crease-angle abc").code, 2);
  EXPECT_EQ(run("extract x.ply -o out --ring 9").code, 2);
  const CliRun help = run("extract --help");
  EXPECT_EQ(help.code, 0);
  EXPECT_NE(help.out.find("--noisy"), std::string::npos);
  const CliRun version = run("--version");
  EXPECT_EQ(version.code, 0);
  EXPECT_NE(version.out.find(FL_VERSION), std::string::npos);
}

TEST_F(CliTest, InterruptStopsCleanlyWithoutOutputs) {
  // A 1.2M-face torus on the noisy path runs for seconds; SIGINT after 1 s must end it with
  // exit 130, a one-line message and no file (not even a temporary) in the output directory.
  // (1 s, not less: a background job starts with SIGINT ignored until our handler is in place,
  // and on a loaded 2-core machine start-up alone has taken over 0.3 s.)
  const fs::path mesh = dir_ / "big.ply";
  ASSERT_EQ(run("generate torus --nu 1000 --nv 600 -o " + mesh.string()).code, 0);
  const fs::path out = dir_ / "out", err = dir_ / "err.txt";
  std::ostringstream cmd_stream;
  cmd_stream << '(' << FL_CLI_PATH << " extract " << mesh.string() << " -o " << out.string()
             << " --noisy 2>" << err.string() << " & pid=$!; sleep 1; kill -INT $pid; wait $pid)";
  const std::string cmd = cmd_stream.str();
  const int status = std::system(cmd.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  std::ifstream in(err);
  const std::string message(std::istreambuf_iterator<char>(in), {});
  EXPECT_NE(message.find("interrupted"), std::string::npos) << message;
  if (fs::exists(out)) {
    EXPECT_TRUE(fs::is_empty(out));
  }
}

TEST_F(CliTest, GenerateSampleThenExtractNoisyPath) {
  const fs::path mesh = dir_ / "new_dir" / "sample.ply";  // generate creates the directory
  ASSERT_EQ(run("generate sample --resolution 6 -o " + mesh.string()).code, 0);
  const CliRun r = run("extract " + mesh.string() + " -o " + (dir_ / "out").string() + " --noisy --threads 1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("noisy path"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "out/sample.lines.json"));
}

TEST_F(CliTest, EvaluateReportsIntegrity) {
  // Truth: one straight curve of 60 ē (ē = 0.1). Lines: its three thirds, one of them doubled
  // 0.5 ē beside it. Best single line: a middle third, (2 + 2τ)/6 with τ = 0.15; 4 lines matched;
  // length ratio (6 + 2) / 6.
  auto seg = [](double x0, double x1, double y) {
    FeatureLine l;
    for (int k = 0; k <= 20; ++k) l.points.emplace_back(x0 + (x1 - x0) * k / 20.0, y, 0.0);
    return l;
  };
  TruthFile truth;
  truth.source = "cli_test";
  truth.mean_edge_length = 0.1;
  truth.curves = {seg(0, 6, 0)};
  write_truth_json(dir_ / "truth.json", truth);
  std::ofstream(dir_ / "lines.json")
      << lines_json_string({seg(0, 2, 0), seg(2, 4, 0), seg(4, 6, 0), seg(2, 4, 0.05)});
  const std::string files = (dir_ / "truth.json").string() + " " + (dir_ / "lines.json").string();
  const CliRun r = run("evaluate " + files + " --json");
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["integrity"].get<double>(), 2.3 / 6, 0.002);
  EXPECT_NEAR(j["integrity_worst"].get<double>(), 2.3 / 6, 0.002);
  EXPECT_EQ(j["integrity_worst_curve"], 0);
  EXPECT_EQ(j["curves"], 1);
  EXPECT_EQ(j["lines"], 4);
  EXPECT_EQ(j["matched_lines"], 4);
  EXPECT_EQ(j["unmatched_lines"], 0);
  EXPECT_DOUBLE_EQ(j["lines_per_curve"].get<double>(), 4.0);
  EXPECT_DOUBLE_EQ(j["matched_lines_mean"].get<double>(), 4.0);
  EXPECT_NEAR(j["length_ratio"].get<double>(), 8.0 / 6, 1e-9);
  // 3/4 of the extracted length at 0, 1/4 at 0.5 ē.
  EXPECT_NEAR(j["p50_distance"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(j["p95_distance"].get<double>(), 0.5, 1e-9);
  EXPECT_EQ(j["per_curve"][0]["matched_lines"], 4);
  EXPECT_NEAR(j["per_curve"][0]["integrity"].get<double>(), 2.3 / 6, 0.002);
  EXPECT_NEAR(j["per_curve"][0]["length_ratio"].get<double>(), 8.0 / 6, 1e-9);
  const CliRun text = run("evaluate " + files + " --per-curve");
  ASSERT_EQ(text.code, 0) << text.err;
  // (2.3 / 6 = 0.383, ± one 0.01-long sample at each end of the band.)
  EXPECT_NE(text.out.find("integrity     mean 0.38"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("length ratio  1.333"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("4 extracted, 1 truth curves: 4 matched to a curve (4.000 per curve), 0 to none"),
            std::string::npos) << text.out;
  EXPECT_NE(text.out.find(": 100.0%  0.38"), std::string::npos) << text.out;
  EXPECT_NE(text.out.find("  4  1.333\n"), std::string::npos) << text.out;
}

TEST_F(CliTest, BenchPairsSkipsWithoutTheDataDirectory) {
  const CliRun r = run("bench pairs " + (dir_ / "no_such_dir").string());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("not found: skipped"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
}

}  // namespace
}  // namespace fl
