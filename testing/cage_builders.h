// Generated polygon cages for tests and benchmarks: a height-field grid of unit cells in which
// chosen cells are split into horizontal strips, which creates T-vertices (paper §5) on the
// vertical sides of the neighbouring cells.
#pragma once

#include "core/raw_mesh.h"

#include <array>
#include <vector>

namespace qc {

struct TGridSpec {
  int nx = 6, ny = 4;                      // cells in x and y (unit size)
  std::vector<std::array<int, 3>> splits;  // {cell x, cell y, strips >= 2}
  double amplitude = 0.3;                  // z = amplitude * sin(0.8 x) * cos(0.6 y) at grid corners
};

/// Builds the cage. Vertices added by splits lie on the straight segment between the two grid
/// corners of their cell side (so every T-vertex is exactly on its long edge); faces are CCW seen
/// from +z and list every vertex on their sides (a T-vertex is a corner of the long face).
/// Vertex (i, j) of the grid has index j * (nx + 1) + i; added vertices follow.
RawMesh make_t_grid(const TGridSpec& spec);

/// Height of the grid corners.
double t_grid_height(const TGridSpec& spec, double x, double y);

}  // namespace qc
