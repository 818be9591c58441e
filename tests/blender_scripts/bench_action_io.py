"""Speed of writing/reading a 10 s, 30 fps motion as keys (prints numbers, asserts nothing).

    .venv/bin/python tests/blender_scripts/bench_action_io.py      (or .venv50 for Blender 5.0)
"""
import sys
import time
from pathlib import Path

import bpy
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "tools"))
from extension_loader import load_extension  # noqa: E402

load_extension()
from text2motion.addon import action_io, armature  # noqa: E402
from text2motion.core import quat as Q  # noqa: E402
from text2motion.core.motion import rest_motion  # noqa: E402

T = 300
m = rest_motion(T)
rng = np.random.default_rng(0)
m.rotations = Q.from_axis_angle(rng.normal(size=(T, 22, 3)), rng.uniform(0, 1, (T, 22)))
rig = armature.create_armature(bpy.context, "SMPL")
t0 = time.perf_counter()
action_io.motion_to_action(rig, m)
t1 = time.perf_counter()
back = action_io.action_to_motion(rig)
t2 = time.perf_counter()
err = np.abs(back.positions() - m.positions()).max()
print(f"Blender {bpy.app.version_string}: motion_to_action {T} frames x 22 bones "
      f"{1000 * (t1 - t0):.1f} ms, action_to_motion {1000 * (t2 - t1):.1f} ms, "
      f"round-trip joint error {1000 * err:.4f} mm")
