"""Target paths for the pelvis: the contract trajectory JSON (CONTRACT.md section 5).

    {"points": [[x, y], ...] or [[x, y, z], ...],   metres, world; z is ignored
     "times": [...],                                 optional, per point: seconds, or fractions
                                                     of the motion when the last one is <= 1
     "facing": "path" | "fixed" | degrees}           optional, default "path"

`sample_path` turns it into one ground-plane position and one heading per frame; the generator
(as its control signal) and the control metrics (as their target) both use it.

Headings are radians about +Z in the convention of core.quat (heading_of, yaw): 0 = facing
-Y, +pi/2 = facing +X. "path" faces along the polyline's tangent (turning its corners over
TURN_SECONDS), "fixed" keeps the direction of the first segment (the character strafes along
the rest), a number is a constant heading in degrees.
"""
import json
import numbers

import numpy as np

from .analysis import smooth
from .errors import MotionError
from .quat import heading_of

FACINGS = ("path", "fixed")
# Facing "path" turns a corner over this long, centred on it: a polyline's heading changes at
# once at each point, and a body that followed it turned 90 degrees in one frame at an L's
# corner (a wrist moved 0.54 m) and in steps of 7.5 degrees on a curve of 48 points.
TURN_SECONDS = 0.5


def load_trajectory(path):
    """Read and validate a trajectory JSON file; errors name the file and the key."""
    path = str(path)
    try:
        with open(path, encoding="utf-8") as f:
            data = json.load(f)
    except FileNotFoundError:
        raise MotionError(f"{path}: file not found") from None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as e:
        raise MotionError(f"{path}: not a trajectory JSON ({e})") from None
    return parse_trajectory(data, source=path)


def parse_trajectory(data, source="trajectory"):
    """Validate a trajectory dict; returns {"points": (N, 2), "times": (N,) or None,
    "facing": "path" | "fixed" | float degrees}. `source` prefixes error messages."""
    if not isinstance(data, dict):
        raise MotionError(f"{source}: expected a JSON object with key 'points'")
    if "points" not in data:
        raise MotionError(f"{source}: missing key 'points'")
    pts = _points(data["points"], source)
    if len(pts) < 2:
        raise MotionError(f"{source}: key 'points' needs at least 2 points, got {len(pts)}")
    if not np.all(np.isfinite(pts)):
        bad = int(np.argwhere(~np.isfinite(pts))[0, 0])
        raise MotionError(f"{source}: key 'points' point {bad} is not finite")
    if np.max(np.linalg.norm(pts - pts[0], axis=-1)) < 1e-6:
        raise MotionError(f"{source}: key 'points' are all at one place")

    times = data.get("times")
    if times is not None:
        try:
            times = np.array(times, dtype=np.float64)
        except (TypeError, ValueError):
            raise MotionError(f"{source}: key 'times' must be a list of numbers") from None
        if times.shape != (len(pts),):
            raise MotionError(f"{source}: key 'times' has {times.size} values for "
                              f"{len(pts)} points")
        if not np.all(np.isfinite(times)) or times[0] < 0:
            raise MotionError(f"{source}: key 'times' must be finite and >= 0")
        if np.any(np.diff(times) <= 0):
            k = int(np.argmax(np.diff(times) <= 0)) + 1
            raise MotionError(f"{source}: key 'times' must increase strictly (point {k})")

    facing = data.get("facing", "path")
    if facing is None:
        facing = "path"
    if isinstance(facing, str):
        if facing not in FACINGS:
            raise MotionError(f"{source}: key 'facing' must be \"path\", \"fixed\" or degrees, "
                              f"got {facing!r}")
    elif isinstance(facing, numbers.Real) and not isinstance(facing, bool) \
            and np.isfinite(facing):
        facing = float(facing)
    else:
        raise MotionError(f"{source}: key 'facing' must be \"path\", \"fixed\" or degrees, "
                          f"got {facing!r}")
    return {"points": pts, "times": times, "facing": facing}


def _points(raw, source):
    """(N, 2) ground-plane points from [x, y] / [x, y, z] entries (z dropped, may be mixed)."""
    if isinstance(raw, np.ndarray):
        raw = raw.tolist()
    if not isinstance(raw, (list, tuple)):
        raise MotionError(f"{source}: key 'points' must be a list of [x, y] or [x, y, z]")
    out = np.empty((len(raw), 2))
    for i, p in enumerate(raw):
        try:
            p = np.asarray(p, dtype=np.float64)
        except (TypeError, ValueError):
            p = None
        if p is None or p.shape not in ((2,), (3,)):
            raise MotionError(f"{source}: key 'points' point {i} is not [x, y] or [x, y, z]")
        out[i] = p[:2]
    return out


def sample_path(traj, num_frames, fps, turned=0.0):
    """Sample a trajectory at `num_frames` frames of `fps`: (T, 2) positions, (T,) headings.
    `turned` (radians) is added to headings the path gives ("path", "fixed", not degrees):
    the chest's angle from the way the body goes (a backward walk: pi).

    Without times the polyline is walked at constant speed by arc length, first point at the
    first frame, last point at the last. With times the positions are interpolated linearly
    in time and held before the first and after the last time (times beyond the motion's end
    are never reached; one within its last frame's 1/fps, on that frame). Headings are
    unwrapped (no 2-pi jumps between frames); facing "path" turns through a corner of the
    polyline over TURN_SECONDS."""
    t = parse_trajectory(traj)                  # idempotent: parsed dicts pass as they are
    num_frames = int(num_frames)
    fps = float(fps)
    if num_frames < 1:
        raise MotionError(f"trajectory: num_frames must be >= 1, got {num_frames}")
    if not np.isfinite(fps) or fps <= 0:
        raise MotionError(f"trajectory: fps must be a positive number, got {fps}")
    pts = t["points"]
    seg = np.diff(pts, axis=0)
    seg_len = np.linalg.norm(seg, axis=-1)
    seg_heading = _fill_degenerate(heading_of(seg), seg_len > 1e-9)
    duration = (num_frames - 1) / fps

    if t["times"] is None:
        keep = np.concatenate([[True], seg_len > 1e-9])   # zero-length segments add nothing
        pts, heads = pts[keep], seg_heading[keep[1:]]
        cum = np.concatenate([[0.0], np.cumsum(seg_len[keep[1:]])])
        s = cum[-1] * (np.arange(num_frames) / max(num_frames - 1, 1))
        xp, x = cum, s
    else:
        times = t["times"]
        frame_t = np.arange(num_frames) / fps
        if times[-1] <= 1.0:                    # fractions of the motion
            frame_t = frame_t / duration if duration > 0 else frame_t
        else:   # a time in the motion's last frame interval (a 6 s path ending at 6 s, when
            # the last frame is at 5.97 s) is reached on the last frame
            times = np.where((times > duration) & (times <= num_frames / fps + 1e-9),
                             duration, times)
        xp, x, heads = times, frame_t, seg_heading
    pos = np.stack([np.interp(x, xp, pts[:, 0]), np.interp(x, xp, pts[:, 1])], axis=-1)
    k = np.clip(np.searchsorted(xp, x, side="right") - 1, 0, len(heads) - 1)

    facing = t["facing"]
    if facing == "path":
        heading = smooth(np.unwrap(heads[k]), fps, TURN_SECONDS) + turned
    elif facing == "fixed":
        heading = np.full(num_frames, heads[0] + turned)
    else:
        heading = np.full(num_frames, np.deg2rad(facing))
    return pos, heading


def _fill_degenerate(values, valid):
    """Replace entries where `valid` is False by the previous valid one (the next for leading
    ones): a pause in a timed path keeps the heading it had."""
    idx = np.where(valid, np.arange(len(values)), -1)
    idx = np.maximum.accumulate(idx)
    first = int(np.argmax(valid))
    idx[idx < 0] = first
    return values[idx]
