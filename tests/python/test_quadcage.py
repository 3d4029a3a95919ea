"""Tests of the quadcage Python module, run by ctest (label "python").

Meshes are generated here with NumPy (seeded, deterministic); nothing needs the shared data.
"""
import os
import tempfile
import threading
import time
import unittest

import numpy as np

import quadcage


def torus(nu=36, nv=18, R=1.0, r=0.4, seed=7):
    """Irregular triangulated torus: jittered grid parameters, random diagonal per quad."""
    rng = np.random.default_rng(seed)
    u = (np.arange(nu)[:, None] + rng.uniform(-0.3, 0.3, (nu, nv))) * 2 * np.pi / nu
    v = (np.arange(nv)[None, :] + rng.uniform(-0.3, 0.3, (nu, nv))) * 2 * np.pi / nv
    V = np.stack([(R + r * np.cos(v)) * np.cos(u), (R + r * np.cos(v)) * np.sin(u), r * np.sin(v)], -1).reshape(-1, 3)
    idx = lambda i, j: (i % nu) * nv + (j % nv)
    F = []
    for i in range(nu):
        for j in range(nv):
            a, b, c, d = idx(i, j), idx(i + 1, j), idx(i + 1, j + 1), idx(i, j + 1)
            if rng.uniform() < 0.5:
                F += [[a, b, c], [a, c, d]]
            else:
                F += [[a, b, d], [b, c, d]]
    return V.astype(np.float64), np.array(F, dtype=np.int64)


def cube():
    V = np.array([[x, y, z] for x in (-1.0, 1.0) for y in (-1.0, 1.0) for z in (-1.0, 1.0)])
    # vertex index = 4*ix + 2*iy + iz; outward-oriented quads
    F = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    return V, F


def check_mesh(test, V, faces):
    test.assertEqual(V.dtype, np.float64)
    test.assertEqual(V.ndim, 2)
    test.assertEqual(V.shape[1], 3)
    test.assertTrue(np.all(np.isfinite(V)))
    test.assertIsInstance(faces, list)
    for f in faces:
        test.assertGreaterEqual(len(f), 3)
        for i in f:
            test.assertIsInstance(i, int)
            test.assertTrue(0 <= i < len(V))


class RemeshTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.V, cls.F = torus()
        cls.target = 300
        cls.out = quadcage.remesh(cls.V, cls.F, target_faces=cls.target, return_stats=True)

    def test_result_is_valid_quad_dominant_mesh(self):
        V, faces, report = self.out
        check_mesh(self, V, faces)
        quads = sum(1 for f in faces if len(f) == 4)
        # 236 quads of 299 faces (78.9 %) for this torus (seed 7); the pipeline gives 67-79 % on
        # such coarse generated tori (seeds 1-3: 66.7, 77.2, 68.3 %, docs/python.md), so the bar
        # is 75 %: a regression of the pipeline's quad extraction still fails here.
        self.assertGreaterEqual(quads / len(faces), 0.75, f"{quads} quads of {len(faces)} faces")
        # post-processing adjusts the face count to the target (+-5%; allow 15% here)
        self.assertLess(abs(len(faces) - self.target), 0.15 * self.target, len(faces))
        # the vertices lie near the torus (tube radius 0.4 around the circle of radius 1)
        rho = np.hypot(V[:, 0], V[:, 1])
        tube = np.hypot(rho - 1.0, V[:, 2])
        self.assertLess(np.max(np.abs(tube - 0.4)), 0.05)
        self.assertIsInstance(report, dict)
        self.assertIn("creases", report)

    def test_stats_of_result(self):
        V, faces, _ = self.out
        s = quadcage.stats(V, faces)
        for key in ("vertices", "faces", "quads", "triangles", "ngons", "quad_pct", "genus", "irregular_pct",
                    "t_vertices", "angle_dev_deg", "boundary_loops", "components"):
            self.assertIn(key, s)
        quads = sum(1 for f in faces if len(f) == 4)
        self.assertEqual(s["faces"], len(faces))
        self.assertEqual(s["vertices"], len(V))
        self.assertEqual(s["quads"], quads)
        self.assertAlmostEqual(s["quad_pct"], 100.0 * quads / len(faces), places=6)
        self.assertAlmostEqual(s["genus"], 1.0)
        self.assertEqual(s["boundary_loops"], 0)
        self.assertEqual(s["components"], 1)
        self.assertNotIn("hausdorff_pct", s)

    def test_stats_against_reference(self):
        V, faces, _ = self.out
        s = quadcage.stats(V, faces, self.V, self.F, samples=5000)
        self.assertGreater(s["samples_reference"], 0)
        self.assertIn("hausdorff_pct", s)
        self.assertGreater(s["hausdorff_pct"], 0.0)
        self.assertLess(s["hausdorff_pct"], 5.0)
        self.assertLessEqual(s["rms_pct"], s["hausdorff_pct"])
        # the input against itself: zero distance
        s0 = quadcage.stats(self.V, self.F, self.V, self.F, samples=2000)
        self.assertLess(s0["hausdorff_pct"], 1e-9)

    def test_deterministic(self):
        V2, faces2 = quadcage.remesh(self.V, self.F, target_faces=self.target)
        np.testing.assert_array_equal(V2, self.out[0])
        self.assertEqual(faces2, self.out[1])

    def test_feature_scale_on_a_clean_mesh_grows_with_the_coarsening(self):
        # a clean organic input remeshed coarser than its own edges: the automatic dihedral test
        # looks 2 (h - e) around an edge (h the target edge, e the input's mean edge), and the
        # coarse torus's tessellation creases do not persist at that scale
        scale = self.out[2]["scale"]
        F = np.asarray(self.F)
        edges = np.unique(np.sort(np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]]), axis=1), axis=0)
        V = np.asarray(self.V)
        e = np.linalg.norm(V[edges[:, 0]] - V[edges[:, 1]], axis=1).mean()
        h = scale["target_edge_length"]
        self.assertGreater(h, e)
        self.assertAlmostEqual(scale["feature_scale_length"], 2.0 * (h - e), delta=1e-9 * h)
        self.assertGreater(scale["features_rejected_at_scale"], 0)
        self.assertEqual(scale["feature_edges"], 0)
        # the two-triangle test keeps them, and gives another cage
        V0, faces0, report0 = quadcage.remesh(self.V, self.F, target_faces=self.target, feature_scale=0.0,
                                              return_stats=True)
        self.assertEqual(report0["scale"]["feature_scale_length"], 0.0)
        self.assertGreater(report0["scale"]["feature_edges"], 0)

    def test_crease_spacing_zero_is_the_default_on_a_clean_mesh(self):
        # a clean input is not noisy: the automatic choice keeps every crease (0)
        V2, faces2 = quadcage.remesh(self.V, self.F, target_faces=self.target, crease_spacing=0.0)
        np.testing.assert_array_equal(V2, self.out[0])
        self.assertEqual(faces2, self.out[1])

    def test_faces_as_lists_and_int32(self):
        # same input as lists / int32: identical result to the int64 array
        V2, faces2 = quadcage.remesh(self.V.tolist(), self.F.astype(np.int32), target_faces=self.target)
        np.testing.assert_array_equal(V2, self.out[0])
        self.assertEqual(faces2, self.out[1])

    def test_gil_released(self):
        # The main thread ticks (sleeping 1 ms per tick, which needs the GIL to wake up) while a
        # worker thread runs remesh. With the GIL held during the C++ call the main thread would be
        # stuck for the whole call: its longest gap between two ticks would cover the call. With
        # the GIL released it keeps ticking: the longest gap is a small part of the call.
        result = {}

        def work():
            t0 = time.perf_counter()
            result["out"] = quadcage.remesh(self.V, self.F, target_faces=self.target)
            result["seconds"] = time.perf_counter() - t0

        t = threading.Thread(target=work)
        counter, max_gap = 0, 0.0
        t.start()
        last = time.perf_counter()
        while t.is_alive():
            time.sleep(0.001)
            now = time.perf_counter()
            max_gap = max(max_gap, now - last)
            last = now
            counter += 1
        t.join()
        self.assertIn("out", result)
        self.assertEqual(result["out"][1], self.out[1])
        self.assertGreater(counter, 10, counter)
        self.assertLess(max_gap, 0.5 * result["seconds"], (max_gap, result["seconds"], counter))


def read_off(path):
    """Minimal OFF reader (ASCII, no comments) for the shared test meshes."""
    with open(path) as f:
        toks = f.read().split()
    if toks[0] != "OFF":
        raise ValueError(path + ": not an OFF file")
    nv, nf = int(toks[1]), int(toks[2])
    i = 4
    V = np.array(toks[i:i + 3 * nv], dtype=np.float64).reshape(nv, 3)
    i += 3 * nv
    F = []
    for _ in range(nf):
        k = int(toks[i])
        F.append([int(x) for x in toks[i + 1:i + 1 + k]])
        i += 1 + k
    return V, F


class SharedMeshTest(unittest.TestCase):
    """rockerarm_800.off from the shared data (QC_TEST_DATA, else the configured default); skipped when absent."""

    def test_rockerarm_800(self):
        # like the C++ tests: the QC_TEST_DATA environment variable wins over the configured default
        root = os.environ.get("QC_TEST_DATA") or os.environ.get("QC_TEST_DATA_DEFAULT", "")
        path = os.path.join(root, "meshes", "rockerarm_800.off")
        if not os.path.exists(path):
            self.skipTest("shared mesh absent: " + path)
        V, F = read_off(path)
        Q, faces = quadcage.remesh(V, F, target_faces=400)
        check_mesh(self, Q, faces)
        s = quadcage.stats(Q, faces, V, F, samples=20000)
        # measured: 400 faces, 54.0 % quads, Hausdorff 2.61 %, RMS 0.43 % of the diagonal
        self.assertLess(abs(s["faces"] - 400), 20)
        self.assertGreaterEqual(s["quad_pct"], 50.0)
        self.assertLess(s["hausdorff_pct"], 4.0)
        self.assertLess(s["rms_pct"], 1.0)
        self.assertEqual(s["boundary_loops"], 0)
        self.assertAlmostEqual(s["genus"], 1.0)


class SubdivTest(unittest.TestCase):
    def test_cube_one_level(self):
        V, F = cube()
        Vs, faces, normals = quadcage.subdivide(V, F, levels=1)
        self.assertEqual(Vs.shape, (26, 3))
        self.assertEqual(len(faces), 24)
        self.assertTrue(all(len(f) == 4 for f in faces))
        check_mesh(self, Vs, faces)
        self.assertIsNone(normals)
        # vertex children first (Far order): corner (1,1,1) moves to (5/9)(1,1,1) (valence-3 rule)
        np.testing.assert_allclose(Vs[7], [5 / 9] * 3, atol=1e-12)
        # the face point of the +x face is (1, 0, 0)
        self.assertTrue(np.any(np.all(np.abs(Vs - [1, 0, 0]) < 1e-12, axis=1)))

    def test_cube_array_faces(self):
        V, F = cube()
        a = quadcage.subdivide(V, np.array(F), levels=2)
        b = quadcage.subdivide(V, F, levels=2)
        np.testing.assert_array_equal(a[0], b[0])
        self.assertEqual(a[1], b[1])
        self.assertEqual(len(a[1]), 96)

    def test_limit_normals_unit_and_outward(self):
        V, F = cube()
        Vl, faces, N = quadcage.limit(V, F, levels=2)
        self.assertEqual(len(faces), 96)
        self.assertEqual(N.shape, Vl.shape)
        np.testing.assert_allclose(np.linalg.norm(N, axis=1), 1.0, atol=1e-9)
        # the limit surface of the cube is convex and symmetric: normals point away from the centre
        self.assertTrue(np.all(np.sum(N * Vl, axis=1) > 0))
        # limit points lie strictly inside the cage
        self.assertLess(np.max(np.abs(Vl)), 1.0)
        # same as subdivide(limit=True)
        Vs, _, Ns = quadcage.subdivide(V, F, levels=2, limit=True)
        np.testing.assert_array_equal(Vs, Vl)
        np.testing.assert_array_equal(Ns, N)

    def test_creases_keep_sharp_edge(self):
        V, F = cube()
        # the 4 edges around the +x face infinitely sharp: its corners stay on the x = 1 plane
        creases = [(4, 6, 10.0), (6, 7, 10.0), (7, 5, 10.0), (5, 4, 10.0)]
        Vl, _, _ = quadcage.limit(V, F, levels=3, creases=creases)
        self.assertAlmostEqual(float(np.max(Vl[:, 0])), 1.0, places=9)
        Vs, _, _ = quadcage.limit(V, F, levels=3)
        self.assertLess(float(np.max(Vs[:, 0])), 0.95)


class ExportTest(unittest.TestCase):
    def test_glb(self):
        V, F = cube()
        with tempfile.TemporaryDirectory() as d:
            path = os.path.join(d, "cube.glb")
            info = quadcage.export_gltf(V, F, path, levels=2, cage=True)
            with open(path, "rb") as f:
                head = f.read(12)
            self.assertEqual(head[:4], b"glTF")
            self.assertEqual(int.from_bytes(head[8:12], "little"), os.path.getsize(path))
            self.assertEqual(info["vertices"], 98)   # 8 + 6*16 ... level-2 cube: 98 vertices
            self.assertEqual(info["triangles"], 192)
            self.assertEqual(info["cage_vertices"], 8)
            self.assertEqual(info["cage_edges"], 12)

    def test_bad_extension(self):
        V, F = cube()
        with tempfile.TemporaryDirectory() as d:
            with self.assertRaises(quadcage.UsageError):
                quadcage.export_gltf(V, F, os.path.join(d, "cube.txt"))
            self.assertEqual(os.listdir(d), [])


class BadInputTest(unittest.TestCase):
    def setUp(self):
        self.V, self.F = cube()
        self.V = np.asarray(self.V)

    def test_exception_types(self):
        self.assertTrue(issubclass(quadcage.InputError, ValueError))
        self.assertTrue(issubclass(quadcage.UsageError, ValueError))

    def test_nan(self):
        V = self.V.copy()
        V[3, 1] = np.nan
        for fn in (quadcage.subdivide, quadcage.stats, quadcage.limit):
            with self.assertRaisesRegex(quadcage.InputError, "vertex 3 has a non-finite"):
                fn(V, self.F)
        with self.assertRaisesRegex(quadcage.InputError, "non-finite"):
            quadcage.remesh(V, [[0, 1, 3], [0, 3, 2]])
        V[3, 1] = np.inf
        with self.assertRaises(quadcage.InputError):
            quadcage.subdivide(V, self.F)

    def test_index_out_of_range(self):
        F = [list(f) for f in self.F]
        F[2][1] = 8
        with self.assertRaisesRegex(quadcage.InputError, r"face 2 has vertex index 8 out of range \[0, 8\)"):
            quadcage.subdivide(self.V, F)
        with self.assertRaisesRegex(quadcage.InputError, "out of range"):
            quadcage.remesh(self.V, np.array([[0, 1, -1]]))
        with self.assertRaisesRegex(quadcage.InputError, "out of range"):
            quadcage.stats(self.V, np.array(F))

    def test_wrong_shape(self):
        with self.assertRaisesRegex(quadcage.InputError, r"shape \(n, 3\), got \(8, 2\)"):
            quadcage.subdivide(self.V[:, :2], self.F)
        with self.assertRaisesRegex(quadcage.InputError, "shape"):
            quadcage.remesh(self.V.ravel(), [[0, 1, 2]])
        with self.assertRaisesRegex(quadcage.InputError, "k >= 3"):
            quadcage.remesh(self.V, np.array([[0, 1], [1, 2]]))
        with self.assertRaisesRegex(quadcage.InputError, "corners"):
            quadcage.subdivide(self.V, [[0, 1, 3, 2], [0, 1]])
        with self.assertRaisesRegex(quadcage.InputError, "integer"):
            quadcage.subdivide(self.V, np.array(self.F, dtype=np.float64))
        with self.assertRaisesRegex(quadcage.InputError, "not an integer"):
            quadcage.subdivide(self.V, [[0, 1, 3.0, 2]])
        with self.assertRaisesRegex(quadcage.InputError, "no faces"):
            quadcage.remesh(self.V, np.zeros((0, 3), dtype=np.int64))
        with self.assertRaisesRegex(quadcage.InputError, "no vertices"):
            quadcage.stats(np.zeros((0, 3)), [[0, 1, 2]])

    def test_bad_options(self):
        with self.assertRaises(quadcage.UsageError):
            quadcage.subdivide(self.V, self.F, levels=11)
        with self.assertRaises(quadcage.UsageError):
            quadcage.remesh(self.V, [[0, 1, 3], [0, 3, 2]], target_faces=-1)
        with self.assertRaises(quadcage.UsageError):
            quadcage.remesh(self.V, [[0, 1, 3], [0, 3, 2]], feature_scale=-1.0)
        with self.assertRaises(quadcage.UsageError):
            quadcage.remesh(self.V, [[0, 1, 3], [0, 3, 2]], crease_spacing=-1.0)
        with self.assertRaises(quadcage.UsageError):
            quadcage.remesh(self.V, [[0, 1, 3], [0, 3, 2]], corner_spacing=-1.0)
        with self.assertRaises(quadcage.InputError):
            quadcage.limit(self.V, self.F, creases=[(0, 99, 1.0)])


if __name__ == "__main__":
    unittest.main()
