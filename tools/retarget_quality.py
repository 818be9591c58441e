"""Retarget quality on real Bandai clips, BVH parse speed, and the Bandai rig calibration.

    python tools/retarget_quality.py [--data DIR] [--per-content 3]   quality table (a sample)
    python tools/retarget_quality.py --all [--jobs 2]                 parse + retarget every file
    python tools/retarget_quality.py --calibrate [--per-content 5]    print BANDAI_CALIBRATION

Columns (core.retarget.quality): angle between source limb bones and SMPL bones (mean over
all; the worst bone's mean; the worst frame), worst toe-height difference on source contact
frames, SMPL toe penetration beyond the source's, largest bone-length change, quaternion
flips, largest frame-to-frame rotation step. Per row: frame-weighted mean of bone_deg, the
worst clip for the rest.
"""
import argparse
import sys
import time
from multiprocessing import Pool
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core.paths import DEFAULT_DATA  # noqa: E402

from core import quat as Q                      # noqa: E402
from core import retarget as R                   # noqa: E402
from core.bvh import read_bvh                    # noqa: E402
from core.errors import MotionError              # noqa: E402
from core.skeleton import JOINTS                 # noqa: E402

COLUMNS = ("bone_deg", "bone_deg_worst_bone", "bone_deg_max", "toe_diff_m", "penetration_m",
           "bone_len_mm", "flips", "max_step_deg")


def all_files(data):
    return sorted(Path(data).glob("Bandai-Namco-Research-Motiondataset-*/data/*.bvh.xz"))


def content_of(path):
    return path.name[:-len(".bvh.xz")].split("_")[1]


def sample(data, per_content):
    """The first `per_content` files (sorted) of each dataset x content: deterministic."""
    groups = {}
    for f in all_files(data):
        groups.setdefault((f.name.split("_")[0], content_of(f)), []).append(f)
    out = []
    for key in sorted(groups):
        fs = groups[key]
        step = max(1, len(fs) // per_content)
        out += fs[::step][:per_content]
    return out


def measure(path):
    try:
        t0 = time.perf_counter()
        bvh = read_bvh(path)
        t1 = time.perf_counter()
        motion = R.retarget(bvh)
        t2 = time.perf_counter()
        q = R.quality(bvh, motion)
    except MotionError as e:
        return str(path), None, str(e)
    q.update(parse_s=t1 - t0, retarget_s=t2 - t1)
    return str(path), q, None


def table(results):
    by = {}
    for path, q, _ in results:
        if q is not None:
            by.setdefault(Path(path).name.split("_")[0] + " " + content_of(Path(path)),
                          []).append(q)
    head = f"{'dataset content':34s} {'clips':>5s} {'frames':>7s} " + " ".join(
        f"{c:>13s}" for c in COLUMNS)
    print(head)
    print("-" * len(head))
    rows = sorted(by.items()) + [("ALL", [q for v in by.values() for q in v])]
    for key, qs in rows:
        frames = sum(q["frames"] for q in qs)
        # bone_deg: frame-weighted mean; everything else: worst over the clips.
        vals = [sum(q["bone_deg"] * q["frames"] for q in qs) / frames]
        vals += [max(q[c] for q in qs) for c in COLUMNS[1:]]
        print(f"{key:34s} {len(qs):5d} {frames:7d} " + " ".join(
            f"{v:13.4f}" if isinstance(v, float) else f"{v:13d}" for v in vals))


def calibrate(files):
    """Mean per-joint calibration over clips, printed as the BANDAI_CALIBRATION literal."""
    ks = []
    for f in files:
        bvh = read_bvh(f)
        _, idx = R.resolve_mapping(bvh, "bandai")
        pos, orient = R.source_joints(bvh, idx)
        ks.append(R.smpl_world_rotations(pos, orient)[1])
    ks = np.array(ks)
    print(f"# {len(files)} clips; spread = mean / max angle (deg) of a clip's own calibration "
          "from the mean")
    print("BANDAI_CALIBRATION = {")
    for j, name in enumerate(JOINTS):
        if name in R._FROM_POSITIONS:
            continue
        m = R.average_rotation(ks[:, j], np.ones(len(ks)))
        m = m if m[0] >= 0 else -m
        a = np.degrees(Q.angle_between(ks[:, j], m))
        print(f'    "{name}": ({", ".join(f"{v:.5f}" for v in m)}),'
              f"  # spread {a.mean():.1f} / {a.max():.1f}")
    print("}")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=str(DEFAULT_DATA))
    ap.add_argument("--per-content", type=int, default=3)
    ap.add_argument("--all", action="store_true", help="every file (parse speed, full table)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--calibrate", action="store_true")
    args = ap.parse_args()
    files = all_files(args.data) if args.all else sample(args.data, args.per_content)
    if not files:
        print(f"error: no .bvh.xz files under {args.data}", file=sys.stderr)
        return 2
    if args.calibrate:
        calibrate(files)
        return 0
    t0 = time.perf_counter()
    with Pool(max(1, args.jobs)) as pool:
        results = pool.map(measure, files, chunksize=4)
    wall = time.perf_counter() - t0
    table(results)
    bad = [(p, e) for p, q, e in results if q is None]
    for p, e in bad:
        print(f"skipped: {e}")
    ok = [q for _, q, _ in results if q is not None]
    frames = sum(q["frames"] for q in ok)
    parse = sum(q["parse_s"] for q in ok)
    ret = sum(q["retarget_s"] for q in ok)
    print(f"\n{len(ok)} files, {frames} frames ({frames / 30 / 3600:.2f} h at 30 fps), "
          f"{len(bad)} failed; wall {wall:.1f} s with {args.jobs} processes")
    print(f"parse: {parse:.1f} s CPU total, {1e6 * parse / frames:.1f} us/frame; "
          f"retarget: {ret:.1f} s total, {1e6 * ret / frames:.1f} us/frame")
    return 0


if __name__ == "__main__":
    sys.exit(main())
