"""The Motion value that flows between stages, forward kinematics and its operations.

A Motion is fps, the pelvis world translation (T, 3) and local unit quaternions (T, 22, 4)
(w, x, y, z; joint 0 is the pelvis' world rotation) on a skeleton given by rest offsets
(CONTRACT.md sections 1 and 3).
"""
import json
from dataclasses import dataclass, field

import numpy as np

from . import quat as Q
from .atomic import write_npz
from .errors import MotionError
from .skeleton import JOINTS, MIRROR, NUM_JOINTS, PARENTS, REST_OFFSETS, TOES, FEET

FORMAT = "smpl22-motion/1"


@dataclass
class Motion:
    fps: float
    root_translation: np.ndarray            # (T, 3)
    rotations: np.ndarray                   # (T, 22, 4)
    offsets: np.ndarray = field(default_factory=lambda: REST_OFFSETS.copy())
    meta: dict = field(default_factory=dict)

    @property
    def num_frames(self):
        return int(self.rotations.shape[0])

    @property
    def seconds(self):
        return self.num_frames / float(self.fps)

    def copy(self):
        return Motion(float(self.fps), self.root_translation.copy(), self.rotations.copy(),
                      self.offsets.copy(), json.loads(json.dumps(self.meta)))

    # ---- kinematics -------------------------------------------------------------------
    def global_rotations(self):
        return forward_rotations(self.rotations)

    def positions(self):
        """World joint positions (T, 22, 3) by forward kinematics."""
        return forward_kinematics(self.root_translation, self.rotations, self.offsets)

    # ---- operations -------------------------------------------------------------------
    def slice(self, start, stop):
        return Motion(self.fps, self.root_translation[start:stop].copy(),
                      self.rotations[start:stop].copy(), self.offsets.copy(), dict(self.meta))

    def resample(self, fps):
        return resample(self, fps)

    def mirrored(self):
        return mirror(self)

    def foot_contacts(self, **kw):
        return foot_contacts(self.positions(), self.fps, **kw)

    def grounded(self):
        return ground(self)


def forward_rotations(rotations):
    """Global (world) rotations of every joint from local ones, (T, 22, 4)."""
    g = np.empty_like(rotations)
    g[:, 0] = rotations[:, 0]
    for j in range(1, NUM_JOINTS):
        g[:, j] = Q.mul(g[:, PARENTS[j]], rotations[:, j])
    return g


def forward_kinematics(root_translation, rotations, offsets=REST_OFFSETS):
    """World joint positions (T, 22, 3). Vectorised over time, one pass over the joints;
    rotation matrices are faster than chained quaternion products here."""
    T = rotations.shape[0]
    local = Q.to_matrix(rotations)
    world = np.empty_like(local)
    world[:, 0] = local[:, 0]
    pos = np.empty((T, NUM_JOINTS, 3))
    pos[:, 0] = root_translation
    for j in range(1, NUM_JOINTS):
        p = PARENTS[j]
        world[:, j] = world[:, p] @ local[:, j]
        pos[:, j] = pos[:, p] + world[:, p] @ offsets[j]
    return pos


def resample_indices(num_frames, fps, new_fps):
    """Source frames i0, i1 and weights w (i0 + w) of each output frame when resampling
    num_frames from fps to new_fps over the same duration; w is exactly 0 at shared times."""
    duration = (num_frames - 1) / fps
    n = int(np.floor(duration * new_fps + 1e-6)) + 1
    src = np.arange(n) * (fps / new_fps)
    i0 = np.clip(np.floor(src + 1e-9).astype(int), 0, num_frames - 1)
    i1 = np.minimum(i0 + 1, num_frames - 1)
    w = np.clip(src - i0, 0.0, 1.0)
    w[np.abs(w) < 1e-9] = 0.0
    return i0, i1, w


def resample(motion, fps):
    """Resample to `fps`: linear root, slerped rotations; frames at shared times are exact."""
    fps = float(fps)
    if not np.isfinite(fps) or fps <= 0:
        raise MotionError(f"fps must be a positive number, got {fps}")
    T = motion.num_frames
    if T < 2 or abs(fps - motion.fps) < 1e-9:
        out = motion.copy()
        out.fps = fps
        return out
    i0, i1, w = resample_indices(T, motion.fps, fps)
    root = motion.root_translation[i0] * (1 - w[:, None]) + motion.root_translation[i1] * w[:, None]
    rots = Q.slerp(motion.rotations[i0], motion.rotations[i1], w[:, None])
    exact = w == 0.0
    rots[exact] = motion.rotations[i0[exact]]
    root[exact] = motion.root_translation[i0[exact]]
    return Motion(fps, root, rots, motion.offsets.copy(), dict(motion.meta))


def mirror(motion):
    """Mirror left/right across the YZ plane (x -> -x): swaps joints, reflects rotations."""
    rots = motion.rotations[:, MIRROR] * np.array([1.0, 1.0, -1.0, -1.0])
    root = motion.root_translation * np.array([-1.0, 1.0, 1.0])
    offs = motion.offsets[MIRROR] * np.array([-1.0, 1.0, 1.0])
    return Motion(motion.fps, root, rots, offs, dict(motion.meta))


def foot_contacts(positions, fps, height=0.05, speed=0.35):
    """Boolean contacts (T, 4) for left ankle, left toe, right ankle, right toe.

    A joint is in contact when it is within `height` m of the ground plus its own lowest
    height over the clip (ankles sit above the toes) and moves slower than `speed` m/s."""
    p = positions[:, list(FEET)]
    vel = np.zeros(p.shape[:2])
    if len(p) > 1:
        v = np.linalg.norm(np.diff(p, axis=0), axis=-1) * fps
        vel[1:] = v
        vel[0] = v[0]
    floor = np.minimum(np.min(p[..., 2], axis=0), 0.12)
    low = p[..., 2] < floor + height
    return low & (vel < speed)


def ground(motion):
    """Shift vertically so the lowest toe over the clip touches z = 0."""
    out = motion.copy()
    pos = motion.positions()
    out.root_translation[:, 2] -= float(np.min(pos[:, list(TOES), 2]))
    return out


# ---- contract .npz ----------------------------------------------------------------------
def save_npz(motion, path, with_positions=True):
    data = {
        "format": np.array(FORMAT),
        "fps": np.array(float(motion.fps)),
        "joint_names": np.array(JOINTS),
        "parents": PARENTS.copy(),
        "offsets": np.asarray(motion.offsets, dtype=np.float64),
        "root_translation": np.asarray(motion.root_translation, dtype=np.float64),
        "rotations": np.asarray(motion.rotations, dtype=np.float64),
        "meta": np.array(json.dumps(motion.meta, sort_keys=True)),
    }
    if with_positions:
        data["positions"] = motion.positions()
    write_npz(path, **data)          # never leave a half-written file behind


def load_npz(path):
    """Load and validate a contract .npz; errors name the file and the key."""
    path = str(path)
    try:
        z = np.load(path, allow_pickle=False)
    except FileNotFoundError:
        raise MotionError(f"{path}: file not found") from None
    except Exception as e:  # zipfile / pickle / format errors
        raise MotionError(f"{path}: not a motion .npz ({type(e).__name__}: {e})") from None
    with z:
        def get(key, required=True):
            if key not in z.files:
                if required:
                    raise MotionError(f"{path}: missing key '{key}'")
                return None
            try:
                return z[key]
            except Exception as e:
                raise MotionError(f"{path}: key '{key}' unreadable ({e})") from None

        fmt = str(get("format"))
        if fmt != FORMAT:
            raise MotionError(f"{path}: key 'format' is '{fmt}', expected '{FORMAT}'")
        fps_raw = np.asarray(get("fps"))
        if fps_raw.shape != () or fps_raw.dtype.kind not in "fiu":
            raise MotionError(f"{path}: key 'fps' must be one number")
        fps = float(fps_raw)
        if not np.isfinite(fps) or fps <= 0:
            raise MotionError(f"{path}: key 'fps' must be positive, got {fps}")
        names = tuple(str(n) for n in get("joint_names"))
        if names != JOINTS:
            raise MotionError(f"{path}: key 'joint_names' does not list the 22 SMPL joints in order")
        parents = np.asarray(get("parents"))
        if parents.shape != (NUM_JOINTS,) or not np.array_equal(parents, PARENTS):
            raise MotionError(f"{path}: key 'parents' does not match the SMPL hierarchy")
        offsets = _array(path, "offsets", get("offsets"), (NUM_JOINTS, 3))
        root = _array(path, "root_translation", get("root_translation"), (None, 3))
        rots = _array(path, "rotations", get("rotations"), (root.shape[0], NUM_JOINTS, 4))
        if root.shape[0] < 1:
            raise MotionError(f"{path}: key 'root_translation' has no frames")
        norm = np.linalg.norm(rots, axis=-1)
        bad = np.abs(norm - 1.0) > 1e-3
        if np.any(bad):
            t, j = np.argwhere(bad)[0]
            raise MotionError(f"{path}: key 'rotations' frame {t} joint {JOINTS[j]} is not a unit "
                              f"quaternion (norm {norm[t, j]:.4f})")
        rots = rots / norm[..., None]
        meta_raw = get("meta", required=False)
        meta = {}
        if meta_raw is not None:
            try:
                meta = json.loads(str(meta_raw))
            except json.JSONDecodeError as e:
                raise MotionError(f"{path}: key 'meta' is not JSON ({e})") from None
    return Motion(fps, root, rots, offsets, meta)


def _array(path, key, a, shape):
    a = np.asarray(a)
    if a.dtype.kind not in "fiu":
        raise MotionError(f"{path}: key '{key}' is not numeric")
    a = a.astype(np.float64)
    if a.ndim != len(shape) or any(s is not None and s != d for s, d in zip(shape, a.shape)):
        want = "(" + ", ".join("T" if s is None else str(s) for s in shape) + ")"
        raise MotionError(f"{path}: key '{key}' has shape {a.shape}, expected {want}")
    if not np.all(np.isfinite(a)):
        raise MotionError(f"{path}: key '{key}' contains NaN or infinite values")
    return a


def rest_motion(frames=1, fps=30.0, offsets=REST_OFFSETS):
    """A motion standing in the rest pose (useful for tests and as a default)."""
    rots = np.zeros((frames, NUM_JOINTS, 4))
    rots[..., 0] = 1.0
    root = np.repeat(np.asarray(offsets[0])[None], frames, axis=0).astype(np.float64)
    return Motion(float(fps), root, rots, np.array(offsets, dtype=np.float64))
