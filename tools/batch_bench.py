"""Batch throughput (BENCHMARKS.md, "Batch previews"): N jobs of 6 s motions, each a 320x240
24 fps MP4 and a contact sheet, with 1 and with 2 local workers; jobs a minute and the seconds
per stage; and what encoding costs inside the render (the same frames rendered to PNG files
instead of straight into the MP4).

    .venv/bin/python tools/batch_bench.py [--jobs 20] [--out /tmp/batch-bench]
"""
import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PROMPTS = ["a person walks forward", "a person waves the right hand", "a person jumps",
           "a person raises the left hand", "a person turns around", "a person runs forward",
           "a person walks forward while waving the right hand", "a person kicks",
           "a tired man walks forward slowly", "a person bows"]

ENCODE = r"""
import sys, time
sys.path.insert(0, sys.argv[1])
from core.batch.render import addon_module, quiet
from core.motion import load_npz
pv = addon_module("preview")
m = load_npz(sys.argv[2])
with quiet():
    pv.new_scene(); pv.character(m); pv.stage(m); pv.setup_render((320, 240), m.fps, "x")
    t = time.perf_counter(); pv.render_mp4(sys.argv[3] + "/x.mp4"); mp4 = time.perf_counter() - t
    t = time.perf_counter()
    pv.render_stills(sys.argv[3], m.num_frames); png = time.perf_counter() - t
print(f"{m.num_frames} frames: straight to MP4 {mp4:.2f} s, to PNG files {png:.2f} s")
"""


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--jobs", type=int, default=20)
    ap.add_argument("--out", default="/tmp/batch-bench")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    jobs = [{"name": f"job{i:03d}", "prompt": PROMPTS[i % len(PROMPTS)], "seed": i}
            for i in range(args.jobs)]
    path = out / "jobs.json"
    path.write_text(json.dumps({"defaults": {"seconds": 6, "fps": 24, "resolution": "320x240",
                                             "outputs": ["npz", "mp4", "png"]}, "jobs": jobs}))
    py = sys.executable
    for workers in (1, 2):
        t = time.perf_counter()
        r = subprocess.run([py, "-m", "core", "batch", str(path), "--out",
                            str(out / f"w{workers}"), "--workers", str(workers), "--force"],
                           cwd=ROOT, capture_output=True, text=True)
        wall = time.perf_counter() - t
        lines = [ln for ln in r.stderr.splitlines() if ln.startswith(("batch: ", "  per job"))]
        print(f"--workers {workers}: {args.jobs} jobs in {wall:.1f} s (whole command) = "
              f"{60 * args.jobs / wall:.1f} jobs a minute; " + " | ".join(lines[1:]))
    with __import__("tempfile").TemporaryDirectory() as tmp:
        r = subprocess.run([py, "-c", ENCODE, str(ROOT), str(out / "w1" / "job000" /
                                                             "job000.npz"), tmp],
                           capture_output=True, text=True)
        print("encode:", (r.stdout.strip().splitlines() or [r.stderr[-500:]])[-1])
    return 0


if __name__ == "__main__":
    sys.exit(main())
