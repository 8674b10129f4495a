#pragma once
//! \file abc_truth.h
//! \brief Truth curves for ABC models (Koch et al., CVPR 2019): the B-rep curves of a
//! `features_*.yml` turned into truth curves with a continuity, cause and kind, judged from the
//! two sides' surfaces (`featurelines abc-truth`, `featurelines bench abc`). The rules are in
//! docs/generator.md, "ABC models".
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "featurelines/lines.h"
#include "featurelines/mesh.h"

namespace fl {

struct AbcTruthParams {
  //! A curve is sharp (C0) where the two sides' surface normals differ by at least this angle
  //! (degrees, median over the curve's vertices). 15° = the lower end of the shallow creases
  //! (chamfers, drafts) that a CAD user calls edges (issue 12).
  double sharp_angle_deg = 15.0;
  //! Below this angle (degrees) the sides are tangent-continuous and the curve is judged by the
  //! two sides' curvatures (C1: gap / orthogonal / sign, or no feature). Between the two
  //! angles the crease is faint: optional (neither required nor an error).
  double tangent_angle_deg = 3.0;
  //! C1 gap: the sides' |k1| differ by more than this ratio (the detector's e, default 2).
  double gap_ratio = 2.0;
  //! |k| below this, in 1/ē, counts as flat (the detector's automatic floor ranges over
  //! 0.01–0.03/ē; a side flatter than that cannot be told from a plane by any estimate).
  double flat_curvature = 0.01;
  //! C2: the sides' dominant directions differ by more than this angle (degrees).
  double orthogonal_angle_deg = 45.0;
  //! C2 needs both sides clearly anisotropic, |k2| ≤ anisotropy·|k1| (the detector's default).
  double anisotropy = 0.7;
  //! A C1 gap curve where, at most of its edges, the curved side's face reaches across the
  //! blend (its third vertex lies on the blend's other boundary: no mesh vertex inside the
  //! blend) is optional ("blend one facet across"): the mesh there is a strip of flat faces
  //! between two creases, a chamfer, and no vertex carries the blend's curvature
  //! (docs/generator.md). False = the old rule (such curves required C1).
  bool one_facet_blends_optional = true;
};

//! One truth curve and what it was judged from.
struct AbcCurve {
  FeatureLine line;       //!< points = the mesh vertices of the curve's vert_indices
  bool optional = false;  //!< not required (recall) but not an error either (precision)
  std::string abc_type;   //!< the YAML curve type (Line, Circle, BSpline, ...)
  bool abc_sharp = false; //!< the YAML "sharp" flag (reported, not used)
  double angle_deg = 0.0; //!< median angle between the two sides' normals
  std::string reason;     //!< why optional (e.g. "faint crease", "no feature", "boundary")
};

struct AbcTruthResult {
  std::vector<AbcCurve> curves;  //!< kept curves in YAML order (seams and unusable ones dropped)
  std::size_t n_yaml_curves = 0;
  std::size_t n_seams = 0;       //!< same surface on both sides: dropped
  std::size_t n_unusable = 0;    //!< indices out of range, fewer than two vertices, not mesh edges
  std::size_t n_sharp = 0, n_c1 = 0, n_optional = 0;
  std::size_t n_sharp_disagree = 0;  //!< required curves whose YAML "sharp" flag says otherwise
};

//! \brief Judges every curve of an ABC feature file against its mesh.
//! \param positions 3·#V, the obj's vertices in file order (vertex i = YAML index i).
//! \param triangles 3·#F, the obj's faces in file order (face i = YAML face index i; an ABC
//!   trimesh has triangles only).
//! \param corner_normals 3·(3·#F): the obj's `vn` normal of each triangle corner (ABC writes the
//!   adjacent surface's exact normal there), or empty to use the face normals.
//! \param yaml_text the features file; \p name is used in error messages.
//! \param mean_edge_length ē (> 0) of the mesh, the unit of flat_curvature.
//! \throw InvalidInput on malformed YAML or a file that is not an ABC feature file.
AbcTruthResult abc_truth(const std::vector<double>& positions, const std::vector<std::uint32_t>& triangles,
                         const std::vector<double>& corner_normals, std::string_view yaml_text,
                         const std::string& name, double mean_edge_length, const AbcTruthParams& params = {});

//! The per-corner `vn` normals of an obj's faces in file order (3 per triangle corner, after
//! the same fan split as read_mesh()), or empty if a face corner has no normal. Negative
//! (relative) indices are resolved. \throw InvalidInput on malformed normal records.
std::vector<double> obj_corner_normals(std::string_view obj_text, const std::string& name);

//! The truth file: required curves with their cause, optional curves with "optional": true
//! (featurelines.truth/1; `evaluate` reads both alike, `bench abc` keeps them apart).
std::string abc_truth_json(const AbcTruthResult& truth, double mean_edge_length, const std::string& source);

//! An ABC model pair read from disk: the mesh (built as `extract` builds it) and its truth.
struct AbcModel {
  TriMesh mesh;
  AbcTruthResult truth;
};
//! Reads MESH.obj (read_mesh's OBJ reader, plus its `vn` corner normals) and FEATURES.yml.
//! \throw InvalidInput / IoError.
AbcModel load_abc_model(const std::filesystem::path& obj, const std::filesystem::path& yml,
                        const AbcTruthParams& params = {});

}  // namespace fl
