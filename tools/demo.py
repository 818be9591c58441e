"""`make demo`: a real motion-capture clip, retargeted to SMPL, on the extension's armature.

    python tools/demo.py [--data DIR] [--clip FILE.bvh.xz] [--out out/demo] [--frames 4]

Retargets the clip (core.retarget), loads it with the extension's own operators
(motion.create_armature, motion.import_motion) in a fresh bpy scene, skins the bones with a
simple body (one tapered cylinder per bone, rigidly weighted) so Workbench can render it, adds a
ground plane, camera and light, renders a few frames headless to PNG plus a 2x2 contact sheet,
and saves the scene as demo.blend. Prints where the files are.
"""
import argparse
import math
import sys
from pathlib import Path

import numpy as np

from extension_loader import load_extension     # tools/ is this script's folder

DEFAULT_CLIP = ("Bandai-Namco-Research-Motiondataset-2/data/"
                "dataset-2_wave-right-hand_normal_001.bvh.xz")

# Body radius (metres) per bone; unlisted bones are thin.
RADII = {"pelvis": 0.11, "spine1": 0.12, "spine2": 0.13, "spine3": 0.13, "neck": 0.05,
         "hip": 0.075, "knee": 0.055, "ankle": 0.04, "foot": 0.035, "collar": 0.05,
         "shoulder": 0.045, "elbow": 0.038, "wrist": 0.03}
# Workbench colours: the character's left blue, right orange, centre grey (side checks by eye).
COLOURS = {"left": (0.25, 0.45, 0.9, 1.0), "right": (0.95, 0.5, 0.15, 1.0),
           "centre": (0.75, 0.75, 0.72, 1.0), "ground": (0.35, 0.37, 0.35, 1.0)}


def _side(bone):
    return bone.split("_")[0] if bone.startswith(("left_", "right_")) else "centre"


def _material(bpy, name, colour):
    mat = bpy.data.materials.new(name)
    mat.diffuse_color = colour
    return mat


def body_mesh(bpy, armature):
    """One mesh skinned rigidly to the armature: a cylinder along each bone, a ball for the head."""
    import bmesh
    from mathutils import Matrix
    sides = ("centre", "left", "right")
    mesh = bpy.data.meshes.new("Body")
    obj = bpy.data.objects.new("Body", mesh)
    bpy.context.collection.objects.link(obj)
    for s in sides:
        mesh.materials.append(_material(bpy, f"body_{s}", COLOURS[s]))
    bm = bmesh.new()
    deform = bm.verts.layers.deform.verify()
    for index, bone in enumerate(armature.data.bones):
        group = obj.vertex_groups.new(name=bone.name)
        key = bone.name.split("_")[-1]
        radius = RADII.get(bone.name, RADII.get(key, 0.03))
        before = set(bm.verts)
        if bone.name == "head":
            bmesh.ops.create_uvsphere(bm, u_segments=16, v_segments=10, radius=0.1,
                                             matrix=Matrix.Translation((0, 0.09, 0)))
        else:
            # create_cone makes a cylinder along Z centred at 0; turn it onto the bone's +Y.
            # The pelvis piece reaches down past the hip joints so the body has no gap.
            back = 0.1 if bone.name == "pelvis" else 0.0
            depth = bone.length + back
            place = (Matrix.Translation((0, depth / 2 - back, 0)) @
                     Matrix.Rotation(-math.pi / 2, 4, 'X'))
            bmesh.ops.create_cone(bm, cap_ends=True, segments=12, radius1=radius,
                                  radius2=radius * 0.8, depth=depth, matrix=place)
        verts = [v for v in bm.verts if v not in before]
        bmesh.ops.transform(bm, matrix=bone.matrix_local, verts=verts)
        for v in verts:
            v[deform][group.index] = 1.0
        for f in {f for v in verts for f in v.link_faces}:
            f.material_index = sides.index(_side(bone.name))
            f.smooth = True
    bm.to_mesh(mesh)
    bm.free()
    obj.parent = armature
    mod = obj.modifiers.new("Armature", 'ARMATURE')
    mod.object = armature
    return obj


def stage(bpy, centre):
    """Ground plane, a camera facing the character's front (it faces -Y), a sun."""
    bpy.ops.mesh.primitive_plane_add(size=12.0, location=(centre[0], centre[1], 0.0))
    ground = bpy.context.active_object
    ground.name = "Ground"
    ground.data.materials.append(_material(bpy, "ground", COLOURS["ground"]))
    cam_data = bpy.data.cameras.new("Camera")
    cam_data.lens = 50.0
    cam = bpy.data.objects.new("Camera", cam_data)
    bpy.context.collection.objects.link(cam)
    from mathutils import Vector
    target = Vector((centre[0], centre[1], 0.88))
    cam.location = target + Vector((1.0, -4.6, 0.3))
    cam.rotation_euler = (target - cam.location).to_track_quat('-Z', 'Y').to_euler()
    bpy.context.scene.camera = cam
    sun = bpy.data.objects.new("Sun", bpy.data.lights.new("Sun", 'SUN'))
    sun.rotation_euler = (math.radians(40.0), math.radians(20.0), math.radians(-30.0))
    bpy.context.collection.objects.link(sun)


def render_frames(bpy, frames, out, size):
    scene = bpy.context.scene
    scene.render.engine = 'BLENDER_WORKBENCH'
    scene.render.resolution_x, scene.render.resolution_y = size
    scene.render.resolution_percentage = 100
    scene.render.image_settings.file_format = 'PNG'
    shading = scene.display.shading
    shading.light, shading.color_type = 'STUDIO', 'MATERIAL'
    shading.show_shadows = True
    scene.render.use_stamp = True
    for flag in ("date", "time", "render_time", "camera", "lens", "scene", "filename",
                 "memory", "hostname", "frame_range"):
        setattr(scene.render, f"use_stamp_{flag}", False)
    scene.render.use_stamp_frame = True
    paths = []
    for f in frames:
        scene.frame_set(f)
        scene.render.filepath = str(out / f"frame_{f:04d}.png")
        bpy.ops.render.render(write_still=True)
        paths.append(out / f"frame_{f:04d}.png")
    return paths


def contact_sheet(bpy, paths, out, size):
    """The rendered frames side by side, 2 columns, as one PNG."""
    w, h = size
    cols = 2
    rows = math.ceil(len(paths) / cols)
    sheet = np.ones((rows * h, cols * w, 4), dtype=np.float32)
    for i, p in enumerate(paths):
        img = bpy.data.images.load(str(p))
        px = np.empty(w * h * 4, dtype=np.float32)
        img.pixels.foreach_get(px)
        r, c = divmod(i, cols)
        # Blender images start at the bottom row: row 0 of the sheet is the bottom.
        sheet[(rows - 1 - r) * h:(rows - r) * h, c * w:(c + 1) * w] = px.reshape(h, w, 4)
        bpy.data.images.remove(img)
    img = bpy.data.images.new("contact_sheet", cols * w, rows * h, alpha=True)
    img.pixels.foreach_set(sheet.ravel())
    img.filepath_raw = str(out / "contact_sheet.png")
    img.file_format = 'PNG'
    img.save()
    bpy.data.images.remove(img)
    return out / "contact_sheet.png"


def main(argv=None):
    ext = load_extension()          # the add-on and its core as Blender imports them (no bpy yet)
    from text2motion.core.paths import DEFAULT_DATA, REPO_ROOT
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=str(DEFAULT_DATA), help="Bandai dataset folder")
    ap.add_argument("--clip", default=DEFAULT_CLIP,
                    help="BVH (.bvh or .bvh.xz), relative to --data")
    ap.add_argument("--out", default=str(REPO_ROOT / "out" / "demo"), help="output folder")
    ap.add_argument("--frames", type=int, default=4, help="frames to render (spread over the clip)")
    ap.add_argument("--size", default="640x480", help="render size WxH")
    args = ap.parse_args(argv)
    out = Path(args.out).resolve()
    clip = Path(args.data) / args.clip
    size = tuple(int(v) for v in args.size.lower().split("x"))

    import bpy
    bpy.ops.wm.read_factory_settings(use_empty=True)
    from text2motion.core.errors import MotionError
    from text2motion.core.motion import save_npz
    from text2motion.core.retarget import retarget_bvh
    try:
        motion = retarget_bvh(str(clip))
    except (MotionError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    out.mkdir(parents=True, exist_ok=True)
    npz = out / (clip.name.split(".")[0] + ".npz")
    save_npz(motion, npz)

    ext.register()
    try:
        bpy.ops.motion.create_armature(name="SMPL", height=1.75)
        bpy.ops.motion.import_motion(filepath=str(npz))
        armature = bpy.data.objects["SMPL"]
        armature.data.display_type = 'STICK'
        body_mesh(bpy, armature)
        stage(bpy, np.mean(motion.root_translation, axis=0))
        T = motion.num_frames
        frames = [1 + int(round(x)) for x in np.linspace(0.1, 0.9, args.frames) * (T - 1)]
        paths = render_frames(bpy, frames, out, size)
        sheet = contact_sheet(bpy, paths, out, size)
        bpy.context.scene.frame_set(frames[0])
        blend = out / "demo.blend"
        bpy.context.preferences.filepaths.save_version = 0     # no demo.blend1 beside it
        bpy.ops.wm.save_as_mainfile(filepath=str(blend))
    finally:
        ext.unregister()
    print(f"clip:          {clip} ({T} frames, {motion.fps:g} fps)")
    print(f"motion:        {npz}")
    print(f"frames:        {', '.join(str(p) for p in paths)}")
    print(f"contact sheet: {sheet}")
    print(f"blend:         {blend}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
