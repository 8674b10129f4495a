// featurelines._core: the pybind11 layer over the C++ library. The Python package
// (python/featurelines/__init__.py) adds the argument handling that is easier in Python (mesh
// objects, paths, keywords); everything that computes is here, with the GIL released.
//
// Arrays out are views of the C++ result (no copies), read-only, kept alive by the Result.
// Errors: InvalidInput -> ValueError, IoError -> OSError, Cancelled -> KeyboardInterrupt, with
// the CLI's one-line messages.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <chrono>
#include <csignal>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "featurelines/cancel.h"
#include "featurelines/errors.h"
#include "featurelines/evaluate.h"
#include "featurelines/generate.h"
#include "featurelines/io.h"
#include "featurelines/lines.h"
#include "featurelines/mesh.h"
#include "featurelines/parameters.h"
#include "featurelines/pipeline.h"

namespace py = pybind11;

namespace fl::python {
namespace {

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

// --- Ctrl-C --------------------------------------------------------------------------------
// Python's own SIGINT handler only sets a flag that the interpreter reads between bytecodes,
// which never run while the GIL is released inside a long C++ call. For the duration of a call
// our handler asks the library to cancel (fl::request_cancel(), async-signal-safe); the first
// call to enter installs it and the last to leave puts Python's back. A cancelled run raises
// KeyboardInterrupt. The cancel flag is process-wide: a Ctrl-C stops every call in flight.
extern "C" void on_interrupt(int) { fl::request_cancel(); }

class InterruptScope {
 public:
  InterruptScope() {
    std::lock_guard lock(mutex());
    if (depth()++ == 0) {
      struct sigaction action {};
      action.sa_handler = on_interrupt;
      sigemptyset(&action.sa_mask);
      sigaction(SIGINT, &action, &saved());
    }
  }
  ~InterruptScope() {
    std::lock_guard lock(mutex());
    if (--depth() == 0) {
      sigaction(SIGINT, &saved(), nullptr);
      fl::reset_cancel();
    }
  }
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static int& depth() {
    static int d = 0;
    return d;
  }
  static struct sigaction& saved() {
    static struct sigaction s {};
    return s;
  }
};

// Runs fn without the GIL and with Ctrl-C cancelling it.
template <class Fn>
auto run_released(Fn&& fn) {
  InterruptScope interrupts;
  py::gil_scoped_release release;
  return fn();
}

// --- arrays ------------------------------------------------------------------------------
template <class T>
py::array view(const T* data, std::vector<py::ssize_t> shape, py::handle owner) {
  py::array a(py::dtype::of<T>(), std::move(shape), {}, data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// A vector moved into a capsule that the array owns: returned arrays without a copy.
template <class T>
py::array owning(std::vector<T>&& v, std::vector<py::ssize_t> shape) {
  auto* heap = new std::vector<T>(std::move(v));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array(py::dtype::of<T>(), std::move(shape), {}, heap->data(), owner);
}

std::vector<double> positions_of(const py::array& vertices) {
  if (vertices.ndim() != 2 || vertices.shape(1) != 3)
    throw InvalidInput("vertices must be an (n, 3) array");
  const auto v = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(vertices);
  if (!v) throw InvalidInput("vertices must be numeric");
  return std::vector<double>(v.data(), v.data() + v.size());
}

std::vector<std::uint32_t> triangles_of(const py::array& faces, std::size_t n_vertices) {
  if (faces.ndim() != 2 || faces.shape(1) != 3) throw InvalidInput("faces must be an (m, 3) array");
  const char kind = faces.dtype().kind();
  if (kind != 'i' && kind != 'u') throw InvalidInput("faces must be an integer array");
  const auto f = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(faces);
  std::vector<std::uint32_t> out(static_cast<std::size_t>(f.size()));
  const std::int64_t* d = f.data();
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (d[i] < 0 || static_cast<std::uint64_t>(d[i]) >= n_vertices)
      throw InvalidInput("face " + std::to_string(i / 3) + ": vertex index " + std::to_string(d[i]) +
                         " out of range (" + std::to_string(n_vertices) + " vertices)");
    out[i] = static_cast<std::uint32_t>(d[i]);
  }
  return out;
}

// --- Result ------------------------------------------------------------------------------
struct Result {
  TriMesh mesh;
  ExtractParams params;
  ExtractResult result;
  RunInfo info;
};

py::object parameter_value(const ParameterInfo& p, double v) {
  if (p.type == ParameterType::boolean) return py::bool_(v != 0.0);
  if (p.type == ParameterType::integer) return py::int_(static_cast<long>(v));
  return py::float_(v);
}

// As lines.json's "parameters": the segmentation's only when the run segmented.
py::dict params_dict(const ExtractParams& params) {
  py::dict d;
  for (const ParameterInfo& p : parameters())
    if (p.dumped && (params.segment || !is_segmentation_parameter(p)))
      d[py::str(std::string(p.name))] = parameter_value(p, p.get(params));
  return d;
}

// --mode resolved on the mesh (auto estimates the noise), as `featurelines extract` does.
std::unique_ptr<Result> run_extract(std::unique_ptr<Result> r, const std::string& mode,
                                    const ParameterOverrides& overrides, bool segment) {
  ModeChoice choice;
  const auto t0 = std::chrono::steady_clock::now();
  r->params = resolve_params(mode, r->mesh, overrides, &choice);
  r->params.segment = segment;
  if (mode == "auto") r->info.extra_timings_ms.emplace_back("noise_estimate", ms_since(t0));
  r->info.mode = run_info_mode(choice);
  r->result = extract(r->mesh, r->params);
  return r;
}

std::unique_ptr<Result> extract_arrays(const py::array& vertices, const py::array& faces,
                                       const std::string& mode, const ParameterOverrides& overrides,
                                       bool segment) {
  auto r = std::make_unique<Result>();
  make_params(mode, overrides);  // a bad mode, name or value fails before any work
  std::vector<double> positions = positions_of(vertices);
  std::vector<std::uint32_t> triangles = triangles_of(faces, positions.size() / 3);
  r->info.input = "<array>";
  return run_released([&] {
    const auto t0 = std::chrono::steady_clock::now();
    r->mesh = build_mesh(std::move(positions), std::move(triangles));
    r->info.extra_timings_ms.emplace_back("adjacency", ms_since(t0));
    r->info.warnings = mesh_warnings(r->mesh.report);
    return run_extract(std::move(r), mode, overrides, segment);
  });
}

// What `featurelines extract PATH` does before writing, so that Result.write() gives its files.
std::unique_ptr<Result> extract_path(const std::string& path, const std::string& mode,
                                     const ParameterOverrides& overrides, bool segment) {
  auto r = std::make_unique<Result>();
  make_params(mode, overrides);  // a bad mode, name or value fails before any work
  r->info.input = path;
  return run_released([&] {
    auto t0 = std::chrono::steady_clock::now();
    MeshData data = read_mesh(path);
    r->info.extra_timings_ms.emplace_back("read", ms_since(t0));
    r->info.warnings = data.report.warnings;
    throw_if_cancelled();
    t0 = std::chrono::steady_clock::now();
    try {
      r->mesh = build_mesh(std::move(data.positions), std::move(data.triangles));
    } catch (const InvalidInput& e) {
      throw InvalidInput(path + ": " + e.what());  // as the CLI: every input error names its file
    }
    r->info.extra_timings_ms.emplace_back("adjacency", ms_since(t0));
    for (auto& w : mesh_warnings(r->mesh.report)) r->info.warnings.push_back(std::move(w));
    return run_extract(std::move(r), mode, overrides, segment);
  });
}

py::tuple read_mesh_arrays(const std::string& path) {
  MeshData data = run_released([&] { return read_mesh(path); });
  const auto nv = static_cast<py::ssize_t>(data.positions.size() / 3);
  const auto nf = static_cast<py::ssize_t>(data.triangles.size() / 3);
  return py::make_tuple(owning(std::move(data.positions), {nv, 3}),
                        owning(std::move(data.triangles), {nf, 3}));
}

py::array line_points(const FeatureLine& l, py::handle owner) {
  static_assert(sizeof(Eigen::Vector3d) == 3 * sizeof(double));
  return view(l.points.empty() ? nullptr : l.points[0].data(),
              {static_cast<py::ssize_t>(l.points.size()), 3}, owner);
}

std::vector<FeatureLine> lines_from(const py::object& o) {
  if (py::isinstance<py::str>(o) || py::hasattr(o, "__fspath__"))
    return read_lines_json(py::str(py::module_::import("os").attr("fspath")(o)).cast<std::string>());
  if (py::isinstance<Result>(o)) return o.cast<const Result&>().result.tracing.lines;
  return o.cast<std::vector<FeatureLine>>();
}

}  // namespace
}  // namespace fl::python

PYBIND11_MODULE(_core, m) {
  using namespace fl;
  using namespace fl::python;
  m.doc() = "featurelines C++ core (use the featurelines package, not this module)";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const Cancelled&) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
    } catch (const InvalidInput& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const IoError& e) {
      PyErr_SetString(PyExc_OSError, e.what());
    }
  });

  py::class_<FeatureLine>(m, "Line", "One feature line: a polyline on the surface.")
      .def(py::init<>())
      .def_readonly("id", &FeatureLine::id, "Index of the line in the result")
      .def_property_readonly(
          "points", [](py::object self) { return line_points(self.cast<const FeatureLine&>(), self); },
          "(k, 3) float64 points (read-only view)")
      .def_property_readonly("continuity", [](const FeatureLine& l) { return l.c0 ? "C0" : "C1"; },
                             "'C0' (sharp edge) or 'C1' (everything else)")
      .def_property_readonly("kind", [](const FeatureLine& l) { return to_string(l.kind); },
                             "'convex', 'concave' or 'inflection'")
      .def_property_readonly("cause", [](const FeatureLine& l) { return to_string(l.cause); },
                             "Dominant condition: 'sharp', 'gap', 'orthogonal' or 'sign'")
      .def_readonly("closed", &FeatureLine::closed, "The last point joins the first")
      .def_property_readonly("length", &polyline_length, "Length including the closing segment")
      .def("__repr__", [](const FeatureLine& l) {
        return "<featurelines.Line " + std::to_string(l.id) + " " + (l.c0 ? "C0 " : "C1 ") +
               to_string(l.kind) + " " + to_string(l.cause) + ", " + std::to_string(l.points.size()) +
               " points" + (l.closed ? ", closed>" : ">");
      });

  py::class_<Result>(m, "Result", "What extract() computed, per vertex in input order.")
      .def_property_readonly("n_vertices", [](const Result& r) { return r.mesh.n_vertices(); },
                             "Number of vertices (the rows of the per-vertex arrays)")
      .def_property_readonly("n_faces", [](const Result& r) { return r.mesh.n_faces(); },
                             "Number of triangles after cleaning")
      .def_property_readonly("mean_edge_length", [](const Result& r) { return r.mesh.mean_edge_length; },
                             "Mean edge length, the unit of the length parameters")
      .def_property_readonly(
          "vertices",
          [](py::object self) {
            const Result& r = self.cast<const Result&>();
            return view(r.mesh.positions.data(), {py::ssize_t(r.mesh.n_vertices()), 3}, self);
          },
          "(n, 3) float64 positions")
      .def_property_readonly(
          "faces",
          [](py::object self) {
            const Result& r = self.cast<const Result&>();
            return view(r.mesh.triangles.data(), {py::ssize_t(r.mesh.n_faces()), 3}, self);
          },
          "(m, 3) uint32 triangles after cleaning (degenerate and duplicate faces dropped)")
#define FL_VEC3(NAME, FIELD, DOC)                                                         \
  def_property_readonly(                                                                  \
      NAME,                                                                               \
      [](py::object self) {                                                               \
        const Result& r = self.cast<const Result&>();                                     \
        return view(r.result.FIELD.data(), {py::ssize_t(r.mesh.n_vertices()), 3}, self); \
      },                                                                                  \
      DOC)
#define FL_VEC1(NAME, FIELD, TYPE, DOC)                                                    \
  def_property_readonly(                                                                   \
      NAME,                                                                                \
      [](py::object self) {                                                                \
        const Result& r = self.cast<const Result&>();                                      \
        return view(reinterpret_cast<const TYPE*>(r.result.FIELD.data()),                  \
                    {py::ssize_t(r.mesh.n_vertices())}, self);                             \
      },                                                                                   \
      DOC)
      .FL_VEC3("normals", frames.e1, "(n, 3) float64 normals (the tensor's E1)")
      .FL_VEC1("k1", curvature.k1, double, "(n,) float64 principal curvature of larger magnitude (+ = convex)")
      .FL_VEC1("k2", curvature.k2, double, "(n,) float64 other principal curvature")
      .FL_VEC3("d1", curvature.d1, "(n, 3) float64 direction of k1 (E2 at creases)")
      .FL_VEC3("d2", curvature.d2, "(n, 3) float64 direction of k2 (E3, the crease tangent, at creases)")
      .FL_VEC1("saliency", saliency, std::uint8_t, "(n,) uint8: 0 surface, 1 crease, 2 corner")
      .FL_VEC1("feature", detection.feature, std::uint8_t, "(n,) uint8 bits: 1 C0, 2 C1, 4 C2, 8 C3")
      .FL_VEC1("convexity", detection.convexity, std::int8_t, "(n,) int8: +1 convex, -1 concave, 0 flat")
#undef FL_VEC1
#undef FL_VEC3
      .def_property_readonly(
          "lines",
          [](py::object self) {
            const Result& r = self.cast<const Result&>();
            py::list out;
            // Each Line is a reference into the result, kept alive by it.
            for (const FeatureLine& l : r.result.tracing.lines)
              out.append(py::cast(&l, py::return_value_policy::reference_internal, self));
            return out;
          },
          "The feature lines (list of Line)")
      .def_property_readonly(
          "timings_ms",
          [](const Result& r) {
            py::dict d;
            for (const auto& [name, ms] : r.info.extra_timings_ms) d[py::str(name)] = ms;
            for (const auto& [name, ms] : r.result.timings_ms) d[py::str(name)] = ms;
            return d;
          },
          "Wall time of each stage in milliseconds, in run order")
      .def_property_readonly(
          "regions",
          [](const Result& r) -> py::object {
            if (!r.params.segment) return py::none();
            // The regions.json document (docs/formats.md), face_region as an (m,) int32 array.
            const SegmentationResult& seg = r.result.segmentation;
            py::dict d = py::module_::import("json").attr("loads")(
                regions_json_string(seg, r.mesh, r.params.segmentation, r.info.input));
            std::vector<std::int32_t> fr = seg.face_region;
            const auto nf = static_cast<py::ssize_t>(fr.size());
            d["face_region"] = owning(std::move(fr), {nf});
            return d;
          },
          "With extract(..., segment=True): the regions as in STEM.regions.json (dict: 'regions' "
          "list with type, params, rms, area, faces, neighbours, fillet, chamfer; 'face_region' "
          "(m,) int32 array); None otherwise")
      .def_property_readonly("params", [](const Result& r) { return params_dict(r.params); },
                             "Every parameter of the run, the segmentation's only with segment=True (lines.json's "
                             "\"parameters\")")
      .def_property_readonly(
          "mode",
          [](const Result& r) {
            const RunInfo::Mode& m = r.info.mode;
            py::dict d;
            d["requested"] = m.requested;
            d["path"] = m.path;
            d["noise_estimate"] = m.estimated ? py::object(py::float_(m.noise_estimate)) : py::none();
            d["smoothing_iterations"] = m.smoothing_iterations;
            d["ring"] = m.ring;
            return d;
          },
          "What mode chose (lines.json's \"mode\"): requested, path, noise_estimate, "
          "smoothing_iterations, ring")
      .def_property_readonly("warnings", [](const Result& r) { return r.info.warnings; },
                             "The reader's and the mesh checks' warnings, as in lines.json")
      .def_property_readonly(
          "counts",
          [](const Result& r) {
            const DetectionResult& d = r.result.detection;
            py::dict c;
            c["surface"] = r.result.n_surface, c["crease"] = r.result.n_crease,
            c["corner"] = r.result.n_corner;
            c["points"] = d.n_points, c["C0"] = d.n_sharp, c["C1"] = d.n_gap;
            c["C2"] = d.n_orthogonal, c["C3"] = d.n_sign, c["filtered_out"] = d.n_filtered_out;
            c["lines"] = r.result.tracing.lines.size();
            return c;
          },
          "Saliency classes, points per condition and lines, as in lines.json")
      .def(
          "write",
          [](const Result& r, const std::filesystem::path& outdir, const std::string& stem,
             const std::string& colors, bool ascii) {
            if (colors != "kinds" && colors != "c0c1" && colors != "regions")
              throw InvalidInput("colors must be 'kinds', 'c0c1' or 'regions', got '" + colors + "'");
            if (colors == "regions" && !r.params.segment)
              throw InvalidInput("colors='regions' needs extract(..., segment=True)");
            OutputOptions o;
            o.colours = colors == "c0c1"      ? ColourScheme::c0c1
                        : colors == "regions" ? ColourScheme::regions
                                              : ColourScheme::kinds;
            o.ascii = ascii;
            RunInfo info = r.info;  // write_outputs() adds the write timing to its copy
            run_released([&] { write_outputs(outdir, stem, r.mesh, r.result, r.params, info, o); });
          },
          py::arg("outdir"), py::arg("stem"), py::arg("colors") = "kinds", py::arg("ascii") = false,
          "Writes OUTDIR/STEM.vertices.ply, STEM.lines.obj and STEM.lines.json (and "
          "STEM.regions.json when segmented) exactly as `featurelines extract` does (each atomic).")
      .def("__repr__", [](const Result& r) {
        return "<featurelines.Result " + std::to_string(r.mesh.n_vertices()) + " vertices, " +
               std::to_string(r.result.tracing.lines.size()) + " lines>";
      });

  m.def("extract_arrays", &extract_arrays, py::arg("vertices"), py::arg("faces"), py::arg("mode"),
        py::arg("overrides"), py::arg("segment") = false);
  m.def("extract_path", &extract_path, py::arg("path"), py::arg("mode"), py::arg("overrides"),
        py::arg("segment") = false);
  m.def("read_mesh", &read_mesh_arrays, py::arg("path"));
  m.def("write_mesh", [](const std::string& path, const py::array& vertices, const py::array& faces) {
    std::vector<double> p = positions_of(vertices);
    std::vector<std::uint32_t> t = triangles_of(faces, p.size() / 3);
    run_released([&] { write_mesh(path, p, t); });
  }, py::arg("path"), py::arg("vertices"), py::arg("faces"));
  m.def("parameters", [] {
    py::list out;
    for (const ParameterInfo& p : parameters()) {
      py::dict d;
      d["name"] = std::string(p.name);
      d["flag"] = p.flag_name();
      d["type"] = p.type == ParameterType::boolean ? "bool" : p.type == ParameterType::integer ? "int" : "float";
      d["min"] = p.min, d["max"] = p.max, d["min_open"] = p.min_open, d["max_open"] = p.max_open;
      d["meaning"] = std::string(p.meaning);
      d["default"] = parameter_value(p, p.get(ExtractParams{}));
      d["noisy_default"] = parameter_value(p, p.get(ExtractParams::noisy()));
      d["recorded"] = p.dumped;
      d["segmentation"] = is_segmentation_parameter(p);
      out.append(d);
    }
    return out;
  });
  m.def("modes", [] {
    std::vector<std::string> out;
    for (const ModeInfo& mode : modes()) out.emplace_back(mode.name);
    return out;
  });
  m.def("evaluate_json", [](const py::object& truth, const py::object& lines, double mean_edge_length,
                            double tau) {
    std::vector<FeatureLine> t, l;
    double e = mean_edge_length;
    if (py::isinstance<py::str>(truth) || py::hasattr(truth, "__fspath__")) {
      const TruthFile tf = read_truth_json(py::str(py::module_::import("os").attr("fspath")(truth)).cast<std::string>());
      t = tf.curves;
      if (!(e > 0)) e = tf.mean_edge_length;
    } else {
      t = truth.cast<std::vector<FeatureLine>>();
    }
    if (py::isinstance<Result>(lines) && !(e > 0)) e = lines.cast<const Result&>().mesh.mean_edge_length;
    l = lines_from(lines);
    if (!(e > 0)) throw InvalidInput("no mean edge length: pass mean_edge_length");
    EvaluateParams p;
    p.tau = tau;
    return evaluation_json(run_released([&] { return evaluate_lines(t, l, e, p); }));
  }, py::arg("truth"), py::arg("lines"), py::arg("mean_edge_length"), py::arg("tau"));
  m.def("generate", [](const std::string& shape, double resolution, const std::string& tess,
                       double noise, std::uint64_t seed, bool inside_out, const std::string& truth) {
    GeneratedMesh g = run_released([&] {
      GeneratedMesh out;
      if (shape == "torus") {
        out = generate_torus();
      } else if (shape == "sphere") {
        out = generate_sphere(1.0, 4);
      } else {
        PartParams p;
        p.tess = tessellation_from_string(tess);
        p.resolution = resolution;
        p.seed = seed;
        out = generate_part(shape, p);
      }
      if (inside_out) flip_orientation(out);
      if (!(noise >= 0.0 && noise <= 10.0)) throw InvalidInput("noise must be in [0, 10]");
      // The same noise seed as `featurelines generate`, so that both give the same mesh.
      add_noise(out, noise, seed ^ 0x9e3779b97f4a7c15ull);
      return out;
    });
    if (!truth.empty()) write_truth_json(truth, truth_file(g, "featurelines.generate(" + shape + ")"));
    const auto nv = static_cast<py::ssize_t>(g.n_vertices()), nf = static_cast<py::ssize_t>(g.n_faces());
    py::list curves;
    for (const FeatureLine& l : g.truth) curves.append(py::cast(l));
    return py::make_tuple(owning(std::move(g.positions), {nv, 3}), owning(std::move(g.triangles), {nf, 3}),
                          curves, g.mean_edge_length);
  }, py::arg("shape"), py::arg("resolution"), py::arg("tess"), py::arg("noise"), py::arg("seed"),
     py::arg("inside_out"), py::arg("truth"));
  m.attr("__version__") = FL_VERSION;
}
