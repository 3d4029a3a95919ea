#include "python/py_convert.h"

#include "core/errors.h"

#include <cmath>
#include <limits>

namespace py = pybind11;

namespace qc::python {
namespace {

[[noreturn]] void fail(const std::string& what, const std::string& msg) { throw InputError(what + ": " + msg); }

std::string shape_string(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    if (i) s.append(", ");
    s.append(std::to_string(a.shape(i)));
  }
  if (a.ndim() == 1) s += ",";
  return s + ")";
}

/// A Python integer (int, numpy integer, anything with __index__; not bool/float) as long long.
long long to_index(const py::handle& h, const std::string& what, std::size_t face, std::size_t corner) {
  if (PyBool_Check(h.ptr()) || PyFloat_Check(h.ptr()))
    fail(what, "face " + std::to_string(face) + " corner " + std::to_string(corner) + " is not an integer");
  PyObject* idx = PyNumber_Index(h.ptr());
  if (!idx) {
    PyErr_Clear();
    fail(what, "face " + std::to_string(face) + " corner " + std::to_string(corner) + " is not an integer");
  }
  int overflow = 0;
  const long long v = PyLong_AsLongLongAndOverflow(idx, &overflow);
  Py_DECREF(idx);
  if (overflow) return std::numeric_limits<long long>::max();
  return v;
}

void check_index(long long v, std::size_t n, const std::string& what, std::size_t face) {
  if (v < 0 || v >= static_cast<long long>(n))
    fail(what, "face " + std::to_string(face) + " has vertex index " + std::to_string(v) + " out of range [0, " +
                   std::to_string(n) + ")");
}

}  // namespace

std::vector<Vec3d> points_from_py(const py::object& V, const std::string& what) {
  std::vector<Vec3d> points;
  py::array va = py::array::ensure(V);
  if (!va) {
    PyErr_Clear();
    fail(what, "V must be an (n, 3) array of numbers");
  }
  const char kind = va.dtype().kind();
  if (kind != 'f' && kind != 'i' && kind != 'u')
    fail(what, "V must be an (n, 3) array of real numbers, got dtype " + std::string(py::str(va.dtype())));
  if (va.ndim() != 2 || va.shape(1) != 3) fail(what, "V must have shape (n, 3), got " + shape_string(va));
  if (va.shape(0) == 0) fail(what, "V has no vertices");
  auto vd = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(va);
  if (!vd) {
    PyErr_Clear();
    fail(what, "V cannot be converted to float64");
  }
  const std::size_t n = static_cast<std::size_t>(vd.shape(0));
  const double* p = vd.data();
  points.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      if (!std::isfinite(p[3 * i + k]))
        fail(what, "vertex " + std::to_string(i) + " has a non-finite coordinate (NaN or Inf)");
    }
    points[i] = Vec3d(p[3 * i], p[3 * i + 1], p[3 * i + 2]);
  }
  return points;
}

RawMesh raw_mesh_from_py(const py::object& V, const py::object& faces, const std::string& what) {
  RawMesh mesh;
  mesh.source = "";
  mesh.points = points_from_py(V, what);
  const std::size_t n = mesh.points.size();
  // --- faces
  if (py::isinstance<py::array>(faces)) {
    py::array fa = py::reinterpret_borrow<py::array>(faces);
    const char fk = fa.dtype().kind();
    if (fk != 'i' && fk != 'u') fail(what, "faces must be an integer array, got dtype " + std::string(py::str(fa.dtype())));
    if (fa.ndim() != 2 || fa.shape(1) < 3)
      fail(what, "faces must have shape (m, k) with k >= 3, got " + shape_string(fa));
    auto fi = py::array_t<long long, py::array::c_style | py::array::forcecast>::ensure(fa);
    if (!fi) {
      PyErr_Clear();
      fail(what, "faces cannot be converted to int64");
    }
    const std::size_t m = static_cast<std::size_t>(fi.shape(0)), k = static_cast<std::size_t>(fi.shape(1));
    const long long* q = fi.data();
    mesh.faces.resize(m);
    for (std::size_t f = 0; f < m; ++f) {
      mesh.faces[f].resize(k);
      for (std::size_t c = 0; c < k; ++c) {
        check_index(q[f * k + c], n, what, f);
        mesh.faces[f][c] = static_cast<int>(q[f * k + c]);
      }
    }
  } else {
    if (!py::isinstance<py::sequence>(faces) || py::isinstance<py::str>(faces))
      fail(what, "faces must be an (m, k) integer array or a sequence of sequences of integers");
    py::sequence fs = py::reinterpret_borrow<py::sequence>(faces);
    const std::size_t m = fs.size();
    mesh.faces.resize(m);
    for (std::size_t f = 0; f < m; ++f) {
      py::object face = fs[f];
      if (py::isinstance<py::array>(face)) face = face.attr("tolist")();
      if (!py::isinstance<py::sequence>(face) || py::isinstance<py::str>(face))
        fail(what, "face " + std::to_string(f) + " is not a sequence of vertex indices");
      py::sequence fseq = py::reinterpret_borrow<py::sequence>(face);
      const std::size_t k = fseq.size();
      if (k < 3) fail(what, "face " + std::to_string(f) + " has " + std::to_string(k) + " corners (need >= 3)");
      mesh.faces[f].resize(k);
      for (std::size_t c = 0; c < k; ++c) {
        const long long v = to_index(fseq[c], what, f, c);
        check_index(v, n, what, f);
        mesh.faces[f][c] = static_cast<int>(v);
      }
    }
  }
  if (mesh.faces.empty()) fail(what, "no faces");
  mesh.face_lines.assign(mesh.faces.size(), 0);
  return mesh;
}

void add_creases_from_py(const py::object& creases, RawMesh* mesh) {
  if (creases.is_none()) return;
  const std::string what = "creases";
  if (!py::isinstance<py::sequence>(creases) || py::isinstance<py::str>(creases))
    fail(what, "must be a sequence of (v0, v1, sharpness)");
  const std::size_t n = mesh->points.size();
  py::sequence cs = py::reinterpret_borrow<py::sequence>(creases);
  for (std::size_t i = 0; i < cs.size(); ++i) {
    py::object c = cs[i];
    if (py::isinstance<py::array>(c)) c = c.attr("tolist")();
    if (!py::isinstance<py::sequence>(c) || py::len(c) != 3)
      fail(what, "crease " + std::to_string(i) + " is not (v0, v1, sharpness)");
    py::sequence t = py::reinterpret_borrow<py::sequence>(c);
    CreaseTag tag;
    for (int k = 0; k < 2; ++k) {
      const long long v = to_index(t[k], what, i, static_cast<std::size_t>(k));
      if (v < 0 || v >= static_cast<long long>(n))
        fail(what, "crease " + std::to_string(i) + " has vertex index " + std::to_string(v) + " out of range [0, " +
                       std::to_string(n) + ")");
      (k == 0 ? tag.v0 : tag.v1) = static_cast<int>(v);
    }
    double s = 0;
    try {
      s = py::cast<double>(t[2]);
    } catch (const py::cast_error&) {
      fail(what, "crease " + std::to_string(i) + " sharpness is not a number");
    }
    if (!std::isfinite(s) || s < 0) fail(what, "crease " + std::to_string(i) + " sharpness must be finite and >= 0");
    if (tag.v0 == tag.v1) fail(what, "crease " + std::to_string(i) + " joins a vertex to itself");
    tag.sharpness = s;
    mesh->tags.creases.push_back(tag);
  }
}

py::array_t<double> points_to_array(const std::vector<Vec3d>& points) {
  py::array_t<double> a({static_cast<py::ssize_t>(points.size()), static_cast<py::ssize_t>(3)});
  double* d = a.mutable_data();
  for (std::size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 3; ++k) d[3 * i + k] = points[i][k];
  return a;
}

py::list faces_to_list(const std::vector<std::vector<int>>& faces) {
  py::list out(faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f) {
    py::list face(faces[f].size());
    for (std::size_t c = 0; c < faces[f].size(); ++c) face[c] = py::int_(faces[f][c]);
    out[f] = face;
  }
  return out;
}

py::list creases_to_list(const MeshTags& tags) {
  py::list out;
  for (const auto& c : tags.creases) out.append(py::make_tuple(c.v0, c.v1, c.sharpness));
  return out;
}

py::object json_to_py(const nlohmann::json& j) {
  return py::module_::import("json").attr("loads")(j.dump());
}

}  // namespace qc::python
