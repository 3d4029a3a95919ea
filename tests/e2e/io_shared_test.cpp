// End-to-end: every mesh in ../shared/meshes loads with the vertex and face counts MANIFEST.md
// declares (igea.ply: the number of tristrip triangles), build_trimesh turns each into a manifold
// mesh without OpenMesh refusing a face, and the known messy files report their repairs. Every
// OpenSubdiv regression shape (../shared/osd-shapes) loads with its tags. Skips when data is absent.
#include "core/load.h"
#include "core/errors.h"
#include "core/io.h"
#include "core/repair.h"
#include "support/test_support.h"

#include <gmock/gmock.h>

#include <cstring>

namespace qc {
namespace {

struct SharedMesh {
  const char* file;
  int vertices, faces;
  bool all_triangles;
};

const SharedMesh kMeshes[] = {
    {"elephant.off", 20007, 40022, true},       {"fertility.off", 4494, 9000, true},
    {"tweety.off", 192, 380, true},             {"rockerarm.off", 10044, 20088, true},
    {"rockerarm_800.off", 800, 1600, true},     {"hand.obj", 7993, 15982, true},
    {"hand_scan.off", 50085, 99999, true},      {"kitten.obj", 9275, 18550, true},
    {"kitten_2500.off", 2500, 5000, true},      {"fandisk.off", 6475, 12946, true},
    {"casting.off", 5096, 10224, true},         {"block.off", 2132, 4272, true},
    {"crank.off", 49986, 100028, true},         {"wingnut.obj", 3047, 6090, true},
    {"sword.obj", 22293, 44582, true},          {"bunny.off", 34835, 69666, true},
    {"spot.obj", 2930, 5856, true},             {"cow.obj", 2903, 5804, true},
    {"armadillo.obj", 14587, 29170, true},      {"nefertiti.obj", 35002, 70000, true},
    {"camelhead.off", 11381, 22704, true},      {"demosthenes.obj", 8394, 16719, true},
    {"plane_holes.obj", 8519, 16747, true},     {"lionstatue.obj", 31825, 63338, true},
    {"stanford-bunny.obj", 35947, 69451, true}, {"kitten_messy.off", 25619, 50377, true},
    {"broken.off", 7579, 10220, true},          {"igea.ply", 134345, 268686, true},
    {"fandisk_quads.off", 766, 764, false},     {"sword_quad.obj", 22293, 22465, false},
    {"spot_control_mesh.obj", 188, 180, false},
};

class SharedMeshTest : public ::testing::TestWithParam<SharedMesh> {};

TEST_P(SharedMeshTest, LoadsWithManifestCountsAndRepairsToManifold) {
  const SharedMesh& s = GetParam();
  QC_REQUIRE_SHARED(path, std::string("meshes/") + s.file);
  RawMesh raw = read_raw_mesh(path);
  EXPECT_EQ(static_cast<int>(raw.points.size()), s.vertices);
  EXPECT_EQ(static_cast<int>(raw.faces.size()), s.faces);
  bool tris = true;
  for (const auto& f : raw.faces) tris = tris && f.size() == 3;
  EXPECT_EQ(tris, s.all_triangles);
  if (std::string(s.file) != "kitten_messy.off") {
    EXPECT_TRUE(raw.warnings.empty());
  }
  RepairReport r;
  TriMesh m = build_trimesh(raw, &r);
  EXPECT_EQ(r.isolated_faces, 0);
  EXPECT_EQ(r.nonorientable_edges_cut, 0);
  EXPECT_EQ(r.vertices, static_cast<int>(m.n_vertices()));
  EXPECT_GT(m.n_faces(), 0u);
  int nonmanifold = 0;
  for (auto v : m.vertices()) nonmanifold += !m.is_manifold(v) || m.is_isolated(v);
  EXPECT_EQ(nonmanifold, 0);
  // Triangles kept = input triangles (after the polygon split) minus dropped faces.
  if (s.all_triangles) {
    EXPECT_EQ(static_cast<int>(m.n_faces()), s.faces - r.degenerate_faces - r.duplicate_faces);
  }
  const std::string f = s.file;
  const bool messy = f == "kitten_messy.off" || f == "crank.off" || f == "cow.obj" || f == "broken.off" ||
                     f == "lionstatue.obj" || f == "stanford-bunny.obj";
  if (!messy) {
    EXPECT_FALSE(r.changed()) << ::testing::PrintToString(r.lines());
    EXPECT_EQ(r.components, 1);
  }
}

INSTANTIATE_TEST_SUITE_P(Meshes, SharedMeshTest, ::testing::ValuesIn(kMeshes),
                         [](const ::testing::TestParamInfo<SharedMesh>& i) {
                           std::string n = i.param.file;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

TEST(SharedMessy, KittenMessy) {
  QC_REQUIRE_SHARED(path, "meshes/kitten_messy.off");
  RawMesh raw = read_raw_mesh(path);
  // The two malformed face lines (count 4, 3 indices + RGBA) are read as triangles.
  ASSERT_EQ(raw.warnings.size(), 2u);
  EXPECT_THAT(raw.warnings[0], ::testing::StartsWith(path.string() + ":35737: "));
  EXPECT_THAT(raw.warnings[1], ::testing::StartsWith(path.string() + ":35738: "));
  EXPECT_EQ(raw.faces[35737 - 25622].size(), 3u);
  EXPECT_EQ(raw.faces[35737 - 25622], (std::vector<int>{5331, 4557, 5033}));
  RepairReport r;
  build_trimesh(raw, &r);
  EXPECT_EQ(r.welded_vertices, 167);  // MANIFEST: 167 duplicated vertex positions
  EXPECT_EQ(r.nonmanifold_vertices_split, 20);
  EXPECT_EQ(r.nonmanifold_edges_split, 0);
  EXPECT_EQ(r.components, 1);
  // Without welding the split count is MANIFEST's 42 non-manifold vertices.
  RepairOptions no_weld;
  no_weld.weld_exact_duplicates = false;
  build_trimesh(raw, &r, no_weld);
  EXPECT_EQ(r.nonmanifold_vertices_split, 42);
}

TEST(SharedMessy, CrankDuplicatedFaces) {
  QC_REQUIRE_SHARED(path, "meshes/crank.off");
  RepairReport r;
  load_trimesh(path.string(), &r);
  EXPECT_EQ(r.duplicate_faces, 12);
  // After removing the duplicates, 12 single triangles still sit on 24 edges of the surface: each is
  // detached as its own component.
  EXPECT_EQ(r.nonmanifold_edges_split, 24);
  EXPECT_EQ(r.components, 13);
  EXPECT_EQ(r.welded_vertices, 0);
}

TEST(SharedMessy, CowPinchedVertex) {
  QC_REQUIRE_SHARED(path, "meshes/cow.obj");
  RepairReport r;
  TriMesh m = load_trimesh(path.string(), &r);
  EXPECT_EQ(r.nonmanifold_vertices_split, 1);
  EXPECT_EQ(r.duplicated_vertices, 1);
  EXPECT_EQ(r.nonmanifold_edges_split, 0);
  EXPECT_EQ(m.n_vertices(), 2904u);
  EXPECT_EQ(r.components, 1);
}

TEST(SharedMessy, Broken) {
  QC_REQUIRE_SHARED(path, "meshes/broken.off");
  RepairReport r;
  load_trimesh(path.string(), &r);
  EXPECT_EQ(r.welded_vertices, 13);          // MANIFEST: 13 duplicated vertex positions
  EXPECT_EQ(r.nonmanifold_edges_split, 8);   // MANIFEST: nm E = 8
  EXPECT_EQ(r.components, 87);               // MANIFEST: 87 pieces
}

TEST(SharedMessy, LionstatueOrientation) {
  QC_REQUIRE_SHARED(path, "meshes/lionstatue.obj");
  RepairReport r;
  load_trimesh(path.string(), &r);
  // MANIFEST: 4 edges with inconsistent orientation = two adjacent flipped triangles.
  EXPECT_EQ(r.flipped_faces, 2);
  EXPECT_EQ(r.nonorientable_edges_cut, 0);
  EXPECT_EQ(r.duplicated_vertices, 0);
}

TEST(SharedMessy, StanfordBunnyUnreferenced) {
  QC_REQUIRE_SHARED(path, "meshes/stanford-bunny.obj");
  RepairReport r;
  TriMesh m = load_trimesh(path.string(), &r);
  EXPECT_EQ(r.unused_vertices, 1113);  // MANIFEST: 1113 unreferenced vertices
  EXPECT_EQ(m.n_vertices(), 35947u - 1113u);
}

TEST(SharedRoundTrip, BitExactInEveryFormat) {
  for (const char* rel : {"meshes/bunny.off", "meshes/spot_control_mesh.obj", "osd-shapes/catmark_car.obj"}) {
    QC_REQUIRE_SHARED(path, rel);
    RawMesh in = read_raw_mesh(path);
    test::TempDir dir;
    for (const char* name : {"r.obj", "r.off", "r.ply", "rb.ply"}) {
      WriteOptions o;
      o.binary_ply = std::string(name) == "rb.ply";
      write_mesh(dir / name, in, o);
      RawMesh back = read_raw_mesh(dir / name);
      ASSERT_EQ(back.points.size(), in.points.size()) << rel << " " << name;
      size_t differ = 0;
      for (size_t i = 0; i < in.points.size(); ++i)
        for (int k = 0; k < 3; ++k)
          differ += std::memcmp(&back.points[i][k], &in.points[i][k], sizeof(double)) != 0;
      EXPECT_EQ(differ, 0u) << rel << " " << name;
      EXPECT_EQ(back.faces, in.faces) << rel << " " << name;
      if (std::string(name) == "r.obj") {  // tags survive
        EXPECT_EQ(back.tags.creases.size(), in.tags.creases.size());
        EXPECT_EQ(back.tags.corners.size(), in.tags.corners.size());
        EXPECT_EQ(back.tags.boundary, in.tags.boundary);
      }
    }
  }
}

TEST(SharedOsdShapes, AllLoadWithTags) {
  QC_REQUIRE_SHARED(dir, "osd-shapes");
  int shapes = 0, creases = 0, unsupported = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    if (e.path().extension() != ".obj") continue;
    ++shapes;
    RawMesh raw = read_raw_mesh(e.path());
    creases += static_cast<int>(raw.tags.creases.size());
    const std::string stem = e.path().stem().string();
    const bool hedit = stem.find("hedit") != std::string::npos;
    EXPECT_EQ(!raw.tags.unsupported.empty(), hedit) << stem;
    unsupported += hedit;
    RepairReport r;
    PolyMesh m = build_polymesh(raw, &r);
    EXPECT_EQ(r.isolated_faces, 0) << stem;
    for (auto v : m.vertices()) EXPECT_TRUE(m.is_manifold(v)) << stem;
  }
  EXPECT_EQ(shapes, 122);
  EXPECT_EQ(unsupported, 5);
  EXPECT_EQ(creases, 1379);  // 1379 `t crease 2/1/0` lines, one edge each
  // Spot checks of the tag mapping.
  RawMesh eo = read_raw_mesh(dir / "catmark_edgeonly.obj");
  EXPECT_TRUE(eo.tags.boundary_tagged);
  EXPECT_EQ(eo.tags.boundary, BoundaryInterpolation::EdgeOnly);  // `t interpolateboundary 1/0/0 2`
  RawMesh ec = read_raw_mesh(dir / "catmark_edgecorner.obj");
  EXPECT_EQ(ec.tags.boundary, BoundaryInterpolation::EdgeAndCorner);  // `... 1`
  RawMesh ch = read_raw_mesh(dir / "catmark_chaikin1.obj");
  EXPECT_EQ(ch.tags.crease_method, CreaseMethod::Chaikin);
}

}  // namespace
}  // namespace qc
