// Conversions between Python/NumPy objects and quadcage's C++ types, with the input validation of
// the module (python/quadcage_module.cpp). Call with the GIL held.
#pragma once

#include "core/raw_mesh.h"

#include <nlohmann/json.hpp>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <string>
#include <vector>

namespace qc::python {

/// V: (n,3) array-like of reals (converted to float64), all finite, at least one row. Throws
/// qc::InputError "<what>: ..." otherwise.
std::vector<Vec3d> points_from_py(const pybind11::object& V, const std::string& what);

/// V: (n,3) array-like of reals (converted to float64), all finite; faces: (m,k) integer array or
/// a sequence of sequences of integers, each face >= 3 corners, indices in [0, n). At least one
/// vertex and one face. Throws qc::InputError "<what>: ..." otherwise.
RawMesh raw_mesh_from_py(const pybind11::object& V, const pybind11::object& faces, const std::string& what);

/// Optional creases [(v0, v1, sharpness), ...] (None = none) appended to mesh->tags.creases;
/// indices must be in range, sharpness finite and >= 0. Throws qc::InputError.
void add_creases_from_py(const pybind11::object& creases, RawMesh* mesh);

pybind11::array_t<double> points_to_array(const std::vector<Vec3d>& points);  // (n,3) float64
pybind11::list faces_to_list(const std::vector<std::vector<int>>& faces);     // list of lists of int
pybind11::list creases_to_list(const MeshTags& tags);                         // [[v0, v1, s], ...]

/// nlohmann::json -> Python object through json text (NaN was already turned into null by the
/// producers; json.loads gives None for it).
pybind11::object json_to_py(const nlohmann::json& j);

}  // namespace qc::python
