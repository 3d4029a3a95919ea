// Flat level tables: conversion to and from SubdivLevel is lossless, the rows are consistent with
// the faces, and refining or evaluating the tables gives bit-identical points to the per-face form.
#include "testing/cage_builders.h"
#include "subdiv/catmull_clark.h"
#include "subdiv/level_tables.h"
#include "subdiv/limit.h"
#include "support/fixtures.h"

#include <gtest/gtest.h>

using namespace qc;

namespace {

RawMesh t_cage() {  // a grid with T-vertices (two on one edge, split first) and a crease
  TGridSpec s;
  s.nx = 8;
  s.ny = 6;
  s.splits = {{2, 1, 2}, {5, 3, 3}};
  RawMesh m = make_t_grid(s);
  m.tags.creases.push_back({0, 1, 2.5});
  return m;
}

void expect_same(const SubdivLevel& a, const SubdivLevel& b) {
  EXPECT_EQ(a.points, b.points);
  EXPECT_EQ(a.faces, b.faces);
  EXPECT_EQ(a.face_t, b.face_t);
  EXPECT_EQ(a.face_hole, b.face_hole);
  EXPECT_EQ(a.edges, b.edges);
  EXPECT_EQ(a.face_edges, b.face_edges);
  EXPECT_EQ(a.edge_faces, b.edge_faces);
  EXPECT_EQ(a.vert_faces, b.vert_faces);
  EXPECT_EQ(a.vert_face_corner, b.vert_face_corner);
  EXPECT_EQ(a.vert_edges, b.vert_edges);
  EXPECT_EQ(a.edge_sharpness, b.edge_sharpness);
  EXPECT_EQ(a.vert_sharpness, b.vert_sharpness);
  EXPECT_EQ(a.rule, b.rule);
  EXPECT_EQ(a.edge_nonmanifold, b.edge_nonmanifold);
  EXPECT_EQ(a.vert_nonmanifold, b.vert_nonmanifold);
  EXPECT_EQ(a.vert_boundary, b.vert_boundary);
  EXPECT_EQ(a.vert_ordered, b.vert_ordered);
  EXPECT_EQ(a.t_vertex, b.t_vertex);
  EXPECT_EQ(a.t_face, b.t_face);
  EXPECT_EQ(a.origin_kind, b.origin_kind);
  EXPECT_EQ(a.origin_index, b.origin_index);
  EXPECT_EQ(a.face_parent, b.face_parent);
  EXPECT_EQ(a.face_parent_corner, b.face_parent_corner);
}

}  // namespace

TEST(LevelTables, RoundTripIsLosslessAtEveryLevel) {
  SubdivOptions o;
  o.levels = 2;
  SubdivResult r = refine(t_cage(), o);
  ASSERT_EQ(r.levels.size(), 3u);
  EXPECT_GT(std::count(r.levels[2].t_vertex.begin(), r.levels[2].t_vertex.end(), 1), 4);
  for (const auto& L : r.levels) expect_same(L, to_level(to_tables(L)));
  const LevelTables t1 = to_tables(r.levels[1]);
  EXPECT_EQ(t1.parent_counts[0], r.levels[0].num_vertices());
  EXPECT_EQ(t1.parent_counts[1], r.levels[0].num_faces());
  EXPECT_EQ(t1.parent_counts[2], static_cast<int>(r.levels[0].edges.size()));
}

TEST(LevelTables, RowsMatchTheFaces) {
  SubdivOptions o;
  o.levels = 1;
  const LevelTables L = to_tables(refine(t_cage(), o).levels[1]);
  // Every corner appears once in its vertex's row and its edge's row, and face edges join
  // consecutive corners.
  int corners = 0;
  for (int f = 0; f < L.num_faces(); ++f) {
    const auto fv = L.fv(f), fe = L.fe(f);
    for (size_t i = 0; i < fv.size(); ++i, ++corners) {
      const auto& ev = L.edges[fe[i]];
      const int a = fv[i], b = fv[(i + 1) % fv.size()];
      EXPECT_TRUE((ev[0] == a && ev[1] == b) || (ev[0] == b && ev[1] == a));
      const auto vf = L.vf(a);
      EXPECT_EQ(std::count(vf.begin(), vf.end(), f), 1);
      const auto ef = L.ef(fe[i]);
      EXPECT_EQ(std::count(ef.begin(), ef.end(), f), 1);
      EXPECT_EQ(L.find_edge(a, b), fe[i]);
    }
  }
  EXPECT_EQ(corners, static_cast<int>(L.vert_faces.size()));
  EXPECT_EQ(L.vert_edges.size(), 2 * L.edges.size());  // no degenerate edges here
  // A grid interior vertex of valence 4 has an ordered fan: edge i+1 is shared by faces i, i+1.
  int ordered = 0;
  for (int v = 0; v < L.num_vertices(); ++v) {
    if (!L.vert_ordered[v] || L.vert_boundary[v] || L.vf(v).size() != 4) continue;
    const auto vf = L.vf(v), ve = L.ve(v);
    for (int i = 0; i < 4; ++i) {
      const auto ef = L.ef(ve[(i + 1) % 4]);
      EXPECT_TRUE((ef[0] == vf[i] && ef[1] == vf[(i + 1) % 4]) || (ef[1] == vf[i] && ef[0] == vf[(i + 1) % 4]));
    }
    ++ordered;
  }
  EXPECT_GT(ordered, 100);
}

TEST(LevelTables, RefineAndLimitOnTablesAreBitIdentical) {
  SubdivOptions o;
  o.levels = 2;
  SubdivResult r = refine(t_cage(), o);
  const LevelTables child = refine_level(to_tables(r.levels[1]), r.scheme);
  expect_same(r.levels[2], to_level(child));
  const LimitResult full = evaluate_limit(r.levels[2], r.scheme);
  std::vector<Vec3d> pos, nrm;
  evaluate_limit(child, r.scheme, pos, nrm);
  EXPECT_EQ(pos, full.positions);
  EXPECT_EQ(nrm, full.normals);
  o.limit = true;
  const SurfaceMesh s = subdivide(t_cage(), o);
  EXPECT_EQ(s.points, full.positions);
  EXPECT_EQ(s.normals, full.normals);
}

TEST(LevelTables, OutputDoesNotDependOnTheThreadCount) {
  // A cage large enough for the parallel loops (>= 256 indices per loop at every level).
  TGridSpec s;
  s.nx = 24;
  s.ny = 20;
  s.splits = {{3, 2, 2}, {10, 7, 3}, {17, 12, 2}};
  const RawMesh cage = make_t_grid(s);
  SubdivOptions o;
  o.levels = 3;
  o.limit = true;
  o.threads = 1;
  const SurfaceMesh one = subdivide(cage, o);
  ASSERT_GT(one.points.size(), 30000u);
  EXPECT_FALSE(one.tags.t_vertices.empty());
  for (int threads : {2, 3, 0}) {
    o.threads = threads;
    const SurfaceMesh many = subdivide(cage, o);
    EXPECT_EQ(many.points, one.points) << threads;
    EXPECT_EQ(many.normals, one.normals) << threads;
    EXPECT_EQ(many.faces, one.faces) << threads;
  }
}
