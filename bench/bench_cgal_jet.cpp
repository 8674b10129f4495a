// Peer comparison (optional target; CGAL is GPL and is linked here only): CGAL's Monge jet
// fitting (Cazals & Pouget), degree-2 jet and degree-2 Monge form over each vertex and its
// 2-ring, as in CGAL's Jet_fitting_3 example, beside our whole extract() on the same mesh.
// The 2-rings are built once outside the timed loop (an advantage given to the peer). The peer
// runs serially (like the example) and in parallel over vertices with TBB (one fitter per
// vertex), so that the ratio ours/peer can be read at the same thread count.
#include <CGAL/Monge_via_jet_fitting.h>
#include <CGAL/Simple_cartesian.h>
#include <benchmark/benchmark.h>
#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <vector>

#include "bench_meshes.h"
#include "featurelines/pipeline.h"

namespace fl::bench {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Fitting = CGAL::Monge_via_jet_fitting<Kernel>;

const BenchMesh& mesh_of(const benchmark::State& state) {
  const bool noisy = state.range(2) != 0;
  return state.range(1) == 0 ? torus_mesh(std::size_t(state.range(0)), noisy)
                             : part_mesh(std::size_t(state.range(0)), noisy);
}

// Principal curvatures of vertex v from its 2-ring; returns k1 + k2 so nothing is optimised out.
double fit_vertex(const TriMesh& mesh, const RingAdjacency& ring, std::size_t v,
                  std::vector<Point>& pts) {
  pts.clear();
  auto add = [&](std::size_t i) { pts.emplace_back(mesh.positions[3 * i], mesh.positions[3 * i + 1], mesh.positions[3 * i + 2]); };
  add(v);
  for (std::uint32_t n : ring.of(v)) add(n);
  if (pts.size() < 6) return 0.0;  // a degree-2 jet needs 6 points
  Fitting fitting;
  const Fitting::Monge_form form = fitting(pts.begin(), pts.end(), 2, 2);
  return form.principal_curvatures(0) + form.principal_curvatures(1);
}

void BM_cgal_jet_2ring(benchmark::State& state) {
  const BenchMesh& m = mesh_of(state);
  const std::size_t threads = std::size_t(state.range(3));
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
  const RingAdjacency ring = ring_adjacency(m.mesh, 2);
  const std::size_t nv = m.mesh.n_vertices();
  std::vector<double> out(nv);
  for (auto _ : state) {
    if (threads == 1) {
      std::vector<Point> pts;
      for (std::size_t v = 0; v < nv; ++v) out[v] = fit_vertex(m.mesh, ring, v, pts);
    } else {
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nv, 1024), [&](const auto& r) {
        std::vector<Point> pts;
        for (std::size_t v = r.begin(); v != r.end(); ++v) out[v] = fit_vertex(m.mesh, ring, v, pts);
      });
    }
    benchmark::DoNotOptimize(out.data());
  }
  state.counters["faces"] = double(m.mesh.n_faces());
}

void BM_ours_extract(benchmark::State& state) {
  const BenchMesh& m = mesh_of(state);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(state.range(3)));
  const ExtractParams p = state.range(2) != 0 ? ExtractParams::noisy() : ExtractParams{};
  for (auto _ : state) benchmark::DoNotOptimize(extract(m.mesh, p));
  state.counters["faces"] = double(m.mesh.n_faces());
}

// size, part (0 torus / 1 part), noisy, threads. Ours and the peer on the same rows.
void args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"size", "part", "noisy", "threads"})->Unit(benchmark::kMillisecond);
  for (int threads : {1, 2}) {
    b->Args({10000, 0, 1, threads});
    b->Args({100000, 0, 1, threads});
    b->Args({13000, 1, 0, threads});
    b->Args({13000, 1, 1, threads});
    b->Args({120000, 1, 0, threads});
    b->Args({120000, 1, 1, threads});
  }
}
BENCHMARK(BM_cgal_jet_2ring)->Apply(args);
BENCHMARK(BM_ours_extract)->Apply(args);

}  // namespace
}  // namespace fl::bench

BENCHMARK_MAIN();
