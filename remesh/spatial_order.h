// Spatial order of the working mesh M' before the alignment (paper §4 does not depend on the
// order; the alignment is Jacobi style, tests/pipeline_test.cpp: DeterministicAcrossThreadCounts).
//
// spatially_ordered(Mp) -> a copy of M' whose vertices follow a Morton (Z-order) curve through
// their bounding box and whose faces follow their smallest vertex index. Every alignment pass
// reads a vertex's 1-ring, its neighbours' frames and the halfedges between them; in the order
// the isotropic stage leaves (that of M plus splits appended at the end, or random for a generated
// Delaunay mesh) those are scattered over a working set larger than L2 (the alignment's speed-up:
// docs/isotropic.md).
//
// Carried over: positions, vertex normals, and the M' properties of remesh/projection.h
// (prop::kSurfaceLocation, prop::kFeatureVertex, prop::kFeatureEdge) when present. Other
// properties are not: call it where M' carries only these (remesh/pipeline.cpp, between the
// isotropic stage and the alignment). Deleted elements are dropped. A mesh that OpenMesh's
// add_face cannot rebuild in the new order (complex vertices) is returned unchanged.
#pragma once

#include "core/mesh_types.h"

#include <vector>

namespace qc {

TriMesh spatially_ordered(const TriMesh& mesh);

/// Indices 0..n-1 of `points` in Morton order through their bounding box (21 bits per axis;
/// ties by index). Also the vertex visiting order of remesh/curvature.cpp.
std::vector<int> morton_order(const std::vector<Vec3d>& points);

/// Mean |i - j| over the edges (i, j) of the mesh divided by its vertex count: about 1/3 for a
/// random order, small for a coherent one (tests, diagnostics).
double edge_index_spread(const TriMesh& mesh);

}  // namespace qc
