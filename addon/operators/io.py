"""Operators under bpy.ops.motion. Each validates everything before it touches the scene, so a
bad input is one error report and {'CANCELLED'} with nothing changed, and success is one undo
step."""
import os

import bpy
from bpy.props import FloatProperty, StringProperty
from bpy_extras.io_utils import ImportHelper

from ...core.errors import MotionError
from ...core.motion import load_npz
from .. import action_io
from ..armature import create_armature, find_smpl_armature, smpl_bone_map


class MOTION_OT_create_armature(bpy.types.Operator):
    """Create an SMPL armature (22 bones named as the contract's joints) in its T-pose"""
    bl_idname = "motion.create_armature"
    bl_label = "Create Armature"
    bl_options = {'REGISTER', 'UNDO'}

    name: StringProperty(name="Name", default="SMPL")
    height: FloatProperty(name="Height", default=1.75, min=0.3, max=3.0, unit='LENGTH')

    def execute(self, context):
        if not self.name.strip():
            self.report({'ERROR'}, "create_armature: name must not be empty")
            return {'CANCELLED'}
        obj = create_armature(context, self.name, self.height)
        context.scene.motion.armature = obj
        self.report({'INFO'}, f"created armature '{obj.name}'")
        return {'FINISHED'}


class _ImportMotion(ImportHelper):
    """What both import operators share: the options, and loading onto the armature."""
    bl_options = {'REGISTER', 'UNDO'}

    armature: StringProperty(name="Armature", default="",
                             description="Target armature; empty: the active SMPL armature, "
                                         "else a new one fitted to the motion's skeleton")
    start_frame: bpy.props.IntProperty(name="Start Frame", default=1)

    def load(self):
        raise NotImplementedError

    def execute(self, context):
        # Everything that can fail runs before the first change to the scene.
        try:
            motion = self.load()
            target = find_smpl_armature(context, self.armature)
            bone_map = smpl_bone_map(target) if target is not None else None
        except MotionError as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        if target is None:
            target = create_armature(context, "SMPL", offsets=motion.offsets)
            bone_map = smpl_bone_map(target)
        name = os.path.basename(self.filepath)
        name = os.path.splitext(name[:-3] if name.endswith(".xz") else name)[0]
        action = action_io.motion_to_action(target, motion, name, self.start_frame, bone_map)
        action["motion_source"] = self.filepath
        scene = context.scene
        fps = round(motion.fps)
        scene.render.fps, scene.render.fps_base = fps, fps / motion.fps
        scene.frame_start = self.start_frame
        scene.frame_end = self.start_frame + motion.num_frames - 1
        self.report({'INFO'}, f"imported {motion.num_frames} frames onto '{target.name}'")
        return {'FINISHED'}


class MOTION_OT_import_motion(_ImportMotion, bpy.types.Operator):
    """Load a motion .npz (smpl22-motion/1) as a new action on the SMPL armature"""
    bl_idname = "motion.import_motion"
    bl_label = "Import Motion"

    filename_ext = ".npz"
    filter_glob: StringProperty(default="*.npz", options={'HIDDEN'})

    def load(self):
        return load_npz(bpy.path.abspath(self.filepath))


class MOTION_OT_import_bvh(_ImportMotion, bpy.types.Operator):
    """Retarget a BVH file of any rig onto the SMPL skeleton and load it as a new action"""
    bl_idname = "motion.import_bvh"
    bl_label = "Import BVH (retarget)"

    filename_ext = ".bvh"
    filter_glob: StringProperty(default="*.bvh;*.bvh.xz", options={'HIDDEN'})
    mapping: StringProperty(name="Joint Map", default="",
                            description="Preset (bandai, mixamo, cmu, smpl) or a JSON map "
                                        "file; empty: auto (a preset whose names all match, "
                                        "else by names and structure)")

    def load(self):
        from ...core.retarget import retarget_bvh
        mapping = self.mapping.strip() or None
        if mapping and mapping.lower().endswith(".json"):
            mapping = bpy.path.abspath(mapping)
        return retarget_bvh(bpy.path.abspath(self.filepath), mapping=mapping)


CLASSES = (MOTION_OT_create_armature, MOTION_OT_import_motion, MOTION_OT_import_bvh)
