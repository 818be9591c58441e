"""Run a validated list of jobs: in this process, in N local worker processes, or on a Dask
cluster; collect every result, keep DIR/report.json and DIR/index.html current.

    results = run_batch(jobs, out_dir, workers=1, scheduler=None, force=False, progress=None)

Local workers are spawned processes (one bpy each: bpy is not thread-safe and keeps global
state); their progress comes back through a queue. On Dask each job is one task run by
core.batch.worker.run_job on a worker that has the project installed, writing to `out_dir`
(a folder every render node can reach, e.g. a shared mount).
"""
import contextlib
import os
import queue as queue_mod
import shutil
import signal
import time
from pathlib import Path

from .report import write_report
from .worker import PARTIAL, run_job

_QUEUE = None        # a local worker's progress queue (set by _init)


def run_batch(jobs, out_dir, workers=1, scheduler=None, force=False, progress=None,
              jobs_file=None):
    """Results in job order. KeyboardInterrupt propagates after the report of what finished
    is written (a second run does only the rest)."""
    out_dir = Path(out_dir).resolve()
    out_dir.mkdir(parents=True, exist_ok=True)
    results = {}
    t0 = time.perf_counter()

    def finished(result):
        results[result["name"]] = result
        if progress:
            progress.finished(result)
        write_report(out_dir, jobs, results, time.perf_counter() - t0, jobs_file)

    try:
        if scheduler:
            _dask(jobs, out_dir, scheduler, force, progress, finished)
        elif workers > 1:
            _pool(jobs, out_dir, workers, force, progress, finished)
        else:
            with _sigint_flag() as interrupted:
                for job in jobs:
                    def report(stage, fraction, name=job["name"]):
                        if interrupted:
                            raise KeyboardInterrupt
                        if progress:
                            progress.update(name, stage, fraction)
                    finished(run_job(job, out_dir, report, force))
                    if interrupted:
                        raise KeyboardInterrupt
    finally:
        write_report(out_dir, jobs, results, time.perf_counter() - t0, jobs_file)
    return [results[j["name"]] for j in jobs]


@contextlib.contextmanager
def _sigint_flag():
    """Ctrl-C that cannot be lost: Blender swallows an exception raised inside its render
    handlers, so the signal is also remembered (a non-empty list) and acted on at the next
    progress report or between jobs."""
    flag = []

    def handler(signum, frame):
        flag.append(signum)
        raise KeyboardInterrupt
    try:
        previous = signal.signal(signal.SIGINT, handler)
    except ValueError:                        # not the main thread: leave signals alone
        yield flag
        return
    try:
        yield flag
    finally:
        signal.signal(signal.SIGINT, previous)


def _init(q):
    global _QUEUE
    _QUEUE = q


def _pool_job(job, out_dir, force):
    def report(stage, fraction):
        try:
            _QUEUE.put_nowait((job["name"], stage, fraction))
        except Exception:  # progress is best effort; the job is what counts
            pass
    return run_job(job, out_dir, report, force)


def _pool(jobs, out_dir, workers, force, progress, finished):
    import multiprocessing as mp
    from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
    ctx = mp.get_context("spawn")            # a fresh interpreter: no bpy state inherited
    q = ctx.Queue()
    pool = ProcessPoolExecutor(max_workers=min(workers, len(jobs)), mp_context=ctx,
                               initializer=_init, initargs=(q,))
    try:
        pending = {pool.submit(_pool_job, j, str(out_dir), force) for j in jobs}
        while pending:
            done, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
            _drain(q, progress)
            for f in done:
                finished(f.result())
        _drain(q, progress)
    except BaseException:
        # Ctrl-C: stop the workers now (queued jobs are not started) and remove the staging
        # folders a killed worker could not.
        procs = list(getattr(pool, "_processes", {}).values())
        for p in procs:
            p.terminate()
        for p in procs:
            p.join(5)
            for staging in out_dir.glob(f"*/{PARTIAL}{p.pid}"):
                shutil.rmtree(staging, ignore_errors=True)
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown()


def _drain(q, progress):
    while True:
        try:
            name, stage, fraction = q.get_nowait()
        except queue_mod.Empty:
            return
        if progress:
            progress.update(name, stage, fraction)


def _dask_job(job, out_dir, force, topic):
    """run_job on a Dask worker; stage progress goes back as worker events (throttled)."""
    from distributed import get_worker
    worker = get_worker()
    last = {"stage": None, "t": 0.0}

    def report(stage, fraction):
        now = time.monotonic()
        if stage != last["stage"] or now - last["t"] > 0.25:
            last.update(stage=stage, t=now)
            worker.log_event(topic, [job["name"], stage, float(fraction)])
    return run_job(job, out_dir, report, force)


def _dask(jobs, out_dir, address, force, progress, finished):
    try:
        from distributed import Client
    except ImportError:
        from ..errors import MotionError
        raise MotionError("--scheduler needs the dask 'distributed' package "
                          "(pip install -r requirements/run.txt)") from None
    events = queue_mod.Queue()           # filled on the client's thread, drained on this one
    topic = f"text2motion-progress-{os.getpid()}-{time.time_ns()}"
    with Client(address, timeout=30) as client:
        client.subscribe_topic(topic, lambda event: events.put(event[1]))
        pending = [client.submit(_dask_job, job, str(out_dir), force, topic, pure=False,
                                 key=f"text2motion-{job['name']}-{time.time_ns()}")
                   for job in jobs]
        try:
            while pending:
                time.sleep(0.2)
                _drain(events, progress)
                for f in [f for f in pending if f.done()]:
                    pending.remove(f)
                    finished(f.result())
            _drain(events, progress)
        except BaseException:
            client.cancel(pending)
            raise
        finally:
            client.unsubscribe_topic(topic)
