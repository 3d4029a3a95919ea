// Input repair: turns a RawMesh into manifold OpenMesh meshes and reports what it did (no paper
// section: the paper assumes a clean manifold input; these are quadcage's rules for real files).
// Welds exact duplicate vertices, drops unused vertices, degenerate and duplicate faces, splits
// non-manifold vertices and edges into manifold pieces, makes orientation consistent per component,
// keeps every component. NaN/Inf and bad indices are errors (already raised by the readers).
//
// Order of the steps (each count below refers to the state after the previous steps):
//  1. vertices referenced by no face are dropped (unused_vertices);
//  2. referenced vertices with exactly equal coordinates (-0 == +0) are welded into the one with the
//     smallest index (welded_vertices);
//  3. faces with a repeated vertex or zero (Newell) area are dropped (degenerate_faces), then faces
//     with the same vertex set as an earlier face, in either orientation (duplicate_faces); vertices
//     left without faces count as unused too;
//  4. (build_trimesh only) polygons are triangulated;
//  5. an edge with more than two faces keeps the first face and the first later face that runs the
//     other way (else the second face); the other faces are detached from it (nonmanifold_edges_split),
//     and among them again each is paired with the next one running the other way (two closed
//     tetrahedra sharing an edge come out as two closed tetrahedra);
//  6. faces are oriented by a BFS over the glued edges, per component; the orientation with fewer
//     flips is kept (flipped_faces); an edge whose faces cannot agree (Moebius strip) is cut
//     (nonorientable_edges_cut);
//  7. each vertex is duplicated per fan of faces glued around it (duplicated_vertices counts all
//     copies; nonmanifold_vertices_split counts input vertices with several fans that are not the
//     end of a cut of step 5 or 6).
#pragma once

#include "core/raw_mesh.h"

#include <string>
#include <vector>

namespace qc {

/// Whether the built mesh carries OpenMesh's vertex and face normal properties.
enum class MeshNormals {
  kComputed,  // present, computed (update_normals)
  kNone,      // released (has_vertex_normals() false): a reference surface M, whose normals come
              // from SurfaceIndex and the curvature estimator; 48 bytes per vertex and face less
};

struct RepairOptions {
  bool weld_exact_duplicates = true;   // merge vertices with exactly equal coordinates
  bool orient_consistently = true;     // flip faces so each component is consistently oriented
                                       // (false: edges whose two faces disagree are cut instead)
  MeshNormals normals = MeshNormals::kComputed;
};

struct RepairReport {
  int welded_vertices = 0;       // vertices merged into an identical twin
  int unused_vertices = 0;       // vertices referenced by no (kept) face, dropped
  int degenerate_faces = 0;      // faces with < 3 distinct vertices or zero area, dropped
  int duplicate_faces = 0;       // faces with the same vertex set as an earlier face, dropped
  int nonmanifold_edges_split = 0;     // edges with > 2 faces
  int nonmanifold_vertices_split = 0;  // vertices with several fans (not caused by an edge cut)
  int nonorientable_edges_cut = 0;     // edges cut because their faces could not be oriented alike
  int duplicated_vertices = 0;   // extra vertex copies created by all splits
  int flipped_faces = 0;         // faces reoriented for consistency
  int triangulated_polygons = 0; // build_trimesh: polygons with > 3 vertices split into triangles
  int isolated_faces = 0;        // faces OpenMesh refused, added with their own vertex copies (expected 0)
  int components = 0;            // connected components (faces sharing vertices) of the result
  int vertices = 0, faces = 0;   // size of the result
  bool changed() const {
    return welded_vertices || unused_vertices || degenerate_faces || duplicate_faces || nonmanifold_edges_split ||
           nonmanifold_vertices_split || nonorientable_edges_cut || duplicated_vertices || flipped_faces ||
           isolated_faces;
  }
  std::vector<std::string> lines() const;  // human-readable summary, one line per nonzero item
};

/// Repairs and builds a manifold polygon mesh (n-gons kept). Vertex property prop::kInputIndex holds
/// the index of each vertex in the raw mesh (duplicated copies of split vertices share it; a welded
/// vertex holds the smallest index of its twins). Vertices keep the raw order; copies come last.
/// Throws InputError "FILE: no usable faces after repair" when nothing usable is left.
PolyMesh build_polymesh(const RawMesh& raw, RepairReport* report = nullptr, const RepairOptions& options = {});
/// Same, but polygons are triangulated first (convex: fan from the corner that maximises the minimal
/// angle; non-convex: ear clipping in the plane of the Newell normal).
TriMesh build_trimesh(const RawMesh& raw, RepairReport* report = nullptr, const RepairOptions& options = {});


}  // namespace qc
