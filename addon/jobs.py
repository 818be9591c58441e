"""Long work off Blender's main thread, one job at a time.

An operator reads the scene on the main thread into plain values (a core Request), the job runs
`core` on a worker thread (numpy and onnxruntime release the GIL, so the UI keeps drawing) and
never touches bpy; a modal timer polls it and the result is written on the main thread. Scripts
and background mode call `execute`, which runs the same work synchronously.
"""
import threading
import traceback

import bpy

from ..core.errors import MotionError
from ..core.generate import Cancelled

POLL_SECONDS = 0.1

_lock = threading.Lock()
_current = None


class Job:
    """work(progress) -> result, on a thread. progress(fraction, message) returns False once
    cancel() was called, which makes core raise Cancelled."""

    def __init__(self, label, work):
        self.label, self.work = label, work
        self.fraction, self.message = 0.0, "starting"
        self.result = self.error = None
        self.cancelled = self._cancel = False
        self.done = threading.Event()
        self.thread = threading.Thread(target=self._run, name=f"motion: {label}", daemon=True)

    def progress(self, fraction, message):
        self.fraction, self.message = float(fraction), str(message)
        return not self._cancel

    def cancel(self):
        self._cancel = True

    def _run(self):
        try:
            self.result = self.work(self.progress)
        except Cancelled:
            self.cancelled = True
        except MotionError as e:
            self.error = str(e)
        except Exception as e:  # a bug must reach the user as a report, not a dead thread
            traceback.print_exc()
            self.error = f"{type(e).__name__}: {e}"
        finally:
            self.done.set()


def start(label, work):
    """Start a job; MotionError when one is already running (one at a time)."""
    global _current
    with _lock:
        if _current is not None and not _current.done.is_set():
            raise MotionError(f"'{_current.label}' is still running: wait for it or cancel it")
        _current = Job(label, work)
        _current.thread.start()
        return _current


def current():
    """The running job, or None."""
    job = _current
    return job if job is not None and not job.done.is_set() else None


def cancel_all(wait=5.0):
    """Cancel the running job and wait for its thread (unregister, file load)."""
    job = _current
    if job is not None:
        job.cancel()
        job.done.wait(wait)


def _redraw(context):
    for window in context.window_manager.windows:
        for area in window.screen.areas:
            if area.type == 'VIEW_3D':
                area.tag_redraw()


class BackgroundOperator:
    """Mixin for operators whose work runs in `core`: subclasses define prepare(context) ->
    (work, finish). work(progress) -> result runs without bpy; finish(context, result) -> message
    writes the result on the main thread. Everything that can fail in reading the scene fails
    in prepare, before anything is changed."""

    bl_options = {'REGISTER', 'UNDO'}
    label = "generation"

    def prepare(self, context):
        raise NotImplementedError

    def _prepared(self, context):
        if current() is not None:
            self.report({'ERROR'}, f"'{current().label}' is still running: wait for it or "
                                   "cancel it (Esc)")
            return None
        try:
            return self.prepare(context)
        except MotionError as e:
            self.report({'ERROR'}, str(e))
            return None

    def _ended(self, context, job, finish):
        """The operator's result once `job` is done: nothing is written unless it succeeded."""
        if job.cancelled:
            self.report({'WARNING'}, f"{self.label} cancelled: nothing was written")
            return {'CANCELLED'}
        if job.error is not None:
            self.report({'ERROR'}, job.error)
            return {'CANCELLED'}
        try:
            message = finish(context, job.result)
        except MotionError as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        self.report({'INFO'}, message)
        return {'FINISHED'}

    def execute(self, context):
        """Scripts and background mode: the same job, waited for (another thread may still
        cancel it through jobs.current())."""
        prepared = self._prepared(context)
        if prepared is None:
            return {'CANCELLED'}
        work, finish = prepared
        job = start(self.label, work)
        job.done.wait()
        return self._ended(context, job, finish)

    def invoke(self, context, event):
        if context.window is None:            # no event loop to poll from: run in place
            return self.execute(context)
        prepared = self._prepared(context)
        if prepared is None:
            return {'CANCELLED'}
        work, self._finisher = prepared
        self._job = start(self.label, work)
        wm = context.window_manager
        self._timer = wm.event_timer_add(POLL_SECONDS, window=context.window)
        wm.modal_handler_add(self)
        return {'RUNNING_MODAL'}

    def modal(self, context, event):
        job = self._job
        if event.type == 'ESC' and event.value == 'PRESS':
            job.cancel()
        if event.type != 'TIMER':
            return {'PASS_THROUGH'}        # the rest of Blender keeps working meanwhile
        if not job.done.is_set():
            context.workspace.status_text_set(
                f"{self.label}: {int(job.fraction * 100)}% {job.message} (Esc cancels)")
            _redraw(context)
            return {'PASS_THROUGH'}
        context.window_manager.event_timer_remove(self._timer)
        context.workspace.status_text_set(None)
        _redraw(context)
        return self._ended(context, job, self._finisher)


@bpy.app.handlers.persistent
def _on_load(*_):
    cancel_all()


HANDLERS = ((bpy.app.handlers.load_pre, _on_load),)
