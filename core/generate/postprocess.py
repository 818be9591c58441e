"""Post-processing in numpy: exact constraints, seams, loops, feet.

Known values are never left to the network: `paste_edit`, `follow_path` and `hit_keyframes`
write them exactly (the base bit for bit outside an edit, the path's positions and headings,
the keyed poses) and spread the difference over the frames next to them, so the seam into
known frames stays smooth. `plant_feet` plants feet during predicted contacts (heel still, then
rolling off about the toe) with two-bone leg IK; it changes only leg rotations, and only of
legs that are free. `root_from_feet` re-walks a free motion's ground path along its planted
feet (only where no path, base or key holds it).
"""
import numpy as np

from .. import numeric as N
from .. import quat as Q
from ..footpin import contact_runs, two_bone_turns
from ..motion import mirror
from ..skeleton import JOINT_INDEX, PART_INDICES, TOES
from .representation import CONTACTS, split_pelvis

# seam blend inside an edited range: 0.25 s left the bench's edits at 2.25x the base's
# acceleration at the seam, 0.4 s at 1.75x (make bench; held-out edits 1.42x, tools/edit_check.py)
BLEND_SECONDS = 0.4
# Temporal Gaussian on the sampled features, sigma in model frames per channel group. The
# network's ground position jitters most (forward speed 2x the data's spread, mostly above
# 3 Hz) while the pelvis height carries the gait's 2 Hz bob, which a wide filter flattens
# (the evaluators read it: real clips filtered at sigma 2 everywhere score FID 118 instead of
# 12). Chosen on the held-out captions (FID, jerk; BENCHMARKS.md) and copied into each
# exported model's config.json ("smooth"), which the sampler then uses.
SMOOTH = {"root_xy": 2.0, "height": 0.5, "heading": 1.0, "pose": 0.5}
SMOOTH_CHANNELS = {"root_xy": slice(0, 2), "height": slice(2, 3), "heading": slice(3, 5),
                   "pose": slice(5, CONTACTS.start)}

LEGS = {"left_leg": ("left_hip", "left_knee", "left_ankle", "left_foot", (0, 1)),
        "right_leg": ("right_hip", "right_knee", "right_ankle", "right_foot", (2, 3))}
# A lock lasts past its predicted contact while the toe is still this near its lowest
# height: the network's contacts often end before the toe leaves the floor, and the released
# foot then slid along it (tools/skate_check.py: skate frames by where they fall).
TOE_HOLD_HEIGHT = 0.02
# m a frame: the least a gap frame counts as "in the air" (_fill_between): 0.3 mm, a toe just
# above the floor band does not move the whole shift in one frame (1 mm: held-out path skate
# 0.054 -> 0.062, tools/path_check.py --seeds 4)
AIR_FLOOR = 0.0003
# Off the contacts, a toe moving faster than SWING_SPEEDS[0] m/s is raised toward
# SWING_CLEARANCE m above its lowest (all of it from SWING_SPEEDS[1]), the lift widened by
# SWING_WIDEN s each side and smoothed (Gaussian of SWING_SIGMA s), rising and falling at most
# SWING_RATE m/s (real ankles rise about 2 cm in the first 30 fps frame after a contact, 0.6
# m/s; unlimited, the lift jumped 3.3 cm in a frame at any rate): the network's swings
# shuffle, a toe sliding along the floor (tools/path_check.py --seeds 4 --setting ...:
# held-out path skate 0.022 -> 0.0039 with the rest on; 2.5 cm: 0.013).
SWING_CLEARANCE = 0.035
SWING_SPEEDS = (0.3, 0.5)
SWING_WIDEN, SWING_SIGMA, SWING_RATE = 0.07, 0.05, 0.6
# A planted foot keeps its heading while the heel is down (_held_heading; False, an ablation:
# held-out path skate 0.0048 -> 0.0164), easing back to the network's over the roll-off, or
# HEADING_EASE s after the heel lifts if that is longer
HOLD_HEADING = True
HEADING_EASE = 0.2
# rad: the most a held heading differs from the network's; beyond it the foot turns as the
# network's (a turn in place pivots on the feet: held without a limit, the ankle twisted
# ~100 deg, "a person turns around")
HELD_TURN = np.radians(25.0)
# s: a contact run starts up to this much earlier while the toe is already on the floor (the
# network's foot lands early and slides into its contact: held-out path skate 0.0089 ->
# 0.0048; 0.2 s: the same, and FID 130.2 -> 132.8, tools/sampler_check.py land=0.2)
LAND_EARLY = 0.1
# A free motion's floor (ground_on_stance): the toes' heights on the frames the network marks
# them in contact, at this percentile, become z = 0. The clip's lowest toe (Motion.grounded)
# let one dip under a stance that floats lifted the whole body: 3 cm in a bench path walk,
# which then read as standing (tools/floor_check.py). 25 puts the generated toes where the
# real clips' are (float, penetration, lowest toe; FID 128.0 -> 124.0 with the floor below,
# tools/sampler_check.py stance=...)
STANCE_FLOOR = 25
# The feet of a motion grounded so are kept above z = 0 (plant_feet's floor; False, an
# ablation: FID 121.1, but path walks' toes up to 3 cm under the floor for a few frames)
KEEP_ABOVE_FLOOR = True


def ground_on_stance(motion, contacts, percentile=None):
    """Shifted vertically so that the feet stand on z = 0: the toes' heights over their
    contact frames (contacts (T, 4) as plant_feet's) at `percentile` (STANCE_FLOOR); the
    lowest toe over the clip where the network marks no toe contact at all (a jump, say)."""
    out = motion.copy()
    toes = motion.positions()[:, list(TOES), 2]
    stance = toes[contacts[:, [1, 3]]]
    pct = STANCE_FLOOR if percentile is None else percentile
    level = np.percentile(stance, pct) if len(stance) >= 4 else toes.min()
    out.root_translation[:, 2] -= float(level)
    return out


def smooth_features(x, sigmas=None):
    """Features (T, F) low-passed along time per channel group (edges held; contacts left
    as they are); sigmas: {group: frames}, SMOOTH where a group is not given."""
    sigmas = dict(SMOOTH, **(sigmas or {}))
    out = x.copy()
    for group, ch in SMOOTH_CHANNELS.items():
        out[:, ch] = gaussian(x[:, ch], sigmas[group])
    return out


def gaussian(x, sigma):
    """(T, C) filtered along T by a Gaussian of `sigma` frames, the edges held."""
    r = int(np.ceil(3 * sigma))
    if sigma <= 0 or len(x) < 2:
        return x
    w = N.exp(-0.5 * (np.arange(-r, r + 1) / sigma) ** 2)
    w /= w.sum()
    pad = np.pad(x, ((r, r), (0, 0)), mode="edge")
    return sum(w[i] * pad[i:i + len(x)] for i in range(2 * r + 1))


def _ramp(n, start, stop, blend):
    """(n,) weights: 0 outside [start, stop), rising over `blend` frames from each boundary
    that lies inside the motion."""
    f = np.arange(n, dtype=np.float64)
    w = np.zeros(n)
    inside = (f >= start) & (f < stop)
    w[inside] = 1.0
    if blend > 0:
        if start > 0:
            w = np.minimum(w, np.clip((f - start + 1) / (blend + 1), 0, 1))
        if stop < n:
            w = np.minimum(w, np.clip((stop - f) / (blend + 1), 0, 1))
    return w * inside


def paste_edit(base, gen, parts, frames):
    """The base, with the edited parts' channels taken from `gen` over frames [start, stop)
    (blended in at the seams); everything else is the base's own values, bit for bit."""
    out = base.copy()
    T = base.num_frames
    start, stop = frames
    w = _ramp(T, start, stop, int(round(BLEND_SECONDS * base.fps)))
    on = w > 0
    wj = w[on][:, None]
    for p in parts:
        for j in PART_INDICES[p]:
            if j != 0:
                out.rotations[on, j] = Q.slerp(base.rotations[on, j], gen.rotations[on, j],
                                               wj[:, 0])
    if "trajectory" in parts or "torso" in parts:
        by, bt = split_pelvis(base.rotations[on, 0])
        gy, gt = split_pelvis(gen.rotations[on, 0])
        yaw = by + w[on] * np.angle(np.exp(1j * (gy - by))) if "trajectory" in parts else by
        tilt = Q.slerp(bt, gt, w[on]) if "torso" in parts else bt
        q = Q.mul(Q.from_yaw(yaw), tilt)
        # a slerp of two level tilts may carry a little yaw: take it out, the heading is exact
        out.rotations[on, 0] = Q.mul(Q.from_yaw(yaw - Q.yaw(q)), q)
    if "trajectory" in parts:
        out.root_translation[on] = ((1 - wj) * base.root_translation[on]
                                    + wj * gen.root_translation[on])
    return out


def mirrored_swing(motion, arm, start, shortest=0.4, longest=2.0, clear=0.3, narrowest=0.05):
    """The motion with `arm`'s joints from frame `start` on those of the other arm mirrored
    (core.motion.mirror) half a swing earlier: the opposite swing of a walk's arms. Half a
    swing by the other arm's own phase (its wrist's forward peaks, phase 0, 1, 2 ..., linear
    between), so a cadence that changes stays opposite. None where the other arm does not swing
    (its wrist's forward offset from the pelvis along the heading spans less than `narrowest`
    m from 5th to 95th percentile after `start`, or repeats with no period of `shortest` to
    `longest` seconds whose autocorrelation reaches `clear`), or where half a swing before
    `start` is off the clip."""
    f = ahead_of_pelvis(motion, ("right" if arm == "left_arm" else "left") + "_wrist")
    f = f - f[start:].mean()
    if len(f) - start < 2 or np.subtract(*np.percentile(f[start:], [95, 5])) < narrowest:
        return None                            # an arm held still is no swing to copy
    period = _period(f[start:], max(1, int(round(shortest * motion.fps))),
                     int(round(longest * motion.fps)), clear)
    if period is None:
        return None
    T = motion.num_frames
    w = max(1, period // 3)
    peaks = np.array([i for i in range(w, T - w)             # not a clip end's rising edge
                      if f[i] > 0 and f[i] == f[i - w:i + w + 1].max()])
    if len(peaks) < 2:
        return None
    t = np.arange(T, dtype=np.float64)
    phase = np.interp(t, peaks, np.arange(len(peaks), dtype=np.float64))
    phase = np.where(t < peaks[0], (t - peaks[0]) / period, phase)
    phase = np.where(t > peaks[-1], len(peaks) - 1 + (t - peaks[-1]) / period, phase)
    if phase[start] - 0.5 < phase[0]:
        return None
    src = np.interp(phase[start:] - 0.5, phase, t)
    i0 = np.clip(np.floor(src).astype(int), 0, T - 1)
    i1, frac = np.minimum(i0 + 1, T - 1), src - np.floor(src)
    flipped = mirror(motion)
    out = motion.copy()
    for j in PART_INDICES[arm]:
        if j != 0:
            out.rotations[start:, j] = Q.slerp(flipped.rotations[i0, j],
                                               flipped.rotations[i1, j], frac)
    return out


def ahead_of_pelvis(motion, joint, positions=None):
    """(T,) metres a joint is ahead of the pelvis along the body's heading (yaw 0 faces -Y)."""
    pos = motion.positions() if positions is None else positions
    yaw = Q.yaw(motion.rotations[:, 0])
    d = pos[:, JOINT_INDEX[joint], :2] - pos[:, 0, :2]
    return -np.sin(yaw) * d[:, 0] - np.cos(yaw) * d[:, 1]


def _period(f, shortest, longest, clear):
    """Frames of the first autocorrelation peak of f (mean 0) from `shortest` to `longest`
    near its highest (two periods correlate as well as one), or None below `clear`."""
    lags = np.arange(1, min(longest, len(f) // 2) + 1)
    if len(lags) <= shortest or not np.any(f):
        return None
    r = np.array([np.dot(f[:-k], f[k:]) / np.sqrt(np.dot(f[:-k], f[:-k]) * np.dot(f[k:], f[k:])
                                                     + 1e-12) for k in lags])
    top = r[shortest - 1:].max()
    if top < clear:
        return None
    peaks = [k for k in lags[shortest - 1:] if r[k - 1] >= 0.8 * top
             and (k == shortest or r[k - 1] >= r[k - 2]) and (k == lags[-1] or r[k - 1] >= r[k])]
    # a drift, not a swing, correlates most at the shortest lag and falls from there on
    return int(peaks[0]) if peaks and peaks[0] > shortest else None


def follow_path(motion, positions, headings=None):
    """Root ground position set to the path exactly; pelvis heading too, when given (the tilt
    and roll stay the generated ones)."""
    out = motion.copy()
    out.root_translation[:, :2] = positions
    if headings is not None:
        _, tilt = split_pelvis(out.rotations[:, 0])
        out.rotations[:, 0] = Q.mul(Q.from_yaw(headings), tilt)
    return out


def hit_keyframes(motion, poses, frames):
    """Each keyed frame set to its pose exactly; the difference fades out over the frames
    around it (up to half-way to the next key, at most one second)."""
    out = motion.copy()
    T = motion.num_frames
    f = np.arange(T)
    reach = int(round(motion.fps))
    for k, fk in enumerate(frames):
        lo = fk - (fk - frames[k - 1]) // 2 if k > 0 else fk - reach
        hi = fk + (frames[k + 1] - fk) // 2 if k + 1 < len(frames) else fk + reach
        left, right = max(fk - lo, 1), max(hi - fk, 1)
        d = np.where(f <= fk, (fk - f) / left, (f - fk) / right)
        w = np.where(d < 1, 0.5 * (1 + np.cos(np.pi * np.clip(d, 0, 1))), 0.0)
        on = w > 0
        r = Q.mul(Q.conj(out.rotations[fk]), poses.rotations[k])            # (22, 4)
        dr = poses.root_translation[k] - out.root_translation[fk]
        ident = np.broadcast_to(np.array([1.0, 0, 0, 0]), r.shape)
        step = Q.slerp(ident[None], r[None], w[on][:, None])                  # (n, 22, 4)
        out.rotations[on] = Q.mul(out.rotations[on], step)
        out.root_translation[on] += w[on][:, None] * dr
        out.rotations[fk] = poses.rotations[k]
        out.root_translation[fk] = poses.root_translation[k]
    return out


def _continuation(rot):
    """The rotations one frame after the last, continuing the last frame's step."""
    return Q.mul(rot[-1], Q.mul(Q.conj(rot[-2]), rot[-1]))


def close_loop(motion):
    """Make the last frame continue into the first: the pose one step after the last
    (extrapolated) becomes the first pose, the difference spread linearly over the clip.
    The root keeps its travel on the ground; its height loops."""
    out = motion.copy()
    T = motion.num_frames
    if T < 3:
        return out
    rot = out.rotations
    r = Q.mul(Q.conj(_continuation(rot)), rot[0])
    w = np.arange(T) / (T - 1)
    ident = np.broadcast_to(np.array([1.0, 0, 0, 0]), r.shape)
    out.rotations = Q.mul(rot, Q.slerp(ident[None], r[None], w[:, None]))
    z = out.root_translation[:, 2]
    dz = z[0] - (2 * z[-1] - z[-2])
    out.root_translation[:, 2] = z + w * dz
    return out


def loop_into_edit(motion, parts, frames):
    """A loop edited from its first frame (frames [0, stop), stop before the end): the edited
    parts' joints turned so that the first frame continues the last (the base's), the turn
    fading out over the edit's first BLEND_SECONDS; nothing outside the edit changes."""
    start, stop = frames
    T = motion.num_frames
    if start > 0 or stop >= T or T < 3:
        return motion
    out = motion.copy()
    n = max(1, min(stop, int(round(BLEND_SECONDS * motion.fps))))
    w = 1.0 - np.arange(n) / n
    joints = [j for p in parts for j in PART_INDICES[p] if j != 0]
    rot = out.rotations
    turn = Q.mul(Q.conj(rot[0, joints]), _continuation(rot[:, joints]))
    ident = np.broadcast_to(np.array([1.0, 0, 0, 0]), turn.shape)
    rot[:n, joints] = Q.mul(rot[:n, joints], Q.slerp(ident[None], turn[None], w[:, None]))
    return out


def loop_error(motion):
    """(largest joint angle in degrees, root height error in m) between the first frame and
    the continuation of the last one: 0 for a perfect loop."""
    rot = motion.rotations
    ang = np.rad2deg(Q.angle_between(_continuation(rot), rot[0]))
    z = motion.root_translation[:, 2]
    return float(ang.max()), float(abs(z[0] - (2 * z[-1] - z[-2])))


# ---- feet ---------------------------------------------------------------------------------
CONTACT_JOINTS = [JOINT_INDEX[j] for j in ("left_ankle", "left_foot", "right_ankle",
                                           "right_foot")]     # the contacts' column order


def root_from_feet(motion, contacts, sigma=1.0):
    """The ground path re-walked by the feet: on each frame step with a foot in contact on
    both ends, the pelvis moves so that the contact joints keep still on the ground (their
    mean); in flight, the motion's own step. The network predicts the ground position as
    absolute coordinates and under-curves it (a turn's path lags the body by ~40 deg, so the
    body slides sideways), while the legs' strides follow the body."""
    out = motion.copy()
    root = motion.root_translation
    rel = motion.positions()[:, CONTACT_JOINTS, :2] - root[:, None, :2]     # (T, 4, 2)
    on = (contacts[1:] & contacts[:-1]).astype(np.float64)                # (T-1, 4)
    n = on.sum(1)
    feet = -(on[..., None] * np.diff(rel, axis=0)).sum(1) / np.maximum(n, 1)[:, None]
    step = np.where(n[:, None] > 0, feet, np.diff(root[:, :2], axis=0))
    step = gaussian(step, sigma)
    out.root_translation[:, :2] = root[:1, :2] + np.concatenate(
        [np.zeros((1, 2)), np.cumsum(step, axis=0)])
    return out


def hold_while_low(contact, toe_height, height=TOE_HOLD_HEIGHT):
    """(T,) contact runs extended forward over the frames right after them where the toe
    (T,) is still within `height` m of its lowest height over the clip."""
    low = toe_height < toe_height.min() + height
    out = contact.copy()
    for f in range(1, len(out)):
        out[f] |= out[f - 1] and low[f]
    return out


def land_while_low(contact, toe_height, height, frames):
    """(T,) contact runs started up to `frames` earlier while the toe is already within
    `height` m of its lowest (the network's foot lands early and slides into its contact)."""
    low = toe_height < toe_height.min() + height
    out = contact.copy()
    for s, _ in contact_runs(contact):
        f = s - 1
        while f >= 0 and s - f <= frames and low[f] and not out[f]:
            out[f] = True
            f -= 1
    return out


def plant_feet(motion, contacts, legs=("left_leg", "right_leg"), hold=TOE_HOLD_HEIGHT,
               floor=None):
    """Plant each free leg's foot during its contact runs (contacts (T, 4): left ankle, left
    toe, right ankle, right toe), each run held on while the toe stays within `hold` m of its
    lowest (hold_while_low; 0: no hold), by two-bone IK on hip and knee on every frame; the
    foot keeps its world orientation, but for its heading while planted (_held_heading). In a
    run the ankle keeps still while the heel is down, then the foot rolls off about its toe
    (_planted_ankle). Between runs the ankle's shift from the network's changes only while
    the toe is off the floor (_fill_between), and a fast toe is lifted clear of the floor
    (_swing_lift). floor: a height (m) the network's toes are first lifted to where they dip
    under it (_above_floor; None: as they are)."""
    out = motion.copy()
    # One FK for both legs: IK on one leg changes nothing up the other leg's chain.
    pos, g = motion.positions(), motion.global_rotations()
    for leg in legs:
        hip, knee, ankle, toe, cols = LEGS[leg]
        a_net, toe_z = pos[:, JOINT_INDEX[ankle]], pos[:, JOINT_INDEX[toe], 2]
        foot = pos[:, JOINT_INDEX[toe]] - a_net          # ankle to toe, in world
        if floor is not None:
            up = _above_floor(toe_z - floor, motion.fps)
            a_net, toe_z = a_net + up[:, None] * [0, 0, 1], toe_z + up
        heel = contacts[:, cols[0]]
        c = heel | contacts[:, cols[1]]
        if hold:
            c = hold_while_low(c, toe_z, hold)
            c = land_while_low(c, toe_z, hold, int(round(LAND_EARLY * motion.fps)))
        runs = [(s, e) for s, e in contact_runs(c, shortest=1) if e - s >= 2]
        if not runs:          # nothing to plant (at a few fps, stances of one frame): the floor
            if floor is not None and up.any():
                out = _lift_leg(out, leg, up, pos, g)
            continue
        turn = Q.from_yaw(_held_heading(foot, heel, runs, motion.fps) if HOLD_HEADING
                          else np.zeros(len(foot)))
        foot = Q.rotate(turn, foot)                      # as planted
        shift = np.full_like(a_net, np.nan)
        for s, e in runs:
            shift[s:e] = _planted_ankle(a_net[s:e], foot[s:e], heel[s:e]) - a_net[s:e]
        air = np.maximum(toe_z - toe_z.min() - TOE_HOLD_HEIGHT, 0.0)
        target = a_net + _fill_between(shift, runs, air)
        if floor is not None:      # the roll-off's heights too; then the swings clear it
            target[:, 2] += _above_floor(target[:, 2] + foot[:, 2] - floor, motion.fps)
        target[:, 2] += _swing_lift(target + foot, runs, motion.fps)
        out = _two_bone_ik(out, JOINT_INDEX[hip], JOINT_INDEX[knee], JOINT_INDEX[ankle],
                           target, pos, g, Q.mul(turn, g[:, JOINT_INDEX[ankle]]))
    return out


def _held_heading(foot, heel, runs, fps):
    """(T,) yaw (rad) added to the foot so that it keeps its landing heading while the heel
    is down (a planted foot does not swivel about its ankle; the network turns it as the body
    turns, up to 15 deg a 20 fps frame on a curve), then eases back to the network's over the
    roll-off (about the pinned toe: a pivot on the ball of the foot) and after it."""
    psi = np.unwrap(N.arctan2(foot[:, 1], foot[:, 0]))
    turn = np.zeros(len(foot))
    ease = max(int(round(HEADING_EASE * fps)), 1)
    starts = [s for s, _ in runs[1:]] + [len(foot)]
    for (s, e), nxt in zip(runs, starts):
        flat = s + np.flatnonzero(heel[s:e])
        if not len(flat):
            continue
        a, b = flat[0], flat[-1] + 1
        turn[a:b] = np.clip(psi[a] - psi[a:b], -HELD_TURN, HELD_TURN)
        n = min(max(e - b, ease), nxt - b)
        if n > 0:
            w = 0.5 * (1 + np.cos(np.pi * np.arange(1, n + 1) / (n + 1)))
            turn[b:b + n] = turn[b - 1] * w
    return turn


def _planted_ankle(ankle, foot, heel):
    """(n, 3) ankle targets over one contact run from the network's ankle, foot (ankle to
    toe) and heel contact. Heel down: the flat frames' mean ankle. Heel up: the foot rolls
    about its toe, which keeps its ground spot where the nearest flat frame put it, the
    ankle's height the network's (offset to meet that flat frame), so the heel rises as the
    network lifts it. (Locking the ankle there swung the toe along the floor: most of the
    skate left, tools/skate_check.py; pinning the toe's height too made the toe dip below
    the floor it stands on.) No flat frame: the toe's mean ground spot."""
    roll = ankle.copy()
    flat = np.flatnonzero(heel)
    if not len(flat):
        roll[:, :2] = (ankle + foot)[:, :2].mean(0) - foot[:, :2]
        return roll
    spot = ankle[flat].mean(0)
    # the flat foot and ankle height the toe rolls from: the nearest flat frame's before and
    # after the flat frames, in between (the heel lifted and put down again) interpolated
    f = np.arange(len(ankle))
    ref = np.stack([np.interp(f, flat, foot[flat, i]) for i in range(2)], 1)
    roll[:, :2] = spot[:2] + ref - foot[:, :2]
    roll[:, 2] += spot[2] - np.interp(f, flat, ankle[flat, 2])
    return np.where(heel[:, None], spot, roll)


def _swing_lift(toe, runs, fps):
    """(T,) heights (m) added to the ankle target off the contact runs (SWING_CLEARANCE):
    as much as takes a fast toe (T, 3: the planted one) that far above its lowest, so a
    shuffling swing or an early landing leaves the floor band instead of sliding in it."""
    free = np.ones(len(toe), bool)
    for s, e in runs:
        free[s:e] = False
    step = np.linalg.norm(np.diff(toe[:, :2], axis=0), axis=1) * fps
    speed = np.maximum(np.r_[0.0, step], np.r_[step, 0.0])       # either step from a frame
    lo, hi = SWING_SPEEDS
    want = toe[:, 2].min() + SWING_CLEARANCE * np.clip((speed - lo) / (hi - lo), 0, 1)
    need = np.where(free, np.maximum(want - toe[:, 2], 0.0), 0.0)
    lift = np.where(free, _widened(need, fps), 0.0)
    # at most SWING_RATE m/s up off the toe and down onto a landing, at any frame rate
    step = SWING_RATE / fps
    for f in range(1, len(lift)):
        lift[f] = min(lift[f], lift[f - 1] + step)
    for f in range(len(lift) - 2, -1, -1):
        lift[f] = min(lift[f], lift[f + 1] + step)
    return lift


def lift_to_floor(motion, legs, floor=0.0):
    """Each leg's toe lifted to `floor` (m) wherever it is under it, by leg IK (the foot keeps
    its world orientation): for a loop, whose closing spreads the seam's difference over the
    clip after the feet were planted."""
    out = motion.copy()
    pos, g = motion.positions(), motion.global_rotations()
    for leg in legs:
        up = _above_floor(pos[:, JOINT_INDEX[LEGS[leg][3]], 2] - floor, motion.fps)
        if up.any():
            out = _lift_leg(out, leg, up, pos, g)
    return out


def _lift_leg(motion, leg, up, pos, g):
    """The leg's ankle raised by `up` (T,) m by leg IK from the world positions and rotations
    (pos, g) it was measured on; the foot keeps its world orientation."""
    hip, knee, ankle = (JOINT_INDEX[j] for j in LEGS[leg][:3])
    return _two_bone_ik(motion, hip, knee, ankle, pos[:, ankle] + up[:, None] * [0, 0, 1],
                        pos, g)


def _widened(need, fps):
    """(T,) heights `need` widened by SWING_WIDEN s each side and smoothed (SWING_SIGMA s), so
    a lift starts before the frames that need it and ends after them."""
    r = int(round(SWING_WIDEN * fps))
    pad = np.pad(need, r)
    need = np.max([pad[k:k + len(need)] for k in range(2 * r + 1)], axis=0)
    return gaussian(need[:, None], SWING_SIGMA * fps)[:, 0]


def _above_floor(toe_z, fps):
    """(T,) heights (m) that lift a toe (T,) to z = 0 wherever it is below, eased in and out
    (_widened): the network's feet dip under the floor they stand on now and then, a few
    frames at a time."""
    need = np.maximum(-toe_z, 0.0)
    if not need.any():
        return need
    return np.maximum(_widened(need, fps), need)


def _fill_between(shift, runs, air):
    """(T, 3) shifts known on the runs' frames, filled in between: from one run's last shift
    to the next run's first, changing in proportion to `air` (T,), how far the toe is above
    the floor band, so a toe near the floor moves as the network's does (AIR_FLOOR a frame
    besides, so a toe that barely leaves the band does not move it all in one frame); held
    before the first run and after the last."""
    out = shift.copy()
    out[:runs[0][0]] = shift[runs[0][0]]
    out[runs[-1][1]:] = shift[runs[-1][1] - 1]
    for (_, e0), (s1, _) in zip(runs[:-1], runs[1:]):
        up = air[e0:s1] + AIR_FLOOR
        w = np.cumsum(up) / (up.sum() + AIR_FLOOR)       # (the next run's frame: 1)
        out[e0:s1] = (1 - w[:, None]) * shift[e0 - 1] + w[:, None] * shift[s1]
    return out


def _two_bone_ik(motion, a, b, c, target, pos, g, foot_rot=None):
    """Two-bone IK (hip a, knee b, ankle c) to world targets (T, 3), from the motion's world
    positions and rotations (pos, g): core.footpin's turns of the two bones (a straight leg
    bends about the body's left axis); the foot keeps its world orientation, or takes
    foot_rot (T, 4) where given."""
    out = motion.copy()
    hinge = pos[:, JOINT_INDEX["left_hip"]] - pos[:, JOINT_INDEX["right_hip"]]
    Da, Db = two_bone_turns(pos[:, a], pos[:, b], pos[:, c], target, hinge)
    ga_new, gb_new = Q.mul(Da, g[:, a]), Q.mul(Db, g[:, b])
    rot = out.rotations
    rot[:, a] = Q.normalize(Q.mul(rot[:, a], Q.mul(Q.conj(g[:, a]), ga_new)))
    rot[:, b] = Q.normalize(Q.mul(Q.conj(ga_new), gb_new))
    rot[:, c] = Q.normalize(Q.mul(Q.conj(gb_new), g[:, c] if foot_rot is None else foot_rot))
    return out
