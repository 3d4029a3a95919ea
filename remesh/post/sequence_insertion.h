// Internal to remesh/post/: the face splits that insert edge sequences (§3.4.2 rules for the
// new T-vertices), shared by face-count control (face_count.h) and fidelity refinement
// (fidelity.h).
#pragma once

#include "remesh/post/face_count.h"

#include <vector>

namespace qc {

/// The geometric sides of face f: chains of halfedges between its non-flat corners (a quad, or a
/// T-face whose other corners are flat T-vertex corners, §3.4.2, has four). False when f has a
/// non-convex corner or fewer than three non-flat corners.
bool geometric_sides(const PolyMesh& cage, const CageGeometry& geo, FaceHandle f, const CornerOptions& o,
                     std::vector<std::vector<HalfedgeHandle>>& sides);

/// Splits face `best` (four geometric corners, see geometric_sides) along its longer midline, the
/// segment between the middles of its two longer opposite sides, and extends the new T-vertices'
/// sequences (§3.4.2) with at most `budget` faces in all. A flat vertex near a side's middle ends
/// the midline instead of a new vertex (it stops being a T-vertex). Returns the faces added (0: no
/// split, because a side's middle lies on a tagged feature edge or the two ends share an edge).
int insert_sequence_through(PolyMesh& cage, CageGeometry& geo, FaceHandle best, int budget, const AdjustOptions& o);

/// Splits the face `tri` with three or with five or more geometric corners (its sides may hold
/// flat T-vertices) into one quad per corner around a new centre vertex, Catmull-Clark style:
/// each side's middle (a flat vertex near it, else a new vertex, as for midlines) is joined to the
/// centroid of the corners projected onto M, or to `centre` (a point of M) when given; then a face
/// with four corners is split too. New side vertices are T-vertices of the neighbours,
/// whose sequences are extended (§3.4.2) with at most `budget` faces in all. Returns the faces
/// added (0: a side's middle lies on a tagged feature edge).
int split_face_into_quads(PolyMesh& cage, CageGeometry& geo, FaceHandle tri, int budget, const AdjustOptions& o,
                          const Vec3d* centre = nullptr);

}  // namespace qc
