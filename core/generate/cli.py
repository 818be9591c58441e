"""`python -m core generate`: text (and parts, paths, edits, keyframes) to motion files.

    python -m core generate --text "a person walks forward, then waves" --out walk.npz
        [--part left_arm="waves the left hand" ...] [--style tired] [--seconds 6] [--fps 30]
        [--seed 0] [--variations 1] [--preset quality|draft] [--guidance G] [--steps N]
        [--trajectory PATH.json] [--edit BASE.npz --edit-parts left_arm,right_arm
        --edit-frames START:END] [--keyframes POSES.npz --keyframe-frames 0,60,119] [--loop]
        [--bvh OUT.bvh]

With --variations K > 1 the outputs are OUT_0.npz ... OUT_{K-1}.npz (and BVH likewise). Every
input is checked before anything is generated; bad input writes nothing.
"""
import sys
from pathlib import Path

from ..errors import MotionError
from ..skeleton import PARTS
from .request import PRESETS


def cli_arguments(parser):
    parser.description = __doc__.split("\n\n")[0]
    parser.add_argument("--text", default="", help="what the character does (may be empty "
                        "when --part is given)")
    parser.add_argument("--part", action="append", default=[], metavar="PART=TEXT",
                        help=f"text for one body part ({', '.join(PARTS)}); repeatable; "
                             "overrides the decomposition's text for that part")
    parser.add_argument("--style", default=None,
                        help="style word (tired, happy, elderly, ...); 'any': the text's, or "
                             "where it says none, any style the data has for it")
    parser.add_argument("--seconds", type=float, default=6.0, help="length (default 6, max 60)")
    parser.add_argument("--fps", type=float, default=30.0, help="output frame rate (default 30)")
    parser.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    parser.add_argument("--variations", type=int, default=1, help="how many motions (default 1)")
    parser.add_argument("--preset", default="quality", choices=("quality", "draft"),
                        help=f"quality: {PRESETS['quality']['steps']} steps; draft: "
                             f"{PRESETS['draft']['steps']} steps (faster)")
    parser.add_argument("--guidance", type=float, default=None, help="text guidance scale")
    parser.add_argument("--steps", type=int, default=None, help="sampler steps")
    parser.add_argument("--trajectory", default=None, metavar="PATH.json",
                        help="pelvis path (contract trajectory JSON)")
    parser.add_argument("--edit", default=None, metavar="BASE.npz",
                        help="regenerate parts of this motion, keep the rest exactly")
    parser.add_argument("--edit-parts", default=None, help="comma-separated parts to regenerate")
    parser.add_argument("--edit-frames", default=None, metavar="START:END",
                        help="half-open frame range of the base to regenerate (default: all)")
    parser.add_argument("--keyframes", default=None, metavar="POSES.npz",
                        help="poses to pass through exactly (a contract .npz, frames in order)")
    parser.add_argument("--keyframe-frames", default=None, metavar="F0,F1,...",
                        help="output frame of each keyframe pose")
    parser.add_argument("--loop", action="store_true", help="last frame continues into the first")
    parser.add_argument("--out", required=True, help="output .npz")
    parser.add_argument("--bvh", default=None, help="also write a BVH file")


def _parts(items):
    out = {}
    for item in items:
        name, sep, text = item.partition("=")
        name = name.strip()
        if not sep:
            raise MotionError(f"--part {item!r}: expected PART=TEXT")
        if name not in PARTS:
            raise MotionError(f"--part: unknown part '{name}' (one of: {', '.join(PARTS)})")
        out[name] = text
    return out


def _outputs(path, k, suffix):
    p = Path(path)
    if p.suffix.lower() != suffix:
        raise MotionError(f"{path}: output must end in {suffix}")
    if k == 1:
        return [p]
    return [p.with_name(f"{p.stem}_{i}{p.suffix}") for i in range(k)]


def build_request(args):
    from ..motion import load_npz
    from ..trajectory import load_trajectory
    from .request import Request
    edit = keyframes = trajectory = None
    if args.trajectory:
        trajectory = load_trajectory(args.trajectory)
    if args.edit:
        base = load_npz(args.edit)
        if not args.edit_parts:
            raise MotionError("--edit needs --edit-parts (comma-separated parts)")
        frames = (0, base.num_frames)
        if args.edit_frames:
            a, sep, b = args.edit_frames.partition(":")
            try:
                frames = (int(a) if a.strip() else 0, int(b) if b.strip() else base.num_frames)
            except ValueError:
                raise MotionError(f"--edit-frames {args.edit_frames!r}: expected START:END") \
                    from None
            if not sep:
                raise MotionError(f"--edit-frames {args.edit_frames!r}: expected START:END")
        edit = {"base": base, "parts": args.edit_parts, "frames": frames}
    elif args.edit_parts or args.edit_frames:
        raise MotionError("--edit-parts / --edit-frames need --edit BASE.npz")
    if args.keyframes:
        if not args.keyframe_frames:
            raise MotionError("--keyframes needs --keyframe-frames")
        keyframes = {"motion": load_npz(args.keyframes), "frames": args.keyframe_frames}
    elif args.keyframe_frames:
        raise MotionError("--keyframe-frames needs --keyframes POSES.npz")
    return Request(text=args.text, parts=_parts(args.part), seconds=args.seconds, fps=args.fps,
                   seed=args.seed, variations=args.variations, trajectory=trajectory, edit=edit,
                   keyframes=keyframes, loop=args.loop, style=args.style,
                   guidance=args.guidance, steps=args.steps, preset=args.preset)


def cli_run(args):
    from ..bvh import write_bvh
    from ..motion import save_npz
    from .pipeline import generate
    request = build_request(args)
    request.validated()                      # every input checked before any output
    outs = _outputs(args.out, request.variations, ".npz")
    bvhs = _outputs(args.bvh, request.variations, ".bvh") if args.bvh else []
    for p in outs + bvhs:
        if not p.parent.is_dir():
            raise MotionError(f"{p}: folder {p.parent} does not exist")

    def progress(frac, message):
        print(f"\r{int(frac * 100):3d}% {message:<40}", end="", file=sys.stderr, flush=True)
    motions = generate(request, progress=progress if sys.stderr.isatty() else None)
    if sys.stderr.isatty():
        print(file=sys.stderr)
    for i, m in enumerate(motions):
        save_npz(m, outs[i])
        if bvhs:
            write_bvh(m, bvhs[i])
        print(f"wrote {outs[i]}" + (f" and {bvhs[i]}" if bvhs else "")
              + f" ({m.num_frames} frames at {m.fps:g} fps, seed {m.meta['seed']}"
              + _started_from(m.meta.get("memory")) + ")")
    return 0


def _started_from(said):
    """Which of the bank's clips the motion started from (core.generate.memory), if any."""
    if not said:
        return ""
    clip = lambda d: d["file"] + (" mirrored" if d["mirrored"] else "")  # noqa: E731
    arms = said.get("arms")
    return f"; started from {clip(said)}" + (
        f" with the {' and '.join(a.replace('_', ' ') for a in arms['parts'])} of "
        f"{clip(arms)}" if arms else "")
