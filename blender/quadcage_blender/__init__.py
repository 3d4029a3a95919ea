"""quadcage for Blender: the active mesh -> a feature-aligned quad-dominant cage with a Subdivision
Surface modifier and its feature edges as creases (Object > Quad Cage), or the cage's glTF limit
surface (Object > Quad Cage Limit Surface). docs/blender.md.

The compiled module quadcage.<abi>.so is looked up in the folder of the add-on's preferences, then
next to this file (build/quadcage_blender.zip ships it there), then on sys.path.
"""
import bpy

from . import operators

bl_info = {
    "name": "quadcage",
    "author": "quadcage",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Object > Quad Cage",
    "description": "Feature-aligned quad-dominant cage with creases and a Subdivision Surface modifier",
    "category": "Mesh",
}


class QuadcagePreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    module_path: bpy.props.StringProperty(
        name="Module folder",
        description="Folder holding the compiled quadcage module (quadcage.cpython-311-...so), e.g. "
                    "build/python of a quadcage build; empty = the one shipped next to the add-on",
        subtype="DIR_PATH",
        default="",
    )

    def draw(self, context):
        self.layout.prop(self, "module_path")
        self.layout.label(text="Module: " + operators.module_status(self.module_path))


def menu_func(self, context):
    self.layout.separator()
    self.layout.operator(operators.OBJECT_OT_quadcage_cage.bl_idname, text="Quad Cage")
    self.layout.operator(operators.OBJECT_OT_quadcage_limit_surface.bl_idname, text="Quad Cage Limit Surface")


CLASSES = (QuadcagePreferences, operators.OBJECT_OT_quadcage_cage, operators.OBJECT_OT_quadcage_limit_surface)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)
    bpy.types.VIEW3D_MT_object.append(menu_func)


def unregister():
    bpy.types.VIEW3D_MT_object.remove(menu_func)
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
