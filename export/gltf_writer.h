// qc::gltf::write_gltf: a tessellated limit surface (and optionally its control cage) as glTF 2.0.
//
// Container by extension: ".glb" binary (one BIN chunk), ".gltf" JSON with the buffer embedded as a
// data URI (GltfOptions::embed_buffers) or in a side-car "<stem>.bin" next to it (default).
// Content (glTF 2.0 core only, validated with the Khronos glTF-Validator in the tests):
// - scene 0 = node "<name>" -> mesh "<name>": one TRIANGLES primitive, POSITION (float, accessor
//   min/max computed from the stored floats), NORMAL (float, unit length), indices uint16 when
//   every index fits below the primitive-restart value 65535, uint32 otherwise; COLOR_0 (float
//   VEC3) when GltfOptions::vertex_colors is given; one PBR metallic-roughness material
//   "<name>_material".
// - with a cage: node "<name>_cage" -> mesh "<name>_cage" with two primitives sharing one POSITION
//   accessor (the cage's points in cage order, so vertex i of the glTF is vertex i of the cage):
//   LINES (each undirected polygon edge once, sorted) and TRIANGLES encoding the polygons with the
//   FB_ngon_encoding convention (each polygon a fan from its first corner; consecutive polygons
//   never share their first index, so importers can recover the n-gons). "FB_ngon_encoding" is
//   listed in extensionsUsed only, never in extensionsRequired (a plain viewer shows triangles).
//   The mesh's extras carry the subdivision tags: {"quadcage_role": "control_cage",
//   "crease_edges": [[v0,v1],...], "crease_sharpness": [...], "corner_vertices": [...],
//   "corner_sharpness": [...], "t_vertices": [...]} (cage vertex indices).
// - bufferViews 4-byte aligned with targets; asset.generator "quadcage VERSION"; unit metres
//   (glTF's unit): coordinates are multiplied by GltfOptions::scale (e.g. 0.001 for millimetres).
// Output is atomic (core/atomic_file.h): temporaries beside the targets, renamed at the end; for
// a side-car .bin both files are temporaries and the .gltf's buffer uri names the final .bin.
#pragma once

#include "export/tessellate.h"
#include "core/raw_mesh.h"

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace qc::gltf {

struct GltfOptions {
  /// Coordinates are multiplied by this factor on output (glTF's unit is the metre). Default 1
  /// (input already in metres). Must be finite and > 0.
  double scale = 1.0;
  /// ".gltf" only: embed the buffer as a base64 data URI instead of writing "<stem>.bin" beside it.
  /// Default false (side-car .bin). Ignored for ".glb".
  bool embed_buffers = false;
  /// Name of the scene, node, mesh ("<name>") and cage ("<name>_cage"). Default empty: the output
  /// file's stem.
  std::string name;
  /// PBR metallic-roughness material of the surface: linear RGBA base colour, metallic, roughness.
  /// Defaults: light grey (0.8, 0.8, 0.8, 1), metallic 0 (dielectric), roughness 0.5.
  std::array<double, 4> base_color{0.8, 0.8, 0.8, 1.0};
  double metallic = 0.0;
  double roughness = 0.5;
  /// Per surface vertex linear RGB in [0, 1], written as COLOR_0 (float VEC3; glTF multiplies it
  /// with the base colour, so keep that white for exact colours). Empty (default): no COLOR_0.
  std::vector<std::array<float, 3>> vertex_colors;
};

struct GltfWriteStats {
  std::int64_t vertices = 0;         // surface vertices written
  std::int64_t triangles = 0;        // surface triangles written
  int index_bits = 0;                // 16 or 32 (surface indices)
  std::int64_t cage_vertices = 0;
  std::int64_t cage_edges = 0;       // LINES segments
  std::int64_t cage_triangles = 0;   // FB_ngon_encoding triangles
  std::int64_t cage_polygons = 0;
  std::int64_t buffer_bytes = 0;     // size of the binary buffer
  std::filesystem::path bin_path;    // side-car .bin (empty when none)
};

/// Writes surface (and cage, when not null) to path (.glb or .gltf). Throws qc::UsageError for an
/// unsupported extension, an unwritable path or invalid options; std::invalid_argument for an
/// empty or malformed surface (indices out of range, normal count mismatch).
GltfWriteStats write_gltf(const std::filesystem::path& path, const TriSurface& surface,
                          const GltfOptions& options = {}, const RawMesh* cage = nullptr);

/// The side-car buffer path write_gltf uses for a ".gltf" target: same folder, "<stem>.bin".
std::filesystem::path sidecar_bin_path(const std::filesystem::path& gltf_path);

}  // namespace qc::gltf
