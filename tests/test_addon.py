"""The authoring add-on in real Blender (bpy 4.5 and 5.0, background mode), installed from the
built linux zip into clean user resources: generate, variations, region edit (keys outside
bit for bit), curve following in world space, keyed poses, cancel, bad input, panels,
disable. The bpy 5.0 environment has no onnxruntime of its own: there the zip's bundled wheels
are what runs. tests/blender_scripts/addon_check.py drives Blender; this file judges."""
import json

import numpy as np
import pytest

from conftest import PYTHONS, run_bpy_script

FPS = 30
CM = 0.01


@pytest.fixture(scope="module", params=sorted(PYTHONS))
def run(request, extension_zip, tmp_path_factory):
    out = tmp_path_factory.mktemp(f"addon{request.param}")
    user = tmp_path_factory.mktemp(f"user{request.param}")
    res = run_bpy_script(request.param, "addon_check.py", [extension_zip, out], out, user, 900)
    res["version"] = request.param
    res["user"] = str(user)
    return res, dict(np.load(out / "arrays.npz"))


def test_installs_with_its_bundled_runtime(run):
    res, _ = run
    assert res["enabled"]
    if res["version"] == "5.0":            # no onnxruntime in that venv: the zip's wheel runs
        assert res["onnxruntime_file"].startswith(res["user"])


def test_generate_keys_every_frame_and_walks(run):
    res, a = run
    g = res["generate"]
    assert g["status"][0] == ["FINISHED"]
    assert g["key_counts"] == [4 * FPS]               # every F-curve keyed on every frame
    assert g["frame_range"] == [1.0, 4.0 * FPS]
    assert g["props"]["motion_prompt"] == "a person walks forward"
    assert g["props"]["motion_seed"] == 3 and g["props"]["motion_model"]
    assert len(json.loads(g["parts_json"])[0]) == 7
    travel = np.linalg.norm(a["walk_pelvis"][-1, :2] - a["walk_pelvis"][0, :2])
    assert travel > 1.5, f"a 4 s walk travelled {travel:.2f} m"
    assert g["same_keys_again"]


def test_variations_are_k_distinct_actions(run):
    v = run[0]["variations"]
    assert v["status"][0] == ["FINISHED"] and len(v["names"]) == 3
    assert v["seeds"] == [0, 1, 2] and v["pairwise_differ"]


def test_region_edit_keeps_every_key_outside(run):
    e = run[0]["edit"]
    assert e["status"][0] == ["FINISHED"] and e["edited"] != e["source"]
    assert e["source_kept"] and e["outside_identical"] and e["inside_changed"]
    h = run[0]["edit_hand"]
    assert h["status"][0] == ["FINISHED"] and h["others_identical"] and h["right_arm_keyed"]


def test_region_from_the_preview_range(run):
    e = run[0]["edit_preview"]
    assert e["status"][0] == ["FINISHED"]
    assert e["changed_frames"][0] >= 50 and e["changed_frames"][1] <= 60
    assert set(e["changed_paths"]) <= {"neck", "head"}


def test_region_edit_seams_are_smooth(run):
    d = run[1]["edit_forearm"]                        # frames 1..120, region 30..90
    step = np.degrees(np.arccos(np.clip((d[1:] * d[:-1]).sum(-1), -1, 1)))
    seams = [step[28], step[29], step[89], step[90]]  # steps 29->30, 30->31, 90->91, 91->92
    typical = np.percentile(step, 90)
    assert max(seams) <= max(2.5 * typical, 4.0), (seams, typical)


def _distance_to_polyline(points, poly, closed):
    if closed:
        poly = np.vstack([poly, poly[:1]])
    a, b = poly[:-1, :2], poly[1:, :2]
    ab = b - a
    t = np.clip((((points[:, None, :2] - a) * ab).sum(-1)) / np.maximum((ab * ab).sum(-1), 1e-12),
                0, 1)
    near = a + t[..., None] * ab
    return np.linalg.norm(points[:, None, :2] - near, axis=-1).min(axis=1)


@pytest.mark.parametrize("curve", ["circle", "s_curve"])
def test_pelvis_follows_the_curve_in_world_space(run, curve):
    res, a = run
    assert res["curve"][curve]["status"][0] == ["FINISHED"]
    pel, poly = a[f"curve_{curve}_pelvis"], a[f"curve_{curve}_poly"]
    d = _distance_to_polyline(pel, poly, bool(a[f"curve_{curve}_cyclic"]))
    assert d.max() < 1 * CM, f"pelvis up to {d.max() * 100:.2f} cm off the curve"
    assert np.linalg.norm(pel[0, :2] - poly[0, :2]) < 1 * CM       # starts at the first point
    assert np.linalg.norm(np.diff(pel[:, :2], axis=0), axis=-1).sum() > 3.0  # and goes along


def test_keyed_poses_are_hit(run):
    k = run[0]["keyframes"]
    assert k["status"][0] == ["FINISHED"] and k["max_error_deg"] < 0.01


def test_cancel_writes_nothing(run):
    c = run[0]["cancel"]
    assert c["status"][0] == ["CANCELLED"] and c["unchanged"]
    assert c["fraction"] > 0 and not c["job_after"]


BAD = ("no_armature", "non_smpl", "empty_prompt", "curve_one_point", "curve_zero_length",
       "corrupt_model", "missing_model", "range_outside_action", "while_running")


@pytest.mark.parametrize("case", BAD)
def test_bad_input_is_one_report_and_changes_nothing(run, case):
    b = run[0]["bad"][case]
    assert b["status"] == "RuntimeError" and b["unchanged"], b
    message = b["message"].removeprefix("Error: ")
    assert message and "\n" not in message and "Traceback" not in message


def test_bad_input_messages_name_the_problem(run):
    b = run[0]["bad"]
    assert "armature" in b["no_armature"]["message"]
    assert "Rig" in b["non_smpl"]["message"]
    assert "empty" in b["empty_prompt"]["message"]
    assert "one point" in b["curve_one_point"]["message"]
    assert "zero length" in b["curve_zero_length"]["message"]
    assert "config.json" in b["corrupt_model"]["message"]
    assert "missing" in b["missing_model"]["message"]
    assert "outside" in b["range_outside_action"]["message"]
    assert "still running" in b["while_running"]["message"]


def test_describe_decompose_results(run):
    res = run[0]
    assert res["describe"]["status"][0] == ["FINISHED"]
    assert "whole motion" in res["describe"]["text"]
    d = res["decompose"]
    assert len(d["periods"]) == 2 and d["left_arm"]
    assert d["kept_edit"] == "looks to the left" and d["edited_flag"]
    assert d["after_reset"] != "looks to the left"
    assert d["op"]["status"][0] == ["FINISHED"] and d["op"]["periods"] == 2
    r = res["results"]
    assert r["assign"][0] == ["FINISHED"] and r["playing"] == r["expected"]
    assert r["nla"][0] == ["FINISHED"] and r["tracks"] >= 1


def test_panels_show_only_what_exists(run):
    p = run[0]["panels"]
    assert p["problems"] == []
    for name in ("MOTION_PT_main", "MOTION_PT_character", "MOTION_PT_prompt",
                 "MOTION_PT_generate", "MOTION_PT_trajectory", "MOTION_PT_keyframes",
                 "MOTION_PT_region", "MOTION_PT_results"):
        assert name in p["names"]
    assert "motion.generate" in p["drawn"]["MOTION_PT_generate:settings"]
    assert "motion.cancel" in p["drawn"]["MOTION_PT_generate:job_running"]
    assert "part_left_arm" in p["drawn"]["MOTION_PT_prompt:settings"]
    assert "motion.edit_region" in p["drawn"]["MOTION_PT_region:settings"]


def test_disable_leaves_nothing_behind(run):
    d = run[0]["after_disable"]
    assert d == {"types": [], "scene_prop": False, "handlers": []}
