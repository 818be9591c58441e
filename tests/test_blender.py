"""The extension in real Blender (bpy 4.5 and 5.0, background mode, fresh user resources):
manifest validation, build, install + enable, operators, exact pose check, read-back, bad
input, disable. Each bpy runs in its own subprocess (tests/blender_scripts/extension_check.py)."""
import subprocess
import sys

import numpy as np
import pytest

from conftest import DATA, PYTHONS, ROOT, run_bpy_script
from core import quat as Q
from core.motion import load_npz, rest_motion, save_npz
from core.skeleton import JOINT_INDEX, JOINTS, rest_positions, scaled_offsets

sys.path.insert(0, str(ROOT / "tools"))
import build_extension  # noqa: E402

MM = 1e-3
REAL_BVH = DATA / "Bandai-Namco-Research-Motiondataset-2" / "data" / \
    "dataset-2_wave-left-hand_normal_001.bvh.xz"


def synthetic_motion(T=12):
    """Known answer: left elbow bent 90 degrees about +Z at frame 0 (forearm points forward, -Y),
    the pelvis moving and turning; the other joints get seeded small rotations."""
    m = rest_motion(T)
    rng = np.random.default_rng(0)
    axes = rng.normal(size=(T, 22, 3))
    m.rotations = Q.from_axis_angle(axes, rng.uniform(0.0, 0.6, size=(T, 22)))
    m.rotations[0] = Q.IDENTITY
    m.rotations[:, JOINT_INDEX["left_elbow"]] = Q.from_axis_angle([0.0, 0.0, 1.0],
                                                                  np.full(T, -np.pi / 2))
    m.rotations[:, 0] = Q.from_yaw(np.linspace(0.0, 2.5, T))
    m.root_translation = m.root_translation + np.linspace(0, 1, T)[:, None] * [0.4, -0.8, -0.1]
    return m


def test_synthetic_answer_is_known():
    pos = synthetic_motion().positions()
    elbow, wrist = pos[0, JOINT_INDEX["left_elbow"]], pos[0, JOINT_INDEX["left_wrist"]]
    np.testing.assert_allclose(wrist - elbow, [0.0, -0.25, 0.0], atol=1e-12)


@pytest.mark.parametrize("version", sorted(PYTHONS))
def test_manifest_validates(version):
    """Blender's own validator, from the bpy wheel of each supported Blender."""
    if not PYTHONS[version].exists():
        pytest.skip(f"{PYTHONS[version]} missing (run `make setup`)")
    r = subprocess.run([str(PYTHONS[version]), str(ROOT / "tools" / "build_extension.py"),
                        "--check"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "Success" in r.stdout


def test_manifest_validator_rejects_broken_manifest(tmp_path):
    text = (ROOT / "blender_manifest.toml").read_text()
    text = text.replace('type = "add-on"', 'type = "plugin"')
    (tmp_path / "blender_manifest.toml").write_text(text)
    (tmp_path / "__init__.py").write_text("")
    ok, msg = build_extension.validate(tmp_path)
    assert not ok and "type" in msg


def test_zip_ships_the_addon_and_runtime_only(extension_zip):
    import zipfile
    names = zipfile.ZipFile(extension_zip).namelist()
    assert "blender_manifest.toml" in names and "addon/operators/io.py" in names
    assert "core/motion.py" in names and "models/generator/generator.onnx" in names
    shipped_by_mistake = [n for n in names
                          if n.startswith(("tests/", "tools/", ".venv")) or "__pycache__" in n]
    assert not shipped_by_mistake


@pytest.fixture(scope="session")
def motion_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("motion")
    m = synthetic_motion()
    save_npz(m, d / "bent_elbow.npz")
    keys = dict(np.load(d / "bent_elbow.npz"))
    keys["root_translation"][3, 1] = np.nan
    np.savez(d / "nan.npz", **keys)
    return m, d / "bent_elbow.npz", d / "nan.npz"


@pytest.fixture(scope="session", params=sorted(PYTHONS))
def blender_run(request, extension_zip, motion_files, tmp_path_factory):
    out = tmp_path_factory.mktemp(f"bpy{request.param}")
    _, npz, nan_npz = motion_files
    result = run_bpy_script(request.param, "extension_check.py",
                            [extension_zip, npz, nan_npz, out, REAL_BVH], out,
                            out / "user_resources", 300)
    assert result["blender"].startswith(request.param)
    return result, out


def test_installs_enables_and_registers(blender_run):
    result, out = blender_run
    assert result["enabled"], result
    assert all(result["registered"].values()), result["registered"]
    assert result["module_file"].startswith(result["user_resources"])


def test_disable_unregisters(blender_run):
    result, _ = blender_run
    assert result["disabled"]
    assert not any(result["registered_after"].values()), result["registered_after"]


def test_create_and_import(blender_run):
    result, _ = blender_run
    assert result["create"] == ["FINISHED"] and result["import"] == ["FINISHED"]
    assert result["import_fbx"] == ["FINISHED"]
    assert sorted(result["bones"]) == sorted(JOINTS)
    assert result["fbx_map"] == "m_avg_L_Wrist"
    # An armature that is not SMPL: one line naming the closest spelling and what it lacks.
    assert result["not_smpl"].startswith("not an SMPL armature: closest spelling 'smpl-addon'")
    assert "left_knee" in result["not_smpl"] and "pelvis" not in result["not_smpl"]
    assert result["action"]["name"] == "bent_elbow"
    assert result["action"]["motion_source"].endswith("bent_elbow.npz")
    assert result["action"]["slot_bound"]


def test_import_bvh_retargets_a_real_clip(blender_run):
    result, _ = blender_run
    from core.bvh import read_bvh
    frames = read_bvh(REAL_BVH).num_frames
    assert result["bvh_import"] == {"status": ["FINISHED"], "armatures": 1,
                                    "action": "dataset-2_wave-left-hand_normal_001",
                                    "frame_end": frames}
    for label, word in (("bvh_truncated", "truncated.bvh"), ("bvh_bad_map", "no_such_preset")):
        bad = result["bad"][label]
        assert bad["status"] == "RuntimeError" and word in bad["message"], bad
        assert bad["unchanged"], label


def test_height_scales_rest_pose(blender_run):
    result, _ = blender_run
    np.testing.assert_allclose(result["short_heads"], rest_positions(scaled_offsets(1.6)),
                               atol=1e-6)
    assert np.max(result["short_heads"], axis=0)[2] < 1.6


def test_pose_matches_core_fk(blender_run, motion_files):
    """Evaluated world bone heads equal core FK within 1 mm at every frame: on the SMPL rig
    at the origin, and on a Y-up FBX-spelled rig whose object is moved to (1, 2, 0) and turned
    90 degrees about Z (the motion plays in the object's frame)."""
    result, out = blender_run
    fk = motion_files[0].positions()
    turn = Q.from_axis_angle([0.0, 0.0, 1.0], np.pi / 2)
    expected = {"SMPL": fk, "FBX": Q.rotate(turn, fk) + [1.0, 2.0, 0.0]}
    heads = np.load(out / "heads.npz")
    for rig in ("SMPL", "FBX"):
        assert heads[rig].shape == fk.shape
        err = np.abs(heads[rig] - expected[rig]).max()
        assert err < MM, f"{rig}: {err * 1000:.3f} mm"
    # The FBX rig's data is Y-up: contract axes reach it by a quarter turn about X.
    np.testing.assert_allclose(result["fbx_axes"], Q.from_axis_angle([1, 0, 0], -np.pi / 2),
                               atol=1e-9)


def test_action_reads_back(blender_run, motion_files):
    result, out = blender_run
    m = motion_files[0]
    for name in ("readback.npz", "readback_fbx.npz"):
        back = load_npz(out / name)
        assert back.num_frames == m.num_frames and back.fps == m.fps
        np.testing.assert_allclose(back.root_translation, m.root_translation, atol=1e-5)
        assert np.degrees(Q.angle_between(back.rotations, m.rotations)).max() < 0.01
        np.testing.assert_allclose(back.offsets, m.offsets, atol=1e-5)


@pytest.mark.parametrize("case", ["missing", "nan", "no_armature"])
def test_bad_input_cancels_and_changes_nothing(blender_run, case):
    result, _ = blender_run
    bad = result["bad"][case]
    assert bad["status"] == "RuntimeError", bad       # an ERROR report raises in Python
    assert bad["unchanged"], bad
    word = {"missing": "not found", "nan": "root_translation", "no_armature": "NoSuchObject"}[case]
    assert word in bad["message"]
