"""Motion between the SMPL armature and the user's own rigs (CONTRACT.md section 7):
apply_to_rig (SMPL action -> any humanoid armature), retarget_armature (any animated armature
-> SMPL), export_motion (.npz / .bvh / .fbx / .glb). Each validates before it changes the
scene: a bad input is one error report and {'CANCELLED'}; success is one undo step."""
import json
import os

import bpy
from bpy.props import BoolProperty, EnumProperty, PointerProperty, StringProperty

from ...core.errors import MotionError
from .. import action_io, rig as rig_io
from ..armature import create_armature, find_smpl_armature, smpl_bone_map
from ..exporters import write_fbx, write_glb

EXPORT_KINDS = (".npz", ".bvh", ".fbx", ".glb")


def _is_armature(self, obj):
    return obj.type == 'ARMATURE'


CONTROL_ITEMS = (
    ('AUTO', "Auto", "A generated Rigify rig: its FK controls; any other armature: its bones"),
    ('BONES', "Bones", "The mapped bones themselves, whatever the rig"),
    ('FK', "Rigify FK Controls", "A generated Rigify rig's FK controls and torso, the IK/FK "
                                 "switches keyed to FK"),
    ('DEF', "Rigify Deform Bones", "A generated Rigify rig's DEF bones, their constraints "
                                   "keyed off (for export of the deform skeleton)"))
PIN_DESCRIPTION = ("Keep the rig's feet planted where the SMPL feet touch the ground "
                   "(two-bone IK on the leg)")


class MOTION_PG_rig(bpy.types.PropertyGroup):
    """Settings of the Your Rig panel (scene.motion_rig)."""
    target: PointerProperty(name="Target", type=bpy.types.Object, poll=_is_armature,
                            description="Your armature: the SMPL action is applied to it")
    mapping: StringProperty(name="Joint Map", default="auto",
                            description="auto, a preset (mixamo, cmu, bandai, smpl) or a JSON "
                                        "map file {smpl_joint: bone}")
    controls: EnumProperty(name="Keys", items=CONTROL_ITEMS, default='AUTO',
                           description="Which bones get the keys")
    pin_feet: BoolProperty(name="Pin Feet", default=False, description=PIN_DESCRIPTION)

    @classmethod
    def register(cls):
        bpy.types.Scene.motion_rig = PointerProperty(type=cls)

    @classmethod
    def unregister(cls):
        del bpy.types.Scene.motion_rig


def _settings(context):
    return getattr(context.scene, "motion_rig", None)


def _object(name, what):
    obj = bpy.data.objects.get(name)
    if obj is None:
        raise MotionError(f"{what}: no object named '{name}'")
    if obj.type != 'ARMATURE':
        raise MotionError(f"{what}: '{name}' is not an armature")
    return obj


def _smpl_source(context, name):
    """The SMPL armature with an action: named, else the active one."""
    obj = find_smpl_armature(context, name) if name else find_smpl_armature(context)
    if obj is None:
        raise MotionError("no SMPL armature: name one in source= or make it active")
    if not (obj.animation_data and obj.animation_data.action):
        raise MotionError(f"armature '{obj.name}' has no action to apply")
    return obj


class MOTION_OT_apply_to_rig(bpy.types.Operator):
    """Apply the SMPL armature's action to your own armature (auto joint mapping, world-space
    retargeting from each rig's rest, root scaled by leg length, toes on the floor)"""
    bl_idname = "motion.apply_to_rig"
    bl_label = "Apply to Rig"
    bl_options = {'REGISTER', 'UNDO'}

    source: StringProperty(name="Source", default="", description="SMPL armature; empty: "
                                                                    "the active one")
    target: StringProperty(name="Target", default="", description="your armature; empty: "
                                                                    "the panel's")
    mapping: StringProperty(name="Joint Map", default="auto")
    controls: EnumProperty(name="Keys", items=CONTROL_ITEMS, default='AUTO')
    pin_feet: BoolProperty(name="Pin Feet", default=False, description=PIN_DESCRIPTION)

    def _setting(self, s, prop):
        """The operator's value where the call sets it, else the panel's."""
        return getattr(self if self.properties.is_property_set(prop) or s is None else s, prop)

    def execute(self, context):
        s = _settings(context)
        try:
            if self.target:
                target = _object(self.target, "target")
            elif s is not None and s.target is not None:
                target = s.target
            else:
                raise MotionError("no target armature: pick one in the Your Rig panel")
            source = _smpl_source(context, self.source)
            if target == source:
                raise MotionError("target is the SMPL source armature itself")
            action, pose = rig_io.apply_to_rig(
                source, target, self._setting(s, "mapping"),
                controls=self._setting(s, "controls"), pin_feet=self._setting(s, "pin_feet"))
        except MotionError as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        mapped = sum(v is not None for v in pose.mapping.values())
        self.report({'INFO'}, f"applied '{action.name}' to '{target.name}' ({mapped} of 22 "
                              f"joints mapped, the rest interpolated)")
        return {'FINISHED'}


class MOTION_OT_retarget_armature(bpy.types.Operator):
    """Retarget any animated armature in the scene (imported FBX, glTF, BVH or keyed by hand)
    onto a new SMPL armature"""
    bl_idname = "motion.retarget_armature"
    bl_label = "Retarget Armature to SMPL"
    bl_options = {'REGISTER', 'UNDO'}

    source: StringProperty(name="Source", default="", description="armature; empty: active")
    mapping: StringProperty(name="Joint Map", default="auto")
    name: StringProperty(name="SMPL Name", default="SMPL")

    def execute(self, context):
        try:
            obj = _object(self.source, "source") if self.source else context.active_object
            if obj is None or obj.type != 'ARMATURE':
                raise MotionError("no source armature: name one in source= or make it active")
            motion = rig_io.armature_to_motion(obj, self.mapping)
        except MotionError as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        smpl = create_armature(context, self.name or "SMPL")
        action = action_io.motion_to_action(smpl, motion, f"{obj.name}_smpl",
                                            context.scene.frame_start)
        action["motion_source"] = obj.name
        action["motion_mapping"] = motion.meta.get("mapping", "")
        self.report({'INFO'}, f"retargeted '{obj.name}' onto '{smpl.name}' "
                              f"({motion.num_frames} frames, mapping {motion.meta['mapping']})")
        return {'FINISHED'}


def _select_only(context, obj):
    state = [(o, o.select_get()) for o in context.view_layer.objects]
    for o, _ in state:
        o.select_set(False)
    obj.select_set(True)
    active = context.view_layer.objects.active
    context.view_layer.objects.active = obj
    return state, active


def export_armature(context, obj, path):
    """Write obj's motion: .npz / .bvh as SMPL (a non-SMPL rig is retargeted first), .fbx /
    .glb of the armature itself through Blender's exporters."""
    ext = os.path.splitext(path)[1].lower()
    if ext in (".npz", ".bvh"):
        try:
            motion = action_io.action_to_motion(obj, bone_map=smpl_bone_map(obj))
        except MotionError:
            motion = rig_io.armature_to_motion(obj)
        if ext == ".npz":
            from ...core.motion import save_npz
            save_npz(motion, path)
        else:
            from ...core.bvh import write_bvh
            write_bvh(motion, path)
        return
    state, active = _select_only(context, obj)
    try:
        if ext == ".fbx":
            write_fbx(path)
        else:
            write_glb(path)
    finally:
        for o, sel in state:
            o.select_set(sel)
        context.view_layer.objects.active = active


class MOTION_OT_export_motion(bpy.types.Operator):
    """Export the motion of the SMPL armature or of your rig: .npz, .bvh (SMPL joints), .fbx,
    .glb (the armature itself, through Blender's exporters)"""
    bl_idname = "motion.export_motion"
    bl_label = "Export Motion"

    filepath: StringProperty(name="File", subtype='FILE_PATH', default="")
    armature: StringProperty(name="Armature", default="", description="empty: the active")

    def invoke(self, context, event):
        context.window_manager.fileselect_add(self)
        return {'RUNNING_MODAL'}

    def execute(self, context):
        path = bpy.path.abspath(self.filepath)
        try:
            ext = os.path.splitext(path)[1].lower()
            if ext not in EXPORT_KINDS:
                raise MotionError(f"{self.filepath or '(no file)'}: export writes "
                                  f"{', '.join(EXPORT_KINDS)}")
            obj = _object(self.armature, "armature") if self.armature else context.active_object
            if obj is None or obj.type != 'ARMATURE':
                raise MotionError("no armature to export: name one or make it active")
            if not (obj.animation_data and obj.animation_data.action):
                raise MotionError(f"armature '{obj.name}' has no action to export")
            if not os.path.isdir(os.path.dirname(path) or "."):
                raise MotionError(f"{self.filepath}: folder does not exist")
            export_armature(context, obj, path)
        except MotionError as e:
            self.report({'ERROR'}, str(e))
            return {'CANCELLED'}
        self.report({'INFO'}, f"wrote {path}")
        return {'FINISHED'}


def mapping_rows(obj):
    """(smpl joint, bone or '-') of the last mapping applied to obj's action, for the panel."""
    action = obj.animation_data.action if obj and obj.animation_data else None
    text = action.get("motion_mapping") if action else None
    try:
        return sorted(json.loads(text).items()) if text else []
    except (TypeError, ValueError):
        return []


CLASSES = (MOTION_PG_rig, MOTION_OT_apply_to_rig, MOTION_OT_retarget_armature,
           MOTION_OT_export_motion)
