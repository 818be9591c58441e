"""Apply to Rig, Retarget Armature and Export in real Blender (bpy 4.5 and 5.0, the built zip):
a real clip on the SMPL armature applied to the bundled Rigify's human meta-rig, a Mixamo-named
Y-up centimetre rig and a UE5-named A-pose rig with rolls; directions, toes, flips, exports
re-imported, bad input (tests/blender_scripts/rig_check.py does the Blender side)."""
import sys

import numpy as np
import pytest

from conftest import PYTHONS, ROOT, bandai_files, run_bpy_script
from core import retarget as R
from core.motion import load_npz, save_npz
from core.rigapply import _next_mapped
from core.skeleton import JOINT_INDEX, JOINTS, TOES

sys.path.insert(0, str(ROOT / "tools"))
import build_extension  # noqa: E402

TARGETS = ("rigify_metarig", "mixamo", "ue5_a_pose")
I = JOINT_INDEX


@pytest.fixture(scope="session")
def rig_zip(tmp_path_factory):
    zips = build_extension.build(tmp_path_factory.mktemp("rigdist"))
    assert len(zips) == 1
    return zips[0]


@pytest.fixture(scope="session")
def clips(tmp_path_factory, data_dir):
    """A real walk (90 frames) and 10 s of real motion, retargeted from Bandai BVH files."""
    d = tmp_path_factory.mktemp("rigclips")
    walk = R.retarget_bvh(bandai_files(2, "walk")[0]).slice(0, 90)
    save_npz(walk, d / "walk.npz")
    long = R.retarget_bvh(bandai_files(1, "dance-short")[0])
    assert long.num_frames >= 300 and long.fps == 30.0
    save_npz(long.slice(0, 300), d / "ten_seconds.npz")
    import lzma
    real = d / "real_walk.bvh"
    real.write_text(lzma.open(bandai_files(2, "walk")[1], "rt").read())
    save_npz(R.retarget_bvh(real), d / "real_walk.npz")
    return d / "walk.npz", d / "ten_seconds.npz", real, d / "real_walk.npz"


@pytest.fixture(scope="session", params=sorted(PYTHONS))
def rig_run(request, rig_zip, clips, tmp_path_factory):
    out = tmp_path_factory.mktemp(f"rig{request.param}")
    result = run_bpy_script(request.param, "rig_check.py",
                            [rig_zip, clips[0], clips[1], out, clips[2]], out,
                            out / "user_resources", 600)
    assert result["blender"].startswith(request.param)
    return result, dict(np.load(out / "rig_arrays.npz"))


def test_operators_and_panel_register(rig_run):
    result, _ = rig_run
    assert result["enabled"] and all(result["registered"].values()), result["registered"]
    assert result["scene_prop"]


def direction_errors(smpl, rig, present):
    """Degrees (T, joints) between each mapped bone (head -> next mapped bone's head) and the
    SMPL bone between the same joints, world space."""
    idx = {j: (present.index(j) if j in present else None) for j in JOINTS}
    out = {}
    for j in present:
        n = _next_mapped(I[j], idx)
        if n is None:
            continue
        u = rig[:, idx[JOINTS[n]]] - rig[:, idx[j]]
        v = smpl[:, n] - smpl[:, I[j]]
        cos = np.sum(u * v, -1) / np.linalg.norm(u, axis=-1) / np.linalg.norm(v, axis=-1)
        out[j] = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
    return out


@pytest.mark.parametrize("target", TARGETS)
def test_apply_to_rig_follows_the_smpl_bones(rig_run, target):
    result, arrays = rig_run
    info = result["apply"][target]
    assert info["status"] == ["FINISHED"], info
    assert info["new_actions"] == 1 and info["rest_unchanged"]
    assert info["flips"] == 0 and info["keyed_bones"] >= 15
    errs = direction_errors(arrays["smpl"], arrays[target], info["present"])
    assert len(errs) >= 15
    worst = max(float(e.max()) for e in errs.values())
    assert worst < 3.0, {j: float(e.max()) for j, e in errs.items()}


@pytest.mark.parametrize("target", TARGETS)
def test_toes_on_the_floor_where_the_smpl_toes_are(rig_run, target):
    result, arrays = rig_run
    info = result["apply"][target]
    present = info["present"]
    smpl = arrays["smpl"][:, list(TOES), 2]
    if all(f"{s}_foot" in present for s in ("left", "right")):
        rig = arrays[target][:, [present.index(f"{s}_foot") for s in ("left", "right")], 2]
    else:                       # a toe-less foot: its tail stands in for the toe
        rig = arrays[target + "_ankle_tails"][:, :, 2]
    contact = smpl < 0.02
    assert contact.sum() > 10
    assert np.abs(rig - smpl)[contact].max() < 0.02


def test_auto_mapping_per_rig(rig_run):
    result, _ = rig_run
    m = result["apply"]
    assert m["mixamo"]["mapping"]["left_collar"] == "mixamorig:LeftShoulder"
    assert m["mixamo"]["mapping"]["left_shoulder"] == "mixamorig:LeftArm"
    assert m["ue5_a_pose"]["mapping"]["spine3"] == "spine_05"
    assert m["ue5_a_pose"]["mapping"]["left_wrist"] == "hand_l"
    meta = m["rigify_metarig"]["mapping"]
    assert meta["pelvis"] == "spine" and meta["left_hip"] == "thigh.L"
    assert meta["left_collar"] == "shoulder.L" and meta["left_shoulder"] == "upper_arm.L"
    assert meta["left_foot"] == "toe.L" and meta["head"] == "spine.006"


def test_ten_second_action_applies(rig_run):
    """How long it takes is measured by tools/retarget_quality.py (BENCHMARKS.md), not here:
    a timed assert fails on a busy host."""
    result, _ = rig_run
    assert result["long_apply"][0] == ["FINISHED"]


def test_scene_armature_retargets_back_onto_smpl(rig_run):
    result, arrays = rig_run
    assert result["retarget_armature"][0] == ["FINISHED"], result["retarget_armature"]
    d = np.linalg.norm(arrays["smpl_back"] - arrays["smpl"], axis=-1)
    assert d.mean() < 0.02, d.mean()


def test_real_bvh_imported_by_blender_retargets_like_core(rig_run, clips):
    """A real Bandai clip through Blender's own BVH importer, then retarget_armature: the
    same SMPL motion as core's retarget of the file (preset mapping, stored calibration)."""
    result, arrays = rig_run
    assert result["bvh_scene"][0] == ["FINISHED"], result["bvh_scene"]
    assert result["bvh_scene_mapping"] == "bandai"
    ref = load_npz(clips[3]).positions()
    got = arrays["smpl_from_bvh"]
    assert got.shape == ref.shape
    d = np.linalg.norm(got - ref, axis=-1)
    assert d.mean() < 0.01 and d.max() < 0.03, (d.mean(), d.max())


@pytest.mark.parametrize("rig", ["mixamo", "ue5_a_pose", "smpl"])
@pytest.mark.parametrize("ext", [".fbx", ".glb"])
def test_exports_reimport_with_the_same_motion(rig_run, rig, ext):
    result, _ = rig_run
    info = result["export"][rig + ext]
    assert info["status"] == ["FINISHED"] and info["exists"], info
    assert info["imported"] == 1 and info["bones_kept"] == 1.0, info
    assert info["shift"] == 0 and info["max_err_m"] < 0.01, info


@pytest.mark.parametrize("rig", ["ue5_a_pose", "smpl"])
@pytest.mark.parametrize("ext", [".npz", ".bvh"])
def test_exports_as_smpl(rig_run, rig, ext):
    info = rig_run[0]["export"][rig + ext]
    assert info["status"] == ["FINISHED"] and info["exists"], info


@pytest.mark.parametrize("case,words", [
    ("snake", ["two leg chains"]), ("one_arm", ["not found: right arm"]),
    ("bad_map", ["left_elbow ('forearm_l' not found)", "head ('skull' not found)"]),
    ("no_target", ["no object named 'Nope'"]), ("export_ext", [".npz, .bvh, .fbx, .glb"])])
def test_bad_input_is_one_report_and_changes_nothing(rig_run, case, words):
    bad = rig_run[0]["bad"][case]
    assert bad["status"] == "RuntimeError" and bad["unchanged"], bad
    assert "\n" not in bad["message"]
    for w in words:
        assert w in bad["message"], bad["message"]


# ---- a generated Rigify rig: FK controls or DEF bones, and the foot pin -------------------
@pytest.fixture(scope="session", params=sorted(PYTHONS))
def rigify_run(request, rig_zip, clips, tmp_path_factory):
    out = tmp_path_factory.mktemp(f"rigify{request.param}")
    result = run_bpy_script(request.param, "rigify_check.py", [rig_zip, clips[0], clips[1], out],
                            out, out / "user_resources", 900)
    assert result["blender"].startswith(request.param)
    return result, dict(np.load(out / "rigify_arrays.npz"))


@pytest.mark.parametrize("mode", ["fk", "def", "auto"])
def test_generated_rigify_def_bones_follow_the_smpl_bones(rigify_run, mode):
    """Measured on the evaluated DEF bones whichever bones carry the keys."""
    result, arrays = rigify_run
    info = result["apply"][mode]
    assert info["status"] == ["FINISHED"], info
    assert info["new_actions"] == 1 and info["flips"] == 0
    assert info["mode"] == ("DEF" if mode == "def" else "FK")
    assert all(n.startswith("DEF-") for n in info["mapping"].values() if n)
    errs = direction_errors(arrays["smpl"], arrays[mode], info["present"])
    assert len(errs) == 17                   # every SMPL bone but the leaves
    worst = max(float(e.max()) for e in errs.values())
    assert worst < 3.0, {j: round(float(e.max()), 2) for j, e in errs.items()}
    smpl = arrays["smpl"][:, list(TOES), 2]
    rig = arrays[mode][:, [info["present"].index(f"{s}_foot") for s in ("left", "right")], 2]
    contact = smpl < 0.02
    assert contact.sum() > 10 and np.abs(rig - smpl)[contact].max() < 0.02


def test_generated_rigify_fk_mode_keys_the_controls_at_fk(rigify_run):
    info = rigify_run[0]["apply"]["fk"]
    assert len(info["switches"]) == 4 and set(info["switches"].values()) == {1.0}
    assert info["def_constraints_on"] > 0           # the DEF bones follow the rig
    assert 20 <= info["keyed_bones"] <= 40          # controls, not every bone


def test_generated_rigify_def_mode_keys_the_deform_bones(rigify_run):
    info = rigify_run[0]["apply"]["def"]
    assert info["def_constraints_on"] == 0 and info["keyed_bones"] >= 100


def test_generated_rigify_ten_seconds_apply(rigify_run):
    """Timed by tools/retarget_quality.py --rigify (BENCHMARKS.md), not asserted here."""
    assert set(rigify_run[0]["long"]) == {"FK", "DEF"}
    for mode, info in rigify_run[0]["long"].items():
        assert info["status"][0] == ["FINISHED"], (mode, info)


@pytest.mark.parametrize("case,words", [
    ("metarig_fk", ["no generated Rigify rig", "generate it"]),
    ("metarig_def", ["no generated Rigify rig"]),
    ("missing_control", ["no FK control for 'ORG-thigh.L'", "thigh_fk.L"])])
def test_generated_rigify_bad_input_is_one_report_and_changes_nothing(rigify_run, case, words):
    bad = rigify_run[0]["bad"][case]
    assert bad["status"] == "RuntimeError" and bad["unchanged"], bad
    assert "\n" not in bad["message"]
    for w in words:
        assert w in bad["message"], bad["message"]


def test_generated_rigify_pin_feet_holds_the_ankles(rigify_run):
    """Pin Feet on the real walk: the evaluated DEF ankles stay put on the SMPL ankle-contact
    frames (they slide without it), and the frames off contact are the unpinned motion."""
    from core.footpin import ANKLE_COLUMN, foot_slide
    from core.motion import foot_contacts
    result, arrays = rigify_run
    con = foot_contacts(arrays["smpl"], 30.0)
    for mode in ("fk", "def"):
        free, pinned = arrays[mode], arrays[mode + "_pinned"]
        present = result["apply"][mode + "_pinned"]["present"]
        for s in ("left_", "right_"):
            k, c = present.index(s + "ankle"), con[:, ANKLE_COLUMN[s]]
            assert foot_slide(free[:, k], c)[0] > 0.003
            assert foot_slide(pinned[:, k], c)[1] < 0.001
        off = ~(con[:, 0] | con[:, 2])
        assert np.abs(pinned[off] - free[off]).max() < 1e-4
