"""Blender meshes <-> quadcage arrays (no operator logic): the evaluated triangles of an object,
a new cage object with creases, a Subdivision Surface modifier and a T-vertex attribute, and the
polygons and creases of any mesh object for the limit-surface export.

Creases: OpenSubdiv sharpness s (10 = infinitely sharp) and Blender's edge crease c in [0, 1] are
related by s = 10 c^2 (Blender's BKE_subdiv_crease_to_sharpness_f), so c = sqrt(min(s, 10) / 10):
the cage's feature edges (s = 10) get crease 1.0.
"""
import math

import bpy
import numpy as np

SHARP = 10.0  # OpenSubdiv's infinitely sharp crease
T_VERTEX_ATTRIBUTE = "quadcage_t_vertex"


class CageError(Exception):
    """Bad input for the operators; the message is shown as a Blender error report."""


def sharpness_to_crease(s):
    return math.sqrt(min(max(s, 0.0), SHARP) / SHARP)


def crease_to_sharpness(c):
    return SHARP * c * c


def triangles_of(context, obj):
    """(V (n,3) float64 in object space, F (m,3) int64) of the object's evaluated mesh."""
    if obj is None or obj.type != "MESH":
        raise CageError("the active object is not a mesh")
    ev = obj.evaluated_get(context.evaluated_depsgraph_get())
    me = ev.to_mesh()
    try:
        me.calc_loop_triangles()
        n, t = len(me.vertices), len(me.loop_triangles)
        if t == 0:
            raise CageError("'%s' has no faces to remesh (%d vertices, 0 faces)" % (obj.name, n))
        V = np.empty(3 * n, np.float32)
        me.vertices.foreach_get("co", V)
        F = np.empty(3 * t, np.int32)
        me.loop_triangles.foreach_get("vertices", F)
    finally:
        ev.to_mesh_clear()
    return V.reshape(-1, 3).astype(np.float64), F.reshape(-1, 3).astype(np.int64)


def polygons_of(obj):
    """(V, faces as lists, creases [(v0, v1, sharpness)]) of a mesh object's own data (a cage)."""
    me = obj.data
    n = len(me.vertices)
    if len(me.polygons) == 0:
        raise CageError("'%s' has no faces" % obj.name)
    V = np.empty(3 * n, np.float32)
    me.vertices.foreach_get("co", V)
    loops = np.empty(len(me.loops), np.int32)
    me.loops.foreach_get("vertex_index", loops)
    starts = np.empty(len(me.polygons), np.int32)
    totals = np.empty(len(me.polygons), np.int32)
    me.polygons.foreach_get("loop_start", starts)
    me.polygons.foreach_get("loop_total", totals)
    faces = [loops[s:s + t].tolist() for s, t in zip(starts, totals)]
    ev = np.empty(2 * len(me.edges), np.int32)
    me.edges.foreach_get("vertices", ev)
    cr = np.zeros(len(me.edges), np.float32)
    me.edges.foreach_get("crease", cr)
    creases = [(int(ev[2 * i]), int(ev[2 * i + 1]), crease_to_sharpness(float(c)))
               for i, c in enumerate(cr) if c > 0]
    return V.reshape(-1, 3).astype(np.float64), faces, creases


def faces_as_lists(faces):
    return faces.tolist() if isinstance(faces, np.ndarray) else faces


def new_cage_mesh(name, V, faces, creases, t_vertices):
    """A mesh datablock holding the cage: smooth shaded, edge creases, T-vertex flags."""
    me = bpy.data.meshes.new(name)
    me.from_pydata(np.asarray(V).tolist(), [], faces_as_lists(faces))
    me.update(calc_edges=True)
    ev = np.empty(2 * len(me.edges), np.int32)
    me.edges.foreach_get("vertices", ev)
    index = {(min(a, b), max(a, b)): i for i, (a, b) in enumerate(ev.reshape(-1, 2).tolist())}
    values = np.zeros(len(me.edges), np.float32)
    for a, b, s in creases:
        i = index.get((min(a, b), max(a, b)))
        if i is not None:
            values[i] = sharpness_to_crease(s)
    me.edges.foreach_set("crease", values)
    me.polygons.foreach_set("use_smooth", np.ones(len(me.polygons), bool))
    flags = np.zeros(len(me.vertices), bool)
    flags[list(t_vertices)] = True
    attr = me.attributes.new(T_VERTEX_ATTRIBUTE, "BOOLEAN", "POINT")
    attr.data.foreach_set("value", flags)
    me.update()
    return me


def add_object_like(context, src, name, data):
    """A new object for data in src's collections with src's transform, selected and active."""
    obj = bpy.data.objects.new(name, data)
    collections = list(src.users_collection) if src is not None else []
    for c in collections or [context.scene.collection]:
        c.objects.link(obj)
    if src is not None:
        obj.matrix_world = src.matrix_world.copy()
    for o in context.view_layer.objects:
        o.select_set(False)
    obj.select_set(True)
    context.view_layer.objects.active = obj
    return obj


def add_subsurf(obj, levels):
    mod = obj.modifiers.new("Subdivision", "SUBSURF")
    mod.levels = levels
    mod.render_levels = levels
    mod.use_creases = True
    mod.boundary_smooth = "ALL"  # OpenSubdiv's edge-only boundary rule, as quadcage's subdivision
    return mod
