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
/// Returns the heap's free pages to the system (glibc's malloc_trim; nothing elsewhere). The
/// file's polygons and the repair's tables, freed after a load, and a stage's large temporaries
/// otherwise stay resident next to the long-lived arrays: the large allocations made later do not
/// reuse them. load_trimesh calls it; so does the remesher after the cross field.
void return_free_memory();
/// read_raw_mesh + build_polymesh (n-gons kept).
PolyMesh load_polymesh(const std::string& path, RepairReport* report = nullptr);

}  // namespace qc
