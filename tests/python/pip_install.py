"""ctest python_pip_install: `pip install --no-build-isolation --prefix TMP .` from the checkout,
then a fresh interpreter imports the installed module (not the build tree's) and uses it.

Usage: pip_install.py SOURCE_DIR [--build-dir DIR]
--build-dir: an already configured CMake tree for setup.py to build in (QC_PIP_BUILD_DIR: only the
target quadcage_python is built, nothing is reconfigured); ctest passes the project's own tree so
that the test takes seconds. Without it setup.py configures and builds build/pip/ (a fresh build
of the module's libraries, about 1 min with a warm ccache on 2 cores, 4 min cold).
Exits 0 when the installed module imports from TMP, carries its type stub and round-trips a mesh.
"""
import argparse
import os
import subprocess
import sys
import sysconfig
import tempfile
import time

CHECK = r"""
import os, sys, tempfile
import numpy as np
import quadcage
prefix = sys.argv[1]
assert os.path.realpath(quadcage.__file__).startswith(os.path.realpath(prefix)), quadcage.__file__
assert os.path.exists(os.path.join(os.path.dirname(quadcage.__file__), "quadcage.pyi"))
V = np.array([[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0.5]], dtype=float)
with tempfile.TemporaryDirectory() as d:
    p = os.path.join(d, "q.obj")
    quadcage.write(p, V, [[0, 1, 2, 3]], [(0, 1, 10.0)])
    W, F, C = quadcage.read(p)
assert np.array_equal(W, V) and F.shape == (1, 4) and C == [(0, 1, 10.0)]
print("imported", quadcage.__version__, "from", quadcage.__file__)
"""


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("source")
    ap.add_argument("--build-dir")
    args = ap.parse_args()
    env = dict(os.environ)
    if args.build_dir:
        env["QC_PIP_BUILD_DIR"] = args.build_dir
    env.setdefault("CMAKE_BUILD_PARALLEL_LEVEL", "2")
    with tempfile.TemporaryDirectory() as prefix:
        t0 = time.time()
        cmd = [sys.executable, "-m", "pip", "install", "--no-build-isolation", "--no-deps", "--no-cache-dir",
               "--disable-pip-version-check", "--quiet", "--prefix", prefix, args.source]
        r = subprocess.run(cmd, env=env)
        if r.returncode != 0:
            sys.exit("pip install failed: " + " ".join(cmd))
        print("pip install: %.1f s" % (time.time() - t0))
        site = sysconfig.get_path("platlib", vars={"base": prefix, "platbase": prefix})
        # Debian's pip installs a --prefix under PREFIX/local/lib/python3.X/dist-packages.
        candidates = [site] + [os.path.join(root) for root, dirs, files in os.walk(prefix)
                               if any(f.startswith("quadcage.") and f.endswith(".so") for f in files)]
        found = [c for c in candidates if os.path.isdir(c) and
                 any(f.startswith("quadcage.") and f.endswith(".so") for f in os.listdir(c))]
        if not found:
            sys.exit("no quadcage module under " + prefix)
        clean = {k: v for k, v in env.items() if k != "PYTHONPATH"}
        clean["PYTHONPATH"] = found[0]
        r = subprocess.run([sys.executable, "-c", CHECK, prefix], env=clean, cwd=prefix)
        sys.exit(r.returncode)


if __name__ == "__main__":
    main()
