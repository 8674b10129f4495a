#pragma once
// What `extract` and `batch` share: the extract flags (generated from parameters.h) and one
// mesh file read, run and written as `extract` does.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "featurelines/dihedral.h"
#include "featurelines/mesh.h"
#include "featurelines/parameters.h"
#include "featurelines/pipeline.h"

namespace fl::app {

class Progress;

struct ExtractOptions {
  bool noisy = false;               // --noisy: the same as --mode noisy
  std::string mode_name = "auto";   // --mode auto|cad|noisy
  bool ascii = false;
  std::string colours = "kinds";
  bool segment = false;  // --segment: regions, primitives, fillets (segmentation.h)
  std::string method = "tensor";
  std::string png;  // --png (extract only): render the result to this file
  DihedralParams dihedral;
  ParameterOverrides overrides;  // every parameters() flag given, in parse order
  std::string mode() const { return noisy ? "noisy" : mode_name; }
};

// Adds --mode, --noisy, one flag per entry of parameters() (the primary ones among the main options,
// the others under "Method parameters"), --method, --dihedral-angle, --colors and --ascii.
void add_extract_options(CLI::App* cmd, const std::shared_ptr<ExtractOptions>& o);

// One input's run: everything the summary and the batch report need.
struct ExtractRun {
  TriMesh mesh;
  ExtractParams params;
  ModeChoice mode;  // what --mode chose and what ran
  ExtractResult result;
  RunInfo info;
};

// \p text with every byte that is not part of a well-formed UTF-8 sequence replaced by U+FFFD.
// Linux file names are bytes (a Latin-1 "caf\xe9.off" is a valid name) but JSON strings must be
// UTF-8: nlohmann::json throws type_error 316 on dump, which made extract on such a file an
// internal error after two of its three outputs were written.
std::string valid_utf8(std::string_view text);

// Reads \p input, runs the method with \p o, writes OUTDIR/STEM.{vertices.ply,lines.obj,
// lines.json} (and --png). Throws what the library throws (InvalidInput, IoError, Cancelled).
ExtractRun extract_file(const ExtractOptions& o, const std::string& input,
                        const std::filesystem::path& outdir, const std::string& stem,
                        Progress* progress);

}  // namespace fl::app
