"""Headless previews of a motion (bpy only, no UI): the scene, Workbench frames, an MP4, a
contact sheet and the .blend. Used by `python -m core batch` (its render worker), tools/demo.py
and tools/batch_blender.py.

    preview.new_scene()
    arm, body = preview.character(motion)            # armature + action + skinned mannequin
    preview.stage(motion, camera="follow", trajectory=None)
    preview.setup_render((320, 240), motion.fps, note='"a person waves"  seed 0')
    preview.render_mp4("x.mp4")                      # every frame, H.264 (Blender's FFmpeg)
    pngs = preview.render_stills(folder, 6)         # 6 frames spread over the motion
    preview.contact_sheet(pngs, "sheet.png", columns=3)
    preview.save_blend("x.blend")

Every writer puts the file at the path it is given; callers write into a staging folder and
rename (a half-written file never sits in place of an output).
"""
import math
from pathlib import Path

import bpy
import numpy as np

from . import compat
from .action_io import motion_to_action
from .armature import create_armature
from ..core.batch.jobs import CAMERAS
from ..core.batch.png import to_bytes, write_png
from .body import add_body, material
from .exporters import write_fbx, write_glb

# Camera position relative to the pelvis' smoothed ground track, for a 1.75 m figure that starts
# facing -Y (its front): follow = three-quarter view from the front-right (the demo's), front =
# straight at its face, side = from its left (+X). All of them move with the pelvis.
_CAMERA_OFFSETS = {"follow": (1.2, -5.6, 0.35), "front": (0.0, -5.8, 0.35),
                   "side": (5.8, 0.0, 0.35)}
assert set(_CAMERA_OFFSETS) == set(CAMERAS)
GROUND = ((0.42, 0.44, 0.42, 1.0), (0.30, 0.32, 0.30, 1.0))     # checker squares, 1 m
PATH_COLOUR = (0.95, 0.85, 0.2, 1.0)
SKY = (0.55, 0.61, 0.69)


def new_scene():
    """An empty scene (factory settings, nothing from any user's startup file)."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    bpy.context.preferences.filepaths.save_version = 0       # no .blend1 beside a saved .blend


def character(motion, name="SMPL"):
    """An SMPL armature with the motion's proportions, its action and the mannequin."""
    ctx = bpy.context
    arm = create_armature(ctx, name=name, offsets=motion.offsets)
    arm.data.display_type = 'STICK'
    motion_to_action(arm, motion, name=f"{name}_motion")
    body = add_body(ctx, arm, name=f"{name}_Body")
    scene = ctx.scene
    scene.frame_start, scene.frame_end = 1, motion.num_frames
    return arm, body


def _smoothed_track(root, fps):
    """The pelvis' ground track averaged over a second: the camera glides, it does not bob."""
    k = max(1, int(round(fps / 2)))
    pad = np.pad(root[:, :2], ((k, k), (0, 0)), mode="edge")
    box = np.ones(2 * k + 1) / (2 * k + 1)
    return np.stack([np.convolve(pad[:, i], box, "valid") for i in range(2)], -1)


def _ground(motion):
    """A checker grid of 1 m squares under everything the pelvis covers."""
    import bmesh
    root = motion.root_translation
    lo = np.floor(root[:, :2].min(0)) - 8
    hi = np.ceil(root[:, :2].max(0)) + 8
    nx, ny = (int(v) for v in hi - lo)
    bm = bmesh.new()
    for i in range(nx):
        for j in range(ny):
            x, y = lo[0] + i, lo[1] + j
            vs = [bm.verts.new((x + dx, y + dy, 0.0)) for dx, dy in ((0, 0), (1, 0), (1, 1),
                                                                     (0, 1))]
            bm.faces.new(vs).material_index = (i + j) % 2
    mesh = bpy.data.meshes.new("Ground")
    bm.to_mesh(mesh)
    bm.free()
    for k, colour in enumerate(GROUND):
        mesh.materials.append(material(f"ground_{k}", colour))
    obj = bpy.data.objects.new("Ground", mesh)
    bpy.context.collection.objects.link(obj)
    return obj


def stage(motion, camera="follow", trajectory=None, height=None):
    """Ground grid, a sun, and a camera that follows the pelvis (CAMERAS); the trajectory, if
    given (contract JSON), drawn as a curve on the ground."""
    from mathutils import Vector
    if camera not in CAMERAS:
        raise ValueError(f"camera must be one of {CAMERAS}, got {camera!r}")
    _ground(motion)
    scene = bpy.context.scene
    size = (height or _height(motion)) / 1.75
    target = bpy.data.objects.new("CameraTarget", None)
    scene.collection.objects.link(target)
    track = _smoothed_track(motion.root_translation, motion.fps)
    loc = np.concatenate([track, np.full((len(track), 1), 0.88 * size)], axis=1)
    action = bpy.data.actions.new("CameraTarget")
    compat.write_keys(action, target, "location", "Object Transforms",
                      1.0 + np.arange(len(loc)), loc)
    compat.assign_action(target, action)
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    cam.data.lens = 50.0
    scene.collection.objects.link(cam)
    cam.parent = target
    cam.location = Vector(_CAMERA_OFFSETS[camera]) * size
    cam.rotation_euler = (-Vector(cam.location)).to_track_quat('-Z', 'Y').to_euler()
    scene.camera = cam
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", 'SUN'))
    sun.rotation_euler = (math.radians(40.0), math.radians(20.0), math.radians(-30.0))
    scene.collection.objects.link(sun)
    if trajectory is not None:
        path_curve(trajectory)
    return cam


def _height(motion):
    from ..core.skeleton import HEAD_TOP, JOINT_INDEX, REST_OFFSETS, rest_positions
    scale = (np.linalg.norm(motion.offsets[1:], axis=-1).sum()
             / np.linalg.norm(REST_OFFSETS[1:], axis=-1).sum())
    return float(rest_positions(motion.offsets)[JOINT_INDEX["head"], 2] + HEAD_TOP * scale)


def path_curve(trajectory):
    """The trajectory's points as a thin yellow curve on the ground (what the pelvis followed)."""
    data = bpy.data.curves.new("Path", 'CURVE')
    data.dimensions = '3D'
    data.bevel_depth = 0.02
    spline = data.splines.new('POLY')
    pts = trajectory["points"]
    spline.points.add(len(pts) - 1)
    for p, xy in zip(spline.points, pts):
        p.co = (float(xy[0]), float(xy[1]), 0.01, 1.0)
    obj = bpy.data.objects.new("Path", data)
    obj.data.materials.append(material("path", PATH_COLOUR))
    bpy.context.scene.collection.objects.link(obj)
    return obj


def setup_render(size, fps, note=""):
    """Workbench with material colours and studio light, no anti-aliasing and no shadows
    (each doubles or triples the time per frame at preview sizes: BENCHMARKS.md), a light sky,
    the frame number and `note` burned in."""
    scene = bpy.context.scene
    r = scene.render
    r.engine = 'BLENDER_WORKBENCH'
    r.resolution_x, r.resolution_y = (int(v) for v in size)
    r.resolution_percentage = 100
    r.fps, r.fps_base = _fps_pair(fps)
    scene.display.render_aa = 'OFF'
    shading = scene.display.shading
    shading.light, shading.color_type = 'STUDIO', 'MATERIAL'
    shading.show_shadows = False
    scene.world = scene.world or bpy.data.worlds.new("World")
    scene.world.color = SKY
    r.use_stamp = True
    for flag in ("date", "time", "render_time", "camera", "lens", "scene", "filename",
                 "memory", "hostname", "frame_range", "marker", "sequencer_strip"):
        setattr(r, f"use_stamp_{flag}", False)
    r.use_stamp_frame = True
    r.use_stamp_note = bool(note)
    r.stamp_note_text = note
    r.stamp_font_size = max(10, int(r.resolution_y / 22))
    r.stamp_foreground, r.stamp_background = (1.0, 1.0, 1.0, 1.0), (0.08, 0.08, 0.1, 0.75)


def _fps_pair(fps):
    """Blender's integer fps and fps_base for a float rate (29.97 -> 30 / 1.001)."""
    n = max(1, int(math.ceil(fps - 1e-6)))
    return n, n / float(fps)


def _media(settings, kind):
    """Blender 5.0 picks image or video output first (media_type); 4.x has one format list."""
    if hasattr(settings, "media_type"):
        settings.media_type = kind


def render_mp4(path):
    """Every frame of the scene's range, rendered straight into an H.264 MP4 by Blender's own
    FFmpeg (one pass: a third faster than PNG frames then an encode)."""
    r = bpy.context.scene.render
    _media(r.image_settings, 'VIDEO')
    r.image_settings.file_format = 'FFMPEG'
    r.ffmpeg.format, r.ffmpeg.codec = 'MPEG4', 'H264'
    r.ffmpeg.constant_rate_factor = 'MEDIUM'
    r.ffmpeg.gopsize = max(1, int(round(r.fps / r.fps_base)))
    r.filepath = str(path)
    r.use_file_extension = False
    bpy.ops.render.render(animation=True)
    return Path(path)


def render_stills(folder, count):
    """`count` frames spread evenly from the scene's first frame, as folder/frame_NNNN.png, in
    one animation render (frame_step): one render start instead of one per frame, which at
    preview sizes costs more than the frame itself. Returns the paths."""
    scene = bpy.context.scene
    r = scene.render
    a, b = scene.frame_start, scene.frame_end
    step = max(1, (b - a) // max(1, count - 1))
    frames = list(range(a, b + 1, step))[:count]
    _media(r.image_settings, 'IMAGE')
    r.image_settings.file_format = 'PNG'
    r.image_settings.color_mode = 'RGB'
    r.image_settings.compression = 0           # read back at once: speed over size
    r.filepath = str(Path(folder) / "frame_####")
    r.use_file_extension = True
    scene.frame_step, scene.frame_end = step, frames[-1]
    try:
        bpy.ops.render.render(animation=True)
    finally:
        scene.frame_step, scene.frame_end = 1, b
    return [Path(folder) / f"frame_{f:04d}.png" for f in frames]


def _pixels(path, size=None):
    """An image file's pixels (H, W, 4) floats, top row first; scaled to `size` (w, h)."""
    img = bpy.data.images.load(str(path))
    try:
        if size is not None and tuple(img.size) != tuple(size):
            img.scale(*size)
        w, h = img.size
        px = np.empty(w * h * 4, dtype=np.float32)
        img.pixels.foreach_get(px)
    finally:
        bpy.data.images.remove(img)
    return px.reshape(h, w, 4)[::-1]                    # Blender's rows start at the bottom


def contact_sheet(pngs, path, columns=3):
    """The frames in a grid (row by row, left to right) as one PNG."""
    tiles = [_pixels(p) for p in pngs]
    h, w = tiles[0].shape[:2]
    rows = math.ceil(len(tiles) / columns)
    sheet = np.ones((rows * h, columns * w, 4), dtype=np.float32)
    for i, tile in enumerate(tiles):
        r, c = divmod(i, columns)
        sheet[r * h:(r + 1) * h, c * w:(c + 1) * w] = tile
    write_png(path, to_bytes(sheet))
    return Path(path)


def overview(sheets, path, sheet_rows=2, width=720):
    """The top row of each contact sheet (of `sheet_rows` rows), one under the other, scaled
    to `width` pixels: many motions in one small picture."""
    rows = []
    for p in sheets:
        img = bpy.data.images.load(str(p))
        w, h = img.size
        bpy.data.images.remove(img)
        scale = width / float(w)
        px = _pixels(p, (int(width), max(1, int(round(h * scale)))))
        rows.append(px[:px.shape[0] // sheet_rows])
    write_png(path, to_bytes(np.concatenate(rows)), level=9)     # one picture: size first
    return Path(path)


def save_blend(path):
    """The scene (armature, body, action, camera, light, ground) as a .blend, frame 1 shown."""
    bpy.context.scene.frame_set(1)
    bpy.ops.wm.save_as_mainfile(filepath=str(path), copy=True, compress=True)
    return Path(path)


def _only_character():
    """Select the armature and its body (what FBX / glTF files carry)."""
    for obj in bpy.context.scene.objects:
        obj.select_set(obj.type in ('ARMATURE', 'MESH') and obj.name != "Ground")


def export_fbx(path):
    """Armature + body + action as FBX (addon.exporters: the add-on's Export Motion settings)."""
    _only_character()
    write_fbx(path, ('ARMATURE', 'MESH'))
    return Path(path)


def export_glb(path):
    """Armature + body + action as binary glTF (addon.exporters)."""
    _only_character()
    write_glb(path)
    return Path(path)
