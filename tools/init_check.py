"""What a start from real motion of the right kind buys the generator: FID of SDEdit from a
training clip picked by the caption's labels (an oracle) or by what the text says (its
decomposed part texts and style), against the network from noise.

    .venv/bin/python tools/init_check.py [--strengths 0.6] [--cache DIR]

For each of the bench's 310 held-out captions (core.bench.caption_tasks) a training clip is
drawn (seeded per caption) from one of two pools:
- oracle: the clips of the held-out clip's own content and style labels, which a user's text
  may not say ("raises the left hand" for a feminine clip);
- said: the clips of the kind that answers the caption's decomposed part texts and style, by
  the product's own rule (core.generate.memory.Index.kind, one period only) but over the whole
  training split instead of the shipped bank's 2 clips a kind. Captions with no such clip
  are generated from noise.
Rows: the network from noise, the product as shipped (starting from its bank where it
applies), the drawn clips themselves, then each pool's clips SDEdited at each strength with
the caption's text (core.generate.pipeline.generate(init=...)); FID against the val split as
`make bench` computes it, over all 310 and over the captions the "said" pool covers.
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
from core.generate import memory, pipeline  # noqa: E402
from core.generate.pipeline import generate  # noqa: E402
from core.generate.retrieval import loop_to_length  # noqa: E402
from core.generate.sampler import MODEL_DIR, get_model  # noqa: E402
from core.paths import DEFAULT_CACHE  # noqa: E402
from core.text.decompose import decompose  # noqa: E402


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--strengths", type=float, nargs="+", default=[0.6])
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
    index = memory.Index([(c.labels, c.motion) for c in train])

    def said(text):
        d = decompose(text)
        return index.kind(d["periods"][0]["parts"], d["style"]) if len(d["periods"]) == 1 else []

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
    print(f"{len(caps)} held-out captions; the 'said' pool covers {covered.sum()}")

    def fids(motions):
        e = ev.embed(motions)
        return f"{M.fid(e, reference):6.1f} / {M.fid(e[covered], reference):6.1f}"

    def sampled(init, task, strength):
        req = task_request(task, 0)
        if init is None:
            return generate(req, model=model)[0]
        return generate(req, model=model, init=init, strength=strength)[0]

    print("FID all / covered:")
    shipped = [sampled(None, t, 1.0) for t in caps]
    starts, pipeline._memory_starts = pipeline._memory_starts, lambda *a: None
    noise = [sampled(None, t, 1.0) for t in caps]
    pipeline._memory_starts = starts
    print(f"  network from noise                     {fids(noise)}")
    print(f"  the product (its bank where it applies) {fids(shipped)}")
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
