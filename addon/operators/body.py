"""Add Body: the procedural skinned mannequin (addon/body.py) on an SMPL armature."""
import bpy

from ...core.errors import MotionError
from ..armature import find_smpl_armature
from ..body import add_body


class MOTION_OT_add_body(bpy.types.Operator):
    """Add a skinned mannequin (left blue, right orange) that follows the SMPL armature"""
    bl_idname = "motion.add_body"
    bl_label = "Add Body"
    bl_options = {'REGISTER', 'UNDO'}

    armature: bpy.props.StringProperty(name="Armature", default="",
                                       description="SMPL armature (default: the active one)")

    def execute(self, context):
        try:
            arm = find_smpl_armature(context, self.armature)
            if arm is None:
                raise MotionError("select an SMPL armature (or name one) to add a body to")
        except MotionError as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        body = add_body(context, arm, name=f"{arm.name}_Body")
        self.report({'INFO'}, f"added {body.name} ({len(body.data.vertices)} vertices) to "
                              f"{arm.name}")
        return {'FINISHED'}


CLASSES = (MOTION_OT_add_body,)
