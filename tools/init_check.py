"""What a start from real motion of the right kind buys the generator: FID of SDEdit from a
training clip picked by the caption's labels (an oracle) or by what the text says (its
decomposed part texts and style), against the network from noise.

    .venv/bin/python tools/init_check.py [--strengths 0.6] [--min-match 0.9] [--cache DIR]

For each of the bench's 310 held-out captions (core.bench.caption_tasks) a training clip is
drawn (seeded per caption) from one of two pools:
- oracle: the clips of the held-out clip's own content and style labels, which a user's text
  may not say ("raises the left hand" for a feminine clip);
- said: the clips whose labels' seven part texts (core.text.captions.label_parts) each match the
  caption's decomposed part text (text-encoder cosine >= --min-match; one period only) and whose
  style is the style the text says ("normal" when it says none). Captions with no such clip
  are generated from noise.
Rows: the drawn clips themselves, then each pool's clips SDEdited at each strength with the
caption's text (core.generate.pipeline.generate(init=...)), and the network from noise; FID
against the val split as `make bench` computes it, over all 310 and over the captions the
"said" pool covers.
"""
import argparse
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import bench  # noqa: E402
from core import metrics as M  # noqa: E402
from core.dataset import load  # noqa: E402
from core.evaluate import get_evaluator  # noqa: E402
from core.generate.adapters import task_request  # noqa: E402
from core.generate.pipeline import generate  # noqa: E402
from core.generate.retrieval import loop_to_length  # noqa: E402
from core.generate.sampler import MODEL_DIR, get_model  # noqa: E402
from core.paths import DEFAULT_CACHE  # noqa: E402
from core.skeleton import PARTS  # noqa: E402
from core.text.captions import canonical_style, label_parts  # noqa: E402
from core.text.decompose import decompose  # noqa: E402
from core.text.encoder import encode  # noqa: E402


class SaidPool:
    """Training clips by (seven label part texts, canonical style); a text's pool is the key
    whose part texts each match the text's decomposed ones."""

    def __init__(self, clips, min_match):
        self.by_key = defaultdict(list)
        for i, c in enumerate(clips):
            lp = label_parts(c.labels)
            self.by_key[(tuple(lp[p] for p in PARTS), canonical_style(c.labels))].append(i)
        self.part_keys = sorted({k for k, _ in self.by_key})
        texts = sorted({t for k in self.part_keys for t in k})
        self.emb = dict(zip(texts, encode(texts)))
        self.min_match = min_match

    def __call__(self, text):
        d = decompose(text)
        if len(d["periods"]) != 1:
            return []
        q = encode([d["periods"][0]["parts"][p] for p in PARTS])
        score = {k: min(float(q[j] @ self.emb[k[j]]) for j in range(len(PARTS)))
                 for k in self.part_keys}
        best = max(score, key=score.get)
        if score[best] < self.min_match:
            return []
        return self.by_key.get((best, canonical_style(d["style"])), [])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--strengths", type=float, nargs="+", default=[0.6])
    ap.add_argument("--min-match", type=float, default=0.9)
    ap.add_argument("--model", default=str(MODEL_DIR))
    ap.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    args = ap.parse_args(argv)
    ev, model = get_evaluator(), get_model(args.model)
    reference = ev.embed([c.motion for c in load(args.cache, "val")])
    test, train = load(args.cache, "test"), load(args.cache, "train")
    caps = bench.caption_tasks(test)
    labels = [c.labels for c in test if not c.labels["mirrored"]]
    by_labels, by_content = defaultdict(list), defaultdict(list)
    for i, c in enumerate(train):
        by_labels[(c.labels["content"], c.labels["style"])].append(i)
        by_content[c.labels["content"]].append(i)
    said = SaidPool(train, args.min_match)

    def drawn(pool, k, task):
        if not pool:
            return None
        c = train[pool[int(np.random.default_rng(k).integers(len(pool)))]]
        return loop_to_length(c.motion, int(round(task["seconds"] * c.motion.fps)))

    inits = {"oracle": [drawn(by_labels[(lb["content"], lb["style"])]
                              or by_content[lb["content"]], k, t)
                        for k, (t, lb) in enumerate(zip(caps, labels))],
             "said": [drawn(said(t["text"]), k, t) for k, t in enumerate(caps)]}
    covered = np.array([m is not None for m in inits["said"]])
    print(f"{len(caps)} held-out captions; the 'said' pool covers {covered.sum()} "
          f"(min match {args.min_match})")

    def fids(motions):
        e = ev.embed(motions)
        return f"{M.fid(e, reference):6.1f} / {M.fid(e[covered], reference):6.1f}"

    def sampled(init, task, strength):
        req = task_request(task, 0)
        if init is None:
            return generate(req, model=model)[0]
        return generate(req, model=model, init=init, strength=strength)[0]

    print("FID all / covered:")
    noise = [sampled(None, t, 1.0) for t in caps]
    print(f"  network from noise (the product)       {fids(noise)}")
    for name, ms in inits.items():
        filled = [m if m is not None else n for m, n in zip(ms, noise)]
        print(f"  {name} clips themselves{' ' * (18 - len(name))}{fids(filled)}"
              + ("  (uncovered: the network's)" if name == "said" else ""), flush=True)
        for s in args.strengths:
            out = [sampled(m, t, s) if m is not None else n for m, t, n in zip(ms, caps, noise)]
            print(f"  {name} clips SDEdited at {s:<4}{' ' * (13 - len(name))}{fids(out)}",
                  flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
