"""BVH files: read any hierarchy (`.bvh` or `.bvh.xz`), world joints in the project frame, write.

The MOTION block is parsed by numpy in one call over the whole text (the Bandai set, 417k
frames, parses in well under a minute per core); the hierarchy is parsed from its tokens.

Project frame: metres, Z up, facing -Y, character's left = +X. A Y-up file is taken to face
+Z (Bandai, Mixamo, CMU, and what Blender's BVH importer assumes by default: forward -Z maps
to Blender +Y), so the conversion is a +90 degree turn about X: (x, y, z) -> (x, -z, y).
`write_bvh` writes the inverse (Y up, metres), which Blender's importer reads as it is.
"""
import lzma
import re
import warnings
from dataclasses import dataclass, field

import numpy as np

from . import numeric as N
from . import quat as Q
from .atomic import write_text
from .errors import MotionError

CHANNEL_NAMES = ("Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation")
_CHANNEL_KEY = {c.lower(): c for c in CHANNEL_NAMES}
_AXES = {"X": np.array([1.0, 0.0, 0.0]), "Y": np.array([0.0, 1.0, 0.0]),
         "Z": np.array([0.0, 0.0, 1.0])}
# Source frame -> project frame for each up axis (rotations, so handedness is kept).
_UP_TO_PROJECT = {"Z": Q.IDENTITY, "Y": Q.from_axis_angle(_AXES["X"], np.pi / 2)}
UNITS = {"m": 1.0, "cm": 0.01, "mm": 0.001, "inch": 0.0254}


@dataclass
class Bvh:
    names: list                     # joint names (End Sites excluded)
    parents: np.ndarray             # (J,) int, -1 for a root
    offsets: np.ndarray             # (J, 3) file units
    channels: list                  # per joint: tuple of channel names in file order
    frames: np.ndarray              # (T, C) float, C = total channel count
    frame_time: float
    end_sites: dict = field(default_factory=dict)   # joint index -> End Site offset (3,)
    path: str = "<bvh>"

    @property
    def num_frames(self):
        return int(self.frames.shape[0])

    @property
    def fps(self):
        return 1.0 / self.frame_time

    def index(self, name):
        return self.names.index(name)

    def channel_slices(self):
        """Start column of each joint's channels in `frames`."""
        return np.cumsum([0] + [len(c) for c in self.channels])[:-1]


# ---- reading ----------------------------------------------------------------------------
def _read_text(path):
    path = str(path)
    try:
        if path.endswith(".xz"):
            with lzma.open(path, "rt", newline="") as f:
                return f.read()
        with open(path, "r", newline="") as f:
            return f.read()
    except FileNotFoundError:
        raise MotionError(f"{path}: file not found") from None
    except (OSError, lzma.LZMAError, UnicodeDecodeError, EOFError) as e:
        raise MotionError(f"{path}: cannot read ({type(e).__name__}: {e})") from None


def read_bvh(path):
    """Parse a BVH file (any hierarchy and channel order; `.bvh.xz` is decompressed)."""
    return parse_bvh(_read_text(path), str(path))


def parse_bvh(text, path="<bvh>"):
    if not text.strip():
        raise MotionError(f"{path}: empty file")
    # Comments ('#' or '//' to the end of a line) are dropped from the hierarchy.
    found = re.search(r"^[ \t]*MOTION[ \t]*\r?$", text, re.MULTILINE)
    if not found:
        raise MotionError(f"{path}: no MOTION section (truncated file?)")
    head, body = text[:found.start()], text[found.end():]
    lines = [_joint_name_line(ln.split("#")[0].split("//")[0]) for ln in head.splitlines()]
    tokens = " ".join(lines).replace("{", " { ").replace("}", " } ").split()
    names, parents, offsets, channels, end_sites = _parse_hierarchy(tokens, path)
    frames, frame_time = _parse_motion(body, sum(len(c) for c in channels), path)
    return Bvh(names, np.array(parents, dtype=np.int64), np.array(offsets, dtype=np.float64),
               channels, frames, frame_time, end_sites, path)


_NAME_LINE = re.compile(r"^(\s*(?:ROOT|JOINT)\s+)([^{}]*?)\s*(\{?)\s*$", re.IGNORECASE)


def _joint_name_line(line):
    """A joint's name is the rest of its ROOT/JOINT line; spaces become '_' ("Bip01 L Thigh"
    -> "Bip01_L_Thigh"), as Blender's own BVH importer does."""
    m = _NAME_LINE.match(line)
    if not m or not m.group(2):
        return line
    return m.group(1) + "_".join(m.group(2).split()) + " " + m.group(3)


def _parse_hierarchy(tok, path):
    names, parents, offsets, channels, end_sites = [], [], [], [], {}
    stack = []          # open braces: joint index, or ("end", owner joint) for an End Site
    pending = None      # what the next '{' opens
    if not tok or tok[0].upper() != "HIERARCHY":
        raise MotionError(f"{path}: does not start with HIERARCHY")

    def joint():        # the innermost open joint
        return next((s for s in reversed(stack) if isinstance(s, int)), None)

    i = 1
    while i < len(tok):
        t, u = tok[i], tok[i].upper()
        if u in ("ROOT", "JOINT", "END") and i + 1 >= len(tok):
            break
        if u in ("ROOT", "JOINT"):
            parent = joint()
            if u == "JOINT" and parent is None:
                raise MotionError(f"{path}: JOINT {tok[i + 1]} outside any ROOT")
            names.append(tok[i + 1])
            parents.append(-1 if parent is None else parent)
            offsets.append(np.zeros(3))
            channels.append(())
            pending, i = len(names) - 1, i + 2
        elif u == "END":
            if joint() is None:
                raise MotionError(f"{path}: End Site outside any joint")
            pending, i = ("end", joint()), i + 2
        elif t == "{":
            if pending is None:
                raise MotionError(f"{path}: unexpected '{{' in hierarchy")
            stack.append(pending)
            if not isinstance(pending, int):
                end_sites[pending[1]] = np.zeros(3)
            pending, i = None, i + 1
        elif t == "}":
            if not stack:
                raise MotionError(f"{path}: unbalanced '}}' in hierarchy")
            stack.pop()
            i += 1
        elif u == "OFFSET":
            if not stack:
                raise MotionError(f"{path}: OFFSET outside any joint")
            try:
                v = np.array([float(x) for x in tok[i + 1:i + 4]])
            except ValueError:
                raise MotionError(f"{path}: bad OFFSET values {tok[i + 1:i + 4]}") from None
            if v.shape != (3,):
                break
            top = stack[-1]
            if isinstance(top, int):
                offsets[top] = v
            else:
                end_sites[top[1]] = v
            i += 4
        elif u == "CHANNELS":
            if not stack or not isinstance(stack[-1], int):
                raise MotionError(f"{path}: CHANNELS outside a joint")
            try:
                n = int(tok[i + 1])
            except (ValueError, IndexError):
                raise MotionError(f"{path}: bad CHANNELS count on joint "
                                  f"{names[stack[-1]]}") from None
            chans = []
            for c in tok[i + 2:i + 2 + n]:
                if c.lower() not in _CHANNEL_KEY:
                    raise MotionError(f"{path}: unknown channel '{c}' on joint "
                                      f"{names[stack[-1]]}")
                chans.append(_CHANNEL_KEY[c.lower()])
            if len(chans) != n:
                break
            channels[stack[-1]] = tuple(chans)
            i += 2 + n
        else:
            raise MotionError(f"{path}: unexpected '{t}' in hierarchy")
    if stack or i < len(tok):
        raise MotionError(f"{path}: hierarchy not closed (truncated file?)")
    if not names:
        raise MotionError(f"{path}: hierarchy has no joints")
    if len(set(names)) != len(names):
        dup = sorted({n for n in names if names.count(n) > 1})
        raise MotionError(f"{path}: duplicate joint names {dup}")
    return names, parents, offsets, channels, end_sites


def _header_value(body, key, path):
    lo = body.lower()
    k = lo.find(key.lower())
    if k < 0:
        raise MotionError(f"{path}: missing '{key}' in the MOTION section")
    end = body.find("\n", k)
    end = len(body) if end < 0 else end
    return body[k + len(key):end].strip(), end + 1


def _parse_motion(body, n_channels, path):
    value, at = _header_value(body, "Frames:", path)
    try:
        n_frames = int(value)
    except ValueError:
        raise MotionError(f"{path}: bad 'Frames:' value '{value}'") from None
    value, at2 = _header_value(body[at:], "Frame Time:", path)
    try:
        frame_time = float(value)
    except ValueError:
        raise MotionError(f"{path}: bad 'Frame Time:' value '{value}'") from None
    if not np.isfinite(frame_time) or frame_time <= 0:
        raise MotionError(f"{path}: 'Frame Time:' must be positive, got {value}")
    if n_frames < 1:
        raise MotionError(f"{path}: no frames ('Frames: {n_frames}')")
    data = body[at + at2:]
    counts = _tokens_per_line(data)
    bad = np.nonzero(counts != n_channels)[0]
    last_cut = len(bad) == 1 and bad[0] == len(counts) - 1 and len(counts) <= n_frames
    if len(bad) and not last_cut:
        raise MotionError(f"{path}: frame {int(bad[0])} has {int(counts[bad[0]])} values, "
                          f"expected {n_channels} (one per channel)")
    if len(counts) - len(bad) < n_frames:
        raise MotionError(f"{path}: truncated: 'Frames: {n_frames}' but only "
                          f"{len(counts) - len(bad)} complete frame lines")
    if len(counts) > n_frames:
        raise MotionError(f"{path}: {len(counts)} frame lines but 'Frames: {n_frames}'")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        values = np.fromstring(data, sep=" ")
    if values.size != n_frames * n_channels:
        raise MotionError(f"{path}: non-numeric value in the MOTION data near value "
                          f"{values.size} (frame {values.size // max(n_channels, 1)})")
    frames = values.reshape(n_frames, n_channels)
    finite = np.isfinite(frames)
    if not finite.all():
        t = int(np.argwhere(~finite)[0, 0])
        raise MotionError(f"{path}: frame {t} contains NaN or infinite values")
    return frames, frame_time


def _tokens_per_line(data):
    """Number of whitespace-separated values on each non-blank line, vectorised."""
    b = np.frombuffer(data.encode("latin-1", "replace"), dtype=np.uint8)
    space = (b == 32) | (b == 9) | (b == 13) | (b == 10) | (b == 11) | (b == 12)
    starts = ~space
    starts[1:] &= space[:-1]
    line = np.cumsum(b == 10) - (b == 10)
    counts = np.bincount(line[starts], minlength=int(line[-1]) + 1 if len(b) else 0)
    return counts[counts > 0]


# ---- world joints -----------------------------------------------------------------------
def local_transforms(bvh):
    """Local translations (T, J, 3) in file units and local rotations (T, J, 4)."""
    T, J = bvh.num_frames, len(bvh.names)
    trans = np.broadcast_to(bvh.offsets, (T, J, 3)).copy()
    rots = np.zeros((T, J, 4))
    rots[..., 0] = 1.0
    for j, (start, chans) in enumerate(zip(bvh.channel_slices(), bvh.channels)):
        for k, c in enumerate(chans):
            v = bvh.frames[:, start + k]
            axis = "XYZ".index(c[0])
            if c.endswith("position"):
                trans[:, j, axis] = v           # position channels replace the offset
            else:
                q = Q.from_axis_angle(_AXES[c[0]], np.radians(v))
                rots[:, j] = Q.mul(rots[:, j], q)   # intrinsic order: as listed
    return trans, rots


def _fk(bvh, trans, rots):
    T, J = trans.shape[:2]
    g = np.empty_like(rots)
    pos = np.empty_like(trans)
    for j, p in enumerate(bvh.parents):
        if p < 0:
            g[:, j] = rots[:, j]
            pos[:, j] = trans[:, j]
        else:
            g[:, j] = Q.mul(g[:, p], rots[:, j])
            pos[:, j] = pos[:, p] + Q.rotate(g[:, p], trans[:, j])
    return pos, g


def _up_axis(d, dominant=1.0):
    """'Y' or 'Z' when the foot-to-head vector d points clearly along +Y or +Z, else None."""
    axis = int(np.argmax(np.abs(d)))
    others = np.delete(np.abs(d), axis)
    if d[axis] <= 0 or np.abs(d[axis]) < dominant * others.max():
        return None
    return {1: "Y", 2: "Z"}.get(axis)


def detect_up(bvh, positions=None):
    """'Y' or 'Z': the axis from the feet to the head, by joint names; else 'Y'.

    The rest pose (zero rotations) decides when it stands clearly upright (T- or A-pose rigs);
    rigs whose rest pose is not a standing figure (Bandai: every bone along its local X) are
    judged by the median over up to 25 frames, so a clip that starts lying down still reads
    right."""
    low = [n.lower() for n in bvh.names]
    head = [i for i, n in enumerate(low) if "head" in n and "end" not in n]
    feet = [i for i, n in enumerate(low) if any(k in n for k in ("foot", "ankle", "toe"))]
    if not head or not feet:
        return "Y"
    rest = rest_positions(bvh)
    up = _up_axis(rest[head[0]] - rest[feet].mean(axis=0), dominant=2.0)
    if up:
        return up
    if positions is None:
        pick = np.unique(np.linspace(0, bvh.num_frames - 1, min(bvh.num_frames, 25)).astype(int))
        positions, _ = _fk(bvh, *local_transforms(bvh.__class__(
            bvh.names, bvh.parents, bvh.offsets, bvh.channels, bvh.frames[pick],
            bvh.frame_time, bvh.end_sites, bvh.path)))
    d = np.median(positions[:, head[0]] - positions[:, feet].mean(axis=1), axis=0)
    up = _up_axis(d)
    if up:
        return up
    raise MotionError(f"{bvh.path}: cannot tell the up axis (head-foot direction {d.round(2)}); "
                      f"pass up='Y' or up='Z'")


def detect_unit(height):
    """Metres per file unit from a standing figure's height in file units."""
    if height > 300:
        return UNITS["mm"]
    if height > 5:
        return UNITS["cm"]
    return UNITS["m"]


def up_rotation(bvh, up="auto", positions=None):
    """Quaternion taking the file's frame to the project frame (see detect_up for 'auto')."""
    up = detect_up(bvh, positions) if up == "auto" else str(up).upper()
    if up not in _UP_TO_PROJECT:
        raise MotionError(f"{bvh.path}: up axis must be 'Y', 'Z' or 'auto', got {up!r}")
    return _UP_TO_PROJECT[up]


def rest_positions(bvh):
    """Joint positions (J, 3) of the zero-rotation pose from the offsets, file frame/units."""
    pos = np.zeros((len(bvh.names), 3))
    for j, p in enumerate(bvh.parents):
        pos[j] = bvh.offsets[j] + (pos[p] if p >= 0 else 0.0)
    return pos


def bvh_world(bvh, unit="auto", up="auto"):
    """World joint positions (T, J, 3) and rotations (T, J, 4) in the project frame.

    unit: 'auto' (from the figure's height), 'm', 'cm', 'mm', 'inch' or metres per unit.
    up: 'auto' (foot-to-head direction), 'Y' or 'Z'. Rotations map each joint's local frame
    to the project world frame."""
    pos, g = _fk(bvh, *local_transforms(bvh))
    c = up_rotation(bvh, up, pos)
    pos = Q.rotate(c, pos)
    g = Q.mul(np.broadcast_to(c, g.shape), g)
    if unit == "auto":
        scale = detect_unit(float(np.ptp(pos[0, :, 2])))
    elif isinstance(unit, str):
        if unit not in UNITS:
            raise MotionError(f"{bvh.path}: unit must be one of {sorted(UNITS)} or 'auto'")
        scale = UNITS[unit]
    else:
        scale = float(unit)
    return pos * scale, g


# ---- writing ----------------------------------------------------------------------------
def format_bvh(bvh):
    """BVH text of a Bvh value (6 decimals; frames as given)."""
    out = ["HIERARCHY"]
    kids = {j: [] for j in range(len(bvh.names))}
    roots = []
    for j, p in enumerate(bvh.parents):
        (roots if p < 0 else kids[int(p)]).append(j)

    def emit(j, depth):
        ind = "\t" * depth
        out.append(f"{ind}{'ROOT' if bvh.parents[j] < 0 else 'JOINT'} {bvh.names[j]}")
        out.append(f"{ind}{{")
        out.append(f"{ind}\tOFFSET " + " ".join(f"{v:.6f}" for v in bvh.offsets[j]))
        if bvh.channels[j]:
            out.append(f"{ind}\tCHANNELS {len(bvh.channels[j])} " + " ".join(bvh.channels[j]))
        for c in kids[j]:
            emit(c, depth + 1)
        if j in bvh.end_sites:
            out.extend([f"{ind}\tEnd Site", f"{ind}\t{{",
                        f"{ind}\t\tOFFSET " + " ".join(f"{v:.6f}" for v in bvh.end_sites[j]),
                        f"{ind}\t}}"])
        out.append(f"{ind}}}")

    for r in roots:
        emit(r, 0)
    out += ["MOTION", f"Frames: {bvh.num_frames}", f"Frame Time: {bvh.frame_time:.8f}"]
    text = "\n".join(out) + "\n"
    rows = np.char.mod("%.6f", bvh.frames)
    return text + "\n".join(" ".join(r) for r in rows) + "\n"


def save_bvh(bvh, path):
    """Write a Bvh value atomically (a temporary file, then os.replace)."""
    write_text(path, format_bvh(bvh))


def euler_zxy(q):
    """Intrinsic Z, X, Y angles in degrees (R = Rz Rx Ry) of unit quaternions (..., 4)."""
    m = Q.to_matrix(q)
    x = N.arcsin(np.clip(m[..., 2, 1], -1.0, 1.0))
    y = N.arctan2(-m[..., 2, 0], m[..., 2, 2])
    z = N.arctan2(-m[..., 0, 1], m[..., 1, 1])
    # gimbal lock (x = +-90 deg): y and z share one axis; put it all in z
    lock = np.abs(m[..., 2, 1]) > 1.0 - 1e-9
    y = np.where(lock, 0.0, y)
    z = np.where(lock, N.arctan2(m[..., 1, 0], m[..., 0, 0]), z)
    return np.degrees(np.stack([z, x, y], axis=-1))


def motion_to_bvh(motion):
    """A Bvh (Y up, metres, facing +Z, SMPL joint names, ZXY rotations) of an SMPL Motion."""
    from .skeleton import JOINTS, PARENTS, children
    to_file = Q.conj(_UP_TO_PROJECT["Y"])
    T = motion.num_frames
    offsets = Q.rotate(to_file, np.asarray(motion.offsets, dtype=np.float64))
    rots = Q.mul(Q.mul(np.broadcast_to(to_file, motion.rotations.shape), motion.rotations),
                 np.broadcast_to(_UP_TO_PROJECT["Y"], motion.rotations.shape))
    angles = np.unwrap(euler_zxy(rots), axis=0, period=360.0)   # smooth curves for DCCs
    root = Q.rotate(to_file, motion.root_translation)
    frames = np.concatenate([root, angles.reshape(T, -1)], axis=1)
    channels = [("Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation")]
    channels += [("Zrotation", "Xrotation", "Yrotation")] * (len(JOINTS) - 1)
    # End Sites give leaf bones a length in DCCs: along the parent bone, head: up.
    end_sites = {}
    for j in range(len(JOINTS)):
        if not children(j):
            d = offsets[j] if JOINTS[j] != "head" else np.array([0.0, 1.0, 0.0])
            end_sites[j] = 0.5 * np.linalg.norm(offsets[j]) * d / np.linalg.norm(d)
    # A BVH lists joints depth first and its frame columns follow that order.
    order = _depth_first(PARENTS)
    new_index = np.argsort(order)
    parents = np.array([-1 if PARENTS[j] < 0 else new_index[PARENTS[j]] for j in order])
    cols = np.concatenate([np.arange(6)] + [6 + 3 * (j - 1) + np.arange(3) for j in order[1:]])
    return Bvh([JOINTS[j] for j in order], parents, offsets[order], channels, frames[:, cols],
               1.0 / float(motion.fps), {int(new_index[j]): v for j, v in end_sites.items()},
               "<motion>")


def _depth_first(parents):
    order, stack = [], [int(j) for j in np.nonzero(parents < 0)[0]][::-1]
    while stack:
        j = stack.pop()
        order.append(j)
        stack += [int(c) for c in np.nonzero(parents == j)[0]][::-1]
    return order


def write_bvh(motion, path):
    """Write an SMPL Motion as BVH (see motion_to_bvh), atomically."""
    save_bvh(motion_to_bvh(motion), path)


# ---- CLI: python -m core export-bvh IN.npz --out OUT.bvh ---------------------------------
def cli_arguments(parser):
    parser.add_argument("input", metavar="IN.npz", help="contract motion file")
    parser.add_argument("--out", required=True, metavar="OUT.bvh", help="BVH file to write")


def cli_run(args):
    from .motion import load_npz
    write_bvh(load_npz(args.input), args.out)
    print(f"wrote {args.out}")
    return 0
