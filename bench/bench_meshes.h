#pragma once
// Meshes shared by the Google Benchmark targets, generated once per process and cached:
// tori of about 10^4..10^6 vertices (nu = 2·nv) and the speed-run parts (bench_common.h).
#include <algorithm>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>

#include "bench_common.h"
#include "featurelines/mesh.h"

namespace fl::bench {

struct BenchMesh {
  GeneratedMesh generated;
  TriMesh mesh;
};

//! The mesh made by \p make for this (size, noisy) key, generated on first use. Each caller
//! (\p Tag) has its own cache.
template <class Tag, class Make>
const BenchMesh& cached_mesh(std::size_t size, bool noisy, Make&& make) {
  static std::map<std::pair<std::size_t, bool>, std::unique_ptr<BenchMesh>> cache;
  static std::mutex m;
  std::lock_guard lock(m);
  auto& slot = cache[{size, noisy}];
  if (!slot) {
    GeneratedMesh g = make();
    TriMesh mesh = build_mesh(g.positions, g.triangles);
    slot = std::make_unique<BenchMesh>(BenchMesh{std::move(g), std::move(mesh)});
  }
  return *slot;
}

//! Torus of about \p vertices vertices, clean or noisy (add_noise F = 0.1, seed 1).
inline const BenchMesh& torus_mesh(std::size_t vertices, bool noisy) {
  struct Torus {};
  return cached_mesh<Torus>(vertices, noisy, [&] {
    TorusParams p;
    p.nv = std::max(3, int(std::lround(std::sqrt(double(vertices) / 2.0))));
    p.nu = 2 * p.nv;
    GeneratedMesh g = generate_torus(p);
    if (noisy) add_noise(g, kTable2Noise, 1);
    return g;
  });
}

//! The speed-run part of about \p faces faces (speed_mesh()).
inline const BenchMesh& part_mesh(std::size_t faces, bool noisy) {
  struct Part {};
  return cached_mesh<Part>(faces, noisy, [&] { return speed_mesh(faces, noisy); });
}

}  // namespace fl::bench
