"""Automatic joint mapping of any humanoid skeleton onto the 22 SMPL joints (bpy-free).

Structure decides, names help. On the rest pose (project frame: Z up, any unit):
* the feet are the two lowest joints on separate chains; the pelvis is where those chains meet;
* the head is the joint named head (else the highest one) above the pelvis; the spine is the
  path pelvis -> head;
* the hands are the joints farthest out on either side that branch from the spine above the
  pelvis (fingers, twist and helper bones are left out by name first);
* left and right come from the geometry (forward = the way the toes point, left = up x
  forward), from the side tokens in the names where the rig has no toes;
* along each chain the SMPL joints are placed by the bone words in the names (hip / thigh /
  upleg, knee / shin / calf / leg, ...) and, where names say nothing, by order. SMPL joints
  with no source joint (spine segments, neck, collar, toe) are left None: interpolated.
"""
import re

import numpy as np

from . import numeric as N
from .errors import MotionError

# Tip joints: End Sites of a BVH and tails of leaf bones, added as joints under this suffix.
TIP_SUFFIX = "__tip"

_PREFIXES = ("mixamorig", "cc_base_", "def-", "org-", "bip01", "bip001", "b_", "j_", "jnt_",
             "bn_", "bone_", "sk_", "c_")
_PARTS = re.compile(r"[A-Z]+(?=[A-Z][a-z])|[A-Z]?[a-z]+|[A-Z]+|\d+")   # camelCase, _ . -
_SIDE_TOKENS = {"left": 1, "l": 1, "lf": 1, "lft": 1, "right": -1, "r": -1, "rt": -1,
                "rgt": -1}
# Bones that are never body joints, and whose children are not either (fingers, eyes, ...).
_HELPER_WORDS = ("twist", "pole", "target", "helper", "finger", "thumb", "index", "middle",
                 "pinky", "pinkie", "tongue", "teeth", "breast", "weapon", "corrective",
                 "stretch", "skirt", "cape", "cheek", "metacarpal", "heel", "palm", "face",
                 "chin", "forehead", "temple")
# Short ones as whole name parts only ('ear' is inside 'forearm').
_HELPER_TOKENS = ("ik", "fk", "mch", "tgt", "ctl", "ctrl", "tip", "end", "nub", "eye", "jaw",
                  "lid", "lip", "ear", "brow", "hair", "tail", "wing", "nose", "ring", "prop",
                  "bend", "roll")
# (role, words) in matching order: the first role one of whose words is in the name wins.
_SIDED_WORDS = (
    ("toe", ("toe", "ball")), ("ankle", ("ankle", "foot")),
    ("hip", ("upleg", "upperleg", "thigh", "hip")),
    ("knee", ("lowerleg", "knee", "shin", "calf", "leg")),
    ("elbow", ("forearm", "lowerarm", "elbow")), ("shoulder", ("upperarm", "uparm")),
    ("wrist", ("wrist", "hand")), ("collar", ("collar", "clavicle", "clav")),
    ("shoulder?", ("shoulder",)), ("shoulder", ("arm",)))
_CENTRE_WORDS = (("head", ("head",)), ("neck", ("neck",)),
                 ("pelvis", ("hips", "pelvis", "hip", "root")),
                 ("spine", ("spine", "chest", "abdomen", "torso", "back", "waist")))
LEG_ROLES = ("hip", "knee", "ankle", "toe")
ARM_ROLES = ("collar", "shoulder", "elbow", "wrist")
_OPTIONAL = {"toe", "collar"}
_SMPL_LIMB = {"toe": "foot"}                       # role -> SMPL joint suffix where they differ


def words(name):
    """(side +1 left / -1 right / 0, the other name parts joined lower case) of a bone name:
    'mixamorig:LeftUpLeg' -> (1, 'upleg'), 'thigh_l' -> (1, 'thigh'), 'DEF-shin.R.001' ->
    (-1, 'shin001')."""
    n = name.rsplit(":", 1)[-1]
    for p in _PREFIXES:
        if n.lower().startswith(p) and len(n) > len(p):
            n = n[len(p):]
    parts = _PARTS.findall(n)
    side, rest = 0, []
    for t in parts:
        low = t.lower()
        if low in _SIDE_TOKENS and side == 0 and len(parts) > 1:
            side = _SIDE_TOKENS[low]
        elif low not in ("x", "m", "c"):          # Auto-Rig Pro's .x centre, CC's M / C
            rest.append(low)
    return side, "".join(rest)


def classify(name):
    """(side, role or None, helper): the bone word's role for one name."""
    side, w = words(name)
    tokens = {t.lower() for t in _PARTS.findall(name.rsplit(":", 1)[-1])}
    helper = name.endswith(TIP_SUFFIX) or any(h in w for h in _HELPER_WORDS) or \
        bool(tokens & set(_HELPER_TOKENS))
    table = _SIDED_WORDS if side else _CENTRE_WORDS
    for role, ws in table:
        if any(x in w for x in ws):
            return side, role, helper
    return side, None, helper


class Tree:
    """Parents, children, depth and ancestry queries of a joint hierarchy."""

    def __init__(self, parents):
        self.parents = [int(p) for p in parents]
        self.kids = [[] for _ in self.parents]
        for j, p in enumerate(self.parents):
            if p >= 0:
                self.kids[p].append(j)

    def path_up(self, j):
        out = []
        while j >= 0:
            out.append(j)
            j = self.parents[j]
        return out

    def lca(self, a, b):
        up = set(self.path_up(a))
        for j in self.path_up(b):
            if j in up:
                return j
        return None

    def subtree(self, j):
        out, stack = [], [j]
        while stack:
            k = stack.pop()
            out.append(k)
            stack += self.kids[k]
        return out

    def path(self, top, bottom):
        """Joints from `top` (exclusive) down to `bottom` (inclusive)."""
        up = self.path_up(bottom)
        return up[:up.index(top)][::-1]


def _candidates(names, tree):
    """Joints that may be body joints: not helpers, not under a helper subtree. A helper word
    on a bone that carries body joints (CC's NeckTwist01 above the head) does not count."""
    n = len(names)
    ok = np.ones(n, bool)
    info = [classify(x) for x in names]
    for j in range(n):
        if info[j][2]:
            sub = tree.subtree(j)
            if not any(not info[k][2] and info[k][1] for k in sub[1:]):
                ok[sub] = False
    return ok, info


def _assign(chain, roles, info, short=()):
    """Monotonic placement of `roles` on `chain` joints by names (dynamic programming):
    {role: joint or None}. Optional roles may stay None; required ones must be placed."""
    n, m = len(chain), len(roles)

    def score(r, k):
        role, cls = roles[r], info[chain[k]][1]
        s = 0.1                                    # prefer placing a role to leaving it None
        if cls == role:
            s += 3.0
        elif cls == "shoulder?" and role in ("collar", "shoulder"):
            s += 2.0
        elif cls is not None and cls != "shoulder?":
            s -= 3.0
        if k > 0 and cls is not None and info[chain[k - 1]][1] == cls:
            s -= 1.0                               # the first of a bone's segments (.001)
        if chain[k] in short:
            s -= 2.5                               # at its parent's place: no bone to follow
        return s

    NEG = -1e9
    best = np.full((m + 1, n + 1), NEG)            # best[r][k]: roles < r placed on joints < k
    best[0, :] = 0.0
    choice = {}
    for r in range(1, m + 1):
        for k in range(n + 1):
            cands = []
            if roles[r - 1] in _OPTIONAL:
                cands.append((best[r - 1, k], None))
            for i in range(k):                     # role r-1 on joint i, earlier roles before i
                if best[r - 1, i] > NEG / 2:
                    cands.append((best[r - 1, i] + score(r - 1, i), i))
            if cands:
                v, i = max(cands, key=lambda c: c[0])
                best[r, k], choice[r, k] = v, i
    if best[m, n] < NEG / 2:
        return None
    out, k = {}, n
    for r in range(m, 0, -1):
        i = choice[r, k]
        out[roles[r - 1]] = None if i is None else chain[i]
        if i is not None:
            k = i
    return out


def tip_of(names, tree, j):
    """The tip joint (End Site, bone tail) under joint j, or None."""
    for c in tree.kids[j]:
        if names[c] == names[j] + TIP_SUFFIX:
            return c
    return None


def _describe(names, chain):
    return " > ".join(names[j] for j in chain) if chain else "-"


def _refuse(found, missing):
    got = "; ".join(f"{k}: {v}" for k, v in found.items()) or "nothing"
    raise MotionError(f"cannot map the skeleton automatically: found {got}; not found: "
                      f"{'; '.join(missing)} (pass a JSON map {{smpl_joint: source_joint}}, "
                      f"e.g. --map map.json)")


def auto_map(names, parents, rest):
    """{SMPL joint: source joint index or None (to interpolate)} of a humanoid hierarchy, and
    a one-line summary of the chains found. rest: (J, 3) rest positions, Z up, any unit.
    MotionError naming the chains found and missing when it is not a humanoid."""
    rest = np.asarray(rest, dtype=np.float64)
    tree = Tree(parents)
    ok, info = _candidates(names, tree)
    cand = [j for j in range(len(names)) if ok[j]]
    found, missing = {}, []
    if len(cand) < 5:
        _refuse(found, ["legs, spine, arms (fewer than 5 body joints)"])
    z = rest[:, 2]
    height = float(z[cand].max() - z[cand].min())
    floor = float(z[cand].min())
    # Feet: the lowest chain end, then the lowest end of another chain meeting it high above.
    ends = [j for j in cand if not any(ok[c] for c in tree.kids[j])]
    order = sorted(ends, key=lambda j: (z[j], j))

    def unbranched(top, end):                    # a leg carries nothing but itself
        return all(sum(ok[c] for c in tree.kids[j]) <= 1 for j in tree.path(top, end)[:-1])

    f1 = f2 = None
    for a, f in enumerate(order):
        for c in order[a + 1:]:
            m = tree.lca(f, c)
            if m is not None and m not in (f, c) and z[m] > floor + 0.3 * height and \
                    unbranched(m, f) and unbranched(m, c):
                f1, f2 = f, c
                break
        if f2 is not None:
            break
    if f2 is None:
        _refuse(found, ["two leg chains descending from a pelvis (no second foot on a "
                        "separate chain)"])
    pelvis = tree.lca(f1, f2)
    legs = [tree.path(pelvis, f) for f in (f1, f2)]
    leg_set = set()
    for leg in legs:
        leg_set.update(tree.subtree(leg[0]))
    # Head: named head (shallowest), else the highest joint above the pelvis.
    body = [j for j in tree.subtree(pelvis) if ok[j] and j not in leg_set and j != pelvis]
    heads = [j for j in body if info[j][1] == "head" and info[j][0] == 0]
    if heads:
        head = min(heads, key=lambda j: (len(tree.path_up(j)), j))
    elif body:
        head = max(body, key=lambda j: (z[j], -j))
    else:
        head = None
    if head is None or z[head] < z[pelvis] + 0.15 * height:
        found["legs"] = f"{_describe(names, legs[0])} | {_describe(names, legs[1])}"
        _refuse(found, ["a spine and head above the pelvis, outside the legs"])
    spine = tree.path(pelvis, head)
    up = rest[head] - rest[pelvis]
    if up[2] < np.linalg.norm(up[:2]):
        found["legs"] = f"{_describe(names, legs[0])} | {_describe(names, legs[1])}"
        found["spine"] = _describe(names, [pelvis] + spine)
        _refuse(found, ["an upright spine (pelvis to head runs "
                        f"{np.degrees(N.arctan2(up[2], np.linalg.norm(up[:2]))):.0f} degrees "
                        "from level: not a standing humanoid)"])
    # Across the body: from one leg to the other; which one is left, from where toes point.
    across = rest[legs[0]].mean(axis=0) - rest[legs[1]].mean(axis=0)
    across[2] = 0.0
    forward = np.zeros(3)
    for leg in legs:
        tip = tip_of(names, tree, leg[-1])
        ends = leg[-2:] if tip is None else [leg[-1], tip]
        if len(ends) == 2:
            d = rest[ends[1]] - rest[ends[0]]
            if d[2] > -0.8 * np.linalg.norm(d):   # a toe (or foot tip) reaching forward
                forward += d
    forward[2] = 0.0
    side_names = sum(info[j][0] for j in legs[0]) - sum(info[j][0] for j in legs[1])
    if np.linalg.norm(forward) > 0.02 * height and abs(np.dot(forward, across)) < \
            0.7 * np.linalg.norm(forward) * np.linalg.norm(across):
        left_is_0 = np.dot(np.cross([0.0, 0.0, 1.0], forward), across) > 0
        how = "toes"
    elif side_names != 0:
        left_is_0 = side_names > 0
        how = "names"
    else:
        left_is_0 = across[0] > 0                 # the project frame's own: left = +X
        how = "axes"
    if not left_is_0:
        legs = legs[::-1]
        across = -across
    left = across / max(np.linalg.norm(across), 1e-12)
    spine_set = set(spine) | {pelvis}
    # Hands: farthest out on each side among joints branching off the spine above the pelvis.
    arm_ok = [j for j in body if j not in spine_set]
    arms = []
    for s, label in ((1.0, "left arm"), (-1.0, "right arm")):
        out = [j for j in arm_ok if s * np.dot(rest[j] - rest[pelvis], left) > 0.15 * height]
        if not out:
            missing.append(f"{label} (no chain reaching out on the {label.split()[0]} side "
                           "of the upper spine)")
            arms.append(None)
            continue
        hand = max(out, key=lambda j: (s * np.dot(rest[j] - rest[pelvis], left), -j))
        branch = next(j for j in tree.path_up(hand) if j in spine_set)
        chain = tree.path(branch, hand)
        # Fingers that slipped through by name: end the arm at the first joint with >= 3
        # body children (a hand).
        for k, j in enumerate(chain):
            if sum(ok[c] for c in tree.kids[j]) >= 3:
                chain = chain[:k + 1]
                break
        arms.append((branch, chain))
    found["left leg"] = _describe(names, legs[0])
    found["right leg"] = _describe(names, legs[1])
    found["spine"] = _describe(names, [pelvis] + spine)
    for a, label in zip(arms, ("left arm", "right arm")):
        if a is not None:
            found[label] = _describe(names, a[1])
    if missing:
        _refuse(found, missing)
    offs = np.linalg.norm(rest - rest[np.maximum(tree.parents, 0)], axis=-1)
    short = {j for j in range(len(names)) if offs[j] < 1e-3 * height}
    mapping = {"pelvis": pelvis}
    for leg, prefix in zip(legs, ("left_", "right_")):
        got = _assign(leg, LEG_ROLES, info, short)
        if got is None:
            _refuse(found, [f"{prefix[:-1]} leg with hip, knee and ankle joints (chain "
                            f"{_describe(names, leg)} is too short)"])
        if got["toe"] is None:                    # a toe-less leg: the foot's tip if there is one
            got["toe"] = tip_of(names, tree, got["ankle"])
        mapping.update({prefix + _SMPL_LIMB.get(r, r): j for r, j in got.items()})
    for (branch, chain), prefix in zip(arms, ("left_", "right_")):
        got = _assign(chain, ARM_ROLES, info, short)
        if got is None:
            _refuse(found, [f"{prefix[:-1]} arm with shoulder, elbow and wrist joints (chain "
                            f"{_describe(names, chain)} is too short)"])
        mapping.update({prefix + r: j for r, j in got.items()})
    # Spine: spine3 where the arms branch (the higher branch), head on top; the rest in order.
    k3 = max(spine.index(b) for b, _ in arms if b in spine) if any(
        b in spine for b, _ in arms) else None
    if k3 is None:
        _refuse(found, ["arms branching from the spine above the pelvis"])
    lower, upper = spine[:k3 + 1], spine[k3 + 1:]
    mapping["spine3"] = lower[-1]
    mapping["spine1"] = lower[0] if len(lower) >= 2 else None
    mapping["spine2"] = lower[len(lower) // 2] if len(lower) >= 3 else None
    if not upper:
        _refuse(found, ["a head above the arms' branch"])
    mapping["head"] = upper[-1]
    mapping["neck"] = upper[0] if len(upper) >= 2 else None
    summary = "; ".join(f"{k}: {v}" for k, v in found.items()) + f" (sides from {how})"
    return mapping, summary
