"""`make demo`: the generator's main jobs as a batch, rendered headless (python -m core batch).

    python tools/demo.py [--data DIR] [--out out/demo] [--size 480x360] [--only NAME]
        [--workers N] [--force]

Writes --out/jobs.json (a jobs file to copy), its inputs (--out/inputs/: a real held-out walk
retargeted from the Bandai BVH, an S-shaped path), then runs the batch on it: per job an .npz,
a .bvh, an MP4 (Workbench, camera following the pelvis, ground grid, prompt and seed burned
in), a contact sheet PNG and a .blend in --out/NAME/; --out/index.html (the gallery),
--out/report.json, and --out/overview.png (the top row of every contact sheet). Jobs:
    walk-wave   "a person walks forward while waving the right hand"
    path        "a person walks" along an S-shaped path (drawn on the ground)
    edit        the real walk with only the left arm regenerated ("waves the left hand") over
                frames 40-130; everything else is the clip's, bit for bit
    left-hand   "a person raises the left hand": the character's left is blue, right orange
    tired       "a tired man walks forward slowly", the legs told apart from the arms
    parts-only  part texts and no sentence: the legs walk forward, the left arm waves
    mixed-arms  the same, and the right arm raises (no clip has it: the right arm afterwards)
    from-data   "an old man walks forward": one clip of the data answers it, so it starts
                from a clip of the motion bank (core.generate.memory), noised part way
A second run skips what is done (--force redoes). Exit status as the batch's.
"""
import argparse
import json
import math
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))                                  # the repository's `core`

EDIT_CLIP = ("Bandai-Namco-Research-Motiondataset-2/data/"
             "dataset-2_walk_normal_001.bvh.xz")
# an S-curve 8 m long, walked in 8 s
S_PATH = {"points": [[round(0.8 * math.sin(t / 16 * 2 * math.pi), 4), -8.0 * t / 16]
                     for t in range(17)]}
JOBS = [
    {"name": "walk-wave", "prompt": "a person walks forward while waving the right hand"},
    {"name": "path", "prompt": "a person walks", "seconds": 8, "trajectory": "inputs/path.json"},
    {"name": "edit", "prompt": "waves the left hand", "edit": "inputs/real_walk.npz",
     "edit_parts": "left_arm", "edit_frames": "40:130"},
    {"name": "left-hand", "prompt": "a person raises the left hand", "seconds": 4},
    {"name": "tired", "prompt": "a tired man walks forward slowly",
     "parts": {"left_arm": "swings the left arm a little"}, "seed": 2},
    {"name": "parts-only", "prompt": "", "seconds": 6,
     "parts": {"left_leg": "walks forward", "right_leg": "walks forward",
               "left_arm": "waves the left hand"}},
    {"name": "mixed-arms", "prompt": "", "seconds": 6,
     "parts": {"left_leg": "walks forward", "right_leg": "walks forward",
               "left_arm": "waves the left hand", "right_arm": "raises the right hand"}},
    {"name": "from-data", "prompt": "an old man walks forward", "seconds": 6},
]


def inputs(data, out, names):
    """The files the jobs read: the real clip (retargeted once) and the path."""
    from core.atomic import write_json
    from core.motion import save_npz
    folder = out / "inputs"
    if "edit" in names and not (folder / "real_walk.npz").is_file():
        from core.retarget import retarget_bvh
        clip = retarget_bvh(str(Path(data) / EDIT_CLIP)).slice(0, 180)   # raises if missing
        folder.mkdir(parents=True, exist_ok=True)
        save_npz(clip, folder / "real_walk.npz")
    folder.mkdir(parents=True, exist_ok=True)
    write_json(folder / "path.json", S_PATH)


def main(argv=None):
    from core.paths import DEFAULT_DATA
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=str(DEFAULT_DATA), help="Bandai dataset folder")
    ap.add_argument("--out", default=str(ROOT / "out" / "demo"), help="output folder")
    ap.add_argument("--size", default="480x360", help="render size WxH")
    ap.add_argument("--only", default=None, help="one job: " + ", ".join(j["name"] for j in JOBS))
    ap.add_argument("--workers", type=int, default=1, help="local worker processes")
    ap.add_argument("--force", action="store_true", help="redo jobs that are done")
    args = ap.parse_args(argv)
    out = Path(args.out).resolve()
    jobs = [j for j in JOBS if args.only in (None, j["name"])]
    if not jobs:
        print(f"error: --only {args.only!r}: no such job", file=sys.stderr)
        return 2

    from core.atomic import write_json
    from core.batch.cli import main_with
    from core.errors import MotionError
    try:
        inputs(args.data, out, {j["name"] for j in jobs})
    except (MotionError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    defaults = {"resolution": args.size, "outputs": ["npz", "bvh", "mp4", "png", "blend"]}
    write_json(out / "jobs.json", {"defaults": defaults, "jobs": jobs})
    code = main_with(out / "jobs.json", out, force=args.force, workers=args.workers)
    sheets = [out / j["name"] / f"{j['name']}.png" for j in jobs]
    sheets = [s for s in sheets if s.is_file()]
    if sheets:
        from core.batch.render import SHEET_COLUMNS, SHEET_FRAMES, addon_module, quiet
        with quiet():
            addon_module("preview").overview(sheets, out / "overview.png",
                                             sheet_rows=SHEET_FRAMES // SHEET_COLUMNS)
        print(f"overview: {out / 'overview.png'}")
    return code


if __name__ == "__main__":
    sys.exit(main())
