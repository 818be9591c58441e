"""The bench's "A, then B" prompts over several seeds, each period scored on its own frames.

    .venv/bin/python tools/sequence_check.py [--model DIR] [--seeds 4] [--file SET.json]

The bench scores its 4 sequential prompts at one seed (5 expectations in all would move the
row by 0.2 each); this repeats them at seeds 0, 100, 200, ... and prints the per-period
accuracy of each seed and which periods missed, with what the evaluators read instead.

--file scores a set written elsewhere instead: a JSON list of {"text", "seconds", "periods":
[expectation per period]} (tests/data/phrasings_sequences.json: written by a helper who had not
read the code). Each period is scored on the frames the product gave it (the periods of the
motion's meta, timed by their weights as the generator times them), where the product made as
many periods as the text has actions; a motion with another number of periods scores each
expectation on the frames of its share of the time line instead, and is counted apart.
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core.bench_timeline import SEQUENTIAL, _periods_frames  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402
from core.generate import Request, compose, generate  # noqa: E402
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


def check_file(ev, model, items, seed):
    """(hits, misses, texts whose period count differs from the expectations') of a set."""
    hits, misses, other = [], [], []
    for item in items:
        want = item["periods"]
        m = generate(Request(text=item["text"], seconds=float(item["seconds"]), seed=seed),
                     model=model)[0]
        got = m.meta["periods"]
        if len(got) == len(want):
            fp = compose.frame_periods(got, m.num_frames)
        else:                                   # the expectations' even shares of the time
            other.append(f'"{item["text"]}": {len(got)} periods for {len(want)} actions')
            fp = np.minimum(np.arange(m.num_frames) * len(want) // m.num_frames, len(want) - 1)
        for p, expect in enumerate(want):
            frames = np.flatnonzero(fp == p)
            pred = ev.classify([m.slice(int(frames[0]), int(frames[-1]) + 1)])[0]
            for k, w in expect.items():
                hits.append(pred[k] == w)
                if pred[k] != w:
                    misses.append(f'"{item["text"]}" period {p + 1}: {k} {pred[k]} (wanted {w})')
    return hits, misses, other


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=str(MODEL_DIR), help="a trained generator folder")
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--file", help="a JSON set of sequences with per-period expectations")
    args = ap.parse_args(argv)
    ev, model = get_evaluator(), get_model(args.model)
    if args.file:
        items = json.loads(Path(args.file).read_text())
        hits = []
        for s in range(args.seeds):
            h, misses, other = check_file(ev, model, items, 100 * s)
            hits += h
            print(f"seed {100 * s}: per period {np.mean(h):.3f}" + "".join(
                f"\n    {m}" for m in misses + other))
        print(f"{len(items)} texts, {args.seeds} seeds: per period {np.mean(hits):.3f} "
              f"({len(hits)} expectations)")
        return
    scores = []
    for s in range(args.seeds):
        acc, misses = check(ev, model, 100 * s)
        scores.append(acc)
        print(f"seed {100 * s}: per period {acc:.2f}" + "".join(f"\n    {m}" for m in misses))
    print(f"mean over {args.seeds} seeds: {np.mean(scores):.3f}")


if __name__ == "__main__":
    main()
