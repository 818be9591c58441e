"""The shipped generator network (ONNX) and its few-step DDIM sampler with classifier-free
guidance and known-value inpainting (numpy + onnxruntime; no torch).

    model = get_model()                    # once per process
    x = model.sample(cond, known, mask, seeds=[0, 1], steps=10, guidance=2.5)  # (K, L, F)

`models/generator/config.json` is the one source of the frame rate, feature size, window,
text slots and normalisation statistics. Known values are written into the predicted clean
motion at every step (hard inpainting in x0 space), so the network sees them both as input
channels and through the trajectory of the sampler. K variations run as one batched call
(with their unconditional twins for guidance).
"""
import json
import threading
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import MotionError
from ..paths import GENERATOR_DIR as MODEL_DIR
from ..runtime import session
from . import representation as R
from .schedule import alpha_bar, ddim_times

REBUILD = "make train"
# Two threads: the sampler is the product's hot loop. The ONNX CPU kernels split work by
# output rows, so results stay bit-identical run to run at a fixed thread count.
THREADS = 2
SOLVER = "ddim"


class Cancelled(Exception):
    """The progress callback returned False: generation stopped, nothing returned."""


@dataclass
class Conditioning:
    """Text tokens for the frames of one window: text (N, 384) unit vectors, N = periods x
    slots; text_period (N,) and frame period (L,) indices say which frames see which tokens;
    text_null (N,) marks tokens left out (guidance drops all of them)."""
    text: np.ndarray
    text_period: np.ndarray
    period: np.ndarray
    text_null: np.ndarray


class Model:
    def __init__(self, model_dir=MODEL_DIR, threads=THREADS):
        self.dir = Path(model_dir)
        cfg_path, onnx_path = self.dir / "config.json", self.dir / "generator.onnx"
        for p in (cfg_path, onnx_path):
            if not p.is_file():
                raise MotionError(f"{p}: generator file missing (rebuild it with: {REBUILD})")
        try:
            self.config = json.loads(cfg_path.read_text(encoding="utf-8"))
            self.mean = np.asarray(self.config["mean"], dtype=np.float32)
            self.std = np.asarray(self.config["std"], dtype=np.float32)
            self.fps = float(self.config["fps"])
            self.window = int(self.config["window"])
            self.k = int(self.config["downsample"])
            self.slots = tuple(self.config["slots"])
            ab = alpha_bar(int(self.config["diffusion_steps"]))
        except (ValueError, KeyError, TypeError) as e:
            raise MotionError(f"{cfg_path}: corrupt generator config ({type(e).__name__}: {e}; "
                              f"{REBUILD})") from None
        if self.config.get("features") != R.FEATURES or self.mean.shape != (R.FEATURES,):
            raise MotionError(f"{cfg_path}: made for {self.config.get('features')} features, "
                              f"this code uses {R.FEATURES} (rebuild it with: {REBUILD})")
        self.alpha_bar = ab
        self.session = session(onnx_path, threads, rebuild=REBUILD, what="generator")
        self.version = str(self.config.get("version", "unknown"))

    def run(self, feeds):
        return self.session.run(None, feeds)[0]

    def sample(self, cond, known, mask, seeds, steps=10, guidance=2.5, init=None,
               strength=1.0, progress=None, progress_span=(0.0, 1.0), tie=None,
               unguided=0, solver=None, floor=0.0):
        """(K, L, F) features (raw units) for one window, one row per seed.

        guidance: one scale, or one per channel (F,). known (K, L, F) or (L, F) raw values
        where mask (same shape) is True. init (L, F) or
        (K, L, F): a motion to start from (SDEdit) at noise level `strength` (1 = pure noise).
        tie (src, dst, channels): frame dst is known to equal frame src on those channels,
        whatever src becomes (a loop: the last pose is the first), updated every step.
        unguided: the first this many steps from pure noise run the conditional rows alone
        (none when starting from `init`), as do those below noise level `floor` (t / T).
        solver: "ddim", "dpm2m" or "eta<e>" (stochastic DDIM, e.g. "eta0.5"; SOLVER when
        None)."""
        solver = solver or SOLVER
        if solver not in ("ddim", "dpm2m") and not solver.startswith("eta"):
            raise MotionError(f"unknown sampler solver '{solver}' (ddim, dpm2m or eta<e>)")
        K = len(seeds)
        known = np.broadcast_to(known, (K,) + known.shape[-2:])
        mask = np.broadcast_to(mask, (K,) + mask.shape[-2:])
        L = known.shape[1]
        pad = (-L) % self.k
        Lp = L + pad
        kn = np.zeros((K, Lp, R.FEATURES), np.float32)
        kn[:, :L] = (known - self.mean) / self.std
        m = np.zeros((K, Lp, R.FEATURES), np.float32)
        m[:, :L] = mask
        valid = np.zeros(Lp, np.float32)
        valid[:L] = 1.0
        period = np.concatenate([cond.period, np.full(pad, cond.period[-1])]).astype(np.int64)
        guidance = np.broadcast_to(np.asarray(guidance, np.float32), (R.FEATURES,))
        guided = bool(np.any(guidance != 1.0))
        rows = 2 * K if guided else K
        null = np.repeat(cond.text_null[None].astype(np.float32), rows, 0)
        if guided:
            null[K:] = 1.0
        twice = (lambda a: np.concatenate([a, a])) if guided else (lambda a: a)  # noqa: E731
        feeds = {"known": twice(kn), "mask": twice(m),
                 "valid": np.repeat(valid[None], rows, 0),
                 "period": np.repeat(period[None], rows, 0),
                 "text": np.repeat(cond.text[None].astype(np.float32), rows, 0),
                 "text_null": null,
                 "text_period": np.repeat(cond.text_period[None].astype(np.int64), rows, 0)}
        ab = self.alpha_bar
        T = len(ab)
        times = ddim_times(T, steps, strength)
        rngs = [np.random.default_rng(int(s)) for s in seeds]
        noise = np.stack([r.standard_normal((Lp, R.FEATURES)) for r in rngs]).astype(np.float32)
        if init is not None:
            x0 = np.zeros((K, Lp, R.FEATURES), np.float32)
            x0[:, :L] = (np.broadcast_to(init, (K, L, R.FEATURES)) - self.mean) / self.std
            a = ab[times[0]]
            x = np.sqrt(a) * x0 + np.sqrt(1 - a) * noise
        else:
            x = noise
        x = x.astype(np.float32)
        prev = None
        lo, hi = progress_span
        unguided = unguided if init is None else 0
        for i, t in enumerate(times):
            if guided and i >= unguided and t / T >= floor:
                out = self.run({"x_t": np.concatenate([x, x]),
                                "t": np.full(rows, t / T, np.float32), **feeds})
                x0 = out[K:] + guidance * (out[:K] - out[K:])
            else:
                x0 = self.run({"x_t": x, "t": np.full(K, t / T, np.float32),
                               **{k: v[:K] for k, v in feeds.items()}})
            if tie is not None:
                src, dst, ch = tie
                kn[:, dst, ch] = x0[:, src, ch]
                m[:, dst, ch] = 1.0
                feeds["known"], feeds["mask"] = twice(kn), twice(m)
            x0 = np.where(m > 0, kn, x0)
            if i + 1 < len(times):
                x, prev = _step(solver, x, x0, prev, ab, times, i, rngs), x0
            if progress is not None:
                frac = hi if i + 1 == len(times) else lo + (hi - lo) * (i + 1) / len(times)
                if progress(frac, f"sampling step {i + 1}/{len(times)}") is False:
                    raise Cancelled("generation cancelled")
        return (x0[:, :L] * self.std + self.mean).astype(np.float64)


def _step(solver, x, x0, prev, ab, times, i, rngs=None):
    """x at times[i + 1] from x at times[i] and the clean predictions there (x0) and at the
    step before (prev). ddim: deterministic DDIM. dpm2m: DPM-Solver++(2M), second order in
    log-SNR from the last two predictions (Lu et al. 2022), first order on its first step."""
    t, t1 = times[i], times[i + 1]
    d = x0
    if solver == "dpm2m" and prev is not None:
        lam = lambda k: 0.5 * np.log(ab[k] / (1 - ab[k]))  # noqa: E731  (log alpha / sigma)
        r = (lam(t) - lam(times[i - 1])) / (lam(t1) - lam(t))
        d = (1 + 1 / (2 * r)) * x0 - 1 / (2 * r) * prev
    # DDIM's update with d for x0 (the 2M update is the same form: Lu et al., eq. 2M)
    eps = (x - np.sqrt(ab[t]) * d) / np.sqrt(1 - ab[t])
    if solver.startswith("eta"):            # DDIM with fresh noise (eta = 1: DDPM-like)
        eta = float(solver[3:] or 1.0)
        sig = eta * np.sqrt((1 - ab[t1]) / (1 - ab[t]) * (1 - ab[t] / ab[t1]))
        z = np.stack([r.standard_normal(x.shape[1:]) for r in rngs])
        return (np.sqrt(ab[t1]) * d + np.sqrt(np.maximum(1 - ab[t1] - sig ** 2, 0)) * eps
                + sig * z).astype(np.float32)
    return (np.sqrt(ab[t1]) * d + np.sqrt(1 - ab[t1]) * eps).astype(np.float32)


_lock = threading.Lock()
_models = {}


def get_model(model_dir=MODEL_DIR, threads=THREADS):
    """Loaded once per process (per folder and thread count) and reused."""
    key = (str(Path(model_dir).resolve()), int(threads))
    with _lock:
        if key not in _models:
            _models[key] = Model(model_dir, threads)
        return _models[key]
