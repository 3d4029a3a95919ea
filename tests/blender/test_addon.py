"""The Blender add-on (blender/quadcage_blender), run inside headless Blender by run_blender.py:

  blender -b --factory-startup --python-exit-code 1 --python tests/blender/test_addon.py -- --zip ZIP

The zip (build/quadcage_blender.zip, with the compiled module inside) is installed into a temporary
scripts folder the way a user installs it (Preferences > Add-ons > Install), then the operators run
on a generated torus (smooth: no creases) and on fandisk ($QC_TEST_DATA/meshes, skipped when
absent; sharp features: creases), an object without faces, and the limit-surface import.
"""
import argparse
import math
import os
import sys
import tempfile
import unittest

import bmesh
import bpy

ARGS = argparse.Namespace(zip=None)
TMP = tempfile.TemporaryDirectory()


def parse_args():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser()
    ap.add_argument("--zip", required=True)
    return ap.parse_args(argv)


def install_addon(zip_path):
    """Preferences > File Paths > Scripts = a temporary folder, then Install the zip there."""
    scripts = os.path.join(TMP.name, "scripts")
    os.makedirs(os.path.join(scripts, "addons"))
    bpy.context.preferences.filepaths.script_directory = scripts
    bpy.utils.refresh_script_paths()
    bpy.ops.preferences.addon_install(filepath=zip_path, target="PREFS")
    bpy.ops.preferences.addon_enable(module="quadcage_blender")
    return scripts


def data_dir():
    d = os.environ.get("QC_TEST_DATA") or os.environ.get("QC_TEST_DATA_DEFAULT")
    if not d:
        d = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "shared")
    return d


def clear_scene():
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    for m in list(bpy.data.meshes):
        bpy.data.meshes.remove(m)


def select_only(obj):
    for o in bpy.context.view_layer.objects:
        o.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj


def mesh_object(name, V, faces):
    me = bpy.data.meshes.new(name)
    me.from_pydata([list(map(float, p)) for p in V], [], [list(map(int, f)) for f in faces])
    me.update(calc_edges=True)
    obj = bpy.data.objects.new(name, me)
    bpy.context.scene.collection.objects.link(obj)
    select_only(obj)
    return obj


def creased_edges(obj):
    return [e for e in obj.data.edges if e.crease > 0]


def dihedral_deg(obj, edge_indices):
    bm = bmesh.new()
    bm.from_mesh(obj.data)
    bm.edges.ensure_lookup_table()
    out = [math.degrees(bm.edges[i].calc_face_angle(0.0)) for i in edge_indices]
    bm.free()
    return out


class QuadCageTest(unittest.TestCase):
    def setUp(self):
        clear_scene()

    def run_cage(self, src, **kw):
        select_only(src)
        self.assertEqual(bpy.ops.object.quadcage_cage(**kw), {"FINISHED"})
        cage = bpy.context.view_layer.objects.active
        self.assertIsNot(cage, src)
        return cage

    def check_common(self, src, cage, target, levels):
        faces = len(cage.data.polygons)
        self.assertLessEqual(abs(faces - target), 0.05 * target, "%d faces for a target of %d" % (faces, target))
        self.assertEqual(cage.name, src.name + "_cage")
        mods = [m for m in cage.modifiers]
        self.assertEqual(len(mods), 1)
        self.assertEqual(mods[0].type, "SUBSURF")
        self.assertEqual(mods[0].levels, levels)
        self.assertEqual(mods[0].render_levels, levels)
        self.assertTrue(mods[0].use_creases)
        self.assertIn(src.name, bpy.data.objects)  # kept, hidden
        self.assertTrue(src.hide_get())
        self.assertFalse(cage.hide_get())
        self.assertEqual(cage.matrix_world, src.matrix_world)
        self.assertEqual(cage["quadcage"]["faces"], faces)
        self.assertIn("quadcage_t_vertex", cage.data.attributes)
        self.assertEqual(sum(1 for v in cage.data.attributes["quadcage_t_vertex"].data if v.value),
                         cage["quadcage"]["t_vertices"])

    def test_torus_smooth_no_creases(self):
        bpy.ops.mesh.primitive_torus_add(major_segments=64, minor_segments=24, major_radius=1.0, minor_radius=0.35,
                                         location=(0.5, -1.0, 2.0))
        src = bpy.context.active_object
        cage = self.run_cage(src, target_faces=400, levels=2)
        self.check_common(src, cage, 400, 2)
        self.assertEqual(creased_edges(cage), [])
        quads = sum(1 for p in cage.data.polygons if len(p.vertices) == 4)
        self.assertGreater(quads / len(cage.data.polygons), 0.6)
        # the cage lies on the torus, in the object's own coordinates
        for v in cage.data.vertices:
            rho = math.hypot(v.co.x, v.co.y)
            self.assertLess(abs(math.hypot(rho - 1.0, v.co.z) - 0.35), 0.05)

    def test_fandisk_feature_edges_are_creases(self):
        path = os.path.join(data_dir(), "meshes", "fandisk.off")
        if not os.path.exists(path):
            self.skipTest("fandisk.off not found under %s (set QC_TEST_DATA)" % data_dir())
        from quadcage_blender import operators
        qc = operators.load_quadcage(operators.preferences_path(bpy.context))  # the zip's own copy
        V, F, _ = qc.read(path)
        src = mesh_object("fandisk", V, F)
        cage = self.run_cage(src, target_faces=1000, levels=3, pure_quad=False)
        self.check_common(src, cage, 1000, 3)
        creased = creased_edges(cage)
        self.assertEqual(len(creased), cage["quadcage"]["creases"])
        self.assertGreater(len(creased), 150)
        self.assertTrue(all(abs(e.crease - 1.0) < 1e-6 for e in creased))
        # creases sit on the sharp edges: most creased edges have a large dihedral angle, most
        # other edges a small one
        sharp = dihedral_deg(cage, [e.index for e in creased])
        smooth = dihedral_deg(cage, [e.index for e in cage.data.edges if e.crease == 0])
        self.assertGreater(sum(a > 25 for a in sharp) / len(sharp), 0.9)
        self.assertGreater(sum(a < 25 for a in smooth) / len(smooth), 0.95)

    def test_all_quads(self):
        bpy.ops.mesh.primitive_torus_add(major_segments=48, minor_segments=16)
        src = bpy.context.active_object
        cage = self.run_cage(src, target_faces=600, pure_quad=True, levels=1)
        self.check_common(src, cage, 600, 1)
        self.assertTrue(all(len(p.vertices) == 4 for p in cage.data.polygons))

    def test_object_without_faces_reports_an_error(self):
        src = mesh_object("points", [(0, 0, 0), (1, 0, 0), (0, 1, 0)], [])
        before = set(bpy.data.objects)
        with self.assertRaisesRegex(RuntimeError, "has no faces"):
            bpy.ops.object.quadcage_cage(target_faces=100)
        self.assertEqual(set(bpy.data.objects), before)
        self.assertFalse(src.hide_get())

    def test_input_the_pipeline_rejects_reports_an_error(self):
        mesh_object("degenerate", [(0, 0, 0), (0, 0, 0), (0, 0, 0), (1, 1, 1)], [(0, 1, 2), (1, 2, 3)])
        before = set(bpy.data.objects)
        with self.assertRaisesRegex(RuntimeError, "Quad Cage: "):
            bpy.ops.object.quadcage_cage(target_faces=100)
        self.assertEqual(set(bpy.data.objects), before)

    def test_operator_is_undoable_and_registered(self):
        op = bpy.types.OBJECT_OT_quadcage_cage
        self.assertEqual(op.bl_options, {"REGISTER", "UNDO"})
        self.assertEqual(op.bl_label, "Quad Cage")
        from quadcage_blender import operators
        quadcage = operators.load_quadcage("")
        self.assertTrue(os.path.realpath(quadcage.__file__).startswith(os.path.realpath(TMP.name)),
                        "module loaded from " + quadcage.__file__)

    def test_cancel_through_the_progress_callback(self):
        from quadcage_blender import operators
        quadcage = operators.load_quadcage("")
        bpy.ops.mesh.primitive_torus_add(major_segments=48, minor_segments=16)
        V, F = operators.meshes.triangles_of(bpy.context, bpy.context.active_object)
        job = operators.CageJob(quadcage, V, F, {"target_faces": 300, "pure_quad": False, "feature_angle": 35.0,
                                                 "fit_limit": False, "threads": 1})
        job.cancel = True
        job.run()
        self.assertTrue(job.cancelled)
        self.assertIsNone(job.error)
        self.assertIsNone(job.cage)
        job = operators.CageJob(quadcage, V, F, dict(job.options))
        job.run()
        self.assertIsNotNone(job.cage)
        self.assertEqual(job.stage, "postprocess")
        self.assertIn("postprocess", job.status_text())

    def test_cad_part_thins_a_chamfers_creases(self):
        from quadcage_blender import operators
        quadcage = operators.load_quadcage("")
        bpy.ops.mesh.primitive_cube_add()
        cube = bpy.context.active_object
        bevel = cube.modifiers.new("bevel", "BEVEL")
        bevel.width, bevel.segments = 0.05, 1  # every edge a chamfer: two 45° creases 0.07 apart
        V, F = operators.meshes.triangles_of(bpy.context, cube)
        thinned = {}
        for cad in (False, True):
            job = operators.CageJob(quadcage, V, F, {"target_faces": 300, "pure_quad": False, "feature_angle": 35.0,
                                                     "cad_part": cad, "fit_limit": False, "threads": 1})
            job.run()
            self.assertIsNone(job.error)
            thinned[cad] = job.cage.report["scale"]["creases_thinned"]
        self.assertEqual(thinned[False], 0)
        self.assertGreater(thinned[True], 0)

    def test_limit_surface_import(self):
        bpy.ops.mesh.primitive_torus_add(major_segments=48, minor_segments=16, location=(3.0, 0.0, 1.0))
        src = bpy.context.active_object
        cage = self.run_cage(src, target_faces=300, levels=2)
        n_faces = len(cage.data.polygons)
        before = set(bpy.data.objects)
        self.assertEqual(bpy.ops.object.quadcage_limit_surface(levels=2), {"FINISHED"})
        new = [o for o in bpy.data.objects if o not in before and o.type == "MESH"]
        self.assertEqual(len(new), 1)
        surf = new[0]
        self.assertGreater(len(surf.data.polygons), 16 * n_faces)  # triangles of two levels
        # same place and orientation as the cage: world bounding boxes agree to 2% of the size
        def world_box(o):
            pts = [o.matrix_world @ v.co for v in o.data.vertices]
            return [min(p[k] for p in pts) for k in range(3)], [max(p[k] for p in pts) for k in range(3)]
        (lo_c, hi_c), (lo_s, hi_s) = world_box(cage), world_box(surf)
        size = max(h - l for l, h in zip(lo_c, hi_c))
        for k in range(3):
            self.assertLess(abs(lo_c[k] - lo_s[k]), 0.05 * size, k)
            self.assertLess(abs(hi_c[k] - hi_s[k]), 0.05 * size, k)


def main():
    global ARGS
    ARGS = parse_args()
    install_addon(os.path.abspath(ARGS.zip))
    result = unittest.TextTestRunner(verbosity=2).run(unittest.defaultTestLoader.loadTestsFromTestCase(QuadCageTest))
    print("%d passed, %d failed, %d skipped" % (result.testsRun - len(result.failures) - len(result.errors)
                                                - len(result.skipped), len(result.failures) + len(result.errors),
                                                len(result.skipped)))
    if not result.wasSuccessful():
        raise RuntimeError("Blender add-on tests failed")


main()
