"""generate(Request) -> [Motion]: conditioning, windows, sampling, post-processing.

Everything the product asks of the generator is known values + a mask over frames x channels
at the model's rate (core.generate.representation), in one ground frame:
- a path: root x, y and heading on every frame;
- a regional edit: every channel of the base except the edited parts' over the edited frames,
  sampled from a free draft of the edited parts pasted on the base (EDIT_DRAFT_STRENGTH), whose
  head and arms are known too inside the edit, away from its seams, where they act on their
  own (EDIT_KEEP_PARTS);
- keyframes: whole poses at some frames;
- long motions: windows of the model's length overlapping by OVERLAP frames, each with the
  previous window's tail as known frames (re-expressed in the window's own start frame).
Post-processing then writes the known values exactly at the output rate.
"""
import dataclasses
import time

import numpy as np

from .. import quat as Q
from ..footpin import contact_runs
from ..motion import Motion, resample
from ..text.vocabulary import IDLE, content_parts
from ..trajectory import parse_trajectory, sample_path
from . import compose, memory, postprocess as P
from . import representation as R
from .request import PRESETS, Request
from .sampler import Cancelled, get_model

OVERLAP_SECONDS = 2.0
TRAJECTORY_GUIDANCE = 1.0
# Free generation runs its first, pure-noise step unguided (guidance there extrapolates
# toward the text's average motion: make bench, the ablation row "guided from the first
# step" against the shipped row, same weights: FID 329 -> 265, style 0.73 -> 0.87). Counted
# in steps: as a noise level (t / T <= 0.9) it left the first two of 20 steps unguided once
# the preset went from 10 steps to 20 (FID 124.0 against 109.6, BENCHMARKS.md "One unguided
# step"). Requests with known values (a path, an edit, keyframes) are guided from the start:
# without it a path's legs read as walking less often (previous weights, bench path tasks,
# 3 seeds: 0.92 -> 0.67) and held-out edits were heard less (previous weights,
# tools/edit_check.py: 0.458 -> 0.375 on the edited frames).
UNGUIDED_STEPS = 1
# ... and below this noise level (t / T) it runs the conditional rows alone: the text has set
# the motion there, and the unconditional rows cost as much (Kynkaanniemi et al. 2024 guide
# only in a middle interval). make bench, one-row runs: FID 53.63 -> 53.28, recognition as
# before. Requests with known values or a loop stay guided to the end: along a path a
# backward walk skated more (tools/path_check.py, 6 seeds: backward arc 0.021 -> 0.059, line
# 0.007 -> 0.018). A bank start's render (memory.RENDER_STRENGTH, below the floor) runs the
# text's rows alone. So does a turning path the request's words imply (compose.turning_path;
# forward gaits): tests/data/phrasings_turns.json 0.874 -> 0.879, phrasings_turns_B.json 0.741
# -> 0.729, phrasings_sequences.json 0.933 and its gliding feet (tools/turn_check.py --file)
# as guided to the end, in 0.85x the time.
GUIDANCE_FLOOR = 0.3
# A regional edit starts from a draft: the edited parts generated freely (nothing known, the
# edit's text), pasted on the base and noised to this level, then denoised with the base known
# around them. Denoised from pure noise, the known body predicts its own arm (a walk's swing)
# and the text is heard less (tools/edit_check.py, see BENCHMARKS.md). 1.0 = no draft.
# 0.25 rather than 0.4: held-out edits on the edited frames, set 1 / set 2, 0.792 / 0.833
# against 0.750 / 0.833 (shipped weights), 0.833 / 0.667 against 0.792 / 0.667 (previous).
EDIT_DRAFT_STRENGTH = 0.25
# ... and the draft's head and arms are kept as they are inside the edit where they act on
# their own (_draft_kept), the network making only the EDIT_SEAM_SECONDS at each seam into
# the base: denoised with the base known, even from noise level 0.02, the network gives a
# waving arm on a walk the walk's own swing back (0.4 of a standard deviation off the draft),
# and the wave read as a raise. Held-out edits over 4 seeds (BENCHMARKS.md "Edits keep their
# draft"): set 1 / set 2 0.844 / 0.760 -> 0.906 / 0.844. The legs, torso and ground path are
# still denoised whole: they must fit the base's contacts; so is an arm told to idle or to
# swing with the legs (compose.follows_body), in those periods: kept from the draft, a raise's
# lowering read as raise 0.917 instead of 1.000 (tools/raise_check.py, 8 s) and a walk's swing
# came out of phase with the legs.
EDIT_KEEP_PARTS = ("head", "left_arm", "right_arm")
EDIT_SEAM_SECONDS = 0.5
# A start from a motion at noise level s (a bank take, an edit's draft, SDEdit) walks the
# schedule in the step sizes of a run from pure noise: the request's steps x s of them, and at
# least the draft preset's (an edit's seam from its draft in 1 step, 4 x 0.25: 2.27x the base's
# acceleration, against 1.95x in 4). Bank starts take 12 steps of the quality preset's 20, not
# 20 (make bench, one-row runs: FID 54.16 -> 53.63, recognition as before).
MIN_START_STEPS = PRESETS["draft"]["steps"]
# An arm lowered from a raise into a walk's or run's swing while the other arm swings: the
# network makes the lowering over this long, and the swing after it is the other arm's,
# mirrored, half a swing earlier (postprocess.mirrored_swing). Made by the network around the
# known body, the swing came out in phase but about half as wide as the other arm's.
LOWER_SECONDS = 1.0
# a loop ties everything but the ground position (the root keeps its travel) and contacts
LOOP_CHANNELS = np.r_[2:R.CONTACTS.start]


def generate(request, progress=None, model=None, init=None, strength=memory.STRENGTH,
             _once=False):
    """Motions for a Request (CONTRACT.md section 6), one per variation. `progress(fraction,
    message)` is called as it goes; returning False cancels (raises Cancelled).

    init: a Motion to start from instead of noise (SDEdit at noise level `strength`; the
    retrieval-initialised variant of the bench), placed in the request's ground frame.
    Without one, a request the model's motion bank answers starts from its clips
    (core.generate.memory, meta["memory"]).
    _once: the first pass of _raise_once (the raise as asked)."""
    if not isinstance(request, Request):
        raise TypeError("generate() takes a core.generate.Request")
    t0 = time.perf_counter()
    req, n_out = request.validated()
    model = model or get_model()
    later = compose.later_arms(req) if init is None else []
    if later:
        return _arms_later(req, later, progress, model)
    fps_m, fps_out = model.fps, float(req.fps)
    # model frames covering the output's duration (resampled down to n_out afterwards)
    L = max(2, int(np.ceil((n_out - 1) * fps_m / fps_out - 1e-9)) + 1)
    _report(progress, 0.0, "reading the text")
    periods = compose.plan(req)
    lower = compose.raising_arms(req, periods) if init is None and not _once else {}
    if lower:
        return _raise_once(req, lower, periods, progress, model)
    if init is None and compose.head_alone(req, periods):
        return _head_later(req, periods[0]["parts"]["head"], progress, model)
    implied = compose.implied_path(req, periods) if init is None else None
    if implied is not None:
        req = dataclasses.replace(req, trajectory=parse_trajectory(implied, source="implied"))
        if len(periods) > 1:                 # the path says the distance
            periods = compose.unsaid_distances(periods)
    frame_period = compose.frame_periods(periods, L)
    if request.trajectory is not None and req.edit is None and init is None:   # the user's
        # path stands still somewhere (an edit's parts outside it carry no text: left alone)
        periods, frame_period = compose.paused(
            periods, frame_period, sample_path(req.trajectory, L, fps_m)[0], fps_m,
            compose.style_of(req))
    vec, null = compose.encode_periods(periods, model.slots)
    t1 = time.perf_counter()

    turned = compose.path_turned(periods) if req.trajectory is not None and isinstance(
        req.trajectory["facing"], str) else 0.0       # a facing in degrees is the user's
    known, mask, origin, yaw, path = _constraints(req, L, n_out, fps_m, fps_out, turned)
    seeds = [req.seed + k for k in range(req.variations)]
    starts = _memory_starts(req, periods, seeds, model, (n_out - 1) / fps_out,
                            implied is not None) if init is None else None
    if starts is not None:
        strength = memory.STRENGTH
    x_init, span = None, (0.05, 0.95)
    if init is not None or starts is not None:
        x_init = np.stack([_init_features(m, L, fps_m, origin, yaw)
                           for m in (starts or [init] * len(seeds))])
    elif req.edit is not None and EDIT_DRAFT_STRENGTH < 1.0:
        draft = _sample_windows(model, req, known, np.zeros_like(mask), vec, null,
                                frame_period, seeds, progress, span=(0.05, 0.35),
                                unguided=UNGUIDED_STEPS)
        # the draft's edited channels on the base; its ground path is not the base's
        take = ~mask
        take[:, R.ROOT.start:R.HEADING.stop] = False
        x_init = np.where(take[None], draft, known[None])
        strength, span = EDIT_DRAFT_STRENGTH, (0.35, 0.95)
        keep = ~mask & _draft_kept(mask, periods, frame_period, req.edit["parts"], fps_m,
                                   req.loop)
        known = np.where(keep[None], draft, known[None])
        mask = np.repeat((mask | keep)[None], len(seeds), 0)
    x = _sample_windows(model, req, known, mask, vec, null, frame_period, seeds, progress,
                        x_init, strength, span, _unguided(req), floor=GUIDANCE_FLOOR if (
                            implied or {}).get("facing") == "path" else None)
    if starts is not None:
        x += _render_error(model, req, known, mask, vec, null, frame_period, seeds, x_init, x)
    t2 = time.perf_counter()

    _report(progress, 0.95, "post-processing")
    out = []
    for k, seed in enumerate(seeds):
        m = _finish(x[k], req, n_out, fps_m, origin, yaw, path, model.config.get("smooth"))
        m.meta = _meta(req, periods, seed, model)
        if implied is not None:
            m.meta["implied_path"] = implied
        if turned:
            m.meta["path_turned_deg"] = round(float(np.rad2deg(turned)), 6)
        if starts is not None:
            m.meta["memory"] = starts[k].meta["memory"]
        out.append(m)
    t3 = time.perf_counter()
    for m in out:
        m.meta["timing"] = {"text": t1 - t0, "sample": t2 - t1, "post": t3 - t2}
    _report(progress, 1.0, "done")
    return out


def _memory_starts(req, periods, seeds, model, seconds, implied=False):
    """Clips of the model's motion bank to start from (core.generate.memory), one per seed,
    for a one-period request with no edit, keyframes or loop that one clip (or a gait with a
    standing clip's arms) answers, along a path only a forward gait, or a body told only to
    stand (a held standing pose: memory.Memory.held); else None. (A loop started
    from a clip, which does not loop, jumped at the seam: 2.8x the acceleration there,
    against 1.4x from noise.)"""
    if req.edit is not None or req.keyframes or req.loop or len(periods) > 2:
        return None
    bank = memory.of(model)
    if bank is None:
        return None
    said = (req.text or "") + "".join(f"|{p}={t}" for p, t in sorted(req.parts.items()))
    if len(periods) == 2:
        return _move_starts(bank, req, periods, seeds, seconds, said) if implied else None
    if req.trajectory is not None:       # the path says the distance: a clip need not
        periods = compose.unsaid_distances(periods)
    style, along = compose.style_of(req), req.trajectory is not None
    starts = bank.starts(periods[0]["parts"], style, seeds, seconds, said, forward=along)
    turned = compose.path_turned(periods)
    forward = compose.forward_gait(periods[0]) if starts is None and along else None
    if forward is not None and not turned:
        # the path says where a gait goes ("walks in a circle" along a circle): from noise,
        # its legs rose to the knee (0.6 m ankles) in 6 of 6; the data's forward gait's take
        starts = bank.starts(forward, style, seeds, seconds, said, forward=True)
    elif forward is not None and turned == compose.WAY_FACING["backward"]:
        # a backward walk: a forward walk's take played backward (from noise, a leg held up
        # in 2 of 8 seeds; from the data's few backward takes, slide 8.1 cm/s)
        starts = bank.starts(forward, style, seeds, seconds, said, forward=True)
        starts = starts and [memory.played_backward(m) for m in starts]
    elif forward is not None and implied and turned in SIDEWAYS_TAKES:
        # a sideways walk along its implied path: the data's walk to that side (its words
        # matched no take's: 0.75 against MIN_MATCH; from noise the legs read "other" or
        # "stand" in 5 of 28). The take walks with the body turned toward its way; started
        # facing forward, the network, shown the sideways path, steps it sideways
        starts = bank.starts(_gait_of(periods[0]["parts"], SIDEWAYS_TAKES[turned]), style,
                             seeds, seconds, said)
    elif starts is None and not along and compose.stands_idle(periods[0]):
        # nothing to do: from noise an arm rose to the head in 2 of 4 seeds ("a person stands
        # still"), in 4 of 4 for "idle standing pose, arms relaxed at the sides"
        starts = bank.held(style, seeds, seconds, said)
    return starts


# the data's content a straight move starts from, by the way it goes (backward: the forward
# walk's take played backward, as for a lone backward walk; to a side: the data's walk that
# way), and a sideways walk by the angle its chest is turned from its path (WAY_FACING)
STEP_TAKES = {"forward": "walk", "backward": "walk", "backwards": "walk", "left": "walk-left",
              "right": "walk-right"}
SIDEWAYS_TAKES = {compose.WAY_FACING[w]: STEP_TAKES[w] for w in ("left", "right")}


def _gait_of(parts, content):
    """The part texts with the legs and trajectory of a data content's ("walk-left")."""
    said = content_parts(content)
    return dict(parts, **{k: said[k] for k in compose.LEGS})


def _move_starts(bank, req, periods, seeds, seconds, said):
    """Starts for a straight move along its implied path and a stand after it (counted steps,
    compose.counted_steps; a said distance; a walk backward or sideways, then an arm action):
    the gait's take over the move's time, then a held standing pose (memory.then_stand), or
    a standing take where the stand does something (a wave goes on); None for any other two
    periods or where the bank has neither. (From noise, both legs stuck out ahead in the air
    over the first second in a quarter of the counted steps: tools/step_check.py.)"""
    walk, stand = periods
    move = compose.straight_move(walk)
    if move is None or any(stand["parts"][k] != IDLE[k] for k in compose.LEGS):
        return None
    way, gait, _ = move
    content = "run" if gait == "run" else STEP_TAKES[way]
    parts = _gait_of(walk["parts"], content)
    t = seconds * walk["weight"] / (walk["weight"] + stand["weight"])
    style = compose.style_of(req)
    first = bank.starts(parts, style, seeds, t, said, forward=content in ("walk", "run"))
    rest = bank.held(style, seeds, seconds - t, said) if compose.stands_idle(stand) else \
        bank.starts(stand["parts"], style, seeds, seconds - t, said)
    if not first or not rest:
        return None
    if content == "walk" and way != "forward":
        first = [memory.played_backward(m) for m in first]
    return [memory.then_stand(a, b) for a, b in zip(first, rest)]


def _render_error(model, req, known, mask, vec, null, frame_period, seeds, x_init, x):
    """(K, L, F): what the network's rendering of sample `x` takes from the clips it started
    from, to add to it: the clip minus its render (memory.RENDER_STRENGTH), low-passed (a slow
    drift of the pose), and the clip's own motion between memory.DETAIL_SMOOTH and
    DETAIL_SIGMA seconds, which the sample lacks (a wave's swing, which the network halves;
    below DETAIL_SMOOTH, the bank's 10 fps storage steps). Zero on the ground position (the
    feet set it), the contacts and whatever is known (a path's)."""
    rendered = _sample_windows(model, req, known, mask, vec, null, frame_period, seeds, None,
                               x_init, memory.RENDER_STRENGTH, steps=memory.RENDER_STEPS)
    ch = np.r_[R.ROOT.start + 2:R.CONTACTS.start]
    out = np.zeros_like(x_init)
    for k in range(len(out)):
        drift = P.gaussian((x_init[k] - rendered[k])[:, ch], memory.RENDER_SIGMA * model.fps)
        lacking = (x_init[k] - x[k])[:, ch] - drift
        out[k][:, ch] = drift + P.gaussian(lacking, memory.DETAIL_SMOOTH * model.fps) \
            - P.gaussian(lacking, memory.DETAIL_SIGMA * model.fps)
    return np.where(mask, 0.0, out)


def _init_features(m, L, fps_m, origin, yaw):
    """(L, F) features of a Motion to start from, at the model's rate, in the request's
    ground frame."""
    im = _interp_motion(m, np.minimum(np.arange(L) * m.fps / fps_m, m.num_frames - 1))
    return R.unframe(R.motion_to_features(im)[0], origin, yaw)


def _draft_kept(mask, periods, frame_period, parts, fps_m, loop=False):
    """(L, F) bool: the channels of each part of EDIT_KEEP_PARTS among `parts` on the edited
    frames of the periods where it acts on its own (not compose.follows_body), at least
    EDIT_SEAM_SECONDS from either end of each such run of frames that lies inside the motion
    (or at its start or end, in a loop: they meet there)."""
    L = mask.shape[0]
    seam = int(round(EDIT_SEAM_SECONDS * fps_m))
    keep = np.zeros_like(mask)
    for p in parts:
        if p not in EDIT_KEEP_PARTS:
            continue
        ch = R.part_mask([p])
        acts = np.array([not compose.follows_body(p, per["parts"].get(p)) for per in periods])
        for a, b in contact_runs(acts[frame_period] & (~mask[:, ch]).any(1), shortest=1):
            lo, hi = a + (seam if a > 0 or loop else 0), b - (seam if b < L or loop else 0)
            keep[lo:max(lo, hi), ch] = True
    return keep


def _raise_once(req, lower, periods, progress, model):
    """A long raise (compose.raising_arms, {arm: text after it}): generated as asked, then
    the raising arms regenerated with their `lower` texts from compose.RAISE_SECONDS on
    (hanging, or swinging with the walk; the rest is the first pass's, bit for bit)."""
    bases = generate(req, _scaled(progress, 0.0, 0.5, "the raise"), model, _once=True)
    styled = dataclasses.replace(req, style=compose.style_of(req))     # the lowering's too
    # one arm lowered into the gait's swing beside the other arm told to swing with it
    arm, text = next(iter(lower.items()))
    other = periods[0]["parts"].get("right_arm" if arm == "left_arm" else "left_arm")
    swing = arm if len(lower) == 1 and {text, other} <= compose.GAIT_SWINGS else None
    out = []
    for base, m, start in _second_pass(styled, bases, lower, compose.RAISE_SECONDS,
                                       "lowering the arm", progress, model, swing):
        m.meta = dict(base.meta, raise_once={"arms": list(lower), "from_frame": start,
                                             "then": dict(lower),
                                             "mirrored": m.meta.get("mirrored", [])},
                      timing=m.meta["timing"])
        out.append(m)
    return out


def _arms_later(req, later, progress, model):
    """A part-text request whose arms `later` (compose.later_arms) no training sample shows
    beside its other parts: those parts first, then the arms as a regional edit of every
    frame of each variation."""
    first = dataclasses.replace(req, parts={k: t for k, t in req.parts.items()
                                            if k not in later})
    bases = generate(first, _scaled(progress, 0.0, 0.5), model)
    texts = {p: req.parts[p] for p in later}
    return [_said_later(base, m, texts, arms_later=later) for base, m, _ in _second_pass(
        req, bases, texts, 0.0, " and ".join(p.replace("_", " ") for p in later), progress,
        model)]


def _head_later(req, head, progress, model):
    """A standing request whose head alone acts ("stands and looks up"): the body first, its
    head idle (a held stand: memory.Memory.held), then the head's text as a regional edit of
    every frame. From noise both arms rose in 4 of 4; from the held stand with the head's text
    the head kept still."""
    first = dataclasses.replace(req, parts=dict(req.parts, head=IDLE["head"]))
    styled = dataclasses.replace(req, style=compose.style_of(req))     # the edit's too
    bases = generate(first, _scaled(progress, 0.0, 0.5), model)
    return [_said_later(base, m, {"head": head}, head_later=True) for base, m, _ in
            _second_pass(styled, bases, {"head": head}, 0.0, "head", progress, model)]


def _said_later(base, m, texts, **flags):
    """Second-pass motion `m` with its first pass's meta, the parts `texts` said in it."""
    said = lambda parts: None if parts is None else dict(parts, **texts)  # noqa: E731
    m.meta = dict(base.meta, parts=said(base.meta["parts"]), timing=m.meta["timing"],
                  periods=[dict(p, parts=said(p["parts"])) for p in base.meta["periods"]],
                  **flags)
    return m


def _second_pass(req, bases, texts, seconds, what, progress, model, swing=None):
    """(base, motion, first edited frame) for each first-pass variation: its parts `texts`
    regenerated as a regional edit from `seconds` to the end, with the variation's seed
    (the second half of the progress); the motion's timing is both passes'. swing: an arm
    lowered into the gait's swing beside the other arm's (LOWER_SECONDS; meta "mirrored"
    names it where its swing is the other arm's)."""
    for k, base in enumerate(bases):
        start = int(round(seconds * base.fps))
        edit_base, stop = base, base.num_frames
        after = start + int(round(LOWER_SECONDS * base.fps))
        mirrored = None
        if swing is not None and after < base.num_frames:
            mirrored = P.mirrored_swing(base, swing, after)
            if mirrored is not None:
                edit_base, stop = mirrored, after
        edit = Request(parts=texts, style=req.style, seed=req.seed + k, guidance=req.guidance,
                       steps=req.steps, preset=req.preset,
                       edit={"base": edit_base, "parts": list(texts), "frames": (start, stop)})
        part = _scaled(progress, 0.5 + 0.5 * k / len(bases), 0.5 + 0.5 * (k + 1) / len(bases),
                       what)
        m = generate(edit, part, model)[0]
        m.meta["timing"] = {s: t + m.meta["timing"][s] for s, t in base.meta["timing"].items()}
        m.meta["mirrored"] = [swing] if mirrored is not None else []
        yield base, m, start


def _scaled(progress, a, b, what="the other parts"):
    """A progress callback for the share [a, b] of the whole, its messages naming the pass
    (it still cancels)."""
    if progress is None:
        return None
    return lambda frac, message: progress(a + (b - a) * frac, f"{what}: {message}")


def _report(progress, frac, message):
    if progress is not None and progress(frac, message) is False:
        raise Cancelled("generation cancelled")


def _times_at(n, fps, fps_m, L):
    """Model-rate frame times clipped to the output's duration, in output frames."""
    t = np.minimum(np.arange(L) / fps_m, (n - 1) / fps)
    return t * fps


def _interp_motion(m, frames):
    """Motion sampled at fractional frame positions (linear root, slerped rotations)."""
    i0 = np.clip(np.floor(frames).astype(int), 0, m.num_frames - 1)
    i1 = np.minimum(i0 + 1, m.num_frames - 1)
    w = frames - i0
    root = m.root_translation[i0] * (1 - w[:, None]) + m.root_translation[i1] * w[:, None]
    rots = Q.slerp(m.rotations[i0], m.rotations[i1], w[:, None])
    return Motion(m.fps, root, rots, m.offsets.copy())


def _constraints(req, L, n_out, fps_m, fps_out, turned=0.0):
    """Known values (L, F), mask (L, F) in one ground frame (origin, yaw), and the path at the
    output rate (positions, headings or None) when there is one; `turned`: the chest's angle
    from the path's way (compose.path_turned)."""
    known = np.zeros((L, R.FEATURES))
    mask = np.zeros((L, R.FEATURES), dtype=bool)
    origin, yaw, path = np.zeros(2), 0.0, None
    at = _times_at(n_out, fps_out, fps_m, L)
    if req.edit is not None:
        base = req.edit["base"]
        b = _interp_motion(base, at)
        o3, yaw = R.canonical_transform(base.root_translation[0], Q.yaw(base.rotations[0, 0]))
        origin = o3[:2]
        known, _ = R.motion_to_features(b, o3, yaw)
        mask[:] = True
        start, stop = req.edit["frames"]
        inside = (at >= start - 1e-9) & (at < stop - 1e-9)
        if not inside.any():                       # a range between two model frames
            inside[int(np.clip(np.round(start * fps_m / fps_out), 0, L - 1))] = True
        mask[np.ix_(inside, R.part_mask(req.edit["parts"]))] = False
    if req.trajectory is not None:
        pos, head = sample_path(req.trajectory, n_out, fps_out, turned)
        path = (pos, head if req.trajectory["facing"] is not None else None)
        pm = np.stack([np.interp(at, np.arange(n_out), pos[:, 0]),
                       np.interp(at, np.arange(n_out), pos[:, 1])], -1)
        hm = np.interp(at, np.arange(n_out), np.unwrap(head))
        if req.edit is None:
            origin, yaw = pm[0].copy(), float(hm[0])
        g = np.zeros((L, R.FEATURES))
        g[:, 0:2], g[:, 3], g[:, 4] = pm, np.sin(hm), np.cos(hm)
        g = R.reframe(g, origin, yaw)
        known[:, 0:5] = np.where(np.arange(5) == 2, known[:, 0:5], g[:, 0:5])
        mask[:, [0, 1, 3, 4]] = True
    if req.keyframes is not None:
        poses, frames = req.keyframes["motion"], req.keyframes["frames"]
        if req.edit is None and req.trajectory is None:
            origin = poses.root_translation[0, :2].copy()
            yaw = float(Q.yaw(poses.rotations[0, 0]))
        kx, _ = R.motion_to_features(poses, np.array([*origin, 0.0]), yaw)
        for k, f in enumerate(frames):
            i = int(np.argmin(np.abs(at - f)))
            known[i, :R.CONTACTS.start] = kx[k, :R.CONTACTS.start]
            mask[i, :R.CONTACTS.start] = True
    return known, mask, origin, yaw, path


def _sample_windows(model, req, known, mask, vec, null, frame_period, seeds, progress,
                    x_init=None, strength=1.0, span=(0.05, 0.95), unguided=0, steps=None,
                    floor=None):
    """(K, L, F) features in the constraints' ground frame, window by window; x_init (K, L,
    F): where to start from (SDEdit at `strength`); progress is reported over `span`; steps:
    the sampler's (start_steps of the request's when None); floor: the guidance floor
    (GUIDANCE_FLOOR where nothing is known and no loop when None)."""
    if x_init is None:
        strength = 1.0
    steps = steps or start_steps(req.steps, strength)
    L, W = known.shape[-2], model.window
    overlap = int(round(OVERLAP_SECONDS * model.fps))
    starts = [0]
    while starts[-1] + W < L:
        starts.append(starts[-1] + W - overlap)
    K = len(seeds)
    if mask.all():                  # all known (an edit of every frame whose draft is kept)
        return np.array(np.broadcast_to(known, (K, L, R.FEATURES)), dtype=np.float64)
    x = np.zeros((K, L, R.FEATURES))
    for w, a in enumerate(starts):
        b = min(a + W, L)
        # known and mask: (L, F), or (K, L, F) with one row per variation (an edit's draft)
        kn = np.broadcast_to(known if known.ndim == 3 else known[None], (K,) + known.shape[-2:])
        mk = np.broadcast_to(mask if mask.ndim == 3 else mask[None], (K,) + mask.shape[-2:])
        kn, mk = kn[:, a:b].copy(), mk[:, a:b].copy()
        frames = []
        if a > 0:
            tail = min(overlap, b - a)
            kn[:, :tail] = x[:, a:a + tail]
            mk[:, :tail] = True
        for k in range(K):
            # each window starts in its own first frame's ground frame, as in training
            if a > 0:
                o, y = R.frame_of(x[k], a)
            else:
                o, y = np.zeros(2), 0.0
            frames.append((o, y))
            kn[k] = R.reframe(kn[k], o, y)
        cond = compose.window_conditioning(vec, null, frame_period, a, b)
        lo, hi = span
        wspan = (lo + (hi - lo) * w / len(starts), lo + (hi - lo) * (w + 1) / len(starts))
        tie = None
        if req.loop and b == L:             # the last pose is the first (then close_loop)
            if a == 0:
                tie = _loop_tie(kn, mk)
            else:
                first = np.stack([R.reframe(x[k, :1], o, y)[0] for k, (o, y) in
                                  enumerate(frames)])
                free = LOOP_CHANNELS[~mk[0, -1, LOOP_CHANNELS]]     # an edit's base holds the rest
                kn[:, -1, free] = first[:, free]
                mk[:, -1, free] = True
        init = None
        if x_init is not None:
            init = np.stack([R.reframe(x_init[k, a:b], o, y) for k, (o, y) in enumerate(frames)])
        xs = model.sample(cond, kn, mk, [s * 1000 + w for s in seeds], steps=steps,
                          guidance=guidance_per_channel(req.guidance), init=init, tie=tie,
                          strength=strength,
                          progress=progress, progress_span=wspan, unguided=unguided,
                          floor=floor if floor is not None else
                          GUIDANCE_FLOOR if _free(req) and not req.loop else 0.0)
        for k, (o, y) in enumerate(frames):
            x[k, a:b] = R.unframe(xs[k], o, y)
    return x


def _loop_tie(kn, mk):
    """The sampler's loop tie for one window (K, L, F) that is the whole motion: the last
    frame known to equal the first on the LOOP_CHANNELS neither end holds; where one end is
    known (an edit's base outside the edit, a keyframe) the other is given the value one frame
    on from it, so the loop's seam continues the known end."""
    first, last = mk[0, 0, LOOP_CHANNELS], mk[0, -1, LOOP_CHANNELS]
    for src, step, dst, ch in ((-1, -2, 0, LOOP_CHANNELS[last & ~first]),
                               (0, 1, -1, LOOP_CHANNELS[first & ~last])):
        # one frame on from the known end (its own step continued) where that step is known
        on = mk[0, step, ch]
        kn[:, dst, ch] = kn[:, src, ch] + on * (kn[:, src, ch] - kn[:, step, ch])
        mk[:, dst, ch] = True
    free = LOOP_CHANNELS[~first & ~last]
    return (0, kn.shape[1] - 1, free) if len(free) else None


def start_steps(steps, strength):
    """Sampler steps for a run from noise level `strength` (MIN_START_STEPS)."""
    return min(steps, max(MIN_START_STEPS, int(steps * strength + 0.5)))


def _unguided(req):
    return UNGUIDED_STEPS if _free(req) else 0


def _free(req):
    """Nothing known: no path, no edit base, no keyframes."""
    return req.trajectory is None and req.edit is None and req.keyframes is None


def guidance_per_channel(g):
    """The guidance scale per feature channel: the ground position takes at most TRAJECTORY_
    GUIDANCE, because guidance extrapolates absolute positions (a walk guided at 2.5 travels
    1.6 m/s, the data's walks 1.2), while poses keep the full scale."""
    out = np.full(R.FEATURES, float(g))
    out[0:2] = min(float(g), TRAJECTORY_GUIDANCE)
    return out


def _finish(x, req, n_out, fps_m, origin, yaw, path, model_smooth=None):
    """Features of one variation -> the output Motion with every constraint exact."""
    base = req.edit["base"] if req.edit is not None else None
    offsets = base.offsets if base is not None else None
    kw = {} if offsets is None else {"offsets": offsets}
    x = P.smooth_features(x, model_smooth)
    m, contacts = R.features_to_motion(x, fps_m, (*origin, 0.0), yaw, **kw)
    if _free(req):                          # nothing holds the ground path
        m = P.root_from_feet(m, contacts)
    out = resample(m, req.fps)
    idx = np.minimum(np.round(np.arange(out.num_frames) * fps_m / req.fps).astype(int),
                     len(contacts) - 1)
    contacts = contacts[idx]
    if out.num_frames < n_out:                 # rounding: hold the last frame
        pad = n_out - out.num_frames
        out = Motion(out.fps, np.concatenate([out.root_translation,
                                              np.repeat(out.root_translation[-1:], pad, 0)]),
                     np.concatenate([out.rotations, np.repeat(out.rotations[-1:], pad, 0)]),
                     out.offsets)
        contacts = np.concatenate([contacts, np.repeat(contacts[-1:], pad, 0)])
    out = out.slice(0, n_out)
    contacts = contacts[:n_out]
    free_legs = ["left_leg", "right_leg"]
    if base is not None:
        free_legs = [p for p in free_legs if p in req.edit["parts"]]
    elif req.keyframes is None:
        out = P.ground_on_stance(out, contacts)
    if path is not None:             # before the feet, which then stay planted on the path
        out = P.follow_path(out, path[0], path[1])
    floor = 0.0 if base is None and P.KEEP_ABOVE_FLOOR else None       # grounded on it
    if free_legs and req.keyframes is None:
        out = P.plant_feet(out, contacts, free_legs, floor=floor)
    if req.loop:                     # after the feet: the loop's seam is what must be exact
        out = P.close_loop(P.close_loop(out))
        if free_legs and req.keyframes is None and floor is not None:
            out = P.close_loop(P.lift_to_floor(out, free_legs, floor))    # the closing's dips
        if path is not None:         # the loop spread a heading change: the path's again
            out = P.follow_path(out, path[0], path[1])
    if req.keyframes is not None:
        out = P.hit_keyframes(out, req.keyframes["motion"], req.keyframes["frames"])
    if base is not None:
        out = P.paste_edit(base, out, req.edit["parts"], req.edit["frames"])
        if req.loop:                 # the loop's seam is the base's last frame into the edit
            out = P.loop_into_edit(out, req.edit["parts"], req.edit["frames"])
    return out


def _meta(req, periods, seed, model):
    return {"text": req.text, "parts": periods[0]["parts"] if len(periods) == 1 else None,
            "periods": [{"text": p["text"], "parts": p["parts"], "weight": p["weight"]}
                        for p in periods],
            "style": req.style, "seed": seed, "guidance": req.guidance, "steps": req.steps,
            "model": model.version, "loop": req.loop,
            "edit": None if req.edit is None else {"parts": req.edit["parts"],
                                                    "frames": list(req.edit["frames"])}}
