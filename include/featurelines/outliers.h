#pragma once
//! \file outliers.h
//! \brief Impulsive noise: vertices far off the surface their neighbours describe (a scan's
//! stray samples). Each would turn its faces by more than φ and make a little closed "crease"
//! line; extract() moves them back onto their neighbours' surface before any stage runs
//! (outputs keep the input's positions).
//!
//! The test at a vertex v asks every neighbour u where the surface is *without v*: u's normal
//! from its faces that do not contain v, and the plane through u with that normal. A real
//! corner, crease, cone apex or fillet lies in (or within rounding of) those planes, since the
//! neighbours' own faces run up to it; an outlier lies off them by its displacement. Outliers
//! moved mostly along the surface fold faces over (a face of v facing away from the mean of its
//! neighbours' normals); the vertex whose folded faces all unfold when it moves to its
//! neighbours' centroid is the outlier (its neighbours share some folded faces, but moving
//! them does not unfold those). Two outliers side by side that both fold are tested together.
//! A vertex lying in the plane of two pairs of its own faces, or near two of its neighbours, is
//! no outlier: CAD sliver fans break the neighbours'-planes assumption (docs/method.md).
#include <cstdint>
#include <vector>

#include "featurelines/mesh.h"

namespace fl {

struct OutlierParams {
  //! A vertex whose median distance to its neighbours' planes exceeds this (ē) is an outlier;
  //! 0 = off. 1.5 ē: noise of 0.5 ē keeps the medians below 0.6 ē; an outlier displaced by
  //! 3 ē in a random direction is off by more than 1.5 ē with probability 1/2 and folds its
  //! faces over otherwise.
  double distance = 1.5;
};

struct OutlierResult {
  std::vector<std::uint32_t> vertices;  //!< the outliers, ascending
  std::vector<double> repaired;         //!< 3 per outlier: its neighbours' centroid
};

//! \brief Finds the outliers of \p mesh and where they belong: the centroid of their neighbours
//! (neighbours that are outliers themselves left out). Deterministic, parallel.
OutlierResult find_outliers(const TriMesh& mesh, const OutlierParams& params = {});

}  // namespace fl
