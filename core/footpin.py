"""Feet kept planted on a retargeted rig (bpy-free), the optional IK pass of apply_to_rig.

On every run of frames where the SMPL ankle is in contact (core.motion.foot_contacts; toe-
only contact, the heel rising, leaves the ankle free), the rig's ankle is held at its mean
position over the run by two-bone IK on
the rig's hip and knee bones; the foot keeps its world orientation, and every frame outside
the runs is left exactly as it was. Poses here are the rig's armature-space bone rotations
G (T, B, 4) and heads (T, B, 3), as core.rigapply predicts them.
"""
import numpy as np

from . import numeric as N
from . import quat as Q
from .motion import foot_contacts

# foot_contacts' ankle column (left ankle, left toe, right ankle, right toe) per side
ANKLE_COLUMN = {"left_": 0, "right_": 2}


def contact_runs(mask, shortest=2):
    """[(start, stop)] of the True runs in a (T,) mask, at least `shortest` frames long."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    runs = zip(np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0])
    return [(int(s), int(e)) for s, e in runs if e - s >= shortest]


def _unit(v):
    return v / np.maximum(np.linalg.norm(v, axis=-1, keepdims=True), 1e-12)


def _angle(u, v):
    return N.arccos(np.clip(np.sum(_unit(u) * _unit(v), -1), -1.0, 1.0))


def two_bone_turns(pa, pb, pc, target, hinge):
    """World turns (Da, Db) of the upper (a -> b) and lower (b -> c) bone of a two-bone chain
    with joints pa, pb, pc (N, 3) that bring c onto target (N, 3) (clamped to reach),
    bending in the chain's own plane, about `hinge` (N, 3; the knee bends forward about the
    body's left axis) where the chain is straight: b' = pa + Da (pb - pa),
    c' = b' + Db (pc - pb)."""
    lab = np.linalg.norm(pb - pa, axis=-1)
    lbc = np.linalg.norm(pc - pb, axis=-1)
    lat = np.clip(np.linalg.norm(target - pa, axis=-1), np.abs(lab - lbc) + 1e-9,
                  (lab + lbc) * (1.0 - 1e-9))
    hip_now, knee_now = _angle(pc - pa, pb - pa), _angle(pa - pb, pc - pb)
    hip_new = N.arccos(np.clip((lab ** 2 + lat ** 2 - lbc ** 2) / (2 * lab * lat), -1, 1))
    knee_new = N.arccos(np.clip((lab ** 2 + lbc ** 2 - lat ** 2) / (2 * lab * lbc), -1, 1))
    bend = np.cross(pb - pa, pc - pa)                # the chain's plane normal
    straight = np.linalg.norm(bend, axis=-1) < 1e-6 * lab * lbc
    bend = _unit(np.where(straight[:, None], hinge, bend))
    r_hip = Q.from_axis_angle(bend, -(hip_new - hip_now))
    r_knee = Q.from_axis_angle(bend, -(knee_new - knee_now))
    # then swing the bent chain about the hip so its end points at the target
    c_bent = Q.rotate(r_hip, pb - pa) + Q.rotate(Q.mul(r_hip, r_knee), pc - pb)
    swing = Q.between(c_bent, target - pa)
    Da = Q.mul(swing, r_hip)
    return Da, Q.mul(Da, r_knee)


def _subtree(parents, b):
    out, stack = [], [b]
    while stack:
        k = stack.pop()
        out.append(k)
        stack += np.nonzero(parents == k)[0].tolist()
    return out


def pin_leg(G, heads, parents, hip, knee, ankle, contact, hinge):
    """(G, heads) with the ankle bone's head held on each contact run (a (T,) mask) at its
    mean over the run, by turning the hip and knee bones (hinge (T, 3): two_bone_turns);
    copies, frames off the runs untouched bit for bit."""
    G, heads = G.copy(), heads.copy()
    on = np.zeros(len(G), bool)
    target = np.zeros((len(G), 3))
    for s, e in contact_runs(contact):
        on[s:e] = True
        target[s:e] = heads[s:e, ankle].mean(axis=0)
    if not on.any():
        return G, heads
    pa, pb, pc = heads[on, hip], heads[on, knee], heads[on, ankle]
    Da, Db = two_bone_turns(pa, pb, pc, target[on], hinge[on])
    foot = set(_subtree(parents, ankle))
    shin = set(_subtree(parents, knee)) - foot
    knee_new = pa + Q.rotate(Da, pb - pa)
    reached = knee_new + Q.rotate(Db, pc - pb)     # the target, or as near as the leg reaches
    for d in _subtree(parents, hip):
        h = heads[on, d]
        if d in foot:                       # the foot keeps its world orientation
            heads[on, d] = h + (reached - pc)
        elif d in shin:
            heads[on, d] = knee_new + Q.rotate(Db, h - pb)
            G[on, d] = Q.normalize(Q.mul(Db, G[on, d]))
        else:
            if d != hip:
                heads[on, d] = pa + Q.rotate(Da, h - pa)
            G[on, d] = Q.normalize(Q.mul(Da, G[on, d]))
    return G, heads


def pin_feet(G, heads, parents, legs, positions, fps):
    """pin_leg on each side: legs {'left_': (hip, knee, ankle) bone indices, 'right_': ...},
    contacts from the SMPL world positions (T, 22, 3) at `fps`."""
    contacts = foot_contacts(positions, fps)
    left = heads[:, legs["left_"][0]] - heads[:, legs["right_"][0]]
    for side, (hip, knee, ankle) in legs.items():
        G, heads = pin_leg(G, heads, parents, hip, knee, ankle,
                           contacts[:, ANKLE_COLUMN[side]], left)
    return G, heads


def foot_slide(points, contact):
    """Horizontal travel (mean, max; units of points) between consecutive frames that are
    both in contact, of one foot point (T, 3), Z up."""
    both = contact[1:] & contact[:-1]
    if not both.any():
        return 0.0, 0.0
    step = np.linalg.norm(np.diff(points[:, :2], axis=0), axis=-1)[both]
    return float(step.mean()), float(step.max())
