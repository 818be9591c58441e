"""Real motion to start from: a small bank of training clips shipped beside the generator
(`models/generator/memory.npz`, made by `python -m models.training.memory`), and the rule for
when a request starts from one of them instead of from pure noise.

A request starts from a clip when one clip of the data answers it part by part: one period,
each of its seven part texts matching the clip's (its labels' part texts,
core.text.captions.label_parts) at text-encoder cosine >= MIN_MATCH, the same style ("normal"
where none is said; a said count is left out, as no label says one), and no edit, keyframes or
loop (the caller checks those); along a path, only a forward gait. Asked for any style
(V.ANY_STYLE) where the text says none, every style of the kind is a start. Where no one clip
does, a gait that answers all but one or both arms, with those arms of a standing clip that
answers them, is the start ("walks forward while waving the right hand": a walk with a wave's
arm, as the training composites were made). The clip is noised to STRENGTH and denoised with
the request's own text, so the network still makes the motion; the clip gives it the style and
stride that the network alone renders poorly (BENCHMARKS.md, "Starting from real motion";
`tools/init_check.py`). What the network's rendering takes from the clip is then given back:
a slow drift of the pose, and the clip's faster motion, such as a wave's swing
(RENDER_STRENGTH, DETAIL_SIGMA; pipeline._render_error). A clip shorter than the request is
looped only where it is a gait that keeps its heading; any other clip must last from the
request's length to LONGEST_CUT times it, so a raise is never raised twice, a turn never
zigzags and a short request never gets a long clip's lead-in alone. A clip a little shorter
than the request is slowed to last it (at most SLOWEST). The take nearest the request's length
comes first: a take's length goes with its tempo (a long raise is a slow one), and the bank
keeps a short, a typical and a long take of each kind.

A standing body told to do nothing with its arms, legs and torso has no kind in the data
(every standing clip gestures): from noise its arm rose to the head in about half the seeds.
It starts from a held stand (Memory.held): the body of a standing take whose gesture is the
arms' alone, swaying as it stood, with its first pose's arms and head.

    bank = memory.of(model)                    # None where the model folder has no bank
    starts = bank.starts(parts, style, seeds, seconds, text)  # a Motion per seed, or None
    still = bank.held(style, seeds, seconds, text)            # a held stand per seed
"""
import json
import re
import threading
import zlib
from functools import cached_property
from pathlib import Path

import numpy as np

from .. import quat as Q
from ..dataset import mirror_labels
from ..errors import MotionError
from ..motion import Motion, forward_rotations
from ..skeleton import JOINT_INDEX, NUM_JOINTS, PARENTS, PART_INDICES, PARTS
from ..text.captions import canonical_style, label_parts, style_of_label
from ..text.schema import asks_any_style, style_name
from ..text import vocabulary as V
from ..text.vocabulary import IDLE
from .retrieval import loop_to_length, paste_parts

MEMORY_FILE = "memory.npz"
MIN_MATCH = 0.9        # every part text; compositions the data never shows score <= 0.4
STRENGTH = 0.6         # the noise level the clip is started from (1 = pure noise)
# The network renders even a clip it is shown almost clean with a smooth error (held-out clips
# FID 11.5 -> 36.5, tools/render_check.py). A start from a clip gets that error back: the clip
# minus its render from RENDER_STRENGTH in RENDER_STEPS steps, low-passed over RENDER_SIGMA
# seconds (unsmoothed, it carried the render's frame-to-frame noise: jerk at 30 fps 98 -> 130).
RENDER_STRENGTH = 0.05
RENDER_STEPS = 2
RENDER_SIGMA = 0.1
# ... and the sample lacks the clip's faster motion: a wave's swing comes back at half its
# reach. The clip's motion between DETAIL_SMOOTH and DETAIL_SIGMA seconds (Gaussian widths) is
# given back too (FID 59.0 -> 53.9; below DETAIL_SMOOTH are the 10 fps storage's steps: jerk
# 69.5 -> 103 with them, 68.9 without). BENCHMARKS.md, "A take's swing given back".
DETAIL_SMOOTH = 0.05
DETAIL_SIGMA = 0.5
FPS = 10.0             # storage rate: the sampler renders the detail
PER_KIND = 3           # clips kept per content and style (the zip's size budget)
ROOT_UNIT = 1e-3       # metres per stored root step (int16)
LONGEST_CUT = 1.5      # a clip that does not loop lasts at most this many times the request
SLOWEST = 1.25         # ... and is slowed to last the request by at most this factor
STRAIGHT_DEG = 20.0    # a gait loops only if it turns less (a looped turn would zigzag)
LABELS = ("dataset", "content", "style", "file")
# A held stand is a standing take's body with its first pose's arms and head: held as one
# pose, it was a statue (mean joint speed 0.006 m/s); the takes whose gesture is the arms'
# alone stand with the data's sway beneath it. Not those that hop or shift a step (a tired
# wave's pelvis went 10 cm).
SWAY = np.array([0.04, 0.04, 0.03])   # metres the pelvis may go (x, y, up) in such a take
HELD_JOINTS = [j for p in ("left_arm", "right_arm", "head") for j in PART_INDICES[p]]
UPPER_ARMS = [JOINT_INDEX["left_shoulder"], JOINT_INDEX["right_shoulder"]]
STOP_SECONDS = 0.5     # then_stand: a take's walk blended into the stand over this long
FORWARD = "moves forward"  # the label trajectory text of the gaits a path may start from
REBUILD = "python -m models.training.memory (make memory)"


def pack(clips, fps=FPS):
    """{array name: array} of the bank: clips = [(labels, Motion)], stored at `fps`:
    quaternions in steps of 1/127 (each on the previous frame's side, so they change little),
    the root in mm from its first frame's ground spot, both as each frame's change from the
    one before (a clip's first frame: its value), which compresses a third smaller, losslessly
    (the quaternions' changes modulo 256)."""
    rot, root, lengths, offsets, labels = [], [], [], [], []
    for lb, m in clips:
        idx = stored_frames(m, fps)
        q = Q.make_continuous(m.rotations[idx])
        r = m.root_translation[idx] - np.r_[m.root_translation[0, :2], 0.0]
        steps = np.diff(np.round(r / ROOT_UNIT).astype(np.int64), axis=0, prepend=0)
        if np.abs(steps).max() > np.iinfo(np.int16).max:
            raise ValueError(f"{lb['file']}: the root moves over 32 m in one stored frame")
        rot.append(np.diff(np.round(q * 127).astype(np.int64), axis=0, prepend=0) % 256)
        root.append(steps)
        lengths.append(len(idx))
        offsets.append(m.offsets.astype(np.float16))
        labels.append({k: lb[k] for k in LABELS})
    return {"fps": np.float32(fps), "rot": np.concatenate(rot).astype(np.uint8),
            "root": np.concatenate(root).astype(np.int16),
            "lengths": np.array(lengths, np.int32), "offsets": np.stack(offsets),
            "labels": np.array(json.dumps(labels))}


def stored_frames(m, fps=FPS):
    """The frames of Motion `m` the bank stores at `fps`."""
    return np.round(np.arange(0.0, m.num_frames - 1 + 1e-9, m.fps / fps)).astype(int)


class Index:
    """Clips [(labels, Motion)] by kind (their labels' seven part texts, canonical style), and
    which kind answers one period's part texts."""

    def __init__(self, clips):
        self.clips = clips
        self.by_key = {}
        for i, (lb, _) in enumerate(clips):
            parts = label_parts(lb)
            key = (tuple(parts[p] for p in PARTS), canonical_style(lb))
            self.by_key.setdefault(key, []).append(i)
        self.part_keys = sorted({k for k, _ in self.by_key})
        self._emb = None

    def _embeddings(self):
        from ..text.encoder import encode
        if self._emb is None:
            texts = sorted({t for k in self.part_keys for t in k})
            self._emb = dict(zip(texts, encode(texts)))
        return self._emb

    def kind(self, parts, style, only=PARTS):
        """Clip indices of the kind that answers every part text of `only` (cosine >=
        MIN_MATCH) in `style` (a user's word or a label; None: normal; V.ANY_STYLE: every
        style the data has for it), or [] where none does."""
        from ..text.encoder import encode
        if any(not isinstance(parts.get(p), str) for p in PARTS):
            return []
        emb = self._embeddings()
        q = encode([_uncounted(parts[p]) for p in PARTS])
        at = [PARTS.index(p) for p in only]
        score = {k: min(float(q[j] @ emb[k[j]]) for j in at) for k in self.part_keys}
        best = max(score, key=score.get)
        if score[best] < MIN_MATCH:
            return []
        if asks_any_style(style):
            return sorted(i for (k, _), clips in self.by_key.items() if k == best for i in clips)
        return self.by_key.get((best, canonical_style(style_name(style))), [])


class Memory(Index):
    def __init__(self, path):
        self.path = Path(path)
        try:
            with np.load(self.path, allow_pickle=False) as z:
                clips = _unpack(z)
            super().__init__(clips)
        except Exception as e:       # a damaged file: zip, zlib, shapes, labels
            raise MotionError(f"{self.path}: corrupt motion bank ({type(e).__name__}: {e}; "
                              f"rebuild it with: {REBUILD})") from None

    def starts(self, parts, style, seeds, seconds, text="", forward=False):
        """One Motion per seed to start from, `seconds` long, or None. A gait that keeps its
        heading may be looped; any other clip must last from `seconds` to LONGEST_CUT times
        that (a longer one, cut, would give its lead-in alone), or be slowed to last them by
        at most SLOWEST. forward: only clips that travel forward (the start of a path; a path
        walked backward from a backward walk's clip slid twice as far, and half read as no
        gait at all). The clips nearest `seconds` in length come first (the request's `text`
        orders those of one length: two wordings of one kind may start at different clips)
        and the seed takes the next: consecutive seeds, as variations are, take different
        clips while the kind has enough."""
        pool, arms, donors = self._fitting(self.kind(parts, style), seconds), (), []
        if forward:
            pool = [i for i in pool if _forward(self.clips[i][0])]
        if not pool:
            arms, pool, donors = self._composite(parts, style, seconds, forward)
        if not pool:
            return None
        rng = _text_rng(text)
        order = self._nearest(rng.permutation(pool), seconds)
        donors = self._nearest(rng.permutation(donors), seconds) if arms else []
        fps = self.clips[pool[0]][1].fps
        n = int(np.ceil(seconds * fps - 1e-9)) + 1
        out = []
        for seed in seeds:
            lb, m = self.clips[order[seed % len(order)]]
            m = loop_to_length(_slowed(lb, m, (n - 1) / fps), n)
            said = {"file": lb["file"], "mirrored": lb["mirrored"],
                    "style": style_of_label(lb["style"])}
            if arms:
                dlb, donor = self.clips[donors[seed % len(donors)]]
                donor = _slowed(dlb, donor, (n - 1) / fps)
                m = paste_parts(m, donor, list(arms), (0, n))
                said["arms"] = {"parts": list(arms), "file": dlb["file"],
                                "mirrored": dlb["mirrored"]}
            m.meta = {"memory": said}
            out.append(m)
        return out

    def held(self, style, seeds, seconds, text=""):
        """One Motion per seed, `seconds` long, that stands as a standing take of `style` (as
        `starts`: None normal, V.ANY_STYLE any) stands, its arms hanging: the legs, pelvis and
        spine of a take whose gesture is the arms' alone (_swaying), played back and forth,
        with its first pose's arms, neck and head held; the first pose held where the style
        has no such take; normal where the bank has no hanging take of the style. The
        request's `text` and the seed pick the take, as in `starts`."""
        def of_style(takes, style):
            return [i for i in takes if asks_any_style(style) or canonical_style(
                self.clips[i][0]) == canonical_style(style_name(style))]
        pool = (of_style(self._swaying, style) or of_style(self._hanging, style)
                or of_style(self._swaying, None) or of_style(self._hanging, None))
        if not pool:
            return None
        order = self._nearest(_text_rng(text).permutation(pool), seconds)   # the fewest turns back
        out = []
        for seed in seeds:
            i = order[seed % len(order)]
            lb, m = self.clips[i]
            n = int(np.ceil(seconds * m.fps - 1e-9)) + 1
            frames = _back_and_forth(n, m.num_frames if i in self._swaying else 1)
            out.append(Motion(m.fps, m.root_translation[frames], _hanging_arms(
                m.rotations[frames], m.rotations[0]), m.offsets.copy(),
                              {"memory": {"file": lb["file"], "mirrored": lb["mirrored"],
                                          "style": style_of_label(lb["style"]),
                                          "held": True}}))
        return out

    @cached_property
    def _hanging(self):
        """The standing takes whose first pose hangs both arms (found once: a pose each)."""
        return [i for i, (lb, m) in enumerate(self.clips) if not _travels(lb) and _hangs(m)]

    @cached_property
    def _swaying(self):
        """The hanging takes whose labels move the arms alone and whose pelvis keeps within
        SWAY (no hop, no step): their legs, pelvis and spine are a standing body's."""
        return [i for i in self._hanging
                if np.all(np.ptp(self.clips[i][1].root_translation, axis=0) < SWAY)
                and all(t == IDLE[p] for p, t in label_parts(self.clips[i][0]).items()
                        if p not in ("left_arm", "right_arm"))]

    def _nearest(self, clips, seconds):
        """The clips by how far their length is from `seconds`, nearest first (looped gaits
        and ties in the order given), each take before any take's mirror: a take's length
        goes with its tempo, so the request's length picks the take that needs the least
        slowing or cutting (FID 74 -> 59; BENCHMARKS.md), and variations start from different
        takes (a walk and its mirror are half a stride apart)."""
        def off(i):                     # a looped gait's length is how long it was taken
            return 0.0 if _loops(*self.clips[i]) else abs(_duration(self.clips[i][1]) - seconds)

        seen, takes, mirrors = set(), [], []
        for i in sorted(clips, key=off):
            file = self.clips[i][0]["file"]
            (mirrors if file in seen else takes).append(i)
            seen.add(file)
        return takes + mirrors

    def _fitting(self, kind, seconds):
        return [i for i in kind if _fits(*self.clips[i], seconds)]

    def _composite(self, parts, style, seconds, forward=False):
        """(arms, gait clips, arm clips) for a request no one clip answers but a gait does
        outside one or both arms and a standing clip does in those arms, as the training
        composites were made (a wave's arm on a walk); ((), [], []) where none does.
        forward: only gaits that travel forward. V.ANY_STYLE is normal here: a gait and its
        arms are of one style."""
        style = None if asks_any_style(style) else style
        for arms in (("right_arm",), ("left_arm",), ("left_arm", "right_arm")):
            rest = [p for p in PARTS if p not in arms]
            gaits = [i for i in self._fitting(self.kind(parts, style, rest), seconds)
                     if (_forward if forward else _travels)(self.clips[i][0])]
            donors = [i for i in self._fitting(self.kind(parts, style, arms), seconds)
                      if not _travels(self.clips[i][0])]
            if gaits and donors:
                return arms, gaits, donors
        return (), [], []


# How many times is said in a part text ("waves both hands 11 times") but never in a clip's
# label: a clip of the kind that lasts the request repeats about as often.
_COUNTS = re.compile(r"\s*\b(" + "|".join(sorted(
    {re.escape(w) for w in list(V.REPEATS) + list(V.COUNT_WORDS.values())}, key=len,
    reverse=True)) + r"|\d+ times)\b")


def _uncounted(text):
    """The part text without its said count: "waves both hands 11 times" -> "waves both
    hands"."""
    return _COUNTS.sub("", text).strip()


def _unpack(z):
    """[(labels, Motion)] of a bank's arrays, each clip and its mirror; ValueError where the
    arrays do not fit together."""
    fps, rot, root = float(z["fps"]), z["rot"], z["root"]
    lengths, offsets = z["lengths"].astype(np.int64), z["offsets"]
    labels = json.loads(str(z["labels"]))
    n = len(lengths)
    if not (fps > 0 and rot.dtype == np.uint8 and rot.shape[1:] == (NUM_JOINTS, 4)
            and root.shape[1:] == (3,) and offsets.shape == (n, NUM_JOINTS, 3)
            and np.all(lengths >= 1) and len(rot) == len(root) == lengths.sum()
            and isinstance(labels, list) and len(labels) == n
            and all(isinstance(lb, dict) and all(isinstance(lb.get(k), str) for k in LABELS)
                    for lb in labels)):
        raise ValueError(f"arrays of {rot.shape}, {root.shape}, {offsets.shape} for "
                         f"{n} clips of {int(lengths.sum())} frames")
    clips = []
    ends = np.cumsum(lengths)
    for lb, off, a, b in zip(labels, offsets, ends - lengths, ends):
        q = (np.cumsum(rot[a:b].astype(np.int64), axis=0) + 128) % 256 - 128
        r = np.cumsum(root[a:b].astype(np.float64), axis=0) * ROOT_UNIT
        m = Motion(fps, r, Q.normalize(q.astype(np.float64)), off.astype(np.float64))
        lb = {k: lb[k] for k in LABELS} | {"mirrored": False}
        clips += [(lb, m), (mirror_labels(lb), m.mirrored())]
    return clips


def _text_rng(text):
    """The request text's generator for the order of takes of one kind (two wordings of one
    kind may start from different takes)."""
    return np.random.default_rng(zlib.crc32(text.encode("utf-8")))


def _hangs(m):
    """Whether both wrists are below the pelvis in the clip's first pose."""
    p = m.slice(0, 1).positions()[0]
    return bool(np.all(p[[JOINT_INDEX["left_wrist"], JOINT_INDEX["right_wrist"]], 2]
                       < p[JOINT_INDEX["pelvis"], 2]))


def _hanging_arms(rotations, pose):
    """Local `rotations` (T, J, 4) with the arms, neck and head of `pose` (J, 4), the upper
    arms held in the world (as they hang) rather than on the swaying chest: held on it, a
    hanging hand rose with the chest's tilt to the pelvis' height."""
    out = rotations.copy()
    out[:, HELD_JOINTS] = pose[HELD_JOINTS]
    world = forward_rotations(out)
    first = forward_rotations(pose[None])[0]
    parents = PARENTS[UPPER_ARMS]
    out[:, UPPER_ARMS] = Q.mul(Q.conj(world[:, parents]), first[UPPER_ARMS])
    return out


def _back_and_forth(n, length):
    """`n` frame indices that play `length` frames forward, then backward, and so on: a
    standing body's slow sway has no seam where it turns back."""
    if length < 2:
        return np.zeros(n, dtype=int)
    k = np.arange(n) % (2 * (length - 1))
    return np.where(k < length, k, 2 * (length - 1) - k)


def _duration(m):
    return (m.num_frames - 1) / m.fps


def played_backward(m):
    """Motion `m` with its frames in reverse order: a forward walk played backward walks
    backward, stepping as a backward walk steps (toe first)."""
    out = Motion(m.fps, m.root_translation[::-1].copy(), m.rotations[::-1].copy(),
                 m.offsets.copy(), dict(m.meta))
    out.meta["memory"] = dict(m.meta.get("memory") or {}, played_backward=True)
    return out


def then_stand(first, stand, fade=STOP_SECONDS):
    """Motion `first` up to its last frame, then `stand` (same rate), turned and moved to go
    on from where `first` ends and facing its way; `first`'s last `fade` seconds blended
    into `stand`'s first pose (a take walks on; the data never stops one)."""
    turn = Q.from_yaw(Q.yaw(first.rotations[-1, 0]) - Q.yaw(stand.rotations[0, 0]))
    rot2 = stand.rotations.copy()
    rot2[:, 0] = Q.mul(turn, rot2[:, 0])
    root2 = Q.rotate(turn, stand.root_translation - stand.root_translation[0])
    root2[:, :2] += first.root_translation[-1, :2]
    root2[:, 2] = stand.root_translation[:, 2]
    rot1, root1 = first.rotations[:-1].copy(), first.root_translation[:-1].copy()
    k = min(int(round(fade * first.fps)), len(rot1) - 1)
    if k > 0:
        w = np.linspace(0.0, 1.0, k + 2)[1:-1]
        rot1[-k:] = Q.slerp(rot1[-k:], rot2[:1], w[:, None])
        root1[-k:, 2] = (1.0 - w) * root1[-k:, 2] + w * root2[0, 2]
    out = Motion(first.fps, np.concatenate([root1, root2]), np.concatenate([rot1, rot2]),
                 first.offsets.copy(), dict(first.meta))
    out.meta["memory"] = dict(first.meta.get("memory") or {},
                              then=(stand.meta.get("memory") or {}))
    return out


def _forward(labels):
    return label_parts(labels)["trajectory"].startswith(FORWARD)


def _travels(labels):
    return label_parts(labels)["trajectory"] != IDLE["trajectory"]


def _loops(labels, m):
    """A straight gait, which may be looped to any length."""
    return _travels(labels) and turn(m) < STRAIGHT_DEG


def _fits(labels, m, seconds):
    return _loops(labels, m) or \
        seconds / SLOWEST - 1e-6 <= _duration(m) <= LONGEST_CUT * seconds + 1e-6


def _slowed(labels, m, seconds):
    """A clip that does not loop and is shorter than `seconds`, slowed to last them (at its
    own frame rate); any other clip as it is."""
    d = _duration(m)
    if _loops(labels, m) or d >= seconds - 1e-9 or d <= 0:
        return m
    return Motion(m.fps * d / seconds, m.root_translation, m.rotations, m.offsets).resample(m.fps)


def turn(m, last=-1):
    """Degrees the clip's heading turns from its first frame to its `last`."""
    d = Q.yaw(m.rotations[last, 0]) - Q.yaw(m.rotations[0, 0])
    return abs(np.degrees(np.arctan2(np.sin(d), np.cos(d))))


_lock = threading.Lock()
_banks = {}


def of(model):
    """The bank beside a loaded generator (its folder's MEMORY_FILE), or None where there is
    none (an ablation's folder): loaded once per folder (a bank made later is found)."""
    path = (Path(model.dir) / MEMORY_FILE).resolve()
    with _lock:
        if path not in _banks and path.is_file():
            _banks[path] = Memory(path)
        return _banks.get(path)
