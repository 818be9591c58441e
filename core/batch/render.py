"""The bpy stages of a job (imported only by a process that renders): body, render, encode,
contact sheet, and the Blender-format files, through the add-on's own modules (addon/preview.py,
addon/body.py, addon/action_io.py).

The add-on's modules come through core.blender_modules (without registering the UI).
"""
import contextlib
import os
import sys

from ..blender_modules import addon_module
from .worker import _timed as stage_timer

SHEET_FRAMES, SHEET_COLUMNS = 6, 3      # the contact sheet: 6 frames, 3 a row


def note(job, seed):
    """What the preview burns in: the prompt (or the part texts) and the seed."""
    text = job["prompt"].strip() or "; ".join(f"{k}: {v}" for k, v in job["parts"].items())
    return f'"{text}"  seed {seed}'


@contextlib.contextmanager
def quiet():
    """Blender's C code prints a line per rendered frame on stdout: send it to /dev/null (the
    batch's own progress is on stderr)."""
    sys.stdout.flush()
    saved = os.dup(1)
    null = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(null, 1)
        yield
    finally:
        sys.stdout.flush()
        os.dup2(saved, 1)
        os.close(saved)
        os.close(null)


def preview_take(job, motion, stem, staging, stages, report):
    """Scene, renders and files of one take (one variation) into `staging`."""
    with quiet():
        _preview_take(job, motion, stem, staging, stages, report)


def _preview_take(job, motion, stem, staging, stages, report):
    import bpy
    preview = addon_module("preview")
    outputs = set(job["outputs"])

    def timed(name, fn):
        return stage_timer(stages, name, fn)

    report("body", 0.0)

    def scene():
        preview.new_scene()
        preview.character(motion)
        preview.stage(motion, camera=job["camera"], trajectory=_trajectory(job))
    timed("body", scene)
    if outputs & {"mp4", "png"}:
        preview.setup_render(job["resolution"], motion.fps,
                             note(job, motion.meta.get("seed", job["seed"])))
    if "mp4" in outputs:
        total = motion.num_frames

        def on_frame(scene_, *_):
            report("render", min(1.0, scene_.frame_current / total))
        bpy.app.handlers.render_post.append(on_frame)
        try:
            timed("render", lambda: preview.render_mp4(staging / f"{stem}.mp4"))
        finally:
            bpy.app.handlers.render_post.remove(on_frame)
    if "png" in outputs:
        report("sheet", 0.0)
        frames = staging / f"frames_{stem}"
        frames.mkdir()

        def sheet():
            pngs = preview.render_stills(frames, SHEET_FRAMES)
            preview.contact_sheet(pngs, staging / f"{stem}.png", columns=SHEET_COLUMNS)
        timed("sheet", sheet)
    if outputs & {"blend", "fbx", "glb"}:
        report("export", 0.0)
        timed("export", lambda: _exports(preview, outputs, staging, stem))
    report("done", 1.0)


def _trajectory(job):
    """The path to draw: the job's trajectory (inline or its file), else none."""
    if isinstance(job["trajectory"], dict):
        return job["trajectory"]
    if isinstance(job["trajectory"], str):
        from ..trajectory import load_trajectory
        from .jobs import job_paths
        return load_trajectory(job_paths(job)["trajectory"])
    return None


def _exports(preview, outputs, staging, stem):
    if "blend" in outputs:
        preview.save_blend(staging / f"{stem}.blend")
    if "fbx" in outputs:
        preview.export_fbx(staging / f"{stem}.fbx")
    if "glb" in outputs:
        preview.export_glb(staging / f"{stem}.glb")
