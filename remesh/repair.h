// Input repair (issue 2): turns a RawMesh into manifold OpenMesh meshes and reports what it did.
// Welds exact duplicate vertices, drops unused vertices, degenerate and duplicate faces, splits
// non-manifold vertices and edges into manifold pieces, makes orientation consistent per component,
// keeps every component. NaN/Inf and bad indices are errors (already raised by the readers).
#pragma once

#include "remesh/raw_mesh.h"

#include <string>
#include <vector>

namespace qc {

struct RepairOptions {
  bool weld_exact_duplicates = true;   // merge vertices with bit-identical coordinates
  bool orient_consistently = true;     // flip faces so each component is consistently oriented
};

struct RepairReport {
  int welded_vertices = 0;       // vertices merged into an identical twin
  int unused_vertices = 0;       // vertices referenced by no face, dropped
  int degenerate_faces = 0;      // faces with < 3 distinct vertices or zero area, dropped
  int duplicate_faces = 0;       // faces with the same vertex set as an earlier face, dropped
  int nonmanifold_edges_split = 0;
  int nonmanifold_vertices_split = 0;
  int flipped_faces = 0;         // faces reoriented for consistency
  int components = 0;
  bool changed() const {
    return welded_vertices || unused_vertices || degenerate_faces || duplicate_faces ||
           nonmanifold_edges_split || nonmanifold_vertices_split || flipped_faces;
  }
  std::vector<std::string> lines() const;  // human-readable summary, one line per nonzero item
};

/// Repairs and builds a manifold polygon mesh (n-gons kept). Vertex property prop::kInputIndex holds
/// the index of each vertex in the raw mesh (duplicated copies of split vertices share it).
/// Throws InputError when nothing usable is left (no faces).
PolyMesh build_polymesh(const RawMesh& raw, RepairReport* report = nullptr, const RepairOptions& options = {});
/// Same, then triangulates polygons (fan from the best corner) into a triangle mesh.
TriMesh build_trimesh(const RawMesh& raw, RepairReport* report = nullptr, const RepairOptions& options = {});

/// Convenience: read_raw_mesh + build_trimesh.
TriMesh load_trimesh(const std::string& path, RepairReport* report = nullptr);
/// Convenience: read_raw_mesh + build_polymesh.
PolyMesh load_polymesh(const std::string& path, RepairReport* report = nullptr);

}  // namespace qc
