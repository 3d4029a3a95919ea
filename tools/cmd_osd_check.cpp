// `quadcage osd-check CAGE [--levels K] [--json]`: refines the cage with our Catmull-Clark
// (subdiv/catmull_clark.h) and with OpenSubdiv (subdiv/osd_bridge.h) and prints the largest
// deviation of refined points, limit positions (relative to the bounding-box diagonal) and limit
// normals (degrees). Exit 0 when all agree (points within 1e-6, normals within 1e-6 degrees),
// 1 when they do not, 2 bad usage, 3 bad input.
#include "core/io.h"
#include "subdiv/osd_bridge.h"
#include "tools/cli.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <iostream>

namespace qc::cli {
namespace {

constexpr double kTolerance = 1e-6;        // relative to the bounding-box diagonal
constexpr double kNormalToleranceDeg = 1e-6;

int run(const Args& args) {
  SubdivOptions o;
  o.levels = static_cast<int>(args.get_int("levels", 2, 0, 6));
  o.t_vertices = !args.flag("no-t-vertices");
  if (auto b = args.value("boundary")) {
    if (*b == "edge") o.boundary = BoundaryInterpolation::EdgeOnly;
    else if (*b == "corner") o.boundary = BoundaryInterpolation::EdgeAndCorner;
    else if (*b == "none") o.boundary = BoundaryInterpolation::None;
    else throw UsageError("--boundary: expected edge, corner or none, got '" + *b + "'");
  }
  RawMesh cage = read_raw_mesh(args.positional()[0]);
  if (cage.faces.empty()) throw InputError(cage.source, 0, "the cage has no faces");
  OsdComparison c = compare_with_opensubdiv(cage, o);
  bool ok = c.passes(kTolerance, kNormalToleranceDeg);
  if (args.flag("json")) {
    nlohmann::json j;
    j["cage"] = args.positional()[0];
    j["levels"] = c.levels;
    j["bbox_diagonal"] = c.bbox_diagonal;
    j["max_refined_deviation"] = c.max_refined_deviation;
    j["max_limit_deviation"] = c.max_limit_deviation;
    j["max_normal_angle_deg"] = c.max_normal_angle_deg;
    j["compared_points"] = c.compared_points;
    j["compared_limit"] = c.compared_limit;
    j["compared_normals"] = c.compared_normals;
    j["skipped_normals"] = c.skipped_normals;
    j["excluded_points"] = c.excluded_points;
    j["unmapped"] = c.unmapped;
    j["osd_tangents_available"] = c.osd_tangents_available;
    j["tolerance"] = kTolerance;
    j["normal_tolerance_deg"] = kNormalToleranceDeg;
    j["unsupported_tags"] = cage.tags.unsupported;
    j["pass"] = ok;
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("osd-check %s, levels %d\n", args.positional()[0].c_str(), c.levels);
    std::printf("  refined points : max deviation %.3e of bbox diagonal (%d compared, %d T-influenced excluded)\n",
                c.max_refined_deviation, c.compared_points, c.excluded_points);
    std::printf("  limit positions: max deviation %.3e of bbox diagonal (%d compared)\n", c.max_limit_deviation,
                c.compared_limit);
    std::printf("  limit normals  : max angle %.3e deg (%d compared, %d skipped%s)\n", c.max_normal_angle_deg,
                c.compared_normals, c.skipped_normals,
                c.osd_tangents_available ? "" : "; OpenSubdiv cannot evaluate tangents on this mesh");
    if (c.unmapped) std::printf("  %d vertices without an OpenSubdiv counterpart\n", c.unmapped);
    if (!cage.tags.unsupported.empty())
      std::printf("  note: unsupported tags ignored by both (hierarchical edits are not in Far)\n");
    std::printf("%s (tolerance %.0e, normals %.0e deg)\n", ok ? "AGREE" : "DISAGREE", kTolerance, kNormalToleranceDeg);
  }
  return ok ? 0 : 1;
}

CommandRegistrar reg({"osd-check", "compare our subdivision with OpenSubdiv's (refined points, limit, normals)",
                      "osd-check CAGE [--levels K] [--json] [--boundary edge|corner|none]",
                      "Refines CAGE with quadcage's Catmull-Clark and with OpenSubdiv 3.5 (same tags and\n"
                      "options) and reports the largest deviations: refined points of every level and limit\n"
                      "positions relative to the bounding-box diagonal, limit normals in degrees. With T-vertices\n"
                      "only the T-free region is compared. Exit 0 when within 1e-6 (normals 1e-6 deg), 1 otherwise.",
                      {{"levels", "K", "refinement levels, 0..6", "2"},
                       {"json", "", "machine-readable output", ""},
                       {"boundary", "edge|corner|none", "boundary interpolation override", "tag or edge"},
                       {"no-t-vertices", "", "no T-vertex handling (compare everything)", ""}},
                      1, 1, run});

}  // namespace
}  // namespace qc::cli
