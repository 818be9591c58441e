"""Text -> body-part texts and periods (CONTRACT.md section 4), offline, by rules and a lexicon.

`decompose(text, style=None) -> dict` returns the contract JSON; `validate_decomposition(d)`
checks one (the LLM path in core.text.llm uses it too). Deterministic, no network, milliseconds.

How: normalise (unicode NFKC, case, contractions), tokenise, find the style words, split at
sequence markers ("then", "after that", "before", ".", ...) and simultaneity markers ("while",
"as he ..."), find the actions of each segment in the lexicon (core.text.vocabulary, the same
words the training captions use) with their side, limb, direction, amount, manner and
repetition, then group segments into periods: "while" always joins, "and" joins unless two
segments drive the same part, a comma joins a following "-ing" clause. Parts no action drives
get their idle text; "without moving his arms" forces the arms idle.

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
beyond MAX_PERIODS are dropped. Text with no known action gives every part the text itself
(LGTM's fallback for captions without part annotations).
"""
import json
import math
import re
import unicodedata

from ..errors import MotionError
from ..skeleton import PARTS
from . import vocabulary as V

MAX_CHARS = 1000
MAX_PERIODS = 12
WEIGHT_RANGE = (0.25, 10.0)
# Ground speeds (m/s) that turn a stated distance into a duration weight (weight 1 = 2 s).
SPEED = {"walk": 1.3, "step": 1.0, "run": 3.0, "dash": 5.0, "jump": 2.0, "hop": 1.5}
LOCOMOTION = ("walk", "run", "dash", "step", "jump", "hop")
_PATH_ACTIONS = LOCOMOTION + ("carry", "push", "pull", "drag", "point", "reach", "look")

_SIDES = {"left": "left", "right": "right", "both": "both", "two": "both", "each": "both"}
_SUBJECT = {"a", "an", "the", "this", "that", "one", "person", "man", "woman", "guy", "girl",
            "boy", "child", "kid", "figure", "character", "human", "someone", "somebody",
            "people", "lady", "gentleman", "individual", "he", "she", "they", "it", "his",
            "her", "their", "its", "is", "are", "was", "who", "and", "then", "slowly", "also",
            "first", "actor", "dancer", "player", "someone's", "body", "stands", "standing",
            "up", "there", "while", "as", "of", "in", "with", "to"}
_STILL = {"still", "motionless", "steady", "relaxed", "down", "idle", "static", "fixed"}
_STATE = {"raised": "hold_raised", "up": "hold_raised", "lifted": "hold_raised",
          "overhead": "hold_raised", "aloft": "hold_raised", "outstretched": "hold_out",
          "stretched": "hold_out", "extended": "hold_out",
          "crossed": "cross_arms", "folded": "cross_arms"}
_NEGATORS = {"not", "never", "no"}
_WITHOUT_VERBS = {"moving", "using", "swinging", "lifting", "bending", "raising", "turning",
                  "stepping", "walking"}
_IRREGULAR = {"ran": "run", "went": "go", "stood": "stand", "sat": "sit", "rose": "rise",
              "threw": "throw", "caught": "catch", "knelt": "kneel", "leapt": "leap",
              "got": "get", "took": "take", "spun": "spin", "struck": "strike", "bent": "bend",
              "came": "come", "swung": "swing", "strode": "stride", "hid": "hide",
              "shook": "shake", "lay": "lie", "stepped": "step", "dropped": "drop"}
_UNITS = {"metre": 1.0, "metres": 1.0, "meter": 1.0, "meters": 1.0, "m": 1.0,
          "kilometre": 1000.0, "kilometer": 1000.0, "km": 1000.0, "feet": 0.3048,
          "foot": 0.3048, "ft": 0.3048, "yard": 0.9144, "yards": 0.9144}
_COUNT_WORDS = {1: "once", 2: "twice", 3: "three times", 4: "four times", 5: "five times"}
_APPROX = {"about", "around", "roughly", "approximately", "nearly", "almost", "some", "over"}

# Boundary markers, longest first: (words, kind). "seq" starts a new period, "sim" joins the
# current one, "and"/"comma" decide by the parts involved, "after"/"before" reorder.
_MARKERS = sorted([
    (("and", "then"), "seq"), (("then",), "seq"), (("after", "that"), "seq"),
    (("and", "after", "that"), "seq"), (("afterwards",), "seq"), (("afterward",), "seq"),
    (("next",), "seq"), (("finally",), "seq"), (("and", "finally"), "seq"),
    (("lastly",), "seq"), (("later",), "seq"), (("subsequently",), "seq"),
    (("followed", "by"), "seq"), (("eventually",), "seq"), (("at", "last"), "seq"),
    (("in", "the", "end"), "seq"), (("and", "now"), "seq"),
    (("while",), "sim"), (("whilst",), "sim"), (("and", "while"), "sim"),
    (("at", "the", "same", "time"), "sim"), (("and", "at", "the", "same", "time"), "sim"),
    (("simultaneously",), "sim"), (("meanwhile",), "sim"), (("and", "meanwhile"), "sim"),
    (("as",), "sim"), (("and",), "and"), (("but",), "and"), ((",", "and"), "comma"),
    ((",",), "comma"), (("before",), "before"), (("after",), "after"),
    ((".",), "stop"), (("!",), "stop"), (("?",), "stop"), ((";",), "stop"),
], key=lambda m: -len(m[0]))


def _phrase_table(phrases):
    """{tuple(words): value} for longest-first matching."""
    return {tuple(p.split()): v for p, v in phrases.items()}


def _lemma_forms(word):
    """Candidate base forms of an inflected word (waves, waving, waved, running, ran)."""
    out = [_IRREGULAR[word]] if word in _IRREGULAR else []
    for suffix, repl in (("ies", "y"), ("es", ""), ("s", ""), ("ing", ""), ("ing", "e"),
                         ("ed", ""), ("ed", "e"), ("d", "")):
        if word.endswith(suffix) and len(word) > len(suffix) + 1:
            stem = word[: -len(suffix)]
            out.append(stem + repl)
            if suffix in ("ing", "ed") and len(stem) > 2 and stem[-1] == stem[-2]:
                out.append(stem[:-1])  # running -> run, stopped -> stop
    return out + [word]


class _Lexicon:
    """The vocabulary's tables turned into matchers (built once, on first use)."""

    def __init__(self):
        self.verb_words = {w for p in V.ACTION_SYNONYMS for w in p.split()}
        # phrases stored as lemmas, the form tokens are matched in
        self.actions = {tuple(self.lemma(w) for w in p.split()): action
                        for p, action in V.ACTION_SYNONYMS.items()}
        self.styles = {}
        for name in V.STYLES:
            for phrase in V.style_words(name):
                self.styles.setdefault(tuple(phrase.split()), name)
        for label, name in V.STYLE_OF_LABEL.items():
            self.styles.setdefault(tuple(label.split("-")), name)
        self.directions = _phrase_table(V.DIRECTIONS)
        self.turns = _phrase_table(V.TURNS)
        self.repeats = _phrase_table(V.REPEATS)
        self.numbers = _phrase_table({k: v for k, v in V.NUMBERS.items()})
        self.manner = {tuple(m.split()): m for m in V.MANNER}
        self.nouns = _phrase_table(V.BODY_NOUNS)
        self.subjects = _phrase_table(getattr(V, "STYLE_SUBJECTS", {}))

    def lemma(self, word):
        for form in _lemma_forms(word):
            if form in self.verb_words:
                return form
        return word


_LEX = None


def _lexicon():
    global _LEX
    if _LEX is None:
        _LEX = _Lexicon()
    return _LEX


def _match(table, words, i):
    """Longest phrase of table starting at words[i]: (length, value) or (0, None)."""
    for n in range(min(6, len(words) - i), 0, -1):
        key = tuple(words[i:i + n])
        if key in table:
            return n, table[key]
    return 0, None


# ---------------------------------------------------------------- normalising and tokens

_TOKEN = re.compile(r"\d+(?:\.\d+)?|[^\W\d_]+(?:-[^\W\d_]+)*|[.,;!?°]")


def _normalise(text):
    # accents off (wálks -> walks), then only letters, digits, spaces and punctuation kept
    text = unicodedata.normalize("NFKD", unicodedata.normalize("NFKC", text).casefold())
    text = "".join(c for c in text if not unicodedata.combining(c))
    text = re.sub(r"[\u2018\u2019\u02bc`´]", "'", text)
    text = re.sub(r"[\u2010-\u2015]", "-", text)
    text = re.sub(r"n't\b", " not", text)
    text = re.sub(r"'(s|re|ll|d|ve|m)\b", "", text)
    text = "".join(c if c.isalnum() or c in " .,;!?'-°" else " " for c in text)
    return " ".join(text.split())


def _truncate(text):
    if len(text) <= MAX_CHARS:
        return text
    head = text[:MAX_CHARS]
    cut = max(head.rfind(c) for c in ".;!?,")
    if cut < MAX_CHARS // 2:
        cut = head.rfind(" ")
    return head[: cut if cut > 0 else MAX_CHARS].rstrip(" ,;")


class _Tok:
    __slots__ = ("word", "lemma", "start", "end", "style")

    def __init__(self, word, lemma, start, end):
        self.word, self.lemma, self.start, self.end, self.style = word, lemma, start, end, False


def _tokenise(text):
    lex = _lexicon()
    toks = []
    for m in _TOKEN.finditer(text):
        word = m.group()
        if "-" in word and (word,) not in lex.styles and tuple(word.split("-")) not in \
                lex.styles:
            # hyphenated words split unless a style label ("not-confident") or known phrase
            pos = m.start()
            for part in word.split("-"):
                toks.append(_Tok(part, lex.lemma(part), pos, pos + len(part)))
                pos += len(part) + 1
            continue
        toks.append(_Tok(word, lex.lemma(word), m.start(), m.end()))
    return toks


def _find_style(toks):
    """Mark style words; return the first style named (by position) or None."""
    lex = _lexicon()
    words = [t.word for t in toks]
    found = None
    i = 0
    while i < len(toks):
        n, name = _match(lex.styles, words, i)
        if n == 0 and "-" in words[i]:
            n, name = (1, lex.styles.get(tuple(words[i].split("-"))))
            n = n if name else 0
        if n:
            for t in toks[i:i + n]:
                t.style = True
            found = found or name
            i += n
        else:
            i += 1
    return found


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
            while k > 0 and (self.toks[k - 1].word in {"slightly", "quickly", "slowly",
                                                       "not", "never", "then", "gently",
                                                       "suddenly", "carefully"}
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
        n, k = _match(dict(_MARKERS), words, i)
        if n and k == "sim" and words[i] == "as" and not _as_is_marker(words, i):
            n = 0
        if n and words[i] == "next" and i + 1 < len(words) and words[i + 1] == "to":
            n = 0
        if n and k in ("before", "after") and i + 1 < len(words) and words[i + 1] in (
                "that", "this", "it"):
            n = 0
        if n and words[i] == "and" and 0 < i < len(words) - 1 and (
                words[i - 1], words[i + 1]) in _AND_PHRASES:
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


_AND_PHRASES = {("up", "down"), ("back", "forth"), ("left", "right"), ("right", "left"),
                ("to", "fro"), ("over", "over"), ("forward", "backward"), ("forwards", "backwards")}
_PRONOUNS = {"it", "them", "again"}
_STRENGTH = {"and": 1, "comma": 1, "sim": 2, "after": 3, "before": 3, "seq": 4, "stop": 5}


def _as_is_marker(words, i):
    """ "as" joins two actions ("waves as he walks", "as walking") but not "as if", "as fast
    as", "as an old man"."""
    if any(w == "as" for w in words[max(0, i - 3):i]):
        return False
    nxt = words[i + 1] if i + 1 < len(words) else ""
    return nxt in {"he", "she", "they", "it", "the", "his", "her", "their", "someone"} or (
        nxt.endswith("ing") and len(nxt) > 4)


def _find_actions(seg):
    lex = _lexicon()
    toks, lemmas = seg.toks, [t.lemma for t in seg.toks]
    words = [t.word for t in toks]
    blocked = [t.style for t in toks]
    # "without moving his arms", "keeping the arms still": parts forced idle, no action there
    # ", arms stretched out", "head down": a clause that opens with a body noun and a state
    # reads as "with ..." (i = -1: a "with" before the first word)
    lead = []
    for j, w in enumerate(words[:6]):
        if w in _STATE or w in _STILL:
            if j and _nouns_in(toks, range(j)) and all(
                    x in _OWNERS or x in _SIDES or lex.nouns.get((x,)) for x in words[:j]):
                lead = [(-1, "with")]  # only "[his] [left] arm(s) <state>"
            break
    for i, w in lead + list(enumerate(words)):
        if w == "without" or (w == "not" and i + 1 < len(words) and words[i + 1] in
                              _WITHOUT_VERBS):
            span = range(i, min(len(toks), i + 6))
            nouns = _nouns_in(toks, span)
            for role, side in nouns:
                seg.idle_parts.update(V.role_parts(role, side))
            if w == "without" or nouns:
                for j in span:
                    if words[j] in (",", "and") and j > i + 1:
                        break
                    blocked[j] = True
        if w in ("keep", "keeps", "keeping", "with", "hold", "holds", "holding"):
            span = range(i + 1, min(len(toks), i + 6))
            still = [j for j in span if words[j] in _STILL or (
                words[j] in ("at", "by") and j + 1 < len(words) and words[j + 1] in (
                    "his", "her", "their", "the", "sides", "side"))]
            state = [j for j in span if words[j] in _STATE]
            nouns = _nouns_in(toks, range(i + 1, (still or state or [i + 1])[0]))
            if nouns and nouns[0][0] == "head" and (still or state) and words[
                    (still or state)[0]] in ("down", "up"):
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
                if end < len(words) and words[end] in ("out", "forward", "outward", "wide"):
                    end += 1
                a = _Action(_STATE[words[state[0]]], max(i, 0), end)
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
        n, action = _match(lex.actions, lemmas, i)
        if not n and i + 2 < len(toks) and words[i + 1] in ("it", "them", "something") and (
                lemmas[i], lemmas[i + 2]) in lex.actions and not blocked[i + 2]:
            n, action = 3, lex.actions[(lemmas[i], lemmas[i + 2])]  # "puts it down"
        if n and action == "walk" and lemmas[i] in ("move", "go", "come"):
            nouns = _nouns_in(toks, range(i + n, min(len(toks), i + n + 4)))
            if nouns and nouns[0][0] in ("arm", "leg"):
                action = "move_limb"
            elif nouns:
                action = {"head": "look", "torso": "lean"}[nouns[0][0]]
        if n and action == "step" and i > 0 and (_number([t.word for t in toks], i - 1)[0]
                                                  or words[i - 1] in ("few", "several")) \
                and any(a.action in LOCOMOTION for a in seg.actions):
            n = 0  # "walks five steps": an amount, not a second action
        if n and not any(blocked[i:i + n]):
            negated = any(w in _NEGATORS for w in words[max(0, i - 2):i])
            seg.actions.append(_Action(action, i, i + n, negated))
            seg.actions[-1].verb = " ".join(lemmas[i:i + n])
            i += n
        else:
            i += 1
    if not any(a.action in LOCOMOTION for a in seg.actions):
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


_DETS = {"a", "an", "the", "this", "that", "his", "her", "their", "its", "my", "your", "our",
         "some", "one"}
_NP_STOP = {"with", "without", "for", "again", "once", "twice", "thrice", "times", "while",
            "whilst", "as", "and", "but", "or", "then", "before", "after", "at", "in", "on",
            "from", "into", "toward", "towards", "by", "like", "to", "until", "so", "not",
            "forward", "forwards", "backward", "backwards", "sideways", "carefully", "holding",
            "carrying", "it", "them", "him", "himself", "herself", "themselves"}
_WALK_WHEN_DIRECTED = {"stomp", "stamp"}  # "stomps toward the door" walks; "stomps his foot"
_TRAVEL_NOUNS = {"heads", "headed", "heading"}  # "heads towards the exit" travels


def _path_np(words, j, blocked, unknown_verb=False):
    """A path phrase at words[j] ("across the room", "toward the big door"): (length, text)
    or (0, None). unknown_verb: only the prepositions that mark locomotion on their own."""
    for n in (2, 1):
        prep = " ".join(words[j:j + n])
        if len(words[j:j + n]) == n and prep in V.PATHS and (V.PATHS[prep] or not unknown_verb):
            k = j + n
            if k >= len(words) or words[k] not in _DETS or blocked[k]:
                return 0, None
            end = k + 1
            while (end < len(words) and end - k <= 4 and words[end].isalpha()
                   and not blocked[end] and words[end] not in _NP_STOP
                   and not words[end].endswith("ly") and words[end] not in _DETS
                   and words[end] not in V.NUMBERS and not _match(
                       _lexicon().manner, words, end)[0]):
                end += 1
            if end > k + 1:
                return end - j, " ".join(words[j:end])
            return 0, None
    return 0, None


def _path_cue(toks, words, c, blocked):
    """Whether a clause's words at c say where the body travels: a direction ("forward",
    "to the left", "back and forth"), a path ("across the room") or a distance ("5 metres",
    "ten steps")."""
    lex = _lexicon()
    n, d = _match(lex.directions, words, c)
    if n and d not in ("up", "down", "in place") and not (
            n == 1 and words[c] in ("back", "left", "right", "straight")):
        return True
    if _path_np(words, c, blocked, unknown_verb=True)[0]:
        return True
    value, n = _number(words, c)
    return value is not None and c + n < len(words) and (
        words[c + n] in _UNITS or words[c + n] in ("step", "steps", "pace", "paces"))


def _guess_locomotion(seg, toks, blocked):
    """A clause with an unknown verb and a path is walking: "a zombie shambles forward",
    "moonwalks backwards 5 meters". The verb is the unknown word right before the path (manner
    and style words between are skipped); it must look like a verb (-s/-ed/-ing, the clause's
    first word, or after a pronoun), not a noun after a determiner ("rolls the ball forward")."""
    lex = _lexicon()
    words = [t.word for t in toks]
    covered = {j for a in seg.actions for j in range(a.start, a.end)}
    for c in range(1, len(toks)):
        if blocked[c] or c in covered or not _path_cue(toks, words, c, blocked):
            continue
        k = c - 1
        while k > 0 and (blocked[k] or words[k].endswith("ly") or words[k] in V.MANNER):
            k -= 1
        w = words[k]
        if (k in covered or blocked[k] or not w.isalpha() or len(w) < 3 or w in _SUBJECT
                or w in _DETS or w in _NP_STOP or (toks[k].lemma in lex.verb_words
                                                   and w not in _TRAVEL_NOUNS)
                or (_match(lex.nouns, words, k)[0] and w not in _TRAVEL_NOUNS)
                or _match(lex.directions, words, k)[0]
                or w in V.NUMBERS or w in _UNITS or w in _STILL or w in _NEGATORS
                or w in V.PATHS):
            continue
        prev = words[k - 1] if k > 0 else ""
        if prev in _DETS or prev.isdigit() or prev in V.NUMBERS:
            continue  # a noun: "the ball forward", "three times forward"
        if not (w.endswith(("s", "ed", "ing")) or k == 0 or prev in _SUBJECT):
            continue
        negated = any(x in _NEGATORS for x in words[max(0, k - 2):k])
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
    if any(a.action in LOCOMOTION for a in seg.actions):
        return
    for a in list(seg.actions):
        if a.verb.split(" ")[0] in _WALK_WHEN_DIRECTED and _travels(a):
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


# (action, direction) an action becomes when its object is the head
_HEAD_ACTIONS = {"turn": ("look", None), "raise": ("look", "up"), "lift": ("look", "up"),
                 "lower": ("nod", None), "bow": ("nod", None), "move": ("look", None),
                 "shake_head": ("shake_head", None)}
_OWNERS = {"his", "her", "their", "the", "its", "my", "your", "own", "of", "and", "one"}


def _nouns_in(toks, span):
    """[(role, side or None)] for the body nouns in span, with the side word before each."""
    return [(role, side) for role, side, _ in _nouns_at(toks, span)]


def _nouns_at(toks, span):
    """[(role, side, token indices of the noun and its side words)]."""
    lex = _lexicon()
    words = [t.word for t in toks]
    out = []
    for j in span:
        if j >= len(toks):
            break
        n, role = _match(lex.nouns, words, j)
        if not n:
            continue
        sides, k = set(), j - 1
        while k >= 0 and (words[k] in _SIDES or words[k] in _OWNERS):
            if words[k] in _SIDES:
                sides.add(_SIDES[words[k]])
            k -= 1
        if "left" in sides and "right" in sides or "both" in sides:
            side = "both"
        elif sides:
            side = sides.pop()
        elif role in ("arm", "leg") and words[j + n - 1] in (
                "hands", "arms", "legs", "feet", "fists", "knees", "palms", "elbows",
                "wrists", "shoulders"):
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
        n, value = _match(_lexicon().numbers, words, j)
        return (float(value), n) if n else (None, 0)


def _modifiers(a, toks, prv, nxt, blocked):
    """Side, limb, direction, distance, steps, turn angle, manner, repetition of one action."""
    lex = _lexicon()
    words = [t.word for t in toks]
    post, pre = range(a.end, nxt), range(prv, a.start)
    spec = V.ACTIONS[a.action]
    used = set()
    nouns = _nouns_at(toks, post) or _nouns_at(toks, pre)
    for role, side, at in nouns[:1]:
        used.update(at)
        if role == "head" and a.action in _HEAD_ACTIONS:  # "turns his head", "bows his head"
            a.action, a.direction = _HEAD_ACTIONS[a.action]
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
            n, turn = _match(lex.turns, words, j + 1)
            if n:
                a.suffix.append(f"turning {turn}")
                used.update(range(j, j + 1 + n))
                j += 1 + n
                continue
        table = lex.turns if a.action == "turn" else lex.directions
        n, d = _match(table, words, j)
        if a.action in _PATH_ACTIONS or a.verb.split(" ")[0] in _WALK_WHEN_DIRECTED:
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
            lead = "about " if j > 0 and words[j - 1] in _APPROX else ""
            num = f"{value:g}"
            if unit in _UNITS:
                a.metres = value * _UNITS[unit]
                a.amount = f"{lead}{num} {'metres' if _UNITS[unit] == 1.0 else unit}"
            elif unit in ("step", "steps", "pace", "paces") or toks[j + n].lemma == "step":
                a.steps = value
                a.amount = "a step" if value == 1 else (
                    " ".join(words[j:j + n]) + " steps" if n and not words[j].isdigit()
                    else f"{num} steps")
            elif unit in ("degrees", "degree", "°"):
                a.degrees = value
            elif unit in ("times", "time") and value > 1:
                a.count = int(min(value, 20))
    for j in span:
        n, c = _match(lex.repeats, words, j)
        if n and c > 1 and a.count == 1:
            a.count = c
    for j in span:
        n, m = _match(lex.manner, words, j)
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
    if a.action in LOCOMOTION and a.amount and a.action != "step":
        extra.append(a.amount)
    if a.count > 1:
        extra.append(_COUNT_WORDS.get(a.count, f"{a.count} times"))
    for p, t in moves.items():
        moves[p] = " ".join(a.prefix + [t] + extra)
    weight = spec["weight"]
    if a.action in LOCOMOTION and a.steps is not None:
        weight = 0.5 * a.steps
    elif a.metres is not None and a.action in SPEED:
        weight = a.metres / SPEED[a.action] / 2.0
    return moves, also, weight * a.count


def _fold_turns(actions):
    """A turn with a walk/run in one period becomes the walk's "turning left"."""
    loco = [a for a in actions if a.action in LOCOMOTION]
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
        if out and (s.again or any(t.word in _PRONOUNS for t in s.toks)):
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
                t.word in _SUBJECT or t.word == "," for t in prev.toks[:k])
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


def _summary(periods):
    parts = {}
    for p in PARTS:
        seq = []
        for period in periods:
            t = period["parts"][p]
            if t != V.IDLE[p] and (not seq or seq[-1] != t):
                seq.append(t)
        parts[p] = ", then ".join(seq) if seq else V.IDLE[p]
    return parts


def _canonical_style(style):
    if style is None:
        return None
    if not isinstance(style, str):
        raise MotionError(f"decompose: style must be a string, not {type(style).__name__}")
    s = " ".join(_normalise(style).split())
    if not s:
        return None
    if s in V.STYLE_OF_LABEL:
        return V.STYLE_OF_LABEL[s]
    toks = _tokenise(s)
    found = _find_style(toks)
    if found and all(t.style or t.word in _SUBJECT for t in toks):
        return found
    return s


def decompose(text, style=None):
    """Decompose `text` into the contract JSON (dict): text, style, parts, periods, source.

    style: overrides the style found in the text (a dataset label, a style word, or free text).
    Raises MotionError only when text/style are not strings.
    """
    if not isinstance(text, str):
        raise MotionError(f"decompose: text must be a string, not {type(text).__name__}")
    original = " ".join(text.split())[:MAX_CHARS * 2]
    norm = _truncate(_normalise(text))
    toks = _tokenise(norm)
    found = _find_style(toks)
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
    out = {"text": original, "style": _canonical_style(style) if style is not None else found,
           "parts": _summary(periods), "periods": periods, "source": "rules"}
    return out


def _subject_style(segs):
    """The style of who moves: a STYLE_SUBJECTS noun before a clause's first verb."""
    table = _lexicon().subjects
    for s in segs:
        end = min([a.start for a in s.actions] or [len(s.toks)])
        words = [t.word for t in s.toks[:end]]
        for i in range(len(words)):
            n, name = _match(table, words, i)
            if not n and words[i].endswith("s"):
                n, name = _match(table, words[:i] + [words[i][:-1]], i)
            if n:
                return name
    return None


def _verb_style(segs):
    """The style of the first style-laden verb of locomotion ("struts" -> proud, "stomps
    off" -> angry), SYNONYM_STYLE. Only a gait carries it: "stomps his foot" is a kick."""
    table = getattr(V, "SYNONYM_STYLE", {})
    for s in segs:
        for a in s.actions:
            if a.verb in table and a.action in LOCOMOTION:
                return table[a.verb]
    return None


def _fallback(toks, norm):
    """No known action: every part gets the text (LGTM's rule), or idle when nothing is said."""
    content = [t for t in toks if not t.style and t.word not in _SUBJECT
               and t.word not in ".,;!?"]
    if not content:
        return {"text": "stands still", "weight": 1.0, "parts": dict(V.IDLE)}
    label = norm[content[0].start:content[-1].end][:200]
    return {"text": label, "weight": 1.0, "parts": {p: label for p in PARTS}}


# ---------------------------------------------------------------- validation

def validate_decomposition(d, where="decomposition"):
    """Check d against CONTRACT.md section 4; raise MotionError naming the key. Returns d."""
    if not isinstance(d, dict):
        raise MotionError(f"{where}: expected a JSON object, got {type(d).__name__}")
    for key in ("text", "style", "parts", "periods", "source"):
        if key not in d:
            raise MotionError(f"{where}: missing key '{key}'")
    if not isinstance(d["text"], str):
        raise MotionError(f"{where}: 'text' must be a string")
    if d["style"] is not None and not (isinstance(d["style"], str) and d["style"].strip()):
        raise MotionError(f"{where}: 'style' must be a non-empty string or null")
    if d["source"] not in ("rules", "llm"):
        raise MotionError(f"{where}: 'source' must be \"rules\" or \"llm\", got {d['source']!r}")
    _check_parts(d["parts"], f"{where}: parts")
    periods = d["periods"]
    if not isinstance(periods, list) or not periods:
        raise MotionError(f"{where}: 'periods' must be a non-empty list")
    for k, period in enumerate(periods):
        at = f"{where}: periods[{k}]"
        if not isinstance(period, dict):
            raise MotionError(f"{at}: expected an object")
        for key in ("text", "weight", "parts"):
            if key not in period:
                raise MotionError(f"{at}: missing key '{key}'")
        if not isinstance(period["text"], str):
            raise MotionError(f"{at}: 'text' must be a string")
        w = period["weight"]
        if isinstance(w, bool) or not isinstance(w, (int, float)) or not math.isfinite(w) \
                or w <= 0:
            raise MotionError(f"{at}: 'weight' must be a positive finite number, got {w!r}")
        _check_parts(period["parts"], f"{at}.parts")
    return d


def _check_parts(parts, at):
    if not isinstance(parts, dict):
        raise MotionError(f"{at}: expected an object with the seven parts")
    for p in PARTS:
        if p not in parts:
            raise MotionError(f"{at}: missing part '{p}'")
        if not isinstance(parts[p], str) or not parts[p].strip():
            raise MotionError(f"{at}: part '{p}' must be a non-empty string")
    extra = sorted(set(parts) - set(PARTS))
    if extra:
        raise MotionError(f"{at}: unknown part '{extra[0]}' (parts: {', '.join(PARTS)})")


# ---------------------------------------------------------------- command line

def cli_arguments(parser):
    parser.add_argument("text", help="the motion description, e.g. \"a man waves, then walks\"")
    parser.add_argument("--json", action="store_true", help="print the contract JSON")
    parser.add_argument("--style", default=None, help="style to use instead of the text's")
    parser.add_argument("--llm", metavar="URL", default=None,
                        help="OpenAI-compatible server (e.g. http://127.0.0.1:8080); falls "
                             "back to the rules on any failure. Off by default")
    parser.add_argument("--llm-model", default=None,
                        help="model name sent to the LLM server (default: $MOTION_LLM_MODEL "
                             "or \"local\")")
    parser.add_argument("--llm-timeout", type=float, default=None,
                        help="seconds to wait for the LLM server (default 30)")


def cli_run(args):
    if args.llm is not None:
        from .llm import DEFAULT_TIMEOUT, chat_url, decompose_llm
        chat_url(args.llm)              # a bad address is the user's error, not a fallback
        timeout = DEFAULT_TIMEOUT if args.llm_timeout is None else args.llm_timeout
        if not timeout > 0:
            raise MotionError(f"--llm-timeout must be a positive number of seconds, got {timeout}")
        d = decompose_llm(args.text, args.llm, style=args.style, model=args.llm_model,
                          timeout=timeout)
    else:
        d = decompose(args.text, style=args.style)
    if args.json:
        print(json.dumps(d, indent=2, ensure_ascii=False))
    else:
        print(format_table(d))
    return 0


def format_table(d):
    """A readable table: the style, then one column per period, one row per part."""
    lines = [f"text:   {d['text']}", f"style:  {d['style'] or '-'}   (source: {d['source']})"]
    cols = [("whole motion", d["parts"])] + [
        (f"{k + 1}. {p['text']} (x{p['weight']:g})", p["parts"])
        for k, p in enumerate(d["periods"])]
    width = 10
    for title, parts in cols:
        lines.append("")
        lines.append(title)
        for p in PARTS:
            lines.append(f"  {p:<{width}} {parts[p]}")
    return "\n".join(lines)

