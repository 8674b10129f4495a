// `featurelines batch`: per-input robustness, the report, --resume, Ctrl-C and exit codes.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "featurelines/generate.h"
#include "featurelines/io.h"

namespace fl {
namespace {
namespace fs = std::filesystem;

int run_shell(const std::string& cmd) {
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

std::vector<nlohmann::json> report(const fs::path& p) {
  std::vector<nlohmann::json> out;
  std::ifstream in(p);
  for (std::string line; std::getline(in, line);) out.push_back(nlohmann::json::parse(line));  // throws if torn
  return out;
}

class BatchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("fl_batch_" + std::to_string(getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "in" / "sub");
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string cli(const std::string& args) {
    std::ostringstream s;
    s << FL_CLI_PATH << ' ' << args << " >" << (dir_ / "stdout.txt").string() << " 2>"
      << (dir_ / "stderr.txt").string();
    return s.str();
  }
  fs::path dir_;
};

TEST_F(BatchTest, CorruptFileIsReportedAndTheOthersMatchExtract) {
  const GeneratedMesh cube = generate_cube(2.0, 6);
  write_mesh(dir_ / "in" / "cube.ply", cube.positions, cube.triangles);
  const GeneratedMesh box = generate_part("rounded-box", {.resolution = 6});
  write_mesh(dir_ / "in" / "sub" / "box.obj", box.positions, box.triangles);
  std::ofstream(dir_ / "in" / "sub" / "broken.off") << "OFF\n4 2 0\n0 0 0\n1 0 0\n";  // truncated
  std::ofstream(dir_ / "in" / "notes.txt") << "not a mesh, not listed\n";
  // A list file naming one more (the cube again, under another name) and a missing file.
  fs::copy_file(dir_ / "in" / "cube.ply", dir_ / "cube2.ply");
  std::ofstream(dir_ / "list.txt") << "# inputs\ncube2.ply\n\nmissing.stl\n";

  const fs::path out = dir_ / "out";
  EXPECT_EQ(run_shell(cli("batch " + (dir_ / "in").string() + " " + (dir_ / "list.txt").string() +
                          " -o " + out.string() + " --jobs 2 --min-length 4")),
            1)
      << slurp(dir_ / "stderr.txt");
  std::vector<nlohmann::json> lines = report(out / "report.jsonl");
  ASSERT_EQ(lines.size(), 5u);
  std::map<std::string, nlohmann::json> by_stem;
  for (const auto& j : lines) by_stem[j["stem"]] = j;
  ASSERT_EQ(by_stem.size(), 5u);
  EXPECT_EQ(by_stem["cube"]["status"], "ok");
  EXPECT_EQ(by_stem["cube"]["lines"], 12);
  EXPECT_EQ(by_stem["cube"]["lines_C0"], 12);
  EXPECT_EQ(by_stem["cube"]["faces"], cube.n_faces());
  EXPECT_EQ(by_stem["cube"]["mode"], "auto");  // the default; a clean cube takes the CAD path
  EXPECT_EQ(by_stem["cube"]["path"], "cad");
  EXPECT_LT(by_stem["cube"]["noise_estimate"].get<double>(), 0.01);
  EXPECT_TRUE(by_stem["cube"]["timings_ms"].contains("total"));
  EXPECT_EQ(by_stem["cube2"]["status"], "ok");
  EXPECT_EQ(by_stem["box"]["status"], "ok");
  EXPECT_EQ(by_stem["broken"]["status"], "error");
  EXPECT_NE(by_stem["broken"]["error"].get<std::string>().find("broken.off"), std::string::npos);
  EXPECT_EQ(by_stem["missing"]["status"], "error");
  EXPECT_FALSE(fs::exists(out / "broken"));  // a failed input leaves no directory

  // Each output is what `extract` writes for that input.
  ASSERT_EQ(run_shell(cli("extract " + (dir_ / "in" / "sub" / "box.obj").string() + " -o " +
                          (dir_ / "single").string() + " -q")),
            0);
  EXPECT_EQ(slurp(out / "box" / "box.vertices.ply"), slurp(dir_ / "single" / "box.vertices.ply"));
  EXPECT_EQ(slurp(out / "box" / "box.lines.obj"), slurp(dir_ / "single" / "box.lines.obj"));

  // --resume runs only what failed: two new lines, still exit 1; the ok outputs are untouched.
  const auto stamp = fs::last_write_time(out / "cube" / "cube.lines.json");
  EXPECT_EQ(run_shell(cli("batch " + (dir_ / "in").string() + " " + (dir_ / "list.txt").string() +
                          " -o " + out.string() + " --resume")),
            1);
  lines = report(out / "report.jsonl");
  ASSERT_EQ(lines.size(), 7u);
  EXPECT_EQ(lines[5]["status"], "error");
  EXPECT_EQ(lines[6]["status"], "error");
  EXPECT_EQ(fs::last_write_time(out / "cube" / "cube.lines.json"), stamp);

  // With the bad inputs gone, --resume has nothing left to do and succeeds.
  EXPECT_EQ(run_shell(cli("batch " + (dir_ / "in" / "cube.ply").string() + " -o " + out.string() +
                          " --resume")),
            0);
  EXPECT_EQ(report(out / "report.jsonl").size(), 7u);
}

TEST_F(BatchTest, BadParameterIsAUsageErrorBeforeAnyWork) {
  EXPECT_EQ(run_shell(cli("batch " + (dir_ / "in").string() + " -o " + (dir_ / "out").string() +
                          " --ring 7")),
            2);
  EXPECT_FALSE(fs::exists(dir_ / "out"));
  EXPECT_EQ(run_shell(cli("batch " + (dir_ / "in").string() + " -o " + (dir_ / "out").string())), 1);
  EXPECT_NE(slurp(dir_ / "stderr.txt").find("no mesh files"), std::string::npos);
}

TEST_F(BatchTest, InterruptKeepsFinishedResultsAndAValidReport) {
  // A small cube first, then a 2.4M-face torus on the noisy path (seconds); SIGINT once the
  // cube's line is in the report (a fixed delay raced the torus on an idle machine).
  const GeneratedMesh cube = generate_cube(2.0, 4);
  write_mesh(dir_ / "in" / "a_cube.ply", cube.positions, cube.triangles);
  ASSERT_EQ(run_shell(cli("generate torus --nu 1500 --nv 800 -o " + (dir_ / "in" / "b_torus.ply").string())), 0);
  std::ostringstream cmd;
  cmd << '(' << FL_CLI_PATH << " batch " << (dir_ / "in").string() << " -o " << (dir_ / "out").string()
      << " --noisy >" << (dir_ / "stdout.txt").string() << " 2>" << (dir_ / "stderr.txt").string()
      << " & pid=$!; for i in $(seq 300); do [ -s " << (dir_ / "out" / "report.jsonl").string()
      << " ] && break; sleep 0.1; done; sleep 0.3; kill -INT $pid; wait $pid)";
  EXPECT_EQ(run_shell(cmd.str()), 130) << slurp(dir_ / "stderr.txt");
  EXPECT_NE(slurp(dir_ / "stderr.txt").find("--resume"), std::string::npos);
  const std::vector<nlohmann::json> lines = report(dir_ / "out" / "report.jsonl");
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(lines[0]["stem"], "a_cube");
  EXPECT_EQ(lines[0]["status"], "ok");
  EXPECT_TRUE(fs::exists(dir_ / "out" / "a_cube" / "a_cube.lines.json"));
  // The interrupted mesh left nothing, not even a temporary file.
  if (fs::exists(dir_ / "out" / "b_torus")) {
    EXPECT_TRUE(fs::is_empty(dir_ / "out" / "b_torus"));
  }
}

}  // namespace
}  // namespace fl
