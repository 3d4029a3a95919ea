// qc::SurfaceMesh: the result of subdivision (refined mesh, optionally at limit positions with
// limit normals), the hand-over type from subdiv/ to export/ and io.
#pragma once

#include "core/raw_mesh.h"

#include <vector>

namespace qc {

struct SurfaceMesh {
  std::vector<Vec3d> points;
  std::vector<Vec3d> normals;            // per vertex, unit length; empty when not evaluated
  std::vector<std::vector<int>> faces;   // polygons; a face holding a T-vertex lists it as a corner
  std::vector<char> t_vertex;            // per vertex: 1 if it is a T-vertex (empty = none)
  MeshTags tags;                         // creases etc. carried to the refined mesh (vertex pairs)
  bool at_limit = false;                 // points are limit positions
};

}  // namespace qc
