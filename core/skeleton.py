"""The SMPL 22-joint skeleton: joints, parents, rest pose, mirror pairs and body parts.

This module is the single source of truth for these facts (CONTRACT.md sections 1 and 2);
everything else imports them from here.

World frame: metres, Z up, ground at z = 0, the rest pose faces -Y, so the character's own
left is +X. The rest pose is a T-pose; rest local rotations are identity.
"""
import numpy as np

JOINTS = (
    "pelvis", "left_hip", "right_hip", "spine1", "left_knee", "right_knee", "spine2",
    "left_ankle", "right_ankle", "spine3", "left_foot", "right_foot", "neck",
    "left_collar", "right_collar", "head", "left_shoulder", "right_shoulder",
    "left_elbow", "right_elbow", "left_wrist", "right_wrist",
)
NUM_JOINTS = len(JOINTS)
JOINT_INDEX = {name: i for i, name in enumerate(JOINTS)}

PARENTS = np.array([-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19],
                   dtype=np.int64)

# Rest offsets from each joint's parent (metres, Z up, facing -Y, left = +X): rounded,
# left/right-symmetric approximations of the SMPL neutral template's joint offsets, scaled to a
# 1.75 m adult whose toe joints touch the ground; the pelvis entry is its rest position. Not
# measured from the Bandai rig, whose joint placement differs by topology (hips 6.8 cm apart
# from the root, one long lower-spine bone, 5 cm upper-arm stub): retargeting keeps these
# lengths and takes only directions from the source.
_HALF_OFFSETS = {
    "pelvis": (0.0, 0.0, 0.96),
    "spine1": (0.0, 0.01, 0.10),
    "spine2": (0.0, 0.0, 0.13),
    "spine3": (0.0, 0.0, 0.06),
    "neck": (0.0, 0.0, 0.22),
    "head": (0.0, -0.02, 0.10),
    "left_hip": (0.09, 0.0, -0.08),
    "left_knee": (0.0, 0.0, -0.40),
    "left_ankle": (0.0, 0.0, -0.42),
    "left_foot": (0.0, -0.13, -0.06),
    "left_collar": (0.08, 0.0, 0.14),
    "left_shoulder": (0.11, 0.0, 0.03),
    "left_elbow": (0.26, 0.0, 0.0),
    "left_wrist": (0.25, 0.0, 0.0),
}


def _mirror_name(name):
    if name.startswith("left_"):
        return "right_" + name[5:]
    if name.startswith("right_"):
        return "left_" + name[6:]
    return name


def _rest_offsets():
    out = np.zeros((NUM_JOINTS, 3))
    for name, off in _HALF_OFFSETS.items():
        out[JOINT_INDEX[name]] = off
        if name.startswith("left_"):
            out[JOINT_INDEX[_mirror_name(name)]] = (-off[0], off[1], off[2])
    return out


REST_OFFSETS = _rest_offsets()
REST_OFFSETS.setflags(write=False)

# The character's own sides, as in the left_/right_ prefixes of joint and part names.
SIDES = ("left", "right")

# Index of each joint's left/right counterpart (itself for centre joints).
MIRROR = np.array([JOINT_INDEX[_mirror_name(n)] for n in JOINTS], dtype=np.int64)

# Body parts in contract order. The pelvis belongs to the trajectory (translation, height,
# heading); its tilt and roll are carried by the torso.
PARTS = ("head", "torso", "left_arm", "right_arm", "left_leg", "right_leg", "trajectory")
PART_JOINTS = {
    "head": ("neck", "head"),
    "torso": ("spine1", "spine2", "spine3"),
    "left_arm": ("left_collar", "left_shoulder", "left_elbow", "left_wrist"),
    "right_arm": ("right_collar", "right_shoulder", "right_elbow", "right_wrist"),
    "left_leg": ("left_hip", "left_knee", "left_ankle", "left_foot"),
    "right_leg": ("right_hip", "right_knee", "right_ankle", "right_foot"),
    "trajectory": ("pelvis",),
}
PART_INDICES = {p: tuple(JOINT_INDEX[j] for j in js) for p, js in PART_JOINTS.items()}
MIRROR_PART = {p: _mirror_name(p) for p in PARTS}

FEET = (JOINT_INDEX["left_ankle"], JOINT_INDEX["left_foot"],
        JOINT_INDEX["right_ankle"], JOINT_INDEX["right_foot"])
TOES = (JOINT_INDEX["left_foot"], JOINT_INDEX["right_foot"])


def mirror_name(name):
    """Swap a left_/right_ prefix (joint or part names); other names are returned as they are."""
    return _mirror_name(name)


def children(j):
    return tuple(int(c) for c in np.nonzero(PARENTS == j)[0])


def rest_positions(offsets=REST_OFFSETS):
    """World joint positions of the rest pose (22, 3)."""
    pos = np.zeros((NUM_JOINTS, 3))
    for j in range(NUM_JOINTS):
        p = PARENTS[j]
        pos[j] = offsets[j] if p < 0 else pos[p] + offsets[j]
    return pos


def scaled_offsets(height):
    """Rest offsets scaled so the rest-pose figure is `height` metres tall (default 1.75 m)."""
    return REST_OFFSETS * (float(height) / REST_HEIGHT)


# Head top sits ~0.18 m above the head joint; used only to turn a height into a scale.
HEAD_TOP = 0.18
REST_HEIGHT = float(rest_positions()[JOINT_INDEX["head"], 2] + HEAD_TOP)
