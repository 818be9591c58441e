"""One job, start to finish, in whatever process runs it (the batch's own, a local worker
process, a Dask worker): generate -> motion files -> bpy scene (body) -> render -> encode ->
contact sheet / .blend / FBX / glTF, then move everything into place.

    result = run_job(job, out_dir, progress=None, force=False)
    # {"name", "status": "done" | "skipped" | "failed", "reason", "files", "seconds",
    #  "stages": {"generate": s, "body": s, "render": s, "encode": s, "sheet": s, ...}}

Everything is written into DIR/NAME/.partial-PID/ and renamed into DIR/NAME/ once the job has
succeeded; DIR/NAME/job.json (the job, its hash, its files and timings) is written last, so a
job whose job.json matches its hash and whose files are all there is finished. bpy is imported
only here, only when a job asks for a rendered or Blender output, and it is one per process
(bpy is not thread-safe).
"""
import json
import os
import shutil
import time
import traceback
from pathlib import Path

from ..atomic import write_json
from ..errors import MotionError
from .jobs import RENDERED, SCENE_OUTPUTS, build_request, job_hash, output_files

PARTIAL = ".partial-"


def is_done(job, folder):
    """True when folder/job.json records this job's hash and every output file is there."""
    try:
        record = json.loads((Path(folder) / "job.json").read_text())
    except (OSError, ValueError):
        return False
    return (record.get("hash") == job_hash(job) and record.get("status") == "done"
            and all((Path(folder) / f).is_file() for f in output_files(job)))


def run_job(job, out_dir, progress=None, force=False):
    """Run one job (see the module doc); never raises for a bad job, returns its result."""
    folder = Path(out_dir) / job["name"]
    t0 = time.perf_counter()
    result = {"name": job["name"], "status": "done", "reason": None, "files": [],
              "stages": {}, "seconds": 0.0}
    if not force and is_done(job, folder):
        _clear_partials(folder)                 # a --force run interrupted after this one
        result.update(status="skipped", files=output_files(job))
        return result
    report = progress or (lambda stage, fraction: None)
    stage_name = "check"
    staging = None
    try:
        request = build_request(job)
        folder.mkdir(parents=True, exist_ok=True)
        _clear_partials(folder)
        staging = folder / f"{PARTIAL}{os.getpid()}"
        staging.mkdir()
        stages = result["stages"]
        stage_name = "generate"
        motions = _timed(stages, "generate", lambda: _generate(request, report))
        takes = _stems(job)
        stage_name = "motion files"
        _timed(stages, "files", lambda: _motion_files(job, motions, takes, staging))
        if set(job["outputs"]) & set(RENDERED + SCENE_OUTPUTS):
            from . import render                       # bpy from here on
            for i, (motion, stem) in enumerate(zip(motions, takes)):
                def sub(stage, fraction, i=i):
                    report(stage, (i + fraction) / len(takes))
                stage_name = "render"
                render.preview_take(job, motion, stem, staging, stages, sub)
        files = output_files(job)
        missing = [f for f in files if not (staging / f).is_file()]
        if missing:
            raise MotionError(f"no {missing[0]} was written")
        (folder / "job.json").unlink(missing_ok=True)   # the record goes stale first
        for f in files:
            os.replace(staging / f, folder / f)
        result["files"] = files
    except KeyboardInterrupt:
        raise
    except Exception as e:  # a job's failure is its result; the batch goes on
        reason = str(e) if isinstance(e, MotionError) else \
            f"{type(e).__name__}: {e}" + _where(e)
        result.update(status="failed", reason=f"{stage_name}: {reason}" if
                      stage_name != "check" else reason)
    finally:
        if staging is not None:
            shutil.rmtree(staging, ignore_errors=True)
    result["seconds"] = time.perf_counter() - t0
    if result["status"] == "done":
        write_json(folder / "job.json", {"hash": job_hash(job), "status": "done",
                                         "job": {k: v for k, v in job.items()
                                                 if k != "base_dir"},
                                         "files": result["files"],
                                         "stages": result["stages"],
                                         "seconds": result["seconds"]})
    return result


def _clear_partials(folder):
    """Staging folders left by an interrupted run (a killed worker cannot clean up)."""
    for old in Path(folder).glob(PARTIAL + "*"):
        shutil.rmtree(old, ignore_errors=True)


def _where(e):
    """The innermost frame of an unexpected error, so the report says where it happened."""
    tb = traceback.extract_tb(e.__traceback__)
    return f" ({Path(tb[-1].filename).name}:{tb[-1].lineno})" if tb else ""


def _timed(stages, name, fn):
    """fn(), its seconds added to stages[name]."""
    t = time.perf_counter()
    out = fn()
    stages[name] = stages.get(name, 0.0) + time.perf_counter() - t
    return out


def _stems(job):
    k = job["variations"]
    return [job["name"]] if k == 1 else [f"{job['name']}_{i}" for i in range(k)]


def _generate(request, report):
    from ..generate import generate

    def progress(fraction, message):
        report("generate", fraction)
        return True
    motions = generate(request, progress=progress)
    for m in motions:
        m.meta.pop("timing", None)      # wall-clock times would make equal motions differ
    return motions


def _motion_files(job, motions, stems, staging):
    from ..bvh import write_bvh
    from ..motion import save_npz
    for m, stem in zip(motions, stems):
        if "npz" in job["outputs"]:
            save_npz(m, staging / f"{stem}.npz")
        if "bvh" in job["outputs"]:
            write_bvh(m, staging / f"{stem}.bvh")
