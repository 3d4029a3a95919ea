// quadcage export CAGE -o OUT.{glb,gltf} --levels K [--cage] [--scale S] [--embed]:
// the Catmull-Clark limit surface of a cage (and optionally the cage) as glTF 2.0. --deviation M
// colours the surface by its distance to M (COLOR_0, the ramp of `render --deviation`).
#include "export/export_limit_surface.h"
#include "core/load.h"
#include "fit/limit_deviation.h"
#include "subdiv/catmull_clark.h"
#include "tools/render.h"
#include "core/atomic_file.h"
#include "core/io.h"
#include "tools/cli.h"
#include "tools/progress_bar.h"

#include <algorithm>
#include <cctype>
#include <iostream>

namespace {

/// The limit surface coloured by its distance to the reference (COLOR_0), written to out.
qc::gltf::GltfWriteStats export_deviation(const qc::RawMesh& cage, const std::filesystem::path& out,
                                          qc::gltf::ExportOptions opt, const qc::cli::Args& args, double* max_pct) {
  const qc::TriMesh M = qc::load_trimesh(*args.value("deviation"));
  const qc::SurfaceIndex index(M);
  qc::SubdivOptions so;
  so.levels = opt.levels;
  so.limit = true;
  const qc::SurfaceMesh limit = qc::subdivide(cage, so);
  const qc::gltf::TriSurface tri = qc::gltf::tessellate(limit).mesh;
  const std::vector<double> d = qc::point_distances_pct(tri.points, index);
  *max_pct = args.has("max") ? args.get_double("max", 1, 1e-12, 1e9) : 1e-12;
  if (!args.has("max"))
    for (double x : d) *max_pct = std::max(*max_pct, x);
  opt.gltf.base_color = {1, 1, 1, 1};
  for (double x : d) opt.gltf.vertex_colors.push_back(qc::cli::deviation_colour(x / *max_pct));
  return qc::gltf::write_gltf(out, tri, opt.gltf, opt.include_cage ? &cage : nullptr);
}

int run_export(const qc::cli::Args& args) {
  const std::filesystem::path in = args.positional().at(0);
  const auto out_opt = args.value("output");
  if (!out_opt) throw qc::UsageError("missing -o/--output OUT.glb|OUT.gltf");
  const std::filesystem::path out = *out_opt;
  std::string ext = out.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  if (ext != ".glb" && ext != ".gltf") throw qc::UsageError("output " + out.string() + ": expected .glb or .gltf");
  if (args.flag("embed") && ext != ".gltf") throw qc::UsageError("--embed applies to .gltf output only");

  qc::gltf::ExportOptions opt;
  opt.levels = static_cast<int>(args.get_int("levels", 3, 0, 8));
  opt.include_cage = args.flag("cage");
  opt.gltf.scale = args.get_double("scale", 1.0, 1e-12, 1e12);
  opt.gltf.embed_buffers = args.flag("embed");
  opt.gltf.name = args.get("name", in.stem().string());
  qc::check_output_path(out);  // fail before the work

  const qc::RawMesh cage = qc::read_raw_mesh(in);
  qc::cli::ProgressBar bar(args.flag("quiet") ? qc::cli::ProgressDisplay::Off : qc::cli::ProgressDisplay::OnTerminal);
  opt.progress = &bar;
  qc::gltf::ExportStats st;
  double max_pct = 0;
  if (args.value("deviation")) st.gltf = export_deviation(cage, out, opt, args, &max_pct);
  else st = qc::gltf::export_limit_surface(cage, out, opt);
  bar.finish();
  if (!args.flag("quiet")) {
    std::cout << "wrote " << out.string();
    if (!st.gltf.bin_path.empty()) std::cout << " (+ " << st.gltf.bin_path.filename().string() << ")";
    std::cout << ": " << st.gltf.vertices << " vertices, " << st.gltf.triangles << " triangles (levels "
              << opt.levels << ", " << st.gltf.index_bits << "-bit indices)";
    if (opt.include_cage)
      std::cout << ", cage " << st.gltf.cage_vertices << " vertices " << st.gltf.cage_edges << " edges "
                << st.gltf.cage_polygons << " polygons";
    if (args.value("deviation")) std::cout << "; COLOR_0: distance to the reference, 0 to " << max_pct << "% of its diagonal\n";
    else std::cout << "; boundary edges " << st.edges.boundary_edges << "\n";
  }
  return 0;
}

qc::cli::CommandRegistrar reg({
    "export",
    "Catmull-Clark limit surface of a cage (and the cage) to glTF 2.0",
    "export CAGE -o OUT.{glb,gltf} [--levels K] [--cage] [--scale S] [--embed] [--deviation M [--max P]]",
    "Reads a polygon cage (OBJ with OpenSubdiv tags, OFF, PLY), refines it K times with the\n"
    "T-vertex-aware Catmull-Clark scheme, evaluates limit positions and normals, triangulates\n"
    "every face over all its corners (no T-junctions: a closed cage gives a closed surface) and\n"
    "writes glTF 2.0: .glb, or .gltf with a side-car .bin (default) or an embedded buffer (--embed).\n"
    "--cage adds the control cage as a second mesh (edges as LINES, polygons with the\n"
    "FB_ngon_encoding convention, creases in the mesh's extras). --deviation M writes COLOR_0: the distance\n"
    "of each vertex to M, blue 0, white half, red --max (default the largest; % of M's diagonal), the\n"
    "ramp of `quadcage render --deviation`. See docs/gltf.md and docs/fitting.md.",
    {{"output", "FILE", "output .glb or .gltf (required)", ""},
     {"levels", "K", "Catmull-Clark levels before the limit, 0..8", "3"},
     {"cage", "", "also write the control cage as a second mesh", ""},
     {"scale", "S", "multiply coordinates by S (glTF unit: metre; 0.001 for mm input)", "1"},
     {"embed", "", ".gltf: embed the buffer as a data URI instead of a side-car .bin", ""},
     {"name", "NAME", "name of the scene, node and mesh", "input file stem"},
     {"deviation", "M", "colour the surface by its distance to M (glTF COLOR_0)", ""},
     {"max", "P", "with --deviation: distance (% of M's diagonal) shown red", "largest distance"},
     {"quiet", "", "no progress bar and no summary line", ""}},
    1,
    1,
    run_export,
});

}  // namespace
