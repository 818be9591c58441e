"""The retrieval baseline: a generator that returns real training motion.

    gen = Retrieval(core.dataset.load(cache, "train"))
    motion = gen(task, seed)          # the bench's generator signature (core.bench)

It cannot compose (one clip for the whole prompt) or follow paths; an edit keeps the base
outside the edited parts. `loop_to_length` and `paste_parts` are also what the evaluators'
composites are made of.
"""
import time

import numpy as np

from ..motion import Motion
from ..skeleton import PART_INDICES


class Retrieval:
    """Nearest training clip by caption embedding, cut or looped to the asked length.

    Real motion, but no composition (one clip for the whole prompt) and no control (paths and
    edit regions are ignored except that an edit keeps the base outside the edited parts)."""

    name = "retrieval baseline"

    def __init__(self, clips):
        from ..text.captions import all_captions
        from ..text.encoder import encode
        self.clips = clips
        texts, owner = [], []
        for i, c in enumerate(clips):
            for t in all_captions(c.labels):
                texts.append(t)
                owner.append(i)
        self.owner = np.array(owner)
        self.bank = encode(texts)
        self.encode = encode

    def __call__(self, task, seed=0):
        if task.get("variations", 1) > 1:
            return [self(dict(task, variations=1), seed + k) for k in range(task["variations"])]
        t0 = time.perf_counter()
        text = task["text"] or " ".join(v for v in task.get("parts", {}).values())
        q = self.encode([text])[0]
        t1 = time.perf_counter()
        scores = self.bank @ q
        # many clips share a caption (same content and style): the seed picks among the ties
        tied = np.unique(self.owner[scores >= scores.max() - 1e-6])
        clip = self.clips[int(np.random.default_rng(seed).choice(tied))]
        n = int(round(task["seconds"] * clip.motion.fps))
        motion = loop_to_length(clip.motion, n)
        t2 = time.perf_counter()
        if "edit" in task:
            motion = paste_parts(task["edit"]["base"], motion, task["edit"]["parts"],
                                 task["edit"]["frames"])
        motion.meta["timing"] = {"text": t1 - t0, "sample": t2 - t1,
                                 "post": time.perf_counter() - t2}
        return motion


def loop_to_length(motion, n):
    """Cut a clip to n frames, or loop it (translation continued from the last frame, one
    last step on: the seam does not stand still)."""
    T = motion.num_frames
    if n <= T:
        return motion.slice(0, n)
    reps = int(np.ceil(n / T))
    root, rots = [motion.root_translation], [motion.rotations]
    shift = motion.root_translation[-1] - motion.root_translation[0]
    if T > 1:
        shift = shift + motion.root_translation[-1] - motion.root_translation[-2]
    shift[2] = 0.0
    for k in range(1, reps):
        root.append(motion.root_translation + k * shift)
        rots.append(motion.rotations)
    return Motion(motion.fps, np.concatenate(root)[:n], np.concatenate(rots)[:n],
                  motion.offsets.copy(), dict(motion.meta))


def paste_parts(base, donor, parts, frames):
    """The base with the donor's local rotations of `parts` over frames [start, stop)."""
    out = base.copy()
    start, stop = frames
    n = min(stop - start, donor.num_frames)
    for p in parts:
        for j in PART_INDICES[p]:
            if j != 0:
                out.rotations[start:start + n, j] = donor.rotations[:n, j]
    return out
