"""Long standing raises: read as raises, once, with the other arm still? And raises on walks
and runs: lowered into a swing as wide as the other arm's, and opposite to it?

    .venv/bin/python tools/raise_check.py [--seeds 8] [--plain]
    .venv/bin/python tools/raise_check.py --walking [--seeds 6] [--network-swing]

"a person raises the left / right hand" at 4, 6 and 8 s and "a person raises both hands" at
8 s, seeds 0.., and six held-out wordings at 5 to 10 s (written this session, before the
edit that lowers the arm was scored on them; a two-period split was scored on them first):
per group, the share of clips whose raising arm the evaluator reads as "raise", the share
whose other arm it reads as idle, and the raises per clip (the wrist rising above its
shoulder). --plain: as one period, without core.generate.compose.raising_arms (the code
before the eleventh session).

--walking: raises on walks and runs, 8 s (WALKING: five looked at while making the swing; and
WALKING_HELD_OUT, written before it was scored), the same reading (the legs' reading as the
gait beside it), and the lowered arm's swing after 3.5 s against the other arm's: the ratio of
their wrists' forward ranges (5th to 95th percentile of the wrist's offset from the pelvis
along the heading) and the correlation of those offsets (-1: opposite, as a walk's arms).
Plain walks and runs give the same two figures for both arms (the reference); so do the
held-out real walks and runs, and those with their left arm replaced by the right one's
mirrored swing (postprocess.mirrored_swing) from 2 s on, with its joints' mean angle from
the real left arm's.
--network-swing: the lowered arm's swing made by the network over the rest of the clip (the
code before the fourteenth session: no postprocess.mirrored_swing).
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import quat as Q  # noqa: E402
from core.dataset import load  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402
from core.generate import Request, compose, generate  # noqa: E402
from core.generate import postprocess  # noqa: E402
from core.generate.sampler import MODEL_DIR, get_model  # noqa: E402
from core.paths import DEFAULT_CACHE  # noqa: E402
from core.skeleton import JOINT_INDEX, PART_INDICES  # noqa: E402

# (text, raising side or "both", seconds)
ASKED = [(f"a person raises the {side} hand", side, s)
         for s in (4.0, 6.0, 8.0) for side in ("left", "right")]
ASKED.append(("a person raises both hands", "both", 8.0))
HELD_OUT = [("a person lifts the left arm up high", "left", 6.0),
            ("someone raises their right hand slowly", "right", 7.0),
            ("a tired man raises both hands", "both", 5.0),
            ("the woman puts her left hand up", "left", 6.0),
            ("a happy person raises the right arm above the head", "right", 8.0),
            ("an old man raises his left hand", "left", 10.0)]

# (text, raising side, gait the legs must read as)
WALKING = [("a person walks forward and raises the left hand", "left", "walk"),
           ("a person walks forward and raises the right hand", "right", "walk"),
           ("a man runs forward and raises his right hand", "right", "run"),
           ("a woman walks and raises the left arm", "left", "walk"),
           ("a tired person walks and raises the right hand", "right", "walk")]
WALKING_HELD_OUT = [("someone walks ahead and lifts the right hand", "right", "walk"),
                    ("an old man walks forward raising his left hand", "left", "walk"),
                    ("a girl runs and puts her left hand up", "left", "run"),
                    ("a happy person walks and raises the right arm", "right", "walk"),
                    ("the man walks slowly and raises his left hand", "left", "walk")]
PLAIN_GAITS = [("a person walks forward", "walk"), ("a man runs forward", "run")]
SWING_FROM = 3.5                     # seconds: after the lowering
ARM = list(PART_INDICES["left_arm"])


def swing(m, side):
    """(ratio of the side's wrist's forward range to the other's, correlation) after
    SWING_FROM seconds."""
    other = "right" if side == "left" else "left"
    a = int(SWING_FROM * m.fps)
    f, g = (postprocess.ahead_of_pelvis(m, f"{s}_wrist")[a:] for s in (side, other))
    width = lambda v: np.percentile(v, 95) - np.percentile(v, 5)  # noqa: E731
    return width(f) / width(g), float(np.corrcoef(f, g)[0, 1])


def score_walking(ev, model, requests, seeds):
    read, still, legs, ratio, corr = [], [], [], [], []
    for text, side, gait in requests:
        ms = [generate(Request(text=text, seconds=8.0, seed=s), model=model)[0]
              for s in range(seeds)]
        other = "right" if side == "left" else "left"
        for m, p in zip(ms, ev.classify(ms)):
            read.append(p[f"{side}_arm"] == "raise")
            still.append(p[f"{other}_arm"] == "idle")
            legs.append(p["locomotion"] == gait)
            r, c = swing(m, side)
            ratio.append(r)
            corr.append(c)
    return [np.mean(v) for v in (read, still, legs, ratio, corr)] + [len(read)]


def walking(ev, model, seeds, cache):
    for name, requests in (("raises on gaits", WALKING), ("held-out wordings", WALKING_HELD_OUT)):
        read, still, legs, ratio, corr, n = score_walking(ev, model, requests, seeds)
        print(f"{name:18} read as raise {read:.3f}  other arm idle {still:.3f}  legs read as "
              f"the gait {legs:.3f}  swing width x{ratio:.2f} of the other arm's, "
              f"correlation {corr:+.2f}  ({n} clips)", flush=True)
    rs, cs = [], []
    for text, _ in PLAIN_GAITS:
        for s in range(seeds):
            r, c = swing(generate(Request(text=text, seconds=8.0, seed=s), model=model)[0],
                         "left")
            rs.append(r)
            cs.append(c)
    print(f"{'plain walks, runs':18} left wrist's swing width x{np.mean(rs):.2f} of the "
          f"right's, correlation {np.mean(cs):+.2f}  ({len(rs)} clips)", flush=True)
    real = [c.motion for c in load(cache, "test")
            if c.labels["content"] in ("walk", "run", "dash") and c.motion.seconds >= 5.0]
    own, made, off = [], [], []
    for m in real:
        own.append(swing(m, "left"))
        start = int(2.0 * m.fps)
        out = postprocess.mirrored_swing(m, "left_arm", start)
        if out is not None:
            made.append(swing(out, "left"))
            off.append(np.degrees(Q.angle_between(out.rotations[start:, ARM],
                                                  m.rotations[start:, ARM])).mean())
    (w0, c0), (w1, c1) = np.mean(own, 0), np.mean(made, 0)
    print(f"{'real walks, runs':18} left wrist's swing width x{w0:.2f} of the right's, "
          f"correlation {c0:+.2f}; with the left arm the right's mirrored from 2 s: x{w1:.2f}, "
          f"{c1:+.2f}, its joints {np.mean(off):.1f} deg from the real left arm's "
          f"({len(made)} of {len(real)} held-out clips)", flush=True)


def raises(m, side):
    pos = m.positions()
    up = pos[:, JOINT_INDEX[f"{side}_wrist"], 2] > pos[:, JOINT_INDEX[f"{side}_shoulder"], 2]
    return int(up[0]) + int(np.sum(up[1:] & ~up[:-1]))


def score(ev, model, requests, seeds):
    read, still, count = [], [], []
    for text, side, seconds in requests:
        ms = [generate(Request(text=text, seconds=seconds, seed=s), model=model)[0]
              for s in range(seeds)]
        sides = ("left", "right") if side == "both" else (side,)
        other = [] if side == "both" else ["right" if side == "left" else "left"]
        for m, p in zip(ms, ev.classify(ms)):
            read.append(all(p[f"{s}_arm"] == "raise" for s in sides))
            still += [p[f"{o}_arm"] == "idle" for o in other]
            count.append(np.mean([raises(m, s) for s in sides]))
    return np.mean(read), np.mean(still), np.mean(count), len(read)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=8)
    ap.add_argument("--plain", action="store_true", help="one period, the arm not lowered")
    ap.add_argument("--walking", action="store_true", help="raises on walks and runs")
    ap.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    ap.add_argument("--network-swing", action="store_true",
                    help="with --walking: the lowered arm's swing made by the network")
    args = ap.parse_args(argv)
    if args.plain:
        compose.RAISE_SECONDS = float("inf")
    if args.network_swing:
        postprocess.mirrored_swing = lambda motion, arm, start: None
    ev, model = get_evaluator(), get_model(MODEL_DIR)
    if args.walking:
        walking(ev, model, args.seeds, args.cache)
        return 0
    groups = [(f"{int(s)} s", [r for r in ASKED if r[2] == s]) for s in (4.0, 6.0, 8.0)]
    for name, requests in groups + [("held-out wordings", HELD_OUT)]:
        read, still, count, n = score(ev, model, requests, args.seeds)
        print(f"{name:18} read as raise {read:.3f}  other arm idle {still:.3f}  "
              f"raises per clip {count:.2f}  ({n} clips)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
