"""Generate, Decompose, Reset Part, Cancel (CONTRACT.md section 7).

Generate reads the scene on the main thread (armature, curve, keyed poses, panel settings,
overridden by the operator's keyword arguments) into a core Request, runs core.generate off the
main thread (addon.jobs) and writes one action per variation as one undo step.
"""
import json

import bpy
from bpy.props import EnumProperty, FloatProperty, IntProperty, StringProperty

from ...core.errors import MotionError
from ...core.generate import Request, generate
from ...core.generate.request import MAX_GUIDANCE, MAX_SECONDS, MAX_VARIATIONS, PRESETS
from ...core.skeleton import PARTS
from .. import action_io, compat, curve as curve_io, jobs, preferences
from ..armature import find_smpl_armature, smpl_bone_map
from ..properties import (PART_ITEMS, PRESET_ITEMS, edited_flag, edited_parts, fill_parts,
                          show_decomposition)

ACTION_NAME_CHARS = 48      # Blender names hold 63 bytes; room for the seed suffix


def scene_fps(scene):
    return scene.render.fps / scene.render.fps_base


def chosen(op, name, default):
    """The operator's keyword argument when the caller passed it, else the panel's value."""
    return getattr(op, name) if op.properties.is_property_set(name) else default


def target_armature(context, op):
    """The armature to write to: the `armature` argument, the panel's, or the active SMPL
    armature; MotionError when there is none or it is not SMPL."""
    s = context.scene.motion
    if op.properties.is_property_set("armature"):
        obj = find_smpl_armature(context, op.armature)
    else:
        obj = s.armature or find_smpl_armature(context)
    if obj is None:
        raise MotionError("no armature: pick one in the Character panel or press Create SMPL")
    smpl_bone_map(obj)
    return obj


def model_loader(context):
    """work-side model getter with the preferences' folder and threads (read now, on the main
    thread)."""
    from ...core.generate.sampler import MODEL_DIR, THREADS, get_model
    prefs = preferences.get(context)
    folder = bpy.path.abspath(prefs.model_folder) if prefs and prefs.model_folder else MODEL_DIR
    threads = prefs.threads if prefs else THREADS
    return lambda: get_model(folder, threads)


def action_name(text, parts, seed):
    label = " ".join(text.split()) or "; ".join(parts.values()) or "motion"
    if len(label) > ACTION_NAME_CHARS:
        label = label[:ACTION_NAME_CHARS - 1].rstrip() + "\u2026"
    return f"{label} s{seed}"


def tag_action(action, motion, model_version):
    """The generation parameters, as custom properties (CONTRACT.md section 7)."""
    meta = motion.meta
    action["motion_prompt"] = meta.get("text") or ""
    action["motion_parts"] = json.dumps([p["parts"] for p in meta.get("periods", [])])
    action["motion_seed"] = int(meta["seed"])
    action["motion_model"] = model_version
    action["motion_style"] = meta.get("style") or ""
    action["motion_guidance"] = float(meta.get("guidance") or 0.0)
    action["motion_steps"] = int(meta.get("steps") or 0)
    action.use_fake_user = True           # a variation not playing is kept in the file


def record_results(settings, actions, armature):
    settings.results.clear()
    for a in actions:
        r = settings.results.add()
        r.action, r.armature, r.seed = a, armature, int(a.get("motion_seed", 0))
    settings.results_index = 0


def keyed_poses(context, armature, start, frames):
    """The keyframes constraint from the poses keyed on the armature's action in
    [start, start + frames), or None when it has none there."""
    ad = armature.animation_data
    if ad is None or ad.action is None:
        raise MotionError(f"'Keep my keyed poses': armature '{armature.name}' has no action")
    keyed = [f for f in action_io.body_keyed_frames(armature, ad.action)
             if start <= f < start + frames]
    if not keyed:
        raise MotionError(f"'Keep my keyed poses': no keys on the body between frames {start} "
                          f"and {start + frames - 1}")
    poses = action_io.action_to_motion(armature, ad.action, keyed[0], keyed[-1],
                                       fps=scene_fps(context.scene))
    rows = [f - keyed[0] for f in keyed]
    poses.root_translation, poses.rotations = poses.root_translation[rows], poses.rotations[rows]
    return {"motion": poses, "frames": [f - start for f in keyed]}


class MOTION_OT_generate(jobs.BackgroundOperator, bpy.types.Operator):
    """Generate motion from the prompt and part texts onto the SMPL armature (Esc cancels)"""
    bl_idname = "motion.generate"
    bl_label = "Generate"
    label = "Generate"

    text: StringProperty(name="Text", description="Prompt (default: the panel's)")
    seconds: FloatProperty(name="Seconds", default=6.0, min=0.1, max=MAX_SECONDS)
    seed: IntProperty(name="Seed", default=0, min=0)
    variations: IntProperty(name="Variations", default=1, min=1, max=MAX_VARIATIONS)
    armature: StringProperty(name="Armature", description="Target armature object's name")
    curve: StringProperty(name="Curve", description="Curve object the pelvis follows ('' none)")
    start_frame: IntProperty(name="Start Frame", default=1)
    preset: EnumProperty(name="Preset", items=PRESET_ITEMS, default="QUALITY")
    guidance: FloatProperty(name="Guidance", default=PRESETS["quality"]["guidance"], min=0.0,
                            max=MAX_GUIDANCE)
    style: StringProperty(name="Style")

    def prepare(self, context):
        scene, s = context.scene, context.scene.motion
        armature = target_armature(context, self)
        fps = scene_fps(scene)
        start = chosen(self, "start_frame", scene.frame_start)
        if self.properties.is_property_set("seconds"):
            seconds = self.seconds
        elif s.use_scene_range:
            seconds = (scene.frame_end - scene.frame_start + 1) / fps
        else:
            seconds = s.seconds
        frames = max(2, int(round(seconds * fps)))
        trajectory = None
        if self.properties.is_property_set("curve"):
            if self.curve:
                obj = bpy.data.objects.get(self.curve)
                if obj is None:
                    raise MotionError(f"no object named '{self.curve}'")
                trajectory = curve_io.trajectory(context, obj, armature)
        elif s.use_curve:
            if s.curve is None:
                raise MotionError("'Use Curve' is on but no curve object is picked")
            trajectory = curve_io.trajectory(context, s.curve, armature, s.facing,
                                             s.facing_angle)
        keyframes = keyed_poses(context, armature, start, frames) if s.use_keyframes else None
        text = chosen(self, "text", s.prompt)
        parts = {} if self.properties.is_property_set("text") else edited_parts(s)
        request = Request(text=text, parts=parts, seconds=seconds, fps=fps,
                          seed=chosen(self, "seed", s.seed),
                          variations=chosen(self, "variations", s.variations),
                          trajectory=trajectory, keyframes=keyframes,
                          style=chosen(self, "style", s.style) or None,
                          guidance=chosen(self, "guidance", s.guidance),
                          preset=chosen(self, "preset", s.preset).lower())
        request.validated()                          # bad input fails here, before any work
        load = model_loader(context)
        name = armature.name
        set_range = not s.use_scene_range and not self.properties.is_property_set("seconds")

        def work(progress):
            model = load()
            return generate(request, progress=progress, model=model), model.version

        def finish(context, result):
            motions, version = result
            target = bpy.data.objects.get(name)
            if target is None:
                raise MotionError(f"armature '{name}' was removed while generating")
            bone_map = smpl_bone_map(target)
            actions = []
            for m in motions:
                a = action_io.motion_to_action(target, m, action_name(
                    request.text, request.parts, m.meta["seed"]), start, bone_map)
                tag_action(a, m, version)
                actions.append(a)
            compat.assign_action(target, actions[0])
            record_results(context.scene.motion, actions, target)
            if set_range:
                context.scene.frame_start, context.scene.frame_end = start, start + frames - 1
            return (f"generated {len(actions)} action(s) of {frames} frames on "
                    f"'{target.name}': {actions[0].name}")
        return work, finish


def decomposition_of(context, text, style=None, use_llm=True):
    """core decomposition of `text` (the LLM path only when enabled in the preferences and
    online access is allowed)."""
    url = preferences.llm_url(context) if use_llm else None
    if url:
        from ...core.text.llm import decompose_llm
        return lambda: decompose_llm(text, url, style=style)
    from ...core.text.decompose import decompose
    return lambda: decompose(text, style=style)


class MOTION_OT_decompose(jobs.BackgroundOperator, bpy.types.Operator):
    """Split the prompt into the seven part texts and its periods (edited fields are kept)"""
    bl_idname = "motion.decompose"
    bl_label = "Decompose"
    bl_options = {'REGISTER', 'UNDO'}
    label = "Decompose"

    text: StringProperty(name="Text", description="Prompt (default: the panel's)")

    def prepare(self, context):
        s = context.scene.motion
        text = chosen(self, "text", s.prompt)
        if not text.strip():
            raise MotionError("decompose: the prompt is empty")
        run = decomposition_of(context, text, s.style or None)

        def finish(context, d):
            settings = context.scene.motion
            if self.properties.is_property_set("text"):
                settings.prompt = text
            show_decomposition(settings, d)
            return f"{len(d['periods'])} period(s), from {d.get('source', 'rules')}"
        return (lambda progress: run()), finish


class MOTION_OT_reset_part(bpy.types.Operator):
    """Let this part follow the prompt again (drops your edit of the field)"""
    bl_idname = "motion.reset_part"
    bl_label = "Reset Part"
    bl_options = {'REGISTER', 'UNDO'}

    part: EnumProperty(name="Part", items=PART_ITEMS)

    def execute(self, context):
        s = context.scene.motion
        part = self.part.lower()
        s[edited_flag(part)] = False
        if s.prompt.strip():
            from ...core.text.decompose import decompose
            fill_parts(s, decompose(s.prompt, style=s.style or None)["parts"])
        else:
            fill_parts(s, {p: "" for p in PARTS})
        return {'FINISHED'}


class MOTION_OT_cancel(bpy.types.Operator):
    """Stop the running generation (nothing is written)"""
    bl_idname = "motion.cancel"
    bl_label = "Cancel"

    @classmethod
    def poll(cls, context):
        return jobs.current() is not None

    def execute(self, context):
        jobs.current().cancel()
        return {'FINISHED'}


CLASSES = (MOTION_OT_generate, MOTION_OT_decompose, MOTION_OT_reset_part, MOTION_OT_cancel)
