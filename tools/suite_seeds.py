"""The bench suite's part-activity accuracy by prompt kind, over several seeds.

    .venv/bin/python tools/suite_seeds.py [--generator MODULE:FUNCTION] [--kinds K,K] [--seeds 3]

`make bench` scores each suite prompt at seed 0, and some kinds are small (compositional: 14
expectations, per-part 13, trajectory 4), so one flipped arm moves a row by 0.07 to 0.25. This
repeats the chosen kinds at seeds 0, 100, 200, ... and prints each kind's accuracy over all of
them (expectations pooled, as the bench pools them), for any bench generator; with the
content kind, the content class's accuracy too (the bench's "content acc" column).
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import bench  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402

KINDS = "compositional,per-part,trajectory,sequential,paraphrase,leakage"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--generator", default="core.generate.adapters:diffusion")
    ap.add_argument("--kinds", default=KINDS, help="suite kinds, comma-separated")
    ap.add_argument("--seeds", type=int, default=3)
    args = ap.parse_args(argv)
    gen = bench.load_generator(args.generator)
    ev = get_evaluator()
    kinds = args.kinds.split(",")
    tasks = [t for t in bench.suite() if t["kind"] in kinds]
    if not tasks:
        raise SystemExit(f"error: no suite task of kind {args.kinds} (kinds: {KINDS}, content)")
    hits = {k: [] for k in kinds}
    classes = {"content class": []}                   # the bench's "content acc"
    for seed in range(0, 100 * args.seeds, 100):
        preds = ev.classify([gen(t, seed) for t in tasks])
        for pred, t in zip(preds, tasks):
            hits[t["kind"]] += [pred[k] == v for k, v in t["expect"].items() if k in bench.GROUPS]
            if "content" in t["expect"]:
                classes["content class"].append(pred["content"] == t["expect"]["content"])
    line = "  ".join(f"{k} {np.mean(v):.3f} ({len(v)})" for k, v in {**hits, **classes}.items()
                     if v)
    print(f"{getattr(gen, 'name', args.generator)}, {args.seeds} seeds: {line}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
