"""`python -m core export IN.npz --out OUT.{npz,bvh,fbx,glb} [--rig RIG.fbx|RIG.glb]`.

.npz and .bvh need numpy only. .fbx and .glb go through Blender's own exporters, so they need
Blender's Python (`bpy`, imported only here, only for them): the SMPL armature with the motion,
or with --rig the user's rig (imported by Blender's FBX / glTF importer) with the motion applied
to it (auto joint mapping, or --map).
"""
import os
from pathlib import Path

from .errors import MotionError

KINDS = (".npz", ".bvh", ".fbx", ".glb")
RIG_KINDS = (".fbx", ".glb", ".gltf")


def cli_arguments(parser):
    parser.add_argument("input", metavar="IN.npz", help="contract motion file")
    parser.add_argument("--out", required=True, metavar="OUT",
                        help="file to write: .npz, .bvh, .fbx or .glb (the last two need bpy)")
    parser.add_argument("--rig", default=None, metavar="RIG.fbx|RIG.glb",
                        help="your character: the motion is applied to it and it is exported "
                             "(.fbx / .glb output only)")
    parser.add_argument("--map", default="auto", metavar="auto|PRESET|MAP.json",
                        help="joint map for --rig (default: auto)")


def _bpy():
    try:
        import bpy
    except ImportError:
        raise MotionError("writing .fbx / .glb needs Blender's Python (bpy): run this with "
                          "Blender's python or a Python that has `pip install bpy`") from None
    return bpy


def export_blender(motion, out, rig=None, mapping="auto"):
    """Write .fbx / .glb of the SMPL armature playing `motion`, or of `rig` (a .fbx / .glb
    file) with the motion applied. Written beside `out` first, then renamed onto it."""
    bpy = _bpy()
    from .blender_modules import addon_module
    armature, action_io = addon_module("armature"), addon_module("action_io")
    rig_io, ops = addon_module("rig"), addon_module("operators.rig")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    context = bpy.context
    scene = context.scene
    scene.render.fps, scene.render.fps_base = round(motion.fps), round(motion.fps) / motion.fps
    smpl = armature.create_armature(context, "SMPL", offsets=motion.offsets)
    action_io.motion_to_action(smpl, motion, Path(out).stem, 1)
    scene.frame_start, scene.frame_end = 1, motion.num_frames
    target = smpl
    if rig is not None:
        before = set(bpy.data.objects)
        try:
            if rig.lower().endswith(".fbx"):
                bpy.ops.import_scene.fbx(filepath=rig, anim_offset=0.0)
            else:
                bpy.ops.import_scene.gltf(filepath=rig)
        except RuntimeError as e:
            raise MotionError(f"{rig}: cannot import ({str(e).strip()})") from None
        arms = [o for o in bpy.data.objects if o not in before and o.type == 'ARMATURE']
        if not arms:
            raise MotionError(f"{rig}: no armature in the file")
        target = arms[0]
        rig_io.apply_to_rig(smpl, target, mapping)
    suffix = Path(out).suffix
    tmp = str(Path(out).with_name(Path(out).stem + ".tmp" + suffix))
    try:
        ops.export_armature(context, target, tmp)
        os.replace(tmp, out)
    finally:
        if os.path.exists(tmp):
            os.remove(tmp)


def cli_run(args):
    from .bvh import write_bvh
    from .motion import load_npz, save_npz
    out = args.out
    kind = Path(out).suffix.lower()
    if kind not in KINDS:
        raise MotionError(f"{out}: export writes {', '.join(KINDS)}")
    if not os.path.isdir(os.path.dirname(os.path.abspath(out))):
        raise MotionError(f"{out}: folder does not exist")
    if args.rig is not None:
        if kind not in (".fbx", ".glb"):
            raise MotionError(f"{out}: --rig exports the rig itself: write .fbx or .glb")
        if Path(args.rig).suffix.lower() not in RIG_KINDS or not os.path.exists(args.rig):
            raise MotionError(f"{args.rig}: not found or not a .fbx / .glb / .gltf file")
    motion = load_npz(args.input)
    if kind == ".npz":
        save_npz(motion, out)
    elif kind == ".bvh":
        write_bvh(motion, out)
    else:
        export_blender(motion, out, args.rig, args.map)
    print(f"wrote {out}: {motion.num_frames} frames at {motion.fps:g} fps"
          + (f" on {Path(args.rig).name}" if args.rig else ""))
    return 0
