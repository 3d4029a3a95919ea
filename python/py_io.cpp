#include "python/py_io.h"

#include "python/py_convert.h"

#include "core/errors.h"
#include "core/io.h"
#include "export/export_limit_surface.h"
#include "export/gltf_reader.h"
#include "export/gltf_writer.h"
#include "export/tessellate.h"

#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>

namespace py = pybind11;

namespace qc::python {
namespace {

const char* boundary_name(BoundaryInterpolation b) {
  switch (b) {
    case BoundaryInterpolation::None: return "none";
    case BoundaryInterpolation::EdgeAndCorner: return "corner";
    case BoundaryInterpolation::EdgeOnly: break;
  }
  return "edge";
}

py::list int_list(const std::vector<int>& v) {
  py::list out;
  for (int i : v) out.append(i);
  return out;
}

py::list string_list(const std::vector<std::string>& v) {
  py::list out;
  for (const auto& s : v) out.append(s);
  return out;
}

/// Every tag of the file (and the reader's warnings) as a dict; see read()'s docstring.
py::dict tags_to_py(const RawMesh& mesh) {
  py::dict d;
  d["t_vertices"] = int_list(mesh.tags.t_vertices);
  py::list corners;
  for (const auto& c : mesh.tags.corners) corners.append(py::make_tuple(c.v, c.sharpness));
  d["corners"] = corners;
  d["holes"] = int_list(mesh.tags.holes);
  d["boundary"] = boundary_name(mesh.tags.boundary);
  d["boundary_tagged"] = mesh.tags.boundary_tagged;
  d["crease_method"] = mesh.tags.crease_method == CreaseMethod::Chaikin ? "chaikin" : "uniform";
  d["smooth_triangles"] = mesh.tags.smooth_triangles;
  d["unsupported"] = string_list(mesh.tags.unsupported);
  d["warnings"] = string_list(mesh.warnings);
  return d;
}

/// A Python integer (not bool/float) as an index in [0, n); InputError "<what> i ..." otherwise.
int index_from_py(const py::handle& h, std::size_t n, const std::string& what, std::size_t i) {
  if (PyBool_Check(h.ptr()) || PyFloat_Check(h.ptr()) || !PyIndex_Check(h.ptr()))
    throw InputError(what + " " + std::to_string(i) + " is not an integer vertex index");
  const long long v = py::cast<long long>(h);
  if (v < 0 || v >= static_cast<long long>(n))
    throw InputError(what + " " + std::to_string(i) + " has index " + std::to_string(v) + " out of range [0, " +
                     std::to_string(n) + ")");
  return static_cast<int>(v);
}

std::vector<int> indices_from_py(const py::object& seq, std::size_t n, const std::string& what) {
  std::vector<int> out;
  if (seq.is_none()) return out;
  if (!py::isinstance<py::sequence>(seq) && !py::isinstance<py::array>(seq))
    throw InputError(what + ": must be a sequence of integers");
  py::object list = py::isinstance<py::array>(seq) ? seq.attr("tolist")() : seq;
  std::size_t i = 0;
  for (const auto& h : list) out.push_back(index_from_py(h, n, what, i++));
  return out;
}

void add_corners_from_py(const py::object& corners, RawMesh* mesh) {
  if (corners.is_none()) return;
  if (!py::isinstance<py::sequence>(corners)) throw InputError("corners: must be a sequence of (v, sharpness)");
  std::size_t i = 0;
  for (const auto& c : corners) {
    if (!py::isinstance<py::sequence>(c) || py::len(c) != 2)
      throw InputError("corner " + std::to_string(i) + " is not (v, sharpness)");
    py::sequence t = py::reinterpret_borrow<py::sequence>(c);
    CornerTag tag;
    tag.v = index_from_py(t[0], mesh->points.size(), "corner", i);
    tag.sharpness = py::cast<double>(t[1]);
    if (!std::isfinite(tag.sharpness) || tag.sharpness < 0)
      throw InputError("corner " + std::to_string(i) + " sharpness must be finite and >= 0");
    mesh->tags.corners.push_back(tag);
    ++i;
  }
}

/// normals: None/False = none, True = computed from the faces, else an (n, 3) array.
void set_normals_from_py(const py::object& normals, RawMesh* mesh, WriteOptions* w) {
  if (normals.is_none()) return;
  if (PyBool_Check(normals.ptr())) {
    w->write_normals = normals.cast<bool>();
    return;
  }
  std::vector<Vec3d> n = points_from_py(normals, "normals");
  if (n.size() != mesh->points.size())
    throw InputError("normals: " + std::to_string(n.size()) + " normals for " + std::to_string(mesh->points.size()) +
                     " vertices");
  mesh->normals = std::move(n);
  w->write_normals = true;
}

RawMesh read_any(const std::filesystem::path& path) {
  if (format_from_extension(path) == MeshFormat::Gltf) return gltf::read_gltf_mesh(path);
  return read_raw_mesh(path);
}

py::object read_py(const std::filesystem::path& path, bool return_tags) {
  RawMesh mesh;
  {
    py::gil_scoped_release release;
    mesh = read_any(path);
  }
  if (mesh.faces.empty()) throw InputError(mesh.source, 0, "the mesh has no faces");
  py::tuple head = py::make_tuple(points_to_array(mesh.points), faces_to_py(mesh.faces), creases_to_list(mesh.tags));
  if (!return_tags) return head;
  return py::make_tuple(head[0], head[1], head[2], tags_to_py(mesh));
}

/// The mesh itself (levels = None) or its limit surface after `levels` refinements, as glTF.
void write_gltf_file(const std::filesystem::path& path, const RawMesh& raw, std::optional<int> levels,
                     bool cage, double scale) {
  if (!levels) {
    SurfaceMesh s;
    s.points = raw.points;
    s.normals = raw.normals;
    s.faces = raw.faces;
    s.tags = raw.tags;
    if (!raw.tags.t_vertices.empty()) {
      s.t_vertex.assign(raw.points.size(), 0);
      for (int t : raw.tags.t_vertices) s.t_vertex[static_cast<std::size_t>(t)] = 1;
    }
    gltf::GltfOptions go;
    go.scale = scale;
    gltf::write_gltf(path, gltf::tessellate(s).mesh, go, cage ? &raw : nullptr);
    return;
  }
  gltf::ExportOptions eo;
  eo.levels = *levels;
  eo.include_cage = cage;
  eo.gltf.scale = scale;
  gltf::export_limit_surface(raw, path, eo);
}

void write_py(const std::filesystem::path& path, const py::object& V, const py::object& faces,
              const py::object& creases, const py::object& t_vertices, const py::object& corners,
              const py::object& holes, const py::object& normals, int precision, bool binary,
              std::optional<int> levels, bool cage, double scale) {
  const MeshFormat fmt = format_from_extension(path);
  if (fmt != MeshFormat::Obj && fmt != MeshFormat::Off && fmt != MeshFormat::Ply && fmt != MeshFormat::Gltf)
    throw UsageError("cannot write " + path.string() + ": unknown output format '" + path.extension().string() +
                     "' (use .obj, .off, .ply, .glb or .gltf)");
  if (precision < 1 || precision > 17) throw UsageError("precision must be in 1..17, got " + std::to_string(precision));
  if (levels && (*levels < 0 || *levels > 8)) throw UsageError("levels must be in [0,8], got " + std::to_string(*levels));
  if (!std::isfinite(scale) || scale <= 0) throw UsageError("scale must be finite and > 0");
  RawMesh raw = raw_mesh_from_py(V, faces, "write");
  raw.source = path.string();
  add_creases_from_py(creases, &raw);
  raw.tags.t_vertices = indices_from_py(t_vertices, raw.points.size(), "t_vertex");
  add_corners_from_py(corners, &raw);
  raw.tags.holes = indices_from_py(holes, raw.faces.size(), "hole");
  WriteOptions w;
  w.precision = precision;
  w.binary_ply = binary;
  set_normals_from_py(normals, &raw, &w);
  py::gil_scoped_release release;
  if (fmt == MeshFormat::Gltf) write_gltf_file(path, raw, levels, cage, scale);
  else write_mesh(path, raw, w);
}

constexpr const char* kReadDoc = R"doc(Read a mesh file with the command line's readers (core/io.h; .glb/.gltf via export/gltf_reader.h),
format by extension (an unknown extension is sniffed from the content): OBJ (with OpenSubdiv `t`
tags: crease, corner, hole, interpolateboundary, creasemethod, smoothtriangles, and quadcage's
`t tvertex`), OFF, PLY (ascii / binary, tristrips), STL (ascii / binary; identical corner positions
are welded), glTF 2.0 (.glb / .gltf: the triangles of the default scene, node transforms applied,
the quadcage control-cage node skipped). No repair is done.

Returns V (n,3) float64; faces as an (m,4) int64 array when every face is a quad, an (m,3) int64
array when every face is a triangle, else a list of lists of int; creases [(v0, v1, sharpness), ...]
(10 = infinitely sharp; empty for formats without tags). return_tags=True adds a fourth item, a dict:
t_vertices [v, ...], corners [(v, sharpness), ...], holes [face, ...], boundary ("edge", "corner",
"none"), boundary_tagged, crease_method ("uniform", "chaikin"), smooth_triangles, unsupported (tag
names read but not supported), warnings (rules applied to malformed but unambiguous lines).

Raises quadcage.InputError with the command line's one-line message ("FILE:LINE: what", e.g. a
missing file, a truncated or malformed file, an index out of range, no faces).)doc";

constexpr const char* kWriteDoc = R"doc(Write a polygon mesh atomically (temporary file, then rename: a failed write leaves no file), by
extension:
- .obj: vertices, faces and the tags as OpenSubdiv `t` lines (creases `t crease`, t_vertices
  `t tvertex`, corners `t corner`, holes `t hole`), so read() gives them back;
- .off / .ply (ascii, or binary little-endian doubles with binary=True): vertices and faces, no tags;
- .glb / .gltf (side-car .bin): levels=None writes the mesh itself, each polygon triangulated over
  all its corners (export/tessellate.h); levels=K (0..8) writes its Catmull-Clark limit surface after
  K refinements with the creases and T-vertices, as `quadcage export` does; cage=True adds the
  polygons as a second node; scale multiplies the coordinates (glTF's unit is the metre).

V (n,3) reals; faces an (m,k) integer array or a list of lists (polygons of any size >= 3);
creases [(v0, v1, sharpness), ...]; t_vertices [v, ...]; corners [(v, sharpness), ...]; holes
[face, ...]; normals: None, True (area-weighted vertex normals) or an (n,3) array (OBJ vn, NOFF,
PLY nx/ny/nz); precision: significant digits of text coordinates (17 = lossless).
Raises quadcage.InputError for bad data, quadcage.UsageError for an unsupported extension, a
missing or unwritable folder, or an invalid option.)doc";

}  // namespace

py::object faces_to_py(const std::vector<std::vector<int>>& faces) {
  const std::size_t k = faces.empty() ? 0 : faces[0].size();
  bool uniform = k == 3 || k == 4;
  for (const auto& f : faces) uniform = uniform && f.size() == k;
  if (!uniform) return faces_to_list(faces);
  py::array_t<std::int64_t> a({static_cast<py::ssize_t>(faces.size()), static_cast<py::ssize_t>(k)});
  std::int64_t* d = a.mutable_data();
  for (std::size_t f = 0; f < faces.size(); ++f)
    for (std::size_t c = 0; c < k; ++c) d[f * k + c] = faces[f][c];
  return a;
}

py::object make_cage(const RawMesh& mesh, py::object report) {
  CageResult c;
  c.V = points_to_array(mesh.points);
  c.faces = faces_to_py(mesh.faces);
  c.creases = creases_to_list(mesh.tags);
  c.t_vertices = int_list(mesh.tags.t_vertices);
  c.report = std::move(report);
  return py::cast(std::move(c));
}

void register_io(py::module_& m) {
  using namespace pybind11::literals;
  py::class_<CageResult>(m, "Cage",
                         "A quad-dominant cage: V (n,3) float64, faces (read()'s convention), creases "
                         "[(v0, v1, sharpness)], t_vertices [v], report (dict or None). Unpacks as "
                         "V, faces, creases = cage.")
      .def_readonly("V", &CageResult::V, "(n,3) float64 vertices")
      .def_readonly("faces", &CageResult::faces, "(m,4)/(m,3) int64 array when uniform, else list of lists")
      .def_readonly("creases", &CageResult::creases, "feature edges as [(v0, v1, sharpness)], 10 = sharp")
      .def_readonly("t_vertices", &CageResult::t_vertices, "vertices that are T-vertices of their face")
      .def_readonly("report", &CageResult::report, "the remesh report (the CLI's --report JSON) as a dict")
      .def("__iter__", [](const CageResult& c) { return py::iter(py::make_tuple(c.V, c.faces, c.creases)); })
      .def("__len__", [](const CageResult&) { return 3; })
      .def("__repr__", [](const CageResult& c) {
        return "<quadcage.Cage: " + std::to_string(py::len(c.V)) + " vertices, " + std::to_string(py::len(c.faces)) +
               " faces, " + std::to_string(py::len(c.creases)) + " creases, " +
               std::to_string(py::len(c.t_vertices)) + " T-vertices>";
      });
  m.def("read", &read_py, "path"_a, py::kw_only(), "return_tags"_a = false, kReadDoc);
  m.def("write", &write_py, "path"_a, "V"_a, "faces"_a, "creases"_a = py::none(), py::kw_only(),
        "t_vertices"_a = py::none(), "corners"_a = py::none(), "holes"_a = py::none(), "normals"_a = py::none(),
        "precision"_a = 17, "binary"_a = false, "levels"_a = py::none(), "cage"_a = false, "scale"_a = 1.0,
        kWriteDoc);
}

}  // namespace qc::python
