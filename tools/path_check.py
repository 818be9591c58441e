"""Foot skate on paths the bench does not have: six curves at other speeds and with other
wordings, gaits said another way, and corners, two seeds each, for a trained generator folder.

    .venv/bin/python tools/path_check.py [--model DIR] [--seeds 2] [--bench] [--setting S]

Prints, per path, the skate ratio at 20 fps (core.metrics.skate_ratio: a toe within 2 cm of its
lowest height moving more than 2.5 cm a frame), the largest distance of the pelvis from the
path, and what the evaluator reads the legs as (at corners: the largest turn of the pelvis in
one frame and the highest ankle, 0.22-0.26 m in a walk); then the mean skate (with --bench, also the
bench's own path tasks' mean skate at the same number of seeds). The bench's four paths are
eight samples: a change to the feet is checked here before it is believed (BENCHMARKS.md).
--setting: foot or sampler settings as tools/sampler_check.py's (e.g. clearance=0,heading=0).
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import bench  # noqa: E402
from core import metrics as M  # noqa: E402
from core.dataset import TRAIN_FPS  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402
from core.generate import Request, generate  # noqa: E402
from core.generate.adapters import task_request  # noqa: E402
from core.generate.sampler import MODEL_DIR, get_model  # noqa: E402
from core.quat import yaw  # noqa: E402
from core.skeleton import JOINT_INDEX as J  # noqa: E402
from core.trajectory import sample_path  # noqa: E402
from tools.sampler_check import SETTINGS, applied, parse  # noqa: E402

_S = np.linspace(0, 1, 41)
_HALF = np.clip(2 * _S - 1, 0, 1)
PATHS = {   # name: (x, y points, seconds, text); about 0.8 to 1.6 m/s
    "slow line": (0 * _S, -6.4 * _S, 8, "a person walks forward slowly"),
    "fast line": (0 * _S, -9.6 * _S, 6, "a person walks forward quickly"),
    "zigzag": (1.5 * np.abs((4 * _S) % 2 - 1), -8 * _S, 8, "a person walks"),
    "spiral": ((0.5 + 2 * _S) * np.cos(3 * np.pi * _S), (0.5 + 2 * _S) * np.sin(3 * np.pi * _S),
               10, "someone walks along a spiral"),
    "figure eight": (2 * np.sin(2 * np.pi * _S), 1.5 * np.sin(4 * np.pi * _S), 10,
                     "a man walks in a figure eight"),
    "there and back, jogging": (1.5 * np.sin(_HALF * np.pi / 2),
                                np.where(_S < 0.5, -10 * _S, -5 + 10 * (_S - 0.5)), 8,
                                "a person jogs"),
}
_ARC = (3 * np.sin(_S * np.pi / 2), 3 - 3 * np.cos(_S * np.pi / 2))   # a quarter circle, 4.7 m
_C = np.linspace(0, 2 * np.pi, 49)
CORNERS = {  # a corner, a tight U-turn, a closed curve said in words (an independent check's)
    "L corner": (np.r_[0 * _S[:21], 3 * _S[1:21] / _S[20]], np.r_[-4 * _S[:21] / _S[20],
                                                             -4 + 0 * _S[1:21]], 7,
                 "a person walks"),
    "U-turn, 0.5 m radius": (np.r_[0 * _S[:15], 0.5 - 0.5 * np.cos(np.linspace(0, np.pi, 13)),
                                   1 + 0 * _S[:15]],
                             np.r_[-3 * _S[:15] / _S[14], -3 - 0.5 * np.sin(np.linspace(
                                 0, np.pi, 13)), -3 + 3 * _S[:15] / _S[14]], 7,
                             "a person walks"),
    "closed circle, said": (2 * np.sin(_C), 2 * np.cos(_C) - 2, 10,
                            "a person walks in a circle"),
}
WAYS = {    # gaits said another way than forward, along paths facing "path" (printed apart)
    "backward line": (0 * _S, 4.8 * _S, 6, "a person walks backwards"),
    "backward arc": (*_ARC, 6, "a man walks backwards slowly"),
    "sideways left, line": (4.8 * _S, 0 * _S, 6, "a person walks sideways to the left"),
    "sideways right, arc": (*_ARC, 6, "someone steps sideways to the right"),
}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=str(MODEL_DIR), help="a trained generator folder")
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--bench", action="store_true",
                    help="also the bench's own path tasks, at seeds 0, 100, ...")
    ap.add_argument("--setting", type=parse, default={},
                    help="e.g. clearance=0,land=0,heading=0 (tools/sampler_check.py's keys)")
    args = ap.parse_args(argv)
    if set(args.setting) - set(SETTINGS):
        ap.error(f"--setting: only {', '.join(SETTINGS)} (guidance and steps are the requests')")
    with applied(args.setting):
        report(args)


def _walked(x, y, seconds, text, model, seeds):
    """The path (contract JSON) of points x, y and its motions at seeds 0 .. seeds-1."""
    traj = {"points": np.stack([x, y], 1).round(4).tolist()}
    return traj, [generate(Request(text=text, seconds=float(seconds), seed=s, trajectory=traj),
                           model=model)[0] for s in range(seeds)]


def report(args):
    model, ev = get_model(args.model), get_evaluator()
    skates = []
    for name, (x, y, seconds, text) in PATHS.items():
        traj, ms = _walked(x, y, seconds, text, model, args.seeds)
        sk = [M.skate_ratio(m, TRAIN_FPS) for m in ms]
        skates += sk
        want = sample_path(traj, ms[0].num_frames, ms[0].fps)[0]
        err = max(np.linalg.norm(m.root_translation[:, :2] - want, axis=1).max() for m in ms)
        legs = [p["locomotion"] for p in ev.classify(ms)]
        print(f"{name:24} skate {' '.join(f'{v:.3f}' for v in sk)}  path error {err:.4f} m  "
              f"legs {', '.join(legs)}", flush=True)
    print(f"mean skate {np.mean(skates):.4f} over {len(skates)} samples")
    for name, (x, y, seconds, text) in WAYS.items():     # the chest turned from the path
        traj, ms = _walked(x, y, seconds, text, model, args.seeds)
        c = [M.control_metrics(m, traj) for m in ms]
        legs = [p["locomotion"] for p in ev.classify(ms)]
        print(f"{name:24} turned {ms[0].meta.get('path_turned_deg', 0):g} deg  facing error "
              f"{max(x['facing_err_max_deg'] for x in c):.4f} deg  mean path error "
              f"{max(x['avg_err_m'] for x in c):.4f} m  skate "
              f"{' '.join(f'{M.skate_ratio(m, TRAIN_FPS):.3f}' for m in ms)}  "
              f"legs {', '.join(legs)}", flush=True)
    for name, (x, y, seconds, text) in CORNERS.items():   # how fast the body turns, feet
        traj, ms = _walked(x, y, seconds, text, model, args.seeds)
        step = max(np.rad2deg(np.abs(np.diff(np.unwrap(yaw(m.rotations[:, 0]))))).max()
                   for m in ms)
        ankles = max(m.positions()[:, [J["left_ankle"], J["right_ankle"]], 2].max() for m in ms)
        legs = [p["locomotion"] for p in ev.classify(ms)]
        print(f"{name:24} largest turn in a frame {step:.1f} deg  highest ankle {ankles:.2f} m  "
              f"skate {' '.join(f'{M.skate_ratio(m, TRAIN_FPS):.3f}' for m in ms)}  "
              f"legs {', '.join(legs)}", flush=True)
    if args.bench:                           # the suite's own path tasks, same seeds
        tasks = [t for t in bench.suite() if t.get("trajectory")]
        ms = [generate(task_request(t, 100 * s), model=model)[0]
              for t in tasks for s in range(args.seeds)]
        sk = np.mean([M.skate_ratio(m, TRAIN_FPS) for m in ms])
        print(f"bench path tasks: mean skate {sk:.4f} over {len(ms)} samples (seeds 0, 100, ...)")


if __name__ == "__main__":
    main()
