"""Walks backward and sideways in words the bench does not use, with and without the path
their words imply (core.generate.compose.implied_path), scored by the evaluators.

    .venv/bin/python tools/direction_check.py [--seeds 3]

Prints, per request, what the evaluator reads (content, locomotion) at each seed, free and with
the implied path, and for each the share read as the asked content. Written before the
implied path was scored on it (BENCHMARKS.md, tenth session).
"""
import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core.evaluate import get_evaluator  # noqa: E402
from core.generate import Request, compose, generate  # noqa: E402

REQUESTS = [
    ("a man sidesteps to the left", "walk-left"),
    ("someone shuffles sideways to the right", "walk-right"),
    ("a woman steps backwards slowly", "walk-back"),
    ("the person walks backward happily", "walk-back"),
    ("a tired man walks sideways to the right", "walk-right"),
    ("a person takes a few steps sideways to the left", "walk-left"),
]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=3)
    args = ap.parse_args(argv)
    ev = get_evaluator()
    implied = compose.implied_path
    hits = {"free": [], "implied path": []}
    try:
        for text, want in REQUESTS:
            for mode in hits:
                compose.implied_path = implied if mode != "free" else (lambda *a: None)
                ms = [generate(Request(text=text, seconds=6.0, seed=s))[0]
                      for s in range(args.seeds)]
                read = [(p["content"], p["locomotion"]) for p in ev.classify(ms)]
                hits[mode] += [c == want for c, _ in read]
                print(f"{text:48} {mode:13} {read}", flush=True)
    finally:
        compose.implied_path = implied
    for mode, h in hits.items():
        print(f"{mode}: read as the asked content {sum(h)} of {len(h)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
