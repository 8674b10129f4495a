// `--mode auto`: the path and scale from the noise estimate (auto_mode.h; docs/method.md,
// "Mode auto").
#include "featurelines/auto_mode.h"

#include <algorithm>
#include <cmath>

namespace fl {

ModeChoice choose_mode(const NoiseEstimate& noise, const AutoModeParams& params) {
  ModeChoice c;
  c.requested = "auto";
  c.estimated = true;
  c.noise = noise;
  const bool clean_tessellation = noise.exact_fraction >= params.clean_signature ||
                                  noise.coplanar_fraction >= params.clean_signature;
  c.path = clean_tessellation || noise.level < params.cad_below ? "cad" : "noisy";
  record_run_scale(c, mode_choice_params(c));
  return c;
}

ExtractParams mode_choice_params(const ModeChoice& choice) {
  // The scale of the line stages stays the paper's (10 iterations over 2 rings) at every noise
  // level: measured against 3–20 iterations and rings 2–3 from noise 0.05 to 0.5 ē it gave the
  // best recall, precision and integrity at each level (docs/method.md, "Mode auto").
  return choice.path == "noisy" ? ExtractParams::noisy() : ExtractParams{};
}

void apply_noise_rules(const ModeChoice& choice, ExtractParams& params, const NoiseRuleOverrides& given) {
  if (choice.path != "noisy" || !params.smooth) return;
  const double from = params.strong_noise_from, to = params.strong_noise_to;
  const double level = choice.noise.level;
  const double t = to > from ? std::clamp((level - from) / (to - from), 0.0, 1.0) : (level >= to ? 1.0 : 0.0);
  const double strong = params.strong_noise_confirm_fraction;
  if (!given.confirm_fraction && strong > params.crease_confirm_fraction && params.crease_confirm_fraction > 0.0)
    params.crease_confirm_fraction += t * (strong - params.crease_confirm_fraction);
  double& side = params.tracing.min_side_ratio;
  const double side_strong = params.strong_noise_side_ratio;
  if (!given.side_ratio && side_strong > 0.0 && side > side_strong) side += t * (side_strong - side);
  int& piece = params.detection.gap_crease_min_piece;
  const int piece_strong = params.strong_noise_crease_min_piece;
  if (!given.crease_min_piece && piece > 1 && piece_strong > piece)
    piece += static_cast<int>(std::lround(t * (piece_strong - piece)));
  if (!given.flank_filter && params.flank_filter_max_noise > 0.0 && level >= params.flank_filter_max_noise)
    params.detection.inflection_flank_filter = false;
}

void record_run_scale(ModeChoice& choice, const ExtractParams& params) {
  const bool smoothed = params.smooth && params.smoothing.iterations > 0;
  choice.smoothing_iterations = smoothed ? params.smoothing.iterations : 0;
  choice.ring = smoothed ? params.smoothing.ring : params.curvature.ring;
}

RunInfo::Mode run_info_mode(const ModeChoice& c) {
  RunInfo::Mode m;
  m.requested = c.requested;
  m.path = c.path;
  m.estimated = c.estimated;
  m.noise_estimate = c.noise.level;
  m.noise_sigma = c.noise.sigma;
  m.exact_fraction = c.noise.exact_fraction;
  m.coplanar_fraction = c.noise.coplanar_fraction;
  m.cubic_ratio = c.noise.cubic_ratio;
  m.smoothing_iterations = c.smoothing_iterations;
  m.ring = c.ring;
  return m;
}

}  // namespace fl
