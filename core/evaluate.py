"""Scoring with the evaluators trained on real clips (models/evaluators, ONNX; no torch).

    ev = get_evaluator()
    ev.classify([motion, ...]) -> [{"content": ..., "style": ..., "left_arm": ..., ...}, ...]
    ev.embed([motion, ...])    -> (N, 256) evaluator features (FID, diversity)
    ev.motion_text([motion, ...]), ev.text(["a person waves", ...]) -> unit vectors for
                                  R-precision and text-motion similarity (retrieval model)
"""
import json
from functools import lru_cache
from pathlib import Path

import numpy as np

from .errors import MotionError
from .features import motion_features
from .paths import EVALUATORS_DIR as MODEL_DIR
from .runtime import session

REBUILD = "make evaluators"


class Evaluator:
    def __init__(self, model_dir=MODEL_DIR):
        self.dir = Path(model_dir)
        info_path = self.dir / "evaluators.json"
        if not info_path.exists():
            raise MotionError(f"{info_path}: evaluators not trained ({REBUILD})")
        self.info = json.loads(info_path.read_text())
        self.heads = self.info["heads"]
        self.max_frames = int(self.info["max_frames"])

        def optional(name):          # a model not trained yet is None until it is asked for
            path = self.dir / name
            return session(path, rebuild=REBUILD, what="evaluator") if path.exists() else None

        self._cls = optional("classifier.onnx")
        self._ret = optional("retrieval.onnx")
        self._txt = optional("text_projection.onnx")

    def _features(self, motion):
        f = motion_features(motion)
        if len(f) > self.max_frames:             # centre crop, as in training
            s = (len(f) - self.max_frames) // 2
            f = f[s:s + self.max_frames]
        return f[None]

    def _run_classifier(self, motions):
        return [self._cls.run(None, {"features": self._features(m)}) for m in motions]

    def classify(self, motions):
        out = []
        for res in self._run_classifier(motions):
            out.append({k: self.heads[k][int(np.argmax(lg[0]))]
                        for k, lg in zip(self.heads, res[1:])})
        return out

    def embed(self, motions):
        return np.concatenate([res[0] for res in self._run_classifier(motions)], 0)

    def motion_text(self, motions):
        if self._ret is None:
            raise MotionError(f"{self.dir / 'retrieval.onnx'}: retrieval model not trained")
        e = np.concatenate([self._ret.run(None, {"features": self._features(m)})[0]
                            for m in motions], 0)
        return e / np.linalg.norm(e, axis=-1, keepdims=True)

    def text(self, texts):
        if self._txt is None:
            raise MotionError(f"{self.dir / 'text_projection.onnx'}: retrieval model not trained")
        from .text.encoder import encode
        e = self._txt.run(None, {"text": encode(list(texts)).astype(np.float32)})[0]
        return e / np.linalg.norm(e, axis=-1, keepdims=True)


@lru_cache(maxsize=None)
def get_evaluator(model_dir=MODEL_DIR):
    """Loaded once per process and reused."""
    return Evaluator(model_dir)
