"""Part-activity classes: what each body part does in a clip, as the evaluators classify it.

One definition, read by the evaluator training code, the scorer and the benchmark. The classes
of a real clip come from its content label (the data has no per-part annotation); mirrored
clips get the mirrored content first (core.text.vocabulary.CONTENT_MIRROR).
"""
from .text import vocabulary as V

ARM = ("idle", "raise", "wave", "other")
LOCOMOTION_CLASSES = ("stand", "walk", "run", "backwards", "sideways", "turn-left", "turn-right",
                      "other")
TORSO = ("upright", "bow")

# The classified groups and their class lists, in a fixed order.
GROUPS = {"left_arm": ARM, "right_arm": ARM, "locomotion": LOCOMOTION_CLASSES, "torso": TORSO}

# The dataset contents, in the order of the evaluators' content head: the caption vocabulary's
# list (core.text.vocabulary.CONTENTS) is the one list.
CONTENTS = tuple(V.CONTENTS)

# content -> (class of its active arm(s), locomotion class, torso class), for every content of
# CONTENTS (tests/test_activity.py checks). Which arm is active comes from the vocabulary.
_CLASSES = {
    "walk": ("idle", "walk", "upright"),
    "run": ("idle", "run", "upright"),
    "dash": ("idle", "run", "upright"),
    "walk-back": ("idle", "backwards", "upright"),
    "walk-left": ("idle", "sideways", "upright"),
    "walk-right": ("idle", "sideways", "upright"),
    "walk-turn-left": ("idle", "turn-left", "upright"),
    "walk-turn-right": ("idle", "turn-right", "upright"),
    "bow": ("idle", "stand", "bow"),
    "bye": ("wave", "stand", "upright"),
    "byebye": ("wave", "stand", "upright"),
    "guide": ("other", "stand", "upright"),
    "respond": ("other", "stand", "upright"),
    "call": ("other", "stand", "upright"),
    "punch": ("other", "stand", "upright"),
    "kick": ("idle", "other", "upright"),
    "slash": ("other", "stand", "upright"),
    "dance-long": ("other", "other", "upright"),
    "dance-short": ("other", "other", "upright"),
    "wave-both-hands": ("wave", "stand", "upright"),
    "wave-left-hand": ("wave", "stand", "upright"),
    "wave-right-hand": ("wave", "stand", "upright"),
    "raise-up-both-hands": ("raise", "stand", "upright"),
    "raise-up-left-hand": ("raise", "stand", "upright"),
    "raise-up-right-hand": ("raise", "stand", "upright"),
}


def arm_side(content):
    """"left", "right", "both" or None: the arm(s) a content moves, from the vocabulary."""
    action, options = V.CONTENTS[content]
    spec = V.ACTIONS[action]
    if spec.get("limb") == "arm":
        return options.get("side", spec.get("side"))
    return "both" if "arms" in spec["moves"] else None


def content_activity(content, mirrored=False):
    """Classes {group: class} of a clip with this content label.

    Mirrored clips carry the mirrored content label already (wave-left-hand <-> right); a
    one-sided content without a sided name (a right-handed punch) swaps its side here."""
    if content not in _CLASSES:
        raise KeyError(f"unknown content '{content}'")
    arm, loco, torso = _CLASSES[content]
    side = arm_side(content)
    sided_name = "left" in content.split("-") or "right" in content.split("-")
    if mirrored and side in ("left", "right") and not sided_name:
        side = V.mirror_side(side)
    out = {"left_arm": "idle", "right_arm": "idle", "locomotion": loco, "torso": torso}
    if side is not None:
        for group in V.role_parts("arm", side):     # the arm groups are named like the parts
            out[group] = arm
    return out
