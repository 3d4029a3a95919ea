"""ctest blender_addon: runs a test script inside headless Blender, or skips (exit 77) with a
message when no blender is installed.

Usage: run_blender.py SCRIPT [-- ARGS...]   ($BLENDER, else `blender` on PATH)
Runs `blender -b --factory-startup --python-exit-code 1 --python SCRIPT -- ARGS`, so an uncaught
exception or a failed test in SCRIPT exits 1; --factory-startup keeps the user's preferences and
add-ons out of it.
"""
import os
import shutil
import subprocess
import sys

SKIP = 77


def main():
    script, rest = sys.argv[1], sys.argv[2:]
    blender = os.environ.get("BLENDER") or shutil.which("blender")
    if not blender:
        print("SKIPPED: blender is not installed (Debian: apt-get install blender); tests/blender not run")
        return SKIP
    cmd = [blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python", script] + rest
    print(" ".join(cmd), flush=True)
    return subprocess.run(cmd).returncode


if __name__ == "__main__":
    sys.exit(main())
