#pragma once
//! \file evaluate.h
//! \brief Accuracy of extracted feature lines against exact truth curves (`featurelines
//! evaluate`). All distances are in mean edge lengths ē of the clean mesh.
#include <array>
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
  double p95_distance = 0.0;   //!< extracted → truth, length-weighted 95th percentile, in ē
  std::array<CauseRecall, 4> per_cause{};  //!< indexed by LineCause (sharp, gap, orthogonal, sign)
  //! Recall of each truth curve, in the order of the truth file (which curve is missed).
  std::vector<CauseRecall> per_curve;
};

//! \brief Compares \p lines with \p truth. Both are sampled every params.step·ē; each sample
//! is weighted by the length it stands for and its distance is taken to the nearest segment of
//! the other set (a uniform bucket grid of cell τ·ē makes 10⁵-point sets fast).
//! \param mean_edge_length ē in model units (> 0). \throw InvalidInput on bad parameters.
EvaluationResult evaluate_lines(const std::vector<FeatureLine>& truth,
                                const std::vector<FeatureLine>& lines, double mean_edge_length,
                                const EvaluateParams& params = {});

//! The result as a JSON document (NaN written as null), keys as in EvaluationResult.
std::string evaluation_json(const EvaluationResult& result);

}  // namespace fl
