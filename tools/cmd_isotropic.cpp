// `quadcage isotropic`: curvature-adaptive isotropic remeshing with exact resolution control
// (paper §3.2, Eq. 1; remesh/isotropic_remesh.h).
#include "core/load.h"
#include "core/atomic_file.h"
#include "core/io.h"
#include "remesh/isotropic_remesh.h"
#include "core/repair.h"
#include "tools/cli.h"
#include "tools/progress_bar.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>

namespace {

int run(const qc::cli::Args& args) {
  const std::string in = args.positional()[0];
  const auto out = args.value("output");
  if (!out) throw qc::UsageError("missing output file (-o OUT.obj)");
  qc::IsotropicOptions o;
  o.target_vertices = static_cast<int>(args.get_int("target-vertices", 0, 4, 50'000'000));
  if (!args.has("target-vertices")) throw qc::UsageError("missing --target-vertices N");
  o.omega_rel_diag = args.get_double("omega", o.omega_rel_diag, 0.0, 10.0);
  o.feature_angle_deg = args.get_double("feature-angle", o.feature_angle_deg, 0.0, 180.0);
  if (args.has("feature-scale")) o.feature_scale_rel_edge = args.get_double("feature-scale", 1.0, 0.0, 100.0);
  if (args.has("crease-spacing")) o.min_crease_spacing_rel_edge = args.get_double("crease-spacing", 0.0, 0.0, 10.0);
  if (args.has("corner-spacing")) o.min_corner_spacing_rel_edge = args.get_double("corner-spacing", 0.0, 0.0, 10.0);
  o.iterations = static_cast<int>(args.get_int("iterations", o.iterations, 0, 1000));
  o.threads = static_cast<int>(args.get_int("threads", 0, 0, 256));
  const auto report = args.value("report");
  // Fail on unwritable outputs before the work starts.
  if (qc::format_from_extension(*out) == qc::MeshFormat::Unknown || qc::format_from_extension(*out) == qc::MeshFormat::Gltf ||
      qc::format_from_extension(*out) == qc::MeshFormat::Stl)
    throw qc::UsageError("-o " + *out + ": output must be .obj, .off or .ply");
  qc::check_output_path(*out);
  if (report) qc::check_output_path(*report);

  const bool quiet = args.flag("quiet");
  qc::TriMesh input = qc::load_trimesh(in);
  qc::cli::ProgressBar bar(quiet ? qc::cli::ProgressDisplay::Off : qc::cli::ProgressDisplay::OnTerminal);
  qc::IsotropicResult r = qc::isotropic_remesh(input, o, &bar);
  bar.finish();
  qc::write_mesh(*out, r.mesh);
  if (report) {
    nlohmann::json j;
    j["command"] = "isotropic";
    j["input"] = in;
    j["output"] = *out;
    j["options"] = {{"target_vertices", o.target_vertices},
                    {"omega", o.omega_rel_diag},
                    {"feature_angle_deg", o.feature_angle_deg},
                    {"iterations", o.iterations}};
    j["stats"] = r.stats;
    const std::string text = j.dump(2) + "\n";
    qc::write_file_atomic(*report, [&](std::ostream& os) { os << text; }, qc::FileMode::Text);
  }
  if (!quiet) {
    const auto& s = r.stats;
    char line[256];
    std::snprintf(line, sizeof line,
                  "isotropic: %d vertices (target %d), %d faces, min angle %.1f deg, %.2f%% below 30 deg, "
                  "%d feature edges, %.2f s\n",
                  s.vertices, s.target_vertices, s.faces, s.min_angle_deg, 100.0 * s.fraction_below_30deg,
                  s.feature_edges, s.seconds);
    std::cout << line;
  }
  return 0;
}

qc::cli::CommandRegistrar reg({
    "isotropic",
    "curvature-adaptive isotropic remeshing with exact vertex count (paper §3.2)",
    "isotropic IN -o OUT.obj --target-vertices N [--omega W] [--feature-angle DEG] [--feature-scale K] [--crease-spacing K] [--corner-spacing K] [--iterations K] "
    "[--threads T] [--report R.json] [--quiet]",
    "Remeshes IN into a well-shaped triangle mesh with N +- 3% vertices (Botsch & Kobbelt 2004\n"
    "split/collapse/flip/relax with projection onto IN), edge lengths measured in the metric of\n"
    "Eq. 1, dist = sqrt(|Vi-Vj|^2 + w^2 |Ni-Nj|^2), so that the density follows the curvature when\n"
    "--omega W > 0 (W is a fraction of the bounding-box diagonal; the paper uses 0.1). Feature\n"
    "edges (dihedral angle above --feature-angle) and boundaries are preserved: corners stay fixed,\n"
    "curve vertices slide along them. Output OBJ/OFF/PLY, written atomically.",
    {{"output", "OUT", "output mesh (.obj, .off, .ply); -o is an alias", ""},
     {"target-vertices", "N", "requested vertex count (result within +-3%)", ""},
     {"omega", "W", "curvature sensitivity of Eq. 1, fraction of the bbox diagonal", "0"},
     {"feature-angle", "DEG", "dihedral angle in degrees above which an edge is a feature", "35"},
     {"feature-scale", "K", "the dihedral test looks K target edge lengths around an edge (0: its two triangles; default: 1 on noisy inputs, 2 (h - e) / h on clean organic ones, h the target edge, e the input's mean edge, else 0)", "auto"},
     {"crease-spacing", "K", "creases running closer together than K target edge lengths count as one, the stronger stays (chamfers, narrow steps of CAD parts; default: 0.5 on noisy inputs and machined parts, else 0; docs/field.md)", "auto"},
     {"corner-spacing", "K", "turns of a feature curve closer together than K target edge lengths make one corner, the sharpest (small holes, fillet ends of CAD parts; default: 0.5 on machined parts, else 0; docs/field.md)", "auto"},
     {"iterations", "K", "remeshing iterations at the initial target length", "8"},
     {"threads", "T", "threads of the relaxation (0 = all cores; output does not depend on it)", "0"},
     {"report", "R.json", "write per-pass statistics as JSON", ""},
     {"quiet", "", "no progress bar and no summary line", ""}},
    1,
    1,
    run,
});

}  // namespace
