"""Training captions for labelled clips: global sentences and per-part texts, sampled per step.

    from core.text.captions import sample_caption, caption_templates, all_captions
    from core.text.describe import describe
    d = describe(clip.motion)                     # once per clip (it is the slow part)
    cap = sample_caption(clip.labels, d, rng)     # every training step, rng: np.random.Generator
    cap -> {"text": "a tired man waves the right hand", "parts": {...all seven...},
            "style": "tired"}

Labels are the dataset's {"content", "style", "mirrored", ...} (core.dataset). The words come
from core.text.vocabulary (actions, contents, styles, idle texts), so the decomposer's part texts
at run time are the phrases the model was trained on; this module only adds sentence frames
(subject, where the style word goes). A part's text is the label's text ("wave-right-hand":
right arm "waves the right hand", left arm idle) or the kinematic description of the clip
("waves the right hand at head height twice", "moves forward about 3 metres, turning left 90
degrees"), chosen at random each time, so the model sees both the words a user types and the
details the motion really has. Mirrored clips (labels["mirrored"]) are captioned with sides
swapped, and the same seed gives the mirror image of the original clip's caption.

Verb synonyms come from the vocabulary's ACTION_SYNONYMS; a table `SYNONYM_STYLE` {word: style}
in the vocabulary, when it exists, keeps style-laden ones ("trudge", "strut") to their style.
Time periods of the description are not used yet: a clip is one period.
"""
import numpy as np

from ..errors import MotionError
from ..skeleton import MIRROR_PART, PARTS
from . import vocabulary as V

# Sentence frames. {s}: subject ("a person"), {n}: noun ("person"), {vp}: verb phrase
# ("waves the right hand"), {adj}/{adv}/{char}: one word or phrase of the style.
NEUTRAL_FRAMES = ("{s} {vp}", "{vp}", "{S} {vp}.")
STYLE_FRAMES = (
    "{a_adj} {n} {vp}",
    "{s} {vp} {adv}",
    "{s} {adv} {vp}",
    "{s} {vp} {char}",
    "{Char}, {s} {vp}",
    "the {adj} {n} {vp}",
    "{s} who is {adj} {vp}",
    "{s} looks {adj} and {vp}",
    "{s} {vp} in a {adj} way",
    "{vp} {adv}",
    "{a_adj} {n} {vp} {adv}",
    "{S} {vp}, {adv}.",
)
SUBJECTS = ("a person", "someone", "a man", "a woman", "the person", "a character",
            "somebody", "the man", "the woman", "a human")
NOUNS = ("person", "man", "woman", "character", "figure")

# Probabilities of a sampled caption: use the kinematic text of a part that both the label and
# the description move; use a description's text for a part the label leaves idle (an arm that
# bends its elbow); put the description's richer phrase into the global sentence.
P_DESCRIBED = 0.6
P_DESCRIBED_EXTRA = 0.5
P_DETAILED_GLOBAL = 0.3
P_NEUTRAL = 0.15          # a styled clip captioned without its style word (the style field stays)
P_NORMAL_WORDS = 0.2      # a "normal" clip captioned with a normal-style word ("casually")
P_CANONICAL_VP = 0.5      # the label's own verb phrase rather than one of its synonyms


# ---- labels -> what moves ------------------------------------------------------------------
def clip_side(labels):
    """The side ("left", "right", "both" or None) the clip's content uses, mirror included
    (labels["side"], where given, overrides it)."""
    content = _content(labels)
    if labels.get("side"):
        return labels["side"]
    side = V.CONTENTS[content][1].get("side") if content in V.CONTENTS else None
    # Sided names are already swapped by the dataset (wave-left-hand -> wave-right-hand); a
    # one-sided content without a side in its name (punch, kick, bye) keeps it: swap here.
    if labels.get("mirrored") and V.CONTENT_MIRROR.get(content, content) == content:
        side = V.mirror_side(side)
    return side


def _action(labels):
    """(action, side, direction) of a clip, or (None, None, None) for an unknown content."""
    content = _content(labels)
    if content in V.CONTENTS:
        action, options = V.CONTENTS[content]
        return action, clip_side(labels), options.get("direction")
    phrase = content.replace("-", " ").replace("_", " ")   # another dataset's label
    for words in (phrase, phrase.split(" ")[0]):
        if words in V.ACTION_SYNONYMS:
            return V.ACTION_SYNONYMS[words], None, None
    return None, None, None


def label_parts(labels):
    """The seven part texts the clip's labels imply (no kinematic detail)."""
    content = _content(labels)
    if content in V.CONTENTS:
        return V.content_parts(content, side=clip_side(labels))
    action, side, direction = _action(labels)
    if action is None:
        return dict(V.IDLE)
    moves, also = V.action_parts(action, side=side, direction=direction)
    return {p: moves.get(p) or also.get(p) or V.IDLE[p] for p in PARTS}


def driven_parts(labels):
    """{part: text} of the parts the clip's action drives (not those it moves on the side,
    like the arm swing of a walk)."""
    action, side, direction = _action(labels)
    return {} if action is None else V.action_parts(action, side=side, direction=direction)[0]


def primary_part(labels):
    """The part whose text is the clip's verb phrase: of the driven parts, the sided limb
    first, then legs, torso, head, trajectory. None when nothing moves."""
    moves = driven_parts(labels)
    side = _action(labels)[1]
    first = ("left", "right") if side in ("left", "both") else ("right", "left")
    order = [f"{s}_{limb}" for limb in ("arm", "leg") for s in first]
    for p in order + ["torso", "head", "trajectory"]:
        if p in moves:
            return p
    return None


def canonical_style(labels_or_style):
    """Canonical style name (vocabulary STYLES) of a label, or None for "normal"/unknown."""
    style = labels_or_style.get("style") if isinstance(labels_or_style, dict) else labels_or_style
    name = V.STYLE_OF_LABEL.get(style) if style else None
    return None if name in (None, "normal") else name


def style_of_label(label):
    """The canonical style name of a dataset style label ("old" -> "elderly", "normal" as it
    is); a label the vocabulary does not know, as it is."""
    return V.STYLE_OF_LABEL.get(label, label)


def _content(labels):
    if not isinstance(labels, dict) or not isinstance(labels.get("content"), str):
        raise MotionError(f"captions: labels need a 'content' string, got {labels!r}")
    return labels["content"]


def verb_phrases(labels):
    """Verb phrases of the clip's global sentences: the primary part's text, then the same with
    each one-word synonym the vocabulary gives for the action when the phrase names no body
    part ("walks forward" -> "strolls forward"; "waves the right hand" has no such variant)."""
    primary = primary_part(labels)
    if primary is None:
        return [V.IDLE["left_leg"]]        # "stands still": a clip where nothing moves
    vp = label_parts(labels)[primary]
    action, side, _ = _action(labels)
    out = [vp]
    verb, _, rest = vp.partition(" ")
    if not _names_body_part(action, primary, side):
        marked = getattr(V, "SYNONYM_STYLE", {})   # hook: synonyms that carry a style
        style = canonical_style(labels)
        for word, act in V.ACTION_SYNONYMS.items():
            if act != action or " " in word or third_person(word) == verb:
                continue
            if marked.get(word, style) == style:
                out.append(" ".join([third_person(word), rest]).strip())
    return list(dict.fromkeys(out))


def _names_body_part(action, part, side):
    """Whether the action's template for this part names a body part ("{the_hand}")."""
    moves = V.ACTIONS[action]["moves"]
    side = side or V.ACTIONS[action].get("side")
    return any("{the_" in t for role, t in moves.items() if part in V.role_parts(role, side))


def third_person(verb):
    """Base verb -> third person singular ("stroll" -> "strolls", "march" -> "marches")."""
    if verb == "go":
        return "goes"
    if verb.endswith(("s", "sh", "ch", "x", "z", "o")):
        return verb + "es"
    if len(verb) > 1 and verb.endswith("y") and verb[-2] not in "aeiou":
        return verb[:-1] + "ies"
    return verb + "s"


# ---- global sentences ----------------------------------------------------------------------
def article(word):
    return ("an " if word[:1] in "aeiou" else "a ") + word


def _fill(frame, vp, subject, noun, adj, adv, char):
    text = frame.format(s=subject, S=subject[:1].upper() + subject[1:], n=noun, vp=vp,
                        adj=adj, a_adj=article(adj) if adj else "", adv=adv, char=char,
                        Char=char[:1].upper() + char[1:])
    return " ".join(text.split())


def _style_words(style):
    """(adjectives, adverbs, characters) of a canonical style; every list non-empty (an empty
    one borrows from the others, so every frame can be filled)."""
    s = V.STYLES[style or "normal"]
    adj, adv, char = list(s["adjectives"]), list(s["adverbs"]), list(s["characters"])
    adv = adv or [f"in a {a} way" for a in adj]
    char = char or [f"like {article(a)} person" for a in adj]
    return adj, adv, char


def caption_templates(content, style=None, side=None):
    """Every frame filled once per verb phrase of a content in a style (the i-th sentence takes
    the i-th subject and style words, cycling): the fixed sentence list of that content x style.
    style: a dataset label or canonical name ("old" = "elderly"); side overrides the content's
    (a mirrored one-sided clip)."""
    labels = {"content": content, "style": style, "side": side}
    if _action(labels)[0] is None:
        raise MotionError(f"captions: unknown content {content!r}")
    if style is not None and style not in V.STYLE_OF_LABEL:
        raise MotionError(f"captions: unknown style {style!r}")
    name = canonical_style(labels)
    adj, adv, char = _style_words(name)
    vps = verb_phrases(labels)
    out = []
    for vp in vps:
        for i, frame in enumerate(NEUTRAL_FRAMES + STYLE_FRAMES):
            out.append(_fill(frame, vp, SUBJECTS[i % len(SUBJECTS)], NOUNS[i % len(NOUNS)],
                             adj[i % len(adj)], adv[i % len(adv)], char[i % len(char)]))
    return list(dict.fromkeys(out))


def all_captions(labels):
    """All fixed sentences of a clip (mirror included), for retrieval evaluation."""
    return caption_templates(_content(labels), labels.get("style"), side=clip_side(labels))


# ---- sampling ------------------------------------------------------------------------------
def sample_caption(labels, describe_result=None, rng=None):
    """One caption of a clip: {"text", "parts" (all seven, never empty), "style"} (style: the
    canonical style name, kept even when the sentence leaves it unsaid; None for a normal clip
    unless the sentence uses a normal-style word).

    describe_result: core.text.describe.describe(motion) of the clip (its "parts" are used), or
    None for labels only. rng: a numpy Generator (deterministic for a seeded one)."""
    if rng is None or not isinstance(rng, np.random.Generator):
        raise MotionError("captions: rng must be a numpy Generator (np.random.default_rng(seed))")
    base = label_parts(labels)
    described = _described_parts(describe_result)
    # Mirrored clips draw their random numbers in mirrored part order: the same seed then
    # captions a clip and its mirror as mirror images.
    order = [MIRROR_PART[p] for p in PARTS] if labels.get("mirrored") else list(PARTS)
    draws = {p: rng.random() for p in order}
    # The description is trusted for a part the labels leave idle only when it agrees with the
    # labels on every part the action drives (describe is least reliable on the clips whose
    # action it does not know: a punch must not become "waves both hands").
    trusted = bool(described) and all(_agrees(t, described.get(p, V.IDLE[p]))
                                      for p, t in driven_parts(labels).items())
    parts = {}
    for p in PARTS:
        label, desc = base[p], described.get(p, V.IDLE[p])
        if label != V.IDLE[p]:
            use = _agrees(label, desc) and draws[p] < P_DESCRIBED
        else:
            use = trusted and desc != V.IDLE[p] and draws[p] < P_DESCRIBED_EXTRA
        parts[p] = desc if use else label
    style = canonical_style(labels)
    vps = verb_phrases(labels)
    vp = vps[0] if rng.random() < P_CANONICAL_VP else vps[int(rng.integers(len(vps)))]
    detail = _detail(base, described, primary_part(labels))
    detailed = bool(detail) and rng.random() < P_DETAILED_GLOBAL
    if detailed:
        vp += detail
    if style is None:
        neutral = labels.get("style") not in V.STYLE_OF_LABEL or rng.random() >= P_NORMAL_WORDS
    else:
        neutral = rng.random() < P_NEUTRAL
    frames = NEUTRAL_FRAMES if neutral else STYLE_FRAMES
    if detailed:
        # "raises the left hand above the head quickly": no style adverb after the details
        frames = [f for f in frames if not f.rstrip(".").endswith("{adv}")]
    frame = frames[int(rng.integers(len(frames)))]
    adj, adv, char = _style_words(style)
    pick = lambda seq: seq[int(rng.integers(len(seq)))]  # noqa: E731
    text = _fill(frame, vp, pick(SUBJECTS), pick(NOUNS), pick(adj), pick(adv), pick(char))
    # A normal clip is "normal" where its caption says so ("walks casually"), as the decomposer
    # reads that text; otherwise no style, like a prompt that names none.
    return {"text": text, "parts": parts, "style": style or (None if neutral else "normal")}


_SIDE_WORDS = ("left", "right", "both")


def _agrees(label, desc):
    """A description agrees with a label's text when it starts with the same verb and names no
    side the label does not ("waves the right hand" ~ "waves the right hand above the head
    twice"; "moves forward turning left" ~ "moves forward about 3 metres, turning left ...")."""
    lw, dw = label.split(), desc.split()
    sides = lambda words: {w.strip(",.") for w in words} & set(_SIDE_WORDS)  # noqa: E731
    return bool(dw) and lw[0] == dw[0] and sides(dw) <= sides(lw)


def _detail(base, described, primary):
    """What the description adds to the label's phrase of the primary part, else of the
    trajectory (" at head height twice", " about 3 metres, turning left 90 degrees")."""
    for p in (primary, "trajectory"):
        if p is None:
            continue
        d = described.get(p, "")
        if len(d) > len(base[p]) and d.startswith(base[p]) and base[p] != V.IDLE[p]:
            return d[len(base[p]):]
    return ""


def _described_parts(describe_result):
    if describe_result is None:
        return {}
    try:
        parts = describe_result["parts"]
        return {p: parts[p] for p in PARTS if isinstance(parts[p], str) and parts[p].strip()}
    except (KeyError, TypeError):
        raise MotionError("captions: describe_result needs 'parts' with all seven part texts "
                          "(core.text.describe.describe)") from None
