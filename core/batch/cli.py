"""`python -m core batch`: a jobs file (JSON or CSV) to motions, previews and a gallery.

    python -m core batch JOBS.json|JOBS.csv --out DIR [--force] [--workers N]
        [--scheduler ADDRESS]

Per job, in DIR/NAME/: NAME.npz, NAME.bvh, NAME.mp4 (Workbench, a camera following the pelvis,
a ground grid, prompt and seed burned in), NAME.png (contact sheet), NAME.blend / .fbx / .glb
when asked, and job.json (the job's hash: an unchanged job is skipped on the next run). DIR/
report.json and DIR/index.html list every job. Exit status: 0 all done or skipped, 1 some jobs
failed (each with its reason), 2 the jobs file is bad (nothing runs), 130 interrupted.
"""
import json
import os
import sys
from pathlib import Path

from ..errors import MotionError


def cli_arguments(parser):
    from .jobs import CAMERAS, FIELDS, OUTPUTS
    parser.description = __doc__.split("\n\n")[0]
    parser.epilog = ("Job fields (CSV columns), default in brackets: " + ", ".join(
        f"{k} [{json.dumps(d) if d not in (None, '') else '-'}]" for k, (d, _) in FIELDS.items())
        + f". outputs: any of {', '.join(OUTPUTS)}; camera: {', '.join(CAMERAS)}. "
        "Files (trajectory, edit, keyframes) are relative to the jobs file. README.md, "
        "'Batch previews', has an example.")
    parser.add_argument("jobs", help="jobs file (.json: a list of jobs or {\"defaults\": {...}, "
                                     "\"jobs\": [...]}; .csv: one job a row)")
    parser.add_argument("--out", required=True, help="output folder (one subfolder per job)")
    parser.add_argument("--force", action="store_true", help="redo jobs that are already done")
    parser.add_argument("--workers", type=int, default=1,
                        help="local worker processes (one bpy each; default 1)")
    parser.add_argument("--scheduler", default=None, metavar="ADDRESS",
                        help="run on this Dask scheduler (tcp://HOST:8786) instead")


def cli_run(args):
    status = main_with(args.jobs, args.out, force=args.force, workers=args.workers,
                       scheduler=args.scheduler)
    if status == 130:
        # The command line exits here: where the renders ran in this process, Blender's
        # module now and then ended it by SIGINT at interpreter shutdown (status -2, not 130;
        # tests/test_batch.py). The report is written and the staging folders are gone.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(130)
    return status


def stage_means(results):
    """Mean seconds per stage over the jobs that ran it (skipped and failed jobs left out)."""
    done = [r["stages"] for r in results if r["status"] == "done"]
    out = {}
    for k in ("generate", "files", "body", "render", "sheet", "export"):
        ran = [d[k] for d in done if k in d]
        if ran:
            out[k] = sum(ran) / len(ran)
    return out


def main_with(jobs_file, out, force=False, workers=1, scheduler=None):
    """The batch command from Python (tools/demo.py, tools/batch_blender.py): prints progress
    and the summary, returns the exit status; MotionError for a bad jobs file."""
    from .jobs import load_jobs
    from .progress import Progress
    from .runner import run_batch
    if workers < 1:
        raise MotionError(f"--workers must be >= 1, got {workers}")
    jobs = [job for job, _ in load_jobs(jobs_file)]          # the whole file, before any work
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise MotionError(f"--out {out}: not a folder")
    progress = Progress(len(jobs))
    where = f"scheduler {scheduler}" if scheduler else \
        f"{workers} worker{'s' * (workers > 1)}"
    print(f"batch: {len(jobs)} jobs from {jobs_file} into {out} ({where})", file=sys.stderr)
    try:
        results = run_batch(jobs, out, workers=workers, scheduler=scheduler, force=force,
                            progress=progress, jobs_file=jobs_file)
    except KeyboardInterrupt:
        progress.close()
        print(f"interrupted: {progress.summary()}; run the same command again to finish the "
              "rest", file=sys.stderr)
        return 130
    progress.close()
    print(f"batch: {progress.summary()}", file=sys.stderr)
    stages = stage_means(results)
    if stages:
        print("  per job: " + ", ".join(f"{k} {v:.2f} s" for k, v in stages.items()),
              file=sys.stderr)
    for r in results:
        if r["status"] == "failed":
            print(f"  failed: {r['name']}: {r['reason']}", file=sys.stderr)
    print(f"gallery: {(out / 'index.html').resolve()}")
    print(f"report:  {(out / 'report.json').resolve()}")
    return 1 if any(r["status"] == "failed" for r in results) else 0
