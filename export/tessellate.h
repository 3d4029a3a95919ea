// qc::gltf::tessellate: a refined (limit) surface as a conforming triangle mesh for glTF.
//
// Input: a qc::SurfaceMesh (subdiv/surface_mesh.h): points P (#V), optional unit normals N (#V),
// polygon faces F that list T-vertices as corners. Output: a TriSurface with the same vertices
// (same indices, so tags and T-vertex flags still apply), unit normals per vertex and triangles T
// (#T x 3, counter-clockwise as the polygons).
//
// Conformity (paper §5: T-vertices are resolved by the subdivision, the tessellation must not
// re-introduce T-junctions): every polygon is triangulated over ALL its corners, T-vertices
// included, so every polygon edge of the input appears as a triangle edge and two faces sharing
// an edge in the polygon mesh share it in the triangle mesh. A closed (watertight) polygon mesh
// therefore gives a closed triangle mesh. Optionally, T-junctions that a face does not list
// (a vertex lying on an edge of the face but used only by the faces on the other side) are found
// and inserted as corners first (TessellateOptions::insert_missing_t_vertices).
//
// Triangulation: quads use the shorter diagonal unless that one gives a folded or degenerate
// triangle; n-gons (n >= 5, typically quads holding T-vertices) use an O(n^3) dynamic programme
// over the polygon that minimises, lexicographically, (number of bad triangles, sum of triangle
// perimeters), i.e. a minimum-weight triangulation that avoids triangles folded against the
// polygon's Newell normal and slivers formed by a T-vertex and its two collinear neighbours.
#pragma once

#include "subdiv/surface_mesh.h"

#include <array>
#include <cstdint>
#include <unordered_set>
#include <utility>
#include <vector>

namespace qc::gltf {

/// A conforming triangle mesh with per-vertex unit normals.
struct TriSurface {
  std::vector<Vec3d> points;                 // #V
  std::vector<Vec3d> normals;                // #V, unit length
  std::vector<std::array<int, 3>> triangles; // #T, counter-clockwise, indices into points
};

/// Triangles whose quality 4*sqrt(3)*area / (sum of squared edge lengths) (1 = equilateral) is
/// below this count as "bad" (slivers) when choosing a triangulation.
inline constexpr double kMinTriangleQuality = 0.02;

struct TessellateOptions {
  /// Find T-junctions the faces do not list (an edge a-b of one face matched by a chain
  /// a-t1-...-b of boundary half-edges on the other side) and add those vertices as corners.
  /// Default true; it only changes faces whose edge has no twin, so it is a no-op on conforming input.
  bool insert_missing_t_vertices = true;
};

struct TessellateStats {
  std::int64_t input_faces = 0;
  std::int64_t triangles_in = 0;    // input faces that were already triangles
  std::int64_t quads = 0;
  std::int64_t ngons = 0;           // faces with >= 5 corners (T-vertex faces)
  std::int64_t t_vertex_faces = 0;  // faces listing at least one flagged T-vertex
  std::int64_t inserted_t_vertices = 0;   // corners added by insert_missing_t_vertices
  std::int64_t bad_triangles = 0;   // folded or below kMinTriangleQuality after the best choice
  std::int64_t normals_computed = 0;  // vertices whose normal was computed, not taken from input
  std::int64_t skipped_faces = 0;   // faces with < 3 distinct corners (dropped)
};

struct TessellateResult {
  TriSurface mesh;
  TessellateStats stats;
};

/// Tessellates a SurfaceMesh. Throws std::invalid_argument on a malformed SurfaceMesh (index out
/// of range, normals/t_vertex arrays of the wrong size): that is a bug upstream, not bad input.
TessellateResult tessellate(const SurfaceMesh& surface, const TessellateOptions& options = {});

/// Edges (vertex pairs, key chord_key(a, b) with a < b) a triangulation must not add as a chord:
/// tessellate passes every edge of the surface, so that a diagonal never duplicates an existing
/// edge (a duplicate makes the welded triangle mesh non-manifold; docs/gltf.md). Triangulations
/// are ranked by such chords first, so one is used only when every triangulation needs one.
using ChordSet = std::unordered_set<std::uint64_t>;
inline std::uint64_t chord_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}

/// Triangulates one polygon (indices into points) with the rule above; appends to out.
/// Returns the number of bad triangles of the chosen triangulation. forbidden: see ChordSet
/// (nullptr = none); the chords used are added to it.
int triangulate_polygon(const std::vector<Vec3d>& points, const std::vector<int>& polygon,
                        std::vector<std::array<int, 3>>& out, double min_quality = kMinTriangleQuality,
                        ChordSet* forbidden = nullptr);

/// FB_ngon_encoding triangulation of polygons: each polygon with n corners becomes n-2 fan
/// triangles (first, i, i+1) from a corner chosen so that its first index differs from the
/// previous polygon's (the start is rotated to the first corner that differs, preferring corners
/// whose fan has no folded/sliver triangle). Polygons with < 3 corners are skipped.
/// Appends triangles to out; returns the number of polygons encoded.
std::int64_t ngon_encode(const std::vector<Vec3d>& points, const std::vector<std::vector<int>>& polygons,
                         std::vector<std::array<int, 3>>& out);

/// Boundary edges of a triangle mesh after welding by index (undirected edges used by exactly one
/// triangle), plus non-manifold edges (used by more than two). A closed mesh has none of either.
struct EdgeCheck {
  std::int64_t boundary_edges = 0;
  std::int64_t nonmanifold_edges = 0;
  std::int64_t inconsistent_edges = 0;  // interior edges traversed twice in the same direction
};
EdgeCheck check_edges(const std::vector<std::array<int, 3>>& triangles);

/// Angle-weighted unit vertex normals of a triangle mesh (zero-area triangles ignored; vertices
/// with no valid triangle get (0,0,1)).
std::vector<Vec3d> vertex_normals(const std::vector<Vec3d>& points,
                                  const std::vector<std::array<int, 3>>& triangles);

}  // namespace qc::gltf
