// Internal header of the alignment stage (remesh/alignment.cpp only; not installed API): the §3.3
// connectivity updates of one alignment iteration.
//
// LocalUpdater collapses edges shorter than Θmin = collapse_ratio·h, splits edges longer than
// Θmax = split_ratio·h (h = mean of the end vertices' target lengths, property `target`) and flips
// edges next to a triangle with an inner angle above Φmax = 180° − flip_epsilon_deg, through the
// legality-checked operations of remesh/local_updates.h (features, boundaries and corners are
// never broken). Collapses and flips keep M' within `fidelity` (an absolute length) of M.
//
// The scans visit the edges in index order, as a serial loop testing every edge would; the tests
// run first in parallel (the lengths in the caller's motion-statistic pass through measure_edge),
// and an operation re-measures or flags exactly the edges whose test it may change, so the
// operations and their order are those of the serial loop, for any thread count.
#pragma once

#include "core/mesh_types.h"
#include "remesh/alignment.h"
#include "remesh/projection.h"

#include <limits>
#include <vector>

namespace qc::align_detail {

struct LocalUpdater {
  LocalUpdater(TriMesh& mesh, const ReferenceSurface& reference, const WorkingMeshProps& props,
               OpenMesh::VPropHandleT<double> target_length, const AlignmentOptions& options)
      : m(mesh), ref(reference), W(props), target(target_length), o(options) {}

  TriMesh& m;
  const ReferenceSurface& ref;
  const WorkingMeshProps& W;
  OpenMesh::VPropHandleT<double> target;  // per-vertex target length h (absolute)
  const AlignmentOptions& o;

  double fidelity = std::numeric_limits<double>::infinity();  // max distance of collapses/flips from M
  int threads = 1;

  /// Sizes the length tests for the current edges; measure_edge must then run for every live edge.
  void begin_measure();
  /// Stores the Θmin/Θmax tests of e (thread-safe for distinct edges); returns |e|.
  double measure_edge(EdgeHandle e);

  int split_long();      // splits every edge measured longer than Θmax; returns the count
  int collapse_short();  // collapses every edge measured shorter than Θmin; returns the count
  int flip_obtuse();     // flips the edges next to a triangle with an angle above Φmax

 private:
  double h(VertexHandle a, VertexHandle b) const { return 0.5 * (m.property(target, a) + m.property(target, b)); }
  void measure_around(VertexHandle v);
  bool too_short(EdgeHandle e) const { return (elen_test[e.idx()] & kShort) != 0; }
  template <class Test>
  void flag_edges(int ne, const Test& test);

  // Edge length tests, measured once per iteration and re-measured for the edges an operation
  // changes. Exact: a split changes only the edges at its new vertex, a collapse only those at its
  // survivor (the removed vertex's edges now end there, the survivor does not move), and the
  // targets of the old vertices never change; a length and h are symmetric in the end vertices
  // (|a - b| = |b - a| bit for bit), so the halfedge a re-measure starts from does not matter.
  enum : char { kLong = 1, kShort = 2 };
  std::vector<char> elen_test{};  // per edge: kLong (|e| > Θmax) | kShort (|e| < Θmin)
  std::vector<char> flag{};       // per edge: still to be visited by the current scan
  std::vector<char> obtuse{};     // per face: may have an angle above Φmax (flip scan)
};

}  // namespace qc::align_detail
