// Why one HTML file with data: URL modules: file:// pages cannot fetch sibling files (CORS), so
// three.js, its addons and the viewer script must be inline. three's ES modules import each
// other by relative paths ('./three.core.js'), which cannot resolve against a data: URL; we
// rewrite every relative specifier to a canonical bare one ("three/<path in the package>") and
// give each module a data: URL in an import map. Mesh arrays go in as base64 of their raw
// little-endian bytes (Float32Array / Uint32Array / Uint8Array views in the page): about 4/3 of
// the binary size and decoded in tens of milliseconds, unlike JSON number lists.
#include "viewer_html.h"

#include <array>
#include <bit>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>
#include <string_view>
#include <vector>

#include "featurelines/errors.h"
#include "featurelines/io.h"

namespace fl::viewer {
namespace assets {
extern const std::string_view html;  // viewer/viewer.html, compiled in (sources_render.cmake)
extern const std::string_view js;    // viewer/viewer.js
}  // namespace assets

namespace {

static_assert(std::endian::native == std::endian::little, "the page reads little-endian arrays");

std::string base64(const void* data, std::size_t size) {
  static constexpr char table[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const auto* p = static_cast<const unsigned char*>(data);
  std::string out;
  out.reserve((size + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < size; i += 3) {
    const unsigned v = (p[i] << 16) | (p[i + 1] << 8) | p[i + 2];
    out += table[v >> 18];
    out += table[(v >> 12) & 63];
    out += table[(v >> 6) & 63];
    out += table[v & 63];
  }
  if (i < size) {
    const unsigned v = (p[i] << 16) | (i + 1 < size ? p[i + 1] << 8 : 0);
    out += table[v >> 18];
    out += table[(v >> 12) & 63];
    out += i + 1 < size ? table[(v >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

template <class T>
std::string base64_of(const std::vector<T>& v) {
  return base64(v.data(), v.size() * sizeof(T));
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw IoError(p.string() + ": cannot read (three.js installation incomplete?)");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// JSON string literal, also safe inside a <script> element (no "</").
std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '<': out += "\\u003c"; break;
      case '>': out += "\\u003e"; break;
      case '&': out += "\\u0026"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

// Collects modules under canonical names, rewriting relative import specifiers.
class ModuleSet {
 public:
  explicit ModuleSet(std::filesystem::path root) : root_(std::move(root)) {}

  // \p rel: path inside the package; returns the canonical specifier.
  std::string add(const std::string& rel) {
    const std::string key = "three/" + rel;
    if (modules_.count(key)) return key;
    modules_[key] = "";  // reserve (cycles)
    std::string src = read_text(root_ / rel);
    const std::filesystem::path dir = std::filesystem::path(rel).parent_path();
    std::string out;
    out.reserve(src.size());
    std::size_t pos = 0;
    while (true) {
      const std::size_t f = find_specifier(src, pos);
      if (f == std::string::npos) break;
      const char quote = src[f];
      const std::size_t end = src.find(quote, f + 1);
      if (end == std::string::npos) break;
      const std::string spec = src.substr(f + 1, end - f - 1);
      const std::string target = (dir / spec).lexically_normal().generic_string();
      out.append(src, pos, f + 1 - pos);
      if (std::filesystem::exists(root_ / target)) {
        out += add(target);
      } else {
        out += spec;  // not a module file (e.g. text in a comment): leave it
      }
      pos = end;
    }
    out.append(src, pos, std::string::npos);
    modules_[key] = std::move(out);
    return key;
  }
  void alias(const std::string& name, const std::string& key) { aliases_[name] = key; }

  std::string import_map() const {
    std::string m = "{\"imports\":{";
    bool first = true;
    const auto entry = [&](const std::string& name, const std::string& key) {
      if (!first) m += ",";
      first = false;
      const std::string& code = modules_.at(key);
      m += json_string(name) + ":\"data:text/javascript;base64," + base64(code.data(), code.size()) + "\"";
    };
    for (const auto& [name, key] : aliases_) entry(name, key);
    for (const auto& [key, code] : modules_) entry(key, key);
    return m + "}}";
  }

 private:
  // Next quote character opening a relative specifier after `from` or `import`.
  static std::size_t find_specifier(const std::string& s, std::size_t pos) {
    for (std::size_t i = s.find_first_of("'\"", pos); i != std::string::npos;
         i = s.find_first_of("'\"", i + 1)) {
      if (s.compare(i + 1, 2, "./") != 0 && s.compare(i + 1, 3, "../") != 0) continue;
      std::size_t j = i;
      while (j > 0 && (s[j - 1] == ' ' || s[j - 1] == '\t')) --j;
      const auto ends_with = [&](std::string_view w) {
        return j >= w.size() && s.compare(j - w.size(), w.size(), w) == 0;
      };
      if (ends_with("from") || ends_with("import")) return i;
    }
    return std::string::npos;
  }
  std::filesystem::path root_;
  std::map<std::string, std::string> modules_;
  std::map<std::string, std::string> aliases_;
};

bool holds_three(const std::filesystem::path& dir) {
  std::error_code ec;
  return std::filesystem::exists(dir / "build" / "three.module.js", ec) &&
         std::filesystem::exists(dir / "examples" / "jsm" / "controls" / "OrbitControls.js", ec);
}

void replace_once(std::string& s, std::string_view what, const std::string& with) {
  const std::size_t i = s.find(what);
  if (i == std::string::npos)
    throw std::logic_error("viewer template lacks the placeholder " + std::string(what));
  s.replace(i, what.size(), with);
}

}  // namespace

std::filesystem::path find_three(const std::optional<std::filesystem::path>& explicit_dir,
                                 const std::filesystem::path& exe_dir) {
  std::vector<std::filesystem::path> tried;
  if (explicit_dir) {
    if (holds_three(*explicit_dir)) return *explicit_dir;
    throw IoError("three.js not found in " + explicit_dir->string() +
                  " (expected build/three.module.js and examples/jsm/)");
  }
  if (const char* env = std::getenv("FEATURELINES_THREE_DIR"); env && *env) tried.emplace_back(env);
  if (!exe_dir.empty()) {
    tried.push_back(exe_dir / "viewer" / "node_modules" / "three");
    tried.push_back(exe_dir / ".." / "share" / "featurelines" / "three");
  }
#ifdef FL_THREE_DIR_DEFAULT
  tried.emplace_back(FL_THREE_DIR_DEFAULT);
#endif
  std::string where;
  for (const auto& d : tried) {
    if (holds_three(d)) return d;
    where += (where.empty() ? "" : ", ") + d.string();
  }
  throw IoError("three.js is not installed (looked in " + where +
                "): run viewer/setup.sh (npm ci in viewer/) or pass --three DIR");
}

std::string viewer_html(const render::RenderScene& s, const ViewerOptions& o) {
  const std::size_t n = s.positions.size() / 3;
  if (s.positions.size() % 3 || s.triangles.size() % 3 || n == 0 || s.triangles.empty())
    throw InvalidInput("view: empty mesh or arrays not a multiple of 3");
  for (std::uint32_t i : s.triangles)
    if (i >= n) throw InvalidInput("view: triangle index " + std::to_string(i) + " out of range");
  const auto check = [n](std::size_t size, const char* what) {
    if (size != 0 && size != n)
      throw InvalidInput(std::string("view: ") + what + " has " + std::to_string(size) +
                         " values for " + std::to_string(n) + " vertices");
  };
  check(s.k1.size(), "k1");
  check(s.k2.size(), "k2");
  check(s.feature.size(), "feature");
  check(s.convexity.size(), "convexity");
  check(s.saliency.size(), "saliency");
  if (!s.face_rgb.empty() && s.face_rgb.size() != s.triangles.size())
    throw InvalidInput("view: face colours have " + std::to_string(s.face_rgb.size() / 3) +
                       " entries for " + std::to_string(s.triangles.size() / 3) + " faces");

  // Positions relative to the bounding-box centre (float precision in the page).
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (std::size_t v = 0; v < n; ++v)
    for (int k = 0; k < 3; ++k) {
      lo[k] = std::min(lo[k], s.positions[3 * v + k]);
      hi[k] = std::max(hi[k], s.positions[3 * v + k]);
    }
  const double c[3] = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
  std::vector<float> pos(3 * n);
  for (std::size_t i = 0; i < 3 * n; ++i) pos[i] = static_cast<float>(s.positions[i] - c[i % 3]);
  std::vector<std::uint32_t> tri(s.triangles.begin(), s.triangles.end());

  // Lines: concatenated points, offsets, and per-line kind / continuity / closed.
  std::vector<float> lp;
  std::vector<std::uint32_t> loff{0};
  std::vector<std::uint8_t> lkind, lc0, lclosed;
  for (const FeatureLine& l : s.lines) {
    for (const auto& p : l.points)
      for (int k = 0; k < 3; ++k) lp.push_back(static_cast<float>(p[k] - c[k]));
    loff.push_back(static_cast<std::uint32_t>(lp.size() / 3));
    lkind.push_back(static_cast<std::uint8_t>(l.kind));
    lc0.push_back(l.c0 ? 1 : 0);
    lclosed.push_back(l.closed ? 1 : 0);
  }

  std::string data = "{";
  char num[96];
  std::snprintf(num, sizeof num, "[%.17g,%.17g,%.17g]", c[0], c[1], c[2]);
  data += "\"title\":" + json_string(o.title) + ",\"up\":\"" + std::string(1, o.up) +
          "\",\"centre\":" + num + ",\"n_vertices\":" + std::to_string(n) +
          ",\"n_faces\":" + std::to_string(tri.size() / 3) + ",\"n_lines\":" +
          std::to_string(s.lines.size());
  std::snprintf(num, sizeof num, "%.17g", surface_lift(s));  // the page caps it at 2 % of the model
  data += std::string(",\"line_lift\":") + num + ",\"buffers\":{";
  bool first = true;
  const auto buffer = [&](const char* name, const std::string& b64) {
    data += std::string(first ? "" : ",") + "\"" + name + "\":\"" + b64 + "\"";
    first = false;
  };
  buffer("positions", base64_of(pos));
  buffer("indices", base64_of(tri));
  const auto fvec = [](std::span<const double> v) { return std::vector<float>(v.begin(), v.end()); };
  if (!s.k1.empty()) buffer("k1", base64_of(fvec(s.k1)));
  if (!s.k2.empty()) buffer("k2", base64_of(fvec(s.k2)));
  if (!s.feature.empty()) buffer("feature", base64(s.feature.data(), s.feature.size()));
  if (!s.convexity.empty()) buffer("convexity", base64(s.convexity.data(), s.convexity.size()));
  if (!s.saliency.empty()) buffer("saliency", base64(s.saliency.data(), s.saliency.size()));
  if (!s.face_rgb.empty()) buffer("face_rgb", base64(s.face_rgb.data(), s.face_rgb.size()));
  buffer("line_points", base64_of(lp));
  buffer("line_offsets", base64_of(loff));
  buffer("line_kind", base64_of(lkind));
  buffer("line_c0", base64_of(lc0));
  buffer("line_closed", base64_of(lclosed));
  data += "}}";

  ModuleSet modules(o.three_dir);
  modules.alias("three", modules.add("build/three.module.js"));
  modules.add("examples/jsm/controls/OrbitControls.js");
  modules.add("examples/jsm/lines/LineSegments2.js");
  modules.add("examples/jsm/lines/LineSegmentsGeometry.js");
  modules.add("examples/jsm/lines/LineMaterial.js");

  std::string html(assets::html);
  replace_once(html, "<!--FL_TITLE-->", o.title.empty() ? "featurelines" : [&] {
    std::string t;
    for (char ch : o.title) t += ch == '<' ? std::string("&lt;") : ch == '&' ? std::string("&amp;") : std::string(1, ch);
    return t;
  }());
  replace_once(html, "<!--FL_IMPORTMAP-->",
               "<script type=\"importmap\">" + modules.import_map() + "</script>");
  replace_once(html, "<!--FL_DATA-->",
               "<script type=\"application/json\" id=\"fl-data\">" + data + "</script>");
  replace_once(html, "<!--FL_SCRIPT-->",
               "<script type=\"module\">\n" + std::string(assets::js) + "\n</script>");
  return html;
}

void write_viewer_html(const render::RenderScene& scene, const ViewerOptions& options,
                       const std::filesystem::path& path) {
  const std::string html = viewer_html(scene, options);
  AtomicFile out(path);
  out.stream().write(html.data(), static_cast<std::streamsize>(html.size()));
  out.commit();
}

}  // namespace fl::viewer
