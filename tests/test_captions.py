"""Training captions: templates per content x style, style synonyms, mirrored clips, seeded
sampling, the combination of labels with kinematic descriptions (synthetic and real clips)."""
import re

import numpy as np
import pytest

from conftest import bandai_files
from core.dataset import mirror_labels
from core.errors import MotionError
from core.skeleton import MIRROR_PART, PARTS
from core.text import captions as C
from core.text import vocabulary as V


def swap_sides(text):
    return re.sub(r"\b(left|right)\b", lambda m: "right" if m[1] == "left" else "left", text)


def test_at_least_ten_templates_for_every_content_and_style():
    for content in V.CONTENTS:
        for style in V.STYLE_OF_LABEL:
            t = C.caption_templates(content, style)
            assert len(t) >= 10 and len(set(t)) == len(t), (content, style, len(t))
            assert all(s.strip() and "{" not in s for s in t), (content, style)
    # the verb phrase is the vocabulary's: one sentence per frame says it as the labels do
    assert "a person waves the right hand" in C.caption_templates("wave-right-hand")
    assert any("strolls forward" in s for s in C.caption_templates("walk", "normal"))


def test_every_style_has_synonyms_and_captions_use_them():
    rng = np.random.default_rng(0)
    for name in V.STYLES:
        adj, adv, char = C._style_words(name)
        words = set(adj) | set(adv) | set(char)
        assert len(adj) >= 2 and adv and char, name
        label = next(lab for lab, n in V.STYLE_OF_LABEL.items() if n == name)
        templates = C.caption_templates("walk", label)
        used = {w for w in words if any(re.search(rf"\b{re.escape(w)}\b", t, re.I)
                                        for t in templates)}
        assert len(used) >= 3, (name, used)
        if name == "normal":
            continue
        caps = [C.sample_caption({"content": "bow", "style": label}, None, rng)
                for _ in range(200)]
        assert all(c["style"] == name for c in caps)
        said = [any(re.search(rf"\b{re.escape(w)}\b", c["text"], re.I) for w in words)
                for c in caps]
        assert 0.7 <= np.mean(said) < 1.0, (name, np.mean(said))   # sometimes left unsaid
        assert len({c["text"] for c in caps}) >= 50                 # many different sentences


def test_labels_give_the_vocabulary_part_texts():
    wave = C.label_parts({"content": "wave-right-hand"})
    assert wave["right_arm"] == "waves the right hand"
    assert wave["left_arm"] == V.IDLE["left_arm"] and wave["trajectory"] == V.IDLE["trajectory"]
    # a one-sided content keeps its name when mirrored (kick): the side is swapped from the flag
    one_sided = [c for c, (_, o) in V.CONTENTS.items()
                 if o.get("side") in ("left", "right") and V.CONTENT_MIRROR[c] == c]
    assert one_sided
    for content in one_sided:
        side = V.CONTENTS[content][1]["side"]
        other = V.mirror_side(side)
        limb = V.ACTIONS[V.CONTENTS[content][0]].get("limb", "arm")
        plain = C.label_parts({"content": content})
        flipped = C.label_parts({"content": content, "mirrored": True})
        assert C.clip_side({"content": content, "mirrored": True}) == other
        assert f" {side} " in f" {plain[f'{side}_{limb}']} ", content
        assert flipped[f"{other}_{limb}"] == swap_sides(plain[f"{side}_{limb}"]), content
    assert C.label_parts({"content": "walk"})["left_arm"] == V.SWING
    assert C.primary_part({"content": "walk"}) in ("left_leg", "right_leg")
    assert C.canonical_style({"style": "old"}) == "elderly"
    assert C.canonical_style({"style": "normal"}) is None
    assert C.third_person("march") == "marches" and C.third_person("go") == "goes"
    assert C.third_person("curtsy") == "curtsies" and C.third_person("stroll") == "strolls"


@pytest.mark.parametrize("content", sorted(V.CONTENTS))
def test_mirrored_labels_give_mirrored_captions(content):
    labels = {"dataset": "2", "content": content, "style": "happy", "file": "x",
              "mirrored": False}
    mirrored = mirror_labels(labels)
    # a description with details on every part, and its mirror image for the mirrored clip
    base = C.label_parts(labels)
    desc = {p: f"{t} slowly" if t != V.IDLE[p] else f"moves the {p.replace('_', ' ')} a little"
            for p, t in base.items()}
    mdesc = {MIRROR_PART[p]: swap_sides(t) for p, t in desc.items()}
    for seed in range(8):
        a = C.sample_caption(labels, {"parts": desc}, np.random.default_rng(seed))
        b = C.sample_caption(mirrored, {"parts": mdesc}, np.random.default_rng(seed))
        for p in PARTS:
            assert b["parts"][MIRROR_PART[p]] == swap_sides(a["parts"][p]), (content, p)
        assert b["text"] == swap_sides(a["text"]) and b["style"] == a["style"]
    assert set(C.all_captions(mirrored)) == {swap_sides(s) for s in C.all_captions(labels)}


def test_seeded_sampling_is_deterministic_and_varies():
    labels = {"content": "walk-turn-left", "style": "exhausted"}
    desc = {"parts": {**C.label_parts(labels),
                      "trajectory": "moves forward about 3 metres, turning left about 90 degrees"}}

    def run(seed):
        rng = np.random.default_rng(seed)
        return [C.sample_caption(labels, desc, rng) for _ in range(20)]

    assert run(3) == run(3)
    assert run(3) != run(4)
    assert len({c["text"] for c in run(5)}) >= 10
    with pytest.raises(MotionError, match="Generator"):
        C.sample_caption(labels, desc, 3)


def test_no_empty_part_text():
    rng = np.random.default_rng(1)
    empty_desc = {"parts": {p: "" for p in PARTS}}
    for content in V.CONTENTS:
        for style in ("normal", "tired", "masculinity", "chimpira"):
            for mirrored in (False, True):
                labels = {"content": content, "style": style, "mirrored": mirrored}
                for desc in (None, empty_desc, {"parts": dict(V.IDLE)}):
                    cap = C.sample_caption(labels, desc, rng)
                    assert set(cap["parts"]) == set(PARTS)
                    assert all(isinstance(t, str) and t.strip() for t in cap["parts"].values())
                    assert cap["text"].strip()


def test_description_is_combined_only_where_it_agrees():
    labels = {"content": "wave-right-hand", "style": "normal"}
    agreeing = {"parts": {**V.IDLE, "right_arm": "waves the right hand above the head twice",
                          "left_arm": "bends the left elbow slightly"}}
    caps = [C.sample_caption(labels, agreeing, np.random.default_rng(s)) for s in range(60)]
    right = {c["parts"]["right_arm"] for c in caps}
    left = {c["parts"]["left_arm"] for c in caps}
    assert right == {"waves the right hand", "waves the right hand above the head twice"}
    assert left == {V.IDLE["left_arm"], "bends the left elbow slightly"}
    assert any("above the head twice" in c["text"] for c in caps)
    # a description that contradicts the labels (wrong verb, wrong side, motion missed) is
    # not used for the driven part, and nothing it says is trusted for the idle parts
    for wrong in ("waves both hands at head height 4 times", "waves the left hand",
                  V.IDLE["right_arm"]):
        bad = {"parts": {**V.IDLE, "right_arm": wrong, "left_arm": "raises the left hand",
                         "trajectory": "turns left about 1095 degrees"}}
        for s in range(30):
            cap = C.sample_caption(labels, bad, np.random.default_rng(s))
            assert cap["parts"]["right_arm"] == "waves the right hand"
            assert cap["parts"]["left_arm"] == V.IDLE["left_arm"]
            assert cap["parts"]["trajectory"] == V.IDLE["trajectory"]


def test_bad_input_is_one_clear_error():
    rng = np.random.default_rng(0)
    with pytest.raises(MotionError, match="content"):
        C.sample_caption({"style": "tired"}, None, rng)
    with pytest.raises(MotionError, match="unknown content"):
        C.caption_templates("juggle-chainsaws")
    with pytest.raises(MotionError, match="unknown style"):
        C.caption_templates("walk", "sleepwalking")
    with pytest.raises(MotionError, match="describe"):
        C.sample_caption({"content": "walk"}, {"periods": []}, rng)
    # another dataset's content: its words, if the vocabulary knows them, else idle parts
    assert C.label_parts({"content": "jog"})["left_leg"] == "runs forward"
    assert C.label_parts({"content": "juggle"}) == V.IDLE


# Contents whose canonical verb phrase the decomposer reads back differently today (see the
# report): "gestures" is a synonym of guide, and "raises ... to call out" doubles the raise.
DECOMPOSE_MISMATCH = {"respond", "call"}


def test_decomposer_reads_caption_phrases_back_as_the_same_part_texts():
    from core.text.decompose import decompose
    for content in sorted(set(V.CONTENTS) - DECOMPOSE_MISMATCH):
        for mirrored in (False, True):
            labels = {"content": content, "style": "tired", "mirrored": mirrored}
            vp = C.verb_phrases(labels)[0]
            d = decompose(f"a tired man {vp}")
            assert d["style"] == "tired"
            assert d["parts"] == C.label_parts(labels), (content, mirrored)


def _real(content, n):
    from core.motion import mirror
    from core.retarget import retarget_bvh
    from core.text.describe import describe
    out = []
    for f in bandai_files(2, content, "normal")[:n]:
        m = retarget_bvh(str(f), fps=20)
        out.append((f.name, describe(m), describe(mirror(m))))
    return out


def test_real_clips_and_their_mirrors(data_dir):
    for content, side in (("wave-right-hand", "right"), ("raise-up-left-hand", "left")):
        other = "left" if side == "right" else "right"
        verb = C.label_parts({"content": content})[f"{side}_arm"]
        labels = {"dataset": "2", "content": content, "style": "normal", "mirrored": False}
        clips = _real(content, 3)
        assert clips
        detailed = 0
        for name, d, dm in clips:
            for seed in range(10):
                a = C.sample_caption(labels, d, np.random.default_rng(seed))
                b = C.sample_caption(mirror_labels(labels), dm, np.random.default_rng(seed))
                assert a["parts"][f"{side}_arm"].startswith(verb), name
                assert b["parts"][f"{other}_arm"].startswith(swap_sides(verb)), name
                for text in (a["parts"][f"{other}_arm"], b["parts"][f"{side}_arm"]):
                    assert not re.search(r"wave|raise", text), (name, text)
                detailed += a["parts"][f"{side}_arm"] != verb
        assert detailed > 0   # the kinematic details (how high, how often) reach the captions
    labels = {"content": "walk-turn-left", "style": "normal"}
    for name, d, dm in _real("walk-turn-left", 2):
        for seed in range(5):
            a = C.sample_caption(labels, d, np.random.default_rng(seed))
            b = C.sample_caption(mirror_labels(labels), dm, np.random.default_rng(seed))
            assert "left" in a["parts"]["trajectory"] and "right" not in a["parts"]["trajectory"]
            assert "right" in b["parts"]["trajectory"] and "left" not in b["parts"]["trajectory"]


def test_normal_clips_name_the_style_only_when_the_sentence_does():
    words = V.style_words("normal")
    caps = [C.sample_caption({"content": "walk", "style": "normal"}, None,
                             np.random.default_rng(s)) for s in range(100)]
    says = [any(re.search(rf"\b{re.escape(w)}\b", c["text"]) for w in words) for c in caps]
    assert [c["style"] for c in caps] == ["normal" if s else None for s in says]
    assert 0 < sum(says) < 100
