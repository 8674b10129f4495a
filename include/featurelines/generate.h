#pragma once
//! \file generate.h
//! \brief Analytic test shapes and CAD-like parts with exactly known feature curves (pmp's
//! `shapes.h` idea): they serve the tests, the CLI (`featurelines generate`) and the benchmarks.
//! Every mesh is plain arrays, counter-clockwise seen from outside (outward normals).
//! See docs/generator.md for every shape, its exact curves and the truth file format.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "featurelines/lines.h"
#include "featurelines/primitive.h"

namespace fl {

//! A generated mesh together with everything that is known about it exactly.
struct GeneratedMesh {
  std::string name;                      //!< "torus", "rounded-box", ...
  std::vector<double> positions;         //!< 3·#V
  std::vector<std::uint32_t> triangles;  //!< 3·#F, outward
  std::vector<FeatureLine> truth;        //!< exact feature curves; empty for smooth shapes
  //! Exact mean curvature H = (k1 + k2)/2 (+ = convex) and Gaussian curvature K per vertex
  //! where known (plane, sphere, cylinder, torus); empty otherwise.
  std::vector<double> mean_curvature, gaussian_curvature;
  double mean_edge_length = 0.0;  //!< ē of the clean mesh (before add_noise)
  bool closed = false;            //!< a closed manifold surface (every edge in two faces)
  int euler_characteristic = 0;   //!< V − E + F of the exact topology (2 sphere, 0 torus/tube)
  double exact_volume = 0.0;      //!< enclosed volume of the exact surface (closed shapes only)
  //! Unsigned distance from a point to the exact (analytic) surface; for tests and checks.
  std::function<double(const Eigen::Vector3d&)> surface_distance;
  //! The exact part's faces (CAD faces: planes, cylinders, fillet tori, ...) and, per mesh
  //! triangle, the id of the face its centroid lies on (#F; empty when not known). Irregular
  //! tessellations have triangles that straddle two faces: they go by their centroid.
  std::vector<TruthFace> faces;
  std::vector<std::int32_t> face_truth;

  std::size_t n_vertices() const { return positions.size() / 3; }
  std::size_t n_faces() const { return triangles.size() / 3; }
};

// ---------------------------------------------------------------------------------------------
// Simple analytic shapes
// ---------------------------------------------------------------------------------------------

//! \brief Flat square grid in the plane z = 0, centred on the origin, open boundary, normal +z.
//! \param n cells per side (≥ 1): (n+1)² vertices, 2n² faces. \param size side length (> 0).
//! H = K = 0 at every vertex. \throw InvalidInput on a bad parameter.
GeneratedMesh generate_plane(int n, double size);

//! \brief Icosphere centred on the origin: the icosahedron, each subdivision splitting every
//! triangle in four, new vertices projected onto the sphere. 20·4^s faces.
//! \param radius > 0. \param subdivisions 0..8. H = 1/r, K = 1/r².
GeneratedMesh generate_sphere(double radius, int subdivisions);

//! \brief Open tube (no caps, two boundary loops) of axis z, z ∈ [−h/2, h/2].
//! Vertex (i, j) = (r cos 2πi/n_around, r sin 2πi/n_around, −h/2 + h j/n_along), index
//! j·n_around + i; quads split along (i,j)–(i+1,j+1). H = 1/(2r), K = 0.
//! \param n_around ≥ 3 \param n_along ≥ 1 (rows of cells).
GeneratedMesh generate_cylinder(double radius, double height, int n_around, int n_along);

//! The Table-2 torus of the paper (§4.1).
struct TorusParams {
  double major = 2.0;  //!< R, distance from the axis to the tube centre (> minor)
  double minor = 1.0;  //!< r, tube radius (> 0)
  int nu = 96;         //!< samples around the axis (u), ≥ 3
  int nv = 48;         //!< samples around the tube (v), ≥ 3
};

//! \brief Torus: vertex (i, j), index i·nv + j, at u = 2πi/nu, v = 2πj/nv, position
//! ((R + r cos v) cos u, (R + r cos v) sin u, r sin v); each quad split along the
//! (i,j)–(i+1,j+1) diagonal; outward normals. K = cos v / (r(R + r cos v)),
//! H = (R + 2r cos v) / (2r(R + r cos v)).
GeneratedMesh generate_torus(const TorusParams& params = {});

//! \brief Closed axis-aligned cube [−size/2, size/2]³, each face an n×n grid, vertices shared
//! along edges. truth: its 12 edges (sharp, C0, convex). \param n_per_edge ≥ 1.
GeneratedMesh generate_cube(double size, int n_per_edge);

//! Turns the mesh inside out: reverses every triangle, negates H, swaps convex ↔ concave in
//! the truth kinds (inflection stays). Positions are unchanged.
void flip_orientation(GeneratedMesh& mesh);

//! \brief Moves every vertex by L·u, u uniform on the unit sphere, L uniform in [0, F·ē]
//! (ē = mesh.mean_edge_length, the clean mesh's). Deterministic for a seed on every platform:
//! std::mt19937_64 with our own conversion to doubles. mean_edge_length is left unchanged.
//! \param fraction F ≥ 0 (0 = no-op).
void add_noise(GeneratedMesh& mesh, double fraction, std::uint64_t seed);

//! \brief Impulsive noise: moves round(share·#V) distinct vertices, chosen by \p seed, by exactly
//! distance·ē in a uniform direction (the outliers of a scan: a few samples far off the surface).
//! \param share in [0, 1]; \param distance ≥ 0 in ē. Deterministic as add_noise().
void add_outliers(GeneratedMesh& mesh, double share, double distance, std::uint64_t seed);

// ---------------------------------------------------------------------------------------------
// CAD-like parts with exact feature curves
// ---------------------------------------------------------------------------------------------

//! How part meshes are laid out relative to their feature curves.
enum class Tessellation : std::uint8_t {
  aligned,   //!< like CAD output: vertices on every truth curve, mesh edges along it
  irregular  //!< like a scan: smooth (C1) curves cross triangles; vertices jittered in the
             //!< parameter domain and put back on the exact surface. C0 edges keep their
             //!< vertices (a sharp edge needs them) but these are jittered along the edge.
};
const char* to_string(Tessellation t);
Tessellation tessellation_from_string(const std::string& s);  //!< throws InvalidInput

struct PartParams {
  Tessellation tess = Tessellation::aligned;
  //! Target samples per unit length on the part (parts are a few units across): the target
  //! edge length is 1/resolution. Range 2..200; 8 ≈ 3K faces, 16 ≈ 12K, 48 ≈ 100K.
  double resolution = 16.0;
  std::uint64_t seed = 1;  //!< jitter of the irregular mode
};

//! Names accepted by generate_part: "cube", "rounded-box", "inflection", "revolved", "sample".
std::vector<std::string> part_names();

//! \brief Builds the named part with its exact truth curves (docs/generator.md). Closed,
//! manifold, outward. \throw InvalidInput for an unknown name or a parameter out of range.
GeneratedMesh generate_part(const std::string& name, const PartParams& params = {});

// ---------------------------------------------------------------------------------------------
// Helpers shared with the tests and the CLI
// ---------------------------------------------------------------------------------------------

//! Mean length of the unique (undirected) edges.
double mean_edge_length(const std::vector<double>& positions,
                        const std::vector<std::uint32_t>& triangles);

//! Signed enclosed volume by the divergence theorem (positive for outward closed meshes).
double enclosed_volume(const std::vector<double>& positions,
                       const std::vector<std::uint32_t>& triangles);

//! The truth file contents of a generated mesh (curves, ē, exact H/K when known).
TruthFile truth_file(const GeneratedMesh& mesh, const std::string& source);

}  // namespace fl
