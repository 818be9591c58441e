"""What to generate (CONTRACT.md section 6): one value, validated before any work is done.

    Request(text="a person walks forward, then waves", parts={"left_arm": "..."}, seconds=6.0,
            fps=30, seed=0, variations=1, trajectory=None, edit=None, keyframes=None,
            loop=False, style=None, guidance=None, steps=None, preset="quality")

edit: {"base": Motion, "parts": [part, ...], "frames": (start, stop)} (half-open, base frames;
the result has the base's length and fps). keyframes: {"motion": Motion (its frames are the
poses, in order), "frames": [f0, f1, ...]} (output frames, increasing). trajectory: the
contract trajectory JSON as a dict (core.trajectory).
"""
from dataclasses import dataclass, field

import numpy as np

from ..errors import MotionError
from ..motion import Motion
from ..skeleton import PARTS
from ..text.tokens import strip_control
from ..trajectory import parse_trajectory

MAX_SECONDS = 60.0
PRESETS = {"draft": {"steps": 4, "guidance": 2.5}, "quality": {"steps": 20, "guidance": 2.5}}
MAX_STEPS = 100
MAX_GUIDANCE = 10.0
MAX_VARIATIONS = 16


@dataclass
class Request:
    text: str = ""
    parts: dict = field(default_factory=dict)
    seconds: float = 6.0
    fps: float = 30.0
    seed: int = 0
    variations: int = 1
    trajectory: dict = None
    edit: dict = None
    keyframes: dict = None
    loop: bool = False
    style: str = None
    guidance: float = None
    steps: int = None
    preset: str = "quality"

    def validated(self):
        """A copy with defaults filled in and the trajectory parsed; MotionError naming the
        first thing that is wrong."""
        text = clean_text(self.text, "text")
        if not isinstance(self.parts, dict):
            raise MotionError("parts must be a mapping {part: text}")
        parts = {}
        for p, t in self.parts.items():
            if p not in PARTS:
                raise MotionError(f"unknown part '{p}' (one of: {', '.join(PARTS)})")
            t = clean_text(t, f"part {p}")
            if t:
                parts[p] = t
        if not text and not parts:
            raise MotionError("nothing to generate: the text is empty and no part text is given")
        if self.preset not in PRESETS:
            raise MotionError(f"unknown preset '{self.preset}' (one of: {', '.join(PRESETS)})")
        steps = PRESETS[self.preset]["steps"] if self.steps is None else self.steps
        guidance = PRESETS[self.preset]["guidance"] if self.guidance is None else self.guidance
        steps = _number(steps, "steps", 1, MAX_STEPS, integer=True)
        guidance = _number(guidance, "guidance", 0.0, MAX_GUIDANCE)
        fps = _number(self.fps, "fps", 1, 240)
        seed = _number(self.seed, "seed", 0, 2 ** 31 - 1, integer=True)
        variations = _number(self.variations, "variations", 1, MAX_VARIATIONS, integer=True)
        seconds = self.seconds
        edit = keyframes = trajectory = None
        if self.edit is not None:
            edit = _edit(self.edit)
            fps, seconds = edit["base"].fps, edit["base"].seconds
        else:
            seconds = float(_number(seconds, "seconds", 0.0, MAX_SECONDS, low_open=True))
        frames = edit["base"].num_frames if edit else max(2, int(round(seconds * fps)))
        if self.keyframes is not None:
            keyframes = _keyframes(self.keyframes, frames)
        if self.trajectory is not None:
            trajectory = parse_trajectory(self.trajectory, source="trajectory")
        style = clean_text(self.style, "style") or None
        return Request(text, parts, seconds, fps, seed, variations, trajectory, edit, keyframes,
                       bool(self.loop), style, guidance, steps, self.preset), frames


def clean_text(value, what):
    """A prompt without control characters, runs of spaces squeezed ("" for None)."""
    if value is None:
        return ""
    if not isinstance(value, str):
        raise MotionError(f"{what} must be text, got {type(value).__name__}")
    return strip_control(value)


def _number(v, name, lo, hi, integer=False, low_open=False):
    try:
        f = float(v)
    except (TypeError, ValueError):
        raise MotionError(f"{name} must be a number, got {v!r}") from None
    if isinstance(v, bool) or not np.isfinite(f) or (integer and f != int(f)):
        raise MotionError(f"{name} must be {'an integer' if integer else 'a finite number'}, "
                          f"got {v!r}")
    if f < lo or f > hi or (low_open and f <= lo):
        lo_s = f"> {lo:g}" if low_open else f">= {lo:g}"
        raise MotionError(f"{name} must be {lo_s} and <= {hi:g}, got {v!r}")
    return int(f) if integer else f


def _motion_of(value, keys, motion_key, what):
    """The Motion under `motion_key` of a dict that must have `keys`."""
    if not isinstance(value, dict) or not set(keys) <= set(value):
        raise MotionError(f"{what} needs " + ", ".join(f"'{k}'" for k in keys))
    if not isinstance(value[motion_key], Motion):
        raise MotionError(f"{what} '{motion_key}' must be a motion (a contract .npz)")
    return value[motion_key]


def _edit(edit):
    base = _motion_of(edit, ("base", "parts", "frames"), "base", "edit")
    parts = edit["parts"]
    if isinstance(parts, str):
        parts = [p.strip() for p in parts.split(",") if p.strip()]
    parts = list(parts)
    if not parts:
        raise MotionError(f"edit parts: none given (one or more of: {', '.join(PARTS)})")
    for p in parts:
        if p not in PARTS:
            raise MotionError(f"edit parts: unknown part '{p}' (one of: {', '.join(PARTS)})")
    try:
        start, stop = (int(v) for v in edit["frames"])
    except (TypeError, ValueError):
        raise MotionError(f"edit frames must be START:END, got {edit['frames']!r}") from None
    T = base.num_frames
    if not 0 <= start < stop <= T:
        raise MotionError(f"edit frames {start}:{stop} are empty or outside the base "
                          f"(0:{T}, half-open)")
    if T > round(MAX_SECONDS * base.fps):        # as many frames as a 60 s request gets
        raise MotionError(f"edit base is {base.seconds:.1f} s long; at most {MAX_SECONDS:g} s")
    return {"base": base, "parts": [p for p in PARTS if p in parts], "frames": (start, stop)}


def _keyframes(keys, frames):
    motion = _motion_of(keys, ("motion", "frames"), "motion", "keyframes")
    raw = keys["frames"]
    if isinstance(raw, str):
        raw = [v for v in raw.split(",") if v.strip()]
    try:
        at = [int(v) for v in raw]
    except (TypeError, ValueError):
        raise MotionError(f"keyframe frames must be integers, got {raw!r}") from None
    if not at:
        raise MotionError("keyframe frames: none given")
    if len(at) != motion.num_frames:
        raise MotionError(f"keyframes: {len(at)} frames given for {motion.num_frames} poses")
    if any(b <= a for a, b in zip(at, at[1:])):
        raise MotionError(f"keyframe frames must increase strictly, got {at}")
    if at[0] < 0 or at[-1] >= frames:
        raise MotionError(f"keyframe frames must lie in 0..{frames - 1} (the motion's length), "
                          f"got {at}")
    return {"motion": motion, "frames": at}
