"""Does a generated turn walk where the body faces? Heading change, path change and sideways
speed of turn prompts, for a bench generator.

    .venv/bin/python tools/turn_check.py [--generator MODULE:FUNCTION] [--seeds 2]
    .venv/bin/python tools/turn_check.py --data

--data prints the training split's walk-turns instead (the source of
core.generate.compose.SPOT_TURN_SECONDS): per content, the medians over its unmirrored clips
of the clip's length, the turn, the ground speed, when 10 % and 90 % of the turn are done and
the time between.

For each prompt and seed: how far the body turned (heading from hips and shoulders,
core.analysis), how far its direction of travel turned (mean over the first and last five
frame steps), its mean speed toward the character's left (+) or right (-), and what the
evaluator reads. A real walk-turn turns both by about 90 deg with no sideways speed; compare
`core.generate.adapters:diffusion` with `...:diffusion_network_path` (no root_from_feet).
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core.analysis import heading  # noqa: E402
from core.bench import load_generator  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402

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
    args = ap.parse_args(argv)
    if args.data:
        return data_turns()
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
