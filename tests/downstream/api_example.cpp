// The example of docs/api.md (keep the two identical): triangle mesh -> cage -> glTF limit surface.
#include <quadcage/pipeline.h>
#include <quadcage/export/export_limit_surface.h>
#include <quadcage/core/io.h>
#include <quadcage/core/metrics.h>
#include <quadcage/core/load.h>

#include <cstdio>

int main(int argc, char** argv) {
  qc::TriMesh M = qc::load_trimesh(argv[1]);

  qc::RemeshOptions o;
  o.target_faces = 1000;
  o.threads = 0;
  qc::RemeshResult r = qc::remesh(M, o, nullptr);
  std::printf("%s\n", qc::summary(r.cage).c_str());     // "1003 faces: 871 quads (86.8%), ..."

  qc::write_mesh("cage.obj", r.cage, r.tags);            // atomic; creases as `t crease` lines

  qc::RawMesh cage = qc::to_raw_mesh(r.cage);            // indexed polygons + tags
  cage.tags = r.tags;
  qc::gltf::ExportOptions eo;
  eo.levels = 3;                                         // Catmull-Clark levels (§5)
  eo.include_cage = true;
  qc::gltf::export_limit_surface(cage, "limit.glb", eo); // validator-clean glTF 2.0

  qc::QualityReport q = qc::compute_quality(cage, qc::SurfaceIndex(M));
  std::printf("angle dev %.2f deg, Hausdorff %.3f%%\n", q.angle_dev_deg, q.hausdorff_pct);
}
