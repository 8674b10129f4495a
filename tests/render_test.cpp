// Offscreen renderer: pictures of generated shapes, checked on their pixels (background at the
// corners, shaded grey in the middle, each line colour where lines are, none where they are
// not), plus the CLI's `render` and `view` commands end to end.
#include <gtest/gtest.h>
#include <png.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "featurelines/errors.h"
#include "featurelines/generate.h"
#include "featurelines/io.h"
#include "featurelines/lines.h"
#include "featurelines/mesh.h"
#include "featurelines/segmentation.h"
#include "render.h"


namespace fl::render {
namespace {

using Rgb = std::array<std::uint8_t, 3>;

bool near(Rgb a, Rgb b, int tol = 12) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(int(a[k]) - int(b[k])) > tol) return false;
  return true;
}

// Pixels within tol of colour c, optionally inside a rectangle.
int count(const Image& img, Rgb c, int x0 = 0, int y0 = 0, int x1 = -1, int y1 = -1) {
  if (x1 < 0) x1 = img.width;
  if (y1 < 0) y1 = img.height;
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) n += near(img.at(x, y), c);
  return n;
}

// Grey surface pixels: r ≈ g ≈ b, clearly darker than the white background.
int count_grey(const Image& img, int x0, int y0, int x1, int y1) {
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const Rgb p = img.at(x, y);
      n += std::abs(p[0] - p[1]) < 4 && std::abs(p[1] - p[2]) < 4 && p[0] > 50 && p[0] < 240;
    }
  return n;
}

RenderScene scene_of(const GeneratedMesh& m, const std::vector<FeatureLine>& lines) {
  RenderScene s;
  s.positions = m.positions;
  s.triangles = m.triangles;
  s.lines = lines;
  return s;
}

RenderOptions small() {
  RenderOptions o;
  o.width = 320;
  o.height = 240;
  return o;
}

TEST(Render, CubeBackgroundGreyAndRedEdges) {
  const GeneratedMesh cube = generate_cube(1.0, 6);
  ASSERT_EQ(cube.truth.size(), 12u);
  const Image img = render_image(scene_of(cube, cube.truth), small());
  ASSERT_EQ(img.width, 320);
  ASSERT_EQ(img.height, 240);
  for (const auto& [x, y] : {std::pair{0, 0}, {319, 0}, {0, 239}, {319, 239}})
    EXPECT_EQ(img.at(x, y), palette::background) << x << "," << y;
  EXPECT_GT(count_grey(img, 130, 90, 190, 150), 1500);  // the middle is shaded surface
  EXPECT_GT(count(img, palette::convex), 800);           // 9 visible edges, 2+ px wide
  EXPECT_EQ(count(img, palette::concave), 0);
  EXPECT_EQ(count(img, palette::inflection), 0);
}

TEST(Render, ConcaveOnlyLinesGiveNoRed) {
  const GeneratedMesh cube = generate_cube(1.0, 6);
  std::vector<FeatureLine> lines = cube.truth;
  for (FeatureLine& l : lines) l.kind = LineKind::concave;
  const Image img = render_image(scene_of(cube, lines), small());
  EXPECT_GT(count(img, palette::concave), 800);
  EXPECT_EQ(count(img, palette::convex, 0, 0, -1, -1), 0);
}

TEST(Render, ContinuityColoursRedC0YellowC1) {
  const GeneratedMesh cube = generate_cube(1.0, 6);
  std::vector<FeatureLine> lines = cube.truth;
  for (std::size_t i = 0; i < lines.size(); ++i) lines[i].c0 = i % 2 == 0;
  RenderOptions o = small();
  o.colors = LineColors::continuity;
  const Image img = render_image(scene_of(cube, lines), o);
  EXPECT_GT(count(img, palette::c0), 200);
  EXPECT_GT(count(img, palette::c1), 200);
}

// A circle of latitude on the sphere r = 1 at height z (z-up), as a closed line.
FeatureLine latitude(double z, LineKind kind, int n = 96) {
  FeatureLine l;
  l.kind = kind;
  l.closed = true;
  const double r = std::sqrt(1 - z * z);
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    l.points.emplace_back(r * std::cos(a), r * std::sin(a), z);
  }
  return l;
}

TEST(Render, SphereShowsFrontLinesAndHidesBackOnes) {
  const GeneratedMesh sphere = generate_sphere(1.0, 4);
  // Seen from the top: the z = 0.5 circle is on the visible cap, the z = −0.5 one behind it.
  const std::vector<FeatureLine> lines = {latitude(0.5, LineKind::convex),
                                          latitude(-0.5, LineKind::concave),
                                          latitude(0.85, LineKind::inflection)};
  RenderOptions o = small();
  o.view = View::top;
  const Image img = render_image(scene_of(sphere, lines), o);
  EXPECT_GT(count(img, palette::convex), 300);
  EXPECT_GT(count(img, palette::inflection), 150);
  EXPECT_EQ(count(img, palette::concave), 0) << "a line behind the sphere shows through";
  EXPECT_GT(count_grey(img, 150, 110, 170, 130), 300);  // the pole, facing the light
}

TEST(Render, ThickerLinesScaleWithImageSize) {
  const GeneratedMesh cube = generate_cube(1.0, 4);
  RenderOptions o = small();
  const int n_small = count(render_image(scene_of(cube, cube.truth), o), palette::convex);
  o.width *= 2;
  o.height *= 2;
  const int n_large = count(render_image(scene_of(cube, cube.truth), o), palette::convex);
  // Twice the length and (at least) the same relative width: about 4× the pixels.
  EXPECT_GT(n_large, 3 * n_small);
}

TEST(Render, PointsAreDotsColouredByConvexity) {
  const GeneratedMesh cube = generate_cube(1.0, 6);
  const std::size_t n = cube.n_vertices();
  std::vector<std::uint8_t> feature(n, 0);
  std::vector<std::int8_t> convexity(n, 0);
  for (std::size_t v = 0; v < n; ++v) {
    // Vertices on the top edges (z = 0.5 and |x| or |y| = 0.5): convex characteristic points.
    const double x = cube.positions[3 * v], y = cube.positions[3 * v + 1], z = cube.positions[3 * v + 2];
    if (std::abs(z - 0.5) < 1e-9 && (std::abs(std::abs(x) - 0.5) < 1e-9 || std::abs(std::abs(y) - 0.5) < 1e-9)) {
      feature[v] = 1;
      convexity[v] = 1;
    }
  }
  RenderScene s = scene_of(cube, {});
  s.feature = feature;
  s.convexity = convexity;
  RenderOptions o = small();
  o.points = true;
  const Image img = render_image(s, o);
  EXPECT_GT(count(img, palette::convex), 60);  // ~20 visible dots
  EXPECT_EQ(count(img, palette::concave), 0);
  o.points = false;
  EXPECT_EQ(count(render_image(s, o), palette::convex), 0);
}

TEST(Render, FieldShowsBothEndsOfTheColourMapOnATorus) {
  const GeneratedMesh torus = generate_torus({.major = 2.0, .minor = 1.0, .nu = 64, .nv = 32});
  ASSERT_EQ(torus.mean_curvature.size(), torus.n_vertices());
  // k1, k2 from the exact H and K (|k1| ≥ |k2|).
  std::vector<double> k1(torus.n_vertices()), k2(torus.n_vertices());
  for (std::size_t v = 0; v < k1.size(); ++v) {
    const double h = torus.mean_curvature[v], k = torus.gaussian_curvature[v];
    const double d = std::sqrt(std::max(0.0, h * h - k));
    k1[v] = std::abs(h + d) >= std::abs(h - d) ? h + d : h - d;
    k2[v] = 2 * h - k1[v];
  }
  RenderScene s = scene_of(torus, {});
  s.k1 = k1;
  s.k2 = k2;
  RenderOptions o = small();
  o.field = Field::gaussian;
  const Image img = render_image(s, o);
  int reddish = 0, bluish = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width - 40; ++x) {  // leave out the legend bar on the right
      const Rgb p = img.at(x, y);
      reddish += p[0] > p[2] + 60;
      bluish += p[2] > p[0] + 60;
    }
  EXPECT_GT(reddish, 500);  // outer half: K > 0
  EXPECT_GT(bluish, 500);   // inner half: K < 0
  // The legend: a dark frame and both ends of the map at the right edge.
  int legend_ink = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = img.width - 40; x < img.width; ++x) legend_ink += near(img.at(x, y), Rgb{40, 40, 40}, 6);
  EXPECT_GT(legend_ink, 50);

  o.field = Field::none;
  const Image grey = render_image(s, o);
  int coloured = 0;
  for (std::size_t i = 0; i + 2 < grey.rgb.size(); i += 3)
    coloured += std::abs(grey.rgb[i] - grey.rgb[i + 2]) > 20;
  EXPECT_EQ(coloured, 0);
}

TEST(Render, ALineOnABumpySurfaceStaysWhole) {
  // A 40 × 40 grid of unit cells with bumps of 0.3 (a quarter of an edge: a noisy scan) and a
  // line along its middle row of vertices, seen from 30° above the surface (the iso view's
  // elevation is 35°). Without the lift the bumps in front of the line covered it in places: a
  // whole line drawn as dashes.
  GeneratedMesh g;
  const int n = 40;
  auto z = [](double x, double y) { return 0.3 * std::sin(2.1 * x + 0.7) * std::sin(1.9 * y + 0.2); };
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) g.positions.insert(g.positions.end(), {double(i), double(j), z(i, j)});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const std::uint32_t a = i + (n + 1) * j, b = a + 1, c = a + n + 1, d = c + 1;
      g.triangles.insert(g.triangles.end(), {a, b, d, a, d, c});
    }
  FeatureLine line;
  line.kind = LineKind::convex;
  for (int i = 5; i <= 35; ++i) line.points.emplace_back(double(i), 20.0, z(i, 20));
  RenderOptions o = small();
  o.width = 400;
  o.height = 200;
  o.azimuth = 0.0;
  o.elevation = 30.0;
  const std::vector<FeatureLine> lines = {line};
  const Image img = render_image(scene_of(g, lines), o);
  // The line spans the middle three quarters of the model, which fills the width: every pixel
  // column of the middle 40 % shows it.
  int missing = 0;
  for (int x = int(0.3 * img.width); x < int(0.7 * img.width); ++x)
    missing += count(img, palette::convex, x, 0, x + 1, img.height) == 0;
  EXPECT_EQ(missing, 0);
}

TEST(Render, SheetHasFourFramedViews) {
  const GeneratedMesh cube = generate_cube(1.0, 4);
  RenderOptions o = small();
  o.width = 400;
  o.height = 300;
  o.sheet = true;
  const Image img = render_image(scene_of(cube, cube.truth), o);
  // Frame lines: the outer border and the middle cross.
  for (int x = 0; x < img.width; x += 7) {
    EXPECT_EQ(img.at(x, 0), palette::frame);
    EXPECT_EQ(img.at(x, img.height - 1), palette::frame);
    EXPECT_EQ(img.at(x, img.height / 2), palette::frame);
  }
  for (int y = 0; y < img.height; y += 7) {
    EXPECT_EQ(img.at(0, y), palette::frame);
    EXPECT_EQ(img.at(img.width - 1, y), palette::frame);
    EXPECT_EQ(img.at(img.width / 2, y), palette::frame);
  }
  // Every cell shows the cube (grey) and its edges (red), and has background at its corners.
  for (int cy = 0; cy < 2; ++cy)
    for (int cx = 0; cx < 2; ++cx) {
      const int x0 = cx * 200, y0 = cy * 150;
      EXPECT_GT(count_grey(img, x0 + 80, y0 + 55, x0 + 120, y0 + 95), 400) << cx << cy;
      EXPECT_GT(count(img, palette::convex, x0, y0, x0 + 200, y0 + 150), 100) << cx << cy;
      EXPECT_EQ(img.at(x0 + 4, y0 + 4), palette::background);
    }
}

TEST(Render, PartTruthLinesShowEveryKind) {
  GeneratedMesh part;
  try {
    part = generate_part("sample", {.resolution = 10});
  } catch (const std::exception& e) {
    GTEST_SKIP() << "generate_part(sample) unavailable: " << e.what();
  }
  if (part.truth.empty()) GTEST_SKIP() << "the sample part has no truth curves yet";
  RenderOptions o = small();
  o.width = 480;
  o.height = 360;
  bool kinds[3] = {false, false, false};
  for (const FeatureLine& l : part.truth) kinds[static_cast<int>(l.kind)] = true;
  const Image img = render_image(scene_of(part, part.truth), o);
  const Rgb colours[3] = {palette::convex, palette::concave, palette::inflection};
  for (int k = 0; k < 3; ++k) {
    if (kinds[k])
      EXPECT_GT(count(img, colours[k]), 30) << to_string(static_cast<LineKind>(k));
    else
      EXPECT_EQ(count(img, colours[k]), 0) << to_string(static_cast<LineKind>(k));
  }
}

// Hue in degrees [0, 360) and chroma (max − min) of a pixel.
std::pair<double, int> hue_chroma(Rgb p) {
  const int mx = std::max({p[0], p[1], p[2]}), mn = std::min({p[0], p[1], p[2]}), c = mx - mn;
  if (c == 0) return {0.0, 0};
  double h = mx == p[0] ? std::fmod((p[1] - p[2]) / double(c), 6.0)
             : mx == p[1] ? (p[2] - p[0]) / double(c) + 2
                          : (p[0] - p[1]) / double(c) + 4;
  h *= 60;
  return {h < 0 ? h + 360 : h, c};
}

// Clearly coloured pixels (chroma > 40) by family: fillet oranges (hue 15–50°), other regions
// (55–265°), and neither.
struct RegionPixels {
  int orange = 0, other = 0, neither = 0;
};
RegionPixels region_pixels(const Image& img) {
  RegionPixels n;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const auto [h, c] = hue_chroma(img.at(x, y));
      if (c <= 40) continue;
      if (h >= 15 && h <= 50) ++n.orange;
      else if (h >= 55 && h <= 265) ++n.other;
      else ++n.neither;
    }
  return n;
}

// Face colours from a segmentation: the region colours of segmentation.h, per face.
std::vector<std::uint8_t> region_rgb(const GeneratedMesh& g) {
  const TriMesh mesh = build_mesh(g.positions, g.triangles);
  const SegmentationResult seg = segment_regions(mesh, g.truth);
  std::vector<std::uint8_t> rgb(3 * mesh.n_faces());
  for (std::size_t f = 0; f < mesh.n_faces(); ++f) {
    const auto c = region_colour(seg.regions[seg.face_region[f]]);
    for (int k = 0; k < 3; ++k) rgb[3 * f + k] = c[k];
  }
  return rgb;
}

// The cube's six faces are six regions: the iso view shows three faces in three clearly
// different hues and no grey surface; the flat shading keeps each face one colour.
TEST(Render, RegionColoursGiveEachFaceItsHue) {
  const GeneratedMesh cube = generate_cube(1.0, 6);
  const std::vector<std::uint8_t> rgb = region_rgb(cube);
  RenderScene s = scene_of(cube, {});
  s.face_rgb = rgb;
  const Image img = render_image(s, small());
  std::array<int, 12> buckets{};  // 30° hue buckets of clearly coloured pixels
  int coloured = 0, grey = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const Rgb p = img.at(x, y);
      if (p == palette::background) continue;
      const auto [h, c] = hue_chroma(p);
      if (c > 40) ++coloured, ++buckets[static_cast<int>(h / 30) % 12];
      else ++grey;
    }
  int hues = 0;
  for (int n : buckets) hues += n > 1000;
  EXPECT_GE(hues, 3) << "three visible faces, three hues";
  EXPECT_GT(coloured, 10000);
  EXPECT_LT(grey, coloured / 50);  // edge anti-aliasing only
  // Without face colours the same view is grey.
  s.face_rgb = {};
  const Image plain = render_image(s, small());
  int plain_coloured = 0;
  for (int y = 0; y < plain.height; ++y)
    for (int x = 0; x < plain.width; ++x) plain_coloured += hue_chroma(plain.at(x, y)).second > 40;
  EXPECT_EQ(plain_coloured, 0);
}

// Fillets are drawn in their family of oranges (hue 20–45°), the faces they blend in hues
// from yellow-green to blue (60–260°): the rounded box's edge rounds are orange, its walls not.
TEST(Render, RegionColoursShowFilletsInOranges) {
  const GeneratedMesh box = generate_part("rounded-box");
  RenderScene s = scene_of(box, {});
  const std::vector<std::uint8_t> rgb = region_rgb(box);
  s.face_rgb = rgb;
  const Image img = render_image(s, small());
  const auto [orange, other, neither] = region_pixels(img);
  EXPECT_GT(orange, 5000);  // the visible edge rounds (12 fillets)
  EXPECT_GT(other, 5000);   // walls and corner spheres
  EXPECT_LT(neither, (orange + other) / 100);  // the two families share no hue
  // Region colours and a curvature field both colour the surface: refused.
  RenderOptions o = small();
  std::vector<double> k(box.n_vertices(), 0.0);
  s.k1 = k;
  o.field = Field::k1;
  EXPECT_THROW(render_image(s, o), InvalidInput);
  s.k1 = {};
  const std::vector<std::uint8_t> short_rgb(rgb.begin(), rgb.end() - 3);
  s.face_rgb = short_rgb;
  EXPECT_THROW(render_image(s, small()), InvalidInput);
}

TEST(Render, RejectsBadInput) {
  const GeneratedMesh cube = generate_cube(1.0, 2);
  RenderScene s = scene_of(cube, {});
  RenderOptions o = small();
  o.field = Field::k1;
  EXPECT_THROW(render_image(s, o), InvalidInput);  // no k1
  o = small();
  o.width = 4;
  EXPECT_THROW(render_image(s, o), InvalidInput);
  std::vector<std::uint32_t> bad = cube.triangles;
  bad[0] = 1u << 30;
  s.triangles = bad;
  EXPECT_THROW(render_image(s, small()), InvalidInput);
  EXPECT_THROW(render_image(RenderScene{}, small()), InvalidInput);
  Image img;
  img.width = img.height = 2;
  img.rgb.assign(12, 0);
  EXPECT_THROW(write_png(img, "/nonexistent-dir/x.png"), IoError);
}

TEST(Render, WritesAPng) {
  const GeneratedMesh cube = generate_cube(1.0, 2);
  const auto path = std::filesystem::temp_directory_path() / ("fl_render_test_" + std::to_string(::getpid()) + ".png");
  render_png(scene_of(cube, cube.truth), small(), path);
  std::ifstream in(path, std::ios::binary);
  char sig[8] = {};
  in.read(sig, 8);
  EXPECT_EQ(std::string(sig + 1, 3), "PNG");
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".tmp"));
  std::filesystem::remove(path);
}

#ifdef FL_CLI_PATH
int run(const std::string& args, std::string* err = nullptr) {
  // One log per test and process: ctest runs these tests in parallel.
  const auto log = std::filesystem::temp_directory_path() /
                   ("fl_render_cli_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()) +
                    "_" + std::to_string(::getpid()) + ".err");
  const int rc = std::system((std::string(FL_CLI_PATH) + " " + args + " 2>" + log.string()).c_str());
  if (err) {
    std::ifstream in(log);
    err->assign(std::istreambuf_iterator<char>(in), {});
  }
  std::error_code ec;
  std::filesystem::remove(log, ec);
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

TEST(RenderCli, RendersAMeshWithLines) {
  const auto dir = std::filesystem::temp_directory_path() / ("fl_render_cli_dir_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const GeneratedMesh cube = generate_cube(1.0, 4);
  write_mesh(dir / "cube.ply", cube.positions, cube.triangles);
  write_truth_json(dir / "cube.truth.json", cube.truth, "render_test");
  std::string err;
  ASSERT_EQ(run("render " + (dir / "cube.ply").string() + " --lines " + (dir / "cube.truth.json").string() +
                    " --size 200x150 --view front -o " + (dir / "cube.png").string(),
                &err),
            0)
      << err;
  EXPECT_TRUE(std::filesystem::exists(dir / "cube.png"));
  // A field needs k1, which a plain mesh does not have: one line, exit 1, no output.
  EXPECT_EQ(run("render " + (dir / "cube.ply").string() + " --field k1 -o " + (dir / "k1.png").string(), &err), 1);
  EXPECT_NE(err.find("k1"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(std::filesystem::exists(dir / "k1.png"));
  EXPECT_EQ(run("render " + (dir / "cube.ply").string() + " --size 12 -o " + (dir / "x.png").string(), &err), 1);
  EXPECT_EQ(run("render " + (dir / "cube.ply").string() + " --view sideways -o x.png", &err), 2);
  // The viewer reports a missing three.js in one line.
  EXPECT_EQ(run("view " + (dir / "cube.ply").string() + " --three /nonexistent -o " + (dir / "v.html").string(), &err), 1);
  EXPECT_NE(err.find("three.js"), std::string::npos) << err;
  std::filesystem::remove_all(dir);
}

// extract --segment writes STEM.regions.json; render --regions colours the surface by it, and a
// regions file of another mesh is one line, exit 1, no picture.
TEST(RenderCli, RegionsFileColoursTheSurface) {
  const auto dir = std::filesystem::temp_directory_path() / ("fl_render_cli_regions_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const GeneratedMesh cube = generate_cube(1.0, 8);
  write_mesh(dir / "cube.ply", cube.positions, cube.triangles);
  const GeneratedMesh small_cube = generate_cube(1.0, 3);
  write_mesh(dir / "small.ply", small_cube.positions, small_cube.triangles);
  std::string err;
  ASSERT_EQ(run("extract " + (dir / "cube.ply").string() + " -o " + dir.string() + " --segment -q", &err), 0) << err;
  ASSERT_EQ(run("render " + (dir / "cube.vertices.ply").string() + " --regions " + (dir / "cube.regions.json").string() +
                    " --no-lines --size 200x150 -o " + (dir / "regions.png").string(),
                &err),
            0)
      << err;
  EXPECT_TRUE(std::filesystem::exists(dir / "regions.png"));
  EXPECT_EQ(run("render " + (dir / "small.ply").string() + " --regions " + (dir / "cube.regions.json").string() +
                    " -o " + (dir / "bad.png").string(),
                &err),
            1);
  EXPECT_NE(err.find("face regions"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.png"));
  std::filesystem::remove_all(dir);
}

// An RGB PNG read back (libpng's simplified API), for the pictures the CLI writes.
Image read_png(const std::filesystem::path& path) {
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  Image img;
  if (!png_image_begin_read_from_file(&png, path.string().c_str())) return img;
  png.format = PNG_FORMAT_RGB;
  img.width = static_cast<int>(png.width);
  img.height = static_cast<int>(png.height);
  img.rgb.resize(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, img.rgb.data(), 0, nullptr)) img = Image{};
  return img;
}

std::pair<int, int> orange_and_other(const Image& img) {
  const RegionPixels p = region_pixels(img);
  return {p.orange, p.other};
}

// extract --png --colors regions colours the surface by region, like render --regions: the
// rounded box's fillets orange, its walls and corners in the other family, and the same
// picture as rendering the written files; with --colors kinds the surface stays grey.
TEST(RenderCli, ExtractPngShowsRegionColours) {
  const auto dir = std::filesystem::temp_directory_path() / ("fl_render_cli_extract_png_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const GeneratedMesh box = generate_part("rounded-box");
  write_mesh(dir / "box.ply", box.positions, box.triangles);
  std::string err;
  ASSERT_EQ(run("extract " + (dir / "box.ply").string() + " -o " + dir.string() +
                    " --segment --colors regions -q --png " + (dir / "extract.png").string(),
                &err),
            0)
      << err;
  const Image from_extract = read_png(dir / "extract.png");
  ASSERT_GT(from_extract.width, 0);
  const auto [orange, other] = orange_and_other(from_extract);
  EXPECT_GT(orange, 20000);  // 1024×768: the visible edge rounds
  EXPECT_GT(other, 20000);   // walls and corner spheres
  // The same view from the files extract wrote.
  ASSERT_EQ(run("render " + (dir / "box.vertices.ply").string() + " --lines " + (dir / "box.lines.json").string() +
                    " --regions " + (dir / "box.regions.json").string() + " -o " + (dir / "render.png").string(),
                &err),
            0)
      << err;
  const auto [orange_r, other_r] = orange_and_other(read_png(dir / "render.png"));
  EXPECT_NEAR(orange, orange_r, orange_r / 100 + 10);
  EXPECT_NEAR(other, other_r, other_r / 100 + 10);
  // Kind colours: a grey surface, red (convex) lines only.
  ASSERT_EQ(run("extract " + (dir / "box.ply").string() + " -o " + dir.string() + " --segment -q --png " +
                    (dir / "kinds.png").string(),
                &err),
            0)
      << err;
  const auto [orange_k, other_k] = orange_and_other(read_png(dir / "kinds.png"));
  EXPECT_LT(orange_k + other_k, 200);  // anti-aliased line edges at most
  std::filesystem::remove_all(dir);
}
#endif

}  // namespace
}  // namespace fl::render
