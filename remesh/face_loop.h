// Boundary walk of a merged face (header-only), shared by quad extraction (§3.4: triangle pairs
// whose diagonal is removed) and defect pairing (a path of faces re-split as one polygon).
#pragma once

#include "core/mesh_types.h"

#include <vector>

namespace qc {

/// Walks the boundary of the face obtained by merging faces across the halfedges for which
/// crosses(n) is true: from `start`, each step takes next(h) and, while that crosses, moves on to
/// next(opposite(n)). Fills `out` with the boundary halfedges in face order. False when the loop
/// exceeds max_len halfedges or one vertex is crossed more than 64 times (a broken merge).
template <class Mesh, class Crosses>
bool merged_face_loop(const Mesh& m, HalfedgeHandle start, Crosses crosses, int max_len,
                      std::vector<HalfedgeHandle>& out) {
  out.clear();
  HalfedgeHandle h = start;
  do {
    out.push_back(h);
    if (static_cast<int>(out.size()) > max_len) return false;
    HalfedgeHandle n = m.next_halfedge_handle(h);
    int guard = 0;
    while (crosses(n)) {
      n = m.next_halfedge_handle(m.opposite_halfedge_handle(n));
      if (++guard > 64) return false;
    }
    h = n;
  } while (h != start);
  return true;
}

}  // namespace qc
