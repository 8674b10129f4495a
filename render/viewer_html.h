#pragma once
//! \file viewer_html.h
//! \brief One self-contained HTML file (works offline from file://) showing a mesh, its lines
//! and characteristic points with three.js: orbit/zoom/pan, toggles per line kind, curvature
//! colour maps, click-to-inspect. three.js is embedded from an npm install (viewer/setup.sh);
//! mesh data are embedded as base64 binary arrays. See docs/rendering.md.
#include <filesystem>
#include <optional>
#include <string>

#include "render.h"

namespace fl::viewer {

struct ViewerOptions {
  std::filesystem::path three_dir;  //!< the `three` npm package folder (see find_three())
  std::string title = "featurelines";
  char up = 'z';  //!< up axis of the model, as in render::RenderOptions
};

//! \brief Locates the `three` npm package: \p explicit_dir if given, else $FEATURELINES_THREE_DIR,
//! else <exe_dir>/viewer/node_modules/three, <exe_dir>/../share/featurelines/three, and the
//! source tree's viewer/node_modules/three fixed at configure time.
//! \throw IoError (one line, naming where it looked and how to install) if none holds three.js.
std::filesystem::path find_three(const std::optional<std::filesystem::path>& explicit_dir,
                                 const std::filesystem::path& exe_dir);

//! \brief The HTML text. \throw InvalidInput for inconsistent arrays, IoError if three.js files
//! cannot be read.
std::string viewer_html(const render::RenderScene& scene, const ViewerOptions& options);

//! viewer_html() written atomically to \p path. \throw IoError.
void write_viewer_html(const render::RenderScene& scene, const ViewerOptions& options,
                       const std::filesystem::path& path);

}  // namespace fl::viewer
