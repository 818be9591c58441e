"""Does a generated turn walk where the body faces? Heading change, path change and sideways
speed of turn prompts, for a bench generator.

    .venv/bin/python tools/turn_check.py [--generator MODULE:FUNCTION] [--seeds 2]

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


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--generator", default="core.generate.adapters:diffusion")
    ap.add_argument("--seeds", type=int, default=2)
    args = ap.parse_args(argv)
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
