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

Paths and guesses: a path phrase ("across the room", "toward the door", vocabulary PATHS) makes
a walk, run or haul (vocabulary TRAVELS) travel forward, or the way said before it ("backs
toward the wall"): the place is not seen; any other action keeps it as its direction text
("jumps into the air", "looks over his shoulder"). A clause whose verb is unknown but which says
where the body goes (a direction, a path, "5 metres", "ten steps") walks that way ("a zombie
shambles forward", "moonwalks backwards 5 meters"); the verb must look like one (-s/-ed/-ing,
first word, after a pronoun), so "rolls the ball forward" stays unknown. Object verbs
(vocabulary HAULS: carry, push, pull, drag) with a path add a walk while the arms keep their
hold; "stomps toward the door" is a walk. A held state ("with both arms stretched out", ", head
down", "holds it up": "it" is the limb just named) is an action of its own that joins the period
it is said in.

Parts named by words (issue 16): a clause the rules cannot map goes only to the parts its body
nouns name, in the user's words ("taps his right foot": the right leg; "rotates his wrists":
both arms, also when the verb is known but its object is a part it does not move); only a
clause that names no part, after a sequence marker or an arrival, is the whole body's.
Directions stay with the arm (vocabulary ARM_DIRECTIONS: "out to the sides", "forward", "up",
"behind the back"); held poses ("with his hands in his pockets", "holds the arms out
sideways") are state actions of their period. A walk to a goal ("walks up to the table",
"approaches the stage") ends its period at an "and". An explicit side wins over a verb's
default ("greets her with a wave of the left hand": one left-hand wave). Split particles
("puts his hands down") are one verb; "it" is the part named last ("lifts his right leg,
then puts it down"); an unknown verb on "it" repeats nothing ("opens it" after a walk).

Style, strongest first: a style word (adjective, adverb, "like a ..."; hyphenated words such
as "self-assured" included), then who moves (vocabulary STYLE_SUBJECTS before the clause's
verb: "a child hops" is childish, "picks up a child" is not), then a style-laden gait verb
(vocabulary SYNONYM_STYLE: "struts" -> proud; only as locomotion, "stomps his foot" is none).

Input over MAX_CHARS characters is cut at the last clause boundary before the limit; periods
beyond MAX_PERIODS are dropped (core.text.schema). Text with no known action and no body part
gives every part the text itself (LGTM's fallback for captions without part annotations).
"""
from ..skeleton import PARTS
from . import vocabulary as V
from .spelling import spelled
from .schema import MAX_PERIODS, WEIGHT_RANGE, prompt_text, style_name, summary
from .tokens import find_style, lexicon, match, normalise, strip_control, tokenise, truncate


# ---------------------------------------------------------------- segments and actions

class _Action:
    def __init__(self, action, start, end, negated=False):
        self.action, self.start, self.end, self.negated = action, start, end, negated
        self.side = self.limb = self.direction = None
        self.prefix, self.suffix, self.amount = [], [], None
        self.distance = self.steps_text = None     # "2 metres" and "3 steps", each as said
        self.count, self.metres, self.steps, self.degrees = 1, None, None, None
        self.state = False  # "with his hands raised": a held state, no manner of its own
        self.said_back = False  # its direction is the word "back" ("walks back": maybe a return)
        self.verb = ""  # the surface verb (lemmas): "strut", "drag himself"; the unknown word
        self.guessed = False  # an unknown verb read as walking because of its path
        self.path = None  # the path phrase its direction ends with ("across the room")
        self.arrives = False  # the path ends at a goal ("walks up to the table", "approaches")
        self.parts, self.text = (), ""  # a "free" action: the parts its words name, its words


class _Segment:
    def __init__(self, toks, kind, marker):
        self.toks, self.kind, self.marker = toks, kind, marker
        self.actions, self.idle_parts, self.again, self.negated = [], set(), False, False

    def text(self, text):
        if not self.toks:
            return ""
        content = _content(self.toks)     # who moves is not said twice ("a man greets
        start = self.toks[content[0] if content else 0].start   # a friend and waves")
        if self.actions:
            first = min(a.start for a in self.actions)
            k = first
            while k > 0 and (self.toks[k - 1].word in V.LEADING_ADVERBS
                             or self.toks[k - 1].style):
                k -= 1
            start = self.toks[k].start
        return text[start:self.toks[-1].end].strip(" ,")


_FREE = {"moves": {}, "weight": 1.0}    # a phrase the rules cannot map: see _free


def _spec(action):
    return _FREE if action == "free" else V.ACTIONS[action]


def _limb(a):
    return a.limb or _spec(a.action).get("limb")


def _free(start, end, toks, parts):
    """An action the vocabulary does not know, kept in the user's words on the parts those
    words name ("rubs his hands together": both arms "rubs the hands together")."""
    a = _Action("free", start, end)
    a.parts, a.text = tuple(parts), _own_words(toks[start:end])
    return a


def _own_words(toks):
    """The user's words as a part text: punctuation dropped, possessives as "the"."""
    words = [t.word for t in toks if t.word not in ".,;!?"]
    return " ".join("the" if w in V.POSSESSIVES and k + 1 < len(words) and words[k + 1].isalpha()
                    and words[k + 1] not in V.DETERMINERS else w
                    for k, w in enumerate(words))[:200]


def _content(toks):
    """The tokens that carry content: not style words, who moves, or punctuation."""
    return [k for k, t in enumerate(toks) if not t.style and t.word not in V.SUBJECT_WORDS
            and t.word not in ".,;!?"]


def _named_parts(toks, blocked):
    """The parts the body nouns of a clause name, in PARTS order (a limb without a side:
    both); the nouns of a held pose (blocked) are not counted."""
    named = set()
    for role, side, at in _nouns_at(toks, range(len(toks)), back=True):
        if not any(blocked[j] for j in at):
            named.update(V.role_parts(role, side))
    return [p for p in PARTS if p in named]


def _owner_match(table, words, j, blocked=None):
    """Longest phrase of table at words[j], owner words ("his", "the") skipped inside it:
    (tokens consumed, value) or (0, None). "out to his sides" matches "out to sides"."""
    if j >= len(words) or words[j] in V.PHRASE_OWNERS:
        return 0, None
    seq, at = [], []
    for k in range(j, min(len(words), j + 9)):
        if blocked is not None and blocked[k]:
            break
        if words[k] in V.PHRASE_OWNERS:
            continue
        seq.append(words[k])
        at.append(k)
    for n in range(min(6, len(seq)), 0, -1):
        key = tuple(seq[:n])
        if key in table:
            return at[n - 1] - j + 1, table[key]
    return 0, None


def _held_pose(toks, i, blocked, put=False):
    """A held arm pose after a hold word at i ("with his hands in his pockets", "holds the
    arms out to the sides", "keeping his left hand on his hip"): the state _Action, or None
    (then the older state rules read it: "with both arms stretched out", "arms raised")."""
    lex = lexicon()
    words = [t.word for t in toks]
    nouns = _nouns_at(toks, range(i + 1, min(len(toks), i + 4)))
    if not nouns or nouns[0][0] != "arm" or nouns[0][2].start != i + 1:
        return None
    _, side, at = nouns[0]
    e = at.stop
    state = e < len(words) and words[e] in V.STATE_WORDS
    k = e + 1 if state else e
    n, place = (0, None) if state else _owner_match(lex.hand_places, words, k, blocked)
    if place:
        action, direction = "hands_at", place
    else:
        n, direction = _owner_match(lex.arm_directions, words, k, blocked)
        if not n or (state and direction in ("out", "forward", "up", "down")) or (
                put and direction in ("up", "down")) or direction == "down":
            return None     # "stretched out", "raised up", "puts them up" (a raise), "down"
        action = V.HOLD_OF_DIRECTION.get(direction, "hold_arms")
    a = _Action(action, max(i, 0), k + n)
    a.side, a.state = side or "both", True
    if action in ("hands_at", "hold_arms"):
        a.direction = direction
    return a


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
        if w in V.OWNER_WORDS or w in V.SIDE_WORDS or lex.nouns.get((w,)):
            continue
        # only "[his] [left] arm(s) <state>" ("hands on hips", "arms out to the sides")
        held = w in V.HELD_WORDS and j + 1 < len(words)      # "right arm held up high"
        if j and _nouns_in(toks, range(j)) and (
                w in V.STATE_WORDS or w in V.STILL_WORDS
                or held and (words[j + 1] in V.STATE_WORDS or words[j + 1] in V.STILL_WORDS)
                or _owner_match(lex.hand_places, words, j)[0]
                or _owner_match(lex.arm_directions, words, j)[0]):
            lead = [(-1, "with")]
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
        if (w in V.HOLD_WORDS or w in V.POSE_VERBS) and not (i >= 0 and blocked[i]):
            pose = _held_pose(toks, i, blocked, put=w in V.POSE_VERBS)
            if pose is not None:
                seg.actions.append(pose)
                for j in range(pose.start, pose.end):
                    blocked[j] = True
                continue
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
    for i, lemma in enumerate(lemmas):
        j = i + 1
        while lemma == "look" and j < len(toks) and words[j] in V.DEGREE_WORDS:
            j += 1
        if lemma == "look" and j < len(toks) and toks[j].style:
            for k in range(i, j):   # "looks tired", "looking like an old man": how it looks
                toks[k].style = blocked[k] = True
    i = 0
    while i < len(toks):
        if blocked[i]:
            i += 1
            continue
        n, action = match(lex.actions, lemmas, i)
        how = match(lex.manner, words, i)[0]
        if n and how > n:       # "step by step" is how, not a step
            i += how
            continue
        # "puts his hands down", "picks the box up"; the split verb over the one word:
        # "throws her hands up" raises them
        particle = None if n > 1 else _split_particle(toks, lemmas, i, blocked)
        if particle is not None:
            n, action = 1, lex.actions[(lemmas[i], words[particle])]
            blocked[particle] = True
        if n and action == "walk" and lemmas[i] in V.GENERIC_MOTION_VERBS:
            nouns = _nouns_in(toks, range(i + n, min(len(toks), i + n + 4)))
            if nouns and nouns[0][0] in ("arm", "leg"):
                action = "move_limb"
            elif nouns:
                action = V.GENERIC_MOTION_OF[nouns[0][0]]
        if n and action == "step" and _amount_before(words, i) \
                and any(a.action in V.LOCOMOTION_ACTIONS for a in seg.actions):
            n = 0  # "walks five steps", "a couple of steps": an amount, not a second action
        if n and not any(blocked[i:i + n]):
            negated = any(w in V.NEGATORS for w in words[max(0, i - 2):i])
            seg.actions.append(_Action(action, i, i + n, negated))
            seg.actions[-1].verb = " ".join(lemmas[i:i + n] + (
                [words[particle]] if particle is not None else []))
            i += n
        else:
            i += 1
    if not seg.actions:     # a gait said as its style's word: "swaggering forward"
        k = next((k for k, t in enumerate(toks) if t.style and t.word.endswith(("s", "ing"))
                  and lex.actions.get((t.lemma,)) in V.LOCOMOTION_ACTIONS), None)
        if k is not None:
            seg.actions.append(_Action(lex.actions[(toks[k].lemma,)], k, k + 1))
            seg.actions[-1].verb = toks[k].lemma
    if not any(a.action in V.LOCOMOTION_ACTIONS for a in seg.actions):
        _guess_locomotion(seg, toks, blocked)
    seg.actions.sort(key=lambda a: a.start)
    seg.actions = [a for k, a in enumerate(seg.actions) if not _carries(a, seg.actions[k + 1:],
                                                                          words)]
    seg.again = "again" in words or ("once" in words and "more" in words) or _repeats(words)
    for k, a in enumerate(seg.actions):
        nxt = min([b.start for b in seg.actions[k + 1:] if b.start > a.start] or [len(toks)])
        prv = max([b.end for b in seg.actions[:k] if b.end <= a.start] or [0])
        _modifiers(a, toks, prv, nxt, blocked)
    _haul_walks(seg)
    seg.negated = any(a.negated for a in seg.actions)
    seg.actions = [a for a in seg.actions if not a.negated]
    _explicit_side(seg)
    if not seg.actions and not seg.negated and not seg.idle_parts and not seg.again:
        verb, parts = _verb_at(toks), _named_parts(toks, blocked)
        if verb is not None and parts:   # "taps his right foot": the right leg, nothing else
            seg.actions.append(_free(verb, len(toks), toks, parts))


def _carries(a, later, words):
    """Whether a is a carrier verb of the action named right after it ("throws a punch",
    "throws two quick punches"): only a determiner, number or adjective between."""
    if a.action not in V.CARRIER_VERBS or not later or later[0].action == a.action:
        return False
    between = words[a.end:later[0].start]
    return len(between) <= 3 and all(w.isalpha() and not lexicon().nouns.get((w,))
                                     for w in between)


def _verb_at(toks):
    """Where a clause's verb starts (its first content word, when it reads as a verb: -s,
    -ed, -ing, or the clause's first word), else None: "opens it", "juggles"; not "with the
    right leg", "the end", "the zombie"."""
    content = _content(toks)
    if not content or any(t.word in V.NEGATORS for t in toks):
        return None
    k = content[0]
    w = toks[k].word
    lex = lexicon()
    if (w in V.SIDE_WORDS or w in V.OWNER_WORDS or w in V.DETERMINERS or w in V.PREPOSITIONS
            or not w.isalpha()
            or match(lex.nouns, [t.word for t in toks], k)[0] or w in V.DIRECTIONS):
        return None
    return k if k == 0 or w.endswith(("s", "ed", "ing")) else None


def _repeats(words):
    """ "repeats it", "does it again", "does the same": the previous period once more."""
    for k, w in enumerate(words):
        if w in V.REPEAT_VERBS or (w in V.DO_VERBS and any(
                x in V.REPEAT_OBJECTS for x in words[k + 1:k + 3])):
            return True
    return False


def _split_particle(toks, lemmas, i, blocked):
    """The index of a particle split from the verb at i by its object ("puts his hands
    down", "picks the box up", "puts it back down"), or None. Only arm actions."""
    lex = lexicon()
    words = [t.word for t in toks]
    for k in range(i + 2, min(len(toks), i + 6)):
        if blocked[k] or not words[k].isalpha():
            return None
        if words[k] in V.SPLIT_PARTICLES and (lemmas[i], words[k]) in lex.actions:
            spec = V.ACTIONS[lex.actions[(lemmas[i], words[k])]]
            between = range(i + 1, k)
            if (spec.get("limb") == "arm" or "arms" in spec["moves"]) and all(
                    words[x] == "back" or not match(lex.actions, lemmas, x)[0] for x in between):
                return k
            return None
    return None


def _explicit_side(seg):
    """An explicit side wins over a verb's default side: "greets her with a wave of the left
    hand" is one left-hand wave, not a right-hand greeting plus a left-hand wave."""
    arm = [a for a in seg.actions if _limb(a) == "arm" and not a.state and a.action != "free"]
    sided = [a for a in arm if a.side]
    if not sided:
        return
    for a in arm:
        a.side = a.side or sided[0].side
    # the gesture named again as a noun ("with a wave", "by waving") is the verb's own
    words = [t.word for t in seg.toks]
    again = [a for a in arm[1:] if a.start and (words[a.start - 1] in V.DETERMINERS or
                                                 words[a.start - 1] == "by")]
    seg.actions = [a for a in seg.actions if a not in again]


def _path_np(words, j, blocked, unknown_verb=False):
    """A path phrase at words[j] ("across the room", "toward the big door"): (length, text)
    or (0, None). unknown_verb: only the prepositions that mark locomotion on their own."""
    for n in (2, 1):
        prep = " ".join(words[j:j + n])
        if len(words[j:j + n]) == n and prep in V.PATHS and (V.PATHS[prep] or not unknown_verb):
            k = j + n
            if k < len(words) and words[k] in V.PATH_PERSONS and not blocked[k] and (
                    k + 1 >= len(words) or not words[k + 1].isalpha()
                    or words[k + 1] in V.NOUN_PHRASE_STOPS):
                return n + 1, " ".join(words[j:k + 1])        # "over to me"
            if k >= len(words) or words[k] not in V.DETERMINERS or blocked[k]:
                return 0, None
            end = k + 1
            while (end < len(words) and end - k <= 4 and words[end].isalpha()
                   and not blocked[end] and words[end] not in V.NOUN_PHRASE_STOPS
                   and not words[end].endswith("ly") and words[end] not in V.DETERMINERS
                   and words[end] not in V.NUMBERS and words[end] not in V.APPROXIMATE_WORDS
                   and not match(lexicon().manner, words, end)[0]):   # "... about 2 metres"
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
                or w in V.PATHS or w in V.FACING_WORDS):
            continue
        prev = words[k - 1] if k > 0 else ""
        if prev in V.DETERMINERS or prev.isdigit() or prev in V.NUMBERS:
            continue  # a noun: "the ball forward", "three times forward"
        if not (w.endswith(("s", "ed", "ing")) and not w.endswith("eed") or k == 0
                or prev in V.SUBJECT_WORDS):
            continue    # "full speed ahead": a noun ending in -ed is no verb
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
            a.distance = a.steps_text = None
            a.suffix = [m for m in a.suffix if m not in ("quickly", "fast", "slowly")]
            seg.actions.insert(seg.actions.index(a) + 1, w)
        else:
            continue
        return


def _nouns_in(toks, span):
    """[(role, side or None)] for the body nouns in span, with the side word before each."""
    return [(role, side) for role, side, _ in _nouns_at(toks, span)]


def _nouns_at(toks, span, back=False):
    """[(role, side, token indices of the noun and its side words)]. back: "his back" is the
    torso (only where no direction is read: a bare "back" is one)."""
    lex = lexicon()
    words = [t.word for t in toks]
    out = []
    for j in span:
        if j >= len(toks):
            break
        n, role = match(lex.nouns, words, j)
        if not n and back and words[j] == V.BACK_NOUN and j and words[j - 1] in V.POSSESSIVES:
            n, role = 1, "torso"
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


def _elided_limb(a, words, post):
    """A side said without its noun names the action's own limb: "waves with the left",
    "raises the right one", "kicks with his left". Not a direction: "waves to the left"."""
    for j in post:
        if words[j] not in ("left", "right") or j + 1 < len(words) and lexicon().nouns.get(
                (words[j + 1],)):
            continue
        before = words[j - 1] if j else ""
        if before in V.POSSESSIVES or before == "the" and (j - 1 == a.end or words[j - 2] in (
                "with", "using")):
            end = j + 2 if j + 1 < len(words) and words[j + 1] == "one" else j + 1
            return [(_limb(a), words[j], range(j - 1, end))]
    return []


def _amount_before(words, i):
    """Whether an amount ends right before words[i]: "five", "a few", "a couple of"."""
    if i and words[i - 1] in V.FEW_WORDS:
        return True
    return any(_number(words, j)[1] == i - j for j in range(max(0, i - 4), i))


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
    # a held pose has its limb and side already ("with his left hand in his pocket")
    nouns = [] if a.state else _nouns_at(toks, post) or _nouns_at(toks, pre)
    if not nouns and not a.state and _limb(a) in ("arm", "leg"):
        nouns = _elided_limb(a, words, post)
    for role, side, at in nouns[:1]:
        used.update(at)
        if role == "head" and a.action in V.HEAD_ACTIONS:  # "turns his head", "bows his head"
            a.action, a.direction = V.HEAD_ACTIONS[a.action]
        elif role in spec["moves"]:
            if role in ("arm", "leg"):
                a.limb = role
                a.side = side or a.side
        elif role == "torso" and a.action in ("turn", "spin", "twist", "bend", "lean"):
            a.action = "twist" if a.action in ("turn", "spin") else a.action
        elif role == "leg" and a.action == "bend":
            a.action = "bend_knees"
        elif role == "leg" and a.action == "jump" and side in ("left", "right"):
            a.action, a.limb, a.side = "hop", "leg", side
        elif (role + "s") in spec["moves"]:
            pass                           # "claps his hands": both, as the action says
        elif at.start == a.end:
            # its object is a part it does not move ("rotates his wrists", "stretches her
            # neck"): the user's words go to that part, never another part's text
            b = _free(a.start, nxt, toks, [p for p in PARTS if p in V.role_parts(role, side)])
            a.__dict__.update({k: v for k, v in b.__dict__.items() if k not in ("start", "end",
                                                                               "negated")})
            return
    if a.verb in V.APPROACH_VERBS:         # "approaches the table": walks up to the table
        a.arrives = True
        prep = V.APPROACH_VERBS[a.verb].split()
        n_path, path = _path_np(prep + words[a.end:], 0, [False] * len(prep) + blocked[a.end:])
        if n_path:
            a.direction, a.path = path, path
            used.update(range(a.end, a.end + n_path - len(prep)))
    arm_pose = a.action in V.ARM_DIRECTION_ACTIONS and (a.limb or spec.get("limb")) == "arm"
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
        if arm_pose:     # "out to the sides", "in front of him", "straight up"
            n_arm, d_arm = _owner_match(lex.arm_directions, words, j, blocked)
            if n_arm and n_arm >= n:
                n, d = n_arm, d_arm
        if a.action in V.PATH_ACTIONS or a.verb.split(" ")[0] in V.WALK_WHEN_DIRECTED:
            n_path, path = _path_np(words, j, blocked)
            if n_path > n and not a.path:  # "walks forward to the door"
                a.direction = path if a.direction is None else f"{a.direction} {path}"
                a.path = path
                a.arrives = a.arrives or any(path.startswith(d + " ") for d in V.DESTINATIONS)
                used.update(range(j, j + n_path))
                j += n_path
                continue
        if n and a.direction == "diagonally" and d != "diagonally":
            a.direction = f"diagonally {d}"  # "diagonally to the left"
            used.update(range(j, j + n))
            j += n
            continue
        if n and a.direction == "away" and d != "away":
            a.direction = d         # "walks away backwards": the way beats "away"
            used.update(range(j, j + n))
            j += n
            continue
        if n and d == "sideways" and a.direction in ("to the left", "to the right"):
            a.direction = d         # "moves to his left sideways": the side stays in the text
            used.update(range(j, j + n))
            j += n
            continue
        if n and a.direction is None and not (d == "up" and a.action in ("stand_up",)):
            a.direction, a.said_back = d, words[j:j + n] == ["back"]
            used.update(range(j, j + n))
            j += n
            continue
        j += 1
    if a.action == "turn" and a.direction is None and a.start and words[a.start - 1] in (
            "left", "right") and a.start - 1 not in used:
        a.direction = words[a.start - 1]         # "makes a sharp left turn"
    if a.action in V.RAISED_BY_DIRECTION and _limb(a) == "arm" and \
            a.direction == V.RAISED_BY_DIRECTION[a.action]:     # said: "stretches" stays
        a.action, a.direction, a.side = "raise", None, a.side or spec.get("side")
    if a.direction is not None and a.direction == V.IMPLIED_DIRECTIONS.get(a.action):
        a.direction = None              # "raises his hands up": "raises both hands"
    if a.direction is None and a.action in ("walk", "run", "dash", "step") and "back" in [
            words[k] for k in pre] + [toks[a.start].lemma]:  # "backs away", "back up"
        a.direction = "backward"
    if a.direction is None and a.verb in V.VERB_DIRECTIONS:
        a.direction = V.VERB_DIRECTIONS[a.verb]
    if a.action in V.FORWARD_ONLY_GAITS and a.direction in ("backward", "sideways"):
        a.action = "walk"           # "runs backwards": the data's backward walk, quickly
        a.suffix.append("quickly")
    # amounts: "about 3 metres", "five steps", "90 degrees", "twice", "three times"
    span = list(pre) + list(range(a.start, nxt))
    taken = -1                          # the last word of a number read ("half a metre")
    for j in span:
        value, n = _number(words, j) if j > taken else (None, 0)
        if value is not None and j + n < len(words):
            taken = j + n - 1
            unit = words[j + n]
            if unit in V.STEP_SIZES and words[j + n + 1:j + n + 2] and \
                    words[j + n + 1] in V.STEP_NOUNS:
                unit = words[j + n + 1]                 # "two small steps"
            lead = "about " if j > 0 and words[j - 1] in V.APPROXIMATE_WORDS else ""
            num = f"{value:g}"
            if unit in V.DISTANCE_UNITS and not V.sized(words, j, j + n):   # "a 2 m pole"
                a.metres = value * V.DISTANCE_UNITS[unit]
                a.amount = a.distance = (
                    f"{lead}{num} {'metres' if V.DISTANCE_UNITS[unit] == 1.0 else unit}")
            elif unit in V.STEP_NOUNS or toks[j + n].lemma == "step":
                a.steps = value
                a.amount = a.steps_text = "a step" if value == 1 else (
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
    if a.action == "step" and a.steps is None and a.direction in (
            "sideways", "to the left", "to the right"):
        # "steps sideways to the right": the data's sideways walks (said "steps", the legs
        # stood or shuffled: tools/phrasing_check.py); the side stays in the sentence
        a.action, a.direction = "walk", "sideways"
    for j in span:
        n, m = match(lex.manner, words, j)
        if not n or blocked[j] or j in used or m in ("back and forth", "up and down"):
            continue
        if j >= a.start:
            a.suffix.append(m)
        elif j + n == a.start and not a.state and not m.startswith("a "):
            a.prefix.append(m)      # only right before the verb: "slightly bends"
        elif j + n == a.start and not a.state:
            a.suffix.append(m)      # "gives a little wave": waves a little


# ---------------------------------------------------------------- texts of an action

def _action_texts(a):
    """({part: text} driven, {part: text} moved on the side, weight) of one action."""
    if a.action == "free":
        return {p: a.text for p in a.parts}, {}, _FREE["weight"] * a.count
    spec = V.ACTIONS[a.action]
    direction = a.direction
    if a.path and a.action in V.TRAVELS:  # a place the body cannot see ("down the street"):
        # the way said before it, or forward; as the place, the legs' texts matched no clip
        # and the network stood or walked backward (phrasing set D)
        direction = (direction or "").removesuffix(a.path).strip() or "forward"
    if direction == "away" and a.action in V.TRAVELS:
        direction = "forward"           # "walks away": off, the way the body faces
    if direction:
        direction = V.one_side(direction, a.side or spec.get("side"))
    if a.action == "turn":
        direction = (direction or "around") + (f" {a.degrees:g} degrees" if a.degrees else "")
    steps = a.steps_text if a.steps is not None else "a few steps"
    moves, also = V.action_parts(a.action, side=a.side, direction=direction, limb=a.limb,
                                 steps=steps)
    extra = list(a.suffix)
    if a.action in V.LOCOMOTION_ACTIONS and a.action != "step" and a.amount:
        extra.append(a.amount)
    elif a.action == "step" and a.distance:
        extra.append(a.distance)        # a step's count is in its text; its distance is not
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
            s.actions = [_copy_action(a) for a in out[-1].actions if _limb(a) == nouns[0][0]]
            for a in s.actions:
                a.side = nouns[0][1]
        refers = any(t.word in V.BACK_REFERENCES for t in s.toks)
        # an actionless clause repeats the last period only when it says so ("does it
        # again"); "opens it" after a walk is not another walk
        if out and (s.again or (s.actions and refers)):
            if not s.actions:
                s.actions = [_copy_action(a) for a in out[-1].actions]
            for a in s.actions:  # "waves the left hand, then waves again", "lowers it"
                limb = _limb(a)
                # the side it had: stated, or "both" by default (what was carried is put
                # down with both hands); a one-sided default ("picks up": right) is no side
                same = [b for b in out[-1].actions if b.action == a.action] or [
                    b for b in out[-1].actions
                    if (b.side or _spec(b.action).get("side") == "both") and _limb(b) == limb
                ] or [b for b in out[-1].actions  # "lifts his right leg, then puts it down"
                      if refers and a.limb is None and b.limb and b.side
                      and b.limb in _spec(a.action)["moves"]]
                if same and a.side is None and limb:
                    a.side = same[0].side or _spec(same[0].action).get("side")
                    a.limb = a.limb or same[0].limb
        if out and not s.actions and refers and not s.negated:
            _pronoun_action(s, out[-1])  # "nods his head, then shakes it": it is the head
        if out and not s.actions and not s.negated and (s.kind in ("seq", "stop") or (
                s.kind in ("and", "comma") and any(a.arrives for a in out[-1].actions))):
            verb = _verb_at(s.toks)     # "..., then juggles": a phrase naming no part is
            if verb is not None:        # the whole body's (LGTM's rule)
                s.actions = [_free(verb, len(s.toks), s.toks, PARTS)]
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


def _pronoun_action(s, prev):
    """An unknown verb on "it"/"them" acts on the part the previous clause named last: the
    vocabulary's phrase for that verb and part when there is one ("shakes it" after "his
    head": shake_head), else the user's words on that part ("flexes it" after "his left arm").
    Nothing when the previous clause named no part ("opens it" after a walk)."""
    verb = _verb_at(s.toks)
    nouns = _nouns_at(prev.toks, range(len(prev.toks)))
    if verb is None or not nouns:
        return
    role, side, at = nouns[-1]
    lex = lexicon()
    noun = prev.toks[at.stop - 1].lemma
    for key in ((s.toks[verb].lemma, noun), (s.toks[verb].lemma, noun.rstrip("s"))):
        if key in lex.actions:
            a = _Action(lex.actions[key], verb, verb + 1)
            a.side = side if role in ("arm", "leg") else None
            a.limb = role if role in V.ACTIONS[a.action]["moves"] else None
            s.actions = [a]
            return
    s.actions = [_free(verb, len(s.toks), s.toks, V.role_parts(role, side))]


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
        if s.kind == "and":  # "greets a friend and waves his left hand": one left-hand wave
            for g in groups[-1]:
                g.actions = [a for a in g.actions if not any(
                    a.action == b.action and a.side is None and b.side and not a.state
                    and _limb(a) == "arm" for b in s.actions)]
        driven = set().union(*(_drives(g) for g in groups[-1]))
        conflict = bool(driven & _drives(s)) and not (s.kind == "comma" and _turns_a_gait(
            groups[-1], s))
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
        else:  # "and": an arrival ends its period ("walks up to the table and bows")
            joins = not conflict and not (any(a.arrives for g in groups[-1][-1:] for a in
                                              g.actions) and not all(a.state for a in s.actions))
        if joins:
            groups[-1].append(s)
        else:
            groups.append([s])
    return groups


def _standing_bows(actions):
    """Standing, a lean or bend forward is the data's bow: its clips are the only ones that
    bend forward where they stand, and their part texts say "bows forward" (core.text.describe;
    "bends forward at the waist" read upright 4 of 4, tools/phrasing_check.py)."""
    if any(a.action in V.LOCOMOTION_ACTIONS for a in actions):
        return actions
    for a in actions:
        if a.action in ("lean", "bend") and a.direction in V.BOW_DIRECTIONS[a.action]:
            a.action, a.direction = "bow", None
    return actions


def _greeting_bows(actions):
    """A greeting said beside a bow is the bow ("bends at the waist in greeting", "leans
    forward to greet someone"), not a wave as well."""
    if not any(a.action == "bow" for a in actions):
        return actions
    return [a for a in actions if a.verb not in V.GREETING_VERBS]


def _turns_a_gait(group, seg):
    """ "walks forward, turning gradually to the left": a clause of turns after a gait is the
    gait's turn (_fold_turns), not a turn of its own after it."""
    return all(a.action == "turn" for a in seg.actions) and seg.actions and any(
        a.action in V.LOCOMOTION_ACTIONS for g in group for a in g.actions)


def _period(group, text):
    actions = _greeting_bows(_standing_bows(_fold_turns([a for s in group for a in s.actions])))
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
    norm, toks, found = _read(text)
    segs = _split(toks)
    for s in segs:
        _find_actions(s)
    if found is None:  # no style word: who moves ("a child"), then how ("struts")
        found = _subject_style(segs) or _verb_style(segs)
    said_nothing = any(s.negated or s.idle_parts for s in segs)
    segs = _order(segs)
    _returns(segs)
    groups = _periods(segs)[:MAX_PERIODS] if any(s.actions for s in segs) else []
    if groups:
        periods = [_period(g, norm) for g in groups]
    else:
        periods = [_fallback([] if said_nothing else toks, norm)]
    out = {"text": original, "style": style_name(style) if style is not None else found,
           "parts": summary(periods), "periods": periods, "source": "rules"}
    return out


def _read(text):
    """(the text as read, its tokens with style words marked, the style they name): control
    characters out first, then normalised, cut, slips mended."""
    norm = spelled(truncate(normalise(strip_control(text))))
    toks = tokenise(norm)
    return norm, toks, find_style(toks)


def says_no_motion(text):
    """Whether a text says only who moves and how ("proud", "like a giant", "an old woman",
    "angrily"): no word beyond style words, who moves and punctuation."""
    return not _content(_read(text)[1])


def says_only_a_way(text):
    """Whether a text is only a direction ("forward", "sideways left", "to the left"): no
    verb to move that way."""
    words = [t.word for t in _read(text)[1] if t.word not in ".,;!?"]
    lex, i = lexicon(), 0
    while i < len(words):
        n = match(lex.directions, words, i)[0] or match(lex.turns, words, i)[0]
        if not n:
            return False
        i += n
    return bool(words)


def _returns(segs):
    """"Turns around and walks back": back is where it came from, walked forward (the word
    "back" after a turn around; "backwards" stays a backward walk)."""
    turned = False
    for a in (a for s in segs for a in s.actions):
        if a.action == "turn" and a.direction in (None, "around"):
            turned = True
        elif turned and a.said_back and a.action in V.LOCOMOTION_ACTIONS:
            a.direction = "forward"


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
