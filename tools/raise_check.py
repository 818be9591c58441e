"""Long standing raises: read as raises, once, with the other arm still?

    .venv/bin/python tools/raise_check.py [--seeds 8] [--plain]

"a person raises the left / right hand" at 4, 6 and 8 s and "a person raises both hands" at
8 s, seeds 0.., and six held-out wordings at 5 to 10 s (written this session, before the
edit that lowers the arm was scored on them; a two-period split was scored on them first):
per group, the share of clips whose raising arm the evaluator reads as "raise", the share
whose other arm it reads as idle, and the raises per clip (the wrist rising above its
shoulder). --plain: as one period, without core.generate.compose.raising_arms (the code
before the eleventh session).
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core.evaluate import get_evaluator  # noqa: E402
from core.generate import Request, compose, generate  # noqa: E402
from core.generate.sampler import MODEL_DIR, get_model  # noqa: E402
from core.skeleton import JOINT_INDEX  # noqa: E402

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
    args = ap.parse_args(argv)
    if args.plain:
        compose.RAISE_SECONDS = float("inf")
    ev, model = get_evaluator(), get_model(MODEL_DIR)
    groups = [(f"{int(s)} s", [r for r in ASKED if r[2] == s]) for s in (4.0, 6.0, 8.0)]
    for name, requests in groups + [("held-out wordings", HELD_OUT)]:
        read, still, count, n = score(ev, model, requests, args.seeds)
        print(f"{name:18} read as raise {read:.3f}  other arm idle {still:.3f}  "
              f"raises per clip {count:.2f}  ({n} clips)", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
