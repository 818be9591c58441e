"""Blender glue (everything that imports bpy). Thin: Blender data in, core values, Blender
data out. register()/unregister() are called by the extension entry at the repository root;
this is the one place that registers anything."""
import bpy

from . import jobs, operators, panels, preferences, properties

CLASSES = preferences.CLASSES + properties.CLASSES + operators.CLASSES + panels.CLASSES


def register():
    for cls in CLASSES:
        bpy.utils.register_class(cls)
    properties.attach()
    for handlers, fn in jobs.HANDLERS:
        handlers.append(fn)


def unregister():
    jobs.cancel_all()            # a worker still running must not write into a torn-down add-on
    for handlers, fn in jobs.HANDLERS:
        if fn in handlers:
            handlers.remove(fn)
    properties.detach()
    for cls in reversed(CLASSES):
        bpy.utils.unregister_class(cls)
