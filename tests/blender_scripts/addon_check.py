"""Run inside bpy (background) by tests/test_addon.py, never by pytest itself.

    BLENDER_USER_RESOURCES=EMPTY_DIR python addon_check.py ZIP OUT_DIR

Installs the extension zip into fresh user resources (its bundled wheels included), drives the
authoring operators as a script would, and writes what it saw to OUT_DIR/result.json (+ .npz
arrays); pytest judges the numbers.
"""
import json
import math
import os
import sys
import threading
import time

import bpy
import numpy as np
from mathutils import Euler
from bpy_common import MODULE, call, install  # this folder (bpy_common.py)

ZIP, OUT = sys.argv[1:3]
result = {"blender": bpy.app.version_string}
arrays = {}


def save():
    with open(os.path.join(OUT, "result.json"), "w") as f:
        json.dump(result, f, indent=1)
    np.savez(os.path.join(OUT, "arrays.npz"), **arrays)


def keys_of(action, obj):
    """{(data_path, index): [(frame, value, interpolation), ...]} of every F-curve."""
    out = {}
    for fc in ext.addon.compat.fcurves(action, obj):
        out[f"{fc.data_path}[{fc.array_index}]"] = [
            (kp.co[0], kp.co[1], kp.interpolation) for kp in fc.keyframe_points]
    return out


def scene_state():
    s = bpy.context.scene
    keys = {}
    for a in bpy.data.actions:
        keys[a.name] = sum(len(fc.keyframe_points) for ob in bpy.data.objects
                           for fc in ext.addon.compat.fcurves(a, ob))
    return {"objects": sorted(o.name for o in bpy.data.objects),
            "actions": sorted(bpy.data.actions.keys()), "keys": keys,
            "frames": [s.frame_start, s.frame_end], "results": len(s.motion.results)}


def pelvis_world(ob, frames):
    out = []
    for f in frames:
        bpy.context.scene.frame_set(int(f))
        out.append(list(ob.matrix_world @ ob.pose.bones["pelvis"].head))
    return np.array(out)


def clear_scene():
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    for a in list(bpy.data.actions):
        bpy.data.actions.remove(a)


enabled = install(ZIP)
ext = sys.modules.get(MODULE)
result["enabled"] = ext is not None and enabled
if not result["enabled"]:
    save()
    sys.exit(0)
import onnxruntime  # noqa: E402  (from the zip's wheels where the Python has none of its own)
result["onnxruntime_file"] = onnxruntime.__file__
scene = bpy.context.scene
scene.render.fps, scene.render.fps_base = 30, 1.0
scene.frame_start, scene.frame_end = 1, 120
clear_scene()

# ---- bad input: each is one report, {'CANCELLED'}, and the scene unchanged ------------------
bad = {}


def try_bad(label, op, **kw):
    before = scene_state()
    status, message = call(op, **kw)
    bad[label] = {"status": status, "message": message, "unchanged": scene_state() == before}


try_bad("no_armature", bpy.ops.motion.generate, text="a person walks forward")
other = bpy.data.objects.new("Rig", bpy.data.armatures.new("Rig"))
scene.collection.objects.link(other)
bpy.context.view_layer.objects.active = other
bpy.ops.object.mode_set(mode='EDIT')
b = other.data.edit_bones.new("Bone")
b.head, b.tail = (0, 0, 0), (0, 0, 1)
bpy.ops.object.mode_set(mode='OBJECT')
try_bad("non_smpl", bpy.ops.motion.generate, text="a person walks", armature="Rig")
bpy.ops.motion.create_armature(name="SMPL")
arm = bpy.data.objects["SMPL"]
try_bad("empty_prompt", bpy.ops.motion.generate, text="  ", armature="SMPL")
# a curve with one point, and one whose points all sit at one place
for label, pts in (("curve_one_point", [(0, 0, 0)]), ("curve_zero_length", [(1, 1, 0)] * 3)):
    cu = bpy.data.curves.new(label, 'CURVE')
    cu.dimensions = '3D'
    sp = cu.splines.new('POLY')
    sp.points.add(len(pts) - 1)
    for p, co in zip(sp.points, pts):
        p.co = (*co, 1.0)
    scene.collection.objects.link(bpy.data.objects.new(label, cu))
    try_bad(label, bpy.ops.motion.generate, text="a person walks", armature="SMPL", curve=label)
# a corrupt model folder (preferences), then a missing one
prefs = bpy.context.preferences.addons[MODULE].preferences
corrupt = os.path.join(OUT, "corrupt_model")
os.makedirs(corrupt, exist_ok=True)
with open(os.path.join(corrupt, "config.json"), "w") as f:
    f.write("{not json")
with open(os.path.join(corrupt, "generator.onnx"), "wb") as f:
    f.write(b"not a model")
for label, folder in (("corrupt_model", corrupt), ("missing_model", os.path.join(OUT, "nope"))):
    prefs.model_folder = folder
    try_bad(label, bpy.ops.motion.generate, text="a person walks", armature="SMPL")
prefs.model_folder = ""
result["bad"] = bad

# ---- generate: keys for the seconds and fps, travel of a walk, determinism, variations ----
t0 = time.perf_counter()
st = call(bpy.ops.motion.generate, text="a person walks forward", seconds=4.0, seed=3,
          armature="SMPL", start_frame=1)
act = arm.animation_data.action
result["generate"] = {
    "status": st, "seconds_first": time.perf_counter() - t0, "action": act.name,
    "props": {k: act[k] for k in ("motion_prompt", "motion_seed", "motion_model")
              if k in act},
    "parts_json": act.get("motion_parts"),
    "key_counts": sorted({len(fc.keyframe_points)
                          for fc in ext.addon.compat.fcurves(act, arm)}),
    "frame_range": list(act.frame_range)}
walk = pelvis_world(arm, range(1, 121))
arrays["walk_pelvis"] = walk
first_keys = keys_of(act, arm)
call(bpy.ops.motion.generate, text="a person walks forward", seconds=4.0, seed=3,
     armature="SMPL", start_frame=1)
result["generate"]["same_keys_again"] = keys_of(arm.animation_data.action, arm) == first_keys
st = call(bpy.ops.motion.generate, text="a person waves the right hand", seconds=2.0,
          seed=0, variations=3, armature="SMPL")
names = [r.action.name for r in scene.motion.results]
vals = [np.array([kp.co[1] for fc in ext.addon.compat.fcurves(bpy.data.actions[n], arm)
                  for kp in fc.keyframe_points]) for n in names]
result["variations"] = {"status": st, "names": names,
                        "seeds": [int(bpy.data.actions[n]["motion_seed"]) for n in names],
                        "pairwise_differ": all(not np.allclose(vals[i], vals[j])
                                               for i in range(3) for j in range(i + 1, 3))}

# ---- speed: Generate to keys written, 10 s at 30 fps (model loaded) -------------------------
times = []
for seed in range(3):
    t0 = time.perf_counter()
    bpy.ops.motion.generate(text="a person walks forward, then waves", seconds=10.0, seed=seed,
                            armature="SMPL")
    times.append(time.perf_counter() - t0)
result["speed_10s"] = times

# ---- region edit on a generated action and on an imported (sparse, Bezier) one --------------
call(bpy.ops.motion.generate, text="a person walks forward", seconds=4.0, seed=1,
     armature="SMPL", start_frame=1)
source = arm.animation_data.action
src_keys = keys_of(source, arm)
st = call(bpy.ops.motion.edit_region, parts={'LEFT_ARM'}, text="waves the left hand",
          frame_start=30, frame_end=90, armature="SMPL")
edited = arm.animation_data.action
result["edit"] = {"status": st, "source": source.name, "edited": edited.name,
                  "source_kept": keys_of(source, arm) == src_keys}
edited_keys = keys_of(edited, arm)
arm_bones = {"left_collar", "left_shoulder", "left_elbow", "left_wrist"}


def in_part(path):
    return any(f'"{b}"' in path for b in arm_bones)


outside_same, inside_changed = True, False
for path, ks in src_keys.items():
    new = edited_keys.get(path)
    if not in_part(path):
        outside_same &= new == ks
        continue
    outside_same &= [k for k in new if not 30 <= k[0] <= 90] == [k for k in ks
                                                                 if not 30 <= k[0] <= 90]
    inside_changed |= [k for k in new if 30 <= k[0] <= 90] != [k for k in ks if 30 <= k[0] <= 90]
result["edit"]["outside_identical"] = outside_same
result["edit"]["inside_changed"] = inside_changed
# the seam: the left forearm's world direction per frame (angle steps, degrees)
dirs = []
for f in range(1, 121):
    scene.frame_set(f)
    pb = arm.pose.bones["left_elbow"]
    dirs.append(list((arm.matrix_world.to_3x3() @ (pb.tail - pb.head)).normalized()))
arrays["edit_forearm"] = np.array(dirs)

# a hand-keyed sparse Bezier action (what an animator has): region edit keeps its other keys
hand = bpy.data.actions.new("hand keyed")
arm.animation_data.action = hand
ext.addon.compat.assign_action(arm, hand)
for f, ang in ((1, 0.0), (40, 0.6), (80, -0.4), (120, 0.2)):
    for name in ("left_shoulder", "right_knee", "spine2"):
        pb = arm.pose.bones[name]
        pb.rotation_mode = 'QUATERNION'
        pb.rotation_quaternion = Euler((ang, 0.0, ang / 2)).to_quaternion()
        pb.keyframe_insert("rotation_quaternion", frame=f)
    arm.pose.bones["pelvis"].location = (0.0, 0.0, 0.0)
    arm.pose.bones["pelvis"].keyframe_insert("location", frame=f)
hand_keys = keys_of(hand, arm)
st = call(bpy.ops.motion.edit_region, parts={'RIGHT_ARM'}, text="raises the right hand",
          frame_start=20, frame_end=70, armature="SMPL")
hand_edit = keys_of(arm.animation_data.action, arm)
result["edit_hand"] = {"status": st,
                       "others_identical": all(hand_edit.get(p) == k for p, k in hand_keys.items()),
                       "right_arm_keyed": any('"right_shoulder"' in p for p in hand_edit)}
# the region from the scene's preview range (the panel's choice), no frames passed
scene.use_preview_range = True
scene.frame_preview_start, scene.frame_preview_end = 50, 60
scene.motion.edit_range = 'PREVIEW'
scene.motion.edit_parts = {'HEAD'}
scene.motion.edit_text = "nods"
before_preview = keys_of(arm.animation_data.action, arm)
st = call(bpy.ops.motion.edit_region, armature="SMPL")
after_preview = keys_of(arm.animation_data.action, arm)
changed = sorted({k[0] for p, ks in after_preview.items() for k in ks
                  if k not in before_preview.get(p, [])})
result["edit_preview"] = {"status": st, "changed_frames": [min(changed), max(changed)]
                          if changed else None,
                          "changed_paths": sorted({p.split('"')[1] for p, ks in
                                                   after_preview.items()
                                                   if ks != before_preview.get(p)})}
scene.use_preview_range = False
scene.motion.edit_range = 'TYPED'
try_bad("range_outside_action", bpy.ops.motion.edit_region, parts={'LEFT_ARM'}, text="waves",
        frame_start=100, frame_end=400, armature="SMPL")

# ---- curve following: Bezier circle and an S curve, armature moved and rotated -------------
curves = {}
bpy.ops.curve.primitive_bezier_circle_add(radius=1.5, location=(0.5, -1.0, 0.0))
curves["circle"] = bpy.context.active_object
cu = bpy.data.curves.new("S", 'CURVE')
cu.dimensions = '3D'
sp = cu.splines.new('BEZIER')
sp.bezier_points.add(2)
for p, co in zip(sp.bezier_points, [(0, 0, 0), (2, 2, 0), (4, 0, 0)]):
    p.co = co
    p.handle_left_type = p.handle_right_type = 'AUTO'
s_obj = bpy.data.objects.new("S", cu)
s_obj.location = (1.0, 1.0, 0.0)
s_obj.rotation_euler = (0.0, 0.0, 0.4)
scene.collection.objects.link(s_obj)
curves["s_curve"] = s_obj
arm.location = (3.0, -2.0, 0.0)
arm.rotation_euler = (0.0, 0.0, math.radians(35.0))
bpy.context.view_layer.update()
result["curve"] = {}
for label, ob in curves.items():
    seconds = {"circle": 8.0, "s_curve": 5.0}[label]
    st = call(bpy.ops.motion.generate, text="a person walks", seconds=seconds, seed=0,
              armature="SMPL", curve=ob.name, start_frame=1)
    pel = pelvis_world(arm, range(1, int(seconds * 30) + 1))
    mesh = ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh()
    poly = np.array([list(ob.matrix_world @ v.co) for v in mesh.vertices])
    ob.evaluated_get(bpy.context.evaluated_depsgraph_get()).to_mesh_clear()
    arrays[f"curve_{label}_pelvis"] = pel
    arrays[f"curve_{label}_poly"] = poly
    arrays[f"curve_{label}_cyclic"] = np.array(ob.data.splines[0].use_cyclic_u)
    result["curve"][label] = {"status": st}
arm.location = (0, 0, 0)
arm.rotation_euler = (0, 0, 0)

# ---- keep my keyed poses: keys at some frames become constraints ----------------------------
keyed = bpy.data.actions.new("keyed poses")
ext.addon.compat.assign_action(arm, keyed)
poses = {}
for f, ang in ((1, 0.0), (45, 1.2), (90, -0.8)):
    for name in ("left_elbow", "right_shoulder"):
        pb = arm.pose.bones[name]
        pb.rotation_quaternion = Euler((0.0, ang, 0.3)).to_quaternion()
        pb.keyframe_insert("rotation_quaternion", frame=f)
        poses[(name, f)] = list(pb.rotation_quaternion)
scene.motion.use_keyframes = True
st = call(bpy.ops.motion.generate, text="a person waves", seconds=4.0, seed=0,
          armature="SMPL", start_frame=1)
scene.motion.use_keyframes = False
errs = []
for (name, f), q in poses.items():
    scene.frame_set(f)
    got = arm.pose.bones[name].rotation_quaternion
    # rotation angle from the chord (acos of a dot product near 1 loses precision)
    chord = min(np.linalg.norm(np.subtract(q, got)), np.linalg.norm(np.add(q, got)))
    errs.append(math.degrees(4 * math.asin(min(1.0, chord / 2))))
result["keyframes"] = {"status": st, "max_error_deg": max(errs)}

# ---- cancel: another thread cancels the running job; nothing is written ---------------------
jobs = sys.modules[MODULE + ".addon.jobs"]
seen = {}


def canceller():
    t_end = time.time() + 60
    while time.time() < t_end:
        job = jobs.current()
        if job is not None and job.fraction > 0.0:
            seen["fraction"] = job.fraction
            job.cancel()
            return
        time.sleep(0.005)


before = scene_state()
th = threading.Thread(target=canceller)
th.start()
st = call(bpy.ops.motion.generate, text="a person walks forward", seconds=30.0, seed=0,
          armature="SMPL")
th.join()
result["cancel"] = {"status": st, "unchanged": scene_state() == before, **seen,
                    "job_after": jobs.current() is not None}
# a second Generate while one runs is refused
busy = jobs.start("Generate", lambda progress: time.sleep(1.0))
try_bad("while_running", bpy.ops.motion.generate, text="a person walks", armature="SMPL")
busy.done.wait()

# ---- describe and decompose ------------------------------------------------------------------
call(bpy.ops.motion.generate, text="a person walks forward", seconds=4.0, armature="SMPL")
result["describe"] = {"status": call(bpy.ops.motion.describe, armature="SMPL"),
                      "text": scene.motion.description}
s = scene.motion
s.prompt = "a man walks forward, then waves"
result["decompose"] = {"periods": json.loads(s.periods), "left_arm": s.part_left_arm}
s.part_head = "looks to the left"
s.prompt = "a woman jogs"
result["decompose"]["kept_edit"] = s.part_head
result["decompose"]["edited_flag"] = bool(s.part_head_edited)
call(bpy.ops.motion.reset_part, part='HEAD')
result["decompose"]["after_reset"] = s.part_head
st = call(bpy.ops.motion.decompose, text="a person jumps, then sits down")
result["decompose"]["op"] = {"status": st, "periods": len(json.loads(s.periods))}

# ---- results: push to NLA, assign -----------------------------------------------------------
call(bpy.ops.motion.generate, text="a person waves", seconds=2.0, variations=2, armature="SMPL")
result["results"] = {"assign": call(bpy.ops.motion.assign_result, index=1, armature="SMPL"),
                     "playing": arm.animation_data.action.name,
                     "expected": s.results[1].action.name,
                     "nla": call(bpy.ops.motion.push_to_nla, index=0, armature="SMPL"),
                     "tracks": len(arm.animation_data.nla_tracks)}

# ---- panels: each draw() against a recording layout ------------------------------------------


class Recorder:
    """Stands in for UILayout: every prop / operator / template_list it is asked to show is
    checked against the real RNA."""

    def __init__(self, problems):
        self.problems = problems
        self.shown = []

    def _sub(self, *a, **k):
        return self

    row = column = box = split = grid_flow = column_flow = _sub

    def separator(self, *a, **k):
        pass

    def label(self, *a, **k):
        pass

    def progress(self, *a, **k):
        pass

    def prop(self, data, name, **k):
        self.shown.append(name)
        if name not in data.bl_rna.properties:
            self.problems.append(f"prop {name} missing on {data}")

    def operator(self, idname, **k):
        self.shown.append(idname)
        mod, _, fn = idname.partition(".")
        op = getattr(getattr(bpy.ops, mod), fn)
        try:
            rna = op.get_rna_type()
        except KeyError:
            self.problems.append(f"operator {idname} is not registered")
            return OpProps(self.problems, idname, set())
        return OpProps(self.problems, idname, set(rna.properties.keys()))

    def template_list(self, listtype, list_id, data, prop, active_data, active_prop, **k):
        self.shown.append(listtype)
        if not hasattr(bpy.types, listtype):
            self.problems.append(f"UIList {listtype} is not registered")
        for d, p in ((data, prop), (active_data, active_prop)):
            if p not in d.bl_rna.properties:
                self.problems.append(f"template_list: {p} missing")


class OpProps:
    def __init__(self, problems, idname, names):
        object.__setattr__(self, "_p", (problems, idname, names))

    def __setattr__(self, name, value):
        problems, idname, names = self._p
        if name not in names:
            problems.append(f"operator {idname} has no property {name}")


panels = [c for c in bpy.types.Panel.__subclasses__() if c.__module__.startswith(MODULE)]
problems, drawn = [], {}
s.use_keyframes = True
s.periods = json.dumps([{"text": "walks", "weight": 2.0}, {"text": "waves", "weight": 1.0}])
s.part_head_edited = True
for state in ("settings", "job_running"):
    fake = None
    if state == "job_running":
        fake = jobs.Job("Generate", lambda progress: time.sleep(0.5))
        jobs._current = fake
        fake.thread.start()
    for cls in panels:
        rec = Recorder(problems)
        holder = type("P", (), {"layout": rec})()
        try:
            if hasattr(cls, "draw_header"):
                cls.draw_header(holder, bpy.context)
            cls.draw(holder, bpy.context)
        except Exception as e:  # a draw that raises is a broken panel
            problems.append(f"{cls.__name__}.draw raised {type(e).__name__}: {e}")
        drawn[f"{cls.__name__}:{state}"] = rec.shown
    if fake is not None:
        fake.done.wait()
s.use_keyframes = False
result["panels"] = {"names": sorted(c.__name__ for c in panels), "problems": problems,
                    "drawn": drawn}

# ---- disable: nothing left behind --------------------------------------------------------------
bpy.ops.preferences.addon_disable(module=MODULE)
result["after_disable"] = {
    "types": sorted(n for n in dir(bpy.types) if n.startswith(("MOTION_", "MotionSettings",
                                                               "MotionResult"))),
    "scene_prop": hasattr(bpy.types.Scene, "motion"),
    "handlers": [h.__name__ for h in bpy.app.handlers.load_pre
                 if getattr(h, "__module__", "").startswith(MODULE)]}
save()
