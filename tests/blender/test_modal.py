"""The interactive path of Quad Cage: Blender with a window (under Xvfb, run_blender.py --gui), the
operator invoked as from the menu (INVOKE_DEFAULT: worker thread + modal timer), the status-bar
progress, Esc cancelling, and undo. Driven by bpy.app.timers, since a windowed Blender runs the
script before its event loop; Esc is sent with window.event_simulate (--enable-event-simulate).

  xvfb-run blender --factory-startup --enable-event-simulate --python tests/blender/test_modal.py -- --zip ZIP

Exits (os._exit) 0 when every check passed, 1 otherwise; prints one line per check.
"""
import os
import shutil
import sys
import tempfile
import time
import traceback

import bpy

ZIP = sys.argv[sys.argv.index("--zip") + 1]
TIMEOUT_S = 120
checks = []
state = {"step": "start", "t0": 0.0, "status": []}


def check(name, ok, detail=""):
    checks.append(bool(ok))
    print("%s: %s %s" % ("ok" if ok else "FAILED", name, detail), flush=True)


def install_addon():
    scripts = state["scripts"] = tempfile.mkdtemp()
    os.makedirs(os.path.join(scripts, "addons"))
    bpy.context.preferences.filepaths.script_directory = scripts
    bpy.utils.refresh_script_paths()
    bpy.ops.preferences.addon_install(filepath=os.path.abspath(ZIP), target="PREFS")
    bpy.ops.preferences.addon_enable(module="quadcage_blender")


def view3d():
    win = bpy.context.window_manager.windows[0]
    area = next(a for a in win.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return {"window": win, "area": area, "region": region}


def invoke(**kw):
    with bpy.context.temp_override(**view3d()):
        return bpy.ops.object.quadcage_cage("INVOKE_DEFAULT", **kw)


def record_status_texts():
    """Every text the modal operator puts in the status bar (it calls CageJob.status_text)."""
    from quadcage_blender import operators
    original = operators.CageJob.status_text

    def recorded(job):
        text = original(job)
        state["status"].append(text)
        return text

    operators.CageJob.status_text = recorded


def step_start():
    with bpy.context.temp_override(**view3d()):
        for o in list(bpy.data.objects):
            bpy.data.objects.remove(o)
        bpy.ops.mesh.primitive_torus_add(major_segments=96, minor_segments=48)
        bpy.ops.ed.undo_push(message="torus")
    r = invoke(target_faces=4000, threads=1)
    check("invoke runs modal", r == {"RUNNING_MODAL"}, str(r))
    state["t0"] = time.time()
    return "wait"


def step_wait():
    if "Torus_cage" in bpy.data.objects:
        check("cage created by the worker", True, "%.1f s" % (time.time() - state["t0"]))
        cage, src = bpy.data.objects["Torus_cage"], bpy.data.objects["Torus"]
        n = len(cage.data.polygons)
        check("face count", abs(n - 4000) <= 200, str(n))
        check("source hidden", src.hide_get())
        texts = state["status"]
        check("status bar follows the stages", len(set(texts)) >= 2 and
              all(t.startswith("Quad Cage: ") and t.endswith("(Esc to cancel)") for t in texts),
              "%d updates, e.g. %r" % (len(texts), texts[len(texts) // 2]))
        with bpy.context.temp_override(**view3d()):
            bpy.ops.ed.undo()
        names = sorted(o.name for o in bpy.data.objects)
        check("undo removes the cage", names == ["Torus"], str(names))
        check("undo shows the source", not bpy.data.objects["Torus"].hide_get())
        # a longer job (four times the faces) for the Esc to land in
        r = invoke(target_faces=16000, threads=1)
        check("second invoke runs modal", r == {"RUNNING_MODAL"}, str(r))
        state["t0"] = time.time()
        return "escape"
    if time.time() - state["t0"] > TIMEOUT_S:
        check("cage created by the worker", False, "timeout")
        return "end"
    return "wait"


def step_escape():
    win = bpy.context.window_manager.windows[0]
    win.event_simulate(type="ESC", value="PRESS")
    win.event_simulate(type="ESC", value="RELEASE")
    state["t_esc"] = time.time()
    return "after_escape"


def step_after_escape():
    # the uncancelled run took a few seconds: wait three times as long as the first one did
    if time.time() - state["t_esc"] < 12:
        return "after_escape"
    names = sorted(o.name for o in bpy.data.objects)
    check("Esc cancels: no cage", names == ["Torus"], str(names))
    return "end"


STEPS = {"start": step_start, "wait": step_wait, "escape": step_escape, "after_escape": step_after_escape}


def tick():
    try:
        state["step"] = STEPS[state["step"]]()
    except Exception:
        traceback.print_exc()
        check("no exception", False)
        state["step"] = "end"
    if state["step"] != "end":
        return 0.2
    passed = sum(checks)
    print("%d passed, %d failed" % (passed, len(checks) - passed), flush=True)
    shutil.rmtree(state["scripts"], ignore_errors=True)
    os._exit(0 if checks and all(checks) else 1)


install_addon()
record_status_texts()
bpy.app.timers.register(tick, first_interval=1.0)
