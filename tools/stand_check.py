"""Does a body told only to stand stand as a person does, or as a statue? For standing texts
and seeds: the mean joint speed, how far the pelvis sways on the ground and up, whether both
wrists stay below the pelvis (no arm rises), and the held stand's take.

    .venv/bin/python tools/stand_check.py [--seeds 3] [--seconds 6]

A held stand (core.generate.memory.Memory.held) held its take's first pose: mean joint speed
0.004-0.008 m/s. BENCHMARKS.md, "Turns in sequences, a stand that sways".
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core.generate import Request, generate  # noqa: E402
from core.skeleton import JOINT_INDEX as J  # noqa: E402

TEXTS = ("a person stands still", "an old man stands still",
         "idle standing pose, arms relaxed at the sides", "a tired woman stands and waits",
         "a man stands and looks up")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    ap.add_argument("--seconds", type=float, default=6.0)
    args = ap.parse_args(argv)
    speeds, sways, hanging = [], [], []
    for text in TEXTS:
        for seed in range(args.seeds):
            m = generate(Request(text=text, seconds=args.seconds, seed=seed))[0]
            p = m.positions()
            speed = np.linalg.norm(np.diff(p, axis=0), axis=-1).mean() * m.fps
            sway = np.ptp(p[:, J["pelvis"]], axis=0)
            wrist = max(float((p[:, J[w], 2] - p[:, J["pelvis"], 2]).max())
                        for w in ("left_wrist", "right_wrist"))
            speeds.append(speed)
            sways.append(sway[:2].max())
            hanging.append(wrist < 0.0)
            take = (m.meta.get("memory") or {}).get("file", "-")
            print(f"{text[:46]:46s} seed {seed}: joint speed {speed:.3f} m/s, pelvis sway "
                  f"{100 * sway[:2].max():.1f} cm (up {100 * sway[2]:.1f}), wrists - pelvis "
                  f"{wrist:+.2f} m, {take}")
    print(f"{len(speeds)} motions: joint speed {min(speeds):.3f}-{max(speeds):.3f} m/s (median "
          f"{np.median(speeds):.3f}), pelvis sway {100 * min(sways):.1f}-{100 * max(sways):.1f} "
          f"cm, wrists below the pelvis {np.mean(hanging):.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
