"""Speed of the core stages on this machine (median of repeated runs; no asserts).

    .venv/bin/python tools/speed.py [--data DIR] [--generator-only] [--addon]

The generator rows time whole `core.generate.generate` calls in process (distinct texts, so no
text-encoder cache hit; the model is loaded before timing) and the whole CLI process. --addon
times the add-on's operators in bpy (the .venv's bpy module, the repository loaded as the
extension): from calling Generate to the keys written, as a script or a button press in
background mode runs it.
"""
import argparse
import statistics
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
sys.path.insert(0, str(Path(__file__).resolve().parent))      # tools/, for extension_loader
from core.paths import DEFAULT_DATA  # noqa: E402

from core import quat as Q  # noqa: E402
from core.motion import rest_motion  # noqa: E402


def timed(fn, repeat=20):
    fn()
    runs = []
    for _ in range(repeat):
        s = time.perf_counter()
        fn()
        runs.append(time.perf_counter() - s)
    return statistics.median(runs)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--data", default=str(DEFAULT_DATA))
    ap.add_argument("--generator-only", action="store_true", help="only the generator rows")
    ap.add_argument("--addon", action="store_true", help="only the add-on rows (in bpy)")
    args = ap.parse_args(argv)
    if args.addon:
        rows = addon_rows()
    else:
        rows = generator_rows()
    if not args.generator_only and not args.addon:
        rows += core_rows(args)
    print("| stage | ms |\n|---|---|")
    for name, sec in rows:
        print(f"| {name} | {sec * 1000:.2f} |")


def generator_rows():
    from core.bench import cli_seconds
    from core.generate import Request, generate
    from core.generate.request import PRESETS
    from core.generate.sampler import get_model
    get_model()
    generate(Request(text="warm up", seconds=2.0))
    count = iter(range(10 ** 6))

    def run(**kw):
        return lambda: generate(Request(text=f"a person walks forward {next(count)}", **kw))
    steps = {k: v["steps"] for k, v in PRESETS.items()}
    return [(f"generate 10 s at 30 fps (quality, {steps['quality']} steps)",
             timed(run(seconds=10.0), 5)),
            (f"generate 10 s at 30 fps (draft, {steps['draft']} steps)",
             timed(run(seconds=10.0, preset="draft"), 5)),
            ("generate 6 s, 4 variations in one call", timed(run(seconds=6.0, variations=4), 5)),
            ("generate 60 s (10 windows)", timed(run(seconds=60.0), 1)),
            ("CLI whole process, 10 s (python -m core generate)", cli_seconds())]


def addon_rows():
    import bpy
    from extension_loader import load_extension
    ext = load_extension()
    ext.register()
    bpy.ops.motion.create_armature(name="SMPL")
    scene = bpy.context.scene
    scene.render.fps, scene.render.fps_base = 30, 1.0
    count = iter(range(10 ** 6))

    def gen(**kw):
        return lambda: bpy.ops.motion.generate(text=f"a person walks forward {next(count)}",
                                               armature="SMPL", **kw)
    rows = [("add-on Generate to keys written, 10 s at 30 fps", timed(gen(seconds=10.0), 5)),
            ("add-on Generate, 10 s, draft", timed(gen(seconds=10.0, preset="DRAFT"), 5))]
    bpy.ops.motion.generate(text="a person walks forward", seconds=10.0, armature="SMPL")
    base = bpy.data.objects["SMPL"].animation_data.action

    def edit():
        bpy.data.objects["SMPL"].animation_data.action = base
        bpy.ops.motion.edit_region(parts={'LEFT_ARM'}, text=f"waves the left hand {next(count)}",
                                   frame_start=60, frame_end=180, armature="SMPL")
    rows.append(("add-on Regenerate Region, 4 s of a 10 s action", timed(edit, 5)))
    ext.unregister()       # the bpy module hangs at exit while an add-on is still registered
    return rows


def core_rows(args):
    rows = []
    m = rest_motion(300, fps=30.0)
    m.rotations = Q.normalize(np.random.default_rng(0).normal(size=(300, 22, 4)))
    rows.append(("FK, 10 s at 30 fps (300 frames)", timed(m.positions, 200)))
    rows.append(("resample 10 s 30 -> 20 fps", timed(lambda: m.resample(20.0), 50)))
    from core.text.decompose import decompose
    text = "a tired man walks forward, then waves with his right hand and turns left twice"
    rows.append(("decompose one sentence", timed(lambda: decompose(text), 200)))
    from core.text.describe import describe
    rows.append(("describe 10 s motion", timed(lambda: describe(m), 10)))
    from core.text.encoder import Encoder
    enc = Encoder(cache=False)
    sents = [f"a person walks forward and waves {i} times" for i in range(64)]
    rows.append(("encode, per sentence in a batch of 64", timed(lambda: enc.encode(sents), 5) / 64))
    rows.append(("encode one sentence alone", timed(lambda: enc.encode([text]), 20)))
    data = Path(args.data) / "Bandai-Namco-Research-Motiondataset-2" / "data"
    clip = data / "dataset-2_walk_normal_001.bvh.xz"
    if clip.exists():
        from core.bvh import read_bvh
        from core.retarget import retarget_bvh
        rows.append((f"read BVH {clip.name}", timed(lambda: read_bvh(clip), 5)))
        rows.append((f"retarget {clip.name} (read included)", timed(lambda: retarget_bvh(clip), 5)))
    return rows


if __name__ == "__main__":
    main()
