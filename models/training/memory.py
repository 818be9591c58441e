"""Build the generator's motion bank (core.generate.memory) from the training split.

    .venv/bin/python -m models.training.memory [--cache DIR] [--out models/generator/memory.npz]

Numpy only, a few seconds. Per content and style of the training split (its unmirrored clips;
the bank mirrors them when it loads), the PER_KIND clips nearest the kind's median length
(ties by file name): typical takes, not the longest, whose length goes with the style.
"""
import argparse
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

from core.atomic import write_npz
from core.dataset import load
from core.generate.memory import MEMORY_FILE, PER_KIND, pack
from core.generate.sampler import MODEL_DIR
from core.paths import DEFAULT_CACHE


def pick(clips, per_kind=PER_KIND):
    """[(labels, Motion)]: per (content, style), the per_kind clips nearest its median length."""
    kinds = defaultdict(list)
    for c in clips:
        if not c.labels["mirrored"]:
            kinds[(c.labels["content"], c.labels["style"])].append(c)
    out = []
    for key in sorted(kinds):
        group = kinds[key]
        median = float(np.median([c.motion.num_frames for c in group]))
        group = sorted(group, key=lambda c: (abs(c.motion.num_frames - median), c.labels["file"]))
        out += [(c.labels, c.motion) for c in group[:per_kind]]
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m models.training.memory",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    ap.add_argument("--out", default=str(Path(MODEL_DIR) / MEMORY_FILE))
    ap.add_argument("--per-kind", type=int, default=PER_KIND)
    args = ap.parse_args(argv)
    clips = pick(load(args.cache, "train"), args.per_kind)
    arrays = pack(clips)
    write_npz(args.out, compressed=True, **arrays)
    size = Path(args.out).stat().st_size
    print(f"{args.out}: {len(clips)} clips, {len(arrays['rot'])} frames at "
          f"{float(arrays['fps']):g} fps, {size / 1e6:.2f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
