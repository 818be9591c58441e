"""Words from a prompt: normalising, tokens, the lexicon built from the vocabulary, style words.

The first step of the decomposer (core.text.parser) and of style canonicalisation
(core.text.schema): both read text through these functions, so a word is read one way.
"""
import re
import unicodedata

from . import vocabulary as V

MAX_CHARS = 1000        # a prompt is cut at its last clause boundary before this many characters


def strip_control(text):
    """The text without control and format characters (a bell, a zero-width space); whitespace
    characters count as spaces and runs of spaces become one."""
    return " ".join("".join(c for c in text if c.isspace() or unicodedata.category(c)
                            not in ("Cc", "Cf")).split())


def phrase_table(phrases):
    """{tuple(words): value} for longest-first matching."""
    return {tuple(p.split()): v for p, v in phrases.items()}


def base_forms(word):
    """Candidate base forms of an inflected word (waves, waving, waved, running, ran)."""
    out = [V.IRREGULAR_VERBS[word]] if word in V.IRREGULAR_VERBS else []
    for suffix, repl in (("ies", "y"), ("es", ""), ("s", ""), ("ing", ""), ("ing", "e"),
                         ("ed", ""), ("ed", "e"), ("d", "")):
        if word.endswith(suffix) and len(word) > len(suffix) + 1:
            stem = word[: -len(suffix)]
            out.append(stem + repl)
            if suffix in ("ing", "ed") and len(stem) > 2 and stem[-1] == stem[-2]:
                out.append(stem[:-1])  # running -> run, stopped -> stop
    return out + [word]


class Lexicon:
    """The vocabulary's tables turned into matchers (built once, on first use)."""

    def __init__(self):
        synonyms = {**V.ACTION_SYNONYMS, **V.READ_ACTION_SYNONYMS}
        self.verb_words = {w for p in synonyms for w in p.split()} | set(V.APPROACH_VERBS)
        # phrases stored as lemmas, the form tokens are matched in
        self.actions = {tuple(self.lemma(w) for w in p.split()): action
                        for p, action in synonyms.items()}
        self.actions.update({(verb,): "walk" for verb in V.APPROACH_VERBS})
        self.styles = {}
        for name in V.STYLES:
            for phrase in V.style_words(name) + V.READ_STYLE_WORDS.get(name, ()):
                self.styles.setdefault(tuple(phrase.split()), name)
        for label, name in V.STYLE_OF_LABEL.items():
            self.styles.setdefault(tuple(label.split("-")), name)
        self.directions = phrase_table(V.DIRECTIONS)
        self.turns = phrase_table(V.TURNS)
        self.repeats = phrase_table(V.REPEATS)
        self.numbers = phrase_table({k: v for k, v in V.NUMBERS.items()})
        self.manner = {tuple(m.split()): m for m in V.MANNER}
        self.nouns = phrase_table(V.BODY_NOUNS)
        self.arm_directions = phrase_table(V.ARM_DIRECTIONS)
        self.hand_places = phrase_table(V.HAND_PLACES)
        self.subjects = phrase_table(V.STYLE_SUBJECTS)

    def lemma(self, word):
        for form in base_forms(word):
            if form in self.verb_words:
                return form
        return word


_LEX = None


def lexicon():
    global _LEX
    if _LEX is None:
        _LEX = Lexicon()
    return _LEX


def match(table, words, i):
    """Longest phrase of table starting at words[i]: (length, value) or (0, None)."""
    for n in range(min(6, len(words) - i), 0, -1):
        key = tuple(words[i:i + n])
        if key in table:
            return n, table[key]
    return 0, None



_TOKEN = re.compile(r"\d+(?:\.\d+)?|[^\W\d_]+(?:-[^\W\d_]+)*|[.,;!?°]")


# "hangs a left", "made a right", "take a left": a turn said as a driver says it ("makes a left
# turn" is the parser's already); not "takes a left step", "made a right hand gesture".
# So are "cuts left", "turns to face right", "turns to face the other way" and "does an
# about-face" ("an about-face": turns around).
_DRIVE_FORMS = {**dict.fromkeys(("hang", "make", "take", "hook", "cut"), "turn"),
                **dict.fromkeys(("hangs", "makes", "takes", "hooks", "cuts"), "turns"),
                **dict.fromkeys(("hanging", "making", "taking", "hooking", "cutting"), "turning"),
                **dict.fromkeys(("hung", "hanged", "made", "took", "hooked"), "turned")}
_TURN_FORMS = {**_DRIVE_FORMS, "do": "turn", "does": "turns", "doing": "turning",
               "did": "turned"}                             # "does an about-face"
_TURN_IDIOM = re.compile(r"\b(" + "|".join(_DRIVE_FORMS) + r")(?: a)? (left|right)\b(?! (?:turn"
                         r"|hand|arm|foot|leg|step|side|kick|punch|jab|hook)s?\b)")
_TO_FACE = re.compile(r"\b(turn|turns|turning|turned) to face (?:the )?(?:(left|right)|(other way"
                      r"|opposite way|other direction))\b")
_ABOUT_FACE = re.compile(r"\b(?:(do|does|did|doing|make|makes|made|making) )?(?:an? )?about[- ]face"
                         r"\b")


def normalise(text):
    """Casefolded, accents off, contractions split, only letters, digits, spaces, punctuation."""
    # accents off (wálks -> walks), then only letters, digits, spaces and punctuation kept
    text = unicodedata.normalize("NFKD", unicodedata.normalize("NFKC", text).casefold())
    text = "".join(c for c in text if not unicodedata.combining(c))
    text = re.sub(r"[\u2018\u2019\u02bc`´]", "'", text)
    text = re.sub(r"[\u2010-\u2015]", "-", text)
    text = re.sub(r"n't\b", " not", text)
    text = re.sub(r"\bw/(?:o|out)\b", "without ", text)    # "w/o", "w/out"
    text = re.sub(r"\bw/(?=\s|[a-z])", "with ", text)     # "walking w/ pride"
    text = re.sub(r"'(s|re|ll|d|ve|m)\b", "", text)
    text = _TURN_IDIOM.sub(lambda m: f"{_TURN_FORMS[m.group(1)]} {m.group(2)}", text)
    text = _TO_FACE.sub(lambda m: f"{m.group(1)} {m.group(2) or 'around'}", text)
    text = _ABOUT_FACE.sub(lambda m: f"{_TURN_FORMS.get(m.group(1), 'turn')} around", text)
    text = "".join(c if c.isalnum() or c in " .,;!?'-°" else " " for c in text)
    return " ".join(text.split())


def truncate(text):
    """Text over MAX_CHARS cut at the last clause boundary (else word) before the limit."""
    if len(text) <= MAX_CHARS:
        return text
    head = text[:MAX_CHARS]
    cut = max(head.rfind(c) for c in ".;!?,")
    if cut < MAX_CHARS // 2:
        cut = head.rfind(" ")
    return head[: cut if cut > 0 else MAX_CHARS].rstrip(" ,;")


class Token:
    __slots__ = ("word", "lemma", "start", "end", "style")

    def __init__(self, word, lemma, start, end):
        self.word, self.lemma, self.start, self.end, self.style = word, lemma, start, end, False


def tokenise(text):
    lex = lexicon()
    toks = []
    for m in _TOKEN.finditer(text):
        word = m.group()
        if "-" in word and (word,) not in lex.styles and tuple(word.split("-")) not in \
                lex.styles:
            # hyphenated words split unless a style label ("not-confident") or known phrase
            pos = m.start()
            for part in word.split("-"):
                toks.append(Token(part, lex.lemma(part), pos, pos + len(part)))
                pos += len(part) + 1
            continue
        toks.append(Token(word, lex.lemma(word), m.start(), m.end()))
    return toks


def find_style(toks):
    """Mark style words; return the style of the first "like a ..." named, else the first
    style named (by position), or None."""
    lex = lexicon()
    words = [t.word for t in toks]
    found = character = None
    i = 0
    while i < len(toks):
        n, name = _character(lex, words, i) if words[i] == "like" else (0, None)
        if n == 0:
            n, name = match(lex.styles, words, i)
        if n and words[i] == "like":    # who the body moves like, over how they are said
            character = character or name   # to be: "a young boy walks like a little child"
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
    return character or found


def _character(lex, words, i):
    """ "like a cheerful child", "like an angry thug", "like a grumpy old man": who the body
    moves like decides, over the words that describe that person. (length, style) or (0, None)
    where no character is named after a word or two."""
    if i + 1 >= len(words) or words[i + 1] not in ("a", "an", "the"):
        return 0, None
    for k in range(i + 3, min(len(words), i + 5)):
        n, name = match(lex.subjects, words, k)
        if n:
            return k + n - i, name
        for article in ("a", "an"):
            n, name = match(lex.styles, ["like", article] + words[k:], 0)
            if n > 2:
                return k + n - 2 - i, name
    return 0, None
