// qc::gltf::read_gltf / read_gltf_mesh: the triangles of a .glb/.gltf file as a RawMesh, for the
// round-trip tests and for `quadcage stats` (which dispatches .glb/.gltf here).
//
// Every TRIANGLES (also TRIANGLE_STRIP / TRIANGLE_FAN) primitive of every mesh instanced by the
// default scene's node tree (all root nodes when the file has no scene; every mesh once, untransformed,
// when it has no nodes) is read, with the node's world transform (matrix or TRS, composed
// parent-to-child) applied to positions (and its inverse transpose to normals). Vertices are
// welded by index per primitive: each primitive contributes its POSITION array once, its indices
// (or 0..count-1 without indices) are offset into it; no positional welding across primitives.
// Accessors may be float or normalised/unnormalised integers, interleaved (byteStride) and sparse.
// LINES/POINTS primitives are ignored. Meshes our writer marks as the control cage
// (extras.quadcage_role == "control_cage") are skipped unless GltfReadOptions::include_cage.
// Any malformed file (parse errors, accessors out of buffer bounds, indices out of range, no
// triangles at all) raises qc::InputError "FILE: what".
#pragma once

#include "core/raw_mesh.h"

#include <cstdint>
#include <filesystem>
#include <vector>

namespace qc::gltf {

struct GltfReadOptions {
  /// Also read meshes marked as quadcage control cages (extras.quadcage_role). Default false:
  /// `stats` measures the surface, not the cage drawn beside it.
  bool include_cage = false;
};

struct GltfReadResult {
  RawMesh mesh;                   // triangles (faces of 3), world-space points, source = file name
  std::vector<Vec3d> normals;     // per point, unit (world space); empty unless every read
                                  // primitive has a NORMAL attribute
  std::int64_t primitives = 0;    // triangle primitives read
  std::int64_t mesh_instances = 0;  // (node, mesh) pairs read
  std::int64_t skipped_primitives = 0;  // non-triangle primitives and cage meshes skipped
};

/// Reads a .glb or .gltf file (format by content: "glTF" magic = binary).
GltfReadResult read_gltf(const std::filesystem::path& path, const GltfReadOptions& options = {});

/// read_gltf(path).mesh.
RawMesh read_gltf_mesh(const std::filesystem::path& path);

}  // namespace qc::gltf
