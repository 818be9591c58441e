"""The sampler's post-filter, per channel group, scored on the bench's held-out captions.

    .venv/bin/python tools/smooth_check.py [--model DIR] [--real] [--filters XY:Z:HEAD:POSE ...]

Each filter is the Gaussian sigma (model frames) of the ground position, the pelvis height, the
heading and the poses (core.generate.postprocess.SMOOTH's groups). For every filter: FID
against the val split, R@3, jerk and skate ratio of the generator's samples for the 310
held-out captions, as `make bench` computes them; with --real, the same filter applied to
the real held-out clips too (what the filter alone costs real motion).
"""
import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import bench  # noqa: E402
from core.dataset import load  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402
from core.generate import postprocess as P  # noqa: E402
from core.generate import representation as R  # noqa: E402
from core.generate.adapters import task_request  # noqa: E402
from core.generate.pipeline import generate  # noqa: E402
from core.generate.sampler import MODEL_DIR, get_model  # noqa: E402
from core.paths import DEFAULT_CACHE  # noqa: E402


def parse(text):
    values = [float(v) for v in text.split(":")]
    if len(values) != len(P.SMOOTH_CHANNELS):
        raise SystemExit(f"error: filter '{text}' needs {len(P.SMOOTH_CHANNELS)} sigmas "
                         f"({':'.join(P.SMOOTH_CHANNELS)})")
    return dict(zip(P.SMOOTH_CHANNELS, values))


def row(ev, motions, captions, reference):
    d = bench.score_distribution(ev, motions, [t["text"] for t in captions], reference)
    ph = bench.score_physical(motions)
    return (f"FID {d['fid']:.1f}  R@3 {d.get('r_top3', float('nan')):.3f}  "
            f"jerk {ph['jitter_m_s3']:.1f}  skate {ph['skate_ratio']:.3f}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=str(MODEL_DIR), help="a trained generator folder")
    ap.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    ap.add_argument("--real", action="store_true", help="filter the real clips too")
    ap.add_argument("--filters", nargs="+", default=[":".join(f"{v:g}" for v in
                                                              P.SMOOTH.values())])
    args = ap.parse_args(argv)
    filters = [parse(f) for f in args.filters]
    ev = get_evaluator()
    reference = ev.embed([c.motion for c in load(args.cache, "val")])
    captions = bench.caption_tasks(load(args.cache, "test"))
    model = get_model(args.model)
    shipped = model.config.get("smooth")
    try:
        for text, sig in zip(args.filters, filters):
            model.config["smooth"] = sig
            gen = [generate(task_request(t, bench.SEED), model=model)[0] for t in captions]
            line = f"filter {text}: generator {row(ev, gen, captions, reference)}"
            if args.real:
                real = [R.features_to_motion(P.smooth_features(
                    R.motion_to_features(t["real"].resample(model.fps))[0], sig), model.fps)[0]
                    for t in captions]
                line += f" | real {row(ev, real, captions, reference)}"
            print(line, flush=True)
    finally:
        model.config["smooth"] = shipped


if __name__ == "__main__":
    main()
