"""What every bpy check script here does the same way. They run as `python SCRIPT.py ...`, so
this folder is on sys.path and `from bpy_common import ...` finds this file."""
import bpy

MODULE = "bl_ext.user_default.text2motion"


def call(op, *args, **kw):
    """(result set or 'RuntimeError', message): an ERROR report raises RuntimeError in a script."""
    try:
        return sorted(op(*args, **kw)), ""
    except RuntimeError as e:
        return "RuntimeError", str(e).strip()


def install(zip_path):
    """Install the extension zip into the user repository and enable it; True when enabled."""
    bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default",
                                             enable_on_install=True)
    return bpy.context.preferences.addons.get(MODULE) is not None


def smpl_source(npz):
    """An SMPL armature "SMPL" with the motion file imported onto it: (object, the import's
    call() result, the scene's frames)."""
    call(bpy.ops.motion.create_armature, name="SMPL")
    imported = call(bpy.ops.motion.import_motion, filepath=npz, armature="SMPL")
    scene = bpy.context.scene
    return bpy.data.objects["SMPL"], imported, list(range(scene.frame_start, scene.frame_end + 1))


def human_metarig():
    """The bundled Rigify's human meta-rig, named "metarig", in object mode."""
    bpy.ops.preferences.addon_enable(module="rigify")
    bpy.ops.object.armature_human_metarig_add()
    meta = bpy.context.active_object
    meta.name = "metarig"
    bpy.ops.object.mode_set(mode='OBJECT')
    return meta
