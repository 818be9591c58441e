"""Recognition on wordings the bench does not use: other verbs, subjects, sides, turns said as
nouns, part texts in the user's own words (a pronoun, a bare verb, the other side's word in a
part's field), at two lengths and two seeds.

    .venv/bin/python tools/phrasing_check.py [--generator MODULE:FUNCTION] [--seeds 2]
        [--file SET.json ...]

--file scores a set written elsewhere instead of the lists below: a JSON list of {"text": ...,
"expect": {...}} and {"parts": {...}, "text": "" or a text, "expect": {...}} objects
(tests/data/phrasings_*.json: written by a helper who had not read the vocabulary).

Prints each miss (what the evaluator read against what the words ask) and the share of
expectations met per group, pooled as the bench pools them (BENCHMARKS.md). The bench's own
suite prompts are checked by `make bench` and tools/suite_seeds.py; these are not in it.
"""
import argparse
import json
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import bench  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402

TEXTS = [   # (text, what the evaluator should read)
    ("a man ambles forward", {"locomotion": "walk"}),
    ("someone paces ahead at a normal speed", {"locomotion": "walk"}),
    ("a woman dashes forward", {"locomotion": "run"}),
    ("the character runs quickly ahead", {"locomotion": "run"}),
    ("he retreats backwards", {"locomotion": "backwards"}),
    ("a person steps sideways to the right", {"locomotion": "sideways"}),
    ("a man heads forward and veers to the left", {"locomotion": "turn-left"}),
    ("someone walks and then turns to the right", {"locomotion": "turn-right"}),
    ("a person bends forward at the waist", {"torso": "bow"}),
    ("she bows deeply", {"torso": "bow"}),
    ("a man waves hello with his right hand", {"right_arm": "wave", "left_arm": "idle"}),
    ("a kid waves with the left arm", {"left_arm": "wave", "right_arm": "idle"}),
    ("she waves with both arms", {"left_arm": "wave", "right_arm": "wave"}),
    ("a person puts the right hand up", {"right_arm": "raise", "left_arm": "idle"}),
    ("he raises his left hand in the air", {"left_arm": "raise", "right_arm": "idle"}),
    ("a person lifts both arms over the head", {"left_arm": "raise", "right_arm": "raise"}),
    ("she throws her hands up in the air", {"left_arm": "raise", "right_arm": "raise"}),
    ("a person jogs while waving the right hand", {"locomotion": "run", "right_arm": "wave"}),
    ("someone strolls forward with the left hand raised",
     {"locomotion": "walk", "left_arm": "raise"}),
    ("a man walks ahead waving his left hand",
     {"locomotion": "walk", "left_arm": "wave", "right_arm": "idle"}),
    ("a tired man walks forward slowly", {"locomotion": "walk", "style": "tired"}),
    ("an elderly woman walks forward", {"locomotion": "walk", "style": "elderly"}),
    ("a cheerful person walks forward", {"locomotion": "walk", "style": "happy"}),
    ("a happy person waves the right hand", {"right_arm": "wave", "style": "happy"}),
    ("an old man bows", {"torso": "bow", "style": "elderly"}),
    ("A PERSON WALKS FORWARD.", {"locomotion": "walk"}),
    ("walking forward", {"locomotion": "walk"}),
    ("wave right hand", {"right_arm": "wave", "left_arm": "idle"}),
]
PARTS = [   # (part texts, what the evaluator should read); with no text and with a walk's
    ({"left_arm": "wave"}, {"left_arm": "wave", "right_arm": "idle"}),
    ({"right_arm": "raise it above the head"}, {"right_arm": "raise", "left_arm": "idle"}),
    ({"left_arm": "raises the right hand"}, {"left_arm": "raise", "right_arm": "idle"}),
    ({"left_arm": "waving", "trajectory": "goes forward"}, {"left_arm": "wave"}),
    ({"left_leg": "walk", "right_leg": "walk", "right_arm": "waves hello"},
     {"right_arm": "wave", "locomotion": "walk"}),
    ({"trajectory": "runs forward"}, {"locomotion": "run"}),
    ({"left_arm": "lifted up high", "right_arm": "lifted up high"},
     {"left_arm": "raise", "right_arm": "raise"}),
]


def _from_files(paths):
    """Each set's texts at 4 s and 7 s, its part texts at the bench's 6 s, as given."""
    groups = {"texts": [], "part texts": []}
    for path in paths:
        for i, item in enumerate(json.loads(Path(path).read_text())):
            if "parts" in item:
                groups["part texts"].append(dict(bench._t(f"p{i}", "parts", item.get("text", ""),
                                                          item["expect"]), parts=item["parts"]))
            else:
                groups["texts"] += [bench._t(f"t{i}", "texts", item["text"], item["expect"],
                                             seconds=s) for s in (4.0, 7.0)]
    return groups


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--generator", default="core.generate.adapters:diffusion")
    ap.add_argument("--seeds", type=int, default=2)
    ap.add_argument("--file", action="append", default=[],
                    help="a JSON set of texts and part texts to score instead")
    args = ap.parse_args(argv)
    gen, ev = bench.load_generator(args.generator), get_evaluator()
    groups = _from_files(args.file) if args.file else {
        "texts": [bench._t(f"t{i}", "texts", t, e, seconds=s)
                  for i, (t, e) in enumerate(TEXTS) for s in (4.0, 7.0)],
        "part texts": [dict(bench._t(f"p{i}", "parts", text, e), parts=p)
                       for i, (p, e) in enumerate(PARTS)
                       for text in ("", "a person walks forward")
                       if not (text and "locomotion" in e)]}
    line = []
    for name, tasks in groups.items():
        hits = []
        for seed in range(args.seeds):
            ms = [gen(t, seed) for t in tasks]
            for t, p in zip(tasks, ev.classify(ms)):
                miss = {k: f"{p.get(k)} (not {v})" for k, v in t["expect"].items()
                        if p.get(k) != v}
                hits += [p.get(k) == v for k, v in t["expect"].items()]
                if miss:
                    said = t["text"] or t["parts"]
                    print(f"seed {seed}, {t['seconds']:g} s: {said!r} "
                          f"{t.get('parts') if t['text'] and t.get('parts') else ''}: {miss}")
        line.append(f"{name} {np.mean(hits):.3f} ({len(hits)})")
    print(f"{getattr(gen, 'name', args.generator)}, {args.seeds} seeds: {'  '.join(line)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
