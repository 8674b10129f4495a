#pragma once
//! \file normal_tensor.h
//! \brief The per-vertex normal tensor of the paper's Eq. (1) and its eigen-decomposition.
#include <cstdint>
#include <span>
#include <vector>

#include "featurelines/mesh.h"

namespace fl {

//! Symmetric 3×3 tensors stored as 6 doubles per vertex: a00 a01 a02 a11 a12 a22.
inline constexpr int kTensorStride = 6;

//! Output of normal_tensors().
struct NormalTensorResult {
  //! 6·#V. A_n = Σ_f w_f N_f N_fᵀ / Σ_f w_f over the faces around V_n (Eq. 1), with Nelson
  //! Max's weights w_f = sin(α_f) / (|e_a|·|e_b|) (α_f the corner angle at V_n, e_a, e_b the two
  //! edges leaving V_n in f). Normalised so that trace(A_n) = 1. Zero for isolated vertices.
  std::vector<double> tensors;
  //! 3·#V unit vertex normals Σ_f w_f N_f (Max's normal): the face orientation that E1 is made
  //! to agree with. Zero for isolated vertices.
  std::vector<double> orientation;
};

//! \brief Eq. (1): normal tensors with Max's weights. Parallel over vertices.
//! \param face_normals 3·#F unit face normals (FaceGeometry::normals, or denoised ones).
NormalTensorResult normal_tensors(const TriMesh& mesh, const std::vector<double>& face_normals);


//! Eigen-decomposition of the tensors: σ1 ≥ σ2 ≥ σ3 and E1, E2, E3 (3·#V each).
//! E1 is flipped to agree with the orientation normal; E3 = E1 × E2 (right-handed frame).
struct TensorFrames {
  std::vector<double> sigma;  //!< 3·#V
  std::vector<double> e1, e2, e3;
};

//! \brief Decomposes every tensor with Eigen's SelfAdjointEigenSolver. Parallel over vertices.
//! \param orientation 3·#V normals used only for the sign of E1 (NormalTensorResult::orientation).
TensorFrames decompose_tensors(const std::vector<double>& tensors,
                               const std::vector<double>& orientation);

//! \brief TensorFrames::sigma alone (3·#V, σ1 ≥ σ2 ≥ σ3), without the eigenvectors: all that
//! Eq. (2) needs. Closed form: equal to decompose_tensors()'s σ up to rounding for distinct
//! eigenvalues, within ~1e-8 of the trace at repeated ones. Parallel over vertices.
std::vector<double> tensor_eigenvalues(const std::vector<double>& tensors);

//! \brief decompose_tensors() on the listed vertices only, compactly: entry i of the result
//! (3 values per array) belongs to vertices[i] and equals the whole decomposition's entry
//! vertices[i]. Parallel over the list.
TensorFrames decompose_tensors(const std::vector<double>& tensors,
                               const std::vector<double>& orientation,
                               std::span<const std::uint32_t> vertices);

//! \brief decompose_tensors(normal_tensors(mesh, face_geometry(mesh).normals).tensors,
//! orientation, vertices), the same values, without the whole mesh's tensors: each listed
//! vertex's Eq. (1) tensor is computed from its faces' normals there. The noisy path reads the
//! unsmoothed tensors only around the C1 points (localisation_min_raw); keeping them all for
//! that would hold 6·#V doubles (80 MB at 1.66M vertices) through the smoothing and detection.
TensorFrames unsmoothed_frames(const TriMesh& mesh, const std::vector<double>& orientation,
                               std::span<const std::uint32_t> vertices);

}  // namespace fl
