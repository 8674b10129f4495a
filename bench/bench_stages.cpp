// Per-stage Google Benchmark timings of the method on generated tori (10^4..10^6 vertices) and
// parts (13K, 120K faces). Each stage is timed on its own, with its inputs computed once
// outside the timed loop; BM_extract times the whole extract() beside them.
// Run e.g.: featurelines_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cmath>

#include "bench_meshes.h"
#include "featurelines/curvature.h"
#include "featurelines/detection.h"
#include "featurelines/normal_tensor.h"
#include "featurelines/pipeline.h"
#include "featurelines/saliency.h"
#include "featurelines/tensor_smoothing.h"
#include "featurelines/tracing.h"

namespace fl::bench {
namespace {

// Everything a stage needs, computed once per (mesh, path).
struct StageInputs {
  FaceGeometry faces;
  NormalTensorResult tensors;  // after smoothing on the noisy path
  TensorFrames frames;
  std::vector<Saliency> saliency;
  RingAdjacency curvature_ring, detection_ring;
  Curvatures curvature;
  DetectionResult detection;
};

const StageInputs& inputs(const BenchMesh& m, const ExtractParams& p, bool noisy) {
  static std::map<std::pair<const BenchMesh*, bool>, std::unique_ptr<StageInputs>> cache;
  auto& slot = cache[{&m, noisy}];
  if (!slot) {
    slot = std::make_unique<StageInputs>();
    StageInputs& s = *slot;
    s.faces = face_geometry(m.mesh);
    s.tensors = normal_tensors(m.mesh, s.faces.normals);
    if (p.smooth)
      smooth_tensors(m.mesh, ring_adjacency(m.mesh, p.smoothing.ring), s.tensors.tensors,
                     s.tensors.orientation, p.smoothing);
    s.frames = decompose_tensors(s.tensors.tensors, s.tensors.orientation);
    s.saliency = classify_saliency(s.frames, p.saliency);
    s.curvature_ring = ring_adjacency(m.mesh, p.curvature.ring);
    s.detection_ring = ring_adjacency(m.mesh, p.detection.ring);
    s.curvature = principal_curvatures(m.mesh, s.curvature_ring, s.frames, s.saliency, p.curvature);
    s.detection = detect_feature_points(m.mesh, s.detection_ring, s.frames, s.saliency, s.curvature,
                                        p.detection);
  }
  return *slot;
}

// state.range(0): mesh size; range(1): 0 torus / 1 part; range(2): 0 CAD path / 1 --noisy.
const BenchMesh& mesh_of(const benchmark::State& state) {
  const bool noisy = state.range(2) != 0;
  return state.range(1) == 0 ? torus_mesh(std::size_t(state.range(0)), noisy)
                             : part_mesh(std::size_t(state.range(0)), noisy);
}
ExtractParams params_of(const benchmark::State& state) {
  return state.range(2) != 0 ? ExtractParams::noisy() : ExtractParams{};
}
void finish(benchmark::State& state, const BenchMesh& m) {
  state.counters["faces"] = double(m.mesh.n_faces());
  state.counters["ns_per_face"] = benchmark::Counter(
      double(m.mesh.n_faces()) * 1e-9, benchmark::Counter::kIsIterationInvariantRate |
                                           benchmark::Counter::kInvert);
}

void BM_build_mesh(benchmark::State& state) {
  const BenchMesh& m = mesh_of(state);
  for (auto _ : state) benchmark::DoNotOptimize(build_mesh(m.generated.positions, m.generated.triangles));
  finish(state, m);
}
void BM_face_geometry(benchmark::State& state) {
  const BenchMesh& m = mesh_of(state);
  for (auto _ : state) benchmark::DoNotOptimize(face_geometry(m.mesh));
  finish(state, m);
}
void BM_normal_tensor(benchmark::State& state) {
  const BenchMesh& m = mesh_of(state);
  const StageInputs& in = inputs(m, params_of(state), state.range(2) != 0);
  for (auto _ : state) benchmark::DoNotOptimize(normal_tensors(m.mesh, in.faces.normals));
  finish(state, m);
}
void BM_smoothing(benchmark::State& state) {
  const BenchMesh& m = mesh_of(state);
  const ExtractParams p = ExtractParams::noisy();
  const FaceGeometry faces = face_geometry(m.mesh);
  const NormalTensorResult t0 = normal_tensors(m.mesh, faces.normals);
  for (auto _ : state) {
    std::vector<double> t = t0.tensors;
    smooth_tensors(m.mesh, ring_adjacency(m.mesh, p.smoothing.ring), t, t0.orientation, p.smoothing);
    benchmark::DoNotOptimize(t.data());
  }
  finish(state, m);
}
void BM_eigen(benchmark::State& state) {
  const BenchMesh& m = mesh_of(state);
  const StageInputs& in = inputs(m, params_of(state), state.range(2) != 0);
  for (auto _ : state) benchmark::DoNotOptimize(decompose_tensors(in.tensors.tensors, in.tensors.orientation));
  finish(state, m);
}
void BM_curvature(benchmark::State& state) {
  const BenchMesh& m = mesh_of(state);
  const ExtractParams p = params_of(state);
  const StageInputs& in = inputs(m, p, state.range(2) != 0);
  for (auto _ : state)
    benchmark::DoNotOptimize(
        principal_curvatures(m.mesh, in.curvature_ring, in.frames, in.saliency, p.curvature));
  finish(state, m);
}
void BM_points(benchmark::State& state) {
  const BenchMesh& m = mesh_of(state);
  const ExtractParams p = params_of(state);
  const StageInputs& in = inputs(m, p, state.range(2) != 0);
  for (auto _ : state)
    benchmark::DoNotOptimize(detect_feature_points(m.mesh, in.detection_ring, in.frames, in.saliency,
                                                   in.curvature, p.detection));
  finish(state, m);
}
void BM_lines(benchmark::State& state) {
  const BenchMesh& m = mesh_of(state);
  const ExtractParams p = params_of(state);
  const StageInputs& in = inputs(m, p, state.range(2) != 0);
  for (auto _ : state)
    benchmark::DoNotOptimize(
        trace_lines(m.mesh, in.frames, in.saliency, in.curvature, in.detection, p.tracing));
  finish(state, m);
}
void BM_extract(benchmark::State& state) {
  const BenchMesh& m = mesh_of(state);
  const ExtractParams p = params_of(state);
  for (auto _ : state) benchmark::DoNotOptimize(extract(m.mesh, p));
  finish(state, m);
}
// range(3): thread count (1 or 2), for the side-by-side scaling ratio.
void BM_extract_threads(benchmark::State& state) {
  const BenchMesh& m = mesh_of(state);
  const ExtractParams p = params_of(state);
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, std::size_t(state.range(3)));
  for (auto _ : state) benchmark::DoNotOptimize(extract(m.mesh, p));
  finish(state, m);
}

void stage_args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"size", "part", "noisy"})->Unit(benchmark::kMillisecond);
  for (int noisy : {0, 1}) {
    for (long v : {10000L, 100000L, 1000000L}) b->Args({v, 0, noisy});
    for (long f : {13000L, 120000L}) b->Args({f, 1, noisy});
  }
}
void smoothing_args(benchmark::internal::Benchmark* b) {
  b->ArgNames({"size", "part", "noisy"})->Unit(benchmark::kMillisecond);
  for (long v : {10000L, 100000L, 1000000L}) b->Args({v, 0, 1});
  for (long f : {13000L, 120000L}) b->Args({f, 1, 1});
}

BENCHMARK(BM_build_mesh)->Apply(stage_args);
BENCHMARK(BM_face_geometry)->Apply(stage_args);
BENCHMARK(BM_normal_tensor)->Apply(stage_args);
BENCHMARK(BM_smoothing)->Apply(smoothing_args);
BENCHMARK(BM_eigen)->Apply(stage_args);
BENCHMARK(BM_curvature)->Apply(stage_args);
BENCHMARK(BM_points)->Apply(stage_args);
BENCHMARK(BM_lines)->Apply(stage_args);
BENCHMARK(BM_extract)->Apply(stage_args);
BENCHMARK(BM_extract_threads)
    ->ArgNames({"size", "part", "noisy", "threads"})
    ->Unit(benchmark::kMillisecond)
    ->Args({120000, 1, 1, 1})
    ->Args({120000, 1, 1, 2})
    ->Args({1000000, 0, 1, 1})
    ->Args({1000000, 0, 1, 2});

}  // namespace
}  // namespace fl::bench

BENCHMARK_MAIN();
