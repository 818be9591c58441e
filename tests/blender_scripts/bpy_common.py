"""What every bpy check script here does the same way. They run as `python SCRIPT.py ...`, so
this folder is on sys.path and `from bpy_common import ...` finds this file."""
import importlib

import bpy
import numpy as np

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


def world_points(obj, names, frames, tails=False):
    """(T, len(names), 3) evaluated world heads (or tails) of pose bones over `frames`."""
    scene, out = bpy.context.scene, []
    for f in frames:
        scene.frame_set(f)
        mw = obj.matrix_world
        out.append([list(mw @ (obj.pose.bones[n].tail if tails else obj.pose.bones[n].head))
                    for n in names])
    return np.array(out)


def quaternion_flips(action, obj):
    """(sign flips between consecutive quaternion keys, keyed bones) of an action's
    rotation_quaternion curves: 0 flips = every bone's keys stay in one hemisphere."""
    compat = importlib.import_module(MODULE + ".addon.compat")
    curves = {}
    for fc in compat.fcurves(action, obj):
        if fc.data_path.endswith("rotation_quaternion"):
            vals = np.zeros(len(fc.keyframe_points) * 2)
            fc.keyframe_points.foreach_get("co", vals)
            curves.setdefault(fc.data_path, {})[fc.array_index] = vals[1::2]
    q = np.array([[c[i] for i in range(4)] for c in curves.values()])   # (B, 4, T)
    return int((np.einsum("bit,bit->bt", q[:, :, 1:], q[:, :, :-1]) < 0).sum()), len(curves)
