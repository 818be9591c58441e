"""Sentence embeddings: all-MiniLM-L6-v2 as ONNX (models/text_encoder/), onnxruntime + tokenizers.

    from core.text.encoder import encode
    vectors = encode(["walks forward", "waves the right hand"])    # (2, 384) float32, unit rows

The model is loaded once per process (`get_encoder()`) and every text's vector is cached. A text
is padded to a width that depends on its own token count only (the next multiple of PAD_TO) and
batched with the texts of that width; a lone text is run as two copies, because onnxruntime's CPU
kernels give the same row bits for any batch of two or more rows but other bits for a batch of
one. So a text's vector is a pure function of the text: bit-identical whatever it is encoded
with, in which order, cached or not, in training and in Blender. Mean pooling and
normalisation are inside the graph (tools/export_text_encoder.py writes it).

`python -m core.text.encoder --bench` prints the speed on this machine.
"""
import threading
from pathlib import Path

import numpy as np

from ..errors import MotionError
from ..paths import TEXT_ENCODER_DIR as MODEL_DIR
from ..runtime import THREADS, session
MAX_TOKENS = 128   # all-MiniLM-L6-v2 was trained at 128 word pieces; longer input is truncated
DIM = 384
BATCH = 64         # texts per onnxruntime call
PAD_TO = 8         # texts are padded to a multiple of this many tokens and batched by width
REBUILD = "python tools/export_text_encoder.py"

_lock = threading.Lock()
_encoder = None


class Encoder:
    """One onnxruntime session + tokenizer, with an in-memory cache text -> vector."""

    def __init__(self, model_path=None, tokenizer_path=None, threads=THREADS, cache=True):
        from tokenizers import Tokenizer

        model_path = Path(model_path or MODEL_DIR / "model.onnx")
        tokenizer_path = Path(tokenizer_path or MODEL_DIR / "tokenizer.json")
        if not tokenizer_path.is_file():
            raise MotionError(f"{tokenizer_path}: text encoder file missing (rebuild it with: "
                              f"{REBUILD})")
        self.tokenizer = Tokenizer.from_file(str(tokenizer_path))
        self.tokenizer.no_padding()
        self.tokenizer.enable_truncation(MAX_TOKENS)
        self.session = session(model_path, threads, rebuild=REBUILD, what="text encoder")
        self.cache = {} if cache else None

    def encode(self, texts):
        """(N, 384) float32 L2-normalised embeddings of a list of strings (a lone str -> N=1)."""
        if isinstance(texts, str):
            texts = [texts]
        texts = list(texts)
        for i, t in enumerate(texts):
            if not isinstance(t, str):
                raise MotionError(f"text encoder: item {i} is {type(t).__name__}, not a string")
        out = np.empty((len(texts), DIM), np.float32)
        cache = self.cache if self.cache is not None else {}
        todo = sorted({t for t in texts if t not in cache})
        if todo:
            ids = [e.ids for e in self.tokenizer.encode_batch(todo)]
            buckets = {}
            for text, row in zip(todo, ids):
                buckets.setdefault(_bucket(len(row)), []).append((text, row))
            for width, group in buckets.items():
                for start in range(0, len(group), BATCH):
                    chunk = group[start:start + BATCH]
                    rows = [row for _, row in chunk] * (2 if len(chunk) == 1 else 1)
                    input_ids = np.zeros((len(rows), width), np.int64)   # 0 = [PAD]
                    mask = np.zeros((len(rows), width), np.int64)
                    for i, row in enumerate(rows):
                        input_ids[i, :len(row)] = row
                        mask[i, :len(row)] = 1
                    vectors = self.session.run(["embedding"], {"input_ids": input_ids,
                                                               "attention_mask": mask})[0]
                    for (text, _), v in zip(chunk, vectors):
                        cache[text] = v.astype(np.float32)
        for i, t in enumerate(texts):
            out[i] = cache[t]
        return out


def _bucket(n):
    """Padded width of a text of n tokens: a function of n alone, so a text always runs at the
    same width whatever it is batched with."""
    return min(-(-n // PAD_TO) * PAD_TO, MAX_TOKENS)


def get_encoder():
    """The process-wide encoder, loaded on first use."""
    global _encoder
    with _lock:
        if _encoder is None:
            _encoder = Encoder()
        return _encoder


def encode(texts):
    """(N, 384) float32 unit-length embeddings; see the module docstring."""
    return get_encoder().encode(texts)


def _bench(n=256, repeats=3):
    """Speed on this machine: best of `repeats` runs of each case (the host is shared)."""
    import time
    words = ["walks", "runs", "waves", "raises", "kicks", "bows", "turns", "jumps", "slowly",
             "the left hand", "the right arm", "forward", "backwards", "happily", "twice"]
    rng = np.random.default_rng(0)
    texts = [" ".join(rng.choice(words, size=rng.integers(2, 9))) + f" {i}" for i in range(n)]
    prompt = ["a tired man walks forward, then waves with his right hand", "looks ahead",
              "stays upright", "swings naturally", "waves the right hand", "walks forward",
              "moves forward about 3 metres", "hangs relaxed at the side"]

    def best(fn):
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            fn()
            times.append(time.perf_counter() - t0)
        return min(times)

    t0 = time.perf_counter()
    enc = Encoder(cache=False)
    load = time.perf_counter() - t0
    enc.encode(texts[:8])
    batched = best(lambda: enc.encode(texts)) / n
    one = best(lambda: [enc.encode([t]) for t in texts[:32]]) / 32
    decomposition = best(lambda: enc.encode(prompt))
    cached = Encoder()
    cached.encode(texts)
    hit = best(lambda: cached.encode(texts)) / n
    print(f"text encoder ({THREADS} thread, best of {repeats}): load {load * 1000:.0f} ms; "
          f"{n} sentences of 3-10 words batched {batched * 1000:.2f} ms/sentence; one at a time "
          f"{one * 1000:.2f} ms/sentence; a decomposition (8 texts) {decomposition * 1000:.1f} "
          f"ms; cache hit {hit * 1e6:.1f} us/sentence")


if __name__ == "__main__":
    import argparse
    ap = argparse.ArgumentParser(prog="python -m core.text.encoder")
    ap.add_argument("--bench", action="store_true", help="print encoding speed")
    ap.add_argument("text", nargs="*", help="texts to embed (prints the first values)")
    a = ap.parse_args()
    if a.bench:
        _bench()
    for t in a.text:
        print(t, np.round(encode([t])[0][:6], 4))
