"""Your Rig: apply the SMPL action to your own armature, retarget an armature onto SMPL,
export, and the joint mapping of the last apply (correct it with a JSON map)."""
import bpy

from ..operators.rig import mapping_rows
from .base import MotionSubPanel


class MOTION_PT_rig(MotionSubPanel, bpy.types.Panel):
    bl_label = "Your Rig"
    bl_idname = "MOTION_PT_rig"
    bl_options = {'DEFAULT_CLOSED'}

    def draw(self, context):
        layout = self.layout
        s = getattr(context.scene, "motion_rig", None)
        if s is None:
            return
        layout.prop(s, "target")
        layout.prop(s, "mapping")
        layout.prop(s, "controls")
        layout.prop(s, "pin_feet")
        layout.operator("motion.apply_to_rig", icon='ARMATURE_DATA')
        layout.operator("motion.retarget_armature", icon='IMPORT')
        layout.operator("motion.export_motion", icon='EXPORT')
        rows = mapping_rows(s.target)
        if rows:
            box = layout.box()
            box.label(text="Mapping (SMPL joint: bone)")
            col = box.column(align=True)
            for joint, bone in rows:
                col.label(text=f"{joint}: {bone or '(interpolated)'}")


CLASSES = (MOTION_PT_rig,)
