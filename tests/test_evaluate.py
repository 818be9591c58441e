"""Evaluator features and the shipped evaluators (models/evaluators) on real held-out clips."""
import numpy as np
import pytest

from conftest import DATA
from core import quat as Q
from core.activity import GROUPS, content_activity
from core.dataset import TRAIN_FPS
from core.features import FEATURE_DIM, motion_features
from core.motion import rest_motion


def test_features_of_a_synthetic_walk():
    m = rest_motion(61, fps=30.0)
    m.root_translation[:, 1] -= np.arange(61) / 30.0 * 1.2         # 1.2 m/s toward -Y (forward)
    f = motion_features(m)
    assert f.shape == (41, FEATURE_DIM)                             # 2 s at 20 fps
    vel = f[:, 66:132].reshape(-1, 22, 3)
    assert np.allclose(vel[:, :, 1], 1.2, atol=1e-5)                # forward in the body frame
    assert np.allclose(vel[:, :, 0], 0.0, atol=1e-5)
    local = f[:, :66].reshape(-1, 22, 3)
    assert local[0, 20, 0] > 0.5                                    # left wrist on the left


def test_features_do_not_depend_on_where_or_which_way_the_body_stands():
    m = rest_motion(30)
    m.rotations[:, 18] = Q.from_axis_angle([0, 1, 0], np.linspace(0, 1.5, 30))
    turned = m.copy()
    yaw = Q.from_yaw(np.full(30, 2.0))
    turned.rotations[:, 0] = Q.mul(yaw, m.rotations[:, 0])
    turned.root_translation = Q.rotate(yaw, m.root_translation) + [3.0, -1.0, 0.0]
    assert np.allclose(motion_features(m), motion_features(turned), atol=1e-5)


def test_activity_classes_of_contents():
    assert content_activity("wave-left-hand") == {"left_arm": "wave", "right_arm": "idle",
                                                  "locomotion": "stand", "torso": "upright"}
    # a mirrored clip carries the mirrored label already; one-sided unnamed contents swap
    assert content_activity("wave-right-hand", mirrored=True)["right_arm"] == "wave"
    assert content_activity("bye", mirrored=True)["left_arm"] == "wave"
    assert content_activity("walk-turn-left")["locomotion"] == "turn-left"
    for g, classes in GROUPS.items():
        assert len(set(classes)) == len(classes)


@pytest.fixture(scope="module")
def held_out(data_dir):
    """Real test-split files (the split the evaluators never saw), 2 per dataset-2 content."""
    from core.dataset import assign_splits, discover
    from core.retarget import retarget_bvh
    sources, _ = discover(data_dir / "Bandai-Namco-Research-Motiondataset-2")
    split = assign_splits(sources)
    picked, per = [], {}
    for s in sources:
        if split[(s.dataset, s.file)] == "test" and per.get(s.content, 0) < 2:
            per[s.content] = per.get(s.content, 0) + 1
            picked.append((s, retarget_bvh(s.path, fps=TRAIN_FPS)))
    return picked


def test_evaluator_recognises_held_out_real_clips(held_out):
    from core.evaluate import get_evaluator
    ev = get_evaluator()
    motions = [m for _, m in held_out]
    preds = ev.classify(motions)
    content = np.mean([p["content"] == s.content for (s, _), p in zip(held_out, preds)])
    parts = [p[g] == content_activity(s.content)[g]
             for (s, _), p in zip(held_out, preds) for g in GROUPS]
    assert len(held_out) == 20
    assert content >= 0.85 and np.mean(parts) >= 0.9, (content, np.mean(parts))
    # mirrored clips: the mirrored label (wave-left-hand <-> wave-right-hand)
    from core.text.vocabulary import mirror_content
    mirrored = ev.classify([m.mirrored() for m in motions])
    acc = np.mean([p["content"] == mirror_content(s.content) for (s, _), p in zip(held_out, mirrored)])
    assert acc >= 0.85, acc


def test_evaluator_is_deterministic_and_embeds(held_out):
    from core.evaluate import get_evaluator
    ev = get_evaluator()
    motions = [m for _, m in held_out[:4]]
    a, b = ev.embed(motions), ev.embed(motions)
    assert a.shape == (4, 256) and np.array_equal(a, b)


def test_retrieval_model_matches_held_out_clips_to_their_captions(held_out):
    from core.evaluate import get_evaluator
    from core.text.captions import all_captions
    ev = get_evaluator()
    me = ev.motion_text([m for _, m in held_out])
    te = ev.text([all_captions({"dataset": s.dataset, "content": s.content, "style": s.style,
                                "file": s.file, "mirrored": False})[0] for s, _ in held_out])
    sims = te @ me.T                                  # (texts, motions)
    rank = np.sum(sims > np.diag(sims)[:, None], axis=1)
    # 10 contents, 2 clips each: the true clip or its same-content twin should be near the top
    assert np.mean(rank < 3) >= 0.6, rank
    assert np.mean(np.diag(sims)) > np.mean(sims) + 0.1


def test_evaluator_sees_arm_actions_on_a_walking_body(held_out):
    """Compositions the data never shows (a real held-out walk with the arms of a real
    held-out wave/raise pasted in) are read part by part, not by whole-body shortcut."""
    from core.generate.retrieval import loop_to_length, paste_parts
    from core.evaluate import get_evaluator
    ev = get_evaluator()
    by_content = {}
    for s, m in held_out:
        by_content.setdefault(s.content, []).append(m)
    cases = [("wave-left-hand", ["left_arm"], {"left_arm": "wave", "right_arm": "idle"}),
             ("raise-up-right-hand", ["right_arm"], {"right_arm": "raise", "left_arm": "idle"}),
             ("wave-both-hands", ["left_arm", "right_arm"], {"left_arm": "wave",
                                                             "right_arm": "wave"})]
    hits = []
    for base in by_content["walk"]:
        for donor_content, parts, want in cases:
            for donor in by_content[donor_content]:
                m = paste_parts(base, loop_to_length(donor, base.num_frames), parts,
                                (0, base.num_frames))
                pred = ev.classify([m])[0]
                hits += [pred[g] == c for g, c in want.items()]
                hits.append(pred["locomotion"] == "walk")
    assert np.mean(hits) >= 0.85, np.mean(hits)
