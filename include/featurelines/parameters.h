#pragma once
//! \file parameters.h
//! \brief The one description of the method's parameters: name, type, range, meaning, and how
//! each reads and writes ExtractParams. The CLI flags of `extract` and `batch`, the validation
//! of extract(), the `parameters` object of lines.json and the keywords of the Python module's
//! extract() are all generated from parameters(); adding a parameter is one entry in
//! src/parameters.cpp (and its field in the stage's params struct).
//!
//! Defaults are not stored here: they are the fields' initialisers in the stage structs (and
//! ExtractParams::noisy() for the noisy path), read back through ParameterInfo::get, so the
//! struct and the description cannot disagree.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "featurelines/auto_mode.h"
#include "featurelines/pipeline.h"

namespace fl {

enum class ParameterType : std::uint8_t { boolean, integer, real };

struct ParameterInfo {
  //! snake_case: the key in lines.json's "parameters" and the Python keyword.
  std::string_view name;
  //! The CLI flag without "--". Empty: the name with '-' for '_' (e.g. --max-link-c1).
  std::string_view flag;
  ParameterType type;
  //! Valid range of the value; booleans are 0 or 1.
  double min, max;
  bool min_open, max_open;  //!< the bound itself is excluded
  //! One line, for --help and the docs: what it does and which way to turn it.
  std::string_view meaning;
  //! Listed among extract's main options; the others go under "Method parameters".
  bool primary;
  //! Recorded in lines.json. False only for a shorthand that sets several recorded fields
  //! (`ring`).
  bool dumped;
  //! When not empty: unless this parameter is set explicitly, it takes the value of the named
  //! one whenever that one is set (and its own value is non-zero, i.e. not switched off). The
  //! sharp-edge link angle follows the crease angle this way.
  std::string_view follows;
  double (*get)(const ExtractParams&);
  void (*set)(ExtractParams&, double);

  std::string flag_name() const;  //!< "--crease-angle"
};

//! Every parameter in precedence order: a shorthand (ring) comes before the fields it sets, so
//! that a field given explicitly wins over it whatever the order on the command line.
std::span<const ParameterInfo> parameters();

//! True for the parameters of the segmentation stage (`--segment`: the fields of
//! ExtractParams::segmentation). lines.json's "parameters" and Python's Result.params list them
//! only for a run that segmented.
bool is_segmentation_parameter(const ParameterInfo& p);

//! The entry of \p name. \throw InvalidInput "unknown parameter 'x'" (with the nearest names).
const ParameterInfo& parameter(std::string_view name);

//! Empty when \p value is valid for \p p; otherwise one line such as
//! "crease_angle_deg must be in (0, 180), got 200".
std::string check_value(const ParameterInfo& p, double value);

//! Text form of a value: "true"/"false", an integer, or the shortest round-trip real.
std::string format_value(const ParameterInfo& p, double value);
//! Parses a CLI value: true/false/on/off/yes/no/1/0 for booleans, a number otherwise.
//! \throw InvalidInput naming the flag.
double parse_value(const ParameterInfo& p, std::string_view text);

//! A named starting point for the parameters: "auto" (the default: the data chooses, see
//! resolve_params()), "cad" (ExtractParams{}) or "noisy" (ExtractParams::noisy(), `--noisy`).
//! One entry per mode in src/parameters.cpp. Without a mesh, "auto" stands for the CAD
//! parameters (what a clean mesh gets), e.g. to validate overrides before reading any file.
struct ModeInfo {
  std::string_view name;
  std::string_view meaning;
  ExtractParams (*make)();
};
std::span<const ModeInfo> modes();
//! \throw InvalidInput for an unknown mode (naming the known ones).
ExtractParams mode_params(std::string_view mode);

//! Parameters given by name, in the order given (CLI flags, Python keywords).
using ParameterOverrides = std::vector<std::pair<std::string, double>>;

//! \brief The parameters of a run: mode_params(mode), then \p overrides in parameters() order
//! (the later of two values of one name wins), then the `follows` rule, then
//! validate_params(). \throw InvalidInput for an unknown mode or name or a value out of range.
ExtractParams make_params(std::string_view mode, const ParameterOverrides& overrides);

//! \brief The parameters of a run on \p mesh: for mode "auto", estimate_noise() and
//! choose_mode() pick the path and scale; "cad" and "noisy" force one. Then \p overrides as in
//! make_params() (a parameter given explicitly wins over auto's choice). \p choice, when given,
//! receives what was chosen and what will run. \throw InvalidInput as make_params().
ExtractParams resolve_params(std::string_view mode, const TriMesh& mesh,
                             const ParameterOverrides& overrides, ModeChoice* choice = nullptr);

//! \brief Checks every parameter against its range, and the few relations between them
//! (flat_floor_min ≤ flat_floor_max). extract() calls it first. \throw InvalidInput.
void validate_params(const ExtractParams& params);

}  // namespace fl
