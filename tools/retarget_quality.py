"""Retarget quality on real Bandai clips, BVH parse speed, and the Bandai rig calibration.

    python tools/retarget_quality.py [--data DIR] [--per-content 3]   quality table (a sample)
    python tools/retarget_quality.py --all [--jobs 2]                 parse + retarget every file
    python tools/retarget_quality.py --calibrate [--per-content 5]    print BANDAI_CALIBRATION
    python tools/retarget_quality.py --rigs                           auto mapping per rig kind
    python tools/retarget_quality.py --blender                        apply_to_rig in bpy 4.5/5.0
    python tools/retarget_quality.py --rigify                         generated Rigify + foot pin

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


def rig_kinds():
    """--map auto on the rig kinds the tests build (tests/test_retarget_auto.py): mapping,
    joints found / interpolated, joint error against the known SMPL motion."""
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    import test_retarget_auto as A
    from test_retarget import _motion, _rig
    from core.skeleton import JOINTS as J
    kinds = []
    m = _motion(still=("spine1", "spine2", "neck"))
    kinds.append(("one spine, no neck, no prefix", m, _rig(m, {**{j: j for j in J},
                                                              **A.ONE_SPINE},
                                                           drop=("spine1", "spine2", "neck"))))
    m = _motion(still=("spine2", "left_foot", "right_foot"))
    kinds.append(("Biovision names, Y up, cm", m, _rig(m, {**{j: j for j in J}, **A.BIOVISION},
                                                       cm=True, drop=("spine2", "left_foot",
                                                                      "right_foot"))))
    m = _motion()
    b = A._turn_file(_rig(m, {**{j: j for j in J}, **A.UE}, cm=True),
                     Q.from_axis_angle([1.0, 0, 0], np.pi / 2))
    rng = np.random.default_rng(3)
    for s_, x in (("l", 1), ("r", -1)):
        b = A._add(b, f"upperarm_twist_01_{s_}", f"upperarm_{s_}", [x * 12, 0, 0], rng)
        for f in ("index", "middle", "ring"):
            b = A._add(b, f"{f}_01_{s_}", f"hand_{s_}", [x * 9, 0, 0], rng)
        b = A._add(b, f"ik_foot_{s_}", "pelvis", [x * 9, 0, -90], rng)
    kinds.append(("UE names, Z up, cm, fingers/twist/IK", m, b))
    m = _motion()
    kinds.append(("CC names, A-pose 45 deg", m, _rig(A._apose(m), {**{j: j for j in J},
                                                                   **A.CC})))
    print(f"{'rig kind':40s} {'bones':>5s} {'map':>5s} {'found':>5s} {'interp':>6s} "
          f"{'mean mm':>8s} {'max mm':>8s} {'ms':>6s}")
    for label, m, b in kinds:
        t0 = time.perf_counter()
        name, idx = R.resolve_mapping(R.with_tips(b), "auto")
        out = R.retarget(b)
        ms = 1000 * (time.perf_counter() - t0)
        d = np.linalg.norm(out.positions() - m.positions(), axis=-1)
        found = sum(i is not None for i in idx.values())
        print(f"{label:40s} {len(b.names):5d} {name:>5s} {found:5d} {22 - found:6d} "
              f"{1000 * d.mean():8.2f} {1000 * d.max():8.2f} {ms:6.0f}")
    for label, fn in (("snake", A._snake), ("quadruped", A._quadruped), ("one arm", A._one_arm)):
        try:
            from core.rigmap import auto_map
            auto_map(*fn())
            print(f"{label}: mapped (should have been refused)")
        except MotionError as e:
            print(f"{label}: refused: {str(e)[:160]}...")
    return 0


def _direction_errors(smpl, rig, present):
    """Degrees (bones, T) between each mapped bone (head -> next mapped head) and the SMPL
    bone; smpl (T, 22, 3), rig (T, len(present), 3) evaluated world heads."""
    from core.rigapply import _next_mapped
    from core.skeleton import JOINT_INDEX
    idx = {j: (present.index(j) if j in present else None) for j in JOINTS}
    errs = []
    for j in present:
        n = _next_mapped(JOINT_INDEX[j], idx)
        if n is None:
            continue
        u = rig[:, idx[JOINTS[n]]] - rig[:, idx[j]]
        v = smpl[:, n] - smpl[:, JOINT_INDEX[j]]
        c = np.sum(u * v, -1) / np.linalg.norm(u, axis=-1) / np.linalg.norm(v, axis=-1)
        errs.append(np.degrees(np.arccos(np.clip(c, -1, 1))))
    return np.array(errs)


def _toe_cm(arr, t, present):
    """Largest toe height error (cm) of target t against SMPL on SMPL's toe-down frames (a rig
    without toe bones: its ankle bones' tails)."""
    from core.skeleton import TOES
    smpl = arr["smpl"][:, list(TOES), 2]
    rig = (arr[t][:, [present.index(f"{s}_foot") for s in ("left", "right")], 2]
           if "left_foot" in present else arr[t + "_ankle_tails"][:, :, 2])
    return 100 * np.abs(rig - smpl)[smpl < 0.02].max()


def _slides(points, smpl):
    """Ankle slide (mean, max mm over both legs) on the SMPL ankle-contact frames; points
    (T, 2, 3) the rig's left and right ankles."""
    from core.footpin import ANKLE_COLUMN, foot_slide
    from core.motion import foot_contacts
    con = foot_contacts(smpl, 30.0)
    out = [foot_slide(points[:, k], con[:, ANKLE_COLUMN[s]])
           for k, s in enumerate(("left_", "right_"))]
    return 1000 * np.mean([o[0] for o in out]), 1000 * max(o[1] for o in out)


def _blender_results(prefix, script, arrays, extra=()):
    """Builds the extension zip, writes the inputs (a 90-frame real walk, a 10 s dance) and
    runs tests/blender_scripts/SCRIPT on them (then the `extra` arguments) in bpy 4.5 and
    5.0: [(result.json, its ARRAYS .npz)] per version, or None (the failing run's stderr
    printed)."""
    import json
    import os
    import subprocess
    import tempfile
    root = Path(__file__).resolve().parents[1]
    sys.path.insert(0, str(root / "tests"))
    sys.path.insert(0, str(root / "tools"))
    import build_extension
    from conftest import bandai_files
    from core.motion import save_npz
    tmp = Path(tempfile.mkdtemp(prefix=prefix))
    zipf = build_extension.build(tmp / "dist")[0]
    save_npz(R.retarget_bvh(bandai_files(2, "walk")[0]).slice(0, 90), tmp / "walk.npz")
    save_npz(R.retarget_bvh(bandai_files(1, "dance-short")[0]).slice(0, 300), tmp / "ten.npz")
    runs = []
    for version, py in (("4.5", root / ".venv/bin/python"), ("5.0", root / ".venv50/bin/python")):
        out = tmp / version
        out.mkdir()
        env = dict(os.environ, BLENDER_USER_RESOURCES=str(out / "ur"))
        r = subprocess.run([str(py), str(root / "tests/blender_scripts" / script), str(zipf),
                            str(tmp / "walk.npz"), str(tmp / "ten.npz"), str(out), *extra],
                           env=env, capture_output=True, text=True)
        if r.returncode:
            print(r.stderr[-2000:])
            return None
        runs.append((json.loads((out / "result.json").read_text()),
                     dict(np.load(out / arrays))))
    return runs


def rigify_figures():
    """The figures of the generated-Rigify tests (tests/blender_scripts/rigify_check.py) in
    bpy 4.5 and 5.0, and core's foot-pin pass on real walks onto a taller A-pose rig."""
    runs = _blender_results("rigify_bench_", "rigify_check.py", "rigify_arrays.npz")
    if runs is None:
        return 1
    for res, arr in runs:
        print(f"\nBlender {res['blender']}: generated Rigify human rig, 90-frame real walk; "
              f"measured on the evaluated DEF bones")
        print(f"{'keys':12s} {'dir max deg':>11s} {'dir mean':>9s} {'toe cm':>7s} {'flips':>5s} "
              f"{'keyed':>5s} {'apply s':>8s} {'ankle slide mm mean/max':>24s}")
        for t, info in res["apply"].items():
            present = info["present"]
            errs = _direction_errors(arr["smpl"], arr[t], present)
            ankles = arr[t][:, [present.index(f"{s}_ankle") for s in ("left", "right")]]
            mean, worst = _slides(ankles, arr["smpl"])
            print(f"{t:12s} {errs.max():11.4f} {errs.mean():9.4f} "
                  f"{_toe_cm(arr, t, present):7.3f} {info['flips']:5d} "
                  f"{info['keyed_bones']:5d} {info['seconds']:8.3f} {mean:15.2f} / {worst:.2f}")
        print("10 s action (300 frames): " + ", ".join(
            f"{m} {v['seconds']:.3f} s" for m, v in res["long"].items()))
    return footpin_figures()


def footpin_figures():
    """core.footpin on every real Bandai walk (dataset 2) onto a rig 1.25x the SMPL height,
    arms in a 30-degree A-pose: ankle slide on the SMPL ankle-contact frames, free vs pinned."""
    root = Path(__file__).resolve().parents[1]
    sys.path.insert(0, str(root / "tests"))
    from conftest import bandai_files
    from core import rigapply as RA
    from test_retarget_auto import UE
    from test_retarget_rig import blender_fk, make_rig
    rig = make_rig(UE, apose=30.0, rolls=4, height=1.25)
    feet = [rig.names.index(n) for n in ("foot_l", "foot_r")]
    rows = []
    for f in bandai_files(2, "walk"):
        m = R.retarget_bvh(f)
        for pin in (False, True):
            pose = RA.apply_motion(m, rig, pin_feet=pin)
            heads, _ = blender_fk(rig, pose)
            rows.append((pin, *_slides(heads[:, feet] / pose.scale, m.positions())))
    print(f"\ncore foot pin, {len(rows) // 2} real walks onto a taller A-pose rig "
          f"(ankle slide on contact frames, mm per frame, SMPL scale)")
    for pin in (False, True):
        r = np.array([x[1:] for x in rows if x[0] == pin])
        print(f"{'pinned' if pin else 'free':7s} mean {r[:, 0].mean():6.2f}  worst clip max "
              f"{r[:, 1].max():6.2f}")
    return 0


def blender_rigs():
    """The Blender figures of tests/test_blender_rig.py: runs its bpy script in each bpy and
    prints per target rig the mapping, direction error, toe error, flips, time, exports."""
    import lzma
    import tempfile
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from conftest import bandai_files
    real = Path(tempfile.mkdtemp(prefix="rig_bench_bvh_")) / "real_walk.bvh"
    real.write_text(lzma.open(bandai_files(2, "walk")[1], "rt").read())
    ref = R.retarget_bvh(real).positions()
    runs = _blender_results("rig_bench_", "rig_check.py", "rig_arrays.npz", [str(real)])
    if runs is None:
        return 1
    for res, arr in runs:
        print(f"\nBlender {res['blender']}: 90-frame real walk (Bandai, retargeted) applied")
        print(f"{'target':16s} {'mapped':>6s} {'dir max deg':>11s} {'dir mean':>9s} "
              f"{'toe cm':>7s} {'flips':>5s} {'apply s':>8s}")
        for t, info in res["apply"].items():
            present = info["present"]
            errs = _direction_errors(arr["smpl"], arr[t], present)
            print(f"{t:16s} {len(present):6d} {errs.max():11.4f} {errs.mean():9.4f} "
                  f"{_toe_cm(arr, t, present):7.3f} {info['flips']:5d} "
                  f"{info['seconds']:8.3f}")
        print(f"10 s action (300 frames) onto the UE5 rig: {res['long_seconds']:.3f} s")
        d = np.linalg.norm(arr["smpl_back"] - arr["smpl"], axis=-1)
        print(f"UE5 rig back onto SMPL (retarget_armature): mean {1000 * d.mean():.2f} mm, "
              f"max {1000 * d.max():.2f} mm")
        d = np.linalg.norm(arr["smpl_from_bvh"] - ref, axis=-1)
        print(f"real BVH via Blender's importer -> SMPL vs core retarget: mean "
              f"{1000 * d.mean():.2f} mm, max {1000 * d.max():.2f} mm")
        print("re-import max error (mm): " + ", ".join(
            f"{k} {1000 * v['max_err_m']:.2f}" for k, v in res["export"].items()
            if "max_err_m" in v))
    return 0


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=str(DEFAULT_DATA))
    ap.add_argument("--per-content", type=int, default=3)
    ap.add_argument("--all", action="store_true", help="every file (parse speed, full table)")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--calibrate", action="store_true")
    ap.add_argument("--rigs", action="store_true", help="auto mapping per rig kind")
    ap.add_argument("--blender", action="store_true", help="apply_to_rig figures in bpy")
    ap.add_argument("--rigify", action="store_true",
                    help="generated Rigify rig (FK / DEF keys) and foot-pin figures")
    args = ap.parse_args()
    if args.rigify:
        return rigify_figures()
    if args.rigs:
        return rig_kinds()
    if args.blender:
        return blender_rigs()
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
