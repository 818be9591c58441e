"""Any armature in the scene <-> core.rigapply: read a rig's rest and its evaluated world pose,
write an SMPL motion onto it as one new action. Keys go through compat (4.2-5.0 actions)."""
import json
import os

import bpy
import numpy as np

from ..core import quat as Q
from ..core.errors import MotionError
from ..core.rigapply import (Link, Rig, apply_motion, apply_rigify, is_rigify_generated,
                             map_rig, pose_to_smpl)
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
    """prop: an RNA property ('location') or a custom one ('["IK_FK"]')."""
    sep = "" if prop.startswith("[") else "."
    return f'pose.bones["{bpy.utils.escape_identifier(bone)}"]{sep}{prop}'


# Constraint types that move no bone's rotation (the control solve passes them by).
_NO_TURN = {'COPY_SCALE', 'COPY_LOCATION', 'LIMIT_SCALE', 'LIMIT_DISTANCE', 'LIMIT_LOCATION',
            'MAINTAIN_VOLUME'}


def _is(target, obj):
    """target (of an evaluated constraint: the evaluated copy) is obj."""
    return target is not None and getattr(target, "original", target) == obj


def _follow(c, obj, index):
    """(kind, target index, influence) of one constraint for core.rigapply.Link."""
    bad = (f"unsupported:{c.type}", -1, 0.0)
    if c.type == 'ARMATURE':
        live = [t for t in c.targets if t.weight > 0]
        if len(live) == 1 and _is(live[0].target, obj) and live[0].subtarget in index \
                and abs(live[0].weight - 1.0) < 1e-6:
            return "child", index[live[0].subtarget], 1.0
        return bad
    if c.type not in ('COPY_ROTATION', 'COPY_TRANSFORMS'):
        return bad
    if not _is(getattr(c, "target", None), obj) or c.subtarget not in index \
            or getattr(c, "use_offset", False) or c.mix_mode != 'REPLACE' \
            or getattr(c, "head_tail", 0.0) != 0.0 or \
            not all(getattr(c, a, True) for a in ("use_x", "use_y", "use_z")):
        return bad
    spaces = (c.owner_space, c.target_space)
    kind = {("WORLD", "WORLD"): "rotation" if c.type == 'COPY_ROTATION' else "transforms",
            ("LOCAL", "LOCAL"): "local"}.get(spaces)
    return (kind, index[c.subtarget], float(c.influence)) if kind else bad


def links_of(obj, names):
    """core Links of every bone (names in rig_of's order), from the evaluated pose: driven
    influences (Rigify's follow switches) as they stand now."""
    ev = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    index = {n: k for k, n in enumerate(names)}
    out = []
    for n in names:
        pb = ev.pose.bones[n]
        follow = tuple(_follow(c, obj, index) for c in pb.constraints
                       if not c.mute and c.influence > 0 and c.type not in _NO_TURN)
        out.append(Link(bool(pb.bone.use_inherit_rotation), follow))
    return out


# apply_to_rig's `controls`: AUTO keys a generated Rigify rig's FK controls, any other
# armature's mapped bones (BONES); FK and DEF are for generated Rigify rigs only.
CONTROLS = ("AUTO", "BONES", "FK", "DEF")


def _keys(action, target, frames, bone, rot=None, loc=None):
    if rot is not None:
        target.pose.bones[bone].rotation_mode = 'QUATERNION'
        compat.write_keys(action, target, _path(bone, "rotation_quaternion"), bone, frames, rot)
    if loc is not None:
        compat.write_keys(action, target, _path(bone, "location"), bone, frames, loc)


def _solve(motion, target, rig, mapping, controls, pin_feet):
    """(RigPose or RigifyPose, Rigify mode or None)."""
    if controls not in CONTROLS:
        raise MotionError(f"controls '{controls}': one of {', '.join(CONTROLS)}")
    mode = controls if controls in ("FK", "DEF") else \
        ("FK" if controls == "AUTO" and is_rigify_generated(rig) else None)
    if mode is None:
        return apply_motion(motion, rig, mapping, pin_feet), None
    switches = [k for k, n in enumerate(rig.names) if "IK_FK" in target.pose.bones[n].keys()]
    ev = target.evaluated_get(bpy.context.evaluated_depsgraph_get())
    mats = np.array([np.array(ev.pose.bones[n].matrix) for n in rig.names])
    return apply_rigify(motion, rig, links_of(target, rig.names), mode, mapping, switches,
                        pin_feet, (_quats(mats), mats[:, :3, 3])), mode


def apply_to_rig(source, target, mapping="auto", frame_start=None, name=None,
                 controls="AUTO", pin_feet=False):
    """A new action on `target` playing the source SMPL armature's action; returns
    (action, pose). controls: CONTROLS; pin_feet: the IK pass that holds the rig's feet
    on the SMPL contact frames (core.footpin). Everything that can fail runs before the
    first change."""
    motion = action_io.action_to_motion(source)
    rig = rig_of(target)
    pose, mode = _solve(motion, target, rig, mapping_arg(mapping), controls, pin_feet)
    src_action = source.animation_data.action
    lo = int(round(src_action.frame_range[0])) if frame_start is None else int(frame_start)
    frames = lo + np.arange(motion.num_frames, dtype=np.float64)
    action = bpy.data.actions.new(name or f"{src_action.name}_{target.name}")
    if mode is None:
        for b in pose.keyed:
            _keys(action, target, frames, rig.names[b], rot=pose.basis[:, b])
        _keys(action, target, frames, rig.names[pose.root], loc=pose.location)
    else:
        for b, rot in pose.rotations.items():
            _keys(action, target, frames, rig.names[b], rot=rot, loc=pose.locations.get(b))
        one = frames[:1]
        for b in pose.switches:             # IK/FK switch at FK for the whole action
            bone = rig.names[b]
            compat.write_keys(action, target, _path(bone, '["IK_FK"]'),
                              bone, one, [[1.0]])
        for b in pose.deform:   # DEF mode: the DEF bones play their keys, not their copies
            bone = rig.names[b]
            for c in target.pose.bones[bone].constraints:
                cname = bpy.utils.escape_identifier(c.name)
                compat.write_keys(action, target, _path(bone, f'constraints["{cname}"].influence'),
                                  bone, one, [[pose.influence]])
        action["motion_rigify"] = mode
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
