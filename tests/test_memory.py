"""The generator's motion bank (core.generate.memory): which requests start from a real clip,
that the bank holds training clips only, and that it stores what it is given."""
import shutil

import numpy as np
import pytest

from conftest import DATA
from core import quat as Q
from core.dataset import assign_splits, discover
from core.errors import MotionError
from core.generate import Request, generate, memory, pipeline
from core.generate.sampler import MODEL_DIR, Model, get_model
from core.motion import Motion
from core.skeleton import NUM_JOINTS, REST_OFFSETS
from core.text.decompose import decompose


@pytest.fixture(scope="module")
def bank():
    b = memory.of(get_model())
    assert b is not None, f"{MODEL_DIR / memory.MEMORY_FILE} missing (make memory)"
    return b


def started(text, **kw):
    return [m.meta.get("memory") for m in generate(Request(text=text, **kw))]


@pytest.mark.parametrize("text", [
    "a person walks forward", "a tired man walks forward", "someone strolls ahead happily",
    "a person bows happily", "a woman waves both hands", "a person runs forward"])
def test_what_one_clip_of_the_data_answers_starts_from_one(text):
    got = started(text, seconds=2.0)[0]
    assert got is not None, text
    assert isinstance(got["file"], str) and isinstance(got["mirrored"], bool)


@pytest.mark.parametrize("text", [
    "a person walks forward while waving the right hand",      # a composition
    "a person walks forward, then waves the left hand",        # two periods
    "a person walks sideways to the left",                     # no such clip
    "a person walks forward 6 metres",                         # a said distance: a path
    "a person runs forward happily"])                          # no happy run in the data
def test_what_no_clip_answers_starts_from_noise(text):
    assert started(text, seconds=4.0) == [None]


def test_paths_edits_keyframes_and_loops_start_from_noise():
    walk = "a person walks forward"
    assert started(walk, seconds=3.0, trajectory={"points": [[0, 0], [1, 2], [2, 4]]}) == [None]
    assert started(walk, seconds=3.0, loop=True) == [None]
    base = generate(Request(text=walk, seconds=3.0))[0]
    assert base.meta["memory"] is not None
    edit = generate(Request(parts={"right_arm": "waves the right hand"},
                            edit={"base": base, "parts": ["right_arm"], "frames": (0, 60)}))
    assert edit[0].meta.get("memory") is None
    keys = generate(Request(text=walk, seconds=3.0,
                            keyframes={"motion": base.slice(0, 2), "frames": [0, 80]}))
    assert keys[0].meta.get("memory") is None


def test_a_clip_is_looped_only_where_it_travels(bank):
    parts = decompose("a person raises the right hand")["periods"][0]["parts"]
    kind = bank.kind(parts, None)
    assert kind, "the bank has right-hand raises"
    longest = max(memory._duration(bank.clips[i][1]) for i in kind)
    assert bank.starts(parts, None, [0], longest + 0.5) is None    # never raised twice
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
    picked = [(m.meta["memory"]["file"], m.meta["memory"]["mirrored"]) for m in a]
    assert len(set(picked)) == 3                      # variations start from different clips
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


def test_pack_and_load_round_trip_within_storage_precision(tmp_path):
    rng = np.random.default_rng(0)
    n = 41                                               # 2 s at 20 fps
    rots = Q.normalize(rng.normal(size=(n, NUM_JOINTS, 4)))
    root = np.c_[np.linspace(3, 5, n), np.linspace(-1, 2, n), np.full(n, 0.9)]
    m = Motion(20.0, root, rots, REST_OFFSETS.copy())
    labels = {"dataset": "d", "content": "walk", "style": "normal", "file": "d_walk_normal_001"}
    np.savez(tmp_path / "bank.npz", **memory.pack([(labels, m)]))
    b = memory.Memory(tmp_path / "bank.npz")
    (lb, got), (mlb, mirrored) = b.clips
    assert lb["file"] == labels["file"] and not lb["mirrored"] and mlb["mirrored"]
    assert got.fps == memory.FPS and got.num_frames == 21
    want = m.rotations[::2]
    angle = np.degrees(2 * np.arccos(np.clip(np.abs(np.sum(got.rotations * want, -1)), 0, 1)))
    assert angle.max() < 1.5
    np.testing.assert_allclose(got.root_translation, root[::2] - [3, -1, 0], atol=6e-4)


def test_a_corrupt_bank_names_its_file_and_a_missing_one_means_noise(tmp_path):
    folder = tmp_path / "gen"
    shutil.copytree(MODEL_DIR, folder)
    (folder / memory.MEMORY_FILE).write_bytes(b"not a bank")
    with pytest.raises(MotionError, match=r"memory\.npz: corrupt motion bank.*make memory"):
        generate(Request(text="a person walks forward", seconds=1.0), model=get_model(folder))
    (folder / memory.MEMORY_FILE).unlink()
    memory._banks.clear()
    (m,) = generate(Request(text="a person walks forward", seconds=1.0), model=get_model(folder))
    assert m.meta.get("memory") is None


def test_the_bench_ablation_never_starts_from_the_bank(monkeypatch):
    monkeypatch.setattr(pipeline, "_memory_starts", lambda *a: None)
    assert started("a person walks forward", seconds=2.0) == [None]


def test_a_start_from_the_bank_samples_from_its_noise_level(monkeypatch):
    rows = []
    real_run = Model.run
    monkeypatch.setattr(Model, "run", lambda self, feeds: (rows.append(len(feeds["x_t"])),
                                                           real_run(self, feeds))[1])
    (m,) = generate(Request(text="a person walks forward", seconds=2.0))
    assert m.meta["memory"] is not None
    assert rows == [2] * 20          # the preset's 20 steps from the clip's noise level down,
    #                                  all guided (from noise the first runs alone: [1] + [2] * 19)
    monkeypatch.setattr(pipeline, "_memory_starts", lambda *a: None)
    rows.clear()
    generate(Request(text="a person walks forward", seconds=2.0))
    assert rows == [1] + [2] * 19
