// Feature detection on the input mesh M (paper §3.2, §3.3: features and boundaries are preserved).
// A feature edge is a boundary edge or an interior edge whose dihedral angle (angle between the two
// face normals) exceeds angle_deg. With scale_length > 0 the turn must also show at that scale
// (the paper classifies features robustly, its ref. [19]; the simple form here): the area-weighted
// mean normals of the faces within scale_length of the edge, split by the plane through the edge
// and the bisector of its two face normals (a face counting for a side only near the plane or the
// orientation of that side's edge face), must differ by more than angle_deg too. Noise at the
// triangle scale turns many single dihedrals past the angle but averages out over the
// neighbourhood; a crease keeps two distinct mean normals. Feature vertices: 1 = on a feature
// curve (exactly two incident feature edges), 2 = corner (one or three and more incident feature
// edges): corners stay fixed, curve vertices slide along their curve.
#pragma once

#include "core/mesh_types.h"

#include <vector>

namespace qc {

struct FeatureOptions {
  double angle_deg = 35.0;      // dihedral angle threshold (degrees)
  bool boundaries_are_features = true;
  /// Radius (length units) of the neighbourhood over which an interior edge's dihedral is also
  /// measured; 0 = the two incident triangles only. The remesher sets it to
  /// IsotropicOptions::feature_scale_rel_edge target edge lengths.
  double scale_length = 0.0;
};

enum FeatureVertexKind : int { kNotFeature = 0, kOnFeatureCurve = 1, kFeatureCorner = 2 };

struct Features {
  std::vector<char> edge;       // per edge index of M: 1 if feature (incl. boundary)
  std::vector<char> boundary;   // per edge index of M: 1 if boundary
  std::vector<int> vertex;      // per vertex index of M: FeatureVertexKind
  int num_feature_edges = 0;    // incl. boundary edges
  int num_boundary_edges = 0;
  int num_corners = 0;
  /// Interior edges that passed the triangle-scale test but not the test at scale_length.
  int num_rejected_at_scale = 0;
  /// FeatureOptions::scale_length the test ran at (length units; 0 = between two triangles).
  double scale_length = 0.0;
  bool is_feature(EdgeHandle e) const { return edge[e.idx()] != 0; }
};

/// Detects features. Needs face normals: computed here from the geometry (not read from M).
Features detect_features(const TriMesh& mesh, const FeatureOptions& options = {});

}  // namespace qc
