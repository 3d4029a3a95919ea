// qc::LevelTables: one refinement level as flat topology tables, the working representation of
// subdiv/ (the layout of OpenSubdiv's Vtr::Level: face-vertex, face-edge, edge-face, vertex-face
// and vertex-edge incidences as offset + index arrays, built once per level, no per-face vectors).
//
// Same content and orders as SubdivLevel (catmull_clark.h), which remains the public, per-face
// form: to_tables / to_level convert without changing any index or order, so refining or
// evaluating either gives bit-identical points. complete_tables derives the incidences, the
// non-manifold tags and the counter-clockwise vertex fans from the faces and edges with the rules
// of docs/subdivision.md ("Topology"); build_face_edges adds level-0 edges (one per vertex pair).
#pragma once

#include "subdiv/catmull_clark.h"

#include <array>
#include <span>
#include <vector>

namespace qc {

/// v.reserve(n); on Linux a large new buffer is also advised to use transparent huge pages
/// (madvise MADV_HUGEPAGE), so that the first touch of a refined level's arrays costs one page
/// fault per 2 MB instead of one per 4 KB (those faults took about a quarter of a level-3 run).
/// Call it on an empty vector, before the assign / resize / push_back that fills it.
void reserve_large(void* data, size_t bytes);
template <class T>
void reserve_large(std::vector<T>& v, size_t n) {
  v.reserve(n);
  reserve_large(static_cast<void*>(v.data()), v.capacity() * sizeof(T));
}
/// reserve_large(v, n) then v.assign(n, value).
template <class T>
void assign_large(std::vector<T>& v, size_t n, const T& value) {
  reserve_large(v, n);
  v.assign(n, value);
}

struct LevelTables {
  std::vector<Vec3d> points;
  // Faces: corners of face f are [face_offset[f], face_offset[f + 1]) of face_verts / face_edges
  // (edge from corner i to corner i + 1) / face_t (1 = the corner is a T-vertex of the face).
  std::vector<int> face_offset{0};
  std::vector<int> face_verts, face_edges;
  std::vector<char> face_t;
  std::vector<char> face_hole;
  std::vector<int> face_parent, face_parent_corner;  // empty at level 0
  std::vector<std::array<int, 2>> edges;
  // Rows in the orders of SubdivLevel: edge -> faces; vertex -> faces (+ corner index), edges.
  std::vector<int> edge_face_offset{0}, edge_faces;
  std::vector<int> vert_face_offset{0}, vert_faces, vert_face_corner;
  std::vector<int> vert_edge_offset{0}, vert_edges;
  std::vector<float> edge_sharpness, vert_sharpness;
  std::vector<VertexRule> rule;
  std::vector<char> edge_nonmanifold, vert_nonmanifold, vert_boundary, vert_ordered;
  std::vector<char> t_vertex;
  std::vector<int> t_face;
  // Parent component counts (vertices, faces, edges) of a refined level; -1 at level 0. Child
  // vertex i is the child of parent vertex i, then of face i - nv, then of edge i - nv - nf.
  std::array<int, 3> parent_counts{-1, -1, -1};

  int num_vertices() const { return static_cast<int>(points.size()); }
  int num_faces() const { return static_cast<int>(face_offset.size()) - 1; }
  int num_edges() const { return static_cast<int>(edges.size()); }
  int face_size(int f) const { return face_offset[f + 1] - face_offset[f]; }
  std::span<const int> fv(int f) const { return row(face_verts, face_offset, f); }
  std::span<const int> fe(int f) const { return row(face_edges, face_offset, f); }
  std::span<const char> ft(int f) const {
    return {face_t.data() + face_offset[f], static_cast<size_t>(face_size(f))};
  }
  std::span<const int> ef(int e) const { return row(edge_faces, edge_face_offset, e); }
  std::span<const int> vf(int v) const { return row(vert_faces, vert_face_offset, v); }
  std::span<const int> vfc(int v) const { return row(vert_face_corner, vert_face_offset, v); }
  std::span<const int> ve(int v) const { return row(vert_edges, vert_edge_offset, v); }
  /// Number of corners of face f that are not T-vertices.
  int geometric_size(int f) const;
  /// Edge index of the vertex pair, -1 if none.
  int find_edge(int a, int b) const;
  /// Appends face f (corners, T flags, edges may be empty for build_face_edges).
  void add_face(std::span<const int> corners, std::span<const char> t, std::span<const int> face_edge_ids);

 private:
  static std::span<const int> row(const std::vector<int>& data, const std::vector<int>& offset, int i) {
    return {data.data() + offset[i], static_cast<size_t>(offset[i + 1] - offset[i])};
  }
};

/// Level-0 edges from the face corners: one edge per distinct vertex pair in face order; a
/// degenerate edge (v,v) or an edge repeated within one face is a new, non-manifold instance (Vtr).
/// Then complete_tables with those non-manifold tags.
void build_face_edges(LevelTables& L);

/// Edge-face and vertex-face/edge rows, non-manifold and boundary tags, ordered fans (see
/// SubdivLevel). inherited_edge_nm / inherited_vert_nm (may be empty) are OR-ed into the tags.
/// `threads` order the fans in parallel (0 = all cores); the tables do not depend on it.
void complete_tables(LevelTables& L, const std::vector<char>& inherited_edge_nm,
                     const std::vector<char>& inherited_vert_nm, int threads = 1);

/// Vertex rules from vertex sharpness and the number of sharp incident edges (Sdc::Crease).
void compute_rules(LevelTables& L, int threads = 1);

/// Keeps a face's T flag only where the T-vertex structure is valid (catmull_clark.h) and fills
/// t_vertex / t_face.
void validate_t_vertices(LevelTables& L);

/// Conversions, index for index (to_level fills SubdivLevel's provenance from parent_counts).
LevelTables to_tables(const SubdivLevel& level);
SubdivLevel to_level(const LevelTables& tables);

}  // namespace qc
