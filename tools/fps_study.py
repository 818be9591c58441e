"""Which training frame rate, 20 or 30 fps? Measured on real retarget clips.

    .venv/bin/python tools/fps_study.py [--data DIR] [--per-content 5]

The Bandai captures are 30 fps. Training at 20 fps means the model's output is upsampled back
to the scene's rate, so what we lose is what a 30 -> 20 -> 30 round trip loses (linear root,
slerped rotations: core.motion.resample). For clips spread over every content (a few styles
each) it prints:
- joint-position error of the round trip (mm: mean, 95th percentile, max; worst joint),
- foot contacts (core.motion.foot_contacts) that change: round trip vs original at 30 fps, and
  20 fps vs 30 fps compared at the shared instants,
- the fraction of joint velocity / acceleration spectrum energy above 10 Hz (the Nyquist limit
  of 20 fps: what 20 fps cannot represent at all),
- the sequence-length cost for a transformer (frames per clip, attention cost ~ frames^2).
"""
import argparse
import sys
import time
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`

from core.dataset import discover  # noqa: E402
from core.motion import foot_contacts, resample  # noqa: E402
from core.paths import DEFAULT_DATA  # noqa: E402
from core.skeleton import JOINTS  # noqa: E402

SRC_FPS, LOW_FPS, CUTOFF_HZ = 30.0, 20.0, 10.0


def pick(sources, per_content):
    """Up to per_content files of each (dataset, content), each of another style if possible."""
    groups = defaultdict(list)
    for s in sources:
        groups[(s.dataset, s.content)].append(s)
    out = []
    for key in sorted(groups):
        by_style = defaultdict(list)
        for s in groups[key]:
            by_style[s.style].append(s)
        styles = sorted(by_style)
        out += [by_style[st][0] for st in styles[:per_content]]
    return out


def high_band_energy(x, fps, cutoff):
    """Sum of spectral energy above cutoff and total (DC removed), over time axis 0."""
    x = x - x.mean(axis=0)
    spec = np.abs(np.fft.rfft(x * np.hanning(len(x))[:, None, None], axis=0)) ** 2
    freq = np.fft.rfftfreq(len(x), 1.0 / fps)
    return spec[freq > cutoff].sum(axis=(0, 2)), spec[1:].sum(axis=(0, 2))     # per joint


def study(clips):
    from core.retarget import retarget_bvh
    err_all, err_joint, n_err = [], np.zeros(len(JOINTS)), 0
    contact_trip, contact_shared = [0, 0], [0, 0]
    band = {k: [np.zeros(len(JOINTS)), np.zeros(len(JOINTS))] for k in ("velocity", "accel")}
    seconds, by_content = [], defaultdict(list)
    t0 = time.perf_counter()
    for s in clips:
        m30 = retarget_bvh(s.path, fps=SRC_FPS)
        p30 = m30.positions()
        m20 = resample(m30, LOW_FPS)
        back = resample(m20, SRC_FPS)
        n = min(back.num_frames, m30.num_frames)
        e = np.linalg.norm(back.positions()[:n] - p30[:n], axis=-1)       # (n, 22) metres
        err_all.append(e.ravel())
        by_content[s.content].append(e.ravel())
        err_joint += e.sum(axis=0)
        n_err += n
        c30 = foot_contacts(p30, SRC_FPS)
        cb = foot_contacts(back.positions(), SRC_FPS)
        contact_trip[0] += int(np.sum(c30[:n] != cb[:n]))
        contact_trip[1] += c30[:n].size
        c20 = foot_contacts(m20.positions(), LOW_FPS)
        k = min(len(c30[::3]), len(c20[::2]))              # instants shared by both rates
        contact_shared[0] += int(np.sum(c30[::3][:k] != c20[::2][:k]))
        contact_shared[1] += c30[::3][:k].size
        vel = np.diff(p30, axis=0) * SRC_FPS
        for name, x in (("velocity", vel), ("accel", np.diff(vel, axis=0) * SRC_FPS)):
            if len(x) > 8:
                hi, tot = high_band_energy(x, SRC_FPS, CUTOFF_HZ)
                band[name][0] += hi
                band[name][1] += tot
        seconds.append(m30.seconds)
    return dict(err=np.concatenate(err_all) * 1000, err_joint=err_joint / n_err * 1000,
                by_content={c: np.concatenate(v) * 1000 for c, v in by_content.items()},
                contact_trip=contact_trip, contact_shared=contact_shared, band=band,
                seconds=np.array(seconds), elapsed=time.perf_counter() - t0)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", default=str(DEFAULT_DATA))
    ap.add_argument("--per-content", type=int, default=5)
    args = ap.parse_args(argv)
    sources, _ = discover(args.data)
    clips = pick(sources, args.per_content)
    r = study(clips)
    err, ej = r["err"], r["err_joint"]
    worst = np.argsort(ej)[::-1][:3]
    print(f"{len(clips)} real clips ({r['seconds'].sum() / 60:.1f} min) from {args.data}, "
          f"retargeted at 30 fps in {r['elapsed']:.0f} s")
    print(f"30->20->30 joint position error: mean {err.mean():.2f} mm, p95 "
          f"{np.percentile(err, 95):.2f} mm, p99 {np.percentile(err, 99):.2f} mm, max "
          f"{err.max():.1f} mm; worst joints (mean) "
          + ", ".join(f"{JOINTS[j]} {ej[j]:.2f} mm" for j in worst))
    bc = sorted(r["by_content"].items(), key=lambda kv: -kv[1].mean())[:4]
    print("  worst contents (mean / p99 mm): " + ", ".join(
        f"{c} {e.mean():.2f} / {np.percentile(e, 99):.1f}" for c, e in bc))
    for key, what in (("contact_trip", "30->20->30 vs 30 fps"),
                      ("contact_shared", "20 fps vs 30 fps at shared instants")):
        d, n = r[key]
        print(f"foot contact labels that change, {what}: {100 * d / n:.2f}% of {n} "
              f"(frame, foot joint) pairs")
    for name, (hi, tot) in r["band"].items():
        j = int(np.argmax(hi / np.maximum(tot, 1e-12)))
        print(f"{name} spectrum energy above {CUTOFF_HZ:g} Hz (lost at 20 fps): "
              f"{100 * hi.sum() / tot.sum():.3f}% of all; worst joint {JOINTS[j]} "
              f"{100 * hi[j] / tot[j]:.3f}%")
    mean_s = r["seconds"].mean()
    for sec, what in ((mean_s, f"mean clip ({mean_s:.1f} s)"), (9.8, "HumanML3D max (9.8 s)")):
        f20, f30 = int(sec * LOW_FPS), int(sec * SRC_FPS)
        print(f"sequence length, {what}: {f20} frames at 20 fps vs {f30} at 30 fps "
              f"(attention FLOPs and score memory x{(f30 / f20) ** 2:.2f})")
    vel_hi = 100 * r["band"]["velocity"][0].sum() / r["band"]["velocity"][1].sum()
    d, n = r["contact_trip"]
    ok = err.mean() < 5 and vel_hi < 1 and d / n < 0.05
    print(f"decision: {'20' if ok else '30'} fps: the round trip moves joints by "
          f"{err.mean():.1f} mm on average ({bc[0][0]}, the fastest content, "
          f"{bc[0][1].mean():.1f} mm), changes {100 * d / n:.1f}% of the contact labels and "
          f"{vel_hi:.2f}% of the velocity energy lies above 10 Hz; "
          + ("20 fps is HumanML3D's rate (the papers' models and evaluators) and needs 2.25x "
             "less attention than 30 fps" if ok else "too much is lost: keep the capture rate"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
