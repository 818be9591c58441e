"""Vectorised unit-quaternion helpers, (w, x, y, z) order, broadcasting over leading axes."""
import numpy as np

from . import numeric as N

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


def normalize(q):
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def conj(q):
    return q * np.array([1.0, -1.0, -1.0, -1.0])


def mul(a, b):
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack([
        aw * bw - ax * bx - ay * by - az * bz,
        aw * bx + ax * bw + ay * bz - az * by,
        aw * by - ax * bz + ay * bw + az * bx,
        aw * bz + ax * by - ay * bx + az * bw,
    ], axis=-1)


def rotate(q, v):
    """Rotate vectors v (..., 3) by unit quaternions q (..., 4)."""
    w = q[..., :1]
    u = q[..., 1:]
    t = 2.0 * np.cross(u, v)
    return v + w * t + np.cross(u, t)


def to_matrix(q):
    w, x, y, z = np.moveaxis(q, -1, 0)
    return np.stack([
        np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
        np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
        np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
    ], axis=-2)


def from_matrix(m):
    """Rotation matrices (..., 3, 3) to unit quaternions with w >= 0 (Shepperd's method)."""
    m = np.asarray(m, dtype=np.float64)
    shape = m.shape[:-2]
    m = m.reshape(-1, 3, 3)
    tr = m[:, 0, 0] + m[:, 1, 1] + m[:, 2, 2]
    cand = np.stack([
        tr, m[:, 0, 0], m[:, 1, 1], m[:, 2, 2]], axis=-1)
    k = np.argmax(cand, axis=-1)
    q = np.empty((m.shape[0], 4))
    for case in range(4):
        s = k == case
        if not np.any(s):
            continue
        a = m[s]
        if case == 0:
            r = np.sqrt(1.0 + tr[s]) * 2
            q[s] = np.stack([0.25 * r, (a[:, 2, 1] - a[:, 1, 2]) / r,
                             (a[:, 0, 2] - a[:, 2, 0]) / r, (a[:, 1, 0] - a[:, 0, 1]) / r], -1)
        elif case == 1:
            r = np.sqrt(1.0 + a[:, 0, 0] - a[:, 1, 1] - a[:, 2, 2]) * 2
            q[s] = np.stack([(a[:, 2, 1] - a[:, 1, 2]) / r, 0.25 * r,
                             (a[:, 0, 1] + a[:, 1, 0]) / r, (a[:, 0, 2] + a[:, 2, 0]) / r], -1)
        elif case == 2:
            r = np.sqrt(1.0 + a[:, 1, 1] - a[:, 0, 0] - a[:, 2, 2]) * 2
            q[s] = np.stack([(a[:, 0, 2] - a[:, 2, 0]) / r, (a[:, 0, 1] + a[:, 1, 0]) / r,
                             0.25 * r, (a[:, 1, 2] + a[:, 2, 1]) / r], -1)
        else:
            r = np.sqrt(1.0 + a[:, 2, 2] - a[:, 0, 0] - a[:, 1, 1]) * 2
            q[s] = np.stack([(a[:, 1, 0] - a[:, 0, 1]) / r, (a[:, 0, 2] + a[:, 2, 0]) / r,
                             (a[:, 1, 2] + a[:, 2, 1]) / r, 0.25 * r], -1)
    q = normalize(q)
    q[q[:, 0] < 0] *= -1
    return q.reshape(shape + (4,))


def from_axis_angle(axis, angle):
    axis = np.asarray(axis, dtype=np.float64)
    axis = axis / np.linalg.norm(axis, axis=-1, keepdims=True)
    half = 0.5 * np.asarray(angle, dtype=np.float64)[..., None]
    return np.concatenate([np.cos(half), np.sin(half) * axis], axis=-1)


def between(a, b):
    """Shortest-arc rotation taking direction a onto direction b (..., 3)."""
    a = a / np.linalg.norm(a, axis=-1, keepdims=True)
    b = b / np.linalg.norm(b, axis=-1, keepdims=True)
    d = np.sum(a * b, axis=-1, keepdims=True)
    c = np.cross(a, b)
    q = np.concatenate([1.0 + d, c], axis=-1)
    # Opposite directions: rotate 180 degrees about any axis orthogonal to a.
    opp = (1.0 + d[..., 0]) < 1e-8
    if np.any(opp):
        ortho = np.cross(a[opp], np.array([1.0, 0.0, 0.0]))
        bad = np.linalg.norm(ortho, axis=-1) < 1e-6
        ortho[bad] = np.cross(a[opp][bad], np.array([0.0, 1.0, 0.0]))
        q[opp] = np.concatenate([np.zeros(ortho.shape[:-1] + (1,)), ortho], axis=-1)
    return normalize(q)


def angle(q):
    """Rotation angle in radians of unit quaternions."""
    return 2.0 * N.arccos(np.clip(np.abs(q[..., 0]), 0.0, 1.0))


def angle_between(a, b):
    """Angle in radians between the rotations a and b (atan2 form: no arccos error near 0)."""
    d = mul(conj(a), b)
    return 2.0 * N.arctan2(np.linalg.norm(d[..., 1:], axis=-1), np.abs(d[..., 0]))


def make_continuous(q, axis=0):
    """Flip signs along `axis` (time) so consecutive quaternions share a hemisphere."""
    q = np.moveaxis(np.array(q, dtype=np.float64), axis, 0)
    if q.shape[0] > 1:
        # frame t flips when it disagrees with frame t-1 as already flipped: the running
        # product of the raw neighbours' signs (exact: only multiplications by +-1)
        step = np.where(np.sum(q[1:] * q[:-1], axis=-1) < 0, -1.0, 1.0)
        q[1:] *= np.cumprod(step, axis=0)[..., None]
    return np.moveaxis(q, 0, axis)


def slerp(a, b, t):
    """Spherical interpolation between unit quaternions a and b at fractions t (broadcast)."""
    t = np.asarray(t, dtype=np.float64)[..., None]
    d = np.sum(a * b, axis=-1, keepdims=True)
    b = np.where(d < 0, -b, b)
    d = np.abs(d)
    theta = N.arccos(np.clip(d, -1.0, 1.0))
    sin = np.sin(theta)
    small = sin < 1e-6
    wa = np.where(small, 1.0 - t, np.sin((1.0 - t) * theta) / np.where(small, 1.0, sin))
    wb = np.where(small, t, np.sin(t * theta) / np.where(small, 1.0, sin))
    return normalize(wa * a + wb * b)


# Heading (yaw): radians about +Z, 0 = facing -Y (the rest pose), growing counter-clockwise
# seen from above, i.e. when the character turns to its left. The one definition: rotations,
# body axes, paths and metrics all read it from these two functions.

def heading_of(direction):
    """Heading of horizontal direction vectors (..., 2 or 3): 0 = -Y, + = turned left."""
    direction = np.asarray(direction)
    return N.arctan2(direction[..., 0], -direction[..., 1])


def yaw(q):
    """Heading of the forward axis -Y rotated by q (the pelvis' facing for a root rotation)."""
    f = rotate(q, np.broadcast_to(np.array([0.0, -1.0, 0.0]), q.shape[:-1] + (3,)))
    return heading_of(f)


def from_yaw(angle_rad):
    a = np.asarray(angle_rad, dtype=np.float64)
    return from_axis_angle(np.broadcast_to(np.array([0.0, 0.0, 1.0]), a.shape + (3,)), a)


def split_pelvis(q):
    """Pelvis world rotation = yaw about +Z (the trajectory part) * tilt/roll (the torso part):
    (yaw angle in radians, tilt quaternion)."""
    a = yaw(q)
    return a, mul(conj(from_yaw(a)), q)


def snapped_axes(left, up):
    """Rotation taking contract axes (X left, Y back, Z up) to the axis-aligned frame nearest
    to a rig's own `left` and `up` directions (Y-up imports, -X-left rigs); None when the two
    do not make a right-handed axis-aligned frame."""
    cols = []
    for v in (left, np.cross(up, left), up):
        axis = np.zeros(3)
        k = int(np.argmax(np.abs(v)))
        axis[k] = np.sign(v[k])
        cols.append(axis)
    m = np.stack(cols, axis=-1)
    if abs(np.linalg.det(m) - 1.0) > 1e-6:
        return None
    return from_matrix(m)

