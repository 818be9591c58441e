"""Regenerate Region: chosen body parts over a frame range of any SMPL action on the armature
are generated again from a text; every other F-curve, and every key outside the range, stays
exactly as it was (the result is an edited copy of the action: the original is kept)."""
import bpy
from bpy.props import EnumProperty, IntProperty, StringProperty

from ...core.errors import MotionError
from ...core.generate import Request, generate
from .. import action_io, compat, jobs
from ..armature import smpl_bone_map
from ..properties import PART_ITEMS
from .generate import chosen, model_loader, record_results, scene_fps, tag_action, \
    target_armature


def region_frames(context, op):
    """(first, last) inclusive scene frames of the region: the operator's, else the panel's
    typed range, the preview range or the selected markers."""
    s, scene = context.scene.motion, context.scene
    if op.properties.is_property_set("frame_start") or op.properties.is_property_set("frame_end"):
        return op.frame_start, op.frame_end
    if s.edit_range == 'PREVIEW':
        if not scene.use_preview_range:
            raise MotionError("region: the scene has no preview range (set one, or type the "
                              "frames)")
        return scene.frame_preview_start, scene.frame_preview_end
    if s.edit_range == 'MARKERS':
        marked = sorted(m.frame for m in scene.timeline_markers if m.select)
        if len(marked) < 2:
            raise MotionError("region: select two or more timeline markers (or type the frames)")
        return marked[0], marked[-1]
    return s.edit_frame_start, s.edit_frame_end


class MOTION_OT_edit_region(jobs.BackgroundOperator, bpy.types.Operator):
    """Regenerate the chosen body parts over a frame range; everything else is kept exactly"""
    bl_idname = "motion.edit_region"
    bl_label = "Regenerate Region"
    label = "Regenerate Region"

    parts: EnumProperty(name="Parts", items=PART_ITEMS, options={'ENUM_FLAG'})
    text: StringProperty(name="Text", description="What the parts do over the range")
    frame_start: IntProperty(name="Start", description="First frame (inclusive)")
    frame_end: IntProperty(name="End", description="Last frame (inclusive)")
    armature: StringProperty(name="Armature")
    seed: IntProperty(name="Seed", default=0, min=0)

    def prepare(self, context):
        s = context.scene.motion
        armature = target_armature(context, self)
        ad = armature.animation_data
        action = ad.action if ad is not None else None
        if action is None:
            raise MotionError(f"armature '{armature.name}' has no action to edit")
        parts = sorted(p.lower() for p in chosen(self, "parts", s.edit_parts))
        if not parts:
            raise MotionError("region: no body part chosen")
        text = chosen(self, "text", s.edit_text)
        if not text.strip():
            raise MotionError("region: the text is empty (say what the parts do)")
        first, last = region_frames(context, self)
        lo, hi = (int(round(f)) for f in action.frame_range)
        if not lo <= first <= last <= hi:
            raise MotionError(f"region frames {first}-{last} are outside action "
                              f"'{action.name}' ({lo}-{hi})")
        fps = scene_fps(context.scene)
        base = action_io.action_to_motion(armature, action, lo, hi, fps=fps)
        request = Request(text=text, edit={"base": base, "parts": parts,
                                           "frames": (first - lo, last - lo + 1)},
                          fps=fps, seed=chosen(self, "seed", s.seed), guidance=s.guidance,
                          preset=s.preset.lower(), style=s.style or None)
        request.validated()
        load = model_loader(context)
        names = armature.name, action.name

        def work(progress):
            model = load()
            return generate(request, progress=progress, model=model)[0], model.version

        def finish(context, result):
            motion, version = result
            target, source = bpy.data.objects.get(names[0]), bpy.data.actions.get(names[1])
            if target is None or source is None:
                raise MotionError(f"armature '{names[0]}' or action '{names[1]}' was removed "
                                  "while generating")
            bone_map = smpl_bone_map(target)
            edited = source.copy()
            edited.name = f"{source.name} edit"
            action_io.replace_range(target, edited, motion, parts, first, last, lo, bone_map)
            tag_action(edited, motion, version)
            edited["motion_edit_parts"] = ",".join(parts)
            edited["motion_edit_frames"] = [first, last]
            edited["motion_edit_source"] = source.name
            compat.assign_action(target, edited)
            record_results(context.scene.motion, [edited], target)
            return (f"regenerated {', '.join(parts)} over frames {first}-{last} into "
                    f"'{edited.name}' ('{source.name}' kept)")
        return work, finish


CLASSES = (MOTION_OT_edit_region,)
