#pragma once
//! \file render.h
//! \brief Offscreen PNG pictures of a mesh and its feature lines (OSMesa + libpng; no display,
//! no GPU). Optional target `featurelines_render`; the core library never depends on it.
//!
//! The mesh is flat shaded (per-face normals from screen-space derivatives, a headlight plus
//! ambient) in light grey or in a diverging curvature colour map; lines are drawn on top as
//! camera-facing quads a few pixels wide; characteristic points as dots. See docs/rendering.md.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "featurelines/lines.h"

namespace fl::render {

//! What to draw: non-owning views of in-memory arrays (so `extract --png` needs no file round
//! trip). Only positions and triangles are required; an empty optional span means "absent".
struct RenderScene {
  std::span<const double> positions;         //!< 3·#V
  std::span<const std::uint32_t> triangles;  //!< 3·#F, indices < #V
  std::span<const double> k1;                //!< #V or empty: |k1| ≥ |k2|, + = convex
  std::span<const double> k2;                //!< #V or empty
  std::span<const std::uint8_t> feature;     //!< #V or empty: bits 1 C0, 2 C1, 4 C2, 8 C3
  std::span<const std::int8_t> convexity;    //!< #V or empty: +1 convex, −1 concave, 0 flat
  std::span<const std::uint8_t> saliency;    //!< #V or empty: 0 surface, 1 crease, 2 corner (viewer)
  std::span<const FeatureLine> lines;        //!< polylines on the surface
  //! 3·#F or empty: an RGB colour per face (segmentation regions, region_colour()); replaces
  //! the grey surface. Not together with a curvature field.
  std::span<const std::uint8_t> face_rgb;
};

//! Curvature colour map on the surface.
enum class Field : std::uint8_t { none, k1, mean, gaussian };  //!< mean = (k1+k2)/2, gaussian = k1·k2

//! How lines are coloured: by kind (red convex, blue concave, green inflection; the paper's
//! Fig. 1), by continuity (red C0, yellow C1; the paper's Fig. 2), or one colour per line
//! (`lines`: shows at a glance where a feature is broken into several lines).
enum class LineColors : std::uint8_t { kind, continuity, per_line };

//! Named camera directions; `iso` is a three-quarter view from the front-right, above.
enum class View : std::uint8_t { iso, front, back, left, right, top, bottom };

struct RenderOptions {
  int width = 1024;   //!< pixels, 16..8192
  int height = 768;   //!< pixels, 16..8192
  View view = View::iso;
  //! Degrees; when set they override \ref view. Azimuth turns about the up axis from the front
  //! (0) towards the right (+90); elevation lifts the eye towards the up axis (+90 = top).
  std::optional<double> azimuth, elevation;
  char up = 'z';  //!< up axis of the model: 'x', 'y' or 'z' (front is −y for z-up, +z for y-up)
  LineColors colors = LineColors::kind;
  bool draw_lines = true;
  bool points = false;     //!< dots at vertices with feature != 0, red convex / blue concave
  Field field = Field::none;
  //! Symmetric colour range ±field_range; 0 = automatic: the 98th percentile of |value|.
  double field_range = 0.0;
  bool legend = true;      //!< colour bar with numbers when a field is shown
  bool sheet = false;      //!< 2×2 sheet: iso, front, right, top, each framed
  double line_width = 0.0;  //!< pixels; 0 = automatic, ≈ min(width, height) / 192, at least 2
  int supersample = 2;      //!< render at s× the size and box-filter down (anti-aliasing), 1..4
};

//! An 8-bit RGB picture, rows top to bottom.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  //!< 3·width·height
  std::array<std::uint8_t, 3> at(int x, int y) const {
    const std::size_t i = 3 * (static_cast<std::size_t>(y) * width + x);
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};

//! The palette, exposed so that tests and docs use the same numbers as the renderer.
namespace palette {
inline constexpr std::array<std::uint8_t, 3> background{255, 255, 255};
inline constexpr std::array<std::uint8_t, 3> convex{220, 20, 30};      //!< red
inline constexpr std::array<std::uint8_t, 3> concave{20, 80, 230};     //!< blue
inline constexpr std::array<std::uint8_t, 3> inflection{0, 170, 60};   //!< green
inline constexpr std::array<std::uint8_t, 3> c0{220, 20, 30};          //!< red
inline constexpr std::array<std::uint8_t, 3> c1{245, 200, 0};          //!< yellow
inline constexpr std::array<std::uint8_t, 3> frame{90, 90, 90};        //!< sheet frames
inline constexpr double surface_grey = 0.82;  //!< albedo of the untextured surface
}  // namespace palette

//! \brief Renders the scene offscreen.
//! \throw InvalidInput for an empty mesh, an index out of range, a field whose k1/k2 are
//! absent, sizes out of range; IoError when no OSMesa context can be created.
Image render_image(const RenderScene& scene, const RenderOptions& options = {});

//! \brief Writes an RGB PNG (to a temporary name renamed on success). \throw IoError.
void write_png(const Image& image, const std::filesystem::path& path);

//! \brief render_image() then write_png(): the entry point of `render` and `extract --png`.
void render_png(const RenderScene& scene, const RenderOptions& options,
                const std::filesystem::path& path);

//! \brief How far `render` and `view` draw lines and dots nearer the eye than the surface they
//! lie on, in model units: three times the surface's roughness — the median distance of a
//! vertex from the mean of its neighbours, along its normal — kept between 0.1 and 1 mean edge
//! length ē (each tool also caps it at 2 % of the model's size). On a noisy scan the bumps rise
//! over a line lying on the surface wherever it is seen obliquely, and a whole line was drawn
//! as dashes (fandisk_noisy0.3: 1 ē). A clean CAD mesh is flat between its edges (roughness 0):
//! 0.1 ē, so that a line at the bottom of a narrow slot a few ē deep stays behind the slot's
//! wall. 0 for an empty mesh. (surface_lift.cpp: no GL, shared by both tools.)
double surface_lift(const RenderScene& scene);

//! Parsers shared by the CLI (throw InvalidInput naming the accepted values).
View view_from_string(const std::string& s);
Field field_from_string(const std::string& s);
LineColors line_colors_from_string(const std::string& s);

}  // namespace fl::render
