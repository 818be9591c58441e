"""The main panel and Character: the target armature (pick or create) and its height."""
import bpy

from .base import MotionPanel, MotionSubPanel, settings


class MOTION_PT_main(MotionPanel, bpy.types.Panel):
    bl_label = "Text to Motion"
    bl_idname = "MOTION_PT_main"

    def draw(self, context):
        from ..jobs import current
        job = current()
        if job is None:
            self.layout.label(text="Type what the character does, then Generate")
            return
        row = self.layout.row(align=True)
        row.progress(factor=job.fraction, text=f"{job.label}: {job.message}")
        row.operator("motion.cancel", text="", icon='CANCEL')


class MOTION_PT_character(MotionSubPanel, bpy.types.Panel):
    bl_label = "Character"
    bl_idname = "MOTION_PT_character"

    def draw(self, context):
        s = settings(context)
        col = self.layout.column(align=True)
        col.prop(s, "armature")
        row = col.row(align=True)
        row.prop(s, "height")
        op = row.operator("motion.create_armature", text="Create SMPL", icon='ARMATURE_DATA')
        op.height = s.height
        col.operator("motion.add_body", icon='OUTLINER_OB_MESH')
        row = col.row(align=True)
        row.operator("motion.import_motion", icon='IMPORT')
        row.operator("motion.import_bvh", icon='IMPORT')


CLASSES = (MOTION_PT_main, MOTION_PT_character)
