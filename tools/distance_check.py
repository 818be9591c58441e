"""Said distances in "A, then B" requests: walked as said, each period right on its frames?

    .venv/bin/python tools/distance_check.py [--seeds 4] [--one-period-only]

Requests of two periods, one of which moves a said distance (ASKED: looked at while making the
several-period paths of compose.implied_path; HELD_OUT: written before they were scored), 8 s,
seeds 0..: per set, the mean error of the moving period's distance (start to end of its
frames) against the said one, the share of expectations each period meets on its own frames
(the bench's per-period reading, core.bench_timeline), the path skate (core.metrics
.skate_ratio at 20 fps), the jerk, and the moving period's forward lean (the head ahead of the
pelvis along the heading, degrees, from its 16th frame; the held-out real walks' is printed
for scale). --one-period-only: implied paths for one-period requests only (the code before
the fourteenth session).
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import metrics as M  # noqa: E402
from core.bench_timeline import _periods_frames  # noqa: E402
from core.dataset import TRAIN_FPS, load  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402
from core.generate import Request, compose, generate, postprocess  # noqa: E402
from core.generate.sampler import MODEL_DIR, get_model  # noqa: E402
from core.paths import DEFAULT_CACHE  # noqa: E402
from core.skeleton import JOINT_INDEX  # noqa: E402

WALK, STAND = {"locomotion": "walk"}, {"locomotion": "stand"}
# (text, metres, index of the moving period, expectations per period)
ASKED = [("a person walks forward 4 metres, then waves the right hand", 4.0, 0,
          [WALK, {"right_arm": "wave", **STAND}]),
         ("someone waves, then walks forward 5 meters", 5.0, 1,
          [{"right_arm": "wave", **STAND}, WALK]),
         ("a woman runs forward 10 metres, then raises both hands", 10.0, 0,
          [{"locomotion": "run"}, {"left_arm": "raise", "right_arm": "raise", **STAND}]),
         ("a man walks forward about 3 metres and then stops", 3.0, 0, [WALK, STAND]),
         ("a person walks backward 2 metres, then claps", 2.0, 0,
          [{"locomotion": "backwards"}, STAND])]
HELD_OUT = [("a tired man walks forward 3 meters and then waves his left hand", 3.0, 0,
             [WALK, {"left_arm": "wave", **STAND}]),
            ("the woman raises her right hand, then walks forward six metres", 6.0, 1,
             [{"right_arm": "raise", **STAND}, WALK]),
            ("a person jogs forward 8 m, then bows", 8.0, 0, [{"locomotion": "run"}, {}]),
            ("someone walks forward five metres, then stands still", 5.0, 0, [WALK, STAND]),
            ("a person walks backwards about 1.5 metres and then waves both hands", 1.5, 0,
             [{"locomotion": "backwards"}, {"left_arm": "wave", "right_arm": "wave"}])]
SECONDS = 8.0


def lean(m, frames):
    """Mean degrees the head is ahead of the pelvis along the heading over `frames`."""
    p = m.positions()
    ahead = postprocess.ahead_of_pelvis(m, "head", p)[frames]
    up = p[frames, JOINT_INDEX["head"], 2] - p[frames, 0, 2]
    return float(np.degrees(np.arctan2(ahead, up)).mean())


def score(ev, model, requests, seeds):
    err, hits, skate, jerk, bend = [], [], [], [], []
    for text, metres, moving, expect in requests:
        for s in range(seeds):
            m = generate(Request(text=text, seconds=SECONDS, seed=s), model=model)[0]
            fp, P = _periods_frames(text, m.num_frames)
            for p, want in enumerate(expect):
                fr = np.flatnonzero(fp == min(p, P - 1))
                if p == moving:
                    d = m.root_translation[fr[-1], :2] - m.root_translation[fr[0], :2]
                    err.append(abs(np.linalg.norm(d) - metres))
                    bend.append(lean(m, fr[15:]))
                pred = ev.classify([m.slice(int(fr[0]), int(fr[-1]) + 1)])[0]
                hits += [pred[k] == v for k, v in want.items()]
            skate.append(M.skate_ratio(m.resample(TRAIN_FPS)))
            jerk.append(M.physical_metrics(m.resample(TRAIN_FPS))["jitter_m_s3"])
    return np.mean(err), np.mean(hits), np.mean(skate), np.mean(jerk), np.mean(bend), len(err)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=4)
    ap.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    ap.add_argument("--one-period-only", action="store_true",
                    help="implied paths for one-period requests only (the code before)")
    args = ap.parse_args(argv)
    if args.one_period_only:
        implied = compose.implied_path
        compose.implied_path = lambda req, periods: (implied(req, periods)
                                                     if len(periods) == 1 else None)
    ev, model = get_evaluator(), get_model(MODEL_DIR)
    real = [lean(c.motion, np.arange(c.motion.num_frames)) for c in load(args.cache, "test")
            if c.labels["content"] == "walk"]
    print(f"held-out real walks: lean {np.mean(real):.1f} deg ({len(real)} clips)")
    for name, requests in (("asked", ASKED), ("held-out", HELD_OUT)):
        err, hit, skate, jerk, bend, n = score(ev, model, requests, args.seeds)
        print(f"{name:9} distance error {err:.2f} m  per period {hit:.3f}  skate {skate:.4f}  "
              f"jerk {jerk:.0f}  lean {bend:.1f} deg  ({n} clips)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
