"""Automatic mapping (--map auto): rigs of other kinds, built by the tests from a known SMPL
motion, retarget to the same world motion; non-humanoids are refused naming the chains."""
import json

import numpy as np
import pytest

from core import quat as Q
from core import retarget as R
from core.bvh import Bvh, euler_zxy, local_transforms, read_bvh
from core.errors import MotionError
from core.rigmap import auto_map, classify, words
from core.skeleton import JOINT_INDEX, JOINTS, PARENTS
from test_retarget import _cli, _motion, _rig, _write

I = JOINT_INDEX
CM = 0.01


def _sided(centre, pattern):
    out = dict(centre)
    for side, tag in (("left_", "Left"), ("right_", "Right")):
        for limb, name in pattern(tag).items():
            out[side + limb] = name
    return out


def _err(out, m):
    """Mean and worst joint position error (m) between two motions."""
    d = np.linalg.norm(out.positions() - m.positions(), axis=-1)
    return d.mean(), d.max()


def _mapped(b, mapping="auto"):
    name, idx = R.resolve_mapping(R.with_tips(b), mapping)
    names = R.with_tips(b).names
    return name, {j: (None if i is None else names[i]) for j, i in idx.items()}


# ---- the two failures ------------------------------------------------------------
ONE_SPINE = _sided({"pelvis": "Hips", "spine3": "Spine", "head": "Head"}, lambda s: {
    "hip": f"{s}UpLeg", "knee": f"{s}Leg", "ankle": f"{s}Foot", "foot": f"{s}ToeBase",
    "collar": f"{s}Shoulder", "shoulder": f"{s}Arm", "elbow": f"{s}ForeArm",
    "wrist": f"{s}Hand"})


def test_one_spine_rig_without_neck_or_prefix(tmp_path):
    """Mixamo names without `mixamorig:`, one spine bone carrying arms and head: the mixamo
    preset refuses it (as before); auto maps it and interpolates spine1, spine2, neck."""
    m = _motion(still=("spine1", "spine2", "neck"))
    path = _write(tmp_path, _rig(m, {**{j: j for j in JOINTS}, **ONE_SPINE},
                                 drop=("spine1", "spine2", "neck")), "one_spine.bvh")
    b = read_bvh(path)
    assert len(b.names) == 19 and "Spine1" not in b.names and "Neck" not in b.names
    with pytest.raises(MotionError, match=r"mapping 'mixamo': spine2 \('mixamorig:Spine1' not "
                                          r"found\)"):
        R.retarget(b, "mixamo")
    name, got = _mapped(b)
    assert name == "auto"
    assert got == {**{j: ONE_SPINE.get(j) for j in JOINTS}}
    out = R.retarget(b)                              # auto is the default
    assert out.meta["mapping"] == "auto" and out.meta["calibration"] == "rest"
    mean, worst = _err(out, m)
    assert mean < 0.02 and worst < 0.05, (mean, worst)
    exact = [I[j] for j in JOINTS if j not in ("spine1", "spine2", "neck")]
    d = np.linalg.norm(out.positions()[:, exact] - m.positions()[:, exact], axis=-1)
    assert d.max() < 0.02                            # the joints the rig has: within 2 cm


BIOVISION = _sided({"pelvis": "Hips", "spine1": "Chest", "spine3": "Chest2", "neck": "Neck",
                    "head": "Head"}, lambda s: {
    "hip": f"{s}Hip", "knee": f"{s}Knee", "ankle": f"{s}Ankle", "collar": f"{s}Collar",
    "shoulder": f"{s}Shoulder", "elbow": f"{s}Elbow", "wrist": f"{s}Wrist"})


@pytest.mark.parametrize("end_sites", [True, False])
def test_biovision_names_in_centimetres(tmp_path, end_sites):
    """Classic Biovision names (Shoulder = the upper arm, no toe joint), Y up, centimetres:
    every joint found by name and place; the toe is the ankle's End Site, else extrapolated."""
    m = _motion(still=("spine2", "left_foot", "right_foot"))
    b = _rig(m, {**{j: j for j in JOINTS}, **BIOVISION}, cm=True,
             drop=("spine2", "left_foot", "right_foot"))
    if not end_sites:
        b.end_sites = {j: v for j, v in b.end_sites.items() if "Ankle" not in b.names[j]}
    path = _write(tmp_path, b, "biovision.bvh")
    b = read_bvh(path)
    assert sorted(set(BIOVISION.values()) - set(b.names)) == []
    with pytest.raises(MotionError, match="mixamorig:"):
        R.retarget(b, "mixamo")
    name, got = _mapped(b)
    assert {j: v for j, v in got.items() if j not in ("left_foot", "right_foot")} == \
        {j: BIOVISION.get(j) for j in JOINTS if j not in ("left_foot", "right_foot")}
    assert got["left_foot"] == ("LeftAnkle__tip" if end_sites else None)
    out = R.retarget(b)
    mean, worst = _err(out, m)
    assert mean < 0.02 and worst < 0.05, (mean, worst)
    toes = [I["left_foot"], I["right_foot"]]
    d = np.linalg.norm(out.positions()[:, toes] - m.positions()[:, toes], axis=-1)
    assert d.max() < 0.01


# ---- other rigs: extras ignored, other axes and units, A-pose ------------------------------
UE = _sided({"pelvis": "pelvis", "spine1": "spine_01", "spine2": "spine_02",
             "spine3": "spine_03", "neck": "neck_01", "head": "head"}, lambda s: {
    k: f"{v}_{s[0].lower()}" for k, v in (
        ("hip", "thigh"), ("knee", "calf"), ("ankle", "foot"), ("foot", "ball"),
        ("collar", "clavicle"), ("shoulder", "upperarm"), ("elbow", "lowerarm"),
        ("wrist", "hand"))})


def _add(b, name, parent, offset, rng):
    """A joint appended under `parent` with seeded random rotations (a helper the mapping
    must ignore; appended joints keep every other joint's frame columns)."""
    k = b.names.index(parent)
    angles = rng.uniform(-40, 40, size=(b.num_frames, 3))
    return Bvh(b.names + [name], np.append(b.parents, k), np.vstack([b.offsets, offset]),
               b.channels + [("Zrotation", "Xrotation", "Yrotation")],
               np.hstack([b.frames, angles]), b.frame_time, dict(b.end_sites), b.path)


def _turn_file(b, q):
    """The same figure with the file's frame turned by q (Y up -> Z up: offsets, root,
    every local rotation conjugated)."""
    _, local = local_transforms(b)
    out = Bvh(b.names, b.parents, Q.rotate(q, b.offsets), b.channels, b.frames.copy(),
              b.frame_time, {j: Q.rotate(q, v) for j, v in b.end_sites.items()}, b.path)
    qs = np.broadcast_to(q, local.shape)
    turned = Q.mul(Q.mul(qs, local), Q.conj(qs))
    for j, start in enumerate(b.channel_slices()):
        ch = b.channels[j]
        rot = start + (3 if ch[0].endswith("position") else 0)
        assert ch[-3:] == ("Zrotation", "Xrotation", "Yrotation")
        out.frames[:, rot:rot + 3] = euler_zxy(turned[:, j])
        if ch[0].endswith("position"):
            out.frames[:, start:start + 3] = Q.rotate(q, b.frames[:, start:start + 3])
    return out


def test_unreal_names_z_up_cm_with_fingers_twist_and_ik_bones():
    m = _motion()
    b = _rig(m, {**{j: j for j in JOINTS}, **UE}, cm=True)
    b = _turn_file(b, Q.from_axis_angle([1.0, 0, 0], np.pi / 2))      # UE: Z up
    rng = np.random.default_rng(3)
    for s, x in (("l", 1), ("r", -1)):
        b = _add(b, f"upperarm_twist_01_{s}", f"upperarm_{s}", [x * 12, 0, 0], rng)
        b = _add(b, f"lowerarm_twist_01_{s}", f"lowerarm_{s}", [x * 12, 0, 0], rng)
        for f, y in (("index", -2), ("middle", 0), ("ring", 2)):
            b = _add(b, f"{f}_01_{s}", f"hand_{s}", [x * 9, y, 0], rng)
            b = _add(b, f"{f}_02_{s}", f"{f}_01_{s}", [x * 4, 0, 0], rng)
        b = _add(b, f"thumb_01_{s}", f"hand_{s}", [x * 3, -3, -1], rng)
        b = _add(b, f"ik_foot_{s}", "pelvis", [x * 9, 0, -90], rng)
        b = _add(b, f"eye_{s}", "head", [x * 3, -8, 6], rng)
    assert len(b.names) == 22 + 2 * 11
    name, got = _mapped(b)
    assert got == {j: UE[j] for j in JOINTS}
    out = R.retarget(b)
    assert out.meta["mapping"] == "auto"
    mean, worst = _err(out, m)
    assert worst < 1e-3, worst                        # every joint present: exact
    assert np.degrees(Q.angle_between(out.rotations, m.rotations)).max() < 0.1


CC = _sided({"pelvis": "CC_Base_Hip", "spine1": "CC_Base_Waist", "spine2": "CC_Base_Spine01",
             "spine3": "CC_Base_Spine02", "neck": "CC_Base_NeckTwist01",
             "head": "CC_Base_Head"}, lambda s: {
    k: f"CC_Base_{s[0]}_{v}" for k, v in (
        ("hip", "Thigh"), ("knee", "Calf"), ("ankle", "Foot"), ("foot", "ToeBase"),
        ("collar", "Clavicle"), ("shoulder", "Upperarm"), ("elbow", "Forearm"),
        ("wrist", "Hand"))})


def _apose(m, degrees=45.0):
    """The same world motion on a rest pose with the arms lowered `degrees` at the shoulders
    (the rest offsets below each shoulder turned; rotations rebased onto that rest)."""
    out = m.copy()
    for side, sign in (("left_", 1.0), ("right_", -1.0)):
        a = Q.from_axis_angle([0.0, 1.0, 0.0], sign * np.radians(degrees))
        s = I[side + "shoulder"]
        below = [I[side + j] for j in ("elbow", "wrist")]
        out.offsets[below] = Q.rotate(a, out.offsets[below])
        out.rotations[:, s] = Q.mul(m.rotations[:, s], Q.conj(a))
        for j in below:
            out.rotations[:, j] = Q.mul(Q.mul(a, m.rotations[:, j]), Q.conj(a))
    np.testing.assert_allclose(out.positions(), m.positions(), atol=1e-9)
    return out


def test_a_pose_rig_with_character_creator_names():
    m = _motion()
    a = _apose(m)
    b = _rig(a, {**{j: j for j in JOINTS}, **CC})
    name, got = _mapped(b)
    assert got == {j: CC[j] for j in JOINTS}         # NeckTwist01 carries the head: kept
    out = R.retarget(b)
    assert out.meta["calibration"] == "rest"
    mean, worst = _err(out, m)
    assert worst < 1e-3, worst
    # The A-pose rest turned onto the T-pose: the arms' twist is the source's, exactly.
    assert np.degrees(Q.angle_between(out.rotations, m.rotations)).max() < 0.1


def test_words_and_sides():
    assert words("mixamorig:LeftUpLeg") == (1, "upleg")
    assert words("thigh_l") == (1, "thigh") and words("DEF-shin.R.001") == (-1, "shin001")
    assert words("l_elbow")[0] == 1 and words("LfHip")[0] == 1 and words("Hand.L")[0] == 1
    assert words("CC_Base_R_Forearm") == (-1, "forearm")
    assert classify("LeftShoulder")[1] == "shoulder?"           # collar or upper arm: by place
    assert classify("LeftForeArm")[1] == "elbow"                # 'ear' is no helper here
    assert classify("upperarm_twist_01_l")[2] and classify("LeftHandIndex1")[2]
    assert classify("HeadTop_End")[2] and not classify("Head")[2]


def test_sides_come_from_the_toes_not_the_names():
    """Names that say Left on the character's right: the toes tell which side is which."""
    m = _motion(10)
    swapped = {j: j.replace("left_", "R_").replace("right_", "L_") for j in JOINTS}
    b = _rig(m, swapped)
    name, got = _mapped(b)
    assert got["left_knee"] == "R_knee" and got["right_wrist"] == "L_wrist"


# ---- bad input ------------------------------------------------------------------------
def _skeleton(joints):
    """(names, parents, rest) from [(name, parent name or None, offset)], Z up, metres."""
    names = [n for n, _, _ in joints]
    parents = [-1 if p is None else names.index(p) for _, p, _ in joints]
    rest = np.zeros((len(joints), 3))
    for k, (_, p, off) in enumerate(joints):
        rest[k] = (rest[names.index(p)] if p else 0) + np.asarray(off, float)
    return names, parents, rest


def _snake():
    return _skeleton([("body_00", None, (0, 0, 0.1))] +
                     [(f"body_{k:02d}", f"body_{k - 1:02d}", (0, -0.2, 0)) for k in range(1, 12)])


def _quadruped():
    j = [("root", None, (0, 0, 0.8)), ("spine_01", "root", (0, -0.3, 0)),
         ("spine_02", "spine_01", (0, -0.3, 0)), ("neck", "spine_02", (0, -0.2, 0.2)),
         ("head", "neck", (0, -0.2, 0.1)), ("tail", "root", (0, 0.3, 0))]
    for s, x in (("l", 0.15), ("r", -0.15)):
        for top, name in (("root", "back"), ("spine_02", "front")):
            j += [(f"{name}_thigh_{s}", top, (x, 0, -0.05)),
                  (f"{name}_knee_{s}", f"{name}_thigh_{s}", (0, 0, -0.35)),
                  (f"{name}_foot_{s}", f"{name}_knee_{s}", (0, 0, -0.38))]
    return _skeleton(j)


def _one_arm():
    from core.skeleton import rest_positions
    keep = [j for j in JOINTS if not j.startswith("right_") or "arm" in j or j[6:] in (
        "hip", "knee", "ankle", "foot")]
    rest = rest_positions()
    return keep, [-1 if PARENTS[I[j]] < 0 else keep.index(JOINTS[PARENTS[I[j]]]) for j in keep], \
        rest[[I[j] for j in keep]]


@pytest.mark.parametrize("kind,words_", [
    ("snake", ["two leg chains"]),
    ("quadruped", ["upright spine", "not a standing humanoid", "legs: back_thigh_l"]),
    ("one_arm", ["right arm", "found", "left arm: left_collar > left_shoulder"]),
])
def test_non_humanoids_are_refused_naming_the_chains(kind, words_):
    names, parents, rest = {"snake": _snake, "quadruped": _quadruped, "one_arm": _one_arm}[kind]()
    with pytest.raises(MotionError) as e:
        auto_map(names, parents, rest)
    msg = str(e.value)
    assert msg.startswith("cannot map the skeleton automatically") and "JSON map" in msg
    for w in words_:
        assert w in msg, msg
    assert "\n" not in msg


def test_cli_auto_refuses_a_snake_with_one_line(tmp_path):
    names, parents, rest = _snake()
    offsets = rest.copy()
    offsets[1:] -= rest[parents[1:]]
    b = Bvh(names, np.array(parents), offsets,
            [("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")] +
            [("Zrotation", "Xrotation", "Yrotation")] * (len(names) - 1),
            np.zeros((3, 3 + 3 * len(names))), 1 / 30, {}, "snake.bvh")
    src = _write(tmp_path, b, "snake.bvh")
    out = tmp_path / "never.npz"
    r = _cli("retarget", src, "--out", out, "--map", "auto")
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "snake.bvh" in lines[0]
    assert "two leg chains" in lines[0] and not out.exists()


def test_json_map_with_missing_bones_names_them(tmp_path):
    m = _motion(5)
    b = _rig(m, {**{j: j for j in JOINTS}, **UE})
    path = _write(tmp_path, b, "ue.bvh")
    bad = tmp_path / "map.json"
    bad.write_text(json.dumps({**UE, "left_elbow": "forearm_l", "head": "skull"}))
    with pytest.raises(MotionError) as e:
        R.retarget_bvh(path, str(bad))
    msg = str(e.value)
    assert "left_elbow ('forearm_l' not found)" in msg and "head ('skull' not found)" in msg
