#include "core/load.h"

#include "core/io.h"

namespace qc {

TriMesh load_trimesh(const std::string& path, RepairReport* report) {
  RepairOptions options;
  options.normals = MeshNormals::kNone;
  return build_trimesh(read_raw_mesh(path), report, options);
}

PolyMesh load_polymesh(const std::string& path, RepairReport* report) {
  return build_polymesh(read_raw_mesh(path), report);
}

}  // namespace qc
