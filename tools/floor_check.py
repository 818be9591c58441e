"""Where the generated feet stand: on the floor, above it or under it, for foot settings.

    .venv/bin/python tools/floor_check.py [--captions 150] [--seeds 10] [SETTING ...]

A SETTING is as tools/sampler_check.py's (e.g. stance=0,floor=0; none: the product's). For
each, on the first --captions of the bench's held-out captions (their real clips beside them,
once): the mean float and penetration (cm, core.metrics), the lowest toe's height per frame at
its 5th percentile and median (m), and the skate ratio at 20 fps, as the bench computes it and
"on the floor" (a toe under 2 cm above z = 0 rather than above its own lowest, which one dip
under the floor moves); then, on the bench's four path tasks at --seeds seeds, how often the
legs read as walking, what else they read as, and the lowest toe over each clip (mean and
lowest).
"""
import argparse
import sys
from collections import Counter
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import bench  # noqa: E402
from core import metrics as M  # noqa: E402
from core.dataset import TRAIN_FPS, load  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402
from core.generate import pipeline  # noqa: E402
from core.generate.adapters import task_request  # noqa: E402
from core.paths import DEFAULT_CACHE  # noqa: E402
from core.skeleton import TOES  # noqa: E402
from tools.sampler_check import applied, parse  # noqa: E402


def toes(m):
    return m.positions()[:, list(TOES), 2]


def floor_skate(m, height=0.02, step=0.025):
    """core.metrics.skate_ratio with the band on the floor (z = 0), not on each toe's lowest."""
    p = m.resample(TRAIN_FPS).positions()[:, list(TOES)]
    low = p[..., 2] < height
    moved = np.linalg.norm(np.diff(p[..., :2], axis=0), axis=-1) > step
    return float(np.mean(np.any(low[1:] & low[:-1] & moved, axis=-1)))


def feet(motions):
    lowest = np.array([np.percentile(toes(m).min(axis=1), [5, 50]) for m in motions])
    return (f"float {np.mean([M.floating(m) for m in motions]):.2f} cm  penetration "
            f"{np.mean([M.penetration(m) for m in motions]):.2f} cm  lowest toe p5 "
            f"{lowest[:, 0].mean():+.4f} median {lowest[:, 1].mean():+.4f} m  skate "
            f"{np.mean([M.skate_ratio(m, TRAIN_FPS) for m in motions]):.4f} (on the floor "
            f"{np.mean([floor_skate(m) for m in motions]):.4f})")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("settings", nargs="*", type=parse)
    ap.add_argument("--captions", type=int, default=150)
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    args = ap.parse_args(argv)
    captions = bench.caption_tasks(load(args.cache, "test"))[:args.captions]
    paths = [t for t in bench.suite() if t["kind"] == "trajectory"]
    ev = get_evaluator()
    print(f"real clips ({len(captions)}): {feet([t['real'] for t in captions])}")
    for setting in args.settings or [{}]:
        with applied(setting):
            gen = [pipeline.generate(task_request(t, bench.SEED))[0] for t in captions]
            walked = [pipeline.generate(task_request(t, seed))[0]
                      for seed in range(0, 100 * args.seeds, 100) for t in paths]
        reads = [p["locomotion"] for p in ev.classify(walked)]
        low = [toes(m).min() for m in walked]
        walks = np.array([r == "walk" for r in reads]).reshape(-1, len(paths))
        by_path = ", ".join(f"{t['id'].split('/')[1]} {w:.1f}"
                            for t, w in zip(paths, walks.mean(axis=0)))
        others = dict(Counter(r for r in reads if r != "walk"))
        print(f"{setting or 'product'}: captions: {feet(gen)}")
        print(f"  paths x {args.seeds} seeds: legs read as walking {walks.mean():.3f} "
              f"({by_path}; else {others}); lowest toe mean {np.mean(low):+.4f}, "
              f"lowest {np.min(low):+.4f} m", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
