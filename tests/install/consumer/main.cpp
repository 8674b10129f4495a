// Links the installed library: a generated cube must give its 12 sharp edges, and the
// parameter table must reject an out-of-range value. Prints "consumer ok 12" on success.
#include <cstdio>

#include "featurelines/errors.h"
#include "featurelines/generate.h"
#include "featurelines/mesh.h"
#include "featurelines/parameters.h"
#include "featurelines/pipeline.h"

int main() {
  const fl::GeneratedMesh g = fl::generate_cube(2.0, 8);
  const fl::TriMesh mesh = fl::build_mesh(g.positions, g.triangles);
  const fl::ExtractResult r = fl::extract(mesh, fl::make_params("cad", {{"min_length", 2.0}}));
  std::size_t c0 = 0;
  for (const fl::FeatureLine& l : r.tracing.lines) c0 += l.c0;
  bool rejected = false;
  try {
    fl::make_params("cad", {{"ring", 9}});
  } catch (const fl::InvalidInput&) {
    rejected = true;
  }
  if (r.tracing.lines.size() != 12 || c0 != 12 || !rejected) {
    std::printf("consumer FAILED: %zu lines, %zu C0, rejected %d\n", r.tracing.lines.size(), c0, rejected);
    return 1;
  }
  std::printf("consumer ok %zu\n", r.tracing.lines.size());
  return 0;
}
