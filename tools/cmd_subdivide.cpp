// `quadcage subdivide CAGE -o OUT.{obj,off,ply} --levels K [--limit] [--boundary edge|corner|none]`:
// T-vertex-aware Catmull-Clark refinement (subdiv/catmull_clark.h, paper §5) of a polygon cage
// with OpenSubdiv's tags; with --limit the points are moved to the limit surface and per-vertex
// limit normals are written (OBJ `vn`, PLY nx/ny/nz, OFF as NOFF).
#include "core/atomic_file.h"
#include "core/io.h"
#include "subdiv/catmull_clark.h"
#include "tools/cli.h"

#include <algorithm>
#include <iostream>

namespace qc::cli {
namespace {

std::optional<BoundaryInterpolation> parse_boundary(const Args& args) {
  auto v = args.value("boundary");
  if (!v) return std::nullopt;
  if (*v == "edge") return BoundaryInterpolation::EdgeOnly;
  if (*v == "corner") return BoundaryInterpolation::EdgeAndCorner;
  if (*v == "none") return BoundaryInterpolation::None;
  throw UsageError("--boundary: expected edge, corner or none, got '" + *v + "'");
}

std::optional<CreaseMethod> parse_crease(const Args& args) {
  auto v = args.value("crease-method");
  if (!v) return std::nullopt;
  if (*v == "uniform") return CreaseMethod::Uniform;
  if (*v == "chaikin") return CreaseMethod::Chaikin;
  throw UsageError("--crease-method: expected uniform or chaikin, got '" + *v + "'");
}

int run(const Args& args) {
  if (!args.value("output")) throw UsageError("missing -o OUT.{obj,off,ply}");
  const std::string out = *args.value("output");
  MeshFormat fmt = format_from_extension(out);
  if (fmt != MeshFormat::Obj && fmt != MeshFormat::Off && fmt != MeshFormat::Ply)
    throw UsageError("-o: output must end in .obj, .off or .ply, got '" + out + "'");
  SubdivOptions o;
  o.levels = static_cast<int>(args.get_int("levels", 2, 0, 8));
  o.limit = args.flag("limit");
  o.boundary = parse_boundary(args);
  o.crease_method = parse_crease(args);
  o.t_vertices = !args.flag("no-t-vertices");
  o.t_angle_tolerance_deg = args.get_double("t-angle", 10.0, 0.0, 45.0);
  check_output_path(out);
  RawMesh cage = read_raw_mesh(args.positional()[0]);
  if (cage.faces.empty()) throw InputError(cage.source, 0, "the cage has no faces");
  double faces = 0;
  for (const auto& f : cage.faces) faces += static_cast<double>(f.size());
  faces *= static_cast<double>(1ull << (2 * std::max(0, o.levels - 1)));
  if (faces > 6e7)
    throw UsageError("--levels " + std::to_string(o.levels) + " would create about " +
                     std::to_string(static_cast<long long>(faces)) + " faces (limit 60M): use fewer levels");
  const bool quiet = args.flag("quiet");
  if (!quiet && !cage.tags.unsupported.empty()) {
    std::cerr << "subdivide: warning: ignoring unsupported tags:";
    for (const auto& t : cage.tags.unsupported) std::cerr << " " << t;
    std::cerr << "\n";
  }
  SubdivStats stats;
  SurfaceMesh s = subdivide(cage, o, &stats);
  RawMesh r;
  r.points = std::move(s.points);
  r.faces = std::move(s.faces);
  r.tags = std::move(s.tags);
  r.tags.boundary_tagged = cage.tags.boundary_tagged || o.boundary.has_value();
  r.source = out;
  WriteOptions w;
  if (o.limit) {
    r.normals = std::move(s.normals);
    w.write_normals = true;
  }
  write_mesh(out, r, w);
  if (!quiet)
    std::cerr << "subdivide: " << stats.cage_vertices << " vertices / " << stats.cage_faces << " faces, "
              << stats.t_vertices << " T-vertices (" << stats.t_split_faces << " splits) -> level " << o.levels
              << ": " << r.points.size() << " vertices / " << r.faces.size() << " faces, "
              << stats.final_t_vertices << " T-vertices" << (o.limit ? ", at the limit" : "") << "; wrote "
              << out << "\n";
  return 0;
}

CommandRegistrar reg(
    {"subdivide", "T-vertex-aware Catmull-Clark subdivision (OpenSubdiv Catmark rules, tags, limit)",
     "subdivide CAGE -o OUT.{obj,off,ply} [--levels K] [--limit] [--boundary edge|corner|none]",
     "Uniform Catmull-Clark refinement with OpenSubdiv 3.5 Catmark semantics: boundary interpolation,\n"
     "semi-sharp creases (uniform / Chaikin), corners, holes, smooth triangles from the cage's OBJ `t` tags.\n"
     "T-vertices (corners within --t-angle of 180 degrees, or tagged `t tvertex`) are the edge points of\n"
     "their long edge (paper §5); edges with several T-vertices are split first. --limit writes limit\n"
     "positions and unit limit normals (OBJ vn, PLY nx/ny/nz, NOFF).",
     {{"output", "OUT", "output mesh (.obj, .off, .ply)", ""},
      {"levels", "K", "refinement levels, 0..8", "2"},
      {"limit", "", "move points to the limit surface and write normals", ""},
      {"boundary", "edge|corner|none", "boundary interpolation (overrides `t interpolateboundary`)", "tag or edge"},
      {"crease-method", "uniform|chaikin", "crease sharpness subdivision (overrides `t creasemethod`)", "tag or uniform"},
      {"no-t-vertices", "", "treat T-vertex corners as ordinary polygon corners (plain OpenSubdiv)", ""},
      {"t-angle", "DEG", "tolerance in degrees around a 180-degree corner for T-vertex detection", "10"},
      {"quiet", "", "no messages", ""}},
     1, 1, run});

}  // namespace
}  // namespace qc::cli
