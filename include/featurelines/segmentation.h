#pragma once
//! \file segmentation.h
//! \brief From lines to faces: regions bounded by the feature lines, a primitive per region,
//! fillets and chamfers (`featurelines extract --segment`; docs/method.md, "Segmentation").
//!
//! The lines are sampled densely; every triangle within band_width of a sample is a band face
//! and blocks region growing, so regions cannot leak across a line however the line crosses the
//! triangles. Open line ends are extended along their tangent until they meet another line
//! (closing the small gaps tracing leaves at corners). Regions grow over the remaining faces;
//! slivers and band faces then join, best fit first, the adjacent region whose primitive they
//! lie closest to. A surface narrower than the band has no core: band faces far from the
//! primitive of the region they joined, in groups that fit a primitive cleanly, become regions
//! of their own.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "featurelines/lines.h"
#include "featurelines/mesh.h"
#include "featurelines/primitive_fit.h"

namespace fl {

struct SegmentationParams {
  //! Half width of the barrier around the lines, in ē: triangles closer than this to a line
  //! sample are band faces. Range (0, 3]; larger = safer against leaks through a noisy line,
  //! but narrow fillets (< 2·band_width + 1 ē across) vanish into their neighbours. 0.35.
  double band_width = 0.35;
  //! Spacing of the line samples, in ē (> 0). Must stay below 2·band_width so that a line
  //! crossing a triangle always has a sample within band_width of it. 0.25.
  double sample_step = 0.25;
  //! Open line ends are extended along their end tangent by up to this, in ē, and the
  //! extension is kept when it meets another line (or the far part of its own). 0 = off.
  //! Larger closes wider gaps, but may cut a face along a line that really ends. 4.
  double gap_close = 4.0;
  //! Connected regions smaller than this, in ē², are slivers: their faces join the best-fitting
  //! neighbour like band faces do. ≥ 0. 8 ē² ≈ 16 triangles.
  double min_region_area = 8.0;
  //! Chamfer test: a plane region between two C0 neighbours whose width (area over mean shared
  //! boundary length) is at most this fraction of that length, and whose faces turn by
  //! chamfer_turn_deg = [min, max] against both neighbours. 0.25.
  double chamfer_aspect = 0.25;
  std::array<double, 2> chamfer_turn_deg{15.0, 75.0};
  //! Regions that no primitive fits (freeform) are split by greedy primitive growing
  //! (largest consensus first, Schnabel et al.): blends no line separates (a rounded box's edge
  //! cylinders and corner spheres) and faces joined through a line gap come apart.
  bool split_freeform = true;
  //! A face joins a growing part when it lies within max(3·RMS of the part's fit, this) ē of
  //! the part's primitive... 0.05 ē: above the chord error of blends of ≥ 4 ē radius.
  double split_tolerance = 0.05;
  //! ... and its normal is within this of the primitive's normal, degrees. 20.
  double split_normal_deg = 20.0;
  //! Faces in the seed patch whose fit starts a part (≥ 8). 48 ≈ a disc of radius 3 ē.
  int split_patch_faces = 48;
  //! At most this many parts per split region (≥ 1). 64.
  int split_max_parts = 64;
  //! The split stops once its best part explains less than this share of the region's area
  //! still left, in [0, 1): the rest is freeform, not primitives, and cutting it into pieces of
  //! 1–3 % costs most of a 3.3M-face run (the sample part's freeform core). 0.05.
  double split_min_share = 0.05;
  //! Touching regions of one type merge when their union fits that type within
  //! fit.complexity_factor × the worse RMS (+ fit.complexity_slack): one surface cut by a
  //! spurious line, or split in two, becomes one region again.
  bool merge_same_surface = true;
  //! Primitive fitting (tolerances in ē).
  FitParams fit;
};

//! Which kind of line separates two regions along their shared boundary.
enum class Across : std::uint8_t { none = 0, c0 = 1, c1 = 2 };
const char* to_string(Across a);

struct RegionNeighbour {
  int region = 0;
  Across across = Across::none;  //!< the line kind along most of the shared boundary
  double length = 0.0;           //!< shared boundary length, model units
};

struct Fillet {
  double radius = 0.0;                 //!< cylinder r or torus minor r, model units
  std::array<int, 2> between{-1, -1};  //!< the two blended regions (longest C1 boundaries)
};

struct Chamfer {
  double width = 0.0;                  //!< model units
  std::array<int, 2> between{-1, -1};  //!< the two regions across its C0 lines
};

struct Region {
  int id = 0;
  PrimitiveFit fit;        //!< fit.primitive.type is the region's type
  double area = 0.0;       //!< model units²
  std::size_t n_faces = 0;
  std::vector<RegionNeighbour> neighbours;  //!< sorted by region id
  std::optional<Fillet> fillet;
  std::optional<Chamfer> chamfer;
};

struct SegmentationResult {
  std::vector<std::int32_t> face_region;  //!< #F, region id per face (every face has one)
  std::vector<Region> regions;            //!< indexed by id; ids ordered by first face
  std::size_t n_band_faces = 0;           //!< faces within band_width of a line
  std::size_t n_slivers_merged = 0;       //!< regions below min_region_area dissolved
  std::size_t n_gaps_closed = 0;          //!< line-end extensions that met another line
  std::size_t n_regions_split = 0;        //!< freeform regions split by primitive growing
  std::size_t n_regions_merged = 0;       //!< merges of touching regions on one surface
};

//! What segment_regions() reads of the mesh alone, whatever the lines: the face areas and the
//! adjacency across manifold edges (3·#F, the other face of each edge, −1 at a boundary or a
//! non-manifold edge). extract() builds it while the lines are traced, a serial stage that
//! leaves the other cores idle.
struct SegmentationMesh {
  FaceGeometry areas;                  //!< areas only
  std::vector<std::int32_t> adjacency;  //!< 3·#F
};
SegmentationMesh prepare_segmentation(const TriMesh& mesh);

//! \brief Segments \p mesh along \p lines (any continuity; points on or near the surface).
//! Without lines every connected component is one region. Parallel (TBB) and deterministic.
//! \param prepared prepare_segmentation() of this mesh, or null (built here).
//! \throw InvalidInput on parameters out of range.
SegmentationResult segment_regions(const TriMesh& mesh, const std::vector<FeatureLine>& lines,
                                   const SegmentationParams& params = {},
                                   const SegmentationMesh* prepared = nullptr);

//! A distinct colour per region (golden-ratio hues); fillets in a family of oranges, chamfers
//! in violets, so that blends stand out from the faces they join.
std::array<std::uint8_t, 3> region_colour(const Region& region);

//! The "featurelines.regions/1" document (docs/formats.md): regions with type, params, rms,
//! area, faces, neighbours, fillet, chamfer; and face_region.
std::string regions_json_string(const SegmentationResult& result, const TriMesh& mesh,
                                const SegmentationParams& params, const std::string& input);
//! Writes regions_json_string() atomically.
void write_regions_json(const std::filesystem::path& path, const SegmentationResult& result,
                        const TriMesh& mesh, const SegmentationParams& params,
                        const std::string& input);

//! What a regions file holds that scoring needs (read back by `featurelines evaluate`).
struct RegionsFile {
  std::vector<std::int32_t> face_region;
  std::vector<Region> regions;  //!< id, fit.primitive, fit.rms, area, n_faces, fillet, chamfer
};
//! The same from a result in memory (what read_regions_json gives back for its file).
inline RegionsFile to_regions_file(const SegmentationResult& r) { return {r.face_region, r.regions}; }
//! \throw InvalidInput / IoError.
RegionsFile read_regions_json(const std::filesystem::path& path);

}  // namespace fl
