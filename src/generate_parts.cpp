// CAD-like parts with exact feature curves (docs/generator.md).
#include <cmath>
#include <string>

#include "featurelines/errors.h"
#include "featurelines/generate.h"
#include "generate_detail.h"

namespace fl {

namespace detail {

GeneratedMesh generate_cube_part(const PartParams& params) {
  const double size = 2.0;
  const int n = std::max(1, static_cast<int>(std::lround(size * params.resolution)));
  GeneratedMesh m = generate_cube(size, n);
  return m;
}

}  // namespace detail

std::vector<std::string> part_names() { return {"cube", "rounded-box", "inflection", "revolved", "sample"}; }

GeneratedMesh generate_part(const std::string& name, const PartParams& params) {
  if (!(params.resolution >= 2.0 && params.resolution <= 200.0))
    throw InvalidInput("generate: resolution must be in 2..200");
  if (name == "cube") return detail::generate_cube_part(params);
  throw InvalidInput("generate: unknown shape '" + name + "'");
}

}  // namespace fl
