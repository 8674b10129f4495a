// Offscreen rendering with OSMesa (Mesa's software rasteriser, llvmpipe): no display, no GPU.
//
// Why this shape:
// - GL 2.1 with GLSL 1.20 shaders, vertex buffers and one glDrawElements for the whole mesh, so
//   millions of faces cost one upload and one draw (no immediate mode).
// - Flat shading without splitting vertices: the fragment shader takes the face normal from the
//   screen-space derivatives of the eye-space position (exact for planar triangles), so shared
//   vertices can carry interpolated per-vertex fields (the curvature colour map).
// - Orthographic camera fitted to the projection of every vertex: tight, reproducible framing.
// - Lines and dots are camera-facing quads and discs built on the CPU in normalised device
//   coordinates: widths in pixels independent of GL line-width limits, round joints, and a depth
//   bias towards the eye (the mesh also gets a polygon offset) so that lines on the surface win
//   the depth test while lines behind the object stay hidden.
// - Anti-aliasing by supersampling (render s× larger, box filter down); the legend text is a
//   5×7 bitmap font stamped onto the final image (only the legend; all geometry goes through GL).
#define GL_GLEXT_PROTOTYPES 1
#include "render.h"

#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <memory>

#include "featurelines/errors.h"

namespace fl::render {
namespace {

constexpr double kPi = 3.14159265358979323846;
using Rgb = std::array<std::uint8_t, 3>;

struct Vec3 {
  double x = 0, y = 0, z = 0;
};
Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
Vec3 operator*(double s, Vec3 a) { return {s * a.x, s * a.y, s * a.z}; }
double dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
Vec3 cross(Vec3 a, Vec3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
Vec3 normalized(Vec3 a) {
  const double n = std::sqrt(dot(a, a));
  return n > 0 ? (1.0 / n) * a : a;
}

// Diverging blue–white–red map (ColorBrewer RdBu stops), t in [-1, 1]. Shared by the shader
// source (generated from this table) and the legend bar.
constexpr std::array<std::array<double, 3>, 5> kFieldStops{{{0.13, 0.40, 0.67},
                                                             {0.57, 0.77, 0.87},
                                                             {0.97, 0.97, 0.97},
                                                             {0.96, 0.65, 0.51},
                                                             {0.70, 0.09, 0.17}}};

std::array<double, 3> field_color(double t) {
  const double u = (std::clamp(t, -1.0, 1.0) + 1.0) * 2.0;  // 0..4
  const int i = std::min(3, static_cast<int>(u));
  const double f = u - i;
  std::array<double, 3> c{};
  for (int k = 0; k < 3; ++k) c[k] = kFieldStops[i][k] * (1 - f) + kFieldStops[i + 1][k] * f;
  return c;
}

// ---------------------------------------------------------------------------------------------
// Camera: an orthonormal frame (right, up, toward-eye) and an orthographic box around the mesh.

struct Camera {
  Vec3 right, up, back;  // back points from the model towards the eye
  double lift = 0.0;      // lines and dots drawn this much nearer the eye (model units)
  Vec3 centre;           // model point at the middle of the picture
  double half_w = 1, half_h = 1, near_z = -1, far_z = 1;  // box in eye coordinates
};

Vec3 axis(char a) {
  if (a == 'x') return {1, 0, 0};
  if (a == 'z') return {0, 0, 1};
  return {0, 1, 0};
}

// Direction from the model towards the eye for a view, with the model's up and front axes.
Camera orient(View view, std::optional<double> azimuth, std::optional<double> elevation, char up_axis) {
  const Vec3 up = axis(up_axis);
  // Front: +z for y-up (OpenGL / three.js), −y for z-up (CAD); x-up mirrors y-up.
  const Vec3 front = up_axis == 'z' ? Vec3{0, -1, 0} : (up_axis == 'x' ? Vec3{0, 0, 1} : Vec3{0, 0, 1});
  const Vec3 side = normalized(cross(up, front));  // the model's right
  double az = 0, el = 0;
  switch (view) {
    case View::iso: az = 35; el = 25; break;
    case View::front: break;
    case View::back: az = 180; break;
    case View::left: az = -90; break;
    case View::right: az = 90; break;
    case View::top: el = 90; break;
    case View::bottom: el = -90; break;
  }
  if (azimuth) az = *azimuth;
  if (elevation) el = std::clamp(*elevation, -90.0, 90.0);
  const double a = az * kPi / 180, e = el * kPi / 180;
  Camera cam;
  cam.back = normalized(std::cos(e) * (std::cos(a) * front + std::sin(a) * side) + std::sin(e) * up);
  // Picture up: the model's up projected on the picture plane; at the poles, away from the front.
  Vec3 u = up - dot(up, cam.back) * cam.back;
  if (dot(u, u) < 1e-12) {
    const Vec3 f = std::cos(a) * front + std::sin(a) * side;
    u = el > 0 ? -1.0 * f : f;
  }
  cam.up = normalized(u);
  cam.right = normalized(cross(cam.up, cam.back));
  return cam;
}

// Fits the box to the projections of all vertices, with a margin, for a viewport aspect.
void frame(Camera& cam, std::span<const double> p, double aspect, double lift = 0.0) {
  double lo[3] = {std::numeric_limits<double>::max(), std::numeric_limits<double>::max(),
                  std::numeric_limits<double>::max()};
  double hi[3] = {-lo[0], -lo[1], -lo[2]};
  const std::size_t n = p.size() / 3;
  for (std::size_t v = 0; v < n; ++v) {
    const Vec3 q{p[3 * v], p[3 * v + 1], p[3 * v + 2]};
    const double c[3] = {dot(q, cam.right), dot(q, cam.up), dot(q, cam.back)};
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], c[k]);
      hi[k] = std::max(hi[k], c[k]);
    }
  }
  const double ex = 0.5 * (hi[0] - lo[0]), ey = 0.5 * (hi[1] - lo[1]);
  const double ez = std::max(0.5 * (hi[2] - lo[2]), 1e-9 * std::max({ex, ey, 1e-300}));
  double hw = std::max(ex, ey * aspect) * 1.08;  // 8% margin
  if (hw <= 0) hw = 1;
  cam.half_w = hw;
  cam.half_h = hw / aspect;
  const double cx = 0.5 * (hi[0] + lo[0]), cy = 0.5 * (hi[1] + lo[1]), cz = 0.5 * (hi[2] + lo[2]);
  cam.centre = cx * cam.right + cy * cam.up + cz * cam.back;
  // The lines' lift off the surface (surface_lift()), at most 2 % of the model's size: on a
  // coarse mesh an edge is a large share of the model, and lines just behind a silhouette
  // would show through.
  cam.lift = std::min(lift, 0.02 * 2.0 * std::max({ex, ey, ez}));
  if (!std::isfinite(cam.lift) || cam.lift < 0.0) cam.lift = 0.0;
  // Depth slab with room for the line bias and the lift; the mesh depth is linear (orthographic).
  cam.near_z = -ez * 1.1 - 1e-6 * hw - 2.0 * cam.lift;
  cam.far_z = ez * 1.1 + 1e-6 * hw + 2.0 * cam.lift;
}

// Eye coordinates (x right, y up, z towards the eye) of a model point relative to cam.centre.
Vec3 to_eye(const Camera& cam, Vec3 q) {
  const Vec3 d = q - cam.centre;
  return {dot(d, cam.right), dot(d, cam.up), dot(d, cam.back)};
}
// Normalised device coordinates: nearer the eye = smaller z (GL_LESS).
Vec3 eye_to_ndc(const Camera& cam, Vec3 e) {
  return {e.x / cam.half_w, e.y / cam.half_h,
          -(2 * e.z - (cam.near_z + cam.far_z)) / (cam.far_z - cam.near_z)};
}

// ---------------------------------------------------------------------------------------------
// GL plumbing.

struct OsmesaContext {
  OSMesaContext ctx = nullptr;
  std::vector<std::uint8_t> buffer;
  OsmesaContext(int w, int h) : buffer(static_cast<std::size_t>(w) * h * 4) {
    ctx = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, nullptr);
    if (!ctx) throw IoError("render: cannot create an OSMesa offscreen context");
    if (!OSMesaMakeCurrent(ctx, buffer.data(), GL_UNSIGNED_BYTE, w, h)) {
      OSMesaDestroyContext(ctx);
      throw IoError("render: cannot bind an OSMesa buffer of " + std::to_string(w) + "x" +
                    std::to_string(h));
    }
  }
  ~OsmesaContext() { OSMesaDestroyContext(ctx); }
  OsmesaContext(const OsmesaContext&) = delete;
  OsmesaContext& operator=(const OsmesaContext&) = delete;
};

// Shaders and programs report failure alike: a status flag, then an info log for the message.
void check_status(GLuint object, GLenum status, void (*get_iv)(GLuint, GLenum, GLint*),
                  void (*get_log)(GLuint, GLsizei, GLsizei*, GLchar*), const char* what) {
  GLint ok = 0;
  get_iv(object, status, &ok);
  if (ok) return;
  char log[2048] = {};
  get_log(object, sizeof log, nullptr, log);
  throw std::runtime_error(what + std::string(log));
}

GLuint compile(GLenum type, const std::string& src) {
  const GLuint s = glCreateShader(type);
  const char* c = src.c_str();
  glShaderSource(s, 1, &c, nullptr);
  glCompileShader(s);
  check_status(s, GL_COMPILE_STATUS, glGetShaderiv, glGetShaderInfoLog,
               "render: shader does not compile: ");
  return s;
}

GLuint program(const std::string& vs, const std::string& fs,
               std::initializer_list<const char*> attributes) {
  const GLuint p = glCreateProgram();
  glAttachShader(p, compile(GL_VERTEX_SHADER, vs));
  glAttachShader(p, compile(GL_FRAGMENT_SHADER, fs));
  GLuint loc = 0;
  for (const char* a : attributes) glBindAttribLocation(p, loc++, a);
  glLinkProgram(p);
  check_status(p, GL_LINK_STATUS, glGetProgramiv, glGetProgramInfoLog,
               "render: shaders do not link: ");
  return p;
}

std::string mesh_fragment_shader() {
  std::string s =
      "#version 120\n"
      "varying vec3 epos; varying float vt; varying vec3 vcol;\n"
      "uniform int use_field; uniform int use_colour; uniform vec3 base;\n"
      "vec3 cmap(float t) {\n"
      "  float u = (clamp(t, -1.0, 1.0) + 1.0) * 2.0;\n";
  char buf[256];
  for (int i = 0; i < 4; ++i) {
    std::snprintf(buf, sizeof buf,
                  "  if (u <= %d.0) return mix(vec3(%.3f,%.3f,%.3f), vec3(%.3f,%.3f,%.3f), u - %d.0);\n",
                  i + 1, kFieldStops[i][0], kFieldStops[i][1], kFieldStops[i][2],
                  kFieldStops[i + 1][0], kFieldStops[i + 1][1], kFieldStops[i + 1][2], i);
    s += buf;
  }
  s +=
      "  return vec3(0.0);\n"
      "}\n"
      "void main() {\n"
      "  vec3 n = normalize(cross(dFdx(epos), dFdy(epos)));\n"
      "  float l = abs(n.z);\n"  // headlight: the eye looks along -z
      "  vec3 c = use_colour == 1 ? vcol : use_field == 1 ? cmap(vt) : base;\n"
      "  float shade = 0.30 + 0.62 * l + 0.08 * pow(l, 24.0);\n"
      "  gl_FragColor = vec4(min(c * shade, vec3(1.0)), 1.0);\n"
      "}\n";
  return s;
}

const char* kMeshVertexShader =
    "#version 120\n"
    "attribute vec3 pos; attribute float t; attribute vec3 col;\n"
    "uniform mat4 mvp; uniform mat4 mv;\n"
    "varying vec3 epos; varying float vt; varying vec3 vcol;\n"
    "void main() { epos = (mv * vec4(pos, 1.0)).xyz; vt = t; vcol = col;\n"
    "  gl_Position = mvp * vec4(pos, 1.0); }\n";

const char* kFlatVertexShader =
    "#version 120\n"
    "attribute vec3 pos; attribute vec3 col; varying vec3 vc;\n"
    "void main() { vc = col; gl_Position = vec4(pos, 1.0); }\n";
const char* kFlatFragmentShader =
    "#version 120\n"
    "varying vec3 vc; void main() { gl_FragColor = vec4(vc, 1.0); }\n";

// Screen-space triangles (NDC xyz + rgb), built on the CPU for lines and dots.
struct Overlay {
  std::vector<float> data;  // 6 floats per vertex
  void vertex(double x, double y, double z, const std::array<float, 3>& c) {
    data.insert(data.end(), {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z),
                             c[0], c[1], c[2]});
  }
};

std::array<float, 3> to_float(Rgb c) { return {c[0] / 255.f, c[1] / 255.f, c[2] / 255.f}; }

struct Viewport {
  int x = 0, y = 0, w = 1, h = 1;  // GL pixels, origin bottom-left
};

// A quad of half-width r pixels from a to b (NDC), and a disc of radius r at b.
void add_segment(Overlay& o, Vec3 a, Vec3 b, double r, const Viewport& vp,
                 const std::array<float, 3>& c) {
  const double sx = 0.5 * vp.w, sy = 0.5 * vp.h;  // NDC → pixels
  const double dx = (b.x - a.x) * sx, dy = (b.y - a.y) * sy;
  const double len = std::hypot(dx, dy);
  if (len < 1e-9) return;
  const double nx = -dy / len * r / sx, ny = dx / len * r / sy;
  o.vertex(a.x + nx, a.y + ny, a.z, c);
  o.vertex(a.x - nx, a.y - ny, a.z, c);
  o.vertex(b.x + nx, b.y + ny, b.z, c);
  o.vertex(b.x + nx, b.y + ny, b.z, c);
  o.vertex(a.x - nx, a.y - ny, a.z, c);
  o.vertex(b.x - nx, b.y - ny, b.z, c);
}

void add_disc(Overlay& o, Vec3 p, double r, const Viewport& vp, const std::array<float, 3>& c) {
  const int n = std::clamp(static_cast<int>(r * 1.5), 8, 32);
  const double sx = 0.5 * vp.w, sy = 0.5 * vp.h;
  for (int i = 0; i < n; ++i) {
    const double a0 = 2 * kPi * i / n, a1 = 2 * kPi * (i + 1) / n;
    o.vertex(p.x, p.y, p.z, c);
    o.vertex(p.x + r * std::cos(a0) / sx, p.y + r * std::sin(a0) / sy, p.z, c);
    o.vertex(p.x + r * std::cos(a1) / sx, p.y + r * std::sin(a1) / sy, p.z, c);
  }
}

Rgb line_color(const FeatureLine& l, LineColors scheme) {
  if (scheme == LineColors::continuity) return l.c0 ? palette::c0 : palette::c1;
  if (scheme == LineColors::per_line) {
    // Hues spaced by the golden angle: neighbouring ids never look alike.
    const double h = std::fmod(0.618033988749895 * static_cast<double>(l.id) + 0.05, 1.0) * 6.0;
    const double f = h - std::floor(h), v = 0.85, lo = 0.15, up = lo + (v - lo) * f, dn = v - (v - lo) * f;
    const double rgb[6][3] = {{v, up, lo}, {dn, v, lo}, {lo, v, up}, {lo, dn, v}, {up, lo, v}, {v, lo, dn}};
    const int k = static_cast<int>(h) % 6;
    auto byte = [](double x) { return static_cast<std::uint8_t>(std::lround(255.0 * x)); };
    return Rgb{byte(rgb[k][0]), byte(rgb[k][1]), byte(rgb[k][2])};
  }
  switch (l.kind) {
    case LineKind::concave: return palette::concave;
    case LineKind::inflection: return palette::inflection;
    case LineKind::convex: break;
  }
  return palette::convex;
}

std::array<float, 3> darker(const std::array<float, 3>& c) {
  return {c[0] * 0.45f, c[1] * 0.45f, c[2] * 0.45f};
}

// A new buffer object holding `values` (a vector or a span), left bound to `target`.
template <typename Values>
GLuint upload(GLenum target, const Values& values, GLenum usage) {
  GLuint buffer = 0;
  glGenBuffers(1, &buffer);
  glBindBuffer(target, buffer);
  glBufferData(target, static_cast<GLsizeiptr>(values.size() * sizeof(values[0])), values.data(),
               usage);
  return buffer;
}

struct GpuMesh {
  GLuint vbo_pos = 0, vbo_t = 0, vbo_col = 0, ibo = 0;
  GLsizei n_indices = 0;
  bool has_field = false;
  bool has_colour = false;  // per-face colours: the buffers hold three unshared corners per face
  Vec3 origin;  // the vertex buffer holds positions − origin (float precision)
};

struct Programs {
  GLuint mesh = 0, flat = 0;
  GLint mvp = -1, mv = -1, use_field = -1, use_colour = -1, base = -1;
};

// Line bias towards the eye, in NDC depth units (the depth slab is ~1.1× the model's depth):
// large enough to beat the rasterised surface under a wide line, small enough that lines
// behind the object stay hidden.
constexpr double kLineBias = 0.012;
constexpr double kPointBias = 0.02;

// Draws one view into the current viewport (already cleared).
void draw_view(const RenderScene& scene, const RenderOptions& opt, const Camera& cam,
               const GpuMesh& gm, const Programs& pr, const Viewport& vp, double line_px) {
  // NDC depth spans the slab far_z − near_z by 2.
  const double lift = 2.0 * cam.lift / (cam.far_z - cam.near_z);
  const double line_bias = std::max(kLineBias, lift), point_bias = std::max(kPointBias, lift);
  glViewport(vp.x, vp.y, vp.w, vp.h);
  // Column-major model-view (rotation to eye axes, translation by origin − centre) and MVP.
  float mv[16] = {}, mvp[16] = {};
  const Vec3 axes[3] = {cam.right, cam.up, cam.back};
  const Vec3 shift = gm.origin - cam.centre;
  for (int r = 0; r < 3; ++r) {
    mv[0 + r] = static_cast<float>(axes[r].x);
    mv[4 + r] = static_cast<float>(axes[r].y);
    mv[8 + r] = static_cast<float>(axes[r].z);
    mv[12 + r] = static_cast<float>(dot(axes[r], shift));
  }
  mv[15] = 1;
  const double n = cam.near_z, f = cam.far_z;
  const double scale[3] = {1 / cam.half_w, 1 / cam.half_h, -2 / (f - n)};
  const double offset[3] = {0, 0, (n + f) / (f - n)};
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 3; ++r) mvp[4 * c + r] = static_cast<float>(scale[r] * mv[4 * c + r]);
    mvp[4 * c + 3] = mv[4 * c + 3];
  }
  for (int r = 0; r < 3; ++r) mvp[12 + r] += static_cast<float>(offset[r]);

  // The mesh, pushed slightly back so that overlays drawn at the same depth win.
  glUseProgram(pr.mesh);
  glUniformMatrix4fv(pr.mvp, 1, GL_FALSE, mvp);
  glUniformMatrix4fv(pr.mv, 1, GL_FALSE, mv);
  const bool field = gm.has_field && opt.field != Field::none;
  glUniform1i(pr.use_field, field ? 1 : 0);
  glUniform1i(pr.use_colour, gm.has_colour ? 1 : 0);
  const float g = static_cast<float>(palette::surface_grey);
  glUniform3f(pr.base, g, g, g);
  glEnable(GL_POLYGON_OFFSET_FILL);
  glPolygonOffset(1.0f, 1.0f);
  glBindBuffer(GL_ARRAY_BUFFER, gm.vbo_pos);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  if (field) {
    glBindBuffer(GL_ARRAY_BUFFER, gm.vbo_t);
    glEnableVertexAttribArray(1);
    glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, 0, nullptr);
  } else {
    glDisableVertexAttribArray(1);
    glVertexAttrib1f(1, 0.0f);
  }
  if (gm.has_colour) {
    glBindBuffer(GL_ARRAY_BUFFER, gm.vbo_col);
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 3, GL_UNSIGNED_BYTE, GL_TRUE, 0, nullptr);
  } else {
    glDisableVertexAttribArray(2);
    glVertexAttrib3f(2, 0.0f, 0.0f, 0.0f);
  }
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, gm.ibo);
  glDrawElements(GL_TRIANGLES, gm.n_indices, GL_UNSIGNED_INT, nullptr);
  glDisable(GL_POLYGON_OFFSET_FILL);
  glDisableVertexAttribArray(1);
  glDisableVertexAttribArray(2);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);

  // Overlays: each line as a dark outline then its colour (drawn nearer), dots likewise.
  Overlay o;
  const auto ndc = [&](const Eigen::Vector3d& p, double bias) {
    Vec3 q = eye_to_ndc(cam, to_eye(cam, {p.x(), p.y(), p.z()}));
    q.z -= bias;
    return q;
  };
  const double r_line = 0.5 * line_px, r_outline = r_line + std::max(1.0, 0.35 * line_px);
  if (opt.draw_lines) {
    for (int pass = 0; pass < 2; ++pass) {
      const double r = pass == 0 ? r_outline : r_line;
      const double bias = pass == 0 ? line_bias * 0.5 : line_bias;
      for (const FeatureLine& l : scene.lines) {
        if (l.points.empty()) continue;
        std::array<float, 3> c = to_float(line_color(l, opt.colors));
        if (pass == 0) c = darker(c);
        const std::size_t m = l.points.size();
        const std::size_t segs = l.closed && m > 2 ? m : m - 1;
        Vec3 prev = ndc(l.points[0], bias);
        add_disc(o, prev, r, vp, c);
        for (std::size_t i = 0; i < segs; ++i) {
          const Vec3 next = ndc(l.points[(i + 1) % m], bias);
          add_segment(o, prev, next, r, vp, c);
          add_disc(o, next, r, vp, c);
          prev = next;
        }
      }
    }
  }
  if (opt.points && !scene.feature.empty()) {
    const double r_dot = 0.85 * line_px;  // line_px >= 2 px already
    for (int pass = 0; pass < 2; ++pass) {
      const double r = pass == 0 ? r_dot + std::max(1.0, 0.35 * line_px) : r_dot;
      const double bias = pass == 0 ? point_bias * 0.75 : point_bias;
      for (std::size_t v = 0; v < scene.feature.size(); ++v) {
        if (scene.feature[v] == 0) continue;
        const int cv = scene.convexity.empty() ? 0 : scene.convexity[v];
        std::array<float, 3> c = to_float(cv > 0   ? palette::convex
                                          : cv < 0 ? palette::concave
                                                   : Rgb{120, 120, 120});
        if (pass == 0) c = {0.1f, 0.1f, 0.1f};
        const Eigen::Vector3d p(scene.positions[3 * v], scene.positions[3 * v + 1],
                                scene.positions[3 * v + 2]);
        add_disc(o, ndc(p, bias), r, vp, c);
      }
    }
  }
  if (o.data.empty()) return;
  glUseProgram(pr.flat);
  const GLuint vbo = upload(GL_ARRAY_BUFFER, o.data, GL_STREAM_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float), nullptr);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 6 * sizeof(float),
                        reinterpret_cast<const void*>(3 * sizeof(float)));
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(o.data.size() / 6));
  glDisableVertexAttribArray(1);
  glBindBuffer(GL_ARRAY_BUFFER, 0);
  glDeleteBuffers(1, &vbo);
}

// Per-vertex field values (k1, mean or gaussian) and the symmetric colour range.
std::vector<double> field_values(const RenderScene& s, Field f) {
  const std::size_t n = s.positions.size() / 3;
  std::vector<double> out(n, 0.0);
  for (std::size_t v = 0; v < n; ++v) {
    const double a = s.k1[v];
    const double b = s.k2.empty() ? 0.0 : s.k2[v];
    out[v] = f == Field::k1 ? a : f == Field::mean ? 0.5 * (a + b) : a * b;
  }
  return out;
}

double robust_range(const std::vector<double>& values) {
  std::vector<double> mag;
  mag.reserve(values.size());
  for (double x : values)
    if (std::isfinite(x)) mag.push_back(std::abs(x));
  if (mag.empty()) return 1.0;
  const std::size_t k = std::min(mag.size() - 1, static_cast<std::size_t>(0.98 * mag.size()));
  std::nth_element(mag.begin(), mag.begin() + static_cast<std::ptrdiff_t>(k), mag.end());
  const double r = mag[k];
  if (r > 0) return r;
  const double m = *std::max_element(mag.begin(), mag.end());
  return m > 0 ? m : 1.0;
}

// ---------------------------------------------------------------------------------------------
// The legend: a vertical colour bar with three numbers, in a 5×7 bitmap font.

struct Glyph {
  char c;
  std::uint8_t rows[7];  // 5 bits each, bit 4 = leftmost column
};
constexpr Glyph kFont[] = {
    {'0', {14, 17, 19, 21, 25, 17, 14}}, {'1', {4, 12, 4, 4, 4, 4, 14}},
    {'2', {14, 17, 1, 2, 4, 8, 31}},     {'3', {31, 2, 4, 2, 1, 17, 14}},
    {'4', {2, 6, 10, 18, 31, 2, 2}},     {'5', {31, 16, 30, 1, 1, 17, 14}},
    {'6', {6, 8, 16, 30, 17, 17, 14}},   {'7', {31, 1, 2, 4, 8, 8, 8}},
    {'8', {14, 17, 17, 14, 17, 17, 14}}, {'9', {14, 17, 17, 15, 1, 2, 12}},
    {'-', {0, 0, 0, 31, 0, 0, 0}},       {'+', {0, 4, 4, 31, 4, 4, 0}},
    {'.', {0, 0, 0, 0, 0, 12, 12}},      {'e', {0, 0, 14, 17, 31, 16, 14}},
    {'k', {16, 16, 18, 20, 24, 20, 18}}, {'m', {0, 0, 26, 21, 21, 17, 17}},
    {'a', {0, 0, 14, 1, 15, 17, 15}},    {'n', {0, 0, 22, 25, 17, 17, 17}},
    {'g', {0, 15, 17, 17, 15, 1, 14}},   {'u', {0, 0, 17, 17, 17, 19, 13}},
    {'s', {0, 0, 15, 16, 14, 1, 30}},    {'i', {4, 0, 12, 4, 4, 4, 14}},
    {'(', {2, 4, 8, 8, 8, 4, 2}},        {')', {8, 4, 2, 2, 2, 4, 8}},
    {'/', {0, 1, 2, 4, 8, 16, 0}},       {' ', {0, 0, 0, 0, 0, 0, 0}},
};

void fill_rect(Image& img, int x0, int y0, int w, int h, Rgb c) {
  for (int y = std::max(0, y0); y < std::min(img.height, y0 + h); ++y)
    for (int x = std::max(0, x0); x < std::min(img.width, x0 + w); ++x) {
      const std::size_t i = 3 * (static_cast<std::size_t>(y) * img.width + x);
      img.rgb[i] = c[0];
      img.rgb[i + 1] = c[1];
      img.rgb[i + 2] = c[2];
    }
}

int text_width(const std::string& s, int scale) { return static_cast<int>(s.size()) * 6 * scale - scale; }

void draw_text(Image& img, int x, int y, const std::string& s, int scale, Rgb c) {
  for (char ch : s) {
    for (const Glyph& g : kFont) {
      if (g.c != ch) continue;
      for (int r = 0; r < 7; ++r)
        for (int col = 0; col < 5; ++col)
          if (g.rows[r] & (1 << (4 - col))) fill_rect(img, x + col * scale, y + r * scale, scale, scale, c);
    }
    x += 6 * scale;
  }
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

struct LegendLayout {
  int scale, bar_w, bar_h, margin;
};
LegendLayout legend_layout(int width, int height) {
  return {std::max(1, std::min(width, height) / 300), std::max(8, width / 60),
          std::max(40, height / 2), std::max(6, width / 50)};
}
const char* field_title(Field f) { return f == Field::k1 ? "k1" : f == Field::mean ? "mean" : "gaussian"; }

// Width kept free of the model at the right edge for the legend, in final pixels.
int legend_reserve(int width, int height, double range) {
  const LegendLayout l = legend_layout(width, height);
  const int labels = std::max(text_width(number(-range), l.scale), text_width("gaussian", l.scale) - l.bar_w);
  return 2 * l.margin + l.bar_w + 4 * l.scale + labels;
}

void draw_legend(Image& img, Field f, double range) {
  const auto [scale, bar_w, bar_h, margin] = legend_layout(img.width, img.height);
  const int x0 = img.width - margin - bar_w, y0 = (img.height - bar_h) / 2;
  const Rgb ink{40, 40, 40};
  fill_rect(img, x0 - 1, y0 - 1, bar_w + 2, bar_h + 2, ink);
  for (int y = 0; y < bar_h; ++y) {
    const auto c = field_color(1.0 - 2.0 * (y + 0.5) / bar_h);
    fill_rect(img, x0, y0 + y, bar_w, 1,
              Rgb{static_cast<std::uint8_t>(std::lround(c[0] * 255)),
                  static_cast<std::uint8_t>(std::lround(c[1] * 255)),
                  static_cast<std::uint8_t>(std::lround(c[2] * 255))});
  }
  const std::string labels[3] = {number(range), "0", number(-range)};
  const int ys[3] = {y0, y0 + bar_h / 2, y0 + bar_h};
  for (int i = 0; i < 3; ++i) {
    const int tw = text_width(labels[i], scale);
    fill_rect(img, x0 - 3 * scale, ys[i], 2 * scale, std::max(1, scale / 2), ink);
    draw_text(img, x0 - 4 * scale - tw, ys[i] - 7 * scale / 2, labels[i], scale, ink);
  }
  const std::string title = field_title(f);
  const int tw = text_width(title, scale);
  draw_text(img, std::max(0, x0 + bar_w - tw), y0 - 12 * scale, title, scale, ink);
}

void check_scene(const RenderScene& s, const RenderOptions& o) {
  if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
    throw InvalidInput("render: size " + std::to_string(o.width) + "x" + std::to_string(o.height) +
                       " out of range 16..8192");
  if (o.supersample < 1 || o.supersample > 4)
    throw InvalidInput("render: supersample must be 1..4");
  if (o.up != 'x' && o.up != 'y' && o.up != 'z') throw InvalidInput("render: up must be x, y or z");
  if (s.positions.size() % 3 != 0 || s.triangles.size() % 3 != 0)
    throw InvalidInput("render: positions and triangles must have 3 entries per element");
  const std::size_t n = s.positions.size() / 3;
  if (n == 0 || s.triangles.empty()) throw InvalidInput("render: empty mesh");
  for (double x : s.positions)
    if (!std::isfinite(x)) throw InvalidInput("render: non-finite vertex coordinate");
  for (std::uint32_t i : s.triangles)
    if (i >= n) throw InvalidInput("render: triangle index " + std::to_string(i) + " out of range");
  const auto check = [n](std::size_t size, const char* what) {
    if (size != 0 && size != n)
      throw InvalidInput(std::string("render: ") + what + " has " + std::to_string(size) +
                         " values for " + std::to_string(n) + " vertices");
  };
  check(s.k1.size(), "k1");
  check(s.k2.size(), "k2");
  check(s.feature.size(), "feature");
  check(s.convexity.size(), "convexity");
  if (o.field != Field::none && s.k1.empty())
    throw InvalidInput("render: a curvature field needs per-vertex k1 (and k2)");
  if ((o.field == Field::mean || o.field == Field::gaussian) && s.k2.empty())
    throw InvalidInput("render: mean / gaussian fields need per-vertex k2");
  if (!s.face_rgb.empty() && s.face_rgb.size() != s.triangles.size())
    throw InvalidInput("render: face colours have " + std::to_string(s.face_rgb.size() / 3) +
                       " entries for " + std::to_string(s.triangles.size() / 3) + " faces");
  if (!s.face_rgb.empty() && o.field != Field::none)
    throw InvalidInput("render: region colours and a curvature field cannot be shown together");
}

// libpng reports errors by longjmp: keep the setjmp frame free of locals modified after it.
bool write_png_rows(png_structp png, png_infop info, std::FILE* f, const Image& image) {
  if (setjmp(png_jmpbuf(png))) return false;
  png_init_io(png, f);
  png_set_IHDR(png, info, static_cast<png_uint_32>(image.width),
               static_cast<png_uint_32>(image.height), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 9);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y)
    png_write_row(png, image.rgb.data() + 3 * static_cast<std::size_t>(y) * image.width);
  png_write_end(png, nullptr);
  return true;
}

}  // namespace

Image render_image(const RenderScene& scene, const RenderOptions& opt) {
  check_scene(scene, opt);
  int ss = opt.supersample;
  while (ss > 1 && (opt.width * ss > 8192 || opt.height * ss > 8192)) --ss;
  const int W = opt.width * ss, H = opt.height * ss;
  OsmesaContext context(W, H);

  Programs pr;
  pr.mesh = program(kMeshVertexShader, mesh_fragment_shader(), {"pos", "t", "col"});
  pr.flat = program(kFlatVertexShader, kFlatFragmentShader, {"pos", "col"});
  pr.mvp = glGetUniformLocation(pr.mesh, "mvp");
  pr.mv = glGetUniformLocation(pr.mesh, "mv");
  pr.use_field = glGetUniformLocation(pr.mesh, "use_field");
  pr.use_colour = glGetUniformLocation(pr.mesh, "use_colour");
  pr.base = glGetUniformLocation(pr.mesh, "base");

  // Upload once: float positions relative to the bounding-box centre, 32-bit indices.
  const std::size_t n = scene.positions.size() / 3;
  GpuMesh gm;
  {
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (std::size_t v = 0; v < n; ++v) {
      const double* p = &scene.positions[3 * v];
      lo = {std::min(lo.x, p[0]), std::min(lo.y, p[1]), std::min(lo.z, p[2])};
      hi = {std::max(hi.x, p[0]), std::max(hi.y, p[1]), std::max(hi.z, p[2])};
    }
    gm.origin = 0.5 * (lo + hi);
    std::vector<float> pos(3 * n);
    for (std::size_t v = 0; v < n; ++v) {
      pos[3 * v] = static_cast<float>(scene.positions[3 * v] - gm.origin.x);
      pos[3 * v + 1] = static_cast<float>(scene.positions[3 * v + 1] - gm.origin.y);
      pos[3 * v + 2] = static_cast<float>(scene.positions[3 * v + 2] - gm.origin.z);
    }
    if (scene.face_rgb.empty()) {
      gm.vbo_pos = upload(GL_ARRAY_BUFFER, pos, GL_STATIC_DRAW);
      gm.ibo = upload(GL_ELEMENT_ARRAY_BUFFER, scene.triangles, GL_STATIC_DRAW);
    } else {
      // A colour per face cannot live on shared vertices: every face gets its own three
      // corners, all of the face's colour (flat shading needs no shared normals anyway).
      const std::size_t nc = scene.triangles.size();
      std::vector<float> corner_pos(3 * nc);
      std::vector<std::uint8_t> corner_rgb(3 * nc);
      std::vector<std::uint32_t> order(nc);
      for (std::size_t c = 0; c < nc; ++c) {
        const std::size_t v = scene.triangles[c], f = c / 3;
        for (int k = 0; k < 3; ++k) {
          corner_pos[3 * c + k] = pos[3 * v + k];
          corner_rgb[3 * c + k] = scene.face_rgb[3 * f + k];
        }
        order[c] = static_cast<std::uint32_t>(c);
      }
      gm.vbo_pos = upload(GL_ARRAY_BUFFER, corner_pos, GL_STATIC_DRAW);
      gm.vbo_col = upload(GL_ARRAY_BUFFER, corner_rgb, GL_STATIC_DRAW);
      gm.ibo = upload(GL_ELEMENT_ARRAY_BUFFER, order, GL_STATIC_DRAW);
      gm.has_colour = true;
    }
    gm.n_indices = static_cast<GLsizei>(scene.triangles.size());
  }
  double range = 0;
  if (opt.field != Field::none) {
    const std::vector<double> values = field_values(scene, opt.field);
    range = opt.field_range > 0 ? opt.field_range : robust_range(values);
    std::vector<float> t(n);
    for (std::size_t v = 0; v < n; ++v)
      t[v] = std::isfinite(values[v]) ? static_cast<float>(std::clamp(values[v] / range, -1.0, 1.0)) : 0.f;
    gm.vbo_t = upload(GL_ARRAY_BUFFER, t, GL_STATIC_DRAW);
    gm.has_field = true;
  }

  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDisable(GL_CULL_FACE);
  glClearColor(palette::background[0] / 255.f, palette::background[1] / 255.f,
               palette::background[2] / 255.f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);

  struct Cell {
    Viewport vp;
    View view;
  };
  std::vector<Cell> cells;
  if (opt.sheet) {
    const int w2 = W / 2, h2 = H / 2;
    // GL rows go bottom-up: iso top-left, front top-right, right bottom-left, top bottom-right.
    cells = {{{0, H - h2, w2, h2}, View::iso},
             {{w2, H - h2, W - w2, h2}, View::front},
             {{0, 0, w2, H - h2}, View::right},
             {{w2, 0, W - w2, H - h2}, View::top}};
  } else if (opt.field != Field::none && opt.legend) {
    // Keep the model clear of the colour bar on the right.
    const int reserve = std::min(W / 3, legend_reserve(opt.width, opt.height, range) * ss);
    cells = {{{0, 0, W - reserve, H}, opt.view}};
  } else {
    cells = {{{0, 0, W, H}, opt.view}};
  }
  const double lift = surface_lift(scene);
  for (const Cell& cell : cells) {
    const bool custom = !opt.sheet;
    Camera cam = orient(cell.view, custom ? opt.azimuth : std::nullopt,
                        custom ? opt.elevation : std::nullopt, opt.up);
    frame(cam, scene.positions, static_cast<double>(cell.vp.w) / cell.vp.h, lift);
    const int cw = cell.vp.w / ss, ch = cell.vp.h / ss;
    const double line_px = (opt.line_width > 0 ? opt.line_width
                                               : std::max(2.0, std::min(cw, ch) / 192.0)) * ss;
    draw_view(scene, opt, cam, gm, pr, cell.vp, line_px);
  }
  glFinish();
  if (glGetError() == GL_OUT_OF_MEMORY) throw std::bad_alloc();

  // Box filter ss×ss down, flipping rows (GL is bottom-up).
  Image img;
  img.width = opt.width;
  img.height = opt.height;
  img.rgb.assign(3 * static_cast<std::size_t>(img.width) * img.height, 0);
  const std::vector<std::uint8_t>& buf = context.buffer;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      unsigned sum[3] = {0, 0, 0};
      for (int j = 0; j < ss; ++j)
        for (int i = 0; i < ss; ++i) {
          const std::size_t gy = static_cast<std::size_t>(H - 1 - (y * ss + j));
          const std::size_t k = 4 * (gy * W + static_cast<std::size_t>(x * ss + i));
          for (int c = 0; c < 3; ++c) sum[c] += buf[k + c];
        }
      const std::size_t o = 3 * (static_cast<std::size_t>(y) * img.width + x);
      for (int c = 0; c < 3; ++c)
        img.rgb[o + c] = static_cast<std::uint8_t>((sum[c] + ss * ss / 2) / (ss * ss));
    }
  glDeleteBuffers(1, &gm.vbo_pos);
  glDeleteBuffers(1, &gm.ibo);
  if (gm.vbo_t) glDeleteBuffers(1, &gm.vbo_t);
  if (gm.vbo_col) glDeleteBuffers(1, &gm.vbo_col);

  if (opt.sheet) {
    const int w2 = img.width / 2, h2 = img.height / 2;
    const int t = std::max(1, std::min(img.width, img.height) / 400);
    fill_rect(img, 0, 0, img.width, t, palette::frame);
    fill_rect(img, 0, img.height - t, img.width, t, palette::frame);
    fill_rect(img, 0, 0, t, img.height, palette::frame);
    fill_rect(img, img.width - t, 0, t, img.height, palette::frame);
    fill_rect(img, w2 - t / 2 - (t % 2 == 0 ? 0 : 0), 0, t, img.height, palette::frame);
    fill_rect(img, 0, h2 - t / 2, img.width, t, palette::frame);
  }
  if (opt.field != Field::none && opt.legend) draw_legend(img, opt.field, range);
  return img;
}

void write_png(const Image& image, const std::filesystem::path& path) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != 3 * static_cast<std::size_t>(image.width) * image.height)
    throw InvalidInput("write_png: image size does not match its pixels");
  std::filesystem::path tmp = path;
  tmp += ".tmp";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw IoError(path.string() + ": cannot open for writing: " + std::strerror(errno));
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  const bool ok = png && info && write_png_rows(png, info, f, image);
  png_destroy_write_struct(png ? &png : nullptr, info ? &info : nullptr);
  const bool closed = std::fclose(f) == 0;
  std::error_code ec;
  if (!ok || !closed) {
    std::filesystem::remove(tmp, ec);
    throw IoError(path.string() + ": cannot write PNG");
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw IoError(path.string() + ": cannot rename the temporary PNG into place");
  }
}

void render_png(const RenderScene& scene, const RenderOptions& options,
                const std::filesystem::path& path) {
  write_png(render_image(scene, options), path);
}

View view_from_string(const std::string& s) {
  static const std::pair<const char*, View> names[] = {
      {"iso", View::iso},   {"front", View::front}, {"back", View::back},     {"left", View::left},
      {"right", View::right}, {"top", View::top},   {"bottom", View::bottom}};
  for (const auto& [name, v] : names)
    if (s == name) return v;
  throw InvalidInput("unknown view '" + s + "' (iso, front, back, left, right, top, bottom)");
}

Field field_from_string(const std::string& s) {
  if (s == "none") return Field::none;
  if (s == "k1") return Field::k1;
  if (s == "mean") return Field::mean;
  if (s == "gaussian") return Field::gaussian;
  throw InvalidInput("unknown field '" + s + "' (none, k1, mean, gaussian)");
}

LineColors line_colors_from_string(const std::string& s) {
  if (s == "kind") return LineColors::kind;
  if (s == "c0c1") return LineColors::continuity;
  if (s == "lines") return LineColors::per_line;
  throw InvalidInput("unknown line colouring '" + s + "' (kind, c0c1, lines)");
}

}  // namespace fl::render
