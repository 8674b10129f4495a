#pragma once
//! \file pipeline.h
//! \brief extract(): the whole method, stage by stage, with timings; and the output writers.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "featurelines/cancel.h"
#include "featurelines/curvature.h"
#include "featurelines/detection.h"
#include "featurelines/io.h"
#include "featurelines/normal_tensor.h"
#include "featurelines/outliers.h"
#include "featurelines/saliency.h"
#include "featurelines/segmentation.h"
#include "featurelines/shallow_creases.h"
#include "featurelines/tensor_smoothing.h"
#include "featurelines/tracing.h"

namespace fl {

//! Every parameter of the method, each stage's own struct with the paper's defaults. Their names,
//! ranges and meanings are described once in parameters.h, which drives the CLI flags, the
//! Python keywords, validation (extract() rejects a value out of range) and lines.json's dump.
//! Every field is used as given: a caller who changes saliency.crease_angle_deg and wants the
//! sharp-edge links to follow sets tracing.sharp_edge_link_angle_deg too (make_params() does).
struct ExtractParams {
  //! Impulsive-noise outliers are moved back onto their neighbours' surface before any stage
  //! (outliers.h; distance 0 = off).
  OutlierParams outliers;
  SaliencyParams saliency;
  //! CAD path: the two ends of every edge whose faces turn by more than the crease angle are
  //! creases even where Eq. (2) says surface (uneven weights), with E3 along that edge. The
  //! noisy path never does this (noise turns single edges).
  bool promote_sharp_edges = true;
  //! CAD path, with promote_sharp_edges: the ends of shallow-crease edges (min_angle_deg to φ,
  //! not facets of a tessellated round; shallow_crease_directions()) are creases too, with E3
  //! along the edge; max_angle_deg is set to the crease angle φ. On by default at 15° (0 =
  //! off): chamfers and drafts of 15–45° are C0 lines (ABC models: no model's sharp recall
  //! below 0.96, 0.49 without), with the strict C1 recall unchanged — docs/accuracy.md, "ABC
  //! models".
  ShallowCreaseParams shallow_creases;
  //! Eq. (5) runs only when true (the paper's noisy-data path; `--noisy`).
  bool smooth = false;
  SmoothingParams smoothing;
  //! Noisy path: C1 gap points are recentred on the curvature after this many smoothing
  //! iterations (detect on the t-iteration estimate, localise on a less-blurred one; 0 = on
  //! the final estimate). Clamped to smoothing.iterations. 1: measured best from noise 0.05 to
  //! 0.2 ē (docs/method.md, §3.3 "Two scales").
  int localisation_iterations = 1;
  //! Noisy path (with localisation_iterations > 0): the C1 localisation profile reads at each
  //! vertex the smaller |k1| of that estimate and of the unsmoothed tensors' estimate (over
  //! localisation_raw_ring). Eq. (5) sharpens a fillet's |k1| towards its middle even in one iteration — at
  //! 0.3 ē the half level of a 4-ē fillet's profile sat 1.3 ē inside it — while the unsmoothed
  //! estimate is unbiased on the fillet but noisier on the flat side; the smaller of the two
  //! takes the better side of each (docs/method.md, "Strong noise: C1 localisation").
  bool localisation_min_raw = false;
  //! The ring of the unsmoothed estimate's normal gradient (Eq. (4)) for localisation_min_raw,
  //! 1..4. 3: quieter than 2 at the same (symmetric) blur — rounded box 0.3 ē recall 0.875 → 0.906.
  int localisation_raw_ring = 3;
  //! Noisy path: the curvature reported (k1, k2, d1, d2 of vertices.ply and Python) is Eq. (4)
  //! on the tensors after this many smoothing iterations (clamped to smoothing.iterations) with
  //! an output_curvature_ring gradient; the line stages keep their own estimate. 2 and 3: the
  //! Table-2 noisy torus's worst-seed errors H 0.15 / K 0.16, vs 0.28 / 0.48 from the line
  //! stages' 10 iterations over 2 rings (docs/method.md). output_curvature_ring 0 = report the
  //! line stages' estimate.
  int output_curvature_iterations = 2;
  int output_curvature_ring = 3;
  //! Noisy path (with output_curvature_ring > 0): the C1 half-step profile reads |k1| of that
  //! reported estimate; directions, signs, C0/C2/C3 and the lines keep the line stages' one.
  bool gap_on_output_curvature = false;
  //! Noisy path: a raw-tensor crease or corner stays one only where the smoothed normals of its
  //! 1-ring spread by at least this fraction of the crease angle (confirm_creases(); 0 = off).
  //! 1/3 of φ = 15°: noise at 0.3 ē leaves most smoothed 1-rings within 10°, real creases keep
  //! their sides ≈ the crease angle apart.
  double crease_confirm_fraction = 1.0 / 3.0;
  //! Noisy path: hysteresis along creases (extend_creases()): a surface vertex beside a crease
  //! or corner becomes a crease where its raw tensor turns by at least this fraction of φ —
  //! raised to the 90th percentile of the surface vertices' turning angles (weak_creases(),
  //! above the noise) — and its denoised 1-ring spreads by crease_confirm_fraction·φ, as every
  //! confirmed crease must (0 = off).
  double crease_hysteresis_fraction = 0.75;
  //! Noisy path: a raw crease whose denoised normals turn on at a steady rate over rings 1–3
  //! (a fillet or a tight bend, not a jump) is surface, as is a hysteresis candidate of that
  //! kind (continuous_turn(); docs/method.md, "Strong noise"). At 0.3 ē of noise Eq. (2) on the
  //! raw tensor marks a fillet of radius 5 ē crease at one vertex in three, and its denoised
  //! 1-ring spreads by ~20° like a shallow crease; only the growth with the ring tells them apart.
  bool demote_continuous_turns = true;
  //! Noisy path: after the confirm, the vertices of connected pieces of sharp edges at least this
  //! many mean edge lengths long are creases, with the edges' direction as crease tangent; an
  //! edge is sharp where its faces turn by more than φ and 6 × the median edge's turn (the
  //! noise's scale; sharp_chain_vertices(), docs/method.md "Sharp chains on the noisy path").
  //! 0 = off.
  double sharp_chain_length = 3.0;
  //! Noisy path: where Max's normal (NormalTensorResult::orientation, which gives E1 its sign)
  //! points against the area-weighted vertex normal, the latter orients E1. Max's weights favour
  //! short edges, and at 0.5 ē of noise a small face turned over by the noise flips Max's
  //! normal at 0.6 % of the vertices: their E1 points inwards, every 3-ring round them reads a
  //! 180° spread (crease), and the curvature fits round them break (docs/method.md, "Strong
  //! noise: flipped normals"). Elsewhere Max's normal is kept: on a knife ridge E1 is nearly
  //! perpendicular to both, and taking the area normal everywhere changed the sign of such E1s
  //! (sharpsphere_noisy0.3's ridges turned concave). The CAD path keeps Max's normal.
  bool area_orientation = false;
  //! Auto mode, noisy path: the crease confirm fraction rises with the noise estimate, from
  //! crease_confirm_fraction at strong_noise_from (ē) to strong_noise_confirm_fraction at
  //! strong_noise_to and above (apply_noise_rules(), auto_mode.h; an explicit
  //! crease_confirm_fraction wins). Past 0.3 ē Eq. (2) on the raw tensor marks a fillet of
  //! radius 4 ē crease along its whole middle, and Eq. (5) sharpens it until its denoised
  //! 1-ring spreads by 25–40°, above φ/3 (docs/method.md, "Strong noise: a confirm fraction
  //! from the noise"). strong_noise_confirm_fraction 0 = off.
  double strong_noise_confirm_fraction = 0.7;
  double strong_noise_from = 0.3;
  double strong_noise_to = 0.5;
  //! Auto mode, noisy path: over the same ramp tracing.min_side_ratio falls from its value to
  //! this (an explicit min_side_ratio wins; 0 = off). At 0.5 ē the flat side of a fillet
  //! boundary reads |k1|·ē ≈ 0.05 after smoothing and the sharpened fillet's median is within
  //! e of it, so whole boundaries found by C1 were dropped (rounded box 0.5 ē seed 2: recall
  //! 0.52 → 0.66 without the test). 1 = no line is dropped by it (docs/method.md).
  double strong_noise_side_ratio = 1.0;
  //! Auto mode, noisy path: over the same ramp detection.gap_crease_min_piece rises from its
  //! value to this (never lowered; an explicit gap_crease_min_piece wins; 0 = off). At 0.5 ē the
  //! noise creases left on a fillet join into pieces of 8–16 vertices (5–8 a run on the rounded
  //! box; none at 0.3 ē), which veto the C1 profiles that run into them as a crease's leak
  //! (rounded box 0.5 ē recall 0.722 → 0.780; docs/method.md, "Strong noise: crease pieces that
  //! veto C1").
  int strong_noise_crease_min_piece = 16;
  //! Auto mode, noisy path: the inflection flank filter (detection.inflection_flank_filter)
  //! runs only below this noise estimate (ē; an explicit inflection_flank_filter wins; 0 = at
  //! every level). From about 0.3 ē the smoothed curvature of a narrow flat strip between a
  //! convex and a concave fillet looks like an inflection's: the filter dropped the strip's
  //! two real boundaries as its flanks (noisy revolved part at 0.3 ē, the flange's strip:
  //! boundary recall 0.69 against 0.95 without it), while at that noise the line stage tells
  //! the two apart with whole lines (remove_parallel_duplicates(), line_steps.h; docs/method.md,
  //! "Strong noise: the flank filter off").
  double flank_filter_max_noise = 0.2;
  CurvatureParams curvature;
  DetectionParams detection;
  TracingParams tracing;
  //! Segment the mesh into regions bounded by the lines, fit primitives, find fillets and
  //! chamfers (`--segment`; segmentation.h). Off by default: it is a use of the lines.
  bool segment = false;
  SegmentationParams segmentation;
  //! Run the stages on the mesh renumbered in a locality order (locality_order(), reorder.h)
  //! and return every result in the input's order. The results are those of the input
  //! renumbered that way, so they do not depend on the input's vertex or face numbering (a
  //! shuffled copy gives the same results, shuffled); they differ from a run without it only by
  //! rounding and tie order. automatic: only when the input's numbering is scrambled
  //! (needs_reorder(): more than 70 % of the edges span over 2^16 indices), where it pays
  //! 1.5–2.6× at 3.3M faces; on semi-local orders it costs about what it saves.
  enum class Reorder : std::uint8_t { off, automatic, on };
  Reorder reorder = Reorder::automatic;

  //! The paper's settings for noisy scans: tensor smoothing (10 iterations, 2-ring), 2-ring
  //! curvature and neighbour search, sharp lines averaged over their band.
  static ExtractParams noisy();
  //! Sets the neighbourhood ring of curvature, detection and smoothing at once (`--ring`).
  void set_ring(int ring);
};

//! Everything extract() computed, per vertex (and per face) in input order.
struct ExtractResult {
  TensorFrames frames;
  std::vector<Saliency> saliency;
  //! The reported curvature (vertices.ply, Python). On the noisy path it is the output
  //! estimate (output_curvature_iterations / _ring); line_curvature is then what C1–C3 and
  //! the lines read.
  Curvatures curvature;
  Curvatures line_curvature;  //!< noisy path with a separate output estimate; empty otherwise
  DetectionResult detection;
  TracingResult tracing;
  SegmentationResult segmentation;  //!< filled when params.segment
  std::size_t n_outliers = 0;  //!< vertices moved back by find_outliers() (outliers.h)
  std::size_t n_surface = 0, n_crease = 0, n_corner = 0;
  std::size_t n_creases_denoised = 0;  //!< noisy path: raw creases/corners demoted to surface
  //! Stage name and wall time in milliseconds, in run order.
  std::vector<std::pair<std::string, double>> timings_ms;
};

//! ExtractParams::area_orientation: where a vertex's \p orientation (3·#V, Max's normal) points
//! against the sum of its faces' area-weighted normals, it becomes that sum, normalised (kept
//! elsewhere, and where the sum vanishes); extract() does this on the noisy path before Eq. (5).
void area_weighted_orientation(const TriMesh& mesh, const FaceGeometry& faces, std::vector<double>& orientation);

//! \brief Runs the method: outliers (outliers.h), face geometry, Eq. (1), (optionally) Eq. (5), Eq. (2), Eq. (4), §3.2
//! detection and §3.3 lines. \param progress optional; called between and inside stages.
ExtractResult extract(const TriMesh& mesh, const ExtractParams& params = {},
                      const ProgressFn& progress = {});

//! Where build_mesh welded vertices (TriMesh::welded_to), each welded vertex's per-vertex
//! results become its representative's, so that vertex i of the input has its values in
//! vertices.ply and Python; extract() calls it.
void copy_to_welded(const TriMesh& mesh, ExtractResult& result);

//! How the vertex PLY is coloured: by line kind (red convex, blue concave, green inflection,
//! grey otherwise; Fig. 1), by continuity (red C0, yellow C1; Fig. 2) or by segmentation
//! region (region_colour(); needs a segmentation, grey without one).
enum class ColourScheme { kinds, c0c1, regions };

//! Per-vertex attributes of STEM.vertices.ply from a result.
VertexPlyAttributes vertex_attributes(const TriMesh& mesh, const ExtractResult& result,
                                      ColourScheme colours = ColourScheme::kinds);

//! What lines.json records about the run besides the lines.
struct RunInfo {
  std::string input;                  //!< the input path as given
  std::string method = "tensor";      //!< "tensor" (the paper's) or "dihedral" (baseline)
  double dihedral_angle_deg = 0.0;    //!< the baseline's threshold when method = "dihedral"
  std::vector<std::string> warnings;  //!< reader and mesh warnings, one line each
  std::vector<std::pair<std::string, double>> extra_timings_ms;  //!< e.g. read, write
  //! What --mode chose (lines.json "mode"); resolve_params() fills it. Empty requested: not
  //! recorded (a caller that built the parameters itself).
  struct Mode {
    std::string requested, path;
    bool estimated = false;
    double noise_estimate = 0.0;  //!< NoiseEstimate::level, generator convention (ē)
    double noise_sigma = 0.0;     //!< NoiseEstimate::sigma
    double exact_fraction = 0.0, coplanar_fraction = 0.0;
    double cubic_ratio = 1.0;  //!< NoiseEstimate::cubic_ratio (the estimate is the cubics' at ≥ 2.5)
    int smoothing_iterations = 0, ring = 1;
  } mode;
};

//! The stage times of a run as lines.json's "timings_ms" records them, in the order they ran:
//! \p info's (read, adjacency, noise_estimate, ...) but "write", then \p result's, then "write"
//! when recorded, then "total" (their sum); a name given twice is summed. Milliseconds, rounded
//! to 1 µs.
std::vector<std::pair<std::string, double>> run_timings_ms(const ExtractResult& result, const RunInfo& info);

//! Writes STEM.lines.json ("featurelines.lines/1", docs/formats.md). Atomic.
void write_lines_json(const std::filesystem::path& path, const TriMesh& mesh,
                      const ExtractResult& result, const ExtractParams& params,
                      const RunInfo& info);

//! How write_outputs() writes STEM.vertices.ply.
struct OutputOptions {
  ColourScheme colours = ColourScheme::kinds;
  bool ascii = false;  //!< ascii vertex PLY instead of binary little endian
};

//! \brief Writes the three files of `featurelines extract`: OUTDIR/STEM.vertices.ply,
//! STEM.lines.obj and STEM.lines.json (in that order, each atomic; a "write" timing of the first
//! two is added to \p info). If a cancel is requested between two files the ones already
//! written are removed and Cancelled is thrown, so an interrupted run leaves no mismatched set.
//! Creates OUTDIR. \throw IoError, Cancelled.
void write_outputs(const std::filesystem::path& outdir, const std::string& stem, const TriMesh& mesh,
                   const ExtractResult& result, const ExtractParams& params, RunInfo& info,
                   const OutputOptions& options = {});

//! Writes the lines as OBJ polylines (`v` + `l`, one group per kind). Atomic.
void write_lines_obj(const std::filesystem::path& path, const std::vector<FeatureLine>& lines);

//! Human-readable warnings for what build_mesh() found (empty when the mesh is clean).
std::vector<std::string> mesh_warnings(const MeshReport& report);

}  // namespace fl
