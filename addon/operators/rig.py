"""Operators that move motion between the SMPL armature and other rigs (apply_to_rig, export):
filled in by the rig issue."""
CLASSES = ()
