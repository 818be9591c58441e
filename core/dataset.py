"""The training-set cache: labelled BVH clips, retargeted to SMPL, mirrored, split by file.

    python -m core dataset build [--data DIR] [--cache DIR] [--fps N] [--workers 2] [--force]
    python -m core dataset stats [--cache DIR]

A "labelled" folder is one of (searched in DIR itself, else in each of its sub-folders):
- the Bandai Namco layout: `cfg/content_label.txt` and `cfg/style_label.txt` (one label a line;
  a prefix shared by all labels such as `dataset-2_` names the dataset and is stripped), and
  `data/NAME.json` = {"content": i, "style": j} (0-based indices) beside `data/NAME.bvh[.xz]`;
- a fallback `labels.json` (a list of {"file", "content", "style"?, "dataset"?} records, or a
  mapping file -> {"content", "style"?}) or `labels.csv` (header with `file,content` and
  optionally `style,dataset`); files are relative to the labels file, style defaults to
  "normal", dataset to the folder name.

The cache (never inside the repository or the data folder):
    manifest.json        format, version, source folder, fps, seed, signature, counts, skipped
    {split}.npz          root (N,3) f32, rotations (N,22,4) f32, offsets (C,22,3) f32,
                         starts (C,) i64, lengths (C,) i64: clip c is frames starts[c]:+lengths[c]
    {split}.json         one label dict per clip: dataset, content, style, file, mirrored
    clips/{fps}fps/...   one retargeted source clip per .npz (contract format): makes a rebuild
                         incremental and an interrupted build resumable
Each source file yields two clips, itself and its mirror (labels swapped left <-> right); both
always fall in the same split.
"""
import csv
import hashlib
import json
import os
import sys
import time
from collections import defaultdict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .atomic import write_json, write_npz
from .errors import MotionError
from .motion import Motion, load_npz, mirror, save_npz
from .paths import DEFAULT_CACHE, DEFAULT_DATA, REPO_ROOT
from .skeleton import NUM_JOINTS
from .text.vocabulary import mirror_content

FORMAT = "smpl22-dataset/1"
VERSION = 1
# 20 fps, measured by tools/fps_study.py on 106 real clips: a 30->20->30 round trip moves joints
# by 1.3 mm on average (p95 6 mm), changes 1.2% of the foot-contact labels, and 0.15% of the
# joint-velocity energy lies above 10 Hz; 20 fps cuts sequences by a third and attention cost
# by 2.25x, and it is HumanML3D's rate (the papers' models and evaluators). The one definition:
# the evaluators' features and the bench's physics read it from here; a trained model records
# the rate it was trained at in its own config.
TRAIN_FPS = 20.0
SPLITS = ("train", "val", "test")
FRACTIONS = (0.8, 0.1, 0.1)
SEED = 0
MIN_CELL = 3            # a content x style cell this big gets its own val and test files

# The retargeted values depend on these modules: a change in any of them invalidates the cache.
_RETARGET_SOURCES = ("retarget.py", "bvh.py", "motion.py", "quat.py", "skeleton.py")
_LABEL_KEYS = ("dataset", "content", "style", "file", "mirrored")


@dataclass
class Clip:
    motion: Motion
    labels: dict


@dataclass(frozen=True)
class Source:
    """One labelled BVH file."""
    dataset: str
    content: str
    style: str
    file: str           # the file's name without .bvh[.xz]; unique within its dataset
    path: str           # the BVH file


# ---- labels -------------------------------------------------------------------------------
def mirror_labels(labels):
    """The labels of the mirrored clip (core.text.vocabulary.mirror_content: left <-> right)."""
    out = dict(labels)
    out["content"] = mirror_content(labels["content"])
    out["mirrored"] = not labels.get("mirrored", False)
    return out


def discover(data_dir):
    """Labelled sources under data_dir (sorted by dataset, file) and warnings for skipped ones."""
    root = Path(data_dir)
    if not root.is_dir():
        raise MotionError(f"{root}: data folder not found")
    folders = [root] if _labelled(root) else sorted(p for p in root.iterdir()
                                                    if p.is_dir() and _labelled(p))
    if not folders:
        raise MotionError(f"{root}: no labelled BVH folder (expected cfg/content_label.txt + "
                          f"data/*.json, or labels.json / labels.csv)")
    sources, warnings, seen = [], [], set()
    for folder in folders:
        reader = _read_bandai if (folder / "cfg" / "content_label.txt").is_file() else _read_table
        found, warn = reader(folder)
        warnings += warn
        for s in found:
            if (s.dataset, s.file) in seen:
                warnings.append(f"skipped {s.path}: duplicate file '{s.file}' in dataset "
                                f"'{s.dataset}'")
                continue
            seen.add((s.dataset, s.file))
            sources.append(s)
    sources.sort(key=lambda s: (s.dataset, s.file))
    return sources, warnings


def _labelled(folder):
    return ((folder / "cfg" / "content_label.txt").is_file()
            or (folder / "labels.json").is_file() or (folder / "labels.csv").is_file())


def _bvh_beside(stem_path):
    for ext in (".bvh", ".bvh.xz"):
        p = Path(str(stem_path) + ext)
        if p.is_file():
            return p
    return None


def _label_lines(path):
    if not path.is_file():
        raise MotionError(f"{path}: label file not found")
    return [line.strip() for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]


def _read_bandai(folder):
    contents = _label_lines(folder / "cfg" / "content_label.txt")
    styles = _label_lines(folder / "cfg" / "style_label.txt")
    dataset = folder.name
    first = contents[0].split("_", 1)[0] + "_" if "_" in contents[0] else None
    if first and all(lab.startswith(first) and len(lab) > len(first) for lab in contents + styles):
        dataset = first[:-1]
        contents = [c[len(first):] for c in contents]
        styles = [s[len(first):] for s in styles]
    sources, warnings = [], []
    for js in sorted((folder / "data").glob("*.json")):
        try:
            rec = json.loads(js.read_text(encoding="utf-8"))
            ci, si = rec["content"], rec["style"]
            if not (isinstance(ci, int) and isinstance(si, int)
                    and 0 <= ci < len(contents) and 0 <= si < len(styles)):
                raise ValueError(f"label index out of range (content {ci}, style {si})")
        except (ValueError, KeyError, TypeError) as e:
            warnings.append(f"skipped {js}: bad label JSON ({type(e).__name__}: {e})")
            continue
        stem = js.with_suffix("")
        bvh = _bvh_beside(stem)
        if bvh is None:
            warnings.append(f"skipped {js}: its BVH ({stem.name}.bvh or .bvh.xz) is missing")
            continue
        sources.append(Source(dataset, contents[ci], styles[si], stem.name, str(bvh)))
    return sources, warnings


def _read_table(folder):
    if (folder / "labels.json").is_file():
        path = folder / "labels.json"
        try:
            data = json.loads(path.read_text(encoding="utf-8"))
        except ValueError as e:
            raise MotionError(f"{path}: not JSON ({e})") from None
        rows = ([dict(v, file=k) if isinstance(v, dict) else v for k, v in data.items()]
                if isinstance(data, dict) else data)
    else:
        path = folder / "labels.csv"
        with open(path, newline="", encoding="utf-8") as f:
            rows = list(csv.DictReader(f))
    sources, warnings = [], []
    for i, row in enumerate(rows):
        if not isinstance(row, dict) or not row.get("file") or not row.get("content"):
            warnings.append(f"skipped {path} entry {i}: needs 'file' and 'content'")
            continue
        name = str(row["file"])
        p = folder / name
        bvh = p if p.is_file() else _bvh_beside(p)
        if bvh is None:
            warnings.append(f"skipped {path} entry {i}: BVH '{name}' is missing")
            continue
        stem = bvh.name[:-len(".xz")] if bvh.name.endswith(".xz") else bvh.name
        stem = stem[:-len(".bvh")] if stem.lower().endswith(".bvh") else stem
        sources.append(Source(str(row.get("dataset") or folder.name), str(row["content"]),
                              str(row.get("style") or "normal"), stem, str(bvh)))
    return sources, warnings


# ---- split --------------------------------------------------------------------------------
def assign_splits(sources, seed=SEED, fractions=FRACTIONS):
    """{(dataset, file): split}, deterministic, by file, stratified by content x style.

    Files are ordered inside a cell by a hash of (seed, dataset, file), so a file's split does
    not depend on the others' order or on files failing later. A cell with >= MIN_CELL files
    gets max(1, round(f * n)) val and test files; the files of smaller cells are pooled by
    (dataset, content) and that pool is split the same way (Bandai set 1 has ~1 file a cell)."""
    cells = defaultdict(list)
    for s in sources:
        cells[(s.dataset, s.content, s.style)].append(s)
    pools = defaultdict(list)
    out = {}
    for key in sorted(cells):
        members = cells[key]
        if len(members) >= MIN_CELL:
            out.update(_split_group(members, seed, fractions))
        else:
            pools[key[:2]].extend(members)
    for key in sorted(pools):
        members = pools[key]
        if len(members) >= MIN_CELL:
            out.update(_split_group(members, seed, fractions))
        else:
            out.update({(s.dataset, s.file): "train" for s in members})
    return out


def _split_group(members, seed, fractions):
    def rank(s):
        return hashlib.sha256(f"{seed}\0{s.dataset}\0{s.file}".encode()).hexdigest()
    order = sorted(members, key=rank)
    n = len(order)
    n_val, n_test = (max(1, int(round(f * n))) for f in fractions[1:])
    names = ["test"] * n_test + ["val"] * n_val + ["train"] * (n - n_val - n_test)
    return {(s.dataset, s.file): split for s, split in zip(order, names)}


# ---- build --------------------------------------------------------------------------------
def build(data_dir=DEFAULT_DATA, cache_dir=DEFAULT_CACHE, fps=TRAIN_FPS, workers=2, seed=SEED,
          force=False, retarget=None, log=print):
    """Build (or bring up to date) the cache; returns the manifest. `retarget(path, fps)` ->
    Motion defaults to core.retarget.retarget_bvh."""
    t0 = time.perf_counter()
    data_dir, cache_dir = Path(data_dir).resolve(), Path(cache_dir).expanduser().resolve()
    fps = float(fps)
    if not np.isfinite(fps) or fps <= 0:
        raise MotionError(f"--fps must be a positive number, got {fps}")
    for outer, what in ((REPO_ROOT, "the repository"), (data_dir, "the data folder")):
        if cache_dir == outer or outer in cache_dir.parents:
            raise MotionError(f"{cache_dir}: the cache must not be inside {what} ({outer})")
    sources, warnings = discover(data_dir)
    for w in warnings:
        _warn(w)
    if not sources:
        raise MotionError(f"{data_dir}: no labelled BVH file found")
    if retarget is None:        # imported before hashing, so workers (forked) run the hashed code
        from .retarget import retarget_bvh as retarget
    code = _code_hash()
    keys = [_clip_key(s, fps, code) for s in sources]
    splits = assign_splits(sources, seed)
    signature = hashlib.sha256(json.dumps(
        [VERSION, seed, FRACTIONS, fps, [(s.dataset, s.content, s.style, s.file) for s in sources],
         keys], sort_keys=True).encode()).hexdigest()
    old = _read_manifest(cache_dir, required=False)
    if (not force and old and old.get("signature") == signature
            and all((cache_dir / f"{sp}.{ext}").is_file() for sp in SPLITS
                    for ext in ("npz", "json"))):
        log(f"cache {cache_dir} is up to date ({old['counts']['files']} files, {fps:g} fps)")
        return old

    # 1. retarget what is not cached yet, in parallel, results in source order.
    clip_dir = cache_dir / "clips" / f"{fps:g}fps"
    clip_paths = [clip_dir / s.dataset / f"{s.file}.npz" for s in sources]
    todo = [i for i, (p, k) in enumerate(zip(clip_paths, keys))
            if force or _cached_key(p) != k]
    log(f"{len(sources)} labelled files in {data_dir}: {len(sources) - len(todo)} cached, "
        f"{len(todo)} to retarget at {fps:g} fps with {workers} worker(s)")
    jobs = [(sources[i].path, str(clip_paths[i]), fps, keys[i], retarget) for i in todo]
    failed = {}
    for n, (i, err) in enumerate(zip(todo, _map(_retarget_one, jobs, workers)), 1):
        if err:
            failed[i] = err
            _warn(f"skipped {sources[i].path}: {err}")
        if n % max(1, len(todo) // 20) == 0 or n == len(todo):
            log(f"  retargeted {n}/{len(todo)} ({time.perf_counter() - t0:.0f} s, "
                f"{len(failed)} skipped)")

    # 2. assemble the split arrays; the manifest goes last, so a partial cache reads as stale.
    (cache_dir / "manifest.json").unlink(missing_ok=True)
    per_split = {sp: [] for sp in SPLITS}
    for i, s in enumerate(sources):
        if i not in failed:
            per_split[splits[(s.dataset, s.file)]].append(i)
    counts = {"splits": {}}
    for sp in SPLITS:
        labels, motions = [], []
        for i in per_split[sp]:
            s = sources[i]
            m = load_npz(clip_paths[i])
            lab = {"dataset": s.dataset, "content": s.content, "style": s.style,
                   "file": s.file, "mirrored": False}
            labels += [lab, mirror_labels(lab)]
            motions += [m, mirror(m)]
        _write_split(cache_dir, sp, motions, labels)
        frames = sum(m.num_frames for m in motions)
        counts["splits"][sp] = {"files": len(per_split[sp]), "clips": len(motions),
                                "frames": frames, "hours": round(frames / fps / 3600, 4)}
    counts["files"] = sum(c["files"] for c in counts["splits"].values())
    counts["clips"] = sum(c["clips"] for c in counts["splits"].values())
    counts["frames"] = sum(c["frames"] for c in counts["splits"].values())
    counts["hours"] = round(counts["frames"] / fps / 3600, 4)
    manifest = {"format": FORMAT, "version": VERSION, "source": str(data_dir), "fps": fps,
                "seed": seed, "fractions": FRACTIONS, "signature": signature, "counts": counts,
                "skipped": warnings + [f"skipped {sources[i].path}: {e}"
                                       for i, e in failed.items()],
                "seconds": round(time.perf_counter() - t0, 1)}
    write_json(cache_dir / "manifest.json", manifest)
    log(format_stats(cache_dir))
    log(f"built {cache_dir} in {manifest['seconds']:.1f} s")
    return manifest


def _retarget_one(job):
    """Worker: retarget one BVH, write its clip file; returns None or the reason it failed."""
    path, out, fps, key, retarget = job
    try:
        m = retarget(path, fps=fps)
        if m.num_frames < 2:
            raise MotionError(f"only {m.num_frames} frame(s)")
        if not (np.all(np.isfinite(m.rotations)) and np.all(np.isfinite(m.root_translation))):
            raise MotionError("retargeted motion has NaN or infinite values")
        m = Motion(fps, m.root_translation, m.rotations, m.offsets, {"cache_key": key})
        Path(out).parent.mkdir(parents=True, exist_ok=True)
        save_npz(m, out, with_positions=False)
        return None
    except Exception as e:  # any failure of one file skips that file, never the build
        msg = str(e).splitlines()[0] if str(e) else ""
        return f"{type(e).__name__}: {msg}" if not isinstance(e, MotionError) else msg


def _map(fn, jobs, workers):
    if workers <= 1 or len(jobs) <= 1:
        yield from map(fn, jobs)
        return
    import multiprocessing
    with multiprocessing.Pool(min(workers, len(jobs))) as pool:
        yield from pool.imap(fn, jobs, chunksize=4)     # imap keeps the order of the jobs


def _clip_key(s, fps, code):
    st = os.stat(s.path)
    return f"{st.st_size}:{st.st_mtime_ns}:{fps:g}:{code}"


def _cached_key(path):
    if not path.is_file():
        return None
    try:
        with np.load(path, allow_pickle=False) as z:
            return json.loads(str(z["meta"])).get("cache_key")
    except Exception:
        return None         # unreadable: retarget again


def _code_hash():
    h = hashlib.sha256(str(VERSION).encode())
    for name in _RETARGET_SOURCES:
        p = Path(__file__).with_name(name)
        if p.is_file():
            h.update(name.encode() + p.read_bytes())
    return h.hexdigest()[:16]


def _write_split(cache_dir, split, motions, labels):
    lengths = np.array([m.num_frames for m in motions], dtype=np.int64)
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]]).astype(np.int64)
    cat = (lambda xs, shape: np.concatenate(xs).astype(np.float32) if xs
           else np.zeros(shape, np.float32))
    arrays = {
        "root": cat([m.root_translation for m in motions], (0, 3)),
        "rotations": cat([m.rotations for m in motions], (0, NUM_JOINTS, 4)),
        "offsets": cat([m.offsets[None] for m in motions], (0, NUM_JOINTS, 3)),
        "starts": starts, "lengths": lengths,
    }
    cache_dir.mkdir(parents=True, exist_ok=True)
    write_npz(cache_dir / f"{split}.npz", **arrays)
    write_json(cache_dir / f"{split}.json", labels)


def _warn(message):
    print(f"warning: {message}", file=sys.stderr, flush=True)


# ---- load ---------------------------------------------------------------------------------
def _read_manifest(cache_dir, required=True):
    path = Path(cache_dir).expanduser() / "manifest.json"
    if not path.is_file():
        if required:
            raise MotionError(f"{path}: no dataset cache here (run: python -m core dataset build)")
        return None
    try:
        m = json.loads(path.read_text(encoding="utf-8"))
    except ValueError as e:
        if required:
            raise MotionError(f"{path}: not JSON ({e})") from None
        return None
    if m.get("format") != FORMAT or m.get("version") != VERSION:
        if required:
            raise MotionError(f"{path}: stale cache (format {m.get('format')} version "
                              f"{m.get('version')}, expected {FORMAT} version {VERSION}); "
                              f"rebuild with: python -m core dataset build")
        return None
    return m


def manifest(cache_dir=DEFAULT_CACHE):
    """The cache's manifest; MotionError if there is no cache or it is stale."""
    return _read_manifest(cache_dir)


def load_arrays(cache_dir=DEFAULT_CACHE, split="train"):
    """The split as big arrays for training: dict with fps, root (N,3), rotations (N,22,4),
    offsets (C,22,3), starts (C,), lengths (C,) and labels (C dicts)."""
    if split not in SPLITS:
        raise MotionError(f"unknown split '{split}' (one of: {', '.join(SPLITS)})")
    cache_dir = Path(cache_dir).expanduser()
    man = _read_manifest(cache_dir)
    path = cache_dir / f"{split}.npz"
    try:
        with np.load(path, allow_pickle=False) as z:
            out = {k: z[k] for k in ("root", "rotations", "offsets", "starts", "lengths")}
        labels = json.loads((cache_dir / f"{split}.json").read_text(encoding="utf-8"))
    except (OSError, ValueError, KeyError) as e:
        raise MotionError(f"{path}: unreadable split ({type(e).__name__}: {e}); rebuild with: "
                          f"python -m core dataset build --force") from None
    if len(labels) != len(out["lengths"]):
        raise MotionError(f"{path}: {len(out['lengths'])} clips but {len(labels)} labels")
    out["labels"] = labels
    out["fps"] = float(man["fps"])
    return out


def load(cache_dir=DEFAULT_CACHE, split="train"):
    """The split as a list of Clip(motion, labels), in cache order (each file, then its mirror)."""
    a = load_arrays(cache_dir, split)
    clips = []
    for c, labels in enumerate(a["labels"]):
        s = slice(int(a["starts"][c]), int(a["starts"][c] + a["lengths"][c]))
        rot = a["rotations"][s].astype(np.float64)
        rot /= np.linalg.norm(rot, axis=-1, keepdims=True)      # float32 storage rounding
        m = Motion(a["fps"], a["root"][s].astype(np.float64), rot,
                   a["offsets"][c].astype(np.float64), dict(labels))
        clips.append(Clip(m, dict(labels)))
    return clips


# ---- statistics ---------------------------------------------------------------------------
def statistics(cache_dir=DEFAULT_CACHE):
    """Counts and hours per split, dataset, content and style (mirrored copies included)."""
    man = _read_manifest(cache_dir)
    fps = float(man["fps"])
    table = {k: defaultdict(lambda: [0, 0, 0.0]) for k in ("split", "dataset", "content", "style")}
    for sp in SPLITS:
        a = load_arrays(cache_dir, sp)
        for lab, n in zip(a["labels"], a["lengths"]):
            for k in table:
                row = table[k][sp if k == "split" else lab[k]]
                row[0] += not lab["mirrored"]
                row[1] += 1
                row[2] += n / fps / 3600
    return {"counts": man["counts"], "fps": fps, "skipped": len(man["skipped"]),
            **{k: {name: {"files": r[0], "clips": r[1], "hours": round(r[2], 4)}
                   for name, r in sorted(v.items())} for k, v in table.items()}}


def format_stats(cache_dir=DEFAULT_CACHE):
    st = statistics(cache_dir)
    c = st["counts"]
    lines = [f"{c['files']} files -> {c['clips']} clips (with mirrors), {c['frames']} frames at "
             f"{st['fps']:g} fps, {c['hours']:.2f} hours; {st['skipped']} skipped"]
    for k in ("split", "dataset", "content", "style"):
        lines.append(f"  {'per ' + k:<22} {'files':>6} {'clips':>6} {'hours':>7}")
        for name, r in st[k].items():
            lines.append(f"    {name:<20} {r['files']:>6} {r['clips']:>6} {r['hours']:>7.3f}")
    return "\n".join(lines)


# ---- command line -------------------------------------------------------------------------
def cli_arguments(parser):
    sub = parser.add_subparsers(dest="action", required=True)
    b = sub.add_parser("build", help="retarget, label, mirror and split a folder of labelled BVH")
    b.add_argument("--data", default=str(DEFAULT_DATA),
                   help="folder of labelled BVH (Bandai layout or labels.json/csv); default: "
                        "%(default)s")
    b.add_argument("--cache", default=str(DEFAULT_CACHE), help="cache folder (%(default)s)")
    b.add_argument("--fps", type=float, default=TRAIN_FPS, help="training frame rate (%(default)s)")
    b.add_argument("--workers", type=int, default=2, help="processes (default: %(default)s)")
    b.add_argument("--seed", type=int, default=SEED, help="split seed (default: %(default)s)")
    b.add_argument("--force", action="store_true", help="retarget everything again")
    s = sub.add_parser("stats", help="print the statistics of a built cache")
    s.add_argument("--cache", default=str(DEFAULT_CACHE), help="cache folder (%(default)s)")


def cli_run(args):
    if args.action == "build":
        build(args.data, args.cache, args.fps, max(1, args.workers), args.seed, args.force)
    else:
        print(format_stats(args.cache))
    return 0


if __name__ == "__main__":          # `python -m core.dataset ...` = `python -m core dataset ...`
    from .cli import main
    sys.exit(main(["dataset", *sys.argv[1:]]))
