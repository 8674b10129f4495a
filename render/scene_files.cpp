// Reading is delegated to io.h / lines.h; this file only picks the named vertex properties
// (docs/formats.md) out of the generic PLY property list and narrows their types.
#include "scene_files.h"

#include <algorithm>
#include <cmath>

#include "featurelines/errors.h"
#include "featurelines/io.h"
#include "featurelines/segmentation.h"

namespace fl::render {

SceneFiles load_scene_files(const std::filesystem::path& mesh,
                            const std::optional<std::filesystem::path>& lines,
                            const std::optional<std::filesystem::path>& regions) {
  MeshData data = read_mesh(mesh, {.keep_vertex_properties = true});
  SceneFiles s;
  s.name = mesh.filename().string();
  s.positions = std::move(data.positions);
  s.triangles = std::move(data.triangles);
  const std::size_t n = s.positions.size() / 3;
  for (VertexProperty& p : data.vertex_properties) {
    if (p.values.size() != n) continue;
    if (p.name == "k1") {
      s.k1 = std::move(p.values);
    } else if (p.name == "k2") {
      s.k2 = std::move(p.values);
    } else if (p.name == "feature" || p.name == "saliency") {
      std::vector<std::uint8_t>& out = p.name == "feature" ? s.feature : s.saliency;
      out.resize(n);
      for (std::size_t i = 0; i < n; ++i)
        out[i] = static_cast<std::uint8_t>(std::clamp(p.values[i], 0.0, 255.0));
    } else if (p.name == "convexity") {
      s.convexity.resize(n);
      for (std::size_t i = 0; i < n; ++i)
        s.convexity[i] = static_cast<std::int8_t>(p.values[i] > 0 ? 1 : p.values[i] < 0 ? -1 : 0);
    }
  }
  if (lines) s.lines = read_lines_json(*lines);
  if (regions) {
    const RegionsFile r = read_regions_json(*regions);
    const std::size_t nf = s.triangles.size() / 3;
    if (r.face_region.size() != nf)
      throw InvalidInput(regions->string() + ": " + std::to_string(r.face_region.size()) +
                         " face regions for the " + std::to_string(nf) + " faces of " + s.name);
    s.face_rgb.resize(3 * nf);
    for (std::size_t f = 0; f < nf; ++f) {
      const auto c = region_colour(r.regions[r.face_region[f]]);
      for (int k = 0; k < 3; ++k) s.face_rgb[3 * f + k] = c[k];
    }
  }
  return s;
}

}  // namespace fl::render
