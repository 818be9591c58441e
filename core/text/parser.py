"""The rule decomposer: text -> body-part texts and periods (CONTRACT.md section 4), offline.

`decompose(text, style=None) -> dict` returns the contract JSON. Deterministic, no network,
milliseconds. Every word it reads is in the vocabulary (core.text.vocabulary: actions, styles,
directions, amounts and the grammar words); this module holds the rules only.

How: strip control characters, normalise (unicode NFKC, case, contractions), tokenise, find
the style words (core.text.tokens), split at sequence markers ("then", "after that", "before",
".", ...) and simultaneity markers ("while", "as he ..."), find the actions of each segment in
the lexicon with their side, limb, direction, amount, manner and repetition, then group
segments into periods: "while" always joins, "and" joins unless two segments drive the same
part, a comma joins a following "-ing" clause. Parts no action drives get their idle text;
"without moving his arms" forces the arms idle.

Paths and guesses: a path phrase ("across the room", "toward the door", vocabulary PATHS) is a
locomotion's direction text. A clause whose verb is unknown but which says where the body goes
(a direction, a path, "5 metres", "ten steps") walks that way ("a zombie shambles forward",
"moonwalks backwards 5 meters"); the verb must look like one (-s/-ed/-ing, first word, after a
pronoun), so "rolls the ball forward" stays unknown. Object verbs (vocabulary HAULS: carry,
push, pull, drag) with a path add a walk while the arms keep their hold; "stomps toward the
door" is a walk. A held state ("with both arms stretched out", ", head down", "holds it up":
"it" is the limb just named) is an action of its own that joins the period it is said in.

Style, strongest first: a style word (adjective, adverb, "like a ..."; hyphenated words such
as "self-assured" included), then who moves (vocabulary STYLE_SUBJECTS before the clause's
verb: "a child hops" is childish, "picks up a child" is not), then a style-laden gait verb
(vocabulary SYNONYM_STYLE: "struts" -> proud; only as locomotion, "stomps his foot" is none).

Input over MAX_CHARS characters is cut at the last clause boundary before the limit; periods
beyond MAX_PERIODS are dropped (core.text.schema). Text with no known action gives every part
the text itself (LGTM's fallback for captions without part annotations).
"""
from ..skeleton import PARTS
from . import vocabulary as V
from .schema import MAX_PERIODS, WEIGHT_RANGE, prompt_text, style_name, summary
from .tokens import find_style, lexicon, match, normalise, strip_control, tokenise, truncate


# ---------------------------------------------------------------- segments and actions

class _Action:
    def __init__(self, action, start, end, negated=False):
        self.action, self.start, self.end, self.negated = action, start, end, negated
        self.side = self.limb = self.direction = None
        self.prefix, self.suffix, self.amount = [], [], None
        self.count, self.metres, self.steps, self.degrees = 1, None, None, None
        self.state = False  # "with his hands raised": a held state, no manner of its own
        self.verb = ""  # the surface verb (lemmas): "strut", "drag himself"; the unknown word
        self.guessed = False  # an unknown verb read as walking because of its path
        self.path = False  # the direction has a path phrase ("across the room")


class _Segment:
    def __init__(self, toks, kind, marker):
        self.toks, self.kind, self.marker = toks, kind, marker
        self.actions, self.idle_parts, self.again, self.negated = [], set(), False, False

    def text(self, text):
        if not self.toks:
            return ""
        start = self.toks[0].start
        if self.actions:
            first = min(a.start for a in self.actions)
            k = first
            while k > 0 and (self.toks[k - 1].word in V.LEADING_ADVERBS
                             or self.toks[k - 1].style):
                k -= 1
            start = self.toks[k].start
        return text[start:self.toks[-1].end].strip(" ,")


def _split(toks):
    """Cut the tokens at markers: [_Segment] with the kind of boundary before each."""
    words = [t.word for t in toks]
    segs, cur, kind, marker = [], [], "start", ""
    i = 0
    while i < len(toks):
        n, k = match(dict(V.MARKERS), words, i)
        if n and k == "sim" and words[i] == "as" and not _as_is_marker(words, i):
            n = 0
        if n and words[i] == "next" and i + 1 < len(words) and words[i + 1] == "to":
            n = 0
        if n and k in ("before", "after") and i + 1 < len(words) and words[i + 1] in (
                "that", "this", "it"):
            n = 0
        if n and words[i] == "and" and 0 < i < len(words) - 1 and (
                words[i - 1], words[i + 1]) in V.AND_PHRASES:
            n = 0  # "up and down", "left and right hands" are not two actions
        if n:
            m = " ".join(words[i:i + n])
            if cur:
                segs.append(_Segment(cur, kind, marker))
                kind, marker = k, m
            elif k in ("after", "before", "sim") and kind in ("start", "stop", "seq"):
                kind, marker = "lead_" + k, m  # "After X, Y" / "Before X, Y" / "While X, Y"
            elif _STRENGTH[k] > _STRENGTH.get(kind, 0):
                kind, marker = k, m  # ", then" -> then; ". And" -> stop
            cur = []
            i += n
        else:
            cur.append(toks[i])
            i += 1
    segs.append(_Segment(cur, kind, marker))
    return [s for s in segs if s.toks]


_STRENGTH = {"and": 1, "comma": 1, "sim": 2, "after": 3, "before": 3, "seq": 4, "stop": 5}


def _as_is_marker(words, i):
    """ "as" joins two actions ("waves as he walks", "as walking") but not "as if", "as fast
    as", "as an old man"."""
    if any(w == "as" for w in words[max(0, i - 3):i]):
        return False
    nxt = words[i + 1] if i + 1 < len(words) else ""
    return nxt in V.AS_SUBJECTS or (
        nxt.endswith("ing") and len(nxt) > 4)


def _find_actions(seg):
    lex = lexicon()
    toks, lemmas = seg.toks, [t.lemma for t in seg.toks]
    words = [t.word for t in toks]
    blocked = [t.style for t in toks]
    # "without moving his arms", "keeping the arms still": parts forced idle, no action there
    # ", arms stretched out", "head down": a clause that opens with a body noun and a state
    # reads as "with ..." (i = -1: a "with" before the first word)
    lead = []
    for j, w in enumerate(words[:6]):
        if w in V.STATE_WORDS or w in V.STILL_WORDS:
            if j and _nouns_in(toks, range(j)) and all(
                    x in V.OWNER_WORDS or x in V.SIDE_WORDS or lex.nouns.get((x,))
                    for x in words[:j]):
                lead = [(-1, "with")]  # only "[his] [left] arm(s) <state>"
            break
    for i, w in lead + list(enumerate(words)):
        if w == "without" or (w == "not" and i + 1 < len(words) and words[i + 1] in
                              V.WITHOUT_VERBS):
            span = range(i, min(len(toks), i + 6))
            nouns = _nouns_in(toks, span)
            for role, side in nouns:
                seg.idle_parts.update(V.role_parts(role, side))
            if w == "without" or nouns:
                for j in span:
                    if words[j] in (",", "and") and j > i + 1:
                        break
                    blocked[j] = True
        if w in V.HOLD_WORDS:
            span = range(i + 1, min(len(toks), i + 6))
            still = [j for j in span if words[j] in V.STILL_WORDS or (
                words[j] in V.AT_THE_SIDE[0] and j + 1 < len(words)
                and words[j + 1] in V.AT_THE_SIDE[1])]
            state = [j for j in span if words[j] in V.STATE_WORDS]
            nouns = _nouns_in(toks, range(i + 1, (still or state or [i + 1])[0]))
            if nouns and nouns[0][0] == "head" and (still or state) and words[
                    (still or state)[0]] in V.HEAD_STATES:
                a = _Action("look", max(i, 0), (still or state)[0] + 1)  # "with his head down"
                a.direction, a.state = words[(still or state)[0]], True
                seg.actions.append(a)
                for j in range(max(i, 0), (still or state)[0] + 1):
                    blocked[j] = True
            elif still and nouns:
                for role, side in nouns:
                    seg.idle_parts.update(V.role_parts(role, side))
                for j in range(max(i, 0), still[0] + 1):
                    blocked[j] = True
            elif state and w != "hold" and (nouns or w != "with" and any(
                    words[j] in ("it", "them") for j in range(i + 1, state[0]))):
                # "with both arms stretched out"; "holds it up": it is the limb just named
                # (the side comes from the previous action, see _order)
                end = state[0] + 1
                if end < len(words) and words[end] in V.STATE_EXTENSIONS:
                    end += 1
                a = _Action(V.STATE_WORDS[words[state[0]]], max(i, 0), end)
                a.side = (nouns[0][1] or "both") if nouns else None
                a.state = True
                seg.actions.append(a)
                for j in range(max(i, 0), end):
                    blocked[j] = True
    i = 0
    while i < len(toks):
        if blocked[i]:
            i += 1
            continue
        n, action = match(lex.actions, lemmas, i)
        if not n and i + 2 < len(toks) and words[i + 1] in V.OBJECT_PRONOUNS and (
                lemmas[i], lemmas[i + 2]) in lex.actions and not blocked[i + 2]:
            n, action = 3, lex.actions[(lemmas[i], lemmas[i + 2])]  # "puts it down"
        if n and action == "walk" and lemmas[i] in V.GENERIC_MOTION_VERBS:
            nouns = _nouns_in(toks, range(i + n, min(len(toks), i + n + 4)))
            if nouns and nouns[0][0] in ("arm", "leg"):
                action = "move_limb"
            elif nouns:
                action = V.GENERIC_MOTION_OF[nouns[0][0]]
        if n and action == "step" and i > 0 and (_number([t.word for t in toks], i - 1)[0]
                                                  or words[i - 1] in V.FEW_WORDS) \
                and any(a.action in V.LOCOMOTION_ACTIONS for a in seg.actions):
            n = 0  # "walks five steps": an amount, not a second action
        if n and not any(blocked[i:i + n]):
            negated = any(w in V.NEGATORS for w in words[max(0, i - 2):i])
            seg.actions.append(_Action(action, i, i + n, negated))
            seg.actions[-1].verb = " ".join(lemmas[i:i + n])
            i += n
        else:
            i += 1
    if not any(a.action in V.LOCOMOTION_ACTIONS for a in seg.actions):
        _guess_locomotion(seg, toks, blocked)
    seg.actions.sort(key=lambda a: a.start)
    seg.again = "again" in words or ("once" in words and "more" in words)
    for k, a in enumerate(seg.actions):
        nxt = min([b.start for b in seg.actions[k + 1:] if b.start > a.start] or [len(toks)])
        prv = max([b.end for b in seg.actions[:k] if b.end <= a.start] or [0])
        _modifiers(a, toks, prv, nxt, blocked)
    _haul_walks(seg)
    seg.negated = any(a.negated for a in seg.actions)
    seg.actions = [a for a in seg.actions if not a.negated]


def _path_np(words, j, blocked, unknown_verb=False):
    """A path phrase at words[j] ("across the room", "toward the big door"): (length, text)
    or (0, None). unknown_verb: only the prepositions that mark locomotion on their own."""
    for n in (2, 1):
        prep = " ".join(words[j:j + n])
        if len(words[j:j + n]) == n and prep in V.PATHS and (V.PATHS[prep] or not unknown_verb):
            k = j + n
            if k >= len(words) or words[k] not in V.DETERMINERS or blocked[k]:
                return 0, None
            end = k + 1
            while (end < len(words) and end - k <= 4 and words[end].isalpha()
                   and not blocked[end] and words[end] not in V.NOUN_PHRASE_STOPS
                   and not words[end].endswith("ly") and words[end] not in V.DETERMINERS
                   and words[end] not in V.NUMBERS and not match(
                       lexicon().manner, words, end)[0]):
                end += 1
            if end > k + 1:
                return end - j, " ".join(words[j:end])
            return 0, None
    return 0, None


def _path_cue(toks, words, c, blocked):
    """Whether a clause's words at c say where the body travels: a direction ("forward",
    "to the left", "back and forth"), a path ("across the room") or a distance ("5 metres",
    "ten steps")."""
    lex = lexicon()
    n, d = match(lex.directions, words, c)
    if n and d not in ("up", "down", "in place") and not (
            n == 1 and words[c] in ("back", "left", "right", "straight")):
        return True
    if _path_np(words, c, blocked, unknown_verb=True)[0]:
        return True
    value, n = _number(words, c)
    return value is not None and c + n < len(words) and (
        words[c + n] in V.DISTANCE_UNITS or words[c + n] in V.STEP_NOUNS)


def _guess_locomotion(seg, toks, blocked):
    """A clause with an unknown verb and a path is walking: "a zombie shambles forward",
    "moonwalks backwards 5 meters". The verb is the unknown word right before the path (manner
    and style words between are skipped); it must look like a verb (-s/-ed/-ing, the clause's
    first word, or after a pronoun), not a noun after a determiner ("rolls the ball forward")."""
    lex = lexicon()
    words = [t.word for t in toks]
    covered = {j for a in seg.actions for j in range(a.start, a.end)}
    for c in range(1, len(toks)):
        if blocked[c] or c in covered or not _path_cue(toks, words, c, blocked):
            continue
        k = c - 1
        while k > 0 and (blocked[k] or words[k].endswith("ly") or words[k] in V.MANNER):
            k -= 1
        w = words[k]
        if (k in covered or blocked[k] or not w.isalpha() or len(w) < 3 or w in V.SUBJECT_WORDS
                or w in V.DETERMINERS or w in V.NOUN_PHRASE_STOPS
                or (toks[k].lemma in lex.verb_words and w not in V.TRAVEL_NOUNS)
                or (match(lex.nouns, words, k)[0] and w not in V.TRAVEL_NOUNS)
                or match(lex.directions, words, k)[0]
                or w in V.NUMBERS or w in V.DISTANCE_UNITS or w in V.STILL_WORDS or w in V.NEGATORS
                or w in V.PATHS):
            continue
        prev = words[k - 1] if k > 0 else ""
        if prev in V.DETERMINERS or prev.isdigit() or prev in V.NUMBERS:
            continue  # a noun: "the ball forward", "three times forward"
        if not (w.endswith(("s", "ed", "ing")) or k == 0 or prev in V.SUBJECT_WORDS):
            continue
        negated = any(x in V.NEGATORS for x in words[max(0, k - 2):k])
        a = _Action("walk", k, k + 1, negated)
        a.verb, a.guessed = w, True
        seg.actions.append(a)
        return


def _travels(a):
    return (a.direction not in (None, "", "up", "down", "in place") or a.metres is not None
            or a.steps is not None)


def _haul_walks(seg):
    """Object verbs with a path walk: "carries it forward" -> the legs walk forward, the arms
    keep carrying; "stomps toward the door" is a walk."""
    if any(a.action in V.LOCOMOTION_ACTIONS for a in seg.actions):
        return
    for a in list(seg.actions):
        if a.verb.split(" ")[0] in V.WALK_WHEN_DIRECTED and _travels(a):
            a.action, a.side, a.limb = "walk", None, None
        elif a.action in V.HAULS and _travels(a):
            w = _copy_action(a)
            w.action, w.side, w.limb, w.start, w.end, w.prefix = "walk", None, None, \
                a.start, a.end, []
            a.direction, a.metres, a.steps, a.amount, a.count = None, None, None, None, 1
            a.suffix = [m for m in a.suffix if m not in ("quickly", "fast", "slowly")]
            seg.actions.insert(seg.actions.index(a) + 1, w)
        else:
            continue
        return


def _nouns_in(toks, span):
    """[(role, side or None)] for the body nouns in span, with the side word before each."""
    return [(role, side) for role, side, _ in _nouns_at(toks, span)]


def _nouns_at(toks, span):
    """[(role, side, token indices of the noun and its side words)]."""
    lex = lexicon()
    words = [t.word for t in toks]
    out = []
    for j in span:
        if j >= len(toks):
            break
        n, role = match(lex.nouns, words, j)
        if not n:
            continue
        sides, k = set(), j - 1
        while k >= 0 and (words[k] in V.SIDE_WORDS or words[k] in V.OWNER_WORDS):
            if words[k] in V.SIDE_WORDS:
                sides.add(V.SIDE_WORDS[words[k]])
            k -= 1
        if "left" in sides and "right" in sides or "both" in sides:
            side = "both"
        elif sides:
            side = sides.pop()
        elif role in ("arm", "leg") and words[j + n - 1] in V.PLURAL_LIMB_NOUNS:
            side = "both"
        else:
            side = None
        out.append((role, side, range(k + 1, j + n)))
    return out


def _number(words, j):
    """Number at words[j] (digits or words): (value, length) or (None, 0)."""
    if j >= len(words):
        return None, 0
    try:
        return float(words[j]), 1
    except ValueError:
        n, value = match(lexicon().numbers, words, j)
        return (float(value), n) if n else (None, 0)


def _modifiers(a, toks, prv, nxt, blocked):
    """Side, limb, direction, distance, steps, turn angle, manner, repetition of one action."""
    lex = lexicon()
    words = [t.word for t in toks]
    post, pre = range(a.end, nxt), range(prv, a.start)
    spec = V.ACTIONS[a.action]
    used = set()
    nouns = _nouns_at(toks, post) or _nouns_at(toks, pre)
    for role, side, at in nouns[:1]:
        used.update(at)
        if role == "head" and a.action in V.HEAD_ACTIONS:  # "turns his head", "bows his head"
            a.action, a.direction = V.HEAD_ACTIONS[a.action]
        elif role in spec["moves"] or (role in ("arm", "leg") and "limb" in spec):
            a.limb = role
            a.side = side or a.side
        elif role == "torso" and a.action in ("turn", "spin", "twist", "bend", "lean"):
            a.action = "twist" if a.action in ("turn", "spin") else a.action
        elif role == "leg" and a.action == "bend":
            a.action = "bend_knees"
        elif role == "leg" and a.action == "jump" and side in ("left", "right"):
            a.action, a.limb, a.side = "hop", "leg", side
    # directions and turns (the first one after the verb; "turning left" inside a walk)
    j = a.end
    while j < nxt:
        if j in used or blocked[j]:
            j += 1
            continue
        if words[j] == "turning" or toks[j].lemma == "turn":
            n, turn = match(lex.turns, words, j + 1)
            if n:
                a.suffix.append(f"turning {turn}")
                used.update(range(j, j + 1 + n))
                j += 1 + n
                continue
        table = lex.turns if a.action == "turn" else lex.directions
        n, d = match(table, words, j)
        if a.action in V.PATH_ACTIONS or a.verb.split(" ")[0] in V.WALK_WHEN_DIRECTED:
            n_path, path = _path_np(words, j, blocked)
            if n_path > n and not a.path:  # "walks forward to the door"
                a.direction = path if a.direction is None else f"{a.direction} {path}"
                a.path = True
                used.update(range(j, j + n_path))
                j += n_path
                continue
        if n and a.direction == "diagonally" and d != "diagonally":
            a.direction = f"diagonally {d}"  # "diagonally to the left"
            used.update(range(j, j + n))
            j += n
            continue
        if n and a.direction is None and not (d == "up" and a.action in ("stand_up",)):
            a.direction = d
            used.update(range(j, j + n))
            j += n
            continue
        j += 1
    if a.direction is None and a.action in ("walk", "run", "dash", "step") and "back" in [
            words[k] for k in pre] + [toks[a.start].lemma]:  # "backs away", "back up"
        a.direction = "backward"
    # amounts: "about 3 metres", "five steps", "90 degrees", "twice", "three times"
    span = list(pre) + list(range(a.start, nxt))
    for j in span:
        value, n = _number(words, j)
        if value is not None and j + n < len(words):
            unit = words[j + n]
            lead = "about " if j > 0 and words[j - 1] in V.APPROXIMATE_WORDS else ""
            num = f"{value:g}"
            if unit in V.DISTANCE_UNITS:
                a.metres = value * V.DISTANCE_UNITS[unit]
                a.amount = f"{lead}{num} {'metres' if V.DISTANCE_UNITS[unit] == 1.0 else unit}"
            elif unit in V.STEP_NOUNS or toks[j + n].lemma == "step":
                a.steps = value
                a.amount = "a step" if value == 1 else (
                    " ".join(words[j:j + n]) + " steps" if n and not words[j].isdigit()
                    else f"{num} steps")
            elif unit in ("degrees", "degree", "°"):
                a.degrees = value
            elif unit in ("times", "time") and value > 1:
                a.count = int(min(value, 20))
    for j in span:
        n, c = match(lex.repeats, words, j)
        if n and c > 1 and a.count == 1:
            a.count = c
    for j in span:
        n, m = match(lex.manner, words, j)
        if not n or blocked[j] or j in used or m in ("back and forth", "up and down"):
            continue
        if j >= a.start:
            a.suffix.append(m)
        elif j + n == a.start and not a.state:  # only right before the verb: "slightly bends"
            a.prefix.append(m)


# ---------------------------------------------------------------- texts of an action

def _action_texts(a):
    """({part: text} driven, {part: text} moved on the side, weight) of one action."""
    spec = V.ACTIONS[a.action]
    direction = a.direction
    if a.action == "turn":
        direction = (direction or "around") + (f" {a.degrees:g} degrees" if a.degrees else "")
    steps = a.amount if a.steps is not None else "a few steps"
    moves, also = V.action_parts(a.action, side=a.side, direction=direction, limb=a.limb,
                                 steps=steps)
    extra = list(a.suffix)
    if a.action in V.LOCOMOTION_ACTIONS and a.amount and a.action != "step":
        extra.append(a.amount)
    if a.count > 1:
        extra.append(V.COUNT_WORDS.get(a.count, f"{a.count} times"))
    for p, t in moves.items():
        moves[p] = " ".join(a.prefix + [t] + extra)
    weight = spec["weight"]
    if a.action in V.LOCOMOTION_ACTIONS and a.steps is not None:
        weight = 0.5 * a.steps
    elif a.metres is not None and a.action in V.GROUND_SPEEDS:
        weight = a.metres / V.GROUND_SPEEDS[a.action] / 2.0
    return moves, also, weight * a.count


def _fold_turns(actions):
    """A turn with a walk/run in one period becomes the walk's "turning left"."""
    loco = [a for a in actions if a.action in V.LOCOMOTION_ACTIONS]
    if not loco:
        return actions
    out = []
    for a in actions:
        if a.action == "turn":
            turn = (a.direction or "around") + (f" {a.degrees:g} degrees" if a.degrees else "")
            loco[0].suffix.append(f"turning {turn}")
        else:
            out.append(a)
    return out


def _drives(seg):
    parts = set()
    for a in seg.actions:
        parts.update(_action_texts(a)[0])
    return parts


# ---------------------------------------------------------------- periods

def _order(segs):
    """Resolve "before"/"after" (reorder) and actionless segments (merge into a neighbour)."""
    # actionless segments: "again" repeats the previous one; others join the next segment
    out = []
    pending = []
    for s in segs:
        nouns = [] if s.actions else _nouns_in(s.toks, range(len(s.toks)))
        if out and not s.actions and nouns and nouns[0][1]:
            # "kicks with the left leg, then with the right leg": the same action, new side
            s.actions = [_copy_action(a) for a in out[-1].actions
                         if (a.limb or V.ACTIONS[a.action].get("limb")) == nouns[0][0]]
            for a in s.actions:
                a.side = nouns[0][1]
        if out and (s.again or any(t.word in V.BACK_REFERENCES for t in s.toks)):
            if not s.actions:
                s.actions = [_copy_action(a) for a in out[-1].actions]
            for a in s.actions:  # "waves the left hand, then waves again", "lowers it"
                limb = a.limb or V.ACTIONS[a.action].get("limb")
                # the side it had: stated, or "both" by default (what was carried is put
                # down with both hands); a one-sided default ("picks up": right) is no side
                same = [b for b in out[-1].actions if b.action == a.action] or [
                    b for b in out[-1].actions
                    if (b.side or V.ACTIONS[b.action].get("side") == "both")
                    and (b.limb or V.ACTIONS[b.action].get("limb")) == limb]
                if same and a.side is None and limb:
                    a.side = same[0].side or V.ACTIONS[same[0].action].get("side")
                    a.limb = a.limb or same[0].limb
        if not s.actions:
            pending.append(s)
            continue
        if pending:
            s.toks = [t for p in pending for t in p.toks] + s.toks
            s.idle_parts.update(*(p.idle_parts for p in pending))
            if pending[0].kind != "start":
                s.kind, s.marker = pending[0].kind, pending[0].marker
            shift = sum(len(p.toks) for p in pending)
            for a in s.actions:
                a.start += shift
                a.end += shift
            pending = []
        out.append(s)
    if pending and out:
        for p in pending:
            out[-1].toks = out[-1].toks + p.toks
            out[-1].idle_parts.update(p.idle_parts)
    # "After B, A" -> B, A; "Before B, A" -> A, B; "A after B" -> B, A; "A before B" -> A, B
    i = 0
    while i < len(out):
        s = out[i]
        if s.kind.startswith("lead_") and i + 1 < len(out):
            nxt = out[i + 1]
            first_kind = "start" if i == 0 else "stop"
            if s.kind == "lead_before":
                out[i], out[i + 1] = nxt, s
            out[i].kind, out[i + 1].kind = first_kind, "sim" if s.kind == "lead_sim" else "seq"
            i += 2
            continue
        if s.kind == "after" and i > 0:
            prev = out[i - 1]
            s.kind, prev.kind = prev.kind, "seq"
            out[i - 1], out[i] = s, prev
        elif s.kind in ("before", "after", "lead_before", "lead_after", "lead_sim"):
            s.kind = "seq"
        i += 1
    return out


def _copy_action(a):
    b = _Action(a.action, a.start, a.end)
    b.__dict__.update({k: (list(v) if isinstance(v, list) else v) for k, v in a.__dict__.items()})
    b.start = b.end = 0
    return b


def _periods(segs):
    """Group ordered segments into periods: [[segment, ...], ...]."""
    groups = []
    for s in segs:
        if not groups or s.kind in ("seq", "stop", "start"):
            groups.append([s])
            continue
        if s.kind == "sim":
            groups[-1].append(s)
            continue
        driven = set().union(*(_drives(g) for g in groups[-1]))
        conflict = bool(driven & _drives(s))
        if s.kind == "comma":
            # ", waving his hand" / ", arms stretched out" join; so does a leading
            # "Waving both hands, he runs" (an -ing clause that opens the period)
            first = s.toks[s.actions[0].start].word if s.actions else ""
            prev = groups[-1][0]
            k = prev.actions[0].start if prev.actions else 0
            lead = len(groups[-1]) == 1 and prev.actions and (prev.toks[k].word.endswith(
                "ing") or prev.actions[0].state) and all(
                t.word in V.SUBJECT_WORDS or t.word == "," for t in prev.toks[:k])
            joins = (first.endswith("ing") or s.actions[0].state or lead) and not conflict
        else:
            joins = not conflict
        if joins:
            groups[-1].append(s)
        else:
            groups.append([s])
    return groups


def _period(group, text):
    actions = _fold_turns([a for s in group for a in s.actions])
    driven, side_texts, weight = {}, {}, 0.0
    for a in actions:
        moves, also, w = _action_texts(a)
        weight = max(weight, w)
        for p, t in moves.items():
            if t not in driven.setdefault(p, []):
                driven[p].append(t)
        for p, t in also.items():
            side_texts.setdefault(p, t)
    idle = set().union(*(s.idle_parts for s in group))
    parts = {}
    for p in PARTS:
        if p in idle:
            parts[p] = V.IDLE[p]
        elif p in driven:
            parts[p] = " and ".join(driven[p])
        else:
            parts[p] = side_texts.get(p, V.IDLE[p])
    words = []
    for k, s in enumerate(group):
        t = s.text(text)
        if k and t:
            words.append(s.marker if s.marker not in (",", "and", ", and") else (
                "," if s.marker == "," else "and"))
        words.append(t)
    label = " ".join(w for w in words if w).replace(" ,", ",").strip(" ,")
    lo, hi = WEIGHT_RANGE
    return {"text": label, "weight": round(min(hi, max(lo, weight or 1.0)), 2), "parts": parts}


def decompose(text, style=None):
    """Decompose `text` into the contract JSON (dict): text, style, parts, periods, source.

    style: overrides the style found in the text (a dataset label, a style word, or free text).
    Raises MotionError only when text/style are not strings; an empty text gives every part
    its idle text (a front door that needs words says so: schema.require_text).
    """
    original = prompt_text(text)
    norm = truncate(normalise(strip_control(text)))     # control characters gone first
    toks = tokenise(norm)
    found = find_style(toks)
    segs = _split(toks)
    for s in segs:
        _find_actions(s)
    if found is None:  # no style word: who moves ("a child"), then how ("struts")
        found = _subject_style(segs) or _verb_style(segs)
    said_nothing = any(s.negated or s.idle_parts for s in segs)
    segs = _order(segs)
    groups = _periods(segs)[:MAX_PERIODS] if any(s.actions for s in segs) else []
    if groups:
        periods = [_period(g, norm) for g in groups]
    else:
        periods = [_fallback([] if said_nothing else toks, norm)]
    out = {"text": original, "style": style_name(style) if style is not None else found,
           "parts": summary(periods), "periods": periods, "source": "rules"}
    return out


def _subject_style(segs):
    """The style of who moves: a STYLE_SUBJECTS noun before a clause's first verb."""
    table = lexicon().subjects
    for s in segs:
        end = min([a.start for a in s.actions] or [len(s.toks)])
        words = [t.word for t in s.toks[:end]]
        for i in range(len(words)):
            n, name = match(table, words, i)
            if not n and words[i].endswith("s"):
                n, name = match(table, words[:i] + [words[i][:-1]], i)
            if n:
                return name
    return None


def _verb_style(segs):
    """The style of the first style-laden verb of locomotion ("struts" -> proud, "stomps
    off" -> angry), SYNONYM_STYLE. Only a gait carries it: "stomps his foot" is a kick."""
    table = V.SYNONYM_STYLE
    for s in segs:
        for a in s.actions:
            if a.verb in table and a.action in V.LOCOMOTION_ACTIONS:
                return table[a.verb]
    return None


def _fallback(toks, norm):
    """No known action: every part gets the text (LGTM's rule), or idle when nothing is said."""
    content = [t for t in toks if not t.style and t.word not in V.SUBJECT_WORDS
               and t.word not in ".,;!?"]
    if not content:
        return {"text": "stands still", "weight": 1.0, "parts": dict(V.IDLE)}
    label = norm[content[0].start:content[-1].end][:200]
    return {"text": label, "weight": 1.0, "parts": {p: label for p in PARTS}}
