#pragma once
//! \file lines.h
//! \brief Feature lines and ground-truth curves, and their JSON form (featurelines.lines/1 and
//! featurelines.truth/1, see docs/formats.md).
#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "featurelines/primitive.h"

namespace fl {

//! The three colours of the paper's Fig. 1: red convex, blue concave, green inflection.
enum class LineKind : std::uint8_t { convex = 0, concave = 1, inflection = 2 };

//! Which detection condition (or, for truth curves, which geometric cause) a line stands for.
enum class LineCause : std::uint8_t { sharp = 0, gap = 1, orthogonal = 2, sign = 3 };

const char* to_string(LineKind kind);
const char* to_string(LineCause cause);
LineKind line_kind_from_string(const std::string& s);    //!< throws InvalidInput
LineCause line_cause_from_string(const std::string& s);  //!< throws InvalidInput

//! A polyline on the surface. "C0" lines are sharp edges, "C1" lines everything else.
struct FeatureLine {
  int id = 0;
  bool c0 = false;                     //!< continuity: true = "C0" (sharp), false = "C1"
  LineKind kind = LineKind::convex;
  LineCause cause = LineCause::sharp;  //!< dominant condition (lines) / exact cause (truth)
  bool closed = false;                 //!< the last point joins the first
  std::vector<Eigen::Vector3d> points;
};

//! Length of a polyline (including the closing segment when closed).
double polyline_length(const FeatureLine& line);

//! Reads a lines file ("featurelines.lines/1": key "lines") or a truth file
//! ("featurelines.truth/1": key "curves"). \throw InvalidInput / IoError.
std::vector<FeatureLine> read_lines_json(const std::filesystem::path& path);

//! Writes a truth file {"format": "featurelines.truth/1", "source": source, "curves": [...]}.
void write_truth_json(const std::filesystem::path& path, const std::vector<FeatureLine>& curves,
                      const std::string& source);

//! Everything a truth file holds (docs/generator.md).
struct TruthFile {
  std::string source;              //!< what produced it, e.g. "featurelines generate torus ..."
  double mean_edge_length = 0.0;   //!< ē of the clean mesh; 0 = not stored
  std::vector<FeatureLine> curves;
  //! Exact per-vertex mean and Gaussian curvature ("vertex_curvature": {"H", "K"}); may be empty.
  std::vector<double> mean_curvature, gaussian_curvature;
  //! Truth faces ("faces": {"region", "surfaces"}): per mesh triangle the id of its exact
  //! face, and the faces' surfaces (docs/formats.md). Both empty when not stored.
  std::vector<std::int32_t> face_region;
  std::vector<TruthFace> faces;
};

//! Writes a truth file (atomic). Keys: format, source, mean_edge_length (when > 0), curves,
//! vertex_curvature (when present). Floats with 17 significant digits.
void write_truth_json(const std::filesystem::path& path, const TruthFile& truth);
//! The same as a string (what write_truth_json writes).
std::string truth_json_string(const TruthFile& truth);
//! Reads a truth file (or a lines file, giving curves only). 	hrow InvalidInput / IoError.
TruthFile read_truth_json(const std::filesystem::path& path);
//! Parses the text of a lines or truth file; \p name is used in error messages only.
TruthFile parse_lines_json(std::string_view text, const std::string& name);

//! Serialises lines as a "featurelines.lines/1" document ({"format", "lines": [...]}).
std::string lines_json_string(const std::vector<FeatureLine>& lines);

}  // namespace fl
