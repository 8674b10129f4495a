#pragma once
//! \file bench_common.h
//! \brief Shared by `featurelines bench`, the Google Benchmark targets and tests/bench_test.cpp:
//! the paper's Eq. (6) error measure on the Table-2 torus, and the generated meshes of the
//! Table-3-style speed runs (parts at rising resolution, 1-to-4 midpoint subdivision).
//! Bench-only code: it is never compiled into featurelines::core.
#include <cstdint>
#include <filesystem>
#include <utility>
#include <string>
#include <vector>

#include "featurelines/generate.h"
#include "featurelines/evaluate.h"
#include "featurelines/pipeline.h"

namespace fl::bench {

//! Relative errors of one curvature field against the exact one, Eq. (6) of the paper:
//! max_n |x_n − x̃_n| / max_n |x̃_n|, and the mean of |x_n − x̃_n| / max_n |x̃_n| beside it.
struct RelativeError {
  double max = 0.0;
  double mean = 0.0;
};

//! Errors of mean curvature H = (k1 + k2)/2 and Gaussian curvature K = k1·k2.
struct CurvatureErrors {
  RelativeError mean_curvature, gaussian_curvature;
};

//! Eq. (6) over all vertices. \pre the three arrays have the same size, truth non-zero somewhere.
RelativeError relative_error(const std::vector<double>& estimate, const std::vector<double>& truth);

//! Errors of our estimator: build_mesh + extract() with \p params, H and K from k1, k2.
CurvatureErrors our_curvature_errors(const GeneratedMesh& torus, const ExtractParams& params);

//! Errors of Meyer et al.'s operators (meyer_curvatures()), the paper's Table-2 baseline.
CurvatureErrors meyer_curvature_errors(const GeneratedMesh& torus);

//! The Table-2 torus (R = 2, r = 1, 96×48), clean (seed 0) or with add_noise(F = 0.1, seed).
GeneratedMesh table2_torus(std::uint64_t noise_seed = 0);

//! Noise fraction F of Table 2's noisy torus (maximum displacement 0.1 ē).
inline constexpr double kTable2Noise = 0.1;

//! 1-to-4 midpoint subdivision in place: every triangle split into four by its edge midpoints
//! (shared across the two faces of an edge). The geometry is unchanged; #F ×4.
void subdivide_midpoint(std::vector<double>& positions, std::vector<std::uint32_t>& triangles);

//! The part used by the speed runs ("sample" when it exists, else the first part name).
std::string speed_part_name();

//! \brief A generated part of about \p target_faces faces: the part at the resolution that
//! gives that count, or (above resolution 200) a coarser one midpoint-subdivided s times.
//! With \p noisy, add_noise(F = 0.1, seed 1) is applied to the final mesh.
GeneratedMesh speed_mesh(std::size_t target_faces, bool noisy);

//! Parses "13k", "120K", "3.3m", "5000" into a face count. \throw InvalidInput.
std::size_t parse_count(const std::string& text);

//! 64-bit FNV-1a of a byte range (for identical-output checks across thread counts).
std::uint64_t fnv1a(const void* data, std::size_t bytes, std::uint64_t h = 14695981039346656037ull);

}  // namespace fl::bench

namespace fl::bench {

//! One row of the feature-line accuracy table (docs/accuracy.md): a generated part in one
//! tessellation mode, extracted by one method, scored against its exact curves.
struct LineAccuracyCase {
  std::string part;          //!< a generate_part() name
  std::string mode;          //!< "aligned", "irregular", or "noisy" (irregular + noise 0.1, --noisy)
  std::string method;        //!< "tensor" or "dihedral"
  double resolution = 16.0;  //!< PartParams::resolution
  std::uint64_t seed = 1;
};
struct LineAccuracyRow {
  LineAccuracyCase c;
  std::size_t faces = 0;
  EvaluationResult e;
};
LineAccuracyRow line_accuracy(const LineAccuracyCase& c);

//! One public noisy/clean pair of ../shared/data (`bench pairs`, docs/accuracy.md): the noisy
//! mesh's lines scored with the clean mesh's lines as truth, at τ = \p tau ē of the clean mesh.
//! \p mode "forced": the clean mesh on the CAD path, the noisy one on the noisy path (the paths
//! each is meant for); "auto": both with no flags (--mode auto), what a user gets.
struct PairRow {
  std::string clean, noisy;  //!< file names
  std::string mode;          //!< "forced" or "auto"
  std::string clean_path, noisy_path;  //!< "cad" or "noisy": the path each ran
  std::size_t clean_lines = 0, noisy_lines = 0;
  EvaluationResult e;
};
//! \throw InvalidInput / IoError when a mesh cannot be read, or for another mode.
PairRow pair_accuracy(const std::filesystem::path& clean, const std::filesystem::path& noisy,
                      double tau = 2.0, const std::string& mode = "forced");
//! The pairs of issue 10 (clean file, noisy file): fandisk with noise 0.1 and 0.3, the sharp
//! sphere with noise 0.3.
const std::vector<std::pair<std::string, std::string>>& public_pairs();

}  // namespace fl::bench
