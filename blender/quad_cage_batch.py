"""Runs the add-on's Quad Cage operator headless and writes the result's cage (polygons, creases)
with quadcage.write: the cage a Blender user gets, for `quadcage render` / `quadcage stats` or a
batch job.

  blender -b --factory-startup --python-exit-code 1 --python blender/quad_cage_batch.py -- \
      --addon build/quadcage_blender.zip IN.{obj,off,ply,stl,glb} OUT.obj [--target-faces N] [--levels K]

IN is read with quadcage.read (any format of the CLI). The add-on is installed from the zip into a
temporary scripts folder (the user's preferences are not touched).
"""
import argparse
import os
import sys
import tempfile

import bpy


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser(prog="quad_cage_batch.py")
    ap.add_argument("--addon", required=True, help="quadcage_blender.zip")
    ap.add_argument("input")
    ap.add_argument("output")
    ap.add_argument("--target-faces", type=int, default=1000)
    ap.add_argument("--levels", type=int, default=2)
    ap.add_argument("--pure-quad", action="store_true")
    a = ap.parse_args(argv)
    keep = tempfile.TemporaryDirectory()  # removed when Blender's Python exits
    tmp = keep.name
    os.makedirs(os.path.join(tmp, "addons"))
    bpy.context.preferences.filepaths.script_directory = tmp
    bpy.utils.refresh_script_paths()
    bpy.ops.preferences.addon_install(filepath=os.path.abspath(a.addon), target="PREFS")
    bpy.ops.preferences.addon_enable(module="quadcage_blender")
    from quadcage_blender import meshes, operators
    quadcage = operators.load_quadcage(operators.preferences_path(bpy.context))

    V, F, _ = quadcage.read(a.input)
    me = bpy.data.meshes.new("input")
    me.from_pydata(V.tolist(), [], F.tolist() if hasattr(F, "tolist") else F)
    src = bpy.data.objects.new(os.path.splitext(os.path.basename(a.input))[0], me)
    bpy.context.scene.collection.objects.link(src)
    bpy.context.view_layer.objects.active = src
    bpy.ops.object.quadcage_cage(target_faces=a.target_faces, levels=a.levels, pure_quad=a.pure_quad)
    cage = bpy.context.view_layer.objects.active
    Vc, faces, creases = meshes.polygons_of(cage)
    tv = [i for i, v in enumerate(cage.data.attributes[meshes.T_VERTEX_ATTRIBUTE].data) if v.value]
    quadcage.write(a.output, Vc, faces, creases, t_vertices=tv)
    print("quad_cage_batch: %s -> %s: %d faces, %d creases, %d T-vertices" %
          (a.input, a.output, len(faces), len(creases), len(tv)))
    return keep


_keep = main()
