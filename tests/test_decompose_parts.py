"""Issue 16: the words that name a body part decide where a phrase goes; directions stay with
the part; approach-then-act; explicit sides; held poses; split particles and back references.

Each row: a prompt and its periods in time order, read by core.text.expect.check (per period
the parts that must move, those that must stay idle, words a part's text must or must not
contain). The mutation tests show the checker fails when an expectation is wrong (sides
swapped, the approach period dropped), so a passing row means something.
"""
import json

import pytest

from core.errors import MotionError
from core.paths import REPO_ROOT
from core.text import vocabulary as V
from core.text.decompose import decompose, validate_decomposition
from core.text.expect import check, load, score

REST = ["h", "t", "legs", "tr"]      # a phrase about the arms leaves these idle

CASES = [
    # a phrase the rules cannot map goes to the parts its words name
    ("a man rubs his hands together",
     [{"active": ["arms"], "idle": REST}]),
    ("she drums her fingers on the table",
     [{"active": ["arms"], "idle": REST}]),
    ("the woman crosses her legs",
     [{"active": ["legs"], "idle": ["h", "arms", "tr"]}]),
    ("a man flexes his right knee",
     [{"active": ["rl"], "idle": ["ll", "arms", "tr", "h"]}]),
    ("he clenches his left fist",
     [{"active": ["la"], "idle": ["ra"] + REST}]),
    ("a person stretches her neck",
     [{"active": ["h"], "idle": ["arms", "legs", "tr"]}]),
    ("she arches her back",
     [{"active": ["t"], "idle": ["h", "arms", "legs", "tr"]}]),
    ("a person wiggles his toes",
     [{"active": ["legs"], "idle": ["h", "t", "arms", "tr"]}]),
    ("he rotates his wrists",
     [{"active": ["arms"], "idle": REST}]),
    ("she holds a cup in her left hand",
     [{"active": ["la"], "idle": ["ra"] + REST}]),
    ("someone juggles",          # no part named: the whole body, as before
     [{"active": ["h", "t", "arms", "legs", "tr"], "has": {"la": ["juggles"]}}]),
    ("she tilts her head to the left",
     [{"active": ["h"], "idle": ["t", "arms", "legs", "tr"],
       "has": {"h": ["tilts the head to the left"]}}]),
    ("the man stretches his legs",
     [{"active": ["legs"], "idle": ["arms", "tr"], "lacks": {"ll": ["arm"]}}]),
    # direction words stay with the part
    ("he holds both arms out to his sides",
     [{"active": ["arms"], "idle": REST,
       "has": {"la": ["holds both arms out to the sides"], "ra": ["out to the sides"]}}]),
    ("the woman stretches her arms out sideways",
     [{"active": ["arms"], "idle": REST, "has": {"la": ["out to the sides"]},
       "lacks": {"la": ["up"], "ra": ["up"]}}]),
    ("a man stretches his arms",
     [{"active": ["arms"], "idle": REST, "has": {"la": ["stretches both arms up"]}}]),
    ("she raises her right arm to the side",
     [{"active": ["ra"], "idle": ["la"] + REST, "has": {"ra": ["out to the side"]},
       "lacks": {"ra": ["sides"]}}]),
    ("he lifts both arms in front of him",
     [{"active": ["arms"], "idle": REST, "has": {"la": ["raises both hands forward"]}}]),
    ("he raises his hands up high",
     [{"active": ["arms"], "idle": REST, "has": {"la": ["raises both hands"]},
       "lacks": {"la": ["up"]}}]),
    ("a man holds his right arm out in front",
     [{"active": ["ra"], "idle": ["la"] + REST, "has": {"ra": ["in front"]}}]),
    ("the person puts both arms behind the back",
     [{"active": ["arms"], "idle": REST, "has": {"la": ["behind the back"]}}]),
    ("she holds her left arm up",
     [{"active": ["la"], "idle": ["ra"] + REST, "has": {"la": ["raised"]}}]),
    ("a man moves his right arm forward",
     [{"active": ["ra"], "idle": ["la"] + REST, "has": {"ra": ["forward"]}}]),
    # approach verbs: a travel period before what follows
    ("a man walks up to the car and opens the door",
     [{"active": ["legs", "tr"]},
      {"has": {"la": ["opens the door"]}, "lacks": {"ll": ["walk"], "tr": ["moves"]}}]),
    ("she strolls over to the bench and claps",
     [{"active": ["legs", "tr"]},
      {"active": ["arms"], "idle": ["legs", "tr"], "has": {"la": ["claps"]}}]),
    ("the boy runs up to the teacher and bows",
     [{"active": ["legs", "tr"], "has": {"ll": ["runs"]}},
      {"active": ["t"], "idle": ["legs", "tr"], "has": {"t": ["bows"]}}]),
    ("a woman approaches the stage and raises both hands",
     [{"active": ["legs", "tr"], "has": {"tr": ["forward"]}},
      {"active": ["arms"], "idle": ["legs", "tr"], "has": {"la": ["raises both hands"]}}]),
    ("he comes over to me and nods",
     [{"active": ["legs", "tr"]},
      {"active": ["h"], "idle": ["legs", "tr"]}]),
    ("she approaches slowly and bows",
     [{"active": ["legs", "tr"]},
      {"active": ["t"], "idle": ["legs", "tr"]}]),
    ("he walks across the room and waves",          # a path, not a goal: one period
     [{"active": ["legs", "tr", "ra"], "has": {"ra": ["waves"]}}]),
    ("she walks towards the door while waving",     # "while": at the same time
     [{"active": ["legs", "tr", "ra"], "has": {"ra": ["waves"]}}]),
    # an explicit side overrides a verb's default side
    ("he salutes with his left hand",
     [{"active": ["la"], "idle": ["ra"] + REST}]),
    ("a woman says goodbye with a wave of her left hand",
     [{"active": ["la"], "idle": ["ra"] + REST, "has": {"la": ["goodbye"]}}]),
    ("the man greets everyone by waving his left hand",
     [{"active": ["la"], "idle": ["ra"] + REST}]),
    ("he throws the ball with both hands",
     [{"active": ["arms"], "idle": ["h", "legs", "tr"]}]),
    ("she punches twice with her left hand",
     [{"active": ["la"], "idle": ["ra", "h", "legs", "tr"]}]),
    # held poses: part texts for the whole period
    ("a man stands with his hands in his pockets",
     [{"active": ["arms"], "idle": REST, "has": {"la": ["pockets"], "ra": ["pockets"]}}]),
    ("she walks away with her hands behind her back",
     [{"active": ["legs", "tr", "arms"], "has": {"la": ["behind the back"]},
       "lacks": {"la": ["swings"]}}]),
    ("he looks around with his hands on his hips",
     [{"active": ["h", "arms"], "idle": ["t", "legs", "tr"], "has": {"ra": ["on the hips"]}}]),
    ("keeping his left hand in his pocket, he waves with the right hand",
     [{"active": ["arms"], "idle": REST, "has": {"la": ["in the pocket"], "ra": ["waves"]},
       "lacks": {"la": ["pockets"]}}]),
    ("a woman holds her arms out in front while walking",
     [{"active": ["arms", "legs", "tr"], "has": {"la": ["in front"]}}]),
    ("the man keeps both hands raised and turns around",
     [{"active": ["arms", "tr"], "has": {"la": ["raised"], "tr": ["turns"]}}]),
    ("he waits with his arms crossed",
     [{"active": ["arms"], "idle": REST, "has": {"la": ["crosses"]}}]),
    ("hands on hips, she nods",
     [{"active": ["arms", "h"], "idle": ["t", "legs", "tr"], "has": {"la": ["hips"]}}]),
    # split particles and back references
    ("he puts his left hand down",
     [{"active": ["la"], "idle": ["ra"] + REST, "has": {"la": ["lowers the left hand"]}}]),
    ("she puts her arms up",
     [{"active": ["arms"], "idle": REST, "has": {"la": ["raises both hands"]}}]),
    ("a man picks the box up",
     [{"active": ["ra"], "idle": ["legs", "tr"], "has": {"ra": ["picks something up"]}}]),
    ("he lifts his right leg, then puts it down",
     [{"active": ["rl"], "idle": ["arms", "tr"], "has": {"rl": ["raises the right leg"]}},
      {"active": ["rl"], "idle": ["arms", "tr"], "has": {"rl": ["lowers the right leg"]}}]),
    ("she raises her left arm and waves it",
     [{"active": ["la"], "idle": ["ra"] + REST},
      {"active": ["la"], "idle": ["ra"] + REST, "has": {"la": ["waves the left hand"]}}]),
    ("the woman nods, then does it again",
     [{"active": ["h"], "idle": ["arms", "legs", "tr"]},
      {"active": ["h"], "idle": ["arms", "legs", "tr"], "has": {"h": ["nods"]}}]),
    ("a man walks to the cupboard, then opens it",
     [{"active": ["legs", "tr"]},
      {"has": {"la": ["opens it"]}, "lacks": {"ll": ["walk"], "tr": ["moves"]}}]),
    ("he raises his right hand, lowers it and raises it again",
     [{"active": ["ra"], "idle": ["la"] + REST},
      {"active": ["ra"], "idle": ["la"] + REST, "has": {"ra": ["lowers the right hand"]}},
      {"active": ["ra"], "idle": ["la"] + REST, "has": {"ra": ["raises the right hand"]}}]),
    ("a person bows, then repeats it",
     [{"active": ["t"], "idle": ["arms", "legs", "tr"]},
      {"active": ["t"], "idle": ["arms", "legs", "tr"]}]),
]


def test_table_has_at_least_40_phrasings():
    assert len(CASES) >= 40


@pytest.mark.parametrize("text,periods", CASES, ids=[c[0][:40] for c in CASES])
def test_parts_named_by_words(text, periods):
    d = decompose(text)
    validate_decomposition(d)
    failures = check(d, periods)
    assert not failures, f"{text!r}: " + "; ".join(failures)


# ---- mutation checks: a wrong expectation must fail ----------------------------------------

_SWAP = {"la": "ra", "ra": "la", "ll": "rl", "rl": "ll"}


def _swap_sides(periods):
    return [{key: ([_SWAP.get(n, n) for n in value] if isinstance(value, list)
                   else {_SWAP.get(n, n): w for n, w in value.items()})
             for key, value in spec.items()} for spec in periods]


def _sided(periods):
    return any(n in _SWAP for spec in periods for key in ("active", "idle")
               for n in spec.get(key, ()))


SIDED = [c for c in CASES if _sided(c[1])]
APPROACHES = [c for c in CASES if c[0] in (
    "a man walks up to the car and opens the door", "she strolls over to the bench and claps",
    "the boy runs up to the teacher and bows", "a woman approaches the stage and raises both "
    "hands", "he comes over to me and nods", "she approaches slowly and bows")]


@pytest.mark.parametrize("text,periods", SIDED, ids=[c[0][:40] for c in SIDED])
def test_swapped_sides_fail(text, periods):
    assert check(decompose(text), _swap_sides(periods))


@pytest.mark.parametrize("text,periods", APPROACHES, ids=[c[0][:40] for c in APPROACHES])
def test_dropped_approach_period_fails(text, periods):
    assert check(decompose(text), periods[1:])
    # and the answer itself: the travel period comes first, what follows stays in place
    first, second = decompose(text)["periods"][:2]
    assert first["parts"]["trajectory"] != V.IDLE["trajectory"]
    assert second["parts"]["trajectory"] == V.IDLE["trajectory"] or text.endswith("door")


def test_mutation_sets_are_not_empty():
    assert len(SIDED) >= 15 and len(APPROACHES) == 6


def test_checker_reads_a_bad_expectation_as_one_error_line():
    d = decompose("he waves")
    with pytest.raises(MotionError, match="unknown part 'hand'"):
        check(d, [{"active": ["hand"]}])
    with pytest.raises(MotionError, match="unknown key 'moves'"):
        check(d, [{"moves": ["ra"]}])


def test_heldout_file_is_well_formed():
    path = REPO_ROOT / "tests" / "data" / "decompose_heldout_16.json"
    cases = load(path)
    assert len(cases) >= 20
    texts = {c[0] for c in CASES}
    assert not texts & {c["text"] for c in cases}        # the table is not the held-out set
    right, misses = score(cases)                           # scored, not asserted (BENCHMARKS)
    assert right + len(misses) == len(cases)
    json.dumps(misses)
