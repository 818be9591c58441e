"""Accuracy of the kinematic description (core.text.describe.part_activity) on real Bandai clips.

    python tools/describe_accuracy.py [--data DIR] [--per-content N] [--workers 2] [--fps F]

Retargets every relevant clip (core.retarget.retarget_bvh), labels its parts and scores:
- arms: in wave-*/raise-up-* clips (dataset 2) each active arm has the content's label
  (wave / raise) and, for one-hand clips, the other arm is neither raised nor waving;
- turn: walk-turn-left/right (dataset 2) are labelled turn-left / turn-right;
- locomotion: walk/run/walk-turn-* (dataset 2) and walk/run/dash/walk-back/walk-left/
  walk-right (dataset 1) move; wave-*/raise-up-* (dataset 2) and bow/bye/byebye/guide/
  respond/call (dataset 1) stand (legs label walk/run = locomotion);
plus side checks that are reported, not targets (walk vs run, direction of dataset-1 walks,
waving in dataset-1 bye/byebye, which wrist moves most in a one-hand clip).
Prints the command line, per-check counts and accuracies; exit status 1 if a target is missed.
"""
import argparse
import sys
import time
from collections import defaultdict
from concurrent.futures import ProcessPoolExecutor
from functools import partial
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core.paths import DEFAULT_DATA  # noqa: E402

ARM_CONTENTS = ("wave-both-hands", "wave-left-hand", "wave-right-hand",
                "raise-up-both-hands", "raise-up-left-hand", "raise-up-right-hand")
TURN_CONTENTS = ("walk-turn-left", "walk-turn-right")
MOVING = {2: ("walk", "run") + TURN_CONTENTS,
          1: ("walk", "run", "dash", "walk-back", "walk-left", "walk-right")}
STANDING = {2: ARM_CONTENTS, 1: ("bow", "bye", "byebye", "guide", "respond", "call")}
CONTENTS = {d: tuple(MOVING[d]) + tuple(STANDING[d]) for d in (1, 2)}
# (check, target accuracy); other checks are reported only.
TARGETS = {"arm_active": 0.95, "arm_other": 0.95, "turn": 0.95, "locomotion": 0.98}
# Clips whose label contradicts the recording: the hips of the raw BVH (before any
# retargeting, see raw_path_turn) bend the other way. Counted in "turn"; "turn_clean" leaves
# them out. tests/test_describe.py checks every entry against the raw file.
LABEL_ERRORS = {
    "dataset-2_walk-turn-left_masculine_006": "turns right",
    "dataset-2_walk-turn-left_masculine_007": "turns right",
    "dataset-2_walk-turn-right_masculine_007": "turns left",
    "dataset-2_walk-turn-right_normal_004": "turns left",
    "dataset-2_walk-turn-right_normal_032": "turns left",
}


def split_name(name):
    """dataset-2_wave-left-hand_normal_001.bvh.xz -> (2, "wave-left-hand", "normal")."""
    stem = name.split(".bvh")[0]
    prefix, rest = stem.split("_", 1)
    content, style, _ = rest.rsplit("_", 2)
    return int(prefix.split("-")[1]), content, style


def clip_files(data, dataset, contents, per_content=None):
    """Sorted files of the given contents; per_content takes an evenly spaced sample of each."""
    folder = Path(data) / f"Bandai-Namco-Research-Motiondataset-{dataset}" / "data"
    by = defaultdict(list)
    for f in sorted(folder.glob(f"dataset-{dataset}_*.bvh.xz")):
        c = split_name(f.name)[1]
        if c in contents:
            by[c].append(f)
    out = []
    for c in contents:
        fs = by[c]
        if per_content and len(fs) > per_content:
            step = len(fs) / per_content
            fs = [fs[int(i * step)] for i in range(per_content)]
        out += fs
    return out


def checks(dataset, content, labels):
    """{check: passed} for one clip's part labels (part_activity) and content."""
    out = {}
    loco = labels["left_leg"] in ("walk", "run") or labels["right_leg"] in ("walk", "run")
    if content in MOVING[dataset]:
        out["locomotion"] = loco
    if content in STANDING[dataset]:
        out["locomotion"] = not loco
    if dataset == 2 and content in ARM_CONTENTS:
        want = "wave" if content.startswith("wave") else "raise"
        side = content.split("-")[-2]                    # left / right / both
        active = ("left", "right") if side == "both" else (side,)
        out["arm_active"] = all(labels[f"{s}_arm"] == want for s in active)
        out["arm_active_raised_or_waving"] = all(labels[f"{s}_arm"] in ("raise", "wave")
                                                 for s in active)
        if side != "both":
            other = "right" if side == "left" else "left"
            out["arm_other"] = labels[f"{other}_arm"] not in ("raise", "wave")
    if dataset == 2 and content in TURN_CONTENTS:
        out["turn"] = labels["trajectory"] == ("turn-left" if content.endswith("left")
                                               else "turn-right")
    if content in ("walk", "run", "dash"):
        want = "walk" if content == "walk" else "run"
        out["walk_vs_run"] = labels["left_leg"] == want
    if dataset == 1 and content in ("walk-back", "walk-left", "walk-right"):
        want = {"walk-back": "backwards", "walk-left": "sideways", "walk-right": "sideways"}
        out["walk_direction"] = labels["trajectory"] == want[content]
    if dataset == 1 and content in ("bye", "byebye"):
        out["bye_waves"] = "wave" in (labels["left_arm"], labels["right_arm"])
    return out


def raw_path_turn(path):
    """Degrees the raw BVH hips path bends (+ = left), from its first and last sixth: chord
    directions of the source data itself, independent of retargeting and of describe()."""
    import numpy as np
    from core.bvh import bvh_world, read_bvh
    bvh = read_bvh(path)
    hips = bvh_world(bvh)[0][:, bvh.index("Hips"), :2]
    k = max(len(hips) // 6, 2)
    v0, v1 = hips[k] - hips[0], hips[-1] - hips[-1 - k]
    return float(np.degrees(np.arctan2(v0[0] * v1[1] - v0[1] * v1[0], v0 @ v1)))


def analyse(path, fps=None):
    """(dataset, content, style, labels, facts) of one BVH file, retargeted at `fps` (None:
    the file's own); errors come back as text."""
    from core.retarget import retarget_bvh
    from core.text.describe import describe
    dataset, content, style = split_name(Path(path).name)
    try:
        motion = retarget_bvh(path, fps=fps)
        t0 = time.perf_counter()
        out = describe(motion, periods=1)
        seconds = time.perf_counter() - t0
    except Exception as e:      # a broken clip is counted and named, not fatal
        return dataset, content, style, None, f"{type(e).__name__}: {e}"
    keep = ("left_swings", "right_swings", "left_raised_seconds", "right_raised_seconds",
            "turn_degrees", "distance", "travel_angle", "flight_fraction")
    facts = {k: out["facts"][k] for k in keep}
    facts["describe_ms"] = round(1000 * seconds, 2)
    facts["frames"] = motion.num_frames
    return dataset, content, style, out["labels"], facts


def run(files, workers=2, fps=None):
    """Analyse files (in parallel) and tally the checks. Returns a dict: tally {check: [passed,
    total]}, failures {check: [lines]}, wrist {key: [ok, n]}, errors [lines], describe_seconds
    and frames (time spent in describe() alone, and the frames it described)."""
    with ProcessPoolExecutor(max_workers=workers) as pool:
        results = list(pool.map(partial(analyse, fps=fps), [str(f) for f in files],
                                chunksize=8))
    tally = defaultdict(lambda: [0, 0])          # check -> [passed, total]
    failures = defaultdict(list)
    wrist = defaultdict(lambda: [0, 0])          # one-hand content -> [named side swings more, n]
    errors = []
    timing = [0.0, 0]                            # describe seconds, frames
    for f, (dataset, content, style, labels, facts) in zip(files, results):
        if labels is None:
            errors.append(f"{Path(f).name}: {facts}")
            continue
        timing[0] += facts.pop("describe_ms") / 1000.0
        timing[1] += facts.pop("frames")
        result = checks(dataset, content, labels)
        if "turn" in result and Path(f).name.split(".bvh")[0] not in LABEL_ERRORS:
            result["turn_clean"] = result["turn"]
        for name, ok in result.items():
            tally[name][0] += int(ok)
            tally[name][1] += 1
            if not ok:
                failures[name].append(f"{Path(f).name} {labels} {facts}")
        side = content.split("-")[-2] if content in ARM_CONTENTS else None
        if side in ("left", "right"):
            other = "right" if side == "left" else "left"
            key = f"{content}: {side}_wrist moves more than {other}_wrist"
            score = (lambda s: facts[f"{s}_swings"] + facts[f"{s}_raised_seconds"])
            wrist[key][0] += int(score(side) > score(other))
            wrist[key][1] += 1
    return {"tally": tally, "failures": failures, "wrist": wrist, "errors": errors,
            "describe_seconds": timing[0], "frames": timing[1]}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", default=str(DEFAULT_DATA), help="Bandai Namco data folder")
    ap.add_argument("--per-content", type=int, default=None, metavar="N",
                    help="an evenly spaced sample of N clips per content (default: all)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--fps", type=float, default=None,
                    help="retarget at this frame rate (default: the files' own, 30)")
    ap.add_argument("--show-failures", type=int, default=5, metavar="K",
                    help="list up to K failing clips per check")
    args = ap.parse_args(argv)
    print("command: python tools/describe_accuracy.py " + " ".join(argv if argv is not None
                                                                    else sys.argv[1:]))
    files = (clip_files(args.data, 2, CONTENTS[2], args.per_content)
             + clip_files(args.data, 1, CONTENTS[1], args.per_content))
    if not files:
        print(f"error: no Bandai clips under {args.data}", file=sys.stderr)
        return 2
    t0 = time.time()
    r = run(files, args.workers, args.fps)
    tally, failures, wrist, errors = r["tally"], r["failures"], r["wrist"], r["errors"]
    seconds, frames = r["describe_seconds"], r["frames"]
    n = len(files) - len(errors)
    print(f"{len(files)} clips analysed in {time.time() - t0:.1f} s with {args.workers} "
          f"worker(s); {len(errors)} failed to load")
    print(f"describe(): {1000 * seconds / max(n, 1):.2f} ms a clip on average "
          f"({1e6 * seconds / max(frames, 1):.1f} us a frame, {frames} frames), retargeting "
          f"not included")
    for e in errors:
        print("  load error:", e)
    ok = True
    for name in sorted(tally, key=lambda n: (n not in TARGETS, n)):
        passed, total = tally[name]
        acc = passed / total if total else float("nan")
        target = TARGETS.get(name)
        mark = "" if target is None else (f"  target >= {target:.0%} "
                                          + ("PASS" if acc >= target else "FAIL"))
        ok &= target is None or acc >= target
        print(f"{name:30s} {passed:5d}/{total:<5d} {acc:7.2%}{mark}")
        for line in failures[name][:args.show_failures]:
            print("    " + line)
    print("left/right check (the named wrist swings or stays raised more than the other):")
    for key, (n_ok, n) in sorted(wrist.items()):
        print(f"  {key:60s} {n_ok}/{n}")
    return 0 if ok and not errors else 1


if __name__ == "__main__":
    sys.exit(main())
