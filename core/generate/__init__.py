"""Text to motion: the Request API (CONTRACT.md section 6), numpy + onnxruntime only.

    from core.generate import Request, generate
    motions = generate(Request(text="a person walks forward", seconds=6.0, seed=0))

Modules: request (what to generate, validated), compose (parts and periods -> text tokens per
frame), sampler (the ONNX network and its DDIM loop), representation (Motion <-> features),
pipeline (constraints, windows, post-processing), postprocess (exact constraints, loops, feet),
retrieval (the baseline generator), bench (the adapters `make bench` scores).
"""
from .pipeline import generate
from .request import Request
from .sampler import Cancelled

__all__ = ["Request", "generate", "Cancelled"]
