// quadcage.fit and quadcage.limit_deviation: the limit-surface fit of a cage to a reference
// triangle mesh (fit/limit_fit.h) and the limit surface's two-sided deviation from it
// (fit/limit_deviation.h), with the module's conventions (python/py_convert.h): NumPy in, NumPy
// and dicts out, inputs validated here (quadcage.InputError / quadcage.UsageError), the GIL
// released while the C++ code runs.
#include "python/py_convert.h"

#include "core/errors.h"
#include "core/repair.h"
#include "fit/fit_json.h"
#include "fit/limit_deviation.h"
#include "fit/limit_fit.h"

#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <cmath>
#include <string>

namespace py = pybind11;

namespace qc::python {
namespace {

TriMesh reference_from_py(const py::object& V, const py::object& F) {
  RawMesh raw = raw_mesh_from_py(V, F, "reference");
  py::gil_scoped_release release;
  return build_trimesh(raw);
}

void check_weight(double w, const char* name) {
  if (!std::isfinite(w) || w < 0) throw UsageError(std::string(name) + " must be finite and >= 0");
}

py::object fit_py(const py::object& V, const py::object& faces, const py::object& ref_V, const py::object& ref_F,
                  const py::object& creases, int levels, int iterations, double fairness, double point_weight,
                  double tangent_weight, double reference_weight, bool return_stats) {
  RawMesh cage = raw_mesh_from_py(V, faces, "cage");
  add_creases_from_py(creases, &cage);
  if (levels < 1 || levels > 4) throw UsageError("levels must be in [1,4], got " + std::to_string(levels));
  if (iterations < 0 || iterations > 100) throw UsageError("iterations must be in [0,100]");
  check_weight(fairness, "fairness");
  check_weight(point_weight, "point_weight");
  check_weight(tangent_weight, "tangent_weight");
  check_weight(reference_weight, "reference_weight");
  LimitFitOptions o;
  o.levels = levels;
  o.iterations = iterations;
  o.fairness = fairness;
  o.point_weight = point_weight;
  o.tangent_weight = tangent_weight;
  o.reference_weight = reference_weight;
  const TriMesh M = reference_from_py(ref_V, ref_F);
  LimitFitResult r;
  {
    py::gil_scoped_release release;
    const SurfaceIndex index(M);
    r = fit_limit(cage, index, o);
  }
  py::array_t<double> out = points_to_array(r.points);
  if (!return_stats) return out;
  return py::make_tuple(out, json_to_py(to_json(r.stats)));
}

py::object limit_deviation_py(const py::object& V, const py::object& faces, const py::object& ref_V,
                            const py::object& ref_F, const py::object& creases, int levels, long samples,
                            unsigned long long seed) {
  RawMesh cage = raw_mesh_from_py(V, faces, "cage");
  add_creases_from_py(creases, &cage);
  if (levels < 0 || levels > 6) throw UsageError("levels must be in [0,6], got " + std::to_string(levels));
  if (samples < 0) throw UsageError("samples must be >= 0");
  LimitDeviationOptions o;
  o.levels = levels;
  o.samples = samples;
  o.seed = seed;
  const TriMesh M = reference_from_py(ref_V, ref_F);
  LimitDeviation d;
  {
    py::gil_scoped_release release;
    const SurfaceIndex index(M);
    d = limit_deviation(cage, index, o);
  }
  py::dict out = json_to_py(to_json(d));
  out["max_at"] = py::tuple(out["max_at"]);  // a point: (x, y, z)
  return out;
}

}  // namespace
}  // namespace qc::python

/// Adds fit and limit_deviation to the module (called from python/quadcage_module.cpp).
void register_fit(py::module_& m) {
  using namespace qc::python;
  using namespace pybind11::literals;
  m.def("fit", &fit_py, "V"_a, "faces"_a, "ref_V"_a, "ref_F"_a, "creases"_a = py::none(), py::kw_only(),
        "levels"_a = 1, "iterations"_a = 3, "fairness"_a = 2.5, "point_weight"_a = 0.1, "tangent_weight"_a = 5.0,
        "reference_weight"_a = 6.0, "return_stats"_a = false,
        R"doc(Fit a cage so that its Catmull-Clark limit surface approximates a reference mesh.

V, faces: the cage (polygons; T-vertices detected as by subdivide); ref_V, ref_F: the reference
triangle mesh; creases: [(v0, v1, sharpness), ...] or None. Crease vertices slide along their
crease line, corners stay, T-vertices stay on their long edge. Returns the fitted (n,3) float64
vertices (faces unchanged), or (V, stats dict) with return_stats. Method and weights:
docs/fitting.md.)doc");
  m.def("limit_deviation", &limit_deviation_py, "V"_a, "faces"_a, "ref_V"_a, "ref_F"_a, "creases"_a = py::none(),
        py::kw_only(), "levels"_a = 2, "samples"_a = 200000, "seed"_a = 1,
        R"doc(Two-sided deviation of a cage's level-K limit surface from a reference mesh.

Returns a dict: hausdorff_pct, rms_pct (% of the reference's bounding-box diagonal, the larger
side), the one-sided values, max_at (x, y, z) and max_on ('limit' or 'reference'), flipped_pct,
limit_vertices, limit_faces, levels. The numbers of `quadcage stats CAGE --ref M --limit`.)doc");
}
