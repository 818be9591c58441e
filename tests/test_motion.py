"""Skeleton, quaternions, FK, resampling, mirroring, contacts and the contract .npz."""
import json

import numpy as np
import pytest

from core import quat as Q
from core import skeleton as S
from core.errors import MotionError
from core.motion import (Motion, foot_contacts, forward_kinematics, load_npz, rest_motion,
                         save_npz)


def random_motion(T=40, seed=0, fps=30.0):
    rng = np.random.default_rng(seed)
    rots = Q.normalize(rng.normal(size=(T, S.NUM_JOINTS, 4)) * 0.3 + np.array([1.0, 0, 0, 0]))
    root = np.cumsum(rng.normal(scale=0.01, size=(T, 3)), axis=0) + S.REST_OFFSETS[0]
    return Motion(fps, root, rots)


def test_skeleton_facts():
    assert S.JOINTS[0] == "pelvis" and S.JOINTS[21] == "right_wrist" and S.NUM_JOINTS == 22
    assert S.PARTS == ("head", "torso", "left_arm", "right_arm", "left_leg", "right_leg",
                       "trajectory")
    # every joint is in exactly one part
    all_joints = sorted(j for js in S.PART_JOINTS.values() for j in js)
    assert all_joints == sorted(S.JOINTS)
    # parents come before children; mirror is an involution that maps left_ to right_
    assert all(S.PARENTS[j] < j for j in range(1, 22))
    assert np.array_equal(S.MIRROR[S.MIRROR], np.arange(22))
    assert S.JOINTS[S.MIRROR[S.JOINT_INDEX["left_wrist"]]] == "right_wrist"
    rest = S.rest_positions()
    # T-pose, character's left is +X, toes on the ground, facing -Y, ~1.75 m tall
    assert rest[S.JOINT_INDEX["left_wrist"], 0] > 0.5
    assert np.isclose(rest[list(S.TOES), 2].min(), 0.0)
    assert rest[S.JOINT_INDEX["left_foot"], 1] < rest[S.JOINT_INDEX["left_ankle"], 1]
    assert abs(S.REST_HEIGHT - 1.75) < 1e-9
    assert np.allclose(rest[S.MIRROR] * [-1, 1, 1], rest)


def test_quaternion_round_trips():
    rng = np.random.default_rng(1)
    q = Q.normalize(rng.normal(size=(500, 4)))
    assert np.max(Q.angle_between(Q.from_matrix(Q.to_matrix(q)), q)) < 1e-6
    v = rng.normal(size=(500, 3))
    assert np.allclose(Q.rotate(q, v), (Q.to_matrix(q) @ v[..., None])[..., 0])
    assert np.allclose(Q.mul(q, Q.conj(q)), [1, 0, 0, 0])
    a, b = rng.normal(size=(2, 500, 3))
    assert np.allclose(Q.rotate(Q.between(a, b), a / np.linalg.norm(a, axis=-1, keepdims=True)),
                       b / np.linalg.norm(b, axis=-1, keepdims=True))
    yaw = np.linspace(-3, 3, 13)
    assert np.allclose(Q.yaw(Q.from_yaw(yaw)), yaw)
    cont = Q.make_continuous(q * np.where(rng.random(500) < 0.5, -1, 1)[:, None])
    assert np.all(np.sum(cont[1:] * cont[:-1], -1) >= 0)


def test_fk_rest_pose_and_known_rotation():
    m = rest_motion(2)
    assert np.allclose(m.positions()[0], S.rest_positions())
    # bend the left elbow 90 degrees about +Y: the forearm (along +X) turns to point -Z (down)
    m.rotations[1, S.JOINT_INDEX["left_elbow"]] = Q.from_axis_angle([0, 1, 0], np.pi / 2)
    p = m.positions()[1]
    d = p[S.JOINT_INDEX["left_wrist"]] - p[S.JOINT_INDEX["left_elbow"]]
    assert np.allclose(d, [0, 0, -np.linalg.norm(S.REST_OFFSETS[S.JOINT_INDEX["left_wrist"]])])


def test_fk_keeps_bone_lengths():
    m = random_motion()
    p = m.positions()
    for j in range(1, 22):
        length = np.linalg.norm(p[:, j] - p[:, S.PARENTS[j]], axis=-1)
        assert np.allclose(length, np.linalg.norm(S.REST_OFFSETS[j]), atol=1e-9)


def test_resample_exact_at_shared_frames():
    m = random_motion(61)
    r = m.resample(15.0)          # every second frame is shared
    assert r.num_frames == 31
    assert np.allclose(r.rotations, m.rotations[::2]) and np.allclose(r.root_translation,
                                                                      m.root_translation[::2])
    up = m.resample(60.0)
    assert up.num_frames == 121
    assert np.allclose(up.rotations[::2], m.rotations)
    assert np.allclose(np.linalg.norm(up.rotations, axis=-1), 1.0)


def test_mirror_swaps_sides_and_is_an_involution():
    m = random_motion()
    mm = m.mirrored()
    p, pm = m.positions(), mm.positions()
    assert np.allclose(pm, p[:, S.MIRROR] * [-1, 1, 1], atol=1e-9)
    assert np.allclose(mm.mirrored().positions(), p, atol=1e-12)


def test_foot_contacts_standing_and_sliding():
    m = rest_motion(30)
    assert foot_contacts(m.positions(), 30).all()
    m.root_translation[:, 0] += np.arange(30) * (1.0 / 30)       # slides at 1 m/s
    assert not foot_contacts(m.positions(), 30).any()


def test_ground_alignment():
    m = rest_motion(5)
    m.root_translation[:, 2] += 0.3
    g = m.grounded()
    assert np.isclose(g.positions()[:, list(S.TOES), 2].min(), 0.0)


def test_npz_round_trip(tmp_path):
    m = random_motion()
    m.meta = {"text": "waves", "seed": 3}
    path = tmp_path / "m.npz"
    save_npz(m, path)
    z = np.load(path, allow_pickle=False)
    assert str(z["format"]) == "smpl22-motion/1" and z["positions"].shape == (40, 22, 3)
    back = load_npz(path)
    assert np.allclose(back.rotations, m.rotations) and back.meta == m.meta
    assert np.allclose(back.positions(), m.positions())


def _write(path, **over):
    m = random_motion(5)
    data = dict(format=np.array("smpl22-motion/1"), fps=np.array(30.0),
                joint_names=np.array(S.JOINTS), parents=S.PARENTS, offsets=m.offsets,
                root_translation=m.root_translation, rotations=m.rotations,
                meta=np.array(json.dumps({})))
    data.update(over)
    data = {k: v for k, v in data.items() if v is not None}
    np.savez(path, **data)
    return path


@pytest.mark.parametrize("over,word", [
    (dict(rotations=np.full((5, 22, 4), np.nan)), "rotations"),
    (dict(rotations=np.ones((5, 21, 4)) * 0.5), "rotations"),
    (dict(rotations=np.tile([2.0, 0, 0, 0], (5, 22, 1))), "unit quaternion"),
    (dict(root_translation=None), "root_translation"),
    (dict(format=np.array("other/2")), "format"),
    (dict(joint_names=np.array(S.JOINTS[::-1])), "joint_names"),
    (dict(fps=np.array(-1.0)), "fps"),
])
def test_npz_bad_input_names_file_and_key(tmp_path, over, word):
    path = _write(tmp_path / "bad.npz", **over)
    with pytest.raises(MotionError) as e:
        load_npz(path)
    assert "bad.npz" in str(e.value) and word in str(e.value)


def test_npz_slightly_off_quaternions_are_normalised(tmp_path):
    m = random_motion(5)
    path = _write(tmp_path / "ok.npz", rotations=m.rotations * 1.0005)
    assert np.allclose(np.linalg.norm(load_npz(path).rotations, axis=-1), 1.0)


def test_npz_not_a_file(tmp_path):
    (tmp_path / "junk.npz").write_text("hello")
    with pytest.raises(MotionError, match="junk.npz"):
        load_npz(tmp_path / "junk.npz")
    with pytest.raises(MotionError, match="missing.npz"):
        load_npz(tmp_path / "missing.npz")


def test_forward_kinematics_function_matches_method():
    m = random_motion()
    assert np.array_equal(forward_kinematics(m.root_translation, m.rotations, m.offsets),
                          m.positions())


def test_npz_fps_must_be_one_number(tmp_path):
    for bad in (np.array([30.0, 30.0]), np.array("thirty")):
        path = _write(tmp_path / "badfps.npz", fps=bad)
        with pytest.raises(MotionError, match="badfps.npz: key 'fps'"):
            load_npz(path)


def test_npz_unwritable_path_is_one_error_and_leaves_nothing(tmp_path):
    m = random_motion(3)
    with pytest.raises(MotionError, match="cannot write"):
        save_npz(m, tmp_path / "no_such_dir" / "m.npz")
    (tmp_path / "adir").mkdir()
    with pytest.raises(MotionError, match="adir: cannot write"):
        save_npz(m, tmp_path / "adir")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["adir"]
