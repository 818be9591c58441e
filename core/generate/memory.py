"""Real motion to start from: a small bank of training clips shipped beside the generator
(`models/generator/memory.npz`, made by `python -m models.training.memory`), and the rule for
when a request starts from one of them instead of from pure noise.

A request starts from a clip when one clip of the data answers it part by part: one period,
each of its seven part texts matching the clip's (its labels' part texts,
core.text.captions.label_parts) at text-encoder cosine >= MIN_MATCH, the same style ("normal"
where none is said), and no path, edit, keyframes or loop (the caller checks those). The clip is
noised to STRENGTH and denoised with the request's own text, so the network still makes the
motion; the clip gives it the style and stride that the network alone renders poorly
(BENCHMARKS.md, "Starting from real motion"; `tools/init_check.py`). A clip shorter than the
request is looped only where it travels (a gait); anything else must be long enough, so a
raise is never raised twice.

    bank = memory.of(model)                    # None where the model folder has no bank
    starts = bank.starts(parts, style, seeds, seconds, text)  # a Motion per seed, or None
"""
import json
import threading
import zlib
from pathlib import Path

import numpy as np

from .. import quat as Q
from ..dataset import mirror_labels
from ..errors import MotionError
from ..motion import Motion
from ..skeleton import NUM_JOINTS, PARTS
from ..text.captions import canonical_style, label_parts
from ..text.vocabulary import IDLE
from .retrieval import loop_to_length

MEMORY_FILE = "memory.npz"
MIN_MATCH = 0.9        # every part text; compositions the data never shows score <= 0.4
STRENGTH = 0.6         # the noise level the clip is started from (1 = pure noise)
FPS = 10.0             # storage rate: the sampler renders the detail
PER_KIND = 2           # clips kept per content and style (the zip's size budget)
ROOT_UNIT = 1e-3       # metres per stored root step (int16)
REBUILD = "python -m models.training.memory (make memory)"


def pack(clips, fps=FPS):
    """{array name: array} of the bank: clips = [(labels, Motion)], stored at `fps`:
    quaternions in steps of 1/127 (each on the previous frame's side, so they change little),
    the root in mm from its first frame's ground spot, both as each frame's change from the
    one before (a clip's first frame: its value), which compresses a third smaller, losslessly
    (the quaternions' changes modulo 256)."""
    rot, root, lengths, offsets, labels = [], [], [], [], []
    for lb, m in clips:
        at = np.arange(0.0, m.num_frames - 1 + 1e-9, m.fps / fps)
        idx = np.round(at).astype(int)
        q = Q.make_continuous(m.rotations[idx])
        r = m.root_translation[idx] - np.r_[m.root_translation[0, :2], 0.0]
        rot.append(np.diff(np.round(q * 127).astype(np.int64), axis=0, prepend=0) % 256)
        root.append(np.diff(np.round(r / ROOT_UNIT).astype(np.int64), axis=0, prepend=0))
        lengths.append(len(idx))
        offsets.append(m.offsets.astype(np.float16))
        labels.append({k: lb[k] for k in ("dataset", "content", "style", "file")})
    return {"fps": np.float32(fps), "rot": np.concatenate(rot).astype(np.uint8),
            "root": np.concatenate(root).astype(np.int16),
            "lengths": np.array(lengths, np.int32), "offsets": np.stack(offsets),
            "labels": np.array(json.dumps(labels))}


class Memory:
    def __init__(self, path):
        self.path = Path(path)
        try:
            with np.load(self.path) as z:
                fps, rot, root = float(z["fps"]), z["rot"], z["root"]
                lengths, offsets = z["lengths"], z["offsets"]
                labels = json.loads(str(z["labels"]))
            if rot.shape[1:] != (NUM_JOINTS, 4) or len(labels) != len(lengths):
                raise ValueError(f"arrays of {rot.shape} for {len(labels)} clips")
        except (OSError, ValueError, KeyError, TypeError) as e:
            raise MotionError(f"{self.path}: corrupt motion bank ({type(e).__name__}: {e}; "
                              f"rebuild it with: {REBUILD})") from None
        self.clips = []                 # (labels, Motion), each clip and its mirror
        ends = np.cumsum(lengths)
        for lb, off, a, b in zip(labels, offsets, ends - lengths, ends):
            q = (np.cumsum(rot[a:b].astype(np.int64), axis=0) + 128) % 256 - 128
            q = Q.normalize(q.astype(np.float64))
            r = np.cumsum(root[a:b].astype(np.float64), axis=0) * ROOT_UNIT
            m = Motion(fps, r, q, off.astype(np.float64))
            lb = dict(lb, mirrored=False)
            self.clips += [(lb, m), (mirror_labels(lb), m.mirrored())]
        self.by_key = {}
        for i, (lb, _) in enumerate(self.clips):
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

    def kind(self, parts, style):
        """The bank's clip indices for one period's part texts and a style, or [] where no
        clip answers every part."""
        from ..text.encoder import encode
        if any(not isinstance(parts.get(p), str) for p in PARTS):
            return []
        emb = self._embeddings()
        q = encode([parts[p] for p in PARTS])
        score = {k: min(float(q[j] @ emb[t]) for j, t in enumerate(k)) for k in self.part_keys}
        best = max(score, key=score.get)
        if score[best] < MIN_MATCH:
            return []
        return self.by_key.get((best, canonical_style(style)), [])

    def starts(self, parts, style, seeds, seconds, text=""):
        """One Motion per seed to start from (a clip of the kind, cut or, for a gait, looped
        to `seconds`), or None. The request's `text` orders the kind's clips (two wordings
        of one kind start at different clips) and the seed takes the next: consecutive seeds,
        as variations are, take different clips while the kind has enough."""
        pool = [i for i in self.kind(parts, style)
                if _duration(self.clips[i][1]) >= seconds - 1e-6 or _travels(self.clips[i][0])]
        if not pool:
            return None
        order = np.random.default_rng(zlib.crc32(text.encode("utf-8"))).permutation(pool)
        out = []
        for seed in seeds:
            lb, m = self.clips[order[seed % len(order)]]
            m = loop_to_length(m, int(np.ceil(seconds * m.fps - 1e-9)) + 1)
            m.meta = {"memory": {"file": lb["file"], "mirrored": lb["mirrored"]}}
            out.append(m)
        return out


def _duration(m):
    return (m.num_frames - 1) / m.fps


def _travels(labels):
    return label_parts(labels)["trajectory"] != IDLE["trajectory"]


_lock = threading.Lock()
_banks = {}


def of(model):
    """The bank beside a loaded generator (its folder's MEMORY_FILE), or None where there is
    none (an ablation's folder): loaded once per folder."""
    path = Path(model.dir) / MEMORY_FILE
    with _lock:
        if path not in _banks:
            _banks[path] = Memory(path) if path.is_file() else None
        return _banks[path]
