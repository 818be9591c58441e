"""The generator's feature representation: a Motion <-> (T, FEATURES) array at the model's rate.

One definition of the channel layout, read by the training code, the sampler, the masks and
post-processing. Per frame (FEATURES = 141):

    0:3     root x, y (ground plane, metres, in the window's canonical frame), z (height)
    3:5     heading as (sin, cos) of core.quat.yaw (0 = facing -Y)
    5:11    pelvis tilt/roll (its world rotation with the heading removed), 6D
    11:137  local rotations of joints 1..21, 6D each (first two columns of the matrix)
    137:141 foot contacts (left ankle, left toe, right ankle, right toe), 0/1

Canonical frame: the window's first frame stands at the origin facing -Y, so the model sees
every clip from the same start; `canonical_transform` gives the rigid move in and out.

Parts own channels as CONTRACT.md section 2 says: the trajectory owns root and heading, the
torso owns the pelvis tilt/roll and the spine, each leg its joints and its foot contacts.
"""
import numpy as np

from .. import numeric as N
from .. import quat as Q
from ..motion import Motion, foot_contacts, forward_kinematics
from ..skeleton import NUM_JOINTS, PART_INDICES, PARTS, REST_OFFSETS

ROOT = slice(0, 3)
HEADING = slice(3, 5)
TILT = slice(5, 11)
JOINT0 = 11
CONTACTS = slice(137, 141)
FEATURES = 141


def joint_channels(j):
    """Channels of joint j's local rotation (j >= 1)."""
    return slice(JOINT0 + 6 * (j - 1), JOINT0 + 6 * j)


def _part_channels():
    out = {}
    for p in PARTS:
        ch = []
        for j in PART_INDICES[p]:
            if j != 0:
                ch += range(JOINT0 + 6 * (j - 1), JOINT0 + 6 * j)
        if p == "trajectory":
            ch += list(range(ROOT.start, HEADING.stop))
        if p == "torso":
            ch += list(range(TILT.start, TILT.stop))
        if p == "left_leg":
            ch += [137, 138]
        if p == "right_leg":
            ch += [139, 140]
        out[p] = np.array(sorted(ch), dtype=np.int64)
    return out


PART_CHANNELS = _part_channels()
assert sum(len(v) for v in PART_CHANNELS.values()) == FEATURES


def part_mask(parts):
    """(FEATURES,) bool: the channels the given parts own."""
    m = np.zeros(FEATURES, dtype=bool)
    for p in parts:
        m[PART_CHANNELS[p]] = True
    return m


# ---- rotations ----------------------------------------------------------------------------
def quat_to_6d(q):
    m = Q.to_matrix(q)
    return np.concatenate([m[..., :, 0], m[..., :, 1]], axis=-1)


def sixd_to_quat(d):
    """Gram-Schmidt of the two columns, then the matrix's quaternion (unit, w >= 0 sign kept
    continuous by the caller where it matters)."""
    a, b = d[..., :3], d[..., 3:6]
    x = a / np.maximum(np.linalg.norm(a, axis=-1, keepdims=True), 1e-8)
    b = b - np.sum(x * b, axis=-1, keepdims=True) * x
    y = b / np.maximum(np.linalg.norm(b, axis=-1, keepdims=True), 1e-8)
    z = np.cross(x, y)
    return Q.normalize(Q.from_matrix(np.stack([x, y, z], axis=-1)))


split_pelvis = Q.split_pelvis


# ---- canonical frame ----------------------------------------------------------------------
def canonical_transform(root0, yaw0):
    """(origin, yaw) of the rigid ground-plane move that puts a frame at root0 facing yaw0 at
    the origin facing -Y."""
    return np.array([root0[0], root0[1], 0.0]), float(yaw0)


def move(root, pelvis, origin, yaw):
    """Apply the inverse of a canonical transform's move: world -> canonical. Returns root,
    pelvis rotation."""
    c, s = np.cos(-yaw), np.sin(-yaw)
    d = root - origin
    x = c * d[..., 0] - s * d[..., 1]
    y = s * d[..., 0] + c * d[..., 1]
    out = np.stack([x, y, d[..., 2]], axis=-1)
    return out, Q.mul(Q.from_yaw(np.full(pelvis.shape[:-1], -yaw)), pelvis)


def unmove(root, pelvis, origin, yaw):
    """Canonical -> world (the inverse of `move`)."""
    c, s = np.cos(yaw), np.sin(yaw)
    x = c * root[..., 0] - s * root[..., 1]
    y = s * root[..., 0] + c * root[..., 1]
    out = np.stack([x, y, root[..., 2]], axis=-1) + origin
    return out, Q.mul(Q.from_yaw(np.full(pelvis.shape[:-1], yaw)), pelvis)


# ---- Motion <-> features ------------------------------------------------------------------
def encode(root, rotations, fps, offsets=REST_OFFSETS, contacts=None):
    """(T, FEATURES) float64 features of a motion already in its canonical frame (the caller
    moves it there). Contacts are detected by FK when not given."""
    T = rotations.shape[0]
    yaw, tilt = split_pelvis(rotations[:, 0])
    if contacts is None:
        contacts = foot_contacts(forward_kinematics(root, rotations, offsets), fps)
    out = np.empty((T, FEATURES))
    out[:, ROOT] = root
    out[:, HEADING] = np.stack([np.sin(yaw), np.cos(yaw)], -1)
    out[:, TILT] = quat_to_6d(tilt)
    out[:, JOINT0:CONTACTS.start] = quat_to_6d(rotations[:, 1:]).reshape(T, -1)
    out[:, CONTACTS] = contacts
    return out


def decode(x):
    """(root (T, 3), rotations (T, 22, 4), contacts (T, 4) bool) from features."""
    x = np.asarray(x, dtype=np.float64)
    T = x.shape[0]
    yaw = N.arctan2(x[:, 3], x[:, 4])
    rots = np.empty((T, NUM_JOINTS, 4))
    rots[:, 0] = Q.mul(Q.from_yaw(yaw), sixd_to_quat(x[:, TILT]))
    rots[:, 1:] = sixd_to_quat(x[:, JOINT0:CONTACTS.start].reshape(T, NUM_JOINTS - 1, 6))
    rots = Q.make_continuous(rots)
    return x[:, ROOT].copy(), rots, x[:, CONTACTS] > 0.5


def motion_to_features(motion, origin=None, yaw=None):
    """Features of a Motion in the canonical frame of its first frame (or of the given
    origin/yaw), and that (origin, yaw)."""
    if origin is None:
        origin, yaw = canonical_transform(motion.root_translation[0],
                                          Q.yaw(motion.rotations[0, 0]))
    root, pelvis = move(motion.root_translation, motion.rotations[:, 0], origin, yaw)
    rots = motion.rotations.copy()
    rots[:, 0] = pelvis
    return encode(root, rots, motion.fps, motion.offsets), (origin, yaw)


def features_to_motion(x, fps, origin=(0.0, 0.0, 0.0), yaw=0.0, offsets=REST_OFFSETS):
    root, rots, contacts = decode(x)
    root, rots[:, 0] = unmove(root, rots[:, 0], np.asarray(origin, dtype=np.float64), yaw)
    m = Motion(float(fps), root, rots, np.array(offsets, dtype=np.float64))
    return m, contacts


# ---- ground-plane frames of feature windows ---------------------------------------------
def frame_of(x, i=0):
    """(origin x, y; yaw) of frame i of a feature array: the frame a window starts in."""
    return np.array([x[i, 0], x[i, 1]]), float(N.arctan2(x[i, 3], x[i, 4]))


def reframe(x, origin, yaw):
    """Express features (..., F) relative to a ground frame at `origin` facing `yaw`: only root
    x, y and the heading depend on it (tilt and local rotations are yaw-invariant)."""
    x = np.array(x, dtype=np.float64)
    c, s = np.cos(-yaw), np.sin(-yaw)
    dx, dy = x[..., 0] - origin[0], x[..., 1] - origin[1]
    sn, cs = x[..., 3].copy(), x[..., 4].copy()
    x[..., 0], x[..., 1] = c * dx - s * dy, s * dx + c * dy
    x[..., 3], x[..., 4] = sn * c + cs * s, cs * c - sn * s
    return x


def unframe(x, origin, yaw):
    """The inverse of `reframe`."""
    x = np.array(x, dtype=np.float64)
    c, s = np.cos(yaw), np.sin(yaw)
    px, py = x[..., 0].copy(), x[..., 1].copy()
    sn, cs = x[..., 3].copy(), x[..., 4].copy()
    x[..., 0], x[..., 1] = c * px - s * py + origin[0], s * px + c * py + origin[1]
    x[..., 3], x[..., 4] = sn * c + cs * s, cs * c - sn * s
    return x
