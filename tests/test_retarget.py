"""Retargeting onto SMPL: exact on synthetic rigs (presets, JSON maps), quality on real clips."""
import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, bandai_files
from core import quat as Q
from core import retarget as R
from core.bvh import Bvh, euler_zxy, local_transforms, motion_to_bvh, read_bvh, save_bvh
from core.errors import MotionError
from core.motion import Motion, load_npz
from core.skeleton import JOINT_INDEX, JOINTS, NUM_JOINTS

I = JOINT_INDEX


def _motion(frames=45, seed=1, still=()):
    """Smooth random local rotations (fixed seed) walking on the ground, lowest toe at 0."""
    rng = np.random.default_rng(seed)
    t = np.arange(frames)[:, None] / 30.0
    axes = rng.normal(size=(NUM_JOINTS, 3))
    ang = rng.uniform(0.2, 1.0, NUM_JOINTS) * np.sin(
        2 * np.pi * rng.uniform(0.3, 1.2, NUM_JOINTS) * t + rng.uniform(0, 6, NUM_JOINTS))
    ang[:, [I[j] for j in still]] = 0.0
    rots = Q.from_axis_angle(np.broadcast_to(axes, (frames, NUM_JOINTS, 3)), ang)
    root = np.stack([0.3 * t[:, 0], -0.8 * t[:, 0], 0.9 + 0.03 * np.sin(6 * t[:, 0])], -1)
    return Motion(30.0, root, rots).grounded()


def _rig(motion, names, cm=False, drop=()):
    """The motion as a BVH of another rig: joints renamed, optionally in centimetres, and
    joints in `drop` removed (their local rotation must be identity: children move up)."""
    b = motion_to_bvh(motion)
    for name in drop:
        k = b.names.index(name)
        kids = np.nonzero(b.parents == k)[0]
        if not len(kids):                  # a dropped leaf leaves its place as an End Site
            b.end_sites = {**b.end_sites, int(b.parents[k]): b.offsets[k].copy()}
        offsets = b.offsets.copy()
        offsets[kids] += offsets[k]
        parents = b.parents.copy()
        parents[kids] = parents[k]
        keep = [j for j in range(len(b.names)) if j != k]
        new = {old: i for i, old in enumerate(keep)}
        start = b.channel_slices()[k]
        cols = [c for c in range(b.frames.shape[1]) if not start <= c < start + 3]
        b = Bvh([b.names[j] for j in keep],
                np.array([-1 if parents[j] < 0 else new[parents[j]] for j in keep]),
                offsets[keep], [b.channels[j] for j in keep], b.frames[:, cols],
                b.frame_time, {new[j]: v for j, v in b.end_sites.items() if j in new})
    b.names = [names[n] for n in b.names]
    if cm:
        b.offsets = b.offsets * 100
        b.end_sites = {j: v * 100 for j, v in b.end_sites.items()}
        b.frames = b.frames.copy()
        b.frames[:, :3] *= 100
    return b


def _write(tmp_path, b, name):
    path = tmp_path / name
    save_bvh(b, path)
    return path


MIXAMO = {j: v for j, v in R.PRESETS["mixamo"].items()}
CMU = {j: (v or j) for j, v in R.PRESETS["cmu"].items()}


def test_mixamo_rig_in_cm_is_reproduced_exactly(tmp_path):
    m = _motion()
    path = _write(tmp_path, _rig(m, MIXAMO, cm=True), "mixamo.bvh")
    out = R.retarget_bvh(path)                       # preset and unit detected
    assert out.meta == {"source_file": "mixamo.bvh", "mapping": "mixamo",
                        "calibration": "rest"}
    np.testing.assert_allclose(out.positions(), m.positions(), atol=1e-4)
    assert Q.angle_between(out.rotations, m.rotations).max() < 1e-4


def test_cmu_rig_without_spine2_interpolates_it(tmp_path):
    m = _motion(still=("spine2",))
    path = _write(tmp_path, _rig(m, CMU, drop=("spine2",)), "cmu.bvh")
    b = read_bvh(path)
    assert "Spine1" in b.names and "spine2" not in b.names and len(b.names) == 21
    out = R.retarget(b)
    assert out.meta["mapping"] == "cmu"
    np.testing.assert_allclose(out.positions(), m.positions(), atol=1e-4)
    # The chest's world orientation is exact; the spine twist is shared by spine2 / spine3.
    g, g0 = out.global_rotations(), m.global_rotations()
    assert Q.angle_between(g[:, I["spine3"]], g0[:, I["spine3"]]).max() < 1e-4
    others = [j for j in range(NUM_JOINTS) if JOINTS[j] not in ("spine2", "spine3")]
    assert Q.angle_between(out.rotations[:, others], m.rotations[:, others]).max() < 1e-4


def test_json_and_dict_maps(tmp_path):
    m = _motion(20)
    names = {j: f"bone_{k:02d}" for k, j in enumerate(JOINTS)}
    path = _write(tmp_path, _rig(m, names), "custom.bvh")
    mapfile = tmp_path / "map.json"
    mapfile.write_text(json.dumps(names))
    a = R.retarget_bvh(path, str(mapfile))
    b = R.retarget_bvh(path, names)
    assert a.meta["mapping"] == "map.json" and b.meta["mapping"] == "custom"
    np.testing.assert_allclose(a.positions(), m.positions(), atol=1e-4)
    np.testing.assert_array_equal(a.rotations, b.rotations)
    # No preset knows these names: the automatic mapping finds every joint by structure.
    auto = R.retarget_bvh(path)
    assert auto.meta["mapping"] == "auto"
    np.testing.assert_array_equal(auto.rotations, a.rotations)


def test_unmapped_joints_are_listed(tmp_path):
    names = dict(MIXAMO, left_wrist="mixamorig:LeftPaw", head="mixamorig:Skull")
    path = _write(tmp_path, _rig(_motion(5), names), "odd.bvh")
    with pytest.raises(MotionError) as e:
        R.retarget_bvh(path, "mixamo")
    msg = str(e.value)
    assert "odd.bvh" in msg and "left_wrist ('mixamorig:LeftHand' not found)" in msg
    assert "head ('mixamorig:Head' not found)" in msg and "right_wrist" not in msg
    with pytest.raises(MotionError, match="unknown mapping 'nope'"):
        R.retarget_bvh(path, "nope")
    bad = tmp_path / "bad.json"
    bad.write_text('{"pelvis": 3}')
    with pytest.raises(MotionError, match="bad.json: JSON map must be"):
        R.retarget_bvh(path, str(bad))
    wrong = tmp_path / "wrong.json"
    wrong.write_text('{"tail": "Hips"}')
    with pytest.raises(MotionError, match="not SMPL joints: tail"):
        R.retarget_bvh(path, str(wrong))


# ---- real Bandai clips ------------------------------------------------------------------
REAL = [(2, "walk", "normal"), (2, "run", "exhausted"), (2, "wave-right-hand", "elderly"),
        (2, "raise-up-both-hands", "feminine"), (2, "walk-turn-left", "youthful"),
        (1, "kick", "normal"), (1, "bow", "proud"), (1, "dance-short", "normal"),
        (1, "walk-back", "tired")]


@pytest.mark.parametrize("ds,content,style", REAL)
def test_real_clip_quality(data_dir, ds, content, style):
    f = bandai_files(ds, content, style)[0]
    b = read_bvh(f)
    m = R.retarget(b)
    assert m.meta == {"source_file": f.name, "mapping": "bandai", "calibration": "preset"}
    assert m.fps == 30.0 and m.num_frames == b.num_frames
    q = R.quality(b, m)
    assert q["bone_deg_worst_bone"] < 3.0            # every limb bone, mean over frames
    assert q["bone_deg_max"] < 3.0
    assert q["toe_diff_m"] < 0.02                    # toes on the floor where the source's are
    assert q["penetration_m"] < 0.02
    assert q["bone_len_mm"] < 1.0
    assert q["flips"] == 0 and q["max_step_deg"] < 90.0
    np.testing.assert_allclose(np.linalg.norm(m.rotations, axis=-1), 1.0, atol=1e-9)
    # The interpolated spine2 lies on the source's Spine -> Chest line.
    _, idx = R.resolve_mapping(b, None)
    src, _ = R.source_joints(b, idx)
    pos = m.positions()
    d_src = src[:, I["spine3"]] - src[:, I["spine1"]]
    for a, c in (("spine1", "spine2"), ("spine2", "spine3")):
        d = pos[:, I[c]] - pos[:, I[a]]
        cos = np.sum(d * d_src, -1) / np.linalg.norm(d, axis=-1) / np.linalg.norm(d_src, axis=-1)
        assert np.degrees(np.arccos(np.clip(cos, -1, 1))).max() < 1.0


def test_real_clip_twist_is_kept(data_dir):
    """Twisting the source forearm about its bone twists the SMPL elbow about its bone."""
    f = bandai_files(2, "wave-left-hand", "normal")[0]
    b = read_bvh(f)
    base = R.retarget(b)
    k = b.names.index("LowerArm_L")
    _, local = local_transforms(b)
    twist = Q.from_axis_angle([1.0, 0, 0], np.radians(30))     # about the bone (local X)
    twisted = Q.mul(local[:, k], np.broadcast_to(twist, (b.num_frames, 4)))
    start = b.channel_slices()[k]
    assert b.channels[k][3:] == ("Zrotation", "Xrotation", "Yrotation")
    b.frames = b.frames.copy()
    b.frames[:, start + 3:start + 6] = euler_zxy(twisted)
    out = R.retarget(b)
    # The SMPL left forearm lies along +X at rest: the same 30 degrees about its bone.
    want = Q.mul(base.rotations[:, I["left_elbow"]], np.broadcast_to(twist, (b.num_frames, 4)))
    assert np.degrees(Q.angle_between(out.rotations[:, I["left_elbow"]], want)).max() < 0.1
    rest = [j for j in range(NUM_JOINTS) if j != I["left_elbow"]]
    assert np.degrees(Q.angle_between(out.rotations[:, rest], base.rotations[:, rest])).max() < 0.1
    np.testing.assert_allclose(out.positions(), base.positions(), atol=1e-4)


def test_real_clip_round_trips_through_our_bvh(data_dir, tmp_path):
    m = R.retarget_bvh(bandai_files(2, "walk-turn-right")[0])
    from core.bvh import write_bvh
    path = tmp_path / "out.bvh"
    write_bvh(m, path)
    back = R.retarget_bvh(path)
    assert back.meta["mapping"] == "smpl"
    assert np.linalg.norm(back.positions() - m.positions(), axis=-1).max() < 2e-3
    assert np.degrees(Q.angle_between(back.rotations, m.rotations)).max() < 0.01


def test_resample_and_wrong_preset(data_dir):
    f = bandai_files(2, "run")[0]
    b = read_bvh(f)
    m = R.retarget(b, fps=20)
    assert m.fps == 20.0 and m.num_frames == (b.num_frames - 1) * 2 // 3 + 1
    with pytest.raises(MotionError) as e:
        R.retarget(b, "mixamo")
    assert f.name in str(e.value) and "left_hip ('mixamorig:LeftUpLeg' not found)" in str(e.value)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "core", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)


def test_cli_retarget(data_dir, tmp_path):
    out = tmp_path / "walk.npz"
    r = _cli("retarget", bandai_files(2, "walk")[0], "--out", out, "--map", "bandai",
             "--fps", "30")
    assert r.returncode == 0, r.stderr
    m = load_npz(out)
    assert m.meta["mapping"] == "bandai" and m.fps == 30.0


@pytest.mark.parametrize("case", ["truncated", "unknown_map"])
def test_cli_retarget_bad_input_writes_nothing(data_dir, tmp_path, case):
    src = bandai_files(2, "walk")[0]
    args = [src, "--map", "nope"]
    if case == "truncated":
        import lzma
        text = lzma.open(src, "rt").read()
        src = tmp_path / "cut.bvh"
        src.write_text(text[:len(text) - 500])
        args = [src]
    out = tmp_path / "never.npz"
    r = _cli("retarget", *args, "--out", out)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ")
    assert (src.name in lines[0]) if case == "truncated" else "nope" in lines[0]
    assert not out.exists() and list(tmp_path.glob("never*")) == []


def test_coincident_source_joints_are_refused(tmp_path):
    m = _motion(5)
    names = dict(MIXAMO)
    b = _rig(m, names)
    b.offsets = b.offsets.copy()
    b.offsets[b.names.index("mixamorig:LeftHand")] = 0.0       # wrist on the elbow
    path = _write(tmp_path, b, "flat.bvh")
    with pytest.raises(MotionError, match="flat.bvh: frame 0: source joints for left_elbow "
                                          "and left_wrist are at the same place"):
        R.retarget_bvh(path)


def test_zero_length_source_bones_are_interpolated(tmp_path):
    """CMU files put Neck and LeftShoulder at their parent's place: those joints are
    interpolated instead of refused, and every other bone still points along its source."""
    m = _motion(still=("left_collar", "right_collar", "neck"))
    b = _rig(m, CMU)
    b.offsets = b.offsets.copy()
    for j in ("left_collar", "right_collar", "neck"):
        k = b.names.index(CMU[j])
        kids = np.nonzero(b.parents == k)[0]
        b.offsets[kids] += b.offsets[k]          # same world joints, zero-length bone
        b.offsets[k] = 0.0
    path = _write(tmp_path, b, "cmu_zero.bvh")
    out = R.retarget_bvh(path, mapping="cmu")
    q = R.quality(read_bvh(path), out, mapping="cmu")
    assert q["bone_deg"] < 1e-3 and q["flips"] == 0


def test_ntsc_frame_rate_is_kept(tmp_path):
    b = _rig(_motion(12), MIXAMO)
    b.frame_time = 1001 / 30000
    assert abs(R.retarget_bvh(_write(tmp_path, b, "ntsc.bvh")).fps - 29.97) < 1e-3
    b.frame_time = 0.0333333                   # a rounded 30 fps is still 30
    assert R.retarget_bvh(_write(tmp_path, b, "thirty.bvh")).fps == 30.0


def test_joint_names_with_spaces(tmp_path):
    names = {k: v.replace("mixamorig:Left", "Left ").replace("mixamorig:Right", "Right ")
             .replace("mixamorig:", "") for k, v in MIXAMO.items() if v}
    b = _rig(_motion(6), {**{j: j for j in JOINTS}, **names})
    path = _write(tmp_path, b, "spaces.bvh")
    assert "JOINT Left UpLeg" in path.read_text()
    mapping = tmp_path / "map.json"
    mapping.write_text(json.dumps(names))       # the user's map may keep the spaces
    out = R.retarget_bvh(path, mapping=str(mapping))
    assert out.num_frames == 6
    assert "Left_UpLeg" in read_bvh(path).names


def test_up_axis_from_the_rest_pose_when_a_clip_starts_lying_down(tmp_path):
    from core.bvh import detect_up
    m = _motion(20)
    m.rotations[:10, 0] = Q.from_axis_angle([1.0, 0.0, 0.0], np.full(10, np.pi / 2 * 0.9))
    b = motion_to_bvh(m)                         # Y up, T-pose rest
    assert detect_up(read_bvh(_write(tmp_path, b, "lying.bvh"))) == "Y"


def test_euler_at_gimbal_lock_round_trips():
    q = Q.mul(Q.from_axis_angle([0, 0, 1], np.radians(30)), Q.from_axis_angle([1, 0, 0],
                                                                           np.radians(90)))
    z, x, y = np.radians(euler_zxy(q))
    back = Q.mul(Q.mul(Q.from_axis_angle([0, 0, 1], z), Q.from_axis_angle([1, 0, 0], x)),
                 Q.from_axis_angle([0, 1, 0], y))
    assert np.degrees(Q.angle_between(q, back)) < 1e-6
