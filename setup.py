"""pip install --no-build-isolation . : builds the quadcage Python module with the project's CMake.

setuptools only drives CMake: the extension is the CMake target `quadcage_python` (python/), built
in $QC_PIP_BUILD_DIR when set (an existing configured tree is only built, never reconfigured), else
in build/pip/ of the checkout (configured on first use: Release, no tests, no benchmarks, this
interpreter). The compiled quadcage.<abi>.so and its type stub quadcage.pyi are copied into the
wheel as a top-level module. Nothing is fetched: the C++ dependencies are the Debian packages of
scripts/setup.sh, the Python ones (setuptools, wheel, numpy) too, hence --no-build-isolation.
"""
import os
import re
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

from setuptools import Extension, setup
from setuptools.command.build_ext import build_ext

ROOT = Path(__file__).resolve().parent
BUILD_DIR = Path(os.environ.get("QC_PIP_BUILD_DIR") or ROOT / "build" / "pip").resolve()


def project_version():
    text = (ROOT / "CMakeLists.txt").read_text()
    m = re.search(r"project\(quadcage VERSION ([0-9.]+)", text)
    return m.group(1) if m else "0"


class CMakeBuild(build_ext):
    """Configures (once) and builds the CMake target quadcage_python, then copies its output."""

    def build_extension(self, ext):
        build_dir = BUILD_DIR
        if not (build_dir / "CMakeCache.txt").exists():
            args = ["cmake", "-S", str(ROOT), "-B", str(build_dir), "-DCMAKE_BUILD_TYPE=Release",
                    "-DQC_BUILD_TESTS=OFF", "-DQC_BUILD_BENCHMARKS=OFF", "-DQC_PYTHON=ON",
                    "-DPython3_EXECUTABLE=" + sys.executable]
            if shutil.which("ninja"):
                args += ["-G", "Ninja"]
            subprocess.check_call(args)
        jobs = os.environ.get("CMAKE_BUILD_PARALLEL_LEVEL") or str(os.cpu_count() or 1)
        subprocess.check_call(["cmake", "--build", str(build_dir), "--target", "quadcage_python", "-j", jobs])
        suffix = sysconfig.get_config_var("EXT_SUFFIX")
        built = build_dir / "python" / ("quadcage" + suffix)
        if not built.exists():
            sys.exit(f"setup.py: {built} was not built (is {build_dir} configured for {sys.executable}?)")
        dest = Path(self.get_ext_fullpath(ext.name))
        dest.parent.mkdir(parents=True, exist_ok=True)
        shutil.copyfile(built, dest)
        shutil.copyfile(ROOT / "python" / "quadcage.pyi", dest.parent / "quadcage.pyi")


SETUPTOOLS_DIR = BUILD_DIR / "setuptools"
SETUPTOOLS_DIR.mkdir(parents=True, exist_ok=True)

setup(
    name="quadcage",
    version=project_version(),
    description="Feature-aligned quad-dominant cages, T-vertex-aware Catmull-Clark subdivision, glTF export",
    python_requires=">=3.9",
    install_requires=["numpy"],
    ext_modules=[Extension("quadcage", sources=[])],
    cmdclass={"build_ext": CMakeBuild},
    zip_safe=False,
    # setuptools' own scratch files (build/, egg-info) stay inside the CMake tree, out of the checkout.
    options={"build": {"build_base": str(SETUPTOOLS_DIR)}, "egg_info": {"egg_base": str(SETUPTOOLS_DIR)}},
)
