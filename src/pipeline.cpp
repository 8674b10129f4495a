// extract(): chains the stages and records their wall times. --noisy only changes parameters.
#include "featurelines/pipeline.h"
#include "featurelines/outliers.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>

#include <Eigen/Geometry>
#include <chrono>
#include <cmath>
#include <algorithm>
#include <utility>
#include <map>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "detail/huge_pages.h"
#include "featurelines/dihedral.h"
#include "featurelines/errors.h"
#include "featurelines/parameters.h"
#include "featurelines/reorder.h"

namespace fl {
namespace {

class StageTimer {
 public:
  StageTimer(std::vector<std::pair<std::string, double>>& out, const ProgressFn& progress)
      : out_(out), progress_(progress) {}
  template <class Fn>
  auto run(const char* name, Fn&& fn) {
    throw_if_cancelled();
    if (progress_) progress_(name, 0.0);
    const auto start = std::chrono::steady_clock::now();
    if constexpr (std::is_void_v<decltype(fn())>) {
      fn();
      finish(name, start);
    } else {
      auto value = fn();
      finish(name, start);
      return value;
    }
  }

 private:
  void finish(const char* name, std::chrono::steady_clock::time_point start) {
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
    out_.emplace_back(name, ms);
    if (progress_) progress_(name, 1.0);
  }
  std::vector<std::pair<std::string, double>>& out_;
  const ProgressFn& progress_;
};

}  // namespace

ExtractParams ExtractParams::noisy() {
  ExtractParams p;
  p.smooth = true;
  p.set_ring(2);
  p.tracing.sharp_on_vertices = false;
  p.tracing.max_link_c1 = 5.0;
  p.tracing.min_side_ratio = 2.0;  // = e: the gap the line stands for, along its whole length
  p.detection.gap_half_step = true;
  p.detection.sign_strip_test = false;
  p.detection.crease_neighbour_fraction = 0.0;  // noise creases: see detection.h
  p.detection.consistency_filter_sharp = false;  // ragged crease bands: see detection.h
  p.tracing.short_c1_length = 0.0;  // short C1 pieces beside noisy creases are noise: tracing.h
  p.tracing.bridge.bend_angle_deg = 40.0;  // noisy creases bend across their holes: line_steps.h
  p.tracing.bridge.offset_lateral = 2.5;  // pieces of a fillet boundary drifted apart: line_steps.h
  p.tracing.crease_branch_distance = 1.5;  // a crease band's side branches: line_steps.h
  p.tracing.fold_distance = 1.0;  // hairpins and zigzags in noisy crease bands: line_steps.h
  p.tracing.unresolved_band = 2.5;  // a noisy crease read as two fillet boundaries: line_steps.h
  p.tracing.bridge.reach_c1 = 10.0;  // noisy fillet bands have holes of 9-10 ē: method.md §3.3
  p.tracing.crease_side_radius = 4.0;
  p.tracing.bridge.snap_hole = 2.5;  // with the normal test: the blended corners' holes: line_steps.h
  p.tracing.c1_normal_turn_deg = 45.0;  // no C1 hop onto the next face's loop at a blend: tracing.h
  p.tracing.round_crease_kink = 0.25;  // the middle of a narrow round is no crease: tracing.h
  p.tracing.corner_direction_agreement = 0.85;  // noise "corners" on creases: tracing.h  // a crease's kind from the surface, not the 1-ring: tracing.h
  p.tracing.orient_gap_profile = true;  // one noisy value must not turn the C1 profile: tracing.h
  p.tracing.crease_tree_links = true;  // noisy crease bands are several points wide: tracing.h
  p.localisation_min_raw = true;  // Eq. (5)'s bias on narrow fillets: pipeline.h
  p.area_orientation = true;  // Max's normal flips under strong noise: pipeline.h
  return p;
}

void ExtractParams::set_ring(int ring) {
  if (ring < 1 || ring > 4) throw InvalidInput("ring must be in 1..4");
  smoothing.ring = ring;
  curvature.ring = ring;
  detection.ring = ring;
}

// ExtractParams::area_orientation: Max's normal, unless it points against the sum of the faces'
// area-weighted normals (a vertex's faces would have to fold over most of its ring's area to
// flip that sum). Only a sign is taken from it.
void area_weighted_orientation(const TriMesh& mesh, const FaceGeometry& faces, std::vector<double>& orientation) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.n_vertices(), 1 << 12), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      for (std::uint32_t f : mesh.faces_of(static_cast<std::uint32_t>(v)))
        n += faces.areas[f] * Eigen::Vector3d(&faces.normals[3 * std::size_t(f)]);
      const double len = n.norm();
      const Eigen::Vector3d max_normal(&orientation[3 * v]);
      if (len > 0.0 && n.dot(max_normal) < 0.0)
        for (int k = 0; k < 3; ++k) orientation[3 * v + k] = n[k] / len;
    }
  });
}

namespace {

// Round boundaries by face turns (round_boundaries(); CAD path): a surface vertex on a round's
// boundary edge that detection left without a point becomes a C1 point, its line along the
// edge. Where a fillet is one vertex row across, its boundary vertices' 1-ring fits read the
// fillet's normals on both sides and §3.2's ratio test sees no step; the faces' turns do
// (docs/method.md, "Round boundaries by face turns").
void add_round_boundary_points(const RoundBoundaries& rb, const std::vector<Saliency>& saliency, DetectionResult& d) {
  if (rb.convexity.size() != d.feature.size()) return;
  for (std::size_t v = 0; v < d.feature.size(); ++v) {
    if (rb.convexity[v] == 0 || d.feature[v] != 0 || saliency[v] != Saliency::surface) continue;
    d.feature[v] = kFeatureGap;
    d.convexity[v] = rb.convexity[v];
    for (int k = 0; k < 3; ++k) d.line_direction[3 * v + k] = rb.direction[3 * v + k];
    ++d.n_points, ++d.n_gap;
  }
}

ExtractResult extract_stages(const TriMesh& mesh, const ExtractParams& params,
                             const ProgressFn& progress, ExtractResult r);

// The k-rings of the listed vertices (sorted, unique) in ring_adjacency()'s form, every other
// vertex's ring empty: what a pass over those vertices alone reads.
RingAdjacency rings_of(const TriMesh& mesh, int k, std::span<const std::uint32_t> vertices) {
  RingAdjacency ring;
  ring.k = k;
  ring.offsets.assign(mesh.n_vertices() + 1, 0);
  RingScratch scratch;
  std::vector<std::uint32_t> members;
  std::size_t next = 0;
  for (std::size_t v = 0; v < mesh.n_vertices(); ++v) {
    ring.offsets[v] = static_cast<std::uint32_t>(ring.vertices.size());
    if (next == vertices.size() || vertices[next] != v) continue;
    ++next;
    k_ring(mesh, static_cast<std::uint32_t>(v), k, scratch, members);
    ring.vertices.insert(ring.vertices.end(), members.begin(), members.end());
  }
  ring.offsets[mesh.n_vertices()] = static_cast<std::uint32_t>(ring.vertices.size());
  return ring;
}


// The stages on a locality order of the mesh when its numbering is scrambled (reorder.h):
// reorder in, restore out, so that every stage sees only the renumbered mesh.
ExtractResult extract_ordered(const TriMesh& mesh, const ExtractParams& params,
                              const ProgressFn& progress, ExtractResult r) {
  if (params.reorder == ExtractParams::Reorder::off ||
      (params.reorder == ExtractParams::Reorder::automatic && !needs_reorder(mesh)))
    return extract_stages(mesh, params, progress, std::move(r));
  std::vector<std::pair<std::string, double>> timings;
  StageTimer timer(timings, progress);
  MeshOrder order;
  TriMesh local;
  timer.run("reorder", [&] {
    order = locality_order(mesh);
    local = reordered_mesh(mesh, order);
    detail::release(order.vertex_old);  // restoring needs only input → new; freed for the stages to reuse
    detail::release(order.face_old);
    if (!params.segment) detail::release(order.face_new);
  });
  r.timings_ms.push_back(timings.front());
  r = extract_stages(local, params, progress, std::move(r));
  local = TriMesh{};
  timer.run("restore_order", [&] { restore_input_order(r, order); });
  r.timings_ms.push_back(timings.back());
  return r;
}

}  // namespace

void copy_to_welded(const TriMesh& mesh, ExtractResult& r) {
  if (mesh.welded_to.size() != mesh.n_vertices()) return;
  const std::size_t nv = mesh.n_vertices();
  auto copy = [&](auto& values) {
    if (values.empty() || values.size() % nv != 0) return;
    const std::size_t c = values.size() / nv;
    for (std::size_t v = 0; v < nv; ++v)
      if (const std::size_t w = mesh.welded_to[v]; w != v)
        for (std::size_t k = 0; k < c; ++k) values[c * v + k] = values[c * w + k];
  };
  copy(r.frames.sigma), copy(r.frames.e1), copy(r.frames.e2), copy(r.frames.e3);
  copy(r.saliency);
  for (Curvatures* c : {&r.curvature, &r.line_curvature})
    copy(c->k1), copy(c->k2), copy(c->d1), copy(c->d2), copy(c->degenerate), copy(c->near_sharp);
  copy(r.detection.feature), copy(r.detection.convexity), copy(r.detection.line_direction);
}

namespace {

ExtractResult extract_unwelded(const TriMesh& mesh, const ExtractParams& params, const ProgressFn& progress) {
  validate_params(params);  // every range of parameters.h, before any work
  ExtractResult r;
  // Impulsive noise first: every later stage would read an outlier's folded faces as a crease.
  OutlierResult outliers;
  if (params.outliers.distance > 0.0)
    outliers = StageTimer(r.timings_ms, progress).run("outliers", [&] { return find_outliers(mesh, params.outliers); });
  r.n_outliers = outliers.vertices.size();
  if (outliers.vertices.empty()) return extract_ordered(mesh, params, progress, std::move(r));
  TriMesh repaired = mesh;  // the same connectivity; only the outliers move
  for (std::size_t i = 0; i < outliers.vertices.size(); ++i)
    for (int k = 0; k < 3; ++k)
      repaired.positions[3 * std::size_t(outliers.vertices[i]) + k] = outliers.repaired[3 * i + k];
  return extract_ordered(repaired, params, progress, std::move(r));
}

}  // namespace

ExtractResult extract(const TriMesh& mesh, const ExtractParams& params, const ProgressFn& progress) {
  ExtractResult r = extract_unwelded(mesh, params, progress);
  copy_to_welded(mesh, r);
  return r;
}

namespace {

ExtractResult extract_stages(const TriMesh& mesh, const ExtractParams& params,
                             const ProgressFn& progress, ExtractResult r) {
  StageTimer timer(r.timings_ms, progress);
  std::vector<double> fine_tensors;  // noisy path: the tensors after localisation_iterations
  // And before any iteration (localisation_min_raw): recomputed where needed (unsmoothed_frames()).
  bool raw_wanted = false;
  // Noisy path: the tensors the reported curvature is computed from (after
  // output_curvature_iterations; empty when that is the full count, i.e. the final tensors).
  std::vector<double> output_tensors;
  const bool separate_output = params.smooth && params.smoothing.iterations > 0 &&
                               params.output_curvature_ring > 0;
  const int output_iterations =
      separate_output ? std::clamp(params.output_curvature_iterations, 0, params.smoothing.iterations)
                      : params.smoothing.iterations;
  // Each neighbourhood depth is built once and shared by the stages that use it.
  std::map<int, RingAdjacency> rings;
  auto ring = [&](int k) -> const RingAdjacency& {
    auto it = rings.find(k);
    if (it == rings.end()) it = rings.emplace(k, ring_adjacency(mesh, k)).first;
    return it->second;
  };
  FaceGeometry faces = timer.run("face_geometry", [&] { return face_geometry(mesh); });
  NormalTensorResult tensors =
      timer.run("normal_tensor", [&] { return normal_tensors(mesh, faces.normals); });
  if (params.smooth && params.smoothing.iterations > 0 && params.area_orientation)
    area_weighted_orientation(mesh, faces, tensors.orientation);
  // Eq. (2) on the unsmoothed tensor. On the noisy path the smoothed tensor is only used for
  // normals, directions and curvatures: it integrates normals over about sqrt(t)·r rings, so
  // on a curved surface it is no longer rank one (the whole noisy torus would be "crease") and
  // next to a sharp edge it blends both sides (the crease band widens and drifts). The 45°
  // test on the raw tensor is coarse enough to be robust to scan noise (docs/method.md).
  RoundBoundaries round_boundary;  // CAD path: C1 points by face turns (empty = none)
  if (params.smooth && params.smoothing.iterations > 0) {
    // Sharp edges that stand out of the noise, read before the face normals are freed: their
    // vertices are creases after the confirm (sharp_chain_vertices(), docs/method.md).
    const std::vector<SharpChainVertex> sharp_chain =
        params.sharp_chain_length > 0.0
            ? timer.run("sharp_chains", [&] {
                return sharp_chain_vertices(mesh, faces, params.saliency.crease_angle_deg, params.sharp_chain_length);
              })
            : std::vector<SharpChainVertex>{};
    faces = FaceGeometry{};  // 106 MB at 3.3M faces; only the CAD branch reads it again
    TensorFrames raw;  // Eq. (2) reads the eigenvalues only
    timer.run("eigen_raw", [&] { raw.sigma = tensor_eigenvalues(tensors.tensors); });
    r.saliency = timer.run("saliency", [&] { return classify_saliency(raw, params.saliency); });
    // Vertices that may extend a crease after smoothing (hysteresis, extend_creases()).
    std::vector<std::uint8_t> weak_crease;
    if (params.crease_hysteresis_fraction > 0.0)
      weak_crease = weak_creases(raw, r.saliency, params.crease_hysteresis_fraction * params.saliency.crease_angle_deg);
    raw = TensorFrames{};
    timer.run("smoothing", [&] {
      if (params.smoothing.ring < 1 || params.smoothing.ring > 4)
        throw InvalidInput("smoothing ring must be in 1..4");
      const int total = params.smoothing.iterations;
      const int fine_iterations = std::clamp(params.localisation_iterations, 0, total);
      // Eq. (5) runs in segments up to each snapshot. Each segment restarts its normals' power
      // iteration from the orientation (smooth_tensors()), so the final tensors are those of
      // these segments, not quite of one uninterrupted run (up to 3e-6 apart on a 0.3 ē rounded
      // box, every component: measured in session 11); every output so far was made this way.
      int done = 0;
      SmoothingWorkspace workspace;  // one set of buffers for all segments
      auto advance = [&](int to) {
        if (to <= done) return;
        SmoothingParams segment = params.smoothing;
        segment.iterations = to - done;
        smooth_tensors(mesh, ring(params.smoothing.ring), tensors.tensors, tensors.orientation, segment,
                       workspace);
        done = to;
      };
      auto snapshot = [&](std::vector<double>& out) {
        detail::reserve_huge(out, tensors.tensors.size());
        out.assign(tensors.tensors.begin(), tensors.tensors.end());
      };
      const bool fine_wanted = fine_iterations > 0 && fine_iterations < total;
      raw_wanted = fine_wanted && params.localisation_min_raw;
      const bool output_wanted = output_iterations < total;
      for (int mark : {std::min(fine_iterations, output_iterations), std::max(fine_iterations, output_iterations)}) {
        advance(mark);
        if (fine_wanted && mark == fine_iterations && fine_tensors.empty()) snapshot(fine_tensors);
        if (output_wanted && mark == output_iterations && output_tensors.empty()) snapshot(output_tensors);
      }
      advance(total);
    });
    r.frames = timer.run("eigen", [&] { return decompose_tensors(tensors.tensors, tensors.orientation); });
    // Only the reported estimate reads tensors again (its snapshot, or these when it has the full
    // iteration count): freed now, 80 + 40 MB at 1.66M vertices.
    if (!separate_output) tensors = NormalTensorResult{};
    else if (!output_tensors.empty()) detail::release(tensors.tensors);
    // Strong noise alone can spread a raw 1-ring's face normals by φ; the denoised normals
    // tell such "creases" from real ones (docs/method.md, "Saliency on the noisy path").
    if (params.crease_confirm_fraction > 0.0)
      r.n_creases_denoised = timer.run("confirm_creases", [&] {
        return confirm_creases(mesh, r.frames.e1, r.saliency,
                               params.crease_confirm_fraction * params.saliency.crease_angle_deg,
                               params.demote_continuous_turns ? params.saliency.crease_angle_deg : 0.0,
                               params.saliency.crease_angle_deg, params.saliency.crease_angle_deg);
      });
    if (!weak_crease.empty())
      timer.run("extend_creases", [&] {
        extend_creases(mesh, r.frames.e1, weak_crease, r.saliency,
                       params.crease_confirm_fraction * params.saliency.crease_angle_deg, 2,
                       params.demote_continuous_turns ? params.saliency.crease_angle_deg : 0.0);
      });
    if (params.demote_continuous_turns && params.crease_confirm_fraction > 0.0)
      timer.run("turning_pieces", [&] {
        return demote_turning_pieces(mesh, r.frames.e1, r.saliency, params.saliency.crease_angle_deg);
      });
    // After every demotion: the smoothing may have blended a narrow strip's sides or rounded a
    // small edge, but these edges turn by φ and far above the noise in the input itself. Their
    // crease tangent is the edges' direction, as on the CAD path (promote_sharp_edges).
    for (const SharpChainVertex& c : sharp_chain) {
      const std::size_t v = c.vertex;
      if (r.saliency[v] == Saliency::surface) r.saliency[v] = Saliency::crease;
      if (r.saliency[v] != Saliency::crease) continue;
      const Eigen::Vector3d e1(&r.frames.e1[3 * v]);
      Eigen::Vector3d e3 = c.direction - c.direction.dot(e1) * e1;
      if (e3.norm() == 0.0) continue;
      e3.normalize();
      const Eigen::Vector3d e2 = e3.cross(e1);
      for (int k = 0; k < 3; ++k) r.frames.e3[3 * v + k] = e3[k], r.frames.e2[3 * v + k] = e2[k];
    }
  } else {
    r.frames = timer.run("eigen", [&] { return decompose_tensors(tensors.tensors, tensors.orientation); });
    // Nothing on this path reads the tensors again, nor the face geometry after the saliency:
    // freed as soon as they are done with (120 + 106 MB at 3.3M faces), the later stages'
    // arrays reuse that memory instead of touching fresh pages (docs/performance.md).
    if (!separate_output) tensors = NormalTensorResult{};
    r.saliency = timer.run("saliency", [&] {
      std::vector<Saliency> s = classify_saliency(r.frames, params.saliency);
      if (params.promote_sharp_edges) {
        // Eq. (2) depends on how Max's weights split between the two sides of an edge (slivers,
        // fans dominated by one side): an edge whose faces turn by more than φ can leave both
        // ends "surface". On the CAD path such ends are creases too, and their crease tangent
        // E3 is the sharp edge's direction (docs/method.md).
        // Shallow creases (chamfers, drafts) where no sharp edge ends (a sharp edge's direction
        // wins).
        const std::vector<double> dirs =
            crease_edge_directions(mesh, faces, params.saliency.crease_angle_deg, params.shallow_creases);
        // Round boundaries by face turns (C1 points added after detection, below).
        if (params.shallow_creases.boundary_min_angle_deg > 0.0) {
          ShallowCreaseParams bp = params.shallow_creases;
          bp.max_angle_deg = params.saliency.crease_angle_deg;
          round_boundary = round_boundaries(mesh, faces, bp);
        }
        // Each vertex writes only its own entries.
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, s.size(), 1 << 14), [&](const auto& range) {
          for (std::size_t v = range.begin(); v != range.end(); ++v) {
            const Eigen::Vector3d d(&dirs[3 * v]);
            if (d.squaredNorm() == 0.0) continue;
            if (s[v] == Saliency::surface) s[v] = Saliency::crease;
            if (s[v] != Saliency::crease) continue;
            const Eigen::Vector3d e1(&r.frames.e1[3 * v]);
            Eigen::Vector3d e3 = d - d.dot(e1) * e1;
            if (e3.norm() == 0.0) continue;
            e3.normalize();
            const Eigen::Vector3d e2 = e3.cross(e1);
            for (int k = 0; k < 3; ++k) r.frames.e3[3 * v + k] = e3[k], r.frames.e2[3 * v + k] = e2[k];
          }
        });
      }
      faces = FaceGeometry{};
      return s;
    });
  }
  for (Saliency s : r.saliency) {
    r.n_surface += s == Saliency::surface;
    r.n_crease += s == Saliency::crease;
    r.n_corner += s == Saliency::corner;
  }
  r.curvature = timer.run("curvature", [&] {
    if (params.curvature.ring < 1 || params.curvature.ring > 4)
      throw InvalidInput("curvature ring must be in 1..4");
    return principal_curvatures(mesh, ring(params.curvature.ring), r.frames, r.saliency,
                                params.curvature);
  });
  // The reported estimate (fewer iterations, wider gradient: docs/method.md, "Reported curvature
  // on the noisy path"); computed before the points when C1 reads it too.
  Curvatures output_curvature;
  auto compute_output_curvature = [&] {
    const TensorFrames frames = decompose_tensors(
        output_tensors.empty() ? tensors.tensors : output_tensors, tensors.orientation);
    // Nothing reads the tensors after this: freed before the curvatures are allocated.
    detail::release(output_tensors);
    tensors = NormalTensorResult{};
    CurvatureParams cp = params.curvature;
    cp.ring = params.output_curvature_ring;
    // A ring no other stage stored (the 3-ring) is gathered vertex by vertex: the same values
    // without its CSR (240 MB at 1.66M vertices).
    const auto stored = rings.find(cp.ring);
    return stored != rings.end() ? principal_curvatures(mesh, stored->second, frames, r.saliency, cp)
                                 : principal_curvatures(mesh, frames, r.saliency, cp);
  };
  const bool gap_on_output = separate_output && params.gap_on_output_curvature && params.detection.gap_half_step;
  if (gap_on_output) output_curvature = timer.run("curvature_output", compute_output_curvature);
  r.detection = timer.run("points", [&] {
    if (params.detection.ring < 1 || params.detection.ring > 4)
      throw InvalidInput("detection ring must be in 1..4");
    DetectionResult d = detect_feature_points(mesh, ring(params.detection.ring), r.frames, r.saliency,
                                              r.curvature, params.detection,
                                              gap_on_output ? &output_curvature : nullptr);
    add_round_boundary_points(round_boundary, r.saliency, d);
    return d;
  });
  Curvatures fine;
  const bool have_fine = !fine_tensors.empty();
  if (have_fine) {
    timer.run("curvature_fine", [&] {
      // Only the C1 profiles read this estimate (under 1% of the vertices at 3.3M faces): Eq. (4)
      // there, with the frames there and on their rings, gives the whole pass's values. Only
      // what trace_lines() reads of it is scattered to full size.
      const std::vector<std::uint32_t> at =
          localisation_vertices(mesh, r.frames, r.curvature, r.detection, params.tracing);
      const RingAdjacency& rg = ring(params.curvature.ring);
      std::vector<std::uint32_t> with_rings(at);
      for (std::uint32_t v : at) with_rings.insert(with_rings.end(), rg.of(v).begin(), rg.of(v).end());
      std::sort(with_rings.begin(), with_rings.end());
      with_rings.erase(std::unique(with_rings.begin(), with_rings.end()), with_rings.end());
      const TensorFrames frames = decompose_tensors(fine_tensors, r.frames.e1, with_rings);
      detail::release(fine_tensors);
      Curvatures part =
          principal_curvatures(mesh, rg, frames, with_rings, r.saliency, params.curvature, at);
      if (raw_wanted) {
        // The unsmoothed estimate over its own (wider) ring: its noise is what limits it.
        if (params.localisation_raw_ring < 1 || params.localisation_raw_ring > 4)
          throw InvalidInput("localisation_raw_ring must be in 1..4");
        CurvatureParams raw_params = params.curvature;
        raw_params.ring = params.localisation_raw_ring;
        // Only the listed vertices' rings: unless a stage stored this depth, just theirs are
        // gathered (the 3-ring's CSR would be 240 MB at 1.66M vertices for under 1 % of them).
        const auto stored = rings.find(raw_params.ring);
        const RingAdjacency sparse =
            stored != rings.end() ? RingAdjacency{} : rings_of(mesh, raw_params.ring, at);
        const RingAdjacency& raw_ring = stored != rings.end() ? stored->second : sparse;
        std::vector<std::uint32_t> raw_rings(at);
        for (std::uint32_t v : at) raw_rings.insert(raw_rings.end(), raw_ring.of(v).begin(), raw_ring.of(v).end());
        std::sort(raw_rings.begin(), raw_rings.end());
        raw_rings.erase(std::unique(raw_rings.begin(), raw_rings.end()), raw_rings.end());
        const Curvatures raw_part = principal_curvatures(
            mesh, raw_ring, unsmoothed_frames(mesh, r.frames.e1, raw_rings), raw_rings, r.saliency,
            raw_params, at);
        for (std::size_t i = 0; i < at.size(); ++i) {
          if (std::abs(raw_part.k1[i]) < std::abs(part.k1[i])) part.k1[i] = raw_part.k1[i];
          part.degenerate[i] |= raw_part.degenerate[i];
        }
      }
      const std::size_t nv = mesh.n_vertices();
      fine.k1.assign(nv, 0.0);
      fine.near_sharp.assign(nv, 0);
      fine.degenerate.assign(nv, 1);
      for (std::size_t i = 0; i < at.size(); ++i) {
        fine.k1[at[i]] = part.k1[i];
        fine.near_sharp[at[i]] = part.near_sharp[i];
        fine.degenerate[at[i]] = part.degenerate[i];
      }
    });
  }
  rings.clear();  // no later stage reads a stored ring (the reported estimate gathers its own)
  // The segmentation's mesh-only inputs are built beside the tracing, which is serial.
  SegmentationMesh segmentation_mesh;
  tbb::task_group beside_tracing;
  struct WaitOnUnwind {  // a cancelled or failed tracing must not leave the task running
    tbb::task_group& group;
    bool waited = false;
    ~WaitOnUnwind() {
      if (!waited) try {
          group.wait();
        } catch (...) {
        }
    }
  } guard{beside_tracing};
  if (params.segment) beside_tracing.run([&] { segmentation_mesh = prepare_segmentation(mesh); });
  r.tracing = timer.run("lines", [&] {
    return trace_lines(mesh, r.frames, r.saliency, r.curvature, r.detection, params.tracing,
                       have_fine ? &fine : nullptr);
  });
  guard.waited = true;
  beside_tracing.wait();
  fine = Curvatures{};
  if (separate_output)
    r.line_curvature = std::exchange(
        r.curvature, gap_on_output ? std::move(output_curvature)
                                   // What is reported (vertices.ply, Python) is Eq. (4) at the scale
                                   // measured best for curvature itself; the line stages above read
                                   // their own estimate.
                                   : timer.run("curvature_output", compute_output_curvature));
  if (params.segment)
    r.segmentation = timer.run("segment", [&] {
      return segment_regions(mesh, r.tracing.lines, params.segmentation, &segmentation_mesh);
    });
  return r;
}

}  // namespace

VertexPlyAttributes vertex_attributes(const TriMesh& mesh, const ExtractResult& result,
                                      ColourScheme colours) {
  const std::size_t nv = mesh.n_vertices();
  VertexPlyAttributes a;
  a.normals.assign(result.frames.e1.begin(), result.frames.e1.end());
  a.k1.assign(result.curvature.k1.begin(), result.curvature.k1.end());
  a.k2.assign(result.curvature.k2.begin(), result.curvature.k2.end());
  a.e2.assign(result.curvature.d1.begin(), result.curvature.d1.end());
  a.e3.assign(result.curvature.d2.begin(), result.curvature.d2.end());
  a.saliency.resize(nv);
  for (std::size_t v = 0; v < nv; ++v) a.saliency[v] = static_cast<std::uint8_t>(result.saliency[v]);
  a.feature = result.detection.feature;
  a.convexity = result.detection.convexity;
  a.rgb.assign(3 * nv, 160);  // grey: no feature
  for (std::size_t v = 0; v < nv; ++v) {
    const std::uint8_t f = result.detection.feature[v];
    if (!f) continue;
    std::uint8_t rgb[3];
    if (colours == ColourScheme::c0c1) {
      if (f & kFeatureSharp) rgb[0] = 220, rgb[1] = 30, rgb[2] = 30;
      else rgb[0] = 240, rgb[1] = 210, rgb[2] = 20;
    } else if (f & kFeatureSign) {
      rgb[0] = 30, rgb[1] = 170, rgb[2] = 60;
    } else if (result.detection.convexity[v] < 0) {
      rgb[0] = 30, rgb[1] = 60, rgb[2] = 220;
    } else {
      rgb[0] = 220, rgb[1] = 30, rgb[2] = 30;
    }
    for (int k = 0; k < 3; ++k) a.rgb[3 * v + k] = rgb[k];
  }
  const SegmentationResult& seg = result.segmentation;
  if (!seg.face_region.empty()) {
    a.face_region = seg.face_region;
    if (colours == ColourScheme::regions) {
      // Vertices take the colour of their first face's region (boundary vertices pick a side).
      for (std::size_t v = 0; v < nv; ++v) {
        const auto faces = mesh.faces_of(v);
        const std::array<std::uint8_t, 3> c =
            faces.empty() ? std::array<std::uint8_t, 3>{160, 160, 160}
                          : region_colour(seg.regions[seg.face_region[faces[0]]]);
        for (int k = 0; k < 3; ++k) a.rgb[3 * v + k] = c[k];
      }
    }
  } else if (colours == ColourScheme::regions) {
    a.rgb.assign(3 * nv, 160);
  }
  return a;
}

std::vector<std::string> mesh_warnings(const MeshReport& m) {
  std::vector<std::string> w;
  auto add = [&](std::size_t n, const char* what) {
    if (n) w.push_back(std::to_string(n) + " " + what);
  };
  add(m.n_degenerate_faces_dropped, "degenerate faces dropped");
  add(m.n_duplicate_faces_dropped, "duplicate faces dropped");
  add(m.n_nonmanifold_edges, "non-manifold edges");
  add(m.n_nonmanifold_vertices, "non-manifold vertices");
  add(m.n_boundary_edges, "open boundary edges");
  add(m.n_isolated_vertices, "isolated vertices (kept, ignored)");
  add(m.n_vertices_welded, "boundary vertices welded to another at the same position");
  add(m.n_faces_reoriented, "faces turned over to agree with their neighbours' winding");
  if (m.n_components > 1) w.push_back(std::to_string(m.n_components) + " connected components");
  return w;
}

namespace {

// Every recorded parameter of the table (parameters.h) that the run used, bools as JSON
// booleans, integers as integers, in the table's order. The segmentation's parameters only
// when it ran: listed otherwise they would read as if they had shaped the lines.
nlohmann::json params_json(const ExtractParams& params) {
  nlohmann::json out = nlohmann::json::object();
  for (const ParameterInfo& p : parameters()) {
    if (!p.dumped || (!params.segment && is_segmentation_parameter(p))) continue;
    const double v = p.get(params);
    if (p.type == ParameterType::boolean) out[std::string(p.name)] = v != 0.0;
    else if (p.type == ParameterType::integer) out[std::string(p.name)] = static_cast<int>(v);
    else out[std::string(p.name)] = v;
  }
  return out;
}

// Fixed precision keeps outputs diffable across runs and thread counts.
double round_to(double x, double scale) { return std::round(x * scale) / scale; }

}  // namespace

std::vector<std::pair<std::string, double>> run_timings_ms(const ExtractResult& result, const RunInfo& info) {
  std::vector<std::pair<std::string, double>> out;
  auto add = [&out](const std::string& name, double ms) {
    for (auto& [n, t] : out)
      if (n == name) return void(t += ms);
    out.emplace_back(name, ms);
  };
  double total = 0.0, write = 0.0;
  bool wrote = false;
  for (const auto& [name, ms] : info.extra_timings_ms) {
    total += ms;
    if (name == "write") write += ms, wrote = true;
    else add(name, ms);
  }
  for (const auto& [name, ms] : result.timings_ms) total += ms, add(name, ms);
  if (wrote) add("write", write);
  for (auto& entry : out) entry.second = round_to(entry.second, 1000);
  out.emplace_back("total", round_to(total, 1000));
  return out;
}

void write_lines_json(const std::filesystem::path& path, const TriMesh& mesh,
                      const ExtractResult& result, const ExtractParams& params,
                      const RunInfo& info) {
  nlohmann::json doc;
  doc["format"] = "featurelines.lines/1";
  doc["input"] = info.input;
  doc["vertices"] = mesh.n_vertices();
  doc["faces"] = mesh.n_faces();
  doc["mean_edge_length"] = mesh.mean_edge_length;
  doc["method"] = info.method;
  if (!info.mode.requested.empty()) {
    const RunInfo::Mode& m = info.mode;
    nlohmann::json mode = {{"requested", m.requested}, {"path", m.path},
                           {"smoothing_iterations", m.smoothing_iterations}, {"ring", m.ring}};
    if (m.estimated) {
      mode["noise_estimate"] = round_to(m.noise_estimate, 1e6);
      mode["noise_sigma"] = round_to(m.noise_sigma, 1e6);
      mode["exact_fraction"] = round_to(m.exact_fraction, 1e6);
      mode["coplanar_fraction"] = round_to(m.coplanar_fraction, 1e6);
      mode["cubic_ratio"] = round_to(m.cubic_ratio, 1e3);
    } else {
      mode["noise_estimate"] = nullptr;
    }
    doc["mode"] = mode;
  }
  doc["parameters"] = params_json(params);
  if (info.method == "dihedral") doc["parameters"]["dihedral_angle_deg"] = info.dihedral_angle_deg;
  nlohmann::json timings = nlohmann::json::object();
  for (const auto& [name, ms] : run_timings_ms(result, info)) timings[name] = ms;
  doc["timings_ms"] = timings;
  doc["warnings"] = info.warnings;
  doc["outliers"] = result.n_outliers;
  doc["saliency"] = {{"surface", result.n_surface}, {"crease", result.n_crease}, {"corner", result.n_corner}};
  const DetectionResult& d = result.detection;
  doc["points"] = {{"total", d.n_points}, {"C0", d.n_sharp}, {"C1", d.n_gap},
                   {"C2", d.n_orthogonal}, {"C3", d.n_sign}, {"filtered_out", d.n_filtered_out}};
  nlohmann::json lines = nlohmann::json::array();
  for (const FeatureLine& l : result.tracing.lines) {
    nlohmann::json pts = nlohmann::json::array();
    for (const auto& p : l.points) pts.push_back({p[0], p[1], p[2]});
    lines.push_back({{"id", l.id}, {"continuity", l.c0 ? "C0" : "C1"}, {"kind", to_string(l.kind)},
                     {"cause", to_string(l.cause)}, {"closed", l.closed}, {"points", pts}});
  }
  doc["lines"] = std::move(lines);
  AtomicFile file(path, false);
  // Bytes that are not UTF-8 (a library caller's input name) become U+FFFD instead of a throw
  // (the CLI passes valid_utf8() of the path already).
  file.stream() << doc.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) << '\n';
  file.commit();
}

void write_outputs(const std::filesystem::path& outdir, const std::string& stem, const TriMesh& mesh,
                   const ExtractResult& result, const ExtractParams& params, RunInfo& info,
                   const OutputOptions& options) {
  namespace fs = std::filesystem;
  const auto t0 = std::chrono::steady_clock::now();
  std::error_code ec;
  fs::create_directories(outdir, ec);
  if (!fs::is_directory(outdir)) throw IoError(outdir.string() + ": cannot create output directory");
  // Each file is atomic on its own (AtomicFile); the catch below makes the set of them so:
  // whatever stops the run between files (an interrupt, a full disk, a writer that throws)
  // removes the ones already written. (Session 13: a non-UTF-8 input name made the lines.json
  // writer throw after vertices.ply and lines.obj were in place.)
  std::vector<fs::path> written;  // only files this run has put in place
  auto write = [&](const std::string& suffix, const auto& writer) {
    const fs::path path = outdir / (stem + suffix);
    writer(path);
    written.push_back(path);
    throw_if_cancelled();
  };
  try {
    write(".vertices.ply", [&](const fs::path& p) {
      write_vertex_ply(p, mesh, vertex_attributes(mesh, result, options.colours), options.ascii);
    });
    write(".lines.obj", [&](const fs::path& p) { write_lines_obj(p, result.tracing.lines); });
    info.extra_timings_ms.emplace_back(
        "write", std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    write(".lines.json", [&](const fs::path& p) { write_lines_json(p, mesh, result, params, info); });
    if (params.segment)
      write(".regions.json", [&](const fs::path& p) {
        write_regions_json(p, result.segmentation, mesh, params.segmentation, info.input);
      });
  } catch (...) {
    for (const fs::path& p : written) fs::remove(p, ec);
    throw;
  }
}

void write_lines_obj(const std::filesystem::path& path, const std::vector<FeatureLine>& lines) {
  AtomicFile file(path, false);
  std::ostream& out = file.stream();
  out << "# featurelines feature lines: one group per kind, one l record per line\n";
  char buf[128];
  std::size_t next_index = 1;
  for (LineKind kind : {LineKind::convex, LineKind::concave, LineKind::inflection}) {
    bool any = false;
    for (const FeatureLine& l : lines) {
      if (l.kind != kind || l.points.size() < 2) continue;
      if (!any) out << "g " << to_string(kind) << '\n', any = true;
      for (const auto& p : l.points) {
        std::snprintf(buf, sizeof buf, "v %.9g %.9g %.9g\n", p[0], p[1], p[2]);
        out << buf;
      }
      out << 'l';
      for (std::size_t i = 0; i < l.points.size(); ++i) out << ' ' << next_index + i;
      if (l.closed) out << ' ' << next_index;
      out << '\n';
      next_index += l.points.size();
    }
  }
  file.commit();
}

}  // namespace fl
