"""Part texts of one arm that name no side: is it that arm that moves?

    .venv/bin/python tools/side_check.py [--seeds 6]

Seven part-only requests of 4 s whose arm text names no side ("waves", "lifts the arm up
high", five for the left arm, two for the right), at seeds 0..: the share of clips whose asked
arm the evaluator reads as the asked action, and the share whose other arm it reads as idle.
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core.evaluate import get_evaluator  # noqa: E402
from core.generate import Request, generate  # noqa: E402

CASES = [("left_arm", "waves", "wave"), ("left_arm", "lifts the arm up high", "raise"),
         ("left_arm", "raises the hand", "raise"),
         ("left_arm", "waves the hand above the head", "wave"),
         ("left_arm", "puts the hand up", "raise"), ("right_arm", "waves", "wave"),
         ("right_arm", "lifts the arm up high", "raise")]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=6)
    args = ap.parse_args(argv)
    ev = get_evaluator()
    asked, idle = [], []
    for part, text, want in CASES:
        other = "right_arm" if part == "left_arm" else "left_arm"
        ms = [generate(Request(parts={part: text}, seconds=4.0, seed=s))[0]
              for s in range(args.seeds)]
        read = ev.classify(ms)
        asked += [r[part] == want for r in read]
        idle += [r[other] == "idle" for r in read]
        print(f"{part} '{text}': {[r[part] for r in read]}, other arm {[r[other] for r in read]}")
    print(f"asked arm read as asked {np.mean(asked):.3f}, other arm idle {np.mean(idle):.3f} "
          f"({len(asked)} clips)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
