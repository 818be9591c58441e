"""Does a generated turn walk where the body faces? Heading change, path change and sideways
speed of turn prompts, for a bench generator.

    .venv/bin/python tools/turn_check.py [--generator MODULE:FUNCTION] [--seeds 2]
    .venv/bin/python tools/turn_check.py --data
    .venv/bin/python tools/turn_check.py --file tests/data/phrasings_turns.json [--seeds 2]

--data prints the training split's walk-turns instead (the source of
core.generate.compose.QUARTER_TURN_SECONDS): per content, the medians over its unmirrored clips
of the clip's length, the turn, the ground speed, when 10 % and 90 % of the turn are done and
the time between.

--file takes a set of sequences (tools/sequence_check.py's format; each text at its seconds)
and prints, per text and seed (seeds 0, 100, ...), the degrees the body turned over each of
the product's turn periods, the steps a second while the pelvis moves (the lead changing
between the ankles along the body's forward axis; the data's walks: 1.8), and the share of
motions that move for a second or more at under one step a second: feet that glide.

For each prompt and seed: how far the body turned (heading from hips and shoulders,
core.analysis), how far its direction of travel turned (mean over the first and last five
frame steps), its mean speed toward the character's left (+) or right (-), and what the
evaluator reads. A real walk-turn turns both by about 90 deg with no sideways speed; compare
`core.generate.adapters:diffusion` with `...:diffusion_network_path` (no root_from_feet).
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core.analysis import body_axes, heading  # noqa: E402
from core.bench import load_generator  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402
from core.skeleton import JOINT_INDEX as J  # noqa: E402

PROMPTS = ("a person walks forward turning left", "a person walks forward turning right",
           "a person walks forward and turns left", "someone sneaks forward turning left")


def geometry(motion):
    """(body turn, path turn) in degrees and the mean sideways speed (m/s, + = left)."""
    h = np.unwrap(heading(motion.positions()))
    v = np.diff(motion.root_translation[:, :2], axis=0) * motion.fps
    travel = np.unwrap(np.arctan2(v[:, 1], v[:, 0]))
    side = np.cos(h[1:]) * v[:, 0] + np.sin(h[1:]) * v[:, 1]
    return (np.degrees(h[-1] - h[0]), np.degrees(travel[-5:].mean() - travel[:5].mean()),
            float(side.mean()))


def steps_a_second(m, frames):
    """Lead changes between the ankles along the body's forward axis, a second of `frames`."""
    p = m.positions()[frames]
    ahead = np.sum((p[:, J["left_ankle"], :2] - p[:, J["right_ankle"], :2])
                   * body_axes(p)[1][:, :2], -1)
    return float((np.diff(np.sign(ahead)) != 0).sum() / (len(frames) / m.fps))


def file_turns(items, seeds):
    from core.generate import Request, compose, generate
    rates = []
    for item in items:
        for seed in range(0, 100 * seeds, 100):
            req = Request(text=item["text"], seconds=float(item["seconds"]), seed=seed)
            m, plan = generate(req)[0], compose.plan(req.validated()[0])
            h = np.degrees(np.unwrap(heading(m.positions())))
            fp = compose.frame_periods(plan, m.num_frames)
            turned = [f"{h[f[-1]] - h[f[0]]:+.0f}" for k, p in enumerate(plan)
                      if p.get("turn") for f in [np.flatnonzero(fp == k)]]
            v = np.linalg.norm(np.diff(m.root_translation[:, :2], axis=0), axis=-1) * m.fps
            moving = np.flatnonzero(np.r_[0.0, v] > 0.3)
            rate = steps_a_second(m, moving) if len(moving) >= m.fps else None
            if rate is not None:
                rates.append(rate)
            print(f"{item['text'][:64]:64s} seed {seed:3d}: turned {' '.join(turned) or '-':12s}"
                  f" steps/s {'-' if rate is None else f'{rate:.2f}'}")
    rates = np.array(rates)
    print(f"{len(rates)} motions moving 1 s or more: steps/s median {np.median(rates):.2f}, "
          f"under 1 a second {np.mean(rates < 1.0):.3f}")
    return 0


def data_turns():
    from core import quat as Q
    from core.dataset import load
    clips = [c for c in load(split="train") if not c.labels.get("mirrored")]
    print("| content | clips | seconds | turn deg | m/s | 10 % done s | 90 % done s | turning s |")
    print("|---|---|---|---|---|---|---|---|")
    for content in ("walk-turn-left", "walk-turn-right"):
        rows = []
        for c in (c for c in clips if c.labels["content"] == content):
            m = c.motion
            yaw = np.unwrap(Q.yaw(m.rotations[:, 0]))
            done = (yaw - yaw[0]) / (yaw[-1] - yaw[0] + 1e-9)
            r = m.root_translation[:, :2]
            d = (m.num_frames - 1) / m.fps
            t10, t90 = np.argmax(done > 0.1) / m.fps, np.argmax(done > 0.9) / m.fps
            rows.append((d, np.degrees(yaw[-1] - yaw[0]),
                         np.linalg.norm(np.diff(r, axis=0), axis=-1).sum() / d, t10, t90,
                         t90 - t10))
        med = np.median(np.array(rows), axis=0)
        print(f"| {content} | {len(rows)} | " + " | ".join(f"{v:.2f}" for v in med) + " |")
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--generator", default="core.generate.adapters:diffusion")
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--data", action="store_true", help="the training split's walk-turns")
    ap.add_argument("--file", default=None, help="a JSON set of sequences")
    args = ap.parse_args(argv)
    if args.data:
        return data_turns()
    if args.file:
        return file_turns(json.loads(Path(args.file).read_text()), args.seeds)
    gen = load_generator(args.generator)
    ev = get_evaluator()
    sideways = []
    for text in PROMPTS:
        for seed in range(args.seeds):
            m = gen({"text": text, "seconds": 5.0}, seed)
            body, path, side = geometry(m)
            sideways.append(abs(side))
            print(f"{text:40s} seed {seed}: body {body:+6.1f} deg, path {path:+6.1f} deg, "
                  f"sideways {side:+.2f} m/s -> {ev.classify([m])[0]['content']}")
    print(f"{getattr(gen, 'name', args.generator)}: mean |sideways| {np.mean(sideways):.2f} m/s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
