#include "core/load.h"

#include "core/io.h"

#if defined(__GLIBC__)
#include <malloc.h>
#endif

namespace qc {

void return_free_memory() {
#if defined(__GLIBC__)
  malloc_trim(0);
#endif
}

TriMesh load_trimesh(const std::string& path, RepairReport* report) {
  RepairOptions options;
  options.normals = MeshNormals::kNone;
  TriMesh M = build_trimesh(read_raw_mesh(path), report, options);
  return_free_memory();
  return M;
}

PolyMesh load_polymesh(const std::string& path, RepairReport* report) {
  return build_polymesh(read_raw_mesh(path), report);
}

}  // namespace qc
