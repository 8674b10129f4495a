// The public meshes of ../shared/data (SOURCES.md): no crash on any of them, and on every
// clean CAD mesh each sharp edge that the dihedral-angle baseline finds at 45° lies on one of
// our C0 lines. Skips visibly when ../shared is absent.
#include <gtest/gtest.h>

#include <filesystem>

#include "featurelines/dihedral.h"
#include "featurelines/evaluate.h"
#include "featurelines/io.h"
#include "featurelines/pipeline.h"

namespace fl {
namespace {
namespace fs = std::filesystem;

const fs::path kData = FL_SHARED_DATA_DIR;

struct DataCase {
  const char* file;
  bool noisy;
  //! Fraction of the baseline's 45° sharp edges that must lie on our C0 lines. The target is
  //! all of them: 1.000 on every mesh since session 8 (crank 0.9996), so 0.999 is the floor.
  double coverage;
  //! Issue 12's "no more lines than the baseline has chains x 1.2", for our C0 lines (broken
  //! sharp edges would show here): the most C0 lines per baseline chain (0 = not checked). Not
  //! checked where the 45° baseline does not see the part's sharp edges: the rocker arm (single
  //! bumpy edges; 3 chains) and the hex nut (its 4 ē length filter drops 30 of its 32 chains);
  //! docs/accuracy.md, "Public meshes, session 9".
  double c0_per_chain = 0.0;
};

class SharedData : public ::testing::TestWithParam<DataCase> {};

TEST_P(SharedData, ExtractsAndCoversTheBaselineSharpEdges) {
  if (!fs::is_directory(kData)) GTEST_SKIP() << "../shared/data not found: public-mesh test skipped";
  const DataCase c = GetParam();
  MeshData data = read_mesh(kData / c.file);
  const TriMesh mesh = build_mesh(std::move(data.positions), std::move(data.triangles));
  const ExtractResult r = extract(mesh, c.noisy ? ExtractParams::noisy() : ExtractParams{});
  EXPECT_FALSE(r.tracing.lines.empty()) << c.file;
  if (c.noisy) return;  // the baseline's own edges are noise on noisy meshes
  std::vector<FeatureLine> ours_c0;
  for (const FeatureLine& l : r.tracing.lines)
    if (l.c0) ours_c0.push_back(l);
  const std::vector<FeatureLine> baseline = dihedral_lines(mesh, {45.0});
  if (baseline.empty()) return;
  // Recall of the baseline's edges by our C0 lines (the baseline taken as "truth").
  const EvaluationResult e = evaluate_lines(baseline, ours_c0, mesh.mean_edge_length);
  EXPECT_GE(e.recall, c.coverage) << c.file << ": baseline sharp edges not on our C0 lines";
  if (c.c0_per_chain > 0) {
    EXPECT_LE(double(ours_c0.size()), c.c0_per_chain * double(baseline.size()))
        << c.file << ": " << ours_c0.size() << " C0 lines for " << baseline.size() << " baseline chains";
  }
}

INSTANTIATE_TEST_SUITE_P(
    Meshes, SharedData,
    ::testing::Values(DataCase{"fandisk.obj", false, 0.999, 1.2},
                      DataCase{"fandisk_noisy0.1.off", true, 0},
                      DataCase{"fandisk_noisy0.3.obj", true, 0},
                      DataCase{"rocker-arm.obj", false, 0.999},
                      DataCase{"smooth_feature.off", false, 0.999, 1.2},
                      DataCase{"octa-flower.off", false, 0.999, 1.2},
                      DataCase{"sharpsphere_clean.obj", false, 0.999, 1.2},
                      DataCase{"sharpsphere_noisy0.3.obj", true, 0},
                      DataCase{"anchor_dense.off", false, 0.999, 1.2},
                      DataCase{"cup.off", false, 0.999, 1.2},
                      DataCase{"crank.off", false, 0.999, 1.2},
                      DataCase{"abc6_hexnut.stl", false, 0.999}),
    [](const auto& info) {
      std::string name = info.param.file;
      for (char& ch : name)
        if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
      return name;
    });

}  // namespace
}  // namespace fl
