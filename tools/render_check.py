"""How much FID the generator's network costs on motion that is already right: each of the
bench's held-out clips SDEdited from itself (its own caption) at low noise, and which channels
carry the loss.

    .venv/bin/python tools/render_check.py [--strengths 0.01 0.05 0.2] [--guidance 1.0]
        [--parts] [--model DIR]

Rows: the held-out clips through post-processing alone (no network: the features' round trip,
`pipeline._finish`); then SDEdited at each strength (noise level, 1 = pure noise). With
--parts, at the first strength: the sample with one channel group put back from the clip
(its real values) before post-processing, group by group, so the group whose FID falls most is
where the network's rendering loses what the evaluator reads.
"""
import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import bench  # noqa: E402
from core import metrics as M  # noqa: E402
from core.dataset import load  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402
from core.generate import pipeline as PL  # noqa: E402
from core.generate import representation as R  # noqa: E402
from core.generate.adapters import task_request  # noqa: E402
from core.generate.sampler import MODEL_DIR, get_model  # noqa: E402
from core.paths import DEFAULT_CACHE  # noqa: E402
from core.skeleton import JOINT_INDEX  # noqa: E402

ARM_JOINTS = ("collar", "shoulder", "elbow", "wrist")


def groups():
    """{name: channel indices}: ground, heading, tilt, contacts, each part's joints, and each
    arm joint."""
    out = {"root x, y": np.r_[0:2], "height": np.r_[2:3], "heading": np.r_[3:5],
           "pelvis tilt": np.r_[5:11], "contacts": np.r_[R.CONTACTS]}
    for p in ("torso", "head", "left_arm", "right_arm", "left_leg", "right_leg"):
        ch = R.PART_CHANNELS[p]
        out[p] = ch[(ch >= R.JOINT0) & (ch < R.CONTACTS.start)]
    for side in ("left", "right"):
        for j in ARM_JOINTS:
            out[f"{side} {j}"] = np.r_[R.joint_channels(JOINT_INDEX[f"{side}_{j}"])]
    out["all joint rotations"] = np.r_[R.JOINT0:R.CONTACTS.start]
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--strengths", type=float, nargs="+", default=[0.01, 0.05, 0.2])
    ap.add_argument("--guidance", type=float, default=1.0)
    ap.add_argument("--parts", action="store_true", help="put channel groups back, one by one")
    ap.add_argument("--model", default=str(MODEL_DIR))
    ap.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    args = ap.parse_args(argv)
    ev, model = get_evaluator(), get_model(args.model)
    reference = ev.embed([c.motion for c in load(args.cache, "val")])
    caps = bench.caption_tasks(load(args.cache, "test"))

    def fid(motions):
        return M.fid(ev.embed(motions), reference)

    grabbed = {}
    finish = PL._finish

    def grab(x, *rest):                      # the features before post-processing
        grabbed["x"], grabbed["rest"] = x.copy(), rest
        return finish(x, *rest)

    print(f"{len(caps)} held-out clips, their own captions, FID against the val split; "
          f"guidance {args.guidance}")
    PL._finish = grab
    try:
        for n, s in enumerate(args.strengths):
            out, real, back = [], [], {g: [] for g in groups()} if args.parts and n == 0 else {}
            for t in caps:
                req = task_request(t, bench.SEED, guidance=args.guidance)
                out.append(PL.generate(req, model=model, init=t["real"], strength=s)[0])
                x, rest = grabbed["x"], grabbed["rest"]
                fps_m, origin, yaw = rest[2], rest[3], rest[4]
                m = t["real"]
                im = PL._interp_motion(m, np.minimum(np.arange(len(x)) * m.fps / fps_m,
                                                     m.num_frames - 1))
                xr = R.unframe(R.motion_to_features(im)[0], origin, yaw)
                if n == 0:
                    real.append(finish(xr, *rest))
                for g, ch in groups().items():
                    if g in back:
                        xx = x.copy()
                        xx[:, ch] = xr[:, ch]
                        back[g].append(finish(xx, *rest))
            if n == 0:
                print(f"  post-processing alone (no network): FID {fid(real):.1f}")
            print(f"  SDEdited at noise level {s}: FID {fid(out):.1f}", flush=True)
            for g, ms in back.items():
                print(f"    with {g} put back: FID {fid(ms):.1f}", flush=True)
    finally:
        PL._finish = finish
    return 0


if __name__ == "__main__":
    sys.exit(main())
