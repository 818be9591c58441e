"""The shipped generator as bench generators (`python -m core bench --generator MODULE:FN`).

    diffusion            the product: DDIM from noise, the request's quality preset
    diffusion_draft      the draft preset (fewer steps, for speed)
    diffusion_any_style  the product asked for style "any": a style the text does not say
                         is drawn from the data's takes (core.generate.memory), not "normal"
    diffusion_steps4/10/20
                         the same network with 4, 10 or 20 sampler steps (ablation)
    retrieval_init       SDEdit: start from the retrieval baseline's clip, noise level 0.6
    diffusion_guided_from_start, diffusion_network_path
                         ablations of this session's sampling: guidance on the pure-noise step
                         too; the network's own ground path (no postprocess.root_from_feet)
    diffusion_no_memory  every request from pure noise: no start from the motion bank
                         (core.generate.memory)
    diffusion_as_rendered
                         starts from the bank without the render error given back
                         (pipeline._render_error)
    diffusion_unguided_start_always
                         the pure-noise step unguided for paths, edits and keyframes too
                         (tools/suite_seeds.py; not a bench row)
    GENERATOR_DIR=...    environment variable: score another trained model folder (ablations)

A bench task (core.bench) maps onto a Request field by field.
"""
import os
from contextlib import contextmanager

from ..text import vocabulary as V
from . import pipeline, postprocess
from .pipeline import generate
from .request import PRESETS, Request
from .sampler import MODEL_DIR, get_model


def task_request(task, seed, **overrides):
    fields = dict(text=task.get("text", ""), parts=task.get("parts", {}),
                  seconds=task.get("seconds", 6.0), fps=30.0, seed=seed,
                  variations=task.get("variations", 1), trajectory=task.get("trajectory"),
                  edit=task.get("edit"), keyframes=task.get("keyframes"),
                  loop=task.get("loop", False), preset=task.get("preset", "quality"))
    fields.update(overrides)
    return Request(**fields)


def _model():
    return get_model(os.environ.get("GENERATOR_DIR") or MODEL_DIR)


def _run(task, seed, init=None, **overrides):
    ms = generate(task_request(task, seed, **overrides), model=_model(), init=init)
    return ms if task.get("variations", 1) > 1 else ms[0]


def diffusion(task, seed=0):
    return _run(task, seed)


diffusion.cli = True            # the bench also times `python -m core generate` for it
diffusion.name = f"generator (shipped: {PRESETS['quality']['steps']} steps)"


def diffusion_steps4(task, seed=0):
    return _run(task, seed, steps=4)


def diffusion_steps10(task, seed=0):
    return _run(task, seed, steps=10)


def diffusion_steps20(task, seed=0):
    return _run(task, seed, steps=20)


def diffusion_draft(task, seed=0):
    return _run(task, seed, preset="draft")


def diffusion_any_style(task, seed=0):
    """The product asked for style "any" (vocabulary.ANY_STYLE): where a text says no style,
    a start from the data's takes of every style, not the normal one's."""
    return _run(task, seed, style=V.ANY_STYLE)


diffusion_steps4.name = "generator, 4 steps"
diffusion_steps10.name = "generator, 10 steps"
diffusion_steps20.name = "generator, 20 steps"
diffusion_draft.name = f"generator, draft preset ({PRESETS['draft']['steps']} steps)"
diffusion_any_style.name = 'generator, style "any" (a style the text leaves unsaid from the data)'


@contextmanager
def _setting(module, name, value):
    """One module setting changed for the length of a call (the bench runs rows one by one)."""
    old = getattr(module, name)
    setattr(module, name, value)
    try:
        yield
    finally:
        setattr(module, name, old)


def diffusion_guided_from_start(task, seed=0):
    with _setting(pipeline, "UNGUIDED_STEPS", 0):
        return _run(task, seed)


def diffusion_network_path(task, seed=0):
    with _setting(postprocess, "root_from_feet", lambda motion, contacts: motion):
        return _run(task, seed)


def diffusion_no_memory(task, seed=0):
    with _setting(pipeline, "_memory_starts", lambda *a: None):
        return _run(task, seed)


def diffusion_as_rendered(task, seed=0):
    with _setting(pipeline, "_render_error", lambda *a: 0.0):
        return _run(task, seed)


def diffusion_unguided_start_always(task, seed=0):
    with _setting(pipeline, "_unguided", lambda req: pipeline.UNGUIDED_STEPS):
        return _run(task, seed)


diffusion_guided_from_start.name = "generator, guided from the first step (ablation)"
diffusion_network_path.name = "generator, network's own ground path (ablation)"
diffusion_no_memory.name = "generator, always from noise (no motion bank; ablation)"
diffusion_as_rendered.name = "generator, bank starts as the network renders them (ablation)"
diffusion_unguided_start_always.name = "generator, pure-noise step unguided everywhere"


_bank = {}


def retrieval_init(task, seed=0):
    """Retrieval-initialised denoiser: the nearest training clip (core.generate.retrieval),
    noised to 0.6 and denoised with the request's text and constraints."""
    if "retrieval" not in _bank:
        from ..dataset import load
        from ..paths import DEFAULT_CACHE
        from .retrieval import Retrieval
        _bank["retrieval"] = Retrieval(load(os.environ.get("MOTION_CACHE") or DEFAULT_CACHE,
                                            "train"))
    init = _bank["retrieval"](dict(task, variations=1), seed)
    return _run(task, seed, init=init)


retrieval_init.name = "generator, retrieval-initialised"
