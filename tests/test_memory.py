"""The generator's motion bank (core.generate.memory): which requests start from a real clip,
that the bank holds training clips only, and that it stores what it is given."""
import shutil

import numpy as np
import pytest

from conftest import DATA
from core import quat as Q
from core.dataset import assign_splits, discover
from core.errors import MotionError
from core.generate import Request, adapters, generate, memory, pipeline
from core.generate.sampler import MODEL_DIR, Model, get_model
from core.motion import Motion
from core.skeleton import NUM_JOINTS, PART_INDICES, REST_OFFSETS
from core.text.decompose import decompose


@pytest.fixture(scope="module")
def bank():
    b = memory.of(get_model())
    assert b is not None, f"{MODEL_DIR / memory.MEMORY_FILE} missing (make memory)"
    return b


def started(text, **kw):
    return [m.meta.get("memory") for m in generate(Request(text=text, **kw))]


@pytest.mark.parametrize("text,seconds", [
    ("a person walks forward", 12.0), ("a tired man walks forward", 2.0),
    ("someone strolls ahead happily", 3.0), ("a person bows happily", 4.0),
    ("a woman waves both hands", 6.0), ("a person runs forward", 6.0)])
def test_what_one_clip_of_the_data_answers_starts_from_one(text, seconds):
    got = started(text, seconds=seconds)[0]
    assert got is not None, text
    assert isinstance(got["file"], str) and isinstance(got["mirrored"], bool)


@pytest.mark.parametrize("text,arms", [
    ("a person walks forward while waving the right hand", ["right_arm"]),
    ("a tired man walks forward waving the left hand", ["left_arm"]),
    ("a person runs while waving both hands", ["left_arm", "right_arm"])])
def test_a_wave_on_a_gait_starts_from_a_gait_with_a_waving_clips_arms(bank, text, arms):
    """As the training composites were made: the arms a standing clip moves on a walk or run."""
    d = decompose(text)
    parts, style = d["periods"][0]["parts"], d["style"]
    assert not bank.kind(parts, style)                       # no one clip has both
    (m,) = bank.starts(parts, style, [0], 6.0, text)
    said = m.meta["memory"]
    assert said["arms"]["parts"] == arms
    gait = next(c for lb, c in bank.clips if (lb["file"], lb["mirrored"]) == (
        said["file"], said["mirrored"]))
    dlb, donor = next((lb, c) for lb, c in bank.clips if (lb["file"], lb["mirrored"]) == (
        said["arms"]["file"], said["arms"]["mirrored"]))
    arm = [j for a in arms for j in PART_INDICES[a] if j != 0]
    rest = [j for j in range(NUM_JOINTS) if j not in arm]
    n = m.num_frames
    donor = memory._slowed(dlb, donor, (n - 1) / m.fps)    # the arms' take, slowed to fit
    assert np.array_equal(m.rotations[:, arm], donor.rotations[:n, arm])
    assert np.array_equal(m.rotations[:gait.num_frames, rest], gait.rotations[:n, rest])
    assert started(text, seconds=6.0)[0]["arms"]["parts"] == arms


@pytest.mark.parametrize("text", [
    "a person walks forward with both hands raised",           # a raise lasts 2 s, not 6
    "a person walks forward, then waves the left hand",        # two periods
    "a person claps",                                          # no such clip
    "a person runs forward happily"])                          # no happy run in the data
def test_what_no_clip_answers_starts_from_noise(text):
    assert started(text, seconds=4.0) == [None]


def test_a_path_starts_from_a_gait_and_is_still_followed_exactly():
    from core.metrics import control_metrics
    path = {"points": [[0, 0], [1, 2], [2, 4], [4, 5]]}
    (m,) = generate(Request(text="a person walks", seconds=4.0, trajectory=path))
    assert m.meta["memory"] is not None and "walk" in m.meta["memory"]["file"]
    got = control_metrics(m, path)
    assert got["avg_err_m"] < 1e-6 and got["facing_err_max_deg"] < 1e-3, got
    # a said distance is the path's to keep: the clip need not say it
    assert started("a person walks forward 6 metres", seconds=5.0) != [None]
    # only forward gaits: a backward walk's clip along its path slid and read as no gait;
    # a backward walk starts from a forward walk played backward (from noise, a leg held up)
    (back,) = started("a person walks backward", seconds=5.0)
    assert back["played_backward"] and "_walk_" in back["file"]
    # a path makes whatever it carries travel: a standing clip is no start for it
    assert started("a woman waves both hands", seconds=6.0) != [None]
    assert started("a woman waves both hands", seconds=6.0, trajectory=path) == [None]
    # a gait said to go where the path goes is the data's forward gait along it (from noise,
    # "walks in a circle" raised its knees); a run stays a run
    for text, gait in (("a person walks in a circle", "walk"), ("someone jogs around", "run")):
        (m,) = generate(Request(text=text, seconds=5.0, trajectory=path))
        assert m.meta["memory"] is not None and f"_{gait}_" in m.meta["memory"]["file"], text


def test_edits_keyframes_and_loops_start_from_noise():
    walk = "a person walks forward"
    assert started(walk, seconds=3.0, loop=True) == [None]
    base = generate(Request(text=walk, seconds=3.0))[0]
    assert base.meta["memory"] is not None
    edit = generate(Request(parts={"right_arm": "waves the right hand"},
                            edit={"base": base, "parts": ["right_arm"], "frames": (0, 60)}))
    assert edit[0].meta.get("memory") is None
    keys = generate(Request(text=walk, seconds=3.0,
                            keyframes={"motion": base.slice(0, 2), "frames": [0, 80]}))
    assert keys[0].meta.get("memory") is None


def test_a_turn_is_never_looped_and_a_long_clip_never_cut_to_its_lead_in(bank):
    turn = decompose("a person walks forward turning left")["periods"][0]["parts"]
    kind = bank.kind(turn, None)
    assert kind and all(memory.turn(bank.clips[i][1]) > 45 for i in kind)
    longest = max(memory._duration(bank.clips[i][1]) for i in kind)
    assert bank.starts(turn, None, [0], longest * memory.SLOWEST + 0.5) is None  # would zigzag
    kick = decompose("a person kicks with the right leg")["periods"][0]["parts"]
    kind = bank.kind(kick, None)
    assert kind
    shortest = min(memory._duration(bank.clips[i][1]) for i in kind)
    assert bank.starts(kick, None, [0], shortest / 2) is None           # the lead-in alone
    assert bank.starts(kick, None, [0], shortest) is not None


def test_a_looped_walk_keeps_walking_through_the_seam(bank):
    walk = decompose("a person walks forward")["periods"][0]["parts"]
    (m,) = bank.starts(walk, None, [0], 30.0)
    clip = next(c for lb, c in bank.clips if lb["file"] == m.meta["memory"]["file"]
                and lb["mirrored"] == m.meta["memory"]["mirrored"])
    step = np.linalg.norm(np.diff(m.root_translation[:, :2], axis=0), axis=-1)
    seam = clip.num_frames - 1                       # the step from its last frame to a repeat
    assert step[seam] > 0.5 * np.median(step)


def test_a_clip_a_little_shorter_than_the_request_is_slowed_to_last_it(bank):
    for text in ("a person raises the right hand", "a person walks forward turning left"):
        parts = decompose(text)["periods"][0]["parts"]
        kind = bank.kind(parts, None)
        longest = max(memory._duration(bank.clips[i][1]) for i in kind)
        for seconds in (longest * 1.1, longest * memory.SLOWEST - 0.05):
            (m,) = bank.starts(parts, None, [0], seconds)
            clip = next(c for lb, c in bank.clips if lb["file"] == m.meta["memory"]["file"]
                        and lb["mirrored"] == m.meta["memory"]["mirrored"])
            assert memory._duration(clip) < seconds <= memory._duration(m) < seconds + 0.1
            assert m.fps == clip.fps
            # the whole clip, slower: the same first and last poses and the same way travelled
            assert _angle(m.rotations[0], clip.rotations[0]).max() < 1e-4
            assert _angle(m.rotations[-1], clip.rotations[-1]).max() < 1.0
            assert np.allclose(m.root_translation[-1], clip.root_translation[-1], atol=0.02)
        assert bank.starts(parts, None, [0], longest * memory.SLOWEST + 0.2) is None


def test_the_request_takes_the_take_nearest_its_length(bank):
    """A take's length goes with its tempo: a long raise is a slow one."""
    parts = decompose("a person raises the right hand")["periods"][0]["parts"]
    lengths = sorted({memory._duration(bank.clips[i][1]) for i in bank.kind(parts, None)})
    assert lengths[-1] - lengths[0] > 0.3                 # the bank keeps short and long takes
    for seconds in (lengths[0], lengths[-1], lengths[-1] * 1.2):
        starts = bank.starts(parts, None, [0, 1, 2], seconds, "a person raises the right hand")
        took = [memory._duration(next(c for lb, c in bank.clips if lb["file"] == m.meta[
            "memory"]["file"] and lb["mirrored"] == m.meta["memory"]["mirrored"]))
            for m in starts]
        assert took == sorted(took, key=lambda d: abs(d - seconds))
        assert abs(took[0] - seconds) == min(abs(d - seconds) for d in lengths)
    # a looped gait's take length is how long it was captured, not its tempo: the text orders
    walk = decompose("a person walks forward")["periods"][0]["parts"]
    firsts = {bank.starts(walk, None, [0], s, "a person walks forward")[0].meta["memory"][
        "file"] for s in (2.0, 6.0, 20.0)}
    assert len(firsts) == 1


def test_the_bank_keeps_takes_spread_over_their_lengths():
    from types import SimpleNamespace

    from models.training.memory import pick
    clips = [SimpleNamespace(labels={"content": "wave", "style": "normal", "file": f"{n}.bvh",
                                     "mirrored": False},
                             motion=SimpleNamespace(num_frames=n)) for n in range(40, 10, -1)]
    assert [m.num_frames for _, m in pick(clips, 3)] == [16, 26, 36]
    assert [m.num_frames for _, m in pick(clips[:2], 3)] == [39, 40]


def test_a_style_given_in_other_words_finds_its_clips(bank):
    walk = decompose("a person walks forward")["periods"][0]["parts"]
    for word in ("cheerful", "Happy", "happily"):
        got = {bank.clips[i][0]["style"] for i in bank.kind(walk, word)}
        assert got == {"happy"}, word


@pytest.mark.parametrize("counted,plain", [
    ("a person waves the right hand 9 times", "a person waves the right hand"),
    ("a tired woman waves both hands four times", "a tired woman waves both hands"),
    ("a man waves the left hand twice while walking forward",
     "a man waves the left hand while walking forward")])
def test_a_said_count_finds_the_kind_its_action_is(bank, counted, plain):
    """No clip's label says how many times; a clip that lasts the request repeats about as
    often (bench captions: 1.0 waves off the said count from the bank, 2.1 from noise)."""
    ds = [decompose(t) for t in (counted, plain)]
    assert any(t.endswith(("times", "twice")) for t in ds[0]["periods"][0]["parts"].values())
    got = [bank.kind(d["periods"][0]["parts"], d["style"]) or
           bank._composite(d["periods"][0]["parts"], d["style"], 6.0)[1] for d in ds]
    assert got[0] and got[0] == got[1]


def test_any_style_starts_from_takes_of_every_style_where_the_text_says_none(bank):
    """Style "any" (vocabulary.ANY_STYLE): the data's takes of every style, nearest the length
    first; the network is told no style, and a style the text says still decides."""
    from core.generate import compose
    from core.text.vocabulary import ANY_STYLE
    raise_ = decompose("a person raises the left hand")["periods"][0]["parts"]
    normal, every = bank.kind(raise_, None), bank.kind(raise_, ANY_STYLE)
    assert set(normal) < set(every)
    assert len({bank.clips[i][0]["style"] for i in every}) >= 4
    longest = max(memory._duration(bank.clips[i][1]) for i in normal)
    seconds = longest * memory.SLOWEST + 1.0           # no normal take lasts it
    text = "a person raises the left hand"
    assert started(text, seconds=seconds)[0] is None
    got = started(text, seconds=seconds, style="Any", variations=2)
    assert all(g is not None and g["style"] != "normal" for g in got)
    assert compose.plan(Request(text=text, style=ANY_STYLE)) == compose.plan(Request(text=text))
    tired = started("a tired man walks forward", seconds=4.0, style=ANY_STYLE, variations=3)
    assert {g["style"] for g in tired} == {"tired"}
    assert started("a person walks forward", style=ANY_STYLE, variations=3) != \
        started("a person walks forward", variations=3)


def test_a_said_manner_is_still_matched_with_it(bank):
    """The labels' own texts say manners ("moves forward quickly"), so a run stays a run."""
    run = decompose("a person runs forward")["periods"][0]["parts"]
    assert {bank.clips[i][0]["content"] for i in bank.kind(run, None)} == {"run"}


def test_a_clip_is_looped_only_where_it_travels(bank):
    parts = decompose("a person raises the right hand")["periods"][0]["parts"]
    kind = bank.kind(parts, None)
    assert kind, "the bank has right-hand raises"
    longest = max(memory._duration(bank.clips[i][1]) for i in kind)
    assert bank.starts(parts, None, [0], longest * memory.SLOWEST + 0.2) is None  # raised twice
    assert bank.starts(parts, None, [0], longest - 0.5) is not None
    walk = decompose("a person walks forward")["periods"][0]["parts"]
    (m,) = bank.starts(walk, None, [0], 30.0)
    assert memory._duration(m) >= 30.0
    assert np.linalg.norm(m.root_translation[-1, :2] - m.root_translation[0, :2]) > 20.0


def test_the_seed_picks_the_clip_and_the_same_seed_gives_the_same_bits():
    kw = dict(text="a person walks forward", seconds=2.0, variations=3, seed=4)
    a, b = generate(Request(**kw)), generate(Request(**kw))
    assert all(np.array_equal(x.rotations, y.rotations) for x, y in zip(a, b))
    assert [m.meta["memory"] for m in a] == [m.meta["memory"] for m in b]
    picked = [m.meta["memory"]["file"] for m in a]
    assert len(set(picked)) == 3              # variations start from different takes, not
                                              # from one take and its mirror
    (single,) = generate(Request(**dict(kw, variations=1, seed=5)))
    assert np.array_equal(single.rotations, a[1].rotations)       # variation k = seed + k
    assert not np.allclose(a[0].rotations, a[1].rotations)


def test_the_bank_holds_training_clips_only(bank):
    sources, _ = discover(DATA)
    split = assign_splits(sources)
    files = {lb["file"] for lb, _ in bank.clips}
    by_file = {f: s for (_, f), s in split.items()}
    assert files and all(by_file[f] == "train" for f in files), \
        sorted(f for f in files if by_file[f] != "train")


def _angle(a, b):
    return np.degrees(2 * np.arccos(np.clip(np.abs(np.sum(a * b, -1)), 0, 1)))


def _clip(n, seed, content):
    rng = np.random.default_rng(seed)
    rots = Q.normalize(np.cumsum(0.1 * rng.normal(size=(n, NUM_JOINTS, 4)), 0) + [1, 0, 0, 0])
    root = np.c_[np.linspace(3, 5, n), np.linspace(-1, 2, n), np.full(n, 0.9)]
    labels = {"dataset": "d", "content": content, "style": "normal",
              "file": f"d_{content}_normal_{seed:03d}"}
    return labels, Motion(20.0, root, rots, REST_OFFSETS.copy())


def test_pack_and_load_round_trip_within_storage_precision(tmp_path):
    clips = [_clip(41, 1, "walk"), _clip(17, 2, "raise-up-left-hand")]  # 2 s and 0.8 s
    np.savez(tmp_path / "bank.npz", **memory.pack(clips))
    b = memory.Memory(tmp_path / "bank.npz")
    assert len(b.clips) == 4
    for k, (labels, m) in enumerate(clips):
        (lb, got), (mlb, mirrored) = b.clips[2 * k], b.clips[2 * k + 1]
        assert lb["file"] == labels["file"] and not lb["mirrored"] and mlb["mirrored"]
        assert mlb["content"] == ("walk", "raise-up-right-hand")[k]
        assert got.fps == memory.FPS and got.num_frames == (m.num_frames + 1) // 2
        want = m.slice(0, m.num_frames)
        want.rotations, want.root_translation = m.rotations[::2], m.root_translation[::2]
        want.root_translation = want.root_translation - [3, -1, 0]
        assert _angle(got.rotations, want.rotations).max() < 1.5
        np.testing.assert_allclose(got.root_translation, want.root_translation, atol=6e-4)
        back = want.mirrored()
        assert _angle(mirrored.rotations, back.rotations).max() < 1.5
        np.testing.assert_allclose(mirrored.root_translation, back.root_translation, atol=6e-4)


def test_a_bank_clip_is_its_file_retargeted(bank, data_dir):
    from core.dataset import TRAIN_FPS
    from core.retarget import retarget_bvh
    lb, got = next(c for c in bank.clips if c[0]["file"] == "dataset-2_walk_normal_015"
                   and not c[0]["mirrored"])
    path = next(data_dir.glob(f"*/data/{lb['file']}.bvh.xz"))
    want = retarget_bvh(path, fps=TRAIN_FPS)
    idx = np.round(np.arange(got.num_frames) * TRAIN_FPS / got.fps).astype(int)
    assert _angle(got.rotations, want.rotations[idx]).max() < 1.5
    root = want.root_translation[idx] - np.r_[want.root_translation[0, :2], 0.0]
    np.testing.assert_allclose(got.root_translation, root, atol=2e-3)


def _damaged(good, how):
    """The shipped bank's bytes damaged one way."""
    if how == "empty":
        return b""
    if how == "cut":
        return good[:len(good) // 2]
    if how == "flipped":
        mid = len(good) // 2
        return good[:mid] + bytes(255 - b for b in good[mid:mid + 64]) + good[mid + 64:]
    with np.load(MODEL_DIR / memory.MEMORY_FILE) as z:
        arrays = dict(z)
    if how == "lengths":
        arrays["lengths"] = arrays["lengths"] + 1
    elif how == "labels":
        arrays["labels"] = np.array('["a", "b"]')
    elif how == "offsets":
        arrays["offsets"] = arrays["offsets"][:, :5]
    import io
    out = io.BytesIO()
    np.savez(out, **arrays)
    return out.getvalue()


@pytest.mark.parametrize("how", ["not a bank", "empty", "cut", "flipped", "lengths", "labels",
                                 "offsets"])
def test_a_damaged_bank_names_its_file(tmp_path, how):
    good = (MODEL_DIR / memory.MEMORY_FILE).read_bytes()
    path = tmp_path / memory.MEMORY_FILE
    path.write_bytes(b"not a bank" if how == "not a bank" else _damaged(good, how))
    with pytest.raises(MotionError, match=r"memory\.npz: corrupt motion bank.*make memory"):
        memory.Memory(path)


def test_a_corrupt_bank_stops_generation_and_a_missing_one_means_noise(tmp_path):
    folder = tmp_path / "gen"
    shutil.copytree(MODEL_DIR, folder)
    (folder / memory.MEMORY_FILE).write_bytes(b"not a bank")
    with pytest.raises(MotionError, match=r"memory\.npz: corrupt motion bank.*make memory"):
        generate(Request(text="a person walks forward", seconds=1.0), model=get_model(folder))
    (folder / memory.MEMORY_FILE).unlink()
    memory._banks.clear()
    (m,) = generate(Request(text="a person walks forward", seconds=1.0), model=get_model(folder))
    assert m.meta.get("memory") is None


def test_the_bench_ablation_never_starts_from_the_bank():
    task = {"text": "a person walks forward", "seconds": 2.0}
    assert adapters.diffusion(task).meta["memory"] is not None
    assert adapters.diffusion_no_memory(task).meta.get("memory") is None
    # the render error's ablation changes bank starts only
    as_rendered = adapters.diffusion_as_rendered(task)
    assert as_rendered.meta["memory"] is not None
    assert not np.array_equal(as_rendered.rotations, adapters.diffusion(task).rotations)
    clap = {"text": "a person claps", "seconds": 2.0}
    assert np.array_equal(adapters.diffusion_as_rendered(clap).rotations,
                          adapters.diffusion(clap).rotations)


def _wrists_over_pelvis(m):
    from core.skeleton import JOINT_INDEX as J
    p = m.positions()
    return max(float((p[:, J[w], 2] - p[:, J["pelvis"], 2]).max())
               for w in ("left_wrist", "right_wrist"))


@pytest.mark.parametrize("text,style", [("idle standing pose, arms relaxed at the sides", "normal"),
                                        ("an old man stands still", "elderly")])
def test_a_body_told_to_stand_starts_from_a_held_standing_pose(text, style):
    # the data has no idle stand: from noise an arm rose to the head (1.0 m over the pelvis
    # in 4 of 4 seeds for the first text)
    for seed in range(3):
        (m,) = generate(Request(text=text, seconds=3.0, seed=seed))
        assert m.meta["memory"]["held"] and m.meta["memory"]["style"] == style
        assert _wrists_over_pelvis(m) < 0.0, (text, seed)


def test_a_held_stand_sways_as_a_standing_take_does_with_its_arms_hanging(bank):
    from core.skeleton import JOINT_INDEX as J
    assert memory._back_and_forth(9, 4).tolist() == [0, 1, 2, 3, 2, 1, 0, 1, 2]
    for seed in range(3):
        (m,) = generate(Request(text="a person stands still", seconds=8.0, seed=seed))
        assert m.meta["memory"]["held"]
        p = m.positions()
        speed = np.linalg.norm(np.diff(p, axis=0), axis=-1).mean() * m.fps
        assert speed > 0.015, seed                    # held as one pose: 0.004-0.008 m/s
        sway = np.ptp(p[:, J["pelvis"]], axis=0)
        assert 0.005 < sway[:2].max() < 0.06 and sway[2] < 0.03, seed     # no step, no hop
        assert _wrists_over_pelvis(m) < 0.0, seed
    # the start: the take's pelvis and legs, its first pose's arms hanging in the world
    (start,) = bank.held(None, [0], 8.0, "a person stands still")
    lb = start.meta["memory"]
    take = next(m for b, m in bank.clips if b["file"] == lb["file"]
                and b["mirrored"] == lb["mirrored"])
    n = take.num_frames
    assert 2 < n < start.num_frames             # played forward, then backward
    frames = memory._back_and_forth(start.num_frames, n)
    assert np.array_equal(start.root_translation, take.root_translation[frames])
    knee = J["left_knee"]
    assert np.array_equal(start.rotations[:, knee], take.rotations[frames, knee])
    arm = start.global_rotations()[:, J["left_shoulder"]]
    assert np.allclose(np.abs(np.sum(arm * arm[:1], -1)), 1.0)
    assert np.array_equal(start.rotations[:, J["head"]],
                          np.repeat(take.rotations[:1, J["head"]], start.num_frames, 0))


def _head_turn_deg(m):
    """The head's largest turn (neck and head, degrees) from its first frame's."""
    from core.skeleton import JOINT_INDEX as J
    q = Q.mul(m.rotations[:, J["neck"]], m.rotations[:, J["head"]])
    return float(np.degrees(2 * np.arccos(np.abs(np.sum(q * q[:1], -1)).clip(0, 1))).max())


def test_a_standing_head_action_is_an_edit_of_the_held_stand(monkeypatch):
    text = "a person stands and looks up"
    for seed in range(3):
        (m,) = generate(Request(text=text, seconds=3.0, seed=seed))
        assert m.meta["head_later"] and m.meta["parts"]["head"] == "looks up"
        assert _wrists_over_pelvis(m) < 0.0           # from noise both arms rose, 3 of 3
        assert _head_turn_deg(m) > 8.0, seed          # 12-15 degrees
    # held alone, the head kept still too (1-3 degrees)
    from core.generate import compose
    monkeypatch.setattr(compose, "head_alone", lambda *a: False)
    assert _head_turn_deg(generate(Request(text=text, seconds=3.0))[0]) < 5.0


def test_a_start_from_the_bank_samples_from_its_noise_level(monkeypatch):
    rows = []
    real_run = Model.run
    monkeypatch.setattr(Model, "run", lambda self, feeds: (rows.append(len(feeds["x_t"])),
                                                           real_run(self, feeds))[1])
    (m,) = generate(Request(text="a person walks forward", seconds=2.0))
    assert m.meta["memory"] is not None
    # the preset's 20 steps x the clip's noise level (0.6): 12 from t = 599 down, guided down to
    # pipeline.GUIDANCE_FLOOR (599 ... 327; from noise the first runs alone), then the clip's
    # render (memory.RENDER_STEPS, at t = 49 and 0: below the floor)
    assert rows == [2] * 6 + [1] * 6 + [1] * memory.RENDER_STEPS
    monkeypatch.setattr(pipeline, "_memory_starts", lambda *a: None)
    rows.clear()
    generate(Request(text="a person walks forward", seconds=2.0))
    assert rows == [1] + [2] * 13 + [1] * 6


def test_a_start_from_the_bank_gets_back_what_the_network_renders_away(monkeypatch):
    from core.generate import representation as R
    seen = {}
    real_error, real_finish = pipeline._render_error, pipeline._finish

    def error(*a):
        out = real_error(*a)
        seen["clip"], seen["error"] = a[-2][0], out[0]
        return out
    monkeypatch.setattr(pipeline, "_render_error", error)
    monkeypatch.setattr(pipeline, "_finish", lambda x, *a: (seen.setdefault("x", []).append(x),
                                                           real_finish(x, *a))[1])
    req = Request(text="an old man walks forward", seconds=4.0)
    generate(req)
    monkeypatch.setattr(pipeline, "_render_error", lambda *a: 0.0)
    generate(req)
    err, clip, (given, plain) = seen["error"], seen["clip"], seen["x"]
    pose = np.r_[R.JOINT0:R.CONTACTS.start]
    assert not err[:, :2].any() and not err[:, R.CONTACTS].any()     # the feet set those
    assert np.abs(err[:, pose]).mean() > 1e-3
    # low-passed: its second difference is far smaller than it is (unsmoothed: 0.23 of it)
    assert np.abs(np.diff(err[:, pose], 2, axis=0)).mean() < 0.1 * np.abs(err[:, pose]).mean()
    assert np.allclose(given - plain, err)
    # given back, the pose is nearer the clip the network started from
    assert (np.abs(given - clip)[:, pose].mean() < 0.9 * np.abs(plain - clip)[:, pose].mean())


def test_a_start_from_the_bank_keeps_its_takes_swing(monkeypatch):
    from core.skeleton import JOINTS
    taken = []
    real_starts = memory.Memory.starts
    monkeypatch.setattr(memory.Memory, "starts", lambda self, *a, **k: (
        taken.append(real_starts(self, *a, **k)), taken[-1])[1])

    def swing(m):        # the wrists' speed about the pelvis, m/s (any heading)
        m = m.resample(20.0)
        p = m.positions()
        rel = p[:, [JOINTS.index("left_wrist"), JOINTS.index("right_wrist")]] - p[:, :1]
        return np.linalg.norm(np.diff(rel, axis=0), axis=-1).mean() * m.fps

    req = Request(text="the regular figure waves both hands", seconds=6.7)
    (m,) = generate(req)
    take = taken[-1][0]
    assert m.meta["memory"]["file"] == "dataset-2_wave-both-hands_normal_002"
    assert swing(m) > 0.75 * swing(take)
    # without the clip's faster motion given back, the network waves this take about half as
    # fast as it was captured
    monkeypatch.setattr(memory, "DETAIL_SIGMA", memory.DETAIL_SMOOTH)
    (plain,) = generate(req)
    assert swing(plain) < 0.65 * swing(take)


def test_the_command_line_says_which_clip_it_started_from(tmp_path):
    import subprocess
    import sys
    from conftest import ROOT

    def run(text, *more):
        return subprocess.run([sys.executable, "-m", "core", "generate", "--text", text,
                               "--seconds", "2", *more, "--out", str(tmp_path / "m.npz")],
                              cwd=ROOT, capture_output=True, text=True, check=True).stdout
    assert "; started from dataset-" in run("a tired man walks forward")
    assert "started from" not in run("a person claps")
    assert "started from" in run("a person raises the left hand", "--style", "any",
                                 "--seconds", "6")              # the last --seconds counts


def test_a_backward_walk_from_a_forward_walk_played_backward_keeps_its_feet_down():
    # from noise, seed 2 of 0-3 held a leg up (ankle 0.66 m) through most of the clip
    from core.skeleton import JOINT_INDEX as J
    for seed in range(4):
        (m,) = generate(Request(text="a person walks backwards", seconds=6.0, seed=seed))
        assert m.meta["memory"]["played_backward"], seed
        ankles = m.positions()[:, [J["left_ankle"], J["right_ankle"]], 2]
        assert ankles.max() < 0.4, (seed, ankles.max())
        assert m.root_translation[-1, 1] - m.root_translation[0, 1] > 4.0    # backward: +Y


@pytest.mark.parametrize("text,way", [("a person takes three steps forward", "walk"),
                                      ("step back a few steps", "backward"),
                                      ("takes three steps to the right", "walk-right"),
                                      ("a person walks backward 2 metres, then stands still",
                                       "backward")])
def test_counted_steps_start_from_a_take_then_a_held_stand_and_keep_their_legs_down(text, way):
    # from noise both legs stuck out ahead, both ankles 0.3-0.4 m up over the first second
    # (tools/step_check.py: in 1 of 4 motions; the backward walk of 2 m: seed 0 of 4)
    from core.skeleton import JOINT_INDEX as J
    for seed in range(3):
        (m,) = generate(Request(text=text, seconds=6.0, seed=seed))
        got = m.meta["memory"]
        assert got["then"]["held"] and got.get("played_backward", False) == (way == "backward")
        ankles = m.positions()[:, [J["left_ankle"], J["right_ankle"]], 2]
        assert (ankles - ankles.min(0)).min(1).max() < 0.15, (text, seed)


def test_a_take_then_a_stand_goes_on_from_where_the_take_ends(bank):
    walk = bank.starts({"left_leg": "walks forward", "right_leg": "walks forward",
                        "trajectory": "moves forward", "left_arm": "swings naturally",
                        "right_arm": "swings naturally", "head": "looks ahead",
                        "torso": "stays upright"}, None, [0], 2.0)[0]
    stand = bank.held(None, [0], 3.0)[0]
    walk.rotations[:, 0] = Q.mul(Q.from_yaw(0.7), walk.rotations[:, 0])   # facing elsewhere
    out = memory.then_stand(walk, stand)
    n, k = walk.num_frames - 1, int(round(memory.STOP_SECONDS * walk.fps))
    assert out.num_frames == n + stand.num_frames
    assert np.array_equal(out.rotations[:n - k], walk.rotations[:n - k])     # the take as it is
    assert np.array_equal(out.root_translation[:n, :2], walk.root_translation[:n, :2])
    # the stand: its pose, turned to the take's last heading, from the take's last position
    assert Q.yaw(out.rotations[n, 0]) == pytest.approx(Q.yaw(walk.rotations[-1, 0]), abs=1e-9)
    assert out.root_translation[n, :2] == pytest.approx(walk.root_translation[-1, :2])
    assert np.allclose(out.rotations[n:, 1:], stand.rotations[:, 1:])
    # blended: no joint turns more than 55 degrees from one frame to the next (69 unblended)
    step = Q.angle_between(out.rotations[1:], out.rotations[:-1])
    assert np.degrees(step).max() < 55.0


@pytest.mark.parametrize("text", ["a person backs up slowly", "she steps back"])
def test_stepping_legs_swing_the_arms_and_keep_the_legs_down(text):
    # the decomposer's step keeps the arms idle (LGTM's table); told to hang beside stepping
    # legs, both legs stuck out ahead in the air (both ankles 15 cm up: 0.27-0.75 of the frames)
    from core.generate import compose
    from core.skeleton import JOINT_INDEX as J
    from core.text import vocabulary as V
    assert decompose(text)["parts"]["left_arm"] == V.IDLE["left_arm"]
    (period,) = compose.plan(Request(text=text).validated()[0])
    assert period["parts"]["left_arm"] == period["parts"]["right_arm"] == compose.STEP_SWING
    for seed in range(2):
        (m,) = generate(Request(text=text, seconds=6.0, seed=seed))
        assert m.meta["memory"]["played_backward"]
        ankles = m.positions()[:, [J["left_ankle"], J["right_ankle"]], 2]
        assert (ankles - ankles.min(0)).min(1).max() < 0.15, (text, seed)


@pytest.mark.parametrize("text,way", [("a person walks sideways to the left", "left"),
                                      ("he sidesteps to the right", "right"),
                                      ("She sidesteps to her left.", "left")])
def test_a_sideways_walk_starts_from_the_datas_sideways_take_that_way(text, way):
    # its words match no take's (0.75 against MIN_MATCH): from noise the legs read "other"
    for seed in range(2):
        (m,) = generate(Request(text=text, seconds=5.0, seed=seed))
        got = m.meta["memory"]
        content = "walk-left" if ("walk-left" in got["file"]) != got["mirrored"] else "walk-right"
        assert content == f"walk-{way}", (text, seed, got)
        went = m.root_translation[-1, 0] - m.root_translation[0, 0]
        assert went == pytest.approx(4.5 if way == "left" else -4.5)    # the character's side
