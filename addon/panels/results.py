"""Results: the generated actions (click to play, push to NLA) and Describe."""
import bpy

from .base import MotionSubPanel, settings


class MOTION_UL_results(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_prop, index=0):
        if item.action is None:
            layout.label(text="(removed)", icon='ERROR')
            return
        layout.label(text=item.action.name, icon='ACTION')


class MOTION_PT_results(MotionSubPanel, bpy.types.Panel):
    bl_label = "Results"
    bl_idname = "MOTION_PT_results"

    def draw(self, context):
        s = settings(context)
        layout = self.layout
        layout.template_list("MOTION_UL_results", "", s, "results", s, "results_index", rows=3)
        row = layout.row(align=True)
        row.operator("motion.assign_result", icon='PLAY')
        row.operator("motion.push_to_nla", icon='NLA_PUSHDOWN')
        layout.operator("motion.describe", icon='TEXT')
        if s.description:
            box = layout.box()
            for line in s.description.splitlines():
                box.label(text=line)


CLASSES = (MOTION_UL_results, MOTION_PT_results)
