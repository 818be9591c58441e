"""Errors the user can act on: one line naming the file, key, part or frame at fault."""


class MotionError(ValueError):
    """Bad input (file, key, joint, part, frame...). The CLI prints it as `error: ...`, exit 2."""
