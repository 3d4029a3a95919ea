// `quadcage stats MESH [--ref REFERENCE] [--json] [--samples N]`: the quality report of a mesh
// (core/metrics.h, definitions in docs/metrics.md). The mesh is measured as the file lists it
// (no repair); the reference is repaired into a triangle mesh (core/repair.h) and indexed with
// a BVH (core/surface_index.h) for the two-sided distances. --limit measures the level-K limit
// surface of the mesh (as a Catmull-Clark cage, fit/limit_deviation.h) instead; --max-hausdorff /
// --max-rms turn the measured distances into a check (exit 1 and one line naming the bound).
#include "export/gltf_reader.h"
#include "fit/fit_json.h"
#include "fit/limit_deviation.h"
#include "core/io.h"
#include "core/metrics.h"
#include "remesh/quality_json.h"
#include "core/repair.h"
#include "core/stopwatch.h"
#include "tools/cli.h"

#include <chrono>
#include <cstdio>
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

std::string limit_table(const LimitDeviation& d) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "limit_levels          %d\nlimit_hausdorff_pct   %.4f  (to ref %.4f, from ref %.4f)\n"
                "limit_rms_pct         %.4f  (to ref %.4f, from ref %.4f)\nlimit_max_at          %.6g %.6g %.6g (on the %s)\n"
                "limit_flipped_pct     %.4f\n",
                d.levels, d.hausdorff_pct, d.hausdorff_to_ref_pct, d.hausdorff_from_ref_pct, d.rms_pct, d.rms_to_ref_pct,
                d.rms_from_ref_pct, d.max_at[0], d.max_at[1], d.max_at[2],
                d.max_side == DeviationSide::Limit ? "limit surface" : "reference", d.flipped_pct);
  return buf;
}

/// The failed bound as one line, empty when the distances are within --max-hausdorff / --max-rms.
std::string check_bounds(const Args& args, double hausdorff_pct, double rms_pct, const std::string& what) {
  char buf[256];
  if (args.has("max-hausdorff")) {
    const double b = args.get_double("max-hausdorff", 0, 0, 1e9);
    if (!(hausdorff_pct <= b)) {
      std::snprintf(buf, sizeof buf, "check failed: %s Hausdorff %.4f%% exceeds --max-hausdorff %g%%", what.c_str(), hausdorff_pct, b);
      return buf;
    }
  }
  if (args.has("max-rms")) {
    const double b = args.get_double("max-rms", 0, 0, 1e9);
    if (!(rms_pct <= b)) {
      std::snprintf(buf, sizeof buf, "check failed: %s RMS %.4f%% exceeds --max-rms %g%%", what.c_str(), rms_pct, b);
      return buf;
    }
  }
  return "";
}

int run(const Args& args) {
  const std::string file = args.positional()[0];
  const bool limit = args.flag("limit");
  if ((limit || args.has("max-hausdorff") || args.has("max-rms")) && !args.has("ref"))
    throw UsageError("--limit, --max-hausdorff and --max-rms need --ref REFERENCE");
  LimitDeviationOptions lopt;
  lopt.levels = static_cast<int>(args.get_int("levels", lopt.levels, 0, 6));
  if (args.has("max-hausdorff")) args.get_double("max-hausdorff", 0, 0, 1e9);
  if (args.has("max-rms")) args.get_double("max-rms", 0, 0, 1e9);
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
  LimitDeviation deviation;
  if (auto ref = args.value("ref")) {
    ref_name = *ref;
    const RawMesh ref_raw = read_input_mesh(*ref);
    RepairReport rep;
    const TriMesh ref_mesh = build_trimesh(ref_raw, &rep);
    const SurfaceIndex index(ref_mesh);
    compare_to_reference(mesh, index, &report, options);
    repair_info = rep.lines();
    if (limit) {
      lopt.samples = options.samples;
      lopt.seed = options.seed;
      lopt.threads = options.threads;
      deviation = limit_deviation(mesh, index, lopt);
    }
  }
  const double seconds = seconds_since(t0);

  if (json) {
    nlohmann::json j = to_json(report);
    j["file"] = file;
    if (!ref_name.empty()) {
      j["reference"] = ref_name;
      j["reference_repair"] = repair_info;
    }
    if (limit) j["limit"] = to_json(deviation);
    std::cout << j.dump(1) << "\n";
  } else {
    std::cout << "mesh: " << file << "\n";
    if (!ref_name.empty()) std::cout << "reference: " << ref_name << "\n";
    std::cout << format_table(report);
    if (limit) std::cout << limit_table(deviation);
    if (!ref_name.empty() && !repair_info.empty()) {
      std::cout << "reference repair:";
      for (const auto& l : repair_info) std::cout << " " << l.get<std::string>() << ";";
      std::cout << "\n";
    }
    for (const auto& w : mesh.warnings) std::cout << "warning: " << w << "\n";
    if (!args.flag("quiet")) std::cerr << "stats: " << seconds << " s\n";
  }
  const std::string failed = limit ? check_bounds(args, deviation.hausdorff_pct, deviation.rms_pct, "limit")
                                   : check_bounds(args, report.hausdorff_pct, report.rms_pct, "mesh");
  if (!failed.empty()) {
    std::cerr << failed << "\n";
    return 1;
  }
  return 0;
}

CommandRegistrar reg({"stats", "quality report of a mesh (counts, topology, quad quality, distance to a reference)",
                      "stats MESH [--ref REFERENCE] [--json] [--samples N] [--limit [--levels K]] [--max-hausdorff P] [--max-rms P]",
                      "Counts, topology (components, boundary loops, genus, non-manifold edges), quad quality\n"
                      "(angle deviation, planarity, scaled Jacobian), T-vertices and irregular vertices of MESH as\n"
                      "the file lists it. With --ref: two-sided Hausdorff and RMS distance (% of the reference's\n"
                      "bounding-box diagonal) and flipped faces. Definitions: docs/metrics.md. Reads OBJ, OFF,\n"
                      "PLY, STL, glTF/GLB. --limit also measures the level-K Catmull-Clark limit surface of MESH\n"
                      "(a cage; creases and T-vertices from its tags) against the reference, with the location of\n"
                      "the maximum. --max-hausdorff / --max-rms: exit 1 with one line naming the failed bound when\n"
                      "the distance (of the limit surface with --limit, else of MESH) exceeds it, 0 otherwise.",
                      {{"ref", "REFERENCE", "reference surface for hausdorff_pct, rms_pct, flipped_pct", ""},
                       {"json", "", "print a JSON object instead of the table", ""},
                       {"samples", "N", "area-proportional samples per surface (plus the vertices)", "200000"},
                       {"seed", "S", "seed of the sampling", "1"},
                       {"threads", "T", "threads for the distance queries (0 = all cores)", "0"},
                       {"t-angle", "DEG", "corner angle in degrees above which a valence-3 vertex is a T-vertex", "160"},
                       {"limit", "", "also measure the limit surface of MESH as a cage (needs --ref)", ""},
                       {"levels", "K", "with --limit: refinement level moved to the limit, 0..6", "2"},
                       {"max-hausdorff", "P", "exit 1 when the Hausdorff distance exceeds P % of the diagonal", ""},
                       {"max-rms", "P", "exit 1 when the RMS distance exceeds P % of the diagonal", ""},
                       {"quiet", "", "no timing message on stderr", ""}},
                      1, 1, run});

}  // namespace
}  // namespace qc::cli
