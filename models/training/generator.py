"""Train the part-aware masked motion generator and export it to ONNX (torch: training env only).

    .venv-train/bin/python -m models.training.generator [--cache DIR] [--out models/generator]
        [--steps N] [--finetune-steps N] [--batch B] [--no-composites] [--no-compile] [--work DIR]
        [--fresh] [--arm-mix P] [--whole-donors] [--v-param] [--frame-head W]
        [--root-vel [off|world|body]]

One network serves every use through conditioning (CondMDI / MaskControl style): an
x0-predicting diffusion transformer over core.generate.representation features at 20 fps,
four frames a token, that sees
- the noisy motion, known values and their mask (frames x channels): random masks of every
  kind the product uses (free, path, regional edit, keyframes, prefix for long motions);
- text tokens per period: the global caption and the seven part texts (MiniLM vectors), each
  frame attending only to its own period's tokens ("A, then B" samples are two clips joined);
- composites the data never shows (a wave clip's arms on a walk), labelled part by part.
Text is dropped at random (all of it, the global text, single parts) for classifier-free
guidance. Two stages: (1) x0 + velocity MSE; (2) a fine-tune that adds a learned temporal
filter on the output and derivative losses in the data's own units (against the token head's
frame-to-frame jitter), samples contents by the square root of their clip counts (the rare
walk-back, walk-left/right, bow ...) and trains half the composites as edits of their pasted
arms (so an edit's text is heard when the known body says nothing of the arm). Progress and
ETA go to the terminal; a checkpoint is written every few minutes to --work, and a rerun
resumes from it (same seed, same batches).
"""
import argparse
import json
import math
import os
import shutil
import sys
import time
from pathlib import Path

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT))

from core.dataset import TRAIN_FPS, load  # noqa: E402
from core.generate import representation as R  # noqa: E402
from core.generate.postprocess import SMOOTH  # noqa: E402
from core.generate.schedule import alpha_bar  # noqa: E402
from core.paths import DEFAULT_CACHE, GENERATOR_DIR  # noqa: E402
from core.skeleton import PARTS  # noqa: E402
from core.text.vocabulary import IDLE  # noqa: E402
from models.training.quantize import quantize_weights_int8  # noqa: E402

SEED = 0
SLOTS = ("global",) + PARTS          # text tokens of one period, in this order
CONFIG = {
    "version": "t2m-gen-1",
    "fps": TRAIN_FPS,
    "features": R.FEATURES,
    "window": 160,                   # frames (8 s at 20 fps) the model was trained on
    "downsample": 4,                 # frames per token (2 until the sixth session)
    "width": 256, "layers": 4, "heads": 4, "ff": 768,
    "text_dim": 384, "slots": list(SLOTS),
    "diffusion_steps": 1000,
    "out_conv": 9,                   # frames of the output's learned temporal filter
    "smooth": dict(SMOOTH),          # the sampler's post-filter this model was measured with
}
CAPTIONS_PER_CLIP = 6
P_KIND = {"single": 0.45, "composite": 0.30, "sequence": 0.25}
LOCOMOTION = ("walk", "run", "dash", "walk-back", "walk-left", "walk-right", "walk-turn-left",
              "walk-turn-right")
ARM_DONORS = ("wave-left-hand", "wave-right-hand", "wave-both-hands", "raise-up-left-hand",
              "raise-up-right-hand", "raise-up-both-hands", "bye", "byebye", "guide", "respond",
              "call")
ARMS = ("left_arm", "right_arm")
ARM_MIX = 0.0                       # --arm-mix: off (full run: compositional 0.93 -> 0.64)
ROOT_VEL = "off"                    # --root-vel: off, world or body (ground steps, below)


# ---- the network ---------------------------------------------------------------------------
class Attention(nn.Module):
    """Plain matmul attention (exports to ONNX as it is) with an additive bias."""

    def __init__(self, d, heads):
        super().__init__()
        self.h = heads
        self.q = nn.Linear(d, d)
        self.kv = nn.Linear(d, 2 * d)
        self.o = nn.Linear(d, d)

    def forward(self, x, ctx, bias):
        B, L, D = x.shape
        N = ctx.shape[1]
        hd = D // self.h
        q = self.q(x).reshape(B, L, self.h, hd).transpose(1, 2)
        k, v = self.kv(ctx).reshape(B, N, 2, self.h, hd).permute(2, 0, 3, 1, 4)
        a = torch.matmul(q, k.transpose(-1, -2)) * (hd ** -0.5) + bias[:, None]
        a = torch.softmax(a, dim=-1)
        return self.o(torch.matmul(a, v).transpose(1, 2).reshape(B, L, D))


class Block(nn.Module):
    def __init__(self, d, heads, ff):
        super().__init__()
        self.n1, self.n2, self.n3 = nn.LayerNorm(d), nn.LayerNorm(d), nn.LayerNorm(d)
        self.sa = Attention(d, heads)
        self.ca = Attention(d, heads)
        self.ff = nn.Sequential(nn.Linear(d, ff), nn.GELU(), nn.Linear(ff, d))

    def forward(self, h, self_bias, tok, cross_bias):
        x = self.n1(h)
        h = h + self.sa(x, x, self_bias)
        h = h + self.ca(self.n2(h), tok, cross_bias)
        return h + self.ff(self.n3(h))


def sinusoid(x, dim):
    """(..., dim) sinusoidal embedding of positions/times x (...)."""
    half = dim // 2
    freq = torch.exp(-math.log(10000.0) * torch.arange(half, dtype=torch.float32) / half)
    a = x[..., None].float() * freq
    return torch.cat([torch.sin(a), torch.cos(a)], -1)


class Denoiser(nn.Module):
    """x0 prediction from (x_t, known, mask, t, text tokens per period)."""

    def __init__(self, cfg):
        super().__init__()
        d, F_, k = cfg["width"], cfg["features"], cfg["downsample"]
        self.k, self.d, self.F = k, d, F_
        # --root-vel world|body (an ablation, off by default, ROOT_VEL): the ground position
        # also in and out as per-frame steps (2 channels each way, in units of the data's
        # step spread); the output path is their running sum, placed where the absolute
        # head's mean is. The absolute head alone rebuilds the path short instead of copying
        # it (tools/denoise_check.py: gain 0.37 on the ground position it is shown). "world":
        # steps in the window's ground frame; "body": x_t's and the output's steps in the
        # frame of each frame's heading (forward / sideways, as HumanML3D's root velocity),
        # turned by the predicted heading before the sum, so a turn's path follows the body
        # (the known path's steps stay in the window's frame).
        rv = cfg.get("root_vel_std")
        self.rv = 2 if rv else 0
        self.rv_body = cfg.get("root_frame") == "body"
        if rv:
            self.register_buffer("rv_std", torch.tensor(rv, dtype=torch.float32),
                                 persistent=False)
        if self.rv_body:                # metres and (sin, cos) from the normalised channels
            mean, std = (torch.tensor(v, dtype=torch.float32) for v in cfg["root_norm"])
            self.register_buffer("root_mean", mean, persistent=False)
            self.register_buffer("root_std", std, persistent=False)
            self.register_buffer("body_step", (std[0:2] * self.rv_std).mean(),
                                 persistent=False)
        self.inp = nn.Linear((3 * F_ + 2 * self.rv) * k, d)
        self.t_mlp = nn.Sequential(nn.Linear(d, d), nn.SiLU(), nn.Linear(d, d))
        self.text = nn.Linear(cfg["text_dim"], d)
        self.slot = nn.Parameter(torch.zeros(len(cfg["slots"]), d))
        self.null = nn.Parameter(torch.zeros(len(cfg["slots"]), d))
        self.sink = nn.Parameter(torch.zeros(1, 1, d))
        self.blocks = nn.ModuleList(Block(d, cfg["heads"], cfg["ff"])
                                    for _ in range(cfg["layers"]))
        self.norm = nn.LayerNorm(d)
        self.out = nn.Linear(d, (F_ + self.rv) * k)
        nn.init.normal_(self.slot, std=0.02)
        nn.init.normal_(self.null, std=0.02)
        nn.init.normal_(self.sink, std=0.02)
        # a residual per-channel filter over frames (made last, so the other weights start
        # as before it existed): the token head alone makes the two frames of a token
        # zig-zag against their neighbours (45x real's energy at 10 Hz). Zero = no filter.
        kc = cfg.get("out_conv", 0)
        self.smooth = nn.Conv1d(F_, F_, kc, groups=F_, bias=False) if kc else None
        if self.smooth is not None:
            nn.init.zeros_(self.smooth.weight)
        # --frame-head W (an ablation, off): a per-frame path around the tokens (the token's
        # state spread over its frames plus that frame's own input, through one hidden layer
        # of W), tried against the short strides; it did not lengthen them (the ground position
        # is rebuilt, not lost in the token: BENCHMARKS.md, eighth session). Zero-initialised
        # last layer: it starts as the token head alone.
        fh = cfg.get("frame_head", 0)
        self.frame_in = nn.Linear(3 * F_, fh) if fh else None
        if fh:
            self.frame_tok = nn.Linear(d, fh * k)
            self.frame_out = nn.Linear(fh, F_)
            nn.init.zeros_(self.frame_out.weight)
            nn.init.zeros_(self.frame_out.bias)
        self.v_param = bool(cfg.get("v_param"))
        if self.v_param:                # the one schedule (core.generate.schedule), as a table
            self.register_buffer("ab", torch.from_numpy(
                alpha_bar(cfg["diffusion_steps"]).astype(np.float32)), persistent=False)

    def forward(self, x_t, known, mask, t, valid, period, text, text_null, text_period):
        """x_t, known, mask: (B, L, F) normalised; t: (B,) in [0, 1); valid: (B, L) 0/1;
        period: (B, L) period index of each frame; text: (B, N, 384) with N = periods x 8;
        text_null: (B, N) 1 where a token is dropped; text_period: (B, N)."""
        B, L, _ = x_t.shape
        k = self.k
        L2 = L // k
        x_in = torch.cat([x_t, known * mask, mask], -1)                     # (B, L, 3F)
        h = self.inp((torch.cat([x_in, self.root_velocities(x_t, known, mask)], -1)
                      if self.rv else x_in).reshape(B, L2, -1))
        pos = torch.arange(L2, device=h.device)
        h = h + sinusoid(pos, self.d)[None] + self.t_mlp(sinusoid(t * 1000.0, self.d))[:, None]
        N = text.shape[1]
        slot = torch.arange(N, device=h.device) % self.slot.shape[0]
        tok = self.text(text) + self.slot[slot][None]
        tok = torch.where(text_null[..., None] > 0.5, self.null[slot][None].expand_as(tok), tok)
        tok = torch.cat([self.sink.expand(B, 1, self.d), tok], 1)
        v2 = valid.reshape(B, L2, k).amax(-1)
        self_bias = ((1.0 - v2) * -1e4)[:, None, :]                        # (B, 1, L2)
        p2 = period.reshape(B, L2, k)
        seen = (p2[..., None] == text_period[:, None, None, :]).float().amax(2)   # (B, L2, N)
        seen = torch.cat([torch.ones(B, L2, 1, device=h.device), seen], -1)
        cross_bias = (1.0 - seen) * -1e4
        for blk in self.blocks:
            h = blk(h, self_bias, tok, cross_bias)
        h = self.norm(h)
        y = self.out(h).reshape(B, L, self.F + self.rv)
        if self.rv:
            y = self.integrate_root(y, valid)
        if self.frame_in is not None:
            hf = self.frame_tok(h).reshape(B, L, -1) + self.frame_in(x_in)
            y = y + self.frame_out(F.gelu(hf))
        if self.smooth is not None:
            r = self.smooth.kernel_size[0] // 2
            yt = F.pad(y.transpose(1, 2), (r, r), mode="replicate")
            y = y + self.smooth(yt).transpose(1, 2)
        if self.v_param:
            # --v-param: x0 = sqrt(ab) x_t + sqrt(1 - ab) y (y = -v): near t = 0 the prediction
            # is the input itself, which an x0 head only approximates (tools/denoise_check.py)
            ab = self.ab[(t * len(self.ab)).round().long()][:, None, None]
            y = ab.sqrt() * x_t + (1 - ab).sqrt() * y
        return y

    def root_velocities(self, x_t, known, mask):
        """(B, L, 4) --root-vel input: the frame-to-frame ground steps of x_t (in its own
        heading's frame with "body") and of the known path (0 where either frame is unknown),
        0 on the first frame."""
        def steps(r):
            d = (r[:, 1:, :2] - r[:, :-1, :2]) / self.rv_std
            return torch.cat([torch.zeros_like(d[:, :1]), d], 1)
        m = mask[:, :, :2]
        both = torch.cat([torch.zeros_like(m[:, :1]), m[:, 1:] * m[:, :-1]], 1)
        own = steps(x_t)
        if self.rv_body:
            own = self.turn(own * self.rv_std * self.root_std[0:2], x_t, -1.0) / self.body_step
        return torch.cat([own, steps(known) * both], -1)

    def turn(self, d, x, sign):
        """Ground steps d (B, L, 2, metres) turned by sign x each frame's heading in x (B, L,
        F normalised): -1 world -> that frame's body frame, +1 back (the rotation of
        core.generate.representation.reframe)."""
        sc = x[..., 3:5].float() * self.root_std[3:5] + self.root_mean[3:5]
        sc = sc / torch.sqrt((sc ** 2).sum(-1, keepdim=True) + 1e-6)
        s, c = sign * sc[..., :1], sc[..., 1:]
        return torch.cat([c * d[..., :1] - s * d[..., 1:], s * d[..., :1] + c * d[..., 1:]], -1)

    def integrate_root(self, y, valid):
        """(B, L, F) from the head's (B, L, F + 2): the ground path as the running sum of the
        predicted steps ("body": turned by the predicted heading first), moved onto the mean
        over the valid frames of the absolute head's path. The sum is fp32 (a bfloat16 sum
        drifts), but under bfloat16 autocast its result is rounded back to the head's dtype
        (a few cm on a long path, as the absolute head's own output): the world-form runs
        were trained so; keeping it fp32 is the next thing to try."""
        if self.rv_body:
            v = self.turn(y[..., self.F:].float() * self.body_step, y, 1.0) / self.root_std[0:2]
        else:
            v = y[..., self.F:].float() * self.rv_std
        v = torch.cat([torch.zeros_like(v[:, :1]), v[:, 1:]], 1)
        path = torch.cumsum(v, 1)
        w = valid[..., None]
        shift = (((y[..., :2].float() - path) * w).sum(1, keepdim=True)
                 / w.sum(1, keepdim=True).clamp_min(1.0))
        return torch.cat([(path + shift).to(y.dtype), y[..., 2:self.F]], -1)


# ---- data ----------------------------------------------------------------------------------
class Data:
    """Training clips as world-frame features, with sampled captions as indices into one table
    of MiniLM vectors; builds batches of every sample kind and mask kind."""

    def __init__(self, cache, work, seed=SEED, log=print, arm_mix=0.0, whole_donors=False):
        self.rng = np.random.default_rng(seed)
        prep = Path(work) / "prep.npz"
        if prep.is_file():
            z = np.load(prep, allow_pickle=False)
            self.feats, self.starts, self.lengths = z["feats"], z["starts"], z["lengths"]
            self.cap, self.table = z["cap"], z["table"]
            self.contents = [str(c) for c in z["contents"]]
            self.comp_text = z["comp_text"]
            self.strings = [str(t) for t in z["strings"]] if "strings" in z else None
            log(f"prepared data from {prep}")
        else:
            self._prepare(cache, prep, log)
        self.mean, self.std, self.vel_std, self.acc_std = self._stats()
        counts = {c: self.contents.count(c) for c in set(self.contents)}
        self.content_count = np.array([counts[c] for c in self.contents], dtype=np.float64)
        self.arm_mix, self.whole_donors = arm_mix, whole_donors
        if arm_mix and self.strings is None:
            raise SystemExit(f"error: {prep} predates --arm-mix (no caption strings); delete it "
                             "to prepare the data again")
        self.mix = self._mixed_pool(log) if arm_mix else None

    def _mixed_pool(self, log, size=20000):
        """Composites of arms the plain ones never show (--arm-mix): per row (base, its
        caption, left donor, its caption, right donor, its caption, global text id), a donor -1
        where the base keeps its own arm. Three kinds, as often each: a walk or run with one
        donor arm and the donor's idle other arm ("hangs relaxed at the side" on a walk); a walk
        or run with each arm from a one-sided donor of that side; a one-sided donor standing
        with its idle arm replaced by another donor's moving arm (waves the left hand and
        raises the right). Global texts are new sentences, encoded here."""
        from core.text.encoder import encode
        rng = np.random.default_rng(SEED + 2)
        side = {}                   # one-sided donors: clip -> the arm it moves
        for i, c in enumerate(self.contents):
            if c not in ARM_DONORS:
                continue
            # the captions' arm texts, not the content's name: a mirrored "bye" keeps its name
            said = [a for a in ARMS if all(self._text(i, k, a) != IDLE[a]
                                           for k in range(CAPTIONS_PER_CLIP))]
            idle = [a for a in ARMS if all(self._text(i, k, a) == IDLE[a]
                                           for k in range(CAPTIONS_PER_CLIP))]
            if len(said) == 1 and len(idle) == 1:
                side[i] = said[0]
        by_arm = {a: [i for i, s in side.items() if s == a] for a in ARMS}
        bases = [i for i, c in enumerate(self.contents) if c in LOCOMOTION]
        rows, strings, one_sided = [], {}, list(side)

        def pick(pool):
            i = pool[int(rng.integers(len(pool)))]
            return i, int(rng.integers(CAPTIONS_PER_CLIP))

        for _ in range(size):
            kind = int(rng.integers(3))
            donors = {}
            if kind == 0:                                     # one donor, both its arms
                b, kb = pick(bases)
                dn = pick(by_arm[ARMS[int(rng.integers(2))]])
                donors = {a: dn for a in ARMS}
                glob = "{} and {}", (b, kb, 0), (*dn, side[dn[0]])
            elif kind == 1:                                   # a donor arm each side
                b, kb = pick(bases)
                donors = {a: pick(by_arm[a]) for a in ARMS}
                glob = ("{}, {} and {}", (b, kb, 0), (*donors["left_arm"], "left_arm"),
                        (*donors["right_arm"], "right_arm"))
            else:                                             # a donor's idle arm replaced
                b, kb = pick(one_sided)
                other = ARMS[1 - ARMS.index(side[b])]
                donors = {other: pick(by_arm[other])}
                glob = "{} and {}", (b, kb, 0), (*donors[other], other)
            t = glob[0].format(*(self._text(i, k, part).rstrip(".") for i, k, part in glob[1:]))
            row = [b, kb] + [v for a in ARMS for v in donors.get(a, (-1, -1))]
            rows.append(row + [strings.setdefault(t, len(self.table) + len(strings))])
        log(f"  arm-mix composites: {len(rows)}, {len(strings)} new sentences to encode")
        self.table = np.concatenate([self.table, encode(list(strings)).astype(np.float32)])
        return np.array(rows, dtype=np.int64)

    def _text(self, i, k, part):
        """The string of clip i's caption k for a slot (0: the global sentence, else a part)."""
        return self.strings[int(self.cap[i, k, 0 if part == 0 else 1 + PARTS.index(part)])]

    def _prepare(self, cache, prep, log):
        from core.text.captions import primary_part, sample_caption
        from core.text.describe import describe
        from core.text.encoder import encode
        t0 = time.perf_counter()
        clips = load(cache, "train")
        log(f"preparing {len(clips)} training clips (features, {CAPTIONS_PER_CLIP} captions "
            f"each)")
        feats, lengths, texts, cap, contents, donor_vp = [], [], {}, [], [], []

        def tid(s):
            return texts.setdefault(s, len(texts))
        rng = np.random.default_rng(SEED)
        for n, c in enumerate(clips):
            m = c.motion
            feats.append(R.encode(m.root_translation, m.rotations, m.fps, m.offsets))
            lengths.append(m.num_frames)
            d = describe(m)
            rows = []
            for _ in range(CAPTIONS_PER_CLIP):
                s = sample_caption(c.labels, d, rng)
                rows.append([tid(s["text"])] + [tid(s["parts"][p]) for p in PARTS])
            cap.append(rows)
            contents.append(c.labels["content"])
            pp = primary_part(c.labels)
            donor_vp.append(pp)
            if n % 500 == 0:
                log(f"  {n}/{len(clips)} clips ({time.perf_counter() - t0:.0f} s)")
        cap = np.array(cap, dtype=np.int64)
        # composite global sentences: "<base caption> and <donor's arm phrase>", per
        # (base caption, donor caption) drawn later: precompute a pool keyed by both ids
        inv = {v: k for k, v in texts.items()}
        bases = [i for i, c in enumerate(contents) if c in LOCOMOTION]
        donors = [i for i, c in enumerate(contents) if c in ARM_DONORS]
        comp = []
        for _ in range(20000):
            b, dn = bases[int(rng.integers(len(bases)))], donors[int(rng.integers(len(donors)))]
            kb, kd = (int(x) for x in rng.integers(CAPTIONS_PER_CLIP, size=2))
            pp = donor_vp[dn]
            if pp not in ARMS:
                continue
            vp = inv[cap[dn, kd, 1 + PARTS.index(pp)]]
            # only the arms the donor moves are pasted; an idle donor arm keeps the base's swing
            moved = sum(1 << k for k, a in enumerate(ARMS)
                        if inv[cap[dn, kd, 1 + PARTS.index(a)]] != IDLE[a])
            comp.append((b, kb, dn, kd, tid(f"{inv[cap[b, kb, 0]]} and {vp}"), moved))
        self.comp_text = np.array(comp, dtype=np.int64)
        strings = sorted(texts, key=texts.get)
        log(f"  encoding {len(strings)} distinct texts")
        self.table = encode(strings).astype(np.float32)
        self.lengths = np.array(lengths, dtype=np.int64)
        self.starts = np.concatenate([[0], np.cumsum(self.lengths)[:-1]])
        self.feats = np.concatenate(feats).astype(np.float32)
        self.cap, self.contents, self.strings = cap, contents, strings
        prep.parent.mkdir(parents=True, exist_ok=True)
        np.savez(prep, feats=self.feats, starts=self.starts, lengths=self.lengths, cap=cap,
                 table=self.table, contents=np.array(contents), comp_text=self.comp_text,
                 strings=np.array(strings))
        log(f"prepared in {time.perf_counter() - t0:.0f} s -> {prep}")

    def _stats(self):
        """Per-channel mean/std of canonical windows (root and heading depend on the crop),
        and the std of their frame-to-frame velocity and acceleration once normalised (the
        fine-tune stage's derivative losses are in those units)."""
        rng = np.random.default_rng(SEED + 1)
        xs = [self.window(int(rng.integers(len(self.lengths))), rng)[0] for _ in range(2000)]
        x = np.concatenate(xs)
        mean, std = x.mean(0), x.std(0)
        std = np.maximum(std, 1e-2)
        mean[R.CONTACTS], std[R.CONTACTS] = 0.5, 0.5
        n = [(w - mean) / std for w in xs]
        vel = np.concatenate([np.diff(w, 1, axis=0) for w in n]).std(0)
        acc = np.concatenate([np.diff(w, 2, axis=0) for w in n]).std(0)
        floor = lambda v: np.maximum(v, 0.1 * np.median(v)).astype(np.float32)  # noqa: E731
        return mean.astype(np.float32), std.astype(np.float32), floor(vel), floor(acc)

    # -- one clip crop in its canonical frame
    def clip(self, i):
        s = self.starts[i]
        return self.feats[s:s + self.lengths[i]]

    def window(self, i, rng, n=None):
        x = self.clip(i)
        n = min(n or CONFIG["window"], len(x))
        s = int(rng.integers(len(x) - n + 1))
        return canonical(x[s:s + n].astype(np.float64)), n

    def caption(self, i, rng):
        return self.cap[i, int(rng.integers(CAPTIONS_PER_CLIP))]

    def pick(self, rng, balance=0.0):
        """A clip index: uniform over clips, or with balance b each clip weighted by
        count(its content) ** -b (b = 0.5: a content's share grows as the square root of its
        clip count, so the 22-clip walk-back is seen 5x more often than uniform sampling)."""
        if not balance:
            return int(rng.integers(len(self.lengths)))
        w = self.content_count ** -balance
        return int(rng.choice(len(w), p=w / w.sum()))

    def donor_run(self, i, n, rng):
        """n frames of clip i from a random start, the clip repeated as often as needed; with
        --whole-donors n is at most the clip's length and the run never wraps."""
        donor = self.clip(i)
        if self.whole_donors:
            s = int(rng.integers(len(donor) - n + 1))
            return donor[s:s + n]
        reps = int(np.ceil(n / len(donor)))
        s = int(rng.integers(len(donor)))
        return np.concatenate([donor] * (reps + 1))[s:s + n]

    def composite_length(self, donors):
        """The window length of a composite with these donor clips: the model's window, or
        with --whole-donors no longer than the shortest donor (a 2.6 s raise repeated over an
        8 s walk raises and drops the arm three times, jumping at each repeat: a wave)."""
        if not self.whole_donors:
            return None
        return min(CONFIG["window"], *(int(self.lengths[d]) for d in donors))

    def mixed(self, rng):
        """One --arm-mix composite (_mixed_pool): its window, length, caption row, pasted arms."""
        b, kb, dl, kl, dr, kr, g = (int(v) for v in self.mix[int(rng.integers(len(self.mix)))])
        xb, n = self.window(b, rng, self.composite_length([d for d in (dl, dr) if d >= 0]))
        row = self.cap[b, kb].copy()
        runs, pasted = {}, []
        for a, dn, kd in (("left_arm", dl, kl), ("right_arm", dr, kr)):
            if dn < 0:
                continue
            if dn not in runs:                  # one donor's two arms move together
                runs[dn] = self.donor_run(dn, n, rng)
            xb[:, R.PART_CHANNELS[a]] = runs[dn][:, R.PART_CHANNELS[a]]
            row[1 + PARTS.index(a)] = self.cap[dn, kd, 1 + PARTS.index(a)]
            pasted.append(a)
        row[0] = g
        return xb, n, row, pasted

    # -- samples
    def sample(self, rng, composites=True, balance=0.0, arm_edits=0.0):
        W = CONFIG["window"]
        kinds = list(P_KIND)
        p = np.array([P_KIND[k] for k in kinds])
        if not composites:
            p[kinds.index("composite")] = 0.0
        kind = kinds[rng.choice(len(kinds), p=p / p.sum())]
        x = np.zeros((W, R.FEATURES))
        period = np.zeros(W, dtype=np.int64)
        text = np.zeros((2, len(SLOTS)), dtype=np.int64)
        periods = 1
        pasted = []
        if kind == "composite" and self.mix is not None and rng.random() < self.arm_mix:
            xb, n, text[0], pasted = self.mixed(rng)
            x[:n] = xb
        elif kind == "composite":
            c = self.comp_text[int(rng.integers(len(self.comp_text)))]
            b, kb, dn, kd, g, moved = (int(v) for v in c)
            xb, n = self.window(b, rng, self.composite_length([dn]))
            arms = self.donor_run(dn, n, rng)
            row = self.cap[b, kb].copy()
            drow = self.cap[dn, kd]
            for k, a in enumerate(ARMS):
                if moved >> k & 1:
                    ch = R.PART_CHANNELS[a]
                    xb[:, ch] = arms[:, ch]
                    row[1 + PARTS.index(a)] = drow[1 + PARTS.index(a)]
                    pasted.append(a)
            row[0] = g
            x[:n], text[0] = xb, row
        elif kind == "sequence":
            a, b = self.pick(rng, balance), self.pick(rng, balance)
            na = int(rng.integers(W // 4, 3 * W // 4))
            xa, na = self.window(a, rng, na)
            xb, nb = self.window(b, rng, W - na)
            xb = join(xa, xb)
            n = na + nb
            x[:na], x[na:n] = xa, xb
            period[na:] = 1
            text[0], text[1] = self.caption(a, rng), self.caption(b, rng)
            periods = 2
        else:
            i = self.pick(rng, balance)
            xa, n = self.window(i, rng)
            x[:n], text[0] = xa, self.caption(i, rng)
        valid = np.zeros(W, dtype=np.float32)
        valid[:n] = 1.0
        period[n:] = period[n - 1]
        if arm_edits and pasted and rng.random() < arm_edits:    # stage 1 draws as before
            mask = arm_edit_mask(rng, n, W, pasted)
        else:
            mask = sample_mask(rng, n, W)
        null = np.zeros((2, len(SLOTS)), dtype=np.float32)
        u = rng.random()
        if u < 0.10:
            null[:] = 1.0                                     # unconditional
        else:
            null[:, 0] = rng.random(2) < 0.25                 # parts only
            null[:, 1:] = rng.random((2, len(SLOTS) - 1)) < 0.15
            if rng.random() < 0.15:
                null[:, 1:] = 1.0                             # global text only
        null[periods:] = 1.0
        tperiod = np.repeat(np.arange(2), len(SLOTS))
        if periods == 1:
            tperiod[len(SLOTS):] = 5                          # never attended
        return x, valid, period, text.reshape(-1), null.reshape(-1), tperiod, mask

    def batch(self, rng, size, composites=True, balance=0.0, arm_edits=0.0):
        cols = list(zip(*[self.sample(rng, composites, balance, arm_edits)
                          for _ in range(size)]))
        x, valid, period, text, null, tperiod, mask = (np.stack(c) for c in cols)
        x = (x - self.mean) / self.std
        return {"x0": torch.from_numpy(x.astype(np.float32)),
                "valid": torch.from_numpy(valid),
                "period": torch.from_numpy(period),
                "text": torch.from_numpy(self.table[text]),
                "text_null": torch.from_numpy(null),
                "text_period": torch.from_numpy(tperiod),
                "mask": torch.from_numpy(mask.astype(np.float32))}


def canonical(x):
    """A feature window moved so its first frame is at the origin facing -Y."""
    return R.reframe(x, *R.frame_of(x))


def join(xa, xb, blend=8):
    """xb (canonical) placed to continue from xa's last frame, the first `blend` frames of xb
    cross-faded from xa's last pose: an "A, then B" sample."""
    y = R.unframe(xb, *R.frame_of(xa, -1))
    k = min(blend, len(y))
    w = ((np.arange(k) + 1) / (k + 1))[:, None]
    keep = np.r_[2:R.FEATURES]                    # poses and height fade; x, y continue
    y[:k, keep] = (1 - w) * xa[-1, keep] + w * y[:k, keep]
    return y


def arm_edit_mask(rng, n, W, arms):
    """A regional edit of a composite's pasted arms: the body around them is known, yet says
    nothing of what they do (a wave donor on a walk), so only the text can; plain clips'
    edits let the known body predict the arm (a walk's swing) and the text goes unheard."""
    m = np.zeros((W, R.FEATURES), dtype=bool)
    m[:n] = True
    a = int(rng.integers(0, max(1, n // 2)))
    b = int(rng.integers(min(n, a + 20), n + 1))
    m[a:b, R.part_mask(arms)] = False
    return m


def sample_mask(rng, n, W):
    """(W, F) known-value mask of one of the product's uses, inside the first n frames."""
    m = np.zeros((W, R.FEATURES), dtype=bool)
    u = rng.random()
    if u < 0.35:
        return m                                              # free generation
    if u < 0.50:                                              # path (and facing)
        m[:n, 0:2] = True
        if rng.random() < 0.5:
            m[:n, R.HEADING] = True
        return m
    if u < 0.70:                                              # regional edit
        k = int(rng.integers(1, 4))
        parts = rng.choice(len(PARTS), size=k, replace=False)
        a = int(rng.integers(0, max(1, n - 10)))
        b = int(rng.integers(a + 10, n + 1)) if a + 10 <= n else n
        m[:n] = True
        ch = R.part_mask([PARTS[p] for p in parts])
        m[a:b, ch] = False
        return m
    if u < 0.82:                                              # keyframes
        k = int(rng.integers(1, 6))
        m[rng.choice(n, size=min(k, n), replace=False)] = True
        return m
    if u < 0.94:                                              # prefix (long motions), suffix
        k = int(rng.integers(4, min(60, n - 1) + 1)) if n > 5 else 1
        m[:k] = True
        if rng.random() < 0.3:
            m[n - int(rng.integers(1, 20)):n] = True
        return m
    m[[0, n - 1]] = True                                      # start and end poses
    return m


# ---- training ----------------------------------------------------------------------------
def loss_fn(model, b, ab, rng_t, deriv=None, bf16=False):
    """x0 MSE (known channels at 0.1, root and heading at 2x) plus a velocity MSE. deriv =
    (vel_std, acc_std) tensors: the fine-tune stage's velocity and acceleration errors in
    units of the data's own per-channel derivative spread instead, so a channel that moves
    slowly (the root) is not free to jitter. bf16: the network's forward pass under bfloat16
    autocast (weights, optimiser and the loss stay fp32)."""
    x0, mask, valid = b["x0"], b["mask"], b["valid"]
    B = x0.shape[0]
    t = torch.from_numpy(rng_t.integers(0, len(ab), size=B))
    a = torch.from_numpy(ab.astype(np.float32))[t][:, None, None]
    noise = torch.randn(x0.shape, generator=None)
    x_t = a.sqrt() * x0 + (1 - a).sqrt() * noise
    with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
        pred = model(x_t, x0, mask, t.float() / len(ab), valid, b["period"], b["text"],
                     b["text_null"], b["text_period"])
    pred = pred.float()
    w = (1.0 - 0.9 * mask) * valid[..., None]
    w = w * CHANNEL_WEIGHT
    err = (pred - x0) ** 2
    vel = ((pred[:, 1:] - pred[:, :-1]) - (x0[:, 1:] - x0[:, :-1])) ** 2
    wv = w[:, 1:] * valid[:, :-1, None]
    if deriv is None:
        return (err * w).sum() / w.sum() + (vel * wv).sum() / wv.sum()
    vel_std, acc_std = deriv
    d2 = lambda y: y[:, 2:] - 2 * y[:, 1:-1] + y[:, :-2]  # noqa: E731
    acc = ((d2(pred) - d2(x0)) / acc_std) ** 2
    wa = wv[:, 1:] * valid[:, :-2, None]
    return ((err * w).sum() / w.sum() + DERIV_WEIGHT * (vel / vel_std ** 2 * wv).sum() / wv.sum()
            + DERIV_WEIGHT * (acc * wa).sum() / wa.sum())


CHANNEL_WEIGHT = torch.ones(R.FEATURES)
CHANNEL_WEIGHT[0:5] = 2.0           # root and heading (GMD: extra weight on the root)
STEPS = 24000
FINETUNE_STEPS = 6000
FINETUNE_BALANCE = 0.5
FINETUNE_ARM_EDITS = 0.5            # share of composites trained as an edit of their arms
DERIV_WEIGHT = 0.05                 # fine-tune: each derivative term about the x0 term's size


def optimise(model, opt, params, b, ab, rng, deriv=None, bf16=False):
    """One optimisation step on batch b (gradients clipped to norm 1); returns the loss."""
    loss = loss_fn(model, b, ab, rng, deriv, bf16)
    opt.zero_grad()
    loss.backward()
    torch.nn.utils.clip_grad_norm_(params, 1.0)
    opt.step()
    return loss


def bf16_units():
    """Whether this CPU runs bfloat16 matmuls natively (oneDNN: AVX-512 BF16 or AMX)."""
    return torch.ops.mkldnn._is_mkldnn_bf16_supported()


def compiled(model, on):
    """The model's forward pass compiled by torch.compile (inductor: fused CPU kernels,
    --time-steps), or the model itself. Weights and state_dict stay the model's own."""
    if not on:
        return model
    if not any(shutil.which(c) for c in (os.environ.get("CXX", ""), "g++", "clang++") if c):
        raise SystemExit("error: torch.compile needs a C++ compiler (g++ or clang++, or $CXX); "
                         "install one, or pass --no-compile (eager: slower, and the weights "
                         "differ from the shipped ones in their last bits)")
    return torch.compile(model)


def network_config(args, data):
    """CONFIG with the shape flags of this run (ablations: --downsample, --out-conv,
    --v-param, --frame-head, --root-vel, which keeps the Data's step spread and, for "body",
    the ground position and heading's normalisation)."""
    cfg = dict(CONFIG, downsample=args.downsample, out_conv=args.out_conv)
    if args.v_param:
        cfg["v_param"] = True
    if args.frame_head:
        cfg["frame_head"] = args.frame_head
    if args.root_vel != "off":
        cfg["root_vel_std"] = [float(v) for v in data.vel_std[0:2]]
    if args.root_vel == "body":
        cfg["root_frame"] = "body"
        cfg["root_norm"] = [[float(v) for v in a[0:5]] for a in (data.mean, data.std)]
    return cfg


def recorded_root_vel(recipe):
    """A checkpoint recipe's --root-vel form: the first runs with the flag recorded it as a
    bool (True: world), runs before it not at all (off)."""
    v = recipe.get("root_vel", "off")
    return {True: "world", False: "off"}.get(v, v)


def _lr(base, step, steps, warmup):
    return base * min(1.0, (step + 1) / warmup) * 0.5 * (1 + math.cos(math.pi * step / steps))


class Stage:
    """One optimisation stage: its checkpoint (resumable: every step's randomness is a
    function of seed, stage and step), schedule and loss."""

    def __init__(self, name, ckpt, steps, lr, warmup, deriv=None, train_filter=False,
                 balance=0.0, arm_edits=0.0):
        self.name, self.ckpt, self.steps, self.lr, self.warmup = name, ckpt, steps, lr, warmup
        self.deriv, self.train_filter, self.balance = deriv, train_filter, balance
        self.arm_edits = arm_edits


def run_stage(stage, model, ema, data, ab, args, index, start=None):
    params = [p for n, p in model.named_parameters()
              if stage.train_filter or not n.startswith("smooth.")]
    opt = torch.optim.AdamW(params, lr=stage.lr, weight_decay=0.01)
    step, elapsed, st = 0, 0.0, None
    recipe = {"steps": stage.steps, "lr": stage.lr, "batch": args.batch, "bf16": args.bf16,
              "balance": stage.balance, "composites": not args.no_composites,
              "compile": args.compile, "downsample": args.downsample, "arm_mix": args.arm_mix,
              "whole_donors": args.whole_donors, "v_param": args.v_param,
              "frame_head": args.frame_head, "root_vel": args.root_vel}
    fwd = compiled(model, args.compile)
    if stage.ckpt.is_file() and not args.fresh:
        st = torch.load(stage.ckpt, weights_only=False)
        # recorded since these were fixed: downsample 2, no arm mix, donors repeated
        saved = {"downsample": 2, "arm_mix": 0.0, "whole_donors": False, "v_param": False,
                 "frame_head": 0, "root_vel": "off", **(st.get("recipe") or {})}
        saved["root_vel"] = recorded_root_vel(saved)
        if saved != recipe:
            raise SystemExit(f"error: {stage.ckpt} is from another training recipe "
                             f"({st.get('recipe')}, this run: {recipe}); pass --fresh to "
                             f"start over or --work DIR for a new folder")
        try:
            model.load_state_dict(st["model"], strict=False)   # stage 1 predates the filter
            ema.load_state_dict(st["ema"], strict=False)
        except RuntimeError as e:       # another --out-conv: the same recipe, other shapes
            raise SystemExit(f"error: {stage.ckpt} holds a network of other shapes "
                             f"({str(e).splitlines()[-1].strip()}); pass --fresh to start "
                             f"over or --work DIR for a new folder") from None
        opt.load_state_dict(st["opt"])
        step, elapsed = st["step"], st["elapsed"]
        print(f"{stage.name}: resumed from {stage.ckpt} at step {step}", flush=True)
    elif start is not None:
        model.load_state_dict(start["model"], strict=False)
        ema.load_state_dict(start["ema"], strict=False)
    t_last = time.perf_counter()
    last_save = t_last
    losses = []
    snapshots = {int(v) for v in args.snapshots.split(",") if v.strip()} if index == 0 else set()
    stop = min(stage.steps, args.stop_at or stage.steps) if index == 0 else stage.steps
    while step < stop:
        rng = np.random.default_rng([SEED, step] if index == 0 else [SEED, index, step])
        torch.manual_seed(SEED * 100003 + step + 7919 * index)
        b = data.batch(rng, args.batch, composites=not args.no_composites,
                       balance=stage.balance, arm_edits=stage.arm_edits)
        lr = _lr(stage.lr, step, stage.steps, stage.warmup)
        for g in opt.param_groups:
            g["lr"] = lr
        model.train()
        loss = optimise(fwd, opt, params, b, ab, rng, stage.deriv, args.bf16)
        with torch.no_grad():
            decay = min(0.999, (1 + step) / (10 + step))
            for pe, pm in zip(ema.parameters(), model.parameters()):
                pe.mul_(decay).add_(pm.detach(), alpha=1 - decay)
        losses.append(loss.item())
        step += 1
        now = time.perf_counter()
        elapsed += now - t_last
        t_last = now
        if step % 50 == 0 or step == stage.steps:
            rate = elapsed / step
            print(f"{stage.name} step {step}/{stage.steps} loss {np.mean(losses[-50:]):.4f} "
                  f"lr {lr:.2e} {elapsed / 60:.1f} min, ETA {(stage.steps - step) * rate / 60:.1f}"
                  f" min", flush=True)
        if now - last_save > 300 or step == stop:
            torch.save({"model": model.state_dict(), "ema": ema.state_dict(),
                        "opt": opt.state_dict(), "step": step, "elapsed": elapsed,
                        "recipe": recipe, "final_loss": float(np.mean(losses[-200:]))},
                       stage.ckpt)
            last_save = now
        if step in snapshots:           # for ablations at equal steps and schedule
            torch.save({"ema": ema.state_dict(), "step": step, "elapsed": elapsed},
                       stage.ckpt.with_name(f"{stage.ckpt.stem}-{step}.pt"))
    # a rerun that resumes a finished stage reports the loss its checkpoint recorded
    final = float(np.mean(losses[-200:])) if losses else (st.get("final_loss") if st else None)
    return step, elapsed, final


def train(args):
    torch.manual_seed(SEED)
    torch.set_num_threads(args.threads)
    work = Path(args.work)
    work.mkdir(parents=True, exist_ok=True)
    data = Data(args.cache, work, arm_mix=args.arm_mix, whole_donors=args.whole_donors)
    cfg = network_config(args, data)
    model = Denoiser(cfg)
    ema = Denoiser(cfg)
    ema.load_state_dict(model.state_dict())
    ab = alpha_bar(cfg["diffusion_steps"])
    tag = "-nocomp" if args.no_composites else ""
    deriv = (torch.from_numpy(data.vel_std), torch.from_numpy(data.acc_std))
    stages = [Stage("stage 1", work / f"checkpoint{tag}.pt", args.steps, args.lr, 500),
              Stage("stage 2 (fine-tune)", work / f"checkpoint{tag}-ft.pt",
                    args.finetune_steps, args.lr / 2, 100, deriv=deriv, train_filter=True,
                    balance=args.finetune_balance, arm_edits=FINETUNE_ARM_EDITS)]
    params = sum(p.numel() for p in model.parameters())
    print(f"generator: {params / 1e6:.2f} M parameters, {args.steps} + {args.finetune_steps} "
          f"steps of {args.batch} windows x {cfg['window']} frames"
          f"{', bfloat16 autocast' if args.bf16 else ''}", flush=True)
    done = []
    for i, stage in enumerate(stages):
        if stage.steps <= 0:
            continue
        start = {"model": model.state_dict(), "ema": ema.state_dict()} if i else None
        step, elapsed, final = run_stage(stage, model, ema, data, ab, args, i, start)
        if step < stage.steps:
            print(f"stopped at step {step} (--stop-at); checkpoint {stage.ckpt}", flush=True)
            return
        done.append({"steps": step, "minutes": round(elapsed / 60, 1), "final_loss": final})
    cfg.update({"mean": data.mean.tolist(), "std": data.std.tolist(),
                "trained": {"stages": done, "batch": args.batch,
                            "minutes": round(sum(d["minutes"] for d in done), 1),
                            "composites": not args.no_composites, "threads": args.threads,
                            "bf16": args.bf16, "parameters": params}})
    export(ema.eval(), cfg, Path(args.out), data)


# ---- export --------------------------------------------------------------------------------
INPUTS = ("x_t", "known", "mask", "t", "valid", "period", "text", "text_null", "text_period")


def example_inputs(cfg, B=2, L=40, P=2, seed=0):
    g = torch.Generator().manual_seed(seed)
    F_ = cfg["features"]
    N = P * len(cfg["slots"])
    mask = (torch.rand(B, L, F_, generator=g) < 0.3).float()
    return (torch.randn(B, L, F_, generator=g), torch.randn(B, L, F_, generator=g), mask,
            torch.rand(B, generator=g), torch.ones(B, L),
            (torch.arange(L) >= L // 2).long()[None].repeat(B, 1),
            F.normalize(torch.randn(B, N, cfg["text_dim"], generator=g), dim=-1),
            (torch.rand(B, N, generator=g) < 0.2).float(),
            torch.arange(N)[None].repeat(B, 1) // len(cfg["slots"]))


def export(model, cfg, out, data=None):
    """ONNX + config.json + reference outputs of the torch model (the test compares the ONNX
    run with these, so no test needs torch)."""
    out.mkdir(parents=True, exist_ok=True)
    ex = example_inputs(cfg)
    path = out / "generator.onnx"
    dyn = {"x_t": {0: "B", 1: "L"}, "known": {0: "B", 1: "L"}, "mask": {0: "B", 1: "L"},
           "t": {0: "B"}, "valid": {0: "B", 1: "L"}, "period": {0: "B", 1: "L"},
           "text": {0: "B", 1: "N"}, "text_null": {0: "B", 1: "N"},
           "text_period": {0: "B", 1: "N"}, "x0": {0: "B", 1: "L"}}
    fp32 = out / "generator-fp32.onnx"
    with torch.no_grad():
        torch.onnx.export(model, ex, str(fp32), input_names=list(INPUTS), output_names=["x0"],
                          dynamic_axes=dyn, opset_version=17, dynamo=False)
        ref = model(*ex).numpy()
    # int8 weight storage (fp32 arithmetic) keeps the extension zip within its budget; the
    # input and output projections stay fp32: their error lands straight on the motion.
    heads = (model.inp, model.out) + ((model.frame_in, model.frame_out)
                                      if model.frame_in is not None else ())
    quantize_weights_int8(fp32, path, keep=[(m.in_features, m.out_features) for m in heads])
    fp32.unlink()
    np.savez(out / "reference.npz", **{k: v.numpy() for k, v in zip(INPUTS, ex)}, x0=ref)
    (out / "config.json").write_text(json.dumps(cfg, indent=1) + "\n")
    print(f"exported {path} ({path.stat().st_size / 2**20:.1f} MiB)", flush=True)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="python -m models.training.generator",
                                 description=__doc__.splitlines()[0])
    ap.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    ap.add_argument("--out", default=str(GENERATOR_DIR))
    ap.add_argument("--work", default=str(Path(DEFAULT_CACHE) / "generator"),
                    help="prepared data and checkpoints (outside the repository)")
    ap.add_argument("--steps", type=int, default=STEPS)
    ap.add_argument("--finetune-steps", type=int, default=FINETUNE_STEPS,
                    help="stage 2: derivative losses and the output filter (0: none)")
    ap.add_argument("--finetune-balance", type=float, default=FINETUNE_BALANCE,
                    help="stage 2: clip weight count(content) ** -B (0: uniform over clips)")
    ap.add_argument("--batch", type=int, default=48)
    ap.add_argument("--downsample", type=int, default=CONFIG["downsample"],
                    help="frames per token (the window's length must divide by it)")
    ap.add_argument("--out-conv", type=int, default=CONFIG["out_conv"],
                    help="frames of the output's learned filter (odd; 0: none)")
    ap.add_argument("--lr", type=float, default=4e-4)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--fp32", dest="bf16", action="store_false",
                    help="no bfloat16 autocast (the default where the CPU has bf16 units: "
                         "1.8x faster steps on this machine's AMX, --time-steps)")
    ap.add_argument("--no-compile", dest="compile", action="store_false",
                    help="eager forward pass (torch.compile is the default: faster steps "
                         "after a minute of compiling a stage, --time-steps)")
    ap.add_argument("--no-composites", action="store_true", help="ablation: no composites")
    ap.add_argument("--arm-mix", type=float, default=ARM_MIX,
                    help="share of composites that mix arms (two donors, a donor's idle arm)")
    ap.add_argument("--v-param", action="store_true",
                    help="the network predicts -v: x0 = sqrt(ab) x_t + sqrt(1 - ab) output")
    ap.add_argument("--frame-head", type=int, default=0,
                    help="width of a per-frame path around the tokens (0: none)")
    ap.add_argument("--root-vel", nargs="?", const="world", default=ROOT_VEL,
                    choices=("off", "world", "body"),
                    help="the ground position also in and out as per-frame steps, in the "
                         "window's ground frame (world; the flag alone) or each frame's "
                         "heading's (body); off: absolute only")
    ap.add_argument("--whole-donors", action="store_true",
                    help="composites no longer than their donor clips (no repeated donor)")
    ap.add_argument("--fresh", action="store_true", help="ignore a checkpoint, start over")
    ap.add_argument("--stop-at", type=int, default=0, help="stop early at this step (ablations)")
    ap.add_argument("--snapshots", default="1500", help="steps at which to keep EMA snapshots")
    ap.add_argument("--checkpoint", default="", help="with --export-only: this file")
    ap.add_argument("--export-only", action="store_true", help="export the checkpoint as it is")
    ap.add_argument("--time-steps", type=int, default=0,
                    help="only time N training steps in fp32, bfloat16 and bfloat16 compiled, "
                         "then stop")
    args = ap.parse_args(argv)
    args.bf16 = args.bf16 and bf16_units()
    if args.downsample < 1 or CONFIG["window"] % args.downsample:
        ap.error(f"--downsample {args.downsample}: must divide the window of "
                 f"{CONFIG['window']} frames")
    if args.out_conv < 0 or (args.out_conv and args.out_conv % 2 == 0):
        ap.error(f"--out-conv {args.out_conv}: must be 0 or odd")
    if args.v_param and args.root_vel == "body":
        ap.error("--root-vel body turns the steps by the predicted heading, which --v-param's "
                 "output is not")
    if args.export_only:
        return export_checkpoint(args)
    if args.time_steps:
        return time_steps(args)
    train(args)
    return 0


def time_steps(args):
    """Seconds per training step (median over N steps after two warm-ups): fp32, bfloat16,
    and bfloat16 with the forward pass compiled (the first compiled step also compiles)."""
    torch.set_num_threads(args.threads)
    data = Data(args.cache, Path(args.work))
    ab = alpha_bar(CONFIG["diffusion_steps"])
    rng = np.random.default_rng(SEED)
    batches = [data.batch(rng, args.batch) for _ in range(args.time_steps + 2)]
    for name, bf16, comp in (("fp32", False, False), ("bfloat16", True, False),
                             ("bfloat16 + torch.compile", True, True)):
        if bf16 and not bf16_units():
            print(f"{name}: this CPU has no bf16 units")
            continue
        torch.manual_seed(SEED)
        model = Denoiser(network_config(args, data))
        opt = torch.optim.AdamW(model.parameters(), lr=1e-4)
        fwd = compiled(model, comp)
        times = []
        for b in batches:
            t0 = time.perf_counter()
            optimise(fwd, opt, list(model.parameters()), b, ab, rng, bf16=bf16)
            times.append(time.perf_counter() - t0)
        print(f"{name}: {np.median(times[2:]):.3f} s a step of {args.batch} windows "
              f"({args.threads} threads; first step {times[0]:.1f} s)", flush=True)
    return 0


def export_checkpoint(args):
    work = Path(args.work)
    data = Data(args.cache, work)
    ckpt = args.checkpoint or work / ("checkpoint" + ("-nocomp" if args.no_composites else "")
                                      + ".pt")
    st = torch.load(ckpt, weights_only=False)
    # world and body have the same shapes: a mismatch would load and export a wrong network
    if "recipe" in st and recorded_root_vel(st["recipe"]) != args.root_vel:
        raise SystemExit(f"error: {ckpt} was trained with --root-vel "
                         f"{recorded_root_vel(st['recipe'])}; pass that instead of "
                         f"{args.root_vel}")
    cfg = network_config(args, data)
    ema = Denoiser(cfg)
    ema.load_state_dict(st["ema"], strict=False)        # a stage-1 file has no filter
    cfg.update({"mean": data.mean.tolist(), "std": data.std.tolist(),
                "trained": {"steps": st["step"], "batch": args.batch,
                            "minutes": round(st["elapsed"] / 60, 1),
                            "composites": not args.no_composites, "threads": args.threads,
                            "parameters": sum(p.numel() for p in ema.parameters())}})
    export(ema.eval(), cfg, Path(args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
