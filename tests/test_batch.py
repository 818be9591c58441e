"""`python -m core batch`: the jobs file, good and bad jobs, every asked output (MP4 frame count
read back by Blender's own movie reader), resumability (a second run skips, --force redoes,
Ctrl-C then a rerun finishes the rest), local workers, a local Dask cluster (same motion bits),
the Blender-binary script (bpy module standing in), the gallery in headless Chromium.
Tiny renders (64x48, 1 s at 12 fps) keep it short."""
import html as html_mod
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import pytest

from conftest import ROOT
from core.batch.jobs import load_jobs, output_files
from core.errors import MotionError

PYTHON = ROOT / ".venv" / "bin" / "python"
FAST = {"seconds": 1.0, "fps": 12, "resolution": "64x48", "preset": "draft"}
GOOD = [
    {"name": "wave", "prompt": "a person waves the right hand"},
    {"name": "left", "parts": {"left_arm": "raises the left hand"}, "seed": 3,
     "outputs": ["npz", "bvh", "mp4", "png", "blend"], "camera": "side"},
    {"name": "path", "prompt": "a person walks", "trajectory": "path.json", "variations": 2},
]
BAD = {  # name -> (job, what the reason must say)
    "empty": ({"prompt": ""}, "empty prompt"),
    "negative": ({"prompt": "a person walks", "seconds": -1}, "seconds must be > 0"),
    "tail": ({"prompt": "a person walks", "parts": {"tail": "wags"}}, "unknown part 'tail'"),
    "nopath": ({"prompt": "a person walks", "trajectory": "missing.json"}, "not found"),
}


def write_jobs(folder, good=GOOD, bad=BAD):
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "path.json").write_text(json.dumps({"points": [[0, 0], [0.5, -0.5], [0, -1]]}))
    jobs = list(good) + [{"name": n, **j} for n, (j, _) in bad.items()]
    path = folder / "jobs.json"
    path.write_text(json.dumps({"defaults": FAST, "jobs": jobs}))
    return path


def batch(*args, timeout=300):
    return subprocess.run([str(PYTHON), "-m", "core", "batch", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout)


def movie_frames(paths):
    """Frame counts of MP4 files as Blender's movie reader sees them."""
    code = ("import bpy, json, sys\n"
            "print(json.dumps([bpy.data.movieclips.load(p).frame_duration "
            "for p in sys.argv[1:]]))")
    r = subprocess.run([str(PYTHON), "-c", code, *map(str, paths)], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-1000:]
    return json.loads(r.stdout.strip().splitlines()[-1])


@pytest.fixture(scope="module")
def first_run(tmp_path_factory):
    folder = tmp_path_factory.mktemp("batch")
    jobs = write_jobs(folder)
    out = folder / "out"
    r = batch(jobs, "--out", out)
    return jobs, out, r


# ---- the jobs file ---------------------------------------------------------------------------

@pytest.mark.parametrize("text, where", [
    ("{not json", "line 1: not JSON"),
    ('[{"name": "a", "prompt": "x", "speed": 2}]', "job 1: unknown field 'speed'"),
    ('[{"prompt": "x", "seconds": "long"}]', "field 'seconds': must be a number"),
    ('[{"prompt": "x", "outputs": ["mov"]}]', "unknown output 'mov'"),
    ('[{"prompt": "x", "camera": "top"}]', "unknown camera 'top'"),
    ('[{"prompt": "x", "resolution": "321x240"}]', "must be even"),
    ('[{"name": "a", "prompt": "x"}, {"name": "a", "prompt": "y"}]', "job 2: name 'a'"),
    ('[{"name": "../up", "prompt": "x"}]', "field 'name'"),
    ('[]', "no jobs"),
])
def test_bad_jobs_file_names_the_field(tmp_path, text, where):
    path = tmp_path / "jobs.json"
    path.write_text(text)
    with pytest.raises(MotionError, match=where.replace("(", r"\(").replace("'", "'")):
        load_jobs(path)


def test_csv_has_the_same_columns(tmp_path):
    (tmp_path / "jobs.csv").write_text(
        "name,prompt,parts,seconds,outputs,resolution,loop\n"
        'a,a person waves,"left_arm=raises the left hand; head=nods",2,"npz,mp4",160x120,yes\n'
        "b,a person walks,,,,,\n")
    (a, where_a), (b, _) = load_jobs(tmp_path / "jobs.csv")
    assert where_a == "line 2"
    assert a["parts"] == {"left_arm": "raises the left hand", "head": "nods"}
    assert a["seconds"] == 2.0 and a["outputs"] == ["npz", "mp4"] and a["loop"] is True
    assert a["resolution"] == [160, 120]
    assert b["seconds"] == 6.0 and b["outputs"] == ["npz", "bvh", "mp4", "png"]   # defaults
    (tmp_path / "bad.csv").write_text("name,prompt,colour\na,x,red\n")
    with pytest.raises(MotionError, match="line 1: unknown column 'colour'"):
        load_jobs(tmp_path / "bad.csv")
    (tmp_path / "bad2.csv").write_text("name,prompt,seed\na,x,1\nb,y,one\n")
    with pytest.raises(MotionError, match="line 3: field 'seed'"):
        load_jobs(tmp_path / "bad2.csv")


def test_csv_batch_with_keyframes_loop_and_blender_formats(tmp_path, first_run):
    """A CSV jobs file end to end: keyframes hit, a loop, FBX and glTF written."""
    _, out, _ = first_run
    from core.motion import load_npz, save_npz
    save_npz(load_npz(out / "left" / "left.npz").slice(3, 5), tmp_path / "poses.npz")  # 2 poses
    (tmp_path / "jobs.csv").write_text(
        "name,prompt,seconds,fps,keyframes,keyframe_frames,loop,outputs,resolution\n"
        'keys,a person waves the right hand,1,12,poses.npz,"0,11",,'
        '"npz,fbx,glb",64x48\n'
        'loop,a person walks,1,12,,,yes,"npz,bvh",64x48\n')
    r = batch(tmp_path / "jobs.csv", "--out", tmp_path / "out")
    assert r.returncode == 0, r.stderr[-2000:]
    for f in ("keys/keys.npz", "keys/keys.fbx", "keys/keys.glb", "loop/loop.bvh"):
        assert (tmp_path / "out" / f).stat().st_size > 0, f
    import numpy as np
    poses, keys = load_npz(tmp_path / "poses.npz"), load_npz(tmp_path / "out/keys/keys.npz")
    np.testing.assert_allclose(keys.rotations[[0, 11]], poses.rotations, atol=1e-5)


def test_bad_file_is_exit_2_and_runs_nothing(tmp_path):
    path = tmp_path / "jobs.json"
    path.write_text('[{"name": "a", "prompt": "x"}, {"name": "b", "prompt": "y", "fps": []}]')
    r = batch(path, "--out", tmp_path / "out")
    assert r.returncode == 2
    assert r.stderr.strip().splitlines() == [
        f"error: {path}: job 2: field 'fps': must be a number, got []"]
    assert not (tmp_path / "out").exists()


# ---- a batch of good and bad jobs ------------------------------------------------------------

def test_good_jobs_write_every_output_bad_ones_are_reported(first_run):
    jobs, out, r = first_run
    assert r.returncode == 1, r.stderr[-2000:]          # some jobs failed
    report = json.loads((out / "report.json").read_text())
    status = {j["name"]: j for j in report["jobs"]}
    assert report["summary"] == {"done": 3, "skipped": 0, "failed": 4}
    for name, (_, why) in BAD.items():
        assert status[name]["status"] == "failed"
        assert why in status[name]["reason"], status[name]["reason"]
        assert f"{name}: failed ({status[name]['reason']})" in r.stderr
        assert not (out / name).exists() or not any((out / name).iterdir())
    movies = []
    for job, _ in load_jobs(jobs):
        if job["name"] in BAD:
            continue
        assert status[job["name"]]["status"] == "done"
        for f in output_files(job):
            assert (out / job["name"] / f).stat().st_size > 0, f
            if f.endswith(".mp4"):
                movies.append(out / job["name"] / f)
        # nothing but the outputs and the record: no staging folder, no temporary file
        assert sorted(p.name for p in (out / job["name"]).iterdir()) == \
            sorted(output_files(job) + ["job.json"])
    assert [m.name for m in movies] == ["wave.mp4", "left.mp4", "path_0.mp4", "path_1.mp4"]
    assert movie_frames(movies) == [12, 12, 12, 12]        # 1 s at 12 fps
    from core.motion import load_npz
    m = load_npz(out / "left" / "left.npz")
    assert m.num_frames == 12 and m.meta["seed"] == 3


def test_contact_sheet_is_a_grid_of_frames(first_run):
    _, out, _ = first_run
    import struct
    with open(out / "wave" / "wave.png", "rb") as f:
        head = f.read(24)
    w, h = struct.unpack(">II", head[16:24])
    assert (w, h) == (3 * 64, 2 * 48)                     # 6 frames, 3 a row


def test_second_run_skips_force_redoes(first_run):
    jobs, out, _ = first_run
    stamp = {p: p.stat().st_mtime_ns for p in out.glob("*/*") if p.is_file()}
    r = batch(jobs, "--out", out)
    assert r.returncode == 1
    report = json.loads((out / "report.json").read_text())
    assert report["summary"] == {"done": 0, "skipped": 3, "failed": 4}
    assert {p: p.stat().st_mtime_ns for p in stamp} == stamp           # nothing rewritten
    r = batch(jobs, "--out", out, "--force")
    report = json.loads((out / "report.json").read_text())
    assert report["summary"] == {"done": 3, "skipped": 0, "failed": 4}
    assert (out / "wave" / "job.json").stat().st_mtime_ns > stamp[out / "wave" / "job.json"]
    assert "3 done, 0 skipped, 4 failed" in r.stderr


def test_changed_job_is_redone(tmp_path):
    jobs = write_jobs(tmp_path, good=GOOD[:1], bad={})
    out = tmp_path / "out"
    assert batch(jobs, "--out", out).returncode == 0
    data = json.loads(jobs.read_text())
    data["jobs"][0]["seed"] = 5
    jobs.write_text(json.dumps(data))
    r = batch(jobs, "--out", out)
    assert r.returncode == 0 and "wave: done" in r.stderr


@pytest.mark.parametrize("workers", [1, 2])
def test_interrupted_run_finishes_the_rest(tmp_path, workers):
    """Ctrl-C (SIGINT to the whole process group, as a terminal sends it) after the first job:
    exit 130, no staging folder left; the same command again does only the rest."""
    good = [{"name": f"j{i}", "prompt": "a person waves the right hand", "seed": i}
            for i in range(8)]
    jobs = write_jobs(tmp_path, good=good, bad={})
    out = tmp_path / "out"
    # SIGINT as a terminal's: a test run started in the background (`make test &`) ignores
    # it, and a child would inherit that
    p = subprocess.Popen([str(PYTHON), "-m", "core", "batch", str(jobs), "--out", str(out),
                          "--workers", str(workers)], cwd=ROOT, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, start_new_session=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.time() + 120
    while time.time() < deadline and not list(out.glob("*/job.json")):
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err[-2000:]
    assert "interrupted" in err
    assert not list(out.glob("*/.partial-*"))
    r = batch(jobs, "--out", out)
    assert r.returncode == 0, r.stderr[-2000:]
    report = json.loads((out / "report.json").read_text())
    assert report["summary"]["skipped"] >= 1 and report["summary"]["failed"] == 0
    assert report["summary"]["done"] >= 1
    assert report["summary"]["done"] + report["summary"]["skipped"] == 8


# ---- scale: workers, Dask, a Blender binary --------------------------------------------------

def _motion_bytes(out, names):
    return {n: (out / n.split("/")[0] / n.split("/")[1]).read_bytes() for n in names}


MOTION_FILES = ["wave/wave.npz", "wave/wave.bvh", "left/left.npz", "path/path_0.npz",
                "path/path_1.npz"]


def test_two_workers_give_the_same_files(first_run, tmp_path):
    jobs, out, _ = first_run
    r = batch(jobs, "--out", tmp_path / "out", "--workers", "2")
    assert r.returncode == 1 and "3 done, 0 skipped, 4 failed" in r.stderr, r.stderr[-2000:]
    assert _motion_bytes(tmp_path / "out", MOTION_FILES) == _motion_bytes(out, MOTION_FILES)


def test_dask_local_cluster_gives_the_same_files(first_run, tmp_path):
    pytest.importorskip("distributed")
    from distributed import LocalCluster
    jobs, out, _ = first_run
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        r = batch(jobs, "--out", tmp_path / "out", "--scheduler", cluster.scheduler_address)
    assert r.returncode == 1 and "3 done, 0 skipped, 4 failed" in r.stderr, r.stderr[-2000:]
    assert _motion_bytes(tmp_path / "out", MOTION_FILES) == _motion_bytes(out, MOTION_FILES)
    for f in ("wave/wave.mp4", "left/left.png", "left/left.blend"):
        assert (tmp_path / "out" / f).stat().st_size > 0


def test_blender_binary_script_with_the_bpy_module(tmp_path):
    jobs = write_jobs(tmp_path, good=GOOD[:1], bad=dict(list(BAD.items())[:1]))
    out = tmp_path / "out"
    script = ROOT / "tools" / "batch_blender.py"
    r = subprocess.run([str(PYTHON), str(script), "--", str(jobs), "--out", str(out)],
                       capture_output=True, text=True, timeout=300)
    assert r.returncode == 1, r.stderr[-2000:]        # the bad job failed, the good one ran
    assert (out / "wave" / "wave.mp4").stat().st_size > 0
    assert "1 done, 0 skipped, 1 failed" in r.stderr
    r = subprocess.run([str(PYTHON), str(script), "--", str(jobs), "--out", str(out),
                        "--workers", "2"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 2 and "--workers" in r.stderr


# ---- the gallery -----------------------------------------------------------------------------

def test_gallery_loads_in_headless_chromium(first_run, tmp_path):
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    if browser is None:
        pytest.skip("chromium not installed (make browser)")
    _, out, _ = first_run
    index = (out / "index.html").resolve()
    html = index.read_text()
    for name, (_, why) in BAD.items():
        assert html_mod.escape(why) in html
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
             "--allow-file-access-from-files", "--virtual-time-budget=10000",
             f"--user-data-dir={tmp_path / 'profile'}"]
    shot = tmp_path / "gallery.png"
    r = subprocess.run([browser, *flags, "--window-size=1000,1400", f"--screenshot={shot}",
                        index.as_uri()], capture_output=True, text=True, timeout=120)
    assert shot.stat().st_size > 10_000, r.stderr[-1000:]
    r = subprocess.run([browser, *flags, "--dump-dom", index.as_uri()], capture_output=True,
                       text=True, timeout=120)
    images, videos = html.count("<img "), html.count("<video ")
    assert (images, videos) == (4, 4)
    assert f"media: {images + videos}/{images + videos} loaded</p>" in r.stdout, \
        [line for line in r.stdout.splitlines() if "media-status" in line]


def test_no_bpy_at_import_time():
    code = ("import sys; import core.batch.cli, core.batch.runner, core.batch.worker, "
            "core.batch.jobs, core.batch.report, core.body; print('bpy' in sys.modules)")
    r = subprocess.run([str(PYTHON), "-c", code], cwd=ROOT, capture_output=True, text=True,
                       timeout=60, env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert r.stdout.strip() == "False", r.stderr


PREVIEW_50 = r"""
import json, sys
sys.path.insert(0, sys.argv[1])
import bpy
from core.motion import load_npz
from core.batch.render import addon_module, quiet
pv = addon_module("preview")
m = load_npz(sys.argv[2])
out = sys.argv[3]
with quiet():
    pv.new_scene(); pv.character(m); pv.stage(m, camera="front"); pv.setup_render((64, 48), m.fps)
    pv.render_mp4(out + "/a.mp4")
    pv.contact_sheet(pv.render_stills(out, 6), out + "/s.png")
    pv.save_blend(out + "/a.blend")
print(json.dumps({"frames": bpy.data.movieclips.load(out + "/a.mp4").frame_duration,
                  "version": bpy.app.version[0]}))
"""


def test_previews_render_in_blender_5(first_run, tmp_path):
    """The preview module on Blender 5.0's API (video output is a media type there)."""
    python50 = ROOT / ".venv50" / "bin" / "python"
    if not python50.exists():
        pytest.skip(f"{python50} missing (run `make setup`)")
    _, out, _ = first_run
    script = tmp_path / "p.py"
    script.write_text(PREVIEW_50)
    r = subprocess.run([str(python50), str(script), str(ROOT), str(out / "wave" / "wave.npz"),
                        str(tmp_path)], capture_output=True, text=True, timeout=180)
    assert r.returncode == 0, r.stderr[-2000:]
    assert json.loads(r.stdout.strip().splitlines()[-1]) == {"frames": 12, "version": 5}
    assert (tmp_path / "s.png").stat().st_size > 0 and (tmp_path / "a.blend").stat().st_size > 0
