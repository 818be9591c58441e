"""The one panel base class: every panel of the add-on lives in the 3D View's N-panel "Motion"
tab; sub-panels hang under the main panel and can be collapsed."""


class MotionPanel:
    bl_space_type = 'VIEW_3D'
    bl_region_type = 'UI'
    bl_category = "Motion"


class MotionSubPanel(MotionPanel):
    bl_parent_id = "MOTION_PT_main"


def settings(context):
    """The scene's shared settings (addon.properties.MotionSettings)."""
    return context.scene.motion
