"""The benchmark: a fixed suite of prompts scored the same way for real data, the retrieval
baseline and every generator (`make bench`).

    python -m core bench [--cache DIR] [--generator MODULE:FUNCTION] [--out BENCHMARKS.md]
                         [--json benchmarks/bench.json]

A generator is a function `generate(task: dict, seed: int) -> Motion`; a task has "text", and
may have "parts" {part: text}, "seconds", "trajectory" (contract JSON), "edit" {"base": Motion,
"parts": [...], "frames": [start, stop]}, "keyframes" {"motion", "frames"}, "loop", "preset",
and "variations" K (then it returns K motions). The retrieval baseline is one such function
(core.generate.retrieval); the shipped generator's adapters are in core.generate.adapters.
The time-line tasks (sequences per period, 60 s, keyframes, loops, variations, paths run) are
in core.bench_timeline.
Rows: real test clips (with their captions), the retrieval baseline, and each --generator.
FID, diversity, R-precision and the physics columns are computed for every row on the same
texts (one caption per held-out test file), FID against the val split; physics at the
training rate (core.dataset.TRAIN_FPS, 20 fps).
Deterministic: fixed seeds throughout.
"""
import sys
import time
from pathlib import Path

import numpy as np

from . import metrics as M
from .activity import GROUPS
from .atomic import write_json, write_text
from .dataset import TRAIN_FPS
from .motion import Motion
from .generate.retrieval import Retrieval, loop_to_length
from .paths import BENCH_JSON, BENCHMARKS_MD, DEFAULT_CACHE

SEED = 0
SEEDS = (0, 1, 2)                # multimodality: the same prompt with these seeds
BEGIN, END = "<!-- bench:begin -->", "<!-- bench:end -->"

_IDLE = {"left_arm": "idle", "right_arm": "idle"}


def _t(id_, kind, text, expect=None, **kw):
    return {"id": id_, "kind": kind, "text": text, "expect": expect or {}, "seconds": 6.0, **kw}


def suite():
    """The fixed task list. `expect` holds evaluator classes (core.activity.GROUPS, plus
    content/style) that a motion for the prompt should be recognised as."""
    tasks = []
    contents = {
        "walk": ("a person walks forward", {"locomotion": "walk", **_IDLE}),
        "run": ("a person runs forward", {"locomotion": "run", **_IDLE}),
        "walk-back": ("a person walks backwards", {"locomotion": "backwards", **_IDLE}),
        "walk-left": ("a person walks sideways to the left", {"locomotion": "sideways"}),
        "walk-turn-left": ("a person walks forward and turns left", {"locomotion": "turn-left"}),
        "walk-turn-right": ("a person walks forward and turns right",
                            {"locomotion": "turn-right"}),
        "bow": ("a person bows", {"torso": "bow", "locomotion": "stand"}),
        "wave-right-hand": ("a person waves the right hand",
                            {"right_arm": "wave", "left_arm": "idle", "locomotion": "stand"}),
        "wave-both-hands": ("a person waves both hands",
                            {"right_arm": "wave", "left_arm": "wave", "locomotion": "stand"}),
        "raise-up-both-hands": ("a person raises both hands",
                                {"right_arm": "raise", "left_arm": "raise"}),
    }
    styles = ("normal", "tired", "happy", "elderly")
    style_words = {"normal": "", "tired": " tiredly", "happy": " happily",
                   "elderly": " like an old man"}
    for content, (text, expect) in contents.items():
        for style in styles:
            tasks.append(_t(f"content/{content}/{style}", "content", text + style_words[style],
                            {"content": content, **expect,
                             **({"style": style} if style != "normal" else {})}))
    paraphrases = [
        ("strolls ahead", {"locomotion": "walk"}), ("jogs forward", {"locomotion": "run"}),
        ("lifts the left arm up high", {"left_arm": "raise", "right_arm": "idle"}),
        ("greets someone with the right hand", {"right_arm": "wave", "left_arm": "idle"}),
        ("takes a bow", {"torso": "bow"}), ("backs up slowly", {"locomotion": "backwards"}),
        ("sprints forward", {"locomotion": "run"}),
        ("says goodbye waving both hands", {"left_arm": "wave", "right_arm": "wave"}),
    ]
    for i, (text, expect) in enumerate(paraphrases):
        tasks.append(_t(f"paraphrase/{i}", "paraphrase", "a person " + text, expect))
    compositional = [
        ("a person walks forward while waving the right hand",
         {"locomotion": "walk", "right_arm": "wave", "left_arm": "idle"}),
        ("a person walks forward with both hands raised",
         {"locomotion": "walk", "right_arm": "raise", "left_arm": "raise"}),
        ("a person runs while raising the left hand",
         {"locomotion": "run", "left_arm": "raise", "right_arm": "idle"}),
        ("a person walks backwards waving the left hand",
         {"locomotion": "backwards", "left_arm": "wave"}),
        ("a person turns left while waving both hands",
         {"locomotion": "turn-left", "left_arm": "wave", "right_arm": "wave"}),
    ]
    for i, (text, expect) in enumerate(compositional):
        tasks.append(_t(f"compositional/{i}", "compositional", text, expect))
    for side, other in (("left", "right"), ("right", "left")):
        for verb, cls in (("raises", "raise"), ("waves", "wave")):
            tasks.append(_t(f"leakage/{verb}-{side}", "leakage", f"a person {verb} the {side} hand",
                            {f"{side}_arm": cls, f"{other}_arm": "idle"}))
    sequential = [
        ("a person walks forward, then waves the left hand", {"left_arm": "wave"}),
        ("a person raises both hands, then walks forward", {"left_arm": "raise"}),
        ("a person waves the right hand and then turns right", {"right_arm": "wave"}),
    ]
    for i, (text, expect) in enumerate(sequential):
        tasks.append(_t(f"sequential/{i}", "sequential", text, expect, seconds=8.0))
    per_part = [
        ({"right_arm": "waves the right hand", "left_leg": "walks forward",
          "right_leg": "walks forward", "trajectory": "moves forward"},
         {"right_arm": "wave", "locomotion": "walk"}),
        ({"left_arm": "raises the left hand", "right_arm": "hangs relaxed at the side"},
         {"left_arm": "raise", "right_arm": "idle"}),
        # two tasks moved the row by 0.25 at a time: four more (tools/part_only_check.py's
        # held-out set stays apart from these)
        ({"left_leg": "runs", "right_leg": "runs", "trajectory": "moves forward quickly",
          "right_arm": "waves the right hand"}, {"locomotion": "run", "right_arm": "wave"}),
        ({"right_arm": "raises the right hand", "left_arm": "hangs relaxed at the side",
          "left_leg": "walks forward", "right_leg": "walks forward", "trajectory": "moves forward"},
         {"right_arm": "raise", "left_arm": "idle", "locomotion": "walk"}),
        ({"torso": "bows forward", "left_leg": "stands still", "right_leg": "stands still"},
         {"torso": "bow", "locomotion": "stand"}),
        ({"left_arm": "waves the left hand", "right_arm": "raises the right hand"},
         {"left_arm": "wave", "right_arm": "raise"}),
    ]
    for i, (parts, expect) in enumerate(per_part):
        tasks.append(_t(f"per-part/{i}", "per-part", "", expect, parts=parts))
    for name, traj in trajectories().items():
        tasks.append(_t(f"trajectory/{name}", "trajectory", "a person walks",
                        {"locomotion": "walk"}, trajectory=traj, seconds=8.0))
    tasks.append(_t("edit/wave-left-during-walk", "edit", "waves the left hand",
                    {"left_arm": "wave"}, edit={"parts": ["left_arm"], "frames": [30, 90]}))
    tasks.append(_t("edit/raise-both-during-walk", "edit", "raises both hands",
                    {"left_arm": "raise", "right_arm": "raise"},
                    edit={"parts": ["left_arm", "right_arm"], "frames": [20, 100]}))
    return tasks


def trajectories():
    """Line, arc, S-curve and circle paths (contract trajectory JSON), ~1.2 m/s over 8 s."""
    s = np.linspace(0, 1, 33)
    arc = np.stack([3.0 * (1 - np.cos(s * np.pi / 2)), -3.0 * np.sin(s * np.pi / 2)], 1)
    scurve = np.stack([0.8 * np.sin(s * 2 * np.pi), -8.0 * s], 1)
    circle = np.stack([1.5 * (1 - np.cos(s * 2 * np.pi)), -1.5 * np.sin(s * 2 * np.pi)], 1)
    return {
        "line": {"points": [[0.0, 0.0], [0.0, -9.0]]},
        "arc": {"points": arc.round(4).tolist()},
        "s-curve": {"points": scurve.round(4).tolist()},
        "circle": {"points": circle.round(4).tolist()},
    }


# ---- scoring ---------------------------------------------------------------------------------
def _mean(values):
    values = [v for v in values if v is not None and np.isfinite(v)]
    return float(np.mean(values)) if values else None


def score_recognition(ev, motions, tasks):
    preds = ev.classify(motions)
    hits, by_kind = {}, {}
    leak = []
    for pred, task in zip(preds, tasks):
        for k, want in task["expect"].items():
            hits.setdefault(k, []).append(pred[k] == want)
            if k in GROUPS:
                by_kind.setdefault(task["kind"], []).append(pred[k] == want)
        if task["kind"] == "leakage":
            other = [g for g, v in task["expect"].items() if v == "idle"][0]
            leak.append(pred[other] in ("raise", "wave"))
    out = {f"acc_{k}": float(np.mean(v)) for k, v in sorted(hits.items())}
    parts = [x for k, v in hits.items() if k in GROUPS for x in v]
    out["part_acc"] = float(np.mean(parts)) if parts else None
    out["leakage"] = float(np.mean(leak)) if leak else None
    out.update({f"part_acc/{k}": float(np.mean(v)) for k, v in by_kind.items()})
    return out


def score_distribution(ev, motions, texts, reference):
    """FID against the real val clips, diversity, R-precision (each text ranks its motion
    among 32) and MM-distance, on the held-out test captions: every row scores the same texts."""
    emb = ev.embed(motions)
    out = {"fid": M.fid(emb, reference), "diversity": M.diversity(emb, seed=SEED)}
    try:
        me, te = ev.motion_text(motions), ev.text(texts)
        if len(me) >= 32:
            out.update({f"r_{k}": v for k, v in M.r_precision(te, me, seed=SEED,
                                                                   query="text").items()})
        out["mm_dist"] = M.mm_distance(te, me)
        out["text_motion_sim"] = float(np.mean(np.sum(me * te, -1)))
    except Exception as e:  # retrieval model missing: leave those columns empty
        out["retrieval_error"] = str(e)
    return out


def score_physical(motions):
    """At the bench's frame rate for every row: jerk grows with fps^3 for the same noise."""
    rows = [M.physical_metrics(m.resample(TRAIN_FPS)) for m in motions]
    return {k: _mean([r[k] for r in rows]) for k in rows[0]}


def run_row(name, generate, tasks, captions, ev, reference, timeline=()):
    t0 = time.perf_counter()
    outs, times = [], []
    for task in tasks:
        s = time.perf_counter()
        outs.append(generate(task, SEED))
        times.append(time.perf_counter() - s)
    row = {"name": name}
    scored = [(m, t) for m, t in zip(outs, tasks) if t["expect"]]
    row.update(score_recognition(ev, [m for m, _ in scored], [t for _, t in scored]))
    cap_out = [generate(t, SEED) for t in captions]
    row.update(score_distribution(ev, cap_out, [t["text"] for t in captions], reference))
    row.update(score_physical(cap_out))          # the same texts as the real row's clips
    ctrl = [{**M.control_metrics(m, t["trajectory"]), "path_skate": M.skate_ratio(m, TRAIN_FPS)}
            for m, t in zip(outs, tasks) if "trajectory" in t]
    if ctrl:
        row.update({k: _mean([c[k] for c in ctrl]) for k in ctrl[0]})
    edits = [M.edit_metrics(t["edit"]["base"], m, t["edit"]["parts"], t["edit"]["frames"])
             for m, t in zip(outs, tasks) if "edit" in t]
    if edits:
        row.update({f"edit_{k}": _mean([e[k] for e in edits]) for k in edits[0]})
    # multimodality: the content prompts again with other seeds
    mm_tasks = [t for t in tasks if t["kind"] == "content"][:8]
    per_prompt = [ev.embed([generate(t, s) for s in SEEDS]) for t in mm_tasks]
    row["multimodality"] = M.multimodality(per_prompt, num_pairs=3, seed=SEED)
    from . import bench_timeline
    row.update(bench_timeline.score(ev, generate, timeline))
    row["speed"] = speed(generate)
    row["seconds_total"] = round(time.perf_counter() - t0, 1)
    return row


SPEED_TEXTS = ("a person walks forward and waves", "a man jogs then raises both hands",
               "an old woman walks slowly and turns left")
# texts one clip of the data answers: the shipped generator starts them from its motion bank
# (core.generate.memory), which costs a render pass more than the texts above
BANK_TEXTS = ("a person walks forward", "an old man walks forward", "a person runs forward")


def speed(generate):
    """Seconds per sample for 2, 6 and 10 s motions (median of 3 different texts, so no
    text-encoder cache hit; 10 s also for 3 texts the motion bank answers), and the stages
    of the 6 s ones when the generator reports them in meta["timing"] (text encoding,
    sampling, post-processing)."""
    out, stages = {}, []
    for secs in (2.0, 6.0, 10.0):
        runs = []
        for i, text in enumerate(SPEED_TEXTS):
            task = {"id": "speed", "kind": "speed", "text": f"{text} ({secs:g} s)",
                    "expect": {}, "seconds": secs}
            s = time.perf_counter()
            m = generate(task, SEED)
            runs.append(time.perf_counter() - s)
            if secs == 6.0 and "timing" in m.meta:
                stages.append(m.meta["timing"])
        out[f"{secs:g}s"] = float(np.median(runs))
    task = {"id": "speed", "kind": "speed", "expect": {}, "seconds": 6.0, "variations": 4}
    out["4x6s"] = _median_time(generate, [dict(task, text=t) for t in SPEED_TEXTS])
    task = {"id": "speed", "kind": "speed", "expect": {}, "seconds": 10.0}
    out["10s_bank"] = _median_time(generate, [dict(task, text=f"{t} (10 s)")
                                              for t in BANK_TEXTS])
    task = {"id": "speed", "kind": "speed", "expect": {}, "seconds": 10.0, "preset": "draft"}
    out["10s_draft"] = _median_time(generate, [dict(task, text=t + " (draft)")
                                               for t in SPEED_TEXTS])
    if getattr(generate, "cli", False):
        out["cli_10s"] = cli_seconds()
    for k in ("text", "sample", "post"):
        vals = [st[k] for st in stages if k in st]
        if vals:
            out[f"6s_{k}"] = float(np.median(vals))
    return out


def _median_time(generate, tasks):
    runs = []
    for t in tasks:
        s = time.perf_counter()
        generate(t, SEED)
        runs.append(time.perf_counter() - s)
    return float(np.median(runs))


def cli_seconds():
    """Whole-process seconds of `python -m core generate` for a 10 s motion (median of 3):
    interpreter start, imports, model and encoder loading, generation, writing."""
    import subprocess
    import tempfile
    from .paths import REPO_ROOT
    runs = []
    with tempfile.TemporaryDirectory() as tmp:
        for i, text in enumerate(SPEED_TEXTS):
            s = time.perf_counter()
            subprocess.run([sys.executable, "-m", "core", "generate", "--text", text,
                            "--seconds", "10", "--out", f"{tmp}/m{i}.npz"], cwd=REPO_ROOT,
                           check=True, capture_output=True)
            runs.append(time.perf_counter() - s)
    return float(np.median(runs))


def caption_tasks(clips, seed=None):
    """One task per held-out file (not its mirror): a caption sampled for the real clip from
    its labels and kinematic description (draw `seed`, the bench's SEED by default), and the
    clip's own length (at most 10 s)."""
    from .text.captions import sample_caption
    from .text.describe import describe
    seed = SEED if seed is None else seed
    tasks = []
    for i, c in enumerate(c for c in clips if not c.labels["mirrored"]):
        rng = np.random.default_rng(seed + i)
        text = sample_caption(c.labels, describe(c.motion), rng)["text"]
        tasks.append({"id": f"caption/{c.labels['file']}", "kind": "caption", "text": text,
                      "expect": {}, "seconds": min(c.motion.seconds, 10.0), "real": c.motion})
    return tasks


def held_out_captions(cache, seed=None):
    """(evaluator, its embeddings of the val split, the test split, caption_tasks of it): what
    the tools that score FID on the bench's captions start from."""
    from .dataset import load
    from .evaluate import get_evaluator
    ev = get_evaluator()
    test = load(cache, "test")
    return (ev, ev.embed([c.motion for c in load(cache, "val")]), test,
            caption_tasks(test, seed))


def real_for_tasks(clips, tasks):
    """One real held-out clip per content task (its content, and its style when asked)."""
    from .text.vocabulary import STYLE_OF_LABEL
    picked = []
    for t in tasks:
        if t["kind"] != "content":
            continue
        want_c, want_s = t["expect"]["content"], t["expect"].get("style", "normal")
        same = [c for c in clips if c.labels["content"] == want_c and not c.labels["mirrored"]]
        styled = [c for c in same if STYLE_OF_LABEL.get(c.labels["style"]) == want_s]
        pool = styled or same
        picked.append((pool[len(picked) % len(pool)].motion, t))
    return picked


def real_row(ev, clips, tasks, captions, reference):
    """Real held-out clips: recognised for the content prompts, and scored with their own
    captions for FID, diversity and R-precision."""
    t0 = time.perf_counter()
    picked = real_for_tasks(clips, tasks)
    motions = [m for m, _ in picked]
    row = {"name": "real (test split)"}
    rec = score_recognition(ev, motions, [t for _, t in picked])
    rec.pop("part_acc")              # content prompts only: see the by-kind table
    row.update(rec)
    real = [t["real"] for t in captions]
    row.update(score_distribution(ev, real, [t["text"] for t in captions], reference))
    row.update(score_physical(real))
    row["seconds_total"] = round(time.perf_counter() - t0, 1)
    return row


def drop_unseen_styles(clips, tasks):
    """Style is scored only where the held-out data has that content in that style, for
    every row alike (the evaluator cannot be checked elsewhere)."""
    from .text.captions import style_of_label
    have = {(c.labels["content"], style_of_label(c.labels["style"])) for c in clips}
    for t in tasks:
        e = t["expect"]
        if "style" in e and (e.get("content"), e["style"]) not in have:
            del e["style"]


def edit_bases(clips, tasks):
    """Edit tasks start from a real held-out walk, resampled to the suite's length."""
    walks = [c for c in clips if c.labels["content"] == "walk" and not c.labels["mirrored"]]
    base = loop_to_length(walks[0].motion, 120)
    for t in tasks:
        if "edit" in t:
            t["edit"]["base"] = base
            t["seconds"] = base.num_frames / base.fps


def load_generator(spec):
    import importlib
    module, _, fn = spec.partition(":")
    return getattr(importlib.import_module(module), fn)


# ---- report ----------------------------------------------------------------------------------
COLUMNS = [("part_acc", "part acc", "{:.2f}"), ("acc_content", "content acc", "{:.2f}"),
           ("acc_style", "style acc", "{:.2f}"), ("leakage", "leakage", "{:.2f}"),
           ("fid", "FID", "{:.2f}"), ("diversity", "diversity", "{:.2f}"),
           ("multimodality", "MModality", "{:.2f}"), ("r_top1", "R@1", "{:.2f}"),
           ("r_top3", "R@3", "{:.2f}"), ("mm_dist", "MM-dist", "{:.2f}"),
           ("foot_sliding_cm_s", "slide cm/s", "{:.1f}"), ("floating_cm", "float cm", "{:.1f}"),
           ("penetration_cm", "penetr. cm", "{:.1f}"), ("jitter_m_s3", "jerk m/s3", "{:.0f}"),
           ("skate_ratio", "skate", "{:.3f}")]
KINDS = [(f"part_acc/{k}", k, "{:.2f}") for k in
         ("content", "paraphrase", "compositional", "leakage", "sequential", "per-part",
          "trajectory", "edit")]
CONTROL = [("traj_err", "Traj err", "{:.2f}"), ("loc_err", "Loc err", "{:.2f}"),
           ("avg_err_m", "Avg err m", "{:.2f}"), ("facing_err_deg", "facing deg", "{:.0f}"),
           ("edit_outside_deg", "edit out deg", "{:.2f}"), ("edit_outside_mm", "edit out mm",
                                                           "{:.1f}"),
           ("edit_inside_deg", "edit in deg", "{:.1f}"), ("edit_seam_ratio", "seam accel x",
                                                         "{:.2f}"),
           ("path_skate", "path skate", "{:.3f}")]


def _table(rows, cols):
    head = "| row | " + " | ".join(c[1] for c in cols) + " |"
    sep = "|---|" + "---|" * len(cols)
    lines = [head, sep]
    for r in rows:
        cells = []
        for key, _, fmt in cols:
            v = r.get(key)
            cells.append("-" if v is None else fmt.format(v))
        lines.append(f"| {r['name']} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def report(result):
    from . import bench_timeline
    rows = result["rows"]
    speed_rows = [r for r in rows if "speed" in r]
    lines = [BEGIN, "", f"`{result['command']}` ({result['date']}, {result['seconds']:.0f} s, "
             f"{result['tasks']} suite tasks ({result.get('style_tasks', 0)} with a style held-out "
             f"data has) + {result.get('captions', 0)} held-out captions, seed {SEED})", "",
             "Recognition, distribution, physics (lower is better for FID, MM-dist, slide, "
             "float, penetration, jerk, leakage):", "", _table(rows, COLUMNS), "",
             "Part-activity accuracy by prompt kind:", "",
             _table([r for r in rows if any(k.startswith("part_acc/") for k in r)], KINDS), "",
             "Control and edits:", "", _table([r for r in rows if "traj_err" in r], CONTROL), "",
             "Time line and control (sequences and a 60 s motion scored per period, "
             "keyframes, loops, 4 variations, paths run):", "",
             _table([r for r in rows if "seq_period_acc" in r], bench_timeline.COLUMNS), "",
             "Seconds per sample (stages of the 6 s samples: text encoding, sampling, "
             "post-processing; 10 s for texts the motion bank answers; 4 variations of 6 s in "
             "one call; the draft preset; the whole `python -m core generate` process for "
             "10 s):", "",
             "| row | 2 s | 6 s | 10 s | 6 s text | 6 s sample | 6 s post | 10 s bank | 4 x 6 s "
             "| 10 s draft | CLI 10 s |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in speed_rows:
        sp = r["speed"]
        lines.append(f"| {r['name']} | " + " | ".join(
            "-" if sp.get(k) is None else f"{sp[k]:.4f}"
            for k in ("2s", "6s", "10s", "6s_text", "6s_sample", "6s_post", "10s_bank",
                      "4x6s", "10s_draft", "cli_10s")) + " |")
    lines += ["", END]
    return "\n".join(lines)


def write_report(text, path):
    path = Path(path)
    old = path.read_text(encoding="utf-8") if path.exists() else "# Benchmarks\n"
    if BEGIN in old and END in old:
        new = old[:old.index(BEGIN)] + text + old[old.index(END) + len(END):]
    else:
        new = old.rstrip() + "\n\n## Benchmark (`make bench`)\n\n" + text + "\n"
    write_text(path, new)


def cli_arguments(parser):
    parser.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    parser.add_argument("--generator", action="append", default=[], metavar="MODULE:FUNCTION",
                        help="a generator to score (repeatable)")
    parser.add_argument("--out", default=str(BENCHMARKS_MD),
                        help="Markdown report; only its bench section is replaced")
    parser.add_argument("--json", default=str(BENCH_JSON), help="all numbers as JSON")
    parser.add_argument("--no-baseline", action="store_true",
                        help="skip the retrieval baseline row")


def cli_run(args):
    from .dataset import load
    from .evaluate import get_evaluator
    t0 = time.perf_counter()
    ev = get_evaluator()
    train, val, test = (load(args.cache, s) for s in ("train", "val", "test"))
    print(f"bench: {len(train)} train / {len(val)} val / {len(test)} test clips", flush=True)
    # FID against held-out real motion (the val split): copying training clips earns nothing
    reference = ev.embed([c.motion for c in val])
    tasks = suite()
    drop_unseen_styles(test, tasks)
    edit_bases(test, tasks)
    captions = caption_tasks(test)
    rows = [real_row(ev, test, tasks, captions, reference)]
    print(f"  {rows[-1]['name']}: done", flush=True)
    gens = [] if args.no_baseline else [(Retrieval.name, Retrieval(train))]
    gens += [(getattr(g, "name", spec), g) for spec, g in
             ((spec, load_generator(spec)) for spec in args.generator)]
    from . import bench_timeline
    timeline = bench_timeline.tasks(test)
    for name, gen in gens:
        rows.append(run_row(name, gen, tasks, captions, ev, reference, timeline))
        print(f"  {name}: done ({rows[-1]['seconds_total']} s)", flush=True)
    result = {"command": _command(args), "date": time.strftime("%Y-%m-%d"), "tasks": len(tasks),
              "captions": len(captions),
              "style_tasks": sum("style" in t["expect"] for t in tasks),
              "seconds": time.perf_counter() - t0, "rows": rows}
    Path(args.json).parent.mkdir(parents=True, exist_ok=True)
    write_json(args.json, result)
    write_report(report(result), args.out)
    print(report(result))
    return 0


def _command(args):
    """The command line that reproduces this run (recorded in the report)."""
    words = ["python -m core bench", f"--cache {args.cache}"]
    words += [f"--generator {g}" for g in args.generator]
    words += ["--no-baseline"] if args.no_baseline else []
    words += [] if args.out == str(BENCHMARKS_MD) else [f"--out {args.out}"]
    words += [] if args.json == str(BENCH_JSON) else [f"--json {args.json}"]
    return " ".join(words)


if __name__ == "__main__":          # `python -m core.bench ...` = `python -m core bench ...`
    from .cli import main
    sys.exit(main(["bench", *sys.argv[1:]]))
