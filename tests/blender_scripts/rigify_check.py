"""Run inside bpy (background) by tests/test_blender_rig.py, never by pytest itself.

    BLENDER_USER_RESOURCES=EMPTY_DIR python rigify_check.py ZIP MOTION.npz LONG.npz OUT_DIR

Installs the extension zip, generates the bundled Rigify's human meta-rig, applies the SMPL
action to the generated rig with bpy.ops.motion.apply_to_rig in each mode (FK controls, DEF
bones), with and without the foot pin, and feeds bad input (the meta-rig asked for FK, a
generated rig missing a control). Reads the evaluated DEF bones per frame; writes
OUT_DIR/result.json and arrays (.npz); pytest judges the numbers.
"""
import importlib
import json
import os
import sys
import time

import bpy
import numpy as np
from bpy_common import (MODULE, call, human_metarig, install, quaternion_flips,
                        smpl_source, world_points)  # this folder (bpy_common.py)

ZIP, NPZ, LONG_NPZ, OUT = sys.argv[1:5]
result = {"blender": bpy.app.version_string}


def scene_state():
    return {"objects": sorted(o.name for o in bpy.data.objects),
            "actions": sorted(a.name for a in bpy.data.actions),
            "bones": {o.name: len(o.data.bones) for o in bpy.data.objects
                      if o.type == 'ARMATURE'},
            "assigned": {o.name: (o.animation_data.action.name if o.animation_data and
                                  o.animation_data.action else None)
                         for o in bpy.data.objects}}


result["enabled"] = install(ZIP)
skeleton = importlib.import_module(MODULE + ".core.skeleton")
JOINTS = skeleton.JOINTS
for o in list(bpy.data.objects):
    bpy.data.objects.remove(o)

smpl, result["import"], frames = smpl_source(NPZ)
scene = bpy.context.scene

meta = human_metarig()
bpy.ops.pose.rigify_generate()
rig = meta.data.rigify_target_rig
rig.name = "rig"
bpy.ops.object.mode_set(mode='OBJECT')
rig.location = (1.0, 0.5, 0.0)             # not at the origin: armature vs world space
bpy.context.view_layer.update()

# ---- bad input first: nothing may change -------------------------------------------------
broken = rig.copy()
broken.data = rig.data.copy()
broken.name = "rig_broken"
bpy.context.collection.objects.link(broken)
bpy.context.view_layer.objects.active = broken
bpy.ops.object.mode_set(mode='EDIT')
broken.data.edit_bones.remove(broken.data.edit_bones["thigh_fk.L"])
bpy.ops.object.mode_set(mode='OBJECT')
before = scene_state()
result["bad"] = {}
for label, kw in (("metarig_fk", {"target": "metarig", "controls": 'FK'}),
                  ("metarig_def", {"target": "metarig", "controls": 'DEF'}),
                  ("missing_control", {"target": "rig_broken", "controls": 'FK'})):
    status, msg = call(bpy.ops.motion.apply_to_rig, source="SMPL", **kw)
    result["bad"][label] = {"status": status, "message": msg,
                            "unchanged": scene_state() == before}
bpy.data.objects.remove(broken)


arrays = {"smpl": world_points(smpl, JOINTS, frames)}
result["apply"] = {}
for label, kw in (("fk", {"controls": 'FK'}), ("def", {"controls": 'DEF'}),
                  ("auto", {}), ("fk_pinned", {"controls": 'FK', "pin_feet": True}),
                  ("def_pinned", {"controls": 'DEF', "pin_feet": True})):
    n_actions = len(bpy.data.actions)
    t0 = time.perf_counter()
    status, msg = call(bpy.ops.motion.apply_to_rig, source="SMPL", target="rig", **kw)
    info = {"status": status, "message": msg, "seconds": time.perf_counter() - t0,
            "new_actions": len(bpy.data.actions) - n_actions}
    if status == ["FINISHED"]:
        action = rig.animation_data.action
        mapping = json.loads(action["motion_mapping"])
        info["mapping"], info["mode"] = mapping, action.get("motion_rigify")
        present = [j for j in JOINTS if mapping[j]]
        info["present"] = present
        arrays[label] = world_points(rig, [mapping[j] for j in present], frames)
        arrays[label + "_ankle_tails"] = world_points(
            rig, [mapping[f"{s}_ankle"] for s in ("left", "right")], frames, tails=True)
        info["flips"], info["keyed_bones"] = quaternion_flips(action, rig)
        scene.frame_set(frames[len(frames) // 2])
        switches = [pb for pb in rig.pose.bones if "IK_FK" in pb.keys()]
        info["switches"] = {pb.name: float(pb["IK_FK"]) for pb in switches}
        info["def_constraints_on"] = sum(
            c.influence > 0 for pb in rig.pose.bones if pb.name.startswith("DEF-")
            for c in pb.constraints)
    result["apply"][label] = info

# ---- speed: a 10 s action ------------------------------------------------------------------
call(bpy.ops.motion.create_armature, name="SMPL_long")
call(bpy.ops.motion.import_motion, filepath=LONG_NPZ, armature="SMPL_long")
result["long"] = {}
for mode in ("FK", "DEF"):
    t0 = time.perf_counter()
    status = call(bpy.ops.motion.apply_to_rig, source="SMPL_long", target="rig",
                  controls=mode)
    result["long"][mode] = {"status": status, "seconds": time.perf_counter() - t0}

np.savez(os.path.join(OUT, "rigify_arrays.npz"), **arrays)
json.dump(result, open(os.path.join(OUT, "result.json"), "w"), indent=1)
# A registered class hangs bpy's exit: the extension's, and those of the generated rig's
# rig_ui script (Rigify runs it as a text, module 'builtins').
bpy.ops.preferences.addon_disable(module=MODULE)
for base in (bpy.types.Panel, bpy.types.Operator, bpy.types.PropertyGroup, bpy.types.Menu,
             bpy.types.UIList):
    for cls in list(base.__subclasses__()):
        if cls.__module__ == "builtins" and getattr(cls, "is_registered", False):
            bpy.utils.unregister_class(cls)
