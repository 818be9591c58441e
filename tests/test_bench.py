"""The benchmark's suite, its retrieval-baseline helpers and its report writer."""
import numpy as np

from core import bench
from core.generate import retrieval
from core.activity import GROUPS, CONTENTS
from core.metrics import edit_metrics
from core.trajectory import parse_trajectory
from test_motion import random_motion


def test_suite_is_well_formed():
    tasks = bench.suite()
    assert len({t["id"] for t in tasks}) == len(tasks) >= 60
    kinds = {t["kind"] for t in tasks}
    assert kinds >= {"content", "paraphrase", "compositional", "leakage", "sequential",
                     "per-part", "trajectory", "edit"}
    for t in tasks:
        assert t["text"] or t.get("parts"), t["id"]
        for group, cls in t["expect"].items():
            if group == "content":
                assert cls in CONTENTS
            elif group != "style":
                assert cls in GROUPS[group], (t["id"], group, cls)
        if "trajectory" in t:
            parse_trajectory(t["trajectory"])
    # left/right pairs name the other arm idle
    leak = [t for t in tasks if t["kind"] == "leakage"]
    assert len(leak) == 4 and all(list(t["expect"].values()).count("idle") == 1 for t in leak)


def test_loop_to_length_continues_the_path():
    m = random_motion(10)
    m.root_translation[:, 1] = -np.arange(10) * 0.1
    looped = retrieval.loop_to_length(m, 25)
    assert looped.num_frames == 25
    assert np.allclose(looped.rotations[10:20], m.rotations)
    # one step on at each seam, not standing still there
    assert np.allclose(np.diff(looped.root_translation[:, 1]), -0.1)
    assert retrieval.loop_to_length(m, 4).num_frames == 4


def test_paste_parts_leaves_everything_else_exact():
    base, donor = random_motion(60, seed=1), random_motion(60, seed=2)
    out = retrieval.paste_parts(base, donor, ["left_arm"], (10, 40))
    e = edit_metrics(base, out, ["left_arm"], (10, 40))
    assert e["outside_deg"] < 1e-9 and e["outside_mm"] < 1e-9 and e["inside_deg"] > 1.0


def test_report_replaces_only_its_own_section(tmp_path):
    path = tmp_path / "B.md"
    path.write_text("# Benchmarks\n\nkept text\n")
    row = {"name": "x", "part_acc": 0.5, "speed": {"2s": 0.1, "6s": 0.2, "10s": 0.3},
           "traj_err": 0.25}
    result = {"command": "python -m core.bench", "date": "2026-12-12", "seconds": 1.0,
              "tasks": 1, "rows": [row]}
    bench.write_report(bench.report(result), path)
    bench.write_report(bench.report(result), path)
    text = path.read_text()
    assert text.count(bench.BEGIN) == 1 and "kept text" in text and "| x | 0.50 |" in text
