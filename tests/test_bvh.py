"""BVH reading (any hierarchy, channel order, unit, up axis), writing, errors and the CLI."""
import lzma
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, bandai_files
from core import quat as Q
from core.bvh import bvh_world, parse_bvh, read_bvh, write_bvh
from core.errors import MotionError
from core.motion import Motion, rest_motion, save_npz
from core.skeleton import JOINT_INDEX, JOINTS, NUM_JOINTS

# A small Y-up, centimetre skeleton: comments, tabs, an End Site, 6- and 3-channel joints.
SMALL = """HIERARCHY
# a comment line
ROOT Hips
{
\tOFFSET 0 90 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT LeftUpLeg   // trailing comment
\t{
\t\tOFFSET 10 0 0
\t\tCHANNELS 3 Xrotation Yrotation Zrotation
\t\tJOINT LeftFoot
\t\t{
\t\t\tOFFSET 0 -80 0
\t\t\tCHANNELS 3 Yrotation Xrotation Zrotation
\t\t\tEnd Site
\t\t\t{
\t\t\t\tOFFSET 0 0 15
\t\t\t}
\t\t}
\t}
\tJOINT Head
\t{
\t\tOFFSET 0 70 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t}
}
MOTION
Frames: 2
Frame Time: 0.0333333
1 90 2 0 0 0 0 0 0 0 0 0 0 0 0
0 90 0 10 20 30 90 0 0 0 90 0 5 6 7
"""


def _rot(axis, deg):
    return Q.from_axis_angle(np.eye(3)["XYZ".index(axis)], np.radians(deg))


def test_parse_small_hierarchy_and_channels():
    b = parse_bvh(SMALL, "small.bvh")
    assert b.names == ["Hips", "LeftUpLeg", "LeftFoot", "Head"]
    assert b.parents.tolist() == [-1, 0, 1, 0]
    assert b.channels[1] == ("Xrotation", "Yrotation", "Zrotation")
    assert b.channels[2] == ("Yrotation", "Xrotation", "Zrotation")
    assert b.frames.shape == (2, 15)
    np.testing.assert_allclose(b.end_sites[2], [0, 0, 15])
    assert b.frame_time == pytest.approx(0.0333333)


def test_channel_order_is_applied_as_listed():
    # Frame 1: the foot joint's rotation Y=90 then X=0 then Z=0 about its own listed order;
    # the leg joint X=90. World rotation of the foot = Rroot * Rleg * Rfoot.
    b = parse_bvh(SMALL, "small.bvh")
    pos, rot = bvh_world(b, unit="cm", up="Y")
    root = Q.mul(Q.mul(_rot("Z", 10), _rot("X", 20)), _rot("Y", 30))
    leg = _rot("X", 90)
    foot = Q.mul(Q.mul(_rot("Y", 0), _rot("X", 90)), _rot("Z", 0))
    c = _rot("X", 90)                                 # Y up -> Z up
    want = Q.mul(c, Q.mul(Q.mul(root, leg), foot))
    assert Q.angle_between(rot[1, 2], want) < 1e-9
    # The foot's position: root at (0, 90, 0) cm, leg offset rotated by the root.
    p_leg = np.array([0, 90, 0]) + Q.rotate(root, np.array([10.0, 0, 0]))
    p_foot = p_leg + Q.rotate(Q.mul(root, leg), np.array([0, -80.0, 0]))
    np.testing.assert_allclose(pos[1, 2], Q.rotate(c, p_foot) / 100, atol=1e-12)


def test_crlf_tabs_xz_and_plain_read_the_same(tmp_path):
    plain = tmp_path / "a.bvh"
    plain.write_text(SMALL)
    crlf = tmp_path / "b.bvh"
    crlf.write_bytes(SMALL.replace("\n", "\r\n").encode())
    xz = tmp_path / "c.bvh.xz"
    with lzma.open(xz, "wt") as f:
        f.write(SMALL.replace("\t", "    "))
    a, b, c = read_bvh(plain), read_bvh(crlf), read_bvh(xz)
    for other in (b, c):
        assert other.names == a.names and other.channels == a.channels
        np.testing.assert_array_equal(other.frames, a.frames)
        np.testing.assert_array_equal(other.offsets, a.offsets)


def test_units_and_up_axis_detected():
    # The same figure as a Z-up file in metres: identical world joints.
    b = parse_bvh(SMALL, "small.bvh")
    pos_y, rot_y = bvh_world(b)                     # auto: Y up, centimetres
    c = _rot("X", 90)
    z = parse_bvh(SMALL, "z.bvh")
    z.offsets = Q.rotate(c, z.offsets) / 100
    z.frames = z.frames.copy()
    z.frames[:, :3] = Q.rotate(c, z.frames[:, :3]) / 100
    # Rotations: conjugate each joint's local rotation by c, written back in its order.
    from core.bvh import euler_zxy, local_transforms
    _, local = local_transforms(b)
    conj = Q.mul(Q.mul(np.broadcast_to(c, local.shape), local),
                 np.broadcast_to(Q.conj(c), local.shape))
    z.channels = [z.channels[0]] + [("Zrotation", "Xrotation", "Yrotation")] * 3
    z.frames[:, 3:6] = euler_zxy(conj[:, 0])
    z.frames[:, 6:] = euler_zxy(conj[:, 1:]).reshape(2, -1)
    pos_z, rot_z = bvh_world(z)                     # auto: Z up, metres
    np.testing.assert_allclose(pos_z, pos_y, atol=1e-9)
    head = pos_y[0, 3]
    assert head[2] > pos_y[0, 2, 2] + 1.0           # head above the foot by > 1 m
    assert Q.angle_between(rot_z, Q.mul(rot_y, np.broadcast_to(Q.conj(c), rot_y.shape))
                           ).max() < 1e-6


def test_bandai_real_file_in_project_frame(data_dir):
    f = bandai_files(2, "walk", "normal")[0]
    b = read_bvh(f)
    assert len(b.names) == 22 and b.names[:2] == ["joint_Root", "Hips"]
    assert all(c == ("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation",
                     "Yrotation") for c in b.channels)
    assert b.frames.shape == (b.num_frames, 132) and b.fps == pytest.approx(30, rel=1e-4)
    pos, _ = bvh_world(b)
    n = b.names.index
    height = pos[:, n("Head"), 2] - pos[:, [n("Toes_L"), n("Toes_R")], 2].min(axis=1)
    assert 1.2 < np.median(height) < 1.7              # metres, Z up (head joint, not top)
    left = pos[:, n("UpperLeg_L")] - pos[:, n("UpperLeg_R")]
    assert left[0, 0] > 0.05                           # character's left = +X at the start
    # Facing: forward = left x up; the walk goes forward.
    fwd = np.cross(left, [0.0, 0.0, 1.0])
    fwd /= np.linalg.norm(fwd, axis=-1, keepdims=True)
    vel = np.diff(pos[:, n("Hips"), :2], axis=0)
    along = np.sum(fwd[1:, :2] * vel, axis=-1) / np.maximum(np.linalg.norm(vel, axis=-1), 1e-9)
    assert np.median(along) > 0.9
    # Bandai actors face +Z in their Y-up frame -> -Y here at the start of a straight walk.
    assert fwd[0, 1] < -0.9


def test_bandai_parse_write_parse_identity(data_dir, tmp_path):
    for f in (bandai_files(1, "bow")[0], bandai_files(2, "run")[0]):
        a = read_bvh(f)
        out = tmp_path / "copy.bvh"
        from core.bvh import save_bvh
        save_bvh(a, out)
        b = read_bvh(out)
        assert b.names == a.names and b.channels == a.channels
        np.testing.assert_array_equal(b.parents, a.parents)
        np.testing.assert_allclose(b.offsets, a.offsets, atol=5e-7)
        np.testing.assert_allclose(b.frames, a.frames, atol=5e-7)
        assert b.frame_time == pytest.approx(a.frame_time, abs=1e-8)
        assert sorted(b.end_sites) == sorted(a.end_sites)


def _random_motion(frames=40, seed=0):
    rng = np.random.default_rng(seed)
    t = np.arange(frames)[:, None] / 30.0
    axes = rng.normal(size=(NUM_JOINTS, 3))
    amp = rng.uniform(0.2, 1.2, size=NUM_JOINTS)
    ang = amp * np.sin(2 * np.pi * rng.uniform(0.3, 1.5, NUM_JOINTS) * t + rng.uniform(0, 6, 22))
    rots = Q.from_axis_angle(np.broadcast_to(axes, (frames, NUM_JOINTS, 3)), ang)
    root = np.stack([0.5 * t[:, 0], -t[:, 0], 0.9 + 0.05 * np.sin(5 * t[:, 0])], axis=-1)
    return Motion(30.0, root, rots)


def test_write_bvh_round_trip_positions(tmp_path):
    m = _random_motion()
    out = tmp_path / "m.bvh"
    write_bvh(m, out)
    b = read_bvh(out)
    assert set(b.names) == set(JOINTS)
    pos, rot = bvh_world(b)                       # auto: Y up, metres
    order = [b.names.index(j) for j in JOINTS]
    err = np.linalg.norm(pos[:, order] - m.positions(), axis=-1)
    assert err.max() < 2e-3 and err.max() < 1e-5   # bar: 2 mm; in fact print precision
    # World orientation of each file joint's frame: the SMPL one times the file's axes.
    g = m.global_rotations()
    want = Q.mul(g, np.broadcast_to(_rot("X", 90), g.shape))
    assert Q.angle_between(rot[:, order], want).max() < 1e-5
    text = out.read_text()
    assert text.startswith("HIERARCHY\nROOT pelvis") and "End Site" in text


def test_write_bvh_rest_pose_faces_plus_z_y_up(tmp_path):
    # What Blender's importer expects by default (forward -Z, up Y -> Blender +Y, +Z).
    out = tmp_path / "rest.bvh"
    write_bvh(rest_motion(2), out)
    b = read_bvh(out)
    from core.bvh import rest_positions
    p = rest_positions(b)
    n = b.names.index
    assert p[n("head"), 1] > p[n("left_foot"), 1] + 1.0            # Y up
    assert p[n("left_foot"), 2] > p[n("left_ankle"), 2]             # toes point +Z
    assert p[n("left_wrist"), 0] > 0.5                              # left = +X


BAD = {
    "empty": ("", "empty file"),
    "no_motion": (SMALL.split("MOTION")[0], "no MOTION"),
    "no_frames": (SMALL.replace("Frames: 2\n", ""), "Frames:"),
    "truncated": (SMALL[:-12], "truncated"),
    "fewer_frames": (SMALL.replace("Frames: 2", "Frames: 3"), "truncated"),
    "wrong_count": (SMALL.replace("1 90 2 0 0 0", "1 90 2 0 0"), "frame 0 has 14 values"),
    "unknown_channel": (SMALL.replace("Yrotation Xrotation Zrotation", "Yrotation Wrot Zrot"),
                        "unknown channel 'Wrot'"),
    "nan": (SMALL.replace("0 90 0 10 20", "0 90 0 nan 20"), "frame 1 contains NaN"),
    "text_value": (SMALL.replace("0 90 0 10 20", "0 90 0 ten 20"), "non-numeric"),
    "hierarchy_cut": (SMALL[:200], "no MOTION"),
    "bad_frame_time": (SMALL.replace("0.0333333", "-1"), "Frame Time"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_input_names_the_file(tmp_path, case):
    text, words = BAD[case]
    path = tmp_path / f"{case}.bvh"
    path.write_text(text)
    with pytest.raises(MotionError) as e:
        read_bvh(path)
    msg = str(e.value)
    assert str(path) in msg and words in msg and "\n" not in msg


def test_missing_file_and_broken_xz(tmp_path):
    with pytest.raises(MotionError, match="nope.bvh: file not found"):
        read_bvh(tmp_path / "nope.bvh")
    bad = tmp_path / "bad.bvh.xz"
    bad.write_bytes(b"not xz at all")
    with pytest.raises(MotionError, match="bad.bvh.xz: cannot read"):
        read_bvh(bad)


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "core", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=120)


def test_cli_export_bvh(tmp_path):
    src = tmp_path / "m.npz"
    m = _random_motion(10)
    save_npz(m, src)
    out = tmp_path / "m.bvh"
    r = _cli("export-bvh", src, "--out", out)
    assert r.returncode == 0, r.stderr
    b = read_bvh(out)
    pos, _ = bvh_world(b)
    np.testing.assert_allclose(pos[:, b.names.index("left_wrist")],
                               m.positions()[:, JOINT_INDEX["left_wrist"]], atol=1e-5)


def test_cli_export_bvh_bad_input_writes_nothing(tmp_path):
    src = tmp_path / "broken.npz"
    src.write_bytes(b"garbage")
    out = tmp_path / "never.bvh"
    r = _cli("export-bvh", src, "--out", out)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "broken.npz" in lines[0]
    assert not out.exists() and not (tmp_path / "never.bvh.tmp").exists()


BLENDER_IMPORT = """
import json, sys
import bpy
import addon_utils          # importable once bpy is
addon_utils.enable("io_anim_bvh", default_set=True)   # off by default in Blender 5.0
bpy.ops.import_anim.bvh(filepath=sys.argv[1])           # the importer's defaults
obj = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
out = []
for f in json.loads(sys.argv[2]):
    bpy.context.scene.frame_set(f)
    out.append({pb.name: list(obj.matrix_world @ pb.head) for pb in obj.pose.bones})
print("RESULT" + json.dumps(out))
"""


@pytest.mark.parametrize("venv", [".venv", ".venv50"])
def test_blender_importer_reads_our_bvh(tmp_path, venv):
    py = ROOT / venv / "bin" / "python"
    if not py.exists():
        pytest.skip(f"{venv} not set up")
    m = _random_motion(12, seed=3)
    path = tmp_path / "m.bvh"
    write_bvh(m, path)
    script = tmp_path / "imp.py"
    script.write_text(BLENDER_IMPORT)
    frames = [1, 7, 12]                                 # Blender frame f = our frame f - 1
    r = subprocess.run([str(py), str(script), str(path), str(frames)], capture_output=True,
                       text=True, timeout=300, cwd=tmp_path)
    assert r.returncode == 0, r.stderr[-2000:]
    got = __import__("json").loads(r.stdout[r.stdout.index("RESULT") + 6:].splitlines()[0])
    pos = m.positions()
    for f, bones in zip(frames, got):
        heads = np.array([bones[j] for j in JOINTS])
        np.testing.assert_allclose(heads, pos[f - 1], atol=1e-4)
