// qc::RawMesh: a polygon soup exactly as a file describes it (before any repair), plus the
// OpenSubdiv-style tags of OBJ `t` lines. Readers produce it (core/io.h); repair turns it into
// manifold OpenMesh meshes (core/repair.h); subdiv/ may refine it directly (non-manifold cages).
#pragma once

#include "core/mesh_types.h"

#include <string>
#include <vector>

namespace qc {

/// Boundary interpolation, OpenSubdiv's Sdc::Options::VtxBoundaryInterpolation.
enum class BoundaryInterpolation { None, EdgeOnly, EdgeAndCorner };
/// Crease method, OpenSubdiv's Sdc::Options::CreasingMethod.
enum class CreaseMethod { Uniform, Chaikin };

struct CreaseTag { int v0 = -1, v1 = -1; double sharpness = 0.0; };
struct CornerTag { int v = -1; double sharpness = 0.0; };

/// Tags as in ../shared/osd-shapes/README.md. Defaults are OpenSubdiv's regression defaults.
/// Vertex and face indices are 0-based indices into RawMesh::points / RawMesh::faces.
struct MeshTags {
  std::vector<CreaseTag> creases;   // `t crease`: edge pairs with sharpness (10 = infinitely sharp)
  std::vector<CornerTag> corners;   // `t corner`
  std::vector<int> holes;           // `t hole`: face indices
  BoundaryInterpolation boundary = BoundaryInterpolation::EdgeOnly;  // `t interpolateboundary`
  bool boundary_tagged = false;     // true when the file set `t interpolateboundary`
  CreaseMethod crease_method = CreaseMethod::Uniform;                // `t creasemethod`
  bool smooth_triangles = false;    // `t smoothtriangles smooth`
  std::vector<int> t_vertices;      // `t tvertex N/0/0 v...` (quadcage's own tag, see docs/formats.md)
  std::vector<std::string> unsupported;  // names of tags we read but do not support (vertexedit, ...), each once
  bool empty() const {
    return creases.empty() && corners.empty() && holes.empty() && t_vertices.empty() && !boundary_tagged &&
           crease_method == CreaseMethod::Uniform && !smooth_triangles;
  }
};

struct RawMesh {
  std::vector<Vec3d> points;
  std::vector<std::vector<int>> faces;  // 0-based vertex indices, as listed in the file
  std::vector<long> face_lines;         // source line (text formats) or 0 per face, for error messages
  MeshTags tags;
  std::string source;                   // file name used in error messages
  /// Optional per-vertex normals (same size as points, or empty). Readers leave it empty; writers
  /// use it for WriteOptions::write_normals (computed from the faces when empty).
  std::vector<Vec3d> normals;
  /// Non-fatal oddities the reader resolved by a documented rule ("FILE:LINE: what"), e.g. the
  /// kitten_messy.off face lines (docs/formats.md).
  std::vector<std::string> warnings;
};

/// The mesh as an indexed polygon list: vertex order preserved (deleted elements skipped), each
/// face's vertices in its halfedge order. No tags.
RawMesh to_raw_mesh(const PolyMesh& mesh);
RawMesh to_raw_mesh(const TriMesh& mesh);

}  // namespace qc
