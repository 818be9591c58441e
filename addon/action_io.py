"""Motion <-> Blender action on an SMPL armature.

The motion plays in the armature object's frame (place it by moving or turning the object).
Contract rotations q (relative to the T-pose, world-parallel axes) become each bone's pose
rotation L = B^-1 q B, where B is the bone's rest rotation seen in contract axes (armature.
rest_frames); the pelvis location is the root translation expressed in the pelvis bone's rest
frame. Reading back inverts both.
"""
import bpy
import numpy as np

from ..core import quat as Q
from ..core.errors import MotionError
from ..core.motion import Motion
from ..core.skeleton import JOINTS, PART_JOINTS
from . import compat
from .armature import rest_frames, rest_offsets, smpl_bone_map


def _path(bone, prop):
    return f'pose.bones["{bpy.utils.escape_identifier(bone)}"].{prop}'


def _channels(armature, motion, bone_map):
    """(loc (T, 3), local (T, 22, 4)): the pelvis location and each bone's pose rotation."""
    C, B, heads, scale = rest_frames(armature, bone_map)
    local = Q.mul(Q.mul(Q.conj(B)[None], motion.rotations), B[None])
    local = Q.make_continuous(local)                 # no flips between keys
    # Pelvis position (metres, contract axes) -> armature units and axes -> pelvis rest frame.
    pelvis_rest = Q.mul(C, B[0])
    root = Q.rotate(C[None], motion.root_translation) / scale
    loc = Q.rotate(Q.conj(pelvis_rest)[None], root - Q.rotate(C, heads[0]))
    return loc, local


def motion_to_action(armature, motion, name="motion", frame_start=1, bone_map=None):
    """A new action with one key per frame on every bone; assigned to `armature`. Returns it."""
    bone_map = bone_map or smpl_bone_map(armature)
    loc, local = _channels(armature, motion, bone_map)
    frames = frame_start + np.arange(motion.num_frames, dtype=np.float64)

    action = bpy.data.actions.new(name)
    pelvis = bone_map["pelvis"]
    compat.write_keys(action, armature, _path(pelvis, "location"), pelvis, frames, loc)
    for j, joint in enumerate(JOINTS):
        bone = bone_map[joint]
        armature.pose.bones[bone].rotation_mode = 'QUATERNION'
        compat.write_keys(action, armature, _path(bone, "rotation_quaternion"), bone, frames,
                          local[:, j])
    action["motion_fps"] = float(motion.fps)
    compat.assign_action(armature, action)
    return action


def part_channels(parts):
    """[(joint, prop)] the F-curves that carry `parts`: each part's joints' rotations; the
    pelvis location with the trajectory, and the pelvis rotation (heading and tilt) with the
    trajectory or the torso."""
    out = []
    for joint in JOINTS:
        owners = {p for p in parts if joint in PART_JOINTS[p]}
        if joint == "pelvis":
            if "trajectory" in parts:
                out.append((joint, "location"))
            if owners or "torso" in parts:
                out.append((joint, "rotation_quaternion"))
        elif owners:
            out.append((joint, "rotation_quaternion"))
    return out


def body_keyed_frames(armature, action, bone_map=None):
    """Sorted whole frames where the action has a key on any SMPL bone's rotation or the
    pelvis location (the poses "keep my keyed poses" holds)."""
    bone_map = bone_map or smpl_bone_map(armature)
    paths = {_path(bone_map[j], "rotation_quaternion") for j in JOINTS}
    paths.add(_path(bone_map["pelvis"], "location"))
    frames = set()
    for fc in compat.fcurves(action, armature):
        if fc.data_path in paths:
            co = np.empty(len(fc.keyframe_points) * 2)
            fc.keyframe_points.foreach_get("co", co)
            frames.update(int(round(f)) for f in co[0::2])
    return sorted(frames)


def replace_range(armature, action, motion, parts, first, last, motion_start, bone_map=None):
    """Key `parts` of `motion` (whose frame 0 is scene frame `motion_start`) on every frame
    first..last (inclusive) of `action`, removing the keys those F-curves had there. Every
    other F-curve and every key outside the range is left as it was."""
    bone_map = bone_map or smpl_bone_map(armature)
    loc, local = _channels(armature, motion, bone_map)
    frames = np.arange(first, last + 1, dtype=np.float64)
    rows = (frames - motion_start).astype(int)
    curves = {(fc.data_path, fc.array_index): fc for fc in compat.fcurves(action, armature)}
    for joint, prop in part_channels(parts):
        bone = bone_map[joint]
        if prop == "location":
            values = loc[rows]
        else:
            values = local[rows, JOINTS.index(joint)]
            before = [curves.get((_path(bone, prop), i)) for i in range(4)]
            if all(fc is not None for fc in before):   # same quaternion sign as the key before
                prev = np.array([fc.evaluate(first - 1) for fc in before])
                values = values * np.where(values[:1] @ prev < 0, -1.0, 1.0)
        for i in range(values.shape[1]):
            path = _path(bone, prop)
            fc = curves.get((path, i)) or compat.new_fcurve(action, armature, path, i, bone)
            _rekey(fc, frames, values[:, i])


def _rekey(fc, frames, values):
    """Replace the keys of `fc` inside [frames[0], frames[-1]] by linear keys (frames, values)."""
    points = fc.keyframe_points
    inside = [i for i, kp in enumerate(points) if frames[0] - 0.5 < kp.co[0] < frames[-1] + 0.5]
    for i in reversed(inside):            # from the end: removing shifts the later points
        points.remove(points[i], fast=True)
    for f, v in zip(frames, values):
        kp = points.insert(f, float(v), options={'FAST'})
        kp.interpolation = 'LINEAR'
    fc.update()


def action_to_motion(armature, action=None, frame_start=None, frame_end=None, fps=None,
                     bone_map=None):
    """Sample the action's F-curves at whole frames back into a Motion (rest values where a
    channel has no curve). Defaults: the armature's action, its frame range, its fps."""
    bone_map = bone_map or smpl_bone_map(armature)
    action = action or (armature.animation_data and armature.animation_data.action)
    if action is None:
        raise MotionError(f"armature '{armature.name}' has no action to read")
    lo, hi = action.frame_range
    frame_start = int(round(lo)) if frame_start is None else int(frame_start)
    frame_end = int(round(hi)) if frame_end is None else int(frame_end)
    fps = float(fps or action.get("motion_fps") or bpy.context.scene.render.fps)
    frames = np.arange(frame_start, frame_end + 1, dtype=np.float64)
    curves = {(fc.data_path, fc.array_index): fc for fc in compat.fcurves(action, armature)}

    def sample(bone, prop, index, default):
        fc = curves.get((_path(bone, prop), index))
        if fc is None:
            return np.full(len(frames), default)
        return np.array([fc.evaluate(f) for f in frames])

    T = len(frames)
    local = np.empty((T, len(JOINTS), 4))
    for j, joint in enumerate(JOINTS):
        for i in range(4):
            rest = 1.0 if i == 0 else 0.0
            local[:, j, i] = sample(bone_map[joint], "rotation_quaternion", i, rest)
    local = Q.normalize(local)
    loc = np.stack([sample(bone_map["pelvis"], "location", i, 0.0) for i in range(3)], axis=-1)

    C, B, heads, scale = rest_frames(armature, bone_map)
    rots = Q.mul(Q.mul(B[None], local), Q.conj(B)[None])
    root_arm = Q.rotate(C, heads[0]) + Q.rotate(Q.mul(C, B[0])[None], loc)
    root = Q.rotate(Q.conj(C)[None], root_arm) * scale
    return Motion(fps, root, rots, rest_offsets(heads) * scale, {"action": action.name})
