"""Bench tasks along time and control, scored for every row alike (core.bench runs them):

- sequential: "A, then B" scored per period, each period's expectation on its own frames
  (the frames the product's time line gives it: core.generate.compose.frame_periods);
- a 60 s four-period motion, scored the same way;
- keyframes: poses from a held-out clip at three frames; error at the keys and the
  acceleration at the keys against the motion's own (x 1 = no pop);
- loops: first pose vs the continuation of the last (degrees) and the acceleration across
  the wrap against the motion's own;
- variations: K = 4 from one request: how far apart they are and whether each is valid;
- paths run (not only walked): path error, facing error, skate ratio.
"""
import numpy as np

from . import metrics as M
from .bench import SEED, _mean, trajectories
from .dataset import TRAIN_FPS

SEQUENTIAL = [
    ("a person walks forward, then waves the left hand",
     [{"locomotion": "walk"}, {"left_arm": "wave", "locomotion": "stand"}]),
    ("a person raises both hands, then walks forward",
     [{"left_arm": "raise", "right_arm": "raise"}, {"locomotion": "walk"}]),
    ("a person waves the right hand and then turns right",
     [{"right_arm": "wave"}, {"locomotion": "turn-right"}]),
    ("a person runs forward, then bows", [{"locomotion": "run"}, {"torso": "bow"}]),
]
LONG = ("a person walks forward, then waves the right hand, then runs forward, then bows",
        [{"locomotion": "walk"}, {"right_arm": "wave"}, {"locomotion": "run"},
         {"torso": "bow"}])
LOOPS = ("a person waves both hands", "a person walks forward", "a person runs in place")
VARIATIONS = (("a person walks forward", {"locomotion": "walk"}),
              ("a person waves the right hand", {"right_arm": "wave"}))
KEY_FRAMES = (0, 60, 119)          # output frames (at KEY_FPS) of the three keyed poses
KEY_FPS = 30.0


def tasks(test_clips):
    out = []
    for i, (text, per) in enumerate(SEQUENTIAL):
        out.append({"id": f"seq/{i}", "kind": "sequential", "text": text, "seconds": 8.0,
                    "period_expect": per, "expect": {}})
    out.append({"id": "long/60s", "kind": "long", "text": LONG[0], "seconds": 60.0,
                "period_expect": LONG[1], "expect": {}})
    for content in ("walk", "wave-both-hands"):
        clip = next(c for c in test_clips if c.labels["content"] == content
                    and not c.labels["mirrored"])
        m = clip.motion.resample(KEY_FPS)
        idx = [min(f, m.num_frames - 1) for f in KEY_FRAMES]
        poses = m.slice(0, len(idx))
        poses.root_translation = m.root_translation[idx].copy()
        poses.rotations = m.rotations[idx].copy()
        text = "a person walks forward" if content == "walk" else "a person waves both hands"
        out.append({"id": f"keyframes/{content}", "kind": "keyframes", "text": text,
                    "seconds": 4.0, "keyframes": {"motion": poses, "frames": list(KEY_FRAMES)},
                    "expect": {}})
    for i, text in enumerate(LOOPS):
        out.append({"id": f"loop/{i}", "kind": "loop", "text": text, "seconds": 4.0,
                    "loop": True, "expect": {}})
    for i, (text, expect) in enumerate(VARIATIONS):
        out.append({"id": f"variations/{i}", "kind": "variations", "text": text,
                    "seconds": 6.0, "variations": 4, "expect": expect})
    for name in ("line", "circle"):
        traj = run_path(name)
        out.append({"id": f"path-run/{name}", "kind": "path-run", "text": "a person runs",
                    "seconds": 8.0, "trajectory": traj, "expect": {"locomotion": "run"}})
    return out


def run_path(name):
    """The walk paths scaled to running speed (~3 m/s over 8 s)."""
    t = trajectories()[name]
    pts = np.asarray(t["points"]) * (24.0 / 9.0 if name == "line" else 2.5)
    return {"points": pts.round(4).tolist()}


def _periods_frames(text, n):
    from .generate.compose import frame_periods
    from .text.decompose import decompose
    periods = decompose(text)["periods"]
    return frame_periods([{"weight": p["weight"]} for p in periods], n), len(periods)


def keyframe_metrics(motion, keys):
    from . import quat as Q
    poses, frames = keys["motion"], keys["frames"]
    if abs(motion.fps - KEY_FPS) > 1e-9 or motion.num_frames <= frames[-1]:
        # a generator that ignores the request's rate (the retrieval baseline's 20 fps clips)
        motion = motion.resample(KEY_FPS)
        if motion.num_frames <= frames[-1]:
            from .generate.retrieval import loop_to_length
            motion = loop_to_length(motion, frames[-1] + 1)
    deg = np.rad2deg(Q.angle_between(motion.rotations[frames], poses.rotations)).max()
    mm = 1000 * np.linalg.norm(motion.root_translation[frames] - poses.root_translation,
                               axis=-1).max()
    acc = M.acceleration(motion.positions(), motion.fps)            # frames 1..T-2
    around = [f - 1 for k in frames for f in (k - 1, k, k + 1) if 1 <= f <= motion.num_frames - 2]
    ratio = float(acc[around].mean() / max(acc.mean(), 1e-9))
    return {"key_deg": float(deg), "key_mm": float(mm), "key_accel_ratio": ratio}


def loop_metrics(motion):
    from .generate.postprocess import loop_error
    deg, _ = loop_error(motion)
    pos = motion.positions()
    pos = pos - np.concatenate([motion.root_translation[:, None, :2],
                                np.zeros((motion.num_frames, 1, 1))], -1)
    wrap = np.concatenate([pos[-2:], pos[:1]])
    acc = M.acceleration(pos, motion.fps).mean()
    return {"loop_deg": deg,
            "loop_accel_ratio": float(M.acceleration(wrap, motion.fps).mean() / max(acc, 1e-9))}


def score(ev, generate, tasks_):
    """Everything above for one row; {metric: value}."""
    out, seq, long_, keys, loops, var_d, var_ok, run_ctrl, run_rec = {}, [], [], [], [], [], [], [], []
    for t in tasks_:
        res = generate(t, SEED)
        if t["kind"] in ("sequential", "long"):
            fp, P = _periods_frames(t["text"], res.num_frames)
            hits = []
            for p, expect in enumerate(t["period_expect"]):
                frames = np.nonzero(fp == min(p, P - 1))[0]
                pred = ev.classify([res.slice(int(frames[0]), int(frames[-1]) + 1)])[0]
                hits += [pred[k] == v for k, v in expect.items()]
            (seq if t["kind"] == "sequential" else long_).extend(hits)
            if t["kind"] == "long":
                phys = M.physical_metrics(res.resample(20.0))
                out["long_jerk"] = phys["jitter_m_s3"]
        elif t["kind"] == "keyframes":
            keys.append(keyframe_metrics(res, t["keyframes"]))
        elif t["kind"] == "loop":
            loops.append(loop_metrics(res))
        elif t["kind"] == "variations":
            ms = res if isinstance(res, list) else [res]
            pos = [m.positions() for m in ms]
            d = [100 * np.linalg.norm(pos[i] - pos[j], axis=-1).mean()
                 for i in range(len(pos)) for j in range(i + 1, len(pos))]
            var_d.append(min(d) if d else 0.0)
            preds = ev.classify(ms)
            var_ok += [all(p[k] == v for k, v in t["expect"].items())
                       and all(np.isfinite(m.rotations).all() for m in ms) for p in preds]
        elif t["kind"] == "path-run":
            run_ctrl.append({**M.control_metrics(res, t["trajectory"]),
                             "skate": M.skate_ratio(res, TRAIN_FPS)})
            run_rec.append(ev.classify([res])[0]["locomotion"] == "run")
    out["seq_period_acc"] = float(np.mean(seq)) if seq else None
    out["long_period_acc"] = float(np.mean(long_)) if long_ else None
    for k in ("key_deg", "key_mm", "key_accel_ratio"):
        out[k] = _mean([r[k] for r in keys])
    for k in ("loop_deg", "loop_accel_ratio"):
        out[k] = _mean([r[k] for r in loops])
    out["var_min_cm"] = _mean(var_d)
    out["var_valid"] = float(np.mean(var_ok)) if var_ok else None
    out["run_avg_err_m"] = _mean([c["avg_err_m"] for c in run_ctrl])
    out["run_facing_deg"] = _mean([c["facing_err_deg"] for c in run_ctrl])
    out["run_skate"] = _mean([c["skate"] for c in run_ctrl])
    out["run_acc"] = float(np.mean(run_rec)) if run_rec else None
    return out


COLUMNS = [("seq_period_acc", "seq per period", "{:.2f}"),
           ("long_period_acc", "60 s per period", "{:.2f}"), ("long_jerk", "60 s jerk", "{:.0f}"),
           ("key_deg", "key deg", "{:.3f}"), ("key_accel_ratio", "key accel x", "{:.2f}"),
           ("loop_deg", "loop deg", "{:.2f}"), ("loop_accel_ratio", "loop accel x", "{:.2f}"),
           ("var_min_cm", "var min dist cm", "{:.1f}"), ("var_valid", "var valid", "{:.2f}"),
           ("run_avg_err_m", "run path m", "{:.3f}"), ("run_facing_deg", "run facing deg",
                                                      "{:.1f}"),
           ("run_skate", "run skate", "{:.3f}"), ("run_acc", "run recognised", "{:.2f}")]
