// Segmentation into regions on generated parts with known truth faces: first with the exact
// truth curves as lines (the segmentation alone), then end to end after extract().
#include "featurelines/segmentation.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>
#include <unistd.h>

#include <map>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <nlohmann/json.hpp>
#include <cstdlib>
#include <string>

#include "featurelines/abc_truth.h"
#include "featurelines/errors.h"
#include "featurelines/evaluate_regions.h"
#include "featurelines/generate.h"
#include "featurelines/io.h"
#include "featurelines/pipeline.h"
#include "test_util.h"

namespace {

using fl::PrimitiveType;

fl::RegionEvaluation score(const fl::GeneratedMesh& g, const fl::TriMesh& mesh,
                           const fl::SegmentationResult& seg) {
  return fl::evaluate_regions(g.face_truth, g.faces, fl::to_regions_file(seg),
                              fl::face_geometry(mesh).areas);
}

// Cut every open truth curve short by `cut` at both ends (the gaps tracing leaves at corners).
std::vector<fl::FeatureLine> shortened(const std::vector<fl::FeatureLine>& lines, double cut) {
  std::vector<fl::FeatureLine> out;
  for (fl::FeatureLine l : lines) {
    if (!l.closed) {
      std::vector<Eigen::Vector3d> kept;
      for (const auto& p : l.points)
        if ((p - l.points.front()).norm() > cut && (p - l.points.back()).norm() > cut) kept.push_back(p);
      l.points = kept;
    }
    out.push_back(l);
  }
  return out;
}

TEST(Segmentation, CubeFromTruthLinesHasSixPlanes) {
  const fl::GeneratedMesh g = fl::generate_part("cube");
  const fl::TriMesh mesh = fl::test::mesh_of(g);
  const fl::SegmentationResult seg = fl::segment_regions(mesh, g.truth);
  ASSERT_EQ(seg.regions.size(), 6u);
  for (const auto& r : seg.regions) {
    EXPECT_EQ(r.fit.primitive.type, PrimitiveType::plane);
    EXPECT_NEAR(r.area, 4.0, 1e-9);
    EXPECT_LT(r.fit.rms, 1e-9);
    ASSERT_EQ(r.neighbours.size(), 4u);  // a cube face touches four others, across C0 edges
    for (const auto& n : r.neighbours) EXPECT_EQ(n.across, fl::Across::c0);
    EXPECT_FALSE(r.fillet || r.chamfer);
  }
  const fl::RegionEvaluation e = score(g, mesh, seg);
  EXPECT_DOUBLE_EQ(e.purity, 1.0);
  EXPECT_DOUBLE_EQ(e.completeness, 1.0);
  EXPECT_DOUBLE_EQ(e.type_accuracy, 1.0);
}

// prepare_segmentation(): the adjacency across manifold edges, and a segmentation given it is
// the one made without it.
TEST(Segmentation, PreparedMeshInputsGiveTheSameSegmentation) {
  const fl::GeneratedMesh g = fl::generate_part("rounded-box");
  const fl::TriMesh mesh = fl::test::mesh_of(g);
  const fl::SegmentationMesh prepared = fl::prepare_segmentation(mesh);
  ASSERT_EQ(prepared.adjacency.size(), 3 * mesh.n_faces());
  for (std::size_t f = 0; f < mesh.n_faces(); ++f)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t g2 = prepared.adjacency[3 * f + k];
      ASSERT_GE(g2, 0);  // closed and manifold: every edge has its other face
      // ... which holds the edge's two corners.
      const std::uint32_t a = mesh.corner(f, k), b = mesh.corner(f, (k + 1) % 3);
      int shared = 0;
      for (int j = 0; j < 3; ++j) shared += mesh.corner(std::size_t(g2), j) == a || mesh.corner(std::size_t(g2), j) == b;
      EXPECT_EQ(shared, 2);
    }
  const fl::SegmentationResult own = fl::segment_regions(mesh, g.truth);
  const fl::SegmentationResult given = fl::segment_regions(mesh, g.truth, {}, &prepared);
  EXPECT_EQ(given.face_region, own.face_region);
  ASSERT_EQ(given.regions.size(), own.regions.size());
  for (std::size_t i = 0; i < own.regions.size(); ++i) {
    EXPECT_EQ(given.regions[i].fit.primitive.type, own.regions[i].fit.primitive.type);
    EXPECT_EQ(given.regions[i].fit.rms, own.regions[i].fit.rms);
  }
}

// The same cube at 1e-30 (inside build_mesh's scale limits): the same six planes. The gap
// rays' sampling had an absolute tolerance and ran out of memory at this scale.
TEST(Segmentation, CubeAtATinyScaleHasSixPlanes) {
  fl::GeneratedMesh g = fl::generate_part("cube");
  for (double& x : g.positions) x *= 1e-30;
  for (auto& l : g.truth)
    for (auto& p : l.points) p *= 1e-30;
  const fl::TriMesh mesh = fl::test::mesh_of(g);
  const fl::SegmentationResult seg = fl::segment_regions(mesh, g.truth);
  ASSERT_EQ(seg.regions.size(), 6u);
  for (const auto& r : seg.regions) {
    EXPECT_EQ(r.fit.primitive.type, PrimitiveType::plane);
    EXPECT_NEAR(r.area, 4.0e-60, 1e-69);
  }
}

// Lines that stop 2.5 ē short of the corners: without gap closing and splitting the faces
// leak into each other at the corners; either the extensions or the split alone separate them.
TEST(Segmentation, GapClosingStopsLeaksAtCorners) {
  const fl::GeneratedMesh g = fl::generate_part("cube");
  const fl::TriMesh mesh = fl::test::mesh_of(g);
  const auto lines = shortened(g.truth, 2.5 * mesh.mean_edge_length);
  fl::SegmentationParams off;
  off.gap_close = 0;
  off.split_freeform = false;
  EXPECT_EQ(fl::segment_regions(mesh, lines, off).regions.size(), 1u);
  off.split_freeform = true;  // the leaked region fits no primitive: split into the six planes
  const fl::SegmentationResult split = fl::segment_regions(mesh, lines, off);
  EXPECT_EQ(split.regions.size(), 6u);
  EXPECT_GT(score(g, mesh, split).purity, 0.97);
  fl::SegmentationParams no_split;
  no_split.split_freeform = false;
  const fl::SegmentationResult seg = fl::segment_regions(mesh, lines, no_split);
  EXPECT_EQ(seg.n_gaps_closed, 24u);  // both ends of the 12 edges
  ASSERT_EQ(seg.regions.size(), 6u);
  EXPECT_GT(score(g, mesh, seg).purity, 0.99);
}

// The flanged ring: nine faces, two of them fillets of known radius between known faces.
TEST(Segmentation, RevolvedFromTruthLinesFindsFacesAndFillets) {
  const fl::GeneratedMesh g = fl::generate_part("revolved");
  const fl::TriMesh mesh = fl::test::mesh_of(g);
  const fl::SegmentationResult seg = fl::segment_regions(mesh, g.truth);
  ASSERT_EQ(seg.regions.size(), 9u);
  const fl::RegionEvaluation e = score(g, mesh, seg);
  EXPECT_GT(e.purity, 0.99);
  EXPECT_GT(e.completeness, 0.99);
  EXPECT_DOUBLE_EQ(e.type_accuracy, 1.0);
  EXPECT_LT(e.radius_error_max, 0.01);
  EXPECT_EQ(e.n_fillets, 2u);
  EXPECT_EQ(e.n_fillets_found, 2u);
  EXPECT_LT(e.fillet_radius_error_max, 0.01);
  // The round r 0.2 blends the flange rim (truth 1) and the flange top (truth 3).
  const fl::TruthFaceScore& round = e.per_face[2];
  const fl::Region& r = seg.regions[round.region];
  ASSERT_TRUE(r.fillet);
  const std::set<int> between{r.fillet->between[0], r.fillet->between[1]};
  EXPECT_EQ(between, (std::set<int>{e.per_face[1].region, e.per_face[3].region}));
  std::size_t fillets = 0;
  for (const auto& reg : seg.regions) fillets += reg.fillet.has_value();
  EXPECT_EQ(fillets, 2u);  // no other region is mistaken for one
}

// A prism along y whose square profile (2 × 2) has one corner cut by a 45° chamfer of leg c:
// five planar strips (open ends), the C0 lines along its five profile corners. Aligned grid
// of spacing h, so every line runs on mesh edges.
struct ChamferPrism {
  fl::TriMesh mesh;
  std::vector<fl::FeatureLine> lines;
};
ChamferPrism chamfer_prism(double c, double h = 0.05, double length = 3.0) {
  const std::vector<Eigen::Vector2d> corners{{-1, -1}, {1, -1}, {1, 1 - c}, {1 - c, 1}, {-1, 1}};
  std::vector<Eigen::Vector2d> ring;
  std::vector<std::size_t> corner_at;
  for (std::size_t i = 0; i < corners.size(); ++i) {
    const Eigen::Vector2d a = corners[i], b = corners[(i + 1) % corners.size()];
    const int n = std::max(2, static_cast<int>(std::lround((b - a).norm() / h)));
    corner_at.push_back(ring.size());
    for (int k = 0; k < n; ++k) ring.push_back(a + (b - a) * (double(k) / n));
  }
  const auto m = static_cast<int>(std::lround(length / h));
  const std::size_t N = ring.size();
  std::vector<double> pos;
  std::vector<std::uint32_t> tri;
  for (int j = 0; j <= m; ++j)
    for (const auto& q : ring) pos.insert(pos.end(), {q.x(), length * j / m, q.y()});
  for (int j = 0; j < m; ++j)
    for (std::size_t k = 0; k < N; ++k) {
      const auto a = static_cast<std::uint32_t>(j * N + k), b = static_cast<std::uint32_t>(j * N + (k + 1) % N);
      const auto c2 = static_cast<std::uint32_t>(b + N), d = static_cast<std::uint32_t>(a + N);
      tri.insert(tri.end(), {a, b, c2, a, c2, d});
    }
  ChamferPrism out;
  out.mesh = fl::build_mesh(pos, tri);
  for (std::size_t i = 0; i < corner_at.size(); ++i) {
    fl::FeatureLine l;
    l.id = static_cast<int>(i);
    l.c0 = true;
    for (int j = 0; j <= m; ++j) l.points.emplace_back(ring[corner_at[i]].x(), length * j / m, ring[corner_at[i]].y());
    out.lines.push_back(l);
  }
  return out;
}

// The chamfer is reported with its width (c·√2) and the two faces it joins; no other strip
// is one. With a turn range that excludes 45° it is a plain plane.
TEST(Segmentation, ChamferBetweenTwoSharpLinesHasItsWidth) {
  for (const double c : {0.3, 0.2}) {
    const ChamferPrism prism = chamfer_prism(c);
    const fl::SegmentationResult seg = fl::segment_regions(prism.mesh, prism.lines);
    ASSERT_EQ(seg.regions.size(), 5u) << c;
    const fl::Region* chamfer = nullptr;
    for (const auto& r : seg.regions) {
      EXPECT_EQ(r.fit.primitive.type, PrimitiveType::plane);
      EXPECT_FALSE(r.fillet);
      if (r.chamfer) {
        EXPECT_EQ(chamfer, nullptr) << "a second chamfer";
        chamfer = &r;
      }
    }
    ASSERT_NE(chamfer, nullptr) << c;
    EXPECT_NEAR(chamfer->chamfer->width, c * std::sqrt(2.0), 0.01 * c * std::sqrt(2.0)) << c;
    // The chamfer's normal is (1, 0, 1)/√2; it joins the side x = 1 and the top z = 1.
    EXPECT_NEAR(std::abs(chamfer->fit.primitive.axis.dot(Eigen::Vector3d(1, 0, 1).normalized())), 1.0, 1e-9);
    std::set<std::string> joined;
    for (const int b : chamfer->chamfer->between) {
      const Eigen::Vector3d n = seg.regions[b].fit.primitive.axis;
      joined.insert(std::abs(n.x()) > 0.99 ? "side" : std::abs(n.z()) > 0.99 ? "top" : "other");
    }
    EXPECT_EQ(joined, (std::set<std::string>{"side", "top"})) << c;
    fl::SegmentationParams steep;
    steep.chamfer_turn_deg = {50.0, 75.0};
    for (const auto& r : fl::segment_regions(prism.mesh, prism.lines, steep).regions) EXPECT_FALSE(r.chamfer);
  }
}

TEST(Segmentation, WithoutLinesEachComponentIsOneRegion) {
  const fl::GeneratedMesh g = fl::generate_sphere(2.0, 3);
  const fl::TriMesh mesh = fl::test::mesh_of(g);
  const fl::SegmentationResult seg = fl::segment_regions(mesh, {});
  ASSERT_EQ(seg.regions.size(), 1u);
  EXPECT_EQ(seg.regions[0].fit.primitive.type, PrimitiveType::sphere);
  EXPECT_NEAR(seg.regions[0].fit.primitive.radius, 2.0, 0.01 * 2.0);
  EXPECT_EQ(seg.n_band_faces, 0u);
}

TEST(Segmentation, RejectsBadParameters) {
  const fl::TriMesh mesh = fl::test::mesh_of(fl::generate_part("cube"));
  fl::SegmentationParams p;
  p.band_width = 0;
  EXPECT_THROW(fl::segment_regions(mesh, {}, p), fl::InvalidInput);
  p = {};
  p.sample_step = 1.0;  // ≥ 2·band_width: a line could slip between samples
  EXPECT_THROW(fl::segment_regions(mesh, {}, p), fl::InvalidInput);
}

// End to end: extract() then --segment on the aligned and irregular revolved part.
TEST(Segmentation, ExtractSegmentRevolved) {
  for (const auto tess : {fl::Tessellation::aligned, fl::Tessellation::irregular}) {
    fl::PartParams pp;
    pp.tess = tess;
    const fl::GeneratedMesh g = fl::generate_part("revolved", pp);
    const fl::TriMesh mesh = fl::test::mesh_of(g);
    fl::ExtractParams params;
    params.segment = true;
    const fl::ExtractResult r = fl::extract(mesh, params);
    ASSERT_EQ(r.segmentation.face_region.size(), mesh.n_faces());
    const fl::RegionEvaluation e = score(g, mesh, r.segmentation);
    EXPECT_GT(e.purity, 0.97) << fl::to_string(tess);
    EXPECT_GT(e.completeness, 0.97) << fl::to_string(tess);
    EXPECT_GT(e.type_accuracy, 0.95) << fl::to_string(tess);
    EXPECT_LT(e.radius_error_median, 0.01) << fl::to_string(tess);
  }
}

// The issue's targets on every generated part, end to end (extract --segment, resolution 16,
// seed 1; docs/accuracy.md). Clean: purity and completeness ≥ 0.97, type accuracy ≥ 0.95,
// radius error ≤ 1 % median and ≤ 3 % worst; noise 0.1 ē: purity and completeness ≥ 0.9,
// radius error ≤ 5 % median.
TEST(Segmentation, IssueTargetsOnGeneratedParts) {
  for (const char* part : {"cube", "rounded-box", "inflection", "revolved"})
    for (int mode = 0; mode < 3; ++mode) {
      fl::GeneratedMesh g;
      fl::ExtractParams params;
      if (mode < 2) {
        fl::PartParams pp;
        pp.tess = mode == 0 ? fl::Tessellation::aligned : fl::Tessellation::irregular;
        g = fl::generate_part(part, pp);
      } else {
        g = fl::test::noisy_part(part, 0.1, 1);
        params = fl::ExtractParams::noisy();
      }
      params.segment = true;
      const fl::TriMesh mesh = fl::test::mesh_of(g);
      const fl::RegionEvaluation e = score(g, mesh, fl::extract(mesh, params).segmentation);
      const std::string what = std::string(part) + (mode == 0 ? " aligned" : mode == 1 ? " irregular" : " noisy");
      const double floor = mode == 2 ? 0.9 : 0.97;
      EXPECT_GE(e.purity, floor) << what;
      EXPECT_GE(e.completeness, floor) << what;
      if (mode < 2) {
        EXPECT_GE(e.type_accuracy, 0.95) << what;
      }
      if (e.n_radius > 0) {
        EXPECT_LE(e.radius_error_median, mode == 2 ? 0.05 : 0.01) << what;
        if (mode < 2) {
          EXPECT_LE(e.radius_error_max, 0.03) << what;
        }
      }
    }
}

// At resolution 12 the rounded box's r = 0.3 rounds are 3.2 ē: many triangles straddle a
// tangent junction (wall–fillet, fillet–corner sphere), and the truth puts each on the side of
// its centroid. Decided by the mean distance of corners and centroid, 2.9–3.1 % of the area
// went to the wrong side (purity 0.969–0.973 over these seeds, below the 0.97 target); with
// the boundary faces moved to the side the signed square root of the gap gives (step 6b of
// segment_regions), 0.993–0.994.
TEST(Segmentation, TangentJunctionFacesGoToTheirCentroidsSide) {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    fl::PartParams pp;
    pp.tess = fl::Tessellation::irregular;
    pp.resolution = 12;
    pp.seed = seed;
    const fl::GeneratedMesh g = fl::generate_part("rounded-box", pp);
    const fl::TriMesh mesh = fl::test::mesh_of(g);
    fl::ExtractParams params;
    params.segment = true;
    const fl::RegionEvaluation e = score(g, mesh, fl::extract(mesh, params).segmentation);
    EXPECT_GE(e.purity, 0.985) << "seed " << seed;
    EXPECT_GE(e.completeness, 0.985) << "seed " << seed;
    EXPECT_GE(e.type_accuracy, 0.95) << "seed " << seed;
    EXPECT_LE(e.radius_error_max, 0.03) << "seed " << seed;
  }
}

// At resolution 12 the revolved part's flange wall is 2.2 ē high between its C0 edge and the
// round's C1 line, and its top plane 2.6 ē wide with a sign line along its middle and
// (irregular) only pieces of the line where the concave round begins: every face of both is
// within band_width of a line, so neither has a core, and their faces went to the rounds
// beside them (aligned: wall, round and half the plane in one freeform region, purity 0.902,
// type accuracy 0.83, 0 / 2 fillets; irregular: purity 0.942–0.946, worst radius 13 %). Step
// 6a of segment_regions makes such band faces, far from the primitive of the region they
// went to, regions of their own when they fit a primitive cleanly: the issue's targets hold.
TEST(Segmentation, NarrowSurfacesWithoutACoreBecomeRegions) {
  for (int mode = 0; mode < 4; ++mode) {
    fl::PartParams pp;
    pp.resolution = 12;
    pp.tess = mode == 0 ? fl::Tessellation::aligned : fl::Tessellation::irregular;
    pp.seed = static_cast<std::uint64_t>(std::max(mode, 1));
    const fl::GeneratedMesh g = fl::generate_part("revolved", pp);
    const fl::TriMesh mesh = fl::test::mesh_of(g);
    fl::ExtractParams params;
    params.segment = true;
    const fl::RegionEvaluation e = score(g, mesh, fl::extract(mesh, params).segmentation);
    const std::string what = mode == 0 ? "aligned" : "irregular seed " + std::to_string(mode);
    EXPECT_GE(e.purity, 0.97) << what;
    EXPECT_GE(e.completeness, 0.97) << what;
    EXPECT_GE(e.type_accuracy, 0.95) << what;
    EXPECT_LE(e.radius_error_median, 0.01) << what;
    EXPECT_LE(e.radius_error_max, 0.03) << what;
    EXPECT_EQ(e.n_fillets_found, 2u) << what;
  }
}

// The split evaluates its seeds in parallel waves and the merge its pairs, and fit_primitive
// may fit its types at once; each keeps what the one-at-a-time order gives, so the regions
// file is the same bytes for one, two and three threads (the rounded box: its blend network
// is split; the noisy revolved part: extract's own lines, with merges).
TEST(Segmentation, SameRegionsForAnyThreadCount) {
  std::size_t splits = 0, merges = 0;
  for (int mesh_case = 0; mesh_case < 2; ++mesh_case) {
    fl::PartParams pp;
    pp.tess = fl::Tessellation::irregular;
    pp.seed = 2;
    fl::GeneratedMesh g = fl::generate_part(mesh_case == 0 ? "rounded-box" : "revolved", pp);
    if (mesh_case == 1) fl::add_noise(g, 0.1, 2);
    const fl::TriMesh mesh = fl::test::mesh_of(g);
    std::vector<fl::FeatureLine> lines = g.truth;
    if (mesh_case == 1) {
      fl::ExtractParams params;
      lines = fl::extract(mesh, params).tracing.lines;
    }
    std::string first;
    for (const int threads : {1, 2, 3}) {
      tbb::global_control gc(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
      const fl::SegmentationResult seg = fl::segment_regions(mesh, lines);
      const std::string text = fl::regions_json_string(seg, mesh, {}, "test");
      if (threads == 1) {
        first = text;
        splits += seg.n_regions_split;
        merges += seg.n_regions_merged;
      } else {
        EXPECT_TRUE(text == first) << "case " << mesh_case << ", " << threads << " threads";
      }
    }
  }
  EXPECT_GE(splits, 1u);  // the waves ran
  EXPECT_GE(merges, 1u);
}

// The rounded box's corner spheres have no line around them: the split grows them after the
// edge cylinders, which ran on into each sphere while it stayed within their growth tolerance
// (a third of every sphere went to its cylinders). With the parts' boundaries settled by best
// fit, every sphere keeps nearly all of its area, aligned and irregular.
TEST(Segmentation, RoundedBoxCornerSpheresKeepTheirArea) {
  for (const fl::Tessellation tess : {fl::Tessellation::aligned, fl::Tessellation::irregular}) {
    fl::PartParams pp;
    pp.tess = tess;
    const fl::GeneratedMesh g = fl::generate_part("rounded-box", pp);
    const fl::TriMesh mesh = fl::test::mesh_of(g);
    const fl::SegmentationResult seg = fl::segment_regions(mesh, g.truth);
    const fl::FaceGeometry geo = fl::face_geometry(mesh);
    // Per sphere: the share of its area in the region holding most of it.
    std::map<int, std::map<int, double>> by_region;
    std::map<int, double> total;
    for (std::size_t f = 0; f < mesh.n_faces(); ++f) {
      const int t = g.face_truth[f];
      if (g.faces[t].surface.type != PrimitiveType::sphere) continue;
      by_region[t][seg.face_region[f]] += geo.areas[f];
      total[t] += geo.areas[f];
    }
    ASSERT_EQ(total.size(), 8u);
    for (const auto& [t, regions] : by_region) {
      double best = 0;
      int region = -1;
      for (const auto& [r, a] : regions)
        if (a > best) best = a, region = r;
      EXPECT_GT(best / total[t], tess == fl::Tessellation::aligned ? 0.99 : 0.9)
          << fl::to_string(tess) << " sphere " << t;
      EXPECT_EQ(seg.regions[region].fit.primitive.type, PrimitiveType::sphere) << fl::to_string(tess) << " sphere " << t;
    }
  }
}

TEST(Segmentation, RegionsFileAndPlyFacePropertyRoundTrip) {
  const fl::GeneratedMesh g = fl::generate_part("revolved");
  const fl::TriMesh mesh = fl::test::mesh_of(g);
  const fl::SegmentationResult seg = fl::segment_regions(mesh, g.truth);
  const auto dir = std::filesystem::temp_directory_path() / ("fl_segmentation_test_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const auto json_path = dir / "part.regions.json";
  fl::write_regions_json(json_path, seg, mesh, {}, "part.ply");
  const fl::RegionsFile back = fl::read_regions_json(json_path);
  EXPECT_EQ(back.face_region, seg.face_region);
  ASSERT_EQ(back.regions.size(), seg.regions.size());
  for (std::size_t k = 0; k < back.regions.size(); ++k) {
    EXPECT_EQ(back.regions[k].fit.primitive.type, seg.regions[k].fit.primitive.type);
    EXPECT_DOUBLE_EQ(back.regions[k].fit.primitive.radius, seg.regions[k].fit.primitive.radius);
    EXPECT_EQ(back.regions[k].fillet.has_value(), seg.regions[k].fillet.has_value());
  }
  // The vertex PLY with the face property reads back as the same mesh, ascii and binary.
  fl::VertexPlyAttributes a;
  a.face_region = seg.face_region;
  for (bool ascii : {false, true}) {
    const auto ply = dir / (ascii ? "a.vertices.ply" : "b.vertices.ply");
    fl::write_vertex_ply(ply, mesh, a, ascii);
    const fl::MeshData m = fl::read_mesh(ply);
    EXPECT_EQ(m.triangles, mesh.triangles) << ascii;
  }
  // A face_region id that names no region is an error, not an out-of-range read.
  std::string text = fl::regions_json_string(seg, mesh, {}, "x");
  const auto pos = text.find("\"face_region\": [");
  ASSERT_NE(pos, std::string::npos);
  text.replace(pos, 16, "\"face_region\": [999,");
  std::ofstream(dir / "bad.regions.json") << text;
  EXPECT_THROW(fl::read_regions_json(dir / "bad.regions.json"), fl::InvalidInput);
  std::filesystem::remove_all(dir);
}

#ifdef FL_HAVE_GENERATE
// The command line end to end: generate → extract --segment → evaluate --regions --json.
TEST(Segmentation, CliSegmentAndEvaluate) {
  const auto dir = std::filesystem::temp_directory_path() / ("fl_segmentation_cli_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const std::string d = dir.string();
  const std::string cli = FL_CLI_PATH;
  ASSERT_EQ(std::system((cli + " generate revolved -o " + d + "/part.ply --truth " + d +
                         "/truth.json > /dev/null").c_str()), 0);
  ASSERT_EQ(std::system((cli + " extract " + d + "/part.ply -o " + d +
                         " --segment --colors regions -q").c_str()), 0);
  ASSERT_TRUE(std::filesystem::exists(dir / "part.regions.json"));
  ASSERT_EQ(std::system((cli + " evaluate " + d + "/truth.json " + d + "/part.lines.json --regions " +
                         d + "/part.regions.json --json > " + d + "/eval.json").c_str()), 0);
  std::ifstream in(dir / "eval.json");
  const nlohmann::json e = nlohmann::json::parse(in);
  // The aligned revolved part segments exactly (docs/accuracy.md): purity 1, both fillets.
  EXPECT_GT(e["regions"]["purity"].get<double>(), 0.999);
  EXPECT_GT(e["regions"]["completeness"].get<double>(), 0.999);
  EXPECT_EQ(e["regions"]["fillets"]["found"].get<int>(), 2);
  EXPECT_GT(e["recall"].get<double>(), 0.5);  // the lines report is still there
  // Regions against a truth file without faces is a clear error, not a crash.
  EXPECT_NE(std::system((cli + " evaluate " + d + "/part.lines.json " + d + "/part.lines.json --edge-length 1 --regions " +
                         d + "/part.regions.json > /dev/null 2>&1").c_str()), 0);
  std::filesystem::remove_all(dir);
}
#endif

TEST(EvaluateRegions, IdentityAndSwappedHalves) {
  // Four unit faces, truth 0 0 1 1: regions that match score 1; one region over all scores
  // purity 1/2 and completeness 1.
  std::vector<fl::TruthFace> truth(2);
  truth[0].id = 0, truth[0].surface.type = PrimitiveType::plane;
  truth[1].id = 1, truth[1].surface.type = PrimitiveType::cylinder, truth[1].surface.radius = 2;
  const std::vector<std::int32_t> tr{0, 0, 1, 1};
  const std::vector<double> area{1, 1, 1, 1};
  fl::RegionsFile rf;
  rf.face_region = {0, 0, 1, 1};
  rf.regions.resize(2);
  rf.regions[0].fit.primitive.type = PrimitiveType::plane;
  rf.regions[1].fit.primitive.type = PrimitiveType::cylinder;
  rf.regions[1].fit.primitive.radius = 2.1;
  fl::RegionEvaluation e = fl::evaluate_regions(tr, truth, rf, area);
  EXPECT_DOUBLE_EQ(e.purity, 1.0);
  EXPECT_DOUBLE_EQ(e.completeness, 1.0);
  EXPECT_DOUBLE_EQ(e.type_accuracy, 1.0);
  EXPECT_NEAR(e.radius_error_median, 0.05, 1e-12);
  rf.face_region = {0, 0, 0, 0};
  e = fl::evaluate_regions(tr, truth, rf, area);
  EXPECT_DOUBLE_EQ(e.purity, 0.5);
  EXPECT_DOUBLE_EQ(e.completeness, 1.0);
  EXPECT_DOUBLE_EQ(e.type_accuracy, 0.5);
  rf.face_region = {0, 0, 0};
  EXPECT_THROW(fl::evaluate_regions(tr, truth, rf, area), fl::InvalidInput);
}

}  // namespace

namespace {

// The ABC surfaces reader: types and radii from the YAML, face_indices to truth ids, faces in
// no surface to the extra freeform face, and analytic weights 1 only on analytic surfaces.
TEST(EvaluateRegions, AbcTruthFacesFromYaml) {
  const std::string yaml = R"(curves: []
surfaces:
- {type: Plane, location: [0, 0, 0], z_axis: [0, 0, 2], face_indices: [0, 1]}
- {type: Cylinder, location: [0, 0, 0], z_axis: [0, 1, 0], radius: 1.5, face_indices: [2]}
- {type: Torus, location: [0, 0, 0], z_axis: [0, 0, 1], max_radius: 3, min_radius: 0.5, face_indices: [3]}
- {type: BSpline, face_indices: [4, 99]}
)";
  const fl::AbcTruthFaces t = fl::abc_truth_faces(yaml, 6, "x.yml");
  ASSERT_EQ(t.faces.size(), 5u);  // four surfaces + "no surface"
  EXPECT_EQ(t.face_truth, (std::vector<std::int32_t>{0, 0, 1, 2, 3, 4}));
  EXPECT_EQ(t.analytic, (std::vector<double>{1, 1, 1, 1, 0, 0}));
  EXPECT_EQ(t.faces[0].surface.type, PrimitiveType::plane);
  EXPECT_NEAR(t.faces[0].surface.axis.z(), 1.0, 1e-12);  // normalised
  EXPECT_EQ(t.faces[1].surface.type, PrimitiveType::cylinder);
  EXPECT_DOUBLE_EQ(t.faces[1].surface.radius, 1.5);
  EXPECT_TRUE(t.faces[1].fillet);  // every cylinder and torus is a fillet candidate
  EXPECT_DOUBLE_EQ(t.faces[2].fillet_radius, 0.5);
  EXPECT_EQ(t.faces[3].surface.type, PrimitiveType::freeform);
  EXPECT_FALSE(t.faces[0].fillet || t.faces[3].fillet);
  EXPECT_THROW(fl::abc_truth_faces("curves: []\n", 6, "x.yml"), fl::InvalidInput);
  EXPECT_THROW(fl::abc_truth_faces("surfaces: [\n", 6, "x.yml"), fl::InvalidInput);
}

}  // namespace

namespace {

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The issue's ABC targets, as `bench abc --segment` measures them (docs/accuracy.md): medians
// over the 22 models of area-weighted purity ≥ 0.95, completeness ≥ 0.9 and type accuracy ≥ 0.9
// over the analytic surfaces, median fillet radius error ≤ 2 %.
TEST(Segmentation, IssueTargetsOnAbcModels) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(FL_SHARED_DATA_DIR) / "abc";
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " not found: ABC segmentation test skipped";
  std::vector<double> purity, completeness, types, fillet_errors;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    const std::size_t at = name.rfind("_trimesh_");
    if (at == std::string::npos) continue;
    const fs::path yml = dir / (name.substr(0, at) + "_features_" + name.substr(at + 9, name.size() - at - 13) + ".yml");
    const fl::AbcModel m = fl::load_abc_model(entry.path(), yml);
    std::ifstream in(yml);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const fl::AbcTruthFaces truth = fl::abc_truth_faces(text, m.mesh.n_faces(), yml.string());
    fl::ExtractParams params;
    params.segment = true;
    const fl::ExtractResult r = fl::extract(m.mesh, params);
    std::vector<double> weight = fl::face_geometry(m.mesh).areas;
    for (std::size_t f = 0; f < weight.size(); ++f) weight[f] *= truth.analytic[f];
    const fl::RegionEvaluation e =
        fl::evaluate_regions(truth.face_truth, truth.faces, fl::to_regions_file(r.segmentation), weight);
    purity.push_back(e.purity), completeness.push_back(e.completeness), types.push_back(e.type_accuracy);
    if (std::isfinite(e.fillet_radius_error_median)) fillet_errors.push_back(e.fillet_radius_error_median);
  }
  ASSERT_EQ(purity.size(), 22u);
  EXPECT_GE(median(purity), 0.95);
  EXPECT_GE(median(completeness), 0.9);
  EXPECT_GE(median(types), 0.9);
  ASSERT_FALSE(fillet_errors.empty());
  EXPECT_LE(median(fillet_errors), 0.02);
}

}  // namespace
