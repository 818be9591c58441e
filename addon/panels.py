"""The N-panel "Motion" tab (minimal for now: the full panels come with generation)."""
import bpy


class MOTION_PT_main(bpy.types.Panel):
    bl_label = "Text to Motion"
    bl_idname = "MOTION_PT_main"
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Motion"

    def draw(self, context):
        col = self.layout.column(align=True)
        col.operator("motion.create_armature", icon='ARMATURE_DATA')
        col.operator("motion.import_motion", icon='IMPORT')
        col.operator("motion.import_bvh", icon='IMPORT')


CLASSES = (MOTION_PT_main,)
