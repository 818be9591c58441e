"""Text to Motion, a Blender extension (the repository root is the extension root).

Blender calls register()/unregister(); the work is done in addon/ (bpy glue) and core/ (pure
Python + numpy). Importing addon only here keeps `import core` free of bpy.
"""


def register():
    from . import addon
    addon.register()


def unregister():
    from . import addon
    addon.unregister()
