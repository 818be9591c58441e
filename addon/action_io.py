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
from ..core.skeleton import JOINTS
from . import compat
from .armature import rest_frames, rest_offsets, smpl_bone_map


def _path(bone, prop):
    return f'pose.bones["{bpy.utils.escape_identifier(bone)}"].{prop}'


def motion_to_action(armature, motion, name="motion", frame_start=1, bone_map=None):
    """A new action with one key per frame on every bone; assigned to `armature`. Returns it."""
    bone_map = bone_map or smpl_bone_map(armature)
    C, B, heads, scale = rest_frames(armature, bone_map)
    local = Q.mul(Q.mul(Q.conj(B)[None], motion.rotations), B[None])
    local = Q.make_continuous(local)                 # no flips between keys
    # Pelvis position (metres, contract axes) -> armature units and axes -> pelvis rest frame.
    pelvis_rest = Q.mul(C, B[0])
    root = Q.rotate(C[None], motion.root_translation) / scale
    loc = Q.rotate(Q.conj(pelvis_rest)[None], root - Q.rotate(C, heads[0]))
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
