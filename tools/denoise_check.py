"""Does the network itself shorten the stride? One-step clean predictions of real held-out
locomotion, noised to several levels, against the clips themselves.

    .venv/bin/python tools/denoise_check.py [--model DIR] [--levels 0.05 0.2 0.5 0.8 1.0]
        [--clips 40] [--seconds 3] [--root-scale 1.0]

For each noise level t/T: the real clip's first --seconds (its caption as the text, nothing
known) is noised as in training and the network's x0 prediction (guidance 2.5, as sampled) is
read off: its ground speed over the real clip's ("travel"; the sampler's samples read 0.80, see
BENCHMARKS.md), its start-to-end ground distance over the clip's, the spread over time of its
leg rotation channels over the real clip's ("leg swing"), its largest ground-position error (m,
"root error") and the mean error of its rotation channels (6D units, "pose error"). Near 1.0
at small t = the network keeps a stride it is shown; far below 1.0 at large t only = the
sampler's early steps commit to a short one. --root-scale S: the clips' ground paths stretched
by S (poses unchanged) before they are noised, to see whether the prediction follows the
ground position it is shown (ratios stay over the stretched clip's).
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import bench  # noqa: E402
from core.dataset import load  # noqa: E402
from core.generate import compose  # noqa: E402
from core.generate import representation as R  # noqa: E402
from core.generate.adapters import task_request  # noqa: E402
from core.generate.pipeline import guidance_per_channel  # noqa: E402
from core.generate.sampler import MODEL_DIR, get_model  # noqa: E402
from core.paths import DEFAULT_CACHE  # noqa: E402

LEGS = np.concatenate([np.r_[R.PART_CHANNELS[p]] for p in ("left_leg", "right_leg")])
ROTATIONS = slice(R.TILT.start, R.CONTACTS.start)     # pelvis tilt and joint rotations


def speed(x, fps):
    return float(np.linalg.norm(np.diff(x[:, 0:2], axis=0), axis=1).mean() * fps)


def distance(x):
    return float(np.linalg.norm(x[-1, 0:2] - x[0, 0:2]))


def predict(model, x, text, level, seed):
    """The guided x0 prediction of window x (L, F raw) noised to t/T = level."""
    req, _ = task_request({"text": text, "seconds": len(x) / model.fps}, seed).validated()
    periods = compose.plan(req)
    vec, null = compose.encode_periods(periods, model.slots)
    cond = compose.window_conditioning(vec, null, compose.frame_periods(periods, len(x)), 0,
                                       len(x))
    T = len(model.alpha_bar)
    t = min(T - 1, int(round(level * T)))
    a = model.alpha_bar[t]
    z = (x - model.mean) / model.std
    noise = np.random.default_rng(seed).standard_normal(z.shape)
    xt = (np.sqrt(a) * z + np.sqrt(1 - a) * noise).astype(np.float32)
    L = len(x)
    zeros = np.zeros((2, L, R.FEATURES), np.float32)
    null2 = np.stack([cond.text_null, np.ones_like(cond.text_null)]).astype(np.float32)
    out = model.run({"x_t": np.stack([xt, xt]), "t": np.full(2, t / T, np.float32),
                     "known": zeros, "mask": zeros, "valid": np.ones((2, L), np.float32),
                     "period": np.repeat(cond.period[None], 2, 0),
                     "text": np.repeat(cond.text[None].astype(np.float32), 2, 0),
                     "text_null": null2,
                     "text_period": np.repeat(cond.text_period[None].astype(np.int64), 2, 0)})
    g = guidance_per_channel(2.5)
    x0 = out[1] + g * (out[0] - out[1])
    return x0 * model.std + model.mean


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=str(MODEL_DIR), help="a trained generator folder")
    ap.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    ap.add_argument("--levels", type=float, nargs="+", default=[0.0, 0.05, 0.2, 0.5, 0.8, 1.0])
    ap.add_argument("--clips", type=int, default=40)
    ap.add_argument("--root-scale", type=float, default=1.0,
                    help="stretch the clips' ground paths by this factor before noising")
    ap.add_argument("--seconds", type=float, default=3.0, help="window length (the model's "
                    "frames a token divide it)")
    args = ap.parse_args(argv)
    model = get_model(args.model)
    W = int(round(args.seconds * model.fps)) // model.k * model.k
    windows = []
    for t in bench.caption_tasks(load(args.cache, "test")):
        m = t["real"].resample(model.fps)
        if m.num_frames < W:
            continue
        x, _ = R.motion_to_features(m.slice(0, W))
        if speed(x, model.fps) > 0.5:            # chosen on the clip as captured
            x[:, 0:2] *= args.root_scale
            windows.append((x, t["text"]))
        if len(windows) == args.clips:
            break
    for level in args.levels:
        travel, dist, swing, root, pose = [], [], [], [], []
        for k, (x, text) in enumerate(windows):
            p = predict(model, x, text, level, k)
            travel.append(speed(p, model.fps) / speed(x, model.fps))
            dist.append(distance(p) / distance(x))
            swing.append(p[:, LEGS].std(0).sum() / x[:, LEGS].std(0).sum())
            root.append(np.abs(p[:, 0:2] - x[:, 0:2]).max())
            pose.append(np.abs(p[:, ROTATIONS] - x[:, ROTATIONS]).mean())
        print(f"t/T {level:.2f}: travel {np.mean(travel):.2f}  start-to-end distance "
              f"{np.mean(dist):.2f}  leg swing {np.mean(swing):.2f}  root error "
              f"{np.mean(root):.2f} m  pose error {np.mean(pose):.3f}  ({len(windows)} clips)",
              flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
