"""Run inside bpy (background) by tests/test_blender.py, never by pytest itself.

    BLENDER_USER_RESOURCES=EMPTY_DIR python extension_check.py ZIP MOTION.npz NAN.npz OUT_DIR REAL.bvh

Installs the extension zip into the fresh user resources, exercises the operators and writes
what it saw to OUT_DIR/result.json (+ heads.npz, readback.npz); pytest judges the numbers.
"""
import importlib
import json
import math
import os
import sys

import bpy
import numpy as np
from mathutils import Matrix
from bpy_common import MODULE, call, install  # this folder (bpy_common.py)

ZIP, NPZ, NAN_NPZ, OUT, BVH = sys.argv[1:6]
OPERATORS = ("MOTION_OT_create_armature", "MOTION_OT_import_motion", "MOTION_OT_import_bvh")
result = {"blender": bpy.app.version_string,
          "user_resources": os.environ.get("BLENDER_USER_RESOURCES")}


def registered():
    return {name: hasattr(bpy.types, name) for name in OPERATORS}


def scene_state():
    s = bpy.context.scene
    return {"objects": sorted(o.name for o in bpy.data.objects),
            "actions": sorted(a.name for a in bpy.data.actions),
            "armatures": sorted(a.name for a in bpy.data.armatures),
            "frames": [s.frame_start, s.frame_end, s.render.fps]}


result["enabled"] = install(ZIP)
result["registered"] = registered()
result["module_file"] = getattr(sys.modules.get(MODULE), "__file__", None)
if not all(result["registered"].values()):
    json.dump(result, open(os.path.join(OUT, "result.json"), "w"), indent=1)
    sys.exit(0)

# Bad input first, on an empty scene: nothing may change.
for o in list(bpy.data.objects):
    bpy.data.objects.remove(o)
before = scene_state()
result["bad"] = {}
for label, path in (("missing", os.path.join(OUT, "does_not_exist.npz")), ("nan", NAN_NPZ)):
    status, msg = call(bpy.ops.motion.import_motion, filepath=path)
    result["bad"][label] = {"status": status, "message": msg, "unchanged": scene_state() == before}
TRUNCATED = os.path.join(OUT, "truncated.bvh")
with open(TRUNCATED, "w") as f:
    f.write("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n")
for label, kw in (("bvh_truncated", {"filepath": TRUNCATED}),
                  ("bvh_bad_map", {"filepath": BVH, "mapping": "no_such_preset"})):
    status, msg = call(bpy.ops.motion.import_bvh, **kw)
    result["bad"][label] = {"status": status, "message": msg, "unchanged": scene_state() == before}

# A real BVH of another rig, retargeted on import: a new armature, one action, the clip's frames.
status, _ = call(bpy.ops.motion.import_bvh, filepath=BVH)
arm = [o for o in bpy.data.objects if o.type == 'ARMATURE']
result["bvh_import"] = {"status": status, "armatures": len(arm),
                        "action": arm[0].animation_data.action.name if arm else None,
                        "frame_end": bpy.context.scene.frame_end}
for o in list(bpy.data.objects):
    bpy.data.objects.remove(o)
for a in list(bpy.data.actions):
    bpy.data.actions.remove(a)
before = scene_state()
status, msg = call(bpy.ops.motion.import_motion, filepath=NPZ, armature="NoSuchObject")
result["bad"]["no_armature"] = {"status": status, "message": msg,
                                "unchanged": scene_state() == before}

# The SMPL armature, then the motion onto it.
result["create"] = call(bpy.ops.motion.create_armature, name="SMPL", height=1.75)[0]
smpl = bpy.data.objects["SMPL"]
result["bones"] = [b.name for b in smpl.data.bones]
result["import"] = call(bpy.ops.motion.import_motion, filepath=NPZ)[0]
action = smpl.animation_data.action
result["action"] = {"name": action.name, "motion_source": action.get("motion_source"),
                    "slot_bound": getattr(smpl.animation_data, "action_slot", True) is not None}

# A second SMPL rig as SMPL FBX files have it: m_avg_ names, Y-up armature data with the object
# turned upright; moved and turned a quarter about Z: the motion plays in the object's frame.
call(bpy.ops.motion.create_armature, name="FBX", height=1.75)
fbx = bpy.data.objects["FBX"]
armature = importlib.import_module(MODULE + ".addon.armature")
for joint, bone in armature.SPELLINGS["smpl-fbx-male"].items():
    fbx.data.bones[joint].name = bone
fbx.data.transform(Matrix.Rotation(math.radians(-90.0), 4, 'X'))
fbx.location = (1.0, 2.0, 0.0)
fbx.rotation_euler = (math.radians(90.0), 0.0, math.radians(90.0))
bpy.context.view_layer.update()
result["fbx_map"] = armature.smpl_bone_map(fbx)["left_wrist"]
try:
    armature.bone_map_for_names(["Pelvis", "L_Hip", "R_Hip", "Spine1"])
except ValueError as e:
    result["not_smpl"] = str(e)
result["fbx_axes"] = list(armature.contract_axes(fbx, armature.smpl_bone_map(fbx)))
result["import_fbx"] = call(bpy.ops.motion.import_motion, filepath=NPZ, armature="FBX")[0]

# World bone heads at every frame, in joint order.
joints = importlib.import_module(MODULE + ".core.skeleton").JOINTS
scene = bpy.context.scene
heads = {"SMPL": [], "FBX": []}
for f in range(scene.frame_start, scene.frame_end + 1):
    scene.frame_set(f)
    deps = bpy.context.evaluated_depsgraph_get()
    for name, obj in (("SMPL", smpl), ("FBX", fbx)):
        ev = obj.evaluated_get(deps)
        bmap = armature.smpl_bone_map(obj)
        heads[name].append([list(ev.matrix_world @ ev.pose.bones[bmap[j]].head) for j in joints])
np.savez(os.path.join(OUT, "heads.npz"), **{k: np.array(v) for k, v in heads.items()})

# Read the action back into a Motion.
action_io = importlib.import_module(MODULE + ".addon.action_io")
motion_mod = importlib.import_module(MODULE + ".core.motion")
motion_mod.save_npz(action_io.action_to_motion(smpl), os.path.join(OUT, "readback.npz"))
motion_mod.save_npz(action_io.action_to_motion(fbx), os.path.join(OUT, "readback_fbx.npz"))

# The height option scales the rest pose.
call(bpy.ops.motion.create_armature, name="Short", height=1.6)
short = bpy.data.objects["Short"]
_, _, rest_heads, rest_scale = armature.rest_frames(short, armature.smpl_bone_map(short))
result["short_heads"] = (rest_heads * rest_scale).tolist()

# Disable: the operators must go away.
bpy.ops.preferences.addon_disable(module=MODULE)
result["disabled"] = bpy.context.preferences.addons.get(MODULE) is None
result["registered_after"] = registered()
json.dump(result, open(os.path.join(OUT, "result.json"), "w"), indent=1)
