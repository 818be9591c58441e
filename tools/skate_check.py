"""Foot skate on the bench's held-out captions, and where its frames fall around the feet's
contacts, for a trained generator folder and one or more toe-hold heights.

    .venv/bin/python tools/skate_check.py [--model DIR] [--hold 0 0.02] [--captions N]

For each hold height (core.generate.postprocess.plant_feet's `hold`; 0: a lock ends with its
predicted contact): the mean skate ratio at 20 fps over the captions (the bench's skate
column when all 310 are used), and the share of 20 fps toe steps that skate inside a contact
run, in the 3 frames after one, in the 3 frames before one, and elsewhere.
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import bench  # noqa: E402
from core import metrics as M  # noqa: E402
from core.dataset import TRAIN_FPS, load  # noqa: E402
from core.footpin import contact_runs  # noqa: E402
from core.generate import postprocess as P  # noqa: E402
from core.generate.adapters import task_request  # noqa: E402
from core.generate.pipeline import generate  # noqa: E402
from core.generate.sampler import MODEL_DIR, get_model  # noqa: E402
from core.paths import DEFAULT_CACHE  # noqa: E402

NEAR = 3    # frames at 20 fps


def where(motion, contacts):
    """Counts of skating toe steps (at 20 fps) by where they fall: in, after, before, else."""
    skate = M.skate_steps(motion, TRAIN_FPS)
    idx = np.minimum(np.round(np.arange(len(skate) + 1) * motion.fps / TRAIN_FPS).astype(int),
                     len(contacts) - 1)
    counts = np.zeros(4)
    for j, cols in enumerate(((0, 1), (2, 3))):
        on = (contacts[:, cols[0]] | contacts[:, cols[1]])[idx]
        runs = contact_runs(on, shortest=1)
        for f in np.nonzero(skate[:, j])[0] + 1:
            if on[f] and on[f - 1]:
                counts[0] += 1
            elif any(0 <= f - (e - 1) <= NEAR for _, e in runs):
                counts[1] += 1
            elif any(0 <= s - f <= NEAR for s, _ in runs):
                counts[2] += 1
            else:
                counts[3] += 1
    return counts, len(skate)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=str(MODEL_DIR), help="a trained generator folder")
    ap.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    ap.add_argument("--hold", type=float, nargs="+", default=[P.TOE_HOLD_HEIGHT])
    ap.add_argument("--captions", type=int, default=0, help="only the first N (0: all)")
    args = ap.parse_args(argv)
    captions = bench.caption_tasks(load(args.cache, "test"))
    captions = captions[:args.captions] if args.captions else captions
    model = get_model(args.model)
    plant, seen = P.plant_feet, {}

    def spy(motion, contacts, *a, **k):          # the contacts the pipeline planted with
        seen["contacts"] = contacts
        return plant(motion, contacts, *a, **{**k, "hold": seen["hold"]})

    P.plant_feet = spy
    try:
        for hold in args.hold:
            seen["hold"] = hold
            ratios, counts, steps = [], np.zeros(4), 0
            for t in captions:
                m = generate(task_request(t, bench.SEED), model=model)[0]
                ratios.append(M.skate_ratio(m, TRAIN_FPS))
                c, n = where(m, seen["contacts"])
                counts, steps = counts + c, steps + 2 * n
            share = " ".join(f"{k} {v / steps:.4f}" for k, v in
                             zip(("in", "after", "before", "elsewhere"), counts))
            print(f"hold {hold:g} m: skate {np.mean(ratios):.4f} over {len(captions)} captions; "
                  f"skating toe steps: {share}", flush=True)
    finally:
        P.plant_feet = plant
    return 0


if __name__ == "__main__":
    sys.exit(main())
