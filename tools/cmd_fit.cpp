// `quadcage fit CAGE --ref M -o OUT.{obj,off,ply} [--levels K] [--iterations K] [--fairness W]
// [--report R.json]`: fits the cage's vertex positions so that its level-K limit surface
// approximates M (fit/limit_fit.h). Faces and tags (creases, corners, holes, `t tvertex`) are
// written unchanged, atomically; the report holds the fit statistics and the two-sided limit
// deviation (fit/limit_deviation.h) before and after.
#include "core/atomic_file.h"
#include "core/io.h"
#include "core/load.h"
#include "fit/fit_json.h"
#include "fit/limit_deviation.h"
#include "fit/limit_fit.h"
#include "tools/cli.h"

#include <nlohmann/json.hpp>

#include <iostream>

namespace qc::cli {
namespace {

LimitFitOptions fit_options(const Args& args) {
  LimitFitOptions o;
  o.levels = static_cast<int>(args.get_int("levels", o.levels, 1, 4));
  o.iterations = static_cast<int>(args.get_int("iterations", o.iterations, 0, 100));
  o.fairness = args.get_double("fairness", o.fairness, 0.0, 1e6);
  o.point_weight = args.get_double("point-weight", o.point_weight, 0.0, 1e6);
  o.tangent_weight = args.get_double("tangent-weight", o.tangent_weight, 0.0, 1e6);
  o.reference_weight = args.get_double("reference-weight", o.reference_weight, 0.0, 1e6);
  o.far_emphasis = args.get_double("far-emphasis", o.far_emphasis, 0.0, 1e6);
  o.tail_emphasis = args.get_double("tail-emphasis", o.tail_emphasis, 0.0, 1e6);
  o.regularization_decay = args.get_double("regularization-decay", o.regularization_decay, 1e-6, 1.0);
  return o;
}

int run(const Args& args) {
  if (!args.value("output")) throw UsageError("missing -o OUT.{obj,off,ply}");
  if (!args.value("ref")) throw UsageError("missing --ref M (the surface to fit)");
  const std::string out = *args.value("output");
  const MeshFormat fmt = format_from_extension(out);
  if (fmt != MeshFormat::Obj && fmt != MeshFormat::Off && fmt != MeshFormat::Ply)
    throw UsageError("-o: output must end in .obj, .off or .ply, got '" + out + "'");
  const LimitFitOptions o = fit_options(args);
  std::string report_path;
  if (auto r = args.value("report")) report_path = *r;
  check_output_path(out);
  if (!report_path.empty()) check_output_path(report_path);
  const bool quiet = args.flag("quiet");

  RawMesh cage = read_raw_mesh(args.positional()[0]);
  if (cage.faces.empty()) throw InputError(cage.source, 0, "the cage has no faces");
  const TriMesh M = load_trimesh(*args.value("ref"));
  if (M.n_faces() == 0) throw InputError(*args.value("ref"), 0, "the reference has no faces");
  const SurfaceIndex index(M);
  LimitDeviationOptions dopt;
  dopt.levels = static_cast<int>(args.get_int("measure-levels", 2, 0, 6));
  const bool measure = !report_path.empty() || !quiet;
  LimitDeviation before;
  if (measure) before = limit_deviation(cage, index, dopt);
  const LimitFitResult fit = fit_limit(cage, index, o);
  RawMesh fitted = cage;
  fitted.points = fit.points;
  fitted.source = out;
  write_mesh(out, fitted);
  LimitDeviation after;
  if (measure) after = limit_deviation(fitted, index, dopt);
  if (!report_path.empty()) {
    nlohmann::json j = {{"input", args.positional()[0]}, {"reference", *args.value("ref")}, {"output_file", out},
                        {"fit", to_json(fit.stats)}, {"limit_before", to_json(before)},
                        {"limit_after", to_json(after)}};
    const std::string text = j.dump(2) + "\n";
    write_file_atomic(report_path, [&](std::ostream& os) { os << text; });
  }
  if (!quiet)
    std::cerr << "fit: level-" << dopt.levels << " limit RMS " << before.rms_pct << "% -> " << after.rms_pct
              << "%, Hausdorff " << before.hausdorff_pct << "% -> " << after.hausdorff_pct << "% of the diagonal ("
              << fit.stats.iterations << " iterations, " << fit.stats.seconds_total << " s); wrote " << out << "\n";
  return 0;
}

CommandRegistrar reg(
    {"fit", "fit a cage's Catmull-Clark limit surface to a reference mesh",
     "fit CAGE --ref M -o OUT.{obj,off,ply} [--levels K] [--iterations K] [--fairness W] [--report R.json]",
     "Moves the cage's vertices so that the limit surface of its level-K vertices (T-vertex-aware\n"
     "Catmull-Clark, creases, corners, boundaries) approximates M: a few sparse least-squares steps on\n"
     "point-to-plane distances of the limit points to their closest points on M, with a fairness term on\n"
     "the displacement; steps that flip limit faces are halved. Crease and boundary vertices slide along\n"
     "their crease line, corners stay, T-vertices stay on their long edge. Faces and tags are kept.\n"
     "Method and evidence: docs/fitting.md.",
     {{"ref", "M", "reference surface (any mesh format quadcage reads)", ""},
      {"output", "OUT", "fitted cage (.obj keeps the tags; .off/.ply drop them)", ""},
      {"levels", "K", "refinement level whose limit points are fitted, 1..4", "1"},
      {"measure-levels", "K", "level of the limit surface measured for the report and the message", "2"},
      {"iterations", "K", "outer iterations (closest points, solve, guarded step), 0..100", "3"},
      {"fairness", "W", "weight of the umbrella term on the displacement (dimensionless)", "2.5"},
      {"point-weight", "W", "weight of the point-to-point term (dimensionless)", "0.1"},
      {"tangent-weight", "W", "weight of tangential cage vertex motion (dimensionless)", "5"},
      {"reference-weight", "W", "weight of the reference side, M's vertices to the limit (dimensionless)", "6"},
      {"regularization-decay", "F", "fairness and tangent weights times F per outer iteration, (0,1]", "1"},
      {"tail-emphasis", "E", "both sides: extra weight of pairs beyond half the maximum distance, 1 + E t^2", "1.5"},
      {"far-emphasis", "E", "reference side: extra weight of pairs farther than the RMS, 1 + E (d/rms)^2", "0"},
      {"report", "R.json", "fit statistics and limit deviation before/after as JSON", ""},
      {"quiet", "", "no messages (and no deviation measurement unless --report)", ""}},
     1, 1, run});

}  // namespace
}  // namespace qc::cli
