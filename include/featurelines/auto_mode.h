#pragma once
//! \file auto_mode.h
//! \brief `--mode auto` (the default): the data chooses the path (CAD or noisy) and the smoothing
//! scale, from estimate_noise() (noise_estimate.h). The rule and its measured curve are in
//! docs/method.md, "Mode auto".
#include <string>
#include <string_view>

#include "featurelines/noise_estimate.h"
#include "featurelines/pipeline.h"

namespace fl {

struct AutoModeParams {
  //! A mesh with at least this share of exactly fitted vertices or of exactly coplanar edges
  //! (NoiseEstimate::exact_fraction / coplanar_fraction) is a clean tessellation and takes the
  //! CAD path: a clean CAD mesh is never smoothed, however its features inflate the noise
  //! estimate (a hex nut whose every vertex is on a crease measures 0.25). Clean CAD meshes
  //! measure 0.2–0.96 (the ABC models, fandisk, the generated parts), noisy ones 0.00–0.04.
  double clean_signature = 0.1;
  //! Below this noise level (generator convention, ē) a mesh takes the CAD path even without
  //! the signature: a freeform CAD surface tessellated without planar pairs measures < 0.01
  //! (ABC 00000691 0.008; octa-flower 0.008 and sharp sphere 0.009 once the cubic fits read the
  //! quadrics' residual as their shape, noise_estimate.h — 0.035 and 0.025 by quadrics alone).
  //! A smoothed or remeshed scan at 0.02–0.06 (hammer, sword, rocker arm) needs the noisy path:
  //! its 1-ring curvatures are noise.
  double cad_below = 0.015;
};

//! What `--mode` resolved to: recorded in lines.json ("mode") and in the summary line.
struct ModeChoice {
  std::string requested = "cad";  //!< "auto", "cad" or "noisy"
  std::string path = "cad";       //!< "cad" or "noisy": the path that ran
  bool estimated = false;         //!< noise was measured (auto mode)
  NoiseEstimate noise;            //!< when estimated
  int smoothing_iterations = 0;   //!< Eq. (5) iterations that ran (0 on the CAD path)
  int ring = 1;                   //!< neighbourhood ring of smoothing (curvature and detection)
};

//! The lines.json record of \p choice.
RunInfo::Mode run_info_mode(const ModeChoice& choice);

//! \brief The path and scale for a mesh with noise \p noise: "cad" (ExtractParams{}) or "noisy"
//! (ExtractParams::noisy() with the smoothing scale of the measured level).
ModeChoice choose_mode(const NoiseEstimate& noise, const AutoModeParams& params = {});

//! The parameters of \p choice's path and scale (before any explicit override).
ExtractParams mode_choice_params(const ModeChoice& choice);

//! Which of the parameters apply_noise_rules() sets were given explicitly (those are kept).
struct NoiseRuleOverrides {
  bool confirm_fraction = false;  //!< crease_confirm_fraction
  bool side_ratio = false;        //!< min_side_ratio
  bool crease_min_piece = false;  //!< gap_crease_min_piece
  bool flank_filter = false;      //!< inflection_flank_filter
};

//! \brief The noisy path's rules on the measured noise level (auto mode, after the overrides),
//! linear in the level from strong_noise_from to strong_noise_to and constant above:
//! crease_confirm_fraction rises from its value to strong_noise_confirm_fraction (never
//! lowered), tracing.min_side_ratio falls from its value to strong_noise_side_ratio (never
//! raised), detection.gap_crease_min_piece rises to strong_noise_crease_min_piece (never
//! lowered, rounded). And detection.inflection_flank_filter is off from flank_filter_max_noise
//! up. Nothing on the CAD path, nor for a parameter in \p given.
void apply_noise_rules(const ModeChoice& choice, ExtractParams& params, const NoiseRuleOverrides& given = {});

//! Fills smoothing_iterations and ring of \p choice from the parameters that will run (after
//! the overrides), so that what is recorded is what ran; the path stays the one chosen.
void record_run_scale(ModeChoice& choice, const ExtractParams& params);

}  // namespace fl
