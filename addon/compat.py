"""The one place that knows how Blender stores F-curves in an action.

Blender 4.2-4.5 have `Action.fcurves` (in 4.4/4.5 a legacy view onto the first slot). Blender 5.0
removed it: F-curves live in layers > strips > channelbags, one channelbag per slot, and an
object plays an action only once one of its slots is bound (`AnimData.action_slot`). Everything
else in the add-on writes and reads keys through the functions below.
"""
import numpy as np

# Enum index of 'LINEAR' in Keyframe.interpolation (CONSTANT, LINEAR, BEZIER, ...).
_LINEAR = 1


def is_slotted(action):
    """True where the action has no legacy F-curve list (Blender 5.0+)."""
    return not hasattr(action, "fcurves")


def _slot(action, obj, create):
    """The object's slot: the one named after it, else (reading) the first, else a new one."""
    if not hasattr(action, "slots"):
        return None
    for slot in action.slots:
        if slot.target_id_type == 'OBJECT' and slot.name_display == obj.name:
            return slot
    if create:
        return action.slots.new(id_type='OBJECT', name=obj.name)
    return action.slots[0] if len(action.slots) else None


def _channelbag(action, obj, create):
    slot = _slot(action, obj, create)
    if slot is None:
        return None
    if not action.layers:
        if not create:
            return None
        action.layers.new("Layer")
    layer = action.layers[0]
    if not layer.strips:
        if not create:
            return None
        layer.strips.new(type='KEYFRAME')
    return layer.strips[0].channelbag(slot, ensure=create)


def fcurves(action, obj):
    """The F-curves of `action` that drive `obj` (empty list when there are none)."""
    if not is_slotted(action):
        return list(action.fcurves)
    bag = _channelbag(action, obj, create=False)
    return list(bag.fcurves) if bag is not None else []


def new_fcurve(action, obj, data_path, index, group):
    if not is_slotted(action):
        return action.fcurves.new(data_path, index=index, action_group=group)
    bag = _channelbag(action, obj, create=True)
    return bag.fcurves.new(data_path, index=index, group_name=group)


def write_keys(action, obj, data_path, group, frames, values):
    """One F-curve per column of `values` (T, C), keyed at `frames` (T,), linear, in one go."""
    frames = np.asarray(frames, dtype=np.float64)
    values = np.asarray(values, dtype=np.float64).reshape(len(frames), -1)
    co = np.empty((len(frames), 2))
    co[:, 0] = frames
    for index in range(values.shape[1]):
        fc = new_fcurve(action, obj, data_path, index, group)
        co[:, 1] = values[:, index]
        fc.keyframe_points.add(len(frames))
        fc.keyframe_points.foreach_set("co", co.ravel())
        fc.keyframe_points.foreach_set("interpolation", [_LINEAR] * len(frames))
        fc.update()


def assign_action(obj, action):
    """Make `obj` play `action`, binding the object's slot where actions have slots."""
    ad = obj.animation_data or obj.animation_data_create()
    ad.action = action
    if hasattr(ad, "action_slot") and ad.action_slot is None:
        slot = _slot(action, obj, create=False)
        if slot is not None:
            ad.action_slot = slot


def push_to_nla(obj, action, start):
    """A new NLA track on `obj` with one strip playing `action` from frame `start`."""
    ad = obj.animation_data or obj.animation_data_create()
    track = ad.nla_tracks.new()
    track.name = action.name
    strip = track.strips.new(action.name, int(start), action)
    if hasattr(strip, "action_slot") and strip.action_slot is None:
        slot = _slot(action, obj, create=False)
        if slot is not None:
            strip.action_slot = slot
    return strip
