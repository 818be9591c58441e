"""Metrics and trajectory sampling on synthetic motions whose answers are known exactly, and
foot sliding of a real retargeted clip."""
import importlib.util
import json

import numpy as np
import pytest

from conftest import bandai_files
from core import metrics as M
from core import quat as Q
from core.errors import MotionError
from core.motion import Motion, rest_motion, save_npz
from core.skeleton import JOINT_INDEX, NUM_JOINTS, PART_INDICES
from core.trajectory import load_trajectory, parse_trajectory, sample_path

FPS = 30.0


def sliding_motion(speed, frames=61):
    """Rest pose translated along +X at `speed` m/s, toes on the ground."""
    m = rest_motion(frames, FPS)
    m.root_translation[:, 0] = speed * np.arange(frames) / FPS
    return m


def random_motion(frames=40, seed=0, scale=0.4):
    """Smooth random rotations on every joint and a wandering root."""
    rng = np.random.default_rng(seed)
    t = np.arange(frames)[:, None] / FPS
    axes = rng.normal(size=(NUM_JOINTS, 3))
    freq = rng.uniform(0.5, 2.0, NUM_JOINTS)
    ang = scale * np.sin(2 * np.pi * freq * t + rng.uniform(0, 6, NUM_JOINTS))
    rots = Q.from_axis_angle(np.broadcast_to(axes, (frames, NUM_JOINTS, 3)), ang)
    root = np.stack([np.sin(t[:, 0]), 0.5 * t[:, 0], 0.9 + 0.02 * np.sin(5 * t[:, 0])], -1)
    return Motion(FPS, root, rots)


# ---- physical ------------------------------------------------------------------------------
def test_foot_sliding_reads_the_sliding_speed():
    assert M.foot_sliding(sliding_motion(0.10)) == pytest.approx(10.0, abs=1e-9)
    bob = sliding_motion(0.10)                  # vertical motion is not sliding
    bob.root_translation[:, 2] += 0.003 * np.sin(np.arange(bob.num_frames))
    assert M.foot_sliding(bob) == pytest.approx(10.0, abs=1e-9)
    assert M.foot_sliding(sliding_motion(0.0)) == 0.0


def test_foot_sliding_speed_rule_and_height_only_rule():
    fast = sliding_motion(0.5)          # faster than the 0.35 m/s contact rule: no contact
    assert M.foot_sliding(fast) == 0.0
    assert M.foot_sliding(fast, speed=np.inf) == pytest.approx(50.0, abs=1e-9)


def test_foot_sliding_counts_only_contact_frames():
    m = sliding_motion(0.10)
    contacts = np.zeros((m.num_frames, 4), dtype=bool)
    assert M.foot_sliding(m, contacts=contacts) == 0.0
    with pytest.raises(MotionError, match="contacts"):
        M.foot_sliding(m, contacts=contacts[:3])


def test_floating_and_penetration():
    m = rest_motion(10, FPS)
    assert M.floating(m) == pytest.approx(0.0, abs=1e-9)
    up = m.copy()
    up.root_translation[:, 2] += 0.03
    assert M.floating(up) == pytest.approx(3.0)
    assert M.penetration(up) == 0.0
    down = m.copy()
    down.root_translation[5:, 2] -= 0.02          # half the frames 2 cm below
    assert M.penetration(down) == pytest.approx(1.0)
    assert M.floating(down) == pytest.approx(0.0, abs=1e-9)


def test_jitter_of_a_cubic_is_its_jerk():
    m = rest_motion(20, FPS)
    assert M.jitter(m) == 0.0
    t = np.arange(20) / FPS
    m.root_translation[:, 1] += 0.5 * t ** 3          # jerk = 3 m/s^3 everywhere
    assert M.jitter(m) == pytest.approx(3.0, rel=1e-6)
    assert M.jitter(m.slice(0, 3)) == 0.0


def test_bone_lengths_of_fk_are_constant_and_a_stretch_is_seen():
    m = random_motion(seed=3, scale=2.0)
    assert M.bone_length_error(m) < 1e-9
    pos = m.positions()
    wrist, elbow = JOINT_INDEX["left_wrist"], JOINT_INDEX["left_elbow"]
    bone = pos[7, wrist] - pos[7, elbow]
    pos[7, wrist] += 0.005 * bone / np.linalg.norm(bone)
    assert M.bone_length_error(pos, m.offsets) == pytest.approx(5.0, rel=1e-6)
    with pytest.raises(MotionError, match="offsets"):
        M.bone_length_error(pos)


def test_fk_error_of_stored_positions(tmp_path):
    m = random_motion(seed=1)
    good = tmp_path / "good.npz"
    save_npz(m, good)
    assert M.fk_error(good) < 1e-9
    none = tmp_path / "none.npz"
    save_npz(m, none, with_positions=False)
    assert M.fk_error(none) is None
    pos = m.positions()
    pos[3, 5, 2] += 0.002
    assert M.fk_error(m, pos) == pytest.approx(2.0, rel=1e-6)
    with pytest.raises(MotionError, match="positions"):
        M.fk_error(m, pos[:5])


def test_physical_metrics_report():
    r = M.physical_metrics(sliding_motion(0.10))
    assert set(r) == {"foot_sliding_cm_s", "floating_cm", "penetration_cm", "jitter_m_s3",
                      "bone_length_error_mm", "skate_ratio"}
    assert r["foot_sliding_cm_s"] == pytest.approx(10.0)
    with pytest.raises(MotionError, match="fps"):
        M.physical_metrics(sliding_motion(0.1).positions())


def test_skate_ratio_counts_fast_slides_the_slide_column_misses():
    # 20 fps: a toe on the ground moving 1 m/s steps 5 cm a frame (> 2.5 cm): every step skates
    fast = sliding_motion(1.0).resample(20.0)
    assert M.skate_ratio(fast) == pytest.approx(1.0)
    assert M.foot_sliding(fast) == 0.0          # faster than 35 cm/s: not "in contact" there
    assert M.skate_ratio(sliding_motion(0.3).resample(20.0)) == 0.0     # 1.5 cm a frame
    lifted = sliding_motion(1.0).resample(20.0)
    lifted.root_translation[::2, 2] += 0.05     # toes leave the 2 cm band every other frame
    assert M.skate_ratio(lifted) == 0.0


def test_skate_ratio_is_per_frame_at_the_rate_asked_for():
    # 0.6 m/s: 2 cm a frame at 30 fps (under the 2.5 cm step), 3 cm a frame at 20 fps (over)
    m = sliding_motion(0.6, frames=91).resample(30.0)
    assert M.skate_ratio(m) == 0.0
    assert M.skate_ratio(m, 20.0) == pytest.approx(1.0)


# ---- trajectory sampling --------------------------------------------------------------------
def test_sample_path_constant_speed_and_headings():
    pos, head = sample_path({"points": [[0, 0, 5], [0, -2], [2, -2]]}, 9, 2.0)
    np.testing.assert_allclose(pos[:, 0], [0, 0, 0, 0, 0, 0.5, 1, 1.5, 2], atol=1e-12)
    np.testing.assert_allclose(pos[:, 1], [0, -.5, -1, -1.5, -2, -2, -2, -2, -2], atol=1e-12)
    # First segment goes -Y (heading 0), the second +X (heading +90 degrees, core.quat.yaw).
    np.testing.assert_allclose(np.rad2deg(head), [0] * 4 + [90] * 5, atol=1e-9)
    facing = Q.rotate(Q.from_yaw(head[-1]), np.array([0.0, -1.0, 0.0]))
    np.testing.assert_allclose(facing, [1, 0, 0], atol=1e-12)


def test_sample_path_times_seconds_fractions_and_pauses():
    traj = {"points": [[0, 0], [0, -2], [0, -2], [2, -2]], "times": [0, 1, 2, 3]}
    pos, head = sample_path(traj, 9, 2.0)                 # frames at 0, 0.5, ..., 4 s
    np.testing.assert_allclose(pos[:, 1], [0, -1, -2, -2, -2, -2, -2, -2, -2], atol=1e-12)
    np.testing.assert_allclose(pos[:, 0], [0, 0, 0, 0, 0, 1, 2, 2, 2], atol=1e-12)
    assert np.rad2deg(head[3]) == pytest.approx(0.0)      # pausing keeps the heading
    frac = {"points": [[0, 0], [1, 0]], "times": [0.0, 0.5]}
    pos, _ = sample_path(frac, 5, 1.0)                    # 4 s motion: arrives at 2 s
    np.testing.assert_allclose(pos[:, 0], [0, 0.5, 1, 1, 1], atol=1e-12)


def test_sample_path_facing_options():
    pts = [[0, 0], [0, -1], [1, -1]]
    _, fixed = sample_path({"points": pts, "facing": "fixed"}, 7, 30)
    np.testing.assert_allclose(fixed, 0.0, atol=1e-12)
    _, deg = sample_path({"points": pts, "facing": -45}, 7, 30)
    np.testing.assert_allclose(deg, np.deg2rad(-45.0))
    # A circle's headings are unwrapped: no 2-pi jump between frames.
    a = np.linspace(0, 4 * np.pi, 80)
    _, head = sample_path({"points": np.stack([np.cos(a), np.sin(a)], -1).tolist()}, 200, 30)
    assert np.max(np.abs(np.diff(head))) < 0.5
    assert head[-1] - head[0] == pytest.approx(4 * np.pi, abs=0.2)
    one, _ = sample_path({"points": pts}, 1, 30)
    np.testing.assert_allclose(one, [[0, 0]])


def test_facing_the_path_turns_a_corner_over_turn_seconds():
    from core.trajectory import TURN_SECONDS
    fps = 30
    _, head = sample_path({"points": [[0, 0], [0, -4], [3, -4]]}, 210, fps)   # an L
    step = np.rad2deg(np.abs(np.diff(head)))
    assert step.max() < 90 / (TURN_SECONDS * fps) + 0.5        # not 90 degrees in one frame
    corner = 4 / 7 * 209                                         # the frame at the corner
    half = TURN_SECONDS * fps / 2 + 1
    assert np.rad2deg(head[: int(corner - half)]) == pytest.approx(0.0, abs=1e-9)
    assert np.rad2deg(head[int(corner + half) + 1:]) == pytest.approx(90.0, abs=1e-9)
    # a curve given as many points turns smoothly, along its tangent
    a = np.linspace(0, 2 * np.pi, 49)
    _, head = sample_path({"points": np.stack([2 * np.sin(a), 2 * np.cos(a)], -1).tolist()},
                          300, fps)
    assert np.rad2deg(np.abs(np.diff(head))).max() < 2 * 360 / 300


def test_a_timed_path_ending_at_the_motions_length_reaches_its_last_point():
    pos, _ = sample_path({"points": [[0, 0], [0, -6]], "times": [0, 6]}, 180, 30)
    np.testing.assert_allclose(pos[-1], [0, -6], atol=1e-12)
    pos, _ = sample_path({"points": [[0, 0], [0, -8]], "times": [0, 8]}, 180, 30)
    assert pos[-1, 1] == pytest.approx(-8 * 179 / 30 / 8)     # beyond the end: never reached


@pytest.mark.parametrize("bad, key", [
    ({}, "points"),
    ({"points": [[0, 0]]}, "points"),
    ({"points": [[0, 0], [0, 0], [0, 0]]}, "points"),
    ({"points": [[0, 0], [1, float("nan")]]}, "points"),
    ({"points": [[0, 0], [1]]}, "points"),
    ({"points": [[0, 0], [1, 0]], "times": [0]}, "times"),
    ({"points": [[0, 0], [1, 0]], "times": [1, 1]}, "times"),
    ({"points": [[0, 0], [1, 0]], "facing": "sideways"}, "facing"),
    ({"points": [[0, 0], [1, 0]], "facing": True}, "facing"),
])
def test_bad_trajectories_name_the_key(bad, key):
    with pytest.raises(MotionError, match=f"key '{key}'"):
        parse_trajectory(bad)


def test_load_trajectory_file_errors(tmp_path):
    good = tmp_path / "t.json"
    good.write_text(json.dumps({"points": [[0, 0], [1, 0]]}))
    assert load_trajectory(good)["points"].shape == (2, 2)
    broken = tmp_path / "broken.json"
    broken.write_text("{points")
    with pytest.raises(MotionError, match="broken.json"):
        load_trajectory(broken)
    with pytest.raises(MotionError, match="not found"):
        load_trajectory(tmp_path / "missing.json")


# ---- control -------------------------------------------------------------------------------
def following(traj, frames=90, offset=(0.0, 0.0), turn_deg=0.0):
    target, head = sample_path(traj, frames, FPS)
    m = rest_motion(frames, FPS)
    m.root_translation[:, :2] = target + np.asarray(offset)
    m.rotations[:, 0] = Q.from_yaw(head + np.deg2rad(turn_deg))
    return m


ARC = {"points": [[np.sin(a), -np.cos(a) + 1] for a in np.linspace(0, np.pi, 12)]}


def test_pelvis_on_the_path_reads_zero():
    r = M.control_metrics(following(ARC), ARC)
    assert r["traj_err"] == 0.0 and r["loc_err"] == 0.0
    assert r["avg_err_m"] == pytest.approx(0.0, abs=1e-12)
    assert r["facing_err_deg"] == pytest.approx(0.0, abs=1e-6)


def test_path_offset_by_60cm_fails_everywhere():
    r = M.control_metrics(following(ARC, offset=(0.0, 0.6), turn_deg=30.0), ARC)
    assert r["traj_err"] == 1.0 and r["loc_err"] == 1.0
    assert r["avg_err_m"] == pytest.approx(0.6)
    assert r["facing_err_deg"] == pytest.approx(30.0)
    assert r["facing_err_max_deg"] == pytest.approx(30.0)


def test_one_bad_frame_fails_the_trajectory_but_one_location():
    target = np.zeros((50, 2))
    pred = target.copy()
    pred[10] = [0.0, 0.51]
    short = np.zeros((10, 2))
    # Each motion is scored, then the scores are averaged (OmniControl), not pooled by frame.
    r = M.trajectory_errors([pred, short], [target, short])
    assert r["traj_err"] == 0.5
    assert r["loc_err"] == pytest.approx(0.5 / 50)
    assert r["avg_err_m"] == pytest.approx(0.51 / 100)
    with pytest.raises(MotionError, match="motion 1"):
        M.trajectory_errors([pred, target], [target, target[:3]])


def test_facing_error_wraps_around():
    m = rest_motion(3, FPS)
    m.rotations[:, 0] = Q.from_yaw(np.deg2rad([179.0, -179.0, 90.0]))
    r = M.facing_error(m, np.deg2rad([-179.0, 179.0, -90.0]))
    assert r["facing_err_max_deg"] == pytest.approx(180.0)
    assert r["facing_err_deg"] == pytest.approx((2 + 2 + 180) / 3)


# ---- edits ---------------------------------------------------------------------------------
def edited_copy(base, parts_joints, frames, fn):
    e = base.copy()
    s = slice(*frames)
    for j in parts_joints:
        e.rotations[s, j] = fn(e.rotations[s, j])
    return e


def tilt(q, deg=20.0, axis=(0.0, 1.0, 0.0)):
    """Local rotation by `deg` about `axis` (Y: swings a T-pose arm up/down; X: pitch)."""
    return Q.mul(q, Q.from_axis_angle(np.array(axis), np.deg2rad(deg)))


def test_copied_region_reads_zero_outside():
    base = random_motion(60, seed=2)
    arm = [JOINT_INDEX[j] for j in ("left_collar", "left_shoulder", "left_elbow", "left_wrist")]
    e = edited_copy(base, arm, (20, 40), tilt)
    r = M.edit_metrics(base, e, ["left_arm"], (20, 40))
    assert r["outside_deg"] == pytest.approx(0.0, abs=1e-5)
    assert r["outside_mm"] == pytest.approx(0.0, abs=1e-9)
    assert r["inside_deg"] == pytest.approx(20.0, abs=1e-4)
    assert r["inside_mm"] > 10.0
    same = M.edit_metrics(base, base.copy(), ["left_arm"], (20, 40))
    assert same["outside_deg"] < 1e-9 and same["inside_deg"] < 1e-9 and same["inside_mm"] == 0
    assert same["seam_ratio"] == pytest.approx(same["base_seam_ratio"])


def test_change_outside_the_edit_is_reported():
    base = random_motion(60, seed=2)
    knee = JOINT_INDEX["right_knee"]
    e = edited_copy(base, [knee], (50, 51), lambda q: tilt(q, 7.0))
    r = M.edit_metrics(base, e, "left_arm,right_arm", (20, 40))
    assert r["outside_deg"] == pytest.approx(7.0, abs=1e-4)
    assert r["outside_mm"] > 10.0
    # The same knee change inside the edited frames of the right leg is allowed.
    e2 = edited_copy(base, [knee], (25, 26), lambda q: tilt(q, 7.0))
    assert M.edit_metrics(base, e2, ["right_leg"], (20, 40))["outside_deg"] < 1e-5


def test_pelvis_split_between_trajectory_and_torso():
    base = random_motion(60, seed=4)
    # Pelvis = heading about Z, then pitch about X: yaw and tilt are unambiguous.
    t = np.arange(60) / FPS
    base.rotations[:, 0] = Q.mul(Q.from_yaw(np.sin(t)),
                                 Q.from_axis_angle(np.array([1.0, 0, 0]), 0.2 * np.sin(3 * t)))
    turned = edited_copy(base, [0], (10, 30), lambda q: Q.mul(Q.from_yaw(np.deg2rad(15.0)), q))
    turned.root_translation[10:30, :2] += 0.3
    r = M.edit_metrics(base, turned, ["trajectory"], (10, 30))
    assert r["outside_deg"] < 1e-5 and r["outside_mm"] < 1e-9
    assert M.edit_metrics(base, turned, ["torso"], (10, 30))["outside_deg"] == \
        pytest.approx(15.0, abs=1e-4)
    bowed = edited_copy(base, [0], (10, 30), lambda q: tilt(q, 10.0, axis=(1.0, 0.0, 0.0)))
    assert M.edit_metrics(base, bowed, ["torso"], (10, 30))["outside_deg"] < 1e-4
    assert M.edit_metrics(base, bowed, ["trajectory"], (10, 30))["outside_deg"] > 5.0


def test_a_pop_at_the_seam_has_a_high_seam_ratio():
    base = random_motion(60, seed=5, scale=0.2)
    arm = [JOINT_INDEX[j] for j in ("right_shoulder", "right_elbow")]
    pop = edited_copy(base, arm, (20, 40), lambda q: tilt(q, 60.0))
    r = M.edit_metrics(base, pop, ["right_arm"], (20, 40))
    assert r["seam_ratio"] > 5 * r["base_seam_ratio"]
    assert r["base_accel_m_s2"] > 0


@pytest.mark.parametrize("parts, frames, match", [
    (["left_hand"], (0, 10), "unknown part 'left_hand'"),
    ([], (0, 10), "no parts"),
    (["head"], (10, 10), "frames 10:10"),
    (["head"], (0, 99), "frames 0:99"),
])
def test_bad_edit_arguments(parts, frames, match):
    base = random_motion(20)
    with pytest.raises(MotionError, match=match):
        M.edit_metrics(base, base.copy(), parts, frames)
    with pytest.raises(MotionError, match="frames"):
        M.edit_metrics(base, base.slice(0, 10), ["head"], (0, 5))


# ---- distributions -------------------------------------------------------------------------
def test_fid_of_a_set_with_itself_is_zero():
    x = np.random.default_rng(0).normal(size=(500, 16))
    assert M.fid(x, x) == pytest.approx(0.0, abs=1e-8)


def test_frechet_distance_closed_form():
    mu1, mu2 = np.array([1.0, 2.0, 0.0]), np.array([0.0, 0.0, 3.0])
    v1, v2 = np.array([1.0, 4.0, 0.25]), np.array([9.0, 1.0, 0.25])
    want = 1 + 4 + 9 + np.sum((np.sqrt(v1) - np.sqrt(v2)) ** 2)        # = 14 + 4 + 1 + 0
    assert M.frechet_distance(mu1, np.diag(v1), mu2, np.diag(v2)) == pytest.approx(want)
    # A common rotation of both Gaussians changes nothing.
    r = Q.to_matrix(Q.normalize(np.array([0.9, 0.3, -0.2, 0.4])))
    got = M.frechet_distance(r @ mu1, r @ np.diag(v1) @ r.T, r @ mu2, r @ np.diag(v2) @ r.T)
    assert got == pytest.approx(want)
    # Non-commuting covariances in 1-D reduce to (m1-m2)^2 + (s1-s2)^2.
    assert M.frechet_distance(0.0, 4.0, 1.0, 9.0) == pytest.approx(1 + 1)


def test_fid_of_sampled_gaussians_approaches_the_closed_form():
    rng = np.random.default_rng(1)
    a = rng.normal(size=(20000, 3)) * [1.0, 2.0, 0.5]
    b = rng.normal(size=(20000, 3)) * [3.0, 1.0, 0.5] + [1.0, 0.0, 2.0]
    want = 1 + 4 + (1 - 3) ** 2 + (2 - 1) ** 2
    assert M.fid(a, b) == pytest.approx(want, rel=0.03)
    with pytest.raises(MotionError, match="feature sizes differ"):
        M.fid(a, b[:, :2])
    with pytest.raises(MotionError, match="NaN"):
        M.fid(a, np.full((3, 3), np.nan))


def test_diversity_and_multimodality():
    x = np.random.default_rng(2).normal(size=(400, 8))
    d = M.diversity(x)
    assert d == M.diversity(x) and d == pytest.approx(M.diversity(3 * x) / 3)
    assert d > 3.0                          # ~ sqrt(2 * 8) for independent pairs
    assert M.diversity(np.ones((50, 4))) == 0.0
    same = np.repeat(x[:5, None], 10, axis=1)          # 5 prompts, 10 identical samples each
    assert M.multimodality(same) == 0.0
    spread = same + np.random.default_rng(3).normal(size=same.shape)
    assert M.multimodality(spread) > 1.0
    with pytest.raises(MotionError, match="prompt 1"):
        M.multimodality([x[:3], x[:1]])


def test_r_precision_and_mm_distance():
    rng = np.random.default_rng(4)
    t = rng.normal(size=(320, 16))
    assert M.r_precision(t, t) == {"top1": 1.0, "top2": 1.0, "top3": 1.0}
    assert M.r_precision(t, t, query="text")["top1"] == 1.0
    chance = M.r_precision(t, rng.normal(size=(320, 16)))
    assert chance["top3"] < 0.3 and chance["top1"] <= chance["top2"] <= chance["top3"]
    const = M.r_precision(np.ones((64, 4)), np.ones((64, 4)))
    assert const["top3"] == 0.0             # ties count against a match
    assert M.mm_distance(t, t + np.array([3.0] + [0.0] * 15)) == pytest.approx(3.0)
    with pytest.raises(MotionError, match="at least 32"):
        M.r_precision(t[:10], t[:10])


# ---- real data -----------------------------------------------------------------------------
needs_retarget = pytest.mark.skipif(importlib.util.find_spec("core.retarget") is None,
                                    reason="core.retarget (retarget_bvh) is not written yet")


@needs_retarget
def test_real_walk_has_small_foot_sliding(data_dir):
    from core.retarget import retarget_bvh
    m = retarget_bvh(bandai_files(2, "walk", "normal")[0])
    real = M.foot_sliding(m)
    assert 0.0 < real < 8.0
    slid = m.copy()
    slid.root_translation[:, 0] += 0.2 * np.arange(m.num_frames) / m.fps   # +20 cm/s skate
    assert M.foot_sliding(slid) > real + 10.0
    r = M.physical_metrics(m)
    assert r["penetration_cm"] < 1.0 and r["bone_length_error_mm"] < 1e-6


@needs_retarget
def test_real_hard_cut_edit_pops_at_the_seams(data_dir):
    from core.retarget import retarget_bvh
    walk = retarget_bvh(bandai_files(2, "walk", "normal")[0])
    wave = retarget_bvh(bandai_files(2, "wave-right-hand", "normal")[0])
    arm = list(PART_INDICES["right_arm"])
    cut = walk.copy()
    cut.rotations[60:120, arm] = wave.rotations[60:120, arm]
    r = M.edit_metrics(walk, cut, ["right_arm"], (60, 120))
    assert r["outside_deg"] < 1e-9 and r["outside_mm"] < 1e-9
    assert r["inside_deg"] > 10.0
    assert r["seam_ratio"] > 10.0 * r["base_seam_ratio"]


def test_metrics_command(tmp_path, capsys):
    import argparse
    path = tmp_path / "slide.npz"
    save_npz(sliding_motion(0.10), path)
    traj = tmp_path / "t.json"
    traj.write_text(json.dumps({"points": [[0, 0, 0.96], [0.2, 0]]}))
    parser = argparse.ArgumentParser()
    M.cli_arguments(parser)
    assert M.cli_run(parser.parse_args([str(path), "--trajectory", str(traj), "--json"])) == 0
    report = json.loads(capsys.readouterr().out)
    assert report["foot_sliding_cm_s"] == pytest.approx(10.0)
    assert report["fk_error_mm"] < 1e-9 and report["traj_err"] == 0.0
    traj.write_text(json.dumps({"points": [[0, 0]]}))
    with pytest.raises(MotionError, match="t.json: key 'points'"):
        M.cli_run(parser.parse_args([str(path), "--trajectory", str(traj)]))


def test_multimodality_and_diversity_never_pair_a_sample_with_itself():
    from core.metrics import diversity, multimodality
    f = np.array([[0.0, 0.0], [3.0, 0.0], [0.0, 4.0]])
    want = (3.0 + 4.0 + 5.0) / 3
    assert np.isclose(multimodality([f], num_pairs=3), want)
    assert np.isclose(diversity(f, num_pairs=300), want)
    big = np.random.default_rng(0).normal(size=(50, 4))
    for seed in range(5):
        assert diversity(big, num_pairs=50, seed=seed) > 0.5      # no zero-distance pairs
