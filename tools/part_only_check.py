"""Part-only requests (no global text) scored by the evaluators, at several guidance scales.

    .venv/bin/python tools/part_only_check.py [--guidance 2.5 4] [--model DIR]
        [--second-set | --mixed-arms | --mixed-arms-other] [--seeds 3]

A held-out set written for the question "does a higher guidance help requests that carry
only part texts?" (the bench's per-part row has two tasks); 10 requests x 3 seeds, 6 s each.
Prints the part accuracy per scale and per evaluator head. --second-set: ten other requests in
other words, written before the seventh session's composition change was scored on them (the
first set had been looked at while making it). --mixed-arms: five requests no training sample
shows (two arms told different actions, with and without a walk; a walk or run with one arm
told to hang), for the composites of `--arm-mix` and the arms generated afterwards
(core.generate.compose.later_arms); --mixed-arms-other: five more in other words, written
before that composition was scored on them.
"""
import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core.bench import score_recognition  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402
from core.generate import Request, generate  # noqa: E402
from core.generate.sampler import MODEL_DIR, get_model  # noqa: E402

CASES = [
    ({"left_arm": "waves the left hand"}, {"left_arm": "wave", "right_arm": "idle"}),
    ({"right_arm": "raises the right hand"}, {"right_arm": "raise", "left_arm": "idle"}),
    ({"left_arm": "raises the left hand", "right_arm": "raises the right hand"},
     {"left_arm": "raise", "right_arm": "raise"}),
    ({"right_arm": "waves the right hand", "left_arm": "waves the left hand"},
     {"left_arm": "wave", "right_arm": "wave"}),
    ({"left_leg": "walks forward", "right_leg": "walks forward", "trajectory": "moves forward",
      "left_arm": "waves the left hand"}, {"locomotion": "walk", "left_arm": "wave"}),
    ({"left_leg": "runs", "right_leg": "runs", "trajectory": "moves forward quickly"},
     {"locomotion": "run"}),
    ({"left_leg": "stands still", "right_leg": "stands still", "right_arm": "waves the right hand",
      "left_arm": "hangs relaxed at the side"}, {"right_arm": "wave", "left_arm": "idle",
                                                  "locomotion": "stand"}),
    ({"torso": "bows forward"}, {"torso": "bow"}),
    ({"left_leg": "walks forward", "right_leg": "walks forward", "trajectory": "moves forward",
      "right_arm": "raises the right hand"}, {"locomotion": "walk", "right_arm": "raise"}),
    ({"left_arm": "raises the left hand", "left_leg": "stands still", "right_leg": "stands still"},
     {"left_arm": "raise", "right_arm": "idle", "locomotion": "stand"}),
]

SECOND = [
    ({"right_arm": "lifts the right arm up high"}, {"right_arm": "raise", "left_arm": "idle"}),
    ({"left_arm": "waves hello with the left hand", "left_leg": "strolls forward",
      "right_leg": "strolls forward"}, {"locomotion": "walk", "left_arm": "wave"}),
    ({"left_leg": "jogs forward", "right_leg": "jogs forward"}, {"locomotion": "run"}),
    ({"left_arm": "lifts the left arm", "right_arm": "lifts the right arm"},
     {"left_arm": "raise", "right_arm": "raise"}),
    ({"right_arm": "waves the right hand", "trajectory": "moves forward"},
     {"right_arm": "wave", "locomotion": "walk"}),
    ({"torso": "leans forward in a bow"}, {"torso": "bow"}),
    ({"left_leg": "walks backward", "right_leg": "walks backward", "trajectory": "moves backward"},
     {"locomotion": "backwards"}),
    ({"right_arm": "waves the right hand", "left_arm": "raises the left hand"},
     {"left_arm": "raise", "right_arm": "wave"}),
    ({"left_leg": "runs forward", "right_leg": "runs forward", "left_arm": "waves the left hand"},
     {"locomotion": "run", "left_arm": "wave"}),
    ({"head": "nods", "right_arm": "raises the right hand", "left_leg": "stands still",
      "right_leg": "stands still"}, {"right_arm": "raise", "locomotion": "stand"}),
]

MIXED = [
    ({"left_arm": "waves the left hand", "right_arm": "raises the right hand"},
     {"left_arm": "wave", "right_arm": "raise"}),
    ({"right_arm": "waves the right hand", "left_arm": "raises the left hand"},
     {"left_arm": "raise", "right_arm": "wave"}),
    ({"right_arm": "raises the right hand", "left_arm": "hangs relaxed at the side",
      "left_leg": "walks forward", "right_leg": "walks forward"},
     {"right_arm": "raise", "left_arm": "idle", "locomotion": "walk"}),
    ({"left_arm": "waves the left hand", "right_arm": "hangs relaxed at the side",
      "left_leg": "runs forward", "right_leg": "runs forward"},
     {"left_arm": "wave", "right_arm": "idle", "locomotion": "run"}),
    ({"left_arm": "raises the left hand", "right_arm": "waves the right hand",
      "left_leg": "walks forward", "right_leg": "walks forward"},
     {"left_arm": "raise", "right_arm": "wave", "locomotion": "walk"}),
]

# Mixed arms in other words, written before the two-pass composition was scored on them
# (tenth session): the set above was looked at while making it.
MIXED_OTHER = [
    ({"left_arm": "lifts the left arm up high", "right_arm": "waves hello with the right hand"},
     {"left_arm": "raise", "right_arm": "wave"}),
    ({"right_arm": "waves the right hand", "left_arm": "keeps the left arm down",
      "left_leg": "strolls forward", "right_leg": "strolls forward"},
     {"right_arm": "wave", "left_arm": "idle", "locomotion": "walk"}),
    ({"left_arm": "raises the left hand", "right_arm": "hangs relaxed at the side",
      "left_leg": "jogs forward", "right_leg": "jogs forward"},
     {"left_arm": "raise", "right_arm": "idle", "locomotion": "run"}),
    ({"right_arm": "raises the right hand", "left_arm": "waves the left hand",
      "trajectory": "moves forward"},
     {"left_arm": "wave", "right_arm": "raise", "locomotion": "walk"}),
    ({"left_arm": "waves the left hand", "right_arm": "lifts the right arm",
      "left_leg": "stands still", "right_leg": "stands still"},
     {"left_arm": "wave", "right_arm": "raise", "locomotion": "stand"}),
]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--guidance", type=float, nargs="+", default=[2.5, 4.0])
    ap.add_argument("--model", default=str(MODEL_DIR), help="a trained generator folder")
    which = ap.add_mutually_exclusive_group()
    which.add_argument("--second-set", action="store_true", help="the second held-out set")
    which.add_argument("--mixed-arms", action="store_true", help="the mixed-arms set")
    which.add_argument("--mixed-arms-other", action="store_true",
                       help="the mixed-arms set in other words")
    ap.add_argument("--seeds", type=int, default=3, help="seeds 0..N-1 per request")
    args = ap.parse_args(argv)
    ev = get_evaluator()
    model = get_model(args.model)
    cases = (SECOND if args.second_set else MIXED if args.mixed_arms
             else MIXED_OTHER if args.mixed_arms_other else CASES)
    for g in args.guidance:
        print(g, score(ev, g, model, cases, args.seeds))


def score(ev, g, model=None, cases=CASES, seeds=3):
    motions, tasks = [], []
    for parts, expect in cases:
        for seed in range(seeds):
            motions.append(generate(Request(parts=parts, seconds=6.0, seed=seed, guidance=g),
                                    model=model)[0])
            tasks.append({"kind": "per-part", "expect": expect})
    r = score_recognition(ev, motions, tasks)
    heads = {k[4:]: round(v, 2) for k, v in r.items() if k.startswith("acc_")}
    return f"part accuracy {r['part_acc']:.3f}  {heads}"


if __name__ == "__main__":
    main()
