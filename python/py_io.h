// Mesh files and cages for the Python module: quadcage.read / quadcage.write (every format the
// CLI reads / writes, through core/io.h and export/), the quadcage.Cage result object, and the
// face-list convention shared by read() and Cage. Call with the GIL held.
//
// Faces returned to Python: an (m, 4) int64 array when every face is a quad, (m, 3) when every
// face is a triangle, else a list of lists of int (polygons of mixed sizes).
#pragma once

#include "core/raw_mesh.h"

#include <pybind11/pybind11.h>

namespace qc::python {

/// Faces as an (m, k) int64 array when all have k corners (k = 3 or 4), else a list of lists.
pybind11::object faces_to_py(const std::vector<std::vector<int>>& faces);

/// A cage with everything a caller needs to write or subdivide it (quadcage.Cage).
struct CageResult {
  pybind11::object V;           // (n, 3) float64
  pybind11::object faces;       // faces_to_py
  pybind11::list creases;       // [(v0, v1, sharpness), ...]
  pybind11::list t_vertices;    // vertex indices tagged `t tvertex`
  pybind11::object report;      // dict (remesh report) or None
};

/// Builds the Cage object of a mesh and its tags (report: None or a dict).
pybind11::object make_cage(const RawMesh& mesh, pybind11::object report);

/// Registers read, write and the Cage class on the module.
void register_io(pybind11::module_& m);

}  // namespace qc::python
