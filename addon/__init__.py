"""Blender glue (everything that imports bpy). Thin: Blender data in, core values, Blender
data out. register()/unregister() are called by the extension entry at the repository root."""
import bpy

from . import operators, panels

CLASSES = operators.CLASSES + panels.CLASSES


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)


def unregister():
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
