"""Run inside bpy (background) by tests/test_blender_rig.py, never by pytest itself.

    BLENDER_USER_RESOURCES=EMPTY_DIR python rig_check.py ZIP MOTION.npz LONG.npz OUT_DIR REAL.bvh

Installs the extension zip, builds target rigs (the bundled Rigify's human meta-rig, a
Mixamo-named Y-up centimetre rig placed as an FBX import places it, a UE5-named A-pose rig with
bone rolls, twist and finger bones), applies the SMPL action to each with
bpy.ops.motion.apply_to_rig, exports and re-imports, retargets a rig back onto SMPL, and feeds
bad input. Writes OUT_DIR/result.json and arrays (.npz); pytest judges the numbers.
"""
import importlib
import json
import math
import os
import sys
import time

import bpy
import numpy as np
from mathutils import Matrix
from bpy_common import (MODULE, call, human_metarig, install, quaternion_flips,
                        smpl_source, world_points)  # this folder (bpy_common.py)

ZIP, NPZ, LONG_NPZ, OUT, REAL_BVH = sys.argv[1:6]
result = {"blender": bpy.app.version_string}


def scene_state():
    return {"objects": sorted(o.name for o in bpy.data.objects),
            "actions": sorted(a.name for a in bpy.data.actions),
            "rest": {o.name: [list(map(float, b.matrix_local.col[3])) + list(map(
                float, b.matrix_local.col[1])) for b in o.data.bones]
                for o in bpy.data.objects if o.type == 'ARMATURE'},
            "assigned": {o.name: (o.animation_data.action.name if o.animation_data and
                                  o.animation_data.action else None)
                         for o in bpy.data.objects}}


result["enabled"] = install(ZIP)
result["registered"] = {n: hasattr(bpy.types, n) for n in (
    "MOTION_OT_apply_to_rig", "MOTION_OT_export_motion", "MOTION_OT_retarget_armature",
    "MOTION_PT_rig")}
result["scene_prop"] = hasattr(bpy.types.Scene, "motion_rig")
if not all(result["registered"].values()):
    json.dump(result, open(os.path.join(OUT, "result.json"), "w"), indent=1)
    sys.exit(0)
skeleton = importlib.import_module(MODULE + ".core.skeleton")
rigapply = importlib.import_module(MODULE + ".core.rigapply")
armature = importlib.import_module(MODULE + ".addon.armature")
JOINTS, PARENTS, I = skeleton.JOINTS, skeleton.PARENTS, skeleton.JOINT_INDEX
for o in list(bpy.data.objects):
    bpy.data.objects.remove(o)


def build(name, names, apose=0.0, roll_seed=0, y_up_cm=False, extras=False):
    """An armature from the SMPL rest with other bone names: optionally A-pose, random
    rolls, twist / finger / root bones, Y-up centimetre data in an object turned and scaled
    back (as Blender's FBX importer places a Mixamo file)."""
    rest = skeleton.rest_positions()
    for side, sign in (("left_", 1.0), ("right_", -1.0)):
        s = rest[I[side + "shoulder"]]
        c, k = math.cos(math.radians(apose)), math.sin(sign * math.radians(apose))
        for j in ("elbow", "wrist"):         # turned about +Y at the shoulder: arms down
            d = rest[I[side + j]] - s
            rest[I[side + j]] = s + [c * d[0] + k * d[2], d[1], -k * d[0] + c * d[2]]
    main = {"pelvis": "spine1", "spine3": "neck"}
    bones = []
    for j, joint in enumerate(JOINTS):
        kids = [c for c in range(len(JOINTS)) if PARENTS[c] == j]
        if kids:
            tail = rest[I[main[joint]]] if joint in main else rest[kids[0]]
        else:
            d = rest[j] - rest[PARENTS[j]]
            tail = rest[j] + (np.array([0, 0, 0.15]) if joint == "head" else 0.4 * d)
        parent = names[JOINTS[PARENTS[j]]] if PARENTS[j] >= 0 else ("root" if extras else None)
        bones.append((names[joint], parent, rest[j], tail))
    if extras:
        bones.insert(0, ("root", None, np.zeros(3), np.array([0.0, 0.2, 0.0])))
        for s, side in (("l", "left_"), ("r", "right_")):
            arm = [b for b in bones if b[0] == names[side + "shoulder"]][0]
            hand = [b for b in bones if b[0] == names[side + "wrist"]][0]
            bones.append((f"upperarm_twist_01_{s}", arm[0], arm[2], (arm[2] + arm[3]) / 2))
            d = hand[3] - hand[2]
            for f, y in (("index", -0.02), ("middle", 0.0), ("ring", 0.02)):
                bones.append((f"{f}_01_{s}", hand[0], hand[3] + [0, y, 0],
                              hand[3] + d + [0, y, 0]))
            bones.append((f"ik_foot_{s}", "root", rest[I[side + "ankle"]],
                          rest[I[side + "ankle"]] + [0, 0.1, 0]))
    data = bpy.data.armatures.new(name)
    obj = bpy.data.objects.new(name, data)
    bpy.context.collection.objects.link(obj)
    bpy.context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode='EDIT')
    rng = np.random.default_rng(roll_seed)
    eb = {}
    for bname, parent, head, tail in bones:
        b = data.edit_bones.new(bname)
        b.head, b.tail = head, tail
        b.roll = float(rng.uniform(-math.pi, math.pi)) if roll_seed else 0.0
        if parent:
            b.parent = eb[parent]
        eb[bname] = b
    bpy.ops.object.mode_set(mode='OBJECT')
    if y_up_cm:
        data.transform(Matrix.Rotation(math.radians(-90.0), 4, 'X') @ Matrix.Scale(100.0, 4))
        obj.rotation_euler = (math.radians(90.0), 0.0, 0.0)
        obj.scale = (0.01, 0.01, 0.01)
    bpy.context.view_layer.update()
    return obj


def sided(centre, fn):
    out = dict(centre)
    for side, s in (("left_", "Left"), ("right_", "Right")):
        out.update({side + k: v for k, v in fn(s).items()})
    return out


MIXAMO = {k: "mixamorig:" + v for k, v in sided(
    {"pelvis": "Hips", "spine1": "Spine", "spine2": "Spine1", "spine3": "Spine2",
     "neck": "Neck", "head": "Head"}, lambda s: dict(zip(
        ("hip", "knee", "ankle", "foot", "collar", "shoulder", "elbow", "wrist"),
        (f"{s}UpLeg", f"{s}Leg", f"{s}Foot", f"{s}ToeBase", f"{s}Shoulder", f"{s}Arm",
         f"{s}ForeArm", f"{s}Hand")))).items()}
UE5 = sided({"pelvis": "pelvis", "spine1": "spine_01", "spine2": "spine_03",
             "spine3": "spine_05", "neck": "neck_01", "head": "head"}, lambda s: {
    k: f"{v}_{s[0].lower()}" for k, v in (
        ("hip", "thigh"), ("knee", "calf"), ("ankle", "foot"), ("foot", "ball"),
        ("collar", "clavicle"), ("shoulder", "upperarm"), ("elbow", "lowerarm"),
        ("wrist", "hand"))})

# ---- the SMPL source ---------------------------------------------------------------------
smpl, result["import"], frames = smpl_source(NPZ)
scene = bpy.context.scene

# ---- targets -----------------------------------------------------------------------------
meta = human_metarig()
targets = {"rigify_metarig": meta,
           "mixamo": build("Mixamo", MIXAMO, y_up_cm=True),
           "ue5_a_pose": build("UE5", UE5, apose=45.0, roll_seed=5, extras=True)}
targets["mixamo"].location = (1.5, 0.0, 0.0)
targets["ue5_a_pose"].location = (-1.5, 0.0, 0.0)
bpy.context.view_layer.update()

# ---- bad input first: nothing may change -------------------------------------------------
snake = bpy.data.objects.new("Snake", bpy.data.armatures.new("Snake"))
bpy.context.collection.objects.link(snake)
bpy.context.view_layer.objects.active = snake
bpy.ops.object.mode_set(mode='EDIT')
prev = None
for k in range(12):                                 # one chain along the ground
    b = snake.data.edit_bones.new(f"body_{k:02d}")
    b.head, b.tail, b.parent = (0.0, 0.2 * k, 0.1), (0.0, 0.2 * k + 0.2, 0.1), prev
    prev = b
bpy.ops.object.mode_set(mode='OBJECT')
one_arm = build("OneArm", UE5)
bpy.context.view_layer.objects.active = one_arm
bpy.ops.object.mode_set(mode='EDIT')
for n in ("clavicle_r", "upperarm_r", "lowerarm_r", "hand_r"):
    one_arm.data.edit_bones.remove(one_arm.data.edit_bones[n])
bpy.ops.object.mode_set(mode='OBJECT')
bad_map = os.path.join(OUT, "bad_map.json")
json.dump({**UE5, "left_elbow": "forearm_l", "head": "skull"}, open(bad_map, "w"))
before = scene_state()
result["bad"] = {}
for label, kw in (("snake", {"target": "Snake"}), ("one_arm", {"target": "OneArm"}),
                  ("bad_map", {"target": "UE5", "mapping": bad_map}),
                  ("no_target", {"target": "Nope"}),
                  ("export_ext", None)):
    if kw is None:
        status, msg = call(bpy.ops.motion.export_motion, filepath=os.path.join(OUT, "x.abc"),
                           armature="SMPL")
    else:
        status, msg = call(bpy.ops.motion.apply_to_rig, source="SMPL", **kw)
    result["bad"][label] = {"status": status, "message": msg,
                            "unchanged": scene_state() == before}
for o in (snake, one_arm):
    bpy.data.objects.remove(o)


# ---- apply to each target ----------------------------------------------------------------
arrays = {"smpl": world_points(smpl, JOINTS, frames)}
result["apply"] = {}
for label, obj in targets.items():
    rest_before = scene_state()["rest"][obj.name]
    n_actions = len(bpy.data.actions)
    t0 = time.perf_counter()
    status, msg = call(bpy.ops.motion.apply_to_rig, source="SMPL", target=obj.name,
                       mapping="auto")
    seconds = time.perf_counter() - t0
    info = {"status": status, "message": msg, "seconds": seconds,
            "new_actions": len(bpy.data.actions) - n_actions,
            "rest_unchanged": scene_state()["rest"][obj.name] == rest_before}
    if status == ["FINISHED"]:
        action = obj.animation_data.action
        mapping = json.loads(action["motion_mapping"])
        info["mapping"] = mapping
        names = [mapping[j] or "" for j in JOINTS]
        present = [j for j in JOINTS if mapping[j]]
        arrays[label] = world_points(obj, [mapping[j] for j in present], frames)
        info["present"] = present
        toe_tail = [mapping[f"{s}_ankle"] for s in ("left", "right")]
        arrays[label + "_ankle_tails"] = world_points(obj, toe_tail, frames, tails=True)
        # quaternion keys: consecutive values in one hemisphere
        info["flips"], info["keyed_bones"] = quaternion_flips(action, obj)
    result["apply"][label] = info

# ---- speed: a 10 s action onto the UE5 rig -----------------------------------------------
call(bpy.ops.motion.create_armature, name="SMPL_long")
call(bpy.ops.motion.import_motion, filepath=LONG_NPZ, armature="SMPL_long")
t0 = time.perf_counter()
result["long_apply"] = call(bpy.ops.motion.apply_to_rig, source="SMPL_long", target="UE5")
result["long_seconds"] = time.perf_counter() - t0
# back to the short clip on UE5 for the rest of the checks
call(bpy.ops.motion.import_motion, filepath=NPZ, armature="SMPL")
scene.frame_start, scene.frame_end = frames[0], frames[-1]
call(bpy.ops.motion.apply_to_rig, source="SMPL", target="UE5")

# ---- a scene armature back onto SMPL -----------------------------------------------------
n_obj = len(bpy.data.objects)
result["retarget_armature"] = call(bpy.ops.motion.retarget_armature, source="UE5",
                                   name="SMPL_back")
back = bpy.data.objects.get("SMPL_back")
if back is not None:
    arrays["smpl_back"] = world_points(back, JOINTS, frames)

# A real BVH through Blender's own importer, then onto SMPL from the scene armature.
old = set(bpy.data.objects)
bpy.ops.import_anim.bvh(filepath=REAL_BVH, update_scene_fps=True, update_scene_duration=True)
imported = [o for o in bpy.data.objects if o not in old and o.type == 'ARMATURE'][0]
result["bvh_scene"] = call(bpy.ops.motion.retarget_armature, source=imported.name,
                           name="SMPL_bvh")
bvh_smpl = bpy.data.objects.get("SMPL_bvh")
if bvh_smpl is not None:
    result["bvh_scene_mapping"] = bvh_smpl.animation_data.action.get("motion_mapping")
    keep = frames
    lo, hi = bvh_smpl.animation_data.action.frame_range
    frames = list(range(int(lo), int(hi) + 1))
    arrays["smpl_from_bvh"] = world_points(bvh_smpl, JOINTS, frames)
    frames = keep
scene.frame_start, scene.frame_end = frames[0], frames[-1]
for o in (imported, bvh_smpl):
    if o is not None:
        bpy.data.objects.remove(o)

# ---- export and re-import ------------------------------------------------------------------
result["export"] = {}
for label, obj in (("mixamo", targets["mixamo"]), ("ue5_a_pose", targets["ue5_a_pose"]),
                   ("smpl", smpl)):
    names = [b.name for b in obj.data.bones]
    orig = world_points(obj, names, frames)
    for ext in (".fbx", ".glb", ".npz", ".bvh"):
        path = os.path.join(OUT, label + ext)
        status, msg = call(bpy.ops.motion.export_motion, filepath=path, armature=obj.name)
        info = {"status": status, "message": msg, "exists": os.path.exists(path)}
        if ext in (".fbx", ".glb") and status == ["FINISHED"]:
            old = set(bpy.data.objects)
            if ext == ".fbx":
                bpy.ops.import_scene.fbx(filepath=path, anim_offset=0.0)   # default: +1 frame
            else:
                bpy.ops.import_scene.gltf(filepath=path)
            new = [o for o in bpy.data.objects if o not in old and o.type == 'ARMATURE']
            info["imported"] = len(new)
            if new:
                imp = new[0]
                got = set(b.name for b in imp.data.bones)
                common = [n for n in names if n in got]
                info["bones_kept"] = len(common) / len(names)
                heads = world_points(imp, common, frames)
                ref = orig[:, [names.index(n) for n in common]]
                # the importer may start the clip a frame earlier or later: best shift
                errs = {}
                for k in (-1, 0, 1):
                    a = ref[max(0, k):len(ref) + min(0, k)]
                    b = heads[max(0, -k):len(heads) + min(0, -k)]
                    errs[k] = float(np.linalg.norm(a - b, axis=-1).max())
                info["shift"] = k = min(errs, key=errs.get)
                info["max_err_m"] = errs[k]
                per_bone = np.linalg.norm(ref[max(0, k):len(ref) + min(0, k)] -
                                          heads[max(0, -k):len(heads) + min(0, -k)],
                                          axis=-1).max(axis=0)
                info["worst_bone"] = common[int(np.argmax(per_bone))]
                for o in new:
                    bpy.data.objects.remove(o)
                for o in [o for o in bpy.data.objects if o not in old]:
                    bpy.data.objects.remove(o)
        result["export"][label + ext] = info

np.savez(os.path.join(OUT, "rig_arrays.npz"), **arrays)
json.dump(result, open(os.path.join(OUT, "result.json"), "w"), indent=1)
