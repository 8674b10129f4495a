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
#include <tbb/enumerable_thread_specific.h>
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>
#include <tbb/task_arena.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <queue>
#include <sstream>
#include <tuple>

#include "detail/huge_pages.h"
#include "detail/primitive_distance.h"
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
// Key collisions (coordinates beyond 2^20 cells) only add candidates, never lose one. The
// cells live in one open-addressing table (flat arrays, linear probing, at most half full):
// the band test asks it ~8 times per face, mostly for empty cells, which std::unordered_map
// answered several times slower (profile: 10 % of a 1.4M-face extract --segment).
class SampleGrid {
 public:
  SampleGrid(std::vector<Sample> samples, double cell) : cell_(cell) {
    // Keys and sort in parallel: the (key, index) pairs are distinct, so any sort gives the one
    // order. (Built twice per run, for the gap rays and for the band; with the sampling and the
    // rays these were a serial ~0.1 s of the 3.3M-face fandisk's stage.)
    std::vector<std::pair<std::uint64_t, std::uint32_t>> keyed(samples.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, samples.size(), 16384), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const auto c = coords(samples[i].p);
        keyed[i] = {cell_key(c[0], c[1], c[2]), static_cast<std::uint32_t>(i)};
      }
    });
    tbb::parallel_sort(keyed.begin(), keyed.end());
    std::size_t n_cells = 0;
    for (std::size_t i = 0; i < keyed.size(); ++i) n_cells += i == 0 || keyed[i].first != keyed[i - 1].first;
    std::size_t cap = 16;
    while (cap < 2 * n_cells) cap *= 2;
    mask_ = cap - 1;
    keys_.assign(cap, kEmpty);
    ranges_.assign(cap, {0, 0});
    samples_.reserve(samples.size());
    for (std::size_t i = 0; i < keyed.size(); ++i) {
      if (i == 0 || keyed[i].first != keyed[i - 1].first) {
        std::size_t slot = hash(keyed[i].first);
        while (keys_[slot] != kEmpty) slot = (slot + 1) & mask_;
        keys_[slot] = keyed[i].first;
        ranges_[slot] = {static_cast<std::uint32_t>(i), static_cast<std::uint32_t>(i)};
        last_ = slot;
      }
      ranges_[last_].second = static_cast<std::uint32_t>(i + 1);
      samples_.push_back(samples[keyed[i].second]);
    }
    // The coarse occupancy bits: a dense grid over the samples' box, at most 2^24 cells.
    if (samples_.empty()) return;
    box_lo_ = box_hi_ = samples_[0].p;
    for (const Sample& q : samples_) box_lo_ = box_lo_.cwiseMin(q.p), box_hi_ = box_hi_.cwiseMax(q.p);
    const Vector3d ext = (box_hi_ - box_lo_).cwiseMax(Vector3d::Constant(cell_));
    coarse_ = std::max(2 * cell_, std::cbrt(ext.prod() / double(1 << 24)));
    for (int k = 0; k < 3; ++k) dims_[k] = static_cast<std::int64_t>(ext[k] / coarse_) + 1;
    while (dims_[0] * dims_[1] * dims_[2] > (std::int64_t(1) << 25)) {  // thin boxes: round-off
      coarse_ *= 1.25;
      for (int k = 0; k < 3; ++k) dims_[k] = static_cast<std::int64_t>(ext[k] / coarse_) + 1;
    }
    inv_coarse_ = 1.0 / coarse_;
    bits_.assign(static_cast<std::size_t>((dims_[0] * dims_[1] * dims_[2] + 63) / 64), 0);
    for (const Sample& q : samples_) {
      const auto c = coarse_coords(q.p);
      const std::size_t i = static_cast<std::size_t>((c[0] * dims_[1] + c[1]) * dims_[2] + c[2]);
      bits_[i / 64] |= std::uint64_t(1) << (i % 64);
    }
  }
  // False when no sample can lie in the box [lo, hi] (a few bit tests; most faces are far from
  // every line, and the hash lookups of visit() are what the band test spent its time on).
  bool maybe_any(const Vector3d& lo, const Vector3d& hi) const {
    if (samples_.empty()) return false;
    for (int k = 0; k < 3; ++k)
      if (hi[k] < box_lo_[k] || lo[k] > box_hi_[k]) return false;
    const auto a = coarse_coords(lo), b = coarse_coords(hi);
    for (std::int64_t x = a[0]; x <= b[0]; ++x)
      for (std::int64_t y = a[1]; y <= b[1]; ++y)
        for (std::int64_t z = a[2]; z <= b[2]; ++z) {
          const std::size_t i = static_cast<std::size_t>((x * dims_[1] + y) * dims_[2] + z);
          if (bits_[i / 64] >> (i % 64) & 1) return true;
        }
    return false;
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
    if (samples_.empty()) return;
    const auto a = coords(lo), b = coords(hi);
    for (std::int64_t x = a[0]; x <= b[0]; ++x)
      for (std::int64_t y = a[1]; y <= b[1]; ++y)
        for (std::int64_t z = a[2]; z <= b[2]; ++z) {
          const std::uint64_t key = cell_key(x, y, z);
          std::size_t slot = hash(key);
          while (keys_[slot] != key && keys_[slot] != kEmpty) slot = (slot + 1) & mask_;
          if (keys_[slot] == kEmpty) continue;
          for (std::uint32_t i = ranges_[slot].first; i < ranges_[slot].second; ++i)
            if (!f(samples_[i])) return;
        }
  }
  bool empty() const { return samples_.empty(); }

 private:
  // The coarse cell of p, clamped to the grid. Any non-decreasing map of each coordinate does
  // (a sample in [lo, hi] has its cell between those of lo and hi), so a multiplication and a
  // truncation after the clamp rather than a division and std::floor: maybe_any() runs this
  // twice per face, and the divisions were most of the band test's time away from the lines.
  std::array<std::int64_t, 3> coarse_coords(const Vector3d& p) const {
    std::array<std::int64_t, 3> c;
    for (int k = 0; k < 3; ++k) {
      const double t = (p[k] - box_lo_[k]) * inv_coarse_;
      const auto top = static_cast<double>(dims_[k] - 1);
      c[k] = !(t > 0) ? 0 : t >= top ? dims_[k] - 1 : static_cast<std::int64_t>(t);
    }
    return c;
  }
  Vector3d box_lo_ = Vector3d::Zero(), box_hi_ = Vector3d::Zero();
  double coarse_ = 1.0, inv_coarse_ = 1.0;
  std::array<std::int64_t, 3> dims_{1, 1, 1};
  std::vector<std::uint64_t> bits_;
  static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);  // no cell_key has all 64 bits set
  std::size_t hash(std::uint64_t key) const {
    return static_cast<std::size_t>((key * 0x9E3779B97F4A7C15ull) >> 20) & mask_;
  }
  double cell_;
  std::size_t mask_ = 0, last_ = 0;
  std::vector<Sample> samples_;
  std::vector<std::uint64_t> keys_;
  std::vector<std::pair<std::uint32_t, std::uint32_t>> ranges_;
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
  // Per line in parallel, joined in line order (the same samples as one loop).
  lengths.assign(lines.size(), 0.0);
  std::vector<std::vector<Sample>> per_line(lines.size());
  tbb::parallel_for(std::size_t(0), lines.size(), [&](std::size_t li) {
    const std::vector<Vector3d>& pts = lines[li].points;
    if (pts.empty()) return;
    const bool close = lines[li].closed && pts.size() > 2;  // the closing segment back to the start
    const std::size_t n = pts.size() + (close ? 1 : 0);
    auto at = [&](std::size_t k) -> const Vector3d& { return k < pts.size() ? pts[k] : pts[0]; };
    std::vector<Sample>& out = per_line[li];
    const auto id = static_cast<std::uint32_t>(li);
    out.push_back({pts[0], id, 0.0});
    double s = 0, next = step;
    for (std::size_t k = 1; k < n; ++k) {
      const double len = (at(k) - at(k - 1)).norm();
      while (next < s + len) {
        out.push_back({at(k - 1) + (next - s) / len * (at(k) - at(k - 1)), id, next});
        next += step;
      }
      s += len;
    }
    out.push_back({at(n - 1), id, s});
    lengths[li] = s;
  });
  std::size_t total = 0;
  for (const auto& v : per_line) total += v.size();
  std::vector<Sample> out;
  out.reserve(total);
  for (const auto& v : per_line) out.insert(out.end(), v.begin(), v.end());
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
      // The tolerance is relative: an absolute 1e-12 on a mesh at scale 1e-40 made ~1e29
      // samples (out of memory).
      for (double d = step; step > 0.0 && d <= reach * (1.0 + 1e-12); d += step) ray.q.push_back(e + d * t);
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
  // The rays are tested in parallel: each raises keep[] entries to a maximum, which is the same
  // whatever order the raises come in.
  std::vector<std::atomic<std::size_t>> keep(rays.size());
  for (auto& k : keep) k.store(0, std::memory_order_relaxed);
  auto raise = [&](std::size_t r, std::size_t v) {
    std::size_t cur = keep[r].load(std::memory_order_relaxed);
    while (cur < v && !keep[r].compare_exchange_weak(cur, v, std::memory_order_relaxed)) {
    }
  };
  tbb::parallel_for(std::size_t(0), rays.size(), [&](std::size_t r) {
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
          raise(other, static_cast<std::size_t>(s.s) + 1);
        } else if (s.line == ray.line && std::abs(s.s - ray.s_end) < reach + 2 * ebar) {
          return true;  // the line it continues
        }
        raise(r, k + 1);
        met = true;
        return false;
      });
    }
  });
  std::size_t closed = 0;
  for (std::size_t r = 0; r < rays.size(); ++r) {
    const std::size_t kept = keep[r].load(std::memory_order_relaxed);
    if (kept == 0) continue;
    ++closed;
    for (std::size_t k = 0; k < kept; ++k) samples.push_back({rays[r].q[k], rays[r].line, rays[r].s_end});
  }
  return closed;
}

Vector3d vpos(const TriMesh& m, std::uint32_t v) { return m.position(v); }

// The unit normal of face f, as face_geometry() computes it (zero for a zero-area face). The
// segmentation needs normals of few faces (fit samples, grow fronts, boundaries), so it keeps
// only the areas: the 75 MB normal array was most of its face_geometry() time (fresh memory).
Vector3d face_normal(const TriMesh& mesh, std::size_t f) {
  const Vector3d n = mesh.face_cross(f);
  const double len = n.norm();
  return len > 0 ? Vector3d(n / len) : Vector3d::Zero();
}

// The faces reachable from `start` across edges where the faces turn by less than
// acos(cos_turn), through faces `is_free` accepts; each face reached is `take`n. The group goes
// to `group` (search order), its area is returned.
template <class IsFree, class Take>
double grow_smooth_group(const TriMesh& mesh, const std::vector<std::int32_t>& adj, const std::vector<double>& areas,
                         std::uint32_t start, double cos_turn, IsFree&& is_free, Take&& take,
                         std::vector<std::uint32_t>& stack, std::vector<std::uint32_t>& group) {
  group.clear();
  stack.assign(1, start);
  double area = 0;
  while (!stack.empty()) {
    const std::uint32_t f = stack.back();
    stack.pop_back();
    group.push_back(f);
    area += areas[f];
    for (int k = 0; k < 3; ++k) {
      const std::int32_t g = adj[3 * f + k];
      if (g < 0 || !is_free(g) || face_normal(mesh, f).dot(face_normal(mesh, g)) < cos_turn) continue;
      take(g);
      stack.push_back(static_cast<std::uint32_t>(g));
    }
  }
  return area;
}

// face_geometry() without the normals (face_normal() computes them on demand).
FaceGeometry face_areas(const TriMesh& mesh) {
  const std::size_t nf = mesh.n_faces();
  FaceGeometry g;
  detail::resize_huge(g.areas, nf);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf), [&](const auto& range) {
    for (std::size_t f = range.begin(); f != range.end(); ++f) g.areas[f] = 0.5 * mesh.face_cross(f).norm();
  });
  return g;
}

// Points of a set of faces for fitting: the three corners with the face normal, a third of the
// area each; faces strided so that big regions stay cheap (the fit caps points anyway).
PointSet region_points(const TriMesh& mesh, const FaceGeometry& geo,
                       const std::vector<std::uint32_t>& faces, std::size_t max_points) {
  PointSet s;
  const std::size_t stride = std::max<std::size_t>(1, 3 * faces.size() / std::max<std::size_t>(max_points, 1));
  for (std::size_t i = 0; i < faces.size(); i += stride) {
    const std::uint32_t f = faces[i];
    const Vector3d n = face_normal(mesh, f);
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
    sum += detail::primitive_distance_inline(p, x);
  }
  sum += detail::primitive_distance_inline(p, c / 3.0);
  const double d = sum / 4.0 / ebar;
  return std::isfinite(d) ? d : 1e9;
}

// How far the farthest corner of face f lies from a primitive, in ē (0 for freeform: a region
// no primitive fits cannot tell its faces from others, and takes its band faces as before),
// and face_cost(), on one evaluation of the corner distances (the same operations in the same
// order as face_cost, so the same bits): the band floods ask both per item.
std::pair<double, double> face_reach_cost(const TriMesh& mesh, std::uint32_t f, const Primitive& p, double ebar) {
  if (p.type == PrimitiveType::freeform) return {0.0, 1.0};
  Vector3d c = Vector3d::Zero();
  double sum = 0, far = 0;
  for (int k = 0; k < 3; ++k) {
    const Vector3d x = vpos(mesh, mesh.corner(f, k));
    c += x;
    const double d = detail::primitive_distance_inline(p, x);
    sum += d;
    far = std::max(far, d);
  }
  sum += detail::primitive_distance_inline(p, c / 3.0);
  const double cost = sum / 4.0 / ebar;
  far /= ebar;
  return {std::isfinite(far) ? far : kInf, std::isfinite(cost) ? cost : 1e9};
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


// Splits a region that no primitive fits (two faces joined through a gap in a line, or blends
// no line separates, like the cylinders and corner spheres of a rounded box) by greedy
// primitive growing, after Schnabel et al.'s largest-consensus-first: from a few seeds, fit a
// small patch, grow it over faces that lie on the patch's primitive (distance and normal),
// refit once, keep the largest, repeat. Faces left over join the adjacent part they fit best.
// Visited flags of one thread's region grows: one bit per face, set for the faces a grow
// queues and cleared from its queue when it ends. Bits, not a stamp per face: the stamps were
// 12.6 MB per thread at 3.2M faces, and their first touch was ~120 ms of the split (fresh
// memory costs ~3 ms/MiB on the machines we measure on); the queue is kept for the next grow.
struct GrowStamps {
  std::vector<std::uint64_t> bits;
  std::vector<std::uint32_t> queue;
  std::vector<std::vector<std::uint32_t>> candidates;  // per chunk of a level (grow, below)
};
using ThreadStamps = tbb::enumerable_thread_specific<GrowStamps>;

// Where two parts of a split meet, the boundary is wherever the greedy growth stopped: the part
// grown first (the larger: an edge cylinder) runs on into its neighbour (a corner sphere) for
// as long as the neighbour stays within the growth tolerance of its surface, ≈ √(2·r·tol) past
// the true junction where two surfaces meet tangentially (0.7 ē at r = 4 ē; measured on the
// rounded box: a third of every corner sphere's area went to its cylinders). So, with every
// part's primitive fitted: the faces of a part that lie closer to the primitive of a touching
// part than to their own are released, and released faces are handed out again best fit first
// (the priority flood of the band faces, step 6), which puts the boundary where the surfaces
// cross over. scratch holds the part id of every face of the region on entry and on return.
void settle_part_boundaries(const TriMesh& mesh, const FaceGeometry& geo,
                            const std::vector<std::int32_t>& adj, const std::vector<std::uint32_t>& faces,
                            const std::vector<std::int32_t>& owner, double ebar,
                            const SegmentationParams& params, std::vector<std::int32_t>& scratch,
                            std::vector<std::vector<std::uint32_t>>& parts) {
  const std::int32_t own = owner[faces.front()];
  const auto max_pts = static_cast<std::size_t>(std::max(params.fit.max_points, 50));
  std::vector<Primitive> prim(parts.size());
  tbb::parallel_for(std::size_t(0), parts.size(), [&](std::size_t p) {
    prim[p] = fit_primitive(region_points(mesh, geo, parts[p], max_pts), ebar, params.fit).primitive;
  });
  auto in_region = [&](std::int32_t g) { return g >= 0 && owner[g] == own; };
  // The parts each part touches, and the faces on a boundary between two parts (in parallel:
  // one pass over the region's faces, the only one the settling makes).
  std::vector<std::vector<std::int32_t>> touching(parts.size());
  std::vector<std::uint32_t> boundary;
  {
    struct Local {
      std::vector<std::pair<std::int32_t, std::int32_t>> pairs;
      std::vector<std::uint32_t> faces;
    };
    tbb::enumerable_thread_specific<Local> local;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, faces.size(), 4096), [&](const auto& r) {
      Local& l = local.local();
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const std::uint32_t f = faces[i];
        bool on_boundary = false;
        for (int k = 0; k < 3; ++k) {
          const std::int32_t g = adj[3 * f + k];
          // scratch first: most neighbours are of the same part, and owner is a second random read
          if (g >= 0 && scratch[g] != scratch[f] && in_region(g)) l.pairs.emplace_back(scratch[f], scratch[g]), on_boundary = true;
        }
        if (on_boundary) l.faces.push_back(f);
      }
    });
    for (const Local& l : local) {
      for (const auto& [a, b] : l.pairs) touching[a].push_back(b);
      boundary.insert(boundary.end(), l.faces.begin(), l.faces.end());
    }
  }
  for (auto& t : touching) {
    std::sort(t.begin(), t.end());
    t.erase(std::unique(t.begin(), t.end()), t.end());
  }
  // The release test (a face lies closer to a touching part's primitive than to its own part's),
  // on the labels before any release, made only where it can matter: from the boundary faces
  // through released faces. A group of released faces that reaches no boundary face touches
  // only kept faces of its own part, so the flood below would give it back to that part anyway;
  // testing every face of the region (two face costs each) was most of the settling's time.
  // Tested faces are marked in scratch as -3 - part (kept) or -3 - part - n_parts (released).
  const auto n_parts = static_cast<std::int32_t>(parts.size());
  auto part_of = [&](std::int32_t s) { return s >= 0 ? s : s > -3 - n_parts ? -3 - s : -3 - n_parts - s; };
  auto test = [&](std::uint32_t f) {
    const std::int32_t p = scratch[f];
    bool released = false;
    if (!touching[p].empty() && prim[p].type != PrimitiveType::freeform) {
      const double c = face_cost(mesh, f, prim[p], ebar);
      for (const std::int32_t q : touching[p])
        if (face_cost(mesh, f, prim[q], ebar) < c) {
          released = true;
          break;
        }
    }
    scratch[f] = released ? -3 - p - n_parts : -3 - p;
    return released;
  };
  std::vector<std::uint32_t> tested;  // every face marked, to undo the marks
  std::vector<std::pair<std::uint32_t, std::int32_t>> released;  // (face, its part before)
  for (const std::uint32_t f : boundary) {
    if (scratch[f] < 0) continue;  // tested already (reached from an earlier boundary face)
    const std::int32_t p = scratch[f];
    tested.push_back(f);
    if (!test(f)) continue;
    released.emplace_back(f, p);
    for (std::size_t i = released.size() - 1; i < released.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const std::int32_t g = adj[3 * released[i].first + k];
        if (!in_region(g) || scratch[g] < 0) continue;
        const std::int32_t pg = scratch[g];
        tested.push_back(static_cast<std::uint32_t>(g));
        if (test(static_cast<std::uint32_t>(g))) released.emplace_back(static_cast<std::uint32_t>(g), pg);
      }
  }
  for (const std::uint32_t f : tested) scratch[f] = part_of(scratch[f]);
  if (released.empty()) {
    // Nothing to hand out; the parts are rebuilt in the region's face order (below) as when
    // a face anywhere is released, and kept as they are only when no face at all is (rare:
    // this full test is what the search above spares in every other case).
    const bool any = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, faces.size(), 4096), false,
        [&](const auto& r, bool found) {
          for (std::size_t i = r.begin(); i != r.end() && !found; ++i) {
            const std::uint32_t f = faces[i];
            const std::int32_t p = scratch[f];
            if (touching[p].empty() || prim[p].type == PrimitiveType::freeform) continue;
            const double c = face_cost(mesh, f, prim[p], ebar);
            for (const std::int32_t q : touching[p])
              if (face_cost(mesh, f, prim[q], ebar) < c) {
                found = true;
                break;
              }
          }
          return found;
        },
        [](bool a, bool b) { return a || b; });
    if (!any) return;
  }
  for (const auto& [f, p] : released) scratch[f] = -2;
  // Released faces are handed out best fit first from the kept faces beside them (the items
  // are totally ordered, so the order they are pushed in does not matter).
  using Item = std::tuple<double, std::uint32_t, std::int32_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> pq;
  for (const auto& [f, p0] : released)
    for (int k = 0; k < 3; ++k) {
      const std::int32_t g = adj[3 * f + k];
      if (in_region(g) && scratch[g] >= 0)
        pq.emplace(face_cost(mesh, f, prim[scratch[g]], ebar), f, scratch[g]);
    }
  auto push_neighbours = [&](std::uint32_t f) {
    const std::int32_t p = scratch[f];
    for (int k = 0; k < 3; ++k) {
      const std::int32_t g = adj[3 * f + k];
      if (in_region(g) && scratch[g] == -2)
        pq.emplace(face_cost(mesh, static_cast<std::uint32_t>(g), prim[p], ebar), static_cast<std::uint32_t>(g), p);
    }
  };
  while (!pq.empty()) {
    const auto [cost, f, p] = pq.top();
    pq.pop();
    if (scratch[f] != -2) continue;
    scratch[f] = p;
    push_neighbours(f);
  }
  // A face no kept face reached (a whole part released towards its neighbour and cut off from
  // it) keeps its part.
  for (const auto& [f, p] : released)
    if (scratch[f] == -2) scratch[f] = p;
  std::vector<std::vector<std::uint32_t>> settled(parts.size());
  for (std::size_t p = 0; p < parts.size(); ++p) settled[p].reserve(parts[p].size());
  for (auto f : faces) settled[scratch[f]].push_back(f);
  parts.clear();
  bool renumber = false;
  for (auto& p : settled) {
    if (p.empty()) renumber = true;
    else parts.push_back(std::move(p));
  }
  if (renumber)
    for (std::size_t p = 0; p < parts.size(); ++p)
      for (auto f : parts[p]) scratch[f] = static_cast<std::int32_t>(p);
}

std::vector<std::vector<std::uint32_t>> split_by_primitives(
    const TriMesh& mesh, const FaceGeometry& geo, const std::vector<std::int32_t>& adj,
    const std::vector<std::uint32_t>& faces, const std::vector<std::int32_t>& owner, double ebar,
    double noise, const SegmentationParams& params, std::vector<std::int32_t>& scratch,
    ThreadStamps& stamps) {
  // Regions are split in parallel on one scratch array: this call reads and writes scratch only
  // on its own faces (owner[f] == own), so no two calls touch the same entry.
  const std::int32_t own = owner[faces.front()];
  // Clean patches only: half the growth tolerance on clean data, above the noise otherwise.
  const double patch_rms_max = std::max(0.5 * params.split_tolerance * ebar, 1.5 * noise);
  // scratch[f]: −1 outside the region, −2 unclaimed, ≥ 0 the part it went to.
  for (auto f : faces) scratch[f] = -2;
  const double min_area = std::max(params.min_region_area, 1.0) * ebar * ebar;
  const double cos_max = std::cos(params.split_normal_deg * std::numbers::pi / 180.0);
  // The seed patch keeps to faces within 2 × split_normal_deg of the seed's normal: a region
  // joined through a line gap holds narrow faces meeting at sharp edges (a plate's side walls,
  // 3 ē high: ABC 00000830), and a patch grown blindly over such an edge never fits cleanly, so
  // those faces never started a part and went to the plate's top by hops.
  const double cos_patch = std::cos(std::min(2.0 * params.split_normal_deg, 89.0) * std::numbers::pi / 180.0);
  const auto max_pts = static_cast<std::size_t>(std::max(params.fit.max_points, 50));
  std::vector<std::vector<std::uint32_t>> parts;
  std::vector<std::uint32_t> remaining = faces;
  // BFS over unclaimed faces (scratch is only read here). Whether a face joins depends on that
  // face alone (its distance and normal to prim, or its normal against the seed's), so a grow
  // can go level by level: the faces a level reaches are tested in parallel chunks and queued
  // in the order of the level, each at its first arrival — the queue of the one-face-at-a-time
  // BFS, face for face. The big grows of a split (a 300 K-face cylinder, twice per seed) were
  // most of its time, one thread each.
  auto grow = [&](std::uint32_t seed, const Primitive& prim, double tol, std::size_t limit,
                  std::vector<std::uint32_t>& out) {
    GrowStamps& st = stamps.local();
    const Vector3d seed_normal = face_normal(mesh, seed);
    if (st.bits.size() != (scratch.size() + 63) / 64) st.bits.assign((scratch.size() + 63) / 64, 0);
    std::uint64_t* const bits = st.bits.data();
    auto seen = [bits](std::size_t f) { return bits[f / 64] >> (f % 64) & 1; };
    auto flag = [bits](std::size_t f) { bits[f / 64] ^= std::uint64_t(1) << (f % 64); };  // set or clear
    // Whether unflagged neighbour g of a queued face joins.
    auto joins = [&](std::int32_t g) {
      if (g < 0 || owner[g] != own || scratch[g] != -2) return false;
      if (prim.type != PrimitiveType::freeform) {
        // face_cost and face_centroid on one load of the corners (the same sums, the same bits).
        const Vector3d x0 = vpos(mesh, mesh.corner(g, 0)), x1 = vpos(mesh, mesh.corner(g, 1)),
                       x2 = vpos(mesh, mesh.corner(g, 2));
        const Vector3d c = ((Vector3d::Zero() + x0) + x1) + x2;
        const double cost = ((((0.0 + detail::primitive_distance_inline(prim, x0)) +
                               detail::primitive_distance_inline(prim, x1)) +
                              detail::primitive_distance_inline(prim, x2)) +
                             detail::primitive_distance_inline(prim, c / 3.0)) / 4.0 / ebar;
        if ((std::isfinite(cost) ? cost : 1e9) > tol) return false;
        const Vector3d n = primitive_normal(prim, (x0 + x1 + x2) / 3.0);
        // face_normal(mesh, g) from the corners already loaded
        const Vector3d cr = (x1 - x0).cross(x2 - x0);
        const double len = cr.norm();
        const Vector3d ng = len > 0 ? Vector3d(cr / len) : Vector3d::Zero();
        return std::abs(n.dot(ng)) >= cos_max;
      }
      return face_normal(mesh, g).dot(seed_normal) >= cos_patch;  // one side of a sharp edge (cos_patch)
    };
    out.clear();
    std::vector<std::uint32_t>& queue = st.queue;
    queue.assign(1, seed);
    flag(seed);
    if (limit < faces.size()) {  // a seed patch: a few dozen faces, one at a time
      for (std::size_t i = 0; i < queue.size() && out.size() < limit; ++i) {
        const std::uint32_t f = queue[i];
        out.push_back(f);
        for (int k = 0; k < 3; ++k) {
          const std::int32_t g = adj[3 * f + k];
          if (g < 0 || seen(static_cast<std::size_t>(g)) || !joins(g)) continue;
          flag(static_cast<std::size_t>(g));
          queue.push_back(static_cast<std::uint32_t>(g));
        }
      }
    } else {  // the whole region may join (out.size() never reaches the limit before the end)
      constexpr std::size_t kChunk = 1024;
      std::vector<std::vector<std::uint32_t>>& cand = st.candidates;
      for (std::size_t begin = 0; begin < queue.size();) {
        const std::size_t end = queue.size();
        if (end - begin < 2 * kChunk) {
          // A small level: one at a time (the same queue; the next level's first faces may be
          // flagged before the rest of this level is scanned, as in the plain BFS).
          for (std::size_t i = begin; i < end; ++i) {
            const std::uint32_t f = queue[i];
            for (int k = 0; k < 3; ++k) {
              const std::int32_t g = adj[3 * f + k];
              if (g < 0 || seen(static_cast<std::size_t>(g)) || !joins(g)) continue;
              flag(static_cast<std::size_t>(g));
              queue.push_back(static_cast<std::uint32_t>(g));
            }
          }
        } else {
          const std::size_t n_chunks = (end - begin + kChunk - 1) / kChunk;
          if (cand.size() < n_chunks) cand.resize(n_chunks);
          // Isolated: this thread holds its stamps, so it must not pick up another region's
          // split (which would use the same stamps) while it waits for the chunks.
          tbb::this_task_arena::isolate([&] {
            tbb::parallel_for(std::size_t(0), n_chunks, [&](std::size_t c) {
              std::vector<std::uint32_t>& v = cand[c];
              v.clear();
              for (std::size_t i = begin + c * kChunk; i < std::min(end, begin + (c + 1) * kChunk); ++i) {
                const std::uint32_t f = queue[i];
                for (int k = 0; k < 3; ++k) {
                  const std::int32_t g = adj[3 * f + k];
                  if (g >= 0 && !seen(static_cast<std::size_t>(g)) && joins(g)) v.push_back(static_cast<std::uint32_t>(g));
                }
              }
            });
          });
          for (std::size_t c = 0; c < n_chunks; ++c)
            for (const std::uint32_t g : cand[c])
              if (!seen(g)) flag(g), queue.push_back(g);
        }
        begin = end;
      }
      out = queue;
    }
    for (const std::uint32_t f : queue) flag(f);  // every queued face was flagged once
  };
  // Candidates carried over from earlier rounds: a grow's result depends only on its own faces
  // being unclaimed (a face it rejected stays rejected once claimed), so a candidate none of
  // whose faces (patch, first and second grow) went to a kept part is exactly what growing
  // from its seed again would give. Keeping them spares most grows and fits of a region cut
  // into many parts (the rounded box's blend network: 26 rounds of 12 seeds).
  struct Candidate {
    std::vector<std::uint32_t> part, touched;  // touched: the patch and the first grow
    double area = 0;
  };
  std::vector<Candidate> pool;
  for (int iter = 0; iter < params.split_max_parts && !remaining.empty(); ++iter) {
    double area_left = 0;
    for (auto f : remaining) area_left += geo.areas[f];
    if (area_left < min_area) break;
    const std::size_t n_seeds = std::min<std::size_t>(12, remaining.size());
    // Seeds go in seed order (each grow is parallel inside). A seed that lies in a part an
    // earlier seed grew, or in a candidate carried over from an earlier round (pool, above), is
    // skipped: it would grow that surface again (the greedy loop's cost was ~3 full-region grows
    // per seed). The largest candidate is kept (the oldest on ties). Until session 9 the seeds
    // went in parallel waves of two, and a seed was skipped only for the parts of earlier waves:
    // both seeds of the sample part's first wave grew the same 307 K-face cylinder.
    std::vector<std::vector<std::uint32_t>> grown(n_seeds);
    std::vector<double> grown_area(n_seeds, 0.0);
    std::vector<std::vector<std::uint32_t>> touched(n_seeds);
    std::vector<std::uint32_t> seeds(n_seeds);
    for (std::size_t si = 0; si < n_seeds; ++si)
      seeds[si] = remaining[(si * remaining.size()) / n_seeds + remaining.size() / (2 * n_seeds)];
    // Which of this round's seeds a part holds, one bit per seed: a scan of the part against the
    // ≤ 12 seeds (sorting every grown part to look the seeds up was ~10 % of the split).
    std::vector<std::pair<std::uint32_t, std::uint32_t>> seed_index(n_seeds);  // (face, seed)
    for (std::size_t si = 0; si < n_seeds; ++si) seed_index[si] = {seeds[si], static_cast<std::uint32_t>(si)};
    std::sort(seed_index.begin(), seed_index.end());
    auto seeds_in = [&](const std::vector<std::uint32_t>& part) {
      std::uint32_t bits = 0;
      for (const std::uint32_t f : part) {
        const auto it = std::lower_bound(seed_index.begin(), seed_index.end(), std::make_pair(f, std::uint32_t(0)));
        if (it != seed_index.end() && it->first == f) bits |= std::uint32_t(1) << it->second;
      }
      return bits;
    };
    std::uint32_t in_pool = 0;  // seeds held by a candidate carried over
    for (const Candidate& c : pool) in_pool |= seeds_in(c.part);
    std::vector<std::uint32_t> holds(n_seeds, 0);  // seeds held by this round's parts
    auto in_earlier_part = [&](std::size_t si) {
      if (in_pool >> si & 1) return true;
      for (std::size_t sj = 0; sj < si; ++sj)
        if (holds[sj] >> si & 1) return true;
      return false;
    };
    // A seed's candidate depends only on the faces unclaimed at the round's start (scratch is
    // not written in the loop), so the seeds that go on are evaluated in waves of one per
    // thread, in parallel, and then taken in seed order with the skip rule above: a seed held
    // by the part of an earlier seed of the round is dropped (its candidate was speculative), as
    // if it had never been grown. The candidates and the parts kept are those of the one-seed-
    // at-a-time loop for any thread count and wave size; the drops are the cost (the split of
    // the subdivided fandisk's freeform faces, one region, was a serial ~0.25 s of fits).
    std::vector<std::uint8_t> finished(n_seeds, 0);  // reached its second grow: its part holds seeds
    auto evaluate = [&](std::size_t si) {
      const std::uint32_t seed = seeds[si];
      std::vector<std::uint32_t> patch;
      grow(seed, Primitive{}, 0.0, static_cast<std::size_t>(params.split_patch_faces), patch);
      if (patch.size() < 8) return;
      PrimitiveFit fit = fit_primitive(region_points(mesh, geo, patch, max_pts), ebar, params.fit, true);
      // A patch straddling two surfaces (a cylinder and its corner sphere) fits some third
      // type loosely; such a start would grow across both, so only clean patches start parts.
      if (fit.primitive.type == PrimitiveType::freeform || fit.rms > patch_rms_max) return;
      double tol = std::max(3.0 * fit.rms / ebar, params.split_tolerance);
      grow(seed, fit.primitive, tol, faces.size(), grown[si]);
      touched[si] = patch;
      touched[si].insert(touched[si].end(), grown[si].begin(), grown[si].end());
      // Refit on what grew (a patch is too small for an accurate radius), then grow again.
      fit = fit_primitive(region_points(mesh, geo, grown[si], max_pts), ebar, params.fit, true);
      if (fit.primitive.type == PrimitiveType::freeform) {
        grown[si].clear();
        return;
      }
      tol = std::max(3.0 * fit.rms / ebar, params.split_tolerance);
      grow(seed, fit.primitive, tol, faces.size(), grown[si]);
      for (auto f : grown[si]) grown_area[si] += geo.areas[f];
      finished[si] = 1;
    };
    const std::size_t wave = std::max<std::size_t>(
        1, std::min<std::size_t>(static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()),
                                 tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism)));
    for (std::size_t next = 0; next < n_seeds;) {
      // The next `wave` seeds not already known to be skipped (in_earlier_part only grows).
      std::vector<std::size_t> batch;
      std::size_t last = next;
      for (std::size_t si = next; si < n_seeds && batch.size() < wave; ++si)
        if (!in_earlier_part(si)) batch.push_back(si), last = si;
      if (batch.empty()) break;
      // Isolated: a thread waiting for the wave must not take up another region's whole split.
      tbb::this_task_arena::isolate([&] {
        tbb::parallel_for(std::size_t(0), batch.size(), [&](std::size_t b) { evaluate(batch[b]); });
      });
      for (const std::size_t si : batch) {
        if (in_earlier_part(si)) {  // held by a part of this wave's earlier seed: never grown
          grown[si].clear(), touched[si].clear(), grown_area[si] = 0, finished[si] = 0;
          continue;
        }
        if (finished[si]) holds[si] = seeds_in(grown[si]);  // for in_earlier_part
      }
      next = last + 1;
    }
    for (std::size_t si = 0; si < n_seeds; ++si)
      if (grown_area[si] > 0)
        pool.push_back({std::move(grown[si]), std::move(touched[si]), grown_area[si]});
    // The largest candidate, the oldest on ties (pool order: carried over, then this round's).
    std::size_t best_i = pool.size();
    double best_area = 0;
    for (std::size_t i = 0; i < pool.size(); ++i)
      if (pool[i].area > best_area) best_area = pool[i].area, best_i = i;
    // Largest consensus first: once the best part explains under split_min_share of what is left,
    // the rest is not made of primitives (a freeform surface) and is not cut into pieces (the
    // sample part's 687 K-face freeform core went through all 64 iterations, 12 seeds each,
    // for parts of 1–3 % that the merge step joined again).
    if (best_area < min_area || best_area < params.split_min_share * area_left) break;
    const auto id = static_cast<std::int32_t>(parts.size());
    for (auto f : pool[best_i].part) scratch[f] = id;
    parts.push_back(std::move(pool[best_i].part));
    {
      std::vector<Candidate> kept;
      for (std::size_t i = 0; i < pool.size(); ++i) {
        if (i == best_i) continue;
        auto free = [&](const std::vector<std::uint32_t>& v) {
          return std::all_of(v.begin(), v.end(), [&](std::uint32_t f) { return scratch[f] == -2; });
        };
        if (free(pool[i].part) && free(pool[i].touched)) kept.push_back(std::move(pool[i]));
      }
      pool.swap(kept);
    }
    std::vector<std::uint32_t> rest;
    for (auto f : remaining)
      if (scratch[f] == -2) rest.push_back(f);
    remaining.swap(rest);
  }
  if (parts.empty()) {
    for (auto f : faces) scratch[f] = -1;
    return {faces};
  }
  // Leftovers: flood from the parts, nearest by hops (they are thin seams between parts). The
  // flood starts from the part faces beside an unclaimed face, in the order of the parts and
  // their faces: the other part faces would only be popped first and add nothing.
  std::vector<std::uint32_t> frontier;
  if (!remaining.empty()) {
    auto beside_unclaimed = [&](std::uint32_t f) {
      for (int k = 0; k < 3; ++k) {
        const std::int32_t g = adj[3 * f + k];
        if (g >= 0 && owner[g] == own && scratch[g] == -2) return true;
      }
      return false;
    };
    for (const auto& part : parts) {
      constexpr std::size_t kChunk = 16384;
      std::vector<std::vector<std::uint32_t>> chunk((part.size() + kChunk - 1) / kChunk);
      tbb::parallel_for(std::size_t(0), chunk.size(), [&](std::size_t c) {
        for (std::size_t i = c * kChunk; i < std::min(part.size(), (c + 1) * kChunk); ++i)
          if (beside_unclaimed(part[i])) chunk[c].push_back(part[i]);
      });
      for (const auto& v : chunk) frontier.insert(frontier.end(), v.begin(), v.end());
    }
  }
  for (std::size_t i = 0; i < frontier.size(); ++i) {
    const std::uint32_t f = frontier[i];
    for (int k = 0; k < 3; ++k) {
      const std::int32_t g = adj[3 * f + k];
      if (g >= 0 && owner[g] == own && scratch[g] == -2) {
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
  if (!lost.empty()) {
    for (auto f : lost) scratch[f] = static_cast<std::int32_t>(parts.size());
    parts.push_back(lost);
  }
  if (parts.size() >= 2) settle_part_boundaries(mesh, geo, adj, faces, owner, ebar, params, scratch, parts);
  for (auto f : faces) scratch[f] = -1;
  return parts;
}

// The edges (f, k) between two regions (adj[3f + k] = g > f, region[f] != region[g]) in the
// order of a scan over the faces, found in parallel: the scans over all faces that sum per
// boundary edge (touching pairs, neighbours) then visit only these, in the same order, so
// their sums keep their bits.
std::vector<std::pair<std::uint32_t, int>> region_boundary_edges(const std::vector<std::int32_t>& adj,
                                                                 const std::vector<std::int32_t>& region) {
  const std::size_t nf = region.size();
  constexpr std::size_t kChunk = 65536;
  std::vector<std::vector<std::pair<std::uint32_t, int>>> chunk((nf + kChunk - 1) / kChunk);
  tbb::parallel_for(std::size_t(0), chunk.size(), [&](std::size_t c) {
    for (std::size_t f = c * kChunk; f < std::min(nf, (c + 1) * kChunk); ++f)
      for (int k = 0; k < 3; ++k) {
        const std::int32_t g = adj[3 * f + k];
        if (g < 0 || static_cast<std::size_t>(g) < f) continue;
        if (region[f] != region[g]) chunk[c].emplace_back(static_cast<std::uint32_t>(f), k);
      }
  });
  std::vector<std::pair<std::uint32_t, int>> out;
  for (const auto& v : chunk) out.insert(out.end(), v.begin(), v.end());
  return out;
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
              p.split_patch_faces >= 8 && p.split_max_parts >= 1 && p.split_min_share >= 0 &&
              p.split_min_share < 1,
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

SegmentationMesh prepare_segmentation(const TriMesh& mesh) {
  const std::size_t nf = mesh.n_faces();
  SegmentationMesh out;
  out.areas = face_areas(mesh);
  // Face adjacency across manifold edges (non-manifold edges separate regions).
  // The faces around corner 0 hold both neighbours across its two edges (0-1 and 2-0), so two
  // ring scans per face give all three (a third of the 3.3M-face run's adjacency time); the
  // result is that of faces_of_edge per edge: the one other face of a manifold edge, else -1.
  std::vector<std::int32_t>& adj = out.adjacency;
  detail::assign_huge(adj, 3 * nf, -1);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 4096), [&](const auto& r) {
    for (std::size_t f = r.begin(); f != r.end(); ++f) {
      const std::uint32_t v0 = mesh.corner(f, 0), v1 = mesh.corner(f, 1), v2 = mesh.corner(f, 2);
      std::uint32_t n01 = 0, n20 = 0, n12 = 0;
      std::int32_t g01 = -1, g20 = -1, g12 = -1;
      for (const std::uint32_t g : mesh.faces_of(v0)) {
        const std::uint32_t* t = &mesh.triangles[3 * std::size_t(g)];
        if (t[0] == v1 || t[1] == v1 || t[2] == v1) n01++, g01 = g != f ? static_cast<std::int32_t>(g) : g01;
        if (t[0] == v2 || t[1] == v2 || t[2] == v2) n20++, g20 = g != f ? static_cast<std::int32_t>(g) : g20;
      }
      for (const std::uint32_t g : mesh.faces_of(v1)) {
        const std::uint32_t* t = &mesh.triangles[3 * std::size_t(g)];
        if (t[0] == v2 || t[1] == v2 || t[2] == v2) n12++, g12 = g != f ? static_cast<std::int32_t>(g) : g12;
      }
      if (n01 == 2) adj[3 * f] = g01;
      if (n12 == 2) adj[3 * f + 1] = g12;
      if (n20 == 2) adj[3 * f + 2] = g20;
    }
  });
  return out;
}

SegmentationResult segment_regions(const TriMesh& mesh, const std::vector<FeatureLine>& lines,
                                   const SegmentationParams& params, const SegmentationMesh* prepared) {
  check_params(params);
  const std::size_t nf = mesh.n_faces();
  const double ebar = mesh.mean_edge_length > 0 ? mesh.mean_edge_length : 1.0;
  const double w = params.band_width * ebar;
  SegmentationResult out;
  SegmentationMesh own;
  if (!prepared || prepared->adjacency.size() != 3 * nf || prepared->areas.areas.size() != nf) {
    own = prepare_segmentation(mesh);
    prepared = &own;
  }
  const FaceGeometry& geo = prepared->areas;
  const std::vector<std::int32_t>& adj = prepared->adjacency;
  ThreadStamps stamps;  // visited flags of the region grows in split_by_primitives, per thread

  // 1. Line samples (+ gap closing) in a grid of cell ≈ ē.
  std::vector<double> lengths;
  std::vector<Sample> samples = sample_lines(lines, params.sample_step * ebar, lengths);
  const double cell = std::max(ebar, 2 * w);
  if (params.gap_close > 0 && !samples.empty())
    out.n_gaps_closed = close_gaps(lines, lengths, samples, cell, params.sample_step * ebar,
                                   params.gap_close * ebar, w + params.sample_step * ebar, ebar);
  const SampleGrid grid(std::move(samples), cell);

  // 2. Band faces: within w of any sample.
  std::vector<std::uint8_t> band;
  detail::assign_huge(band, nf, std::uint8_t(0));
  if (!grid.empty()) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 4096), [&](const auto& r) {
      for (std::size_t f = r.begin(); f != r.end(); ++f) {
        const Vector3d a = vpos(mesh, mesh.corner(f, 0)), b = vpos(mesh, mesh.corner(f, 1)),
                       c = vpos(mesh, mesh.corner(f, 2));
        const Vector3d lo = a.cwiseMin(b).cwiseMin(c) - Vector3d::Constant(w);
        const Vector3d hi = a.cwiseMax(b).cwiseMax(c) + Vector3d::Constant(w);
        if (!grid.maybe_any(lo, hi)) continue;  // band[f] stays 0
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

  // 3. Face adjacency: prepare_segmentation().

  // 4. Connected components of the non-band faces; slivers dissolved.
  std::vector<std::int32_t> label;
  detail::assign_huge(label, nf, -1);
  std::vector<std::vector<std::uint32_t>> comps;
  const double min_area = params.min_region_area * ebar * ebar;
  {
    // The search is sequential and its random reads are its time: it reads one bit per face
    // (set for band faces and for faces reached), 0.4 MB at 3.2M faces, which stays in cache
    // where the labels (12.6 MB) did not, and appends to one array of every component's faces
    // in search order (growing a list per component reallocated the large ones several times);
    // the lists and the labels are made afterwards, in parallel.
    std::vector<std::uint32_t> order;
    detail::reserve_huge(order, nf);
    std::vector<std::size_t> start;  // component c: order[start[c] .. start[c + 1])
    std::vector<std::uint64_t> reached((nf + 63) / 64, 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, reached.size(), 1024), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        std::uint64_t word = 0;
        for (std::size_t f = 64 * i; f < std::min(nf, 64 * i + 64); ++f) word |= std::uint64_t(band[f] != 0) << (f % 64);
        reached[i] = word;
      }
    });
    auto is_reached = [&](std::size_t f) { return reached[f / 64] >> (f % 64) & 1; };
    auto reach = [&](std::size_t f) { reached[f / 64] |= std::uint64_t(1) << (f % 64); };
    std::vector<std::uint32_t> stack;
    for (std::size_t f0 = 0; f0 < nf; ++f0) {
      if (reached[f0 / 64] == ~std::uint64_t(0)) {  // a word of faces done: skip to the next
        f0 |= 63;
        continue;
      }
      if (is_reached(f0)) continue;
      start.push_back(order.size());
      stack.assign(1, static_cast<std::uint32_t>(f0));
      reach(f0);
      while (!stack.empty()) {
        const std::uint32_t f = stack.back();
        stack.pop_back();
        order.push_back(f);
        for (int k = 0; k < 3; ++k) {
          const std::int32_t g = adj[3 * f + k];
          if (g >= 0 && !is_reached(static_cast<std::size_t>(g))) reach(static_cast<std::size_t>(g)), stack.push_back(static_cast<std::uint32_t>(g));
        }
      }
    }
    start.push_back(order.size());
    comps.resize(start.size() - 1);
    std::vector<double> comp_area(comps.size(), 0.0);  // each summed in its face order, in parallel
    tbb::parallel_for(std::size_t(0), comps.size(), [&](std::size_t c) {
      for (std::size_t i = start[c]; i < start[c + 1]; ++i) comp_area[c] += geo.areas[order[i]];
    });
    std::vector<std::uint8_t> kept(comps.size(), 1);
    for (std::size_t c = 0; c < comps.size(); ++c) {
      if (comp_area[c] < min_area && !lines.empty()) {
        kept[c] = 0;
        ++out.n_slivers_merged;
      }
    }
    // Lists and labels of the components kept (band and sliver faces stay −1, their lists empty).
    tbb::parallel_for(std::size_t(0), comps.size(), [&](std::size_t c) {
      if (!kept[c]) return;
      comps[c].assign(order.begin() + static_cast<std::ptrdiff_t>(start[c]), order.begin() + static_cast<std::ptrdiff_t>(start[c + 1]));
      const auto id = static_cast<std::int32_t>(c);
      tbb::parallel_for(tbb::blocked_range<std::size_t>(start[c], start[c + 1], 16384), [&](const auto& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) label[order[i]] = id;
      });
    });
  }

  // 5. A primitive per surviving component (the core, away from the lines).
  const auto max_pts = static_cast<std::size_t>(std::max(params.fit.max_points, 50));
  // The cores' fits steer the floods and give the noise level; the regions are fitted again on
  // all their faces in step 7. They keep the model choice's subsample fit (no refit of the
  // chosen type on max_points points: a third of their cost; session 14, docs/method.md
  // "Speed"). The split's fits keep their refit: without it the noisy revolved part's split
  // came apart differently (seed 1 completeness 0.961 → 0.943) at no further gain.
  FitParams core_params = params.fit;
  core_params.max_points = std::clamp(params.fit.choice_points, 50, std::max(params.fit.max_points, 50));
  std::vector<Primitive> core(comps.size());
  tbb::parallel_for(std::size_t(0), comps.size(), [&](std::size_t c) {
    if (comps[c].empty()) return;
    core[c] = fit_primitive(region_points(mesh, geo, comps[c], max_pts), ebar, core_params).primitive;
  });
  // Cores no primitive fits are split before the band is handed out, so that band faces go to
  // the part whose surface they lie on (a freeform core would only attract them by hops).
  // The noise level: the area-weighted median RMS of the cores that fit a primitive.
  double noise = 0;
  {
    // A core's RMS from at most 20000 of its faces (a deterministic stride): a noise level
    // needs no more, and the full sum was 6 % of extract --segment on 1.4M faces.
    std::vector<std::pair<double, double>> per_comp(comps.size(), {0.0, 0.0});  // (rms, area)
    tbb::parallel_for(std::size_t(0), comps.size(), [&](std::size_t c) {
      if (comps[c].empty() || core[c].type == PrimitiveType::freeform) return;
      double area = 0, a = 0, rms = 0;
      for (auto f : comps[c]) area += geo.areas[f];
      const std::size_t stride = std::max<std::size_t>(1, comps[c].size() / 20000);
      for (std::size_t i = 0; i < comps[c].size(); i += stride) {
        const std::uint32_t f = comps[c][i];
        const double d = face_cost(mesh, f, core[c], ebar) * ebar;
        a += geo.areas[f];
        rms += geo.areas[f] * d * d;
      }
      per_comp[c] = {std::sqrt(rms / std::max(a, 1e-300)), area};
    });
    std::vector<std::pair<double, double>> rms_area;
    double total = 0;
    for (const auto& ra : per_comp)
      if (ra.second > 0) rms_area.push_back(ra), total += ra.second;
    std::sort(rms_area.begin(), rms_area.end());
    double acc = 0;
    for (const auto& [rms, a] : rms_area)
      if ((acc += a) >= 0.5 * total) {
        noise = rms;
        break;
      }
  }
  // Scratch of the splits (steps 5 and 7b): every split leaves its faces at -1 again.
  std::vector<std::int32_t> scratch;
  if (params.split_freeform) detail::assign_huge(scratch, nf, -1);
  if (params.split_freeform) {
    const std::size_t n0 = comps.size();
    // Components are split in parallel (each touches only its own faces; the parts are
    // appended in component order afterwards, so ids do not depend on the thread count).
    std::vector<std::vector<std::vector<std::uint32_t>>> split(n0);
    tbb::parallel_for(std::size_t(0), n0, [&](std::size_t c) {
      if (comps[c].empty() || core[c].type != PrimitiveType::freeform) return;
      split[c] = split_by_primitives(mesh, geo, adj, comps[c], label, ebar, noise, params, scratch, stamps);
    });
    std::vector<std::uint8_t> refit(n0, 0);
    for (std::size_t c = 0; c < n0; ++c) {
      if (split[c].size() < 2) continue;
      ++out.n_regions_split;
      refit[c] = 1;
      comps[c] = std::move(split[c][0]);
      for (std::size_t k = 1; k < split[c].size(); ++k) comps.push_back(std::move(split[c][k]));
    }
    refit.resize(comps.size(), 1);
    core.resize(comps.size());
    for (std::size_t c = 0; c < comps.size(); ++c)
      for (auto f : comps[c]) label[f] = static_cast<std::int32_t>(c);
    // Only what changed is fitted again (a freeform core that did not split stays freeform).
    tbb::parallel_for(std::size_t(0), comps.size(), [&](std::size_t c) {
      if (refit[c])
        core[c] = fit_primitive(region_points(mesh, geo, comps[c], max_pts), ebar, core_params).primitive;
    });
  }

  // 6. Band and sliver faces join an adjacent region, the best-fitting (face, region) pair
  // first: a face reached from both sides of a line goes to the surface it lies on. A face
  // joins only a region whose surface all its corners lie within join_max of: a narrow face
  // between two lines (a plate's side wall one triangle row high, a ring between two cones:
  // all of it band, no core of its own) fits none of its neighbours, and forcing it into one
  // spoilt that neighbour's fit (ABC 00000830, 00001318, 00005546: their large planes and cones
  // came out freeform). The farthest corner rather than the mean: every triangle of such a row
  // has a corner on either edge, so the whole row is refused alike. The bound, 1 ē or 4 × the
  // cores' median RMS (noise), is above the reach of a triangle straddling a sharp edge into
  // the side it mostly lies on (< ē/2 for triangles of edges < 1.5 ē, at a right angle) and
  // of the noise.
  const double join_max = std::max(1.0, 4.0 * noise / ebar);
  auto flood = [&](double limit) {
    using Item = std::tuple<double, std::uint32_t, std::int32_t>;
    using Queue = std::priority_queue<Item, std::vector<Item>, std::greater<Item>>;
    // The items of face f: its unlabelled neighbours with their cost to f's region. An item
    // depends only on (face, region), so an unlabelled face remembers the region of the last
    // item queued for it as label −2 − region (still < 0: unlabelled) and the same item is not
    // costed and queued again: it would pop right after its twin and be skipped (the same
    // labels; most band faces have two neighbours in the region that reaches them).
    auto items_of = [&](std::uint32_t f, auto&& emit) {
      const std::int32_t reg = label[f];
      for (int k = 0; k < 3; ++k) {
        const std::int32_t g = adj[3 * f + k];
        if (g < 0 || label[g] >= 0 || label[g] == -2 - reg) continue;
        if (limit < kInf) {
          const auto [reach, cost] = face_reach_cost(mesh, static_cast<std::uint32_t>(g), core[reg], ebar);
          if (reach <= limit) emit(Item{cost, static_cast<std::uint32_t>(g), reg}), label[g] = -2 - reg;
          continue;
        }
        emit(Item{face_cost(mesh, static_cast<std::uint32_t>(g), core[reg], ebar), static_cast<std::uint32_t>(g), reg});
        label[g] = -2 - reg;
      }
    };
    // The first items, in parallel: the items are totally ordered (cost, face, region), so the
    // queue pops the same sequence whatever order they went in. Made from the unlabelled side
    // (each unlabelled face with its labelled neighbours: the same items, adjacency being
    // symmetric), so the scan reads the neighbours of the few band faces only.
    std::vector<Item> first;
    {
      tbb::enumerable_thread_specific<std::vector<Item>> local;
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, nf, 4096), [&](const auto& r) {
        std::vector<Item>& v = local.local();
        for (std::size_t g = r.begin(); g != r.end(); ++g) {
          if (label[g] >= 0) continue;
          for (int k = 0; k < 3; ++k) {
            const std::int32_t f = adj[3 * g + k];
            if (f < 0 || label[f] < 0) continue;
            const std::int32_t reg = label[f];
            // the same item from an earlier neighbour in the same region: once is enough
            if ((k >= 1 && adj[3 * g] >= 0 && label[adj[3 * g]] == reg) ||
                (k == 2 && adj[3 * g + 1] >= 0 && label[adj[3 * g + 1]] == reg))
              continue;
            if (limit < kInf) {
              const auto [reach, cost] = face_reach_cost(mesh, static_cast<std::uint32_t>(g), core[reg], ebar);
              if (reach <= limit) v.push_back(Item{cost, static_cast<std::uint32_t>(g), reg});
              continue;
            }
            v.push_back(Item{face_cost(mesh, static_cast<std::uint32_t>(g), core[reg], ebar), static_cast<std::uint32_t>(g), reg});
          }
        }
      });
      for (const auto& v : local) first.insert(first.end(), v.begin(), v.end());
    }
    for (const auto& [c, g, reg] : first) label[g] = -2 - reg;  // queued (items_of, above)
    Queue pq(std::greater<Item>(), std::move(first));
    auto push_neighbours = [&](std::uint32_t f) { items_of(f, [&](const Item& it) { pq.push(it); }); };
    while (!pq.empty()) {
      const auto [cost, f, reg] = pq.top();
      pq.pop();
      if (label[f] >= 0) continue;
      label[f] = reg;
      push_neighbours(f);
    }
  };
  // The faces the floods hand out (band and slivers), for step 6a.
  std::vector<std::uint32_t> flooded;
  {
    constexpr std::size_t kChunk = 65536;
    std::vector<std::vector<std::uint32_t>> chunk((nf + kChunk - 1) / kChunk);
    tbb::parallel_for(std::size_t(0), chunk.size(), [&](std::size_t c) {
      for (std::size_t f = c * kChunk; f < std::min(nf, (c + 1) * kChunk); ++f)
        if (label[f] < 0) chunk[c].push_back(static_cast<std::uint32_t>(f));
    });
    for (const auto& v : chunk) flooded.insert(flooded.end(), v.begin(), v.end());
  }
  flood(join_max);
  // The faces no neighbour took are faces of their own: connected groups of them (not across
  // a normal turn of more than split_normal_deg, so that the walls of a slot, which meet at
  // sharp edges, come apart) become regions. Groups under 1 ē² (a face or two: a spike, a
  // corner triangle) join their best-fitting neighbour after all.
  {
    const double cos_turn = std::cos(params.split_normal_deg * std::numbers::pi / 180.0);
    std::vector<std::uint32_t> stack, group;
    std::vector<std::uint8_t> seen;
    detail::assign_huge(seen, nf, std::uint8_t(0));
    for (std::size_t f0 = 0; f0 < nf; ++f0) {
      if (label[f0] >= 0 || seen[f0]) continue;
      seen[f0] = 1;
      const double area = grow_smooth_group(
          mesh, adj, geo.areas, static_cast<std::uint32_t>(f0), cos_turn,
          [&](std::int32_t g) { return label[g] < 0 && !seen[g]; }, [&](std::int32_t g) { seen[g] = 1; }, stack, group);
      if (area < ebar * ebar) continue;
      const auto id = static_cast<std::int32_t>(comps.size());
      for (auto f : group) label[f] = id;
      comps.push_back(group);
      core.push_back(fit_primitive(region_points(mesh, geo, group, max_pts), ebar, params.fit).primitive);
    }
  }
  flood(kInf);
  // 6a. A surface narrower than the band has no core (the revolved part's flange wall, 2.2 ē
  // high between its C0 edge and a C1 line, at resolution 12: every face is within band_width
  // of a line), so its faces went to a neighbour within join_max — the flange's round, whose
  // fit then came out freeform. Flooded faces whose corners lie on average farther than
  // peel_min from their region's core primitive are not on it. The mean, because a face
  // straddling a sharp edge into the side it mostly lies on has two corners on that side: it
  // stays below the bound for a far corner up to 3 × peel_min (0.45 ē; farther ones, up to
  // join_max, are peeled, but a chain of them along an edge lies on both surfaces and fits no
  // primitive cleanly), while a face of a surface without a core has all three off (the median of the
  // corners, tried first, found only every other face of the flange wall's row: not a
  // connected group). Connected groups
  // of them (not across a normal turn of more than split_normal_deg) of at least
  // min_region_area that fit a primitive as cleanly as a split's seed patch become regions,
  // and the flooded faces of the regions they came from are handed out again, the new regions
  // taking part as cores.
  if (!lines.empty() && !flooded.empty()) {
    const auto n_fit = static_cast<std::int32_t>(core.size());
    const double peel_min = std::max(0.15 * ebar, 6.0 * noise);
    std::vector<std::uint8_t> peel(flooded.size(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, flooded.size(), 1024), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const std::uint32_t f = flooded[i];
        const std::int32_t l = label[f];
        if (l < 0 || l >= n_fit || core[l].type == PrimitiveType::freeform) continue;
        std::array<double, 3> d;
        for (int k = 0; k < 3; ++k) d[k] = detail::primitive_distance_inline(core[l], vpos(mesh, mesh.corner(f, k)));
        peel[i] = (d[0] + d[1] + d[2]) / 3.0 > peel_min;
      }
    });
    std::vector<std::uint32_t> peeled;
    for (std::size_t i = 0; i < flooded.size(); ++i)
      if (peel[i]) peeled.push_back(flooded[i]);
    if (!peeled.empty()) {
      // Groups by a search over the peeled faces (a sorted list: membership by binary search).
      const double cos_turn = std::cos(params.split_normal_deg * std::numbers::pi / 180.0);
      auto is_peeled = [&](std::int32_t g) { return g >= 0 && std::binary_search(peeled.begin(), peeled.end(), static_cast<std::uint32_t>(g)); };
      std::vector<std::uint8_t> taken(peeled.size(), 0);
      std::vector<std::vector<std::uint32_t>> groups;
      std::vector<std::uint32_t> stack;
      for (std::size_t i0 = 0; i0 < peeled.size(); ++i0) {
        if (taken[i0]) continue;
        taken[i0] = 1;
        std::vector<std::uint32_t> group;
        auto index = [&](std::int32_t g) {
          return static_cast<std::size_t>(std::lower_bound(peeled.begin(), peeled.end(), static_cast<std::uint32_t>(g)) - peeled.begin());
        };
        const double area = grow_smooth_group(
            mesh, adj, geo.areas, peeled[i0], cos_turn, [&](std::int32_t g) { return is_peeled(g) && !taken[index(g)]; },
            [&](std::int32_t g) { taken[index(g)] = 1; }, stack, group);
        if (area >= min_area) groups.push_back(std::move(group));
      }
      const double clean_rms = std::max(0.5 * params.split_tolerance * ebar, 1.5 * noise);
      std::vector<PrimitiveFit> gfit(groups.size());
      tbb::parallel_for(std::size_t(0), groups.size(), [&](std::size_t g) {
        // On at most choice_points points, all of them in the model choice: a group is often one
        // row of triangles around a circle, and a stride of 3 over its corner triples (the
        // choice's subsample of 600–900 points) would keep corner 0 of every face only — one
        // of the row's two circles, which every curved type fits alike.
        gfit[g] = fit_primitive(region_points(mesh, geo, groups[g], static_cast<std::size_t>(std::max(params.fit.choice_points, 50))), ebar, params.fit);
      });
      std::vector<std::uint8_t> affected(static_cast<std::size_t>(n_fit), 0);
      bool any = false;
      for (std::size_t g = 0; g < groups.size(); ++g) {
        if (gfit[g].primitive.type == PrimitiveType::freeform || !(gfit[g].rms <= clean_rms)) continue;
        const auto id = static_cast<std::int32_t>(comps.size());
        for (auto f : groups[g]) affected[static_cast<std::size_t>(label[f])] = 1, label[f] = id;
        comps.push_back(std::move(groups[g]));
        core.push_back(gfit[g].primitive);
        any = true;
      }
      if (any) {
        for (auto f : flooded) {
          const std::int32_t l = label[f];
          if (l >= 0 && l < n_fit && affected[static_cast<std::size_t>(l)]) label[f] = -1;
        }
        flood(join_max);
        flood(kInf);
      }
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

  // 6b. Where two surfaces meet tangentially (a fillet and its wall, a blend cylinder and its
  // corner sphere) the faces on the boundary between their regions go to the side their
  // centroid lies on, which is where the truth puts a face and where most of its area lies.
  // Neither the flood's cost (mean distance of corners and centroid) nor the distance of the
  // centroid tells that side: the gap between two tangent surfaces grows with the square of
  // the distance s from their junction, so the far corner of a straddling triangle outweighs
  // the two near ones (measured with the exact truth surfaces on the irregular rounded box at
  // resolution 12: 2.9 % of its area on the wrong side), and a triangle inscribed in a curved
  // surface has its centroid off it by the sagitta, which favours the flat side (8.8 %). The
  // signed square root of the gap, g_i = d_B(x_i) − d_A(x_i) → sign(g_i)·√|g_i|, is linear in s
  // across the junction, so its mean over the corners has the sign of the centroid's side
  // (0.48 %). A face of region A next to region B moves to B when that mean says B and its
  // corners lie on B's surface within join_max (step 6's bound); faces next to several regions
  // take the winner of a tournament in id order; moves are decided on the labels of the pass
  // and applied together (independent of the thread count), for a few passes.
  {
    const auto n_core = static_cast<std::int32_t>(core.size());
    auto fits = [&](std::int32_t r) { return r >= 0 && r < n_core && core[r].type != PrimitiveType::freeform; };
    // With noise the gaps are noise too: a face moves only where the gap at one of its corners
    // exceeds twice the noise level (the cores' median RMS; 0 on clean meshes). Measured on the
    // noisy rounded box (seeds 2, 3): purity 0.924 / 0.933 without it, 0.926 / 0.935 with it
    // (the flood alone: 0.926 / 0.936).
    const double side_gap_min = 2.0 * noise;
    // Only where the two surfaces meet tangentially (their normals at the face within
    // split_normal_deg): across a sharp edge the gap grows linearly, the square root misjudges
    // it, and the band's flood already puts the boundary on the edge (ABC 00000049, 00001318:
    // completeness 0.983 → 0.956, type accuracy 0.968 → 0.933 with the rule at every boundary).
    const double cos_tangent = std::cos(params.split_normal_deg * std::numbers::pi / 180.0);
    auto tangent = [&](std::uint32_t f, const Primitive& a, const Primitive& b) {
      const Vector3d c = mesh.face_centroid(f);
      return std::abs(primitive_normal(a, c).dot(primitive_normal(b, c))) >= cos_tangent;
    };
    auto corner_dists = [&](std::uint32_t f, const Primitive& p) {
      std::array<double, 3> d;
      for (int k = 0; k < 3; ++k) d[k] = detail::primitive_distance_inline(p, vpos(mesh, mesh.corner(f, k)));
      return d;
    };
    // The region face f should be in: its own or a neighbour's (−1: stays).
    auto decide = [&](std::uint32_t f) -> std::int32_t {
      const std::int32_t own = label[f];
      if (!fits(own)) return -1;
      std::array<std::int32_t, 3> others{-1, -1, -1};
      int n = 0;
      for (int k = 0; k < 3; ++k) {
        const std::int32_t g = adj[3 * f + k];
        if (g < 0 || label[g] == own || !fits(label[g])) continue;
        others[n++] = label[g];
      }
      if (n == 0) return -1;
      std::sort(others.begin(), others.begin() + n);
      std::int32_t best = own;
      std::array<double, 3> d_best = corner_dists(f, core[own]);
      for (int i = 0; i < n; ++i) {
        if (i > 0 && others[i] == others[i - 1]) continue;
        const std::array<double, 3> d = corner_dists(f, core[others[i]]);
        double side = 0, reach = 0, gap = 0;
        for (int k = 0; k < 3; ++k) {
          const double g = d[k] - d_best[k];
          side += std::copysign(std::sqrt(std::abs(g)), g);
          reach = std::max(reach, d[k]);
          gap = std::max(gap, std::abs(g));
        }
        if (side < 0 && reach <= join_max * ebar && gap > side_gap_min && tangent(f, core[best], core[others[i]]))
          best = others[i], d_best = d;
      }
      return best == own ? -1 : best;
    };
    std::vector<std::uint32_t> check;  // faces to test in this pass
    {
      constexpr std::size_t kChunk = 65536;
      std::vector<std::vector<std::uint32_t>> chunk((nf + kChunk - 1) / kChunk);
      tbb::parallel_for(std::size_t(0), chunk.size(), [&](std::size_t c) {
        for (std::size_t f = c * kChunk; f < std::min(nf, (c + 1) * kChunk); ++f)
          for (int k = 0; k < 3; ++k) {
            const std::int32_t g = adj[3 * f + k];
            if (g >= 0 && label[g] != label[f]) {
              chunk[c].push_back(static_cast<std::uint32_t>(f));
              break;
            }
          }
      });
      for (const auto& v : chunk) check.insert(check.end(), v.begin(), v.end());
    }
    for (int pass = 0; pass < 4 && !check.empty(); ++pass) {
      std::vector<std::int32_t> to(check.size());
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, check.size(), 1024), [&](const auto& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) to[i] = decide(check[i]);
      });
      std::vector<std::uint32_t> next;
      for (std::size_t i = 0; i < check.size(); ++i) {
        if (to[i] < 0) continue;
        const std::uint32_t f = check[i];
        label[f] = to[i];
        next.push_back(f);
        for (int k = 0; k < 3; ++k)
          if (adj[3 * f + k] >= 0) next.push_back(static_cast<std::uint32_t>(adj[3 * f + k]));
      }
      std::sort(next.begin(), next.end());
      next.erase(std::unique(next.begin(), next.end()), next.end());
      check.swap(next);
    }
  }
  // 7. Compact ids in order of first face; final fits on whole regions.
  // Labels are 0 .. next-1 here (every face has one): a flat table, not a hash map per face.
  // The ids are written over the labels, which become face_region (no second per-face array:
  // its zero fill and first touch, one thread, were half of this step).
  std::vector<std::vector<std::uint32_t>> members;
  {
    // In parallel over fixed chunks of faces, merged in chunk order: the same ids and member
    // lists as one scan (three sequential scans over 3.2M faces were ~40 ms).
    constexpr std::size_t kChunk = 65536;
    const std::size_t n_chunks = (nf + kChunk - 1) / kChunk;
    auto chunk_end = [&](std::size_t c) { return std::min(nf, (c + 1) * kChunk); };
    const std::int32_t n_labels = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, nf, kChunk), std::int32_t(0),
        [&](const auto& r, std::int32_t m) {
          for (std::size_t f = r.begin(); f != r.end(); ++f) m = std::max(m, label[f] + 1);
          return m;
        },
        [](std::int32_t a, std::int32_t b) { return std::max(a, b); });
    // The labels of each chunk in order of their first face there.
    std::vector<std::vector<std::int32_t>> firsts(n_chunks);
    {
      tbb::enumerable_thread_specific<std::vector<std::size_t>> stamp_of(
          [&] { return std::vector<std::size_t>(static_cast<std::size_t>(n_labels), 0); });
      tbb::parallel_for(std::size_t(0), n_chunks, [&](std::size_t c) {
        std::vector<std::size_t>& stamp = stamp_of.local();
        std::int32_t last = -1;
        for (std::size_t f = c * kChunk; f < chunk_end(c); ++f) {
          const std::int32_t l = label[f];
          if (l == last) continue;
          last = l;
          if (stamp[static_cast<std::size_t>(l)] != c + 1) stamp[static_cast<std::size_t>(l)] = c + 1, firsts[c].push_back(l);
        }
      });
    }
    std::vector<std::int32_t> remap(static_cast<std::size_t>(n_labels), -1);
    std::int32_t n_ids = 0;
    for (const auto& v : firsts)
      for (const std::int32_t l : v)
        if (remap[static_cast<std::size_t>(l)] < 0) remap[static_cast<std::size_t>(l)] = n_ids++;
    const auto n_regions = static_cast<std::size_t>(n_ids);
    members.resize(n_regions);
    if (n_regions * n_chunks <= (std::size_t(1) << 22)) {
      // Counts per chunk and region give each chunk its place in every member list.
      std::vector<std::uint32_t> counts(n_chunks * n_regions, 0);
      tbb::parallel_for(std::size_t(0), n_chunks, [&](std::size_t c) {
        for (std::size_t f = c * kChunk; f < chunk_end(c); ++f) {
          const std::int32_t id = remap[static_cast<std::size_t>(label[f])];
          label[f] = id;
          ++counts[c * n_regions + static_cast<std::size_t>(id)];
        }
      });
      std::vector<std::size_t> at(n_chunks * n_regions);
      tbb::parallel_for(std::size_t(0), n_regions, [&](std::size_t r) {  // the lists zero-filled in parallel
        std::size_t acc = 0;
        for (std::size_t c = 0; c < n_chunks; ++c) at[c * n_regions + r] = acc, acc += counts[c * n_regions + r];
        members[r].resize(acc);
      });
      tbb::parallel_for(std::size_t(0), n_chunks, [&](std::size_t c) {
        std::size_t* pos = &at[c * n_regions];
        for (std::size_t f = c * kChunk; f < chunk_end(c); ++f) {
          const auto id = static_cast<std::size_t>(label[f]);
          members[id][pos[id]++] = static_cast<std::uint32_t>(f);
        }
      });
    } else {  // very many regions: one scan
      std::vector<std::size_t> count(n_regions, 0);
      for (std::size_t f = 0; f < nf; ++f) {
        const std::int32_t id = remap[static_cast<std::size_t>(label[f])];
        label[f] = id;
        ++count[static_cast<std::size_t>(id)];
      }
      for (std::size_t r = 0; r < n_regions; ++r) members[r].reserve(count[r]);
      for (std::size_t f = 0; f < nf; ++f) members[static_cast<std::size_t>(label[f])].push_back(static_cast<std::uint32_t>(f));
    }
  }
  out.face_region = std::move(label);
  out.regions.resize(members.size());
  tbb::parallel_for(std::size_t(0), members.size(), [&](std::size_t r) {
    Region& reg = out.regions[r];
    reg.id = static_cast<int>(r);
    reg.n_faces = members[r].size();
    for (auto f : members[r]) reg.area += geo.areas[f];
    reg.fit = fit_primitive(region_points(mesh, geo, members[r], max_pts), ebar, params.fit);
  });

  // 7b. Regions no primitive fits are split by primitive growing; the parts get ids after all
  // existing regions (deterministic: regions in id order, parts in extraction order). Regions
  // are split in parallel; only changed regions are fitted again.
  auto refill = [&](const std::vector<std::uint8_t>& changed) {
    for (std::size_t r = 0; r < members.size(); ++r)
      for (auto f : members[r]) out.face_region[f] = static_cast<std::int32_t>(r);
    std::vector<Region> old = std::move(out.regions);
    out.regions.assign(members.size(), Region{});
    tbb::parallel_for(std::size_t(0), members.size(), [&](std::size_t r) {
      Region& reg = out.regions[r];
      reg.id = static_cast<int>(r);
      reg.n_faces = members[r].size();
      for (auto f : members[r]) reg.area += geo.areas[f];
      reg.fit = changed[r] < 2
                    ? fit_primitive(region_points(mesh, geo, members[r], max_pts), ebar, params.fit)
                    : old[r].fit;
    });
  };
  if (params.split_freeform) {
    const std::size_t n0 = out.regions.size();
    std::vector<std::vector<std::vector<std::uint32_t>>> split(n0);
    tbb::parallel_for(std::size_t(0), n0, [&](std::size_t r) {
      if (out.regions[r].fit.primitive.type != PrimitiveType::freeform) return;
      split[r] = split_by_primitives(mesh, geo, adj, members[r], out.face_region, ebar, noise, params, scratch, stamps);
    });
    // changed: 0 = new part, 1 = split, 2 = unchanged (keeps its fit; see refill).
    std::vector<std::uint8_t> changed(n0, 2);
    for (std::size_t r = 0; r < n0; ++r) {
      if (split[r].size() < 2) continue;
      ++out.n_regions_split;
      changed[r] = 1;
      members[r] = std::move(split[r][0]);
      for (std::size_t k = 1; k < split[r].size(); ++k) members.push_back(std::move(split[r][k]));
    }
    changed.resize(members.size(), 0);
    if (members.size() > n0) refill(changed);
  }

  // 7b'. A region still freeform may be one surface with a few foreign faces the split could
  // not take apart (narrow walls a line gap let in: ABC 00002551's planes, 5–10 % of their
  // area in side-wall faces, RMS 0.12–0.14 ē). Its type is then that of its best-fitting
  // primitive refitted without the faces farther than max(3 × freeform_rms, 4 × noise) from
  // it, provided those are at most a tenth of its area and the rest fits; the faces stay in the
  // region (purity sees them), the reported RMS is that of the rest.
  {
    const double far = std::max(3.0 * params.fit.freeform_rms, 4.0 * noise / ebar);
    tbb::parallel_for(std::size_t(0), out.regions.size(), [&](std::size_t r) {
      Region& reg = out.regions[r];
      if (reg.fit.primitive.type != PrimitiveType::freeform) return;
      int t_best = -1;
      for (int t = 0; t < 5; ++t)
        if (std::isfinite(reg.fit.rms_per_type[t]) && (t_best < 0 || reg.fit.rms_per_type[t] < reg.fit.rms_per_type[t_best]))
          t_best = t;
      if (t_best < 0) return;
      const Primitive& p = reg.fit.per_type[t_best];
      std::vector<std::uint32_t> inliers;
      double dropped = 0;
      for (auto f : members[r]) {
        if (face_cost(mesh, f, p, ebar) <= far) inliers.push_back(f);
        else dropped += geo.areas[f];
      }
      if (inliers.empty() || dropped > 0.1 * reg.area) return;
      const PrimitiveFit inner = fit_primitive(region_points(mesh, geo, inliers, max_pts), ebar, params.fit);
      if (inner.primitive.type != PrimitiveType::freeform) reg.fit = inner;
    });
  }

  // 7c. Neighbouring regions that are one surface (a spurious line across a face, a split that
  // cut a cylinder in two) merge when the union fits their common type as well as each does.
  if (params.merge_same_surface) {
    std::map<std::pair<int, int>, double> touching;
    for (const auto& [f, k] : region_boundary_edges(adj, out.face_region)) {
      const int a = out.face_region[f], b = out.face_region[adj[3 * f + k]];
      touching[{std::min(a, b), std::max(a, b)}] += 1.0;
    }
    std::vector<int> parent(members.size());
    for (std::size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<int>(i);
    auto find = [&](int x) {
      while (parent[x] != x) x = parent[x] = parent[parent[x]];
      return x;
    };
    // Whether the union of roots a and b fits their common type as well as each does (fu: its
    // fit). Reads members and fits only, so tests of several pairs can run at once.
    auto union_fits = [&](int a, int b, PrimitiveFit& fu) {
      const PrimitiveFit& fa = out.regions[a].fit;
      const PrimitiveFit& fb = out.regions[b].fit;
      const PrimitiveType t = fa.primitive.type;
      std::vector<std::uint32_t> both = members[a];
      both.insert(both.end(), members[b].begin(), members[b].end());
      const double allowed = params.fit.complexity_factor * std::max(fa.rms, fb.rms) +
                             params.fit.complexity_slack * ebar;
      // Most pairs fail: fitting type t alone rejects them exactly as the full model choice
      // would (the union's RMS as t is what the choice reports when it picks t), at one fit
      // instead of up to five; only candidates that pass get the full choice.
      const PointSet union_points = region_points(mesh, geo, both, max_pts);
      // A pre-test on the choice subsample first (session 11): a pair whose union fits type t
      // on choice_points points no better than twice the allowed RMS is out, at a fifth of the
      // full fit's cost; the factor 2 is margin for the subsample's RMS differing from the full
      // set's (docs/method.md, "Speed"). The full fit of t then starts from the subsample's
      // parameters, as fit_primitive's refit does (session 14; it started again from the
      // closed form).
      double rms_sub = kInf, rms_t = kInf;
      fit_primitive_type_staged(union_points, t, ebar, 2.0 * allowed, rms_sub, rms_t, params.fit);
      if (!(rms_t <= allowed)) return false;
      fu = fit_primitive(union_points, ebar, params.fit);
      return fu.primitive.type == t && fu.rms <= allowed;
    };
    // The pairs go in order, each on the regions as the merges before it left them. A pair's
    // test depends only on its two regions, so the tests are run ahead in parallel waves (this
    // pair and the next ones still to test, against the current regions) and a result is used
    // when neither region has changed since (a merge bumps the survivor's version; the other
    // is no longer a root): the merges of the one-pair-at-a-time loop for any thread count.
    // The loop was a serial ~0.3 s of fits on the subdivided fandisk (591 pairs, 57 merges).
    struct Trial {
      int a = -1, b = -1;
      std::uint32_t va = 0, vb = 0;
      bool done = false, pass = false;
      PrimitiveFit fu;
    };
    std::vector<std::pair<int, int>> keys;
    keys.reserve(touching.size());
    for (const auto& kv : touching) keys.push_back(kv.first);
    std::vector<Trial> trial(keys.size());
    std::vector<std::uint32_t> version(members.size(), 0);
    // The current roots of pair i, false when it needs no test (one region, or not one type).
    auto roots = [&](std::size_t i, int& a, int& b) {
      a = find(keys[i].first), b = find(keys[i].second);
      if (a == b) return false;
      const PrimitiveType t = out.regions[a].fit.primitive.type;
      return t != PrimitiveType::freeform && out.regions[b].fit.primitive.type == t;
    };
    auto current = [&](const Trial& tr, int a, int b) {
      return tr.done && tr.a == a && tr.b == b && tr.va == version[a] && tr.vb == version[b];
    };
    // A wave is this pair and the next untested ones on regions none of the wave's others
    // holds (two per thread): pairs in map order share their first region in runs, and a test
    // run ahead on a region that then merges is wasted (with the next 16 untested pairs, the
    // merge's CPU doubled).
    const auto threads = std::min<std::size_t>(
        static_cast<std::size_t>(tbb::this_task_arena::max_concurrency()),
        tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
    const std::size_t wave = threads > 1 ? 2 * threads : 1;
    bool merged = false;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      int a = -1, b = -1;
      if (!roots(i, a, b)) continue;
      if (!current(trial[i], a, b)) {
        std::vector<std::size_t> batch;
        std::vector<int> held;  // the batch's regions
        for (std::size_t k = i; k < keys.size() && batch.size() < wave; ++k) {
          int ak = -1, bk = -1;
          if (!roots(k, ak, bk) || current(trial[k], ak, bk)) continue;
          if (std::find(held.begin(), held.end(), ak) != held.end() ||
              std::find(held.begin(), held.end(), bk) != held.end())
            continue;
          trial[k] = Trial{ak, bk, version[ak], version[bk], false, false, {}};
          batch.push_back(k);
          held.push_back(ak), held.push_back(bk);
        }
        tbb::parallel_for(std::size_t(0), batch.size(), [&](std::size_t q) {
          Trial& tr = trial[batch[q]];
          tr.pass = union_fits(tr.a, tr.b, tr.fu);
          tr.done = true;
        });
      }
      if (!trial[i].pass) continue;
      const int lo = std::min(a, b), hi = std::max(a, b);
      std::vector<std::uint32_t> both = members[a];
      both.insert(both.end(), members[b].begin(), members[b].end());
      parent[hi] = lo;
      members[lo] = std::move(both);
      members[hi].clear();
      out.regions[lo].fit = std::move(trial[i].fu);
      ++version[lo];
      merged = true;
      ++out.n_regions_merged;
    }
    if (merged) {
      // Survivors in order of their first face, each with its fit (a merged region's is the
      // union's fit made above, on the same face list).
      std::vector<std::pair<std::uint32_t, std::size_t>> kept;  // (first face, old index)
      for (std::size_t r = 0; r < members.size(); ++r)
        if (!members[r].empty())
          kept.emplace_back(*std::min_element(members[r].begin(), members[r].end()), r);
      std::sort(kept.begin(), kept.end());
      std::vector<std::vector<std::uint32_t>> sorted_members;
      std::vector<Region> regions(kept.size());
      for (std::size_t r = 0; r < kept.size(); ++r) {
        sorted_members.push_back(std::move(members[kept[r].second]));
        regions[r].fit = std::move(out.regions[kept[r].second].fit);
      }
      members = std::move(sorted_members);
      out.regions = std::move(regions);
      refill(std::vector<std::uint8_t>(members.size(), 2));
    }
  }

  // 8. Neighbours: shared boundary length per pair, split by the kind of the nearest line.
  struct PairInfo {
    std::array<double, 3> length{};                    // by Across
    Vector3d normal_lo = Vector3d::Zero(), normal_hi = Vector3d::Zero();  // faces' normals
  };
  std::map<std::pair<int, int>, PairInfo> pairs;
  const double reach = w + ebar;
  {
    // Each edge's line kind, length and normals in parallel (the sample search per edge was
    // most of this step), summed in the edges' order below, so the sums keep their bits.
    const auto edges = region_boundary_edges(adj, out.face_region);
    std::vector<Across> across_of(edges.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, edges.size(), 256), [&](const auto& r) {
      for (std::size_t i = r.begin(); i != r.end(); ++i) {
        const auto [f, k] = edges[i];
        const Vector3d p = vpos(mesh, mesh.corner(f, k)), q = vpos(mesh, mesh.corner(f, (k + 1) % 3));
        const Vector3d m = 0.5 * (p + q);
        double best = reach * reach;
        Across across = Across::none;
        grid.visit(m - Vector3d::Constant(reach), m + Vector3d::Constant(reach), [&](const Sample& s) {
          const double d = (s.p - m).squaredNorm();
          if (d < best) best = d, across = lines[s.line].c0 ? Across::c0 : Across::c1;
          return true;
        });
        across_of[i] = across;
      }
    });
    for (std::size_t i = 0; i < edges.size(); ++i) {
      const auto [f, k] = edges[i];
      const std::int32_t g = adj[3 * f + k];
      const int a = out.face_region[f], b = out.face_region[g];
      const Vector3d p = vpos(mesh, mesh.corner(f, k)), q = vpos(mesh, mesh.corner(f, (k + 1) % 3));
      PairInfo& info = pairs[{std::min(a, b), std::max(a, b)}];
      const double len = (q - p).norm();
      info.length[static_cast<int>(across_of[i])] += len;
      const Vector3d nf_ = face_normal(mesh, f), ng = face_normal(mesh, g);
      (a < b ? info.normal_lo : info.normal_hi) += len * nf_;
      (a < b ? info.normal_hi : info.normal_lo) += len * ng;
    }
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

json regions_doc(const SegmentationResult& r, const TriMesh& mesh, const SegmentationParams& p,
                 const std::string& input) {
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
                       {"split_min_share", p.split_min_share},
                       {"fit",
                        {{"freeform_rms", p.fit.freeform_rms},
                         {"complexity_factor", p.fit.complexity_factor},
                         {"complexity_slack", p.fit.complexity_slack},
                         {"max_points", p.fit.max_points},
                         {"choice_points", p.fit.choice_points},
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
  return doc;
}

// face_region (one int per face, 3.2M at 3.3M faces) is written by hand in the layout dump(1)
// gives an array: as a json array it took most of the file's time (a 16-byte json value per
// face, then the dump). The document is dumped with a placeholder string there, and the text
// is cut at it into what comes before and after the array; the array's lines are formatted in
// parallel chunks (one chunk's text per task, joined in order: the same bytes as one loop).
struct RegionsText {
  std::string head, tail;
  std::vector<std::string> array;  // the array's text, in pieces
};

RegionsText regions_text(const SegmentationResult& r, const TriMesh& mesh, const SegmentationParams& p,
                         const std::string& input) {
  json doc = regions_doc(r, mesh, p, input);
  RegionsText out;
  if (r.face_region.empty()) {
    doc["face_region"] = json::array();
    out.head = doc.dump(1) + "\n";
    return out;
  }
  doc["face_region"] = "@face_region@";
  std::string text = doc.dump(1);
  // Unique: a string value cannot hold a newline, so the key at the top level is the only match.
  const std::string mark = "\n \"face_region\": \"@face_region@\"";
  const std::string placeholder = "\"@face_region@\"";
  const std::size_t at = text.find(mark);
  if (at == std::string::npos) {  // cannot happen; the plain way rather than a wrong file
    doc["face_region"] = r.face_region;
    out.head = doc.dump(1) + "\n";
    return out;
  }
  const std::size_t value_at = at + mark.size() - placeholder.size();
  out.head = text.substr(0, value_at) + "[\n";
  out.tail = " ]" + text.substr(value_at + placeholder.size()) + "\n";
  const std::size_t n = r.face_region.size();
  constexpr std::size_t kChunk = 1 << 18;
  out.array.resize((n + kChunk - 1) / kChunk);
  tbb::parallel_for(std::size_t(0), out.array.size(), [&](std::size_t c) {
    std::string& piece = out.array[c];
    const std::size_t end = std::min(n, (c + 1) * kChunk);
    piece.reserve((end - c * kChunk) * 8);
    char buf[16];
    for (std::size_t i = c * kChunk; i < end; ++i) {
      const auto stop = std::to_chars(buf, buf + sizeof buf, r.face_region[i]).ptr;
      piece += "  ";
      piece.append(buf, stop);
      piece += i + 1 < n ? ",\n" : "\n";
    }
  });
  return out;
}

}  // namespace

std::string regions_json_string(const SegmentationResult& r, const TriMesh& mesh,
                                const SegmentationParams& p, const std::string& input) {
  const RegionsText t = regions_text(r, mesh, p, input);
  std::size_t size = t.head.size() + t.tail.size();
  for (const auto& piece : t.array) size += piece.size();
  std::string text;
  text.reserve(size);
  text += t.head;
  for (const auto& piece : t.array) text += piece;
  text += t.tail;
  return text;
}

void write_regions_json(const std::filesystem::path& path, const SegmentationResult& result,
                        const TriMesh& mesh, const SegmentationParams& params,
                        const std::string& input) {
  const RegionsText t = regions_text(result, mesh, params, input);
  AtomicFile file(path, true);
  std::ostream& out = file.stream();
  out.write(t.head.data(), static_cast<std::streamsize>(t.head.size()));
  for (const auto& piece : t.array) out.write(piece.data(), static_cast<std::streamsize>(piece.size()));
  out.write(t.tail.data(), static_cast<std::streamsize>(t.tail.size()));
  file.commit();
}

RegionsFile read_regions_json(const std::filesystem::path& path) {
  const std::string name = path.string();
  json doc;
  try {
    doc = json::parse(detail::read_text(path));
  } catch (const json::exception& e) {  // parse_error, and out_of_range for 1e999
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
