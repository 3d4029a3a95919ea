#include "export/gltf_reader.h"

#include "core/errors.h"

#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>

namespace qc::gltf {
namespace {

using Mat4 = std::array<double, 16>;  // column-major, as glTF

constexpr Mat4 kIdentity{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};

Mat4 mul(const Mat4& a, const Mat4& b) {
  Mat4 r{};
  for (int c = 0; c < 4; ++c)
    for (int rr = 0; rr < 4; ++rr) {
      double s = 0;
      for (int k = 0; k < 4; ++k) s += a[k * 4 + rr] * b[c * 4 + k];
      r[c * 4 + rr] = s;
    }
  return r;
}

[[noreturn]] void fail(const std::filesystem::path& path, const std::string& what) {
  throw InputError(path.string(), 0, what);
}

Mat4 local_matrix(const tinygltf::Node& n, const std::filesystem::path& path, size_t index) {
  const std::string where = "node " + std::to_string(index);
  if (!n.matrix.empty()) {
    if (n.matrix.size() != 16) fail(path, where + ": matrix must have 16 numbers");
    Mat4 m;
    for (int i = 0; i < 16; ++i) m[i] = n.matrix[static_cast<size_t>(i)];
    return m;
  }
  if (!n.translation.empty() && n.translation.size() != 3) fail(path, where + ": translation must have 3 numbers");
  if (!n.scale.empty() && n.scale.size() != 3) fail(path, where + ": scale must have 3 numbers");
  if (!n.rotation.empty() && n.rotation.size() != 4) fail(path, where + ": rotation must have 4 numbers");
  const double tx = n.translation.empty() ? 0 : n.translation[0], ty = n.translation.empty() ? 0 : n.translation[1],
               tz = n.translation.empty() ? 0 : n.translation[2];
  const double sx = n.scale.empty() ? 1 : n.scale[0], sy = n.scale.empty() ? 1 : n.scale[1],
               sz = n.scale.empty() ? 1 : n.scale[2];
  double x = 0, y = 0, z = 0, w = 1;
  if (!n.rotation.empty()) {
    x = n.rotation[0], y = n.rotation[1], z = n.rotation[2], w = n.rotation[3];
    const double len = std::sqrt(x * x + y * y + z * z + w * w);
    if (!(len > 0)) fail(path, where + ": zero rotation quaternion");
    x /= len, y /= len, z /= len, w /= len;
  }
  // M = T * R * S (column-major).
  const double r00 = 1 - 2 * (y * y + z * z), r01 = 2 * (x * y - z * w), r02 = 2 * (x * z + y * w);
  const double r10 = 2 * (x * y + z * w), r11 = 1 - 2 * (x * x + z * z), r12 = 2 * (y * z - x * w);
  const double r20 = 2 * (x * z - y * w), r21 = 2 * (y * z + x * w), r22 = 1 - 2 * (x * x + y * y);
  return Mat4{r00 * sx, r10 * sx, r20 * sx, 0, r01 * sy, r11 * sy, r21 * sy, 0,
              r02 * sz, r12 * sz, r22 * sz, 0, tx,       ty,       tz,       1};
}

size_t component_size(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT: return 4;
    default: return 0;
  }
}

double read_component(const unsigned char* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      const auto v = static_cast<std::int8_t>(*p);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? *p / 255.0 : *p;
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      std::int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      std::uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      std::uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    default: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
}

/// Bytes of a bufferView, bounds-checked against its buffer.
const unsigned char* view_bytes(const tinygltf::Model& m, int view_index, size_t* length,
                                const std::filesystem::path& path) {
  if (view_index < 0 || static_cast<size_t>(view_index) >= m.bufferViews.size())
    fail(path, "bufferView " + std::to_string(view_index) + " does not exist");
  const auto& view = m.bufferViews[static_cast<size_t>(view_index)];
  if (view.buffer < 0 || static_cast<size_t>(view.buffer) >= m.buffers.size())
    fail(path, "bufferView " + std::to_string(view_index) + " names a missing buffer");
  const auto& buf = m.buffers[static_cast<size_t>(view.buffer)].data;
  if (view.byteOffset > buf.size() || view.byteLength > buf.size() - view.byteOffset)
    fail(path, "bufferView " + std::to_string(view_index) + " exceeds its buffer (" +
                   std::to_string(buf.size()) + " bytes)");
  *length = view.byteLength;
  return buf.data() + view.byteOffset;
}

/// Reads count x ncomp components of an accessor (dense part + sparse substitution) as doubles.
std::vector<double> read_accessor(const tinygltf::Model& m, int index, int want_type,
                                  const std::filesystem::path& path) {
  const std::string where = "accessor " + std::to_string(index);
  if (index < 0 || static_cast<size_t>(index) >= m.accessors.size()) fail(path, where + " does not exist");
  const auto& acc = m.accessors[static_cast<size_t>(index)];
  if (acc.type != want_type) fail(path, where + " has the wrong type");
  const int ncomp = acc.type == TINYGLTF_TYPE_SCALAR ? 1 : acc.type == TINYGLTF_TYPE_VEC3 ? 3 : 0;
  const size_t csize = component_size(acc.componentType);
  if (ncomp == 0 || csize == 0) fail(path, where + " has an unsupported component type");
  const size_t elem = csize * static_cast<size_t>(ncomp);
  const size_t count = acc.count;
  std::vector<double> out(count * static_cast<size_t>(ncomp), 0.0);
  if (acc.bufferView >= 0) {
    size_t len = 0;
    const unsigned char* base = view_bytes(m, acc.bufferView, &len, path);
    const auto& view = m.bufferViews[static_cast<size_t>(acc.bufferView)];
    const size_t stride = view.byteStride ? view.byteStride : elem;
    if (stride < elem) fail(path, where + ": byteStride smaller than the element");
    if (count > 0 && (acc.byteOffset > len || (count - 1) > (len - acc.byteOffset) / stride ||
                      acc.byteOffset + (count - 1) * stride + elem > len))
      fail(path, where + " exceeds its bufferView");
    for (size_t i = 0; i < count; ++i)
      for (int k = 0; k < ncomp; ++k)
        out[i * static_cast<size_t>(ncomp) + static_cast<size_t>(k)] =
            read_component(base + acc.byteOffset + i * stride + static_cast<size_t>(k) * csize,
                           acc.componentType, acc.normalized);
  }
  if (acc.sparse.isSparse) {
    const size_t n = static_cast<size_t>(std::max(acc.sparse.count, 0));
    const size_t isize = component_size(acc.sparse.indices.componentType);
    if (isize == 0 || acc.sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
      fail(path, where + ": bad sparse index type");
    size_t ilen = 0, vlen = 0;
    const unsigned char* ib = view_bytes(m, acc.sparse.indices.bufferView, &ilen, path);
    const unsigned char* vb = view_bytes(m, acc.sparse.values.bufferView, &vlen, path);
    const size_t io = static_cast<size_t>(std::max(acc.sparse.indices.byteOffset, 0));
    const size_t vo = static_cast<size_t>(std::max(acc.sparse.values.byteOffset, 0));
    if (io > ilen || n > (ilen - io) / isize || vo > vlen || n > (vlen - vo) / elem)
      fail(path, where + ": sparse data exceeds its bufferView");
    for (size_t s = 0; s < n; ++s) {
      const double di = read_component(ib + io + s * isize, acc.sparse.indices.componentType, false);
      if (!(di >= 0) || di >= static_cast<double>(count)) fail(path, where + ": sparse index out of range");
      const size_t i = static_cast<size_t>(di);
      for (int k = 0; k < ncomp; ++k)
        out[i * static_cast<size_t>(ncomp) + static_cast<size_t>(k)] =
            read_component(vb + vo + s * elem + static_cast<size_t>(k) * csize, acc.componentType, acc.normalized);
    }
  }
  for (double v : out)
    if (!std::isfinite(v)) fail(path, where + " holds a non-finite value");
  return out;
}

bool is_cage(const tinygltf::Mesh& mesh) {
  if (!mesh.extras.IsObject() || !mesh.extras.Has("quadcage_role")) return false;
  const auto& role = mesh.extras.Get("quadcage_role");
  return role.IsString() && role.Get<std::string>() == "control_cage";
}

// File callbacks: no shell expansion of paths (tinygltf's default uses wordexp), and relative
// URIs are tried percent-decoded when the literal name does not exist.
std::string percent_decode(const std::string& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out.push_back(static_cast<char>(std::stoi(s.substr(i + 1, 2), nullptr, 16)));
      i += 2;
    } else {
      out.push_back(s[i]);
    }
  }
  return out;
}
std::string resolve(const std::string& p) {
  std::error_code ec;
  if (std::filesystem::exists(p, ec)) return p;
  const auto pp = std::filesystem::path(p);
  auto decoded = pp.parent_path() / percent_decode(pp.filename().string());
  return std::filesystem::exists(decoded, ec) ? decoded.string() : p;
}
bool fs_exists(const std::string& p, void*) {
  std::error_code ec;
  return std::filesystem::is_regular_file(resolve(p), ec);
}
std::string fs_expand(const std::string& p, void*) { return p; }
bool fs_read(std::vector<unsigned char>* out, std::string* err, const std::string& p, void*) {
  std::ifstream is(resolve(p), std::ios::binary);
  if (!is) {
    if (err) *err += "cannot open " + p + "\n";
    return false;
  }
  out->assign(std::istreambuf_iterator<char>(is), std::istreambuf_iterator<char>());
  return true;
}
bool fs_write(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err += "read-only\n";
  return false;
}
bool no_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;  // geometry only: images are not decoded
}

struct Reader {
  const tinygltf::Model& m;
  const std::filesystem::path& path;
  const GltfReadOptions& opt;
  GltfReadResult& res;
  bool all_normals = true;
  std::vector<Vec3d> normals;

  void add_mesh(int mesh_index, const Mat4& M) {
    if (mesh_index < 0 || static_cast<size_t>(mesh_index) >= m.meshes.size())
      fail(path, "mesh " + std::to_string(mesh_index) + " does not exist");
    const auto& mesh = m.meshes[static_cast<size_t>(mesh_index)];
    if (!opt.include_cage && is_cage(mesh)) {
      res.skipped_primitives += static_cast<std::int64_t>(mesh.primitives.size());
      return;
    }
    ++res.mesh_instances;
    // Cofactor matrix of the linear part for normals (= det * inverse transpose).
    const double a = M[0], b = M[4], c = M[8], d = M[1], e = M[5], f = M[9], g = M[2], h = M[6], i = M[10];
    const double det = a * (e * i - f * h) - b * (d * i - f * g) + c * (d * h - e * g);
    const double C[9] = {e * i - f * h, -(d * i - f * g), d * h - e * g,
                         -(b * i - c * h), a * i - c * g, -(a * h - b * g),
                         b * f - c * e, -(a * f - c * d), a * e - b * d};  // row-major cofactors
    const bool flip = det < 0;  // mirrored instance: reverse winding to keep outward orientation
    for (size_t pi = 0; pi < mesh.primitives.size(); ++pi) {
      const auto& prim = mesh.primitives[pi];
      const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
      if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
          mode != TINYGLTF_MODE_TRIANGLE_FAN) {
        ++res.skipped_primitives;
        continue;
      }
      auto pos_it = prim.attributes.find("POSITION");
      if (pos_it == prim.attributes.end())
        fail(path, "mesh " + std::to_string(mesh_index) + " primitive " + std::to_string(pi) + " has no POSITION");
      const auto pos = read_accessor(m, pos_it->second, TINYGLTF_TYPE_VEC3, path);
      const size_t nv = pos.size() / 3;
      const size_t base = res.mesh.points.size();
      for (size_t v = 0; v < nv; ++v) {
        const double x = pos[3 * v], y = pos[3 * v + 1], z = pos[3 * v + 2];
        res.mesh.points.emplace_back(M[0] * x + M[4] * y + M[8] * z + M[12], M[1] * x + M[5] * y + M[9] * z + M[13],
                                     M[2] * x + M[6] * y + M[10] * z + M[14]);
      }
      auto nrm_it = prim.attributes.find("NORMAL");
      if (nrm_it != prim.attributes.end() && all_normals) {
        const auto nrm = read_accessor(m, nrm_it->second, TINYGLTF_TYPE_VEC3, path);
        if (nrm.size() != pos.size())
          fail(path, "mesh " + std::to_string(mesh_index) + ": NORMAL and POSITION counts differ");
        for (size_t v = 0; v < nv; ++v) {
          const double x = nrm[3 * v], y = nrm[3 * v + 1], z = nrm[3 * v + 2];
          Vec3d n(C[0] * x + C[1] * y + C[2] * z, C[3] * x + C[4] * y + C[5] * z, C[6] * x + C[7] * y + C[8] * z);
          if (flip) n = -n;
          const double len = n.norm();
          normals.push_back(len > 0 ? n / len : Vec3d(0, 0, 1));
        }
      } else {
        all_normals = false;
      }
      std::vector<size_t> idx;
      if (prim.indices >= 0) {
        if (static_cast<size_t>(prim.indices) >= m.accessors.size())
          fail(path, "mesh " + std::to_string(mesh_index) + ": indices accessor does not exist");
        const int ct = m.accessors[static_cast<size_t>(prim.indices)].componentType;
        if (ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
            ct != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
          fail(path, "mesh " + std::to_string(mesh_index) + ": indices must be unsigned integers");
        for (double d : read_accessor(m, prim.indices, TINYGLTF_TYPE_SCALAR, path)) {
          if (d >= static_cast<double>(nv))
            fail(path, "mesh " + std::to_string(mesh_index) + " primitive " + std::to_string(pi) +
                           ": index " + std::to_string(static_cast<long long>(d)) + " >= vertex count " +
                           std::to_string(nv));
          idx.push_back(static_cast<size_t>(d));
        }
      } else {
        for (size_t v = 0; v < nv; ++v) idx.push_back(v);
      }
      auto emit = [&](size_t i0, size_t i1, size_t i2) {
        if (i0 == i1 || i1 == i2 || i0 == i2) return;  // degenerate by index
        std::vector<int> f{static_cast<int>(base + i0), static_cast<int>(base + i1), static_cast<int>(base + i2)};
        if (flip) std::swap(f[1], f[2]);
        res.mesh.faces.push_back(std::move(f));
        res.mesh.face_lines.push_back(0);
      };
      if (mode == TINYGLTF_MODE_TRIANGLES) {
        for (size_t t = 0; t + 2 < idx.size(); t += 3) emit(idx[t], idx[t + 1], idx[t + 2]);
      } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
        for (size_t t = 0; t + 2 < idx.size(); ++t)
          (t % 2 == 0) ? emit(idx[t], idx[t + 1], idx[t + 2]) : emit(idx[t + 1], idx[t], idx[t + 2]);
      } else {
        for (size_t t = 1; t + 1 < idx.size(); ++t) emit(idx[0], idx[t], idx[t + 1]);
      }
      if (res.mesh.points.size() > static_cast<size_t>(std::numeric_limits<int>::max()))
        fail(path, "too many vertices");
      ++res.primitives;
    }
  }

  void visit(int node_index, const Mat4& parent, std::vector<char>& on_path) {
    if (node_index < 0 || static_cast<size_t>(node_index) >= m.nodes.size())
      fail(path, "node " + std::to_string(node_index) + " does not exist");
    const size_t ni = static_cast<size_t>(node_index);
    if (on_path[ni]) fail(path, "node " + std::to_string(node_index) + " is its own ancestor (cycle)");
    on_path[ni] = 1;
    const auto& node = m.nodes[ni];
    const Mat4 world = mul(parent, local_matrix(node, path, ni));
    if (node.mesh >= 0) add_mesh(node.mesh, world);
    for (int c : node.children) visit(c, world, on_path);
    on_path[ni] = 0;
  }
};

}  // namespace

GltfReadResult read_gltf(const std::filesystem::path& path, const GltfReadOptions& options) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "cannot open file");
  char magic[4] = {0, 0, 0, 0};
  {
    std::ifstream is(path, std::ios::binary);
    if (!is) fail(path, "cannot open file");
    is.read(magic, 4);
    if (is.gcount() == 0) fail(path, "empty file");
  }
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(&no_image, nullptr);
  loader.SetFsCallbacks(tinygltf::FsCallbacks{&fs_exists, &fs_expand, &fs_read, &fs_write, nullptr});
  tinygltf::Model model;
  std::string err, warn;
  const bool binary = std::memcmp(magic, "glTF", 4) == 0;
  bool ok = false;
  try {
    ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path.string())
                : loader.LoadASCIIFromFile(&model, &err, &warn, path.string());
  } catch (const std::exception& e) {
    fail(path, std::string("cannot parse glTF: ") + e.what());
  }
  if (!ok) {
    std::string first = err.substr(0, err.find('\n'));
    fail(path, "cannot parse glTF: " + (first.empty() ? std::string("unknown error") : first));
  }

  GltfReadResult res;
  res.mesh.source = path.string();
  Reader reader{model, path, options, res, true, {}};
  std::vector<char> on_path(model.nodes.size(), 0);
  if (!model.scenes.empty()) {
    const int s = model.defaultScene >= 0 ? model.defaultScene : 0;
    if (static_cast<size_t>(s) >= model.scenes.size()) fail(path, "default scene does not exist");
    for (int n : model.scenes[static_cast<size_t>(s)].nodes) reader.visit(n, kIdentity, on_path);
  } else if (!model.nodes.empty()) {
    std::vector<char> is_child(model.nodes.size(), 0);
    for (const auto& n : model.nodes)
      for (int c : n.children)
        if (c >= 0 && static_cast<size_t>(c) < model.nodes.size()) is_child[static_cast<size_t>(c)] = 1;
    for (size_t n = 0; n < model.nodes.size(); ++n)
      if (!is_child[n]) reader.visit(static_cast<int>(n), kIdentity, on_path);
  } else {
    for (size_t mi = 0; mi < model.meshes.size(); ++mi) reader.add_mesh(static_cast<int>(mi), kIdentity);
  }
  if (res.mesh.faces.empty()) fail(path, "no triangles found in any mesh of the scene");
  if (reader.all_normals && reader.normals.size() == res.mesh.points.size()) res.normals = std::move(reader.normals);
  return res;
}

RawMesh read_gltf_mesh(const std::filesystem::path& path) { return read_gltf(path).mesh; }

}  // namespace qc::gltf
