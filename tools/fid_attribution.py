"""Where a generator's FID goes: its motions for the bench's held-out captions, with groups of
them replaced by what the motion bank could give at best.

    .venv/bin/python tools/fid_attribution.py [--generator MODULE:FUNCTION] [--list]
        [--cache DIR]

The bench's 310 held-out captions (core.bench.caption_tasks, draw 0) are generated as `make
bench` does (default: the shipped product, core.generate.adapters:diffusion). The best the bank
could give a caption is its take of the held-out clip's own content and style (its content
alone where the bank has none of that style), the one nearest the caption's length, time-warped
to last it (a straight gait looped instead, as the product does). Prints the generator's FID,
that best's, and the generator's with each group of captions given the best instead: those it
started from noise, those it started from a take of another style than the clip's (a style the
caption leaves unsaid, mostly), both, and the rest. --list names the captions of the first two
groups.
"""
import argparse
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import bench  # noqa: E402
from core import metrics as M  # noqa: E402
from core.generate import memory  # noqa: E402
from core.generate.sampler import get_model  # noqa: E402
from core.paths import DEFAULT_CACHE  # noqa: E402
from core.text.captions import style_of_label  # noqa: E402
from fid_floor import cut, warped  # noqa: E402


def takes_by_labels(bank):
    """{(content, style label): [(labels, Motion)]} of the bank's takes (not their mirrors)."""
    takes = defaultdict(list)
    for lb, m in bank.clips:
        if not lb["mirrored"]:
            takes[(lb["content"], lb["style"])].append((lb, m))
    return takes


def best_take(takes, labels, seconds, fps):
    """The bank's take of the clip's content and style nearest `seconds`, made to last them
    at `fps` (takes: takes_by_labels)."""
    pool = takes.get((labels["content"], labels["style"])) or [
        t for (content, _), ts in takes.items() if content == labels["content"] for t in ts]
    lb, m = min(pool, key=lambda t: abs(memory._duration(t[1]) - seconds))
    n = int(round(seconds * fps))
    m = m.resample(fps)
    return cut(m, n) if memory._loops(lb, m) else warped(m, n)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--generator", default="core.generate.adapters:diffusion",
                    metavar="MODULE:FUNCTION")
    ap.add_argument("--list", action="store_true", help="name the captions of each group")
    ap.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    args = ap.parse_args(argv)
    ev, reference, test, captions = bench.held_out_captions(args.cache)
    labels = [c.labels for c in test if not c.labels["mirrored"]]     # as captioned
    takes = takes_by_labels(memory.of(get_model()))
    gen = bench.load_generator(args.generator)
    made = [gen(t, bench.SEED) for t in captions]
    best = [best_take(takes, lb, t["seconds"], t["real"].fps) for t, lb in zip(captions, labels)]
    E, B = ev.embed(made), ev.embed(best)
    started = [m.meta.get("memory") for m in made]
    noise = np.array([s is None for s in started])
    other = np.array([s is not None and s["style"] != style_of_label(lb["style"])
                      for s, lb in zip(started, labels)])
    print(f"{len(captions)} held-out captions, FID against the val split: "
          f"{getattr(gen, 'name', args.generator)} {M.fid(E, reference):.1f}; the bank's best "
          f"take for each {M.fid(B, reference):.1f}")
    groups = [("started from noise", noise), ("started from a take of another style", other),
              ("both", noise | other), ("the rest", ~(noise | other))]
    for name, sel in groups:
        print(f"  the bank's best for those {name} ({sel.sum()}): "
              f"{M.fid(np.where(sel[:, None], B, E), reference):.1f}")
    if args.list:
        for name, sel in groups[:2]:
            print(f"{name}:")
            for i in np.where(sel)[0]:
                took = started[i] and started[i]["file"]
                print(f"  {labels[i]['file']} ({captions[i]['seconds']:.2f} s): "
                      f"{captions[i]['text']!r}" + (f" <- {took}" if took else ""))
    return 0


if __name__ == "__main__":
    sys.exit(main())
