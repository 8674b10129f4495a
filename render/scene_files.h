#pragma once
//! \file scene_files.h
//! \brief Loads what `render` and `view` show from the tool's output files: STEM.vertices.ply
//! (or any mesh io.h reads) and optionally STEM.lines.json. Owns the arrays.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "featurelines/lines.h"
#include "render.h"

namespace fl::render {

struct SceneFiles {
  std::string name;                      //!< the mesh file name, for titles and messages
  std::vector<double> positions;         //!< 3·#V
  std::vector<std::uint32_t> triangles;  //!< 3·#F
  // Per-vertex properties of a vertices.ply; empty when the file does not have them.
  std::vector<double> k1, k2;
  std::vector<std::uint8_t> feature, saliency;
  std::vector<std::int8_t> convexity;
  std::vector<FeatureLine> lines;
  //! 3·#F RGB per face from a regions file (region_colour(): a hue per region, fillets in
  //! oranges, chamfers in violets); empty without one.
  std::vector<std::uint8_t> face_rgb;
};

//! \brief Reads the mesh (with its vertex properties), the lines file and the regions file
//! (STEM.regions.json of `extract --segment`) if given.
//! \throw InvalidInput / IoError from the readers, prefixed with nothing more: their messages
//! already name the file; InvalidInput when the regions file is for another face count.
SceneFiles load_scene_files(const std::filesystem::path& mesh,
                            const std::optional<std::filesystem::path>& lines,
                            const std::optional<std::filesystem::path>& regions = std::nullopt);

//! Non-owning views of everything in \p files, as render_png and write_viewer_html take them.
inline RenderScene scene_of(const SceneFiles& files) {
  RenderScene scene;
  scene.positions = files.positions;
  scene.triangles = files.triangles;
  scene.k1 = files.k1;
  scene.k2 = files.k2;
  scene.feature = files.feature;
  scene.convexity = files.convexity;
  scene.saliency = files.saliency;
  scene.lines = files.lines;
  scene.face_rgb = files.face_rgb;
  return scene;
}

}  // namespace fl::render
