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

# content -> (class of its active arm(s), locomotion class, torso class). Which arm is active
# comes from the caption vocabulary (core.text.vocabulary.CONTENTS), the one place for sides.
_CONTENT = {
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
    from .text.vocabulary import ACTIONS, CONTENTS as VOCAB
    action, options = VOCAB[content]
    spec = ACTIONS[action]
    if spec.get("limb") == "arm":
        return options.get("side", spec.get("side"))
    return "both" if "arms" in spec["moves"] else None


CONTENTS = tuple(_CONTENT)


def content_activity(content, mirrored=False):
    """Classes {group: class} of a clip with this content label.

    Mirrored clips carry the mirrored content label already (wave-left-hand <-> right); a
    one-sided content without a sided name (a right-handed punch) swaps its side here."""
    if content not in _CONTENT:
        raise KeyError(f"unknown content '{content}'")
    arm, loco, torso = _CONTENT[content]
    side = arm_side(content)
    sided_name = "left" in content.split("-") or "right" in content.split("-")
    if mirrored and side in ("left", "right") and not sided_name:
        side = "left" if side == "right" else "right"
    out = {"left_arm": "idle", "right_arm": "idle", "locomotion": loco, "torso": torso}
    for group in _SIDES.get(side, ()):
        out[group] = arm
    return out
