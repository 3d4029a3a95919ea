// qc::gltf::export_limit_surface: cage -> Catmull-Clark limit surface -> conforming triangles ->
// glTF, the whole export stage in one call (used by `quadcage export` and by `quadcage remesh`
// when its output is .glb/.gltf).
//
// Steps: subdivide(cage, levels, limit = true) (subdiv/catmull_clark.h: T-vertex-aware Catmull-
// Clark, paper §5; limit positions and unit limit normals), tessellate (export/tessellate.h: every
// face triangulated over all its corners, T-vertices included, so a closed cage gives a closed
// triangle mesh), write_gltf (export/gltf_writer.h; the cage as a second mesh when include_cage).
#pragma once

#include "export/gltf_writer.h"
#include "export/tessellate.h"
#include "core/progress.h"
#include "core/raw_mesh.h"
#include "subdiv/catmull_clark.h"

#include <filesystem>

namespace qc::gltf {

struct ExportOptions {
  /// Uniform Catmull-Clark levels before evaluating the limit (each level multiplies the face count
  /// by about 4). Default 3. 0 evaluates the limit at the cage's own vertices.
  int levels = 3;
  /// Subdivision options (boundary rule, crease method, T-vertex detection); `levels` and `limit`
  /// are overridden by ExportOptions::levels and true.
  SubdivOptions subdiv;
  TessellateOptions tessellate;
  /// Container, scale, names, material. Default name: the output file's stem.
  GltfOptions gltf;
  /// Also write the control cage (LINES + FB_ngon_encoding polygons, creases in extras). Default false.
  bool include_cage = false;
  /// Progress reporting (stages "subdivide", "tessellate", "write glTF"); null = silent.
  Progress* progress = nullptr;
};

struct ExportStats {
  SubdivStats subdiv;
  TessellateStats tessellate;
  EdgeCheck edges;     // of the written triangle mesh (welded by index)
  GltfWriteStats gltf;
  bool cage_closed = false;  // the cage has no boundary edge (then edges.boundary_edges must be 0)
};

/// Subdivides `cage` to its limit surface and writes it to `out` (.glb or .gltf, atomically).
/// Throws qc::InputError for a cage the subdivision rejects, qc::UsageError for a bad path/options.
ExportStats export_limit_surface(const RawMesh& cage, const std::filesystem::path& out,
                                 const ExportOptions& options = {});

}  // namespace qc::gltf
