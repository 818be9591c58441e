"""An SMPL motion onto any humanoid armature, and any armature's pose onto SMPL (bpy-free).

A rig here is what Blender's armature data holds, in armature space and units: bone names,
parents, rest heads and tails, rest rotations (each bone's rest matrix, Y along the bone).

Out (SMPL -> rig), in world space from each rig's rest: each mapped bone gets the SMPL joint's
world rotation relative to the T-pose, applied after the turn A that takes the SMPL T-pose bone
onto the rig's rest bone (A-pose arms, rolls, Y-up data all live in A and the rest rotation):
G_b = g_j * conj(A_j) * R_b, so the bone from b to its next mapped bone points exactly along
the SMPL bone. Bones in between and unmapped ones keep their rest pose relative to their parent.
The root follows the SMPL pelvis scaled by leg length, shifted vertically so the rig's toes
touch the floor where the SMPL toes do.
"""
from dataclasses import dataclass

import numpy as np

from . import footpin
from . import numeric as N
from . import quat as Q
from .errors import MotionError
from .retarget import (CONTACT_HEIGHT, _FROM_POSITIONS, resolve_mapping, retarget_joints,
                       two_vector)
from .rigmap import TIP_SUFFIX, classify
from .skeleton import JOINT_INDEX, JOINTS, NUM_JOINTS, PARENTS, TOES, children
from .skeleton import rest_positions as smpl_rest_positions

I = JOINT_INDEX
# Y-up file frame -> Blender's Z-up, as its BVH and FBX importers convert (core.bvh's too).
FILE_FRAME = Q.from_axis_angle([1.0, 0.0, 0.0], np.pi / 2)


@dataclass
class Rig:
    names: list                 # bone names
    parents: np.ndarray         # (B,) int, -1 for roots, parents listed before children
    heads: np.ndarray           # (B, 3) rest heads, armature space
    tails: np.ndarray           # (B, 3) rest tails
    rotations: np.ndarray       # (B, 4) rest rotations (bone -> armature space)
    path: str = "<armature>"

    def tipped(self):
        """(names, parents, rest points) with a tip joint at each leaf bone's tail."""
        leaves = [b for b in range(len(self.names)) if b not in set(self.parents.tolist())]
        names = list(self.names) + [self.names[b] + TIP_SUFFIX for b in leaves]
        parents = np.concatenate([self.parents, np.array(leaves, dtype=np.int64)])
        return names, parents, np.concatenate([self.heads, self.tails[leaves]]), leaves


class _Named:
    def __init__(self, names, parents, path):
        self.names, self.parents, self.path = names, parents, path


def up_rotation(points, names=None, posed=None):
    """Quaternion turning armature space so the figure stands along +Z: the axis from the
    feet to the head where names tell them (classify) and the rest stands clearly upright,
    else that axis in the posed frames (posed: (T, B, 3); a rest that is no standing figure,
    as Bandai's), else the axis of largest extent, pointing from the legs (few joints)
    towards the upper body (most joints)."""
    if names is not None:
        roles = [classify(n) for n in names[:len(points)]]
        head = [k for k, (s, r, h) in enumerate(roles) if r == "head" and not s and not h]
        feet = [k for k, (s, r, h) in enumerate(roles) if r in ("ankle", "toe") and s and not h]
        if head and feet:
            d = points[head[0]] - points[feet].mean(axis=0)
            a = np.sort(np.abs(d))
            lying = a[2] < 2.0 * a[1] or int(np.argmax(np.abs(d))) == 0   # X is no up axis
            if lying and posed is not None:
                d = np.median(posed[:, head[0]] - posed[:, feet].mean(axis=1), axis=0)
            return _axis_to_z(d)
    ext = np.ptp(points, axis=0)
    k = int(np.argmax(ext))
    mid = 0.5 * (points[:, k].max() + points[:, k].min())
    d = np.zeros(3)
    d[k] = 1.0 if points[:, k].mean() >= mid else -1.0
    return _axis_to_z(d)


def _axis_to_z(d):
    """The quarter turn taking the dominant axis of d to +Z."""
    k = int(np.argmax(np.abs(d)))
    up = np.zeros(3)
    up[k] = np.sign(d[k])
    return Q.between(up, np.array([0.0, 0.0, 1.0]))


def map_rig(rig, mapping="auto"):
    """{smpl joint: bone index or None} of a rig (auto, a preset, a dict or a JSON path);
    a toe-less foot maps its toe to None (its tail is still used for the floor)."""
    names, parents, points, _ = rig.tipped()
    up = up_rotation(points[:len(rig.names)], names)
    rest = Q.rotate(up, points)
    named = _Named(names, parents, rig.path)
    _, idx = resolve_mapping(named, mapping, rest=rest)
    return {j: (i if i is not None and i < len(rig.names) else None) for j, i in idx.items()}, \
        {j: i for j, i in idx.items() if i is not None and i >= len(rig.names)}


def contract_frame(rig, idx):
    """Quaternion C taking contract axes (X left, Z up) to the rig's armature axes, read
    from its rest (left = right hip -> left hip, up = pelvis -> chest) and snapped to the
    nearest axis-aligned frame."""
    h = rig.heads
    C = Q.snapped_axes(h[idx["left_hip"]] - h[idx["right_hip"]],
                       h[idx["spine3"]] - h[idx["pelvis"]])
    if C is None:
        raise MotionError(f"{rig.path}: cannot tell its up and left axes from the rest pose")
    return C


def _next_mapped(j, idx):
    """The first mapped SMPL joint below j along its main chain (spine first), or None."""
    ch = (I["spine1"],) if JOINTS[j] == "pelvis" else children(j)
    while ch:
        c = ch[0]
        if idx.get(JOINTS[c]) is not None:
            return c
        ch = children(c)
    return None


def _across(points, idx, side_joints):
    """Left-minus-right vector between the first mapped joint of each side list."""
    out = []
    for side in ("left_", "right_"):
        j = next((side + n for n in side_joints if idx.get(side + n) is not None), None)
        if j is None:
            return None
        out.append(points(j))
    return out[0] - out[1]


def _alignments(rig, idx, C, smpl_rest):
    """A (22, 4): the turn taking each SMPL T-pose bone onto the rig's rest bone (contract
    axes); joints without a mapped bone below take their parent's."""
    heads = Q.rotate(Q.conj(C)[None], rig.heads)
    A = np.tile(Q.IDENTITY, (NUM_JOINTS, 1))
    for j, name in enumerate(JOINTS):
        n = _next_mapped(j, idx) if idx.get(name) is not None else None
        if n is None:
            A[j] = A[PARENTS[j]] if PARENTS[j] >= 0 else Q.IDENTITY
            continue
        ds, dt = smpl_rest[n] - smpl_rest[j], heads[idx[JOINTS[n]]] - heads[idx[name]]
        if name in _FROM_POSITIONS:
            sides = ("hip",) if name == "pelvis" else ("collar", "shoulder")
            a_t = _across(lambda k: heads[idx[k]], idx, sides)
            a_s = _across(lambda k: smpl_rest[I[k]], idx, sides)
            A[j] = two_vector(ds, a_s, dt, a_t)
        else:
            A[j] = Q.between(ds, dt)
    return A


@dataclass
class RigPose:
    basis: np.ndarray           # (T, B, 4) pose-bone rotations (matrix_basis), w >= 0 first
    keyed: list                 # bone indices to key (mapped bones and their ancestors)
    root: int                   # the bone that carries the root motion (the mapped pelvis)
    location: np.ndarray        # (T, 3) that bone's pose location (its rest frame, rig units)
    heads: np.ndarray           # (T, B, 3) predicted pose heads, armature space
    mapping: dict               # smpl joint -> bone name or None
    scale: float                # rig units per SMPL metre (leg-length ratio)
    world: np.ndarray = None    # (T, B, 4) predicted pose rotations, armature space


def _ground(rig_toes, smpl_toes, contact_height):
    """Vertical shift (rig units) putting the rig's toes where the SMPL toes are on the SMPL
    contact frames (the middle of the range of differences)."""
    contact = smpl_toes < contact_height
    if not contact.any():
        return -float(rig_toes.min())
    diff = smpl_toes[contact] - rig_toes[contact]
    return float(0.5 * (diff.min() + diff.max()))


def apply_motion(motion, rig, mapping="auto", pin_feet=False):
    """RigPose playing `motion` (contract frame, metres) on `rig`. The rig's rest is read,
    never changed; the motion plays in the rig's contract frame (its object's placement).
    pin_feet: the rig's ankles held where the SMPL feet are in contact (core.footpin)."""
    idx, tips = map_rig(rig, mapping)
    C = contract_frame(rig, idx)
    smpl_rest = smpl_rest_positions(motion.offsets)
    A = _alignments(rig, idx, C, smpl_rest)
    T, B = motion.num_frames, len(rig.names)
    g = motion.global_rotations()
    P = motion.positions()
    # Everything below in armature axes: G_b = C g_j C^-1 * C conj(A_j) C^-1 * R_b.
    Cb = np.broadcast_to(C, (T, 4))
    R = rig.rotations
    G = np.empty((T, B, 4))
    bone_joint = {b: j for j, b in ((I[n], i) for n, i in idx.items()) if b is not None}
    heads = np.empty((T, B, 3))
    leg = lambda pts: float(np.linalg.norm(pts[1] - pts[0]) + np.linalg.norm(pts[2] - pts[1]))
    scale = np.mean([leg(rig.heads[[idx[s + k] for k in ("hip", "knee", "ankle")]]) /
                     leg(smpl_rest[[I[s + k] for k in ("hip", "knee", "ankle")]])
                     for s in ("left_", "right_")])
    pelvis = idx["pelvis"]
    root = Q.rotate(Cb, scale * (P[:, 0] - smpl_rest[0])) + rig.heads[pelvis]
    for b in range(B):
        p = rig.parents[b]
        if b in bone_joint:
            j = bone_joint[b]
            w = Q.mul(Q.mul(Cb, g[:, j]), Q.mul(Q.conj(A[j]), Q.conj(C)))
            G[:, b] = Q.mul(w, np.broadcast_to(R[b], (T, 4)))
        elif p >= 0:
            G[:, b] = Q.mul(G[:, p], np.broadcast_to(Q.mul(Q.conj(R[p]), R[b]), (T, 4)))
        else:
            G[:, b] = R[b]
        if b == pelvis:
            heads[:, b] = root
        elif p >= 0:
            heads[:, b] = heads[:, p] + Q.rotate(
                Q.mul(G[:, p], np.broadcast_to(Q.conj(R[p]), (T, 4))),
                np.broadcast_to(rig.heads[b] - rig.heads[p], (T, 3)))
        else:
            heads[:, b] = rig.heads[b]
    # Floor: the rig's toes (toe bone heads, else the foot's tail) against the SMPL toes.
    up = Q.rotate(C, np.array([0.0, 0.0, 1.0]))
    rig_toes = np.stack([_toe_point(rig, idx, tips, G, heads, side) @ up
                         for side in ("left_", "right_")], axis=-1)
    smpl_toes = P[:, list(TOES), 2]
    dz = _ground(rig_toes, scale * smpl_toes, scale * CONTACT_HEIGHT)
    heads += dz * up
    root = root + dz * up
    if pin_feet:        # the optional IK pass: the rig's ankles held on the contact runs
        legs = {s: tuple(idx[s + k] for k in ("hip", "knee", "ankle"))
                for s in ("left_", "right_")}
        G, heads = footpin.pin_feet(G, heads, rig.parents, legs, P, motion.fps)
    basis = np.empty((T, B, 4))
    for b in range(B):
        p = rig.parents[b]
        rel = Q.conj(R[b]) if p < 0 else Q.mul(Q.conj(R[b]), R[p])
        local = G[:, b] if p < 0 else Q.mul(Q.conj(G[:, p]), G[:, b])
        basis[:, b] = Q.mul(np.broadcast_to(rel, (T, 4)), local)
    basis = Q.make_continuous(Q.normalize(basis), axis=0)
    basis[:, basis[0, :, 0] < 0] *= -1
    # The pelvis bone's location: its ancestors stay at rest, so head = rest head + R_b loc.
    location = Q.rotate(np.broadcast_to(Q.conj(R[pelvis]), (T, 4)), root - rig.heads[pelvis])
    keyed = sorted({a for b in bone_joint for a in _ancestors(rig.parents, b)})
    names = {j: (None if i is None else rig.names[i]) for j, i in idx.items()}
    return RigPose(basis, keyed, pelvis, location, heads, names, float(scale), G)


def _ancestors(parents, b):
    out = []
    while b >= 0:
        out.append(b)
        b = int(parents[b])
    return out


def _toe_point(rig, idx, tips, G, heads, side):
    """Pose position of the toe: the toe bone's head, else the foot bone's tail."""
    toe = idx.get(side + "foot")
    if toe is not None:
        return heads[:, toe]
    ankle = idx[side + "ankle"]
    T = len(G)
    return heads[:, ankle] + Q.rotate(
        Q.mul(G[:, ankle], np.broadcast_to(Q.conj(rig.rotations[ankle]), (T, 4))),
        np.broadcast_to(rig.tails[ankle] - rig.heads[ankle], (T, 3)))


def direction_errors(motion, rig, pose):
    """Degrees (T, 22) between each mapped rig bone (head -> next mapped bone's head, from
    pose.heads) and the SMPL bone (joint -> the same next joint); NaN where unmapped."""
    idx = {j: (None if n is None else rig.names.index(n)) for j, n in pose.mapping.items()}
    C = contract_frame(rig, idx)
    P = Q.rotate(np.broadcast_to(C, motion.positions().shape[:-1] + (4,)), motion.positions())
    out = np.full((motion.num_frames, NUM_JOINTS), np.nan)
    for j, name in enumerate(JOINTS):
        n = _next_mapped(j, idx) if idx.get(name) is not None else None
        if n is None:
            continue
        u = pose.heads[:, idx[JOINTS[n]]] - pose.heads[:, idx[name]]
        v = P[:, n] - P[:, j]
        cos = np.sum(u * v, -1) / np.linalg.norm(u, axis=-1) / np.linalg.norm(v, axis=-1)
        out[:, j] = np.degrees(N.arccos(np.clip(cos, -1.0, 1.0)))
    return out


def pose_to_smpl(rig, heads, rotations, fps, mapping="auto", tails=None):
    """SMPL Motion of an animated armature: heads (T, B, 3) and rotations (T, B, 4) of each
    posed bone in armature space (pose_bone.matrix), tails (T, B, 3) for the leaf bones' tips
    (optional). The same retargeting as a BVH: world joints, rest calibration."""
    names, parents, points, leaves = rig.tipped()
    up = up_rotation(points[:len(rig.names)], names, heads)
    rest_pts = Q.rotate(up, points)
    named = _Named(names, parents, rig.path)
    preset, idx = resolve_mapping(named, mapping, rest=rest_pts)
    if tails is None:       # tips rigid with their bone
        tails = heads + Q.rotate(Q.mul(rotations, np.broadcast_to(Q.conj(rig.rotations),
                                                                   rotations.shape)),
                                 np.broadcast_to(rig.tails - rig.heads, heads.shape))
    pos = np.concatenate([heads, tails[:, leaves]], axis=1)
    # Orientations as a BVH's joint frames: relative to the rest, times the file frame that
    # Blender's BVH / FBX importers turn Y-up files by (a quarter about X). Stored preset
    # calibrations (Bandai) then hold for an imported clip; rest calibration is unaffected.
    rel = Q.mul(rotations, np.broadcast_to(Q.conj(rig.rotations), rotations.shape))
    rel = np.concatenate([rel, rel[:, leaves]], axis=1)
    file_frame = Q.mul(up, FILE_FRAME)
    pos = Q.rotate(np.broadcast_to(up, rel.shape), pos)
    rot = Q.mul(Q.mul(np.broadcast_to(up, rel.shape), rel),
                np.broadcast_to(FILE_FRAME, rel.shape))
    rest_rot = np.tile(file_frame, (len(names), 1))
    meta = {"source_armature": rig.path, "mapping": preset}
    return retarget_joints(pos, rot, (rest_pts, rest_rot), idx, preset, fps, None, meta,
                           rig.path)


# ---- Rigify generated rigs -----------------------------------------------------------------
# A generated rig's deform (DEF-) bones copy its ORG- bones, which keep the meta-rig's bones
# and rests; the ORG bones follow the FK (or IK) controls through MCH- helper bones. The motion
# is solved on the ORG skeleton (the meta-rig's structure), then either every DEF bone is keyed
# rigid with its ORG bone (its constraints keyed off), or each FK control is given its ORG
# bone's world turn and converted to its pose rotation through its real parent chain (Link).
RIGIFY_MODES = ("FK", "DEF")


@dataclass
class Link:
    """How a pose bone's armature-space transform follows its parent and constraints, as
    far as the control solve needs: inherit (use_inherit_rotation) and follow, the
    constraints in order as (kind, target bone index, influence) with kind 'rotation' (copy
    the target's rotation, no offset), 'transforms' (copy its whole transform), 'local' (copy
    the target's local transform: nothing while the target stays at rest) or 'child'
    (Armature constraint: as if parented to the target). kind 'unsupported:<type>' marks a
    constraint the solve cannot model; it is an error only on a chain the solve walks."""
    inherit: bool = True
    follow: tuple = ()


def is_rigify_generated(rig):
    """A generated Rigify rig: ORG- and DEF- bones beside each other (the meta-rig has
    neither)."""
    return any(n.startswith("ORG-") for n in rig.names) and \
        any(n.startswith("DEF-") for n in rig.names)


def org_view(rig):
    """(Rig of the ORG- bones with the meta-rig's parents, their indices in rig): the real
    parent is the nearest ORG ancestor, else the ORG bone whose tail is at the bone's head
    (Rigify's spine ORG bones hang from FK and tweak controls)."""
    org = [b for b, n in enumerate(rig.names) if n.startswith("ORG-")]
    pos = {b: k for k, b in enumerate(org)}
    size = float(np.ptp(rig.heads, axis=0).max())
    parents = []
    for b in org:
        p = int(rig.parents[b])
        while p >= 0 and p not in pos:
            p = int(rig.parents[p])
        if p < 0:
            d = np.linalg.norm(rig.tails[org] - rig.heads[b], axis=-1)
            d[pos[b]] = np.inf
            k = int(np.argmin(d))
            p = org[k] if d[k] < 1e-4 * size and org[k] not in _descendants(rig, b) else -1
        parents.append(pos.get(p, -1))
    view = Rig([rig.names[b] for b in org], np.array(parents), rig.heads[org], rig.tails[org],
               rig.rotations[org], rig.path)
    # parents before children, as Rig promises
    order = _parent_order(view.parents)
    back = {o: k for k, o in enumerate(order)}
    view = Rig([view.names[o] for o in order],
               np.array([back[view.parents[o]] if view.parents[o] >= 0 else -1 for o in order]),
               view.heads[order], view.tails[order], view.rotations[order], rig.path)
    return view, [org[o] for o in order]


def _descendants(rig, b):
    out, stack = set(), [b]
    while stack:
        k = stack.pop()
        kids = np.nonzero(rig.parents == k)[0].tolist()
        out.update(kids)
        stack += kids
    return out


def _parent_order(parents):
    out, done = [], set()
    while len(out) < len(parents):
        for k, p in enumerate(parents):
            if k not in done and (p < 0 or p in done):
                out.append(k)
                done.add(k)
    return out


def _fk_control(rig, links, name):
    """The FK control of one ORG bone: 'thigh_fk.L' for ORG-thigh.L, 'spine_fk.001' for
    ORG-spine.001; else the control its first copied target hangs from (shoulder.L, head,
    neck for ORG-spine.004 that copies a neck tweak); None if there is none."""
    base = name[len("ORG-"):]
    stem, dot, rest = base.partition(".")
    index = {n: k for k, n in enumerate(rig.names)}
    fk = f"{stem}_fk{dot}{rest}"
    if fk in index:
        return index[fk]
    b = index[name]
    for kind, t, _ in links[b].follow:
        if kind == "transforms":
            while t >= 0 and rig.names[t].startswith(("MCH-", "ORG-", "DEF-", "tweak_")):
                t = int(rig.parents[t])
            return t if t >= 0 and "_ik" not in rig.names[t] else None
    return None


class _Poser:
    """Armature-space rotations W (T, 4) and heads H (T, 3) of a rig's bones: fixed ones as
    given, the others through their parent and constraints (Link), or at rest."""

    def __init__(self, rig, links, fixed, T, current=None):
        """current: (rotations (B, 4), heads (B, 3)) of the pose the rig holds now: the
        bones not fixed keep it (DEF mode); None: they are evaluated from the rest."""
        self.rig, self.links, self.T, self.current = rig, links, T, current
        self.done, self.fixed = dict(fixed), set(fixed)

    def rest(self, b):
        rot, head = self.current or (self.rig.rotations, self.rig.heads)
        return (np.broadcast_to(rot[b], (self.T, 4)), np.broadcast_to(head[b], (self.T, 3)))

    def rigid(self, b, p):
        """b's transform rigid with p's pose (b's rest relative to p's rest)."""
        R, h = self.rig.rotations, self.rig.heads
        Wp, Hp = self.get(p)
        turn = Q.mul(Wp, np.broadcast_to(Q.conj(R[p]), (self.T, 4)))
        return (Q.mul(turn, np.broadcast_to(R[b], (self.T, 4))),
                Hp + Q.rotate(turn, np.broadcast_to(h[b] - h[p], (self.T, 3))))

    def get(self, b):
        if b in self.done:
            return self.done[b]
        p = int(self.rig.parents[b])
        if self.current is not None or p < 0:
            self.done[b] = self.rest(b)
            return self.done[b]
        W, H = self.rigid(b, p)
        link = self.links[b]
        if not link.inherit:
            W = np.broadcast_to(self.rig.rotations[b], (self.T, 4))
        for kind, t, w in link.follow:
            if kind.startswith("unsupported"):
                raise MotionError(f"{self.rig.path}: cannot solve the controls through bone "
                                  f"'{self.rig.names[b]}' ({kind.split(':', 1)[-1]} "
                                  f"constraint)")
            if kind == "child":
                W, H = self.rigid(b, t)
                continue
            if kind == "local":
                if t in self.fixed:
                    raise MotionError(f"{self.rig.path}: bone '{self.rig.names[b]}' copies the "
                                      f"local pose of a keyed control '{self.rig.names[t]}'")
                continue
            Wt, Ht = self.get(t)
            W = Q.slerp(W, Wt, w)
            if kind == "transforms":
                H = (1.0 - w) * H + w * Ht
        self.done[b] = (np.asarray(W), np.asarray(H))
        return self.done[b]

    def basis(self, b):
        """Pose rotation (matrix_basis) and location of b for its fixed transform."""
        R, h = self.rig.rotations, self.rig.heads
        W, H = self.done[b]
        p = int(self.rig.parents[b])
        T = self.T
        if p < 0:
            Wp, Hp, Rp, hp = (np.broadcast_to(Q.IDENTITY, (T, 4)), np.zeros((T, 3)),
                              Q.IDENTITY, np.zeros(3))
        else:
            (Wp, Hp), Rp, hp = self.get(p), R[p], h[p]
        turn = Q.mul(Wp, np.broadcast_to(Q.conj(Rp), (T, 4)))      # parent's turn from rest
        if not self.links[b].inherit:
            turn = np.broadcast_to(Q.IDENTITY, (T, 4))
        frame = Q.mul(turn, np.broadcast_to(R[b], (T, 4)))           # b's frame, basis = 1
        rot = Q.mul(Q.conj(frame), W)
        rest_head = Hp + Q.rotate(turn, np.broadcast_to(h[b] - hp, (T, 3)))
        loc = Q.rotate(Q.conj(frame), H - rest_head)
        return rot, loc


@dataclass
class RigifyPose:
    rotations: dict             # bone index -> (T, 4) pose rotation (w >= 0 first, no flips)
    locations: dict             # bone index -> (T, 3) pose location
    switches: list              # bone indices whose 'IK_FK' property is keyed to 1 (FK)
    deform: list                # DEF bone indices: their constraints' influence is keyed
    influence: float            # to this: 0 (DEF mode: they play their keys) or 1 (FK)
    mapping: dict               # smpl joint -> the DEF bone that follows it, or None
    org_pose: RigPose           # the solve on the ORG skeleton


def _owner(rig, b, org_index):
    """The ORG bone a DEF bone copies: ORG-<name>, ORG-<name less a .00n segment number>,
    else its nearest ORG ancestor."""
    name = rig.names[b][len("DEF-"):]
    for n in (name, name.rsplit(".", 1)[0] if name.rsplit(".", 1)[-1].isdigit() else None):
        if n and "ORG-" + n in org_index:
            return org_index["ORG-" + n]
    p = int(rig.parents[b])
    while p >= 0 and p not in org_index.values():
        p = int(rig.parents[p])
    return p if p >= 0 else None


def _finish(q):
    q = Q.make_continuous(Q.normalize(q), axis=0)
    return q * np.where(q[0, 0] < 0, -1.0, 1.0)


def apply_rigify(motion, rig, links, mode="FK", mapping="auto", switches=(), pin_feet=False,
                 current=None):
    """RigifyPose playing `motion` on a generated Rigify rig (Rig of all its bones, links
    per bone). mode 'FK': the FK controls and the 'torso' master keyed, the IK/FK switches
    (bone indices with an 'IK_FK' property) keyed to FK; 'DEF': every DEF bone keyed rigid
    with its ORG bone and its constraints keyed off, hanging from the bones they hang from
    as those stand now (current: rotations (B, 4), heads (B, 3), the rest if None). In both
    modes the DEF bones follow the SMPL bones; each action keys the DEF constraints' influence
    (FK: 1, DEF: 0), so either action plays right after the other."""
    if mode not in RIGIFY_MODES:
        raise MotionError(f"Rigify mode '{mode}': one of {', '.join(RIGIFY_MODES)}")
    if not is_rigify_generated(rig):
        raise MotionError(f"{rig.path} is no generated Rigify rig (no ORG- and DEF- bones): "
                          f"generate it from its meta-rig, or apply to its bones directly")
    view, org = org_view(rig)
    pose = apply_motion(motion, view, mapping, pin_feet)
    T = motion.num_frames
    org_index = {rig.names[b]: b for b in org}
    turn = {b: Q.mul(pose.world[:, k], np.broadcast_to(Q.conj(view.rotations[k]), (T, 4)))
            for k, b in enumerate(org)}
    head = {b: pose.heads[:, k] for k, b in enumerate(org)}

    def follow(b, o):
        """b rigid with ORG bone o in the solved pose."""
        return (Q.mul(turn[o], np.broadcast_to(rig.rotations[b], (T, 4))),
                head[o] + Q.rotate(turn[o], np.broadcast_to(rig.heads[b] - rig.heads[o],
                                                            (T, 3))))
    deform = {}
    for b, n in enumerate(rig.names):
        if n.startswith("DEF-"):
            o = _owner(rig, b, org_index)
            if o is not None:
                deform[b] = o
    names = {j: (None if n is None else "DEF-" + n[len("ORG-"):]) for j, n in
             pose.mapping.items()}
    names = {j: (n if n in rig.names else None) for j, n in names.items()}
    if mode == "DEF":
        fixed = {b: follow(b, o) for b, o in deform.items()}
        poser = _Poser(rig, links, fixed, T,
                       current or (rig.rotations, rig.heads))
        rots, locs = {}, {}
        for b in deform:
            r, loc = poser.basis(b)
            rots[b] = _finish(r)
            if int(rig.parents[b]) not in deform:   # hangs from a bone that stays at rest
                locs[b] = loc
        return RigifyPose(rots, locs, [], sorted(deform), 0.0, names, pose)
    keyed_org = [org[k] for k in pose.keyed]
    controls = {}
    for o in keyed_org:
        c = _fk_control(rig, links, rig.names[o])
        if c is None:
            raise MotionError(f"{rig.path}: no FK control for '{rig.names[o]}' (expected "
                              f"'{_fk_name(rig.names[o])}'): regenerate the rig or apply to "
                              f"its DEF bones")
        controls.setdefault(c, o)               # the first (upper) ORG bone wins
    fixed = {c: follow(c, o) for c, o in controls.items()}
    index = {n: k for k, n in enumerate(rig.names)}
    master = index.get("torso")
    if master is None:
        raise MotionError(f"{rig.path}: no 'torso' control (Rigify's spine master)")
    Wm, _ = follow(master, org_index[pose.mapping["pelvis"]])
    anchor = next((c for c in sorted(fixed) if _hangs_from(rig, c, master, fixed)), None)
    if anchor is None:
        raise MotionError(f"{rig.path}: no FK spine control under 'torso'")
    tm = Q.mul(Wm, np.broadcast_to(Q.conj(rig.rotations[master]), (T, 4)))
    fixed[master] = (Wm, fixed[anchor][1] - Q.rotate(
        tm, np.broadcast_to(rig.heads[anchor] - rig.heads[master], (T, 3))))
    poser = _Poser(rig, links, fixed, T)
    rots, locs = {}, {}
    for c in sorted(fixed):
        r, loc = poser.basis(c)
        rots[c] = _finish(r)
        if c == master:
            locs[c] = loc
    return RigifyPose(rots, locs, list(switches), sorted(deform), 1.0, names, pose)


def _fk_name(org_name):
    stem, dot, rest = org_name[len("ORG-"):].partition(".")
    return f"{stem}_fk{dot}{rest}"


def _hangs_from(rig, c, master, fixed):
    """c's parent chain reaches `master` without passing another fixed bone."""
    p = int(rig.parents[c])
    while p >= 0 and p != master:
        if p in fixed:
            return False
        p = int(rig.parents[p])
    return p == master
