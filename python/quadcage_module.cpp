// quadcage Python module: NumPy in, NumPy/lists out, around the C++ pipeline.
//
//   remesh(V, F, ...)            triangle mesh -> quad-dominant cage (remesh/pipeline.h, paper Fig. 4)
//   subdivide(V, faces, ...)     T-vertex-aware Catmull-Clark (subdiv/catmull_clark.h, paper §5)
//   limit(V, faces, ...)         same, at the limit surface with unit normals
//   export_gltf(V, faces, path)  limit surface (+ cage) as .glb/.gltf (export/gltf_writer.h)
//   stats(V, faces, ...)         quality report (core/metrics.h), as a dict
//   read(path) / write(path, ...) mesh files of every CLI format, Cage (python/py_io.h)
//
// Shapes: V is (n, 3) float64 (any real dtype is converted); faces is an (m, k) integer array or
// a sequence of sequences of integers (polygons of any size >= 3), 0-based indices into V.
// Every input is validated here (shape, finite coordinates, integer indices in range, >= 3
// corners) and raises quadcage.InputError (a ValueError) with a one-line message; C++
// qc::InputError -> quadcage.InputError, qc::UsageError -> quadcage.UsageError (ValueError),
// qc::Interrupted -> KeyboardInterrupt, everything else RuntimeError/ValueError (pybind11 rules).
// The GIL is released while the C++ code runs (conversion in and out holds it).
#include "python/py_convert.h"
#include "python/py_io.h"
#include "python/py_progress.h"

#include "export/gltf_writer.h"
#include "export/tessellate.h"
#include "core/errors.h"
#include "core/metrics.h"
#include "remesh/quality_json.h"
#include "remesh/pipeline.h"
#include "core/repair.h"
#include "core/surface_index.h"
#include "subdiv/catmull_clark.h"

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>

namespace py = pybind11;

namespace qc::python {
namespace {

SubdivOptions subdiv_options(int levels, bool limit) {
  if (levels < 0 || levels > 10) throw UsageError("levels must be in [0,10], got " + std::to_string(levels));
  SubdivOptions o;
  o.levels = levels;
  o.limit = limit;
  return o;
}

py::tuple surface_to_py(const SurfaceMesh& s) {
  py::object normals = py::none();
  if (!s.normals.empty()) normals = points_to_array(s.normals);
  return py::make_tuple(points_to_array(s.points), faces_to_list(s.faces), normals);
}

py::object remesh_py(const py::object& V, const py::object& F, int target_faces, double omega,
                     std::optional<int> iterations, bool post, double feature_angle,
                     std::optional<double> feature_scale, std::optional<double> crease_spacing, std::optional<double> corner_spacing, bool pure_quad, bool lattice, bool fit_limit, bool on_surface,
                     int threads, bool return_stats, bool return_cage, const py::object& progress, double progress_interval) {
  RawMesh raw = raw_mesh_from_py(V, F, "remesh");
  RemeshOptions o = remesh_preset(post ? PostMode::Full : PostMode::None);
  if (target_faces < 0) throw UsageError("target_faces must be >= 0, got " + std::to_string(target_faces));
  if (!std::isfinite(omega) || omega < 0) throw UsageError("omega must be finite and >= 0");
  if (iterations && *iterations < 0) throw UsageError("iterations must be >= 0");
  if (!std::isfinite(feature_angle) || feature_angle < 0 || feature_angle > 180)
    throw UsageError("feature_angle must be in [0,180] degrees");
  if (feature_scale && !(std::isfinite(*feature_scale) && *feature_scale >= 0))
    throw UsageError("feature_scale must be finite and >= 0");
  if (crease_spacing && !(std::isfinite(*crease_spacing) && *crease_spacing >= 0))
    throw UsageError("crease_spacing must be finite and >= 0");
  if (corner_spacing && !(std::isfinite(*corner_spacing) && *corner_spacing >= 0))
    throw UsageError("corner_spacing must be finite and >= 0");
  if (threads < 0) throw UsageError("threads must be >= 0");
  o.target_faces = target_faces;
  if (feature_scale) o.isotropic.feature_scale_rel_edge = *feature_scale;
  if (crease_spacing) o.isotropic.min_crease_spacing_rel_edge = *crease_spacing;
  if (corner_spacing) o.isotropic.min_corner_spacing_rel_edge = *corner_spacing;
  o.isotropic.omega_rel_diag = omega;
  if (iterations) o.alignment.iterations = o.lattice_alignment_iterations = *iterations;
  o.reference.features.angle_deg = feature_angle;
  o.threads = threads;
  o.pure_quad = pure_quad;
  o.lattice = lattice;
  o.offset_vertices = !on_surface;
#if __has_include("fit/limit_fit.h")
  o.fit_limit = fit_limit;  // the pipeline's last stage (fit/limit_fit.h)
#else
  if (fit_limit) throw UsageError("fit_limit: this build has no limit fitting");
#endif
  if (!progress.is_none() && !PyCallable_Check(progress.ptr())) throw UsageError("progress must be callable or None");
  if (!std::isfinite(progress_interval) || progress_interval < 0) throw UsageError("progress_interval must be >= 0");
  std::optional<PyProgress> hook;
  if (!progress.is_none()) hook.emplace(progress, progress_interval);

  RawMesh cage;
  nlohmann::json report;
  try {
    py::gil_scoped_release release;
    const TriMesh M = build_trimesh(raw);
    RemeshResult r = remesh(M, o, hook ? &*hook : nullptr);
    cage = to_raw_mesh(r.cage);
    cage.tags = r.tags;
    if (return_stats || return_cage) report = to_json(r, o);
  } catch (const Interrupted&) {
    if (hook) hook->rethrow_callback_error();
    throw;
  }
  if (return_cage) return make_cage(cage, json_to_py(report));
  py::array_t<double> Vout = points_to_array(cage.points);
  py::list faces = faces_to_list(cage.faces);
  if (!return_stats) return py::make_tuple(Vout, faces);
  py::dict d = json_to_py(report);
  d["creases"] = creases_to_list(cage.tags);
  return py::make_tuple(Vout, faces, d);
}

py::tuple subdivide_py(const py::object& V, const py::object& faces, int levels, bool limit,
                       const py::object& creases) {
  RawMesh cage = raw_mesh_from_py(V, faces, "subdivide");
  add_creases_from_py(creases, &cage);
  const SubdivOptions o = subdiv_options(levels, limit);
  SurfaceMesh s;
  {
    py::gil_scoped_release release;
    s = subdivide(cage, o);
  }
  return surface_to_py(s);
}

py::dict export_gltf_py(const py::object& V, const py::object& faces, const std::string& path, int levels,
                        bool cage, const py::object& creases, double scale) {
  RawMesh raw = raw_mesh_from_py(V, faces, "export_gltf");
  add_creases_from_py(creases, &raw);
  const SubdivOptions o = subdiv_options(levels, true);
  gltf::GltfOptions go;
  if (!std::isfinite(scale) || scale <= 0) throw UsageError("scale must be finite and > 0");
  go.scale = scale;
  gltf::GltfWriteStats ws;
  gltf::TessellateStats ts;
  {
    py::gil_scoped_release release;
    const SurfaceMesh s = subdivide(raw, o);
    gltf::TessellateResult t = gltf::tessellate(s);
    ts = t.stats;
    ws = gltf::write_gltf(path, t.mesh, go, cage ? &raw : nullptr);
  }
  py::dict d;
  d["vertices"] = ws.vertices;
  d["triangles"] = ws.triangles;
  d["index_bits"] = ws.index_bits;
  d["cage_vertices"] = ws.cage_vertices;
  d["cage_edges"] = ws.cage_edges;
  d["cage_polygons"] = ws.cage_polygons;
  d["buffer_bytes"] = ws.buffer_bytes;
  d["bad_triangles"] = ts.bad_triangles;
  d["bin_path"] = ws.bin_path.string();
  return d;
}

py::dict stats_py(const py::object& V, const py::object& faces, const py::object& ref_V, const py::object& ref_F,
                  long samples, std::uint64_t seed, int threads) {
  RawMesh mesh = raw_mesh_from_py(V, faces, "stats");
  const bool has_ref = !ref_V.is_none() || !ref_F.is_none();
  if (has_ref && (ref_V.is_none() || ref_F.is_none()))
    throw UsageError("stats: give both ref_V and ref_F, or neither");
  RawMesh ref;
  if (has_ref) ref = raw_mesh_from_py(ref_V, ref_F, "stats (reference)");
  if (samples < 0) throw UsageError("samples must be >= 0");
  if (threads < 0) throw UsageError("threads must be >= 0");
  QualityOptions o;
  o.samples = samples;
  o.seed = seed;
  o.threads = threads;
  nlohmann::json j;
  {
    py::gil_scoped_release release;
    QualityReport report = compute_quality(mesh, o);
    if (has_ref) {
      const TriMesh ref_mesh = build_trimesh(ref);
      const SurfaceIndex index(ref_mesh);
      compare_to_reference(mesh, index, &report, o);
    }
    j = to_json(report);
  }
  return json_to_py(j);
}

constexpr const char* kRemeshDoc = R"doc(Remesh a triangle mesh into a feature-aligned quad-dominant cage (paper Fig. 4).

V: (n,3) float64 vertices; F: (m,3) int triangles (polygons are triangulated). The input is
repaired like files are (core/repair.h).
- target_faces: requested output face count (0 = the isotropic stage's own resolution);
- omega: weight of the isotropic stage's alignment term (§3.2, Eq. 1);
- iterations: alignment iterations (None = 10 after lattice snapping, 50 without; 70 with
  post=False);
- post: run the §3.4.1/§3.4.2 post-processing;
- feature_angle: dihedral angle (degrees) of feature edges;
- feature_scale: the dihedral test looks this many target edge lengths around an edge (None = 1
  on noisy inputs, 2 (h - e) / h on clean ones that are no machined part, h the target edge and e
  the input's mean edge, else 0, the two incident triangles; docs/field.md);
- crease_spacing: creases running closer together than this many target edge lengths count as
  one, the stronger stays (None = 0.5 on noisy inputs and machined parts, else 0; docs/field.md);
- corner_spacing: turns of a feature curve closer together than this many target edge lengths
  make one corner, the sharpest (None = 0.5 on machined parts, else 0, every turn);
- pure_quad: split every face into quads at the end (--pure-quad; target_faces counts the quads);
- lattice: snap the isotropic mesh onto the lattice of a position field before the alignment
  (False = --no-lattice, the paper's route; docs/lattice.md);
- fit_limit: fit the cage so that its Catmull-Clark limit surface approximates the input
  (--fit-limit; UsageError in a build without limit fitting);
- on_surface: keep the cage's vertices on the input (--on-surface; by default the free vertices
  end half their faces' sag off it, so that the cage straddles the surface);
- threads: threads of the cross field, the lattice, the alignment and the post-processing
  (0 = hardware; the result does not depend on it);
- progress: callable(stage: str, done: int, total: int) called at every stage and at most every
  progress_interval seconds (total 0 = unknown); returning False cancels the run, which raises
  KeyboardInterrupt (an exception raised by the callback is re-raised instead).

Returns (V_out (k,3) float64, faces list of lists of int), plus a stats dict (the --report JSON
with an extra "creases": [(v0, v1, sharpness), ...]) when return_stats=True. With
return_cage=True returns a quadcage.Cage instead: .V, .faces (an (m,4)/(m,3) int64 array when
uniform, else a list of lists), .creases, .t_vertices, .report (the --report JSON as a dict).
Releases the GIL while the pipeline runs.)doc";

}  // namespace
}  // namespace qc::python

PYBIND11_MODULE(quadcage, m) {
  using namespace qc::python;
  m.doc() =
      "quadcage: triangle mesh -> feature-aligned quad-dominant cage (Lai, Kobbelt & Hu 2010) -> "
      "T-vertex-aware Catmull-Clark -> glTF. See docs/python.md.";
  m.attr("__version__") = QC_VERSION;

  // Leaked on purpose: a static py::object would be released after the interpreter is finalized.
  static auto* input_error = new py::exception<qc::InputError>(m, "InputError", PyExc_ValueError);
  static auto* usage_error = new py::exception<qc::UsageError>(m, "UsageError", PyExc_ValueError);
  input_error->doc() = "Bad input data (shape, NaN/Inf, index out of range, unusable mesh). A ValueError.";
  usage_error->doc() = "Invalid option value. A ValueError.";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const qc::InputError& e) {
      PyErr_SetString(input_error->ptr(), e.what());
    } catch (const qc::UsageError& e) {
      PyErr_SetString(usage_error->ptr(), e.what());
    } catch (const qc::Interrupted&) {
      PyErr_SetString(PyExc_KeyboardInterrupt, "interrupted");
    }
  });

  using namespace pybind11::literals;
  register_io(m);
  m.def("remesh", &remesh_py, "V"_a, "F"_a, py::kw_only(), "target_faces"_a = 0, "omega"_a = 0.0,
        "iterations"_a = py::none(), "post"_a = true, "feature_angle"_a = 35.0,
        "feature_scale"_a = py::none(), "crease_spacing"_a = py::none(), "corner_spacing"_a = py::none(), "pure_quad"_a = false, "lattice"_a = true, "fit_limit"_a = false, "on_surface"_a = false, "threads"_a = 1,
        "return_stats"_a = false,
        "return_cage"_a = false, "progress"_a = py::none(), "progress_interval"_a = 0.1, kRemeshDoc);
  m.def("subdivide", &subdivide_py, "V"_a, "faces"_a, py::kw_only(), "levels"_a = 1, "limit"_a = false,
        "creases"_a = py::none(),
        R"doc(Uniform T-vertex-aware Catmull-Clark subdivision (OpenSubdiv Catmark rules, paper §5).

V: (n,3); faces: polygons (list of lists or (m,k) int array); levels: 0..10; limit: move the
points to the limit surface; creases: optional [(v0, v1, sharpness), ...] (10 = infinitely sharp).
Returns (V (k,3) float64, faces list of lists, normals (k,3) unit or None when limit=False).)doc");
  m.def(
      "limit",
      [](const py::object& V, const py::object& faces, int levels, const py::object& creases) {
        return subdivide_py(V, faces, levels, true, creases);
      },
      "V"_a, "faces"_a, py::kw_only(), "levels"_a = 2, "creases"_a = py::none(),
      "subdivide(V, faces, levels=levels, limit=True): limit positions and unit limit normals.");
  m.def("export_gltf", &export_gltf_py, "V"_a, "faces"_a, "path"_a, py::kw_only(), "levels"_a = 2,
        "cage"_a = false, "creases"_a = py::none(), "scale"_a = 1.0,
        R"doc(Write the limit surface of the cage (V, faces) after `levels` refinements to path
(.glb or .gltf), tessellated conformingly; cage=True adds the control cage as a second node.
Returns a dict of write statistics (vertices, triangles, ...). Output is atomic.)doc");
  m.def("stats", &stats_py, "V"_a, "faces"_a, "ref_V"_a = py::none(), "ref_F"_a = py::none(), py::kw_only(),
        "samples"_a = 200000L, "seed"_a = 1, "threads"_a = 0,
        R"doc(Quality report of a polygon mesh (core/metrics.h, docs/metrics.md) as a dict:
vertices, faces, quads, triangles, ngons, quad_pct, angle_dev_deg, t_vertices, irregular_pct, genus, ...
With ref_V/ref_F (a triangle mesh) also hausdorff_pct, rms_pct, flipped_pct (samples per surface).
NaN values are None.)doc");
  void register_fit(pybind11::module_&); register_fit(m);  // python/py_fit.cpp
}
