// Small geometric helpers shared by several stages (header-only).
#pragma once

#include "remesh/mesh_types.h"

#include <cmath>

namespace qc {

/// Corner angle (radians, in [0, 2π)) at `at` between the directions to `next` and `prev`,
/// measured counter-clockwise around the unit normal n after projecting both onto its plane
/// (the inner angle of a polygon corner in the tangent plane, paper §3.4.1).
inline double corner_angle_in_plane(const Vec3d& prev, const Vec3d& at, const Vec3d& next, const Vec3d& n) {
  Vec3d a = prev - at, b = next - at;
  a -= OpenMesh::dot(a, n) * n;
  b -= OpenMesh::dot(b, n) * n;
  double ang = std::atan2(OpenMesh::dot(n, OpenMesh::cross(b, a)), OpenMesh::dot(b, a));
  if (ang < 0) ang += 2 * 3.14159265358979323846;
  return ang;
}

}  // namespace qc
