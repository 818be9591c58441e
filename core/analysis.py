"""Motion analysis: per-frame pose descriptors and their aggregation into clips (motion ->
numbers). Read by the evaluators' features (core.features), the kinematic description
(core.text.describe turns these numbers into words) and the generator's guidance.

The papers' rule-based motion-to-text path (DIGEST.md 1.4, 2.3, 3.2): per-frame descriptors
from world joint positions (joint angles by DSO-Net's Eq. 1 taken as the angle, heights,
distances, lean, heading, speeds, contacts), then runs of one sign ("clips") with an intensity
change S and a velocity V.

Conventions (core.skeleton): Z up, metres, rest pose facing -Y, the character's left = +X.
Headings are core.quat's (heading_of): 0 facing -Y, + when the character turns to its left.
"""
import numpy as np

from . import numeric as N
from .errors import MotionError
from .motion import foot_contacts
from .quat import heading_of
from .skeleton import JOINT_INDEX, PARENTS, REST_OFFSETS

J = JOINT_INDEX
UP = np.array([0.0, 0.0, 1.0])

# Leg and spine bone lengths of the rest skeleton: the yardstick that makes metre thresholds
# work for small and tall characters alike (see body_scale).
_SCALE_JOINTS = [J[n] for n in ("left_knee", "left_ankle", "right_knee", "right_ankle",
                                "spine1", "spine2", "spine3", "neck")]
_REST_LENGTH = float(np.sum(np.linalg.norm(REST_OFFSETS[_SCALE_JOINTS], axis=-1)))


def smooth(x, fps, seconds=0.1):
    """Centred moving average over `seconds` along time (axis 0)."""
    x = np.asarray(x, dtype=np.float64)
    k = int(round(seconds * fps)) | 1          # odd window, at least 1 frame
    if k <= 1 or x.shape[0] < 2:
        return x.copy()
    pad = [(k // 2, k // 2)] + [(0, 0)] * (x.ndim - 1)
    # Odd reflection keeps a linear trend exact at the ends (a steady walk keeps its length).
    c = np.cumsum(np.pad(x, pad, mode="reflect", reflect_type="odd"), axis=0)
    c = np.concatenate([np.zeros((1,) + x.shape[1:]), c], axis=0)
    return (c[k:] - c[:-k]) / k


def rate(x, fps):
    """Per-second time derivative (central differences), same length as x."""
    x = np.asarray(x, dtype=np.float64)
    if x.shape[0] < 2:
        return np.zeros_like(x)
    return np.gradient(x, axis=0) * fps


def body_scale(positions):
    """Character size relative to the rest skeleton (1.0 = core.skeleton's 1.75 m adult)."""
    bones = positions[:, _SCALE_JOINTS] - positions[:, PARENTS[_SCALE_JOINTS]]
    return float(np.median(np.sum(np.linalg.norm(bones, axis=-1), axis=-1))) / _REST_LENGTH


def body_axes(positions):
    """Horizontal unit vectors (T, 3) of the character's left and forward directions.

    Left is the mean of the hip and shoulder axes (right -> left joint); forward = left x up,
    which is -Y at rest."""
    left = (positions[:, J["left_hip"]] - positions[:, J["right_hip"]]
            + positions[:, J["left_shoulder"]] - positions[:, J["right_shoulder"]])
    left = left * np.array([1.0, 1.0, 0.0])
    left /= np.maximum(np.linalg.norm(left, axis=-1, keepdims=True), 1e-9)
    forward = np.cross(left, UP)
    return left, forward


def heading(positions):
    """Unwrapped heading (T,) in radians, from the hip and shoulder axes."""
    return np.unwrap(heading_of(body_axes(positions)[1]))


def limb_angle(positions, a, b, c):
    """Angle at joint b (degrees) between b->a and b->c: DSO-Net Eq. 1 as arccos.

    180 = straight limb; a decreasing angle is bending (the paper's negative S), see DIGEST 1.4."""
    u = positions[:, J[a]] - positions[:, J[b]]
    v = positions[:, J[c]] - positions[:, J[b]]
    cos = np.sum(u * v, axis=-1) / np.maximum(
        np.linalg.norm(u, axis=-1) * np.linalg.norm(v, axis=-1), 1e-12)
    return np.degrees(N.arccos(np.clip(cos, -1.0, 1.0)))


def _signed_angle(v, axis, up=UP):
    """Tilt (degrees) of vectors v from `up` towards `axis` (both per frame)."""
    return np.degrees(N.arctan2(np.sum(v * axis, axis=-1), np.sum(v * up, axis=-1)))


def pose_descriptors(positions, fps):
    """Per-frame descriptors, a dict of (T,) float arrays (degrees, metres, seconds).

    Angles: `{side}_elbow`, `{side}_knee` (180 = straight). Hand heights above the shoulder and
    the head: `{side}_hand_shoulder`, `{side}_hand_head`. Distances: `hands_distance`,
    `{side}_hand_body` (wrist to the chest). Torso: `lean_forward`, `lean_left` (pelvis->neck
    tilt), `twist` (shoulders' heading minus hips', + = to the left). Head: `head_pitch`
    and `head_tilt_left` (neck->head tilt forward / to the left, relative to the torso).
    Trajectory: `speed` (ground plane, m/s), `speed_forward`, `speed_left` (body frame),
    `heading` (unwrapped, radians), `turn_rate` (degrees/s, + = left), `pelvis_height`.
    Contacts: `{side}_contact` (0/1), `flight` (0/1: both feet off the ground). Waving:
    `{side}_wrist_lateral` (wrist relative to the elbow along the body's left axis, m),
    `{side}_wrist_height` (m), `{side}_hand_up` (0/1: wrist 5 cm or more above the elbow).
    """
    p = np.asarray(positions, dtype=np.float64)
    if p.ndim != 3 or p.shape[1:] != (len(J), 3):
        raise MotionError(f"positions must have shape (T, {len(J)}, 3), got {p.shape}")
    sp = smooth(p, fps, 0.1)                    # mocap jitter would split every clip
    left, forward = body_axes(sp)
    scale = body_scale(sp)
    d = {}
    for side in ("left", "right"):
        d[f"{side}_elbow"] = limb_angle(sp, f"{side}_shoulder", f"{side}_elbow", f"{side}_wrist")
        d[f"{side}_knee"] = limb_angle(sp, f"{side}_hip", f"{side}_knee", f"{side}_ankle")
        wrist = sp[:, J[f"{side}_wrist"]]
        d[f"{side}_hand_shoulder"] = wrist[:, 2] - sp[:, J[f"{side}_shoulder"], 2]
        d[f"{side}_hand_head"] = wrist[:, 2] - sp[:, J["head"], 2]
        d[f"{side}_hand_body"] = np.linalg.norm(wrist - sp[:, J["spine3"]], axis=-1)
        forearm = wrist - sp[:, J[f"{side}_elbow"]]
        d[f"{side}_wrist_lateral"] = np.sum(forearm * left, axis=-1)
        d[f"{side}_wrist_height"] = wrist[:, 2]
        d[f"{side}_hand_up"] = (forearm[:, 2] > 0.05 * scale).astype(np.float64)
    d["hands_distance"] = np.linalg.norm(sp[:, J["left_wrist"]] - sp[:, J["right_wrist"]],
                                         axis=-1)

    spine = sp[:, J["neck"]] - sp[:, J["pelvis"]]
    d["lean_forward"] = _signed_angle(spine, forward)
    d["lean_left"] = _signed_angle(spine, left)
    hips = sp[:, J["left_hip"]] - sp[:, J["right_hip"]]
    shoulders = sp[:, J["left_shoulder"]] - sp[:, J["right_shoulder"]]
    d["twist"] = np.degrees(_wrap(heading_of(np.cross(shoulders * [1, 1, 0], UP))
                                  - heading_of(np.cross(hips * [1, 1, 0], UP))))
    neck_head = sp[:, J["head"]] - sp[:, J["neck"]]
    spine_up = spine / np.maximum(np.linalg.norm(spine, axis=-1, keepdims=True), 1e-9)
    d["head_pitch"] = _signed_angle(neck_head, forward, spine_up)
    # The 22 joints give the head no facing direction (neck->head is nearly vertical), so the
    # head is described by its tilt only: forward (pitch, above) and sideways (roll).
    d["head_tilt_left"] = _signed_angle(neck_head, left, spine_up)

    root = sp[:, J["pelvis"]]
    vel = rate(root, fps) * np.array([1.0, 1.0, 0.0])
    d["speed"] = np.linalg.norm(vel, axis=-1)
    d["speed_forward"] = np.sum(vel * forward, axis=-1)
    d["speed_left"] = np.sum(vel * left, axis=-1)
    d["heading"] = np.unwrap(heading_of(forward))
    d["turn_rate"] = np.degrees(rate(smooth(d["heading"], fps, 0.5), fps))
    d["pelvis_height"] = root[:, 2]
    contacts = foot_contacts(p, fps)            # (T, 4): left ankle/toe, right ankle/toe
    d["left_contact"] = np.any(contacts[:, :2], axis=-1).astype(np.float64)
    d["right_contact"] = np.any(contacts[:, 2:], axis=-1).astype(np.float64)
    d["flight"] = ((d["left_contact"] == 0) & (d["right_contact"] == 0)).astype(np.float64)
    return d


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def turning_points(x, tolerance):
    """Frames where the signal x (T,) turns: DSO-Net's same-sign runs, made robust to noise.

    A run of one sign of the frame delta continues until the signal has come back by at least
    `tolerance` from the run's extreme; smaller reversals do not end it. Returns sorted frame
    indices including the first and last frame."""
    x = np.asarray(x, dtype=np.float64)
    T = x.shape[0]
    if T < 2:
        return np.array([0] * T, dtype=np.int64)
    s = np.sign(np.diff(x))
    nz = np.flatnonzero(s)
    # Candidates: the frames where the strict sign of the delta changes (zeros skipped).
    cand = nz[1:][s[nz[1:]] != s[nz[:-1]]] if nz.size > 1 else nz[:0]
    cand = np.concatenate([[0], cand, [T - 1]])
    pts = [0]
    trend, hi, lo, ext = 0, 0, 0, 0
    for i in cand[1:]:
        if trend == 0:
            hi = i if x[i] > x[hi] else hi
            lo = i if x[i] < x[lo] else lo
            if x[hi] - x[lo] >= tolerance:
                trend = 1 if lo < hi else -1
                start, ext = (lo, hi) if trend > 0 else (hi, lo)
                if start != pts[-1]:
                    pts.append(start)
        elif (x[i] - x[ext]) * trend > 0:
            ext = i
        elif (x[ext] - x[i]) * trend >= tolerance:
            pts.append(ext)
            trend, ext = -trend, i
    if trend != 0 and ext != pts[-1]:
        pts.append(ext)
    if pts[-1] != T - 1:
        pts.append(T - 1)
    return np.array(pts, dtype=np.int64)


def clips(x, fps, tolerance):
    """Clip descriptors of a signal: (T_c, 4) rows (start, end, S, V).

    S = x[end] - x[start] (intensity change), V = |S| / duration (per second), as DSO-Net's
    CD = (S, V); runs whose |S| is below `tolerance` are the still parts between movements."""
    x = np.asarray(x, dtype=np.float64)
    pts = turning_points(x, tolerance)
    if pts.size < 2:
        return np.zeros((0, 4))
    a, b = pts[:-1].copy(), pts[1:].copy()
    # Zero deltas belong to no movement: trim the still frames at both ends of each clip so
    # V is the speed of the movement itself, not diluted by the pause before it.
    eps = 0.02 * tolerance
    for k in range(a.size):
        seg = x[pts[k]:pts[k + 1] + 1]
        moved = np.flatnonzero(np.abs(seg - seg[0]) > eps)      # frames off the start value
        arrived = np.flatnonzero(np.abs(seg - seg[-1]) > eps)   # frames off the end value
        if moved.size and arrived.size:
            a[k] = pts[k] + moved[0] - 1
            b[k] = pts[k] + arrived[-1] + 1
    S = x[b] - x[a]
    V = np.abs(S) / np.maximum((b - a) / float(fps), 1e-9)
    return np.stack([a, b, S, V], axis=-1).astype(np.float64)


def time_bins(T, P):
    """P uniform bins (start, end) over T frames (DSO-Net's clip aggregation)."""
    edges = np.round(np.linspace(0, T, int(P) + 1)).astype(np.int64)
    return list(zip(edges[:-1].tolist(), edges[1:].tolist()))

