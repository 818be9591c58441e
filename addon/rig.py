"""Any armature in the scene <-> core.rigapply: read a rig's rest and its evaluated world pose,
write an SMPL motion onto it as one new action. Keys go through compat (4.2-5.0 actions)."""
import json
import os

import bpy
import numpy as np

from ..core import quat as Q
from ..core.errors import MotionError
from ..core.rigapply import Rig, apply_motion, map_rig, pose_to_smpl
from . import action_io, compat


def _order(bones):
    """Bone names with every parent before its children."""
    out, stack = [], [b for b in bones if b.parent is None][::-1]
    while stack:
        b = stack.pop()
        out.append(b.name)
        stack += list(b.children)[::-1]
    return out


def _quats(mats):
    rot = mats[:, :3, :3] / np.linalg.norm(mats[:, :3, :3], axis=-2, keepdims=True)
    return Q.from_matrix(rot)


def rig_of(obj):
    """core Rig of an armature object's rest (armature space, its units)."""
    if obj is None or obj.type != 'ARMATURE':
        raise MotionError(f"'{getattr(obj, 'name', None)}' is not an armature object")
    bones = obj.data.bones
    names = _order(bones)
    index = {n: k for k, n in enumerate(names)}
    parents = np.array([index[bones[n].parent.name] if bones[n].parent else -1 for n in names])
    mats = np.array([np.array(bones[n].matrix_local) for n in names])
    heads = np.array([np.array(bones[n].head_local) for n in names])
    tails = np.array([np.array(bones[n].tail_local) for n in names])
    return Rig(names, parents, heads, tails, _quats(mats), f"armature '{obj.name}'")


def mapping_arg(text):
    """'auto', a preset name, or a JSON map file (Blender-relative paths resolved)."""
    text = (text or "auto").strip()
    if text.lower().endswith(".json"):
        path = bpy.path.abspath(text)
        if not os.path.exists(path):
            raise MotionError(f"{text}: mapping file not found")
        return path
    return text


def _path(bone, prop):
    return f'pose.bones["{bpy.utils.escape_identifier(bone)}"].{prop}'


def apply_to_rig(source, target, mapping="auto", frame_start=None, name=None):
    """A new action on `target` playing the source SMPL armature's action; returns
    (action, RigPose). Everything that can fail runs before the first change."""
    motion = action_io.action_to_motion(source)
    rig = rig_of(target)
    pose = apply_motion(motion, rig, mapping_arg(mapping))
    src_action = source.animation_data.action
    lo = int(round(src_action.frame_range[0])) if frame_start is None else int(frame_start)
    frames = lo + np.arange(motion.num_frames, dtype=np.float64)
    action = bpy.data.actions.new(name or f"{src_action.name}_{target.name}")
    for b in pose.keyed:
        bone = rig.names[b]
        target.pose.bones[bone].rotation_mode = 'QUATERNION'
        compat.write_keys(action, target, _path(bone, "rotation_quaternion"), bone, frames,
                          pose.basis[:, b])
    root = rig.names[pose.root]
    compat.write_keys(action, target, _path(root, "location"), root, frames, pose.location)
    action["motion_fps"] = float(motion.fps)
    action["motion_source"] = src_action.name
    action["motion_mapping"] = json.dumps(pose.mapping)
    compat.assign_action(target, action)
    return action, pose


def read_pose(obj, frame_start, frame_end):
    """Evaluated pose per frame: heads (T, B, 3), rotations (T, B, 4), tails (T, B, 3), in
    armature space, bones in rig_of's order."""
    scene = bpy.context.scene
    keep = scene.frame_current
    names = _order(obj.data.bones)
    heads, rots, tails = [], [], []
    try:
        for f in range(int(frame_start), int(frame_end) + 1):
            scene.frame_set(f)
            pbs = [obj.pose.bones[n] for n in names]
            mats = np.array([np.array(pb.matrix) for pb in pbs])
            heads.append(mats[:, :3, 3])
            rots.append(_quats(mats))
            tails.append(np.array([np.array(pb.tail) for pb in pbs]))
    finally:
        scene.frame_set(keep)
    return np.array(heads), Q.make_continuous(np.array(rots)), np.array(tails)


def armature_to_motion(obj, mapping="auto", frame_start=None, frame_end=None, fps=None):
    """SMPL Motion of any animated armature (imported FBX / glTF / BVH, or keyed by hand)."""
    rig = rig_of(obj)
    action = obj.animation_data.action if obj.animation_data else None
    scene = bpy.context.scene
    if frame_start is None or frame_end is None:
        lo, hi = action.frame_range if action else (scene.frame_start, scene.frame_end)
        frame_start = int(round(lo)) if frame_start is None else frame_start
        frame_end = int(round(hi)) if frame_end is None else frame_end
    fps = float(fps or (action.get("motion_fps") if action else None) or
                scene.render.fps / scene.render.fps_base)
    map_rig(rig, mapping_arg(mapping))            # a bad map fails before any frame change
    heads, rots, tails = read_pose(obj, frame_start, frame_end)
    motion = pose_to_smpl(rig, heads, rots, fps, mapping_arg(mapping), tails)
    motion.meta["source_armature"] = obj.name
    return motion
