// Reading a mesh file into a manifold OpenMesh mesh: core/io.h's read_raw_mesh followed by
// core/repair.h's build_trimesh / build_polymesh. Errors as theirs (InputError "FILE:LINE: what").
#pragma once

#include "core/mesh_types.h"
#include "core/repair.h"

#include <string>

namespace qc {

/// read_raw_mesh + build_trimesh (polygons triangulated), for a reference surface M: without
/// OpenMesh's normal properties (MeshNormals::kNone; build_trimesh(read_raw_mesh(path)) keeps them).
TriMesh load_trimesh(const std::string& path, RepairReport* report = nullptr);
/// read_raw_mesh + build_polymesh (n-gons kept).
PolyMesh load_polymesh(const std::string& path, RepairReport* report = nullptr);

}  // namespace qc
