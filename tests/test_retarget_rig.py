"""SMPL motion onto other armatures (core.rigapply), checked by an independent forward
kinematics written as Blender composes pose matrices (parent pose @ parent rest^-1 @ rest @
basis), and an animated armature read back onto SMPL."""
import numpy as np
import pytest

from core import quat as Q
from core import rigapply as RA
from core.errors import MotionError
from core.retarget import PRESETS
from core.skeleton import JOINT_INDEX, JOINTS, PARENTS, TOES, children, rest_positions
from test_retarget import _motion
from test_retarget_auto import CC, UE

I = JOINT_INDEX
_MAIN = {"pelvis": "spine1", "spine3": "neck"}


def make_rig(names, apose=0.0, rolls=0, y_up=False, unit=1.0, extras=True, height=1.0):
    """An armature as Blender stores it, from the SMPL rest: heads at the joints, tails at
    the main child, Y along each bone with a seeded random roll; optionally arms lowered
    `apose` degrees, Y-up data, another unit, a root bone and twist/finger bones."""
    rest = rest_positions() * height
    for side, sign in (("left_", 1.0), ("right_", -1.0)):
        a = Q.from_axis_angle([0.0, 1.0, 0.0], sign * np.radians(apose))
        s = rest[I[side + "shoulder"]]
        for j in ("elbow", "wrist"):
            rest[I[side + j]] = s + Q.rotate(a, rest[I[side + j]] - s)
    bones, parents, heads, tails = [], [], [], []

    def add(name, parent, head, tail):
        bones.append(name)
        parents.append(-1 if parent is None else bones.index(parent))
        heads.append(head)
        tails.append(tail)

    if extras:
        add("root", None, np.zeros(3), np.array([0.0, 0.2, 0.0]))
    for j, joint in enumerate(JOINTS):
        kids = children(j)
        if kids:
            tail = rest[I[_MAIN[joint]]] if joint in _MAIN else rest[kids[0]]
        else:
            d = rest[j] - rest[PARENTS[j]]
            tail = rest[j] + (np.array([0, 0, 0.15]) if joint == "head" else 0.4 * d)
        parent = names[JOINTS[PARENTS[j]]] if PARENTS[j] >= 0 else ("root" if extras else None)
        add(names[joint], parent, rest[j], tail)
    if extras:
        for s in ("l", "r"):
            arm = names[("left_" if s == "l" else "right_") + "shoulder"]
            hand = names[("left_" if s == "l" else "right_") + "wrist"]
            h = heads[bones.index(arm)]
            add(f"upperarm_twist_01_{s}", arm, h, h + 0.5 * (tails[bones.index(arm)] - h))
            h = heads[bones.index(hand)]
            d = tails[bones.index(hand)] - h
            for f, y in (("index", -0.02), ("middle", 0.0), ("ring", 0.02)):
                add(f"{f}_01_{s}", hand, h + d + [0, y, 0], h + 1.5 * d + [0, y, 0])
    heads, tails = np.array(heads), np.array(tails)
    rng = np.random.default_rng(rolls)
    rots = []
    for h, t in zip(heads, tails):
        r = Q.between(np.array([0.0, 1.0, 0.0]), t - h)
        roll = rng.uniform(-np.pi, np.pi) if rolls else 0.0
        rots.append(Q.mul(r, Q.from_axis_angle([0.0, 1.0, 0.0], roll)))
    rots = np.array(rots)
    if y_up:                                     # the data turned so +Z becomes +Y
        t = Q.from_axis_angle([1.0, 0.0, 0.0], -np.pi / 2)
        heads, tails = Q.rotate(t, heads), Q.rotate(t, tails)
        rots = Q.mul(np.broadcast_to(t, rots.shape), rots)
    return RA.Rig(bones, np.array(parents), heads * unit, tails * unit, rots, "test_rig")


def blender_fk(rig, pose):
    """Pose heads (T, B, 3) and rotations (T, B, 4) as Blender computes them from the
    basis rotations and the root bone's location."""
    def m4(q, t):
        m = np.tile(np.eye(4), q.shape[:-1] + (1, 1))
        m[..., :3, :3] = Q.to_matrix(q)
        m[..., :3, 3] = t
        return m

    T, B = pose.basis.shape[:2]
    rest = m4(rig.rotations, rig.heads)
    out = np.empty((T, B, 4, 4))
    for b in range(B):
        loc = pose.location if b == pose.root else np.zeros((T, 3))
        basis = m4(pose.basis[:, b], loc)
        p = rig.parents[b]
        if p < 0:
            out[:, b] = rest[b] @ basis
        else:
            out[:, b] = out[:, p] @ np.linalg.inv(rest[p]) @ rest[b] @ basis
    return out[..., :3, 3], Q.from_matrix(out[..., :3, :3])


MIXAMO = {j: v for j, v in PRESETS["mixamo"].items()}
ARP = {"pelvis": "root.x", "spine1": "spine_01.x", "spine2": "spine_02.x",
       "spine3": "spine_03.x", "neck": "neck.x", "head": "head.x",
       **{f"{side}_{k}": f"{v}.{side[0]}" for side in ("left", "right") for k, v in (
           ("hip", "thigh"), ("knee", "leg"), ("ankle", "foot"), ("foot", "toes_01"),
           ("collar", "shoulder"), ("shoulder", "arm"), ("elbow", "forearm"),
           ("wrist", "hand"))}}
SMPLX = {j: j for j in JOINTS}                   # SMPL-X: the SMPL names plus more bones
RIGS = {
    "mixamo_cm_y_up": dict(names=MIXAMO, y_up=True, unit=100.0, extras=False),
    "ue5_a_pose_rolls": dict(names=UE, apose=45.0, rolls=7),
    "cc_tall_rolls": dict(names=CC, rolls=3, height=1.2),
    "auto_rig_pro": dict(names=ARP, rolls=11),
    "smplx_extras": dict(names=SMPLX, extras=True),
}


@pytest.mark.parametrize("kind", sorted(RIGS))
def test_apply_follows_every_smpl_bone_and_keeps_toes_on_the_floor(kind):
    m = _motion(60)
    rig = make_rig(**RIGS[kind])
    pose = RA.apply_motion(m, rig, "auto")
    names = RIGS[kind]["names"]
    assert pose.mapping == {j: names[j] for j in JOINTS}
    heads, _ = blender_fk(rig, pose)
    np.testing.assert_allclose(heads, pose.heads, atol=1e-6 * RIGS[kind].get("unit", 1.0))
    err = RA.direction_errors(m, rig, RA.RigPose(**{**pose.__dict__, "heads": heads}))
    assert np.nanmax(err) < 1e-4, np.nanmax(err)
    # Toes on the floor where the SMPL toes are (SMPL metres scaled to the rig).
    C = RA.contract_frame(rig, {j: rig.names.index(n) for j, n in pose.mapping.items()})
    up = Q.rotate(C, np.array([0.0, 0.0, 1.0]))
    toes = np.stack([heads[:, rig.names.index(names[JOINTS[t]])] @ up for t in TOES], -1)
    smpl = pose.scale * m.positions()[:, list(TOES), 2]
    contact = smpl < pose.scale * 0.02
    assert contact.any()
    assert np.abs(toes - smpl)[contact].max() < 0.02 * pose.scale
    # No flips: every basis quaternion stays in one hemisphere from frame to frame.
    assert (np.sum(pose.basis[1:] * pose.basis[:-1], -1) > 0).all()
    assert set(pose.keyed) >= {rig.names.index(n) for n in pose.mapping.values()}


@pytest.mark.parametrize("kind", sorted(RIGS))
def test_animated_rig_reads_back_onto_smpl(kind):
    """The rig animated by apply_motion, read as a scene armature would be (posed heads and
    rotations): the same world motion within 2 cm mean joint error."""
    m = _motion(40)
    rig = make_rig(**RIGS[kind])
    pose = RA.apply_motion(m, rig, "auto")
    heads, rots = blender_fk(rig, pose)
    back = RA.pose_to_smpl(rig, heads, rots, 30.0)
    assert back.meta["mapping"] in ("auto", "mixamo", "smpl") and back.num_frames == 40
    d = np.linalg.norm(back.positions() - m.positions(), axis=-1)
    assert d.mean() < 0.02, d.mean()              # the root is scaled back by leg length


def test_bad_targets_are_refused_naming_what_is_missing():
    rig = make_rig(UE, extras=False)
    keep = [b for b, n in enumerate(rig.names) if not n.endswith("_r") or "thigh" in n or
            "calf" in n or "foot" in n or "ball" in n]
    remap = {b: k for k, b in enumerate(keep)}
    one_arm = RA.Rig([rig.names[b] for b in keep],
                     np.array([-1 if rig.parents[b] < 0 else remap[rig.parents[b]] for b in keep]),
                     rig.heads[keep], rig.tails[keep], rig.rotations[keep])
    with pytest.raises(MotionError, match="not found: right arm"):
        RA.apply_motion(_motion(3), one_arm)
    with pytest.raises(MotionError, match=r"left_elbow \('forearm_l' not found\)"):
        RA.apply_motion(_motion(3), rig, {**UE, "left_elbow": "forearm_l"})


def test_cli_export_npz_bvh_fbx_glb_and_onto_a_rig(tmp_path):
    """`python -m core export`: .npz / .bvh without bpy; .fbx / .glb through Blender's
    exporters (this venv's Python has bpy), also with --rig (an FBX rig, the motion applied)."""
    from core.bvh import read_bvh
    from core.motion import load_npz, save_npz
    from test_retarget import _cli
    m = _motion(20)
    src = tmp_path / "in.npz"
    save_npz(m, src)
    import importlib.util
    if importlib.util.find_spec("bpy") is None:
        pytest.skip("this Python has no bpy (run `make setup`)")
    for name in ("out.npz", "out.bvh", "smpl.fbx", "smpl.glb"):
        r = _cli("export", src, "--out", tmp_path / name)
        assert r.returncode == 0, r.stderr[-2000:]
        assert (tmp_path / name).stat().st_size > 1000
    np.testing.assert_allclose(load_npz(tmp_path / "out.npz").positions(), m.positions(),
                               atol=1e-6)
    assert read_bvh(tmp_path / "out.bvh").num_frames == 20
    r = _cli("export", src, "--out", tmp_path / "rig.glb", "--rig", tmp_path / "smpl.fbx")
    assert r.returncode == 0, r.stderr[-2000:]
    assert "on smpl.fbx" in r.stdout and (tmp_path / "rig.glb").stat().st_size > 1000
    assert not list(tmp_path.glob("*.tmp*"))


@pytest.mark.parametrize("args,word", [
    (["--out", "x.abc"], "export writes .npz, .bvh, .fbx, .glb"),
    (["--out", "x.npz", "--rig", "rig.fbx"], "--rig exports the rig itself"),
    (["--out", "x.fbx", "--rig", "missing.fbx"], "missing.fbx: not found"),
])
def test_cli_export_bad_input_is_one_line(tmp_path, args, word):
    from core.motion import save_npz
    from test_retarget import _cli
    src = tmp_path / "in.npz"
    save_npz(_motion(3), src)
    args = [str(tmp_path / a) if a.endswith((".abc", ".npz", ".fbx")) else a for a in args]
    before = sorted(p.name for p in tmp_path.iterdir())
    r = _cli("export", src, *args)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and word in lines[0], lines
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_rigify_org_view_relinks_org_bones_through_controls():
    """ORG bones that hang from controls get the meta-rig's parent back: the ORG bone whose
    tail is at their head."""
    names = ["root", "torso", "ORG-spine", "spine_fk.001", "ORG-spine.001", "ORG-thigh.L"]
    parents = np.array([-1, 0, 1, 1, 3, 2])
    heads = np.array([[0, 0, 0], [0, 0, 1], [0, 0, 1], [0, 0, 1.2], [0, 0, 1.2],
                      [0.1, 0, 1]], float)
    tails = np.array([[0, 0.2, 0], [0, 0.3, 1], [0, 0, 1.2], [0, 0, 1.4], [0, 0, 1.4],
                      [0.1, 0, 0.5]], float)
    rig = RA.Rig(names, parents, heads, tails, np.tile(Q.IDENTITY, (6, 1)), "rig")
    view, org = RA.org_view(rig)
    assert view.names == ["ORG-spine", "ORG-spine.001", "ORG-thigh.L"]
    assert view.parents.tolist() == [-1, 0, 0] and org == [2, 4, 5]
    links = [RA.Link() for _ in names]
    assert RA._fk_control(rig, links, "ORG-spine.001") == 3          # spine_fk.001


def test_rigify_modes_refuse_a_rig_that_is_not_generated():
    rig = make_rig(UE, rolls=1)
    with pytest.raises(MotionError, match="no generated Rigify rig"):
        RA.apply_rigify(_motion(), rig, [RA.Link()] * len(rig.names), "FK")
    with pytest.raises(MotionError, match="Rigify mode 'IK'"):
        RA.apply_rigify(_motion(), rig, [RA.Link()] * len(rig.names), "IK")
