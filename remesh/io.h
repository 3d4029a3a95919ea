// Mesh file readers and writers (OBJ, OFF, PLY ascii/binary incl. tristrips, STL ascii/binary;
// glTF is read by export/gltf_reader). Strict own readers: every malformed file raises
// qc::InputError "FILE:LINE: what" (binary formats: "FILE: what (byte N)").
#pragma once

#include "remesh/raw_mesh.h"

#include <filesystem>

namespace qc {

enum class MeshFormat { Obj, Off, Ply, Stl, Gltf, Unknown };

/// Format from the file extension (case-insensitive); Unknown when not recognised.
MeshFormat format_from_extension(const std::filesystem::path& path);

/// Reads any supported polygon/triangle file into a RawMesh. No repair is done here, but NaN/Inf
/// coordinates, out-of-range or negative indices, truncation, empty files are InputErrors.
RawMesh read_raw_mesh(const std::filesystem::path& path);

struct WriteOptions {
  int precision = 17;          // significant digits for coordinates (17 = lossless double)
  bool write_normals = false;  // OBJ `vn` / PLY nx,ny,nz from the mesh's vertex normals
  bool binary_ply = false;     // PLY: binary_little_endian instead of ascii
};

/// Writes a polygon mesh to OBJ, OFF or PLY (by extension), atomically (remesh/atomic_file.h).
/// OBJ output also writes `tags` as OpenSubdiv `t` lines (creases, corners, tvertex).
void write_mesh(const std::filesystem::path& path, const RawMesh& mesh, const WriteOptions& options = {});
void write_mesh(const std::filesystem::path& path, const PolyMesh& mesh, const MeshTags& tags = {},
                const WriteOptions& options = {});
void write_mesh(const std::filesystem::path& path, const TriMesh& mesh, const WriteOptions& options = {});

}  // namespace qc
