// quadcage export CAGE -o OUT.{glb,gltf} --levels K [--cage] [--scale S] [--embed]:
// the Catmull-Clark limit surface of a cage (and optionally the cage) as glTF 2.0.
#include "export/export_limit_surface.h"
#include "core/atomic_file.h"
#include "core/io.h"
#include "tools/cli.h"
#include "tools/progress_bar.h"

#include <algorithm>
#include <cctype>
#include <iostream>

namespace {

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
  const auto st = qc::gltf::export_limit_surface(cage, out, opt);
  bar.finish();
  if (!args.flag("quiet")) {
    std::cout << "wrote " << out.string();
    if (!st.gltf.bin_path.empty()) std::cout << " (+ " << st.gltf.bin_path.filename().string() << ")";
    std::cout << ": " << st.gltf.vertices << " vertices, " << st.gltf.triangles << " triangles (levels "
              << opt.levels << ", " << st.gltf.index_bits << "-bit indices)";
    if (opt.include_cage)
      std::cout << ", cage " << st.gltf.cage_vertices << " vertices " << st.gltf.cage_edges << " edges "
                << st.gltf.cage_polygons << " polygons";
    std::cout << "; boundary edges " << st.edges.boundary_edges << "\n";
  }
  return 0;
}

qc::cli::CommandRegistrar reg({
    "export",
    "Catmull-Clark limit surface of a cage (and the cage) to glTF 2.0",
    "export CAGE -o OUT.{glb,gltf} [--levels K] [--cage] [--scale S] [--embed]",
    "Reads a polygon cage (OBJ with OpenSubdiv tags, OFF, PLY), refines it K times with the\n"
    "T-vertex-aware Catmull-Clark scheme, evaluates limit positions and normals, triangulates\n"
    "every face over all its corners (no T-junctions: a closed cage gives a closed surface) and\n"
    "writes glTF 2.0: .glb, or .gltf with a side-car .bin (default) or an embedded buffer (--embed).\n"
    "--cage adds the control cage as a second mesh (edges as LINES, polygons with the\n"
    "FB_ngon_encoding convention, creases in the mesh's extras). See docs/gltf.md.",
    {{"output", "FILE", "output .glb or .gltf (required)", ""},
     {"levels", "K", "Catmull-Clark levels before the limit, 0..8", "3"},
     {"cage", "", "also write the control cage as a second mesh", ""},
     {"scale", "S", "multiply coordinates by S (glTF unit: metre; 0.001 for mm input)", "1"},
     {"embed", "", ".gltf: embed the buffer as a data URI instead of a side-car .bin", ""},
     {"name", "NAME", "name of the scene, node and mesh", "input file stem"},
     {"quiet", "", "no progress bar and no summary line", ""}},
    1,
    1,
    run_export,
});

}  // namespace
