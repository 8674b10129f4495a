// `--mode auto`: the path and scale from the noise estimate (auto_mode.h; docs/method.md,
// "Mode auto").
#include "featurelines/auto_mode.h"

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
