// T-vertices of a quad-dominant cage (paper §3.4.2): detection, edge-sequence extension and
// removal. Corners, their kinds and features as defined in cage_geometry.h.
//
// - T-vertex: an interior vertex of valence 3 with exactly one flat corner (the "larger quad" of
//   §3.4.2); its stem is the one incident edge that does not bound the face with the flat corner.
// - edge sequence: the chain of edges that starts at a T-vertex with its stem and continues
//   straight (through the opposite edge) across interior regular vertices (valence 4, four quads).
#pragma once

#include "remesh/post/cage_geometry.h"

#include <vector>

namespace qc {

/// One T-vertex: the vertex, the halfedge of its flat corner (to_vertex(flat) = vertex, face(flat) is
/// the larger face), and its stem (outgoing halfedge of the edge that does not bound that face).
struct TVertex {
  VertexHandle vertex;
  HalfedgeHandle flat;
  HalfedgeHandle stem;
};

/// Is v a T-vertex (see the header comment)? Fills *out when it is.
bool is_t_vertex(const CageGeometry& geo, VertexHandle v, const CornerOptions& options, TVertex* out = nullptr);
/// All T-vertices, ordered by vertex index.
std::vector<TVertex> find_t_vertices(const CageGeometry& geo, const CornerOptions& options);
/// Writes prop::kTVertex (VPropHandleT<bool>, created when absent) and returns the count.
int tag_t_vertices(PolyMesh& cage, const SurfaceIndex* surface, const CornerOptions& options);

// ---------------------------------------------------------------------------------------------
// Edge-sequence extension (§3.4.2, first half)

/// The faces an edge sequence may cross: quads of quasi-perpendicular corners (the paper's
/// "regular quad regions"), or any convex face with four non-flat corners.
enum class SequenceFaces { RegularQuads, ConvexQuads };

struct TExtendOptions {
  CornerOptions corners;
  SequenceFaces through = SequenceFaces::RegularQuads;
  /// The extension stops when the exit point on the opposite side of the next face lies closer than
  /// close_fraction × (side length) to a vertex of that side ("sufficiently close to nearby edges");
  /// when that vertex is a T-vertex facing the sequence, the two are connected instead (met).
  double close_fraction = 0.25;
  /// Maximum number of quads split per sequence (0 = no limit other than the face count).
  int max_faces_per_sequence = 0;
  /// An extension that ends neither at another T-vertex (both resolved) nor at the boundary, but
  /// close to a parallel sequence, at an irregular face or a feature, only moves its T-vertex; when
  /// it split more than this many quads it is undone (a runaway row of thinner quads). Ours: without
  /// it (-1) the hand at 3,800 vertices went from 3,477 to 9,000 faces; 20 kept the best quads at
  /// 3,000 faces on rockerarm and hand (docs/postprocess.md). 0 = keep only extensions
  /// that end; -1 = keep all (the paper's rule as written).
  int max_unended_faces = 20;
};

struct TExtendStats {
  int t_vertices_before = 0, t_vertices_after = 0;
  int sequences_extended = 0;   // T-vertices whose sequence was extended by at least one split
  int sequences_met = 0;        // extensions that ended at another T-vertex (both resolved)
  int sequences_to_boundary = 0;
  int faces_added = 0;          // quads split (kept)
  int sequences_undone = 0;     // extensions undone (max_unended_faces)
  int faces_undone = 0;         // quads split by them and merged again
};

/// Extends the edge sequence ending at each T-vertex through regular quad regions by splitting the
/// quads it crosses, until it meets another T-vertex, the boundary, a feature edge, an irregular face,
/// or gets close to a parallel sequence (§3.4.2). New vertices are back-projected onto M.
TExtendStats extend_t_vertex_sequences(PolyMesh& cage, const SurfaceIndex& M, const TExtendOptions& options = {});

/// One step of an extension: the inserted edge and the vertex it ends at on the split opposite
/// side (invalid when the step connected to an existing T-vertex).
struct SequenceStep {
  EdgeHandle edge;
  VertexHandle vertex;
};

/// Extends one sequence: v must be a T-vertex (flat corner in face(flat)). Returns faces added and
/// sets *met / *boundary; appends the steps to *steps when given (no garbage collection, so the
/// handles stay valid). When it stopped at a face it may not cross (options.through), sets
/// *blocked_valence to that face's corner count, the sequence's end included (else 0). Exposed for
/// the sequence insertions of face-count control and fidelity refinement and for the T-chains of
/// the all-quad output (t_chains.h); max_faces 0 = unlimited.
int extend_one_sequence(PolyMesh& cage, CageGeometry& geo, const TVertex& t, const TExtendOptions& options,
                        int max_faces, bool* met, bool* boundary, std::vector<SequenceStep>* steps = nullptr,
                        int* blocked_valence = nullptr);

/// Undoes the steps of extend_one_sequence, newest first: removes each inserted edge, then the
/// vertex it split the opposite side with (no garbage collection).
void undo_sequence_steps(PolyMesh& cage, const std::vector<SequenceStep>& steps);

// ---------------------------------------------------------------------------------------------
// Removal of short / crowded sequences (§3.4.2, second half)

struct TRemoveOptions {
  CornerOptions corners;
  /// Only sequences whose both ends are T-vertices (or one end on a flat boundary vertex) are
  /// removable. Sequences with fewer edges than this are removed.
  int min_sequence_edges = 2;
  /// A sequence is removed when its mean distance to the nearest parallel sequence (measured along
  /// the crossing edges) is below close_fraction × the median edge length of the cage.
  double close_fraction = 0.35;
};

struct TRemoveStats {
  int sequences_found = 0;
  int removed_short = 0;
  int removed_close = 0;
  int faces_removed = 0;
  int t_vertices_before = 0, t_vertices_after = 0;
};

/// One edge sequence: halfedges from the start T-vertex along the sequence.
struct EdgeSequence {
  std::vector<HalfedgeHandle> halfedges;
  bool end_is_t = false;         // last vertex is a T-vertex whose stem is the last edge
  bool end_is_boundary = false;  // last vertex is a boundary vertex of valence 3 with a flat angle
};

/// Walks the sequence starting at T-vertex t (stem first).
EdgeSequence trace_sequence(const CageGeometry& geo, const TVertex& t, const CornerOptions& options);

/// Removes removable sequences that are too short or too close to their neighbours; the vertices
/// left with valence 2 are dissolved. Feature edges and feature vertices are never touched.
TRemoveStats remove_short_sequences(PolyMesh& cage, const SurfaceIndex& M, const TRemoveOptions& options = {});

/// What remove_sequence does with the sequence's start vertex.
enum class SequenceStart { Keep, Dissolve };

/// Removes the edges of `seq` and dissolves the vertices left with valence 2 (interior vertices; the
/// start with SequenceStart::Dissolve; the end when seq.end_is_t or seq.end_is_boundary). Returns the
/// number of faces removed (0 when the removal is not valid). Does not garbage-collect.
int remove_sequence(PolyMesh& cage, CageGeometry& geo, const EdgeSequence& seq, SequenceStart start,
                    const CornerOptions& options = {});

/// At w = to_vertex(h), an interior valence-4 vertex, are the two edges crossing the line
/// (h, straight continuation) collinear within the flat tolerance (3D angle)?
bool crossing_is_straight(const PolyMesh& cage, HalfedgeHandle h, const CornerOptions& options);

/// Dissolves interior, non-feature vertices of valence 2 with a flat corner whose two faces keep >= 3
/// vertices (the vertex is collapsed into one neighbour). Returns the number dissolved. No garbage
/// collection. Valence-2 vertices have no defined limit normal in Catmull-Clark subdivision.
int dissolve_valence2_vertices(PolyMesh& cage, const CageGeometry& geo, const CornerOptions& options);

}  // namespace qc
