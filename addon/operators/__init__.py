"""Operators under bpy.ops.motion, split by domain (CONTRACT.md section 7). Each validates
everything before it touches the scene: a bad input is one error report and {'CANCELLED'} with
nothing changed; success is one undo step."""
from . import body, edit, generate, io, results, rig

CLASSES = io.CLASSES + generate.CLASSES + edit.CLASSES + results.CLASSES + rig.CLASSES + \
    body.CLASSES
