// Tests for core/io.h: every reader and variant on crafted files, writers and round trips, and bad
// inputs (each must raise qc::InputError whose message starts with the file name and, for text
// formats, the right line number).
#include "core/errors.h"
#include "core/io.h"
#include "core/repair.h"
#include "support/test_support.h"

#include <gmock/gmock.h>

#include <bit>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>

namespace qc {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;
namespace fs = std::filesystem;

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream os(p, std::ios::binary);
  os.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

/// The InputError message of reading `p`, or "<no error>".
std::string read_error(const fs::path& p) {
  try {
    read_raw_mesh(p);
  } catch (const InputError& e) {
    return e.what();
  }
  return "<no error>";
}

std::string at_line(const fs::path& p, int line) { return p.string() + ":" + std::to_string(line) + ": "; }

template <class T>
void put(std::string& s, T v, bool big = false) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big) std::reverse(b, b + sizeof(T));
  s.append(b, sizeof(T));
}

/// "PREFIX<n>EXT" (built by append: GCC 12 warns falsely (-Wrestrict) on literal + to_string chains).
std::string fname(const char* prefix, int n, const char* ext) {
  std::string s(prefix);
  s.append(std::to_string(n)).append(ext);
  return s;
}

std::vector<std::vector<int>> F(std::initializer_list<std::vector<int>> l) { return l; }

// ------------------------------------------------------------------------------------------------
// OBJ
// ------------------------------------------------------------------------------------------------

TEST(ObjReader, AllIndexStylesNegativeIndicesAndIgnoredLines) {
  test::TempDir dir;
  auto p = dir / "styles.obj";
  test::write_text(p,
                   "# comment\r\n"
                   "mtllib missing.mtl\r\n"
                   "o thing\n"
                   "v 0 0 0\n"
                   "v 1.5 0 0 1.0\n"                 // w value ignored
                   "v 1 1 0 0.5 0.25 0.125\n"        // vertex colour ignored
                   "v -2e-3 +1 0   # trailing comment\n"
                   "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                   "vn 0 0 1\n"
                   "g group\nusemtl red\ns off\n"
                   "f 1 2 3\n"
                   "f 1/1 2/2 4/4\n"
                   "f 1//1 3//1 4//1\n"
                   "f 2/2/1 3/3/1 4/4/1\n"
                   "f -4 -3 -2 -1\n"                 // relative: the quad 1 2 3 4
                   "l 1 2\n"
                   "\tf\t1  3   2 \n");
  RawMesh m = read_raw_mesh(p);
  ASSERT_EQ(m.points.size(), 4u);
  EXPECT_EQ(m.points[1], Vec3d(1.5, 0, 0));
  EXPECT_EQ(m.points[2], Vec3d(1, 1, 0));
  EXPECT_EQ(m.points[3], Vec3d(-2e-3, 1, 0));
  EXPECT_EQ(m.faces, F({{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}, {0, 1, 2, 3}, {0, 2, 1}}));
  EXPECT_EQ(m.face_lines, (std::vector<long>{16, 17, 18, 19, 20, 22}));
  EXPECT_TRUE(m.tags.empty());
  EXPECT_EQ(m.source, p.string());
}

TEST(ObjReader, NegativeIndicesAreRelativeToVerticesSoFar) {
  test::TempDir dir;
  auto p = dir / "rel.obj";
  test::write_text(p, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 1 1 0\nf -3 -1 -2\n");
  RawMesh m = read_raw_mesh(p);
  EXPECT_EQ(m.faces, F({{0, 1, 2}, {1, 3, 2}}));
}

TEST(ObjReader, OpenSubdivTags) {
  test::TempDir dir;
  auto p = dir / "tags.obj";
  test::write_text(p,
                   "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nv 2 1 0\n"
                   "f 1 2 3 4\nf 2 5 6 3\n"
                   "t crease 4/2/0 0 1 1 2 2.5 10\n"   // two edges, one sharpness each
                   "t crease 4/1/0 2 3 3 0 1.5\n"      // two edges, shared sharpness
                   "t crease 2/1/0 4 5 -3\n"           // clamped at 0
                   "t corner 2/1/0 4 5 3.0\n"
                   "t hole 1/0/0 1\n"
                   "t interpolateboundary 1/0/0 1\n"
                   "t creasemethod 0/0/1 chaikin\n"
                   "t smoothtriangles 0/0/1 smooth\n"
                   "t tvertex 2/0/0 1 2\n"
                   "t facevaryinginterpolateboundary 1/0/0 1\n"
                   "t vertexedit 4/2/3 1 2 3 4 0.5 0.5 attr set P\n"
                   "t faceedit 1/0/1 0 hole\n"
                   "t vertexedit 1/0/0 3\n");
  RawMesh m = read_raw_mesh(p);
  const MeshTags& t = m.tags;
  ASSERT_EQ(t.creases.size(), 5u);
  EXPECT_EQ(t.creases[0].v0, 0);
  EXPECT_EQ(t.creases[0].v1, 1);
  EXPECT_EQ(t.creases[0].sharpness, 2.5);
  EXPECT_EQ(t.creases[1].v0, 1);
  EXPECT_EQ(t.creases[1].v1, 2);
  EXPECT_EQ(t.creases[1].sharpness, 10.0);
  EXPECT_EQ(t.creases[2].sharpness, 1.5);
  EXPECT_EQ(t.creases[3].v0, 3);
  EXPECT_EQ(t.creases[3].v1, 0);
  EXPECT_EQ(t.creases[3].sharpness, 1.5);
  EXPECT_EQ(t.creases[4].sharpness, 0.0);
  ASSERT_EQ(t.corners.size(), 2u);
  EXPECT_EQ(t.corners[1].v, 5);
  EXPECT_EQ(t.corners[1].sharpness, 3.0);
  EXPECT_EQ(t.holes, std::vector<int>{1});
  EXPECT_TRUE(t.boundary_tagged);
  EXPECT_EQ(t.boundary, BoundaryInterpolation::EdgeAndCorner);
  EXPECT_EQ(t.crease_method, CreaseMethod::Chaikin);
  EXPECT_TRUE(t.smooth_triangles);
  EXPECT_EQ(t.t_vertices, (std::vector<int>{1, 2}));
  EXPECT_EQ(t.unsupported, (std::vector<std::string>{"vertexedit", "faceedit"}));
}

TEST(ObjReader, InterpolateBoundaryMapping) {
  test::TempDir dir;
  const BoundaryInterpolation expect[3] = {BoundaryInterpolation::None, BoundaryInterpolation::EdgeAndCorner,
                                           BoundaryInterpolation::EdgeOnly};
  for (int k = 0; k < 3; ++k) {
    auto p = dir / fname("ib", k, ".obj");
    test::write_text(p, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\nt interpolateboundary 1/0/0 " + std::to_string(k) + "\n");
    RawMesh m = read_raw_mesh(p);
    EXPECT_EQ(m.tags.boundary, expect[k]) << k;
    EXPECT_TRUE(m.tags.boundary_tagged);
  }
  auto p = dir / "none.obj";
  test::write_text(p, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
  RawMesh m = read_raw_mesh(p);
  EXPECT_EQ(m.tags.boundary, BoundaryInterpolation::EdgeOnly);  // OpenSubdiv regression default
  EXPECT_FALSE(m.tags.boundary_tagged);
  EXPECT_EQ(m.tags.crease_method, CreaseMethod::Uniform);
}

TEST(ObjReader, Errors) {
  test::TempDir dir;
  const std::string tri = "v 0 0 0\nv 1 0 0\nv 0 1 0\n";
  struct Case {
    std::string name, text;
    int line;
    std::string what;
  };
  const std::vector<Case> cases = {
      {"range", tri + "f 1 2 3\nf 1 2 4\n", 5, "out of range"},
      {"negrange", tri + "f -1 -2 -4\n", 4, "out of range"},
      {"zero", tri + "f 0 1 2\n", 4, "index 0"},
      {"nan", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n", 2, "non-finite"},
      {"inf", "v 0 0 0\nv 1 0 0\nv 0 -inf 0\nf 1 2 3\n", 3, "non-finite"},
      {"bigexp", "v 0 0 1e999\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", 1, "coordinate"},
      {"twov", tri + "f 1 2\n", 4, "need at least 3"},
      {"badtok", tri + "f 1 2 x\n", 4, "bad face vertex"},
      {"badvt", tri + "f 1/a 2 3\n", 4, "bad face vertex"},
      {"shortv", "v 0 0\n", 1, "3 coordinates"},
      {"badcoord", "v 0 0 1.0.0\n", 1, "bad vertex coordinate"},
      {"nul", tri + "f 1 2 3\n\x01\x02" + std::string(1, '\0') + "xx\n", 5, "NUL"},
      {"tagrange", tri + "f 1 2 3\nt crease 2/1/0 0 3 1.0\n", 5, "out of range"},
      {"tagcount", tri + "f 1 2 3\nt crease 2/1/0 0 1\n", 5, "declares"},
      {"tagodd", tri + "f 1 2 3\nt crease 3/1/0 0 1 2 1.0\n", 5, "pairs"},
      {"tagib", tri + "f 1 2 3\nt interpolateboundary 1/0/0 3\n", 5, "expected 0, 1 or 2"},
      {"tagcm", tri + "f 1 2 3\nt creasemethod 0/0/1 fancy\n", 5, "normal or chaikin"},
      {"holerange", tri + "f 1 2 3\nt hole 1/0/0 1\n", 5, "face index"},
  };
  for (const auto& c : cases) {
    auto p = dir / (c.name + ".obj");
    test::write_text(p, c.text);
    std::string e = read_error(p);
    EXPECT_THAT(e, StartsWith(at_line(p, c.line))) << c.name;
    EXPECT_THAT(e, HasSubstr(c.what)) << c.name;
  }
  auto p = dir / "nofaces.obj";
  test::write_text(p, tri);
  EXPECT_EQ(read_error(p), p.string() + ": no faces");
  p = dir / "garbage.obj";
  std::string garbage;
  std::mt19937 rng(7);
  for (int i = 0; i < 4000; ++i) garbage += static_cast<char>(rng() & 0xff);
  write_bytes(p, garbage);
  EXPECT_THAT(read_error(p), StartsWith(p.string() + ":"));
}

// ------------------------------------------------------------------------------------------------
// OFF
// ------------------------------------------------------------------------------------------------

TEST(OffReader, PlainWithCommentsEverywhere) {
  test::TempDir dir;
  auto p = dir / "c.off";
  test::write_text(p,
                   "# leading comment\n\nOFF # header comment\n# between\n4 2 0\n"
                   "0 0 0\n# inside the vertices\n1 0 0 # trailing\n1 1 0\n  0 1 0  \n\n"
                   "3 0 1 2\n# between faces\n3 0 2 3   # done\n");
  RawMesh m = read_raw_mesh(p);
  ASSERT_EQ(m.points.size(), 4u);
  EXPECT_EQ(m.points[2], Vec3d(1, 1, 0));
  EXPECT_EQ(m.faces, F({{0, 1, 2}, {0, 2, 3}}));
  EXPECT_EQ(m.face_lines, (std::vector<long>{12, 14}));
  EXPECT_TRUE(m.warnings.empty());
}

TEST(OffReader, CountsOnHeaderLineAndVariants) {
  test::TempDir dir;
  auto p = dir / "inline.off";
  test::write_text(p, "OFF 3 1 3\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(read_raw_mesh(p).faces, F({{0, 1, 2}}));
  // COFF: per-vertex RGBA, per-face colours (int RGB and float RGBA).
  p = dir / "c.off";
  test::write_text(p,
                   "COFF\n4 2 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n1 1 0 0 0 255 255\n0 1 0 9 9 9 9\n"
                   "3 0 1 2 255 0 0\n3 0 2 3 0.5 0.5 0.5 1.0\n");
  RawMesh c = read_raw_mesh(p);
  EXPECT_EQ(c.points[3], Vec3d(0, 1, 0));
  EXPECT_EQ(c.faces, F({{0, 1, 2}, {0, 2, 3}}));
  // NOFF: normals; CNOFF: normals and colours; quad with colour.
  p = dir / "n.off";
  test::write_text(p, "NOFF\n4 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n1 1 0 0 0 1\n0 1 0 0 0 1\n4 0 1 2 3\n");
  EXPECT_EQ(read_raw_mesh(p).faces, F({{0, 1, 2, 3}}));
  p = dir / "cn.off";
  test::write_text(p,
                   "CNOFF\n3 1 0\n0 0 0 0 0 1 1 0 0 1\n1 0 0 0 0 1 1 0 0 1\n0 1 0 0 0 1 1 0 0 1\n3 2 1 0 0 0 1\n");
  EXPECT_EQ(read_raw_mesh(p).faces, F({{2, 1, 0}}));
}

TEST(OffReader, KittenMessyRuleDeclaredCountWithColour) {
  // kitten_messy.off: "4 a b c r g b a" = 3 indices + RGBA although 4 vertices are declared.
  test::TempDir dir;
  auto p = dir / "k.off";
  test::write_text(p,
                   "OFF\n5 3 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n2 2 0\n"
                   "4 0 1 2 1.000 0.000 0.000 0.75\n"
                   "4 0 1 2 3\n"
                   "4 0 2 3 4 1 0 0 1\n");
  RawMesh m = read_raw_mesh(p);
  EXPECT_EQ(m.faces, F({{0, 1, 2}, {0, 1, 2, 3}, {0, 2, 3, 4}}));
  ASSERT_EQ(m.warnings.size(), 1u);
  EXPECT_THAT(m.warnings[0], StartsWith(at_line(p, 8)));
  EXPECT_THAT(m.warnings[0], HasSubstr("read as a 3-gon"));
  // RGB variant too.
  p = dir / "k3.off";
  test::write_text(p, "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 0.5 0.5 0.5\n");
  EXPECT_EQ(read_raw_mesh(p).faces, F({{0, 1, 2}}));
  // Not the rule: fewer than 3 integer indices, a colour of the wrong size, nothing after.
  const std::string head = "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n";
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"4 0 1 0.5 0.5 0.5 0.5", "is not a vertex index"},
      {"4 0 1 2 0.5 0.5", "is not a vertex index"},
      {"4 0 1 2 0.5 0.5 0.5 0.5 0.5", "is not a vertex index"},
      {"4 0 1 2", "lists only 3"},
      {"4 0 1 2 x 0 0 0", "is not a vertex index"},
  };
  for (size_t i = 0; i < bad.size(); ++i) {
    auto q = dir / fname("bad", static_cast<int>(i), ".off");
    test::write_text(q, head + bad[i].first + "\n");
    std::string e = read_error(q);
    EXPECT_THAT(e, StartsWith(at_line(q, 7))) << bad[i].first;
    EXPECT_THAT(e, HasSubstr(bad[i].second)) << bad[i].first;
  }
}

TEST(OffReader, Errors) {
  test::TempDir dir;
  const std::string v4 = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n";
  const std::string v4long = "0.000000 0.000000 0.000000\n1.000000 0 0\n1 1.000000 0\n0 1.000000 0\n";
  struct Case {
    std::string name, text;
    int line;
    std::string what;
  };
  const std::vector<Case> cases = {
      {"header", "OF\n4 1 0\n" + v4 + "3 0 1 2\n", 1, "not an OFF file"},
      {"binary", "OFF BINARY\n", 1, "binary OFF"},
      {"counts", "OFF\n4 x 0\n" + v4 + "3 0 1 2\n", 2, "bad counts"},
      {"huge", "OFF\n1000000000 1 0\n" + v4 + "3 0 1 2\n", 2, "header declares 1000000000 vertices"},
      {"range", "OFF\n4 2 0\n" + v4 + "3 0 1 2\n3 0 1 4\n", 8, "out of range"},
      {"negative", "OFF\n4 1 0\n" + v4 + "3 0 -1 2\n", 7, "out of range"},
      {"nan", "OFF\n4 1 0\n0 0 0\n1 NaN 0\n1 1 0\n0 1 0\n3 0 1 2\n", 4, "non-finite"},
      {"inf", "OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 inf\n0 1 0\n3 0 1 2\n", 5, "non-finite"},
      {"twov", "OFF\n4 1 0\n" + v4 + "2 0 1\n", 7, "need at least 3"},
      {"extra", "OFF\n4 1 0\n" + v4 + "3 0 1 2 1 1 1 1 1\n", 7, "at most a 4-component colour"},
      {"truncfaces", "OFF\n4 3 0\n" + v4 + "3 0 1 2\n3 0 2 3\n", 8, "read 2 of 3 faces"},
      {"truncverts", "OFF\n5 1 0\n" + v4long, 6, "read 4 of 5 vertices"},
  };
  for (const auto& c : cases) {
    auto p = dir / (c.name + ".off");
    test::write_text(p, c.text);
    std::string e = read_error(p);
    EXPECT_THAT(e, StartsWith(at_line(p, c.line))) << c.name;
    EXPECT_THAT(e, HasSubstr(c.what)) << c.name;
  }
  auto p = dir / "comments_only.off";
  test::write_text(p, "# nothing\n\n");
  EXPECT_THAT(read_error(p), StartsWith(p.string() + ": empty file"));
}

TEST(OffReader, HugeHeaderFailsFastWithoutAllocating) {
  test::TempDir dir;
  auto p = dir / "huge.off";
  test::write_text(p, "OFF\n999999999 999999999 0\n0 0 0\n");
  auto t0 = std::chrono::steady_clock::now();
  EXPECT_THAT(read_error(p), HasSubstr("header declares"));
  // Not a timing assertion on speed, only a guard against allocating ~24 GB (would take seconds).
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 5.0);
}

// ------------------------------------------------------------------------------------------------
// PLY
// ------------------------------------------------------------------------------------------------

const std::vector<Vec3d> kQuadPts = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0.25}, {0, 1, -0.5}, {2, 0.5, 1e-3}};

std::string ply_header(const std::string& format, const std::string& body) {
  return "ply\nformat " + format + " 1.0\ncomment crafted\n" + body + "end_header\n";
}

TEST(PlyReader, AsciiFaceWithExtraPropertiesAndElements) {
  test::TempDir dir;
  auto p = dir / "a.ply";
  test::write_text(p, ply_header("ascii",
                                 "element vertex 5\nproperty float x\nproperty float y\nproperty float z\n"
                                 "property uchar red\nproperty list uchar float extra\n"
                                 "element face 2\nproperty list uchar int flags\nproperty list uchar int vertex_indices\n"
                                 "property float quality\n"
                                 "element edge 1\nproperty int vertex1\nproperty int vertex2\n") +
                          "0 0 0 255 0\n1 0 0 0 2 0.5 0.5\n1 1 0.25 7 1 3\n0 1 -0.5 0 0\n2 0.5 1e-3 1 0\n"
                          "1 9 4 0 1 2 3 0.5\n0 3 1 4 2 1.0\n0 1\n");
  RawMesh m = read_raw_mesh(p);
  ASSERT_EQ(m.points.size(), 5u);
  // ascii values are parsed as double whatever the declared type
  for (size_t i = 0; i < 5; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(m.points[i][k], kQuadPts[i][k]);
  EXPECT_EQ(m.faces, F({{0, 1, 2, 3}, {1, 4, 2}}));
}

TEST(PlyReader, AsciiTristripsAndVertexIndexName) {
  test::TempDir dir;
  auto p = dir / "s.ply";
  test::write_text(p, ply_header("ascii",
                                 "element vertex 5\nproperty double x\nproperty double y\nproperty double z\n"
                                 "element tristrips 1\nproperty list int int vertex_index\n") +
                          "0 0 0\n1 0 0\n1 1 0.25\n0 1 -0.5\n2 0.5 1e-3\n"
                          "8 0 1 3 2 -1 1 4 2\n");
  RawMesh m = read_raw_mesh(p);
  // Strip 0 1 3 2: (0,1,3), (3,1,2) [odd: first two swapped]; restart: (1,4,2).
  EXPECT_EQ(m.faces, F({{0, 1, 3}, {3, 1, 2}, {1, 4, 2}}));
  for (int k = 0; k < 3; ++k) EXPECT_EQ(m.points[2][k], kQuadPts[2][k]);
}

std::string binary_ply(bool big, bool strips, const std::string& index_type, const std::string& count_type) {
  std::string s = ply_header(big ? "binary_big_endian" : "binary_little_endian",
                             "element vertex 5\nproperty double x\nproperty float y\nproperty double z\n"
                             "property uchar alpha\n"
                             "element material 2\nproperty float shine\n"  // unknown fixed-size element
                             "element junk 1\nproperty list uchar short stuff\n"  // unknown element with a list
                             + std::string(strips ? "element tristrips 1\n" : "element face 2\n") +
                                 "property list " + count_type + " " + index_type + " vertex_indices\n");
  for (const auto& q : kQuadPts) {
    put<double>(s, q[0], big);
    put<float>(s, static_cast<float>(q[1]), big);
    put<double>(s, q[2], big);
    put<uint8_t>(s, 200);
  }
  put<float>(s, 1.0f, big);
  put<float>(s, 2.0f, big);
  put<uint8_t>(s, 2);
  put<int16_t>(s, 7, big);
  put<int16_t>(s, 8, big);
  auto put_count = [&](int n) {
    if (count_type == "uchar") put<uint8_t>(s, static_cast<uint8_t>(n));
    else if (count_type == "ushort") put<uint16_t>(s, static_cast<uint16_t>(n), big);
    else put<int32_t>(s, n, big);
  };
  auto put_index = [&](int v) {
    if (index_type == "int") put<int32_t>(s, v, big);
    else if (index_type == "uint") put<uint32_t>(s, static_cast<uint32_t>(v), big);
    else if (index_type == "short") put<int16_t>(s, static_cast<int16_t>(v), big);
    else put<uint16_t>(s, static_cast<uint16_t>(v), big);
  };
  if (strips) {
    // 0 1 3 2 2 4 -1 1 4 2 : strip with a repeated vertex (degenerate triangles dropped), restart.
    const std::vector<int> st = {0, 1, 3, 2, 2, 4, -1, 1, 4, 2};
    put_count(static_cast<int>(st.size()));
    for (int v : st) put_index(v);
  } else {
    put_count(4);
    for (int v : {0, 1, 2, 3}) put_index(v);
    put_count(3);
    for (int v : {1, 4, 2}) put_index(v);
  }
  return s;
}

TEST(PlyReader, BinaryLittleAndBigEndianFacesAllIndexTypes) {
  test::TempDir dir;
  int n = 0;
  for (bool big : {false, true})
    for (const char* it : {"int", "uint", "ushort"})
      for (const char* ct : {"uchar", "ushort", "int"}) {
        auto p = dir / fname("b", n++, ".ply");
        write_bytes(p, binary_ply(big, false, it, ct));
        RawMesh m = read_raw_mesh(p);
        ASSERT_EQ(m.points.size(), 5u);
        for (size_t i = 0; i < 5; ++i) {
          EXPECT_EQ(m.points[i][0], kQuadPts[i][0]);
          EXPECT_EQ(m.points[i][1], static_cast<double>(static_cast<float>(kQuadPts[i][1])));
          EXPECT_EQ(m.points[i][2], kQuadPts[i][2]);
        }
        EXPECT_EQ(m.faces, F({{0, 1, 2, 3}, {1, 4, 2}})) << big << it << ct;
      }
}

TEST(PlyReader, BinaryTristripsWithRestartAndDegenerates) {
  test::TempDir dir;
  for (bool big : {false, true}) {
    auto p = dir / (big ? "sbe.ply" : "sle.ply");
    write_bytes(p, binary_ply(big, true, "int", "int"));
    RawMesh m = read_raw_mesh(p);
    // 0 1 3 2 2 4: (0,1,3) (3,1,2) [odd] (3,2,2) dropped (2,2,4) dropped; restart 1 4 2: (1,4,2).
    EXPECT_EQ(m.faces, F({{0, 1, 3}, {3, 1, 2}, {1, 4, 2}}));
  }
}

TEST(PlyReader, Errors) {
  test::TempDir dir;
  // Truncated binary: cut inside the face list.
  std::string good = binary_ply(false, false, "int", "uchar");
  auto p = dir / "trunc.ply";
  write_bytes(p, good.substr(0, good.size() - 5));
  std::string e = read_error(p);
  EXPECT_THAT(e, StartsWith(p.string() + ": "));
  EXPECT_THAT(e, HasSubstr("unexpected end of file"));
  EXPECT_THAT(e, HasSubstr("(byte "));
  // Truncated inside the vertices.
  p = dir / "trunc2.ply";
  write_bytes(p, good.substr(0, good.find("end_header\n") + 11 + 30));
  EXPECT_THAT(read_error(p), StartsWith(p.string() + ":"));
  EXPECT_THAT(read_error(p), HasSubstr("bytes follow the header"));
  // Claims 10^9 vertices: fails on the element line before reading anything.
  p = dir / "huge.ply";
  write_bytes(p, ply_header("binary_little_endian",
                            "element vertex 1000000000\nproperty float x\nproperty float y\nproperty float z\n"
                            "element face 1\nproperty list uchar int vertex_indices\n") +
                     std::string(64, '\1'));
  e = read_error(p);
  EXPECT_THAT(e, StartsWith(at_line(p, 4)));
  EXPECT_THAT(e, HasSubstr("declares 1000000000 entries"));
  // Index out of range in binary: byte offset of the index.
  std::string bad = good;
  const size_t last = bad.size() - 4;  // last index of the last face (int)
  int32_t v = 5;
  std::memcpy(&bad[last], &v, 4);
  p = dir / "range.ply";
  write_bytes(p, bad);
  EXPECT_EQ(read_error(p), p.string() + ": vertex index 5 out of range (5 vertices) (byte " + std::to_string(last) + ")");
  // NaN in binary.
  bad = good;
  double nan = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(&bad[good.find("end_header\n") + 11], &nan, 8);
  p = dir / "nan.ply";
  write_bytes(p, bad);
  EXPECT_THAT(read_error(p), HasSubstr("non-finite"));
  // Text errors.
  struct Case {
    std::string name, text;
    int line;
    std::string what;
  };
  const std::string vhead = "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n";
  const std::string fhead = "element face 1\nproperty list uchar int vertex_indices\n";
  const std::vector<Case> cases = {
      {"magic", "plx\nformat ascii 1.0\n", 1, "not a PLY file"},
      {"noend", "ply\nformat ascii 1.0\n" + vhead, 6, "without end_header"},
      {"fmt", "ply\nformat utf8 1.0\nend_header\n", 2, "unknown PLY format"},
      {"type", "ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n", 4, "unknown property type"},
      {"tok", ply_header("ascii", vhead + fhead) + "0 0 0\n1 0 0\n0 1 zz\n3 0 1 2\n", 13, "bad property value"},
      {"arange", ply_header("ascii", vhead + fhead) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n", 14, "out of range"},
      {"anan", ply_header("ascii", vhead + fhead) + "0 0 0\n1 0 0\n0 nan 0\n3 0 1 2\n", 13, "non-finite"},
      {"atwo", ply_header("ascii", vhead + fhead) + "0 0 0\n1 0 0\n0 1 0\n2 0 1\n", 14, "need at least 3"},
      {"atrunc", ply_header("ascii", vhead + fhead) + "0 0 0\n1 0 0\n0 1 0\n3 0 1\n", 14, "unexpected end of file"},
      {"noxyz", ply_header("ascii", "element vertex 1\nproperty float x\n" + fhead) + "0\n3 0 0 0\n", 4,
       "without x, y, z"},
  };
  for (const auto& c : cases) {
    auto q = dir / (c.name + ".ply");
    test::write_text(q, c.text);
    std::string err = read_error(q);
    EXPECT_THAT(err, StartsWith(at_line(q, c.line))) << c.name;
    EXPECT_THAT(err, HasSubstr(c.what)) << c.name;
  }
  auto q = dir / "noface.ply";
  test::write_text(q, ply_header("ascii", vhead) + "0 0 0\n1 0 0\n0 1 0\n");
  EXPECT_THAT(read_error(q), HasSubstr("without a face or tristrips element"));
}

// ------------------------------------------------------------------------------------------------
// STL
// ------------------------------------------------------------------------------------------------

std::string binary_stl(const std::string& header80, const std::vector<std::array<Vec3d, 3>>& tris) {
  std::string s = header80;
  s.resize(80, ' ');
  put<uint32_t>(s, static_cast<uint32_t>(tris.size()));
  for (const auto& t : tris) {
    for (int k = 0; k < 3; ++k) put<float>(s, 0.0f);
    for (const auto& c : t)
      for (int k = 0; k < 3; ++k) put<float>(s, static_cast<float>(c[k]));
    put<uint16_t>(s, 0);
  }
  return s;
}

const std::vector<std::array<Vec3d, 3>> kStlTris = {
    {Vec3d(0, 0, 0), Vec3d(1, 0, 0), Vec3d(1, 1, 0.5)},
    {Vec3d(-0.0, 0, 0), Vec3d(1, 1, 0.5), Vec3d(0, 1, 0)},  // -0 welds with +0
};

TEST(StlReader, AsciiWeldsIdenticalCorners) {
  test::TempDir dir;
  auto p = dir / "a.stl";
  test::write_text(p,
                   "solid test\n"
                   "  facet normal 0 0 1\n    outer loop\n      vertex 0 0 0\n      vertex 1 0 0\n"
                   "      vertex 1 1 0.5\n    endloop\n  endfacet\n"
                   "  facet normal 0 0 1\n    outer loop\n      vertex -0 0 0\n      vertex 1 1 0.5\n"
                   "      vertex 0 1 -0\n    endloop\n  endfacet\n"
                   "endsolid test\n");
  RawMesh m = read_raw_mesh(p);
  ASSERT_EQ(m.points.size(), 4u);
  EXPECT_EQ(m.faces, F({{0, 1, 2}, {0, 2, 3}}));
  EXPECT_EQ(m.points[2], Vec3d(1, 1, 0.5));
  EXPECT_EQ(m.face_lines, (std::vector<long>{2, 9}));
}

TEST(StlReader, BinaryIncludingHeaderStartingWithSolid) {
  test::TempDir dir;
  for (const char* header : {"binary stl", "solid but binary"}) {
    auto p = dir / (std::string(header[0] == 's' ? "s" : "b") + ".stl");
    write_bytes(p, binary_stl(header, kStlTris));
    RawMesh m = read_raw_mesh(p);
    ASSERT_EQ(m.points.size(), 4u) << header;
    EXPECT_EQ(m.faces, F({{0, 1, 2}, {0, 2, 3}}));
    EXPECT_EQ(m.points[3], Vec3d(0, 1, 0));
  }
}

TEST(StlReader, Errors) {
  test::TempDir dir;
  std::string good = binary_stl("binary", kStlTris);
  auto p = dir / "trunc.stl";
  write_bytes(p, good.substr(0, good.size() - 7));
  std::string e = read_error(p);
  EXPECT_THAT(e, StartsWith(p.string() + ": binary STL declares 2 triangles (184 bytes) but the file has 177 bytes"));
  EXPECT_THAT(e, HasSubstr("(byte 177)"));
  p = dir / "short.stl";
  write_bytes(p, good.substr(0, 50));
  EXPECT_THAT(read_error(p), HasSubstr("shorter than the 84-byte header"));
  std::string bad = good;
  float inf = std::numeric_limits<float>::infinity();
  std::memcpy(&bad[84 + 50 + 12 + 4], &inf, 4);
  p = dir / "inf.stl";
  write_bytes(p, bad);
  EXPECT_EQ(read_error(p), p.string() + ": non-finite coordinate (NaN or Inf) in triangle 1 (byte 146)");
  p = dir / "zero.stl";
  write_bytes(p, binary_stl("x", {}));
  EXPECT_THAT(read_error(p), HasSubstr("no faces"));
  p = dir / "ascii.stl";
  test::write_text(p, "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0\n");
  EXPECT_THAT(read_error(p), StartsWith(at_line(p, 5)));
  p = dir / "ascii2.stl";
  test::write_text(p, "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n");
  EXPECT_THAT(read_error(p), HasSubstr("inside a facet"));
  p = dir / "ascii3.stl";
  test::write_text(p, "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 nan\nvertex 0 1 0\n");
  EXPECT_THAT(read_error(p), StartsWith(at_line(p, 5) + "non-finite"));
}

// ------------------------------------------------------------------------------------------------
// General
// ------------------------------------------------------------------------------------------------

TEST(ReadRawMesh, PathErrors) {
  test::TempDir dir;
  fs::create_directory(dir / "adir.obj");
  EXPECT_EQ(read_error(dir / "adir.obj"), (dir / "adir.obj").string() + ": is a directory, not a mesh file");
  EXPECT_THAT(read_error(dir / "missing.off"), StartsWith((dir / "missing.off").string() + ": cannot open"));
  for (const char* name : {"empty.obj", "empty.off", "empty.ply", "empty.stl"}) {
    test::write_text(dir / name, "");
    EXPECT_EQ(read_error(dir / name), (dir / name).string() + ": empty file");
  }
  test::write_text(dir / "x.gltf", "{}");
  EXPECT_THAT(read_error(dir / "x.gltf"), StartsWith((dir / "x.gltf").string() + ": "));
  test::write_text(dir / "what.xyz", "hello world\n");
  EXPECT_THAT(read_error(dir / "what.xyz"), HasSubstr("unknown mesh format"));
  // Unknown extension: content sniffing.
  test::write_text(dir / "sniff.mesh", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_EQ(read_raw_mesh(dir / "sniff.mesh").faces.size(), 1u);
  EXPECT_EQ(format_from_extension("A.OBJ"), MeshFormat::Obj);
  EXPECT_EQ(format_from_extension("a.Ply"), MeshFormat::Ply);
  EXPECT_EQ(format_from_extension("a.glb"), MeshFormat::Gltf);
  EXPECT_EQ(format_from_extension("a.txt"), MeshFormat::Unknown);
}

TEST(ReadRawMesh, GarbageBytesInEveryFormat) {
  test::TempDir dir;
  std::mt19937 rng(12345);
  for (int round = 0; round < 20; ++round)
    for (const char* ext : {".obj", ".off", ".ply", ".stl"}) {
      std::string g;
      const int n = 1 + static_cast<int>(rng() % 3000);
      for (int i = 0; i < n; ++i) g += static_cast<char>(rng() & 0xff);
      auto p = dir / fname("g", round, ext);
      write_bytes(p, g);
      EXPECT_THAT(read_error(p), StartsWith(p.string() + ":")) << ext << " " << round;
    }
}

// ------------------------------------------------------------------------------------------------
// Writers and round trips
// ------------------------------------------------------------------------------------------------

RawMesh random_mesh(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  RawMesh m;
  for (int i = 0; i < 40; ++i) m.points.push_back(Vec3d(u(rng), u(rng) * 1e-7, u(rng) * 3e5));
  m.points.push_back(Vec3d(0.1, 1.0 / 3.0, -0.0));
  m.points.push_back(Vec3d(1e-300, -4.9e-324, std::numeric_limits<double>::max()));
  for (int i = 0; i < 30; ++i) {
    const int n = 3 + static_cast<int>(rng() % 4);
    std::vector<int> f;
    while (static_cast<int>(f.size()) < n) {
      int v = static_cast<int>(rng() % m.points.size());
      if (std::find(f.begin(), f.end(), v) == f.end()) f.push_back(v);
    }
    m.faces.push_back(f);
  }
  m.faces.push_back({40, 41, 0});
  m.tags.creases = {{0, 1, 2.5}, {3, 4, 10.0}, {5, 6, 0.1}};
  m.tags.corners = {{7, 1.0 / 3.0}};
  m.tags.holes = {2, 5};
  m.tags.t_vertices = {8, 9, 10};
  m.tags.boundary = BoundaryInterpolation::None;
  m.tags.boundary_tagged = true;
  m.tags.crease_method = CreaseMethod::Chaikin;
  m.tags.smooth_triangles = true;
  return m;
}

void expect_same_points(const RawMesh& a, const RawMesh& b) {
  ASSERT_EQ(a.points.size(), b.points.size());
  for (size_t i = 0; i < a.points.size(); ++i)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(std::bit_cast<uint64_t>(a.points[i][k]), std::bit_cast<uint64_t>(b.points[i][k]))
          << i << " " << k << " " << a.points[i][k] << " vs " << b.points[i][k];
}

TEST(Writers, RoundTripIsBitExactInEveryFormat) {
  test::TempDir dir;
  for (uint32_t seed : {1u, 2u, 3u}) {
    RawMesh m = random_mesh(seed);
    for (const char* name : {"r.obj", "r.off", "r.ply", "rb.ply", "n.obj", "n.off", "n.ply"}) {
      WriteOptions o;
      o.binary_ply = std::string(name) == "rb.ply";
      o.write_normals = name[0] == 'n';
      auto p = dir / name;
      write_mesh(p, m, o);
      RawMesh r = read_raw_mesh(p);
      expect_same_points(m, r);
      EXPECT_EQ(r.faces, m.faces) << name;
      if (format_from_extension(p) == MeshFormat::Obj) {
        const MeshTags &a = m.tags, &b = r.tags;
        ASSERT_EQ(a.creases.size(), b.creases.size());
        for (size_t i = 0; i < a.creases.size(); ++i) {
          EXPECT_EQ(a.creases[i].v0, b.creases[i].v0);
          EXPECT_EQ(a.creases[i].v1, b.creases[i].v1);
          EXPECT_EQ(a.creases[i].sharpness, b.creases[i].sharpness);
        }
        ASSERT_EQ(b.corners.size(), 1u);
        EXPECT_EQ(b.corners[0].v, 7);
        EXPECT_EQ(b.corners[0].sharpness, 1.0 / 3.0);
        EXPECT_EQ(b.holes, a.holes);
        EXPECT_EQ(b.t_vertices, a.t_vertices);
        EXPECT_EQ(b.boundary, a.boundary);
        EXPECT_TRUE(b.boundary_tagged);
        EXPECT_EQ(b.crease_method, a.crease_method);
        EXPECT_EQ(b.smooth_triangles, a.smooth_triangles);
      }
    }
  }
}

TEST(Writers, ObjTagLinesAndNormals) {
  test::TempDir dir;
  RawMesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  m.faces = {{0, 1, 2, 3}};
  m.tags.creases = {{0, 1, 10.0}, {1, 2, 2.5}};
  m.tags.corners = {{3, 4.0}};
  m.tags.t_vertices = {2};
  WriteOptions o;
  o.write_normals = true;
  write_mesh(dir / "t.obj", m, o);
  const std::string text = test::read_text(dir / "t.obj");
  EXPECT_THAT(text, HasSubstr("t crease 2/1/0 0 1 10\n"));
  EXPECT_THAT(text, HasSubstr("t crease 2/1/0 1 2 2.5\n"));
  EXPECT_THAT(text, HasSubstr("t corner 1/1/0 3 4\n"));
  EXPECT_THAT(text, HasSubstr("t tvertex 1/0/0 2\n"));
  EXPECT_THAT(text, HasSubstr("vn 0 0 1\n"));
  EXPECT_THAT(text, HasSubstr("f 1//1 2//2 3//3 4//4\n"));
  EXPECT_EQ(text.find("interpolateboundary"), std::string::npos);  // default: not written
  // Precision option: 6 significant digits.
  RawMesh q;
  q.points = {{1.0 / 3.0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  q.faces = {{0, 1, 2}};
  o = WriteOptions();
  o.precision = 6;
  write_mesh(dir / "p.off", q, o);
  EXPECT_THAT(test::read_text(dir / "p.off"), HasSubstr("\n0.333333 0 0\n"));
  EXPECT_EQ(read_raw_mesh(dir / "p.off").points[0][0], 0.333333);
}

TEST(Writers, UsageErrorsAndAtomicity) {
  test::TempDir dir;
  RawMesh m;
  m.points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  m.faces = {{0, 1, 2}};
  EXPECT_THROW(write_mesh(dir / "x.stl", m), UsageError);
  EXPECT_THROW(write_mesh(dir / "x.txt", m), UsageError);
  EXPECT_THROW(write_mesh(dir / "nodir" / "x.obj", m), UsageError);
  RawMesh bad = m;
  bad.faces = {{0, 1, 3}};
  EXPECT_THROW(write_mesh(dir / "bad.obj", bad), UsageError);
  EXPECT_FALSE(fs::exists(dir / "bad.obj"));
  for (const auto& e : fs::directory_iterator(dir.path())) ADD_FAILURE() << "left behind: " << e.path();
}

TEST(Writers, PolyMeshAndTriMeshKeepVertexOrder) {
  test::TempDir dir;
  RawMesh m;
  m.source = "cube";
  for (int i = 0; i < 8; ++i) m.points.push_back(Vec3d(i & 1, (i >> 1) & 1, (i >> 2) & 1) * 0.7);
  m.faces = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  PolyMesh pm = build_polymesh(m);
  MeshTags tags;
  tags.creases = {{0, 1, 3.0}};
  write_mesh(dir / "pm.obj", pm, tags);
  RawMesh r = read_raw_mesh(dir / "pm.obj");
  expect_same_points(m, r);
  ASSERT_EQ(r.faces.size(), 6u);
  ASSERT_EQ(r.tags.creases.size(), 1u);
  // Faces equal up to rotation (same order as built).
  auto canon = [](std::vector<int> f) {
    std::rotate(f.begin(), std::min_element(f.begin(), f.end()), f.end());
    return f;
  };
  std::vector<std::vector<int>> a, b;
  for (auto& f : m.faces) a.push_back(canon(f));
  for (auto& f : r.faces) b.push_back(canon(f));
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  EXPECT_EQ(a, b);
  TriMesh tm = build_trimesh(m);
  write_mesh(dir / "tm.ply", tm);
  RawMesh t = read_raw_mesh(dir / "tm.ply");
  expect_same_points(m, t);
  EXPECT_EQ(t.faces.size(), 12u);
}

}  // namespace
}  // namespace qc
