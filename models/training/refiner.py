"""Train the low-noise refiner and export it to ONNX (torch: training env only).

    .venv-train/bin/python -m models.training.refiner [--cache DIR] [--generator DIR]
        [--steps N] [--work DIR] [--fresh]

The generator's x0 head rebuilds a token of four frames through 256 numbers, so even a clean
motion it is shown comes back lossy: a held-out clip SDEdited at noise level 0.01 scores FID
36.5 instead of 14.3 (tools/render_check.py), most of it in the shoulders. The refiner takes
over the sampler's last steps (noise level <= REFINER["t_max"]): a small per-frame network
(dilated 1-D convolutions at the full frame rate, no tokens) that predicts the noise of the
pose channels, so near t = 0 its x0 is the input itself. It is unconditional: at that noise
level what the motion does is decided; what is left is the detail the token head drops.

Trained on the same training clips as the generator, in the generator's normalisation
(its config.json), which must exist first: `make train` runs the generator, then this.
"""
import argparse
import json
import math
import sys
import time
from pathlib import Path

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from core.dataset import load  # noqa: E402
from core.generate import representation as R  # noqa: E402
from core.generate.refiner import REFINED  # noqa: E402
from core.generate.schedule import alpha_bar  # noqa: E402
from core.paths import DEFAULT_CACHE, GENERATOR_DIR  # noqa: E402

SEED = 0
REFINER = {
    "version": "t2m-ref-1",
    "t_max": 0.25,                   # the sampler's steps at or below this noise level
    "width": 128, "kernel": 5, "dilations": [1, 2, 4, 8, 1, 2, 4, 8],
    "window": 64,                    # training crop (frames at 20 fps); any length runs
}
STEPS = 4000
BATCH = 64
EMA = 0.999


class Refiner(nn.Module):
    """x0 of the REFINED channels from (x_t, t): x_t's normalised features, its ground
    position as frame-to-frame steps (a conv net has no business with absolute metres)."""

    def __init__(self, cfg, diffusion_steps):
        super().__init__()
        w, k = cfg["width"], cfg["kernel"]
        self.lo, self.hi = REFINED.start, REFINED.stop
        self.inp = nn.Conv1d(R.FEATURES, w, 1)
        self.t_mlp = nn.Sequential(nn.Linear(64, w), nn.SiLU(), nn.Linear(w, 2 * w))
        self.convs = nn.ModuleList(nn.Conv1d(w, w, k, dilation=d, padding=d * (k // 2))
                                   for d in cfg["dilations"])
        self.mix = nn.ModuleList(nn.Conv1d(w, w, 1) for _ in cfg["dilations"])
        self.out = nn.Conv1d(w, self.hi - self.lo, 1)
        nn.init.zeros_(self.out.weight)          # starts as x0 = x_t / sqrt(ab)
        nn.init.zeros_(self.out.bias)
        self.register_buffer("ab", torch.from_numpy(alpha_bar(diffusion_steps)
                                                    .astype(np.float32)), persistent=False)

    def forward(self, x_t, t):
        """x_t (B, L, F) normalised, t (B,) in [0, 1) -> x0 (B, L, hi - lo)."""
        step = x_t[:, 1:, 0:2] - x_t[:, :-1, 0:2]
        step = torch.cat([step[:, :1], step], 1)
        h = self.inp(torch.cat([step, x_t[:, :, 2:]], -1).transpose(1, 2))
        freq = torch.exp(torch.arange(32, dtype=torch.float32) * (-math.log(1e4) / 32))
        arg = (t * 1000.0)[:, None] * freq[None]
        film = self.t_mlp(torch.cat([torch.sin(arg), torch.cos(arg)], -1))[..., None]
        scale, shift = film.chunk(2, 1)
        for conv, mix in zip(self.convs, self.mix):
            h = h + mix(F.gelu(conv(F.gelu(h)) * (1 + scale) + shift))
        eps = self.out(F.gelu(h)).transpose(1, 2)
        ab = self.ab[(t * len(self.ab)).round().long().clamp(0, len(self.ab) - 1)]
        ab = ab[:, None, None]
        return (x_t[..., self.lo:self.hi] - (1 - ab).sqrt() * eps) / ab.sqrt()


def windows(cache, mean, std):
    """Every training clip's features in one array (normalised), and each clip's (start, n)."""
    clips = load(cache, "train")
    feats = [R.encode(c.motion.root_translation, c.motion.rotations, c.motion.fps,
                      c.motion.offsets) for c in clips]
    lengths = np.array([len(f) for f in feats])
    starts = np.concatenate([[0], np.cumsum(lengths)[:-1]])
    return np.concatenate(feats), starts, lengths


def batch(rng, feats, starts, lengths, mean, std, n, size):
    out = np.empty((size, n, R.FEATURES), np.float32)
    for b in range(size):
        i = int(rng.integers(len(lengths)))
        while lengths[i] < n:
            i = int(rng.integers(len(lengths)))
        s = starts[i] + int(rng.integers(lengths[i] - n + 1))
        x = feats[s:s + n].astype(np.float64)
        out[b] = (R.reframe(x, *R.frame_of(x)) - mean) / std
    return torch.from_numpy(out)


def train(args):
    torch.manual_seed(SEED)
    torch.set_num_threads(args.threads)
    gcfg = json.loads((Path(args.generator) / "config.json").read_text())
    mean, std = np.array(gcfg["mean"]), np.array(gcfg["std"])
    T = gcfg["diffusion_steps"]
    cfg = dict(REFINER)
    model, ema = Refiner(cfg, T), Refiner(cfg, T)
    ema.load_state_dict(model.state_dict())
    opt = torch.optim.AdamW(model.parameters(), lr=args.lr, weight_decay=0.0)
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    ckpt = work / "refiner.pt"
    step, elapsed = 0, 0.0
    if ckpt.is_file() and not args.fresh:
        st = torch.load(ckpt, weights_only=False)
        model.load_state_dict(st["model"])
        ema.load_state_dict(st["ema"])
        opt.load_state_dict(st["opt"])
        step, elapsed = st["step"], st["elapsed"]
        print(f"resumed {ckpt} at step {step}", flush=True)
    t0 = time.perf_counter()
    feats, starts, lengths = windows(args.cache, mean, std)
    print(f"{len(lengths)} training clips ({time.perf_counter() - t0:.0f} s)", flush=True)
    ab = torch.from_numpy(alpha_bar(T).astype(np.float32))
    top = int(round(cfg["t_max"] * T))
    lo, hi = REFINED.start, REFINED.stop
    t_start, saved = time.perf_counter() - elapsed, time.perf_counter()
    while step < args.steps:
        rng = np.random.default_rng([SEED, step])      # resumable: each step its own draw
        x0 = batch(rng, feats, starts, lengths, mean, std, cfg["window"], args.batch)
        ti = torch.from_numpy(rng.integers(0, top, size=args.batch))
        a = ab[ti][:, None, None]
        noise = torch.from_numpy(rng.standard_normal(x0.shape).astype(np.float32))
        x_t = a.sqrt() * x0 + (1 - a).sqrt() * noise
        lr = args.lr * 0.5 * (1 + math.cos(math.pi * step / args.steps))
        for g in opt.param_groups:
            g["lr"] = lr
        pred = model(x_t, ti.float() / T)
        # in units of the noise (the eps loss): an x0 loss would leave the smallest noise,
        # which the last steps must remove, almost unweighted (jitter)
        loss = F.mse_loss(pred * (a / (1 - a)).sqrt(), x0[..., lo:hi] * (a / (1 - a)).sqrt())
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0)
        opt.step()
        with torch.no_grad():
            for pe, pm in zip(ema.parameters(), model.parameters()):
                pe.mul_(EMA).add_(pm, alpha=1 - EMA)
        step += 1
        now = time.perf_counter()
        if step % 100 == 0 or step == args.steps:
            rate = (now - t_start) / step
            print(f"refiner step {step}/{args.steps} loss {loss.item():.5f} lr {lr:.1e} "
                  f"{(now - t_start) / 60:.1f} min, ETA {(args.steps - step) * rate / 60:.1f} "
                  "min", flush=True)
        if now - saved > 120 or step == args.steps:
            torch.save({"model": model.state_dict(), "ema": ema.state_dict(),
                        "opt": opt.state_dict(), "step": step, "elapsed": now - t_start}, ckpt)
            saved = now
    cfg["trained"] = {"steps": step, "batch": args.batch, "threads": args.threads,
                      "minutes": round((time.perf_counter() - t_start) / 60, 1),
                      "parameters": sum(p.numel() for p in ema.parameters())}
    export(ema.eval(), cfg, Path(args.out))


def export(model, cfg, out):
    """refiner.onnx + refiner.json + reference outputs (the ONNX test needs no torch)."""
    out.mkdir(parents=True, exist_ok=True)
    g = torch.Generator().manual_seed(SEED)
    ex = (torch.randn(2, 37, R.FEATURES, generator=g), torch.tensor([0.0, 0.2]))
    with torch.no_grad():
        torch.onnx.export(model, ex, str(out / "refiner.onnx"), input_names=["x_t", "t"],
                          output_names=["x0"], opset_version=17, dynamo=False,
                          dynamic_axes={"x_t": {0: "B", 1: "L"}, "t": {0: "B"},
                                        "x0": {0: "B", 1: "L"}})
        ref = model(*ex).numpy()
    np.savez(out / "refiner_reference.npz", x_t=ex[0].numpy(), t=ex[1].numpy(), x0=ref)
    (out / "refiner.json").write_text(json.dumps(cfg, indent=1) + "\n")
    size = (out / "refiner.onnx").stat().st_size / 2 ** 20
    print(f"exported {out / 'refiner.onnx'} ({size:.1f} MiB)", flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m models.training.refiner",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    ap.add_argument("--generator", default=str(GENERATOR_DIR),
                    help="the trained generator (its config.json's normalisation)")
    ap.add_argument("--out", default=str(GENERATOR_DIR))
    ap.add_argument("--work", default=str(Path(DEFAULT_CACHE) / "generator"),
                    help="checkpoints (outside the repository)")
    ap.add_argument("--steps", type=int, default=STEPS)
    ap.add_argument("--batch", type=int, default=BATCH)
    ap.add_argument("--lr", type=float, default=1e-3)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--fresh", action="store_true", help="ignore a checkpoint, start over")
    train(ap.parse_args(argv))
    return 0


if __name__ == "__main__":
    sys.exit(main())
