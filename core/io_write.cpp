// Mesh writers: OBJ (with OpenSubdiv `t` tags), OFF, PLY (ascii or binary little endian), chosen by
// extension and always written through qc::write_file_atomic. Coordinates are written losslessly
// (shortest round-trip representation) at the default precision 17.
#include "core/io.h"

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/geometry.h"

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ostream>
#include <string>

namespace qc {

namespace {

/// Appends a double: shortest round-trip form for precision >= 17, else %.{precision}g.
void put_double(std::string& out, double v, int precision) {
  char buf[64];
  if (precision >= 17) {
    auto r = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, static_cast<size_t>(r.ptr - buf));
  } else {
    int n = std::snprintf(buf, sizeof buf, "%.*g", precision < 1 ? 1 : precision, v);
    out.append(buf, static_cast<size_t>(n));
  }
}
void put_int(std::string& out, long long v) {
  char buf[24];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, static_cast<size_t>(r.ptr - buf));
}

void validate(const RawMesh& m, const std::filesystem::path& path) {
  const long long nv = static_cast<long long>(m.points.size());
  for (const auto& f : m.faces) {
    if (f.size() < 3) throw UsageError("write_mesh " + path.string() + ": face with fewer than 3 vertices");
    for (int v : f)
      if (v < 0 || v >= nv) throw UsageError("write_mesh " + path.string() + ": vertex index out of range");
  }
  if (!m.normals.empty() && m.normals.size() != m.points.size())
    throw UsageError("write_mesh " + path.string() + ": normals size differs from points size");
}

/// Per-vertex normals: the given ones, or the normalised sum of the (area-weighted, Newell) normals
/// of the incident faces.
std::vector<Vec3d> vertex_normals(const RawMesh& m) {
  if (!m.normals.empty()) return m.normals;
  std::vector<Vec3d> n(m.points.size(), Vec3d(0, 0, 0));
  for (const auto& f : m.faces) {
    const Vec3d fn = newell_normal(m.points, f);
    for (int v : f) n[static_cast<size_t>(v)] += fn;
  }
  for (auto& v : n) {
    double l = v.norm();
    v = l > 0 && std::isfinite(l) ? v / l : Vec3d(0, 0, 0);
  }
  return n;
}

/// Text size bound of the vertex and face lines (a double takes at most 24 characters, an index
/// 10), so that the 100 MB strings of refined meshes are not copied while they grow.
size_t text_capacity(const RawMesh& m, const WriteOptions& o) {
  size_t corners = 0;
  for (const auto& f : m.faces) corners += f.size();
  return m.points.size() * (o.write_normals ? 160 : 80) + corners * (o.write_normals ? 25 : 12) +
         m.faces.size() * 4 + 4096;
}

std::string obj_text(const RawMesh& m, const WriteOptions& o) {
  std::string s;
  s.reserve(text_capacity(m, o));
  s += "# written by quadcage\n";
  for (const auto& p : m.points) {
    s += "v ";
    put_double(s, p[0], o.precision);
    s += ' ';
    put_double(s, p[1], o.precision);
    s += ' ';
    put_double(s, p[2], o.precision);
    s += '\n';
  }
  if (o.write_normals) {
    for (const auto& n : vertex_normals(m)) {
      s += "vn ";
      put_double(s, n[0], o.precision);
      s += ' ';
      put_double(s, n[1], o.precision);
      s += ' ';
      put_double(s, n[2], o.precision);
      s += '\n';
    }
  }
  for (const auto& f : m.faces) {
    s += 'f';
    for (int v : f) {
      s += ' ';
      put_int(s, v + 1);
      if (o.write_normals) {
        s += "//";
        put_int(s, v + 1);
      }
    }
    s += '\n';
  }
  const MeshTags& t = m.tags;
  // OpenSubdiv regression-shape tags (../shared/osd-shapes/README.md), 0-based indices.
  if (t.boundary_tagged) {
    int k = t.boundary == BoundaryInterpolation::None ? 0 : t.boundary == BoundaryInterpolation::EdgeAndCorner ? 1 : 2;
    s += "t interpolateboundary 1/0/0 ";
    put_int(s, k);
    s += '\n';
  }
  if (t.crease_method == CreaseMethod::Chaikin) s += "t creasemethod 0/0/1 chaikin\n";
  if (t.smooth_triangles) s += "t smoothtriangles 0/0/1 smooth\n";
  for (const auto& c : t.creases) {
    s += "t crease 2/1/0 ";
    put_int(s, c.v0);
    s += ' ';
    put_int(s, c.v1);
    s += ' ';
    put_double(s, c.sharpness, 17);
    s += '\n';
  }
  for (const auto& c : t.corners) {
    s += "t corner 1/1/0 ";
    put_int(s, c.v);
    s += ' ';
    put_double(s, c.sharpness, 17);
    s += '\n';
  }
  auto int_list = [&](const char* name, const std::vector<int>& v) {
    if (v.empty()) return;
    s += "t ";
    s += name;
    s += ' ';
    put_int(s, static_cast<long long>(v.size()));
    s += "/0/0";
    for (int i : v) {
      s += ' ';
      put_int(s, i);
    }
    s += '\n';
  };
  int_list("hole", t.holes);
  int_list("tvertex", t.t_vertices);
  return s;
}

/// The OFF / ASCII PLY body: one line per vertex (x y z, then nx ny nz when normals is given),
/// then one per face (its corner count, then its indices).
void append_ascii_body(std::string& s, const RawMesh& m, const std::vector<Vec3d>* normals, int precision) {
  for (size_t i = 0; i < m.points.size(); ++i) {
    const auto& p = m.points[i];
    for (int k = 0; k < 3; ++k) {
      if (k) s += ' ';
      put_double(s, p[k], precision);
    }
    if (normals)
      for (int k = 0; k < 3; ++k) {
        s += ' ';
        put_double(s, (*normals)[i][k], precision);
      }
    s += '\n';
  }
  for (const auto& f : m.faces) {
    put_int(s, static_cast<long long>(f.size()));
    for (int v : f) {
      s += ' ';
      put_int(s, v);
    }
    s += '\n';
  }
}

std::string off_text(const RawMesh& m, const WriteOptions& o) {
  std::string s;
  s.reserve(text_capacity(m, o));
  const bool normals = o.write_normals;
  s += normals ? "NOFF\n" : "OFF\n";
  put_int(s, static_cast<long long>(m.points.size()));
  s += ' ';
  put_int(s, static_cast<long long>(m.faces.size()));
  s += " 0\n";
  std::vector<Vec3d> n;
  if (normals) n = vertex_normals(m);
  append_ascii_body(s, m, normals ? &n : nullptr, o.precision);
  return s;
}

template <class T>
void put_le(std::string& s, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if constexpr (std::endian::native == std::endian::big) std::reverse(b, b + sizeof(T));
  s.append(b, sizeof(T));
}

std::string ply_text(const RawMesh& m, const WriteOptions& o) {
  size_t max_face = 0;
  for (const auto& f : m.faces) max_face = std::max(max_face, f.size());
  const bool small_faces = max_face <= 255;
  const bool normals = o.write_normals;
  std::string s;
  s += "ply\n";
  s += o.binary_ply ? "format binary_little_endian 1.0\n" : "format ascii 1.0\n";
  s += "comment written by quadcage\n";
  s += "element vertex " + std::to_string(m.points.size()) + "\n";
  s += "property double x\nproperty double y\nproperty double z\n";
  if (normals) s += "property double nx\nproperty double ny\nproperty double nz\n";
  s += "element face " + std::to_string(m.faces.size()) + "\n";
  s += small_faces ? "property list uchar int vertex_indices\n" : "property list int int vertex_indices\n";
  s += "end_header\n";
  std::vector<Vec3d> n;
  if (normals) n = vertex_normals(m);
  if (o.binary_ply) {
    s.reserve(s.size() + m.points.size() * (normals ? 48 : 24) + m.faces.size() * 16);
    for (size_t i = 0; i < m.points.size(); ++i) {
      for (int k = 0; k < 3; ++k) put_le<double>(s, m.points[i][k]);
      if (normals)
        for (int k = 0; k < 3; ++k) put_le<double>(s, n[i][k]);
    }
    for (const auto& f : m.faces) {
      if (small_faces) put_le<uint8_t>(s, static_cast<uint8_t>(f.size()));
      else put_le<int32_t>(s, static_cast<int32_t>(f.size()));
      for (int v : f) put_le<int32_t>(s, v);
    }
  } else {
    s.reserve(s.size() + m.points.size() * 60 + m.faces.size() * 24);
    append_ascii_body(s, m, normals ? &n : nullptr, o.precision);
  }
  return s;
}

}  // namespace

void write_mesh(const std::filesystem::path& path, const RawMesh& mesh, const WriteOptions& options) {
  const MeshFormat fmt = format_from_extension(path);
  if (fmt != MeshFormat::Obj && fmt != MeshFormat::Off && fmt != MeshFormat::Ply)
    throw UsageError("cannot write " + path.string() + ": unknown output format '" + path.extension().string() +
                     "' (use .obj, .off or .ply)");
  if (options.precision < 1 || options.precision > 17)
    throw UsageError("write_mesh: precision must be in 1..17, got " + std::to_string(options.precision));
  validate(mesh, path);
  std::string text = fmt == MeshFormat::Obj ? obj_text(mesh, options)
                     : fmt == MeshFormat::Off ? off_text(mesh, options)
                                              : ply_text(mesh, options);
  write_file_atomic(path, [&](std::ostream& os) { os.write(text.data(), static_cast<std::streamsize>(text.size())); });
}

void write_mesh(const std::filesystem::path& path, const PolyMesh& mesh, const MeshTags& tags,
                const WriteOptions& options) {
  RawMesh raw = to_raw_mesh(mesh);
  raw.tags = tags;
  write_mesh(path, raw, options);
}

void write_mesh(const std::filesystem::path& path, const TriMesh& mesh, const WriteOptions& options) {
  write_mesh(path, to_raw_mesh(mesh), options);
}

}  // namespace qc
