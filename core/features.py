"""Motion features for the evaluators: rig-independent, heading-invariant, per frame.

Computed from world joint positions only, so any contract .npz (real, retrieved or generated)
is featurised the same way. Frames are resampled to EVAL_FPS first.

Per frame (FEATURE_DIM = 137):
    22 x 3  joint positions relative to the pelvis' ground point, in the body's heading frame
            (x = character's left, y = forward, z = height above the ground)
    22 x 3  joint velocities in the heading frame (m/s)
    1       turn rate (rad/s, + = turning left)
    4       foot contacts (left ankle, left toe, right ankle, right toe)
"""
import numpy as np

from .motion import foot_contacts
from .skeleton import JOINT_INDEX

EVAL_FPS = 20.0
FEATURE_DIM = 22 * 3 * 2 + 1 + 4

_LH, _RH = JOINT_INDEX["left_hip"], JOINT_INDEX["right_hip"]
_LS, _RS = JOINT_INDEX["left_shoulder"], JOINT_INDEX["right_shoulder"]


def heading(positions):
    """Body heading per frame (radians about +Z, 0 = facing -Y) from hips and shoulders."""
    across = (positions[:, _LH] - positions[:, _RH]) + (positions[:, _LS] - positions[:, _RS])
    # forward = across x up; facing -Y at rest (across = +X)
    fx, fy = across[:, 1], -across[:, 0]
    return np.arctan2(fx, -fy)


def _to_heading_frame(v, yaw):
    """Rotate world vectors (T, J, 3) by -yaw so the body faces +y (forward)."""
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    # facing -Y at yaw 0: forward = (-sin, -cos) rotated ... express in (left, forward, up)
    x, y = v[..., 0], v[..., 1]
    left = c * x + s * y
    fwd = s * x - c * y
    return np.stack([left, fwd, v[..., 2]], axis=-1)


def frame_features(positions, fps):
    """(T, FEATURE_DIM) float32 features of world positions (T, 22, 3) sampled at `fps`."""
    positions = np.asarray(positions, dtype=np.float64)
    if abs(fps - EVAL_FPS) > 1e-6:
        positions = _resample_positions(positions, fps, EVAL_FPS)
        fps = EVAL_FPS
    T = positions.shape[0]
    yaw = np.unwrap(heading(positions))
    ground = positions[:, :1].copy()
    ground[..., 2] = 0.0
    local = _to_heading_frame(positions - ground, yaw)
    vel = np.zeros_like(positions)
    if T > 1:
        vel[:-1] = np.diff(positions, axis=0) * fps
        vel[-1] = vel[-2]
    vel = _to_heading_frame(vel, yaw)
    turn = np.zeros(T)
    if T > 1:
        turn[:-1] = np.diff(yaw) * fps
        turn[-1] = turn[-2]
    contacts = foot_contacts(positions, fps).astype(np.float64)
    out = np.concatenate([local.reshape(T, -1), vel.reshape(T, -1), turn[:, None], contacts], 1)
    return out.astype(np.float32)


def motion_features(motion):
    """Features of a core.motion.Motion."""
    return frame_features(motion.positions(), motion.fps)


def _resample_positions(positions, fps, new_fps):
    T = positions.shape[0]
    if T < 2:
        return positions
    n = int(np.floor((T - 1) / fps * new_fps + 1e-6)) + 1
    src = np.arange(n) * (fps / new_fps)
    i0 = np.clip(np.floor(src + 1e-9).astype(int), 0, T - 1)
    i1 = np.minimum(i0 + 1, T - 1)
    w = (src - i0)[:, None, None]
    return positions[i0] * (1 - w) + positions[i1] * w
