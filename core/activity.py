"""Part-activity classes: what each body part does in a clip, as the evaluators classify it.

One definition, read by the evaluator training code, the scorer and the benchmark. The classes
of a real clip come from its content label (the data has no per-part annotation); mirrored
clips get the mirrored content first (core.text.vocabulary.CONTENT_MIRROR).
"""
ARM = ("idle", "raise", "wave", "other")
LOCOMOTION = ("stand", "walk", "run", "backwards", "sideways", "turn-left", "turn-right", "other")
TORSO = ("upright", "bow")

# The classified groups and their class lists, in a fixed order.
GROUPS = {"left_arm": ARM, "right_arm": ARM, "locomotion": LOCOMOTION, "torso": TORSO}

_SIDES = {"left": ("left_arm",), "right": ("right_arm",), "both": ("left_arm", "right_arm")}

# content -> (arm class, side or None, locomotion class, torso class); sides checked on the
# retargeted clips, as in core.text.vocabulary.CONTENTS
_CONTENT = {
    "walk": ("idle", None, "walk", "upright"),
    "run": ("idle", None, "run", "upright"),
    "dash": ("idle", None, "run", "upright"),
    "walk-back": ("idle", None, "backwards", "upright"),
    "walk-left": ("idle", None, "sideways", "upright"),
    "walk-right": ("idle", None, "sideways", "upright"),
    "walk-turn-left": ("idle", None, "turn-left", "upright"),
    "walk-turn-right": ("idle", None, "turn-right", "upright"),
    "bow": ("idle", None, "stand", "bow"),
    "bye": ("wave", "right", "stand", "upright"),
    "byebye": ("wave", "both", "stand", "upright"),
    "guide": ("other", "right", "stand", "upright"),
    "respond": ("other", "left", "stand", "upright"),
    "call": ("other", "both", "stand", "upright"),
    "punch": ("other", "both", "stand", "upright"),
    "kick": ("idle", None, "other", "upright"),
    "slash": ("other", "both", "stand", "upright"),
    "dance-long": ("other", "both", "other", "upright"),
    "dance-short": ("other", "both", "other", "upright"),
    "wave-both-hands": ("wave", "both", "stand", "upright"),
    "wave-left-hand": ("wave", "left", "stand", "upright"),
    "wave-right-hand": ("wave", "right", "stand", "upright"),
    "raise-up-both-hands": ("raise", "both", "stand", "upright"),
    "raise-up-left-hand": ("raise", "left", "stand", "upright"),
    "raise-up-right-hand": ("raise", "right", "stand", "upright"),
}

CONTENTS = tuple(_CONTENT)


def content_activity(content, mirrored=False):
    """Classes {group: class} of a clip with this content label.

    Mirrored clips carry the mirrored content label already (wave-left-hand <-> right); a
    one-sided content without a sided name (a right-handed punch) swaps its side here."""
    if content not in _CONTENT:
        raise KeyError(f"unknown content '{content}'")
    arm, side, loco, torso = _CONTENT[content]
    sided_name = "left" in content.split("-") or "right" in content.split("-")
    if mirrored and side in ("left", "right") and not sided_name:
        side = "left" if side == "right" else "right"
    out = {"left_arm": "idle", "right_arm": "idle", "locomotion": loco, "torso": torso}
    for group in _SIDES.get(side, ()):
        out[group] = arm
    return out
