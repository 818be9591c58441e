"""`make demo` (tools/demo.py): a batch of the generator's main jobs. Its edit job end to end
at a tiny size (a real walk, left arm regenerated), and a bad data folder."""
import json
import subprocess

from conftest import ROOT
from core.motion import load_npz

PYTHON = ROOT / ".venv" / "bin" / "python"
DEMO = ROOT / "tools" / "demo.py"


def test_demo_edit_job_writes_every_preview(data_dir, tmp_path):
    out = tmp_path / "demo"
    r = subprocess.run([str(PYTHON), str(DEMO), "--data", str(data_dir), "--out", str(out),
                        "--size", "64x48", "--only", "edit"], capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stderr[-3000:]
    folder = out / "edit"
    for ext in ("npz", "bvh", "mp4", "png", "blend"):
        assert (folder / f"edit.{ext}").stat().st_size > 0, ext
    assert not list(folder.glob("*.blend1"))
    m = load_npz(folder / "edit.npz")
    assert m.num_frames == 180 and m.meta["edit"]["parts"] == ["left_arm"]
    jobs = json.loads((out / "jobs.json").read_text())
    assert [j["name"] for j in jobs["jobs"]] == ["edit"]
    assert (out / "overview.png").stat().st_size > 0
    assert f"gallery: {out / 'index.html'}" in r.stdout


def test_demo_bad_data_folder_is_one_error_line(tmp_path):
    r = subprocess.run([str(PYTHON), str(DEMO), "--data", str(tmp_path / "missing"), "--only",
                        "edit", "--out", str(tmp_path / "demo")], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 2
    assert r.stderr.strip().splitlines()[-1].startswith("error: ")
    assert "missing" in r.stderr
    assert not (tmp_path / "demo").exists()
