"""The procedural mannequin (core/body.py): geometry, skinning weights, sides, any height; and
the Blender object addon/body.py makes of it (bpy module in a subprocess)."""
import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT
from core.body import SIDES, body_mesh, side_of
from core.skeleton import JOINTS, REST_HEIGHT, scaled_offsets

PYTHON = ROOT / ".venv" / "bin" / "python"
PYTHONS = {"4.5": PYTHON, "5.0": ROOT / ".venv50" / "bin" / "python"}


def test_every_bone_skins_part_of_one_mesh():
    b = body_mesh()
    n = len(b.vertices)
    assert np.isfinite(b.vertices).all()
    assert b.faces.min() >= 0 and b.faces.max() < n
    total = np.zeros(n)
    for joint in JOINTS:
        index, weight = b.weights[joint]
        assert len(index), f"{joint} deforms nothing"
        assert (weight > 0).all() and (weight <= 1).all()
        total[index] += weight
    np.testing.assert_allclose(total, 1.0, atol=1e-9)   # every vertex fully weighted


def test_left_and_right_are_the_characters_own_sides():
    """Left (+X: the rest pose faces -Y) pieces are one colour, right ones the other."""
    b = body_mesh()
    centre = b.vertices[b.faces[:, 0]]
    left, right = b.face_side == SIDES.index("left"), b.face_side == SIDES.index("right")
    assert left.any() and right.any()
    assert (centre[left, 0] > 0).all() and (centre[right, 0] < 0).all()
    assert side_of("left_wrist") == 1 and side_of("right_foot") == 2 and side_of("neck") == 0
    # mirror-symmetric: as many faces on each side
    assert left.sum() == right.sum()


@pytest.mark.parametrize("height", [1.2, 1.75, 2.1])
def test_body_fits_the_skeletons_height(height):
    b = body_mesh(scaled_offsets(height))
    z = b.vertices[:, 2]
    assert z.min() == pytest.approx(0.0, abs=1e-9)               # standing on the ground
    assert z.max() == pytest.approx(height, rel=0.04)            # head top at the height
    def span(body):
        return np.ptp(body.vertices[:, 0])                       # T-pose, fingertip to tip
    assert span(b) == pytest.approx(span(body_mesh()) * height / REST_HEIGHT, rel=1e-6)


def test_bad_offsets_are_refused():
    with pytest.raises(ValueError, match="offsets"):
        body_mesh(np.zeros((21, 3)))


BLENDER_CHECK = r"""
import json, sys
sys.path.insert(0, sys.argv[1])
import bpy
import numpy as np
from core.batch.render import addon_module
armature = addon_module("armature")
body = addon_module("body")
from text2motion.core import quat as Q
from text2motion.core.skeleton import JOINT_INDEX
bpy.ops.wm.read_factory_settings(use_empty=True)
arm = armature.create_armature(bpy.context, name="SMPL", height=1.6)
obj = body.add_body(bpy.context, arm)
dg = bpy.context.evaluated_depsgraph_get()
def verts():
    ev = obj.evaluated_get(bpy.context.evaluated_depsgraph_get())
    return np.array([ (ev.matrix_world @ v.co)[:] for v in ev.to_mesh().vertices])
rest = verts()
# bend the left elbow 90 degrees: only vertices weighted to the left forearm/hand move
pb = arm.pose.bones["left_elbow"]
pb.rotation_quaternion = (0.7071, 0.0, 0.0, 0.7071)
bpy.context.view_layer.update()
bent = verts()
moved = np.linalg.norm(bent - rest, axis=1) > 1e-4
groups = {g.index: g.name for g in obj.vertex_groups}
moved_groups = set()
for v in obj.data.vertices:
    if moved[v.index]:
        moved_groups |= {groups[g.group] for g in v.groups if g.weight > 0}
print(json.dumps({"groups": sorted(groups.values()), "modifier": obj.modifiers[0].type,
                  "parent": obj.parent.name, "height": float(rest[:, 2].max()),
                  "moved_right": bool((rest[moved, 0] < 0).any()),
                  "moved_groups": sorted(moved_groups),
                  "materials": [m.name for m in obj.data.materials]}))
"""


@pytest.mark.parametrize("version", sorted(PYTHONS))
def test_add_body_in_blender(tmp_path, version):
    if not PYTHONS[version].exists():
        pytest.skip(f"{PYTHONS[version]} missing (run `make setup`)")
    script = tmp_path / "check.py"
    script.write_text(BLENDER_CHECK)
    r = subprocess.run([str(PYTHONS[version]), str(script), str(ROOT)], capture_output=True,
                       text=True, timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert out["groups"] == sorted(JOINTS)
    assert out["modifier"] == "ARMATURE" and out["parent"] == "SMPL"
    assert out["height"] == pytest.approx(1.6, rel=0.04)
    assert not out["moved_right"]                      # bending the left arm moves only it
    assert set(out["moved_groups"]) <= {"left_shoulder", "left_elbow", "left_wrist"}
    assert out["materials"] == [f"body_{s}" for s in SIDES]


OPERATOR_CHECK = r"""
import json, sys
sys.path.insert(0, sys.argv[1] + "/tools")
from extension_loader import load_extension
import bpy
ext = load_extension()
bpy.ops.wm.read_factory_settings(use_empty=True)
ext.register()
out = {}
try:
    bpy.ops.motion.add_body()
except RuntimeError as e:                      # an ERROR report raises in a script
    out["no_armature"] = str(e)
out["objects_before"] = sorted(o.name for o in bpy.data.objects)
bpy.ops.motion.create_armature(name="Hero", height=1.9)
out["result"] = sorted(bpy.ops.motion.add_body(armature="Hero"))
body = bpy.data.objects["Hero_Body"]
out["parent"] = body.parent.name
out["groups"] = len(body.vertex_groups)
ext.unregister()
print(json.dumps(out))
"""


def test_add_body_operator(tmp_path):
    """bpy.ops.motion.add_body on the registered extension: needs an SMPL armature."""
    script = tmp_path / "op.py"
    script.write_text(OPERATOR_CHECK)
    r = subprocess.run([str(PYTHON), str(script), str(ROOT)], capture_output=True, text=True,
                       timeout=120)
    assert r.returncode == 0, r.stderr[-2000:]
    out = json.loads(r.stdout.strip().splitlines()[-1])
    assert "SMPL armature" in out["no_armature"] and out["objects_before"] == []
    assert out["result"] == ["FINISHED"] and out["parent"] == "Hero" and out["groups"] == 22
