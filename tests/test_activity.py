"""One list of dataset contents: the caption vocabulary's, read by the evaluators' classes."""
import json

from core import activity
from core.paths import EVALUATORS_DIR
from core.text import vocabulary as V


def test_contents_do_not_drift():
    """Every content has its classes, every class table entry is a content, and the order is
    the trained content head's (a new content goes at the end, then the evaluators retrain)."""
    assert activity.CONTENTS == tuple(V.CONTENTS)
    assert set(activity._CLASSES) == set(V.CONTENTS)
    assert list(V.CONTENT_MIRROR) == list(V.CONTENTS)
    heads = json.loads((EVALUATORS_DIR / "evaluators.json").read_text())["heads"]
    assert tuple(heads["content"]) == activity.CONTENTS


def test_classes_are_known_and_sides_come_from_the_vocabulary():
    for content in activity.CONTENTS:
        for mirrored in (False, True):
            classes = activity.content_activity(content, mirrored)
            assert all(classes[g] in activity.GROUPS[g] for g in activity.GROUPS)
    assert activity.content_activity("wave-left-hand")["left_arm"] == "wave"
    assert activity.content_activity("wave-left-hand")["right_arm"] == "idle"
    assert activity.content_activity("bye", mirrored=True)["left_arm"] == "wave"  # right-handed
    assert activity.content_activity("kick")["left_arm"] == "idle"


def test_mirror_content_is_one_rule_for_every_dataset():
    assert V.mirror_content("walk-turn-left") == "walk-turn-right"
    assert V.mirror_content("turn_left_fast") == "turn_right_fast"
    assert V.mirror_content("punch") == "punch"
    assert all(V.mirror_content(V.mirror_content(c)) == c for c in V.CONTENTS)
