"""The low-noise refiner (models/generator/refiner.onnx): the sampler's last steps.

The generator's token head returns even a clean motion lossy (BENCHMARKS.md, "The last steps
by a per-frame refiner"); the refiner, a small per-frame convolutional network trained by
models.training.refiner, predicts x0 of the REFINED channels at noise levels up to its
`t_max` instead. The ground position, which post-processing re-derives, and the foot
contacts stay the generator's.
"""
import json
from pathlib import Path

import numpy as np

from ..errors import MotionError
from ..runtime import session

REFINED = slice(2, 137)              # height, heading, pelvis tilt, joint rotations
REBUILD = "make train"


class Refiner:
    def __init__(self, model_dir, threads):
        d = Path(model_dir)
        cfg, onnx = d / "refiner.json", d / "refiner.onnx"
        for p in (cfg, onnx):
            if not p.is_file():
                raise MotionError(f"{p}: refiner file missing (rebuild it with: {REBUILD})")
        try:
            self.config = json.loads(cfg.read_text(encoding="utf-8"))
            self.t_max = float(self.config["t_max"])
        except (ValueError, KeyError, TypeError) as e:
            raise MotionError(f"{cfg}: corrupt refiner config ({type(e).__name__}: {e}; "
                              f"{REBUILD})") from None
        self.session = session(onnx, threads, rebuild=REBUILD, what="refiner")

    def x0(self, x_t, t):
        """(K, L, F) normalised x_t at t (fraction of the schedule) -> x0 of REFINED."""
        return self.session.run(None, {"x_t": np.ascontiguousarray(x_t, np.float32),
                                       "t": np.full(len(x_t), t, np.float32)})[0]
