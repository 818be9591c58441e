"""The jobs file: JSON (a list of jobs, or {"defaults": {...}, "jobs": [...]}) or CSV (one job a
row, the same column names). Checked as a whole before anything runs.

A job's fields and their defaults (FIELDS): name, prompt, parts, style, seconds, fps, seed,
variations, preset, guidance, steps, trajectory (inline points / contract JSON, or a file),
edit + edit_parts + edit_frames, keyframes + keyframe_frames, loop, outputs, camera, resolution.

Two kinds of wrong: a wrong *file* (not JSON/CSV, an unknown column, a value of the wrong
type, an unknown output or camera, two jobs with one name) is a MotionError naming the line
or field: exit 2, nothing runs. A wrong *job* (empty prompt, seconds -1, unknown part, a
trajectory file that is missing) is only found when the job is built (`build_request`); that
job fails with its reason and the others still run.
"""
import csv
import functools
import hashlib
import io
import json
import re
from pathlib import Path

from ..errors import MotionError

OUTPUTS = ("npz", "bvh", "fbx", "glb", "blend", "mp4", "png")
RENDERED = ("mp4", "png")              # need the bpy render stage
SCENE_OUTPUTS = ("fbx", "glb", "blend")  # need a bpy scene, not a render
CAMERAS = ("follow", "front", "side")  # where addon/preview.py puts the camera

# field -> (default, kind). Kinds: text, number, integer, bool, parts, list, size, any.
FIELDS = {
    "name": (None, "text"),
    "prompt": ("", "text"),
    "parts": ({}, "parts"),
    "style": (None, "text"),
    "seconds": (6.0, "number"),
    "fps": (24.0, "number"),
    "seed": (0, "integer"),
    "variations": (1, "integer"),
    "preset": ("quality", "text"),
    "guidance": (None, "number"),
    "steps": (None, "integer"),
    "trajectory": (None, "any"),
    "edit": (None, "text"),
    "edit_parts": (None, "text"),
    "edit_frames": (None, "text"),
    "keyframes": (None, "text"),
    "keyframe_frames": (None, "text"),
    "loop": (False, "bool"),
    "outputs": (["npz", "bvh", "mp4", "png"], "list"),
    "camera": ("follow", "text"),
    "resolution": ([320, 240], "size"),
}
_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9._-]{0,99}$")


def load_jobs(path, defaults=None):
    """[(job dict with every field, where)] from a jobs file; `where` is 'line N' (CSV) or
    'job N' (JSON) for messages. MotionError naming the line or field when the file is bad."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8-sig")
    except FileNotFoundError:
        raise MotionError(f"{path}: jobs file not found") from None
    except (OSError, UnicodeDecodeError) as e:
        raise MotionError(f"{path}: cannot read ({e})") from None
    if path.suffix.lower() == ".csv":
        raw, file_defaults = _csv_rows(text, path), {}
    elif path.suffix.lower() == ".json":
        raw, file_defaults = _json_jobs(text, path)
    else:
        raise MotionError(f"{path}: jobs file must end in .json or .csv")
    base = dict(file_defaults)
    base.update(defaults or {})
    jobs, seen = [], {}
    for n, (where, row) in enumerate(raw, 1):
        job = normalise({**base, **row}, f"{path}: {where}", n)
        if job["name"] in seen:
            raise MotionError(f"{path}: {where}: name '{job['name']}' is also used by "
                              f"{seen[job['name']]}")
        seen[job["name"]] = where
        job["base_dir"] = str(path.resolve().parent)
        jobs.append((job, where))
    if not jobs:
        raise MotionError(f"{path}: no jobs in the file")
    return jobs


def _json_jobs(text, path):
    try:
        data = json.loads(text)
    except json.JSONDecodeError as e:
        raise MotionError(f"{path}: line {e.lineno}: not JSON ({e.msg})") from None
    defaults = {}
    if isinstance(data, dict):
        unknown = set(data) - {"defaults", "jobs"}
        if unknown:
            raise MotionError(f"{path}: unknown top-level key '{sorted(unknown)[0]}' "
                              "(expected 'defaults' and 'jobs')")
        defaults = data.get("defaults") or {}
        if not isinstance(defaults, dict):
            raise MotionError(f"{path}: 'defaults' must be an object")
        _check_keys(defaults, f"{path}: defaults")
        data = data.get("jobs")
    if not isinstance(data, list):
        raise MotionError(f"{path}: expected a list of jobs (or {{\"jobs\": [...]}})")
    out = []
    for n, job in enumerate(data, 1):
        if not isinstance(job, dict):
            raise MotionError(f"{path}: job {n}: must be an object, got {type(job).__name__}")
        out.append((f"job {n}", job))
    return out, defaults


def _csv_rows(text, path):
    reader = csv.DictReader(io.StringIO(text))
    if not reader.fieldnames:
        raise MotionError(f"{path}: line 1: no header row")
    header = [h.strip() for h in reader.fieldnames]
    for h in header:
        if h not in FIELDS:
            raise MotionError(f"{path}: line 1: unknown column '{h}' "
                              f"(columns: {', '.join(FIELDS)})")
    out = []
    for row in reader:
        if None in row:
            raise MotionError(f"{path}: line {reader.line_num}: more values than columns")
        cells = {k.strip(): v.strip() for k, v in row.items() if v is not None and v.strip()}
        out.append((f"line {reader.line_num}", cells))
    return out


def _check_keys(job, where):
    for key in job:
        if key not in FIELDS:
            raise MotionError(f"{where}: unknown field '{key}' (fields: {', '.join(FIELDS)})")


def normalise(job, where, n):
    """Every field present, each of its kind (CSV text parsed), defaults filled in."""
    _check_keys(job, where)
    out = {}
    for key, (default, kind) in FIELDS.items():
        value = job.get(key)
        if value is None or value == "":
            value = default
        out[key] = value if value is None else _convert(value, kind, f"{where}: field '{key}'")
    if out["name"] is None:
        out["name"] = f"job{n:03d}"
    if not _NAME.match(out["name"]):
        raise MotionError(f"{where}: field 'name': {out['name']!r} must be letters, digits, "
                          "'.', '_' or '-' (it names the output folder)")
    for o in out["outputs"]:
        if o not in OUTPUTS:
            raise MotionError(f"{where}: field 'outputs': unknown output '{o}' "
                              f"(any of: {', '.join(OUTPUTS)})")
    if out["camera"] not in CAMERAS:
        raise MotionError(f"{where}: field 'camera': unknown camera '{out['camera']}' "
                          f"(one of: {', '.join(CAMERAS)})")
    w, h = out["resolution"]
    if not (16 <= w <= 7680 and 16 <= h <= 4320) or w % 2 or h % 2:
        raise MotionError(f"{where}: field 'resolution': {w}x{h} must be even, 16x16 to "
                          "7680x4320 (H.264 needs even sizes)")
    if isinstance(out["trajectory"], list):          # bare points
        out["trajectory"] = {"points": out["trajectory"]}
    if not isinstance(out["trajectory"], (type(None), str, dict)):
        raise MotionError(f"{where}: field 'trajectory': a file name, a list of points or a "
                          "trajectory object")
    return out


def _convert(value, kind, where):
    if kind == "text":
        if not isinstance(value, str):
            raise MotionError(f"{where}: must be text, got {value!r}")
        return value
    if kind in ("number", "integer"):
        if isinstance(value, bool):
            raise MotionError(f"{where}: must be a number, got {value!r}")
        try:
            f = float(value)
        except (TypeError, ValueError):
            raise MotionError(f"{where}: must be a number, got {value!r}") from None
        if kind == "integer":
            if f != int(f):
                raise MotionError(f"{where}: must be an integer, got {value!r}")
            return int(f)
        return f
    if kind == "bool":
        if isinstance(value, bool):
            return value
        s = str(value).strip().lower()
        if s in ("1", "true", "yes", "y"):
            return True
        if s in ("0", "false", "no", "n"):
            return False
        raise MotionError(f"{where}: must be true or false, got {value!r}")
    if kind == "list":
        items = value.split(",") if isinstance(value, str) else value
        if not isinstance(items, list) or not all(isinstance(i, str) for i in items):
            raise MotionError(f"{where}: must be a list of names or 'a,b,c', got {value!r}")
        return [i.strip() for i in items if i.strip()]
    if kind == "size":
        if isinstance(value, str):
            items = value.lower().split("x")
        else:
            items = value
        try:
            w, h = (int(v) for v in items)
        except (TypeError, ValueError):
            raise MotionError(f"{where}: must be WIDTHxHEIGHT, got {value!r}") from None
        return [w, h]
    if kind == "parts":
        # CSV: "left_arm=waves the left hand; right_arm=stays down"
        if isinstance(value, str):
            parts = {}
            for item in value.split(";"):
                if not item.strip():
                    continue
                k, sep, v = item.partition("=")
                if not sep:
                    raise MotionError(f"{where}: expected 'part=text; part=text', got {item!r}")
                parts[k.strip()] = v.strip()
            return parts
        if not isinstance(value, dict) or not all(isinstance(v, str) for v in value.values()):
            raise MotionError(f"{where}: must be an object {{part: text}}")
        return dict(value)
    if kind == "any":
        if isinstance(value, str) and value.lstrip().startswith(("[", "{")):
            try:
                return json.loads(value)         # inline JSON in a CSV cell
            except json.JSONDecodeError as e:
                raise MotionError(f"{where}: not JSON ({e.msg})") from None
        return value
    raise AssertionError(kind)


def job_paths(job):
    """{field: absolute path} of the files a job reads (relative to the jobs file)."""
    base = Path(job["base_dir"])
    out = {}
    for key in ("trajectory", "edit", "keyframes"):
        if isinstance(job[key], str):
            out[key] = (base / job[key]).resolve()
    return out


@functools.lru_cache(maxsize=1)
def _model_id():
    """The shipped generator's config (its version, normalisation: new with every training)."""
    from ..paths import GENERATOR_DIR
    try:
        return hashlib.sha256((GENERATOR_DIR / "config.json").read_bytes()).hexdigest()
    except OSError:
        return "no model"


def job_hash(job):
    """sha256 of the job's settings, the contents of the files it reads and the generator's
    config: equal hashes mean the same outputs (the generator is deterministic in its seed)."""
    settings = {k: job[k] for k in FIELDS}
    h = hashlib.sha256(json.dumps(settings, sort_keys=True).encode())
    h.update(_model_id().encode())
    for key, p in sorted(job_paths(job).items()):
        h.update(key.encode())
        try:
            h.update(hashlib.sha256(p.read_bytes()).digest())
        except OSError:
            h.update(b"missing")
    return h.hexdigest()


def output_files(job):
    """The files a job writes in its folder, in OUTPUTS order: NAME.EXT (NAME_K.EXT for
    variation K when there are several)."""
    name, k = job["name"], max(1, job["variations"])
    stems = [name] if k == 1 else [f"{name}_{i}" for i in range(k)]
    return [f"{stem}.{ext}" for ext in OUTPUTS if ext in job["outputs"] for stem in stems]


def build_request(job):
    """The job as a validated core.generate Request (core.generate.cli builds it, as for the
    command line); MotionError with the job's reason."""
    from types import SimpleNamespace
    from ..generate.cli import build_request as from_args
    from ..skeleton import PARTS
    if not job["prompt"].strip() and not any(v.strip() for v in job["parts"].values()):
        raise MotionError("empty prompt (give 'prompt' or a part text in 'parts')")
    for p in job["parts"]:
        if p not in PARTS:
            raise MotionError(f"parts: unknown part '{p}' (one of: {', '.join(PARTS)})")
    paths = job_paths(job)
    for key, p in paths.items():
        if not p.is_file():
            raise MotionError(f"{key} file {p} not found")
    args = SimpleNamespace(
        text=job["prompt"], part=[f"{k}={v}" for k, v in job["parts"].items()],
        style=job["style"], seconds=job["seconds"], fps=job["fps"], seed=job["seed"],
        variations=job["variations"], preset=job["preset"], guidance=job["guidance"],
        steps=job["steps"], trajectory=_str(paths.get("trajectory")),
        edit=_str(paths.get("edit")), edit_parts=job["edit_parts"],
        edit_frames=job["edit_frames"], keyframes=_str(paths.get("keyframes")),
        keyframe_frames=job["keyframe_frames"], loop=job["loop"])
    request = from_args(args)
    if isinstance(job["trajectory"], dict):          # inline: parsed by validated()
        request.trajectory = job["trajectory"]
    return request.validated()[0]


def _str(path):
    return None if path is None else str(path)
