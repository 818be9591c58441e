"""The training-set cache (core/dataset.py): labels, mirrors, splits, skips, incremental builds.

Real Bandai files (a small subset linked into a tmp folder) where real data exists; a synthetic
stand-in retargeter where the answer must be exact (fallback label tables, split rules).
"""
import json
import shutil
from collections import Counter, defaultdict
from pathlib import Path

import numpy as np
import pytest

from conftest import DATA, ROOT, bandai_files
from core import dataset as D
from core import quat as Q
from core.cli import main as cli_main
from core.errors import MotionError
from core.motion import mirror, rest_motion
from core.text.vocabulary import mirror_content

FPS = D.TRAIN_FPS
# 3 files of one content x style cell (gets train, val and test), 3 single files of others.
REAL = {("walk-turn-left", "normal"): 3, ("wave-right-hand", "elderly"): 1,
        ("raise-up-left-hand", "active"): 1, ("walk", "youthful"): 1}


def fake_retarget(path, fps):
    """Stand-in retargeter for fake BVH text 'FRAMES n SEED s': exact, deterministic motion."""
    words = Path(path).read_text().split()
    if len(words) != 4 or words[0] != "FRAMES":
        raise MotionError(f"{path}: not a fake BVH")
    n, seed = int(words[1]), int(words[3])
    m = rest_motion(n, fps)
    rng = np.random.default_rng(seed)
    m.rotations = Q.normalize(m.rotations + 0.3 * rng.standard_normal(m.rotations.shape))
    m.root_translation = m.root_translation + rng.standard_normal((n, 3)) * 0.1
    return m


def _boom(path, fps):
    raise AssertionError(f"retargeted {path} although it was cached")


@pytest.fixture(scope="module")
def real_folder(tmp_path_factory):
    """6 real dataset-2 files (JSON + BVH linked), a truncated BVH and a JSON without BVH."""
    src = DATA / "Bandai-Namco-Research-Motiondataset-2"
    if not src.is_dir():
        pytest.skip(f"real data not found at {DATA}")
    pytest.importorskip("core.retarget")
    root = tmp_path_factory.mktemp("bandai")
    ds = root / src.name
    (ds / "data").mkdir(parents=True)
    shutil.copytree(src / "cfg", ds / "cfg")
    for (content, style), n in REAL.items():
        for f in bandai_files(2, content, style)[:n]:
            (ds / "data" / f.name).symlink_to(f)
            shutil.copy(f.with_name(f.name[:-len(".bvh.xz")] + ".json"), ds / "data")
    walk = bandai_files(2, "walk", "normal")[0]
    import lzma
    text = lzma.open(walk, "rt").read()
    (ds / "data" / "dataset-2_walk_normal_900.bvh").write_text(text[:len(text) * 2 // 3])
    (ds / "data" / "dataset-2_walk_normal_900.json").write_text('{"content": 0, "style": 5}')
    (ds / "data" / "dataset-2_walk_normal_901.json").write_text('{"content": 0, "style": 5}')
    return root


@pytest.fixture(scope="module")
def real_cache(real_folder, tmp_path_factory):
    cache = tmp_path_factory.mktemp("cache")
    import io
    import contextlib
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        man = D.build(real_folder, cache, fps=FPS, workers=2, log=lambda *a: None)
    return cache, man, err.getvalue()


def test_real_build_labels_and_skips(real_cache):
    cache, man, stderr = real_cache
    assert man["counts"]["files"] == 6 and man["counts"]["clips"] == 12
    # both bad inputs are skipped with a warning naming them; nothing else is skipped
    bad = [line for line in stderr.splitlines() if line.startswith("warning: skipped")]
    assert len(bad) == 2, stderr
    assert any("dataset-2_walk_normal_900.bvh" in line for line in bad)
    assert any("dataset-2_walk_normal_901.json" in line and "missing" in line for line in bad)
    assert len(man["skipped"]) == 2
    labels = [lab for sp in D.SPLITS for lab in D.load_arrays(cache, sp)["labels"]]
    assert all(tuple(lab) == D._LABEL_KEYS for lab in labels)
    got = Counter((lab["content"], lab["style"]) for lab in labels if not lab["mirrored"])
    assert got == Counter(REAL)
    assert {lab["dataset"] for lab in labels} == {"dataset-2"}
    mirrored = Counter(lab["content"] for lab in labels if lab["mirrored"])
    assert mirrored == Counter({"walk-turn-right": 3, "wave-left-hand": 1,
                                "raise-up-right-hand": 1, "walk": 1})


def test_real_clips_are_retargeted_and_mirrored(real_cache):
    from core.retarget import retarget_bvh
    cache, _, _ = real_cache
    clips = [c for sp in D.SPLITS for c in D.load(cache, sp)]
    assert len(clips) == 12
    for orig, mir in zip(clips[::2], clips[1::2]):
        assert orig.labels["file"] == mir.labels["file"]
        assert not orig.labels["mirrored"] and mir.labels["mirrored"]
        assert orig.motion.fps == FPS
        want = mirror(orig.motion)
        np.testing.assert_allclose(mir.motion.rotations, want.rotations, atol=1e-6)
        np.testing.assert_allclose(mir.motion.root_translation, want.root_translation, atol=1e-6)
        np.testing.assert_allclose(mir.motion.positions(), want.positions(), atol=1e-5)
    # the cached clip is the retargeted file at the training rate (float32 storage)
    first = clips[0]
    path = next(DATA.glob(f"*/data/{first.labels['file']}.bvh.xz"))
    ref = retarget_bvh(str(path), fps=FPS)
    assert first.motion.num_frames == ref.num_frames
    np.testing.assert_allclose(first.motion.positions(), ref.positions(), atol=1e-4)
    # a mirrored walk-turn-left turns the other way: its heading change flips sign
    turn = next(c for c in clips if c.labels["content"] == "walk-turn-left")
    turn_m = next(c for c in clips if c.labels["file"] == turn.labels["file"] and
                  c.labels["mirrored"])
    yaw = np.unwrap(Q.yaw(turn.motion.rotations[:, 0]))
    yaw_m = np.unwrap(Q.yaw(turn_m.motion.rotations[:, 0]))
    assert abs(yaw[-1] - yaw[0]) > 0.5
    assert np.isclose(yaw_m[-1] - yaw_m[0], -(yaw[-1] - yaw[0]), atol=1e-3)


def test_real_split_by_file(real_cache):
    cache, man, _ = real_cache
    where = defaultdict(set)
    for sp in D.SPLITS:
        for lab in D.load_arrays(cache, sp)["labels"]:
            where[lab["file"]].add((sp, lab["mirrored"]))
    for f, places in where.items():         # a file and its mirror share one split
        assert len({sp for sp, _ in places}) == 1 and len(places) == 2, (f, places)
    cell = [f for f in where if "walk-turn-left_normal" in f]
    assert sorted(next(iter(where[f]))[0] for f in cell) == ["test", "train", "val"]
    assert {sp: c["files"] for sp, c in man["counts"]["splits"].items()} == \
        {"train": 4, "val": 1, "test": 1}


def test_real_rebuild_is_incremental(real_folder, real_cache, tmp_path):
    cache, man, _ = real_cache
    again = D.build(real_folder, cache, fps=FPS, workers=1, retarget=_boom, log=lambda *a: None)
    assert again["signature"] == man["signature"]
    # a new copy of the cache folder with one clip file removed: only that one is retargeted
    copy = tmp_path / "cache"
    shutil.copytree(cache, copy)
    victim = sorted((copy / "clips").rglob("*.npz"))[0]
    victim.unlink()
    calls = []

    def counting(path, fps):
        from core.retarget import retarget_bvh
        calls.append(Path(path).name)
        return retarget_bvh(path, fps=fps)
    (copy / "manifest.json").unlink()          # as after an interrupted build: assemble again
    D.build(real_folder, copy, fps=FPS, workers=1, retarget=counting, log=lambda *a: None)
    assert calls == [victim.stem + ".bvh.xz", "dataset-2_walk_normal_900.bvh"]
    for sp in D.SPLITS:
        a, b = D.load_arrays(cache, sp), D.load_arrays(copy, sp)
        assert a["labels"] == b["labels"]
        np.testing.assert_array_equal(a["rotations"], b["rotations"])


# ---- synthetic: exact answers ---------------------------------------------------------------
def _fake_folder(root, rows, kind="csv"):
    root.mkdir(parents=True, exist_ok=True)
    for i, (name, content, style) in enumerate(rows):
        (root / name).write_text(f"FRAMES {10 + i} SEED {i}")
    if kind == "csv":
        lines = ["file,content,style"] + [f"{n},{c},{s}" for n, c, s in rows]
        (root / "labels.csv").write_text("\n".join(lines) + "\n")
    else:
        (root / "labels.json").write_text(json.dumps(
            [{"file": n, "content": c, "style": s} for n, c, s in rows]))
    return root


def test_fallback_labels_and_exact_arrays(tmp_path):
    rows = [("a.bvh", "wave-left-hand", "happy"), ("b.bvh", "walk", "tired"),
            ("c.bvh", "turn_right", "")]
    data = _fake_folder(tmp_path / "data" / "mine", rows, kind="json")
    (data / "broken.bvh").write_text("HIERARCHY")
    lab = json.loads((data / "labels.json").read_text())
    lab += [{"file": "broken.bvh", "content": "walk"}, {"file": "gone.bvh", "content": "walk"}]
    (data / "labels.json").write_text(json.dumps(lab))
    cache = tmp_path / "cache"
    man = D.build(tmp_path / "data", cache, fps=30, workers=1, retarget=fake_retarget,
                  log=lambda *a: None)
    assert man["counts"]["files"] == 3 and len(man["skipped"]) == 2
    assert any("broken.bvh" in s for s in man["skipped"])
    assert any("gone.bvh" in s for s in man["skipped"])
    clips = D.load(cache, "train")          # fewer than 3 files: all train
    assert [(c.labels["file"], c.labels["content"], c.labels["style"], c.labels["mirrored"])
            for c in clips] == [
        ("a", "wave-left-hand", "happy", False), ("a", "wave-right-hand", "happy", True),
        ("b", "walk", "tired", False), ("b", "walk", "tired", True),
        ("c", "turn_right", "normal", False), ("c", "turn_left", "normal", True)]
    assert {c.labels["dataset"] for c in clips} == {"mine"}
    a = D.load_arrays(cache, "train")
    assert a["root"].dtype == np.float32 and a["rotations"].shape == (2 * (10 + 11 + 12), 22, 4)
    np.testing.assert_array_equal(a["lengths"], [10, 10, 11, 11, 12, 12])
    np.testing.assert_array_equal(a["starts"], [0, 10, 20, 31, 42, 54])
    ref = fake_retarget(data / "b.bvh", 30)
    np.testing.assert_allclose(clips[2].motion.rotations, ref.rotations, atol=1e-6)
    np.testing.assert_allclose(clips[3].motion.root_translation,
                               mirror(ref).root_translation, atol=1e-6)


def test_csv_and_pool_give_identical_cache(tmp_path):
    rows = [(f"f{i:02d}.bvh", ["walk", "walk-left"][i % 2], ["sad", "proud"][i // 10])
            for i in range(20)]
    data = _fake_folder(tmp_path / "data", rows)
    one, two = tmp_path / "c1", tmp_path / "c2"
    m1 = D.build(data, one, fps=20, workers=1, retarget=fake_retarget, log=lambda *a: None)
    m2 = D.build(data, two, fps=20, workers=2, retarget=fake_retarget, log=lambda *a: None)
    assert m1["signature"] == m2["signature"]
    for sp in D.SPLITS:
        assert (one / f"{sp}.npz").read_bytes() == (two / f"{sp}.npz").read_bytes()
        assert (one / f"{sp}.json").read_bytes() == (two / f"{sp}.json").read_bytes()
    st = D.statistics(one)
    assert st["content"]["walk"] == {"files": 10, "clips": 20,
                                     "hours": st["content"]["walk"]["hours"]}
    assert st["content"]["walk-right"]["files"] == 0 and st["content"]["walk-right"]["clips"] == 10
    assert sum(r["clips"] for r in st["split"].values()) == 40
    frames = sum(10 + i for i in range(20)) * 2
    assert st["counts"]["frames"] == frames
    assert np.isclose(sum(r["hours"] for r in st["style"].values()), frames / 20 / 3600, atol=1e-3)
    text = D.format_stats(one)
    assert "per content" in text and "walk-right" in text and "40 clips" in text


def test_split_rules_are_deterministic_and_stratified():
    S = D.Source
    srcs = []
    for c in ("walk", "run", "wave-left-hand"):
        for s, n in (("normal", 30), ("sad", 5), ("old", 3), ("shy", 2)):
            srcs += [S("d2", c, s, f"d2_{c}_{s}_{k:03d}", "x") for k in range(n)]
    srcs += [S("d1", "bow", s, f"d1_bow_{s}", "x") for s in "abcdefghijklm"]   # 1 file a cell
    a = D.assign_splits(srcs)
    assert a == D.assign_splits(list(reversed(srcs)))
    assert a != D.assign_splits(srcs, seed=1)
    # dropping files of one cell leaves every other file where it was
    rest = [s for s in srcs if s.content != "run"]
    b = D.assign_splits(rest)
    assert all(b[k] == a[k] for k in b)
    cells = defaultdict(Counter)
    for s in srcs:
        cells[(s.dataset, s.content, s.style)][a[(s.dataset, s.file)]] += 1
    for (ds, c, s), n in cells.items():
        if s == "normal":
            assert n == Counter(train=24, val=3, test=3)
        elif s in ("sad", "old"):
            assert n["val"] == 1 and n["test"] == 1
    # cells below MIN_CELL are pooled per content: 13 single bows -> 1 val, 1 test
    bows = Counter(a[("d1", s.file)] for s in srcs if s.dataset == "d1")
    assert bows == Counter(train=11, val=1, test=1)
    # 2 "shy" files per content are pooled alone (2 < MIN_CELL): train
    assert {a[(s.dataset, s.file)] for s in srcs if s.style == "shy"} == {"train"}


@pytest.mark.parametrize("label,want", [
    ("walk-left", "walk-right"), ("walk-right", "walk-left"),
    ("walk-turn-left", "walk-turn-right"), ("wave-left-hand", "wave-right-hand"),
    ("raise-up-right-hand", "raise-up-left-hand"), ("wave-both-hands", "wave-both-hands"),
    ("walk", "walk"), ("bye", "bye"), ("turn_left", "turn_right")])
def test_mirror_content(label, want):
    assert mirror_content(label) == want
    assert mirror_content(mirror_content(label)) == label


# ---- bad input: one line, nothing written ------------------------------------------------------
def test_bad_inputs_write_nothing(tmp_path, capsys):
    data = _fake_folder(tmp_path / "data", [("a.bvh", "walk", "sad")])
    for cache, what in ((ROOT / "cache_here", "repository"), (data / "cache", "data folder")):
        with pytest.raises(MotionError, match=what):
            D.build(data, cache, retarget=fake_retarget, log=lambda *a: None)
        assert not cache.exists()
    (tmp_path / "plain").mkdir()
    with pytest.raises(MotionError, match="no labelled BVH"):
        D.build(tmp_path / "plain", tmp_path / "empty_cache", log=lambda *a: None)
    assert not (tmp_path / "empty_cache").exists()
    assert cli_main(["dataset", "build", "--data", str(tmp_path / "nope"), "--cache",
                   str(tmp_path / "c")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("error: ") and "nope" in err[0]
    assert cli_main(["dataset", "stats", "--cache", str(tmp_path / "c")]) == 2
    assert "no dataset cache" in capsys.readouterr().err


def test_stale_cache_is_detected_and_rebuilt(tmp_path, capsys):
    data = _fake_folder(tmp_path / "data", [("a.bvh", "walk", "sad"), ("b.bvh", "run", "sad")])
    cache = tmp_path / "cache"
    D.build(data, cache, retarget=fake_retarget, workers=1, log=lambda *a: None)
    man = json.loads((cache / "manifest.json").read_text())
    (cache / "manifest.json").write_text(json.dumps(dict(man, version=D.VERSION - 1)))
    with pytest.raises(MotionError, match="stale cache"):
        D.load(cache, "train")
    D.build(data, cache, retarget=_boom, workers=1, log=lambda *a: None)   # clips reused
    assert len(D.load(cache, "train")) == 4
    with pytest.raises(MotionError, match="unknown split"):
        D.load(cache, "training")
    # a changed source file is noticed (size/mtime) and retargeted again
    (data / "b.bvh").write_text("FRAMES 33 SEED 1")
    D.build(data, cache, retarget=fake_retarget, workers=1, log=lambda *a: None)
    assert sorted(D.load_arrays(cache, "train")["lengths"]) == [10, 10, 33, 33]
    assert cli_main(["dataset", "stats", "--cache", str(cache)]) == 0
    assert "2 files -> 4 clips" in capsys.readouterr().out
