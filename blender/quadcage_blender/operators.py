"""The add-on's operators and the background remesh job.

OBJECT_OT_quadcage_cage ("Quad Cage"): the active mesh's evaluated triangles -> quadcage.remesh ->
a new object "<name>_cage" holding the cage (meshes.new_cage_mesh), with a Subdivision Surface
modifier at `levels`; the source object is hidden, not deleted. Interactive calls (invoke) run the
remesh in a worker thread (the module releases the GIL) polled by a modal timer that shows the
stage in the status bar; Esc cancels through the remesh progress callback (returns False ->
KeyboardInterrupt in the worker). Scripts, the redo panel and background mode use execute(),
which runs the same job synchronously. Both paths create the object on the main thread.

OBJECT_OT_quadcage_limit_surface ("Quad Cage Limit Surface"): the active mesh taken as a cage
(its polygons and edge creases) -> quadcage.export_gltf (a temporary .glb) -> Blender's glTF
importer; the coordinates are handed to glTF as Y-up so that the importer's axis conversion
gives back Blender's. Blender 3.4's importer needs NumPy's old `np.bool` alias (gone in NumPy
1.24, Debian 12's): it is set to `bool` before the import (docs/gltf.md).
"""
import os
import sys
import tempfile
import threading

import bpy
import numpy

from . import meshes
from .meshes import CageError


def _module_dirs(prefs_path):
    dirs = []
    if prefs_path:
        dirs.append(bpy.path.abspath(prefs_path))
    dirs.append(os.path.dirname(os.path.abspath(__file__)))
    return dirs


def _has_module(d):
    return os.path.isdir(d) and any(f.startswith("quadcage.") and f.endswith(".so") for f in os.listdir(d))


def load_quadcage(prefs_path=""):
    """The quadcage module: from the preferences folder, next to the add-on, or sys.path."""
    for d in _module_dirs(prefs_path):
        if _has_module(d):
            if d not in sys.path:
                sys.path.insert(0, d)
            break
    try:
        import quadcage
    except ImportError as e:
        raise CageError("the quadcage module was not found (set its folder in the add-on's preferences, "
                        "e.g. build/python): %s" % e)
    return quadcage


def preferences_path(context):
    addon = context.preferences.addons.get(__package__)
    return addon.preferences.module_path if addon else ""


def module_status(prefs_path):
    try:
        qc = load_quadcage(prefs_path)
    except CageError as e:
        return str(e)
    return "quadcage %s (%s)%s" % (qc.__version__, qc.__file__, ", limit fitting" if hasattr(qc, "fit") else "")


class CageJob:
    """One remesh of arrays (no bpy access in run(), so it may run in a worker thread)."""

    def __init__(self, qc, V, F, options):
        self.qc, self.V, self.F, self.options = qc, V, F, options
        self.stage, self.done, self.total = "starting", 0, 0
        self.cancel = False
        self.cancelled = False
        self.error = None
        self.cage = None
        self.fitted = False
        self.finished = threading.Event()

    def _progress(self, stage, done, total):
        self.stage, self.done, self.total = stage, done, total
        return not self.cancel

    def run(self):
        o = self.options
        try:
            extra = {"fit_limit": True} if o["fit_limit"] else {}  # UsageError without limit fitting
            if o.get("cad_part"):  # creases and corners at the cage's spacing (docs/field.md)
                extra.update(crease_spacing=0.5, corner_spacing=0.5)
            self.cage = self.qc.remesh(self.V, self.F, target_faces=o["target_faces"], pure_quad=o["pure_quad"],
                                       feature_angle=o["feature_angle"], threads=o["threads"], return_cage=True,
                                       progress=self._progress, **extra)
            self.fitted = bool(extra)
        except KeyboardInterrupt:
            self.cancelled = True
        except Exception as e:  # InputError/UsageError and anything else: reported, never raised
            self.error = "%s: %s" % (type(e).__name__, e) if not isinstance(e, ValueError) else str(e)
        finally:
            self.finished.set()

    def status_text(self):
        if self.total:
            return "Quad Cage: %s %d/%d (Esc to cancel)" % (self.stage, self.done, self.total)
        return "Quad Cage: %s (Esc to cancel)" % self.stage


def make_cage_object(context, src, job, levels):
    """The job's cage as a new object beside src; src hidden. Returns the object."""
    cage = job.cage
    name = (src.name if src else "quadcage") + "_cage"
    me = meshes.new_cage_mesh(name, cage.V, cage.faces, cage.creases, cage.t_vertices)
    obj = meshes.add_object_like(context, src, name, me)
    meshes.add_subsurf(obj, levels)
    out = cage.report.get("output", {}) if cage.report else {}
    obj["quadcage"] = {"source": src.name if src else "", "faces": len(me.polygons), "creases": len(cage.creases),
                       "t_vertices": len(cage.t_vertices), "quads": int(out.get("quads", 0)),
                       "fitted": job.fitted}
    if src is not None:
        try:
            src.hide_set(True)
        except RuntimeError:  # not in the current view layer: nothing to hide there
            pass
    return obj


class OBJECT_OT_quadcage_cage(bpy.types.Operator):
    """Remesh the active mesh into a feature-aligned quad-dominant cage with creases and a
    Subdivision Surface modifier (new object; the source is hidden)"""
    bl_idname = "object.quadcage_cage"
    bl_label = "Quad Cage"
    bl_options = {"REGISTER", "UNDO"}

    target_faces: bpy.props.IntProperty(name="Target faces", description="Faces of the cage", default=1000,
                                        min=8, soft_max=50000, max=2000000)
    pure_quad: bpy.props.BoolProperty(name="All quads", description="Split every face into quads at the end "
                                      "(target faces then counts the quads)", default=False)
    feature_angle: bpy.props.FloatProperty(name="Feature angle", description="Dihedral angle (degrees) above "
                                           "which an edge is a feature: a crease of the cage", default=35.0,
                                           min=0.0, max=180.0)
    cad_part: bpy.props.BoolProperty(name="CAD part", description="Creases closer together than half a "
                                     "cage edge count as one, and so do the turns of a crease (machined parts "
                                     "with chamfers, small holes and fillets)", default=False)
    fit_limit: bpy.props.BoolProperty(name="Fit limit surface", description="Move the cage so that its "
                                      "subdivision limit surface fits the source (needs quadcage.fit)",
                                      default=False)
    levels: bpy.props.IntProperty(name="Subdivision levels", description="Levels of the Subdivision Surface "
                                  "modifier (viewport and render)", default=2, min=0, max=6)
    threads: bpy.props.IntProperty(name="Threads", description="Worker threads (0 = all cores; the result "
                                   "does not depend on it)", default=0, min=0, max=256)

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return context.mode == "OBJECT" and obj is not None and obj.type == "MESH"

    def draw(self, context):
        layout = self.layout
        for p in ("target_faces", "pure_quad", "feature_angle", "cad_part", "levels", "threads"):
            layout.prop(self, p)
        try:
            has_fit = hasattr(load_quadcage(preferences_path(context)), "fit")
        except CageError:
            has_fit = False
        if has_fit:
            layout.prop(self, "fit_limit")

    def _options(self):
        return {"target_faces": self.target_faces, "pure_quad": self.pure_quad, "feature_angle": self.feature_angle,
                "cad_part": self.cad_part, "fit_limit": self.fit_limit, "threads": self.threads}

    def _start(self, context):
        qc = load_quadcage(preferences_path(context))
        V, F = meshes.triangles_of(context, context.active_object)
        self._source_name = context.active_object.name
        return CageJob(qc, V, F, self._options())

    def _finish(self, context, job):
        if job.cancelled:
            self.report({"WARNING"}, "Quad Cage cancelled")
            return {"CANCELLED"}
        if job.error:
            self.report({"ERROR"}, "Quad Cage: " + job.error)
            return {"CANCELLED"}
        obj = make_cage_object(context, bpy.data.objects.get(self._source_name), job, self.levels)
        info = obj["quadcage"]
        self.report({"INFO"}, "Quad Cage: %d faces (%d quads), %d creases, %d T-vertices" %
                    (info["faces"], info["quads"], info["creases"], info["t_vertices"]))
        return {"FINISHED"}

    def execute(self, context):
        try:
            job = self._start(context)
        except CageError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        job.run()
        return self._finish(context, job)

    def invoke(self, context, event):
        if bpy.app.background or context.window is None:
            return self.execute(context)
        try:
            self._job = self._start(context)
        except CageError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self._thread = threading.Thread(target=self._job.run, name="quadcage remesh", daemon=True)
        self._thread.start()
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        context.workspace.status_text_set(self._job.status_text())
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type == "ESC":
            self._job.cancel = True  # the worker stops at its next progress call
            return {"RUNNING_MODAL"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}  # the viewport stays usable while the remesh runs
        if not self._job.finished.is_set():
            context.workspace.status_text_set(self._job.status_text())
            return {"RUNNING_MODAL"}
        self._thread.join()
        context.window_manager.event_timer_remove(self._timer)
        context.workspace.status_text_set(None)
        return self._finish(context, self._job)


class OBJECT_OT_quadcage_limit_surface(bpy.types.Operator):
    """Import the Catmull-Clark limit surface of the active mesh (taken as a cage, with its edge
    creases) through quadcage's glTF export and Blender's glTF importer"""
    bl_idname = "object.quadcage_limit_surface"
    bl_label = "Quad Cage Limit Surface"
    bl_options = {"REGISTER", "UNDO"}

    levels: bpy.props.IntProperty(name="Levels", description="Catmull-Clark levels before the limit",
                                  default=3, min=0, max=6)

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return context.mode == "OBJECT" and obj is not None and obj.type == "MESH"

    def execute(self, context):
        src = context.active_object
        try:
            qc = load_quadcage(preferences_path(context))
            V, faces, creases = meshes.polygons_of(src)
            Y_up = V[:, [0, 2, 1]] * [1.0, 1.0, -1.0]  # Blender (x, y, z) -> glTF (x, z, -y)
            with tempfile.TemporaryDirectory() as d:
                path = os.path.join(d, src.name + "_limit.glb")
                qc.export_gltf(Y_up, faces, path, levels=self.levels, creases=creases)
                before = set(bpy.data.objects)
                # Blender 3.4's importer uses np.bool, which NumPy 1.24 (Debian 12) removed.
                numpy.__dict__.setdefault("bool", bool)
                bpy.ops.import_scene.gltf(filepath=path)
        except (CageError, ValueError, RuntimeError) as e:
            self.report({"ERROR"}, "Quad Cage Limit Surface: %s" % e)
            return {"CANCELLED"}
        new = [o for o in bpy.data.objects if o not in before]
        for o in new:
            if o.parent is None:
                o.matrix_world = src.matrix_world @ o.matrix_world
        self.report({"INFO"}, "Quad Cage Limit Surface: %d object(s) imported" % len(new))
        return {"FINISHED"}
