"""Results: play a generated variation, push it to the NLA, describe the active action."""
import bpy
from bpy.props import IntProperty

from ...core.errors import MotionError
from .. import action_io, compat
from .generate import scene_fps, target_armature


def _result_action(context, index):
    s = context.scene.motion
    if not 0 <= index < len(s.results) or s.results[index].action is None:
        raise MotionError(f"no result {index} (the list has {len(s.results)})")
    return s.results[index].action


class _ResultOperator:
    bl_options = {'REGISTER', 'UNDO'}
    index: IntProperty(name="Index", default=-1, description="Result index (-1: the selected)")

    def execute(self, context):
        s = context.scene.motion
        index = self.index if self.index >= 0 else s.results_index
        try:
            armature = target_armature(context, self)
            action = _result_action(context, index)
        except MotionError as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        self.report({'INFO'}, self.apply(context, armature, action))
        return {'FINISHED'}


class MOTION_OT_assign_result(_ResultOperator, bpy.types.Operator):
    """Play this variation on the armature"""
    bl_idname = "motion.assign_result"
    bl_label = "Assign"
    armature: bpy.props.StringProperty(name="Armature")

    def apply(self, context, armature, action):
        compat.assign_action(armature, action)
        return f"'{armature.name}' plays '{action.name}'"


class MOTION_OT_push_to_nla(_ResultOperator, bpy.types.Operator):
    """Put this variation on a new NLA track of the armature"""
    bl_idname = "motion.push_to_nla"
    bl_label = "Push to NLA"
    armature: bpy.props.StringProperty(name="Armature")

    def apply(self, context, armature, action):
        strip = compat.push_to_nla(armature, action, action.frame_range[0])
        return f"'{action.name}' pushed to a new NLA track of '{armature.name}' at frame "\
               f"{strip.frame_start:g}"


class MOTION_OT_describe(bpy.types.Operator):
    """Describe what each body part does in the armature's active action (parts and periods)"""
    bl_idname = "motion.describe"
    bl_label = "Describe"
    bl_options = {'REGISTER'}

    armature: bpy.props.StringProperty(name="Armature")

    def execute(self, context):
        from ...core.text.describe import describe, description_lines
        try:
            armature = target_armature(context, self)
            motion = action_io.action_to_motion(armature, fps=scene_fps(context.scene))
            lines = description_lines(describe(motion))
        except MotionError as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        context.scene.motion.description = "\n".join(lines)
        self.report({'INFO'}, lines[0])
        return {'FINISHED'}


CLASSES = (MOTION_OT_assign_result, MOTION_OT_push_to_nla, MOTION_OT_describe)
