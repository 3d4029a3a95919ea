// `quadcage remesh IN -o OUT.{obj,off,ply} [...]`: triangle mesh -> feature-aligned quad-dominant
// cage (remesh/pipeline.h). Output via qc::write_mesh (atomic), creases as `t crease` lines (OBJ).
#include "export/export_limit_surface.h"
#include "core/load.h"
#include "core/atomic_file.h"
#include "core/io.h"
#include "remesh/pipeline.h"
#include "core/repair.h"
#include "tools/cli.h"
#include "tools/progress_bar.h"

#include <cmath>
#include <iostream>

namespace qc::cli {
namespace {

int run(const Args& args) {
  if (!args.value("output")) throw UsageError("missing -o OUT.{obj,off,ply}");
  const std::string out = *args.value("output");
  const MeshFormat fmt = format_from_extension(out);
  const bool gltf_out = fmt == MeshFormat::Gltf;
  if (fmt != MeshFormat::Obj && fmt != MeshFormat::Off && fmt != MeshFormat::Ply && !gltf_out)
    throw UsageError("-o: output must end in .obj, .off, .ply, .glb or .gltf, got '" + out + "'");
  std::string cage_out;
  if (auto c = args.value("cage-out")) {
    cage_out = *c;
    const MeshFormat cf = format_from_extension(cage_out);
    if (cf != MeshFormat::Obj && cf != MeshFormat::Off && cf != MeshFormat::Ply)
      throw UsageError("--cage-out: must end in .obj, .off or .ply, got '" + cage_out + "'");
    check_output_path(cage_out);
  }
  const int levels = static_cast<int>(args.get_int("levels", 3, 0, 6));
  std::string report_path;
  if (auto r = args.value("report")) report_path = *r;

  RemeshOptions o = remesh_preset(args.flag("no-post") ? PostMode::None : PostMode::Full);
  o.target_faces = static_cast<int>(args.get_int("target-faces", 0, 0, 100000000));
  o.isotropic.omega_rel_diag = args.get_double("omega", o.isotropic.omega_rel_diag, 0.0, 10.0);
  o.alignment.iterations = static_cast<int>(args.get_int("iterations", o.alignment.iterations, 0, 100000));
  if (args.has("iterations")) o.lattice_alignment_iterations = o.alignment.iterations;
  o.pure_quad = args.flag("pure-quad");
  o.lattice = !args.flag("no-lattice");
  o.reference.features.angle_deg = args.get_double("feature-angle", o.reference.features.angle_deg, 0.0, 180.0);
  if (args.has("feature-scale")) o.isotropic.feature_scale_rel_edge = args.get_double("feature-scale", 1.0, 0.0, 100.0);
  if (args.has("crease-spacing")) o.isotropic.min_crease_spacing_rel_edge = args.get_double("crease-spacing", 0.0, 0.0, 10.0);
  if (args.has("corner-spacing")) o.isotropic.min_corner_spacing_rel_edge = args.get_double("corner-spacing", 0.0, 0.0, 10.0);
  o.threads = static_cast<int>(args.get_int("threads", 0, 0, 256));
  if (args.flag("aggregation")) o.alignment.aggregation = true;
  o.max_faces = static_cast<int>(args.get_int("max-faces", o.max_faces, 0, 2000000000L));
  if (args.flag("fit-limit") && args.flag("no-fit-limit")) throw UsageError("--fit-limit and --no-fit-limit exclude each other");
  o.fit_limit = gltf_out ? !args.flag("no-fit-limit") : args.flag("fit-limit");
  if (args.flag("on-surface")) o.offset_vertices = false;
  if (args.flag("no-denoise")) o.denoise.max_steps = 0;
  const bool quiet = args.flag("quiet");  // no bar, no summary
  const bool bar_off = quiet || args.flag("no-progress");
  check_output_path(out);
  if (!report_path.empty()) check_output_path(report_path);

  TriMesh M = load_trimesh(args.positional()[0]);
  if (auto g = args.value("guide")) o.field.guides = read_guide_file(*g);

  ProgressBar bar(bar_off ? ProgressDisplay::Off : ProgressDisplay::OnTerminal);
  RemeshResult r = remesh(M, o, &bar);
  bar.finish();
  if (gltf_out) {
    // Straight to the glTF limit surface (T-vertex-aware Catmull-Clark, paper §5).
    gltf::ExportOptions eo;
    eo.levels = levels;
    eo.gltf.name = std::filesystem::path(args.positional()[0]).stem().string();
    eo.include_cage = args.flag("cage");
    RawMesh cage = to_raw_mesh(r.cage);
    cage.tags = r.tags;
    gltf::export_limit_surface(cage, out, eo);
  } else {
    write_mesh(out, r.cage, r.tags);
  }
  if (!cage_out.empty()) write_mesh(cage_out, r.cage, r.tags);
  if (!report_path.empty()) {
    nlohmann::json j = to_json(r, o);
    j["input"] = args.positional()[0];
    j["output_file"] = out;
    const std::string text = j.dump(2) + "\n";
    write_file_atomic(report_path, [&](std::ostream& os) { os << text; });
  }
  if (!quiet) {
    std::cerr << "remesh: " << summary(r.cage) << "; wrote " << out << "\n";
    // The input-dependent choices of the feature and noise rules (docs/field.md).
    if (r.noisy_input || r.machined_part) {
      std::cerr << "  input read as";
      if (r.noisy_input) std::cerr << " noisy" << (r.denoise_steps > 0 ? " (denoised)" : "");
      if (r.machined_part) std::cerr << (r.noisy_input ? "," : "") << " a machined part (creases and corners at half a target edge)";
      if (r.creases_thinned > 0) std::cerr << "; " << r.creases_thinned << " crease edges dropped beside stronger ones";
      std::cerr << "\n";
    }
    for (const auto& t : r.timings) std::cerr << "  " << t.stage << ": " << t.seconds << " s\n";
    // The resolution control reaches ±5% wherever the target leaves room; say so when
    // it does not, e.g. 300 faces for an input of 87 pieces.
    const long faces = static_cast<long>(r.cage.n_faces());
    if (o.target_faces > 0 && std::abs(faces - o.target_faces) > o.rerun_tolerance * o.target_faces)
      std::cerr << "warning: " << faces << " faces for --target-faces " << o.target_faces << " ("
                << std::showpos << std::lround(100.0 * (faces - o.target_faces) / o.target_faces) << std::noshowpos
                << "%): the input's pieces, holes, handles, thin parts or features need a different count at this size\n";
  }
  return 0;
}

CommandRegistrar reg(
    {"remesh", "triangle mesh -> feature-aligned quad-dominant cage (Lai, Kobbelt & Hu 2010)",
     "remesh IN -o OUT.{obj,off,ply,glb,gltf} [--target-faces N] [--omega W] [--guide FILE] [--iterations K] [--no-post] [--pure-quad] "
     "[--fit-limit | --no-fit-limit] [--on-surface] [--no-denoise] [--report R.json] [--feature-angle DEG] [--feature-scale K] [--crease-spacing K] [--corner-spacing K] [--threads T] [--aggregation] [--max-faces N] [--progress] [--quiet]",
     "Cross field (§3.1), curvature adaptive isotropic remeshing (§3.2, Eq. 1), incremental alignment with\n"
     "local updates (§3.3, §4), quad extraction (§3.4) and post-processing (§3.4.1, §3.4.2). Interior\n"
     "feature edges are written as `t crease` lines (OBJ). The output is the same, byte for byte, for the\n"
     "same input and options (any --threads).",
     {{"output", "OUT", "output cage (.obj, .off or .ply)", ""},
      {"target-faces", "N", "approximate number of output faces (0 = from the isotropic stage)", "0"},
      {"omega", "W", "feature sensitivity of Eq. 1, fraction of the bounding-box diagonal", "0"},
      {"guide", "FILE", "key vectors 'x y z dx dy dz' replacing the principal directions", ""},
      {"iterations", "K", "alignment iterations (§4.3 schedule)", "10 after lattice snapping, 50 with --no-lattice; 70 with --no-post"},
      {"no-post", "", "skip post-processing (§3.4.1, §3.4.2)", ""},
      {"no-lattice", "", "no lattice snapping: the isotropic mesh at the cage's resolution goes to the alignment as in the paper (docs/lattice.md)", ""},
      {"pure-quad", "", "split every face into quads at the end (one Catmull-Clark topology step; --target-faces counts the quads)", ""},
      {"report", "R.json", "write per-stage statistics and timings as JSON", ""},
      {"fit-limit", "", "last stage: fit the cage so that its Catmull-Clark limit surface approximates IN (docs/fitting.md)", "on for .glb/.gltf"},
      {"no-fit-limit", "", "with -o .glb/.gltf: export the limit surface of the unfitted cage", ""},
      {"on-surface", "", "keep the cage's vertices on IN (default: free vertices move off it by half their faces' sag, so that the cage straddles IN)", ""},
      {"no-denoise", "", "work on IN as given even where its noise exceeds 8% of its edges (default: on a copy denoised by three Taubin steps, docs/field.md)", ""},
      {"feature-angle", "DEG", "dihedral angle above which an edge is a feature", "35"},
      {"feature-scale", "K", "the dihedral test looks K target edge lengths around an edge (0: its two triangles; default: 1 on noisy inputs, 2 (h - e) / h on clean organic ones, h the target edge, e the input's mean edge, else 0)", "auto"},
      {"crease-spacing", "K", "creases running closer together than K target edge lengths count as one, the stronger stays (chamfers, narrow steps of CAD parts; default: 0.5 on noisy inputs and machined parts, else 0; docs/field.md)", "auto"},
      {"corner-spacing", "K", "turns of a feature curve closer together than K target edge lengths make one corner, the sharpest (small holes, fillet ends of CAD parts; default: 0.5 on machined parts, else 0; docs/field.md)", "auto"},
      {"threads", "T", "threads of the cross field, the lattice, the alignment and the post-processing (0 = all cores; output does not depend on it)", "0"},
      {"aggregation", "", "enable the rigid chains of §4.4 (off by default, see docs/alignment.md)", ""},
      {"max-faces", "N", "refuse runs whose output would exceed N faces (memory guard; 0 = no limit)", "5000000"},
      {"progress", "", "progress bar on stderr (stage, iteration, percent); shown only on a terminal", ""},
      {"no-progress", "", "no progress bar, even on a terminal (the summary is still printed)", ""},
      {"levels", "K", "with -o .glb/.gltf: Catmull-Clark levels of the exported limit surface", "3"},
      {"cage", "", "with -o .glb/.gltf: also embed the control cage", ""},
      {"cage-out", "FILE", "also write the cage (.obj/.off/.ply) beside a glTF output", ""},
      {"quiet", "", "no progress bar or messages", ""}},
     1, 1, run});

}  // namespace
}  // namespace qc::cli
