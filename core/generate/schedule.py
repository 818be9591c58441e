"""The diffusion schedule and the few-step DDIM sampler's time steps (numpy; training imports
this too, so both sides use one schedule)."""
import numpy as np


def alpha_bar(steps):
    """Cosine schedule (Nichol & Dhariwal): cumulative signal fraction at t = 0..steps-1."""
    s = 0.008
    t = np.arange(steps + 1) / steps
    f = np.cos((t + s) / (1 + s) * np.pi / 2) ** 2
    return np.clip(f[1:] / f[0], 1e-5, 0.9999)


def ddim_times(train_steps, steps, start=1.0):
    """Descending integer time steps for a `steps`-step DDIM run from start * train_steps."""
    top = max(1, int(round(start * train_steps))) - 1
    return np.unique(np.linspace(0, top, steps).round().astype(np.int64))[::-1]
