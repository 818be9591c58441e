"""Train the evaluators on real clips only, and export them to ONNX (torch: training env only).

    .venv-train/bin/python -m models.training.evaluators [--cache DIR] [--out models/evaluators]
        [--what classifier|retrieval|all] [--epochs N]

classifier.onnx: features (B, T, 137) -> embedding (B, 256) and logits for content, style and
    the part-activity groups of core.activity; its test-split accuracy is printed and stored in
    models/evaluators/evaluators.json.
retrieval.onnx / text_projection.onnx: a TMR-style contrastive text-motion model (InfoNCE) on
    the training captions (core.text.captions), text side on the shipped MiniLM embeddings.
Scoring (core.evaluate) needs only onnxruntime.
"""
import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

sys.path.insert(0, str(Path(__file__).resolve().parents[2]))  # the repository, for `core`
from core.paths import EVALUATORS_DIR  # noqa: E402

from core import activity  # noqa: E402
from core.dataset import DEFAULT_CACHE, load  # noqa: E402
from core.features import FEATURE_DIM, motion_features  # noqa: E402
from core.metrics import r_precision  # noqa: E402
from core.text.vocabulary import STYLE_OF_LABEL  # noqa: E402

SEED = 0
MAX_FRAMES = 160            # 8 s at the evaluator's 20 fps: longer motions are cropped
EMBED = 256
STYLES = tuple(sorted(set(STYLE_OF_LABEL.values())))
HEADS = {"content": activity.CONTENTS, "style": STYLES, **activity.GROUPS}


class MotionEncoder(nn.Module):
    """Temporal conv net (two stride-2 layers keep it cheap on a CPU) with masked mean + max
    pooling; input normalised inside."""

    def __init__(self, mean, std, width=128):
        super().__init__()
        self.register_buffer("mean", torch.as_tensor(mean, dtype=torch.float32))
        self.register_buffer("std", torch.as_tensor(std, dtype=torch.float32))
        # (in, out, kernel, stride)
        self.convs = nn.ModuleList([
            nn.Conv1d(FEATURE_DIM, width, 5, 1, 2),
            nn.Conv1d(width, width, 5, 2, 2),
            nn.Conv1d(width, EMBED, 5, 2, 2),
            nn.Conv1d(EMBED, EMBED, 3, 1, 1),
        ])
        self.drop = nn.Dropout(0.1)
        self.out = nn.Linear(2 * EMBED, EMBED)

    def forward(self, x, mask):
        x = (x - self.mean) / self.std
        m = mask[:, None, :]
        h = x.transpose(1, 2) * m
        for conv in self.convs:
            h = F.gelu(conv(h))
            if conv.stride[0] == 2:
                m = m[:, :, ::2]
            h = self.drop(h * m)
        mean = h.sum(-1) / m.sum(-1).clamp(min=1.0)
        mx = (h - (1.0 - m) * 1e4).amax(-1)
        return self.out(torch.cat([mean, mx], -1))


class Classifier(nn.Module):
    def __init__(self, mean, std):
        super().__init__()
        self.encoder = MotionEncoder(mean, std)
        self.heads = nn.ModuleDict({k: nn.Linear(EMBED, len(v)) for k, v in HEADS.items()})

    def forward(self, x, mask):
        e = self.encoder(x, mask)
        h = F.gelu(e)
        return (e,) + tuple(self.heads[k](h) for k in HEADS)


def targets(labels):
    style = STYLE_OF_LABEL.get(labels["style"], labels["style"])
    act = activity.content_activity(labels["content"], labels.get("mirrored", False))
    out = {"content": activity.CONTENTS.index(labels["content"]), "style": STYLES.index(style)}
    out.update({g: activity.GROUPS[g].index(act[g]) for g in activity.GROUPS})
    return out


def featurise(clips):
    feats = [motion_features(c.motion) for c in clips]
    return feats, [targets(c.labels) for c in clips]


IGNORE = -100                # no target for this head (cross-entropy's ignore_index)
LOCOMOTION_BASES = ("walk", "run", "dash", "walk-back", "walk-left", "walk-right",
                    "walk-turn-left", "walk-turn-right")
ARM_DONORS = ("wave-left-hand", "wave-right-hand", "wave-both-hands", "raise-up-left-hand",
              "raise-up-right-hand", "raise-up-both-hands", "bye", "byebye")


def composites(clips, n, seed):
    """Compositions the data never shows together: a locomotion clip whose arms are pasted
    from a wave/raise clip (looped to length). Without them the part heads learn shortcuts
    (a walking body reads as "arms idle", waving arms as "standing"). Content and style have
    no target here; arm classes come from the donor, locomotion and torso from the base."""
    from core.generate.retrieval import loop_to_length, paste_parts
    rng = np.random.default_rng(seed)
    bases = [c for c in clips if c.labels["content"] in LOCOMOTION_BASES]
    donors = [c for c in clips if c.labels["content"] in ARM_DONORS]
    feats, tg = [], []
    for _ in range(n):
        base, donor = bases[rng.integers(len(bases))], donors[rng.integers(len(donors))]
        a_base = activity.content_activity(base.labels["content"], base.labels["mirrored"])
        a_don = activity.content_activity(donor.labels["content"], donor.labels["mirrored"])
        arms = [g for g in ("left_arm", "right_arm") if a_don[g] != "idle"]
        motion = paste_parts(base.motion, loop_to_length(donor.motion, base.motion.num_frames),
                             arms, (0, base.motion.num_frames))
        t = {"content": IGNORE, "style": IGNORE}
        t.update({g: activity.GROUPS[g].index(a_base[g]) for g in activity.GROUPS})
        t.update({g: activity.GROUPS[g].index(a_don[g]) for g in arms})
        feats.append(motion_features(motion))
        tg.append(t)
    return feats, tg


def batches(feats, tg, batch, rng, train):
    order = rng.permutation(len(feats)) if train else np.arange(len(feats))
    for i in range(0, len(order), batch):
        idx = order[i:i + batch]
        crops = []
        for k in idx:
            f = feats[k]
            if len(f) > MAX_FRAMES:
                s = rng.integers(0, len(f) - MAX_FRAMES + 1) if train else (len(f) - MAX_FRAMES) // 2
                f = f[s:s + MAX_FRAMES]
            crops.append(f)
        T = max(len(f) for f in crops)
        x = np.zeros((len(idx), T, FEATURE_DIM), np.float32)
        mask = np.zeros((len(idx), T), np.float32)
        for b, f in enumerate(crops):
            x[b, :len(f)] = f
            mask[b, :len(f)] = 1.0
        y = {k: torch.as_tensor([tg[j][k] for j in idx]) for k in HEADS}
        yield torch.from_numpy(x), torch.from_numpy(mask), y, idx


def evaluate(model, feats, tg):
    model.eval()
    right = {k: 0 for k in HEADS}
    count = {k: 0 for k in HEADS}
    with torch.no_grad():
        for x, mask, y, _ in batches(feats, tg, 64, np.random.default_rng(0), False):
            outs = model(x, mask)[1:]
            for k, o in zip(HEADS, outs):
                valid = y[k] != IGNORE
                right[k] += int((o.argmax(-1) == y[k])[valid].sum())
                count[k] += int(valid.sum())
    return {k: right[k] / count[k] for k in HEADS if count[k]}


def train_classifier(cache, out_dir, epochs):
    t0 = time.time()
    train, val, test = (load(cache, s) for s in ("train", "val", "test"))
    ftr, ttr = featurise(train)
    fva, tva = featurise(val)
    fte, tte = featurise(test)
    allf = np.concatenate(ftr)
    mean, std = allf.mean(0), allf.std(0) + 1e-3
    # compositions: drawn from each split's own clips, so test composites stay held out
    ctr, cttr = composites(train, len(train) // 2, SEED)
    cva, ctva = composites(val, 300, SEED + 1)
    cte, ctte = composites(test, 300, SEED + 2)
    ftr, ttr = ftr + ctr, ttr + cttr
    print(f"features: {len(ftr)} train (with {len(ctr)} composites) / {len(fva)} val / "
          f"{len(fte)} test clips ({time.time() - t0:.0f} s)", flush=True)
    model = Classifier(mean, std)
    opt = torch.optim.AdamW(model.parameters(), lr=2e-3, weight_decay=1e-2)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, 2e-3, total_steps=epochs * (len(ftr) // 32 + 1))
    rng = np.random.default_rng(SEED)
    best, best_state = -1.0, None
    for ep in range(epochs):
        model.train()
        for x, mask, y, _ in batches(ftr, ttr, 32, rng, True):
            outs = model(x, mask)[1:]
            loss = sum(F.cross_entropy(o, y[k], label_smoothing=0.05, ignore_index=IGNORE)
                       for k, o in zip(HEADS, outs))
            opt.zero_grad()
            loss.backward()
            opt.step()
            sched.step()
        acc = evaluate(model, fva, tva)
        comp = evaluate(model, cva, ctva)
        score = np.mean(list(acc.values()) + list(comp.values()))
        if score > best:
            best, best_state = score, {k: v.clone() for k, v in model.state_dict().items()}
        print(f"epoch {ep + 1}/{epochs} loss {loss.item():.3f} val " +
              " ".join(f"{k} {v:.3f}" for k, v in acc.items()) + " | composites " +
              " ".join(f"{k} {v:.3f}" for k, v in comp.items()), flush=True)
    model.load_state_dict(best_state)
    test_acc = evaluate(model, fte, tte)
    comp_acc = evaluate(model, cte, ctte)
    print("test accuracy: " + " ".join(f"{k} {v:.3f}" for k, v in test_acc.items()))
    print("test composites (locomotion + pasted arms): " +
          " ".join(f"{k} {v:.3f}" for k, v in comp_acc.items()))
    export(model, out_dir / "classifier.onnx", ["embedding"] + [f"logits_{k}" for k in HEADS])
    return {"test_accuracy": test_acc, "test_composite_accuracy": comp_acc,
            "val_accuracy": evaluate(model, fva, tva),
            "clips": {"train": len(ftr), "val": len(fva), "test": len(fte)},
            "seconds": round(time.time() - t0, 1)}


class TextProjection(nn.Module):
    def __init__(self, dim=384):
        super().__init__()
        self.net = nn.Sequential(nn.Linear(dim, 512), nn.GELU(), nn.Linear(512, EMBED))

    def forward(self, t):
        return F.normalize(self.net(t), dim=-1)


class MotionProjection(nn.Module):
    def __init__(self, mean, std):
        super().__init__()
        self.encoder = MotionEncoder(mean, std)

    def forward(self, x, mask):
        return F.normalize(self.encoder(x, mask), dim=-1)


CAPTIONS_PER_CLIP = 8


def clip_captions(clips, seed):
    """CAPTIONS_PER_CLIP sampled global captions per clip (labels + kinematic description)."""
    from core.text.captions import sample_caption
    from core.text.describe import describe
    rng = np.random.default_rng(seed)
    out = []
    for c in clips:
        d = describe(c.motion)
        out.append([sample_caption(c.labels, d, rng)["text"] for _ in range(CAPTIONS_PER_CLIP)])
    return out


def embed_texts(caps):
    from core.text.encoder import encode
    uniq = sorted({t for cs in caps for t in cs})
    vecs = encode(uniq)
    index = {t: i for i, t in enumerate(uniq)}
    return np.stack([[vecs[index[t]] for t in cs] for cs in caps]).astype(np.float32)


def train_retrieval(cache, out_dir, epochs):
    t0 = time.time()
    train, test = load(cache, "train"), load(cache, "test")
    ftr, ttr = featurise(train)
    fte, tte = featurise(test)
    etr = embed_texts(clip_captions(train, SEED))
    ete = embed_texts(clip_captions(test, SEED + 1))
    print(f"captions embedded ({time.time() - t0:.0f} s)", flush=True)
    allf = np.concatenate(ftr)
    motion = MotionProjection(allf.mean(0), allf.std(0) + 1e-3)
    text = TextProjection(etr.shape[-1])
    params = list(motion.parameters()) + list(text.parameters())
    opt = torch.optim.AdamW(params, lr=1e-3, weight_decay=1e-2)
    rng = np.random.default_rng(SEED)
    cell = np.array([t["content"] * 100 + t["style"] for t in ttr])
    tau = 0.07
    for ep in range(epochs):
        motion.train(); text.train()
        for x, mask, _, idx in batches(ftr, ttr, 64, rng, True):
            pick = rng.integers(0, CAPTIONS_PER_CLIP, size=len(idx))
            t = torch.from_numpy(etr[idx, pick])
            sim = motion(x, mask) @ text(t).T / tau
            # the same content x style is no negative: mask those pairs out
            same = torch.from_numpy(cell[idx][:, None] == cell[idx][None, :])
            same.fill_diagonal_(False)
            sim = sim.masked_fill(same, -1e4)
            target = torch.arange(len(idx))
            loss = 0.5 * (F.cross_entropy(sim, target) + F.cross_entropy(sim.T, target))
            opt.zero_grad(); loss.backward(); opt.step()
        print(f"retrieval epoch {ep + 1}/{epochs} loss {loss.item():.3f}", flush=True)
    motion.eval(); text.eval()
    with torch.no_grad():
        me = torch.cat([motion(x, m) for x, m, _, _ in batches(fte, tte, 64, rng, False)]).numpy()
        te = text(torch.from_numpy(ete[:, 0])).numpy()
    rp = r_precision(te, me, pool=32, seed=SEED, query="text")
    print("test R-precision among 32: " + " ".join(f"{k} {v:.3f}" for k, v in rp.items()))
    export(motion, out_dir / "retrieval.onnx", ["motion_embedding"])
    torch.onnx.export(text, (torch.zeros(1, etr.shape[-1]),), str(out_dir / "text_projection.onnx"),
                      input_names=["text"], output_names=["text_embedding"],
                      dynamic_axes={"text": {0: "batch"}}, opset_version=17, dynamo=False)
    return {"test_r_precision_32": rp, "clips": {"train": len(ftr), "test": len(fte)},
            "seconds": round(time.time() - t0, 1)}


class _Unmasked(nn.Module):
    """ONNX wrapper: one motion at a time needs no mask."""

    def __init__(self, model):
        super().__init__()
        self.model = model

    def forward(self, x):
        return self.model(x, torch.ones(x.shape[:2]))


def export(model, path, outputs):
    model.eval()
    dummy = torch.zeros(1, 40, FEATURE_DIM)
    torch.onnx.export(_Unmasked(model), (dummy,), str(path), input_names=["features"],
                      output_names=outputs, dynamic_axes={"features": {0: "batch", 1: "frames"}},
                      opset_version=17, dynamo=False)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cache", default=str(DEFAULT_CACHE))
    ap.add_argument("--out", default=str(EVALUATORS_DIR))
    ap.add_argument("--what", default="all", choices=("classifier", "retrieval", "all"))
    ap.add_argument("--epochs", type=int, default=30)
    args = ap.parse_args(argv)
    torch.manual_seed(SEED)
    torch.set_num_threads(2)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    info_path = out / "evaluators.json"
    info = json.loads(info_path.read_text()) if info_path.exists() else {}
    info["heads"] = {k: list(v) for k, v in HEADS.items()}
    info["max_frames"] = MAX_FRAMES
    if args.what in ("classifier", "all"):
        info["classifier"] = train_classifier(Path(args.cache), out, args.epochs)
        info_path.write_text(json.dumps(info, indent=1) + "\n")
    if args.what in ("retrieval", "all"):
        info["retrieval"] = train_retrieval(Path(args.cache), out, args.epochs)
    info_path.write_text(json.dumps(info, indent=1) + "\n")


if __name__ == "__main__":
    main()
