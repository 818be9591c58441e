"""The SMPL armature: create it from core.skeleton, and recognise other SMPL spellings.

Bone names are the joint names, heads sit at the rest joint positions, each bone points at its
main child (leaves get a short tail along the limb). Contract rotations are relative to the
T-pose in world-parallel axes; action_io converts them into each bone's own rest frame.
"""
import bpy
import numpy as np

from ..core import numeric as N
from ..core import quat as Q
from ..core.errors import MotionError
from ..core.skeleton import (HEAD_TOP, JOINT_INDEX, JOINTS, PARENTS, REST_OFFSETS,
                             rest_positions, scaled_offsets)

# Bones with several children point at this one (the spine chain).
_MAIN_CHILD = {"pelvis": "spine1", "spine3": "neck"}
# Tails of the leaf bones, relative to their head, at the 1.75 m rest scale.
_LEAF_TAILS = {
    "head": (0.0, 0.0, HEAD_TOP),
    "left_wrist": (0.09, 0.0, 0.0), "right_wrist": (-0.09, 0.0, 0.0),
    "left_foot": (0.0, -0.06, 0.0), "right_foot": (0.0, -0.06, 0.0),
}


def _capitalised(joint):
    """left_hip -> L_Hip, spine1 -> Spine1 (the SMPL Blender add-on's spelling)."""
    side, _, rest = joint.partition("_")
    if side in ("left", "right") and rest:
        return side[0].upper() + "_" + rest.capitalize()
    return joint.capitalize()


# The spellings of CONTRACT.md section 1, tried in this order.
SPELLINGS = {
    "smpl22": {j: j for j in JOINTS},
    "smpl-addon": {j: _capitalised(j) for j in JOINTS},
    "smpl-fbx-male": {j: "m_avg_" + _capitalised(j) for j in JOINTS},
    "smpl-fbx-female": {j: "f_avg_" + _capitalised(j) for j in JOINTS},
}


def bone_map_for_names(bone_names):
    """{joint: bone} for the first SMPL spelling that names all 22 joints, else MotionError."""
    names = set(bone_names)
    best, missing = None, None
    for spelling, mapping in SPELLINGS.items():
        lost = [j for j in JOINTS if mapping[j] not in names]
        if not lost:
            return dict(mapping)
        if missing is None or len(lost) < len(missing):
            best, missing = spelling, lost
    raise MotionError(f"not an SMPL armature: closest spelling '{best}' lacks bones for "
                      f"{', '.join(missing)}")


def smpl_bone_map(armature):
    """{joint: bone_name} of an armature object using any SMPL spelling; MotionError if none."""
    if armature is None or armature.type != 'ARMATURE':
        raise MotionError(f"'{getattr(armature, 'name', None)}' is not an armature object")
    try:
        return bone_map_for_names(armature.data.bones.keys())
    except MotionError as e:
        raise MotionError(f"armature '{armature.name}': {e}") from None


def find_smpl_armature(context, name=""):
    """The named armature, else the active object if it is an SMPL armature, else None."""
    if name:
        obj = bpy.data.objects.get(name)
        if obj is None:
            raise MotionError(f"no object named '{name}'")
        smpl_bone_map(obj)
        return obj
    obj = context.active_object
    if obj is not None and obj.type == 'ARMATURE':
        smpl_bone_map(obj)
        return obj
    return None


def _total_length(offsets):
    return float(np.linalg.norm(offsets[1:], axis=-1).sum())


def _tails(heads, offsets):
    scale = _total_length(offsets) / _total_length(REST_OFFSETS)
    tails = np.empty_like(heads)
    for j, joint in enumerate(JOINTS):
        kids = [c for c in range(len(JOINTS)) if PARENTS[c] == j]
        if joint in _LEAF_TAILS:
            tails[j] = heads[j] + scale * np.asarray(_LEAF_TAILS[joint])
        else:
            main = JOINT_INDEX[_MAIN_CHILD[joint]] if len(kids) > 1 else kids[0]
            tails[j] = heads[main]
    return tails


def create_armature(context, name="SMPL", height=1.75, offsets=None):
    """A new SMPL armature object linked to the active collection, made active; returns it."""
    offsets = scaled_offsets(height) if offsets is None else np.asarray(offsets, dtype=np.float64)
    heads = rest_positions(offsets)
    tails = _tails(heads, offsets)
    data = bpy.data.armatures.new(name)
    obj = bpy.data.objects.new(name, data)
    context.collection.objects.link(obj)
    obj.show_in_front = True
    if context.object is not None and context.object.mode != 'OBJECT':
        bpy.ops.object.mode_set(mode='OBJECT')
    for other in context.view_layer.objects:
        other.select_set(False)
    obj.select_set(True)
    context.view_layer.objects.active = obj
    bpy.ops.object.mode_set(mode='EDIT')
    bones = {}
    for j, joint in enumerate(JOINTS):
        b = data.edit_bones.new(joint)
        b.head, b.tail, b.roll = heads[j], tails[j], 0.0
        if PARENTS[j] >= 0:
            b.parent = bones[JOINTS[PARENTS[j]]]
            # Connected only where the head already sits on the parent's tail (the chains).
            b.use_connect = bool(np.allclose(heads[j], tails[PARENTS[j]]))
        bones[joint] = b
    bpy.ops.object.mode_set(mode='OBJECT')
    for pb in obj.pose.bones:
        pb.rotation_mode = 'QUATERNION'
    return obj


def contract_axes(armature, bone_map):
    """Rotation C (4,) taking contract axes to the armature's own axes, read from its rest pose
    (left = right_hip -> left_hip, up = pelvis -> neck) and snapped to the nearest axis-aligned
    frame: identity for our rig, a quarter turn about X for Y-up rigs (SMPL FBX files)."""
    bones = armature.data.bones
    head = {j: np.array(bones[bone_map[j]].head_local) for j in ("pelvis", "neck", "left_hip",
                                                                  "right_hip")}
    C = Q.snapped_axes(head["left_hip"] - head["right_hip"], head["neck"] - head["pelvis"])
    if C is None:
        raise MotionError(f"armature '{armature.name}': cannot tell its up and left axes "
                          "from the rest pose")
    return C


def rest_frames(armature, bone_map):
    """The rig's rest pose in contract axes and metres: (C, B, heads, scale).

    The motion plays in the armature object's frame (move, turn or scale the object to place
    it); C maps contract axes to armature axes, B (22, 4) is each bone's rest rotation seen in
    contract axes, heads (22, 3) the rest heads in contract axes (armature units), and scale
    the object's uniform scale (armature units -> metres)."""
    C = contract_axes(armature, bone_map)
    mats = np.array([np.array(armature.data.bones[bone_map[j]].matrix_local) for j in JOINTS])
    rot = mats[:, :3, :3] / np.linalg.norm(mats[:, :3, :3], axis=-2, keepdims=True)
    B = Q.mul(Q.conj(C)[None], Q.from_matrix(rot))
    heads = Q.rotate(Q.conj(C)[None], mats[:, :3, 3])
    scale = float(N.cbrt(abs(np.linalg.det(np.array(armature.matrix_world)[:3, :3]))))
    return C, B, heads, scale


def rest_offsets(heads):
    """Contract offsets (22, 3) from rest heads: child minus parent, pelvis absolute."""
    off = heads.copy()
    off[1:] -= heads[PARENTS[1:]]
    return off
