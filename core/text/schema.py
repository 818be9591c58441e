"""The decomposition JSON (CONTRACT.md section 4): its limits, validation, the whole-motion
summary of the periods, the prompt text and style names. Read by the rule decomposer
(core.text.parser), the LLM path (core.text.llm) and the command line (core.text.decompose).
"""
import math

from ..errors import MotionError
from ..skeleton import PARTS
from . import vocabulary as V
from .tokens import MAX_CHARS, find_style, normalise, strip_control, tokenise

MAX_PERIODS = 12                # periods beyond this many are dropped
WEIGHT_RANGE = (0.25, 10.0)     # a rule period's weight (relative duration) is clipped to this


def prompt_text(text, where="decompose"):
    """The prompt as the decomposition's "text": control characters stripped, spaces folded,
    at most 2 * MAX_CHARS characters. MotionError if it is not a string."""
    if not isinstance(text, str):
        raise MotionError(f"{where}: text must be a string, not {type(text).__name__}")
    return strip_control(text)[:MAX_CHARS * 2]


def require_text(text, where="decompose"):
    """The prompt text, or MotionError when nothing is left of it (empty, spaces, controls)."""
    text = prompt_text(text, where)
    if not text:
        raise MotionError(f"{where}: the text is empty; describe a motion, e.g. "
                          f"\"a person walks forward\"")
    return text


def summary(periods):
    """The whole-motion parts of a list of periods: per part its non-idle texts in time order,
    "A, then B"; a text repeated by the next period is said once ("walks, then waves" from
    walk / walk / wave)."""
    parts = {}
    for p in PARTS:
        seq = []
        for period in periods:
            t = period["parts"][p]
            if t != V.IDLE[p] and (not seq or seq[-1] != t):
                seq.append(t)
        parts[p] = ", then ".join(seq) if seq else V.IDLE[p]
    return parts


def asks_any_style(style):
    """Whether a user's style asks for any style the data has (V.ANY_STYLE, in any case)."""
    return style_name(style) == V.ANY_STYLE


def style_name(style):
    """A user's style (a dataset label, a style word or phrase, or free text) as the
    decomposition's "style": the canonical STYLES name when the words name one ("normal"
    included: the user asked for it), else the free text folded; None for None or blank.
    Unlike core.text.captions.canonical_style, which maps "normal" to None for captions."""
    if style is None:
        return None
    if not isinstance(style, str):
        raise MotionError(f"decompose: style must be a string, not {type(style).__name__}")
    s = " ".join(normalise(style).split())
    if not s:
        return None
    if s in V.STYLE_OF_LABEL:
        return V.STYLE_OF_LABEL[s]
    toks = tokenise(s)
    found = find_style(toks)
    if found and all(t.style or t.word in V.SUBJECT_WORDS for t in toks):
        return found
    return s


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
    check_parts(d["parts"], f"{where}: parts")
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
        check_parts(period["parts"], f"{at}.parts")
    return d


def check_parts(parts, at):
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
