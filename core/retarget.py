"""Retargeting any BVH skeleton onto the SMPL 22-joint skeleton, from world joints.

Local angles never transfer between rigs (the Bandai rest pose has each bone's local X along
the bone, not a T-pose), so each SMPL joint's world rotation is built from the source's world
joint positions and orientations:

* every SMPL bone points exactly along the corresponding source bone (positions);
* the rotation about the bone (twist) follows the source joint's world orientation o through
  a constant per-joint offset K (world = o * K, then the shortest swing onto the bone). K is
  the rig's stored calibration (Bandai), else the source's rest pose when that is a T-pose
  (Mixamo, CMU, our own BVH), else calibrated on the clip against an anatomical reference:
  the limb's bend plane (knee, elbow, ankle hinges) or the parent's frame (no extra twist);
* pelvis and chest take their whole orientation from positions (up the spine, across the hips
  or the shoulders).

Local rotation = inverse(parent world) * world. The root follows the source's hip centre scaled
by the leg-length ratio, shifted vertically so the toes touch the floor where the source's do.
"""
import json
import os

import numpy as np

from . import numeric as N
from . import quat as Q
from .bvh import UNITS, Bvh, bvh_world, read_bvh, rest_positions, up_rotation
from .errors import MotionError
from .motion import Motion, save_npz
from .rigmap import TIP_SUFFIX, auto_map
from .skeleton import JOINT_INDEX, JOINTS, NUM_JOINTS, PARENTS, REST_OFFSETS, TOES, children
from .skeleton import rest_positions as skeleton_rest_positions

# Per side: the SMPL joint prefix, the short tag and the word other rigs spell it with.
_SIDE_SPELLINGS = (("left_", "L", "Left"), ("right_", "R", "Right"))
_LIMBS = ("hip", "knee", "ankle", "foot", "collar", "shoulder", "elbow", "wrist")


def _sided(center, pattern):
    """Preset from centre joints and a per-side pattern f(limb, side-tag, Side-word)."""
    out = dict(center)
    for prefix, tag, word in _SIDE_SPELLINGS:
        for limb, name in pattern(tag, word).items():
            out[prefix + limb] = name
    return out


def _cmu_like(tag, word):
    return dict(zip(_LIMBS, (f"{word}UpLeg", f"{word}Leg", f"{word}Foot", f"{word}ToeBase",
                             f"{word}Shoulder", f"{word}Arm", f"{word}ForeArm", f"{word}Hand")))


# SMPL joint -> source joint. None: interpolated between its mapped parent and child.
PRESETS = {
    "smpl": {j: j for j in JOINTS},                    # what write_bvh writes
    "bandai": _sided(
        {"pelvis": "Hips", "spine1": "Spine", "spine2": None, "spine3": "Chest",
         "neck": "Neck", "head": "Head"},
        lambda t, w: dict(zip(_LIMBS, (f"UpperLeg_{t}", f"LowerLeg_{t}", f"Foot_{t}",
                                       f"Toes_{t}", f"Shoulder_{t}", f"UpperArm_{t}",
                                       f"LowerArm_{t}", f"Hand_{t}")))),
    "mixamo": {k: (None if v is None else "mixamorig:" + v) for k, v in _sided(
        {"pelvis": "Hips", "spine1": "Spine", "spine2": "Spine1", "spine3": "Spine2",
         "neck": "Neck", "head": "Head"}, _cmu_like).items()},
    "cmu": _sided(
        {"pelvis": "Hips", "spine1": "Spine", "spine2": None, "spine3": "Spine1",
         "neck": "Neck", "head": "Head"}, _cmu_like),
}
_DETECT_ORDER = ("smpl", "bandai", "mixamo", "cmu")

# Knee and elbow bend-plane normals (upper bone x lower bone) in the T-pose, where the rest
# chain is straight: knees bend backwards (+Y), elbows forwards (-Y) with palms down.
_HINGE_DEFAULT = {"left_hip": (1, 0, 0), "right_hip": (1, 0, 0),
                  "left_shoulder": (0, 0, -1), "right_shoulder": (0, 0, 1),
                  "left_elbow": (0, 0, -1), "right_elbow": (0, 0, 1)}
_HINGED = ("left_hip", "right_hip", "left_knee", "right_knee", "left_ankle", "right_ankle",
           "left_shoulder", "right_shoulder", "left_elbow", "right_elbow")
# Joints oriented from positions only: (primary child, left and right joints across).
_FROM_POSITIONS = {"pelvis": ("spine1", "left_hip", "right_hip"),
                   "spine3": ("neck", "left_collar", "right_collar")}
# A source toe this close (m) to its clip's lowest toe height is taken as touching the floor.
CONTACT_HEIGHT = 0.02
# Source bones measured by `quality` (both ends real source joints in every preset).
LIMB_BONES = tuple((p + a, p + b) for p in ("left_", "right_") for a, b in (
    ("hip", "knee"), ("knee", "ankle"), ("ankle", "foot"),
    ("shoulder", "elbow"), ("elbow", "wrist")))


# Constant per-joint offsets K (world = source orientation * K) of the Bandai rig: the mean of
# the per-clip calibrations over 109 clips (5 per dataset x content), printed by
# `python tools/retarget_quality.py --calibrate --per-content 5`. One rig, one calibration:
# a clip's own twist (a waving wrist, a turned head) is kept instead of averaged away.
BANDAI_CALIBRATION = {   # joint: K (w, x, y, z)
    "left_hip": (0.50055, -0.49945, -0.50055, 0.49945),
    "right_hip": (0.50139, 0.49858, 0.50094, 0.49908),
    "spine1": (0.01621, 0.70693, -0.01573, 0.70692),
    "left_knee": (0.50706, -0.49284, -0.50706, 0.49284),
    "right_knee": (0.50534, 0.49461, 0.50534, 0.49461),
    "spine2": (0.02871, 0.70562, -0.02771, 0.70746),
    "left_ankle": (0.69142, -0.14810, -0.15528, 0.68985),
    "right_ankle": (0.16255, 0.68817, 0.69295, 0.14079),
    "left_foot": (0.70841, -0.02730, -0.03678, 0.70432),
    "right_foot": (0.03620, 0.70332, 0.70970, 0.01916),
    "neck": (0.06113, 0.70446, -0.07822, 0.70277),
    "left_collar": (0.69145, -0.71013, 0.09260, -0.09510),
    "right_collar": (0.70445, 0.69723, -0.09434, -0.09337),
    "head": (0.04072, 0.70050, -0.08168, 0.70780),
    "left_shoulder": (0.70642, -0.70779, -0.00000, 0.00000),
    "right_shoulder": (0.70711, 0.70711, -0.00000, -0.00000),
    "left_elbow": (0.64829, -0.76139, -0.00000, -0.00000),
    "right_elbow": (0.72607, 0.68762, 0.00000, 0.00000),
    "left_wrist": (0.58431, -0.79797, 0.12570, -0.07767),
    "right_wrist": (0.76218, 0.62186, -0.08467, -0.15877),
}
PRESET_CALIBRATION = {"bandai": BANDAI_CALIBRATION}
# A source whose zero-rotation pose has every limb within this angle (degrees) of the SMPL
# T-pose is calibrated from that pose (Mixamo, CMU, our own BVH; A-poses, 45 degrees): K =
# the rest orientation, turned by each bone's rest direction onto the T-pose's.
TPOSE_TOLERANCE = 60.0

# ---- mapping ----------------------------------------------------------------------------
def _bare(name):
    """Joint name without a namespace prefix, spaces as '_' ('mixamorig1:Hips' -> 'hips')."""
    return "_".join(name.rsplit(":", 1)[-1].lower().split())


def _resolve(names, wanted):
    """Index of `wanted` among source names: exact, else ignoring namespace and case."""
    if wanted in names:
        return names.index(wanted)
    bare = [_bare(n) for n in names]
    return bare.index(_bare(wanted)) if _bare(wanted) in bare else None


def _interpolable(mapping):
    """SMPL joints that may be missing: a chain segment with one child leading down to a
    mapped joint (spine1/2, neck, collars), or a toe (extrapolated along the foot)."""
    ok = set()
    for j in reversed(range(1, NUM_JOINTS)):        # children are decided before parents
        if mapping.get(JOINTS[j]) is None:
            ch = children(j)
            if (not ch and j in TOES and mapping.get(JOINTS[PARENTS[j]]) is not None) or (
                    len(ch) == 1 and (mapping.get(JOINTS[ch[0]]) is not None or (
                        JOINTS[ch[0]] in ok and children(ch[0])))):
                ok.add(JOINTS[j])
    return ok


def with_tips(bvh):
    """The Bvh with each End Site as a channel-less joint named NAME + TIP_SUFFIX (a toe-less
    rig's foot tip stands in for the toe). Idempotent."""
    if any(n.endswith(TIP_SUFFIX) for n in bvh.names) or not bvh.end_sites:
        return bvh
    ends = sorted(bvh.end_sites)
    return Bvh(list(bvh.names) + [bvh.names[j] + TIP_SUFFIX for j in ends],
               np.concatenate([bvh.parents, np.array(ends, dtype=np.int64)]),
               np.concatenate([bvh.offsets, np.array([bvh.end_sites[j] for j in ends])]),
               list(bvh.channels) + [()] * len(ends), bvh.frames, bvh.frame_time, {},
               bvh.path)


def _project_rest(bvh, up="auto"):
    """Rest joint positions in the project frame (Z up), file units."""
    return Q.rotate(up_rotation(bvh, up), rest_positions(bvh))


def resolve_mapping(bvh, mapping=None, up="auto", rest=None):
    """(preset name, 'auto' or 'custom', {smpl joint: source index or None (interpolated)}).
    mapping None or 'auto': a preset whose names all match, else the automatic mapping.
    bvh: a Bvh (End Sites become tip joints) or any value with .names, .parents, .path and
    `rest` given (rest positions, Z up)."""
    if isinstance(bvh, Bvh):
        bvh = with_tips(bvh)
    if rest is None:
        rest = _project_rest(bvh, up)
    if mapping is None or mapping == "auto":
        return detect_preset(bvh, rest)
    name = "custom"
    if isinstance(mapping, str):
        if mapping in PRESETS:
            name, mapping = mapping, PRESETS[mapping]
        elif mapping.endswith(".json") or os.path.exists(mapping):
            name, mapping = os.path.basename(mapping), _load_map(mapping)
        else:
            raise MotionError(f"unknown mapping '{mapping}' (auto, a preset: "
                              f"{', '.join(PRESETS)}, or a JSON file)")
    if not isinstance(mapping, dict):
        raise MotionError(f"{bvh.path}: mapping must be a preset name, a dict or a JSON path")
    unknown = sorted(set(mapping) - set(JOINTS))
    if unknown:
        raise MotionError(f"mapping names joints that are not SMPL joints: {', '.join(unknown)}")
    idx = {j: (None if mapping.get(j) is None else _resolve(bvh.names, mapping[j]))
           for j in JOINTS}
    return name, _checked(bvh, idx, rest, name, mapping)


def _checked(bvh, idx, rest, name, mapping=None):
    """idx with zero-length joints turned into interpolated ones; MotionError naming the SMPL
    joints that are neither mapped nor interpolable."""
    mapping = mapping or {}
    # A mapped joint at its mapped parent's place (CMU's zero-length Neck and LeftShoulder)
    # gives its bone no direction: interpolate it instead when its one child is mapped.
    for j in JOINTS[1:]:
        p, kids = JOINTS[PARENTS[JOINT_INDEX[j]]], children(JOINT_INDEX[j])
        if idx[j] is not None and idx[p] is not None and len(kids) == 1 and \
                idx[JOINTS[kids[0]]] is not None and \
                np.linalg.norm(rest[idx[j]] - rest[idx[p]]) < 1e-6:
            idx[j] = None
    present = {j: (bvh.names[i] if i is not None else None) for j, i in idx.items()}
    # A name the map gives but the rig lacks is a mistake, never silently interpolated.
    missing = [j for j in JOINTS if idx[j] is None and (
        j not in _interpolable(present) or (mapping.get(j) and _resolve(
            bvh.names, mapping[j]) is None))]
    if missing:
        what = ", ".join(f"{j} ({mapping[j]!r} not found)" if mapping.get(j) else j
                         for j in missing)
        raise MotionError(f"{bvh.path}: cannot map SMPL joints with mapping '{name}': {what}")
    return idx


def _load_map(path):
    try:
        with open(path) as f:
            m = json.load(f)
    except FileNotFoundError:
        raise MotionError(f"{path}: mapping file not found") from None
    except (OSError, json.JSONDecodeError) as e:
        raise MotionError(f"{path}: not a JSON joint map ({e})") from None
    if not isinstance(m, dict) or not all(isinstance(v, (str, type(None))) for v in m.values()):
        raise MotionError(f"{path}: JSON map must be an object {{smpl_joint: source_joint}}")
    return m


def detect_preset(bvh, rest):
    """The first preset whose joints are all in the file, else the automatic mapping."""
    for name in _DETECT_ORDER:
        if all(_resolve(bvh.names, v) is not None for v in PRESETS[name].values() if v):
            try:
                return resolve_mapping(bvh, name, rest=rest)
            except MotionError:
                pass
    try:
        idx, _ = auto_map(bvh.names, bvh.parents, rest)
    except MotionError as e:
        raise MotionError(f"{bvh.path}: {e}") from None
    return "auto", _checked(bvh, idx, rest, "auto")


# ---- rotations from directions ----------------------------------------------------------
def _frame(a, b):
    """Orthonormal frames (..., 3, 3) with columns: a, b made orthogonal to a, a x b."""
    e1 = a / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b - np.sum(b * e1, axis=-1, keepdims=True) * e1
    e2 = b / np.maximum(np.linalg.norm(b, axis=-1, keepdims=True), 1e-12)
    return np.stack([e1, e2, np.cross(e1, e2)], axis=-1)


def two_vector(a1, a2, b1, b2):
    """Rotations taking a1 exactly onto b1 and a2 as near b2 as possible."""
    a1, a2 = np.broadcast_arrays(a1, a2)
    fa, fb = _frame(a1, a2), _frame(b1, b2)
    return Q.from_matrix(fb @ np.swapaxes(np.broadcast_to(fa, fb.shape), -1, -2))


def average_rotation(q, w):
    """Weighted mean rotation (top eigenvector of sum w q q^T; sign-independent)."""
    m = np.einsum("t,ti,tj->ij", w, q, q)
    return np.linalg.eigh(m)[1][:, -1]


def _swing_to(g, rest_dir, d):
    """g corrected by the shortest arc so that g * rest_dir points along d."""
    return Q.mul(Q.between(Q.rotate(g, np.broadcast_to(rest_dir, d.shape)), d), g)


def calibration(o, ref, weight):
    """The constant K (4,) that best turns source orientations o into ref: ref ~ o * K."""
    good = weight > 0
    return average_rotation(Q.mul(Q.conj(o[good]), ref[good]), weight[good])


def _hinge(pos, j, rest):
    """Bend-plane normal of the limb at joint j's bone (source, per frame) and at rest."""
    c = children(j)[0]
    g = children(c)
    if g:        # bend at the child: this bone x the next one
        a, b, ra, rb = pos[:, c] - pos[:, j], pos[:, g[0]] - pos[:, c], rest[c], rest[g[0]]
    else:        # bend at this joint: parent bone x this bone
        p = PARENTS[j]
        a, b, ra, rb = pos[:, j] - pos[:, p], pos[:, c] - pos[:, j], rest[j], rest[c]
    n = np.cross(a, b)
    sin = np.linalg.norm(n, axis=-1) / (np.linalg.norm(a, axis=-1) * np.linalg.norm(b, axis=-1))
    nr = np.cross(ra, rb)
    if np.linalg.norm(nr) < 0.3 * np.linalg.norm(ra) * np.linalg.norm(rb):
        nr = np.array(_HINGE_DEFAULT[JOINTS[j]], dtype=np.float64)
    return n, nr, sin


def smpl_world_rotations(pos, orient, rest=REST_OFFSETS, calib=None):
    """World rotations (T, 22, 4) of the SMPL joints from source world positions and
    orientations mapped onto them (T, 22, 3) / (T, 22, 4), and the per-joint calibrations
    K (22, 4) used (world = source orientation * K, then swung onto the source bone).
    calib: {joint: K} to use instead of calibrating those joints on this clip."""
    T = pos.shape[0]
    g = np.empty((T, NUM_JOINTS, 4))
    ks = np.tile(Q.IDENTITY, (NUM_JOINTS, 1))
    for j, name in enumerate(JOINTS):
        ch = children(j)
        p = PARENTS[j]
        if name in _FROM_POSITIONS:
            c, left, right = (JOINT_INDEX[n] for n in _FROM_POSITIONS[name])
            g[:, j] = two_vector(rest[c], rest[left] - rest[right],
                                 pos[:, c] - pos[:, j], pos[:, left] - pos[:, right])
            continue
        if calib is not None and name in calib:
            ks[j] = calib[name]
        elif not ch:                    # leaf: no bone, orientation relative to the parent
            ks[j] = calibration(orient[:, j], g[:, p], np.ones(T))
        else:
            d = pos[:, ch[0]] - pos[:, j]
            ref = _swing_to(g[:, p], rest[ch[0]], d)       # no twist relative to the parent
            w = np.ones(T)
            if name in _HINGED:
                n, nr, sin = _hinge(pos, j, rest)
                if np.max(sin) > np.sin(np.radians(10.0)):  # a bend plane the clip shows
                    ref, w = two_vector(rest[ch[0]], nr, d, n), sin ** 2
            ks[j] = calibration(orient[:, j], ref, w)
        g[:, j] = Q.mul(orient[:, j], np.broadcast_to(ks[j], (T, 4)))
        if ch:
            g[:, j] = _swing_to(g[:, j], rest[ch[0]], pos[:, ch[0]] - pos[:, j])
    return g, ks


# ---- retargeting ------------------------------------------------------------------------
def _down_to_mapped(j, idx):
    """The single-child chain below SMPL joint j down to its first mapped joint."""
    chain = [j]
    while idx[JOINTS[chain[-1]]] is None or chain[-1] == j:
        chain.append(children(chain[-1])[0])
    return chain


def _on_smpl(pos, rot, idx, rest=None):
    """Source joints (..., J, 3) and orientations picked onto the SMPL joints. Missing chain
    joints lie on the line from their parent to the next mapped joint at SMPL length ratios,
    orientations slerped; a missing toe is the SMPL foot vector turned with the ankle
    (rest: (rest positions, rest orientations) of the source, needed then)."""
    out = np.zeros(pos.shape[:-2] + (NUM_JOINTS, 3))
    qs = None if rot is None else np.zeros(rot.shape[:-2] + (NUM_JOINTS, 4))
    for j, name in enumerate(JOINTS):
        if idx[name] is not None:
            out[..., j, :] = pos[..., idx[name], :]
            if rot is not None:
                qs[..., j, :] = rot[..., idx[name], :]
    leaves = []
    for j, name in enumerate(JOINTS):          # parents come first in SMPL order
        if idx[name] is None:
            if not children(j):
                leaves.append(j)
                continue
            p, chain = PARENTS[j], _down_to_mapped(j, idx)
            lengths = np.linalg.norm(REST_OFFSETS[chain], axis=-1)
            f = lengths[0] / lengths.sum()
            d = chain[-1]
            out[..., j, :] = (1 - f) * out[..., p, :] + f * out[..., d, :]
            if rot is not None:
                qs[..., j, :] = Q.slerp(qs[..., p, :], qs[..., d, :], f)
    if leaves and (rest is None or rot is None):
        raise MotionError(f"{JOINTS[leaves[0]]} has no source joint to follow")
    if leaves:                                 # the rest pose, a toe at its ankle's place
        r_pos, r_rot = _on_smpl(rest[0][None], rest[1][None], {
            **idx, **{JOINTS[j]: idx[JOINTS[PARENTS[j]]] for j in leaves}})
    for j in leaves:
        p = PARENTS[j]
        v = _facing(r_pos[0]) @ REST_OFFSETS[j] * _rest_leg(r_pos[0]) / _rest_leg(
            skeleton_rest_positions())
        turn = Q.mul(qs[..., p, :], Q.conj(np.broadcast_to(r_rot[0, p], qs[..., p, :].shape)))
        out[..., j, :] = out[..., p, :] + Q.rotate(turn, np.broadcast_to(v, out[..., p, :].shape))
        qs[..., j, :] = qs[..., p, :]
    return out, qs


def _rest_leg(rest):
    i = JOINT_INDEX
    return float(np.linalg.norm(rest[i["left_knee"]] - rest[i["left_hip"]]) +
                 np.linalg.norm(rest[i["left_ankle"]] - rest[i["left_knee"]]))


def _facing(rest):
    """Rotation matrix turning the SMPL rest frame to the source rest's heading (Z up)."""
    i = JOINT_INDEX
    left = rest[i["left_hip"]] - rest[i["right_hip"]]
    a = N.arctan2(left[1], left[0])
    return Q.to_matrix(Q.from_yaw(a))


def choose_calibration(rest_pos, rest_rot, preset, idx):
    """(calibration {joint: K} or None, how): the preset's stored one; else, when the source's
    rest pose is a T- or A-pose, K from it: world = o * conj(o_rest) * A, A the shortest turn
    of each SMPL T-pose bone onto the source's rest bone ('rest'); else None (calibrate on
    the clip itself). rest_pos, rest_rot: the source's rest joints (J, 3) / (J, 4), Z up."""
    if preset in PRESET_CALIBRATION:
        return {k: np.array(v) for k, v in PRESET_CALIBRATION[preset].items()}, "preset"
    rest, rrot = _on_smpl(rest_pos[None], rest_rot[None], idx, (rest_pos, rest_rot))
    rest, rrot = rest[0], rrot[0]
    smpl = skeleton_rest_positions()
    bones = LIMB_BONES + (("spine1", "neck"),)
    i = JOINT_INDEX
    worst = max(np.degrees(Q.angle_between(Q.IDENTITY, Q.between(
        rest[i[b]] - rest[i[a]], smpl[i[b]] - smpl[i[a]]))) for a, b in bones)
    if worst >= TPOSE_TOLERANCE:
        return None, "clip"
    align = np.tile(Q.IDENTITY, (NUM_JOINTS, 1))
    for j in range(NUM_JOINTS):
        ch = children(j)
        if JOINTS[j] in _FROM_POSITIONS:
            continue
        if ch:
            align[j] = Q.between(smpl[ch[0]] - smpl[j], rest[ch[0]] - rest[j])
        else:                                   # leaves keep their rest pose to the parent
            align[j] = align[PARENTS[j]]
    return {name: Q.mul(Q.conj(rrot[j]), align[j]) for j, name in enumerate(JOINTS)}, "rest"


def source_joints(bvh, idx, unit="auto", up="auto"):
    """Source world positions (T, 22, 3) and orientations (T, 22, 4) on the SMPL joints,
    interpolating the missing ones (see _on_smpl)."""
    bvh = with_tips(bvh)
    pos, rot = bvh_world(bvh, unit=unit, up=up)
    return _on_smpl(pos, rot, idx, _bvh_rest(bvh, up, pos))


def _bvh_rest(bvh, up, pos):
    """Rest positions and orientations of a BVH in the project frame, in the units of `pos`
    (the posed joints of bvh_world)."""
    c = up_rotation(bvh, up)
    raw = Q.rotate(c, rest_positions(bvh))
    # bvh_world's unit: compare one rest bone length with its posed length
    lengths = np.linalg.norm(bvh.offsets[1:], axis=-1)
    k = int(np.argmax(lengths)) + 1
    posed = np.linalg.norm(pos[0, k] - pos[0, bvh.parents[k]])
    scale = posed / lengths[k - 1] if lengths[k - 1] > 0 else 1.0
    return raw * scale, np.tile(c, (len(bvh.names), 1))


def leg_length(pos):
    """Mean hip-knee-ankle length over both legs and all frames (T, 22, 3)."""
    i = JOINT_INDEX
    out = []
    for s in ("left_", "right_"):
        out.append(np.linalg.norm(pos[:, i[s + "knee"]] - pos[:, i[s + "hip"]], axis=-1) +
                   np.linalg.norm(pos[:, i[s + "ankle"]] - pos[:, i[s + "knee"]], axis=-1))
    return float(np.mean(out))


def leg_scale(pos):
    """SMPL leg length over the source's: source metres -> SMPL metres for the root."""
    i = JOINT_INDEX
    rest_leg = np.linalg.norm(REST_OFFSETS[i["left_knee"]]) + \
        np.linalg.norm(REST_OFFSETS[i["left_ankle"]])
    return rest_leg / leg_length(pos)


def _clean_fps(fps):
    """30.00003 (Frame Time 0.0333333) -> 30.0; NTSC rates (29.97 = 30/1.001) stay as they are."""
    r = round(fps)
    return float(r) if r > 0 and abs(fps - r) < 2e-4 * r else float(fps)


def _ground_offset(src, pos, contact_height=CONTACT_HEIGHT):
    """Vertical shift putting the SMPL toes where the source's are (above its lowest toe) on
    the frames where a source toe touches its floor. The rigs' feet differ in length, so the
    difference varies with the foot's pitch: the shift centres its range (smallest worst
    case of floating and penetration). No contact at all: lowest toe at z = 0."""
    toes = list(TOES)
    hs = src[:, toes, 2] - src[:, toes, 2].min()
    hm = pos[:, toes, 2]
    contact = hs < contact_height
    if not contact.any():
        return -float(hm.min())
    diff = hs[contact] - hm[contact]
    return float(0.5 * (diff.min() + diff.max()))


def retarget(bvh, mapping=None, fps=None, unit="auto", up="auto"):
    """SMPL Motion of a parsed Bvh. mapping: 'auto' / None (a matching preset, else the
    automatic mapping), a preset name, a dict or a JSON path."""
    bvh = with_tips(bvh)
    name, idx = resolve_mapping(bvh, mapping, up)
    pos, orient = bvh_world(bvh, unit=unit, up=up)
    rest = _bvh_rest(bvh, up, pos)
    meta = {"source_file": os.path.basename(bvh.path), "mapping": name}
    return retarget_joints(pos, orient, rest, idx, name, bvh.fps, fps, meta, bvh.path)


def retarget_joints(pos, orient, rest, idx, preset, src_fps, fps=None, meta=None, path="<rig>"):
    """SMPL Motion from any source's world joints: pos (T, J, 3) metres and orientations
    (T, J, 4), Z up; rest = (rest positions (J, 3), rest orientations (J, 4)) of the same
    joints; idx {smpl joint: source index or None} (resolve_mapping). The add-on passes a
    Blender armature's evaluated pose here."""
    src, orient = _on_smpl(pos, orient, idx, rest)
    length = np.linalg.norm(src[:, 1:] - src[:, PARENTS[1:]], axis=-1)
    if np.any(length < 1e-6):                  # a bone with no direction cannot be followed
        t, j = np.argwhere(length < 1e-6)[0]
        raise MotionError(f"{path}: frame {t}: source joints for {JOINTS[PARENTS[j + 1]]} "
                          f"and {JOINTS[j + 1]} are at the same place; map other joints")
    offsets = REST_OFFSETS
    calib, how = choose_calibration(rest[0], rest[1], preset, idx)
    g, _ = smpl_world_rotations(src, orient, offsets, calib)
    local = np.empty_like(g)
    local[:, 0] = g[:, 0]
    local[:, 1:] = Q.mul(Q.conj(g[:, PARENTS[1:]]), g[:, 1:])
    local = Q.make_continuous(Q.normalize(local), axis=0)
    # Root: the SMPL hip centre follows the source's, scaled by the leg-length ratio.
    i = JOINT_INDEX
    scale = leg_scale(src)
    hips = [i["left_hip"], i["right_hip"]]
    root = scale * src[:, hips].mean(axis=1) - Q.rotate(local[:, 0], np.broadcast_to(
        offsets[hips].mean(axis=0), (len(src), 3)))
    meta = dict(meta or {}, calibration=how)
    motion = Motion(_clean_fps(src_fps), root, local, offsets.copy(), meta)
    # compare toes in SMPL metres: the source's unit guess then does not matter
    motion.root_translation[:, 2] += _ground_offset(scale * src, motion.positions())
    if fps is not None:
        motion = motion.resample(fps)
    return motion


def retarget_bvh(path, mapping=None, fps=None, unit="auto", up="auto"):
    """Read a BVH file (`.bvh` or `.bvh.xz`) and retarget it onto SMPL."""
    return retarget(read_bvh(path), mapping, fps, unit, up)


# ---- quality ----------------------------------------------------------------------------
def quality(bvh, motion, mapping=None, contact_height=CONTACT_HEIGHT):
    """Retarget quality of `motion` against its source `bvh` (same frames, no resampling).

    bone_deg: mean angle (degrees) between the source limb bones (LIMB_BONES) and the SMPL
    bones; bone_deg_worst_bone: the largest per-bone mean; bone_deg_max: the worst frame;
    toe_diff_m: worst |SMPL toe height - source toe height| (the source's above its clip's
    lowest toe) over frames where the source toe is within `contact_height` of its floor;
    penetration_m: how far SMPL toes go below z = 0 beyond the source's; bone_len_mm: largest
    change of an SMPL bone length over the clip; flips: consecutive local quaternions with
    dot < 0; max_step_deg: largest frame-to-frame change of a local rotation."""
    bvh = with_tips(bvh)
    _, idx = resolve_mapping(bvh, mapping)
    src, _ = source_joints(bvh, idx)
    pos = motion.positions()
    if len(pos) != len(src):
        raise MotionError(f"{bvh.path}: motion has {len(pos)} frames, source {len(src)}")
    i = JOINT_INDEX
    angles = []
    for a, b in LIMB_BONES:
        u = src[:, i[b]] - src[:, i[a]]
        v = pos[:, i[b]] - pos[:, i[a]]
        cos = np.sum(u * v, -1) / (np.linalg.norm(u, axis=-1) * np.linalg.norm(v, axis=-1))
        angles.append(np.degrees(N.arccos(np.clip(cos, -1.0, 1.0))))
    angles = np.array(angles)
    toes = list(TOES)
    src = src * leg_scale(src)               # toe heights in SMPL metres, as retarget() aligns them
    hs = src[:, toes, 2] - src[:, toes, 2].min()
    hm = pos[:, toes, 2]
    contact = hs < contact_height
    lengths = np.linalg.norm(pos[:, 1:] - pos[:, PARENTS[1:]], axis=-1)
    dots = np.sum(motion.rotations[1:] * motion.rotations[:-1], axis=-1)
    return {
        "frames": int(len(pos)),
        "bone_deg": float(angles.mean()),
        "bone_deg_worst_bone": float(angles.mean(axis=1).max()),
        "bone_deg_max": float(angles.max()),
        "toe_diff_m": float(np.abs(hm - hs)[contact].max()) if contact.any() else 0.0,
        "penetration_m": float(max(0.0, -(hm.min() - min(0.0, hs.min())))),
        "bone_len_mm": float(1000 * np.ptp(lengths, axis=0).max()),
        "flips": int(np.sum(dots < 0)),
        "max_step_deg": float(np.degrees(2 * N.arccos(np.clip(np.abs(dots), 0, 1))).max())
        if len(dots) else 0.0,
    }


# ---- CLI: python -m core retarget IN.bvh --out OUT.npz [--map auto|PRESET|MAP.json] --
def cli_arguments(parser):
    parser.add_argument("input", metavar="IN.bvh", help="BVH file (.bvh or .bvh.xz)")
    parser.add_argument("--out", required=True, metavar="OUT.npz", help="motion file to write")
    parser.add_argument("--map", default="auto", metavar="auto|PRESET|MAP.json",
                        help=f"joint map: auto (default: a preset whose names all match, else "
                             f"mapped by names and structure), a preset ({', '.join(PRESETS)}) "
                             "or a JSON file {smpl_joint: source_joint}")
    parser.add_argument("--fps", type=float, default=None,
                        help="resample to this frame rate (default: the file's)")
    parser.add_argument("--unit", default="auto", choices=["auto", *UNITS],
                        help="the file's length unit (default: from the figure's height)")
    parser.add_argument("--up", default="auto", choices=["auto", "Y", "Z"],
                        help="the file's up axis (default: from the head and feet)")


def cli_run(args):
    motion = retarget_bvh(args.input, args.map, args.fps, args.unit, args.up)
    save_npz(motion, args.out)
    print(f"wrote {args.out}: {motion.num_frames} frames at {motion.fps:g} fps "
          f"(mapping {motion.meta['mapping']})")
    return 0
