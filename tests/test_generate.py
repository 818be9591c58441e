"""The generator: ONNX vs torch, the Request API and CLI, exact constraints, determinism.

Runs the shipped model (models/generator) through onnxruntime; no torch. Real clips come from
the Bandai data (retargeted on the fly) where a real motion is the base.
"""
import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT, bandai_files
from core import metrics as M
from core import quat as Q
from core.errors import MotionError
from core.footpin import contact_runs
from core.generate import Cancelled, Request, compose, generate, pipeline
from core.generate import postprocess as P
from core.generate import representation as R
from core.generate.sampler import MODEL_DIR, Model, get_model
from core.motion import load_npz, save_npz
from core.skeleton import JOINT_INDEX, PART_INDICES, TOES
from core.text import vocabulary as V


@pytest.fixture(scope="module")
def walk(data_dir):
    from core.retarget import retarget_bvh
    return retarget_bvh(bandai_files(2, "walk", "normal")[0], fps=30)


def gen(progress=None, **kw):
    kw.setdefault("seconds", 3.0)
    return generate(Request(**kw), progress=progress)


# ---- the network ----------------------------------------------------------------------------
def test_onnx_matches_the_torch_model_it_was_exported_from():
    z = np.load(MODEL_DIR / "reference.npz")
    model = get_model()
    feeds = {k: z[k] for k in ("x_t", "known", "mask", "t", "valid", "period", "text",
                               "text_null", "text_period")}
    out = model.run(feeds)
    assert out.shape == z["x0"].shape
    # int8 weight storage (models/training/quantize.py): measured max 0.013, mean 0.0021 of
    # outputs whose mean size is 0.22; a wrong or mis-exported network is off by O(1)
    err = np.abs(out - z["x0"])
    assert err.max() < 0.03 and err.mean() < 0.004, (err.max(), err.mean())


def test_config_is_the_source_of_rate_and_sizes():
    cfg = json.loads((MODEL_DIR / "config.json").read_text())
    assert cfg["fps"] == 20.0 and cfg["features"] == R.FEATURES
    assert len(cfg["mean"]) == len(cfg["std"]) == R.FEATURES
    assert (MODEL_DIR / "generator.onnx").stat().st_size < 40 * 2 ** 20


def test_missing_or_corrupt_model_names_the_file(tmp_path):
    with pytest.raises(MotionError, match="config.json.*make train"):
        Model(tmp_path)
    (tmp_path / "config.json").write_text((MODEL_DIR / "config.json").read_text())
    (tmp_path / "generator.onnx").write_bytes(b"not a model")
    with pytest.raises(MotionError, match="generator.onnx.*make train"):
        Model(tmp_path)


# ---- representation ---------------------------------------------------------------------------
def test_features_round_trip_a_real_clip_exactly(walk):
    x, (origin, yaw) = R.motion_to_features(walk)
    assert x.shape == (walk.num_frames, R.FEATURES)
    assert np.allclose(x[0, :2], 0) and np.allclose(x[0, 3:5], [0, 1])   # canonical start
    back, _ = R.features_to_motion(x, walk.fps, origin, yaw, walk.offsets)
    assert np.abs(back.positions() - walk.positions()).max() < 1e-9


def test_part_channels_cover_every_channel_once():
    seen = np.concatenate(list(R.PART_CHANNELS.values()))
    assert sorted(seen.tolist()) == list(range(R.FEATURES))


# ---- API ----------------------------------------------------------------------------------------
@pytest.mark.parametrize("kw, message", [
    ({"text": "  \x07 "}, "nothing to generate"),
    ({"text": "walk", "parts": {"tail": "wags"}}, "unknown part 'tail'"),
    ({"text": "walk", "seconds": 0}, "seconds"),
    ({"text": "walk", "seconds": 61}, "seconds"),
    ({"text": "walk", "fps": 0.5}, "fps"),
    ({"text": "walk", "fps": 241}, "fps"),
    ({"text": "walk", "steps": 0}, "steps"),
    ({"text": "walk", "guidance": -1}, "guidance"),
    ({"text": "walk", "guidance": float("nan")}, "guidance"),
    ({"text": "walk", "trajectory": {"points": [[0, 0], [0, 0]]}}, "one place"),
    ({"text": "walk", "trajectory": {"points": [[0, 0]]}}, "at least 2"),
    ({"text": "walk", "trajectory": {"points": [[0, 0], [1, float("inf")]]}}, "not finite"),
    ({"text": "walk", "variations": 0}, "variations"),
])
def test_bad_requests_are_one_clear_error(kw, message):
    with pytest.raises(MotionError, match=message):
        generate(Request(**kw))


def test_bad_edit_and_keyframes(walk):
    with pytest.raises(MotionError, match="outside the base"):
        gen(text="wave", edit={"base": walk, "parts": ["left_arm"], "frames": (10, 10_000)})
    with pytest.raises(MotionError, match="empty"):
        gen(text="wave", edit={"base": walk, "parts": ["left_arm"], "frames": (40, 40)})
    with pytest.raises(MotionError, match="unknown part"):
        gen(text="wave", edit={"base": walk, "parts": ["wing"], "frames": (0, 10)})
    keys = walk.slice(0, 2)
    with pytest.raises(MotionError, match="increase"):
        gen(text="walk", keyframes={"motion": keys, "frames": [30, 10]})
    with pytest.raises(MotionError, match="0..89"):
        gen(text="walk", keyframes={"motion": keys, "frames": [0, 90]})


def test_same_request_same_bits_and_variations_differ():
    a = gen(text="a person waves the right hand", seed=3, variations=2)
    b = gen(text="a person waves the right hand", seed=3, variations=2)
    for x, y in zip(a, b):
        assert np.array_equal(x.rotations, y.rotations)
        assert np.array_equal(x.root_translation, y.root_translation)
    assert not np.allclose(a[0].rotations, a[1].rotations, atol=1e-3)
    single = gen(text="a person waves the right hand", seed=4)[0]
    assert np.array_equal(single.rotations, a[1].rotations)       # variation k = seed + k


@pytest.mark.parametrize("solver", ["dpm2m", "eta1"])
def test_the_solver_ablations_are_deterministic_and_sample_otherwise(monkeypatch, solver):
    from core.generate import sampler
    ddim = gen(text="a person walks forward", seconds=3.0, seed=1)[0]
    monkeypatch.setattr(sampler, "SOLVER", solver)
    a, b = (gen(text="a person walks forward", seconds=3.0, seed=1)[0] for _ in range(2))
    assert np.array_equal(a.rotations, b.rotations)
    assert not np.allclose(a.rotations, ddim.rotations, atol=1e-3)
    assert np.linalg.norm(a.root_translation[-1, :2] - a.root_translation[0, :2]) > 1.0


def test_length_rate_and_meta():
    m = gen(text="a tired man walks forward, then waves", seconds=2.5, fps=24)[0]
    assert m.num_frames == 60 and m.fps == 24
    assert len(m.meta["periods"]) == 2 and m.meta["seed"] == 0
    assert np.all(np.isfinite(m.rotations))
    assert np.allclose(np.linalg.norm(m.rotations, axis=-1), 1.0)


def test_given_part_text_overrides_the_decomposition():
    m = gen(text="a person walks forward", parts={"left_arm": "raises the left hand"})[0]
    assert m.meta["parts"]["left_arm"] == "raises the left hand"
    assert m.meta["parts"]["left_leg"] == "walks forward"


@pytest.mark.parametrize("text, side, sign", [
    ("a person walks forward and turns left", "left", 1),
    ("someone walks forward and turns right", "right", -1)])
def test_a_turn_period_is_said_as_the_datas_walk_turn_and_turns_that_way(text, side, sign):
    from core.analysis import heading
    from core.text.vocabulary import content_parts
    for seed in (0, 1):
        m = gen(text=text, seconds=5.0, seed=seed)[0]
        walk_turn = content_parts(f"walk-turn-{side}")
        (period,) = m.meta["periods"]            # the walk and its turn: one period
        assert period["parts"]["left_leg"] == walk_turn["left_leg"]
        assert period["parts"]["trajectory"] == walk_turn["trajectory"]
        h = np.unwrap(heading(m.positions()))
        assert sign * (h[-1] - h[0]) > np.radians(60)     # was a right turn half the time


@pytest.mark.parametrize("text, turns", [
    ("walk forward, turn left, then keep walking", [0, 90, 0]),
    ("a man walks forward, then turns right", [0, -90]),       # said in order: not merged
    ("the soldier marches forward before turning left", [0, 90]),
    ("turn right. walk forward. wave with the right hand.", [-90, 0, 0]),
    ("a person runs forward, then turns right, then bows", [0, -90, 0])])
def test_a_turn_beside_other_periods_turns_on_its_own_frames(text, turns):
    from core.analysis import heading
    m = gen(text=text, seconds=8.0)[0]
    periods = m.meta["periods"]
    assert len(periods) == len(turns)            # the walk before the turn is not merged
    assert m.meta["implied_path"]["facing"] == "path"
    h = np.degrees(np.unwrap(heading(m.positions())))
    fp = compose.frame_periods(periods, m.num_frames)
    for k, want in enumerate(turns):
        own = np.flatnonzero(fp == k)
        assert h[own[-1]] - h[own[0]] == pytest.approx(want, abs=25), k
    # it stands through a standing period (after its first 0.2 s: the brake's last path
    # point) and goes through the others
    step = np.linalg.norm(np.diff(m.root_translation[:, :2], axis=0), axis=-1) * m.fps
    for k, p in enumerate(periods):
        moving = step[np.flatnonzero(fp[:-1] == k)][int(0.2 * m.fps):]
        still = p["parts"]["trajectory"] == V.IDLE["trajectory"]
        assert (moving.max() < 0.05) if still else (np.median(moving) > 0.8), k


@pytest.mark.parametrize("text, seconds, turned, ends", [
    ("he walks forward, turns around and walks back", 10.0, 180, 1.3),  # back where he began
    ("a person turns around", 4.0, 180, 0.5),               # on the spot (it never turned)
    ("she turns around, then waves", 6.0, 180, 0.5),
    ("the kid turns left, then waves with his left hand", 8.0, 90, 0.5)])
def test_a_turn_around_turns_180_degrees_and_a_turn_standing_turns_on_the_spot(
        text, seconds, turned, ends):
    from core.analysis import heading
    for seed in (0, 1):
        m = gen(text=text, seconds=seconds, seed=seed)[0]
        h = np.degrees(np.unwrap(heading(m.positions())))
        assert h[-1] - h[0] == pytest.approx(turned, abs=25), seed
        r = m.root_translation
        assert np.linalg.norm(r[-1, :2] - r[0, :2]) < ends, seed


def test_a_turning_path_keeps_to_what_a_walk_can_do():
    from core.analysis import heading
    def path(text, seconds):
        req = Request(text=text, seconds=seconds).validated()[0]
        return compose.implied_path(req, compose.plan(req))
    # a said distance no gait walks in its time: no path (30 m/s had been asked of the legs)
    assert path("a person runs forward 100 metres, then turns right", 4.0) is None
    # the last time is the request's end, at any length (under 0.1 s: one point, an error)
    for seconds in (0.05, 0.3, 7.25):
        p = path("a person walks forward, then turns left, then waves", seconds)
        assert p["times"][-1] == 1.0 and len(p["points"]) >= 2
    # a walked turn takes about the data's time in mid-period: at 30 s it turns within 4 m of
    # path (over its whole 6 s period: 5.6 m, an arc 4.5 m wide)
    seg = np.diff(np.array(path("walk forward, turn left, then keep walking", 30.0)["points"]),
                  axis=0)
    way = np.degrees(np.unwrap(np.arctan2(seg[:, 1], seg[:, 0])))
    turning = (way > -81) & (way < -9)
    assert 0 < np.linalg.norm(seg[turning], axis=-1).sum() < 4.0
    # a said way back after a turn around is the way out; a slow walk's turn is slow too
    m = gen(text="a person walks forward 3 metres, turns around and walks back", seconds=10.0)[0]
    r = m.root_translation
    assert abs(r[-1, 1] - r[0, 1]) < 0.3                       # 2.3 m behind the start before
    slow = np.array(path("a person walks forward slowly, then turns left, then walks slowly",
                         8.0)["points"])
    t = np.array(path("a person walks forward slowly, then turns left, then walks slowly",
                      8.0)["times"]) * 8.0
    assert (np.linalg.norm(np.diff(slow, axis=0), axis=-1) / np.diff(t)).max() < 0.9
    # "back" right after a turn around is the way it came, not a backward walk
    for text, legs in (("soldier marches four steps, does an about-face, marches four steps "
                        "back", "walks forward four steps"),
                       ("a man runs forward, then turns around and runs back", "runs forward")):
        req = Request(text=text, seconds=10.0).validated()[0]
        assert compose.plan(req)[-1]["parts"]["left_leg"] == legs
        assert compose.implied_path(req, compose.plan(req))["facing"] == "path"
    # a turn around that no path takes keeps the decomposer's words (it walked a quarter turn)
    req = Request(text="a person turns around, then sits down", seconds=6.0).validated()[0]
    assert compose.plan(req)[0]["parts"]["trajectory"] == "turns around"
    assert compose.implied_path(req, compose.plan(req)) is None
    h = np.degrees(np.unwrap(heading(gen(text="a person turns around", seconds=4.0)[0]
                                     .positions())))
    assert h[-1] - h[0] == pytest.approx(180, abs=25)


@pytest.mark.parametrize("phrase, said", [
    ("walks away", "walks forward"), ("walk off quickly", "walk forward quickly"),
    ("walks back to the start", "walks forward to the start"), ("wanders off", "wanders forward"),
    ("walks with his hands behind his back", None), ("walks off balance", None),
    ("walks off the stage", None), ("walks forward 3 metres and back", None)])
def test_only_a_gaits_own_way_away_is_said_forward(phrase, said):
    walk = {"trajectory": "moves forward", "left_leg": "walks forward",
            "right_leg": "walks forward"}
    assert compose._forward_said({"text": phrase, "parts": walk}) == (said or phrase)


def test_a_gait_that_goes_away_is_said_forward_and_steps():
    from core.analysis import body_axes
    req = Request(text="a person bows, then walks away", seconds=6.0)
    assert [p["text"] for p in compose.plan(req.validated()[0])] == ["bows", "walks forward"]
    for seed in range(8):      # said "away": 0-1.3 steps a second, 0.03-0.72 m/s in 7 of 8
        m = gen(text=req.text, seconds=6.0, seed=seed)[0]
        p = m.positions()
        lead = np.sign(np.sum((p[:, JOINT_INDEX["left_ankle"], :2]
                               - p[:, JOINT_INDEX["right_ankle"], :2])
                              * body_axes(p)[1][:, :2], -1))
        half = m.num_frames // 2                 # the walk
        assert (np.diff(lead[half:]) != 0).sum() / (half / m.fps) > 1.2, seed
        assert np.linalg.norm(p[-1, 0, :2] - p[half, 0, :2]) / (half / m.fps) > 0.75, seed


def test_a_turning_path_eases_between_its_periods_and_walks_a_said_distance():
    req = Request(text="walks forward 4 metres, then turns left, then walks", seconds=9.0)
    req = req.validated()[0]
    periods = compose.plan(req)
    path = compose.implied_path(req, periods)
    assert path == compose.turning_path(req, periods)
    p, t = np.array(path["points"]), np.array(path["times"]) * req.seconds
    v = np.linalg.norm(np.diff(p, axis=0), axis=-1) / np.diff(t)
    assert v[0] < 0.5 and v[-1] < 0.5               # from and to standing
    assert np.abs(np.diff(v)).max() < 0.5           # no jump between the periods
    first = t < req.seconds * periods[0]["weight"] / sum(q["weight"] for q in periods)
    assert np.linalg.norm(p[first][-1] - p[0]) == pytest.approx(4.0, abs=0.15)
    # a turn beside a backward walk, or a path, edit or loop asked: no turning path
    for other in (dict(text="walks backward, then turns left"),
                  dict(text="walks forward, then turns left, then waves", loop=True)):
        r = Request(seconds=6.0, **other).validated()[0]
        assert compose.turning_path(r, compose.plan(r)) is None


@pytest.mark.parametrize("parts, said", [
    ({"left_arm": "lifts the arm up high"}, {"left_arm": "lifts the left arm up high"}),
    ({"left_arm": "waves"}, {"left_arm": "waves with the left hand"}),
    ({"right_arm": "Raises the hand."}, {"right_arm": "Raises the right hand."}),
    ({"left_leg": "kicks"}, {"left_leg": "kicks with the left leg"}),
    ({"left_arm": "waves the left hand"}, None), ({"left_arm": "raises both hands"}, None),
    ({"left_arm": "claps the hands"}, None), ({"left_leg": "walks forward"}, None),
    ({"left_arm": "swings naturally"}, None), ({"left_arm": V.IDLE["left_arm"]}, None),
    ({"left_arm": "waves?"}, {"left_arm": "waves with the left hand"}),
    ({"left_arm": "clenches the fist"}, {"left_arm": "clenches the left fist"}),
    ({"left_arm": "raises the other arm"}, None), ({"left_arm": "waves the left-hand"}, None),
    # the part given the text is the one it moves
    ({"right_arm": "raise it above the head"},
     {"right_arm": "raise the right hand above the head"}),
    ({"left_arm": "raises the right hand"}, {"left_arm": "raises the left hand"}),
    ({"left_leg": "kicks with the Right foot"}, {"left_leg": "kicks with the left foot"}),
    ({"right_arm": "points to the left"}, None)])
def test_a_one_sided_part_text_without_a_side_is_said_with_its_own(parts, said):
    # also in a text of two periods: the first limb named gets the side
    assert compose.with_sides({"left_arm": "raises the hand, then lowers it"}) == {
        "left_arm": "raises the left hand, then lowers it"}
    assert compose.with_sides(parts) == (said or parts)
    (p,) = compose.plan(Request(parts=parts).validated()[0])
    part = next(iter(parts))
    other = part.replace("left", "right") if "left" in part else part.replace("right", "left")
    if said and "arm" in part:          # the other arm is not given the action any more
        assert p["parts"][other] == V.IDLE[other]
    assert p["parts"][part] == (said or parts)[part]


def test_part_texts_alone_are_said_as_one_sentence_and_decomposed():
    from core.generate import compose

    def plan(**kw):
        (p,) = compose.plan(Request(**kw).validated()[0])
        return p
    p = plan(parts={"right_arm": "waves the right hand", "left_leg": "walks forward",
                    "right_leg": "walks forward", "trajectory": "moves forward"})
    assert p["text"] == "a person walks forward and waves the right hand"
    assert p["parts"]["left_arm"] == "swings naturally"      # the walk's, not the idle text
    assert p["parts"]["right_arm"] == "waves the right hand"
    # a trajectory is said only when no leg says where the body goes
    p = plan(parts={"right_arm": "waves the right hand", "trajectory": "moves forward"},
             style="tired")
    assert p["text"] == "a tired person waves the right hand and moves forward"
    # a part text the decomposer does not know stays on its part: the rest idle, not juggling
    p = plan(parts={"left_arm": "juggles", "left_leg": "walks forward", "right_leg": "walks forward"})
    assert p["parts"]["left_arm"] == "juggles" and p["parts"]["torso"] == "stays upright"
    assert p["parts"]["trajectory"] == "moves forward"
    p = plan(parts={"head": "schaut nach links"})
    assert p["parts"]["left_leg"] == "stands still"
    assert p["parts"]["right_arm"] == "hangs relaxed at the side"
    # one leg told to walk: the sentence's walk moves the other leg too
    assert plan(parts={"left_leg": "walks forward"})["parts"]["right_leg"] == "walks forward"
    # a phrase's full stop does not end the sentence (one period, the given texts kept)
    p = plan(parts={"left_leg": "walks forward.", "right_leg": "walks forward.",
                    "left_arm": "waves the left hand."})
    assert p["text"] == "a person walks forward and waves the left hand"
    assert p["parts"]["left_leg"] == "walks forward." and p["parts"]["trajectory"] == "moves forward"
    # with a text, given part texts override its own (two sides of one action said as both:
    # test_two_sides_told_the_same_action_are_said_as_both)
    p = plan(text="a person walks forward", parts={"left_arm": "raises the left hand"})
    assert p["parts"]["left_arm"] == "raises the left hand"
    assert p["text"] == "a person walks forward"
    # only idle texts given: no sentence, the given texts kept
    p = plan(parts={"left_arm": "hangs relaxed at the side"})
    assert p["text"] is None and p["parts"]["right_arm"] == "hangs relaxed at the side"


@pytest.mark.parametrize("left, right, both", [
    ("raises the left hand", "raises the right hand", "raises both hands"),
    ("lifts the left arm up", "lifts the right arm up", "lifts both arms up"),
    ("kicks with the left foot", "kicks with the right foot", "kicks with both feet")])
def test_two_sides_told_the_same_action_are_said_as_both(left, right, both):
    from core.generate import compose
    limb = "leg" if "foot" in left else "arm"
    out = compose.both_sides({f"left_{limb}": left, f"right_{limb}": right, "head": "nods"})
    assert out == {f"left_{limb}": both, f"right_{limb}": both, "head": "nods"}
    # different actions, or one side only, stay as given
    mixed = {"left_arm": "raises the left hand", "right_arm": "waves the right hand"}
    assert compose.both_sides(mixed) == mixed
    assert compose.both_sides({"left_arm": left}) == {"left_arm": left}
    # beside a text too (a walk with both arms told "raises the ... hand" kept them idle)
    (p,) = compose.plan(Request(text="a person walks forward", parts={
        f"left_{limb}": left, f"right_{limb}": right}).validated()[0])
    assert p["parts"][f"left_{limb}"] == p["parts"][f"right_{limb}"] == both


WALKING = {"left_leg": "walks forward", "right_leg": "walks forward"}


@pytest.mark.parametrize("parts, later", [
    ({"left_arm": "waves the left hand", "right_arm": "raises the right hand"}, ["right_arm"]),
    ({"left_arm": "lifts the left arm", "right_arm": "waves hello", **WALKING}, ["right_arm"]),
    ({"left_arm": "raises the left hand", "right_arm": "raises the right hand"}, []),  # both
    ({"left_arm": "hangs relaxed at the side", "right_arm": "waves the right hand", **WALKING},
     ["left_arm"]),
    ({"right_arm": "keeps the right arm down", "trajectory": "moves forward"}, ["right_arm"]),
    ({"left_arm": "hangs relaxed at the side", "right_arm": "hangs relaxed at the side",
      "left_leg": "runs", "right_leg": "runs"}, ["left_arm", "right_arm"]),
    ({"left_arm": "hangs relaxed at the side", "right_arm": "waves the right hand",
      "left_leg": "stands still", "right_leg": "stands still"}, []),     # standing: the data's
    ({"left_arm": "waves the left hand", **WALKING}, []),
    # the same action in other words is no conflict
    ({"left_arm": "waves with the left hand", "right_arm": "waves"}, []),
    ({"left_arm": "lifts the left arm", "right_arm": "raises the right arm"}, []),
])
def test_arms_no_sample_shows_beside_the_rest_come_afterwards(parts, later):
    from core.generate import compose
    assert compose.later_arms(Request(parts=parts).validated()[0]) == later
    # never for text requests or loops (an edit of every frame would undo the loop)
    assert compose.later_arms(Request(text="a person walks", parts=parts).validated()[0]) == []
    assert compose.later_arms(Request(parts=parts, loop=True).validated()[0]) == []


def test_an_arm_generated_afterwards_leaves_the_rest_as_generated_first():
    parts = {"right_arm": "raises the right hand", "left_arm": "hangs relaxed at the side",
             **WALKING}
    first = {k: v for k, v in parts.items() if k != "left_arm"}
    a, b = gen(parts=parts, seconds=4.0, variations=2)
    ref = gen(parts=first, seconds=4.0, variations=2)
    arm = PART_INDICES["left_arm"]
    rest = [j for j in range(22) if j not in arm]
    for m, r in zip((a, b), ref):
        assert np.array_equal(m.rotations[:, rest], r.rotations[:, rest])
        assert np.array_equal(m.root_translation, r.root_translation)
        assert np.abs(m.rotations[:, arm] - r.rotations[:, arm]).max() > 0.05
        assert m.meta["arms_later"] == ["left_arm"]
        assert m.meta["parts"]["left_arm"] == "hangs relaxed at the side"
    assert not np.array_equal(a.rotations, b.rotations)         # each variation its own


@pytest.mark.parametrize("text, end", [
    ("a person walks backwards", (0.0, 5.4)),
    ("a man walks backward slowly", (0.0, 5.4)),
    ("a person walks sideways to the left tiredly", (5.4, 0.0)),     # the side in the text
    ("someone steps sideways to the right", (-5.4, 0.0)),
    ("someone steps to the right", (-5.4, 0.0)),         # steps to a side: a sideways walk
    ("someone walks to the right", None),                # a walk to a side said without it
    ("a person walks forward", None), ("a person walks forward and turns left", None),
    ("a person runs backwards", (0.0, 5.4)),             # no data of it: a quick backward walk
    ("a person walks backwards, then waves", (0.0, 3.6)),   # its period's 4 s, then still
    ("a person waves the left hand", None),
    ("a person walks forward about 3 metres", (0.0, -3.0)),          # a said distance
    ("a woman runs forward about 9 metres", (0.0, -9.0)),
    ("somebody walks forward 10 feet", (0.0, -3.048)),
    ("walks backwards 3 meters", (0.0, 3.0)),
    ("a person walks forward 2 km", None),               # no walk is that fast: the network's
    ("a person walks backwards 60 metres", (0.0, 5.4)),  # ... and backward, the usual speed
    ("a person runs backwards 3 metres", (0.0, 3.0)),
    ("a person walks forward and turns left about 3 metres", None),
    ("a person walks forward 3 metres and back", None),      # it comes back: not a line
    ("someone sprints forward 10 metres", (0.0, -10.0)),
    ("a person walks forward 14 metres", None),              # 2.3 m/s: no walk is that fast
    ("a person walks forward holding a 2 m pole", None),     # the pole's size, not a distance
    ("someone steps sideways to the right about 2 metres", (-2.0, 0.0)),   # a step's distance
    ("a person walks sideways to the right 14 metres", (-5.4, 0.0))])
def test_a_lone_backward_sideways_or_measured_walk_implies_its_path(text, end):
    from core.generate import compose
    req = Request(text=text, seconds=6.0).validated()[0]
    path = compose.implied_path(req, compose.plan(req))
    assert (path and tuple(path["points"][-1])) == (end and tuple(end))
    if path:
        assert path["facing"] == 0.0 and path["points"][0] == [0.0, 0.0]
        held = Request(text=text, seconds=6.0, trajectory={"points": [[0, 0], [1, 0]]})
        assert compose.implied_path(held.validated()[0], compose.plan(req)) is None


@pytest.mark.parametrize("text, seconds, metres", [
    ("a person walks forward about 3 metres", 3.0, 3.0),
    ("a tired man runs forward about 8 metres", 4.0, 8.0)])
def test_a_said_distance_is_walked(text, seconds, metres):
    m = gen(text=text, seconds=seconds)[0]
    travel = m.root_translation[-1, :2] - m.root_translation[0, :2]
    assert travel == pytest.approx([0.0, -metres], abs=1e-6)


@pytest.mark.parametrize("text, ends", [
    ("a person walks forward 4 metres, then waves the right hand", [(0, -4), (0, -4)]),
    ("someone waves, then walks forward 5 meters", [(0, 0), (0, -5)]),
    ("a person walks backward 2 metres, then claps", [(0, 2), (0, 2)]),
    ("a woman runs forward 10 metres, then raises both hands", [(0, -10), (0, -10)]),
    # moves back to back (a boundary rounded down once gave two points the same time)
    ("a person walks forward 3 metres, then walks backward 2 metres", [(0, -3), (0, -1)]),
    ("a person walks forward 3 metres, then walks forward 2 metres", [(0, -3), (0, -5)]),
    # backward or sideways with no distance: walked as a lone one is (IMPLIED_SPEED); a
    # forward gait beside one at the data's pace (compose.PACED_SPEEDS)
    ("a person steps sideways to the left, then bows", [(4.8, 0), (4.8, 0)]),
    ("a man runs forward, then walks backward", [(0, -9.4629), (0, -5.3486)]),
    ("a person walks backward, then turns left", None),              # where the turn goes
    ("a person walks forward, then waves", None),                   # no distance said
    ("a person walks forward 40 metres, then waves", None),         # no walk is that fast
    ("a person waves, then claps", None)])
def test_a_said_distance_in_one_of_several_periods_is_walked_there(text, ends):
    """Each period stays in place or moves straight its said distance; the path holds still
    through the others and eases in and out of the move."""
    from core.generate import compose
    from core.trajectory import sample_path
    req = Request(text=text, seconds=8.0).validated()[0]
    periods = compose.plan(req)
    path = compose.implied_path(req, periods)
    if ends is None:
        assert path is None
        return
    assert len(periods) == 2 and path["facing"] == 0.0
    pos, _ = sample_path(path, 241, 30.0)
    fp = compose.frame_periods(periods, 241)
    for k, end in enumerate(ends):
        fr = np.flatnonzero(fp == k)
        # (the path's times are fractions of the motion; a period's frames are rounded: a
        # run still braking there is 1.2 cm off)
        assert pos[fr[-1]] == pytest.approx(end, abs=0.02)
        if tuple(end) == (tuple(ends[k - 1]) if k else (0, 0)):          # stays in place
            assert np.ptp(pos[fr], axis=0).max() < 0.01
        else:                        # eases in: its first 0.2 s at under half the mean speed
            speed = np.linalg.norm(np.diff(pos[fr], axis=0), axis=1) * 30.0
            assert speed[:6].max() < 0.5 * speed.mean()
    m = gen(text=text, seconds=8.0)[0]
    assert m.meta["implied_path"] == path
    assert M.control_metrics(m, path)["avg_err_m"] < 1e-9
    # the path says the length; the periods' texts no longer do (said beside another period,
    # it bent the walk forward)
    said = [p["text"] for p in m.meta["periods"]] + [
        t for p in m.meta["periods"] for t in p["parts"].values() if t]
    assert all(compose.said_distance(t) is None for t in said)


@pytest.mark.parametrize("text, bare", [
    ("walks forward 4 metres", "walks forward"), ("jogs forward 8 m", "jogs forward"),
    ("walks 10 feet forward", "walks forward"), ("walks forward half a metre", "walks forward"),
    ("moves forward about 3 metres", "moves forward"),
    ("walks forward 3m, then", "walks forward, then"),
    ("walks forward a hundred metres.", "walks forward."),
    ("walks forward holding a 2 m pole", "walks forward holding a 2 m pole"),     # a size
    ("walks forward", "walks forward")])
def test_a_said_distance_is_left_out_as_typed(text, bare):
    from core.generate import compose
    assert compose.without_distance(text) == bare


@pytest.mark.parametrize("text, metres", [
    ("moves forward about 3 metres", 3.0), ("moves forward 10 feet", 3.048),
    ("moves forward 3m", 3.0), ("moves forward three metres.", 3.0),
    ("moves forward a metre", 1.0), ("moves forward", None), ("moves forward 2 times", None),
    ("moves forward carrying a 2 m pole", None), ("moves 4 m with a 1 m stick", 4.0),
    ("moves forward a hundred metres", 100.0), ("moves forward one hundred metres", 100.0),
    ("moves forward a hundred feet", 30.48), ("moves forward a 30 m distance", 30.0),
    ("moves forward that 3 metres", 3.0)])
def test_a_said_distance_is_read_as_typed(text, metres):
    from core.generate import compose
    assert compose.said_distance(text) == (None if metres is None else pytest.approx(metres))


@pytest.mark.parametrize("text, steps", [
    ("takes three steps forward", 3.0), ("walks 5 paces.", 5.0), ("a couple of steps", 2.0),
    ("a single step back", 1.0), ("step back a few steps", 3.0), ("takes a step", 1.0),
    ("walks with heavy steps", None), ("steps forward", None), ("walks forward", None),
    ("takes two small steps back", 2.0), ("half a step", 0.5), ("takes 0 steps", None),
    ("does a two step dance", None), ("walks up a few steps", None),      # a dance, stairs
    ("she backs up a few steps", 3.0), ("walks up", None),
    ("takes 3 steps.", 3.0)])
def test_a_count_of_steps_is_read_as_typed(text, steps):
    from core.generate import compose
    assert compose.said_steps(text) == steps


@pytest.mark.parametrize("text, seconds, way, steps", [
    ("a person takes three steps forward", 6.0, "forward", 3),
    ("she steps back two paces", 6.0, "backward", 2),
    ("takes four steps to the left", 8.0, "left", 4),
    ("a man runs eight steps forward and stops", 6.0, "run", 8)])
def test_a_count_of_steps_is_walked_at_the_datas_pace_then_the_body_stands(
        text, seconds, way, steps):
    """The steps take the data's time (compose.STEP_PACE) and its distance; the rest of the
    request stands still (legs and ground idle); the path is followed exactly."""
    from core.generate import compose
    gait = "run" if way == "run" else "walk"
    per_second, lengths = compose.STEP_PACE[gait]
    metres = steps * lengths["forward" if way == "run" else way]
    m = gen(text=text, seconds=seconds)[0]
    periods = m.meta["periods"]
    assert len(periods) == 2 and periods[1]["parts"]["trajectory"] == V.IDLE["trajectory"]
    assert all(periods[1]["parts"][k] == V.IDLE[k] for k in ("left_leg", "right_leg"))
    assert periods[0]["weight"] == pytest.approx(steps / per_second + compose.MOVE_EASE)
    assert sum(p["weight"] for p in periods) == pytest.approx(seconds)
    ground = m.root_translation[:, :2] - m.root_translation[0, :2]
    end = np.array(compose.IMPLIED_DIRECTIONS["forward" if way == "run" else way]) * metres
    assert ground[-1] == pytest.approx(end, abs=1e-6)
    moved = np.linalg.norm(ground - ground[-1], axis=1) > 1e-6
    assert np.flatnonzero(moved)[-1] / m.fps <= periods[0]["weight"] + 0.05
    assert M.control_metrics(m, m.meta["implied_path"])["avg_err_m"] < 1e-9


@pytest.mark.parametrize("text, seconds", [
    ("a person backs up slowly", 6.0),               # the decomposer's "a few steps": unsaid
    ("a person walks forward ten steps", 4.0),        # no time left to stand
    ("takes three steps forward", 1.5)])
def test_steps_the_words_do_not_count_or_that_fill_the_request_are_one_period(text, seconds):
    from core.generate import compose
    req = Request(text=text, seconds=seconds).validated()[0]
    assert len(compose.plan(req)) == 1


def test_counted_steps_one_after_another_are_each_timed_and_then_the_body_stands():
    from core.generate import compose
    req = Request(text="a person takes three steps forward and two steps back",
                  seconds=10.0).validated()[0]
    periods = compose.plan(req)
    per_second = compose.STEP_PACE["walk"][0]
    assert [p["weight"] for p in periods] == pytest.approx(
        [3 / per_second + compose.MOVE_EASE, 2 / per_second + compose.MOVE_EASE,
         10.0 - 5 / per_second - 2 * compose.MOVE_EASE])
    assert periods[2]["parts"]["trajectory"] == V.IDLE["trajectory"]
    lengths = compose.STEP_PACE["walk"][1]
    end = compose.implied_path(req, periods)["points"][-1]
    assert end == pytest.approx([0.0, -3 * lengths["forward"] + 2 * lengths["backward"]])


@pytest.mark.parametrize("text", ["a person takes three steps diagonally to the left",
                                  "a person does a two step dance"])
def test_counted_steps_that_go_no_straight_way_or_are_no_walk_imply_no_path(text):
    from core.generate import compose
    req = Request(text=text, seconds=6.0).validated()[0]
    assert compose.implied_path(req, compose.plan(req)) is None


def test_a_count_of_steps_beside_another_period_times_the_steps():
    from core.generate import compose
    req = Request(text="takes one step backwards, then waves", seconds=6.0).validated()[0]
    periods = compose.plan(req)
    assert [p.get("steps") for p in periods] == [1.0, None]
    assert periods[0]["weight"] == pytest.approx(1 / compose.STEP_PACE["walk"][0]
                                                 + compose.MOVE_EASE)
    path = compose.implied_path(req, periods)
    assert path["points"][-1] == [0.0, compose.STEP_PACE["walk"][1]["backward"]]


def test_walking_backwards_goes_backwards_facing_forward():
    m = gen(text="a person walks backwards", seconds=4.0)[0]
    assert m.meta["implied_path"]["points"][-1] == [0.0, 3.6]
    root = m.root_translation
    assert root[-1, 1] - root[0, 1] == pytest.approx(3.6, abs=1e-6)        # +Y: behind it
    assert np.abs(root[:, 0]).max() < 1e-9
    # it faces -Y throughout (the pelvis' heading the path's, 0)
    assert M.control_metrics(m, m.meta["implied_path"])["facing_err_max_deg"] < 1e-6


def test_a_said_turn_keeps_the_style_as_an_adjective():
    from core.generate import compose
    (p,) = compose.plan(Request(text="a person walks forward and turns left tiredly").validated()[0])
    assert p["text"] == "a tired person walks forward turning left"
    q = compose.plan(Request(text="a person runs, then turns right like an old man").validated()[0])
    assert [x["text"] for x in q] == ["an elderly person runs",
                                      "an elderly person walks forward turning right"]


def test_an_edit_carries_text_only_for_the_edited_parts(walk):
    edit = {"base": walk.slice(0, 60), "parts": ["left_arm"], "frames": [10, 50]}
    m = gen(text="a person waves the left hand", edit=edit)[0]
    assert m.meta["parts"]["left_arm"] == "waves the left hand"
    assert all(t is None for p, t in m.meta["parts"].items() if p != "left_arm")


def test_progress_reports_and_cancels():
    seen = []
    gen(text="a person walks", progress=lambda f, msg: seen.append(f))
    assert seen[0] == 0.0 and seen[-1] == 1.0 and seen == sorted(seen)
    with pytest.raises(Cancelled):
        gen(text="a person walks", progress=lambda f, msg: f < 0.3)


# ---- exact constraints ------------------------------------------------------------------------
@pytest.mark.parametrize("parts, frames", [(["left_arm"], (30, 90)),
                                           (["left_arm", "right_arm", "head"], (0, 50)),
                                           (["torso"], (60, 120)),
                                           (["trajectory", "left_leg", "right_leg"], (20, 80))])
def test_edit_keeps_everything_outside_bit_for_bit(walk, parts, frames):
    base = walk.slice(0, 120)
    out = gen(text="a person waves the left hand",
              edit={"base": base, "parts": parts, "frames": frames})[0]
    assert out.num_frames == base.num_frames and out.fps == base.fps
    e = M.edit_metrics(base, out, parts, frames)
    assert e["outside_mm"] == 0.0
    if {"torso", "trajectory"} & set(parts):
        # the pelvis quaternion carries both the heading (trajectory) and the tilt (torso):
        # the part left alone is read back from a new quaternion, equal to machine precision
        assert e["outside_deg"] < 1e-9
    else:
        assert e["outside_deg"] == 0.0
    # something did change (a torso edit under an arm text moves it least: 0.99 deg mean)
    assert e["inside_deg"] > 0.1
    outside = np.ones(120, bool)
    outside[frames[0]:frames[1]] = False
    assert np.array_equal(out.rotations[outside], base.rotations[outside])


def test_path_is_followed_exactly():
    traj = {"points": [[0, 0], [0, -4], [3, -6]], "facing": "path"}
    m = gen(text="a person walks", seconds=6.0, trajectory=traj)[0]
    c = M.control_metrics(m, traj)
    assert c["avg_err_m"] < 1e-9 and c["facing_err_max_deg"] < 1e-6


@pytest.mark.parametrize("text, facing, turned", [
    ("a person walks backwards", "path", 180.0),
    ("a person walks backwards", "fixed", 180.0),
    ("a person walks sideways to the left", "path", -90.0),
    ("a person walks forward", "path", None),
    ("a person walks backwards", 30.0, None)])             # a facing in degrees is kept
def test_a_gait_said_another_way_goes_that_way_along_a_path(text, facing, turned):
    traj = {"points": [[0, 0], [0, -4], [3, -6]], "facing": facing}
    m = gen(text=text, seconds=6.0, trajectory=traj)[0]
    assert m.meta.get("path_turned_deg") == turned
    c = M.control_metrics(m, traj)              # the chest turned by as much from the path
    assert c["avg_err_m"] < 1e-9 and c["facing_err_max_deg"] < 1e-6
    if facing == "path":
        way = Q.heading_of(np.diff(m.root_translation[:, :2], axis=0))   # where it goes
        off = Q.yaw(m.rotations[1:, 0]) - way - np.deg2rad(turned or 0.0)
        assert np.median(np.abs(np.angle(np.exp(1j * off)))) < np.deg2rad(1.0)


def test_on_a_path_a_planted_heel_keeps_still(monkeypatch):
    seen = {}
    plant = P.plant_feet
    monkeypatch.setattr(P, "plant_feet", lambda m, c, *a, **k: (seen.setdefault("c", c),
                                                                   plant(m, c, *a, **k))[1])
    traj = {"points": [[0, 0], [1.0, -2.0], [0, -4.0], [-1.0, -6.0]]}
    m = gen(text="a person walks", seconds=6.0, trajectory=traj)[0]
    assert M.control_metrics(m, traj)["avg_err_m"] < 1e-9
    pos, c = m.positions(), seen["c"]
    for col, ankle in ((0, "left_ankle"), (2, "right_ankle")):
        down = c[1:, col] & c[:-1, col]
        step = np.linalg.norm(np.diff(pos[:, JOINT_INDEX[ankle], :2], axis=0), axis=-1)
        # the path is laid before the feet are planted (planted first, the path dragged
        # them: up to 12 cm a frame). The most is the heel rolling off in a contact's last
        # two frames: 0.1-5.4 mm a frame over seeds 0-3
        assert down.sum() > 30 and step[down].max() < 0.01


def test_a_looped_path_keeps_the_paths_heading():
    traj = {"points": [[0, 0], [0, -4], [3, -6]], "facing": "path"}
    m = gen(text="a person walks", seconds=6.0, trajectory=traj, loop=True)[0]
    c = M.control_metrics(m, traj)
    assert c["avg_err_m"] < 1e-9 and c["facing_err_max_deg"] < 1e-6


def test_a_60_s_motion_at_any_rate_can_be_edited():
    from core.motion import Motion
    from core.skeleton import REST_OFFSETS
    fps = 23.976
    n = int(round(60 * fps))                 # what a 60 s request gets: 60.02 s
    still = lambda n: Motion(fps, np.tile([0.0, 0.0, 0.96], (n, 1)),  # noqa: E731
                             np.tile([1.0, 0.0, 0.0, 0.0], (n, 22, 1)), REST_OFFSETS.copy())
    edit = lambda n: Request(text="waves", edit={"base": still(n), "parts": ["left_arm"],  # noqa
                                                 "frames": (0, n)})
    edit(n).validated()
    with pytest.raises(MotionError, match="at most 60 s"):
        edit(n + 1).validated()


def test_keyframes_are_hit_exactly(walk):
    idx = [0, 45, 89]
    keys = walk.slice(0, 3)
    keys.rotations, keys.root_translation = walk.rotations[idx], walk.root_translation[idx]
    m = gen(text="a person walks forward", keyframes={"motion": keys, "frames": idx})[0]
    assert np.rad2deg(Q.angle_between(m.rotations[idx], keys.rotations)).max() < 1e-6
    assert np.abs(m.root_translation[idx] - keys.root_translation).max() < 1e-9


def test_loop_continues_into_the_first_frame():
    m = gen(text="a person waves both hands", loop=True)[0]
    deg, dz = P.loop_error(m)
    assert deg < 1.0 and dz < 1e-3


@pytest.mark.parametrize("frames", [(0, 60), (0, 30), (30, 120), (20, 90)])
def test_an_edited_loop_still_loops(frames):
    """A loop edited from its first frame (the base's last frame must run into the edit): it
    looped 25-111 deg off, the edit's kept draft and the loop's tie taking the first frame."""
    base = gen(text="a person walks forward", seconds=4.0, loop=True)[0]
    edit = {"base": base, "parts": ["left_arm"], "frames": frames}
    for seed in (0, 1):
        m = gen(text="waves the left hand", seed=seed, loop=True, edit=edit)[0]
        e = M.edit_metrics(base, m, ["left_arm"], frames)
        assert P.loop_error(m)[0] < 0.5 and e["outside_deg"] == 0.0 and e["outside_mm"] == 0.0
        assert e["inside_deg"] > 10.0


def test_long_motion_has_no_seam_between_windows():
    m = gen(text="a person walks forward, then runs forward", seconds=24.0)[0]
    assert m.num_frames == 720
    pos = m.positions()
    acc = np.linalg.norm(np.diff(pos, n=2, axis=0), axis=-1).max(axis=-1)   # per frame
    # window seams at model frames 160, 280, ... (20 fps) -> output frames x 1.5
    seams = [int(160 * 1.5), int(280 * 1.5)]
    around = np.concatenate([acc[s - 3:s + 3] for s in seams])
    assert around.max() < 4 * np.percentile(acc, 99)


def test_smoothing_filters_each_group_by_its_own_width_and_never_the_contacts():
    rng = np.random.default_rng(0)
    x = rng.standard_normal((80, R.FEATURES))
    x[:, R.CONTACTS] = rng.random((80, 4)) > 0.5
    sig = {"root_xy": 3.0, "height": 0.0, "heading": 1.0, "pose": 2.0}
    y = P.smooth_features(x, sig)
    assert np.array_equal(y[:, 2], x[:, 2])                        # sigma 0: untouched
    assert np.array_equal(y[:, R.CONTACTS], x[:, R.CONTACTS])
    rough = lambda a: np.abs(np.diff(a, 2, axis=0)).mean()          # noqa: E731
    assert rough(y[:, 0:2]) < rough(y[:, 5:11]) < rough(y[:, 3:5]) < 0.5 * rough(x[:, 3:5])
    const = np.ones((30, R.FEATURES))                              # a constant stays itself
    assert np.allclose(P.smooth_features(const, sig), const)


# ---- post-processing ----------------------------------------------------------------------------
def test_planting_feet_locks_contacts_and_touches_only_legs(walk):
    m = walk.slice(0, 90)
    noisy = m.copy()
    rng = np.random.default_rng(0)
    for j in PART_INDICES["left_leg"] + PART_INDICES["right_leg"]:
        noisy.rotations[:, j] = Q.mul(noisy.rotations[:, j],
                                      Q.from_axis_angle(np.array([1.0, 0, 0]),
                                                        0.08 * rng.standard_normal(90)))
    contacts = m.foot_contacts()
    fixed = P.plant_feet(noisy, contacts)
    ankle = JOINT_INDEX["left_ankle"]
    step = lambda x: np.linalg.norm(np.diff(x.positions()[:, ankle], axis=0), axis=-1)  # noqa
    both = contacts[1:, 0] & contacts[:-1, 0]
    assert step(fixed)[both].mean() < 0.5 * step(noisy)[both].mean()
    legs = set(PART_INDICES["left_leg"] + PART_INDICES["right_leg"])
    others = [j for j in range(22) if j not in legs]
    assert np.array_equal(fixed.rotations[:, others], noisy.rotations[:, others])


def test_guidance_starts_after_the_pure_noise_step_unless_values_are_known(monkeypatch, walk):
    # and, where nothing is known, stops below pipeline.GUIDANCE_FLOOR (0.3): of 10 steps
    # from t = 999 (999, 888, ..., 111, 0), the last three run the conditional rows alone
    model = get_model()
    rows = []
    real_run = Model.run
    monkeypatch.setattr(Model, "run", lambda self, feeds: (rows.append(len(feeds["x_t"])),
                                                           real_run(self, feeds))[1])
    monkeypatch.setattr(pipeline, "_memory_starts", lambda *a: None)     # from pure noise
    generate(Request(text="a person walks forward", seconds=2.0, variations=2, steps=10),
             model=model)
    assert rows == [2] + [4] * 6 + [2] * 3    # step 1 of 10 at t = 999: conditional rows only
    rows.clear()
    generate(Request(text="a person walks forward", seconds=2.0, variations=2), model=model)
    assert rows == [2] + [4] * 13 + [2] * 6   # the preset's 20 steps: the first alone, too
    rows.clear()
    path = {"points": [[0, 0], [0, -3]], "facing": None}
    generate(Request(text="a person walks", seconds=2.0, trajectory=path, steps=10), model=model)
    assert rows == [2] * 10                   # a path: guided from the first step to the last
    rows.clear()
    edit = Request(text="waves the left hand", edit={"base": walk.slice(0, 60),
                   "parts": ["left_arm"], "frames": (10, 50)}, steps=10)
    generate(edit, model=model)
    # an edit: first its free draft (unguided pure-noise step), then the edit itself from the
    # draft at EDIT_DRAFT_STRENGTH (0.25): the draft preset's 4 steps (pipeline.MIN_START_STEPS;
    # 10 x 0.25 is fewer), guided from its first step
    assert rows == [1] + [2] * 9 + [2] * 4
    rows.clear()
    monkeypatch.setattr(pipeline, "EDIT_DRAFT_STRENGTH", 1.0)
    generate(edit, model=model)
    assert rows == [2] * 10                   # no draft: the edit alone, from pure noise


def test_an_edit_starts_from_its_draft_of_the_edited_parts(monkeypatch, walk):
    model = get_model()
    calls = []
    real_sample = Model.sample
    monkeypatch.setattr(Model, "sample", lambda self, *a, **kw: (
        calls.append((a[1], a[2], kw.get("init"), kw.get("strength"))),
        real_sample(self, *a, **kw))[1])
    generate(Request(text="waves the left hand", edit={"base": walk.slice(0, 60),
                     "parts": ["left_arm"], "frames": (10, 50)}), model=model)
    (_, draft_mask, no_init, s0), (known, mask, init, s1) = calls
    assert not draft_mask.any() and no_init is None and s0 == 1.0   # the draft: nothing known
    assert s1 == pipeline.EDIT_DRAFT_STRENGTH
    # the edit starts from the base where it is known, from the draft's arm where it is not
    assert np.array_equal(init[mask], known[mask])
    inside = ~mask[0]
    assert inside.any() and not inside[:, ~R.part_mask(["left_arm"])].any()
    assert np.abs(init[0][inside] - known[0][inside]).max() > 0.1


def test_an_edit_keeps_its_drafted_arm_inside_and_makes_only_the_seams(monkeypatch, walk):
    model = get_model()
    calls = []
    real_sample = Model.sample

    def sample(self, *a, **kw):                   # records (known, mask), then the output
        calls.append((a[1], a[2]))
        calls.append(real_sample(self, *a, **kw))
        return calls[-1]
    monkeypatch.setattr(Model, "sample", sample)
    base = walk.slice(0, 90)                      # 3 s at 30 fps: 60 model frames
    edit = {"base": base, "parts": ["left_arm"], "frames": (15, 75)}   # model frames 10-49
    generate(Request(text="waves the left hand", edit=edit, variations=2), model=model)
    (_, _), draft, (known, mask), _ = calls
    arm = R.part_mask(["left_arm"])
    seam = int(round(pipeline.EDIT_SEAM_SECONDS * model.fps))
    kept = np.zeros(60, bool)
    kept[10 + seam:50 - seam] = True
    seams = np.r_[10:10 + seam, 50 - seam:50]
    for k in range(2):                             # each variation keeps its own draft's arm
        assert mask[k][np.ix_(kept, arm)].all()
        assert np.allclose(known[k][np.ix_(kept, arm)], draft[k][np.ix_(kept, arm)], atol=1e-9)
        assert not mask[k][np.ix_(seams, arm)].any()
    assert not np.allclose(draft[0][np.ix_(kept, arm)], draft[1][np.ix_(kept, arm)])
    for text in (V.IDLE["left_arm"], V.SWING):    # told to idle or to swing with the legs:
        calls.clear()                              # the network makes it all, around the body
        generate(Request(parts={"left_arm": text}, edit=edit), model=model)
        (_, _), _, (known, mask), _ = calls
        assert not mask[0][10:50][:, arm].any()
    # kept only in the periods where the arm acts: the walk's swing is the network's, in phase
    calls.clear()
    whole = {"base": base, "parts": ["left_arm"], "frames": (0, 90)}
    generate(Request(text="a person walks forward, then waves the left hand", edit=whole),
             model=model)
    (_, _), _, (known, mask), _ = calls
    req = Request(text="a person walks forward, then waves the left hand", edit=whole)
    periods = compose.plan(req.validated()[0])
    waving = compose.frame_periods(periods, mask.shape[1]) == 1
    assert waving.any() and not waving.all()
    first = np.flatnonzero(waving)[0]
    assert not mask[0][:first + seam][:, arm].any() and mask[0][first + seam:][:, arm].all()


@pytest.mark.parametrize("text, follows", [
    (None, True), (V.IDLE["left_arm"], True), ("Hangs relaxed at the side.", True),
    ("rests at the side", True), ("Swings naturally.", True), ("swinging naturally", True),
    ("waves the left hand", False), ("raises the left hand", False), ("points forward", False)])
def test_an_arm_left_to_the_body_is_told_from_one_that_acts(text, follows):
    assert compose.follows_body("left_arm", text) == follows




def test_root_from_feet_keeps_contact_feet_still_and_flies_on_its_own(walk):
    m = walk.slice(0, 60)
    contacts = m.foot_contacts()
    drifted = m.copy()                      # the network's fault: the pelvis slides sideways
    drifted.root_translation[:, 0] += 0.5 * np.arange(60) / m.fps
    contacts[20:26] = False                 # a flight phase: the motion's own steps
    out = P.root_from_feet(drifted, contacts, sigma=0)
    feet = out.positions()[:, P.CONTACT_JOINTS, :2]
    on = contacts[1:] & contacts[:-1]
    for f in np.flatnonzero(on.any(1)):     # the contact joints' mean keeps still
        assert np.allclose(feet[f + 1, on[f]].mean(0), feet[f, on[f]].mean(0), atol=1e-9)
    assert np.allclose(np.diff(out.root_translation[20:26, :2], axis=0),
                       np.diff(drifted.root_translation[20:26, :2], axis=0), atol=1e-12)
    # the real walk's path comes back: 1 m of drift over 2 s, a few cm left
    assert np.abs(out.root_translation[:, 0] - m.root_translation[:, 0]).max() < 0.15
    assert np.array_equal(out.rotations, drifted.rotations)
    assert np.array_equal(out.root_translation[:, 2], drifted.root_translation[:, 2])


def test_a_lock_holds_on_while_the_toe_is_still_on_the_floor():
    contact = np.array([1, 1, 0, 0, 0, 0, 1, 0], dtype=bool)
    toe = np.array([0.0, 0.0, 0.01, 0.019, 0.05, 0.0, 0.0, 0.01])
    held = P.hold_while_low(contact, toe, height=0.02)
    # frames 2-3 follow a contact with the toe down; frame 5 is low but after a lift
    assert held.tolist() == [True, True, True, True, False, False, True, True]
    assert P.hold_while_low(contact, toe, height=0.0).tolist() == contact.tolist()


def test_a_foot_sliding_on_the_floor_after_its_contact_stays_planted(walk):
    m = walk.slice(0, 90)
    contacts = m.foot_contacts()
    toe = JOINT_INDEX["left_foot"]
    runs = [(s, e) for s, e in contact_runs(contacts[:, 0] | contacts[:, 1]) if e < 80]
    s, e = runs[0]
    cut = contacts.copy()                    # the prediction ends 4 frames early
    cut[e - 4:e, 0:2] = False
    step = lambda x: np.linalg.norm(np.diff(x.positions()[:, toe, :2], axis=0), axis=-1)  # noqa
    drift = m.copy()                         # ... and the network's foot slides meanwhile
    drift.root_translation[e - 4:, 0] += 0.02 * np.arange(1, 4 + len(m.root_translation) - e + 1)
    held = P.plant_feet(drift, cut)
    free = P.plant_feet(drift, cut, hold=0)
    assert step(held)[e - 4:e - 1].max() < 0.5 * step(free)[e - 4:e - 1].max()


def _left_run_rolling_off(contacts, first):
    """(start, heel up, stop) of the left foot's first contact run after `first` whose heel
    lifts before its toe does."""
    for s, e in contact_runs(contacts[:, 0] | contacts[:, 1]):
        up = s + int(np.argmin(contacts[s:e, 0])) if not contacts[s:e, 0].all() else e
        if s >= first and contacts[s, 0] and up < e - 2:
            return s, up, e
    raise AssertionError("no rolling-off run")


def test_a_planted_foot_rolls_off_about_its_toe(walk):
    m = walk.slice(0, 120)
    contacts = m.foot_contacts()
    s, up, e = _left_run_rolling_off(contacts, 5)
    out = P.plant_feet(m, contacts, hold=0)
    pos = out.positions()
    ankle, toe = pos[:, JOINT_INDEX["left_ankle"]], pos[:, JOINT_INDEX["left_foot"]]
    # heel down: the ankle keeps still; heel up: the toe keeps its ground spot, the heel rises
    assert np.abs(ankle[s:up] - ankle[s]).max() < 1e-3
    assert np.abs(toe[up - 1:e, :2] - toe[up - 1, :2]).max() < 1e-3
    assert ankle[e - 1, 2] > ankle[up - 1, 2] + 0.01


def test_between_contacts_a_foot_near_the_floor_moves_as_the_networks(walk, monkeypatch):
    monkeypatch.setattr(P, "SWING_CLEARANCE", 0.0)     # the shift alone, not the swing's lift
    m = walk.slice(0, 120)
    contacts = m.foot_contacts(speed=0.1)    # runs that end with the toe still down
    drift = m.copy()                         # the network's foot slides forward
    drift.root_translation[:, 1] -= 0.2 * np.arange(120) / m.fps
    out = P.plant_feet(drift, contacts, hold=0)
    net, got = (x.positions()[:, JOINT_INDEX["left_foot"]] for x in (drift, out))
    run = contact_runs(contacts[:, 0] | contacts[:, 1])
    low = net[:, 2] < net[:, 2].min() + P.TOE_HOLD_HEIGHT
    gaps = [f for (_, e0), (s1, _) in zip(run[:-1], run[1:]) for f in range(e0, s1)
            if low[f] and low[f - 1]]
    assert gaps                             # the toe leaves the floor band after its run ...
    step = lambda p: np.diff(p[:, :2], axis=0)  # noqa: E731
    # (3 mm: where the drift stretches the leg, IK reaches a little short)
    assert np.abs(step(got)[np.array(gaps) - 1] - step(net)[np.array(gaps) - 1]).max() < 3e-3
    # ... and in the air the foot still reaches the next run's spot: the shift moved, and
    # not in a jump onto the next run (its first frame steps as the network's, within 3 mm)
    shift = got - net
    pairs = list(zip(run[:-1], run[1:]))
    assert max(np.abs(shift[s1] - shift[e0 - 1]).max() for (_, e0), (s1, _) in pairs) > 0.02
    assert max(np.abs(step(got)[s1 - 1] - step(net)[s1 - 1]).max()
               for (_, e0), (s1, _) in pairs) < 3e-3


def test_a_run_starts_early_while_the_toe_is_already_down():
    c = np.zeros(20, bool)
    c[10:15] = True
    toe = np.full(20, 0.10)
    toe[6:15] = 0.0                                  # on the floor from frame 6
    out = P.land_while_low(c, toe, 0.02, 3)
    assert out[7:15].all() and not out[:7].any() and not out[15:].any()
    toe[8] = 0.10                                    # in the air at 8: no earlier than 9
    assert np.flatnonzero(P.land_while_low(c, toe, 0.02, 3))[0] == 9


def test_a_fast_toe_off_the_contacts_is_lifted_clear_of_the_floor():
    fps, T = 30.0, 60
    toe = np.zeros((T, 3))
    toe[:, 1] = np.r_[np.zeros(20), np.linspace(0, 0.8, 20), np.full(20, 0.8)]   # 1.2 m/s
    toe[:, 2] = 0.005                                   # a swing shuffled along the floor
    runs = [(0, 20), (40, 60)]
    lift = P._swing_lift(toe, runs, fps)
    assert (lift[:20] == 0).all() and (lift[40:] == 0).all()       # planted: untouched
    # the fast frames reach the clearance, rising and falling at most SWING_RATE (unlimited,
    # the ankle jumped 3.3 cm in one frame at any frame rate)
    assert lift[22:38].min() > P.SWING_CLEARANCE - 0.002
    for rate in (30.0, 240.0):
        k = int(rate / fps)
        fine = np.repeat(toe, k, axis=0)
        fine[:, 1] = np.interp(np.arange(T * k) / k, np.arange(T), toe[:, 1])
        lift = P._swing_lift(fine, [(0, 20 * k), (40 * k, 60 * k)], rate)
        assert np.abs(np.diff(lift)).max() <= P.SWING_RATE / rate + 1e-9 and lift.max() > 0.03
    slow = toe.copy()
    slow[:, 1] *= 0.2                                    # 0.24 m/s: a shuffle in place
    assert not P._swing_lift(slow, runs, fps).any()


def test_a_planted_foot_keeps_its_heading_while_the_heel_is_down(walk):
    m = walk.slice(0, 120)
    contacts = m.foot_contacts()
    s, up, e = _left_run_rolling_off(contacts, 5)
    swivel = m.copy()                    # the network turns the planted left foot 20 deg
    ia = JOINT_INDEX["left_ankle"]
    g = m.global_rotations()
    turn = np.zeros(120)
    turn[s:] = np.radians(20) * np.clip((np.arange(s, 120) - s) / max(up - s, 1), 0, 1)
    parent = Q.mul(g[:, ia], Q.conj(m.rotations[:, ia]))
    swivel.rotations[:, ia] = Q.mul(Q.conj(parent), Q.mul(Q.from_yaw(turn), g[:, ia]))
    pos = P.plant_feet(swivel, contacts, hold=0).positions()
    foot = pos[:, JOINT_INDEX["left_foot"], :2] - pos[:, ia, :2]
    heading = np.degrees(np.unwrap(np.arctan2(foot[:, 1], foot[:, 0])))
    assert np.abs(heading[s:up] - heading[s]).max() < 0.5
    # then it turns as the network's: the pivot about the toe, eased, with no jump
    net = swivel.positions()
    nf = net[:, JOINT_INDEX["left_foot"], :2] - net[:, ia, :2]
    net_heading = np.degrees(np.unwrap(np.arctan2(nf[:, 1], nf[:, 0])))
    later = e + int(round(P.HEADING_EASE * m.fps)) + 1
    assert abs(heading[later] - net_heading[later]) < 0.5
    assert np.abs(np.diff(heading[s:e])).max() < 6     # (in the air a foot's heading is moot)
    # a turn in place: held at most HELD_TURN off the network's (unlimited, the ankle twisted
    # ~100 deg), then it turns with it
    swivel.rotations[:, ia] = Q.mul(Q.conj(parent), Q.mul(Q.from_yaw(3 * turn), g[:, ia]))
    pos = P.plant_feet(swivel, contacts, hold=0).positions()
    net = swivel.positions()
    off = [pos[:, JOINT_INDEX["left_foot"], :2] - pos[:, ia, :2],
           net[:, JOINT_INDEX["left_foot"], :2] - net[:, ia, :2]]
    h, nh = (np.degrees(np.unwrap(np.arctan2(v[:, 1], v[:, 0]))) for v in off)
    assert np.abs(h[s:up] - nh[s:up]).max() < np.degrees(P.HELD_TURN) + 0.5
    assert np.abs(h[s:up] - h[s]).max() > 30


def test_a_free_motion_stands_on_its_stance_not_on_one_dip(walk):
    m = walk.slice(0, 120).grounded()
    contacts = m.foot_contacts()
    floating = m.copy()
    floating.root_translation[:, 2] += 0.03        # the network's stance floats 3 cm ...
    floating.root_translation[50:53, 2] -= 0.05    # ... but for one dip of 3 frames
    toes = lambda x: x.positions()[:, list(TOES), 2]  # noqa: E731
    stance = lambda x: np.percentile(toes(x)[contacts[:, [1, 3]]], 50)  # noqa: E731
    assert abs(stance(P.ground_on_stance(floating, contacts)) - stance(m)) < 0.005
    assert stance(floating.grounded()) - stance(m) > 0.015      # the clip's lowest toe: lifted
    jumping = P.ground_on_stance(floating, np.zeros_like(contacts))   # no toe contact at all
    assert abs(toes(jumping).min()) < 1e-9


def test_planted_feet_are_kept_above_the_floor(walk):
    m = walk.slice(0, 120).grounded()
    contacts = m.foot_contacts()
    dipped = m.copy()
    dipped.root_translation[40:47, 2] -= 0.03       # every joint, both toes, 3 cm down
    toes = lambda x: x.positions()[:, list(TOES), 2]  # noqa: E731
    assert toes(dipped).min() < -0.02 and toes(P.plant_feet(dipped, contacts)).min() < -0.005
    kept = P.plant_feet(dipped, contacts, floor=0.0)
    assert toes(kept).min() > -1e-4
    legs = set(PART_INDICES["left_leg"] + PART_INDICES["right_leg"])
    others = [j for j in range(22) if j not in legs]
    assert np.array_equal(kept.rotations[:, others], dipped.rotations[:, others])
    assert np.array_equal(kept.root_translation, dipped.root_translation)


@pytest.mark.parametrize("kw", [
    {"text": "a person walks forward"},
    {"text": "a person walks", "trajectory": {"points": [[0, 0], [1.5, -1.5], [0, -3]]}},
    {"text": "a person jogs in a circle", "fps": 3}])    # stances of one frame: none planted
def test_generated_feet_stand_on_the_floor_and_never_under_it(kw):
    m = gen(seconds=4.0, **kw)[0]
    toes = m.positions()[:, list(TOES), 2]
    assert toes.min() > -1e-4
    assert np.percentile(toes.min(axis=1), 25) < 0.01         # standing on it, not above


def test_a_loop_keeps_its_feet_out_of_the_floor_and_its_seam():
    m = gen(text="a person walks backward", seconds=4.0, loop=True, seed=3)[0]
    toes = m.positions()[:, list(TOES), 2]
    assert toes.min() > -0.015             # the closing's spread took it to -6.5 cm before
    assert P.loop_error(m)[0] < 0.1


def test_planting_a_straight_leg_on_its_own_spot_changes_nothing():
    from core.motion import Motion
    from core.skeleton import REST_OFFSETS
    rest = Motion(20.0, np.tile([0.0, 0.0, 0.96], (10, 1)),
                  np.tile([1.0, 0.0, 0.0, 0.0], (10, 22, 1)), REST_OFFSETS.copy())
    contacts = np.ones((10, 4), dtype=bool)            # straight legs, feet already still
    out = P.plant_feet(rest, contacts)                 # (the previous IK gave NaN here)
    assert np.isfinite(out.rotations).all()
    assert np.allclose(out.positions(), rest.positions(), atol=1e-4)   # reach clamp: 0.1 mm


# ---- what the model knows -----------------------------------------------------------------------
def test_a_long_raise_is_lowered_after_it():
    from core.generate import compose

    def arms(**kw):
        req = Request(**kw).validated()[0]
        return compose.raising_arms(req, compose.plan(req))
    hang = V.IDLE["left_arm"]
    assert arms(text="a person raises the left hand", seconds=8.0) == {"left_arm": hang}
    assert arms(text="a tired man raises both hands", seconds=6.0) == {"left_arm": hang,
                                                                        "right_arm": hang}
    # a part text in other words is kept as given, and still read as a raise
    assert arms(parts={"right_arm": "lifts the right arm up high"}, seconds=6.0) == {
        "right_arm": hang}
    assert arms(parts={"left_arm": "puts the left hand up"}, seconds=6.0) == {"left_arm": hang}
    assert arms(parts={"left_arm": "holds up the left hand"}, seconds=6.0) == {}     # held
    assert arms(parts={"right_arm": "waves the right hand"}, seconds=6.0) == {}
    # on a walk or a run, the arm swings as the legs' action swings it once lowered
    assert arms(text="a person walks forward and raises the left hand", seconds=8.0) == {
        "left_arm": V.SWING}
    assert arms(text="someone runs forward raising both hands", seconds=6.0) == {
        "left_arm": V.ACTIONS["run"]["also"]["arms"], "right_arm": V.ACTIONS["run"]["also"]["arms"]}
    for kw in ({"text": "a person raises the left hand", "seconds": 3.0},
               {"text": "a person walks forward with the left hand raised", "seconds": 8.0},
               {"text": "a person kicks and raises the left hand", "seconds": 8.0},
               {"text": "a person kicks with the left leg and raises the left hand",
                "seconds": 8.0},
               {"text": "a person jumps and raises both hands", "seconds": 6.0},
               {"text": "a person hops on the left leg and raises the right hand",
                "seconds": 6.0},
               {"text": "a person walks forward and raises the right hand to wave",
                "seconds": 6.0},
               {"text": "a person walks forward raising the right hand the whole time",
                "seconds": 6.0},
               {"text": "a person walks forward raising the right hand up and down",
                "seconds": 6.0},
               {"text": "a person stands and raises the right hand", "seconds": 6.0,
                "parts": {"left_leg": "walks forward"}},
               {"text": "a person waves the left hand", "seconds": 8.0},
               {"text": "a person raises the left hand", "seconds": 8.0, "loop": True},
               {"text": "a person raises both hands three times", "seconds": 8.0},
               {"text": "a person raises the left hand and keeps it there", "seconds": 8.0}):
        assert arms(**kw) == {}
    req = Request(text="a person raises the left hand", seconds=8.0, seed=1)
    m, once = generate(req)[0], pipeline.generate(req, _once=True)[0]
    pos = m.positions()
    up = pos[:, JOINT_INDEX["left_wrist"], 2] - pos[:, JOINT_INDEX["left_shoulder"], 2]
    start = int(round(compose.RAISE_SECONDS * m.fps))
    # raised, then hanging (as one period of 8 s, it rose two or three times: a wave to the
    # evaluators); the rest is the first pass's, bit for bit
    assert up[:start].max() > 0.1 and up[start + int(0.5 * m.fps):].max() < -0.3
    assert m.meta["raise_once"] == {"arms": ["left_arm"], "from_frame": start,
                                    "then": {"left_arm": V.IDLE["left_arm"]}, "mirrored": []}
    rest = [j for j in range(22) if j not in PART_INDICES["left_arm"]]
    assert np.array_equal(m.rotations[:, rest], once.rotations[:, rest])
    assert np.array_equal(m.root_translation, once.root_translation)
    assert not np.array_equal(m.rotations, once.rotations)
    # on a walk: raised, then down and swinging, the walk itself the first pass's
    req = Request(text="a person walks forward while raising the right hand", seconds=6.0)
    m, once = generate(req)[0], pipeline.generate(req, _once=True)[0]
    pos = m.positions()
    up = pos[:, JOINT_INDEX["right_wrist"], 2] - pos[:, JOINT_INDEX["right_shoulder"], 2]
    after = start + int(round(pipeline.LOWER_SECONDS * m.fps))     # lowered over this long
    assert up[:start].max() > 0.1 and up[after:].max() < -0.2
    rest = [j for j in range(22) if j not in PART_INDICES["right_arm"]]
    assert np.array_equal(m.rotations[:, rest], once.rotations[:, rest])
    assert np.array_equal(m.root_translation, once.root_translation)
    # ... as wide as the other arm's swing and opposite to it (made by the network around the
    # known body it swung half as wide: postprocess.mirrored_swing)
    f, g = _ahead(m, "right_wrist")[after:], _ahead(m, "left_wrist")[after:]
    assert 0.7 < np.ptp(f) / np.ptp(g) < 1.4 and np.corrcoef(f, g)[0, 1] < -0.5
    assert m.meta["raise_once"]["mirrored"] == ["right_arm"]
    # the other arm told to stay by the body: nothing to mirror, the network makes the swing
    still = Request(text="a person walks forward with the left arm still and raises the right "
                    "hand", seconds=8.0, seed=2)
    assert generate(still)[0].meta["raise_once"]["mirrored"] == []


def _swinging(T=120, fps=30.0, period=1.0, arm="right", amplitude=0.5):
    """A standing body whose `arm` (along X in the rest pose) swings forward and back about
    its shoulder (a sinusoid about the vertical)."""
    from core.motion import Motion
    from core.skeleton import REST_OFFSETS
    rots = np.tile([1.0, 0.0, 0.0, 0.0], (T, 22, 1))
    phase = 2 * np.pi * np.arange(T) / (period * fps)
    rots[:, JOINT_INDEX[f"{arm}_shoulder"]] = Q.from_axis_angle(
        np.array([0.0, 0.0, 1.0]), amplitude * np.sin(phase))
    return Motion(fps, np.zeros((T, 3)), rots, REST_OFFSETS.copy())


def test_a_lowered_arm_swings_as_the_other_mirrored_half_a_period_later():
    m = _swinging()
    out = P.mirrored_swing(m, "left_arm", 60)
    # before the start and every other joint: the motion's own, bit for bit
    others = [j for j in range(22) if j not in PART_INDICES["left_arm"]]
    assert np.array_equal(out.rotations[:60], m.rotations[:60])
    assert np.array_equal(out.rotations[:, others], m.rotations[:, others])
    pos = out.positions()
    f, g = (pos[60:, JOINT_INDEX[w], 1] for w in ("left_wrist", "right_wrist"))
    assert np.isclose(np.ptp(f), np.ptp(g), rtol=0.02) and np.corrcoef(f, g)[0, 1] < -0.99
    # the left shoulder is the right one's mirror image, 15 frames (half of 30) before
    ls, rs = JOINT_INDEX["left_shoulder"], JOINT_INDEX["right_shoulder"]
    assert np.allclose(out.rotations[60:, ls], m.rotations[45:-15, rs] * [1, 1, -1, -1])
    # a slower swing (1.6 s) is found as such; an arm that does not swing gives None
    slow = P.mirrored_swing(_swinging(T=200, period=1.6), "left_arm", 100)
    assert np.allclose(slow.rotations[100:, ls],
                       _swinging(T=200, period=1.6).rotations[76:-24, rs] * [1, 1, -1, -1])
    assert P.mirrored_swing(_swinging(), "right_arm", 60) is None
    assert P.mirrored_swing(m, "left_arm", 5) is None          # half a period before: none
    # an arm held nearly still, or one that drifts (turns steadily), is no swing to copy
    assert P.mirrored_swing(_swinging(amplitude=0.02), "left_arm", 60) is None
    drift = _swinging()
    drift.rotations[:, JOINT_INDEX["right_shoulder"]] = Q.from_axis_angle(
        np.array([0.0, 0.0, 1.0]), np.linspace(0.0, 0.5, 120))
    for fps in (30.0, 10.0, 2.0):
        drift.fps = fps
        assert P.mirrored_swing(drift, "left_arm", 30) is None


def test_a_real_walks_left_arm_is_close_to_its_right_arm_mirrored(walk):
    """On a real walk the right arm's mirrored swing stands in for the left arm's: as wide,
    as opposite to the right, its joints within about 12 deg (tools/raise_check.py --walking:
    11.8 deg over the 48 held-out walks and runs)."""
    start = int(2.0 * walk.fps)
    out = P.mirrored_swing(walk, "left_arm", start)
    arm = list(PART_INDICES["left_arm"])
    off = np.degrees(Q.angle_between(out.rotations[start:, arm], walk.rotations[start:, arm]))
    f, g = _ahead(out, "left_wrist")[start:], _ahead(walk, "right_wrist")[start:]
    assert off.mean() < 20.0
    assert 0.8 < np.ptp(f) / np.ptp(_ahead(walk, "left_wrist")[start:]) < 1.25
    assert np.corrcoef(f, g)[0, 1] < -0.8


def _ahead(m, joint):
    """(T,) a joint's offset from the pelvis along the body's heading (yaw 0 faces -Y)."""
    pos, yaw = m.positions(), Q.yaw(m.rotations[:, 0])
    d = pos[:, JOINT_INDEX[joint], :2] - pos[:, 0, :2]
    return -np.sin(yaw) * d[:, 0] - np.cos(yaw) * d[:, 1]


def test_left_means_the_characters_left():
    m = gen(text="a person raises the left hand", seconds=4.0)[0]
    pos = m.positions()
    left, right = pos[:, JOINT_INDEX["left_wrist"], 2], pos[:, JOINT_INDEX["right_wrist"], 2]
    assert left.max() > right.max() + 0.3


def test_walk_moves_forward_and_standing_does_not():
    walk = gen(text="a person walks forward", seconds=4.0)[0]
    stand = gen(text="a person waves both hands", seconds=4.0)[0]
    d = lambda m: np.linalg.norm(m.root_translation[-1, :2] - m.root_translation[0, :2])  # noqa
    assert d(walk) > 2.0 and d(stand) < 1.0
    # forward = the way the character faces (-Y at the start)
    assert walk.root_translation[-1, 1] < walk.root_translation[0, 1] - 2.0
    # part texts alone: the legs' walk is heard beside a waving arm (it stood still when the
    # other arm was given the idle text rather than the walk's swing)
    parts = {"left_leg": "walks forward", "right_leg": "walks forward",
             "trajectory": "moves forward", "left_arm": "waves the left hand"}
    assert all(d(gen(parts=parts, seconds=4.0, seed=s)[0]) > 2.0 for s in (0, 1))


def test_a_turn_walks_where_the_body_faces():
    from core.analysis import heading
    m = gen(text="a person walks forward turning left", seconds=5.0)[0]
    h = np.unwrap(heading(m.positions()))
    v = np.diff(m.root_translation[:, :2], axis=0) * m.fps
    side = np.cos(h[1:]) * v[:, 0] + np.sin(h[1:]) * v[:, 1]    # toward the character's left
    assert h[-1] - h[0] > np.radians(45)                          # it turns left
    assert abs(side.mean()) < 0.25          # before root_from_feet: 0.46 m/s to its right


# ---- command line -------------------------------------------------------------------------------
def run_cli(*args):
    return subprocess.run([sys.executable, "-m", "core", "generate", *args], cwd=ROOT,
                          capture_output=True, text=True)


def test_cli_writes_npz_bvh_and_variations(tmp_path):
    r = run_cli("--text", "a person walks forward", "--seconds", "2", "--variations", "2",
                "--out", str(tmp_path / "w.npz"), "--bvh", str(tmp_path / "w.bvh"))
    assert r.returncode == 0, r.stderr
    for i in range(2):
        m = load_npz(tmp_path / f"w_{i}.npz")
        assert m.num_frames == 60 and m.meta["seed"] == i
        assert (tmp_path / f"w_{i}.bvh").read_text().startswith("HIERARCHY")


def test_cli_edit_and_keyframes(tmp_path, walk):
    base = tmp_path / "base.npz"
    save_npz(walk.slice(0, 90), base)
    r = run_cli("--text", "waves the left hand", "--edit", str(base), "--edit-parts",
                "left_arm", "--edit-frames", "20:70", "--out", str(tmp_path / "e.npz"))
    assert r.returncode == 0, r.stderr
    written = np.load(tmp_path / "e.npz")["rotations"]       # as written, before any reading
    b = load_npz(base)                                         # what the command read
    assert np.array_equal(written[:20], b.rotations[:20])
    assert np.array_equal(written[70:], b.rotations[70:])


@pytest.mark.parametrize("args, message", [
    (["--text", ""], "nothing to generate"),
    (["--text", "walk", "--part", "wing=flaps"], "unknown part 'wing'"),
    (["--text", "walk", "--seconds", "-1"], "seconds"),
    (["--text", "walk", "--fps", "500"], "fps"),
    (["--text", "walk", "--steps", "1000"], "steps"),
    (["--text", "walk", "--trajectory", "missing.json"], "missing.json"),
    (["--text", "walk", "--edit", "missing.npz", "--edit-parts", "left_arm"], "missing.npz"),
    (["--text", "walk", "--edit-parts", "left_arm"], "need --edit"),
])
def test_cli_bad_input_exits_2_and_writes_nothing(tmp_path, args, message):
    out = tmp_path / "out.npz"
    r = run_cli(*args, "--out", str(out))
    assert r.returncode == 2
    assert r.stderr.startswith("error:") and message in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1
    assert not out.exists()


def test_cli_bad_base_file_is_refused(tmp_path):
    bad = tmp_path / "bad.npz"
    np.savez(bad, hello=np.zeros(3))
    r = run_cli("--text", "wave", "--edit", str(bad), "--edit-parts", "left_arm", "--out",
                str(tmp_path / "o.npz"))
    assert r.returncode == 2 and "bad.npz" in r.stderr


def test_the_network_reads_a_text_with_its_slips_mended():
    from core.generate import compose
    (p,) = compose.plan(Request(text="a man wlaks forwrad").validated()[0])
    assert p["text"] == "a man walks forward" and p["parts"]["left_leg"] == "walks forward"
    (p,) = compose.plan(Request(text="a man walks forward").validated()[0])
    assert p["text"] == "a man walks forward"


@pytest.mark.parametrize("text, parts, legs, style", [
    ("proud", {"trajectory": "walk", "left_arm": "natural swing"}, "walks forward", "proud"),
    ("like a giant", {"trajectory": "sprint"}, "sprints forward", "giant"),
    ("", {"trajectory": "sideways left"}, "walks sideways", None),
    ("", {"trajectory": "forward", "right_arm": "arm up"}, "walks forward", None),
    ("forward", {"right_arm": "waves"}, "walks forward", None)])      # the text is the way
def test_part_texts_beside_a_style_or_a_bare_way_move_as_said(text, parts, legs, style):
    # "proud" alone stood every part still, and "forward" alone moved nothing
    from core.generate import compose
    req = Request(text=text, parts=parts).validated()[0]
    (p,) = compose.plan(req)
    assert p["parts"]["left_leg"] == legs and compose.style_of(req) == style


@pytest.mark.parametrize("parts,said,held", [
    ({"left_arm": "up", "right_arm": "up", "trajectory": "sprint ahead"},
     {"left_arm": "raises both hands", "right_arm": "raises both hands"}, False),   # pumped
    ({"right_arm": "held up high"}, {"right_arm": "holds the right hand raised",
                                     "left_arm": V.IDLE["left_arm"]}, True),
    # a way beside the state is the decomposer's ("out to the side" is not "in front")
    ({"left_arm": "stretched out to the side"}, {"left_arm": "stretched out to the side"},
     True),
    # the other arm of "a person stretched out" stretched too
    ({"left_arm": "stretched out"}, {"left_arm": "holds the left arm stretched out in front",
                                     "right_arm": V.IDLE["right_arm"]}, True)])
def test_an_arm_text_that_is_only_a_state_is_that_arms(parts, said, held):
    from core.generate import compose
    req = Request(parts=parts, seconds=8.0).validated()[0]
    (p,) = compose.plan(req)
    assert {k: p["parts"][k] for k in said} == said
    # a raise is lowered after 2.5 s, as the data's raises are; a hold never is
    assert (compose.raising_arms(req, [p]) == {}) == held


def test_a_walk_to_a_place_walks_forward_from_a_walk_take():
    # "toward the door" is a place the body cannot see: said as the place, the legs' text
    # matched no take and the network stood (4 of 4); "down the street" walked backward
    for text in ("a person walks toward the door", "the punk walks down the street"):
        (m,) = generate(Request(text=text, seconds=3.0))
        assert m.meta["memory"] is not None, text
        travel = m.positions()[-1, 0] - m.positions()[0, 0]
        assert travel[1] < -2.0 and abs(travel[0]) < 1.0, (text, travel)    # forward is -y


def test_a_way_given_to_the_trajectory_is_said_with_the_legs_gait():
    from core.generate import compose
    walk = {"left_leg": "walk", "right_leg": "walk"}
    assert compose.parts_sentence(dict(walk, trajectory="turn right")) == \
        "a person walk turning right"
    assert compose.parts_sentence(dict(walk, trajectory="moves backward")) == \
        "a person walk backward"
    # forward is the legs' own way: "runs" with "moves forward quickly" stays "runs"
    assert compose.parts_sentence(dict(walk, trajectory="moves forward quickly")) == \
        "a person walk"


def test_a_text_the_decomposer_does_not_know_beside_part_texts_is_heard_not_spread():
    # "grumpy" gave its word to every part the user left unsaid
    from core.generate import compose
    req = Request(text="grumpy", parts={"trajectory": "forward"}).validated()[0]
    (p,) = compose.plan(req)
    assert p["parts"]["left_leg"] == "walks forward" and p["parts"]["head"] == V.IDLE["head"]
    assert p["text"].endswith(", grumpy")


def test_where_a_timed_path_stands_still_the_body_stands():
    # said one walk, the legs stepped in place through the pause (feet lifting 9 cm)
    from core.skeleton import JOINT_INDEX as J
    path = {"points": [[0, 0], [0, -2], [0, -2.0001], [0, -4]], "times": [0, 2, 4, 6]}
    (m,) = generate(Request(text="a person walks", seconds=6.0, trajectory=path))
    feet = m.positions()[:, [J["left_foot"], J["right_foot"]], 2]
    t = np.arange(m.num_frames) / m.fps
    still = (t > 2.2) & (t < 3.8)
    assert (feet[still] - feet.min(0)).max() < 0.03
    assert (feet[t < 1.8] - feet.min(0)).max() > 0.05             # it walks before
    assert [p["text"] for p in m.meta["periods"]] == ["a person walks", "a person stands still"]


def test_a_pause_is_a_standing_copy_of_a_walking_period_only():
    from core.generate import compose
    (walk,) = compose.plan(Request(text="a person walks and waves").validated()[0])
    wave = compose.plan(Request(text="a person waves").validated()[0])[0]
    pos = np.r_[np.linspace(0, 2, 20), np.full(20, 2.0), np.linspace(2, 4, 20)]
    pos = np.stack([0 * pos, -pos], -1)
    periods, fp = compose.paused([walk], np.zeros(60, int), pos, 20.0)
    assert len(periods) == 2 and set(fp[22:38]) == {1} and set(fp[:18]) == {0}
    stand = periods[1]["parts"]
    assert stand["left_leg"] == V.IDLE["left_leg"] and stand["right_arm"] == walk["parts"][
        "right_arm"] and stand["left_arm"] == V.IDLE["left_arm"]
    assert periods[1]["text"] == "a person waves the right hand"
    assert compose.paused([wave], np.zeros(60, int), pos, 20.0)[0] == [wave]
