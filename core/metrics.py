"""Motion metrics that need no learned model, plus the distribution metrics on feature arrays.

Units are in each name's docstring and in the keys of the report dicts: positions in metres
in, sliding cm/s, heights cm, jerk m/s^3, bone lengths and FK mm, path errors m, angles deg.

- physical: foot_sliding, floating, penetration, jitter, bone_length_error, fk_error,
  physical_metrics (all of them for one motion);
- control: trajectory_errors (Traj / Loc / Avg err as OmniControl and KinMo define them),
  facing_error, control_metrics (one motion against a trajectory JSON);
- edits: edit_metrics (change outside and inside the edited parts/frames, seam acceleration);
- distributions: fid / frechet_distance, diversity, multimodality, r_precision, mm_distance.

Functions that take a motion accept a core.motion.Motion or a (T, 22, 3) positions array
(then `fps` is required).
"""
import numpy as np

from . import quat as Q
from .errors import MotionError
from .motion import Motion, foot_contacts, load_npz
from .skeleton import FEET, NUM_JOINTS, PARENTS, PART_INDICES, PARTS, TOES
from .trajectory import load_trajectory, parse_trajectory, sample_path

THRESHOLD = 0.5      # m: the 50 cm of Traj err / Loc err (OmniControl, KinMo)


def _positions(motion, fps=None):
    if isinstance(motion, Motion):
        return motion.positions(), float(motion.fps)
    pos = np.asarray(motion, dtype=np.float64)
    if pos.ndim != 3 or pos.shape[1:] != (NUM_JOINTS, 3):
        raise MotionError(f"positions must have shape (T, {NUM_JOINTS}, 3), got {pos.shape}")
    if fps is None or not np.isfinite(fps) or fps <= 0:
        raise MotionError(f"fps must be a positive number with a positions array, got {fps}")
    return pos, float(fps)


# ---- physical ------------------------------------------------------------------------------
def foot_sliding(motion, fps=None, contacts=None, height=0.05, speed=0.35):
    """Mean horizontal speed (cm/s) of the feet while they are in contact.

    Feet = left/right ankle and toe (skeleton.FEET). A step t-1 -> t counts for a joint when it
    is in contact at both frames. Contacts (T, 4) default to core.motion.foot_contacts (near the
    clip's lowest height and slower than `speed` m/s; `speed=np.inf` gives a height-only rule,
    which also sees slides faster than 35 cm/s). 0.0 when no foot is ever in contact."""
    pos, fps = _positions(motion, fps)
    if contacts is None:
        contacts = foot_contacts(pos, fps, height=height, speed=speed)
    contacts = np.asarray(contacts, dtype=bool)
    if contacts.shape != (len(pos), len(FEET)):
        raise MotionError(f"contacts must have shape ({len(pos)}, {len(FEET)}), "
                          f"got {contacts.shape}")
    if len(pos) < 2:
        return 0.0
    feet = pos[:, list(FEET), :2]
    v = np.linalg.norm(np.diff(feet, axis=0), axis=-1) * fps          # (T-1, 4) m/s
    both = contacts[1:] & contacts[:-1]
    return float(100.0 * v[both].mean()) if np.any(both) else 0.0


def skate_steps(motion, fps=None, height=0.02, step=0.025):
    """(T-1, 2) per left / right toe: the frame steps (at the motion's or the given rate) where
    the toe, within `height` m of its own lowest height over the clip on both frames, moves
    more than `step` m on the ground plane. A Motion is resampled to the given rate first:
    the step is per frame."""
    if isinstance(motion, Motion) and fps is not None and fps != motion.fps:
        motion = motion.resample(fps)
    pos, fps = _positions(motion, fps)
    toes = pos[:, list(TOES)]
    low = toes[..., 2] < toes[..., 2].min(axis=0) + height
    moved = np.linalg.norm(np.diff(toes[..., :2], axis=0), axis=-1) > step
    return low[1:] & low[:-1] & moved


def skate_ratio(motion, fps=None, height=0.02, step=0.025):
    """Share of frame steps (at the motion's or the given rate; the bench uses 20 fps) where a
    toe skates (skate_steps; GMD's foot-skate ratio; height-only, so fast slides count too)."""
    skating = skate_steps(motion, fps, height, step)
    return float(np.mean(np.any(skating, axis=-1))) if len(skating) else 0.0


def _lowest(pos):
    """Height (m) of the lowest joint per frame. All joints, not only the feet: kneeling or
    lying poses touch the ground with other joints (standing, the lowest is a toe)."""
    return pos[..., 2].min(axis=-1)


def floating(motion, fps=None):
    """Mean over frames of how far the lowest joint is above z = 0 (cm; 0 when on or below).

    Airborne phases (run, jump) count too: compare against the real-data row."""
    pos, _ = _positions(motion, fps if fps is not None else 1.0)
    return float(100.0 * np.maximum(_lowest(pos), 0.0).mean())


def penetration(motion, fps=None):
    """Mean over frames of how far the lowest joint is below z = 0 (cm; 0 when above)."""
    pos, _ = _positions(motion, fps if fps is not None else 1.0)
    return float(100.0 * np.maximum(-_lowest(pos), 0.0).mean())


def jitter(motion, fps=None):
    """Mean jerk magnitude (m/s^3) over all joints and frames: third finite difference of the
    world positions times fps^3. 0.0 for fewer than 4 frames."""
    pos, fps = _positions(motion, fps)
    if len(pos) < 4:
        return 0.0
    jerk = np.diff(pos, n=3, axis=0) * fps ** 3
    return float(np.linalg.norm(jerk, axis=-1).mean())


def bone_length_error(motion, offsets=None, fps=None):
    """Largest deviation (mm) of any bone's length in any frame from its rest offset length.

    FK output is exact up to rounding; this catches positions written by something else."""
    if isinstance(motion, Motion):
        offsets = motion.offsets if offsets is None else offsets
    pos, _ = _positions(motion, fps if fps is not None else 1.0)
    if offsets is None:
        raise MotionError("bone_length_error needs the rest offsets with a positions array")
    rest = np.linalg.norm(np.asarray(offsets, dtype=np.float64)[1:], axis=-1)
    bones = np.linalg.norm(pos[:, 1:] - pos[:, PARENTS[1:]], axis=-1)
    return float(1000.0 * np.abs(bones - rest).max())


def fk_error(motion, positions=None):
    """Largest difference (mm) between stored positions and forward kinematics of the motion.

    `motion` is a Motion (then `positions` is the stored (T, 22, 3) array) or a contract .npz
    path (its 'positions' key). None when there are no stored positions."""
    if not isinstance(motion, Motion):
        path = str(motion)
        motion = load_npz(path)
        with np.load(path, allow_pickle=False) as z:
            if "positions" not in z.files:
                return None
            positions = z["positions"]
        where = f"{path}: key 'positions'"
    else:
        where = "positions"
        if positions is None:
            return None
    positions = np.asarray(positions)
    if positions.shape != (motion.num_frames, NUM_JOINTS, 3) or positions.dtype.kind not in "fiu":
        raise MotionError(f"{where} has shape {positions.shape}, expected "
                          f"({motion.num_frames}, {NUM_JOINTS}, 3)")
    if not np.all(np.isfinite(positions)):
        raise MotionError(f"{where} contains NaN or infinite values")
    return float(1000.0 * np.abs(positions - motion.positions()).max())


def physical_metrics(motion, fps=None, offsets=None):
    """All physical metrics of one motion as a dict of floats (keys carry the units)."""
    pos, fps = _positions(motion, fps)
    if isinstance(motion, Motion):
        offsets = motion.offsets
    out = {
        "foot_sliding_cm_s": foot_sliding(pos, fps),
        "floating_cm": floating(pos, fps),
        "penetration_cm": penetration(pos, fps),
        "jitter_m_s3": jitter(pos, fps),
        "skate_ratio": skate_ratio(pos, fps),
    }
    if offsets is not None:
        out["bone_length_error_mm"] = bone_length_error(pos, offsets, fps)
    return out


# ---- control -------------------------------------------------------------------------------
def trajectory_errors(pred, target, threshold=THRESHOLD):
    """Traj err, Loc err, Avg err of pelvis ground-plane positions against targets.

    `pred` and `target`: one (T, 2) pair or lists of them (one per motion; lengths may differ
    between motions). As in OmniControl's code, each motion is scored then the scores are
    averaged: traj_err = fraction of motions with any frame farther than `threshold` m,
    loc_err = mean fraction of frames farther than it, avg_err = mean distance (m)."""
    if isinstance(pred, np.ndarray) and pred.ndim == 2:
        pred, target = [pred], [target]
    if len(pred) != len(target) or len(pred) == 0:
        raise MotionError(f"trajectory_errors: {len(pred)} predictions for {len(target)} targets")
    fail, loc, avg = [], [], []
    for i, (p, t) in enumerate(zip(pred, target)):
        p, t = np.asarray(p, dtype=np.float64), np.asarray(t, dtype=np.float64)
        if p.shape != t.shape or p.ndim != 2 or p.shape[1] != 2 or len(p) == 0:
            raise MotionError(f"trajectory_errors: motion {i} has positions {p.shape} for "
                              f"target {t.shape}, expected two equal (T, 2)")
        d = np.linalg.norm(p - t, axis=-1)
        fail.append(bool(np.any(d > threshold)))
        loc.append(float(np.mean(d > threshold)))
        avg.append(float(d.mean()))
    return {"traj_err": float(np.mean(fail)), "loc_err": float(np.mean(loc)),
            "avg_err_m": float(np.mean(avg))}


def heading_difference(a, b):
    """Absolute angle (radians, 0..pi) between headings a and b, wrap-around aware."""
    return np.abs(np.angle(np.exp(1j * (np.asarray(a) - np.asarray(b)))))


def facing_error(motion, target_heading):
    """Mean and max angle (degrees) between the pelvis heading and (T,) target headings (rad)."""
    target_heading = np.asarray(target_heading, dtype=np.float64)
    if target_heading.shape != (motion.num_frames,):
        raise MotionError(f"facing_error: {target_heading.shape} target headings for "
                          f"{motion.num_frames} frames")
    d = np.rad2deg(heading_difference(Q.yaw(motion.rotations[:, 0]), target_heading))
    return {"facing_err_deg": float(d.mean()), "facing_err_max_deg": float(d.max())}


def control_metrics(motion, trajectory, threshold=THRESHOLD):
    """One motion against a trajectory (contract JSON dict): path errors and facing error. The
    facing is the path's turned by the chest's angle the generator read in the text
    (meta "path_turned_deg": 180 for a backward walk; core.generate.compose.path_turned)."""
    traj = parse_trajectory(trajectory)
    turned = np.deg2rad(float((motion.meta or {}).get("path_turned_deg", 0.0)))
    target, heading = sample_path(traj, motion.num_frames, motion.fps, turned)
    out = trajectory_errors(motion.root_translation[:, :2], target, threshold)
    out.update(facing_error(motion, heading))
    return out


# ---- edits ---------------------------------------------------------------------------------
def rotation_change_deg(a, b):
    """Angle (degrees) of the rotation between unit quaternions a and b; exactly 0 for equal
    ones (core.quat.angle_between uses atan2 of the relative rotation)."""
    same = np.all(np.asarray(a) == np.asarray(b), axis=-1)      # exactly 0, not 1e-15
    return np.where(same, 0.0, np.rad2deg(Q.angle_between(a, b)))


def _split_pelvis(q):
    """(yaw quaternion, tilt quaternion) of pelvis rotations (core.quat.split_pelvis)."""
    a, tilt = Q.split_pelvis(q)
    return Q.from_yaw(a), tilt


def edit_masks(parts, frames, num_frames):
    """Boolean (T, 22) masks of what an edit may change.

    `own`: joints whose own channels are edited (the parts' joints in the frame range; the
    pelvis when the torso (tilt/roll) or the trajectory (translation, yaw) is edited).
    `moved`: joints whose world position may move: `own` and their descendants."""
    parts = _check_parts(parts)
    start, stop = _check_frames(frames, num_frames)
    joints = np.zeros(NUM_JOINTS, dtype=bool)
    for p in parts:
        joints[list(PART_INDICES[p])] = True
    if "torso" in parts:
        joints[0] = True
    moved_j = joints.copy()
    for j in range(1, NUM_JOINTS):           # parents come before children
        moved_j[j] |= moved_j[PARENTS[j]]
    in_range = np.zeros(num_frames, dtype=bool)
    in_range[start:stop] = True
    return in_range[:, None] & joints[None], in_range[:, None] & moved_j[None]


def edit_metrics(base, edited, parts, frames):
    """How an edit of `parts` over frames [start, stop) changed `base` into `edited`.

    - outside_deg: largest local-rotation change (degrees) of channels that are not edited;
      the pelvis is split into yaw (trajectory) and tilt/roll (torso), each judged by its part;
    - outside_mm: largest world-position change (mm) of joints that neither are edited nor
      hang from an edited joint in the edited frames, plus the root translation where the
      trajectory is not edited;
    - inside_deg / inside_mm: mean local-rotation change (deg) of the edited channels and mean
      position change (mm) of the joints allowed to move, inside the edit;
    - seam_accel: mean acceleration (m/s^2) of the moved joints in the edited motion at the
      seams (the two frames either side of each edited boundary that lies inside the motion);
      base_accel: the base's mean acceleration of the same joints over all frames;
      seam_ratio = seam_accel / base_accel (about 1 for a seamless edit, >> 1 for a pop);
      base_seam_ratio: the same ratio for the base itself, what "seamless" reads here."""
    if not isinstance(base, Motion) or not isinstance(edited, Motion):
        raise MotionError("edit_metrics: base and edited must be Motion values")
    T = base.num_frames
    if edited.num_frames != T:
        raise MotionError(f"edit_metrics: edited motion has {edited.num_frames} frames, "
                          f"base has {T}")
    if abs(edited.fps - base.fps) > 1e-9:
        raise MotionError(f"edit_metrics: edited fps {edited.fps} differs from base {base.fps}")
    parts = _check_parts(parts)
    start, stop = _check_frames(frames, T)
    own, moved = edit_masks(parts, (start, stop), T)

    ang = rotation_change_deg(base.rotations, edited.rotations)     # (T, 22)
    by, bt = _split_pelvis(base.rotations[:, 0])
    ey, et = _split_pelvis(edited.rotations[:, 0])
    yaw_d = rotation_change_deg(by, ey)
    tilt_d = rotation_change_deg(bt, et)
    in_range = np.zeros(T, dtype=bool)
    in_range[start:stop] = True
    yaw_edit = in_range & ("trajectory" in parts)
    tilt_edit = in_range & ("torso" in parts)
    out_ang = np.concatenate([ang[:, 1:][~own[:, 1:]], yaw_d[~yaw_edit], tilt_d[~tilt_edit]])
    in_ang = np.concatenate([ang[:, 1:][own[:, 1:]], yaw_d[yaw_edit], tilt_d[tilt_edit]])

    pb, pe = base.positions(), edited.positions()
    dist = 1000.0 * np.linalg.norm(pe - pb, axis=-1)                      # (T, 22) mm
    root_d = 1000.0 * np.linalg.norm(edited.root_translation - base.root_translation, axis=-1)
    traj_edit = in_range & ("trajectory" in parts)
    out_mm = np.concatenate([dist[~moved], root_d[~traj_edit]])

    acc_e = acceleration(pe, base.fps)
    acc_b = acceleration(pb, base.fps)
    joints = moved.any(axis=0)
    seams = [f for s in (start, stop) if 0 < s < T for f in (s - 1, s) if 1 <= f <= T - 2]
    base_acc = float(acc_b[:, joints].mean()) if acc_b.size else 0.0
    if seams:
        seam_acc = float(acc_e[np.array(seams) - 1][:, joints].mean())
        base_seam = float(acc_b[np.array(seams) - 1][:, joints].mean())
    else:
        seam_acc = base_seam = 0.0

    def ratio(a):
        return float(a / base_acc) if base_acc > 1e-9 else (0.0 if a <= 1e-9 else float("inf"))

    return {
        "outside_deg": float(out_ang.max()) if out_ang.size else 0.0,
        "outside_mm": float(out_mm.max()) if out_mm.size else 0.0,
        "inside_deg": float(in_ang.mean()) if in_ang.size else 0.0,
        "inside_mm": float(dist[moved].mean()) if moved.any() else 0.0,
        "seam_accel_m_s2": seam_acc,
        "base_accel_m_s2": base_acc,
        "seam_ratio": ratio(seam_acc),
        "base_seam_ratio": ratio(base_seam),
    }


def acceleration(pos, fps):
    """(T-2, 22) acceleration magnitudes (m/s^2) at frames 1..T-2."""
    return np.linalg.norm(np.diff(pos, n=2, axis=0), axis=-1) * fps ** 2


def _check_parts(parts):
    if isinstance(parts, str):
        parts = [p.strip() for p in parts.split(",") if p.strip()]
    parts = tuple(parts)
    if not parts:
        raise MotionError("edit: no parts given (one or more of: " + ", ".join(PARTS) + ")")
    for p in parts:
        if p not in PARTS:
            raise MotionError(f"edit: unknown part '{p}' (one of: {', '.join(PARTS)})")
    return parts


def _check_frames(frames, num_frames):
    try:
        start, stop = (int(v) for v in frames)
    except (TypeError, ValueError):
        raise MotionError(f"edit: frames must be (start, stop), got {frames!r}") from None
    if not 0 <= start < stop <= num_frames:
        raise MotionError(f"edit: frames {start}:{stop} are not a range inside 0:{num_frames}")
    return start, stop


# ---- distributions on feature arrays ---------------------------------------------------------
def _features(x, name, min_rows=1):
    x = np.asarray(x, dtype=np.float64)
    if x.ndim != 2 or len(x) < min_rows:
        raise MotionError(f"{name}: expected an (N, D) array with N >= {min_rows}, "
                          f"got shape {x.shape}")
    if not np.all(np.isfinite(x)):
        raise MotionError(f"{name}: contains NaN or infinite values")
    return x


def _sqrt_psd(m):
    """Square root of a symmetric positive semi-definite matrix (negative rounding clipped)."""
    w, v = np.linalg.eigh((m + m.T) / 2.0)
    return (v * np.sqrt(np.clip(w, 0.0, None))) @ v.T


def frechet_distance(mu1, cov1, mu2, cov2):
    """Frechet distance of two Gaussians: |mu1-mu2|^2 + Tr(C1 + C2 - 2 (C1 C2)^(1/2)).

    Tr((C1 C2)^(1/2)) = Tr((S C2 S)^(1/2)) with S = C1^(1/2): a symmetric PSD matrix, so two
    eigendecompositions replace a general (and unstable) matrix square root."""
    mu1, mu2 = np.atleast_1d(mu1).astype(np.float64), np.atleast_1d(mu2).astype(np.float64)
    cov1, cov2 = np.atleast_2d(cov1).astype(np.float64), np.atleast_2d(cov2).astype(np.float64)
    s = _sqrt_psd(cov1)
    w = np.linalg.eigvalsh(s @ cov2 @ s)
    tr_sqrt = np.sqrt(np.clip(w, 0.0, None)).sum()
    d = float(np.sum((mu1 - mu2) ** 2) + np.trace(cov1) + np.trace(cov2) - 2.0 * tr_sqrt)
    return max(d, 0.0)


def fid(features_a, features_b):
    """FID between two (N, D) feature sets (sample means and covariances, N >= 2 each)."""
    a = _features(features_a, "fid: first feature set", 2)
    b = _features(features_b, "fid: second feature set", 2)
    if a.shape[1] != b.shape[1]:
        raise MotionError(f"fid: feature sizes differ ({a.shape[1]} and {b.shape[1]})")
    return frechet_distance(a.mean(0), np.cov(a, rowvar=False),
                            b.mean(0), np.cov(b, rowvar=False))


def _pairs(n, num_pairs, rng):
    """Index pairs (i, j), i != j: two random subsets of size min(num_pairs, n) paired in
    order (Guo et al.), with any self-pair redrawn; for small n, all n(n-1)/2 pairs."""
    if n * (n - 1) // 2 <= num_pairs:
        i, j = np.triu_indices(n, 1)
        return i, j
    s = min(int(num_pairs), n)
    i, j = rng.choice(n, s, replace=False), rng.choice(n, s, replace=False)
    for k in np.nonzero(i == j)[0]:
        j[k] = (j[k] + 1 + rng.integers(n - 1)) % n      # any other sample
    return i, j


def diversity(features, num_pairs=300, seed=0):
    """Mean distance between random pairs of distinct samples (Guo et al.; S_d = 300)."""
    x = _features(features, "diversity", 2)
    i, j = _pairs(len(x), num_pairs, np.random.default_rng(seed))
    return float(np.linalg.norm(x[i] - x[j], axis=-1).mean())


def multimodality(features_per_prompt, num_pairs=10, seed=0):
    """Mean distance between motions generated from the same prompt with different seeds.

    `features_per_prompt`: (C, K, D) or a list of (K_c, D), K_c >= 2; per prompt up to
    `num_pairs` pairs of distinct samples (Guo et al.; I = 10)."""
    rng = np.random.default_rng(seed)
    dists = []
    for c, f in enumerate(features_per_prompt):
        f = _features(f, f"multimodality: prompt {c}", 2)
        i, j = _pairs(len(f), num_pairs, rng)
        dists.append(np.linalg.norm(f[i] - f[j], axis=-1))
    if not dists:
        raise MotionError("multimodality: no prompts given")
    return float(np.concatenate(dists).mean())


def r_precision(text_emb, motion_emb, pool=32, top_k=(1, 2, 3), seed=0, query="motion"):
    """R-precision: pairs are shuffled (fixed seed) into groups of `pool` (the remainder is
    left out); within a group each motion ranks the `pool` texts (its own and pool-1 others)
    by Euclidean distance, and top-k counts how often its own text is among the k nearest.
    `query="text"` ranks motions per text instead (Guo et al.'s matrix orientation). Ties go
    against the true match. Returns {"top1": ..., "top2": ..., "top3": ...}."""
    t = _features(text_emb, "r_precision: text embeddings", 1)
    m = _features(motion_emb, "r_precision: motion embeddings", 1)
    if t.shape != m.shape:
        raise MotionError(f"r_precision: text embeddings {t.shape} and motion embeddings "
                          f"{m.shape} differ")
    if query not in ("motion", "text"):
        raise MotionError(f"r_precision: query must be 'motion' or 'text', got {query!r}")
    if len(t) < pool:
        raise MotionError(f"r_precision: needs at least {pool} text-motion pairs, got {len(t)}")
    order = np.random.default_rng(seed).permutation(len(t))
    n = (len(t) // pool) * pool
    tg = t[order[:n]].reshape(-1, pool, t.shape[1])
    mg = m[order[:n]].reshape(-1, pool, m.shape[1])
    q, c = (mg, tg) if query == "motion" else (tg, mg)
    d = np.linalg.norm(q[:, :, None, :] - c[:, None, :, :], axis=-1)     # (G, pool, pool)
    true = np.diagonal(d, axis1=1, axis2=2)[..., None]
    # Ties count against the true match: a constant embedding must not score 1.0.
    rank = np.sum(d <= true, axis=-1).ravel() - 1                         # 0 = nearest
    return {f"top{k}": float(np.mean(rank < k)) for k in top_k}


def mm_distance(text_emb, motion_emb):
    """Mean Euclidean distance between each motion's embedding and its own text's."""
    t = _features(text_emb, "mm_distance: text embeddings", 1)
    m = _features(motion_emb, "mm_distance: motion embeddings", 1)
    if t.shape != m.shape:
        raise MotionError(f"mm_distance: text embeddings {t.shape} and motion embeddings "
                          f"{m.shape} differ")
    return float(np.linalg.norm(t - m, axis=-1).mean())


# ---- command line (`python -m core metrics`) ------------------------------------------------
def cli_arguments(parser):
    parser.add_argument("motions", nargs="+", metavar="IN.npz", help="contract motion files")
    parser.add_argument("--trajectory", metavar="PATH.json",
                        help="also score the pelvis against this trajectory JSON")
    parser.add_argument("--json", action="store_true", help="print one JSON object per file")


def cli_run(args):
    import json
    traj = load_trajectory(args.trajectory) if args.trajectory else None
    for path in args.motions:
        motion = load_npz(path)
        report = physical_metrics(motion)
        report["fk_error_mm"] = fk_error(path)
        if traj is not None:
            report.update(control_metrics(motion, traj))
        if args.json:
            print(json.dumps({"file": str(path), **report}, sort_keys=True))
        else:
            print(path)
            for k, v in report.items():
                print(f"  {k:<22} {'-' if v is None else f'{v:.4f}'}")
    return 0
