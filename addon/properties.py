"""The add-on's state: one PropertyGroup on the Scene (`scene.motion`), shared by panels and
operators (operators' keyword arguments override it when a script passes them).

The seven part fields are filled by Decompose; a field the user types into is marked edited and
kept when the global text changes, until its reset button clears the mark. Only edited fields
are sent to the generator as part overrides: the others follow the decomposition, period by
period.
"""
import json

import bpy
from bpy.props import (BoolProperty, CollectionProperty, EnumProperty, FloatProperty,
                       IntProperty, PointerProperty, StringProperty)

from ..core.generate.request import MAX_GUIDANCE, MAX_SECONDS, MAX_VARIATIONS, PRESETS
from ..core.skeleton import PARTS

# Blender enum items of the body parts: identifiers are the parts in capitals (LEFT_ARM).
PART_ITEMS = [(p.upper(), p.replace("_", " ").title(), f"the {p.replace('_', ' ')}")
              for p in PARTS]
PRESET_ITEMS = [(k.upper(), k.title(), f"{v['steps']} sampler steps")
                for k, v in PRESETS.items()]
FACING_ITEMS = [("PATH", "Along Path",
                 "face along the curve's tangent (a backward or sideways gait: turned from it)"),
                ("FIXED", "Fixed", "keep the first segment's direction; strafe along the rest"),
                ("ANGLE", "Angle", "a constant heading")]
RANGE_ITEMS = [("TYPED", "Typed", "the frames typed below"),
               ("PREVIEW", "Preview Range", "the scene's preview range"),
               ("MARKERS", "Markers", "from the first to the last selected timeline marker")]


def part_field(part):
    return f"part_{part}"


def edited_flag(part):
    return f"part_{part}_edited"


def _mark_edited(part):
    def update(self, context):
        if not self._filling:               # Decompose writing the field is not a user edit
            self[edited_flag(part)] = True
    return update


def _decompose_prompt(self, context):
    """A new prompt refills the part fields the user has not edited (rules: offline, < 1 ms)."""
    from ..core.text.decompose import decompose
    from ..core.text.tokens import strip_control
    if not strip_control(self.prompt):
        return
    show_decomposition(self, decompose(self.prompt, style=self.style or None))


def _play_selected(self, context):
    """Clicking a result plays it on the armature it was made for."""
    if not 0 <= self.results_index < len(self.results):
        return
    result = self.results[self.results_index]
    action, target = result.action, result.armature
    if action is not None and target is not None and target.type == 'ARMATURE':
        from .compat import assign_action
        assign_action(target, action)


def _is_armature(self, obj):
    return obj.type == 'ARMATURE'


def _is_curve(self, obj):
    return obj.type == 'CURVE'


class MotionResult(bpy.types.PropertyGroup):
    """One generated variation: its action and the armature it was made for (Results)."""
    action: PointerProperty(type=bpy.types.Action, name="Action")
    armature: PointerProperty(type=bpy.types.Object, name="Armature")
    seed: IntProperty(name="Seed")


class MotionSettings(bpy.types.PropertyGroup):
    """Everything the panels show (the part fields are added below, two per part)."""
    _filling = False           # class-level: set while Decompose writes the part fields

    prompt: StringProperty(name="Prompt", update=_decompose_prompt,
                           description="What the character does, e.g. 'a tired man walks "
                                       "forward, then waves'")
    style: StringProperty(name="Style", description="Style word (tired, happy, elderly, ...); "
                          "empty: from the prompt; 'any': from the prompt, or where it names "
                          "none, any style the data has for the action")
    periods: StringProperty(name="Periods", description="The decomposition's periods (JSON), "
                            "shown in the Prompt panel", options={'SKIP_SAVE'})

    use_scene_range: BoolProperty(name="Scene Range", default=True,
                                  description="Length from the scene's frame range")
    seconds: FloatProperty(name="Seconds", default=6.0, min=0.1, max=MAX_SECONDS, unit='TIME')
    seed: IntProperty(name="Seed", default=0, min=0)
    variations: IntProperty(name="Variations", default=1, min=1, max=MAX_VARIATIONS)
    preset: EnumProperty(name="Preset", items=PRESET_ITEMS, default="QUALITY")
    guidance: FloatProperty(name="Guidance", default=PRESETS["quality"]["guidance"], min=0.0,
                            max=MAX_GUIDANCE,
                            description="How strongly the text steers the motion")

    armature: PointerProperty(name="Armature", type=bpy.types.Object, poll=_is_armature,
                              description="The SMPL armature that receives the motion")
    height: FloatProperty(name="Height", default=1.75, min=0.3, max=3.0, unit='LENGTH')

    use_curve: BoolProperty(name="Use Curve", default=False,
                            description="The pelvis follows the curve object")
    curve: PointerProperty(name="Curve", type=bpy.types.Object, poll=_is_curve)
    facing: EnumProperty(name="Facing", items=FACING_ITEMS, default="PATH")
    facing_angle: FloatProperty(name="Angle", default=0.0, subtype='ANGLE', unit='ROTATION')

    use_keyframes: BoolProperty(name="Keep My Keyed Poses", default=False,
                                description="Frames where the armature's action has keys on "
                                            "the body are kept exactly (in-betweening)")

    edit_parts: EnumProperty(name="Parts", items=PART_ITEMS, options={'ENUM_FLAG'},
                             default={"LEFT_ARM", "RIGHT_ARM"})
    edit_range: EnumProperty(name="Range", items=RANGE_ITEMS, default="TYPED")
    edit_frame_start: IntProperty(name="Start", default=1)
    edit_frame_end: IntProperty(name="End", default=60)
    edit_text: StringProperty(name="Text", description="What the chosen parts do over the range")

    results: CollectionProperty(type=MotionResult)
    results_index: IntProperty(name="Result", default=0, update=_play_selected)
    description: StringProperty(name="Description", options={'SKIP_SAVE'})


for _p in PARTS:
    MotionSettings.__annotations__[part_field(_p)] = StringProperty(
        name=_p.replace("_", " ").title(), update=_mark_edited(_p),
        description=f"What the {_p.replace('_', ' ')} does (edited fields override the prompt)")
    MotionSettings.__annotations__[edited_flag(_p)] = BoolProperty(default=False)


def edited_parts(settings):
    """{part: text} of the part fields the user edited (the generator's part overrides)."""
    return {p: getattr(settings, part_field(p)) for p in PARTS
            if getattr(settings, edited_flag(p)) and getattr(settings, part_field(p)).strip()}


def fill_parts(settings, parts):
    """Write the decomposition's part texts into the fields the user has not edited."""
    MotionSettings._filling = True
    try:
        for p in PARTS:
            if not getattr(settings, edited_flag(p)):
                setattr(settings, part_field(p), parts.get(p, ""))
    finally:
        MotionSettings._filling = False


def show_decomposition(settings, d):
    """A decomposition into the panel: part fields (unedited ones) and the periods."""
    fill_parts(settings, d["parts"])
    settings.periods = json.dumps([{"text": p["text"], "weight": p["weight"]}
                                   for p in d["periods"]])


CLASSES = (MotionResult, MotionSettings)


def attach():
    bpy.types.Scene.motion = PointerProperty(type=MotionSettings)


def detach():
    del bpy.types.Scene.motion
