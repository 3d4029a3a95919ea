#include "export/gltf_writer.h"

#include "core/atomic_file.h"
#include "core/errors.h"

#include <tiny_gltf.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <utility>

#ifndef QC_VERSION
#define QC_VERSION "unknown"
#endif

namespace qc::gltf {
namespace {

constexpr int kArrayBuffer = 34962;         // GL_ARRAY_BUFFER
constexpr int kElementArrayBuffer = 34963;  // GL_ELEMENT_ARRAY_BUFFER
constexpr bool kPrettyPrint = true;         // .gltf JSON indented by 2 spaces

std::string lower(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// Percent-encodes everything outside RFC 3986 "unreserved" (a relative URI of one path segment).
std::string uri_encode(const std::string& name) {
  static const char* hex = "0123456789ABCDEF";
  std::string out;
  for (unsigned char c : name) {
    if (std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '~') {
      out.push_back(static_cast<char>(c));
    } else {
      out.push_back('%');
      out.push_back(hex[c >> 4]);
      out.push_back(hex[c & 15]);
    }
  }
  return out;
}

/// Builds the single buffer and its views/accessors.
class ModelBuilder {
 public:
  explicit ModelBuilder(tinygltf::Model& m) : model_(m) {
    model_.buffers.emplace_back();
    model_.buffers[0].name = "buffer";
  }

  /// Appends raw bytes as a new bufferView (offset aligned to 4), returns its index.
  int add_view(const void* data, size_t bytes, int target) {
    auto& buf = model_.buffers[0].data;
    while (buf.size() % 4) buf.push_back(0);
    tinygltf::BufferView view;
    view.buffer = 0;
    view.byteOffset = buf.size();
    view.byteLength = bytes;
    view.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + bytes);
    model_.bufferViews.push_back(view);
    return static_cast<int>(model_.bufferViews.size() - 1);
  }

  /// VEC3 float accessor; with_bounds adds min/max computed from the stored floats.
  int add_vec3(const std::vector<float>& xyz, bool with_bounds, const std::string& name) {
    tinygltf::Accessor acc;
    acc.bufferView = add_view(xyz.data(), xyz.size() * sizeof(float), kArrayBuffer);
    acc.byteOffset = 0;
    acc.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
    acc.type = TINYGLTF_TYPE_VEC3;
    acc.count = xyz.size() / 3;
    acc.name = name;
    if (with_bounds && acc.count > 0) {
      std::array<float, 3> lo{xyz[0], xyz[1], xyz[2]}, hi = lo;
      for (size_t i = 0; i < xyz.size(); ++i) {
        lo[i % 3] = std::min(lo[i % 3], xyz[i]);
        hi[i % 3] = std::max(hi[i % 3], xyz[i]);
      }
      acc.minValues.assign(lo.begin(), lo.end());
      acc.maxValues.assign(hi.begin(), hi.end());
    }
    model_.accessors.push_back(acc);
    return static_cast<int>(model_.accessors.size() - 1);
  }

  /// SCALAR index accessor: uint16 when all indices < 65535 (65535 is the restart value), else uint32.
  int add_indices(const std::vector<std::uint32_t>& idx, std::uint32_t vertex_count, const std::string& name,
                  int* bits_out = nullptr) {
    tinygltf::Accessor acc;
    acc.byteOffset = 0;
    acc.type = TINYGLTF_TYPE_SCALAR;
    acc.count = idx.size();
    acc.name = name;
    if (vertex_count <= 65535u) {
      std::vector<std::uint16_t> small(idx.begin(), idx.end());
      acc.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
      acc.bufferView = add_view(small.data(), small.size() * 2, kElementArrayBuffer);
      if (bits_out) *bits_out = 16;
    } else {
      acc.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
      acc.bufferView = add_view(idx.data(), idx.size() * 4, kElementArrayBuffer);
      if (bits_out) *bits_out = 32;
    }
    model_.accessors.push_back(acc);
    return static_cast<int>(model_.accessors.size() - 1);
  }

  void finish() {
    auto& buf = model_.buffers[0].data;
    while (buf.size() % 4) buf.push_back(0);
  }

 private:
  tinygltf::Model& model_;
};

std::vector<float> to_floats(const std::vector<Vec3d>& pts, double scale, const char* what) {
  std::vector<float> out;
  out.reserve(pts.size() * 3);
  for (size_t i = 0; i < pts.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      const double v = pts[i][k] * scale;
      if (!std::isfinite(v) || std::fabs(v) > static_cast<double>(std::numeric_limits<float>::max()))
        throw std::invalid_argument(std::string("write_gltf: ") + what + " " + std::to_string(i) +
                                    " is not representable as a finite float");
      out.push_back(static_cast<float>(v));
    }
  return out;
}

/// Unit normals in float: normalised in double, then rounded (| |n| - 1 | stays near 1e-7, far
/// below the validator's tolerance).
std::vector<float> unit_floats(const std::vector<Vec3d>& normals) {
  std::vector<float> out;
  out.reserve(normals.size() * 3);
  for (size_t i = 0; i < normals.size(); ++i) {
    Vec3d n = normals[i];
    const double len = n.norm();
    if (!(len > 0) || !std::isfinite(len))
      throw std::invalid_argument("write_gltf: normal " + std::to_string(i) + " is zero or not finite");
    n /= len;
    for (int k = 0; k < 3; ++k) out.push_back(static_cast<float>(n[k]));
  }
  return out;
}

tinygltf::Value int_array(const std::vector<int>& v) {
  tinygltf::Value::Array a;
  a.reserve(v.size());
  for (int x : v) a.emplace_back(x);
  return tinygltf::Value(std::move(a));
}

tinygltf::Value double_array(const std::vector<double>& v) {
  tinygltf::Value::Array a;
  a.reserve(v.size());
  for (double x : v) a.emplace_back(x);
  return tinygltf::Value(std::move(a));
}

void add_cage(tinygltf::Model& model, ModelBuilder& builder, const RawMesh& cage, const GltfOptions& opt,
              const std::string& name, GltfWriteStats& st) {
  const auto nv = cage.points.size();
  if (nv == 0) throw std::invalid_argument("write_gltf: the cage has no points");
  if (nv > std::numeric_limits<std::uint32_t>::max() - 1u)
    throw std::invalid_argument("write_gltf: the cage has too many points");
  for (size_t f = 0; f < cage.faces.size(); ++f)
    for (int v : cage.faces[f])
      if (v < 0 || static_cast<size_t>(v) >= nv)
        throw std::invalid_argument("write_gltf: cage face " + std::to_string(f) + " has vertex index " +
                                    std::to_string(v) + " out of range");
  const int pos = builder.add_vec3(to_floats(cage.points, opt.scale, "cage point"), true,
                                   name + "_cage_positions");

  // Edges: each undirected polygon edge once, sorted (deterministic).
  std::vector<std::pair<int, int>> edges;
  for (const auto& f : cage.faces)
    for (size_t i = 0; i < f.size(); ++i) {
      int a = f[i], b = f[(i + 1) % f.size()];
      if (a == b) continue;
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  std::vector<std::uint32_t> line_idx;
  line_idx.reserve(edges.size() * 2);
  for (auto [a, b] : edges) line_idx.push_back(static_cast<std::uint32_t>(a)), line_idx.push_back(static_cast<std::uint32_t>(b));

  std::vector<std::array<int, 3>> tris;
  st.cage_polygons = ngon_encode(cage.points, cage.faces, tris);
  std::vector<std::uint32_t> tri_idx;
  tri_idx.reserve(tris.size() * 3);
  for (const auto& t : tris)
    for (int v : t) tri_idx.push_back(static_cast<std::uint32_t>(v));

  tinygltf::Mesh mesh;
  mesh.name = name + "_cage";
  if (!line_idx.empty()) {
    tinygltf::Primitive lines;
    lines.mode = TINYGLTF_MODE_LINE;
    lines.attributes["POSITION"] = pos;
    lines.indices = builder.add_indices(line_idx, static_cast<std::uint32_t>(nv), name + "_cage_edges");
    mesh.primitives.push_back(lines);
  }
  if (!tri_idx.empty()) {
    tinygltf::Primitive faces;
    faces.mode = TINYGLTF_MODE_TRIANGLES;
    faces.attributes["POSITION"] = pos;
    faces.indices = builder.add_indices(tri_idx, static_cast<std::uint32_t>(nv), name + "_cage_ngons");
    mesh.primitives.push_back(faces);
  }
  if (mesh.primitives.empty()) throw std::invalid_argument("write_gltf: the cage has no polygons");

  // Subdivision tags for DCC tools (Blender shows them as custom properties).
  tinygltf::Value::Object extras;
  extras["quadcage_role"] = tinygltf::Value(std::string("control_cage"));
  std::vector<int> crease_pairs;
  std::vector<double> crease_sharp;
  for (const auto& c : cage.tags.creases) {
    crease_pairs.push_back(c.v0);
    crease_pairs.push_back(c.v1);
    crease_sharp.push_back(c.sharpness);
  }
  tinygltf::Value::Array crease_edges;
  for (size_t i = 0; i + 1 < crease_pairs.size(); i += 2)
    crease_edges.push_back(int_array({crease_pairs[i], crease_pairs[i + 1]}));
  extras["crease_edges"] = tinygltf::Value(std::move(crease_edges));
  extras["crease_sharpness"] = double_array(crease_sharp);
  std::vector<int> corner_v;
  std::vector<double> corner_s;
  for (const auto& c : cage.tags.corners) corner_v.push_back(c.v), corner_s.push_back(c.sharpness);
  extras["corner_vertices"] = int_array(corner_v);
  extras["corner_sharpness"] = double_array(corner_s);
  extras["t_vertices"] = int_array(cage.tags.t_vertices);
  mesh.extras = tinygltf::Value(std::move(extras));
  model.meshes.push_back(mesh);

  tinygltf::Node node;
  node.name = name + "_cage";
  node.mesh = static_cast<int>(model.meshes.size() - 1);
  model.nodes.push_back(node);
  model.scenes[0].nodes.push_back(static_cast<int>(model.nodes.size() - 1));

  st.cage_vertices = static_cast<std::int64_t>(nv);
  st.cage_edges = static_cast<std::int64_t>(edges.size());
  st.cage_triangles = static_cast<std::int64_t>(tris.size());
  model.extensionsUsed.push_back("FB_ngon_encoding");  // never extensionsRequired
}

void check_stream(std::ostream& os, const std::filesystem::path& target) {
  os.flush();
  if (!os) throw std::runtime_error("write failed for " + target.string() + " (disk full?)");
}

}  // namespace

std::filesystem::path sidecar_bin_path(const std::filesystem::path& gltf_path) {
  auto p = gltf_path;
  p.replace_extension(".bin");
  return p;
}

GltfWriteStats write_gltf(const std::filesystem::path& path, const TriSurface& surface,
                          const GltfOptions& options, const RawMesh* cage) {
  const std::string ext = lower(path.extension().string());
  if (ext != ".glb" && ext != ".gltf")
    throw UsageError("output " + path.string() + ": expected a .glb or .gltf extension");
  if (!(options.scale > 0) || !std::isfinite(options.scale))
    throw UsageError("glTF scale must be a finite number > 0");
  if (!(options.metallic >= 0 && options.metallic <= 1) || !(options.roughness >= 0 && options.roughness <= 1))
    throw UsageError("glTF metallic and roughness must lie in [0, 1]");
  for (double c : options.base_color)
    if (!(c >= 0 && c <= 1)) throw UsageError("glTF base colour components must lie in [0, 1]");
  check_output_path(path);

  const size_t nv = surface.points.size();
  if (nv == 0 || surface.triangles.empty()) throw std::invalid_argument("write_gltf: empty surface");
  if (surface.normals.size() != nv)
    throw std::invalid_argument("write_gltf: " + std::to_string(surface.normals.size()) + " normals for " +
                                std::to_string(nv) + " points");
  if (!options.vertex_colors.empty() && options.vertex_colors.size() != nv)
    throw std::invalid_argument("write_gltf: " + std::to_string(options.vertex_colors.size()) + " colours for " +
                                std::to_string(nv) + " points");
  for (const auto& c : options.vertex_colors)
    for (float x : c)
      if (!(x >= 0.0f && x <= 1.0f)) throw UsageError("glTF vertex colour components must lie in [0, 1]");
  if (nv > std::numeric_limits<std::uint32_t>::max() - 1u)
    throw std::invalid_argument("write_gltf: too many vertices for 32-bit indices");
  std::vector<std::uint32_t> idx;
  idx.reserve(surface.triangles.size() * 3);
  for (size_t t = 0; t < surface.triangles.size(); ++t)
    for (int v : surface.triangles[t]) {
      if (v < 0 || static_cast<size_t>(v) >= nv)
        throw std::invalid_argument("write_gltf: triangle " + std::to_string(t) + " has vertex index " +
                                    std::to_string(v) + " out of range");
      idx.push_back(static_cast<std::uint32_t>(v));
    }

  const std::string name = options.name.empty() ? path.stem().string() : options.name;
  GltfWriteStats st;
  st.vertices = static_cast<std::int64_t>(nv);
  st.triangles = static_cast<std::int64_t>(surface.triangles.size());

  tinygltf::Model model;
  model.asset.version = "2.0";
  model.asset.generator = std::string("quadcage ") + QC_VERSION;
  {
    tinygltf::Value::Object ax;
    ax["unit"] = tinygltf::Value(std::string("metre"));
    ax["scale"] = tinygltf::Value(options.scale);
    tinygltf::Value::Object root;
    root["quadcage"] = tinygltf::Value(std::move(ax));
    model.asset.extras = tinygltf::Value(std::move(root));
  }
  ModelBuilder builder(model);

  tinygltf::Material mat;
  mat.name = name + "_material";
  mat.pbrMetallicRoughness.baseColorFactor.assign(options.base_color.begin(), options.base_color.end());
  mat.pbrMetallicRoughness.metallicFactor = options.metallic;
  mat.pbrMetallicRoughness.roughnessFactor = options.roughness;
  mat.doubleSided = false;  // closed surfaces with consistent orientation
  model.materials.push_back(mat);

  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] = builder.add_vec3(to_floats(surface.points, options.scale, "point"), true,
                                                 name + "_positions");
  prim.attributes["NORMAL"] = builder.add_vec3(unit_floats(surface.normals), false, name + "_normals");
  if (!options.vertex_colors.empty()) {
    std::vector<float> rgb;
    rgb.reserve(nv * 3);
    for (const auto& c : options.vertex_colors) rgb.insert(rgb.end(), c.begin(), c.end());
    prim.attributes["COLOR_0"] = builder.add_vec3(rgb, false, name + "_colors");
  }
  prim.indices = builder.add_indices(idx, static_cast<std::uint32_t>(nv), name + "_indices", &st.index_bits);
  prim.material = 0;
  tinygltf::Mesh mesh;
  mesh.name = name;
  mesh.primitives.push_back(prim);
  model.meshes.push_back(mesh);

  tinygltf::Node node;  // named: tinygltf 2.7 writes an all-default Node as null
  node.name = name;
  node.mesh = 0;
  model.nodes.push_back(node);
  tinygltf::Scene scene;
  scene.name = name;
  scene.nodes.push_back(0);
  model.scenes.push_back(scene);
  model.defaultScene = 0;

  if (cage) add_cage(model, builder, *cage, options, name, st);
  builder.finish();
  st.buffer_bytes = static_cast<std::int64_t>(model.buffers[0].data.size());

  tinygltf::TinyGLTF gltf;
  if (ext == ".glb" || options.embed_buffers) {
    AtomicOutput out(path);
    {
      std::ofstream os(out.temp_path(), std::ios::binary);
      if (!os) throw UsageError("cannot write " + path.string() + ": " + std::strerror(errno));
      if (!gltf.WriteGltfSceneToStream(&model, os, kPrettyPrint, ext == ".glb"))
        throw std::runtime_error("tinygltf failed to serialise " + path.string());
      check_stream(os, path);
    }
    out.commit();
    return st;
  }

  // Side-car .bin: we write the bytes ourselves (tinygltf's file writer does not check errors and
  // names the .bin after the temporary), serialise the JSON with an empty buffer, then point the
  // buffer at the final .bin name. Both go to temporaries; the .bin is renamed first.
  const auto bin_path = sidecar_bin_path(path);
  st.bin_path = bin_path;
  AtomicOutput bin_out(bin_path);
  AtomicOutput json_out(path);
  {
    std::ofstream os(bin_out.temp_path(), std::ios::binary);
    if (!os) throw UsageError("cannot write " + bin_path.string() + ": " + std::strerror(errno));
    const auto& data = model.buffers[0].data;
    os.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
    check_stream(os, bin_path);
  }
  std::vector<unsigned char> data;
  data.swap(model.buffers[0].data);
  std::ostringstream json_text;
  if (!gltf.WriteGltfSceneToStream(&model, json_text, false, false))
    throw std::runtime_error("tinygltf failed to serialise " + path.string());
  nlohmann::json doc = nlohmann::json::parse(json_text.str());
  doc["buffers"][0]["uri"] = uri_encode(bin_path.filename().string());
  doc["buffers"][0]["byteLength"] = data.size();
  {
    std::ofstream os(json_out.temp_path(), std::ios::binary);
    if (!os) throw UsageError("cannot write " + path.string() + ": " + std::strerror(errno));
    os << doc.dump(2) << '\n';
    check_stream(os, path);
  }
  bin_out.commit();
  json_out.commit();
  return st;
}

}  // namespace qc::gltf
