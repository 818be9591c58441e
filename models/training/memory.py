"""Build the generator's motion bank (core.generate.memory) from the training split.

    .venv/bin/python -m models.training.memory [--cache DIR] [--out models/generator/memory.npz]

Numpy only, a few seconds. Per content and style of the training split (its unmirrored clips;
the bank mirrors them when it loads), PER_KIND clips spread over the kind's lengths (at the
quantiles 1/6, 1/2, 5/6 for 3; ties by file name): a take's length goes with its tempo, and a
request takes the clip nearest its length (core.generate.memory), so the bank keeps a short,
a typical and a long take rather than three typical ones.
"""
import argparse
import sys
from collections import defaultdict
from pathlib import Path

from core.atomic import write_npz
from core.dataset import load
from core.generate.memory import MEMORY_FILE, PER_KIND, pack, stored_frames, turn
from core.generate.sampler import MODEL_DIR
from core.paths import DEFAULT_CACHE
from core.text.captions import label_parts
from core.text.describe import TURN


def pick(clips, per_kind=PER_KIND):
    """[(labels, Motion)]: per (content, style), per_kind clips at the quantiles
    (k + 1/2) / per_kind of its lengths (fewer where it has fewer clips)."""
    kinds = defaultdict(list)
    for c in clips:
        if not c.labels["mirrored"] and _does_its_turn(c):
            kinds[(c.labels["content"], c.labels["style"])].append(c)
    out = []
    for key in sorted(kinds):
        group = sorted(kinds[key], key=lambda c: (c.motion.num_frames, c.labels["file"]))
        at = sorted({int(len(group) * (k + 0.5) / per_kind) for k in range(per_kind)})
        out += [(group[k].labels, group[k].motion) for k in at]
    return out


def _does_its_turn(clip):
    """False for a take of a turning kind that turns, as the bank stores it, less than a turn
    is said at (one "walk-turn-right" take turns 39 degrees: it reads as a straight walk)."""
    turning = "turn" in label_parts(clip.labels)["trajectory"]
    return not turning or turn(clip.motion, stored_frames(clip.motion)[-1]) >= TURN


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
