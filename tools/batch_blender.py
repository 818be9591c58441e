"""The batch inside a Blender binary, for users who have Blender but not the bpy module:

    blender -b --factory-startup -P tools/batch_blender.py -- JOBS.json --out DIR [--force]

The same command as `python -m core batch` (same files, same report and gallery), run in this
Blender's own Python, one job after another in this one process (Blender is one bpy; --workers
and --scheduler need the bpy module). The generator needs onnxruntime and tokenizers in that
Python: installing the extension (its zip carries them as wheels) provides them. The exit
status is the batch's (0 all done, 1 some jobs failed, 2 bad jobs file).

The tests run this script with the bpy module standing in for Blender:
    .venv/bin/python tools/batch_blender.py -- JOBS.json --out DIR
"""
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main(argv):
    args = argv[argv.index("--") + 1:] if "--" in argv else []
    if any(a == "--workers" or a.startswith("--workers=") or a == "--scheduler" or
           a.startswith("--scheduler=") for a in args):
        print("error: inside Blender the batch runs in Blender's one process: --workers and "
              "--scheduler need the bpy module (python -m core batch)", file=sys.stderr)
        return 2
    sys.path.insert(0, str(ROOT))                 # the repository's `core`
    from core.cli import main as core_main
    try:
        return core_main(["batch", *args])
    except SystemExit as e:                       # argparse's usage errors
        return int(e.code or 0)


if __name__ == "__main__":
    code = main(sys.argv)
    sys.stdout.flush()
    sys.stderr.flush()
    sys.exit(code)
