"""Typing slips in a prompt mended against the vocabulary: "wlaks forwrad" -> "walks forward".

Only a word that is not a word is mended: not the vocabulary's in any of its forms, and
neither a whole word of the text encoder's word-piece vocabulary nor an inflection of one
("hunches", "pats" and "swipes" are words, though the list has only "hunch", "pat", "swipe").
It is mended only to the one vocabulary word a slip away: two letters swapped (any word of
four letters or more), or a letter dropped or added (six or more). A word with no such
neighbour, or with two, is left as typed, and without the encoder's files nothing is mended:
the decomposer then reads it as it always has.
"""
import json
import re
from functools import lru_cache

from . import vocabulary as V
from .tokens import base_forms

_WORD = re.compile(r"[a-z]+")
SWAP_MIN, EDIT_MIN = 4, 6      # the shortest word mended for a swap / for any other slip
LONGEST = 20                   # far longer than any vocabulary word (16): never a slip


def spelled(text):
    """The text with each slip mended (case kept where the slip was capitalised)."""
    def mend(m):
        word = m.group()
        fixed = None if "'" in word else correction(word.lower())    # "hadn't" as typed
        if fixed is None:
            return word
        return fixed.capitalize() if word[0].isupper() else fixed
    return re.sub(r"[A-Za-z]+(?:'[A-Za-z]+)?", mend, text)


@lru_cache(maxsize=4096)
def correction(word):
    """The vocabulary word `word` is a slip of, or None (known, short, or no single one)."""
    known, english = _known(), _english()
    if not SWAP_MIN <= len(word) <= LONGEST or word in known or not english or any(
            form in english for form in base_forms(word)):
        return None
    # no mistyped letter: a real word one letter off a vocabulary word is too common
    # ("hunches" is not "punches", "mopping" not "hopping")
    tiers = [(_swaps(word), SWAP_MIN)] + ([(_dropped_or_added(word), EDIT_MIN)]
                                           if len(word) >= EDIT_MIN else [])
    for tier, shortest in tiers:    # the likelier slip first: "foward" is forward, not toward
        found = {w for w in tier if w in known and len(w) >= shortest}
        if found:
            return found.pop() if len(found) == 1 else None
    return None


def _swaps(word):
    return {word[:i] + word[i + 1] + word[i] + word[i + 2:] for i in range(len(word) - 1)}


_LETTERS = "abcdefghijklmnopqrstuvwxyz"


def _dropped_or_added(word):
    cuts = [(word[:i], word[i:]) for i in range(len(word) + 1)]
    return {a + b[1:] for a, b in cuts if b} | {a + c + b for a, b in cuts for c in _LETTERS}


@lru_cache(maxsize=1)
def _known():
    """Every word of the vocabulary's tables, with the inflected forms of its verbs."""
    words = set()
    for name in dir(V):
        if name.isupper():
            _collect(getattr(V, name), words)
    for phrase in {**V.ACTION_SYNONYMS, **V.READ_ACTION_SYNONYMS}:
        words.update(_forms(phrase.split()[0]))
    return frozenset(words)


@lru_cache(maxsize=1)
def _english():
    """The whole words of the text encoder's word-piece vocabulary: real words, never slips
    ("tried" is not "tired", "talked" not "walked"). Empty without the encoder's files."""
    from ..paths import TEXT_ENCODER_DIR
    try:
        vocab = json.loads((TEXT_ENCODER_DIR / "tokenizer.json").read_text())["model"]["vocab"]
    except (OSError, ValueError, KeyError):
        return frozenset()          # nothing known to be a word: nothing is mended
    return frozenset(w for w in vocab if w.isalpha())


def _collect(value, out):
    if isinstance(value, str):
        out.update(_WORD.findall(value.lower()))
    elif isinstance(value, dict):
        for k, v in value.items():
            _collect(k, out)
            _collect(v, out)
    elif isinstance(value, (list, tuple, set, frozenset)):
        for v in value:
            _collect(v, out)


def _forms(w):
    """walk -> walks, walked, walking; wave -> waves, waved, waving; punch -> punches; carry
    -> carries, carried; run -> running (only the forms English spells)."""
    if w.endswith("e"):
        return {w + "s", w + "d", w[:-1] + "ing"}
    if w.endswith("y") and len(w) > 2 and w[-2] not in "aeiou":
        return {w[:-1] + "ies", w[:-1] + "ied", w + "ing"}
    forms = {w + ("es" if w.endswith(("s", "sh", "ch", "x", "z")) else "s"), w + "ed",
             w + "ing"}
    if len(w) > 2 and w[-1] not in "aeiouwxy" and w[-2] in "aeiou" and w[-3] not in "aeiou":
        forms.update({w + w[-1] + "ing", w + w[-1] + "ed"})
    return forms
