"""quadcage.read / quadcage.write / remesh(return_cage=True, progress=...): round trips per format.

Meshes are generated here (seeded); STL files are written by the test itself (quadcage writes no
STL, as the command line). Run by ctest (python_module, label "python").
"""
import ast
import os
import struct
import tempfile
import unittest

import numpy as np

import quadcage


def quad_torus(nu=12, nv=8, seed=3):
    """All-quad torus, jittered so that the coordinates use every bit of a double."""
    rng = np.random.default_rng(seed)
    u = (np.arange(nu)[:, None] + rng.uniform(-0.2, 0.2, (nu, nv))) * 2 * np.pi / nu
    v = (np.arange(nv)[None, :] + rng.uniform(-0.2, 0.2, (nu, nv))) * 2 * np.pi / nv
    V = np.stack([(1 + 0.4 * np.cos(v)) * np.cos(u), (1 + 0.4 * np.cos(v)) * np.sin(u), 0.4 * np.sin(v)], -1)
    V = V.reshape(-1, 3)
    idx = lambda i, j: (i % nu) * nv + (j % nv)
    F = np.array([[idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)] for i in range(nu) for j in range(nv)],
                 dtype=np.int64)
    return V, F


def triangulated(F):
    return np.concatenate([F[:, [0, 1, 2]], F[:, [0, 2, 3]]])


def mixed(F):
    """The torus' quads with the first one split into two triangles and the next two (neighbours
    across q1[2]-q1[3] == q2[1]-q2[0]) merged into a hexagon: faces of 3, 4 and 6 corners."""
    faces = [list(map(int, f)) for f in F]
    a, b, c, d = faces[0]
    q1, q2 = faces[1], faces[2]
    assert q1[2] == q2[1] and q1[3] == q2[0]
    return [[a, b, c], [a, c, d], [q1[0], q1[1], q2[1], q2[2], q2[3], q2[0]]] + faces[3:]


def read_bytes(path):
    with open(path, "rb") as f:
        return f.read()


def write_stl_binary(path, V, T):
    with open(path, "wb") as f:
        f.write(b"quadcage test".ljust(80, b" "))
        f.write(struct.pack("<I", len(T)))
        for t in T:
            f.write(struct.pack("<3f", 0, 0, 0))
            for i in t:
                f.write(struct.pack("<3f", *V[i]))
            f.write(b"\0\0")


def write_stl_ascii(path, V, T):
    with open(path, "w") as f:
        f.write("solid test\n")
        for t in T:
            f.write(" facet normal 0 0 0\n  outer loop\n")
            for i in t:
                f.write("   vertex %.17g %.17g %.17g\n" % tuple(float(x) for x in V[i]))
            f.write("  endloop\n endfacet\n")
        f.write("endsolid test\n")


class RoundTripTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.V, self.F = quad_torus()
        self.creases = [(int(self.F[k][0]), int(self.F[k][1]), 10.0) for k in range(0, 40, 8)] + \
                       [(int(self.F[3][1]), int(self.F[3][2]), 2.5)]

    def tearDown(self):
        self.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.tmp.name, name)

    def test_obj_keeps_quads_creases_tags_and_every_bit(self):
        p = self.path("torus.obj")
        quadcage.write(p, self.V, self.F, self.creases, t_vertices=[5, 17], corners=[(2, 4.0)], holes=[7])
        V, faces, creases, tags = quadcage.read(p, return_tags=True)
        self.assertEqual(V.dtype, np.float64)
        self.assertTrue(np.array_equal(V, self.V))  # precision 17: bit-exact
        self.assertIsInstance(faces, np.ndarray)     # every face a quad -> (m, 4) int64
        self.assertEqual(faces.dtype, np.int64)
        self.assertEqual(faces.shape, (96, 4))
        self.assertTrue(np.array_equal(faces, self.F))
        self.assertEqual(sorted(creases), sorted(self.creases))
        self.assertEqual(tags["t_vertices"], [5, 17])
        self.assertEqual(tags["corners"], [(2, 4.0)])
        self.assertEqual(tags["holes"], [7])
        self.assertEqual(tags["boundary"], "edge")
        self.assertEqual(tags["warnings"], [])
        # the plain form is the first three items
        V2, faces2, creases2 = quadcage.read(p)
        self.assertTrue(np.array_equal(V2, V))
        self.assertEqual(len(creases2), 6)

    def test_low_precision_rounds(self):
        p = self.path("torus6.obj")
        quadcage.write(p, self.V, self.F, precision=6)
        V, _, _ = quadcage.read(p)
        err = np.max(np.abs(V - self.V))
        self.assertGreater(err, 0)
        self.assertLess(err, 1e-5)

    def test_off_mixed_faces_come_back_as_lists(self):
        faces_in = mixed(self.F)
        self.assertEqual(sorted({len(f) for f in faces_in}), [3, 4, 6])
        p = self.path("mixed.off")
        quadcage.write(p, self.V, faces_in, self.creases)  # OFF drops the tags
        V, faces, creases = quadcage.read(p)
        self.assertTrue(np.array_equal(V, self.V))
        self.assertIsInstance(faces, list)
        self.assertEqual(faces, faces_in)
        self.assertEqual(creases, [])

    def test_off_triangles_come_back_as_m_by_3_array(self):
        T = triangulated(self.F)
        p = self.path("tri.off")
        quadcage.write(p, self.V, T)
        _, faces, _ = quadcage.read(p)
        self.assertIsInstance(faces, np.ndarray)
        self.assertEqual(faces.shape, (192, 3))
        self.assertTrue(np.array_equal(faces, T))

    def test_ply_ascii_and_binary(self):
        for binary in (False, True):
            p = self.path("t%d.ply" % binary)
            quadcage.write(p, self.V, self.F, binary=binary, normals=True)
            with open(p, "rb") as f:
                head = f.read(60)
            self.assertIn(b"binary_little_endian" if binary else b"format ascii", head)
            V, faces, _ = quadcage.read(p)
            self.assertTrue(np.array_equal(V, self.V), binary)
            self.assertTrue(np.array_equal(faces, self.F), binary)

    def test_stl_binary_and_ascii_weld_to_the_same_mesh(self):
        T = triangulated(self.F)
        V32 = self.V.astype(np.float32).astype(np.float64)
        for name, writer in (("b.stl", write_stl_binary), ("a.stl", write_stl_ascii)):
            p = self.path(name)
            writer(p, self.V.astype(np.float32), T)
            V, faces, creases = quadcage.read(p)
            self.assertEqual(V.shape, (96, 3), name)      # corners welded: 96 vertices again
            self.assertEqual(faces.shape, (192, 3), name)
            self.assertTrue(np.array_equal(V[faces], V32[T]), name)  # float32 values exactly
            self.assertEqual(creases, [])

    def test_glb_of_the_mesh_itself(self):
        p = self.path("torus.glb")
        quadcage.write(p, self.V, self.F)
        with open(p, "rb") as f:
            self.assertEqual(f.read(4), b"glTF")
        V, faces, _ = quadcage.read(p)
        self.assertEqual(V.shape, (96, 3))
        self.assertEqual(faces.shape, (192, 3))  # each quad triangulated
        self.assertTrue(np.array_equal(V, self.V.astype(np.float32).astype(np.float64)))
        # every quad's four corners are the corners of two of the triangles
        tri_edges = {tuple(sorted((int(t[i]), int(t[(i + 1) % 3])))) for t in faces for i in range(3)}
        for q in self.F:
            for i in range(4):
                self.assertIn(tuple(sorted((int(q[i]), int(q[(i + 1) % 4])))), tri_edges)

    def test_gltf_limit_surface_with_sidecar(self):
        p = self.path("limit.gltf")
        quadcage.write(p, self.V, self.F, self.creases, levels=2, cage=True)
        self.assertTrue(os.path.exists(self.path("limit.bin")))
        V, faces, _ = quadcage.read(p)
        # closed torus of 96 quads, two levels: 16 * 96 quads, as many vertices, two triangles each
        self.assertEqual(V.shape, (16 * 96, 3))
        self.assertEqual(faces.shape, (2 * 16 * 96, 3))
        # the limit surface lies inside the cage's bounding box (convex hull property), near it
        lo, hi = self.V.min(0), self.V.max(0)
        self.assertTrue(np.all(V >= lo - 1e-6) and np.all(V <= hi + 1e-6))
        self.assertGreater(V[:, 2].max(), 0.9 * hi[2])

    def test_pathlike_and_remesh_cage_round_trip(self):
        import pathlib
        Vt, Ft = quad_torus(24, 12)
        cage = quadcage.remesh(Vt, triangulated(Ft), target_faces=150, return_cage=True)
        self.assertIsInstance(cage, quadcage.Cage)
        p = pathlib.Path(self.path("cage.obj"))
        quadcage.write(p, *cage, t_vertices=cage.t_vertices)
        V, faces, creases, tags = quadcage.read(p, return_tags=True)
        self.assertTrue(np.array_equal(V, cage.V))
        self.assertEqual(len(faces), len(cage.faces))
        self.assertEqual(sorted(creases), sorted(cage.creases))
        self.assertEqual(tags["t_vertices"], list(cage.t_vertices))


class CageResultTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        rng = np.random.default_rng(5)
        # a box with rounded-off nothing: 6 sharp feature loops, triangulated grid faces
        n = 6
        g = np.linspace(-1, 1, n + 1)
        V, F, index = [], [], {}

        def vid(p):
            key = tuple(np.round(p, 9))
            if key not in index:
                index[key] = len(V)
                V.append(p)
            return index[key]

        for axis in range(3):
            for side in (-1.0, 1.0):
                for i in range(n):
                    for j in range(n):
                        quad = []
                        for di, dj in ((0, 0), (1, 0), (1, 1), (0, 1)):
                            p = np.zeros(3)
                            p[axis] = side
                            p[(axis + 1) % 3] = g[i + di]
                            p[(axis + 2) % 3] = g[j + dj]
                            quad.append(vid(p))
                        if side < 0:
                            quad.reverse()
                        F += [[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]]
        cls.V = np.array(V) + rng.normal(0, 1e-4, (len(V), 3))
        cls.F = np.array(F)
        cls.calls = []
        cls.cage = quadcage.remesh(cls.V, cls.F, target_faces=120, return_cage=True,
                                   progress=lambda s, d, t: cls.calls.append((s, d, t)), progress_interval=0)

    def test_cage_carries_faces_creases_tags_report(self):
        c = self.cage
        self.assertEqual(c.V.shape[1], 3)
        self.assertIsInstance(c.report, dict)
        self.assertEqual(c.report["output"]["faces"], len(c.faces))
        self.assertEqual(c.report["output"]["t_vertices"], len(c.t_vertices))
        # the box's 12 feature edges come back as infinitely sharp creases
        self.assertGreaterEqual(len(c.creases), 12)
        self.assertTrue(all(s == 10.0 for _, _, s in c.creases))
        V, faces, creases = c
        self.assertIs(V, c.V)
        self.assertIn("Cage", repr(c))

    def test_default_return_form_is_unchanged(self):
        out = quadcage.remesh(self.V, self.F, target_faces=120)
        self.assertIsInstance(out, tuple)
        self.assertEqual(len(out), 2)
        self.assertIsInstance(out[1], list)
        self.assertTrue(np.array_equal(out[0], self.cage.V))  # deterministic, same cage

    def test_progress_reports_every_stage(self):
        stages = [s for s, _, _ in self.calls]
        for name in ("features", "cross field", "isotropic remeshing", "align", "postprocess"):
            self.assertIn(name, stages)
        align = [(d, t) for s, d, t in self.calls if s == "align"]
        self.assertEqual(align[0][0], 0)
        self.assertGreater(align[-1][0], 0)
        self.assertTrue(all(d <= t for d, t in align))

    def test_progress_false_cancels(self):
        seen = []

        def cb(stage, done, total):
            seen.append(stage)
            return stage != "align"

        with self.assertRaises(KeyboardInterrupt):
            quadcage.remesh(self.V, self.F, target_faces=120, progress=cb)
        self.assertEqual(seen[-1], "align")  # nothing ran after the cancel

    def test_progress_exception_propagates(self):
        def cb(stage, done, total):
            raise ZeroDivisionError("from the callback")

        with self.assertRaisesRegex(ZeroDivisionError, "from the callback"):
            quadcage.remesh(self.V, self.F, target_faces=120, progress=cb)
        with self.assertRaises(quadcage.UsageError):
            quadcage.remesh(self.V, self.F, progress=3)

    def test_fit_limit_moves_the_cage_or_says_it_cannot(self):
        try:
            c = quadcage.remesh(self.V, self.F, target_faces=120, fit_limit=True, return_cage=True)
        except quadcage.UsageError as e:  # a tree without fit/
            self.assertIn("no limit fitting", str(e))
            self.assertFalse(hasattr(quadcage, "fit"))
            return
        self.assertIn("limit_fit", c.report)
        self.assertEqual(len(c.faces), len(self.cage.faces))  # same topology, moved vertices
        self.assertFalse(np.array_equal(c.V, self.cage.V))

    def test_pure_quad(self):
        c = quadcage.remesh(self.V, self.F, target_faces=200, pure_quad=True, return_cage=True)
        self.assertIsInstance(c.faces, np.ndarray)  # only quads -> (m, 4) array
        self.assertEqual(c.faces.shape[1], 4)
        self.assertLess(abs(len(c.faces) - 200), 0.15 * 200)


class OnSurfaceTest(unittest.TestCase):
    def test_vertices_stay_on_the_input_only_with_on_surface(self):
        # a UV sphere of radius 1: by default the cage's free vertices move outward by half their
        # faces' sag; with on_surface=True every vertex stays on the (finely tessellated) input
        nu, nv = 48, 24
        V = [(0.0, 0.0, 1.0), (0.0, 0.0, -1.0)]
        for j in range(1, nv):
            t = np.pi * j / nv
            for i in range(nu):
                p = 2 * np.pi * i / nu
                V.append((np.sin(t) * np.cos(p), np.sin(t) * np.sin(p), np.cos(t)))
        ring = lambda j, i: 2 + (j - 1) * nu + i % nu
        F = []
        for i in range(nu):
            F.append((0, ring(1, i), ring(1, i + 1)))
            F.append((1, ring(nv - 1, i + 1), ring(nv - 1, i)))
            for j in range(1, nv - 1):
                a, b, c, d = ring(j, i), ring(j + 1, i), ring(j + 1, i + 1), ring(j, i + 1)
                F += [(a, b, c), (a, c, d)]
        V, F = np.array(V), np.array(F)
        off = quadcage.remesh(V, F, target_faces=150, return_cage=True)
        on = quadcage.remesh(V, F, target_faces=150, on_surface=True, return_cage=True)
        r_off, r_on = np.linalg.norm(off.V, axis=1), np.linalg.norm(on.V, axis=1)
        self.assertIn("offset", off.report)
        self.assertNotIn("offset", on.report)
        self.assertLessEqual(r_on.max(), 1.0 + 1e-9)  # on the inscribed input, never outside it
        self.assertGreater(r_on.min(), 0.994)
        self.assertGreater(np.median(r_off), np.median(r_on) + 0.002)


class ErrorTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.V, self.F = quad_torus()

    def tearDown(self):
        self.tmp.cleanup()

    def path(self, name):
        return os.path.join(self.tmp.name, name)

    def put(self, name, text):
        p = self.path(name)
        with open(p, "w") as f:
            f.write(text)
        return p

    def test_missing_file_and_directory(self):
        p = self.path("nothere.obj")
        with self.assertRaisesRegex(quadcage.InputError, "^" + p + ": cannot open"):
            quadcage.read(p)
        with self.assertRaises(quadcage.InputError):
            quadcage.read(self.tmp.name)
        with self.assertRaises(quadcage.InputError):
            quadcage.read(self.path("nothere.glb"))

    def test_malformed_files_name_file_and_line(self):
        p = self.put("bad.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
        with self.assertRaisesRegex(quadcage.InputError, "^" + p + ":4: "):
            quadcage.read(p)
        p = self.put("trunc.off", "OFF\n4 2 0\n0 0 0\n1 0 0\n")
        with self.assertRaisesRegex(quadcage.InputError, "^" + p + ":"):
            quadcage.read(p)
        p = self.put("nan.off", "OFF\n3 1 0\n0 0 0\nnan 0 0\n0 1 0\n3 0 1 2\n")
        with self.assertRaisesRegex(quadcage.InputError, "non-finite"):
            quadcage.read(p)
        p = self.put("empty.ply", "")
        with self.assertRaises(quadcage.InputError):
            quadcage.read(p)
        p = self.put("junk.glb", "glTF not really")
        with self.assertRaisesRegex(quadcage.InputError, "^" + p):
            quadcage.read(p)
        p = self.put("nofaces.obj", "v 0 0 0\nv 1 0 0\n")
        with self.assertRaisesRegex(quadcage.InputError, "no faces"):
            quadcage.read(p)
        self.assertTrue(issubclass(quadcage.InputError, ValueError))

    def test_write_errors_leave_no_file(self):
        with self.assertRaisesRegex(quadcage.UsageError, "does not exist"):
            quadcage.write(self.path("no/such/dir/x.obj"), self.V, self.F)
        for ext in (".stl", ".xyz"):
            with self.assertRaisesRegex(quadcage.UsageError, "unknown output format"):
                quadcage.write(self.path("x" + ext), self.V, self.F)
        with self.assertRaisesRegex(quadcage.UsageError, "precision"):
            quadcage.write(self.path("x.obj"), self.V, self.F, precision=0)
        with self.assertRaisesRegex(quadcage.UsageError, "levels"):
            quadcage.write(self.path("x.glb"), self.V, self.F, levels=9)
        with self.assertRaisesRegex(quadcage.InputError, "out of range"):
            quadcage.write(self.path("x.obj"), self.V, [[0, 1, 500]])
        with self.assertRaisesRegex(quadcage.InputError, "t_vertex 0 has index 999"):
            quadcage.write(self.path("x.obj"), self.V, self.F, t_vertices=[999])
        with self.assertRaisesRegex(quadcage.InputError, "crease 0"):
            quadcage.write(self.path("x.obj"), self.V, self.F, [(0, 0, 10.0)])
        with self.assertRaisesRegex(quadcage.InputError, "normals"):
            quadcage.write(self.path("x.ply"), self.V, self.F, normals=np.zeros((3, 3)))
        self.assertEqual(os.listdir(self.tmp.name), [])  # nothing written, no temporaries

    def test_failed_write_keeps_the_old_file(self):
        p = self.path("keep.obj")
        quadcage.write(p, self.V, self.F)
        before = read_bytes(p)
        with self.assertRaises(quadcage.InputError):
            quadcage.write(p, self.V[:5], self.F)
        self.assertEqual(read_bytes(p), before)
        self.assertEqual(os.listdir(self.tmp.name), ["keep.obj"])


def defaults_by_name(args):
    """{parameter: default expression} of an ast.arguments."""
    positional = args.args[len(args.args) - len(args.defaults):]
    out = {a.arg: d for a, d in zip(positional, args.defaults)}
    out.update({a.arg: d for a, d in zip(args.kwonlyargs, args.kw_defaults) if d is not None})
    return out


class DocumentationTest(unittest.TestCase):
    def test_docstrings_name_the_arguments(self):
        for fn, words in ((quadcage.remesh, ("target_faces", "pure_quad", "progress", "return_cage")),
                          (quadcage.read, ("return_tags", "(m,4)", "InputError")),
                          (quadcage.write, ("t_vertices", "levels", "atomically"))):
            for w in words:
                self.assertIn(w, fn.__doc__, fn.__name__)

    def test_type_stub_next_to_the_module(self):
        stub = os.path.join(os.path.dirname(quadcage.__file__), "quadcage.pyi")
        self.assertTrue(os.path.exists(stub), stub)
        with open(stub) as f:
            text = f.read()
        for name in ("def read(", "def write(", "def remesh(", "class Cage", "return_cage"):
            self.assertIn(name, text)

    def test_stub_signatures_are_the_modules(self):
        """Every function of the stub has the module's parameters: names, order, keyword-only
        split and defaults (pybind11 writes the real signature as the docstring's first line)."""
        stub_path = os.path.join(os.path.dirname(quadcage.__file__), "quadcage.pyi")
        with open(stub_path) as f:
            stub = ast.parse(f.read())
        checked = set()
        for node in stub.body:
            if not isinstance(node, ast.FunctionDef) or node.name.startswith("_"):
                continue
            doc_line = getattr(quadcage, node.name).__doc__.splitlines()[0]
            args = doc_line[doc_line.index("(") + 1:doc_line.rindex(") ->")]
            runtime = ast.parse("def f(%s): pass" % args).body[0].args
            for kind in ("args", "kwonlyargs"):
                self.assertEqual([a.arg for a in getattr(node.args, kind)], [a.arg for a in getattr(runtime, kind)],
                                 "%s %s" % (node.name, kind))
            stub_defaults, run_defaults = defaults_by_name(node.args), defaults_by_name(runtime)
            overload = any(isinstance(d, ast.Name) and d.id == "overload" for d in node.decorator_list)
            if not overload:  # an overload may make a defaulted argument required (Literal[True])
                self.assertEqual(set(stub_defaults), set(run_defaults), node.name)
            for name, sd in stub_defaults.items():
                if not (isinstance(sd, ast.Constant) and sd.value is Ellipsis):  # `= ...` of overloads
                    self.assertEqual(ast.literal_eval(sd), ast.literal_eval(run_defaults[name]),
                                     "%s(%s=)" % (node.name, name))
            checked.add(node.name)
        public = {n for n in dir(quadcage) if callable(getattr(quadcage, n)) and not n.startswith("_")
                  and not isinstance(getattr(quadcage, n), type)}
        self.assertTrue({"read", "write", "remesh", "subdivide", "limit", "export_gltf", "stats"} <= checked)
        self.assertTrue(checked <= public, checked - public)

if __name__ == "__main__":
    unittest.main()
