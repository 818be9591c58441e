"""Counted steps ("takes three steps forward", "step back a few steps"): walked at the data's
pace, then a stand (core.generate.compose.counted_steps).

    .venv/bin/python tools/step_check.py [--file tests/data/phrasings_steps.json] [--seeds 2]
        [--seconds 6 10]
    .venv/bin/python tools/step_check.py --pace

--pace prints the training split's pace (the source of compose.STEP_PACE): per content and
normal or styled, the medians over its unmirrored clips of steps a second (toe contacts that
begin), metres a step and metres a second; then each style's ground speed over normal's (the
source of compose.STYLE_SPEEDS).

Otherwise, per text (a JSON list of {"text", "steps", "way"}; the set was written by a helper
who had not read the code) and seed: the metres the pelvis went (asked: the count times
STEP_PACE's step for the way), whether it went that way, the steps its legs took while it
moved (leg_steps: the lead changing between the ankles), when it stopped, the foot skate
while moving, the share of frames with both ankles AIRBORNE above their lowest (legs stuck
out ahead), and what the evaluator reads over the moving frames and over the stand after
them. Then the shares: distance within 35 % of the asked, the way right, standing by the end
(of the requests long enough for a stand after the steps), the mean |steps taken - count|,
the moving frames read as the way, the skate and the airborne share.
"""
import argparse
import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import metrics as M  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402
from core.footpin import contact_runs  # noqa: E402
from core.generate import Request, generate  # noqa: E402
from core.skeleton import JOINT_INDEX as J  # noqa: E402
from core.generate.compose import IMPLIED_DIRECTIONS, MOVE_EASE, STEP_PACE  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
TOES = (1, 3)              # core.motion.foot_contacts' left and right toe columns
STRIDE = 0.1               # m one ankle leads the other by along the way, in a step
AIRBORNE = 0.15            # m both ankles are above their lowest: legs stuck out in the air
MOVING = 0.2               # m/s of the pelvis over the ground: above it, the body goes
WAYS = {"forward": "walk", "backward": "backwards", "left": "sideways", "right": "sideways"}


def toe_steps(motion):
    """Toe contacts that begin after the first frame (the data's pace)."""
    con = np.asarray(motion.foot_contacts())
    return sum(a > 0 for k in TOES for a, _ in contact_runs(con[:, k].astype(bool), shortest=2))


def leg_steps(motion, way, stop):
    """Steps of a motion going `way` (a ground direction) over frames [0, stop): how often
    the lead changes, the ankles' difference along the way going past STRIDE one way and then
    the other (the first lead counts: a step from standing)."""
    pos = motion.positions()[:stop]
    d = (pos[:, J["left_ankle"], :2] - pos[:, J["right_ankle"], :2]) @ way
    steps, sign = 0, 0
    for x in d:
        if abs(x) > STRIDE and np.sign(x) != sign:
            steps, sign = steps + 1, np.sign(x)
    return steps


def pace():
    from core.dataset import load
    rows = defaultdict(list)
    clips = [c for c in load(split="train") if not c.labels["mirrored"]]
    for c in clips:
        m = c.motion
        metres = np.linalg.norm(np.diff(m.root_translation[:, :2], axis=0), axis=1).sum()
        rows[(c.labels["content"], c.labels["style"] == "normal")].append(
            (toe_steps(m), metres, m.seconds))
    print("| content | style | clips | steps / s | m / step | m / s |\n|---|---|---|---|---|---|")
    for (content, normal), v in sorted(rows.items()):
        if not content.startswith(("walk", "run", "dash")):
            continue
        v = np.array(v)
        print(f"| {content} | {'normal' if normal else 'styled'} | {len(v)} | "
              f"{np.median(v[:, 0] / v[:, 2]):.2f} | "
              f"{np.median(v[:, 1] / np.maximum(v[:, 0], 1)):.2f} | "
              f"{np.median(v[:, 1] / v[:, 2]):.2f} |")
    style_speeds(clips)


def style_speeds(rows, least=10):
    """The median ground speed of each style's walks (walk, walk-turn) and runs over normal's,
    for styles with `least` clips or more (the source of compose.STYLE_SPEEDS)."""
    from core.text.captions import canonical_style
    gaits = {"walk": ("walk", "walk-turn-left", "walk-turn-right"), "run": ("run",)}
    print("\n| gait | style | clips | m / s | over normal's |\n|---|---|---|---|---|")
    for gait, contents in gaits.items():
        speeds = defaultdict(list)
        for c in rows:
            if c.labels["content"] in contents:
                m = c.motion
                speeds[canonical_style(c.labels) or "normal"].append(np.linalg.norm(
                    np.diff(m.root_translation[:, :2], axis=0), axis=1).sum() / m.seconds)
        normal = np.median(speeds["normal"])
        for style, v in sorted(speeds.items(), key=lambda kv: np.median(kv[1])):
            if len(v) >= least:
                print(f"| {gait} | {style} | {len(v)} | {np.median(v):.2f} | "
                      f"{np.median(v) / normal:.2f} |")


def measure(motion, item, ev):
    ground = motion.root_translation[:, :2]
    fps = motion.fps
    speed = np.r_[0.0, np.linalg.norm(np.diff(ground, axis=0), axis=1) * fps]
    speed = np.convolve(speed, np.ones(5) / 5, mode="same")
    moving = np.flatnonzero(speed > MOVING)
    stop = int(moving[-1]) + 1 if len(moving) else 0
    went = ground[-1] - ground[0]
    gait = "run" if item["way"] == "forward" and any(
        w in item["text"].lower() for w in ("run", "jog", "sprint", "dash")) else "walk"
    step = STEP_PACE[gait][1].get(item["way"])
    asked = item["steps"] * step if step else None
    way = np.array(IMPLIED_DIRECTIONS[item["way"]])
    along = float(went @ way)
    reads = {}
    if stop >= fps:
        reads["move"] = ev.classify([motion.slice(0, stop)])[0]["locomotion"]
    if motion.num_frames - stop >= 1.5 * fps:
        reads["stand"] = ev.classify([motion.slice(stop, motion.num_frames)])[0]["locomotion"]
    skate = M.skate_ratio(motion.slice(0, max(stop, 2))) if stop else 0.0
    ankles = motion.positions()[:, [J["left_ankle"], J["right_ankle"]], 2]
    airborne = float(((ankles - ankles.min(0)).min(1) > AIRBORNE).mean())
    return {"metres": float(np.linalg.norm(went)), "along": along, "asked": asked, "skate": skate,
            "airborne": airborne,
            "steps": leg_steps(motion, way, stop + int(0.3 * fps)), "stop": stop / fps,
            "seconds": motion.seconds, "reads": reads, "gait": gait}


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--file", default=str(ROOT / "tests/data/phrasings_steps.json"))
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--seconds", type=float, nargs="+", default=[6.0, 10.0])
    ap.add_argument("--pace", action="store_true")
    args = ap.parse_args()
    if args.pace:
        return pace()
    items = json.loads(Path(args.file).read_text())
    ev = get_evaluator()
    near, right, stood, stand_cases, off, moved_read, skates, air = [], [], [], 0, [], [], [], []
    for item in items:
        for seconds in args.seconds:
            for seed in range(args.seeds):
                m = generate(Request(text=item["text"], seconds=seconds, seed=seed))[0]
                r = measure(m, item, ev)
                gait_pace = STEP_PACE[r["gait"]][0]
                fits = seconds - (item["steps"] / gait_pace + MOVE_EASE) >= 0.5
                ok_d = r["asked"] is not None and abs(r["metres"] - r["asked"]) <= 0.35 * r["asked"]
                near.append(ok_d)
                right.append(r["along"] > 0.5 * r["metres"] and r["metres"] > 0.1)
                if fits:
                    stand_cases += 1
                    stood.append(r["stop"] <= seconds - 0.5)
                off.append(abs(r["steps"] - item["steps"]))
                skates.append(r["skate"])
                air.append(r["airborne"])
                if "move" in r["reads"]:
                    moved_read.append(r["reads"]["move"] == WAYS[item["way"]] or (
                        r["gait"] == "run" and r["reads"]["move"] == "run"))
                flag = "" if ok_d and right[-1] and (not fits or stood[-1]) else "  <-"
                print(f"{item['text'][:58]:58s} {seconds:4.0f}s s{seed} went {r['metres']:4.2f} m"
                      f" (asked {r['asked'] or 0:4.2f}) along {r['along']:+5.2f} steps "
                      f"{r['steps']:2d}/{item['steps']:<3g} stop {r['stop']:4.1f}s skate "
                      f"{r['skate']:.3f} air {r['airborne']:.2f} "
                      f"{r['reads']}{flag}")
    n = len(near)
    print(f"\n{n} motions: distance within 35 % {np.mean(near):.3f}, way right {np.mean(right):.3f},"
          f" standing by the end {np.mean(stood) if stood else float('nan'):.3f} "
          f"({stand_cases} long enough), |steps - asked| mean {np.mean(off):.2f}, moving frames "
          f"read as the way {np.mean(moved_read) if moved_read else float('nan'):.3f} "
          f"({len(moved_read)} of 1 s or more), skate while moving {np.mean(skates):.3f},"
          f" both ankles {AIRBORNE} m up {np.mean(air):.3f} of frames")


if __name__ == "__main__":
    main()
