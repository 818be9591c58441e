"""Atomic file writes: a temporary file beside the target, then one os.replace, so a reader
never sees a half-written file and a failed write leaves the old file (or none) in place.

    write_atomic(path, lambda f: f.write(data))     # binary file object
    write_text(path, text); write_json(path, data); write_npz(path, **arrays)

Any OSError is a MotionError naming the file ("cannot write").
"""
import json
import os
from pathlib import Path

from .errors import MotionError


def write_atomic(path, write, text=False):
    """Call write(f) on a temporary file opened beside `path`, then rename it onto `path`."""
    target = Path(path)
    tmp = target.with_name(target.name + ".tmp")
    try:
        try:
            with open(tmp, "w" if text else "wb", **({"encoding": "utf-8", "newline": "\n"}
                                                      if text else {})) as f:
                write(f)
            os.replace(tmp, target)
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise
    except OSError as e:
        raise MotionError(f"{path}: cannot write ({e.strerror or e})") from None


def write_text(path, text):
    write_atomic(path, lambda f: f.write(text), text=True)


def write_json(path, data, indent=1):
    write_text(path, json.dumps(data, indent=indent, default=float) + "\n")


def write_npz(path, compressed=False, **arrays):
    """np.savez (np.savez_compressed) to `path` exactly (no ".npz" appended), atomically."""
    import numpy as np
    save = np.savez_compressed if compressed else np.savez
    write_atomic(path, lambda f: save(f, **arrays))
