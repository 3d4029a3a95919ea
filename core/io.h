// Mesh file readers and writers (OBJ, OFF, PLY ascii/binary incl. tristrips, STL ascii/binary;
// glTF is read by export/gltf_reader). Strict own readers: every malformed file raises
// qc::InputError "FILE:LINE: what" (binary formats: "FILE: what (byte N)").
#pragma once

#include "core/raw_mesh.h"

#include <filesystem>

namespace qc {

enum class MeshFormat { Obj, Off, Ply, Stl, Gltf, Unknown };

/// Format from the file extension (case-insensitive); Unknown when not recognised.
MeshFormat format_from_extension(const std::filesystem::path& path);

/// Reads any supported polygon/triangle file into a RawMesh (format by extension; an unknown
/// extension is sniffed from the content; .gltf/.glb are an InputError here). No repair is done,
/// but NaN/Inf coordinates, out-of-range or invalid indices, faces with < 3 vertices, truncation,
/// header counts larger than the file, empty files, directories and unreadable paths are
/// InputErrors. Rules applied to malformed but unambiguous input (the kitten_messy.off face lines)
/// are listed in RawMesh::warnings. Exact accepted syntax: docs/formats.md.
RawMesh read_raw_mesh(const std::filesystem::path& path);

struct WriteOptions {
  int precision = 17;          // significant digits for coordinates, 1..17 (17 = lossless double,
                               // shortest round-trip form); outside 1..17: UsageError
  bool write_normals = false;  // OBJ `vn` (f v//vn), OFF as NOFF, PLY nx,ny,nz: RawMesh::normals when given,
                               // else area-weighted (Newell) face normals summed per vertex, unit length
  bool binary_ply = false;     // PLY: binary_little_endian instead of ascii
};

/// Writes a polygon mesh to OBJ, OFF or PLY (by extension, case-insensitive; other extensions are a
/// qc::UsageError), atomically (core/atomic_file.h). Coordinates are lossless at precision 17
/// (shortest round-trip form). OBJ output also writes `tags` as OpenSubdiv `t` lines (one
/// `t crease 2/1/0 v0 v1 s` per crease edge, `t corner 1/1/0 v s`, `t hole`, `t tvertex`,
/// interpolateboundary / creasemethod / smoothtriangles when not default); OFF and PLY drop tags.
/// PolyMesh / TriMesh: vertex order preserved (see to_raw_mesh in core/raw_mesh.h).
void write_mesh(const std::filesystem::path& path, const RawMesh& mesh, const WriteOptions& options = {});
void write_mesh(const std::filesystem::path& path, const PolyMesh& mesh, const MeshTags& tags = {},
                const WriteOptions& options = {});
void write_mesh(const std::filesystem::path& path, const TriMesh& mesh, const WriteOptions& options = {});

}  // namespace qc
