"""Where the generator's FID comes from, content by content, on the bench's held-out captions.

    .venv/bin/python tools/fid_breakdown.py [--model DIR] [--cache DIR]

FID against the val split as `make bench` computes it, its mean term (|mean_gen - mean_val|^2)
and the FID left once the generated features' mean is moved onto the val split's. Then per
content of the captions' real clips (largest share of the squared mean shift first): captions,
the distance between the generated and the real clips' mean features, each side's spread
(sqrt of the covariance trace), and mean ground speed (m/s) and pelvis height (m), generated
and real. Before them, the style the evaluator reads (labels merged as the vocabulary merges
them: exhausted is tired) against the clip's, for the real and the generated motions, where
the caption says the clip's style (as core.text.decompose reads it; no style word for normal)
and where it does not.
"""
import argparse
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core import bench  # noqa: E402
from core import metrics as M  # noqa: E402
from core.generate.adapters import task_request  # noqa: E402
from core.generate.pipeline import generate  # noqa: E402
from core.generate.sampler import MODEL_DIR, get_model  # noqa: E402
from core.paths import DEFAULT_CACHE  # noqa: E402
from core.text.parser import decompose  # noqa: E402
from core.text.captions import style_of_label  # noqa: E402


def spread(e):
    return float(np.sqrt(np.trace(np.cov(e, rowvar=False)))) if len(e) > 2 else float("nan")


def speed_height(m):
    r = m.root_translation
    return np.linalg.norm(np.diff(r[:, :2], axis=0), axis=1).mean() * m.fps, r[:, 2].mean()


def style_report(ev, captions, real, gen, styles):
    truth = [style_of_label(s) for s in styles]
    said = np.array([(decompose(t["text"])["style"] or "normal") == s
                     for t, s in zip(captions, truth)])
    for name, motions in (("real", real), ("generated", gen)):
        ok = np.array([style_of_label(c["style"]) == s for c, s in zip(ev.classify(motions), truth)])
        print(f"style read right, {name}: {ok.mean():.3f}; where the caption says it "
              f"{ok[said].mean():.3f} ({said.sum()}), where it does not {ok[~said].mean():.3f} "
              f"({(~said).sum()})")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--model", default=str(MODEL_DIR), help="a trained generator folder")
    ap.add_argument("--cache", default=str(DEFAULT_CACHE), help="dataset cache (make dataset)")
    args = ap.parse_args(argv)
    ev, reference, test, captions = bench.held_out_captions(args.cache)
    contents = [c.labels["content"] for c in test if not c.labels["mirrored"]]  # as captioned
    styles = [c.labels["style"] for c in test if not c.labels["mirrored"]]
    model = get_model(args.model)
    gen = [generate(task_request(t, bench.SEED), model=model)[0] for t in captions]
    eg, er = ev.embed(gen), ev.embed([t["real"] for t in captions])
    mean_term = float(((eg.mean(0) - reference.mean(0)) ** 2).sum())
    print(f"FID {M.fid(eg, reference):.1f} (real clips {M.fid(er, reference):.1f}); mean term "
          f"{mean_term:.1f}; with the mean moved onto val's "
          f"{M.fid(eg - eg.mean(0) + reference.mean(0), reference):.1f}")
    style_report(ev, captions, [t["real"] for t in captions], gen, styles)
    by = defaultdict(list)
    for i, c in enumerate(contents):
        by[c].append(i)
    rows = []
    for c, idx in by.items():
        shift = float(np.linalg.norm(eg[idx].mean(0) - er[idx].mean(0)))
        sg = np.mean([speed_height(gen[i]) for i in idx], 0)
        sr = np.mean([speed_height(captions[i]["real"]) for i in idx], 0)
        rows.append((len(idx) * shift ** 2, c, len(idx), shift, spread(eg[idx]), spread(er[idx]),
                     sg, sr))
    print("content | captions | mean shift | spread gen / real | speed gen / real | "
          "height gen / real")
    for _, c, n, shift, s_g, s_r, sg, sr in sorted(rows, reverse=True):
        print(f"{c} | {n} | {shift:.1f} | {s_g:.1f} / {s_r:.1f} | {sg[0]:.2f} / {sr[0]:.2f} | "
              f"{sg[1]:.3f} / {sr[1]:.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
