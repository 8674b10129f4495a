// surface_lift() of render.h: the lines' lift off the surface, for the PNG renderer and the
// HTML viewer alike (no GL here, so that `view` has it without OSMesa).
#include <Eigen/Core>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <vector>

#include "render.h"

namespace fl::render {

double surface_lift(const RenderScene& scene) {
  const std::size_t nv = scene.positions.size() / 3, nf = scene.triangles.size() / 3;
  if (nv == 0 || nf == 0) return 0.0;
  auto at = [&](std::uint32_t v) { return Eigen::Vector3d(&scene.positions[3 * std::size_t(v)]); };
  std::vector<Eigen::Vector3d> normal(nv, Eigen::Vector3d::Zero()), neighbours(nv, Eigen::Vector3d::Zero());
  std::vector<std::uint32_t> count(nv, 0);
  double edge_sum = 0.0;
  for (std::size_t f = 0; f < nf; ++f) {
    const std::uint32_t t[3] = {scene.triangles[3 * f], scene.triangles[3 * f + 1], scene.triangles[3 * f + 2]};
    const Eigen::Vector3d n = (at(t[1]) - at(t[0])).cross(at(t[2]) - at(t[0]));  // area-weighted
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t u = t[k], w = t[(k + 1) % 3];
      edge_sum += (at(u) - at(w)).norm();
      normal[u] += n;
      neighbours[u] += at(w), ++count[u];
      neighbours[w] += at(u), ++count[w];
    }
  }
  const double ebar = edge_sum / double(3 * nf);
  std::vector<double> rough;
  rough.reserve(nv);
  for (std::uint32_t v = 0; v < nv; ++v) {
    const double len = normal[v].norm();
    if (count[v] == 0 || !(len > 0.0)) continue;
    rough.push_back(std::abs((at(v) - neighbours[v] / count[v]).dot(normal[v]) / len));
  }
  if (rough.empty() || !std::isfinite(ebar)) return 0.0;
  std::nth_element(rough.begin(), rough.begin() + long(rough.size() / 2), rough.end());
  const double lift = std::clamp(3.0 * rough[rough.size() / 2], 0.1 * ebar, ebar);
  return std::isfinite(lift) ? lift : 0.0;
}

}  // namespace fl::render
