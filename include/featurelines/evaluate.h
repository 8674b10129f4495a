#pragma once
//! \file evaluate.h
//! \brief Accuracy of extracted feature lines against exact truth curves (`featurelines
//! evaluate`). All distances are in mean edge lengths ē of the clean mesh.
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "featurelines/lines.h"

namespace fl {

struct EvaluateParams {
  //! τ, in ē: a truth point counts as found (an extracted point as correct) when it lies within
  //! τ of the other set. Range > 0; larger = more forgiving. Default 1.5.
  double tau = 1.5;
  //! Sampling step along both polyline sets, in ē (> 0). Smaller = more exact integrals, slower.
  double step = 0.1;
};

//! Recall of the truth curves of one cause.
struct CauseRecall {
  double truth_length = 0.0;  //!< total length of truth curves with this cause (model units)
  double recall = 0.0;        //!< fraction of that length within τ of the lines (NaN when 0 length)
};

//! How one truth curve was found: its recall and how whole the lines on it are (docs/generator.md,
//! "Evaluation"). Every value is NaN (best_line −1) for a curve of zero length.
struct CurveEvaluation {
  double truth_length = 0.0;  //!< length of the curve (model units)
  double recall = 0.0;        //!< fraction of its length within τ of any extracted line
  //! Fraction of its length within τ of its single best extracted line (the one line that covers
  //! most of it). 1 = one line follows the whole curve; 1/3 = the best of the lines covers a third.
  double integrity = 0.0;
  int best_line = -1;  //!< index (file order) of that line; −1 when no line comes within τ
  //! Number of extracted lines matched to the curve: lines that run along it, i.e. whose length
  //! within τ of it and nearest to it, projected on its direction, is at least
  //! min(2τ, half the curve's length). A fragment shorter than that and a line crossing the curve
  //! at more than 45° (another feature through a junction, a spurious line) do not count.
  int matched_lines = 0;
  //! Extracted length within τ whose nearest truth curve is this one / the curve's length:
  //! ≈ 1 for one faithful line, ≈ 2 for a parallel duplicate, > 1 for a zig-zag.
  double length_ratio = 0.0;
};

struct EvaluationResult {
  double mean_edge_length = 0.0;  //!< ē used (model units)
  double tau = 0.0;               //!< τ used (ē)
  double truth_length = 0.0, extracted_length = 0.0;  //!< model units
  double recall = 0.0;     //!< fraction of truth length within τ of the extracted lines
  double precision = 0.0;  //!< fraction of extracted length within τ of the truth (NaN if none)
  double f1 = 0.0;         //!< 2PR / (P + R)
  //! Fraction of matched extracted length whose kind equals the nearest truth curve's kind
  //! (NaN when nothing matched).
  double kind_accuracy = 0.0;
  double mean_distance = 0.0;  //!< extracted → truth, length-weighted mean, in ē (NaN if none)
  double p50_distance = 0.0;   //!< extracted → truth, length-weighted median, in ē
  double p95_distance = 0.0;   //!< extracted → truth, length-weighted 95th percentile, in ē
  std::array<CauseRecall, 4> per_cause{};  //!< indexed by LineCause (sharp, gap, orthogonal, sign)
  //! Every truth curve, in the order of the truth file (which curve is missed or broken).
  std::vector<CurveEvaluation> per_curve;

  // Integrity over the curves of non-zero length (NaN when there is none).
  double integrity = 0.0;        //!< length-weighted mean of per_curve[].integrity
  double integrity_worst = 0.0;  //!< lowest per_curve[].integrity
  int integrity_worst_curve = -1;  //!< index of that curve (the first if tied); −1 when none
  std::size_t n_curves = 0;      //!< truth curves of non-zero length
  std::size_t n_lines = 0;       //!< extracted lines (all of them)
  double matched_lines_mean = 0.0;  //!< mean over those curves of per_curve[].matched_lines
  //! Distinct extracted lines matched to at least one curve (a line through a corner that runs
  //! along two curves counts once here, once for each curve in matched_lines_mean).
  std::size_t matched_lines = 0;
  //! Extracted lines matched to no curve: spurious lines and fragments too short to match.
  std::size_t unmatched_lines = 0;
  double lines_per_curve = 0.0;  //!< matched_lines / n_curves
  //! Extracted length within τ of the truth / truth length (= Σ length_ratio·length / Σ length).
  double length_ratio = 0.0;
};

//! \brief Compares \p lines with \p truth. Both are sampled every params.step·ē; each sample
//! is weighted by the length it stands for and its distance is taken to the nearest segment of
//! the other set (a uniform bucket grid of cell τ·ē makes 10⁵-point sets fast); for integrity
//! every truth sample also lists all the lines within τ of it. The result is the same for any
//! thread count.
//! \param mean_edge_length ē in model units (> 0). \throw InvalidInput on bad parameters.
EvaluationResult evaluate_lines(const std::vector<FeatureLine>& truth,
                                const std::vector<FeatureLine>& lines, double mean_edge_length,
                                const EvaluateParams& params = {});

//! The result as a JSON document (NaN written as null), keys as in EvaluationResult.
std::string evaluation_json(const EvaluationResult& result);

}  // namespace fl
