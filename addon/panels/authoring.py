"""Prompt, Generate, Trajectory, Keyframes and Region Edit: what the generator is asked."""
import json

import bpy

from ...core.skeleton import PARTS
from ..properties import edited_flag, part_field
from .base import MotionSubPanel, settings


class MOTION_PT_prompt(MotionSubPanel, bpy.types.Panel):
    bl_label = "Prompt"
    bl_idname = "MOTION_PT_prompt"

    def draw(self, context):
        s = settings(context)
        layout = self.layout
        layout.prop(s, "prompt", text="")
        row = layout.row(align=True)
        row.prop(s, "style")
        row.operator("motion.decompose", icon='OUTLINER_DATA_ARMATURE')
        col = layout.column(align=True)
        for part in PARTS:
            row = col.row(align=True)
            row.prop(s, part_field(part))
            if getattr(s, edited_flag(part)):
                row.operator("motion.reset_part", text="", icon='LOOP_BACK').part = part.upper()
        periods = json.loads(s.periods) if s.periods else []
        if len(periods) > 1:
            total = sum(p["weight"] for p in periods)
            box = layout.box()
            for i, p in enumerate(periods):
                box.label(text=f"{i + 1}. {p['text']}  ({100 * p['weight'] / total:.0f}%)")


class MOTION_PT_generate(MotionSubPanel, bpy.types.Panel):
    bl_label = "Generate"
    bl_idname = "MOTION_PT_generate"

    def draw(self, context):
        s = settings(context)
        layout = self.layout
        row = layout.row(align=True)
        row.prop(s, "use_scene_range")
        sub = row.row(align=True)
        sub.enabled = not s.use_scene_range
        sub.prop(s, "seconds")
        row = layout.row(align=True)
        row.prop(s, "seed")
        row.prop(s, "variations")
        row = layout.row(align=True)
        row.prop(s, "preset", expand=True)
        layout.prop(s, "guidance")
        from ..jobs import current
        if current() is None:
            layout.operator("motion.generate", icon='PLAY')
        else:
            layout.operator("motion.cancel", icon='CANCEL')


class MOTION_PT_trajectory(MotionSubPanel, bpy.types.Panel):
    bl_label = "Trajectory"
    bl_idname = "MOTION_PT_trajectory"
    bl_options = {'DEFAULT_CLOSED'}

    def draw_header(self, context):
        self.layout.prop(settings(context), "use_curve", text="")

    def draw(self, context):
        s = settings(context)
        col = self.layout.column()
        col.enabled = s.use_curve
        col.prop(s, "curve")
        col.prop(s, "facing")
        if s.facing == 'ANGLE':
            col.prop(s, "facing_angle")


class MOTION_PT_keyframes(MotionSubPanel, bpy.types.Panel):
    bl_label = "Keyframes"
    bl_idname = "MOTION_PT_keyframes"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        s = settings(context)
        self.layout.prop(s, "use_keyframes")
        if not s.use_keyframes:
            return
        arm = s.armature or context.active_object
        ad = getattr(arm, "animation_data", None)
        if arm is None or arm.type != 'ARMATURE' or ad is None or ad.action is None:
            self.layout.label(text="the armature has no action", icon='INFO')
            return
        from ..action_io import body_keyed_frames
        from ..armature import bone_map_for_names
        try:
            bone_map_for_names(arm.data.bones.keys())
        except ValueError as e:
            self.layout.label(text=str(e), icon='ERROR')
            return
        frames = body_keyed_frames(arm, ad.action)
        shown = ", ".join(str(f) for f in frames[:12]) + (" ..." if len(frames) > 12 else "")
        self.layout.label(text=f"{len(frames)} keyed frame(s): {shown}")


class MOTION_PT_region(MotionSubPanel, bpy.types.Panel):
    bl_label = "Region Edit"
    bl_idname = "MOTION_PT_region"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        s = settings(context)
        layout = self.layout
        grid = layout.grid_flow(columns=2, align=True)
        grid.prop(s, "edit_parts")
        layout.prop(s, "edit_range")
        if s.edit_range == 'TYPED':
            row = layout.row(align=True)
            row.prop(s, "edit_frame_start")
            row.prop(s, "edit_frame_end")
        layout.prop(s, "edit_text")
        layout.operator("motion.edit_region", icon='MOD_DATA_TRANSFER')


CLASSES = (MOTION_PT_prompt, MOTION_PT_generate, MOTION_PT_trajectory, MOTION_PT_keyframes,
           MOTION_PT_region)
