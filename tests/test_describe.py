"""Kinematic description (core.text.describe): exact synthetic cases and real Bandai clips."""
import importlib
import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT
from core import quat as Q
from core.analysis import body_scale, clips, heading, limb_angle, pose_descriptors, turning_points
from core.errors import MotionError
from core.motion import Motion, mirror, rest_motion, save_npz
from core.skeleton import JOINT_INDEX as J, PARTS
from core.text import vocabulary as V
from core.text.describe import describe, part_activity

FPS = 30.0
X, Y, Z = np.eye(3)


# ---- synthetic motions ----------------------------------------------------------------------
def standing(seconds):
    """Rest skeleton with both arms hanging down (the rest pose is a T-pose)."""
    m = rest_motion(int(seconds * FPS), FPS)
    m.rotations[:, J["left_shoulder"]] = Q.between(X, -Z)
    m.rotations[:, J["right_shoulder"]] = Q.between(-X, -Z)
    return m


def ramp(T, start, length):
    """0 before `start`, 1 after `start + length` frames, linear between."""
    return np.clip((np.arange(T) - start) / float(length), 0.0, 1.0)


def raise_arm(m, side, start=15, length=15):
    """Abduct one arm from hanging down to straight up, then hold it there."""
    sign = 1.0 if side == "left" else -1.0
    a = np.radians(180.0) * ramp(m.num_frames, start, length)      # 0 = down, 180 = up
    # In the frontal plane: down (-Z) -> sideways (+-X) -> up (+Z).
    d = np.stack([sign * np.sin(a), np.zeros_like(a), -np.cos(a)], axis=-1)
    m.rotations[:, J[f"{side}_shoulder"]] = Q.between(np.broadcast_to(sign * X, d.shape), d)
    return m


def wave_arm(m, side, start=30, hz=1.5, degrees=30.0):
    """After the raise, swing the forearm sideways about the forward axis (a wave)."""
    t = np.maximum(np.arange(m.num_frames) - start, 0) / FPS
    ang = np.radians(degrees) * np.sin(2 * np.pi * hz * t)
    m.rotations[:, J[f"{side}_elbow"]] = Q.from_axis_angle(np.broadcast_to(Y, (len(t), 3)), ang)
    return m


def glide(seconds, metres, turn_degrees=0.0):
    """Stand-pose pelvis moving along an arc of `metres` while turning `turn_degrees`."""
    m = standing(seconds)
    T = m.num_frames
    s = np.linspace(0.0, 1.0, T)
    yaw = np.radians(turn_degrees) * s
    m.rotations[:, 0] = Q.from_yaw(yaw)
    forward = np.stack([np.sin(yaw), -np.cos(yaw), np.zeros(T)], axis=-1)   # -Y at yaw 0
    step = forward * (metres / (T - 1))
    m.root_translation = m.root_translation[0] + np.concatenate(
        [np.zeros((1, 3)), np.cumsum(step[:-1], axis=0)])
    return m


def squat(seconds, hip_degrees=30.0):
    """Bend hips forward and knees back (knee angle 180 -> 180 - 2 * hip), pelvis lowered."""
    m = standing(seconds)
    T = m.num_frames
    a = np.radians(hip_degrees) * ramp(T, 15, 20)
    for side in ("left", "right"):
        m.rotations[:, J[f"{side}_hip"]] = Q.from_axis_angle(np.broadcast_to(X, (T, 3)), -a)
        m.rotations[:, J[f"{side}_knee"]] = Q.from_axis_angle(np.broadcast_to(X, (T, 3)), 2 * a)
    leg = 0.40 + 0.42
    m.root_translation[:, 2] -= leg * (1 - np.cos(a))
    return m


# ---- descriptors ----------------------------------------------------------------------------
def test_limb_angle_is_the_arccos_of_eq1():
    p = np.zeros((3, 22, 3))
    p[:, J["left_shoulder"]] = [0, 0, 1]
    p[:, J["left_elbow"]] = [0, 0, 0]
    p[:, J["left_wrist"]] = [[0, 0, -1], [1, 0, 0], [0, 0, 1]]     # straight, 90, folded
    np.testing.assert_allclose(limb_angle(p, "left_shoulder", "left_elbow", "left_wrist"),
                               [180.0, 90.0, 0.0], atol=1e-9)


def test_heading_follows_quat_yaw_and_turning_left_is_positive():
    m = glide(2.0, 0.0, turn_degrees=120.0)
    h = heading(m.positions())
    np.testing.assert_allclose(h, np.unwrap(Q.yaw(m.rotations[:, 0])), atol=1e-9)
    assert np.degrees(h[-1] - h[0]) == pytest.approx(120.0, abs=1e-6)


def test_rest_descriptors_and_scale():
    m = standing(1.0)
    d = pose_descriptors(m.positions(), FPS)
    assert body_scale(m.positions()) == pytest.approx(1.0)
    np.testing.assert_allclose(d["left_elbow"], 180.0, atol=1e-6)
    np.testing.assert_allclose(d["left_hand_shoulder"], -0.51, atol=1e-9)   # 0.26 + 0.25 m
    np.testing.assert_allclose(d["speed"], 0.0, atol=1e-12)
    # The rest spine leans back by its 1 cm offset over 0.51 m (spine1 sits 1 cm behind).
    np.testing.assert_allclose(d["lean_forward"], -np.degrees(np.arctan2(0.01, 0.51)), atol=1e-9)
    np.testing.assert_allclose(d["lean_left"], 0.0, atol=1e-9)
    assert np.all(d["left_contact"] == 1) and np.all(d["flight"] == 0)
    # A twice-as-large character has twice the distances and the same angles and scale 2.
    p2 = m.positions() * 2.0
    assert body_scale(p2) == pytest.approx(2.0)


def test_clips_follow_the_sign_of_the_delta_with_s_and_v():
    x = np.concatenate([np.linspace(0, 1, 11), np.linspace(1, 0.2, 9)[1:]])
    x[5] += 0.01                                   # a reversal smaller than the tolerance
    c = clips(x, fps=10.0, tolerance=0.1)
    np.testing.assert_array_equal(c[:, :2], [[0, 10], [10, 18]])
    np.testing.assert_allclose(c[:, 2], [1.0, -0.8])                    # S
    np.testing.assert_allclose(c[:, 3], [1.0, 0.8 / 0.8])               # V = |S| / seconds
    assert list(turning_points(np.zeros(5), 0.1)) == [0, 4]


# ---- describe: exact synthetic cases --------------------------------------------------------
def test_standing_still_is_idle_everywhere_in_vocabulary_words():
    out = describe(standing(3.0))
    assert out["parts"] == {p: V.IDLE[p] for p in PARTS}
    assert set(out["labels"].values()) <= {"idle", "stand"}
    assert out["facts"]["distance"] == 0.0 and out["facts"]["left_waves"] == 0
    assert len(out["periods"]) == 1 and out["periods"][0]["parts"] == out["parts"]


def test_raise_left_arm_is_named_left_and_the_right_stays_idle():
    m = raise_arm(standing(2.0), "left")
    out = describe(m)
    assert out["labels"]["left_arm"] == "raise" and out["labels"]["right_arm"] == "idle"
    # 180 degrees in 0.5 s: the hand rises ~1 m at ~2 m/s: quickly, above the head.
    assert out["parts"]["left_arm"] == "raises the left hand above the head quickly"
    assert out["parts"]["right_arm"] == V.IDLE["right_arm"]
    assert out["facts"]["left_hand_above_head"] > 0.3
    # The mirror image raises the right arm.
    lab = part_activity(mirror(m))
    assert lab["right_arm"] == "raise" and lab["left_arm"] == "idle"


def test_slow_raise_of_both_arms():
    m = raise_arm(raise_arm(standing(4.0), "left", 10, 75), "right", 10, 75)
    out = describe(m, periods=1)
    assert out["parts"]["left_arm"] == out["parts"]["right_arm"] == \
        "raises both hands above the head slowly"


def test_wave_counts_the_swings_and_names_the_hand():
    m = wave_arm(raise_arm(standing(4.0), "right"), "right", start=30, hz=1.5)
    out = describe(m)
    assert out["labels"]["right_arm"] == "wave" and out["labels"]["left_arm"] == "idle"
    # 3 s of a 1.5 Hz swing = 4.5 cycles: out to the first extreme, 8 swings between the 9
    # extremes, back to the middle at the end: 10 swings, 5 waves.
    assert out["facts"]["right_swings"] == 10 and out["facts"]["right_waves"] == 5
    assert out["parts"]["right_arm"].startswith("waves the right hand above the head")
    assert out["parts"]["right_arm"].endswith(f"{out['facts']['right_waves']} times")
    # Thresholds are in seconds and metres, not frames: 20 fps (the training rate) agrees.
    slow = describe(m.resample(20.0))
    assert slow["labels"] == out["labels"] and slow["facts"]["right_waves"] == 5


def test_walk_forward_three_metres_turning_left_90_degrees():
    out = describe(glide(3.0, 3.0, turn_degrees=90.0))
    f = out["facts"]
    assert f["distance"] == pytest.approx(3.0, abs=0.05)
    assert f["turn_degrees"] == pytest.approx(90.0, abs=1.0)
    assert out["labels"]["trajectory"] == "turn-left"
    assert out["labels"]["left_leg"] == "walk"           # sliding feet are not flying
    assert out["parts"]["trajectory"] == \
        "moves forward about 3 metres, turning left about 90 degrees"
    assert out["parts"]["left_leg"] == "walks forward"
    assert out["parts"]["left_arm"] == V.SWING


@pytest.mark.parametrize("yaw, angle, label, words", [
    (0.0, 180.0, "backwards", "moves backward"),
    (0.0, 90.0, "sideways", "moves to the left"),
    (0.0, -90.0, "sideways", "moves to the right"),
    (90.0, 90.0, "sideways", "moves to the left"),        # facing +X, moving +Y = its left
])
def test_travel_direction_is_relative_to_the_body(yaw, angle, label, words):
    m = glide(3.0, 0.0)
    m.rotations[:, 0] = Q.from_yaw(np.radians(yaw))
    a = np.radians(yaw + angle)
    v = np.array([np.sin(a), -np.cos(a), 0.0])           # heading a, as in glide
    m.root_translation = m.root_translation + np.linspace(0, 2.0, m.num_frames)[:, None] * v
    out = describe(m)
    assert out["labels"]["trajectory"] == label
    assert out["parts"]["trajectory"].startswith(words)


def test_turn_in_place_right():
    out = describe(glide(2.0, 0.0, turn_degrees=-90.0))
    assert out["labels"]["trajectory"] == "turn-right"
    assert out["parts"]["trajectory"] == "turns right about 90 degrees"
    assert out["labels"]["left_leg"] == "stand"


def test_squat_bends_the_knees_deeply():
    out = describe(squat(2.0))
    assert out["labels"]["left_leg"] == out["labels"]["right_leg"] == "bend"
    assert out["parts"]["left_leg"] == "bends the knees deeply"
    assert out["facts"]["left_knee_min"] == pytest.approx(120.0, abs=0.5)
    assert out["parts"]["trajectory"] == V.ACTIONS["squat"]["moves"]["trajectory"]
    small = describe(squat(2.0, hip_degrees=12.0))
    assert small["parts"]["left_leg"] == "bends the knees slightly"


def bend_spine(m, axis, degrees, start=15, length=20):
    """Rotate spine1 about a world axis from 0 to `degrees`, then hold."""
    a = np.radians(degrees) * ramp(m.num_frames, start, length)
    m.rotations[:, J["spine1"]] = Q.from_axis_angle(np.broadcast_to(axis, (len(a), 3)), a)
    return m


@pytest.mark.parametrize("axis, degrees, label, text", [
    (X, 40.0, "bow", "bows forward"),                   # +X tilts the spine towards -Y
    (X, -25.0, "lean", "leans back"),
    (Y, 25.0, "lean", "leans to the left"),             # +Y tilts it towards +X, the left
    (Y, -25.0, "lean", "leans to the right"),
    (Z, 40.0, "twist", "twists to the left"),           # shoulders yaw counter-clockwise
])
def test_torso_words_and_signs(axis, degrees, label, text):
    out = describe(bend_spine(standing(2.0), axis, degrees))
    assert out["labels"]["torso"] == label and out["parts"]["torso"] == text
    if label == "bow":
        assert out["parts"]["head"] == V.ACTIONS["bow"]["moves"]["head"]
    d = pose_descriptors(bend_spine(standing(2.0), axis, degrees).positions(), FPS)
    key = {"bow": "lean_forward", "twist": "twist"}.get(label, "lean_left")
    if text != "leans back":
        assert np.sign(d[key][-1] - d[key][0]) == np.sign(degrees)


@pytest.mark.parametrize("degrees, label, text", [
    (25.0, "nod", "nods"),                  # down and back up
    (-25.0, "look", "looks up"),            # up first: looking up, not a nod
    (8.0, "idle", V.IDLE["head"]),          # too small to say
])
def test_head_nod_and_look_up(degrees, label, text):
    m = standing(2.0)
    a = np.radians(degrees) * np.sin(np.pi * ramp(m.num_frames, 15, 20))   # there and back
    m.rotations[:, J["neck"]] = Q.from_axis_angle(np.broadcast_to(X, (len(a), 3)), a)
    out = describe(m)
    assert out["labels"]["head"] == label and out["parts"]["head"] == text


def test_walking_with_a_stoop_leans_forward():
    m = glide(3.0, 3.0)
    m.rotations[:, J["spine1"]] = Q.from_axis_angle(X, np.radians(30.0))
    out = describe(m)
    assert out["parts"]["torso"] == "leans forward"
    assert describe(glide(3.0, 3.0))["parts"]["torso"] == V.IDLE["torso"]


def test_periods_split_the_time_line():
    m = raise_arm(standing(6.0), "left", start=100, length=15)
    auto = describe(m)
    assert len(auto["periods"]) >= 2
    assert auto["periods"][0]["labels"]["left_arm"] == "idle"
    assert auto["periods"][-1]["labels"]["left_arm"] == "raise"
    fixed = describe(m, periods=4)
    bounds = [(p["start_frame"], p["end_frame"]) for p in fixed["periods"]]
    assert bounds == [(0, 45), (45, 90), (90, 135), (135, 180)]
    assert [p["labels"]["left_arm"] for p in fixed["periods"]] == ["idle", "idle", "raise",
                                                                   "raise"]
    assert json.dumps(describe(m)) == json.dumps(auto)          # deterministic


@pytest.mark.parametrize("bad", [0, -1, 10 ** 6, 1.5, True])
def test_bad_periods_is_one_clear_error(bad):
    with pytest.raises(MotionError, match="periods"):
        describe(standing(1.0), periods=bad)


def test_single_frame_motion_is_described():
    out = describe(standing(1.0 / FPS))
    assert out["parts"]["trajectory"] == V.IDLE["trajectory"]


# ---- command line ---------------------------------------------------------------------------
def _cli(*args):
    return subprocess.run([sys.executable, "-m", "core", "describe", *map(str, args)],
                          cwd=ROOT, capture_output=True, text=True)


def test_cli_json_and_text(tmp_path):
    path = tmp_path / "raise.npz"
    save_npz(raise_arm(standing(2.0), "left"), path)
    r = _cli(path, "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert list(out["parts"]) == list(PARTS)
    assert out["parts"]["left_arm"].startswith("raises the left hand")
    r = _cli(path, "--periods", "2")
    assert r.returncode == 0 and "left_arm" in r.stdout and "0.00-1.00 s" in r.stdout


def test_cli_bad_input_is_one_error_line(tmp_path):
    bad = tmp_path / "bad.npz"
    bad.write_text("not a zip")
    for args in [(tmp_path / "missing.npz",), (bad,)]:
        r = _cli(*args)
        assert r.returncode == 2 and r.stdout == ""
        assert r.stderr.startswith("error: ") and r.stderr.count("\n") == 1
        assert str(args[0]) in r.stderr
    good = tmp_path / "ok.npz"
    save_npz(standing(1.0), good)
    r = _cli(good, "--periods", "0")
    assert r.returncode == 2 and "periods" in r.stderr


# ---- real clips -----------------------------------------------------------------------------
def _tool():
    """tools/describe_accuracy.py, imported by name so its worker processes can find it."""
    if str(ROOT / "tools") not in sys.path:
        sys.path.insert(0, str(ROOT / "tools"))
    return importlib.import_module("describe_accuracy")


@pytest.fixture(scope="module")
def real_results(data_dir):
    """Labels of a fixed sample: 8 evenly spaced clips per relevant content, both datasets."""
    tool = _tool()
    files = (tool.clip_files(data_dir, 2, tool.CONTENTS[2], 8)
             + tool.clip_files(data_dir, 1, tool.CONTENTS[1], 8))
    return tool, tool.run(files, workers=2)


def test_real_clips_meet_the_targets(real_results):
    tool, r = real_results
    assert not r["errors"]
    for name, target in tool.TARGETS.items():
        name = "turn_clean" if name == "turn" else name     # documented label errors out
        passed, total = r["tally"][name]
        assert total >= 15, name                       # 8 clips a content, 2+ contents
        assert passed / total >= target, (name, passed, total, r["failures"][name])


def test_real_one_hand_clips_move_the_named_wrist(real_results):
    """Left/right sanity of the retargeting: wave-left-hand moves the joint named left_wrist."""
    tool, r = real_results
    assert len(r["wrist"]) == 4
    for key, (ok, n) in r["wrist"].items():
        assert n == 8 and ok == n, key


def test_documented_label_errors_really_turn_the_other_way(data_dir):
    """Each clip left out of turn_clean bends the other way in the raw BVH, as documented."""
    tool = _tool()
    folder = data_dir / "Bandai-Namco-Research-Motiondataset-2" / "data"
    for name, truth in tool.LABEL_ERRORS.items():
        turn = tool.raw_path_turn(folder / f"{name}.bvh.xz")
        labelled_left = "walk-turn-left" in name
        assert abs(turn) > 45 and (turn > 0) != labelled_left and (turn > 0) == (
            truth == "turns left"), (name, turn)
    # ...and the raw measure agrees with correctly labelled clips.
    for content in tool.TURN_CONTENTS:
        for f in tool.clip_files(data_dir, 2, (content,), 4):
            if f.name.split(".bvh")[0] not in tool.LABEL_ERRORS:
                assert (tool.raw_path_turn(f) > 0) == content.endswith("left"), f.name


def test_real_wave_left_hand_clip_is_described_in_words(data_dir):
    from core.retarget import retarget_bvh
    tool = _tool()
    f = tool.clip_files(data_dir, 2, ("wave-left-hand",), 1)[0]
    m = retarget_bvh(f)
    out = describe(m)
    assert out["parts"]["left_arm"].startswith("waves the left hand")
    assert out["parts"]["right_arm"] == V.IDLE["right_arm"]
    assert out["parts"]["trajectory"] == V.IDLE["trajectory"]
    mirrored = describe(mirror(m))                     # the mirror image waves the right hand
    assert mirrored["parts"]["right_arm"].startswith("waves the right hand")
    assert mirrored["parts"]["left_arm"] == V.IDLE["left_arm"]


def test_facts_are_numbers_apart_from_the_words():
    """The facts of a window need no words: the generator's guidance reads them directly."""
    from core.text.describe import motion_facts
    m = glide(3.0, 3.0)
    whole = motion_facts(m)
    assert whole["locomotion"] and whole["distance"] > 2.0
    assert all(isinstance(v, (bool, int, float, list)) for v in whole.values())
    assert {k: round(v, 3) if isinstance(v, float) else v for k, v in whole.items()} == \
        describe(m)["facts"]
    assert motion_facts(m, 0, 30)["frames"] == 30
    with pytest.raises(MotionError, match="not inside"):
        motion_facts(m, 10, 10)
