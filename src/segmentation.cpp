// Regions bounded by the feature lines, a primitive per region, fillets and chamfers
// (include/featurelines/segmentation.h, docs/method.md "Segmentation").
//
// Why a band of faces rather than cut edges: C1 lines of irregular meshes cross triangles, and
// noisy lines wander by a fraction of ē; every triangle within band_width of a densely sampled
// line is a barrier, which is leak-proof wherever the line is continuous (a line that crosses
// a triangle has a sample within sample_step/2 of it). The band's faces are then given back to
// the regions on either side by how well they fit each side's primitive, so the boundary ends
// up where the surfaces meet, not where the band happens to end.
#include "featurelines/segmentation.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <queue>
#include <sstream>
#include <unordered_map>

#include "detail/primitive_json.h"
#include "detail/read_text.h"
#include "featurelines/errors.h"
#include "featurelines/io.h"

namespace fl {

namespace {

using Eigen::Vector3d;
using nlohmann::json;
constexpr double kInf = std::numeric_limits<double>::infinity();

struct Sample {
  Vector3d p;
  std::uint32_t line;
  double s;  // arc length from the line's first point
};

std::uint64_t cell_key(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::int64_t off = 1 << 20;
  constexpr std::uint64_t mask = (1u << 21) - 1;
  return ((static_cast<std::uint64_t>(x + off) & mask) << 42) |
         ((static_cast<std::uint64_t>(y + off) & mask) << 21) |
         (static_cast<std::uint64_t>(z + off) & mask);
}

// Line samples bucketed in a uniform grid; read-only once built, so parallel queries are safe.
// Key collisions (coordinates beyond 2^20 cells) only add candidates, never lose one.
class SampleGrid {
 public:
  SampleGrid(std::vector<Sample> samples, double cell) : cell_(cell) {
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(samples.size());
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const auto c = coords(samples[i].p);
      keyed[i] = {cell_key(c[0], c[1], c[2]), static_cast<std::uint32_t>(i)};
    }
    std::sort(keyed.begin(), keyed.end());
    samples_.reserve(samples.size());
    for (std::size_t i = 0; i < keyed.size(); ++i) {
      if (i == 0 || keyed[i].first != keyed[i - 1].first)
        ranges_[keyed[i].first] = {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i)};
      ranges_[keyed[i].first].second = static_cast<std::uint32_t>(i + 1);
      samples_.push_back(samples[keyed[i].second]);
    }
  }
  std::array<std::int64_t, 3> coords(const Vector3d& p) const {
    return {static_cast<std::int64_t>(std::floor(p.x() / cell_)),
            static_cast<std::int64_t>(std::floor(p.y() / cell_)),
            static_cast<std::int64_t>(std::floor(p.z() / cell_))};
  }
  // Calls f(sample) for every sample in the cells overlapping the box [lo, hi]; f returns
  // false to stop early.
  template <typename F>
  void visit(const Vector3d& lo, const Vector3d& hi, F&& f) const {
    const auto a = coords(lo), b = coords(hi);
    for (std::int64_t x = a[0]; x <= b[0]; ++x)
      for (std::int64_t y = a[1]; y <= b[1]; ++y)
        for (std::int64_t z = a[2]; z <= b[2]; ++z) {
          const auto it = ranges_.find(cell_key(x, y, z));
          if (it == ranges_.end()) continue;
          for (std::uint32_t i = it->second.first; i < it->second.second; ++i)
            if (!f(samples_[i])) return;
        }
  }
  bool empty() const { return samples_.empty(); }

 private:
  double cell_;
  std::vector<Sample> samples_;
  std::unordered_map<std::uint64_t, std::pair<std::uint32_t, std::uint32_t>> ranges_;
};

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection §5.1.5).
Vector3d closest_on_triangle(const Vector3d& p, const Vector3d& a, const Vector3d& b,
                             const Vector3d& c) {
  const Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
    return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = va + vb + vc;
  if (!(std::abs(denom) > 0)) return a;  // degenerate triangle
  const double v = vb / denom, w = vc / denom;
  return a + ab * v + ac * w;
}

// Samples every step along each line (closing segment included), keeping arc lengths.
std::vector<Sample> sample_lines(const std::vector<FeatureLine>& lines, double step,
                                 std::vector<double>& lengths) {
  std::vector<Sample> out;
  lengths.assign(lines.size(), 0.0);
  for (std::size_t li = 0; li < lines.size(); ++li) {
    std::vector<Vector3d> pts = lines[li].points;
    if (pts.empty()) continue;
    if (lines[li].closed && pts.size() > 2) pts.push_back(pts.front());
    const auto id = static_cast<std::uint32_t>(li);
    out.push_back({pts[0], id, 0.0});
    double s = 0, next = step;
    for (std::size_t k = 1; k < pts.size(); ++k) {
      const double len = (pts[k] - pts[k - 1]).norm();
      while (next < s + len) {
        out.push_back({pts[k - 1] + (next - s) / len * (pts[k] - pts[k - 1]), id, next});
        next += step;
      }
      s += len;
    }
    out.push_back({pts.back(), id, s});
    lengths[li] = s;
  }
  return out;
}

// Extends open line ends straight along their end tangent (up to `reach`) and keeps an
// extension up to where it first comes within `hit` of another line, of the far part of its own
// line, or of another end's extension: tracing usually stops every line meeting at a corner a
// little short of it, so the extensions must be able to meet each other, not only lines. An
// extension that meets nothing is dropped, so a line that really ends is not prolonged.
std::size_t close_gaps(const std::vector<FeatureLine>& lines, const std::vector<double>& lengths,
                       std::vector<Sample>& samples, double cell, double step, double reach,
                       double hit, double ebar) {
  struct Ray {
    std::uint32_t line;
    double s_end;
    std::vector<Vector3d> q;
  };
  std::vector<Ray> rays;
  for (std::size_t li = 0; li < lines.size(); ++li) {
    const FeatureLine& l = lines[li];
    if (l.closed || l.points.size() < 2 || lengths[li] < ebar) continue;
    for (int end = 0; end < 2; ++end) {
      // The end point and a point ≈ 1.5 ē back along the line give the tangent.
      const std::size_t n = l.points.size();
      const Vector3d e = end == 0 ? l.points.front() : l.points.back();
      Vector3d back = e;
      double acc = 0;
      for (std::size_t k = 1; k < n && acc < 1.5 * ebar; ++k) {
        const Vector3d& q = end == 0 ? l.points[k] : l.points[n - 1 - k];
        acc += (q - back).norm();
        back = q;
      }
      const Vector3d t = (e - back).normalized();
      if (!t.allFinite()) continue;
      Ray ray{static_cast<std::uint32_t>(li), end == 0 ? 0.0 : lengths[li], {}};
      for (double d = step; d <= reach + 1e-12; d += step) ray.q.push_back(e + d * t);
      rays.push_back(std::move(ray));
    }
  }
  // One grid over the line samples and every ray's samples; ray r's samples carry line
  // n_lines + r and their index along the ray in `s`. Two rays meeting head-on each keep the
  // part up to where they meet: when ray a's k-th sample reaches ray b's j-th, a keeps k + 1
  // samples and b keeps j + 1, so the two pieces always join.
  const auto n_lines = static_cast<std::uint32_t>(lines.size());
  std::vector<Sample> all = samples;
  for (std::size_t r = 0; r < rays.size(); ++r)
    for (std::size_t j = 0; j < rays[r].q.size(); ++j)
      all.push_back({rays[r].q[j], n_lines + static_cast<std::uint32_t>(r), static_cast<double>(j)});
  const SampleGrid grid(std::move(all), cell);
  std::vector<std::size_t> keep(rays.size(), 0);
  for (std::size_t r = 0; r < rays.size(); ++r) {
    const Ray& ray = rays[r];
    bool met = false;
    for (std::size_t k = 0; k < ray.q.size() && !met; ++k) {
      const Vector3d& q = ray.q[k];
      const Vector3d box = Vector3d::Constant(hit);
      grid.visit(q - box, q + box, [&](const Sample& s) {
        if ((s.p - q).norm() > hit) return true;
        if (s.line >= n_lines) {
          const std::size_t other = s.line - n_lines;
          if (other == r) return true;  // its own samples
          keep[other] = std::max(keep[other], static_cast<std::size_t>(s.s) + 1);
        } else if (s.line == ray.line && std::abs(s.s - ray.s_end) < reach + 2 * ebar) {
          return true;  // the line it continues
        }
        keep[r] = std::max(keep[r], k + 1);
        met = true;
        return false;
      });
    }
  }
  std::size_t closed = 0;
  for (std::size_t r = 0; r < rays.size(); ++r) {
    if (keep[r] == 0) continue;
    ++closed;
    for (std::size_t k = 0; k < keep[r]; ++k) samples.push_back({rays[r].q[k], rays[r].line, rays[r].s_end});
  }
  return closed;
}

Vector3d vpos(const TriMesh& m, std::uint32_t v) { return m.position(v); }

// Points of a set of faces for fitting: the three corners with the face normal, a third of the
// area each; faces strided so that big regions stay cheap (the fit caps points anyway).
PointSet region_points(const TriMesh& mesh, const FaceGeometry& geo,
                       const std::vector<std::uint32_t>& faces, std::size_t max_points) {
  PointSet s;
  const std::size_t stride = std::max<std::size_t>(1, 3 * faces.size() / std::max<std::size_t>(max_points, 1));
  for (std::size_t i = 0; i < faces.size(); i += stride) {
    const std::uint32_t f = faces[i];
    const Vector3d n(geo.normals[3 * f], geo.normals[3 * f + 1], geo.normals[3 * f + 2]);
    for (int k = 0; k < 3; ++k) {
      s.points.push_back(vpos(mesh, mesh.corner(f, k)));
      s.normals.push_back(n);
      s.weights.push_back(geo.areas[f] / 3.0);
    }
  }
  return s;
}

// How far face f lies from a primitive, in ē: the mean over its corners and centroid.
double face_cost(const TriMesh& mesh, std::uint32_t f, const Primitive& p, double ebar) {
  if (p.type == PrimitiveType::freeform) return 1.0;
  Vector3d c = Vector3d::Zero();
  double sum = 0;
  for (int k = 0; k < 3; ++k) {
    const Vector3d x = vpos(mesh, mesh.corner(f, k));
    c += x;
    sum += primitive_distance(p, x);
  }
  sum += primitive_distance(p, c / 3.0);
  const double d = sum / 4.0 / ebar;
  return std::isfinite(d) ? d : 1e9;
}

// Unit normal of a primitive at (near) x, up to sign; zero where undefined.
Vector3d primitive_normal(const Primitive& p, const Vector3d& x) {
  const Vector3d v = x - p.point;
  switch (p.type) {
    case PrimitiveType::plane: return p.axis;
    case PrimitiveType::sphere: return v.normalized();
    case PrimitiveType::cylinder: return (v - v.dot(p.axis) * p.axis).normalized();
    case PrimitiveType::cone: {
      const double h = v.dot(p.axis), t = p.half_angle_deg * std::numbers::pi / 180.0;
      const Vector3d radial = (v - h * p.axis).normalized();
      return (std::cos(t) * radial - std::sin(t) * p.axis).normalized();
    }
    case PrimitiveType::torus: {
      const double h = v.dot(p.axis);
      const Vector3d radial = (v - h * p.axis).normalized();
      return (v - p.radius * radial).normalized();
    }
    case PrimitiveType::freeform: break;
  }
  return Vector3d::Zero();
}

Vector3d face_normal(const FaceGeometry& geo, std::size_t f) {
  return {geo.normals[3 * f], geo.normals[3 * f + 1], geo.normals[3 * f + 2]};
}

Vector3d face_centroid(const TriMesh& mesh, std::size_t f) {
  return (vpos(mesh, mesh.corner(f, 0)) + vpos(mesh, mesh.corner(f, 1)) + vpos(mesh, mesh.corner(f, 2))) / 3.0;
}

// Splits a region that no primitive fits (two faces joined through a gap in a line, or blends
// no line separates, like the cylinders and corner spheres of a rounded box) by greedy
// primitive growing, after Schnabel et al.'s largest-consensus-first: from a few seeds, fit a
// small patch, grow it over faces that lie on the patch's primitive (distance and normal),
// refit once, keep the largest, repeat. Faces left over join the adjacent part they fit best.
std::vector<std::vector<std::uint32_t>> split_by_primitives(
    const TriMesh& mesh, const FaceGeometry& geo, const std::vector<std::int32_t>& adj,
    const std::vector<std::uint32_t>& faces, double ebar, double noise,
    const SegmentationParams& params, std::vector<std::int32_t>& scratch) {
  // Clean patches only: half the growth tolerance on clean data, above the noise otherwise.
  const double patch_rms_max = std::max(0.5 * params.split_tolerance * ebar, 1.5 * noise);
  // scratch[f]: −1 outside the region, −2 unclaimed, ≥ 0 the part it went to.
  for (auto f : faces) scratch[f] = -2;
  const double min_area = std::max(params.min_region_area, 1.0) * ebar * ebar;
  const double cos_max = std::cos(params.split_normal_deg * std::numbers::pi / 180.0);
  const auto max_pts = static_cast<std::size_t>(std::max(params.fit.max_points, 50));
  std::vector<std::vector<std::uint32_t>> parts;
  std::vector<std::uint32_t> remaining = faces;
  auto grow = [&](std::uint32_t seed, const Primitive& prim, double tol, std::size_t limit,
                  std::vector<std::uint32_t>& out, std::int32_t mark) {
    // BFS over unclaimed faces; `mark` (≤ −3) flags visited faces of this grow only.
    out.clear();
    std::vector<std::uint32_t> queue{seed};
    scratch[seed] = mark;
    for (std::size_t i = 0; i < queue.size() && out.size() < limit; ++i) {
      const std::uint32_t f = queue[i];
      out.push_back(f);
      for (int k = 0; k < 3; ++k) {
        const std::int32_t g = adj[3 * f + k];
        if (g < 0 || scratch[g] != -2) continue;
        if (prim.type != PrimitiveType::freeform) {
          if (face_cost(mesh, static_cast<std::uint32_t>(g), prim, ebar) > tol) continue;
          const Vector3d n = primitive_normal(prim, face_centroid(mesh, g));
          if (std::abs(n.dot(face_normal(geo, g))) < cos_max) continue;
        }
        scratch[g] = mark;
        queue.push_back(static_cast<std::uint32_t>(g));
      }
    }
    for (auto f : queue) scratch[f] = -2;  // unmark (claiming happens outside)
  };
  std::int32_t mark = -3;
  for (int iter = 0; iter < params.split_max_parts && !remaining.empty(); ++iter) {
    double area_left = 0;
    for (auto f : remaining) area_left += geo.areas[f];
    if (area_left < min_area) break;
    std::vector<std::uint32_t> best, patch, grown;
    double best_area = 0;
    const std::size_t n_seeds = std::min<std::size_t>(12, remaining.size());
    for (std::size_t si = 0; si < n_seeds; ++si) {
      const std::uint32_t seed = remaining[(si * remaining.size()) / n_seeds + remaining.size() / (2 * n_seeds)];
      grow(seed, Primitive{}, 0.0, static_cast<std::size_t>(params.split_patch_faces), patch, mark--);
      if (patch.size() < 8) continue;
      PrimitiveFit fit = fit_primitive(region_points(mesh, geo, patch, max_pts), ebar, params.fit);
      // A patch straddling two surfaces (a cylinder and its corner sphere) fits some third
      // type loosely; such a start would grow across both, so only clean patches start parts.
      if (fit.primitive.type == PrimitiveType::freeform || fit.rms > patch_rms_max)
        continue;
      double tol = std::max(3.0 * fit.rms / ebar, params.split_tolerance);
      grow(seed, fit.primitive, tol, faces.size(), grown, mark--);
      // Refit on what grew (a patch is too small for an accurate radius), then grow again.
      fit = fit_primitive(region_points(mesh, geo, grown, max_pts), ebar, params.fit);
      if (fit.primitive.type == PrimitiveType::freeform) continue;
      tol = std::max(3.0 * fit.rms / ebar, params.split_tolerance);
      grow(seed, fit.primitive, tol, faces.size(), grown, mark--);
      double a = 0;
      for (auto f : grown) a += geo.areas[f];
      if (a > best_area) best_area = a, best = grown;
    }
    if (best_area < min_area) break;
    const auto id = static_cast<std::int32_t>(parts.size());
    for (auto f : best) scratch[f] = id;
    parts.push_back(best);
    std::vector<std::uint32_t> rest;
    for (auto f : remaining)
      if (scratch[f] == -2) rest.push_back(f);
    remaining.swap(rest);
  }
  if (parts.empty()) {
    for (auto f : faces) scratch[f] = -1;
    return {faces};
  }
  // Leftovers: flood from the parts, nearest by hops (they are thin seams between parts).
  std::vector<std::uint32_t> frontier;
  for (const auto& part : parts) frontier.insert(frontier.end(), part.begin(), part.end());
  for (std::size_t i = 0; i < frontier.size(); ++i) {
    const std::uint32_t f = frontier[i];
    for (int k = 0; k < 3; ++k) {
      const std::int32_t g = adj[3 * f + k];
      if (g >= 0 && scratch[g] == -2) {
        scratch[g] = scratch[f];
        parts[scratch[f]].push_back(static_cast<std::uint32_t>(g));
        frontier.push_back(static_cast<std::uint32_t>(g));
      }
    }
  }
  // Anything still unclaimed (not connected to a part) is one more part.
  std::vector<std::uint32_t> lost;
  for (auto f : faces)
    if (scratch[f] == -2) lost.push_back(f);
  if (!lost.empty()) parts.push_back(lost);
  for (auto f : faces) scratch[f] = -1;
  return parts;
}

void check_params(const SegmentationParams& p) {
  auto require = [](bool ok, const char* what) {
    if (!ok) throw InvalidInput(std::string("segmentation: ") + what);
  };
  require(p.band_width > 0 && p.band_width <= 3, "band_width must be in (0, 3]");
  require(p.sample_step > 0 && p.sample_step < 2 * p.band_width,
          "sample_step must be in (0, 2*band_width)");
  require(p.gap_close >= 0 && p.gap_close <= 100, "gap_close must be in [0, 100]");
  require(p.min_region_area >= 0 && std::isfinite(p.min_region_area), "min_region_area must be >= 0");
  require(p.fit.freeform_rms > 0 && p.fit.complexity_factor >= 1, "bad fit tolerances");
  require(p.split_tolerance > 0 && p.split_normal_deg > 0 && p.split_normal_deg < 90 &&
              p.split_patch_faces >= 8 && p.split_max_parts >= 1,
          "bad split parameters");
}

}  // namespace

const char* to_string(Across a) {
  switch (a) {
    case Across::c0: return "C0";
    case Across::c1: return "C1";
    case Across::none: break;
  }
  return "none";
}

SegmentationResult segment_regions(const TriMesh& mesh, const std::vector<FeatureLine>& lines,
                                   const SegmentationParams& params) {
  check_params(params);
  const std::size_t nf = mesh.n_faces();
  const double ebar = mesh.mean_edge_length > 0 ? mesh.mean_edge_length : 1.0;
  const double w = params.band_width * ebar;
  SegmentationResult out;
  const FaceGeometry geo = face_geometry(mesh);

  // 1. Line samples (+ gap closing) in a grid of cell ≈ ē.
  std::vector<double> lengths;
  std::vector<Sample> samples = sample_lines(lines, params.sample_step * ebar, lengths);
  const double cell = std::max(ebar, 2 * w);
  if (params.gap_close > 0 && !samples.empty())
    out.n_gaps_closed = close_gaps(lines, lengths, samples, cell, params.sample_step * ebar,
                                   params.gap_close * ebar, w + params.sample_step * ebar, ebar);
  const SampleGrid grid(std::move(samples), cell);

  // 2. Band faces: within w of any sample.
  std::vector<std::uint8_t> band(nf, 0);
  if (!grid.empty()) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 4096), [&](const auto& r) {
      for (std::size_t f = r.begin(); f != r.end(); ++f) {
        const Vector3d a = vpos(mesh, mesh.corner(f, 0)), b = vpos(mesh, mesh.corner(f, 1)),
                       c = vpos(mesh, mesh.corner(f, 2));
        const Vector3d lo = a.cwiseMin(b).cwiseMin(c) - Vector3d::Constant(w);
        const Vector3d hi = a.cwiseMax(b).cwiseMax(c) + Vector3d::Constant(w);
        bool hit = false;
        grid.visit(lo, hi, [&](const Sample& s) {
          hit = (closest_on_triangle(s.p, a, b, c) - s.p).squaredNorm() <= w * w;
          return !hit;
        });
        band[f] = hit;
      }
    });
  }
  for (auto b : band) out.n_band_faces += b;

  // 3. Face adjacency across manifold edges (non-manifold edges separate regions).
  std::vector<std::int32_t> adj(3 * nf, -1);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 4096), [&](const auto& r) {
    for (std::size_t f = r.begin(); f != r.end(); ++f)
      for (int k = 0; k < 3; ++k) {
        std::uint32_t shared[2];
        const std::uint32_t n = mesh.faces_of_edge(mesh.corner(f, k), mesh.corner(f, (k + 1) % 3), shared);
        if (n == 2) adj[3 * f + k] = static_cast<std::int32_t>(shared[0] == f ? shared[1] : shared[0]);
      }
  });

  // 4. Connected components of the non-band faces; slivers dissolved.
  std::vector<std::int32_t> label(nf, -1);
  std::vector<std::vector<std::uint32_t>> comps;
  {
    std::vector<std::uint32_t> stack;
    for (std::size_t f0 = 0; f0 < nf; ++f0) {
      if (band[f0] || label[f0] >= 0) continue;
      const auto id = static_cast<std::int32_t>(comps.size());
      comps.emplace_back();
      stack.assign(1, static_cast<std::uint32_t>(f0));
      label[f0] = id;
      while (!stack.empty()) {
        const std::uint32_t f = stack.back();
        stack.pop_back();
        comps[id].push_back(f);
        for (int k = 0; k < 3; ++k) {
          const std::int32_t g = adj[3 * f + k];
          if (g >= 0 && !band[g] && label[g] < 0) label[g] = id, stack.push_back(static_cast<std::uint32_t>(g));
        }
      }
    }
  }
  const double min_area = params.min_region_area * ebar * ebar;
  for (std::size_t c = 0; c < comps.size(); ++c) {
    double area = 0;
    for (auto f : comps[c]) area += geo.areas[f];
    if (area < min_area && !lines.empty()) {
      for (auto f : comps[c]) label[f] = -1;
      comps[c].clear();
      ++out.n_slivers_merged;
    }
  }

  // 5. A primitive per surviving component (the core, away from the lines).
  const auto max_pts = static_cast<std::size_t>(std::max(params.fit.max_points, 50));
  std::vector<Primitive> core(comps.size());
  tbb::parallel_for(std::size_t(0), comps.size(), [&](std::size_t c) {
    if (comps[c].empty()) return;
    core[c] = fit_primitive(region_points(mesh, geo, comps[c], max_pts), ebar, params.fit).primitive;
  });
  // Cores no primitive fits are split before the band is handed out, so that band faces go to
  // the part whose surface they lie on (a freeform core would only attract them by hops).
  // The noise level: the area-weighted median RMS of the cores that fit a primitive.
  double noise = 0;
  {
    std::vector<std::pair<double, double>> rms_area;
    double total = 0;
    for (std::size_t c = 0; c < comps.size(); ++c) {
      if (comps[c].empty() || core[c].type == PrimitiveType::freeform) continue;
      double a = 0;
      for (auto f : comps[c]) a += geo.areas[f];
      double rms = 0;
      const Primitive& p = core[c];
      for (auto f : comps[c]) {
        const double d = face_cost(mesh, f, p, ebar) * ebar;
        rms += geo.areas[f] * d * d;
      }
      rms_area.emplace_back(std::sqrt(rms / std::max(a, 1e-300)), a);
      total += a;
    }
    std::sort(rms_area.begin(), rms_area.end());
    double acc = 0;
    for (const auto& [rms, a] : rms_area)
      if ((acc += a) >= 0.5 * total) {
        noise = rms;
        break;
      }
  }
  if (params.split_freeform) {
    std::vector<std::int32_t> scratch(nf, -1);
    const std::size_t n0 = comps.size();
    for (std::size_t c = 0; c < n0; ++c) {
      if (comps[c].empty() || core[c].type != PrimitiveType::freeform) continue;
      auto parts = split_by_primitives(mesh, geo, adj, comps[c], ebar, noise, params, scratch);
      if (parts.size() < 2) continue;
      ++out.n_regions_split;
      comps[c] = std::move(parts[0]);
      for (std::size_t k = 1; k < parts.size(); ++k) comps.push_back(std::move(parts[k]));
    }
    core.resize(comps.size());
    for (std::size_t c = 0; c < comps.size(); ++c)
      for (auto f : comps[c]) label[f] = static_cast<std::int32_t>(c);
    tbb::parallel_for(n0, comps.size(), [&](std::size_t c) {
      core[c] = fit_primitive(region_points(mesh, geo, comps[c], max_pts), ebar, params.fit).primitive;
    });
    for (std::size_t c = 0; c < n0; ++c)
      if (!comps[c].empty() && core[c].type == PrimitiveType::freeform)
        core[c] = fit_primitive(region_points(mesh, geo, comps[c], max_pts), ebar, params.fit).primitive;
  }

  // 6. Band and sliver faces join an adjacent region, the best-fitting (face, region) pair
  // first: a face reached from both sides of a line goes to the surface it lies on.
  {
    using Item = std::tuple<double, std::uint32_t, std::int32_t>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
    auto push_neighbours = [&](std::uint32_t f) {
      const std::int32_t reg = label[f];
      for (int k = 0; k < 3; ++k) {
        const std::int32_t g = adj[3 * f + k];
        if (g >= 0 && label[g] < 0)
          pq.emplace(face_cost(mesh, static_cast<std::uint32_t>(g), core[reg], ebar),
                     static_cast<std::uint32_t>(g), reg);
      }
    };
    for (std::size_t f = 0; f < nf; ++f)
      if (label[f] >= 0) push_neighbours(static_cast<std::uint32_t>(f));
    while (!pq.empty()) {
      const auto [cost, f, reg] = pq.top();
      pq.pop();
      if (label[f] >= 0) continue;
      label[f] = reg;
      push_neighbours(f);
    }
  }
  // Faces no region reached (a mesh entirely inside the band, an island of slivers): each
  // connected group becomes a region of its own.
  {
    std::int32_t next = static_cast<std::int32_t>(comps.size());
    std::vector<std::uint32_t> stack;
    for (std::size_t f0 = 0; f0 < nf; ++f0) {
      if (label[f0] >= 0) continue;
      label[f0] = next;
      stack.assign(1, static_cast<std::uint32_t>(f0));
      while (!stack.empty()) {
        const std::uint32_t f = stack.back();
        stack.pop_back();
        for (int k = 0; k < 3; ++k) {
          const std::int32_t g = adj[3 * f + k];
          if (g >= 0 && label[g] < 0) label[g] = next, stack.push_back(static_cast<std::uint32_t>(g));
        }
      }
      ++next;
    }
  }

  // 7. Compact ids in order of first face; final fits on whole regions.
  std::unordered_map<std::int32_t, std::int32_t> remap;
  out.face_region.resize(nf);
  std::vector<std::vector<std::uint32_t>> members;
  for (std::size_t f = 0; f < nf; ++f) {
    auto [it, fresh] = remap.try_emplace(label[f], static_cast<std::int32_t>(remap.size()));
    if (fresh) members.emplace_back();
    out.face_region[f] = it->second;
    members[it->second].push_back(static_cast<std::uint32_t>(f));
  }
  out.regions.resize(members.size());
  tbb::parallel_for(std::size_t(0), members.size(), [&](std::size_t r) {
    Region& reg = out.regions[r];
    reg.id = static_cast<int>(r);
    reg.n_faces = members[r].size();
    for (auto f : members[r]) reg.area += geo.areas[f];
    reg.fit = fit_primitive(region_points(mesh, geo, members[r], max_pts), ebar, params.fit);
  });

  // 7b. Regions no primitive fits are split by primitive growing; the parts get ids after all
  // existing regions (deterministic: regions in id order, parts in extraction order).
  if (params.split_freeform) {
    std::vector<std::int32_t> scratch(nf, -1);
    const std::size_t n0 = out.regions.size();
    std::vector<std::vector<std::uint32_t>> extra;
    for (std::size_t r = 0; r < n0; ++r) {
      if (out.regions[r].fit.primitive.type != PrimitiveType::freeform) continue;
      auto parts = split_by_primitives(mesh, geo, adj, members[r], ebar, noise, params, scratch);
      if (parts.size() < 2) continue;
      ++out.n_regions_split;
      members[r] = std::move(parts[0]);
      for (std::size_t k = 1; k < parts.size(); ++k) extra.push_back(std::move(parts[k]));
    }
    for (auto& e : extra) members.push_back(std::move(e));
    if (members.size() > n0 || out.n_regions_split > 0) {
      for (std::size_t r = 0; r < members.size(); ++r)
        for (auto f : members[r]) out.face_region[f] = static_cast<std::int32_t>(r);
      out.regions.assign(members.size(), Region{});
      tbb::parallel_for(std::size_t(0), members.size(), [&](std::size_t r) {
        Region& reg = out.regions[r];
        reg.id = static_cast<int>(r);
        reg.n_faces = members[r].size();
        for (auto f : members[r]) reg.area += geo.areas[f];
        reg.fit = fit_primitive(region_points(mesh, geo, members[r], max_pts), ebar, params.fit);
      });
    }
  }

  // 7c. Neighbouring regions that are one surface (a spurious line across a face, a split that
  // cut a cylinder in two) merge when the union fits their common type as well as each does.
  if (params.merge_same_surface) {
    std::map<std::pair<int, int>, double> touching;
    for (std::size_t f = 0; f < nf; ++f)
      for (int k = 0; k < 3; ++k) {
        const std::int32_t g = adj[3 * f + k];
        if (g < 0 || static_cast<std::size_t>(g) < f) continue;
        const int a = out.face_region[f], b = out.face_region[g];
        if (a != b) touching[{std::min(a, b), std::max(a, b)}] += 1.0;
      }
    std::vector<int> parent(members.size());
    for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
    auto find = [&](int x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    bool merged = false;
    for (const auto& [key, n] : touching) {
      const int a = find(key.first), b = find(key.second);
      if (a == b) continue;
      const PrimitiveFit& fa = out.regions[a].fit;
      const PrimitiveFit& fb = out.regions[b].fit;
      const PrimitiveType t = fa.primitive.type;
      if (t == PrimitiveType::freeform || fb.primitive.type != t) continue;
      std::vector<std::uint32_t> both = members[a];
      both.insert(both.end(), members[b].begin(), members[b].end());
      const PrimitiveFit fu = fit_primitive(region_points(mesh, geo, both, max_pts), ebar, params.fit);
      const double allowed = params.fit.complexity_factor * std::max(fa.rms, fb.rms) +
                             params.fit.complexity_slack * ebar;
      if (fu.primitive.type != t || !(fu.rms <= allowed)) continue;
      const int lo = std::min(a, b), hi = std::max(a, b);
      parent[hi] = lo;
      members[lo] = std::move(both);
      members[hi].clear();
      out.regions[lo].fit = fu;
      merged = true;
      ++out.n_regions_merged;
    }
    if (merged) {
      std::vector<std::vector<std::uint32_t>> kept;
      for (auto& m : members)
        if (!m.empty()) kept.push_back(std::move(m));
      std::sort(kept.begin(), kept.end(), [](const auto& x, const auto& y) {
        return *std::min_element(x.begin(), x.end()) < *std::min_element(y.begin(), y.end());
      });
      members = std::move(kept);
      for (std::size_t r = 0; r < members.size(); ++r)
        for (auto f : members[r]) out.face_region[f] = static_cast<std::int32_t>(r);
      out.regions.assign(members.size(), Region{});
      tbb::parallel_for(std::size_t(0), members.size(), [&](std::size_t r) {
        Region& reg = out.regions[r];
        reg.id = static_cast<int>(r);
        reg.n_faces = members[r].size();
        for (auto f : members[r]) reg.area += geo.areas[f];
        reg.fit = fit_primitive(region_points(mesh, geo, members[r], max_pts), ebar, params.fit);
      });
    }
  }

  // 8. Neighbours: shared boundary length per pair, split by the kind of the nearest line.
  struct PairInfo {
    std::array<double, 3> length{};                    // by Across
    Vector3d normal_lo = Vector3d::Zero(), normal_hi = Vector3d::Zero();  // faces' normals
  };
  std::map<std::pair<int, int>, PairInfo> pairs;
  const double reach = w + ebar;
  for (std::size_t f = 0; f < nf; ++f)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t g = adj[3 * f + k];
      if (g < 0 || static_cast<std::size_t>(g) < f) continue;
      const int a = out.face_region[f], b = out.face_region[g];
      if (a == b) continue;
      const Vector3d p = vpos(mesh, mesh.corner(f, k)), q = vpos(mesh, mesh.corner(f, (k + 1) % 3));
      const Vector3d m = 0.5 * (p + q);
      double best = reach * reach;
      Across across = Across::none;
      grid.visit(m - Vector3d::Constant(reach), m + Vector3d::Constant(reach), [&](const Sample& s) {
        const double d = (s.p - m).squaredNorm();
        if (d < best) best = d, across = lines[s.line].c0 ? Across::c0 : Across::c1;
        return true;
      });
      PairInfo& info = pairs[{std::min(a, b), std::max(a, b)}];
      const double len = (q - p).norm();
      info.length[static_cast<int>(across)] += len;
      const Vector3d nf_(geo.normals[3 * f], geo.normals[3 * f + 1], geo.normals[3 * f + 2]);
      const Vector3d ng(geo.normals[3 * g], geo.normals[3 * g + 1], geo.normals[3 * g + 2]);
      (a < b ? info.normal_lo : info.normal_hi) += len * nf_;
      (a < b ? info.normal_hi : info.normal_lo) += len * ng;
    }
  // Per region: neighbour → (info, this region is the lower id).
  std::vector<std::vector<std::pair<int, const PairInfo*>>> around(out.regions.size());
  for (const auto& [key, info] : pairs) {
    around[key.first].emplace_back(key.second, &info);
    around[key.second].emplace_back(key.first, &info);
  }
  for (Region& reg : out.regions) {
    for (const auto& [other, info] : around[reg.id]) {
      RegionNeighbour n;
      n.region = other;
      n.length = info->length[0] + info->length[1] + info->length[2];
      int best = 0;
      for (int c = 1; c < 3; ++c)
        if (info->length[c] > info->length[best]) best = c;
      n.across = static_cast<Across>(best);
      reg.neighbours.push_back(n);
    }
    std::sort(reg.neighbours.begin(), reg.neighbours.end(),
              [](const RegionNeighbour& x, const RegionNeighbour& y) { return x.region < y.region; });
  }

  // 9. Fillets and chamfers from the fits and the neighbour lines.
  for (Region& reg : out.regions) {
    std::vector<const RegionNeighbour*> c1, c0;
    double perimeter = 0;
    for (const auto& n : reg.neighbours) {
      perimeter += n.length;
      if (n.across == Across::c1) c1.push_back(&n);
      if (n.across == Across::c0) c0.push_back(&n);
    }
    auto by_length = [](const RegionNeighbour* x, const RegionNeighbour* y) {
      return x->length != y->length ? x->length > y->length : x->region < y->region;
    };
    std::sort(c1.begin(), c1.end(), by_length);
    std::sort(c0.begin(), c0.end(), by_length);
    const Primitive& p = reg.fit.primitive;
    // A fillet rounds between two C1 lines and curves more than both surfaces it blends
    // (the generator's truth uses the same rule).
    if ((p.type == PrimitiveType::cylinder || p.type == PrimitiveType::torus) && c1.size() >= 2) {
      const double r = blend_radius(p);
      const double ra = blend_radius(out.regions[c1[0]->region].fit.primitive);
      const double rb = blend_radius(out.regions[c1[1]->region].fit.primitive);
      if (ra > r && rb > r) {
        Fillet fl;
        fl.radius = r;
        fl.between = {std::min(c1[0]->region, c1[1]->region), std::max(c1[0]->region, c1[1]->region)};
        reg.fillet = fl;
      }
    }
    // A chamfer is a narrow plane strip between two C0 lines, turning moderately to both sides.
    if (p.type == PrimitiveType::plane && c0.size() >= 2) {
      const double la = c0[0]->length, lb = c0[1]->length, mean = 0.5 * (la + lb);
      const double width = reg.area / std::max(mean, 1e-300);
      bool turns = true;
      for (const RegionNeighbour* n : {c0[0], c0[1]}) {
        const PairInfo& info = pairs.at({std::min(reg.id, n->region), std::max(reg.id, n->region)});
        const Vector3d other = (reg.id < n->region ? info.normal_hi : info.normal_lo).normalized();
        const double turn = std::acos(std::clamp(std::abs(other.dot(p.axis)), 0.0, 1.0)) * 180.0 /
                            std::numbers::pi;
        turns = turns && turn >= params.chamfer_turn_deg[0] && turn <= params.chamfer_turn_deg[1];
      }
      if (turns && width <= params.chamfer_aspect * mean && la + lb >= 0.6 * perimeter) {
        Chamfer ch;
        ch.width = width;
        ch.between = {std::min(c0[0]->region, c0[1]->region), std::max(c0[0]->region, c0[1]->region)};
        reg.chamfer = ch;
      }
    }
  }
  return out;
}

std::array<std::uint8_t, 3> region_colour(const Region& region) {
  // HSV → RGB with the hue from the id by the golden ratio (neighbours rarely look alike).
  const double g = std::fmod(0.618033988749895 * (region.id + 1), 1.0);
  double h, s = 0.55, v = 0.9;
  if (region.fillet) {
    h = 20.0 + 25.0 * g, s = 0.85, v = 0.75 + 0.25 * g;  // oranges
  } else if (region.chamfer) {
    h = 270.0 + 30.0 * g, s = 0.6;  // violets
  } else {
    h = 60.0 + 200.0 * g;  // yellow-green through blue, away from both families
    v = 0.7 + 0.3 * std::fmod(g * 7.0, 1.0);
  }
  const double c = v * s, x = c * (1 - std::abs(std::fmod(h / 60.0, 2.0) - 1)), m = v - c;
  double r = 0, gg = 0, b = 0;
  const int sector = static_cast<int>(h / 60.0) % 6;
  switch (sector) {
    case 0: r = c, gg = x; break;
    case 1: r = x, gg = c; break;
    case 2: gg = c, b = x; break;
    case 3: gg = x, b = c; break;
    case 4: r = x, b = c; break;
    default: r = c, b = x; break;
  }
  auto byte = [m](double t) { return static_cast<std::uint8_t>(std::lround(255.0 * (t + m))); };
  return {byte(r), byte(gg), byte(b)};
}

namespace {

json finite_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

}  // namespace

std::string regions_json_string(const SegmentationResult& r, const TriMesh& mesh,
                                const SegmentationParams& p, const std::string& input) {
  json doc;
  doc["format"] = "featurelines.regions/1";
  doc["input"] = input;
  doc["faces"] = mesh.n_faces();
  doc["mean_edge_length"] = mesh.mean_edge_length;
  doc["parameters"] = {{"band_width", p.band_width},
                       {"sample_step", p.sample_step},
                       {"gap_close", p.gap_close},
                       {"min_region_area", p.min_region_area},
                       {"chamfer_aspect", p.chamfer_aspect},
                       {"chamfer_turn_deg", {p.chamfer_turn_deg[0], p.chamfer_turn_deg[1]}},
                       {"split_freeform", p.split_freeform},
                       {"merge_same_surface", p.merge_same_surface},
                       {"split_tolerance", p.split_tolerance},
                       {"split_normal_deg", p.split_normal_deg},
                       {"split_patch_faces", p.split_patch_faces},
                       {"split_max_parts", p.split_max_parts},
                       {"fit",
                        {{"freeform_rms", p.fit.freeform_rms},
                         {"complexity_factor", p.fit.complexity_factor},
                         {"complexity_slack", p.fit.complexity_slack},
                         {"max_points", p.fit.max_points},
                         {"iterations", p.fit.iterations},
                         {"huber_k", p.fit.huber_k}}}};
  doc["n_band_faces"] = r.n_band_faces;
  doc["n_slivers_merged"] = r.n_slivers_merged;
  doc["n_gaps_closed"] = r.n_gaps_closed;
  doc["n_regions_split"] = r.n_regions_split;
  doc["n_regions_merged"] = r.n_regions_merged;
  json regions = json::array();
  for (const Region& reg : r.regions) {
    json j;
    j["id"] = reg.id;
    j["type"] = to_string(reg.fit.primitive.type);
    j["params"] = detail::primitive_params_json(reg.fit.primitive);
    j["rms"] = finite_or_null(reg.fit.rms);
    json per = json::object();
    for (int t = 0; t < 5; ++t)
      per[to_string(static_cast<PrimitiveType>(t))] = finite_or_null(reg.fit.rms_per_type[t]);
    j["rms_per_type"] = std::move(per);
    j["area"] = reg.area;
    j["faces"] = reg.n_faces;
    json nb = json::array();
    for (const auto& n : reg.neighbours)
      nb.push_back({{"region", n.region}, {"across", to_string(n.across)}, {"length", n.length}});
    j["neighbours"] = std::move(nb);
    j["fillet"] = reg.fillet ? json{{"radius", reg.fillet->radius},
                                    {"between", {reg.fillet->between[0], reg.fillet->between[1]}}}
                             : json(nullptr);
    j["chamfer"] = reg.chamfer ? json{{"width", reg.chamfer->width},
                                      {"between", {reg.chamfer->between[0], reg.chamfer->between[1]}}}
                               : json(nullptr);
    regions.push_back(std::move(j));
  }
  doc["regions"] = std::move(regions);
  doc["face_region"] = r.face_region;
  return doc.dump(1) + "\n";
}

void write_regions_json(const std::filesystem::path& path, const SegmentationResult& result,
                        const TriMesh& mesh, const SegmentationParams& params,
                        const std::string& input) {
  const std::string text = regions_json_string(result, mesh, params, input);
  AtomicFile file(path, true);
  file.stream() << text;
  file.commit();
}

RegionsFile read_regions_json(const std::filesystem::path& path) {
  const std::string name = path.string();
  json doc;
  try {
    doc = json::parse(detail::read_text(path));
  } catch (const json::parse_error& e) {
    throw InvalidInput(name + ": not valid JSON (" + e.what() + ")");
  }
  if (!doc.is_object() || !doc.contains("format") || doc["format"] != "featurelines.regions/1")
    throw InvalidInput(name + ": not a featurelines.regions/1 file");
  if (!doc.contains("regions") || !doc["regions"].is_array() || !doc.contains("face_region") ||
      !doc["face_region"].is_array())
    throw InvalidInput(name + ": missing 'regions' or 'face_region'");
  RegionsFile out;
  for (std::size_t k = 0; k < doc["regions"].size(); ++k) {
    const json& j = doc["regions"][k];
    const std::string where = name + ": region " + std::to_string(k);
    if (!j.is_object() || !j.contains("id") || !j["id"].is_number_integer() ||
        j["id"].get<std::int64_t>() != static_cast<std::int64_t>(k))
      throw InvalidInput(where + ": 'id' must equal its position");
    Region reg;
    reg.id = static_cast<int>(k);
    reg.fit.primitive = detail::parse_primitive(j, where);
    reg.fit.rms = j.contains("rms") && j["rms"].is_number() ? j["rms"].get<double>() : kInf;
    reg.area = detail::parse_number(j, "area", where);
    if (j.contains("faces") && j["faces"].is_number_unsigned()) reg.n_faces = j["faces"].get<std::size_t>();
    if (j.contains("fillet") && j["fillet"].is_object()) {
      Fillet f;
      f.radius = detail::parse_number(j["fillet"], "radius", where + ": fillet");
      reg.fillet = f;
    }
    if (j.contains("chamfer") && j["chamfer"].is_object()) {
      Chamfer c;
      c.width = detail::parse_number(j["chamfer"], "width", where + ": chamfer");
      reg.chamfer = c;
    }
    out.regions.push_back(std::move(reg));
  }
  const auto n = static_cast<std::int64_t>(out.regions.size());
  out.face_region.reserve(doc["face_region"].size());
  for (const json& v : doc["face_region"]) {
    if (!v.is_number_integer() || v.get<std::int64_t>() < 0 || v.get<std::int64_t>() >= n)
      throw InvalidInput(name + ": face_region holds an id that names no region");
    out.face_region.push_back(static_cast<std::int32_t>(v.get<std::int64_t>()));
  }
  return out;
}

}  // namespace fl
