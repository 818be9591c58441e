"""`python -m core COMMAND ...`: one small dispatcher; each command lives in its own module.

A command module defines `cli_arguments(parser)` and `cli_run(args) -> int`. Only the chosen
command's module is imported, so `--help` and small commands start fast.
"""
import argparse
import importlib
import sys

from .errors import MotionError

# command -> (module relative to core, one-line summary)
COMMANDS = {
    "retarget": (".retarget", "retarget a BVH file onto the SMPL skeleton, write a motion .npz"),
    "export-bvh": (".bvh", "write a motion .npz as a BVH file"),
    "export": (".export", "write a motion .npz as .npz, .bvh, .fbx or .glb (the last two via "
                          "bpy), optionally applied to your rig"),
    "decompose": (".text.decompose", "split a text into body-part texts and periods"),
    "generate": (".generate.cli", "generate motion from text, part texts, a path, an edit or "
                                  "keyframes"),
    "describe": (".text.describe", "describe a motion .npz in words, per part and period"),
    "dataset": (".dataset", "build or inspect the training-set cache (build, stats)"),
    "metrics": (".metrics", "physical (and with --trajectory, path) metrics of motion .npz files"),
    "batch": (".batch.cli", "jobs file -> motions, MP4 previews, contact sheets, a gallery"),
    "bench": (".bench", "score real data, the retrieval baseline and generators (BENCHMARKS.md)"),
}


def _usage():
    lines = ["usage: python -m core COMMAND [options]   (python -m core COMMAND --help)", "",
             "commands:"]
    lines += [f"  {name:<12} {summary}" for name, (_, summary) in COMMANDS.items()]
    return "\n".join(lines)


def main(argv=None):
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0] in ("-h", "--help"):
        print(_usage())
        return 0
    name = argv[0]
    if name not in COMMANDS:
        print(f"error: unknown command '{name}' (one of: {', '.join(COMMANDS)})", file=sys.stderr)
        return 2
    module_name, summary = COMMANDS[name]
    module = importlib.import_module(module_name, __package__)
    parser = _Parser(prog=f"python -m core {name}", description=summary)
    module.cli_arguments(parser)
    args = parser.parse_args(argv[1:])
    try:
        return int(module.cli_run(args) or 0)
    except MotionError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2


class _Parser(argparse.ArgumentParser):
    """argparse, but bad usage is one `error: ...` line and exit status 2."""

    def error(self, message):
        print(f"error: {self.prog}: {message}", file=sys.stderr)
        raise SystemExit(2)
