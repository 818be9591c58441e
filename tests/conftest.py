"""Shared test fixtures: where the real data is, and small helpers to find clips in it; the
bpy module of each Blender version, and a runner for the scripts it runs."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the repository, for `core`
# DATA honours $MOTION_DATA (core.paths.DEFAULT_DATA)
from core.paths import DEFAULT_DATA as DATA, REPO_ROOT as ROOT  # noqa: E402, F401


def bandai_files(dataset=2, content=None, style=None):
    """Sorted real BVH files (.bvh.xz) of one Bandai dataset, filtered by content/style."""
    folder = DATA / f"Bandai-Namco-Research-Motiondataset-{dataset}" / "data"
    files = sorted(folder.glob(f"dataset-{dataset}_*.bvh.xz"))
    out = []
    for f in files:
        _, c, s, _ = _split(f.name)
        if (content is None or c == content) and (style is None or s == style):
            out.append(f)
    return out


def _split(name):
    stem = name[:-len(".bvh.xz")]
    prefix, rest = stem.split("_", 1)
    content, style, num = rest.rsplit("_", 2)
    return prefix, content, style, num


@pytest.fixture(scope="session")
def data_dir():
    if not DATA.is_dir():
        # CI always has shared/ beside the clone: a missing dataset there is a failure.
        if os.environ.get("CI"):
            pytest.fail(f"real data not found at {DATA}")
        pytest.skip(f"real data not found at {DATA}")
    return DATA


@pytest.hookimpl(hookwrapper=True)
def pytest_runtest_makereport(item, call):
    """In CI every environment and data set is there: a skipped test would hide a missing
    install step, so it counts as a failure."""
    outcome = yield
    report = outcome.get_result()
    if os.environ.get("CI") and report.skipped:
        report.outcome = "failed"
        report.longrepr = f"skipped in CI (counts as a failure): {report.longrepr}"


PLATFORM_ZIP = "linux_x64"       # the zip the Blender tests install (this machine's platform)


@pytest.fixture(scope="session")
def extension_zips(tmp_path_factory):
    """The per-platform zips `make extension` builds (Blender's own tool, bundled wheels),
    built once per test session: {platform: path}."""
    sys.path.insert(0, str(ROOT / "tools"))
    import build_extension
    zips = build_extension.build(tmp_path_factory.mktemp("dist"), split_platforms=True)
    return {Path(z).stem.split("-")[-1]: z for z in zips}


@pytest.fixture(scope="session")
def extension_zip(extension_zips):
    """The linux-x64 zip: what every Blender test installs into clean user resources."""
    return extension_zips[PLATFORM_ZIP]


# bpy as a Python module, per Blender version (make setup installs both)
PYTHONS = {"4.5": ROOT / ".venv" / "bin" / "python", "5.0": ROOT / ".venv50" / "bin" / "python"}


def run_bpy_script(version, script, args, out, user, timeout):
    """tests/blender_scripts/SCRIPT run by bpy `version` with BLENDER_USER_RESOURCES=user and
    its arguments; OUT/result.json, read back. Skips where that bpy is not installed."""
    python = PYTHONS[version]
    if not python.exists():
        pytest.skip(f"{python} missing (run `make setup`)")
    r = subprocess.run([str(python), str(ROOT / "tests" / "blender_scripts" / script),
                        *map(str, args)], env={**os.environ, "BLENDER_USER_RESOURCES": str(user)},
                       capture_output=True, text=True, timeout=timeout)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    return json.loads((Path(out) / "result.json").read_text())
