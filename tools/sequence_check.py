"""The bench's "A, then B" prompts over several seeds, each period scored on its own frames.

    .venv/bin/python tools/sequence_check.py [--model DIR] [--seeds 4]

The bench scores its 4 sequential prompts at one seed (5 expectations in all would move the
row by 0.2 each); this repeats them at seeds 0, 100, 200, ... and prints the per-period
accuracy of each seed and which periods missed, with what the evaluators read instead.
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core.bench_timeline import SEQUENTIAL, _periods_frames  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402
from core.generate import Request, generate  # noqa: E402
from core.generate.sampler import MODEL_DIR, get_model  # noqa: E402

SECONDS = 8.0


def check(ev, model, seed):
    hits, misses = [], []
    for text, per_period in SEQUENTIAL:
        m = generate(Request(text=text, seconds=SECONDS, seed=seed), model=model)[0]
        fp, P = _periods_frames(text, m.num_frames)
        for p, expect in enumerate(per_period):
            frames = np.nonzero(fp == min(p, P - 1))[0]
            pred = ev.classify([m.slice(int(frames[0]), int(frames[-1]) + 1)])[0]
            for k, want in expect.items():
                hits.append(pred[k] == want)
                if pred[k] != want:
                    misses.append(f'"{text}" period {p + 1}: {k} {pred[k]} (wanted {want})')
    return float(np.mean(hits)), misses


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=str(MODEL_DIR), help="a trained generator folder")
    ap.add_argument("--seeds", type=int, default=4)
    args = ap.parse_args(argv)
    ev, model = get_evaluator(), get_model(args.model)
    scores = []
    for s in range(args.seeds):
        acc, misses = check(ev, model, 100 * s)
        scores.append(acc)
        print(f"seed {100 * s}: per period {acc:.2f}" + "".join(f"\n    {m}" for m in misses))
    print(f"mean over {args.seeds} seeds: {np.mean(scores):.3f}")


if __name__ == "__main__":
    main()
