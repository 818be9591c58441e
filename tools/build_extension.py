"""Build the installable extension zip(s) with Blender's own extension tool (shipped in bpy).

    python tools/build_extension.py [--out dist] [--split-platforms]
    python tools/build_extension.py --check      # validate the manifest only
    python tools/build_extension.py --wheels     # only fetch the bundled wheels

The manifest's `wheels` list is the one definition of what is bundled (onnxruntime and
tokenizers for Blender's Python 3.11, one file per platform); the files are fetched from PyPI
into wheels/ (not committed) before validating, then `blender_ext.py build` runs; prints the
zip paths. Exit status 2 with one `error: ...` line when fetching, validation or the build fails.
"""
import argparse
import glob
import subprocess
import sys
import tomllib
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
from core.paths import REPO_ROOT  # noqa: E402


class BuildError(RuntimeError):
    """The manifest is invalid or Blender's tool failed (printed as one `error:` line)."""


def blender_ext_tool():
    """Path of blender_ext.py inside the bpy wheel of the running Python."""
    import importlib.util
    spec = importlib.util.find_spec("bpy")
    if spec is None or not spec.submodule_search_locations:
        raise BuildError("bpy is not installed in this Python (run `make setup`)")
    found = sorted(glob.glob(str(Path(spec.submodule_search_locations[0]) / "*" / "scripts" /
                                 "addons_core" / "bl_pkg" / "cli" / "blender_ext.py")))
    if not found:
        raise BuildError("blender_ext.py not found inside the bpy package")
    return found[-1]


def run_tool(*args):
    return subprocess.run([sys.executable, blender_ext_tool(), *args], capture_output=True,
                          text=True)


def manifest_wheels(source=REPO_ROOT):
    """The wheel paths the manifest lists (relative to the source folder)."""
    with open(Path(source) / "blender_manifest.toml", "rb") as f:
        return list(tomllib.load(f).get("wheels", []))


def fetch_wheels(source=REPO_ROOT):
    """Download every wheel the manifest lists that is not there yet (pip, no dependencies:
    numpy is Blender's own; onnxruntime's other requirements serve only its tools)."""
    for rel in manifest_wheels(source):
        path = (Path(source) / rel).resolve()
        if path.is_file():
            continue
        name, version, py, abi, plat = path.name[:-4].split("-")
        r = subprocess.run([sys.executable, "-m", "pip", "download", "-q", "--no-deps",
                            "--disable-pip-version-check", "--only-binary=:all:",
                            "--python-version", "3.11", "--implementation", "cp",
                            "--abi", abi, "--platform", plat.split(".")[0],
                            f"{name}=={version}", "-d", str(path.parent)],
                           capture_output=True, text=True)
        if r.returncode != 0 or not path.is_file():
            last = (r.stdout + r.stderr).strip().splitlines()[-1:] or ["not downloaded"]
            raise BuildError(f"cannot fetch {path.name}: {' '.join(last)}")


def validate(source=REPO_ROOT):
    """(ok, message) of Blender's manifest validator on `source`."""
    r = run_tool("validate", str(source))
    return r.returncode == 0, (r.stdout + r.stderr).strip()


def build(out_dir, split_platforms=False, source=REPO_ROOT):
    """Build into `out_dir`; returns the list of zip paths written."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    fetch_wheels(source)
    ok, msg = validate(source)
    if not ok:
        last = msg.splitlines()[-1] if msg else "invalid"
        raise BuildError(f"blender_manifest.toml: {last}")
    args = ["build", "--source-dir", str(source), "--output-dir", str(out_dir)]
    if split_platforms:
        args.append("--split-platforms")
    r = run_tool(*args)
    if r.returncode != 0:
        last = (r.stdout + r.stderr).strip().splitlines()[-1:]
        raise BuildError(f"extension build failed: {' '.join(last)}")
    with open(Path(source) / "blender_manifest.toml", "rb") as f:
        manifest = tomllib.load(f)
    stem = f"{manifest['id']}-{manifest['version']}"
    return [str(p) for p in sorted(out_dir.glob(f"{stem}*.zip"))]


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(REPO_ROOT / "dist"), help="output folder (default: dist/)")
    ap.add_argument("--split-platforms", action="store_true", help="one zip per platform")
    ap.add_argument("--check", action="store_true", help="only validate blender_manifest.toml")
    ap.add_argument("--wheels", action="store_true", help="only fetch the bundled wheels")
    args = ap.parse_args(argv)
    if args.wheels:
        try:
            fetch_wheels()
        except BuildError as e:
            print(f"error: {e}", file=sys.stderr)
            return 2
        print("\n".join(manifest_wheels()))
        return 0
    if args.check:
        ok, msg = validate()
        if not ok:
            print(f"error: blender_manifest.toml: {msg}", file=sys.stderr)
            return 2
        print(msg)
        return 0
    try:
        zips = build(args.out, args.split_platforms)
    except BuildError as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    for z in zips:
        print(f"{z}  ({Path(z).stat().st_size / 1e6:.1f} MB)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
