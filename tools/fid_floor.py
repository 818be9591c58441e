"""What FID real motion scores when it is right only in what a label says: the floor the bench's
FID target sits against.

    .venv/bin/python tools/fid_floor.py [--draws 3] [--cache DIR]

For each of the bench's held-out captions (core.bench.caption_tasks), a training clip drawn at
random among those of the caption's clip's content and style (of its content alone where the
training split has none of that style), cut or looped to the caption's length, and FID
against the val split as `make bench` computes it, for --draws draws; the same with the
content alone; the same clips time-warped to last the caption's length instead (their frames
resampled onto it, so a clip starts and ends on its own poses); the clip of the content and
style nearest the caption's length, cut or looped and time-warped; and the held-out clips
themselves. No generator runs: this says how much of FID a perfect sampler of the labels
still leaves to what the captions' kinematic descriptions and the clips' own details say.

A caption need not say its clip's style ("raises the left hand" for an elderly clip). The last
two rows are the floor of a generator that knows only what the caption says: the clip of the
content nearest the caption's length, time-warped, in the style the caption says (its
decomposition's), and where it says none, normal (the product's default) or a style drawn as
often as the training split has it for that content (style "any"), --draws draws.
--caption-seed draws other captions for the same clips (core.bench.caption_tasks).
"""
import argparse
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import bench  # noqa: E402
from core import metrics as M  # noqa: E402
from core.dataset import load  # noqa: E402
from core.generate.retrieval import loop_to_length  # noqa: E402
from core.motion import Motion  # noqa: E402
from core.paths import DEFAULT_CACHE  # noqa: E402
from core.text.decompose import decompose  # noqa: E402
from core.text.captions import style_of_label  # noqa: E402


def draw(pool, n, rng):
    """A clip of the pool at random. (Preferring clips at least n frames long would bias the
    draw: a clip's length goes with its style, slow styles last longer.)"""
    return pool[int(rng.integers(len(pool)))].motion


def nearest(pool, n, rng):
    """The clip of the pool whose length is nearest n frames (ties: the first)."""
    return min(pool, key=lambda c: abs(c.motion.num_frames - n)).motion


def cut(m, n):
    """Cut or looped to n frames."""
    return loop_to_length(m, n)


def warped(m, n):
    """Time-warped to n frames: its frames resampled onto the longer or shorter time."""
    if n < 2 or m.num_frames < 2:
        return cut(m, n)
    return cut(Motion(m.fps * (m.num_frames - 1) / (n - 1), m.root_translation, m.rotations,
                      m.offsets).resample(m.fps), n)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--draws", type=int, default=3, help="random draws per pool")
    ap.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    ap.add_argument("--caption-seed", type=int, default=None,
                    help="the captions' draw (default: the bench's)")
    args = ap.parse_args(argv)
    ev, reference, test, captions = bench.held_out_captions(args.cache, args.caption_seed)
    train = load(args.cache, "train")
    labels = [c.labels for c in test if not c.labels["mirrored"]]     # as captioned
    by_content, by_style = defaultdict(list), defaultdict(list)
    for c in train:
        by_content[c.labels["content"]].append(c)
        by_style[(c.labels["content"], c.labels["style"])].append(c)
    real = ev.embed([t["real"] for t in captions])
    print(f"{len(captions)} held-out captions, FID against the val split ({len(reference)} "
          f"clips)")
    print(f"the held-out clips themselves: {M.fid(real, reference):.1f}")
    pools = {"content and style": lambda lb: (by_style[(lb["content"], lb["style"])]
                                              or by_content[lb["content"]]),
             "content alone": lambda lb: by_content[lb["content"]]}
    ways = [("drawn", draw, "cut or looped", cut, args.draws),
            ("drawn", draw, "time-warped", warped, args.draws),
            ("nearest the caption's length", nearest, "cut or looped", cut, 1),
            ("nearest the caption's length", nearest, "time-warped", warped, 1)]
    for how, choose, fit_name, fit, draws in ways:
        for name, pool in pools.items():
            if how != "drawn" and name != "content and style":
                continue
            fids = []
            for d in range(draws):
                rng = np.random.default_rng(d)
                picked = []
                for t, lb in zip(captions, labels):
                    n = int(round(t["seconds"] * t["real"].fps))
                    picked.append(fit(choose(pool(lb), n, rng), n))
                fids.append(M.fid(ev.embed(picked), reference))
            print(f"training clips of the caption's {name}, {how}, {fit_name}"
                  + (f", {draws} draws: " if draws > 1 else ": ")
                  + " / ".join(f"{f:.1f}" for f in fids)
                  + (f" (mean {np.mean(fids):.1f})" if draws > 1 else ""), flush=True)
    said_style_rows(ev, reference, captions, labels, train, args.draws)
    return 0


def said_style_rows(ev, reference, captions, labels, train, draws):
    """The floor of a generator told only the caption: the training clip of the content
    nearest the caption's length, time-warped, in the style the caption says, and where it
    says none normal, or a style drawn by how often the training split has it."""
    by_named, by_content = defaultdict(list), defaultdict(list)
    for c in train:
        by_content[c.labels["content"]].append(c)
        by_named[(c.labels["content"], style_of_label(c.labels["style"]))].append(c)
    said = [decompose(t["text"]).get("style") for t in captions]
    unsaid = sum(s is None for s in said)

    def floor(style_of, rng):
        picked = []
        for t, lb, s in zip(captions, labels, said):
            n = int(round(t["seconds"] * t["real"].fps))
            pool = by_named[(lb["content"], s or style_of(lb, rng))] or by_content[lb["content"]]
            picked.append(warped(nearest(pool, n, rng), n))
        return M.fid(ev.embed(picked), reference)

    def drawn(lb, rng):  # a clip of the content at random: its style as often as the data has it
        same = by_content[lb["content"]]
        c = same[int(rng.integers(len(same)))]
        return style_of_label(c.labels["style"])

    print(f"training clips of the caption's content nearest its length, time-warped, in the "
          f"style it says ({unsaid} say none), there normal: "
          f"{floor(lambda lb, rng: 'normal', None):.1f}", flush=True)
    fids = [floor(drawn, np.random.default_rng(d)) for d in range(draws)]
    print(f"the same, there a style drawn as often as the training split has it, {draws} "
          f"draws: " + " / ".join(f"{f:.1f}" for f in fids) + f" (mean {np.mean(fids):.1f})",
          flush=True)


if __name__ == "__main__":
    sys.exit(main())
