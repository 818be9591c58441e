"""Expected parts of a decomposition: check one, score a set (`python -m core.text.expect FILE`).

An expectation is the periods in time order; per period the parts that must move ("active":
not the idle text), those that must stay idle, and words a part's text must ("has") or must
not ("lacks") contain:

    {"text": "a man walks to the table and bows",
     "periods": [{"active": ["legs", "tr"]},
                 {"active": ["t"], "idle": ["legs", "tr"], "has": {"t": ["bow"]}}]}

Parts: h t la ra ll rl tr (or the full names), and the groups arms and legs. Parts a period
does not name are not checked. The tables of tests/test_decompose_parts.py and the held-out set
(tests/data/decompose_heldout_16.json) are read this way.
"""
import json
import sys

from ..errors import MotionError
from ..skeleton import PARTS
from . import vocabulary as V

NAMES = {"h": ("head",), "t": ("torso",), "la": ("left_arm",), "ra": ("right_arm",),
         "ll": ("left_leg",), "rl": ("right_leg",), "tr": ("trajectory",),
         "arms": ("left_arm", "right_arm"), "legs": ("left_leg", "right_leg")}
NAMES.update({p: (p,) for p in PARTS})
KEYS = ("active", "idle", "has", "lacks")


def parts_of(name):
    if name not in NAMES:
        raise MotionError(f"expect: unknown part {name!r} (parts: {', '.join(NAMES)})")
    return NAMES[name]


def check(d, periods):
    """The ways decomposition d misses the expected periods: a list of one-line strings, empty
    when it meets them all."""
    got = d["periods"]
    if len(got) != len(periods):
        return [f"{len(got)} periods, expected {len(periods)}: "
                f"{[p['text'] for p in got]}"]
    out = []
    for k, (period, spec) in enumerate(zip(got, periods)):
        extra = sorted(set(spec) - set(KEYS))
        if extra:
            raise MotionError(f"expect: unknown key {extra[0]!r} (keys: {', '.join(KEYS)})")
        parts = period["parts"]
        for name in spec.get("active", ()):
            for p in parts_of(name):
                if parts[p] == V.IDLE[p]:
                    out.append(f"period {k}: {p} is idle, expected it to move")
        for name in spec.get("idle", ()):
            for p in parts_of(name):
                if parts[p] != V.IDLE[p]:
                    out.append(f"period {k}: {p} {parts[p]!r}, expected idle")
        for key, want in (("has", True), ("lacks", False)):
            for name, words in spec.get(key, {}).items():
                for p in parts_of(name):
                    for w in words:
                        if (w in parts[p]) != want:
                            out.append(f"period {k}: {p} {parts[p]!r} "
                                       f"{'lacks' if want else 'contains'} {w!r}")
    return out


def load(path):
    """The cases of an expectation file ({"cases": [{"text", "periods"}, ...]})."""
    try:
        with open(path, encoding="utf-8") as f:
            cases = json.load(f)["cases"]
    except (OSError, ValueError, KeyError, TypeError) as e:
        raise MotionError(f"expect: cannot read cases from {path}: {e}") from None
    return cases


def score(cases, decompose=None):
    """(number right, [(text, failures)] of the misses) of a list of cases."""
    if decompose is None:
        from .parser import decompose
    misses = []
    for case in cases:
        failures = check(decompose(case["text"]), case["periods"])
        if failures:
            misses.append((case["text"], failures))
    return len(cases) - len(misses), misses


def main(argv=None):
    import argparse
    ap = argparse.ArgumentParser(description="Score the rule decomposer on expected parts.")
    ap.add_argument("file", help="JSON with {\"cases\": [...]}, e.g. "
                                 "tests/data/decompose_heldout_16.json")
    ap.add_argument("-v", "--verbose", action="store_true", help="print each miss")
    args = ap.parse_args(argv)
    try:
        cases = load(args.file)
        right, misses = score(cases)
    except MotionError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    if args.verbose:
        for text, failures in misses:
            print(f"MISS {text!r}")
            for f in failures:
                print(f"     {f}")
    print(f"{right}/{len(cases)} = {100.0 * right / len(cases):.1f} % right")
    return 0


if __name__ == "__main__":
    sys.exit(main())
