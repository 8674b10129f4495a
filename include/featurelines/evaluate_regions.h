#pragma once
//! \file evaluate_regions.h
//! \brief Scores a segmentation (regions.json) against truth faces (the generator's truth file
//! "faces"): purity, completeness, type accuracy, radius errors (`featurelines evaluate
//! --regions`). Every share is area-weighted.
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "featurelines/primitive.h"
#include "featurelines/segmentation.h"

namespace fl {

//! How one truth face was recovered.
struct TruthFaceScore {
  int truth_id = 0;
  PrimitiveType truth_type = PrimitiveType::freeform;
  int region = -1;             //!< the extracted region holding most of its area
  double share = 0.0;          //!< that region's share of the truth face's area
  PrimitiveType region_type = PrimitiveType::freeform;
  double radius_error = -1.0;  //!< |r − r_true| / r_true when both have a radius; else −1
  bool fillet = false;         //!< a truth fillet
  bool fillet_found = false;   //!< ... and its region is reported as a fillet
  double fillet_radius_error = -1.0;  //!< relative, when fillet_found; else −1
};

struct RegionEvaluation {
  std::size_t n_truth_faces = 0, n_regions = 0;
  //! Σ over extracted regions of the area of their majority truth face / total area.
  double purity = 0.0;
  //! Σ over truth faces of the area in their majority extracted region / total area.
  double completeness = 0.0;
  //! Share of the truth area (of plane, cylinder, cone, sphere, torus faces) whose majority
  //! region has the truth face's type.
  double type_accuracy = 0.0;
  //! Relative radius errors of cylinder, sphere and torus (major and minor) truth faces whose
  //! majority region has the same type: median and worst; NaN when there is none.
  double radius_error_median = 0.0, radius_error_max = 0.0;
  std::size_t n_radius = 0;
  //! Truth fillets found as fillets, and the relative error of their radius (median, worst).
  std::size_t n_fillets = 0, n_fillets_found = 0;
  double fillet_radius_error_median = 0.0, fillet_radius_error_max = 0.0;
  std::vector<TruthFaceScore> per_face;  //!< in the order of the truth faces
};

//! \brief Scores \p regions against the truth. \param truth_face_region #F truth face ids,
//! \param face_area #F triangle areas (or all 1 for face-count weights).
//! \throw InvalidInput when the face counts disagree or an id is out of range.
RegionEvaluation evaluate_regions(const std::vector<std::int32_t>& truth_face_region,
                                  const std::vector<TruthFace>& truth_faces,
                                  const RegionsFile& regions, const std::vector<double>& face_area);

//! Truth faces of an ABC model (Koch et al. 2019) from its features_*.yml: one truth face per
//! YAML surface (id = its position), the type and parameters of planes, cylinders, cones,
//! spheres and tori (BSpline, Revolution, Extrusion, Other → freeform), its face_indices.
//! ABC does not mark fillets: every cylinder and torus is marked a fillet candidate
//! (fillet_radius = r, resp. the minor r), so that regions reported as fillets are scored
//! against the radius of the surface they lie on.
struct AbcTruthFaces {
  std::vector<std::int32_t> face_truth;  //!< #F, the truth face id (faces in no surface: the
                                         //!< extra freeform face id = number of surfaces)
  std::vector<TruthFace> faces;          //!< the surfaces, then that extra face
  //! #F weights: 1 on faces of analytic surfaces, 0 elsewhere (the issue scores purity and
  //! completeness over planes, cylinders, cones, spheres and tori); multiply by the areas.
  std::vector<double> analytic;
};
//! \throw InvalidInput on malformed YAML or a file without 'surfaces'.
AbcTruthFaces abc_truth_faces(std::string_view yaml_text, std::size_t n_faces, const std::string& name);

//! The result as JSON ("featurelines.region_evaluation/1"; NaN as null).
std::string region_evaluation_json(const RegionEvaluation& e);
//! A few lines of text for the terminal.
std::string region_evaluation_text(const RegionEvaluation& e);

}  // namespace fl
