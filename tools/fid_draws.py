"""The bench's FID over several draws of its held-out captions: how much of a difference
between two FIDs is the draw's.

    .venv/bin/python tools/fid_draws.py [--draws 5] [--generator MODULE:FUNCTION ...]
        [--cache DIR]

`make bench` scores one caption per held-out test file, drawn with its SEED (draw 0 here). Here
draws 1.. are other captions of the same files (seeds 1000, 2000, ...), the same lengths, the
same val split. Rows: the retrieval baseline and each generator
(default: the shipped product, core.generate.adapters:diffusion), generated with the bench's
seed. Prints each draw's FID, and their mean and range (and the held-out clips' own FID, the
same for every draw: their captions do not enter it).
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import bench  # noqa: E402
from core import metrics as M  # noqa: E402
from core.dataset import load  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402
from core.generate.retrieval import Retrieval  # noqa: E402
from core.paths import DEFAULT_CACHE  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=5)
    ap.add_argument("--generator", action="append", default=[], metavar="MODULE:FUNCTION")
    ap.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    args = ap.parse_args(argv)
    ev = get_evaluator()
    reference = ev.embed([c.motion for c in load(args.cache, "val")])
    test = load(args.cache, "test")
    draws = [bench.caption_tasks(test, seed=None if d == 0 else 1000 * d)
             for d in range(args.draws)]
    real = [t["real"] for t in draws[0]]
    print(f"FID of {len(real)} held-out captions against the val split, {args.draws} draws "
          f"(draw 0: make bench's); the held-out clips themselves (any draw): "
          f"{M.fid(ev.embed(real), reference):.1f}")
    rows = [(Retrieval.name, Retrieval(load(args.cache, "train")))]
    for spec in args.generator or ["core.generate.adapters:diffusion"]:
        g = bench.load_generator(spec)
        rows.append((getattr(g, "name", spec), g))
    for name, gen in rows:
        fids = []
        for caps in draws:
            ms = [gen(t, bench.SEED) for t in caps]
            fids.append(M.fid(ev.embed(ms), reference))
        print(f"  {name}: " + " / ".join(f"{f:.1f}" for f in fids)
              + f"  (mean {np.mean(fids):.1f}, {min(fids):.1f}-{max(fids):.1f})", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
