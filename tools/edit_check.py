"""Regional arm edits of held-out real clips, scored on the edited frames by the evaluators.

    .venv/bin/python tools/edit_check.py [--model DIR] [--cache DIR] [--guidance G ...]
        [--draft S ...]

The bench has two edit tasks on one walk, classified over the whole clip; this is a wider
held-out set for the question "is the edited arm doing what the text says?": 5 arm edits
(wave / raise, left / right / both) of frames 30-150 of 4 test-split clips (walk, run, turn,
another walk) made 6 s long at 30 fps, one seed per clip; `--second-set`: other clips of the
same contents, frames 45-165 and other seeds, to check on edits a setting was not chosen on.
Prints the part accuracy of the edited range alone and of the whole clip, and the seam
acceleration against the base's (as the bench's edit columns), per guidance scale (default:
the Request's) and per draft strength (core.generate.pipeline.EDIT_DRAFT_STRENGTH; 1 = no
draft, denoised from pure noise).
"""
import argparse
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import metrics as M  # noqa: E402
from core.bench import score_recognition  # noqa: E402
from core.dataset import load  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402
from core.generate import Request, generate, pipeline  # noqa: E402
from core.generate.retrieval import loop_to_length  # noqa: E402
from core.generate.sampler import MODEL_DIR, get_model  # noqa: E402
from core.paths import DEFAULT_CACHE  # noqa: E402

BASES = ("walk", "run", "walk-turn-left", "walk")
FRAMES = (30, 150)
EDITS = [
    ("waves the left hand", ["left_arm"], {"left_arm": "wave"}),
    ("waves the right hand", ["right_arm"], {"right_arm": "wave"}),
    ("raises both hands", ["left_arm", "right_arm"], {"left_arm": "raise", "right_arm": "raise"}),
    ("raises the right hand", ["right_arm"], {"right_arm": "raise"}),
    ("raises the left hand", ["left_arm"], {"left_arm": "raise"}),
]


SECOND = {"offset": 5, "frames": (45, 165), "seed": 10}    # --second-set


def bases(clips, offset=0):
    out = []
    for content in BASES:
        same = [c for c in clips if c.labels["content"] == content and not c.labels["mirrored"]]
        out.append(loop_to_length(same[(len(out) + offset) % len(same)].motion.resample(30.0),
                                  180))
    return out


def score(ev, model, clips, guidance=None, offset=0, frames=FRAMES, seed=0):
    inside, whole, tasks, seams = [], [], [], []
    a, b = frames
    for k, base in enumerate(bases(clips, offset)):
        for text, parts, expect in EDITS:
            req = Request(text=text, edit={"base": base, "parts": parts, "frames": [a, b]},
                          seed=seed + k, guidance=guidance)
            m = generate(req, model=model)[0]
            inside.append(m.slice(a, b))
            seams.append(M.edit_metrics(base, m, parts, [a, b])["seam_ratio"])
            whole.append(m)
            tasks.append({"kind": "edit", "expect": expect})
    return (score_recognition(ev, inside, tasks)["part_acc"],
            score_recognition(ev, whole, tasks)["part_acc"], sum(seams) / len(seams))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=str(MODEL_DIR), help="a trained generator folder")
    ap.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    ap.add_argument("--guidance", type=float, nargs="+", default=[None])
    ap.add_argument("--draft", type=float, nargs="+", default=[pipeline.EDIT_DRAFT_STRENGTH])
    ap.add_argument("--second-set", action="store_true", help="the second set of edits")
    args = ap.parse_args(argv)
    setting = SECOND if args.second_set else {}
    ev, model, clips = get_evaluator(), get_model(args.model), load(args.cache, "test")
    for s in args.draft:
        pipeline.EDIT_DRAFT_STRENGTH = s
        for g in args.guidance:
            inside, whole, seam = score(ev, model, clips, g, **setting)
            print(f"{len(BASES) * len(EDITS)} edits, guidance {g or 'default'}, draft {s}: "
                  f"part accuracy on the edited frames {inside:.3f}, over the whole clip "
                  f"{whole:.3f}; seam acceleration {seam:.2f}x the base's")


if __name__ == "__main__":
    main()
