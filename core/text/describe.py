"""Kinematic description of a motion in words, per body part and period (motion -> text).

    python -m core describe IN.npz [--json] [--periods N]

    from core.text.describe import describe, motion_facts, part_activity
    describe(motion)        # {"parts": {...7...}, "periods": [...], "facts": {...}}
    part_activity(motion)   # {"left_arm": "wave", "trajectory": "turn-left", ...}
    motion_facts(motion, start, end)   # the numbers alone: distance, turn, swings, lean, ...

The papers' rule-based conversion (DIGEST.md 1.4 DSO-Net, 2.3 KETA, 3.2 KinMo): per-frame pose
descriptors (core.analysis), clips of one sign with (S, V), P time bins, thresholds -> facts
(window_facts: numbers only) -> labels and words (_Window, from the facts alone). Base phrases
come from the caption vocabulary (core.text.vocabulary) so descriptions read like the training
captions; the kinematic details (how high, how fast, how far, how much turn) are appended.
Thresholds are in metres of the rest skeleton and scale with the character.
"""
import json

import numpy as np

from .. import numeric as N
from ..analysis import body_scale, clips, pose_descriptors, rate, smooth, time_bins
from ..errors import MotionError
from ..quat import heading_of
from ..skeleton import JOINT_INDEX, NUM_JOINTS, PARTS, SIDES
from . import vocabulary as V

# ---- thresholds (tuned on Bandai clips with tools/describe_accuracy.py) -------------------
RAISED = -0.12          # m: a wrist above shoulder height minus this counts as raised
RAISE_SECONDS = 0.5     # longest raised stretch for "raises" (an arm swing up lasts ~0.3 s)
ABOVE_HEAD = 0.05       # m above the head joint: "above the head"
HEAD_HEIGHT = 0.05      # m above the shoulder: "to head height"
QUICK = 1.5             # m/s of the hand's rise: "quickly"
SLOW = 0.5              # m/s: "slowly"
WAVE_SWING = 0.02       # m: a sideways forearm swing counted towards waving
WAVE_SWING_SECONDS = 1.0  # a slower swing is a reach, not a wave
WAVE_RATIO = 0.5        # a swing's sideways change must exceed this times its height change
WAVE_SWINGS = 3         # swings for "waves" (a raise and lowering is at most one or two)
TRAVEL_SMOOTH = 1.0     # s: a gait cycle; removes the pelvis sway before measuring travel
MOVE_DISTANCE = 0.4     # m travelled (smoothed pelvis path) for locomotion
MOVE_SPEED = 0.2        # m/s mean travel speed for locomotion
RUN_FLIGHT = 0.25       # fraction of moving frames with both feet off the ground: running
RUN_SPEED = 2.5         # m/s: running whatever the contacts say
STEP_LIFT = 0.08        # m both ankles must rise for steps (a gliding figure does not step)
TURN = 45.0             # degrees of heading change for "turning"
SIDEWAYS = 60.0         # degrees between travel and facing: "to the left" (120+: backward)
DIAGONAL = 14.0         # degrees: "forward and to the left", label "sideways" (Bandai straight
                        # walks stay under 10, its walk-left/right clips over 17)
ELBOW_BEND = 40.0       # degrees of elbow flexion change worth a phrase (standing still)
KNEE_BEND = 20.0        # degrees: "bends the knees slightly"; twice that: "deeply"
LEG_LIFT = 0.25         # m an ankle rises above its lowest height: "raises the left leg"
LEAN = 25.0             # degrees of forward lean change: "bows forward"/"leans forward"
LEAN_BACK = 15.0        # degrees back or sideways: "leans back"/"leans to the left"
WALK_LEAN = 20.0        # degrees of forward lean kept while walking: "leans forward"
TWIST = 25.0            # degrees of shoulder-over-hip yaw: "twists to the left"
NOD = 15.0              # degrees of head pitch swing; down and up again = a nod
TILT = 20.0             # degrees of sideways head tilt: "tilts the head to the left"
PERIOD_SECONDS = 2.0    # automatic period length before merging equal neighbours
MAX_TIME_BINS = 16      # automatic periods at most (a decomposition's limit is another one)


def describe(motion, periods=None):
    """Words for what each part does, over the whole motion and per period, with the facts.

    periods: None = automatic (bins of about 2 s, neighbours with the same activity merged),
    or an int P = exactly P uniform time bins (DSO-Net's P)."""
    return describe_positions(motion.positions(), motion.fps, periods)


def describe_positions(positions, fps, periods=None):
    """`describe` from world joint positions (T, 22, 3) and fps (e.g. Motion.positions())."""
    a = MotionAnalysis(positions, fps)
    T = a.T
    if periods is None:
        P = int(np.clip(round(a.seconds / PERIOD_SECONDS), 1, MAX_TIME_BINS))
        bins = _merge(time_bins(T, min(P, T)), a)
    else:
        if isinstance(periods, bool) or not isinstance(periods, (int, np.integer)) \
                or not 1 <= periods <= T:
            raise MotionError(f"periods must be an integer from 1 to the {T} frames, got "
                              f"{periods!r}")
        bins = time_bins(T, int(periods))
    whole = a.window(0, T)
    out_periods = []
    for s, e in bins:
        w = whole if (s, e) == (0, T) else a.window(s, e)
        out_periods.append({"start": round(s / a.fps, 3), "end": round(e / a.fps, 3),
                            "start_frame": int(s), "end_frame": int(e),
                            "parts": w.texts(), "labels": w.labels()})
    return {"parts": whole.texts(), "labels": whole.labels(), "periods": out_periods,
            "facts": whole.facts()}


def part_activity(motion):
    """One label per part for the whole motion: arms idle/raise/wave; legs stand/walk/run/bend/
    raise; trajectory stand/walk/run/backwards/sideways/turn-left/turn-right; torso idle/bow/
    lean/twist; head idle/bow/nod/look (up)/tilt."""
    return activity_positions(motion.positions(), motion.fps)


def activity_positions(positions, fps):
    """`part_activity` from world joint positions (T, 22, 3) and fps."""
    a = MotionAnalysis(positions, fps)
    return a.window(0, a.T).labels()


def motion_facts(motion, start=0, end=None):
    """The facts (numbers, no words) of frames [start, end) of a motion; see window_facts."""
    a = MotionAnalysis(motion.positions(), motion.fps)
    end = a.T if end is None else end
    if not 0 <= start < end <= a.T:
        raise MotionError(f"frames [{start}, {end}) are not inside the motion's {a.T} frames")
    return a.facts(int(start), int(end))


def _merge(bins, a):
    """Join neighbouring bins whose parts have the same labels (a steady walk is one period)."""
    out = []
    prev = None
    for s, e in bins:
        lab = a.window(s, e).labels()
        if out and lab == prev:
            out[-1] = (out[-1][0], e)
        else:
            out.append((s, e))
            prev = lab
    return out


class MotionAnalysis:
    """Descriptors of a whole motion, computed once; windows read slices of them."""

    def __init__(self, positions, fps):
        pos = np.asarray(positions, dtype=np.float64)
        if pos.ndim != 3 or pos.shape[1:] != (NUM_JOINTS, 3) or pos.shape[0] < 1:
            raise MotionError(f"positions must have shape (T, {NUM_JOINTS}, 3) with T >= 1, "
                              f"got {pos.shape}")
        if not np.all(np.isfinite(pos)):
            raise MotionError("positions contain NaN or infinite values")
        self.fps = float(fps)
        if not np.isfinite(self.fps) or self.fps <= 0:
            raise MotionError(f"fps must be a positive number, got {fps}")
        self.T = pos.shape[0]
        self.seconds = self.T / self.fps
        self.scale = body_scale(pos)
        self.d = pose_descriptors(pos, self.fps)
        root = smooth(pos[:, 0, :2], self.fps, TRAVEL_SMOOTH)
        step = np.zeros(self.T)
        step[1:] = np.linalg.norm(np.diff(root, axis=0), axis=-1)
        self.travel = np.cumsum(step)             # smoothed path length up to each frame
        self.root = root
        vel = np.concatenate([rate(root, self.fps), np.zeros((self.T, 1))], axis=-1)
        self.travel_speed = np.linalg.norm(vel, axis=-1)
        self.travel_yaw = heading_of(vel)         # direction of travel, same angles as heading
        ankle = {s: pos[:, JOINT_INDEX[f"{s}_ankle"], 2] for s in SIDES}
        self.ankle_lift = {s: z - np.min(z) for s, z in ankle.items()}
        # Clip descriptors of the signals whose changes become words (DSO-Net steps 2-4).
        m = self.scale
        self.clips = {}
        for s in SIDES:
            self.clips[f"{s}_hand_shoulder"] = clips(self.d[f"{s}_hand_shoulder"], self.fps,
                                                     0.1 * m)
            self.clips[f"{s}_elbow"] = clips(self.d[f"{s}_elbow"], self.fps, ELBOW_BEND / 2)
            self.clips[f"{s}_knee"] = clips(self.d[f"{s}_knee"], self.fps, KNEE_BEND / 2)
            self.clips[f"{s}_wrist_lateral"] = clips(self.d[f"{s}_wrist_lateral"], self.fps,
                                                     WAVE_SWING * m)
        self.clips["head_pitch"] = clips(self.d["head_pitch"], self.fps, NOD)
        self.clips["pelvis_height"] = clips(self.d["pelvis_height"], self.fps, 0.1 * m)

    def facts(self, s, e):
        return window_facts(self, s, e)

    def window(self, s, e):
        return _Window(window_facts(self, s, e), self.scale)


def _longest_run(mask):
    """Length of the longest run of True in a boolean array."""
    if not np.any(mask):
        return 0
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return int(np.max(np.flatnonzero(edges == -1) - np.flatnonzero(edges == 1)))


def _wave_swings(a, side, s, e):
    """Sideways forearm swings of one hand starting in frames [s, e) that count as waving."""
    m, fps = a.scale, a.fps
    z = a.d[f"{side}_wrist_height"]
    raised = a.d[f"{side}_hand_shoulder"] > RAISED * m
    up = a.d[f"{side}_hand_up"] > 0.5
    n = 0
    for c0, c1, S, _ in _in(a.clips[f"{side}_wrist_lateral"], s, e):
        c0, c1 = int(c0), int(c1)
        n += bool(abs(S) >= WAVE_SWING * m
                  and abs(S) > WAVE_RATIO * abs(z[c1] - z[c0])   # sideways, not up: no raise
                  and (c1 - c0) / fps <= WAVE_SWING_SECONDS
                  and np.mean(raised[c0:c1 + 1]) > 0.5 and np.mean(up[c0:c1 + 1]) > 0.5)
    return n


def _in(c, s, e):
    """Clip rows (start, end, S, V) that start inside frames [s, e) (DSO-Net step 3)."""
    return c[(c[:, 0] >= s) & (c[:, 0] < e)] if len(c) else c


def window_facts(a, s, e):
    """The facts of frames [s, e) of an analysed motion: numbers only (metres, seconds,
    degrees, counts, flags), no words. The labels and texts below are read from these, and
    anything else that judges a motion (the generator's guidance) can read them too."""
    d = {k: v[s:e] for k, v in a.d.items()}
    f = {"start": round(s / a.fps, 3), "end": round(e / a.fps, 3), "frames": int(e - s),
         "scale": round(a.scale, 3)}
    f.update(_trajectory_facts(a, d, s, e))
    for side in SIDES:
        f.update(_arm_facts(a, d, s, e, side))
    f["hands_distance_min"] = float(np.min(d["hands_distance"]))
    f.update(_torso_head_facts(a, d, s, e))
    return f


def _trajectory_facts(a, d, s, e):
    m, fps = a.scale, a.fps
    dist = float(a.travel[e - 1] - a.travel[s]) if e - s > 1 else 0.0
    secs = max((e - s - 1) / fps, 1e-9)
    disp = a.root[e - 1] - a.root[s]
    moving = dist >= MOVE_DISTANCE * m and dist / secs >= MOVE_SPEED * m
    body_turn = float(np.degrees(d["heading"][-1] - d["heading"][0]))
    # The heading change is exact but ambiguous by whole turns when the body spins on the
    # way; walking, take the one closest to the bend of the (smoothed, so blunted) path.
    go_path = a.travel_speed[s:e] > MOVE_SPEED * m
    path_turn = 0.0
    if np.count_nonzero(go_path) > 1:
        yaw = np.unwrap(a.travel_yaw[s:e][go_path])
        path_turn = float(np.degrees(yaw[-1] - yaw[0]))
    turn = body_turn
    if moving:
        turn -= 360.0 * round((body_turn - path_turn) / 360.0)
    fwd, left = float(np.mean(d["speed_forward"])), float(np.mean(d["speed_left"]))
    off = float(np.degrees(N.arctan2(left, fwd)))       # travel vs facing, + = to the left
    go = d["speed"] > MOVE_SPEED * m
    flight_frac = float(np.mean(d["flight"][go])) if np.any(go) else 0.0
    # Feet that never lift are sliding, not running, whatever their contacts say.
    steps = min(np.max(a.ankle_lift[side][s:e]) for side in SIDES) >= STEP_LIFT * m
    running = moving and ((flight_frac >= RUN_FLIGHT and steps)
                          or dist / secs >= RUN_SPEED * m)
    return {"distance": dist, "displacement": float(np.linalg.norm(disp)),
            "turn_degrees": turn, "body_turn_degrees": body_turn,
            "path_turn_degrees": path_turn,
            "mean_speed": dist / secs if e - s > 1 else 0.0,
            "max_speed": float(np.max(d["speed"])), "travel_angle": off,
            "flight_fraction": flight_frac, "locomotion": bool(moving),
            "running": bool(running)}


def _arm_facts(a, d, s, e, side):
    """The arm's facts, and the leg's of the same side."""
    m, fps = a.scale, a.fps
    hs = d[f"{side}_hand_shoulder"]
    raised = hs > RAISED * m
    swings = _wave_swings(a, side, s, e)
    rises = _in(a.clips[f"{side}_hand_shoulder"], s, e)
    rises = rises[rises[:, 2] > 0] if len(rises) else rises
    elbow = _in(a.clips[f"{side}_elbow"], s, e)
    elbow = elbow[np.abs(elbow[:, 2]) >= ELBOW_BEND] if len(elbow) else elbow
    knee = _in(a.clips[f"{side}_knee"], s, e)
    return {
        f"{side}_hand_above_shoulder": float(np.max(hs)),
        f"{side}_hand_above_head": float(np.max(d[f"{side}_hand_head"])),
        f"{side}_raised_seconds": _longest_run(raised) / fps,
        f"{side}_raise_speed": float(np.max(rises[:, 3])) if len(rises) else 0.0,
        f"{side}_swings": int(swings),
        f"{side}_waves": int((swings + 1) // 2),
        # Signed elbow changes in time order (- = bending, DSO-Net's sign on the angle).
        f"{side}_elbow_changes": [round(float(c), 1) for c in elbow[:, 2]] if len(elbow) else [],
        f"{side}_elbow_min": float(np.min(d[f"{side}_elbow"])),
        f"{side}_knee_change": float(np.min(knee[:, 2])) if len(knee) else 0.0,
        f"{side}_knee_min": float(np.min(d[f"{side}_knee"])),
        f"{side}_foot_lift": float(np.max(a.ankle_lift[side][s:e])),
    }


def _torso_head_facts(a, d, s, e):
    # Standing, the torso's words are its movement from the window's start (a bow);
    # walking, the posture it keeps (the median: an old man's stoop).
    lean = d["lean_forward"]
    f = {"lean_forward_start": float(lean[0]),
         "lean_forward_change": float(np.max(lean) - lean[0]),
         "lean_back_change": float(lean[0] - np.min(lean)),
         "lean_left_change": _extreme(d["lean_left"] - d["lean_left"][0]),
         "twist_change": _extreme(d["twist"] - d["twist"][0])}
    for k in ("lean_forward", "lean_left", "twist"):
        f[f"{k}_median"] = float(np.median(d[k]))
    # Head pitch swings (+ = down): a nod goes down and comes back up; a first swing up
    # is looking up (raising both hands, say), not nodding.
    pitch = _in(a.clips["head_pitch"], s, e)
    pitch = pitch[np.abs(pitch[:, 2]) >= NOD, 2] if len(pitch) else pitch
    f["head_nods"] = int(np.sum((pitch[:-1] > 0) & (pitch[1:] < 0)))
    f["head_looks_up"] = bool(len(pitch) and pitch[0] < 0)
    tilt = d["head_tilt_left"] - np.median(a.d["head_tilt_left"])
    f["head_tilt_change"] = float(tilt[np.argmax(np.abs(tilt))])
    ph = _in(a.clips["pelvis_height"], s, e)
    f["pelvis_drop"] = float(-np.min(ph[:, 2])) if len(ph) else 0.0
    f["pelvis_rise"] = float(np.max(ph[:, 2])) if len(ph) else 0.0
    return f


class _Window:
    """Labels and texts of one window, read from its facts (window_facts) alone."""

    def __init__(self, facts, scale):
        self.f, self.m = facts, scale

    # ---- labels --------------------------------------------------------------------------
    def arm_label(self, side):
        f = self.f
        if f[f"{side}_swings"] >= WAVE_SWINGS:
            return "wave"
        if f[f"{side}_raised_seconds"] >= RAISE_SECONDS:
            return "raise"
        return "idle"

    def trajectory_label(self):
        f = self.f
        if abs(f["turn_degrees"]) >= TURN:
            return "turn-left" if f["turn_degrees"] > 0 else "turn-right"
        if not f["locomotion"]:
            return "stand"
        return self.locomotion_label()

    def locomotion_label(self):
        f = self.f
        if abs(f["travel_angle"]) >= 180 - SIDEWAYS:
            return "backwards"
        if abs(f["travel_angle"]) >= DIAGONAL:
            return "sideways"
        return "run" if f["running"] else "walk"

    def leg_label(self, side):
        f = self.f
        if f["locomotion"]:
            return "run" if f["running"] else "walk"
        if f[f"{side}_foot_lift"] >= LEG_LIFT * self.m:
            return "raise"
        if f[f"{side}_knee_change"] <= -KNEE_BEND:
            return "bend"
        return "stand"

    def torso_label(self):
        return self._torso()[0]

    def _torso(self):
        """(label, text) of the torso."""
        f = self.f
        lean, twist = V.ACTIONS["lean"]["moves"]["torso"], V.ACTIONS["twist"]["moves"]["torso"]
        if f["locomotion"]:
            fwd, left, tw = f["lean_forward_median"], f["lean_left_median"], f["twist_median"]
            if fwd >= WALK_LEAN:
                return "lean", V.render(lean, direction="forward")
            if fwd <= -LEAN_BACK:
                return "lean", V.render(lean, direction="back")
            if abs(left) >= LEAN_BACK:
                return "lean", V.render(lean, direction=_side(left))
            if abs(tw) >= TWIST:
                return "twist", V.render(twist, direction=_side(tw))
            return "idle", V.IDLE["torso"]
        if f["lean_forward_change"] >= LEAN:
            return "bow", V.ACTIONS["bow"]["moves"]["torso"]
        if f["lean_back_change"] >= LEAN_BACK:
            if f["lean_forward_start"] >= LEAN_BACK:          # coming up out of a bow
                return "lean", "straightens up"
            return "lean", V.render(lean, direction="back")
        if abs(f["lean_left_change"]) >= LEAN_BACK:
            return "lean", V.render(lean, direction=_side(f["lean_left_change"]))
        if abs(f["twist_change"]) >= TWIST:
            return "twist", V.render(twist, direction=_side(f["twist_change"]))
        return "idle", V.IDLE["torso"]

    def head_label(self):
        f = self.f
        if self.torso_label() == "bow":
            return "bow"
        if f["head_looks_up"] and not f["locomotion"]:
            return "look"
        if f["head_nods"] >= 1 and not f["locomotion"]:
            return "nod"
        if abs(f["head_tilt_change"]) >= TILT:
            return "tilt"
        return "idle"

    def labels(self):
        return {"head": self.head_label(), "torso": self.torso_label(),
                "left_arm": self.arm_label("left"), "right_arm": self.arm_label("right"),
                "left_leg": self.leg_label("left"), "right_leg": self.leg_label("right"),
                "trajectory": self.trajectory_label()}

    # ---- words ---------------------------------------------------------------------------
    def texts(self):
        lab = self.labels()
        out = dict(V.IDLE)
        arms = {s: lab[f"{s}_arm"] for s in SIDES}
        for act in ("wave", "raise"):
            sides = [s for s in SIDES if arms[s] == act]
            if not sides:
                continue
            side = "both" if len(sides) == 2 else sides[0]
            moves, _ = V.action_parts(act, side=side, limb="arm")
            detail = self._arm_detail(sides, act)
            for s in sides:
                out[f"{s}_arm"] = moves[f"{s}_arm"] + detail
        if self.f["locomotion"]:
            for s in SIDES:
                if arms[s] == "idle":
                    out[f"{s}_arm"] = V.SWING
        else:
            for s in SIDES:
                if arms[s] == "idle" and self.f[f"{s}_elbow_changes"]:
                    out[f"{s}_arm"] = self._elbow_text(s)
        out.update(self._leg_texts(lab))
        out["trajectory"] = self._trajectory_text(lab["trajectory"])
        out["torso"] = self._torso()[1]
        out["head"] = self._head_text(lab["head"])
        return {p: out[p] for p in PARTS}

    def _height(self, sides):
        """How high the hands got (the lower of the hands when both move)."""
        f, m = self.f, self.m
        if all(f[f"{s}_hand_above_head"] >= ABOVE_HEAD * m for s in sides):
            return "above the head"
        if all(f[f"{s}_hand_above_shoulder"] >= HEAD_HEIGHT * m for s in sides):
            return "to head height"
        return "to shoulder height"

    def _arm_detail(self, sides, act):
        """Words after the vocabulary phrase: how high, how fast, how many times."""
        f = self.f
        if act == "wave":
            where = {"above the head": "above the head", "to head height": "at head height",
                     "to shoulder height": "at shoulder height"}[self._height(sides)]
            return f" {where} {_times(max(f[f'{s}_waves'] for s in sides))}"
        speed = np.mean([f[f"{s}_raise_speed"] for s in sides]) / self.m
        how = " quickly" if speed >= QUICK else " slowly" if speed < SLOW else ""
        return f" {self._height(sides)}{how}"

    def _elbow_text(self, side):
        changes = self.f[f"{side}_elbow_changes"]
        first = changes[0]
        verb, back = ("bends", "straightens") if first < 0 else ("straightens", "bends")
        amount = "significantly" if abs(first) >= 2 * ELBOW_BEND else "slightly"
        text = f"{verb} the {side} elbow {amount}"
        if any(np.sign(c) != np.sign(first) for c in changes[1:]):
            text += f" and {back} it again"
        return text

    def _leg_texts(self, lab):
        f = self.f
        out = {}
        if f["locomotion"]:
            action = "run" if f["running"] else "walk"
            moves, _ = V.action_parts(action, direction=self._direction())
            return {f"{s}_leg": moves[f"{s}_leg"] for s in SIDES}
        bent = [s for s in SIDES if lab[f"{s}_leg"] == "bend"]
        for s in SIDES:
            if lab[f"{s}_leg"] == "raise":
                moves, _ = V.action_parts("raise", side=s, limb="leg")
                out[f"{s}_leg"] = moves[f"{s}_leg"]
            elif lab[f"{s}_leg"] == "bend":
                amount = "deeply" if f[f"{s}_knee_change"] <= -2 * KNEE_BEND else "slightly"
                what = "the knees" if len(bent) == 2 else f"the {s} knee"
                out[f"{s}_leg"] = f"bends {what} {amount}"
        if lab["trajectory"].startswith("turn"):
            for s in SIDES:
                out.setdefault(f"{s}_leg", V.ACTIONS["turn"]["moves"]["legs"])
        return out

    def _direction(self):
        a = self.f["travel_angle"]
        if abs(a) >= 180 - SIDEWAYS:
            return "backward"
        side = "to the left" if a > 0 else "to the right"
        if abs(a) >= SIDEWAYS:
            return side
        if abs(a) >= DIAGONAL:
            return f"forward and {side}"
        return "forward"

    def _trajectory_text(self, label):
        f = self.f
        turn = f["turn_degrees"]
        turning = ""
        if abs(turn) >= TURN:
            turning = f"{'left' if turn > 0 else 'right'} about {_round(abs(turn), 15):g} degrees"
        if f["locomotion"]:
            action = "run" if f["running"] else "walk"
            moves, _ = V.action_parts(action, direction=self._direction())
            text = f"{moves['trajectory']} about {_metres(f['distance'])}"
            return text + (f", turning {turning}" if turning else "")
        if turning:
            return V.render(V.ACTIONS["turn"]["moves"]["trajectory"], direction=turning)
        if f["pelvis_drop"] >= 0.1 * self.m:
            return V.ACTIONS["squat"]["moves"]["trajectory"]
        return V.IDLE["trajectory"]

    def _head_text(self, label):
        if label == "bow":
            return V.ACTIONS["bow"]["moves"]["head"]
        if label == "nod":
            return V.ACTIONS["nod"]["moves"]["head"]
        if label == "look":
            return V.render(V.ACTIONS["look"]["moves"]["head"], direction="up")
        if label == "tilt":
            side = "left" if self.f["head_tilt_change"] > 0 else "right"
            return V.render(V.ACTIONS["tilt_head"]["moves"]["head"], direction=f"to the {side}")
        return V.IDLE["head"]

    def facts(self):
        return {k: (round(v, 3) if isinstance(v, float) else v) for k, v in self.f.items()}


def _extreme(x):
    """The value of largest magnitude, with its sign."""
    return float(x[np.argmax(np.abs(x))])


def _side(x):
    return "to the left" if x > 0 else "to the right"


def _round(x, step):
    return float(step * round(x / step)) if x >= step / 2 else float(step)


def _metres(d):
    d = _round(d, 0.5) if d < 2.75 else float(round(d))
    return "1 metre" if d == 1 else f"{d:g} metres"


def _times(n):
    return {1: "once", 2: "twice"}.get(n, f"{n} times")


# ---- command line --------------------------------------------------------------------------
def cli_arguments(parser):
    parser.add_argument("input", metavar="IN.npz", help="a motion .npz (contract format)")
    parser.add_argument("--json", action="store_true",
                        help="print the description as JSON (parts, periods, facts)")
    parser.add_argument("--periods", type=int, default=None, metavar="P",
                        help="split into exactly P equal time bins (default: automatic)")


def cli_run(args):
    from ..motion import load_npz
    motion = load_npz(args.input)
    out = describe(motion, periods=args.periods)
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"{args.input}: {motion.num_frames} frames, {motion.seconds:.2f} s; "
          + "\n".join(description_lines(out)))
    return 0


def description_lines(out):
    """A `describe` result as lines of text: the facts, then each part per section (the CLI
    and the add-on's Describe show the same)."""
    f = out["facts"]
    lines = [f"travelled {f['distance']:.2f} m, turned {f['turn_degrees']:+.0f} degrees "
             f"(+ = left), waves left {f['left_waves']} right {f['right_waves']}"]
    sections = [("whole motion", out["parts"])]
    if len(out["periods"]) > 1:
        sections += [(f"{p['start']:.2f}-{p['end']:.2f} s", p["parts"]) for p in out["periods"]]
    for title, parts in sections:
        lines.append(f"{title}:")
        lines += [f"  {part:<11} {parts[part]}" for part in PARTS]
    return lines
