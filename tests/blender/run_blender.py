"""ctest blender_addon: runs a test script inside headless Blender, or skips (exit 77) with a
message when no blender is installed.

Usage: run_blender.py [--gui] SCRIPT [-- ARGS...]   ($BLENDER, else `blender` on PATH)
Runs `blender -b --factory-startup --python-exit-code 1 --python SCRIPT -- ARGS`, so an uncaught
exception or a failed test in SCRIPT exits 1; --factory-startup keeps the user's preferences and
add-ons out of it. --gui runs Blender with a window instead, on a virtual X server
(`xvfb-run -a`, --enable-event-simulate; skipped when xvfb-run is missing); SCRIPT then ends
Blender itself with its exit code.
"""
import os
import shutil
import subprocess
import sys

SKIP = 77


def main():
    args = sys.argv[1:]
    gui = args[:1] == ["--gui"]
    script, rest = (args[1], args[2:]) if gui else (args[0], args[1:])
    blender = os.environ.get("BLENDER") or shutil.which("blender")
    if not blender:
        print("SKIPPED: blender is not installed (Debian: apt-get install blender); tests/blender not run")
        return SKIP
    if gui and not shutil.which("xvfb-run"):
        print("SKIPPED: xvfb-run is not installed (Debian: apt-get install xvfb); windowed Blender test not run")
        return SKIP
    if gui:
        cmd = ["xvfb-run", "-a", "-s", "-screen 0 1280x800x24", blender, "--factory-startup",
               "--enable-event-simulate", "--python", script] + rest
    else:
        cmd = [blender, "-b", "--factory-startup", "--python-exit-code", "1", "--python", script] + rest
    print(" ".join(cmd), flush=True)
    return subprocess.run(cmd).returncode


if __name__ == "__main__":
    sys.exit(main())
