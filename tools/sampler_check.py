"""Sampler and foot settings scored side by side: guidance, steps, solver, the unguided first
steps, the feet's swing lift, early landing and held heading.

    .venv/bin/python tools/sampler_check.py [--model DIR] [--kinds content,per-part]
        SETTING [SETTING ...]

A SETTING is comma-separated key=value pairs (missing keys keep the product's values):
guidance=2.5, steps=20, solver=ddim|dpm2m|eta<e> (sampler.SOLVER), unguided=1
(pipeline.UNGUIDED_STEPS; before the twelfth session a noise level, start=0.9), ground=1.0
(pipeline.TRAJECTORY_GUIDANCE), clearance=0.035 (postprocess.SWING_CLEARANCE; 0: no lift), land=0.1 (postprocess.LAND_EARLY), heading=1
(postprocess.HOLD_HEADING; 0: off), stance=25 (postprocess.STANCE_FLOOR), floor=1
(postprocess.KEEP_ABOVE_FLOOR; 0: off), memory=1 (0: no start from the motion bank,
core.generate.memory); `tools/path_check.py --setting` takes the same. For
each: FID against the val split, R@3, jerk and skate on the bench's 310 held-out captions (as
`make bench` computes them); "travel", the generated clips' mean ground speed over their real
clips' on the captions whose real clip travels (over 0.5 m/s); and the part accuracy of the
chosen suite kinds at seed 0.
"""
import argparse
import contextlib
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import bench  # noqa: E402
from core.dataset import load  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402
from core.generate import pipeline, postprocess, sampler  # noqa: E402
from core.generate.adapters import task_request  # noqa: E402
from core.generate.sampler import MODEL_DIR, get_model  # noqa: E402
from core.paths import DEFAULT_CACHE  # noqa: E402

KEYS = {"guidance": float, "steps": int, "solver": str, "unguided": int, "ground": float,
        "clearance": float, "land": float, "heading": lambda v: bool(int(v)),
        "stance": float, "floor": lambda v: bool(int(v)), "memory": lambda v: bool(int(v))}
SETTINGS = {"solver": (sampler, "SOLVER"), "unguided": (pipeline, "UNGUIDED_STEPS"),
            "ground": (pipeline, "TRAJECTORY_GUIDANCE"),
            "clearance": (postprocess, "SWING_CLEARANCE"), "land": (postprocess, "LAND_EARLY"),
            "heading": (postprocess, "HOLD_HEADING"), "stance": (postprocess, "STANCE_FLOOR"),
            "floor": (postprocess, "KEEP_ABOVE_FLOOR")}


def parse(text):
    out = {}
    for item in text.split(","):
        k, _, v = item.partition("=")
        if k not in KEYS or not v:
            raise SystemExit(f"error: setting '{item}' is not key=value with a key of "
                             f"{', '.join(KEYS)}")
        out[k] = KEYS[k](v)
    return out


@contextlib.contextmanager
def applied(setting):
    """The setting's module values in force inside the block (guidance and steps are the
    request's: see run)."""
    old = {k: getattr(*SETTINGS[k]) for k in SETTINGS}
    starts = pipeline._memory_starts
    try:
        for k, (module, name) in SETTINGS.items():
            setattr(module, name, setting.get(k, old[k]))
        if not setting.get("memory", True):
            pipeline._memory_starts = lambda *a: None
        yield
    finally:
        for k, (module, name) in SETTINGS.items():
            setattr(module, name, old[k])
        pipeline._memory_starts = starts


def run(setting, model, task, seed):
    over = {k: setting[k] for k in ("guidance", "steps") if k in setting}
    with applied(setting):
        return pipeline.generate(task_request(task, seed, **over), model=model)[0]


def speed(m):
    r = m.root_translation[:, :2]
    return float(np.linalg.norm(np.diff(r, axis=0), axis=1).mean() * m.fps)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("settings", nargs="+", type=parse)
    ap.add_argument("--model", default=str(MODEL_DIR), help="a trained generator folder")
    ap.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    ap.add_argument("--kinds", default="content,compositional,per-part",
                    help="suite kinds scored at seed 0, comma-separated")
    args = ap.parse_args(argv)
    ev = get_evaluator()
    reference = ev.embed([c.motion for c in load(args.cache, "val")])
    captions = bench.caption_tasks(load(args.cache, "test"))
    kinds = args.kinds.split(",")
    tasks = [t for t in bench.suite() if t["kind"] in kinds]
    model = get_model(args.model)
    for setting in args.settings:
        gen = [run(setting, model, t, bench.SEED) for t in captions]
        d = bench.score_distribution(ev, gen, [t["text"] for t in captions], reference)
        ph = bench.score_physical(gen)
        moving = [(speed(g), speed(t["real"])) for g, t in zip(gen, captions)
                  if speed(t["real"]) > 0.5]
        travel = sum(a for a, _ in moving) / sum(b for _, b in moving)
        hits = {k: [] for k in kinds}
        for pred, t in zip(ev.classify([run(setting, model, t, bench.SEED) for t in tasks]),
                           tasks):
            hits[t["kind"]] += [pred[k] == v for k, v in t["expect"].items() if k in bench.GROUPS]
        acc = "  ".join(f"{k} {np.mean(v):.2f}" for k, v in hits.items() if v)
        print(f"{setting}: FID {d['fid']:.1f}  R@3 {d.get('r_top3', float('nan')):.3f}  "
              f"jerk {ph['jitter_m_s3']:.1f}  skate {ph['skate_ratio']:.4f}  travel {travel:.2f}  "
              f"{acc}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
