"""The optional IK pass of apply_to_rig (core.footpin): a sliding contact foot is pinned, the
frames off contact are untouched bit for bit, the pinned pose is one the rig's bones can
play (Blender's forward kinematics of the keyed basis gives the same heads), and on a real
walk onto a rig of other proportions the foot slide on contact frames drops."""
import numpy as np
import pytest

from conftest import bandai_files
from core import footpin
from core import quat as Q
from core import rigapply as RA
from core import retarget as R
from core.motion import foot_contacts
from test_retarget_auto import UE
from test_retarget_rig import blender_fk, make_rig

LEG = ("thigh_l", "calf_l", "foot_l")


def _sliding_leg(T=40):
    """A rig leg (hip, knee bent 30 degrees, ankle, toe) swinging about the hip, so its ankle
    slides about 3 mm a frame: world rotations G and heads per frame."""
    rig = make_rig(UE, rolls=2, extras=False)
    names = list(rig.names)
    hip, knee, ankle = (names.index(n) for n in LEG)
    G = np.tile(rig.rotations, (T, 1, 1))
    heads = np.tile(rig.heads, (T, 1, 1)).astype(float)
    x = np.array([1.0, 0.0, 0.0])

    def turn(top, q):                  # the subtree of `top` turned about its head
        for d in footpin._subtree(rig.parents, top):
            G[:, d] = Q.mul(q, G[:, d])
            heads[:, d] = heads[:, top] + Q.rotate(q, heads[:, d] - heads[:, top])
    turn(knee, np.tile(Q.from_axis_angle(x, 0.5), (T, 1)))
    turn(hip, Q.from_axis_angle(np.tile(x, (T, 1)), -0.25 + 0.004 * np.arange(T)))
    return rig, (hip, knee, ankle), G, heads, len(names)


def test_a_slid_contact_foot_is_pinned_and_other_frames_are_untouched():
    rig, (hip, knee, ankle), G, heads, B = _sliding_leg()
    contact = np.zeros(len(G), bool)
    contact[10:25] = True
    left = np.tile([1.0, 0.0, 0.0], (len(G), 1))
    G2, H2 = footpin.pin_leg(G, heads, rig.parents, hip, knee, ankle, contact, left)
    lock = heads[10:25, ankle].mean(axis=0)
    assert np.abs(H2[10:25, ankle] - lock).max() < 1e-3
    off = ~contact
    assert np.array_equal(G2[off], G[off]) and np.array_equal(H2[off], heads[off])
    assert np.array_equal(H2[:, hip], heads[:, hip])            # the hip stays
    for a, b in ((hip, knee), (knee, ankle)):                   # bone lengths kept
        assert np.allclose(np.linalg.norm(H2[:, b] - H2[:, a], axis=-1),
                           np.linalg.norm(heads[:, b] - heads[:, a], axis=-1), atol=1e-7)
    foot = footpin._subtree(rig.parents, ankle)
    assert np.allclose(G2[:, foot], G[:, foot])                 # the foot's orientation kept
    # the heads are what the turned bones give: each child rigid with its parent's pose
    for d in footpin._subtree(rig.parents, hip)[1:]:
        p = rig.parents[d]
        turn = Q.mul(G2[:, p], np.broadcast_to(Q.conj(rig.rotations[p]), (len(G), 4)))
        want = H2[:, p] + Q.rotate(turn, np.broadcast_to(rig.heads[d] - rig.heads[p],
                                                        (len(G), 3)))
        assert np.abs(H2[:, d] - want).max() < 1e-6, rig.names[d]


def test_two_bone_turns_reach_the_target_in_the_chain_plane():
    rng = np.random.default_rng(0)
    pa = rng.normal(size=(50, 3))
    pb = pa + rng.normal(size=(50, 3)) * 0.4
    pc = pb + rng.normal(size=(50, 3)) * 0.4
    d = footpin._unit(rng.normal(size=(50, 3)))
    target = pa + d * np.maximum(np.linalg.norm(pb - pa, axis=-1),
                                 np.linalg.norm(pc - pb, axis=-1))[:, None]   # in reach
    Da, Db = footpin.two_bone_turns(pa, pb, pc, target, np.tile([1.0, 0, 0], (50, 1)))
    b2 = pa + Q.rotate(Da, pb - pa)
    c2 = b2 + Q.rotate(Db, pc - pb)
    assert np.abs(c2 - target).max() < 1e-9


@pytest.fixture(scope="module")
def walk(data_dir):
    return R.retarget_bvh(bandai_files(2, "walk")[0])


def slide(rig, pose, motion):
    """(mean, max) ankle slide in metres over both legs' contact frames."""
    con = foot_contacts(motion.positions(), motion.fps)
    heads, _ = blender_fk(rig, pose)
    out = [footpin.foot_slide(heads[:, rig.names.index(n)] / pose.scale,
                              con[:, footpin.ANKLE_COLUMN[s]])
           for n, s in (("foot_l", "left_"), ("foot_r", "right_"))]
    return np.mean([o[0] for o in out]), max(o[1] for o in out)


def test_real_walk_onto_a_taller_rig_slides_less_with_the_pin(walk):
    rig = make_rig(UE, apose=30.0, rolls=4, height=1.25)
    free = RA.apply_motion(walk, rig)
    pinned = RA.apply_motion(walk, rig, pin_feet=True)
    before, after = slide(rig, free, walk), slide(rig, pinned, walk)
    assert after[0] < 0.25 * before[0] and after[0] < 0.002, (before, after)
    # off contact the two are the same motion
    con = foot_contacts(walk.positions(), walk.fps)
    free_frames = ~(con[:, 0] | con[:, 2])
    assert np.array_equal(free.basis[free_frames], pinned.basis[free_frames])
    assert (np.einsum("tbi,tbi->tb", pinned.basis[1:], pinned.basis[:-1]) >= 0).all()
