"""A procedural mannequin for the SMPL skeleton: one closed-piece mesh, skinned to the 22 bones.

    body = body_mesh(offsets)     # offsets (22, 3) in metres, contract axes (any height)
    body.vertices (N, 3), body.faces (F, 4), body.weights {joint: (indices, weights)},
    body.face_side (F,) 0 centre / 1 left / 2 right

Built from rounded, tapered capsules (elliptical in the torso) placed between the rest joints,
so it fits whatever proportions the armature has; radii scale with the skeleton's size. Near a
joint the two bones that meet there share the vertices (50/50 at the joint, fading to the own
bone over a fifth of the piece) so elbows and knees bend smoothly. No bpy: addon/body.py turns
it into a Blender object; tests check it here.
"""
from dataclasses import dataclass

import numpy as np

from .skeleton import JOINT_INDEX, JOINTS, REST_OFFSETS, rest_positions

SIDES = ("centre", "left", "right")
SEGMENTS = 14          # around each piece
CAP_RINGS = 4          # per rounded end
BLEND = 0.2            # fraction of a piece that blends with the neighbouring bone


# Pieces at the 1.75 m rest scale: (bone, from, to, radius at from, radius at to,
# cross-section width/depth ratio, blend with the parent bone at `from`, blend with the child
# bone at `to`). Points are joint names or (joint, (dx, dy, dz)) offsets from a joint.
PIECES = (
    ("pelvis", ("left_hip", (0.0, 0.0, 0.03)), ("right_hip", (0.0, 0.0, 0.03)),
     0.095, 0.095, 1.0, None, None),
    ("spine1", ("pelvis", (0, 0, 0.06)), "spine2", 0.105, 0.1, 1.3, "pelvis", "spine2"),
    ("spine2", "spine2", "spine3", 0.1, 0.115, 1.4, "spine1", "spine3"),
    ("spine3", ("spine3", (0, 0, -0.02)), ("neck", (0, 0, -0.05)), 0.115, 0.085, 1.65,
     "spine2", None),
    ("neck", ("neck", (0, 0, -0.06)), ("head", (0, 0, 0.02)), 0.045, 0.042, 1.0, "spine3",
     "head"),
    ("head", ("head", (0, -0.015, 0.05)), ("head", (0, -0.015, 0.1)), 0.085, 0.08, 0.9,
     None, None),
)
_LIMB = (
    # bone, from, to, r_from, r_to, blend parent, blend child
    ("collar", "collar", "shoulder", 0.06, 0.055, None, "shoulder"),
    ("shoulder", "shoulder", "elbow", 0.058, 0.045, "collar", "elbow"),
    ("elbow", "elbow", "wrist", 0.045, 0.034, "shoulder", "wrist"),
    ("wrist", "wrist", ("wrist", (0.085, 0.0, 0.0)), 0.034, 0.03, "elbow", None),
    ("hip", ("hip", (0.0, 0.0, 0.02)), "knee", 0.088, 0.058, "pelvis", "knee"),
    ("knee", "knee", "ankle", 0.056, 0.042, "hip", "ankle"),
    ("ankle", ("ankle", (0.0, 0.05, -0.04)), "foot", 0.042, 0.036, "knee", "foot"),
    ("foot", "foot", ("foot", (0.0, -0.07, 0.0)), 0.034, 0.03, "ankle", None),
)


def _limb_pieces():
    out = []
    for side, sign in (("left", 1.0), ("right", -1.0)):
        def name(n):
            return n if n in JOINT_INDEX else f"{side}_{n}"

        def point(p):
            if isinstance(p, str):
                return name(p)
            j, (dx, dy, dz) = p
            return (name(j), (sign * dx, dy, dz))
        for bone, a, b, ra, rb, bp, bc in _LIMB:
            out.append((name(bone), point(a), point(b), ra, rb, 1.0,
                        bp and name(bp), bc and name(bc)))
    return tuple(out)


ALL_PIECES = PIECES + _limb_pieces()


@dataclass
class BodyMesh:
    vertices: np.ndarray        # (N, 3) metres, contract axes, rest pose
    faces: np.ndarray           # (F, 4) vertex indices (quads; cap tips repeat a vertex)
    weights: dict               # joint -> (vertex indices (k,), weights (k,))
    face_side: np.ndarray       # (F,) index into SIDES


def side_of(joint):
    return SIDES.index(joint.split("_")[0]) if joint.startswith(("left_", "right_")) else 0


def _scale(offsets):
    """Size of this skeleton relative to the rest one (total bone length)."""
    ref = np.linalg.norm(REST_OFFSETS[1:], axis=-1).sum()
    return float(np.linalg.norm(offsets[1:], axis=-1).sum() / ref)


def _frame(axis):
    """Two unit vectors across `axis`: the first is as close to world X as it can be (the
    body's width), or to Z for pieces that lie along X (arms, pelvis)."""
    ref = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.7 else np.array([0.0, 0.0, 1.0])
    u = ref - axis * (ref @ axis)
    u /= np.linalg.norm(u)
    return u, np.cross(axis, u)


def capsule(a, b, ra, rb, width=1.0):
    """Vertices (N, 3), quad faces (F, 4) and the position t along a->b of each vertex (0 at a,
    1 at b; the rounded ends lie beyond). `width` stretches the cross-section along _frame's
    first vector."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    axis = b - a
    length = float(np.linalg.norm(axis))
    axis = axis / length
    u, v = _frame(axis)
    # rings: (distance along the axis from a, radius), from the tip behind a to the tip past b
    rings = []
    for k in range(CAP_RINGS, 0, -1):
        ang = np.pi / 2 * k / CAP_RINGS
        rings.append((-ra * np.sin(ang), ra * np.cos(ang)))
    rings += [(0.0, ra), (length, rb)]
    for k in range(1, CAP_RINGS + 1):
        ang = np.pi / 2 * k / CAP_RINGS
        rings.append((length + rb * np.sin(ang), rb * np.cos(ang)))
    phi = np.linspace(0.0, 2 * np.pi, SEGMENTS, endpoint=False)
    circle = np.cos(phi)[:, None] * u * width + np.sin(phi)[:, None] * v
    verts = np.concatenate([a + axis * d + r * circle for d, r in rings])
    t = np.repeat([d / length for d, _ in rings], SEGMENTS)
    n = SEGMENTS
    faces = []
    for r in range(len(rings) - 1):
        for s in range(n):
            s2 = (s + 1) % n
            faces.append((r * n + s, r * n + s2, (r + 1) * n + s2, (r + 1) * n + s))
    return verts, np.array(faces, dtype=np.int64), t


def _point(pos, p, scale):
    if isinstance(p, str):
        return pos[JOINT_INDEX[p]]
    joint, delta = p
    return pos[JOINT_INDEX[joint]] + scale * np.asarray(delta, float)


def _blend_weights(t, bone, parent, child):
    """{joint: weights (N,)} for a piece of `bone`: shared 50/50 at its joints."""
    own = np.ones_like(t)
    out = {}
    if parent:
        w = 0.5 * np.clip(1.0 - t / BLEND, 0.0, 1.0)
        out[parent] = w
        own -= w
    if child:
        w = 0.5 * np.clip((t - (1.0 - BLEND)) / BLEND, 0.0, 1.0)
        out[child] = w
        own -= w
    out[bone] = own
    return out


def body_mesh(offsets=REST_OFFSETS):
    """The mannequin for a skeleton with these rest offsets (CONTRACT.md section 3)."""
    offsets = np.asarray(offsets, dtype=np.float64)
    if offsets.shape != (len(JOINTS), 3) or not np.isfinite(offsets).all():
        raise ValueError(f"offsets must be finite (22, 3), got {offsets.shape}")
    pos = rest_positions(offsets)
    s = _scale(offsets)
    verts, faces, sides = [], [], []
    weights = {j: ([], []) for j in JOINTS}
    base = 0
    for bone, a, b, ra, rb, width, parent, child in ALL_PIECES:
        pa, pb = _point(pos, a, s), _point(pos, b, s)
        v, f, t = capsule(pa, pb, ra * s, rb * s, width)
        for joint, w in _blend_weights(t, bone, parent, child).items():
            keep = w > 0
            weights[joint][0].append(base + np.nonzero(keep)[0])
            weights[joint][1].append(w[keep])
        verts.append(v)
        faces.append(f + base)
        sides.append(np.full(len(f), side_of(bone)))
        base += len(v)
    vertices = np.concatenate(verts)
    # Stand on the ground like the skeleton: the soles touch z = 0, whatever the radii.
    vertices[:, 2] -= vertices[:, 2].min() - max(0.0, pos[:, 2].min())
    return BodyMesh(vertices, np.concatenate(faces), {
        j: (np.concatenate(ix) if ix else np.zeros(0, np.int64),
            np.concatenate(ws) if ws else np.zeros(0))
        for j, (ix, ws) in weights.items()}, np.concatenate(sides))

