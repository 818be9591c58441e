"""Motion features for the evaluators: rig-independent, heading-invariant, per frame.

Computed from world joint positions only, so any contract .npz (real, retrieved or generated)
is featurised the same way. Frames are resampled to the training rate (core.dataset.TRAIN_FPS)
first: the evaluators were trained on the cache's clips.

Per frame (FEATURE_DIM = 137):
    22 x 3  joint positions relative to the pelvis' ground point, in the body's heading frame
            (x = character's left, y = forward, z = height above the ground)
    22 x 3  joint velocities in the heading frame (m/s)
    1       turn rate (rad/s, + = turning left)
    4       foot contacts (left ankle, left toe, right ankle, right toe)
"""
import numpy as np

from .analysis import heading
from .dataset import TRAIN_FPS
from .motion import foot_contacts, resample_indices

FEATURE_DIM = 22 * 3 * 2 + 1 + 4


def _to_heading_frame(v, yaw):
    """Rotate world vectors (T, J, 3) by -yaw so the body faces +y (forward)."""
    c, s = np.cos(yaw)[:, None], np.sin(yaw)[:, None]
    # at heading yaw, left = (cos, sin) and forward = (sin, -cos) on the ground plane
    x, y = v[..., 0], v[..., 1]
    left = c * x + s * y
    fwd = s * x - c * y
    return np.stack([left, fwd, v[..., 2]], axis=-1)


def frame_features(positions, fps):
    """(T, FEATURE_DIM) float32 features of world positions (T, 22, 3) sampled at `fps`."""
    positions = np.asarray(positions, dtype=np.float64)
    if abs(fps - TRAIN_FPS) > 1e-6:
        positions = _resample_positions(positions, fps, TRAIN_FPS)
        fps = TRAIN_FPS
    T = positions.shape[0]
    yaw = heading(positions)         # hips + shoulders, unwrapped (core.analysis)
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
    if positions.shape[0] < 2:
        return positions
    i0, i1, w = resample_indices(positions.shape[0], fps, new_fps)
    w = w[:, None, None]
    return positions[i0] * (1 - w) + positions[i1] * w
