"""Tests of quadcage.fit and quadcage.limit_deviation (python/py_fit.cpp), run by ctest (label
"python"). Meshes are generated here with NumPy (seeded, deterministic)."""
import unittest

import numpy as np

import quadcage


def sphere(n_lat=24, n_lon=48, r=1.0):
    """UV sphere triangle mesh of radius r."""
    V = [[0.0, 0.0, r]]
    for i in range(1, n_lat):
        t = np.pi * i / n_lat
        for j in range(n_lon):
            p = 2 * np.pi * j / n_lon
            V.append([r * np.sin(t) * np.cos(p), r * np.sin(t) * np.sin(p), r * np.cos(t)])
    V.append([0.0, 0.0, -r])
    F = []
    ring = lambda i, j: 1 + (i - 1) * n_lon + (j % n_lon)
    for j in range(n_lon):
        F.append([0, ring(1, j), ring(1, j + 1)])
        F.append([len(V) - 1, ring(n_lat - 1, j + 1), ring(n_lat - 1, j)])
    for i in range(1, n_lat - 1):
        for j in range(n_lon):
            a, b, c, d = ring(i, j), ring(i + 1, j), ring(i + 1, j + 1), ring(i, j + 1)
            F += [[a, b, c], [a, c, d]]
    return np.array(V), np.array(F, dtype=np.int64)


def cube(h=0.7):
    V = np.array([[x, y, z] for x in (-h, h) for y in (-h, h) for z in (-h, h)])
    F = [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
    return V, F


class FitTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.cage_V, cls.cage_F = quadcage.subdivide(*cube(), levels=2)[:2]
        cls.ref_V, cls.ref_F = sphere()

    def test_fit_lowers_limit_deviation(self):
        before = quadcage.limit_deviation(self.cage_V, self.cage_F, self.ref_V, self.ref_F, samples=20000)
        V, stats = quadcage.fit(self.cage_V, self.cage_F, self.ref_V, self.ref_F, return_stats=True)
        self.assertEqual(V.shape, self.cage_V.shape)
        self.assertEqual(V.dtype, np.float64)
        after = quadcage.limit_deviation(V, self.cage_F, self.ref_V, self.ref_F, samples=20000)
        self.assertLessEqual(after["rms_pct"], 0.6 * before["rms_pct"])
        self.assertLess(after["hausdorff_pct"], before["hausdorff_pct"])
        self.assertEqual(after["flipped_pct"], 0.0)
        self.assertGreaterEqual(stats["iterations"], 1)
        self.assertEqual(stats["flipped_after"], 0)
        self.assertEqual(stats["free_vertices"], len(V))

    def test_deviation_dict(self):
        d = quadcage.limit_deviation(self.cage_V, self.cage_F, self.ref_V, self.ref_F, levels=1, samples=5000)
        for k in ("hausdorff_pct", "rms_pct", "hausdorff_to_ref_pct", "hausdorff_from_ref_pct", "flipped_pct"):
            self.assertTrue(np.isfinite(d[k]), k)
        self.assertEqual(len(d["max_at"]), 3)
        self.assertIn(d["max_on"], ("limit", "reference"))
        self.assertEqual(d["levels"], 1)
        self.assertGreaterEqual(d["hausdorff_pct"], d["rms_pct"])

    def test_creases_keep_corners(self):
        V, F = cube(1.0)
        creases = [(0, 1, 10.0), (1, 3, 10.0), (3, 2, 10.0), (2, 0, 10.0), (4, 5, 10.0), (5, 7, 10.0), (7, 6, 10.0),
                   (6, 4, 10.0), (0, 4, 10.0), (1, 5, 10.0), (2, 6, 10.0), (3, 7, 10.0)]
        out, stats = quadcage.fit(V, F, self.ref_V, self.ref_F, creases=creases, return_stats=True)
        np.testing.assert_array_equal(out, V)  # every vertex is a corner of three creases
        self.assertEqual(stats["fixed_vertices"], 8)

    def test_bad_input(self):
        with self.assertRaises(quadcage.InputError):
            quadcage.fit(np.array([[0.0, 0, 0]]), [[0, 1, 2]], self.ref_V, self.ref_F)
        with self.assertRaises(quadcage.InputError):
            quadcage.limit_deviation(self.cage_V, self.cage_F, np.array([[np.nan, 0, 0]] * 3), [[0, 1, 2]])
        with self.assertRaises(quadcage.UsageError):
            quadcage.fit(self.cage_V, self.cage_F, self.ref_V, self.ref_F, levels=0)
        with self.assertRaises(quadcage.UsageError):
            quadcage.fit(self.cage_V, self.cage_F, self.ref_V, self.ref_F, fairness=-1.0)
        with self.assertRaises(ValueError):
            quadcage.limit_deviation(self.cage_V, self.cage_F, self.ref_V, self.ref_F, samples=-1)


if __name__ == "__main__":
    unittest.main()
