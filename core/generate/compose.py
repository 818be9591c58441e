"""Composition of parts and periods: a request's text becomes text tokens per period and a
period index per frame (STMC-style time line; the parts' texts ride in each period's tokens).

A text is decomposed (core.text.decompose) unless only part texts are given; given part texts
override the decomposition's in every period. Each period's tokens are its global sentence
(the whole prompt when there is one period, the period's own phrase otherwise) and its seven
part texts, in the model's slot order. Frames are split among periods by their weights.
A period the data has no clip of is said as the nearest content it has (`_as_trained`: a turn
on its own is the data's walk-turn of that side).
"""
import re

import numpy as np

from ..skeleton import PARTS
from ..text import vocabulary as V
from ..text.captions import article, verb_phrases
from ..text.schema import asks_any_style
from ..text.parser import says_no_motion, says_only_a_way
from ..text.spelling import spelled
from ..text.tokens import lexicon, normalise
from .sampler import Conditioning


def plan(request):
    """[{"text": global or None, "parts": {part: text or None}, "weight"}] for a validated
    request. In a regional edit the parts outside it carry no text (None: the dropped token):
    their motion is known, and a decomposition's "stands still" for the legs of a walking base
    contradicts it (held-out edits, `tools/edit_check.py`, stage-1 model: 0.125 of the edited
    arms recognised with the previous code, 0.25 with text for the edited parts only)."""
    periods = counted_steps(request, _plan(request))
    if request.edit is not None:
        for p in periods:
            p["parts"] = {k: (t if k in request.edit["parts"] else None)
                          for k, t in p["parts"].items()}
    return periods


def _plan(request):
    from ..text.decompose import decompose
    # both sides told one action are said as the data says it, beside a text too ("a person
    # walks forward" with both arms told "raises the ... hand": idle 3 of 3, BENCHMARKS.md)
    given = _given(request)
    said = _said_style(request)
    typed = typed_text(request)
    if request.text and not typed:      # "proud" beside part texts: the style of theirs
        said = said or style_of(request)
    text = typed or parts_sentence(given, said)
    if text and request.text and not typed and not (says_no_motion(request.text) or (
            "trajectory" not in request.parts and says_only_a_way(request.text))):
        text = f"{text}, {request.text.strip(' .,;!?')}"        # "grumpy": the network hears it
    if not text:                                    # only idle parts given
        parts = {k: given.get(k, V.IDLE[k]) for k in PARTS}
        return [{"text": _styled("", said) or None, "parts": parts, "weight": 1.0}]
    d = decompose(text, style=said)
    d["periods"] = _back_after_around(d["periods"])
    periods = _as_trained(d["periods"])
    # a walk and its turn joined by "and" stay the data's one turning walk (its takes start
    # them); a turn said after it ("then", "before", a comma), beside other periods or around
    # is walked on its own frames, along its path (the given parts as they will be)
    unmerged = _as_trained(d["periods"], merge=False)
    alone = len(unmerged) == 1 and _turn_side(unmerged[0]) == "around"
    if (len(periods) > 1 or says_order(text) or alone) and \
            turning_path(request, [dict(p, parts=dict(p["parts"], **given)) for p in unmerged]):
        periods = unmerged
    style = d.get("style")
    out = []
    for p in periods:
        own = len(periods) == 1 and not p.get("said")      # the whole sentence
        glob = spelled(text) if own else _styled(_forward_said(p), style)  # slips mended
        # where the decomposer did not know a built sentence it gave every part its words ("a
        # person juggles": the legs would juggle): the parts left unsaid stay idle then
        unknown = not typed and len(set(p["parts"].values())) == 1
        parts = {k: given.get(k, V.IDLE[k] if unknown else p["parts"][k]) for k in PARTS}
        out.append({"text": glob, "parts": _stepping(parts, given), "weight": float(p["weight"]),
                    **({"turn": p["turn"]} if "turn" in p else {}),
                    **({"returns": True} if _returns(p) else {})})
    return out


# A gait that goes "away", "off" or "back" in its period's phrase and forward in its parts (the
# parser's way) is said "forward": said as the user said it, the network slid the feet ("a
# person bows, then walks away": under one step a second against the data's 1.8), and the
# data's "back" is a backward walk; the data's captions say "forward".
AWAY_WORDS = ("away", "off", "back")
AWAY_AFTER = {"to", "toward", "towards", "again", "home"}   # "walks back to the start"


def _forward_said(period):
    """A period's phrase with "away"/"off"/"back" said "forward" where it follows a gait's
    verb and ends the phrase or comes before an adverb or AWAY_AFTER ("walks off quickly",
    not "walks off balance"), the gait goes forward and the phrase says no "forward" already
    ("walks forward 3 metres and back")."""
    phrase = period["text"]
    if not (period["parts"].get("trajectory") or "").startswith(WALK["trajectory"]) or \
            _gait(period["parts"]) is None or "forward" in _words(phrase):
        return phrase
    lex = lexicon()
    words = re.findall(r"[A-Za-z']+|[^A-Za-z'\s]+", phrase)
    for k in range(1, len(words)):
        after = words[k + 1].lower() if k + 1 < len(words) else ""
        if (words[k].lower() in AWAY_WORDS and V.ACTION_SYNONYMS.get(
                lex.lemma(words[k - 1].lower())) in ("walk", "run", "dash")
                and (not after or not after[0].isalpha() or after.endswith("ly")
                     or after in AWAY_AFTER)):
            words[k] = "forward"
    return re.sub(r" ([^A-Za-z'\s])", r"\1", " ".join(words))


# Stepping legs (the decomposer's step, "takes a few steps backward", its arms idle as LGTM's
# decomposition has them) and the data's turning walk said for a turn swing the arms the
# walk's way: told to hang, the network stuck both legs out ahead in the air (both ankles
# 15 cm up: "a person backs up slowly" in 0.27-0.75 of the frames, counted steps over the
# first second in 1 of 4; BENCHMARKS.md), and no bank take answered them
STEPPING = V.ACTIONS["step"]["moves"]["legs"].split("{")[0]
STEP_SWING = V.ACTIONS["walk"]["also"]["arms"]


def _stepping(parts, given):
    """The parts with the idle arms of stepping or turning legs (_as_trained's) told
    STEP_SWING, where not given."""
    legs = (parts["left_leg"] or "", parts["right_leg"] or "")
    turning = {walk["left_leg"] for _, walk, _, _ in TURNS}
    if not all(t.startswith(STEPPING) or t in turning for t in legs) or _gait(parts) != "walk":
        return parts
    return {k: STEP_SWING if k in ARMS and k not in given and t == V.IDLE[k] else t
            for k, t in parts.items()}


# A raise is one up-and-down in the data (its clips: median 2.55 s, nine in ten under 4.4 s),
# and asked for longer, the network raises again and again, which reads as a wave. A raise
# longer than RAISE_SECONDS + 1 s is generated as asked, then the raising arms are regenerated
# from RAISE_SECONDS on, as an edit (pipeline): hanging when standing, swinging as the legs'
# action swings them when walking or running. Said as two periods instead ("..., then stands
# still"), the other arm rose in the second now and then (left / right leakage 1 of 32 clips,
# and on the bench's seed). Composed onto a walk or run, 6 s: raises read as raise 0.75 ->
# 1.00 (BENCHMARKS.md "A raise while walking is lowered too").
RAISE_SECONDS = 2.5


def raising_arms(request, periods):
    """{arm: its text after RAISE_SECONDS} for the arms of a lone plain raise longer than
    RAISE_SECONDS + 1 s, standing (the idle text) or on both legs walking or running (their
    gait's arm swing, GAIT_SWINGS, as the decomposer says it); {} otherwise: a raise joined to
    another arm action ("to wave"), held or done again (HELD_OR_REPEATED, "up and down"), legs
    that do something else (jump, hop, kick), and where the request holds anything (a path,
    an edit, keyframes) or loops."""
    if (len(periods) != 1 or request.seconds <= RAISE_SECONDS + 1.0 or request.loop
            or request.trajectory is not None or request.edit is not None
            or request.keyframes is not None):
        return {}
    parts = periods[0]["parts"]
    # a plain raise: not "raises the right hand and waves the right hand" ("... to wave")
    arms = [k for k in ARMS if _raises(k, parts[k]) and " and " not in parts[k]]
    said = _words(request.text) | set().union(*(_words(parts[k]) for k in arms))
    if not arms or said & HELD_OR_REPEATED or "up and down" in (request.text or ""):
        return {}
    if all(_idle(k, parts[k]) for k in LEGS):
        return {k: V.IDLE[k] for k in arms}
    if parts["left_leg"] != parts["right_leg"]:
        return {}
    legs = _said_alone(parts["left_leg"]) or {}         # "walks forward": the arms swing
    swing = {k: legs.get(k) for k in arms}
    return swing if all(t in GAIT_SWINGS for t in swing.values()) else {}


def _raises(arm, text):
    """Whether an arm's text raises it: said so, or in words the decomposer reads as a raise
    ("lifts the right arm up high": given part texts are kept as given)."""
    if (text or "").startswith("raises"):
        return True
    parts = _said_alone(text) if text else None
    return bool(parts) and parts[arm].startswith("raises")


# words that ask for a raise held up or done again, which the lowering would undo
HELD_OR_REPEATED = {"keeps", "keep", "keeping", "holds", "hold", "holding", "held", "kept",
                    "times", "twice",
                    "repeatedly", "again", "lowers", "lower", "lowering", "whole", "throughout",
                    "continuously", "constantly", "continually", "all", "seconds", "minutes"}
# arm texts that follow the legs (a walk's swing), those of the gaits a raise is lowered on
# (the data's composites are walks and runs), and words of an arm left still or swinging
FOLLOWING = {spec["also"]["arms"] for spec in V.ACTIONS.values() if "arms" in spec.get("also", {})}
GAIT_SWINGS = {V.ACTIONS[a]["also"]["arms"] for a in ("walk", "run", "dash")}
LEFT_TO_THE_BODY = V.STILL_WORDS | {"hangs", "hang", "hanging", "rests", "rest", "resting",
                                    "swings", "swing", "swinging"}


def style_of(request):
    """The request's style, or the one its text says ("a tired man ..."); V.ANY_STYLE where
    the request asks for any and its text says none."""
    from ..text.decompose import decompose
    style = _said_style(request) or (
        decompose(request.text).get("style") if request.text else None)
    return style or (V.ANY_STYLE if asks_any_style(request.style) else None)


def typed_text(request):
    """The request's text as a motion to decompose; None where it has none or, beside part
    texts, names no motion the decomposer knows ("proud", "like a giant", "grumpy"): its
    parts' sentence is the motion then (decomposed alone, "proud" stood every part still and
    "grumpy" gave its word to every part the user left unsaid)."""
    from ..text.decompose import decompose
    if not request.text:
        return None
    if request.parts and (says_no_motion(request.text) or _unknown(
            decompose(request.text)["periods"])):
        return None
    return request.text


def _unknown(periods):
    """Whether a decomposition is the decomposer's fallback: one period whose every part has
    the text's own words."""
    return len(periods) == 1 and len(set(periods[0]["parts"].values())) == 1 and \
        periods[0]["parts"]["left_leg"] not in V.IDLE.values()


def _given(request):
    """The request's part texts as they are said to the decomposer and the network."""
    return both_sides(with_sides(_with_verbs(_way_said(request))))


def _way_said(request):
    """The request's part texts, with a text that is only a way beside them ("forward")
    given to the trajectory where none is: the legs stood under "a person waves ..., forward"."""
    parts = dict(request.parts)
    if parts and "trajectory" not in parts and request.text and says_only_a_way(request.text):
        parts["trajectory"] = request.text.strip()
    return parts


def _with_verbs(parts):
    """A trajectory text that is only a way ("forward", "sideways left", "to the left") said
    as a move that way ("moves forward"): a part-text sentence "a person forward" moved
    nothing; an arm text that is only a state, as that arm's action: "up", "lifted up high"
    a raise, as the data says it (the arms of "a person up and sprint ahead" pumped; said
    "holds ... raised", both arms read as waving now and then: phrasing_check), "held up high"
    a hold, as ", right arm held up high" is (never lowered), "stretched out" (the other arm
    of "a person stretched out" stretched too). A state said with a way ("stretched out to the
    side") is left to the decomposer."""
    out = dict(parts)
    text = out.get("trajectory")
    if text and says_only_a_way(text):
        out["trajectory"] = f"moves {text.strip()}"
    for arm in ("left_arm", "right_arm"):
        words = _words(out.get(arm) or "")
        states = {V.STATE_WORDS[w] for w in words if w in V.STATE_WORDS} - {"cross_arms"}
        if len(states) == 1 and words <= set(V.STATE_WORDS) | STATE_FILLERS:
            state = states.pop()
            out[arm] = "raises the hand" if state == "hold_raised" and not words & set(
                V.HELD_WORDS) else V.action_parts(state, side=arm.split("_")[0])[0][arm]
    return out


def _said_style(request):
    """The style the request gives the network: none for V.ANY_STYLE (the text's own, else
    the start's: core.generate.memory)."""
    return None if asks_any_style(request.style) else request.style


def with_sides(parts):
    """Part texts of one side's arm or leg that name no side said with theirs, when the limb
    is said in the singular ("lifts the arm up high" for the left arm: "lifts the left arm up
    high") or the action is one side's ("waves": "waves with the left hand"). A limb said
    without a side is the right one to the decomposer: in the sentence of a part-text request
    the right arm, left unsaid, took the left arm's action. Actions of both sides ("walks
    forward", "claps the hands") are left alone. The part a text is given to is the one it
    moves: "it" is that limb ("raise it above the head"), and the other side's word is its
    own ("raises the right hand" given to the left arm raised the right one)."""
    out = dict(parts)
    for part, text in parts.items():
        side, _, limb = part.partition("_")
        if side not in ("left", "right") or not text or text == V.IDLE[part]:
            continue
        words = text.split()
        bare = [" ".join(re.findall(r"[a-z]+", w.lower())) for w in words]
        other = "right" if side == "left" else "left"
        noun = V.side_noun(side, "hand" if limb == "arm" else "leg")   # "the left hand"
        said = set(" ".join(bare).split())
        named = [i for i, w in enumerate(bare[:-1])        # "the right hand", not "to the right"
                 if w == other and V.BODY_NOUNS.get(bare[i + 1]) == limb]
        if named and not said & {side, "both", "each", "two", "other"}:
            for i in named:
                words[i] = re.sub(other, side, words[i], flags=re.I)
            out[part] = " ".join(words)
            continue
        if said & (set(V.SIDE_WORDS) | set(V.PLURAL_LIMB_NOUNS) | {"other"}):
            continue
        nouns = [i for i, w in enumerate(bare) if V.BODY_NOUNS.get(w) == limb]
        if nouns:
            words.insert(nouns[0], side)
            out[part] = " ".join(words)
            continue
        if "it" in bare:
            words[bare.index("it")] = noun
            out[part] = " ".join(words)
            continue
        alone = _said_alone(text)             # a one-sided action, said with a side?
        if alone and any(f"the {s} " in alone[f"{s}_{limb}"] for s in ("left", "right")):
            out[part] = f"{text.rstrip(' .!?;:,')} with {noun}"
    return out


def both_sides(parts):
    """Part texts with two sides told the same action ("raises the left hand", "raises the
    right hand") said as the data says it, "raises both hands" on both: its clips of both
    hands carry that text, and no clip gives one action a text per side (held-out part-only
    requests: both hands raised this way were read as idle, BENCHMARKS.md)."""
    out = dict(parts)
    for limb in ("arm", "leg"):
        left, right = out.get(f"left_{limb}"), out.get(f"right_{limb}")
        for noun in V.SIDED_NOUNS:
            a, b = V.side_noun("left", noun), V.side_noun("right", noun)
            if left and right and a in left and left.replace(a, b) == right:
                out[f"left_{limb}"] = out[f"right_{limb}"] = left.replace(
                    a, V.side_noun("both", noun))
                break
    return out


ARMS = ("left_arm", "right_arm")


def later_arms(request):
    """The arms of a part-text request that no training sample shows beside the rest, to be
    generated afterwards as a regional edit of every frame (pipeline): two arms told
    different actions (the right one later), or an arm told to hang while the legs move (a
    walk's arms swing in every clip of one). Generated together, the first read as the
    other's action and the second stood still (`tools/part_only_check.py --mixed-arms`,
    BENCHMARKS.md). None for text requests, edits, keyframes and loops (an edit of every frame
    would move their known values)."""
    if typed_text(request) or request.edit is not None or request.keyframes is not None \
            or request.loop:
        return []
    given = _given(request)
    moving = {k for k, t in given.items() if not _idle(k, t)}
    arms = [k for k in ARMS if k in given]
    if len(arms) == 2 and set(arms) <= moving and len({_arm_action(given[k]) for k in arms}) == 2:
        return ["right_arm"]
    if moving & set(LEGS):
        return [k for k in arms if k not in moving]
    return []


def _arm_action(text):
    """An arm text's action whatever its words and side, as the decomposer says it with the
    side left out ("waves with the left hand" and "waves" both: "waves the hand")."""
    parts = _said_alone(text) or {}
    said = [parts[k] for k in ARMS if parts[k] != V.IDLE[k]]
    return " ".join(w for w in (said[0] if said else text).split()
                    if w not in ("left", "right", "both"))


def _said_alone(text):
    """The part texts the decomposer gives a part's phrase said as a sentence of its own, or
    None when it makes more than one period of it."""
    from ..text.decompose import decompose
    periods = decompose(f"a person {text}")["periods"]
    return periods[0]["parts"] if len(periods) == 1 else None


# A lone walk backward or sideways is walked along a straight path, facing forward: the data
# has few clips of them (22 training files each) and the network alone mostly turns or walks
# forward ("walks sideways to the left": a right turn in 3 of 4 seeds, BENCHMARKS.md); shown
# the path, as in path following, it steps that way. Speed: the training clips' median ground
# speed (walk-back 0.86 m/s, walk-left / walk-right 0.98).
IMPLIED_SPEED = 0.9
# ground directions (x, y) in the request's frame, facing -Y: the character's left is +X
IMPLIED_DIRECTIONS = {"forward": (0.0, -1.0), "backward": (0.0, 1.0), "backwards": (0.0, 1.0),
                      "left": (1.0, 0.0), "right": (-1.0, 0.0)}
STEP_WORDS = {"step", "steps", "stepping"}
WALK_WORDS = {"walk", "walks", "walking"} | STEP_WORDS
RUN_WORDS = {"run", "runs", "running", "jog", "jogs", "jogging", "sprint", "sprints",
             "sprinting", "dash", "dashes", "dashing"}
SIDEWAYS = {"sideways", "sidestep", "sidesteps", "sidestepping"}
# A said distance ("walks forward about 3 metres") is walked: the network alone strides its
# own length (3 m asked in 3 s: 1.7-2.3 m walked; 8 m in 5 s: 4.1-5.2 m). Only at a ground
# speed (m/s) the data's walks or runs have (walks 0.5-1.5, runs 1.7-3.6): outside it the
# words and the length disagree, and the network is left to choose.
DISTANCE_SPEEDS = {"walk": (0.3, 2.0), "run": (1.0, 5.0)}
# words that take a said distance back ("walks forward 3 metres and back"): no straight path
RETURN_WORDS = {"back", "return", "returns", "returning", "forth"}


def implied_path(request, periods):
    """The path (contract trajectory JSON) a request implies; None for requests that already
    hold the ground path (a path, an edit base, keyframes). With a turn, turning_path's (facing
    the path); otherwise a straight one, facing forward:

    One period: its legs walk (or run, forward) and its trajectory moves a said distance
    (DISTANCE_SPEEDS), or moves backward, or sideways to one side (the side may be only in the
    sentence). Several periods ("walks forward 4 metres, then waves", "steps sideways to the
    left, then bows"): each one either stays in place or moves straight, forward a said
    distance at a speed its gait has, backward or sideways that or at IMPLIED_SPEED, and one
    moves; the path holds still through the others and eases in and out of each move
    (MOVE_EASE)."""
    if request.trajectory is not None or request.edit is not None or request.keyframes is not None:
        return None
    turning = turning_path(request, periods)
    if turning is not None:
        return turning
    seconds = float(request.seconds)
    if len(periods) == 1:
        move = straight_move(periods[0])
        if move is None or move[0] == "forward" and move[2] is None:   # the network's own walk
            return None
        way, gait, metres = move
        lo, hi = DISTANCE_SPEEDS[gait]
        if metres is not None and not lo <= metres / seconds <= hi:
            return None if way == "forward" else _straight(way, IMPLIED_SPEED * seconds)
        return _straight(way, metres if metres is not None else IMPLIED_SPEED * seconds)
    w = np.array([p["weight"] for p in periods], dtype=np.float64)
    bounds = np.concatenate([[0.0], np.cumsum(w) / w.sum()])
    points, times, moved = [[0.0, 0.0]], [0.0], False
    # beside a backward or sideways walk (which the network alone turns or stands), a forward
    # gait with no said distance goes at the data's pace too ("runs forward, then sidesteps")
    paced = any(_going(p) != "forward" for p in periods
                if p["parts"].get("trajectory") != V.IDLE["trajectory"])
    for k, period in enumerate(periods):
        a, b = bounds[k], bounds[k + 1]
        if period["parts"].get("trajectory") == V.IDLE["trajectory"]:
            continue
        move = straight_move(period)
        if move is None or (move[2] is None and move[0] == "forward" and not paced):
            return None
        way, gait, metres = move
        if metres is None:           # backward or sideways as a lone one is walked; forward
            metres = (paced_speed(gait, style_of(request), period["text"]) if way == "forward"
                      else IMPLIED_SPEED) * (b - a) \
                * seconds
        lo, hi = DISTANCE_SPEEDS[gait]
        if not lo <= metres / ((b - a) * seconds) <= hi:
            return None
        (dx, dy), (x0, y0) = IMPLIED_DIRECTIONS[way], points[-1]
        for f, d in _eased(metres, (b - a) * seconds):
            t = round(a + f * (b - a), 6)             # rounded before it is compared
            if t > times[-1]:
                points.append([round(x0 + dx * d, 4), round(y0 + dy * d, 4)])
                times.append(t)
        moved = True
    if not moved:
        return None
    if times[-1] < 1.0 - 1e-9:
        points.append(list(points[-1]))
        times.append(1.0)
    return {"points": points, "times": times, "facing": 0.0}


# A turn beside other periods ("walks forward, turns left, then keeps walking", "turns right,
# then walks forward, then waves") is walked along a path that curves TURN_DEGREES over the
# turn's period, smoothly, at the data's walking pace; the periods of a forward gait beside it
# go straight at their pace, standing periods stand. Told only the texts, the network turned
# through the walks around a turn too (tools/sequence_check.py: 8 of 28 misses), or its
# walk before the turn was merged into the data's one turning walk (a walk, a turn over 1.55 s
# and a walk again: the training split's walk-turns, median 5.3 s, 93 degrees, 1.14 m/s).
TURN_DEGREES = {"left": 90.0, "right": -90.0, "around": 180.0}   # + toward the left
PATH_STEP = 0.1                  # seconds between a turning path's points, about
# A turn takes about the data's time for its angle (the training split's walk-turns turn 90
# degrees in 1.55 s, median: `tools/turn_check.py --data`), in the middle of its period where
# a gait walks through it (over a whole 6 s period, its arc grew 4.5 m wide). With no gait beside
# it ("turns around, then waves", after counted steps) it turns on the spot: small steps
# round at SPOT_SPEED (the path's heading needs a way to go) at the period's start, then
# stands; walked at the gait's pace it went 4 m round.
QUARTER_TURN_SECONDS = 1.55
SPOT_SPEED = 0.25
# A walked turn spreads over its period up to this many times the data's time: kept to the
# data's 1.55 s in a 2-2.7 s period, its turn was read as a walk or a side step (2 of the 238
# expectations of tests/data/phrasings_sequences.json).
WALKED_TURN_SPAN = 2.0


def _turn_side(period):
    """ "left", "right" or "around" where a period is a turn said as the data's walk-turn
    (_as_trained's), else None."""
    return period.get("turn")


def turning_path(request, periods):
    """The path (contract trajectory JSON, facing the path) of a free request of several
    periods, one of them a turn (_turn_side) and every other one standing or going forward
    on walking or running legs (straight_move) at a speed its gait has, or of a lone turn
    around; else None."""
    if (request.trajectory is not None or request.edit is not None
            or request.keyframes is not None or request.loop or not periods
            or not any(_turn_side(p) for p in periods)
            or len(periods) < 2 and _turn_side(periods[0]) != "around"):
        return None
    seconds, style = float(request.seconds), style_of(request)
    w = np.array([p["weight"] for p in periods], dtype=np.float64)
    bounds = np.concatenate([[0.0], np.cumsum(w) / w.sum()]) * seconds
    kinds, out = [], None          # per period: None (it stands) or (side, m/s, metres, counted)
    for i, p in enumerate(periods):
        side = _turn_side(p)
        if p["parts"].get("trajectory") == V.IDLE["trajectory"]:
            kinds.append(None)
            continue
        move = straight_move(p) if side is None else ("forward", "walk", None)
        if any(k and k[0] == "around" for k in kinds) and _returns(p) and _gait(
                p["parts"]) and p["parts"]["trajectory"].startswith(WALK["trajectory"]):
            move = ("forward", _gait(p["parts"]), out)    # "... turns around and walks back":
            # as far as it came, where that was said
        if move is None or move[0] != "forward":
            return None
        lo, hi = DISTANCE_SPEEDS[move[1]]
        if move[2] is not None and not lo <= move[2] / (bounds[i + 1] - bounds[i]) <= hi:
            return None
        out = move[2] if side is None else out
        kinds.append((side, paced_speed(move[1], style, p["text"]), move[2],
                      p.get("steps") is not None))
    turns, spots = {}, set()
    for i, kind in enumerate(kinds):
        if not (kind and kind[0]):
            continue
        a, b = bounds[i], bounds[i + 1]
        span = min(b - a, QUARTER_TURN_SECONDS * abs(TURN_DEGREES[kind[0]]) / 90.0)
        beside = [kinds[j] for j in (i - 1, i + 1) if 0 <= j < len(kinds) and kinds[j]
                  and not kinds[j][0] and not kinds[j][3]]
        if beside:       # walked through, mid-period, no faster than a walk beside it
            kinds[i] = (kind[0], min([kind[1]] + [k[1] for k in beside]), None, False)
            span = min(b - a, WALKED_TURN_SPAN * span)
            turns[i] = ((a + b - span) / 2, (a + b + span) / 2)
        else:                          # no gait beside it (counted steps stop): on the spot
            kinds[i] = (kind[0], SPOT_SPEED, None, False)
            turns[i] = (a, a + span)
            spots.add(i)
    t = np.linspace(0.0, seconds, max(2, int(round(seconds / PATH_STEP)) + 1))
    dt = t[1] - t[0]
    k = np.minimum(np.searchsorted(bounds, t, side="right") - 1, len(periods) - 1)
    moving = np.array([kinds[i] is not None and (i not in spots or t[n] < turns[i][1])
                       for n, i in enumerate(k)])        # a turn on the spot then stands
    target = np.array([kinds[i][1] if kinds[i] else 0.0 for i in k])
    for _ in range(3):                  # a said distance is walked in its period, eased
        speed = _ramped(target, moving, dt)
        for i, kind in enumerate(kinds):
            if kind and kind[2] is not None:
                target[k == i] *= kind[2] / max(speed[k == i].sum() * dt, 1e-9)
    speed = _ramped(target, moving, dt)
    angle = np.full(len(t), -np.pi / 2)             # facing -Y
    for i, (a, b) in turns.items():
        f = np.clip((t - a) / max(b - a, 1e-9), 0.0, 1.0)
        angle += np.deg2rad(TURN_DEGREES[kinds[i][0]]) * f * f * (3.0 - 2.0 * f)
    step = speed[:-1, None] * dt * np.stack([np.cos(angle[:-1]), np.sin(angle[:-1])], -1)
    points = np.vstack([[0.0, 0.0], np.cumsum(step, axis=0)])
    return {"points": np.round(points, 4).tolist(), "times": np.round(t / seconds, 6).tolist(),
            "facing": "path"}


def _returns(period):
    """Whether a period's phrase says it goes back ("walks back"): _plan's mark, as its phrase
    said it before _forward_said, or RETURN_WORDS in the phrase of a decomposer's period."""
    return period.get("returns", bool(_words(period["text"]) & RETURN_WORDS))


def _ramped(speed, moving, dt):
    """Per-sample speeds (dt apart) eased from and to standing over MOVE_EASE at each run of
    moving samples, and from one period's speed to the next's over MOVE_EASE."""
    n = max(1, int(round(MOVE_EASE / dt)))
    kernel = np.ones(n) / n
    out = np.convolve(np.pad(speed, n, mode="edge"), kernel, mode="same")[n:-n]
    edges = np.flatnonzero(np.diff(np.r_[0, moving.astype(int), 0]))
    for a, b in zip(edges[::2], edges[1::2]):        # each run [a, b)
        r = max(1, min(n, (b - a) // 4))
        ramp = np.minimum(1.0, (np.minimum(np.arange(b - a), np.arange(b - a)[::-1]) + 0.5) / r)
        out[a:b] = speed[a:b] * ramp if np.ptp(speed[a:b]) == 0 else out[a:b] * ramp
    out[~moving] = 0.0
    return out


# A style's gait goes at its own speed: the training split's median ground speed of a style's
# walks (walk, walk-turn) and runs over normal's, for the styles with 10 clips and more
# (`tools/step_check.py --pace`); "slowly" and "quickly" as the data's slowest and fastest
# style of the gait. Along a turning path at normal's pace, "walks slowly" went 1.17 m/s
# where the network alone walks it 0.67-0.82.
STYLE_SPEEDS = {"walk": {"elderly": 0.65, "tired": 0.97, "masculine": 1.03, "feminine": 1.07,
                         "youthful": 1.15, "active": 1.30},
                "run": {"elderly": 0.53, "tired": 0.85, "feminine": 0.95, "masculine": 0.98,
                        "youthful": 1.02, "active": 1.23}}
SLOW_WORDS = {"slowly", "slow", "leisurely", "unhurriedly"}
QUICK_WORDS = {"quickly", "fast", "briskly", "rapidly", "hurriedly"}


def paced_speed(gait, style=None, text=""):
    """m/s of a gait at the data's pace (PACED_SPEEDS) in a style (STYLE_SPEEDS; normal's
    where the style has too few clips, or none is said), slower or quicker as `text` says."""
    factors = STYLE_SPEEDS[gait]
    said = _words(text)
    manner = min(factors.values()) if said & SLOW_WORDS else \
        max(factors.values()) if said & QUICK_WORDS else 1.0
    return PACED_SPEEDS[gait] * factors.get(style, 1.0) * manner


# A said count of steps ("takes three steps forward", "steps back a few steps") is walked at
# the data's pace, then the body stands: the training split's walks take 1.8 steps a second
# (toe contacts that begin), runs 2.4; a step is 0.65 m forward, 0.45 m backward, 0.55 m
# sideways, 1.15 m running (medians, `tools/step_check.py --pace`). Alone, the network stood
# or walked the whole length ("three steps" in 6 s: 0 m or 1.3 m, late; "five steps ... and
# stops": 4-6 m).
STEP_PACE = {"walk": (1.8, {"forward": 0.65, "backward": 0.45, "backwards": 0.45, "left": 0.55,
                            "right": 0.55}),
             "run": (2.4, {"forward": 1.15})}
# m/s of a gait at STEP_PACE, forward
PACED_SPEEDS = {g: per_second * lengths["forward"] for g, (per_second, lengths) in
                STEP_PACE.items()}
# the stand after the steps is its own period when it lasts this long; shorter, the steps
# fill the request
STAND_AFTER_SECONDS = 0.5


def counted_steps(request, periods):
    """The periods of a free request (no path, edit, keyframes or loop) whose words count
    steps: each period whose legs count them (and do nothing else) marked {"steps": n} and
    timed to take them at STEP_PACE (step_seconds), the others sharing the rest of the request
    by their weights; where every period counts, a standing copy of the last (legs and ground
    still, arms as they were) after them. Where the rest is too short for the others, only
    marked (its path then walks the count over the period as the text times it)."""
    said = " ".join([request.text or ""] + [t for t in request.parts.values() if t])
    if (request.trajectory is not None or request.edit is not None
            or request.keyframes is not None or request.loop or said_steps(said) is None):
        return periods
    marked = []
    for p in periods:
        legs = p["parts"]["left_leg"] or ""
        n = said_steps(legs) if " and " not in legs else None    # not "... and dances"
        marked.append(dict(p, steps=n) if n is not None and _gait(p["parts"]) else p)
    need = {k: t for k, t in enumerate(map(step_seconds, marked)) if t is not None}
    if not need:
        return marked
    rest = request.seconds - sum(need.values())
    if len(need) == len(marked) and rest >= STAND_AFTER_SECONDS:
        marked.append(_standing(marked[-1], style_of(request)))
    others = [k for k in range(len(marked)) if k not in need]
    if others and rest < STAND_AFTER_SECONDS * len(others):
        return marked
    w = sum(marked[k]["weight"] for k in others)
    return [dict(p, weight=need[k] if k in need else p["weight"] / w * rest)
            for k, p in enumerate(marked)]


def step_seconds(period):
    """Seconds the steps a period counts ({"steps": n}) take at STEP_PACE, eased in and out
    over MOVE_EASE; None where it counts none, says a distance, or its gait goes no way
    STEP_PACE knows."""
    move = straight_move(period)
    if (move is None or period.get("steps") is None
            or said_distance(period["parts"]["trajectory"]) is not None):
        return None
    way, gait, _ = move
    return period["steps"] / STEP_PACE[gait][0] + MOVE_EASE


# words before a count that make the steps stairs ("walks up a few steps"; "backs up a few
# steps" walks)
STAIRS = {"up", "down", "on", "onto"}


def said_steps(text):
    """Steps a text counts ("three steps", "5 paces", "a couple of small steps", "a step"), or
    None: a number right before one of V.STEP_NOUNS (or one V.STEP_SIZES word before it), plural
    past one ("a two step dance" counts none), not after STAIRS; the first such."""
    words = re.findall(r"\d+(?:\.\d+)?|[a-z]+", (text or "").lower())
    for k, w in enumerate(words):
        if w not in V.STEP_NOUNS:
            continue
        end = k - 1 if k and words[k - 1] in V.STEP_SIZES else k
        for n in (3, 2, 1):
            number = " ".join(words[end - n:end]) if end >= n else None
            value = V.NUMBERS.get(number) if number else None
            if value is None and n == 1 and number and re.fullmatch(r"[\d.]+", number):
                value = float(number)
            if value is None:
                continue
            before = words[max(0, end - n - 2):end - n]     # "walks up", not "backs up"
            stairs = before[-1:] and before[-1] in STAIRS and not before[0].startswith("back")
            if value > 0 and (value > 1) == w.endswith("s") and not stairs:
                return float(value)
            break
    return None


# A move between periods starts and stops over this long (at most a quarter of its period):
# the positions of a constant speed from the period's first frame jump from standing.
MOVE_EASE = 0.6


def _eased(metres, seconds, pieces=4):
    """(fraction of the move's time, metres along it) from 0 to 1: accelerating at a constant
    rate over the first MOVE_EASE seconds, braking over the last, constant between."""
    r = min(MOVE_EASE, 0.25 * seconds)
    v = metres / (seconds - r)
    ts = np.concatenate([np.linspace(0, r, pieces + 1), np.linspace(seconds - r, seconds,
                                                                      pieces + 1)])
    d = np.where(ts <= r, 0.5 * v * ts ** 2 / r,
                 metres - 0.5 * v * (seconds - ts) ** 2 / r)
    return list(zip(ts / seconds, d))


def straight_move(period):
    """(way, gait, metres or None) of a period whose trajectory moves straight one way
    (IMPLIED_DIRECTIONS): forward on walking or running legs (metres: a said distance or a
    said count of steps at STEP_PACE, else None), or backward or sideways walking; None
    otherwise."""
    parts = period["parts"]
    said = _words(parts.get("trajectory"))
    legs = _words(parts.get("left_leg")) | _words(parts.get("right_leg"))
    if "moves" not in said or said & {"turning", "turns", "turn"}:
        return None
    text = _words(period["text"]) | said | legs
    ways = [w for w in IMPLIED_DIRECTIONS if w in said]
    if not ways and "sideways" in said:
        ways = [w for w in ("left", "right") if w in text]
    # to one side only when said sideways: "walks to the left" alone, as the held-out captions
    # say it, came out further from the real clips with the path than without (BENCHMARKS.md)
    # (counted steps to one side are side steps: "takes three steps to the right")
    if len(ways) != 1 or (ways[0] in ("left", "right") and not text & SIDEWAYS
                          and (period.get("steps") is None or "diagonally" in text)):
        return None
    gait = _gait(parts)
    metres = said_distance(parts.get("trajectory"))
    steps = period.get("steps") if metres is None and gait else None
    if steps is not None and ways[0] in STEP_PACE[gait][1]:
        metres = steps * STEP_PACE[gait][1][ways[0]]
    if ways[0] == "forward" and (gait is None or text & RETURN_WORDS):
        return None
    if ways[0] != "forward" and gait != "walk":
        return None
    return ways[0], gait, metres


def _going(period):
    """The way a period's gait goes straight (straight_move), else "forward"."""
    return (straight_move(period) or ("forward",))[0]


# The chest's angle from the way the body goes, for a gait said another way than forward: along
# a path, "walks backwards" backs along it and "walks sideways to the left" leads with the
# left side (facing "path" alone turned them into forward walks: the legs read "walk").
WAY_FACING = {"backward": np.pi, "backwards": np.pi, "left": -np.pi / 2, "right": np.pi / 2}


def path_turned(periods):
    """Radians to add to the headings a path gives (core.trajectory.sample_path): WAY_FACING
    of the one way every moving period's gait goes (straight_move), else 0."""
    ways = {_going(p) for p in periods
            if p["parts"].get("trajectory") != V.IDLE["trajectory"]}
    return WAY_FACING.get(ways.pop(), 0.0) if len(ways) == 1 else 0.0


def stands_idle(period):
    """Whether a period's body does nothing but stand: every part idle but the head."""
    return all(period["parts"][k] == V.IDLE[k] for k in PARTS if k != "head")


def head_alone(request, periods):
    """Whether a free request (no path, edit, keyframes or loop) of one standing period acts
    with its head alone (pipeline._head_later)."""
    return (len(periods) == 1 and stands_idle(periods[0]) and periods[0]["parts"]["head"]
            not in (None, V.IDLE["head"]) and request.trajectory is None and request.edit is None
            and request.keyframes is None and not request.loop)


def forward_gait(period):
    """The period's part texts with its walking or running legs said as the data's forward
    gait ("walks in a circle" -> "walks forward"), or None where its legs do neither."""
    gait = _gait(period["parts"])
    if gait is None:
        return None
    said = V.content_parts(gait)
    return dict(period["parts"], **{k: said[k] for k in LEGS})


def _straight(way, metres):
    dx, dy = IMPLIED_DIRECTIONS[way]
    return {"points": [[0.0, 0.0], [round(dx * metres, 4), round(dy * metres, 4)]],
            "facing": 0.0}


def unsaid_distances(periods):
    """The periods with the said distance left out of the texts of those that move (their
    path now says it): walking periods that name a length beside another period leaned
    forward 20 deg and more (the same path without the words: as the data's walks; the data's
    "A, then B" samples never say a length; BENCHMARKS.md)."""
    out = []
    for p in periods:
        if p["parts"].get("trajectory") == V.IDLE["trajectory"]:
            out.append(p)
            continue
        parts = {k: without_distance(t) if t else t for k, t in p["parts"].items()}
        out.append(dict(p, text=without_distance(p["text"]) if p["text"] else p["text"],
                        parts=parts))
    return out


def without_distance(text):
    """The text without its first said distance (said_distance's), with the words that make
    it one ("about", "half a", "a hundred"): "walks forward about 3 metres" -> "walks forward"."""
    words = re.sub(r"(\d)([a-zA-Z])", r"\1 \2", text).split()
    bare = [re.sub(r"[^a-z0-9.]", "", w.lower()).rstrip(".") for w in words]
    for k in range(len(words) - 1):
        unit, number = bare[k + 1], bare[k]
        if unit not in V.DISTANCE_UNITS or V.sized(bare, k, k + 1):
            continue
        if number not in V.NUMBERS and not re.fullmatch(r"\d+(\.\d+)?", number):
            continue
        start = k - 1 if k > 0 and f"{bare[k - 1]} {number}" in V.NUMBERS else k
        if start > 0 and bare[start - 1] in V.APPROXIMATE_WORDS:
            start -= 1
        tail = re.sub(r"^[^,.;:!?]*", "", words[k + 1])         # the unit's punctuation
        kept = words[:start] + words[k + 2:]
        if start > 0 and tail:
            kept[start - 1] += tail
        return " ".join(kept)
    return text


def said_distance(text):
    """Metres a part text says ("moves forward about 3 metres", "10 feet", "3m", "three
    metres"), or None: the first number said with a unit of length that is not a thing's size
    ("carrying a 2 m pole")."""
    spaced = re.sub(r"(\d)([a-z])", r"\1 \2", (text or "").lower())
    words = re.sub(r"[^a-z0-9. ]", " ", spaced).split()
    for k, (number, unit) in enumerate(zip(words, words[1:])):
        unit = unit.rstrip(".")
        if unit in V.DISTANCE_UNITS and not V.sized(words, k, k + 1):
            value = V.NUMBERS.get(number)
            try:
                value = float(number.rstrip(".")) if value is None else value
            except ValueError:
                continue
            return value * V.DISTANCE_UNITS[unit]
    return None


def _words(text):
    """The text's words, lower case, without punctuation ("to her left." -> "left")."""
    return set(re.findall(r"[a-z0-9']+", (text or "").lower()))


def follows_body(part, text):
    """Whether a part's text leaves it to the rest of the body: none, idle ("Hangs relaxed at
    the side.", "rests at the side") or an arm swinging with the legs ("swings naturally")."""
    if not text or _idle(part, text):
        return True
    text = with_sides({part: text})[part]     # said alone, "points" is the right arm's
    said = (_said_alone(text) or {}).get(part, "")
    words = set(re.findall(r"[a-z]+", f"{text} {said}".lower()))
    return said in FOLLOWING or bool(words & LEFT_TO_THE_BODY)


def _idle(part, text):
    """Whether a part text says the part does nothing: its idle text, or a phrase the
    decomposer reads as idle on every part ("keeps the left arm down")."""
    if text == V.IDLE[part]:
        return True
    parts = _said_alone(text)
    return parts is not None and all(t == V.IDLE[k] for k, t in parts.items())


# The order a sentence names the parts in, legs first as the data's composite captions do
# ("a person walks forward and waves the right hand"); the trajectory only when no leg moves.
SENTENCE_ORDER = ("left_leg", "right_leg", "torso", "head", "left_arm", "right_arm")


# The words around an arm's held state in a part text that say no way ("held up high")
STATE_FILLERS = set(V.HELD_WORDS) | {"out", "high", "straight", "in", "the", "air", "above",
                                     "head"}
# The words that say which way a body goes (a leg text with one already says its way).
WAY_WORDS = {w for phrase in list(V.DIRECTIONS) + list(V.TURNS) for w in phrase.split()
             if w not in ("to", "the", "his", "her", "in", "of")} | {"turning", "turns"}


def _way(text):
    """The way a trajectory text goes, said after a gait ("turn right" -> "turning right",
    "moves sideways to the left" -> "sideways to the left"), or None."""
    said = (_said_alone(text) or {}).get("trajectory", "") if text else ""
    verb, _, rest = said.partition(" ")
    if verb == "turns" and rest:
        return f"turning {rest}"
    if "turning" in rest.split():
        return rest[rest.index("turning"):]
    if verb != "moves" or not rest or rest.split()[0] == "forward":
        return None                         # forward is the legs' own way
    return rest


def parts_sentence(parts, style=None):
    """The sentence of a request that gives part texts only: its parts' phrases that do
    something, joined as one caption ("a person walks forward and waves the left hand"), or
    None when every given part is idle. It is decomposed like a typed text, so the parts left
    unsaid get what the data's clips of that sentence do (a walk's other arm swings; with the
    idle texts instead, a walk with one arm waving stood still: held-out part-only requests,
    BENCHMARKS.md)."""
    # a phrase's own full stop would end the sentence there (a second period)
    moving = {k: t.rstrip(" .!;,") for k, t in parts.items()
              if t and t != V.IDLE[k] and re.search(r"[^\W\d_]", t)}    # "-" says nothing
    if "left_leg" in moving or "right_leg" in moving:
        way = _way(moving.pop("trajectory", None))  # the legs' phrase says where it goes,
        for k in ("left_leg", "right_leg"):         # or the trajectory's way where it names
            if way and k in moving and not _words(moving[k]) & WAY_WORDS:   # none: "walk"
                moving[k] = f"{moving[k]} {way}"                 # with "turn right"
    phrases = []
    for k in SENTENCE_ORDER + ("trajectory",):
        if k in moving and moving[k] not in phrases:
            phrases.append(moving[k])
    if not phrases:
        return None
    verbs = phrases[0] if len(phrases) == 1 else ", ".join(phrases[:-1]) + " and " + phrases[-1]
    return f"{_styled('', style) or 'a person'} {verbs}"


# A turn on its own ("walks forward and turns left": its second period) has no clip in the
# data, whose turns are walks that curve (walk-turn-left/right), and the decomposer's legs,
# "steps while turning", name no side: the model turned right about half the time for "turns
# left". Such a period is said as the data's walk-turn of that side (its part texts and its
# caption verb phrase, with the style's adjective: the request's own words put the style
# last, which the model heard less, bench style 0.73 -> 0.53), merged with a forward walk
# just before it (the data's clips are that walk and its turn).
# A turn around is the data's left walk-turn, walked through 180 degrees along its path
# (TURN_DEGREES) and never merged: the data has no walk that turns around.
TURNS = [(V.action_parts("turn", direction=side)[0], V.content_parts(f"walk-turn-{turn}"),
          verb_phrases({"content": f"walk-turn-{turn}"})[0], side)
         for side, turn in (("left", "left"), ("right", "right"), ("around", "left"))]
AROUND = V.action_parts("turn", direction="around")[0]["trajectory"]   # the decomposer's
WALK = V.content_parts("walk")
LEGS = ("left_leg", "right_leg", "trajectory")


# the parser's boundary markers that say one action comes after another
ORDER_MARKERS = [words for words, kind in V.MARKERS
                 if kind in ("seq", "before", "after", "comma", "stop")]


def says_order(text):
    """Whether a text says its actions in order ("walks forward, then turns left", "... before
    turning"), not only joined by "and" ("walks forward and turns left")."""
    words = re.findall(r"[a-z']+|[,.;!?]", normalise(text or "").rstrip(" .,;!?"))
    return any(tuple(words[k:k + len(m)]) == m for m in ORDER_MARKERS
               for k in range(len(words)))


def _back_after_around(periods):
    """The periods with a gait said "back" right after a turn around going forward, the way
    it came ("does an about-face, marches four steps back", "turns around and runs back"):
    the decomposer reads "back" as backward (and a run backward as a quick walk)."""
    out = list(periods)
    for k in range(1, len(out)):
        p, said = out[k], _words(out[k]["text"])
        if out[k - 1]["parts"].get("trajectory") != AROUND or \
                "back" not in said or said & {"backward", "backwards"}:
            continue
        legs = {t: p["parts"][t].replace("backward", "forward", 1) for t in LEGS}
        if said & RUN_WORDS:                            # "runs back": a run, not a quick walk
            legs = {t: V.content_parts("run")[t] for t in LEGS}
        if legs != {t: p["parts"][t] for t in LEGS}:
            out[k] = dict(p, parts=dict(p["parts"], **legs))
    return out


def _as_trained(periods, merge=True):
    """The periods with a turn said as the data's walk-turn of its side; merge: a forward walk
    just before it merged into it (the data's clips are that walk and its turn)."""
    out = []
    for p in periods:
        turn = next(((walk, phrase, side) for moves, walk, phrase, side in TURNS
                     if all(p["parts"].get(k) == t for k, t in moves.items())), None)
        if turn is None:
            out.append(p)
            continue
        walk, phrase, side = turn
        if merge and side == "around":       # only along its path (turning_path): 180 degrees
            out.append(p)
            continue
        parts = dict(p["parts"], **{k: walk[k] for k in LEGS})
        weight = p["weight"]
        prev = out[-1] if out else None
        if merge and prev is not None and all(prev["parts"][k] == WALK[k] for k in LEGS):
            parts.update({k: prev["parts"][k] for k in ("left_arm", "right_arm")})
            weight += out.pop()["weight"]
        out.append({"text": phrase, "parts": parts, "weight": weight, "said": True,
                    "turn": side})
    return out


def _styled(phrase, style):
    """A period's phrase with the style's adjective in front ("a tired person walks ...")."""
    if not style or style == "normal" or style not in V.STYLES:
        return phrase
    adj = V.STYLES[style]["adjectives"]
    if not adj:
        return phrase
    return f"{article(adj[0])} person {phrase}".strip()


# A path that stands still this long (ground speed under PAUSE_SPEED m/s: a timed path's
# pause, or before its first time and after its last) stands the body still there: said one
# walk, the legs stepped in place through it (feet lifting 9 cm, ankles at 1.1 m/s).
PAUSE_SECONDS, PAUSE_SPEED = 0.5, 0.05


def paused(periods, frame_period, positions, fps, style=None):
    """The periods and frame periods of a path (the pelvis' ground positions per frame) with
    the frames where it stands still for PAUSE_SECONDS or more, of a period whose legs walk or
    run, told a standing copy of that period: legs, trajectory and a gait's arm swing idle,
    said as its parts' sentence (with no sentence, the right hand went up to the head)."""
    step = np.linalg.norm(np.diff(np.asarray(positions, np.float64), axis=0), axis=-1) * fps
    still = np.r_[step, step[-1:]] < PAUSE_SPEED    # a frame is still if it stays till the next
    out, frame_period, copies = list(periods), np.array(frame_period), {}
    start = None
    for f in range(len(still) + 1):
        if f < len(still) and still[f]:
            start = f if start is None else start
            continue
        if start is not None and f - start >= PAUSE_SECONDS * fps:
            for g in range(start, f):
                k = int(frame_period[g])
                if _gait(out[k]["parts"]) is None:
                    continue
                if k not in copies:
                    copies[k] = len(out)
                    out.append(_standing(out[k], style))
                frame_period[g] = copies[k]
        start = None
    return out, frame_period


def _gait(parts):
    """ "walk" or "run" where the legs' texts say one, else None."""
    legs = _words(parts.get("left_leg")) | _words(parts.get("right_leg"))
    if legs & RUN_WORDS and not legs & WALK_WORDS - STEP_WORDS:     # "runs ten steps forward"
        return "run"
    return "walk" if legs & WALK_WORDS else None


def _standing(period, style):
    parts = dict(period["parts"], **{k: V.IDLE[k] for k in LEGS})
    for k in ARMS:
        if parts[k] in GAIT_SWINGS:
            parts[k] = V.IDLE[k]
    said = parts_sentence(parts, style) or f"{_styled('', style) or 'a person'} stands still"
    return {"text": said, "parts": parts, "weight": period["weight"]}


def frame_periods(periods, num_frames):
    """(num_frames,) period index of each frame, durations proportional to the weights."""
    w = np.array([p["weight"] for p in periods], dtype=np.float64)
    bounds = np.round(np.cumsum(w) / w.sum() * num_frames).astype(int)
    idx = np.searchsorted(bounds, np.arange(num_frames), side="right")
    return np.minimum(idx, len(periods) - 1)


def encode_periods(periods, slots):
    """(P, S, 384) text vectors and (P, S) null flags (a period without a global text)."""
    from ..text.encoder import encode
    texts, null = [], []
    for p in periods:
        for s in slots:
            t = p["text"] if s == "global" else p["parts"][s]
            null.append(t is None)
            texts.append(t if t is not None else "")
    vec = encode([t or "." for t in texts]).astype(np.float32)
    P, S = len(periods), len(slots)
    return vec.reshape(P, S, -1), np.array(null, dtype=np.float32).reshape(P, S)


def window_conditioning(vec, null, frame_period, a, b):
    """Conditioning of frames [a, b): the tokens of the periods those frames belong to."""
    fp = frame_period[a:b]
    present = np.unique(fp)
    local = {int(p): i for i, p in enumerate(present)}
    S = vec.shape[1]
    return Conditioning(text=vec[present].reshape(-1, vec.shape[-1]),
                        text_period=np.repeat(np.arange(len(present)), S),
                        period=np.array([local[int(p)] for p in fp], dtype=np.int64),
                        text_null=null[present].reshape(-1))
