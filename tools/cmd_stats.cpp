// `quadcage stats MESH [--ref REFERENCE] [--json] [--samples N]`: the quality report of a mesh
// (core/metrics.h, definitions in docs/metrics.md). The mesh is measured as the file lists it
// (no repair); the reference is repaired into a triangle mesh (core/repair.h) and indexed with
// a BVH (core/surface_index.h) for the two-sided distances.
#include "export/gltf_reader.h"
#include "core/io.h"
#include "core/metrics.h"
#include "remesh/quality_json.h"
#include "core/repair.h"
#include "tools/cli.h"

#include <chrono>
#include <iostream>

namespace qc::cli {
namespace {

/// The single place that maps a file to its reader: extend here for new input formats.
/// .gltf/.glb go to the glTF reader (export/gltf_reader.h), everything else to read_raw_mesh
/// (OBJ, OFF, PLY, STL, by extension or content).
RawMesh read_input_mesh(const std::filesystem::path& path) {
  if (format_from_extension(path) == MeshFormat::Gltf) return gltf::read_gltf_mesh(path);
  return read_raw_mesh(path);
}

int run(const Args& args) {
  const std::string file = args.positional()[0];
  QualityOptions options;
  options.samples = args.get_int("samples", options.samples, 0, 100000000);
  options.seed = static_cast<std::uint64_t>(args.get_int("seed", 1, 0, 2147483647));
  options.threads = static_cast<int>(args.get_int("threads", 0, 0, 256));
  options.t_vertex_angle_deg = args.get_double("t-angle", options.t_vertex_angle_deg, 90.0, 180.0);
  const bool json = args.flag("json");

  const auto t0 = std::chrono::steady_clock::now();
  const RawMesh mesh = read_input_mesh(file);
  QualityReport report = compute_quality(mesh, options);
  nlohmann::json repair_info;
  std::string ref_name;
  if (auto ref = args.value("ref")) {
    ref_name = *ref;
    const RawMesh ref_raw = read_input_mesh(*ref);
    RepairReport rep;
    const TriMesh ref_mesh = build_trimesh(ref_raw, &rep);
    const SurfaceIndex index(ref_mesh);
    compare_to_reference(mesh, index, &report, options);
    repair_info = rep.lines();
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  if (json) {
    nlohmann::json j = to_json(report);
    j["file"] = file;
    if (!ref_name.empty()) {
      j["reference"] = ref_name;
      j["reference_repair"] = repair_info;
    }
    std::cout << j.dump(1) << "\n";
  } else {
    std::cout << "mesh: " << file << "\n";
    if (!ref_name.empty()) std::cout << "reference: " << ref_name << "\n";
    std::cout << format_table(report);
    if (!ref_name.empty() && !repair_info.empty()) {
      std::cout << "reference repair:";
      for (const auto& l : repair_info) std::cout << " " << l.get<std::string>() << ";";
      std::cout << "\n";
    }
    for (const auto& w : mesh.warnings) std::cout << "warning: " << w << "\n";
    if (!args.flag("quiet")) std::cerr << "stats: " << seconds << " s\n";
  }
  return 0;
}

CommandRegistrar reg({"stats", "quality report of a mesh (counts, topology, quad quality, distance to a reference)",
                      "stats MESH [--ref REFERENCE] [--json] [--samples N]",
                      "Counts, topology (components, boundary loops, genus, non-manifold edges), quad quality\n"
                      "(angle deviation, planarity, scaled Jacobian), T-vertices and irregular vertices of MESH as\n"
                      "the file lists it. With --ref: two-sided Hausdorff and RMS distance (% of the reference's\n"
                      "bounding-box diagonal) and flipped faces. Definitions: docs/metrics.md. Reads OBJ, OFF,\n"
                      "PLY, STL, glTF/GLB.",
                      {{"ref", "REFERENCE", "reference surface for hausdorff_pct, rms_pct, flipped_pct", ""},
                       {"json", "", "print a JSON object instead of the table", ""},
                       {"samples", "N", "area-proportional samples per surface (plus the vertices)", "200000"},
                       {"seed", "S", "seed of the sampling", "1"},
                       {"threads", "T", "threads for the distance queries (0 = all cores)", "0"},
                       {"t-angle", "DEG", "corner angle in degrees above which a valence-3 vertex is a T-vertex", "160"},
                       {"quiet", "", "no timing message on stderr", ""}},
                      1, 1, run});

}  // namespace
}  // namespace qc::cli
