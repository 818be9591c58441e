"""The caption vocabulary: the ONE place for the words that describe motion, per body part.

Training captions (core.text.captions) and the decomposer (core.text.decompose) both build their
per-part texts from these tables, so what the decomposer says at run time is the kind of phrase
the model was trained on. Names below are stable; add entries, do not rename.

Tables
- ``IDLE[part]``: the text of a part that does nothing (never empty).
- ``ACTIONS[action]``: canonical action -> how it moves the body:
    ``"moves"``  {role: template}  parts the action drives (they win over other texts);
    ``"also"``   {role: template}  parts it moves as a side effect (arm swing while walking,
                 the support leg of a kick); they only fill parts nothing else drives;
    ``"side"``   default side for a sided action ("right", "left", "both") or None;
    ``"limb"``   the sided role the side applies to ("arm" or "leg");
    ``"direction"`` default direction text ("forward", "") for ``{direction}``;
    ``"weight"`` relative duration (1.0 is about two seconds).
  Roles: ``arm``/``leg`` (the sided limb, both limbs for side "both"), ``other_arm``/``other_leg``
  (the opposite limb; nothing for "both"), ``arms``/``legs`` (both), ``head``, ``torso``,
  ``trajectory``. Template fields: ``{the_hand} {the_arm} {the_leg} {the_foot}`` ("the left
  hand", "both hands"), ``{side}`` ("left"), ``{direction}``, ``{steps}``.
- ``ACTION_SYNONYMS[word or phrase] = action``: surface forms (base form; the decomposer handles
  -s/-ed/-ing) -> canonical action ("stroll" -> "walk", "wave hello" -> "wave").
- ``CONTENTS[content] = (action, options)``: every dataset content as an action with options
  (``side``, ``direction``, ``variant`` text). ``content_parts(content)`` -> all seven part texts.
  ``CONTENT_MIRROR[content]``: the content of the mirrored clip (left <-> right).
- ``STYLES[name] = {"adjectives", "adverbs", "characters"}``: canonical style -> its words.
  ``STYLE_OF_LABEL[dataset style label] = name`` merges equivalent labels of the two datasets
  (old/elderly -> "elderly", tired/exhausted -> "tired", masculinity/masculine -> "masculine").
  childish (a child) and youthful (a young adult) stay apart: they move differently.
- ``SYNONYM_STYLE[verb] = style``: style-laden synonyms ("strut" -> proud, "trudge" -> tired);
  ``STYLE_SUBJECTS[noun] = style``: the style of who moves ("a child" -> childish).
- ``PATHS[preposition] = bool``: path words ("across the room"); True: also marks a clause
  with an unknown verb as locomotion. ``HAULS``: object actions that walk along a path.
- ``DIRECTIONS[word or phrase] = direction text``; ``TURNS`` likewise for turning;
  ``NUMBERS[word] = int``; ``REPEATS[word] = count``.
- ``BODY_NOUNS[word] = role`` ("hand" -> "arm", "foot" -> "leg", "head" -> "head").
- ``ARM_DIRECTIONS`` / ``HAND_PLACES``: where arms point and hands rest ("out to the sides",
  "in the pockets"), for raise/stretch and the held poses (``hold_arms``, ``hands_at``).
- ``MANNER``: degree/speed words kept in part texts ("slightly", "quickly").
- ``SWING``: the arms' text while the legs walk.
- Grammar (the words the decomposer reads around actions): ``LOCOMOTION_ACTIONS``,
  ``GROUND_SPEEDS``, ``SIDE_WORDS``, ``SUBJECT_WORDS``, ``STATE_WORDS``, ``MARKERS``, ... (the
  section at the end of the tables).

Functions: ``action_parts(action, side, direction, limb, steps) -> (moves, also)``,
``content_parts(content, side=None) -> {part: text}``, ``role_parts(role, side)``,
``render(template, side, direction, steps)``, ``side_noun(side, noun)``, ``mirror_side(side)``,
``style_words(name)``.
"""
from ..skeleton import PARTS

IDLE = {
    "head": "looks ahead",
    "torso": "stays upright",
    "left_arm": "hangs relaxed at the side",
    "right_arm": "hangs relaxed at the side",
    "left_leg": "stands still",
    "right_leg": "stands still",
    "trajectory": "stays in place",
}

# A part's text for each side when a sided noun is rendered.
_NOUN_PLURAL = {"hand": "hands", "arm": "arms", "leg": "legs", "foot": "feet", "fist": "fists"}
SIDED_NOUNS = tuple(_NOUN_PLURAL)

ACTIONS = {
    # locomotion: legs + trajectory, arms swing unless something else drives them
    "walk": {"moves": {"legs": "walks {direction}", "trajectory": "moves {direction}"},
             "also": {"arms": "swings naturally"}, "direction": "forward", "weight": 2.0},
    "run": {"moves": {"legs": "runs {direction}", "trajectory": "moves {direction} quickly"},
            "also": {"arms": "swings back and forth"}, "direction": "forward", "weight": 1.5},
    "dash": {"moves": {"legs": "sprints {direction}", "trajectory": "moves {direction} fast"},
             "also": {"arms": "pumps hard"}, "direction": "forward", "weight": 1.0},
    "step": {"moves": {"legs": "takes {steps} {direction}", "trajectory": "moves {direction}"},
             "direction": "forward", "weight": 1.5},
    "jump": {"moves": {"legs": "jumps {direction}", "trajectory": "jumps {direction}"},
             "also": {"arms": "swings up"}, "direction": "up", "weight": 1.0},
    "hop": {"moves": {"leg": "hops on {the_leg}", "trajectory": "hops {direction}"},
            "also": {"other_leg": "stays lifted", "arms": "swings for balance"},
            "side": "right", "limb": "leg", "direction": "", "weight": 1.0},
    "turn": {"moves": {"trajectory": "turns {direction}", "legs": "steps while turning"},
             "direction": "around", "weight": 1.0},
    "spin": {"moves": {"trajectory": "spins around", "legs": "steps around in place"},
             "also": {"arms": "swings out"}, "weight": 1.0},
    "dance": {"moves": {"head": "moves to the rhythm", "torso": "sways to the music",
                        "arms": "dances", "legs": "dances", "trajectory": "moves around"},
              "weight": 3.0},
    # legs and pelvis height
    "squat": {"moves": {"legs": "squats down", "trajectory": "lowers the body"},
              "also": {"torso": "leans forward"}, "weight": 1.0},
    "stand_up": {"moves": {"legs": "stands back up", "trajectory": "rises up"}, "weight": 1.0},
    "sit": {"moves": {"legs": "sits down", "trajectory": "lowers the body"},
            "also": {"torso": "leans back"}, "weight": 1.5},
    "kneel": {"moves": {"legs": "kneels down", "trajectory": "lowers the body"}, "weight": 1.5},
    "kick": {"moves": {"leg": "kicks with {the_leg}"},
             "also": {"other_leg": "supports the body", "arms": "swings for balance"},
             "side": "right", "limb": "leg", "weight": 1.0},
    "stand": {"moves": {}, "weight": 1.0},
    "bend_knees": {"moves": {"legs": "bends the knees", "trajectory": "lowers the body slightly"},
                   "weight": 1.0},
    "move_limb": {"moves": {"arm": "moves {the_arm} {direction}",
                            "leg": "moves {the_leg} {direction}"},
                  "side": "right", "limb": "arm", "direction": "", "weight": 1.0},
    # torso and head
    "bow": {"moves": {"torso": "bows forward", "head": "bows the head"}, "weight": 1.0},
    "bend": {"moves": {"torso": "bends down {direction}"}, "direction": "", "weight": 1.0},
    "lean": {"moves": {"torso": "leans {direction}"}, "direction": "forward", "weight": 1.0},
    "twist": {"moves": {"torso": "twists {direction}"}, "direction": "", "weight": 1.0},
    "nod": {"moves": {"head": "nods"}, "weight": 0.5},
    "tilt_head": {"moves": {"head": "tilts the head {direction}"}, "direction": "to the side",
                  "weight": 1.0},
    "shake_head": {"moves": {"head": "shakes the head"}, "weight": 0.5},
    "look": {"moves": {"head": "looks {direction}"}, "direction": "around", "weight": 1.0},
    # arms
    "wave": {"moves": {"arm": "waves {the_hand}"}, "side": "right", "limb": "arm",
             "weight": 1.0},
    "bye": {"moves": {"arm": "waves goodbye with {the_hand}"}, "side": "right", "limb": "arm",
            "weight": 1.0},
    "raise": {"moves": {"arm": "raises {the_hand} {direction}",
                        "leg": "raises {the_leg} {direction}"},
              "also": {"other_leg": "supports the body"},
              "side": "right", "limb": "arm", "direction": "", "weight": 1.0},
    "lower": {"moves": {"arm": "lowers {the_hand}", "leg": "lowers {the_leg}"},
              "side": "right", "limb": "arm", "weight": 0.5},
    "punch": {"moves": {"arm": "punches forward with {the_hand}"},
              "also": {"torso": "twists with the punch"},
              "side": "right", "limb": "arm", "weight": 0.5},
    "slash": {"moves": {"arm": "slashes with {the_arm}"}, "also": {"torso": "twists"},
              "side": "right", "limb": "arm", "weight": 1.0},
    "point": {"moves": {"arm": "points {direction} with {the_hand}"}, "side": "right",
              "limb": "arm", "direction": "forward", "weight": 1.0},
    "guide": {"moves": {"arm": "gestures the way with {the_hand}"}, "also": {"torso": "turns"
              " slightly"}, "side": "right", "limb": "arm", "weight": 1.0},
    "beckon": {"moves": {"arm": "beckons with {the_hand}"}, "side": "right", "limb": "arm",
               "weight": 1.0},
    "call": {"moves": {"arm": "raises {the_hand} to the mouth to call out",
                       "head": "calls out"}, "side": "right", "limb": "arm", "weight": 1.0},
    "respond": {"moves": {"head": "nods in response", "arm": "gestures with {the_hand}"},
                "side": "right", "limb": "arm", "weight": 1.0},
    "clap": {"moves": {"arms": "claps the hands"}, "weight": 1.0},
    "throw": {"moves": {"arm": "throws with {the_arm}"}, "also": {"torso": "twists"},
              "side": "right", "limb": "arm", "weight": 1.0},
    "catch": {"moves": {"arm": "catches with {the_hand}"}, "side": "both", "limb": "arm",
              "weight": 1.0},
    "reach": {"moves": {"arm": "reaches {direction} with {the_hand}"}, "side": "right",
              "limb": "arm", "direction": "forward", "weight": 1.0},
    "pick_up": {"moves": {"arm": "picks something up with {the_hand}"},
                "also": {"torso": "bends down"}, "side": "right", "limb": "arm",
                "weight": 1.0},
    "stretch": {"moves": {"arm": "stretches {the_arm} {direction}"}, "side": "both",
                "limb": "arm", "direction": "up", "weight": 1.5},
    "shrug": {"moves": {"arms": "shrugs the shoulders"}, "weight": 0.5},
    "cross_arms": {"moves": {"arms": "crosses the arms"}, "weight": 1.0},
    "hold_raised": {"moves": {"arm": "holds {the_hand} raised"}, "side": "both", "limb": "arm",
                    "weight": 1.0},
    "hold_out": {"moves": {"arm": "holds {the_arm} stretched out in front"}, "side": "both",
                 "limb": "arm", "weight": 1.0},
    # held arm poses the datasets do not have: the user's direction or place is the text
    # ("holds both arms out to the sides", "keeps both hands in the pockets")
    "hold_arms": {"moves": {"arm": "holds {the_arm} {direction}"}, "side": "both",
                  "limb": "arm", "direction": "out", "weight": 1.0},
    "hands_at": {"moves": {"arm": "keeps {the_hand} {direction}"}, "side": "both",
                 "limb": "arm", "direction": "in the pockets", "weight": 1.0},
    # handling an object; with a path ("carries it forward") the legs walk too (the decomposer
    # adds the walk, see HAULS)
    "carry": {"moves": {"arm": "holds something in front with {the_hand}"}, "side": "both",
              "limb": "arm", "weight": 1.0},
    "push": {"moves": {"arm": "pushes forward with {the_hand}"},
             "also": {"torso": "leans forward"}, "side": "both", "limb": "arm", "weight": 1.0},
    "pull": {"moves": {"arm": "pulls back with {the_hand}"}, "also": {"torso": "leans back"},
             "side": "both", "limb": "arm", "weight": 1.0},
    "drag": {"moves": {"arm": "drags something behind with {the_hand}"},
             "also": {"torso": "leans forward"}, "side": "both", "limb": "arm", "weight": 1.0},
}

# Surface forms -> canonical action. Base forms; multi-word phrases are matched first.
ACTION_SYNONYMS = {
    "walk": "walk", "stroll": "walk", "amble": "walk", "saunter": "walk", "march": "walk",
    "stride": "walk", "wander": "walk", "trudge": "walk", "shuffle": "walk",
    "stagger": "walk", "limp": "walk", "tiptoe": "walk", "sneak": "walk", "strut": "walk",
    "go": "walk", "move": "walk", "proceed": "walk", "come": "walk", "resume walking": "walk",
    "stroll around": "walk", "walk around": "walk",
    "swagger": "walk", "hobble": "walk", "plod": "walk", "totter": "walk", "lumber": "walk",
    "sashay": "walk", "waddle": "walk",
    "drag oneself": "walk", "drag himself": "walk", "drag herself": "walk",
    "drag themselves": "walk", "drag itself": "walk",
    "back away": "walk", "back off": "walk", "back up": "step",
    "run": "run", "jog": "run", "trot": "run", "sprint": "dash", "dash": "dash",
    "rush": "dash", "race": "dash", "bolt": "dash",
    "step": "step", "take a step": "step", "take steps": "step", "take a few steps": "step",
    "sidestep": "step",
    "jump": "jump", "leap": "jump", "hop": "hop", "bounce": "jump", "skip": "jump",
    "turn": "turn", "turn around": "turn", "rotate": "turn", "pivot": "turn",
    "veer": "turn", "swerve": "turn", "curve": "turn",
    "spin": "spin", "twirl": "spin", "whirl": "spin",
    "dance": "dance", "groove": "dance", "boogie": "dance",
    "squat": "squat", "squat down": "squat", "crouch": "squat", "crouch down": "squat",
    "duck": "squat", "stoop": "squat",
    "stand up": "stand_up", "stand back up": "stand_up", "get up": "stand_up",
    "rise": "stand_up", "straighten up": "stand_up",
    "sit": "sit", "sit down": "sit", "kneel": "kneel", "kneel down": "kneel",
    "kick": "kick", "stomp": "kick", "stamp": "kick",
    "stand": "stand", "stand still": "stand", "stay": "stand", "wait": "stand",
    "stop": "stand", "pause": "stand", "idle": "stand", "remain": "stand",
    "bow": "bow", "bow down": "bow", "curtsy": "bow",
    "bend": "bend", "bend down": "bend", "bend over": "bend", "lean": "lean",
    "tilt": "lean", "twist": "twist",
    "nod": "nod", "shake head": "shake_head", "shake his head": "shake_head",
    "shake her head": "shake_head", "shake their head": "shake_head",
    "shake the head": "shake_head", "look": "look", "look around": "look", "glance": "look",
    "gaze": "look", "peer": "look",
    "wave": "wave", "greet": "wave", "wave hello": "wave", "say hello": "wave",
    "say hi": "wave", "salute": "wave",
    "wave goodbye": "bye", "say goodbye": "bye", "bid farewell": "bye", "wave bye": "bye",
    "raise": "raise", "lift": "raise", "put up": "raise", "hold up": "raise",
    "raise up": "raise", "lift up": "raise", "reach up": "raise", "throw up": "raise",
    "lower": "lower", "drop": "lower", "put down": "lower",
    "punch": "punch", "jab": "punch", "hit": "punch", "strike": "punch",
    "slash": "slash", "swing a sword": "slash", "chop": "slash", "cut": "slash",
    "point": "point", "gesture": "guide", "guide": "guide", "show the way": "guide",
    "direct": "guide", "beckon": "beckon", "call": "call", "shout": "call", "yell": "call",
    "respond": "respond", "answer": "respond", "reply": "respond", "acknowledge": "respond",
    "clap": "clap", "applaud": "clap", "throw": "throw", "toss": "throw", "catch": "catch",
    "reach": "reach", "reach out": "reach", "grab": "reach",
    "pick up": "pick_up", "pick something up": "pick_up", "pick it up": "pick_up",
    "scoop up": "pick_up",
    "carry": "carry", "lug": "carry", "push": "push", "shove": "push", "pull": "pull",
    "tug": "pull", "haul": "pull", "drag": "drag",
    "stretch": "stretch", "shrug": "shrug", "cross arms": "cross_arms",
    "cross his arms": "cross_arms", "cross her arms": "cross_arms", "fold arms": "cross_arms",
}

# Verbs the decomposer reads that captions never write (ACTION_SYNONYMS' single words are
# both: a verb added there is a caption's word for that action in training and in the bench).
READ_ACTION_SYNONYMS = {"retreat": "walk", "strafe": "step", "side step": "step",
                        "flap": "wave", "arc": "turn", "backpedal": "walk"}

# Dataset contents (Bandai Namco datasets 1 and 2) as canonical actions with options. Sides
# were checked on the retarget clips (wrist travel and height): bye and guide use the right
# hand, respond the left, byebye, call, punch and slash both; kick is a right-leg kick.
# The one list of contents: its order is the evaluators' content head (core.activity reads it;
# tests/test_activity.py fails if the two drift); add new contents at the end.
CONTENTS = {
    "walk": ("walk", {}),
    "run": ("run", {}),
    "dash": ("dash", {}),
    "walk-back": ("walk", {"direction": "backward"}),
    "walk-left": ("walk", {"direction": "to the left"}),
    "walk-right": ("walk", {"direction": "to the right"}),
    "walk-turn-left": ("walk", {"direction": "forward turning left"}),
    "walk-turn-right": ("walk", {"direction": "forward turning right"}),
    "bow": ("bow", {}),
    "bye": ("bye", {"side": "right"}),
    "byebye": ("bye", {"side": "both"}),
    "guide": ("guide", {"side": "right"}),
    "respond": ("respond", {"side": "left"}),
    "call": ("call", {"side": "both"}),
    "punch": ("punch", {"side": "both"}),
    "kick": ("kick", {"side": "right"}),
    "slash": ("slash", {"side": "both"}),
    "dance-long": ("dance", {}),
    "dance-short": ("dance", {}),
    "wave-both-hands": ("wave", {"side": "both"}),
    "wave-left-hand": ("wave", {"side": "left"}),
    "wave-right-hand": ("wave", {"side": "right"}),
    "raise-up-both-hands": ("raise", {"side": "both"}),
    "raise-up-left-hand": ("raise", {"side": "left"}),
    "raise-up-right-hand": ("raise", {"side": "right"}),
}


def mirror_side(side):
    """"left" <-> "right"; "both" and None stay."""
    return {"left": "right", "right": "left"}.get(side, side)


def mirror_content(label):
    """The content label of the mirrored motion: its left/right words swap (walk-left <->
    walk-right, wave-left-hand <-> wave-right-hand); a label without them maps to itself. Any
    dataset's labels, "-" or "_" separated."""
    sep = "_" if "_" in label and "-" not in label else "-"
    return sep.join(mirror_side(w) for w in label.replace("_", "-").split("-"))


# The content of the mirrored clip. One-sided contents without a side in their name (punch,
# kick, slash, guide, bye, call, respond: right side) keep their name; their mirror is
# content_parts(content, side=mirror_side(...)).
CONTENT_MIRROR = {c: mirror_content(c) for c in CONTENTS}

STYLES = {
    "normal": {"adjectives": ("normal", "ordinary", "regular", "neutral", "casual"),
               "adverbs": ("normally", "casually", "calmly"),
               "characters": ("like an ordinary person",)},
    "happy": {"adjectives": ("happy", "cheerful", "joyful", "glad", "delighted", "elated",
                             "jolly", "merry"),
              "adverbs": ("happily", "cheerfully", "joyfully", "gleefully", "merrily"),
              "characters": ("with joy", "in a good mood")},
    "sad": {"adjectives": ("sad", "unhappy", "sorrowful", "depressed", "gloomy", "dejected",
                           "miserable", "melancholy", "downcast", "heartbroken"),
            "adverbs": ("sadly", "sorrowfully", "gloomily", "dejectedly", "miserably"),
            "characters": ("in sorrow", "with a heavy heart")},
    "angry": {"adjectives": ("angry", "furious", "mad", "irritated", "annoyed", "enraged",
                             "irate", "aggressive"),
              "adverbs": ("angrily", "furiously", "aggressively", "irritably"),
              "characters": ("in anger", "in a rage")},
    "proud": {"adjectives": ("proud", "confident", "arrogant", "haughty", "self-assured",
                             "boastful"),
              "adverbs": ("proudly", "confidently", "arrogantly", "haughtily"),
              "characters": ("with pride", "with the chest out", "like a champion")},
    "not-confident": {"adjectives": ("shy", "timid", "unconfident", "insecure", "nervous",
                                     "hesitant", "not confident", "unsure", "anxious"),
                      "adverbs": ("shyly", "timidly", "nervously", "hesitantly",
                                  "anxiously", "insecurely"),
                      "characters": ("without confidence", "like a shy person")},
    "masculine": {"adjectives": ("masculine", "manly", "macho", "tough", "burly"),
                  "adverbs": ("manfully",),
                  "characters": ("like a tough guy", "in a masculine way", "like a macho man")},
    "feminine": {"adjectives": ("feminine", "girly", "ladylike", "graceful", "dainty",
                                "elegant"),
                 "adverbs": ("gracefully", "elegantly", "daintily"),
                 "characters": ("in a feminine way", "like a lady")},
    "childish": {"adjectives": ("childish", "childlike", "playful", "kiddish", "immature"),
                 "adverbs": ("childishly", "playfully"),
                 "characters": ("like a child", "like a kid", "like a little child",
                                "like a toddler")},
    "youthful": {"adjectives": ("youthful", "young", "sprightly", "spry"),
                 "adverbs": ("youthfully", "sprightly"),
                 "characters": ("like a young person", "like a teenager",
                                "like a young man", "like a young woman")},
    "elderly": {"adjectives": ("elderly", "old", "aged", "frail", "senior", "ancient"),
                "adverbs": ("frailly", "feebly"),
                "characters": ("like an old man", "like an old woman", "like an old person",
                               "like an elderly person", "like a grandpa", "like a grandma",
                               "like a grandfather", "like a grandmother")},
    "tired": {"adjectives": ("tired", "exhausted", "weary", "fatigued", "sleepy", "worn out",
                             "drained", "sluggish", "lethargic"),
              "adverbs": ("tiredly", "wearily", "sleepily", "sluggishly", "lethargically"),
              "characters": ("out of breath", "with no energy", "like a tired person")},
    "active": {"adjectives": ("active", "energetic", "lively", "vigorous", "dynamic",
                              "spirited", "peppy", "enthusiastic"),
               "adverbs": ("actively", "energetically", "vigorously",
                           "enthusiastically", "dynamically"),
               "characters": ("with energy", "full of energy")},
    "musical": {"adjectives": ("musical", "rhythmic", "theatrical"),
                "adverbs": ("musically", "rhythmically", "theatrically"),
                "characters": ("to the beat", "like a musical actor", "like in a musical",
                               "to the music")},
    "giant": {"adjectives": ("giant", "gigantic", "huge", "lumbering", "hulking"),
              "adverbs": ("ponderously", "heavily"),
              "characters": ("like a giant", "like a huge monster", "like a big heavy giant")},
    "chimpira": {"adjectives": ("thuggish", "swaggering", "delinquent", "cocky", "rowdy"),
                 "adverbs": ("cockily", "swaggeringly"),
                 "characters": ("like a thug", "like a punk", "like a gangster",
                                "like a delinquent", "like a hoodlum", "with a swagger")},
}

# Style words the decomposer reads that captions never write (STYLES' words are both: a word
# added there changes the training and bench captions).
READ_STYLE_WORDS = {"musical": ("in rhythm", "to the rhythm", "to a song", "like dancing",
                                "as if dancing")}

# A style a user may ask for that names none: the text's own style, or where the text says
# none, any style the data has for what it does (core.generate.memory; "normal" otherwise).
ANY_STYLE = "any"

# Dataset style labels -> canonical style.
STYLE_OF_LABEL = {name: name for name in STYLES}
STYLE_OF_LABEL.update({"old": "elderly", "exhausted": "tired", "masculinity": "masculine"})

# Verbs that carry a style (base forms, keys of ACTION_SYNONYMS): the decomposer uses it when
# the text names no style word and no styled subject; training captions use such a synonym only
# for clips of that style. Sneak/tiptoe/limp carry none (careful or hurt is not a dataset style).
SYNONYM_STYLE = {
    "strut": "proud", "swagger": "chimpira", "trudge": "tired", "stagger": "tired",
    "plod": "tired", "drag oneself": "tired", "drag himself": "tired", "drag herself": "tired",
    "drag themselves": "tired", "drag itself": "tired", "shuffle": "elderly",
    "hobble": "elderly", "totter": "elderly", "skip": "happy", "stomp": "angry",
    "stamp": "angry", "lumber": "giant", "sashay": "feminine", "waddle": "childish",
}

# Who moves -> style, when the SUBJECT is such a person ("a child hops": childish; "picks up a
# child" is not). Plain man/woman/boy/girl/lady carry no style; adjectives ("old", "young")
# are STYLES words already.
STYLE_SUBJECTS = {
    "child": "childish", "children": "childish", "kid": "childish", "kids": "childish",
    "toddler": "childish", "little girl": "childish", "little boy": "childish",
    "baby": "childish", "little kid": "childish", "small child": "childish",
    "grandpa": "elderly", "grandma": "elderly", "grandfather": "elderly",
    "grandmother": "elderly", "granny": "elderly", "grandad": "elderly",
    "granddad": "elderly", "pensioner": "elderly", "senior citizen": "elderly",
    "teenager": "youthful", "teen": "youthful", "teenage boy": "youthful",
    "teenage girl": "youthful", "adolescent": "youthful", "youngster": "youthful",
    "youth": "youthful",
    "thug": "chimpira", "punk": "chimpira", "gangster": "chimpira", "hoodlum": "chimpira",
    "delinquent": "chimpira", "ogre": "giant", "troll": "giant", "monster": "giant",
    "heavy man": "giant", "heavy woman": "giant", "heavy person": "giant", "heavy guy": "giant",
    "heavyset man": "giant", "heavyset woman": "giant", "hulk": "giant",
    "ballerina": "feminine", "cheerleader": "active", "athlete": "active",
}

# Direction words -> the direction text used in templates (longest phrases matched first).
DIRECTIONS = {
    "forward": "forward", "forwards": "forward", "ahead": "forward", "straight": "forward",
    "straight ahead": "forward", "onward": "forward",
    "backward": "backward", "backwards": "backward", "back": "backward",
    "in reverse": "backward", "in reverse direction": "backward",
    "to the left": "to the left", "leftward": "to the left", "leftwards": "to the left",
    "left": "to the left", "to his left": "to the left", "to her left": "to the left",
    "to their left": "to the left",
    "to the right": "to the right", "rightward": "to the right", "rightwards": "to the right",
    "right": "to the right", "to his right": "to the right", "to her right": "to the right",
    "to their right": "to the right",
    "sideways": "sideways", "to the side": "sideways",
    "in a circle": "in a circle", "in circles": "in a circle", "around in a circle":
    "in a circle", "in a loop": "in a circle", "clockwise": "in a circle clockwise",
    "counterclockwise": "in a circle counterclockwise",
    "anticlockwise": "in a circle counterclockwise", "diagonally": "diagonally",
    "back and forth": "back and forth", "up and down": "up and down",
    "around": "around", "up": "up", "upward": "up", "upwards": "up", "down": "down",
    "downward": "down", "in place": "in place", "on the spot": "in place",
    "away": "away",
}

# Turning: words after "turn" -> turn text.
TURNS = {"left": "left", "to the left": "left", "right": "right", "to the right": "right",
         "toward the left": "left", "toward the right": "right", "towards the left": "left",
         "towards the right": "right", "to his left": "left", "to his right": "right",
         "to her left": "left", "to her right": "right", "around": "around", "back": "around"}

NUMBERS = {"a": 1, "an": 1, "one": 1, "two": 2, "three": 3, "four": 4, "five": 5, "six": 6,
           "seven": 7, "eight": 8, "nine": 9, "ten": 10, "eleven": 11, "twelve": 12,
           "a couple of": 2, "a few": 3, "several": 4, "some": 3, "many": 6, "a dozen": 12,
           "thirteen": 13, "fourteen": 14, "fifteen": 15, "sixteen": 16, "seventeen": 17,
           "eighteen": 18, "nineteen": 19, "twenty": 20, "thirty": 30, "forty": 40,
           "fifty": 50, "hundred": 100, "a hundred": 100, "half a": 0.5, "a single": 1}

# Path prepositions: "across the room", "toward the door" make a walk, run or haul travel
# (forward: the place is not seen; TRAVELS); those marked True also make a clause with an
# unknown verb locomotion ("a zombie shambles across the room" walks), "to"/"up"/"down" do
# not ("talks to the crowd").
PATHS = {"across": True, "toward": True, "towards": True, "into": True, "through": True,
         "along": True, "around": True, "round": True, "past": True, "away from": True,
         "out of": True, "to": False, "up": False, "down": False, "onto": False,
         "over": False, "up to": False, "back to": False, "over to": False}
# Paths that end at a goal ("walks up to the table"): an "and" after such a walk starts the
# next period ("... and bows": the bow comes after the arrival).
DESTINATIONS = ("to", "toward", "towards", "up to", "over to", "back to", "into", "onto")
# Verbs whose object is the goal ("approaches the table": walks up to the table); they walk
# and arrive. Not ACTION_SYNONYMS: captions would say "approaches forward" for every walk.
APPROACH_VERBS = {"approach": "up to"}
# A person as a path's goal ("comes over to me").
PATH_PERSONS = {"me", "him", "her", "them", "us", "you"}

# Object verbs that walk when given a path ("carries it forward": walks, arms keep the box).
HAULS = ("carry", "push", "pull", "drag")

# Repetition words -> count ("again" repeats the previous action).
REPEATS = {"once": 1, "twice": 2, "thrice": 3, "two times": 2, "three times": 3,
           "four times": 4, "five times": 5, "several times": 3, "a few times": 3,
           "repeatedly": 3, "over and over": 3, "a couple of times": 2}

# Manner and degree words kept in a part's text where the prompt puts them ("slightly bends
# down"); style adverbs are not here (they are STYLES).
MANNER = ("slightly", "a little", "a bit", "quickly", "fast", "slowly", "rapidly", "gently",
          "high", "deeply", "briefly", "wildly", "hard", "softly", "lightly", "carefully",
          "steadily", "widely", "gradually", "suddenly", "smoothly", "quietly", "far", "low",
          "back and forth", "up and down", "step by step")
# The data runs only forward (no run-back or sideways run clips): said another way, a run is
# that way's walk (parser).
FORWARD_ONLY_GAITS = ("run", "dash")
# Gait verbs that say their way: "retreats" backs away, "strafes" and "sidesteps" go sideways.
VERB_DIRECTIONS = {"retreat": "backward", "backpedal": "backward", "sidestep": "sideways",
                   "side step": "sideways",
                   "strafe": "sideways"}

# Body nouns -> role (the limb an action applies to).
BODY_NOUNS = {
    "hand": "arm", "hands": "arm", "arm": "arm", "arms": "arm", "fist": "arm",
    "fists": "arm", "palm": "arm", "palms": "arm", "elbow": "arm", "elbows": "arm",
    "wrist": "arm", "wrists": "arm", "finger": "arm", "fingers": "arm", "shoulder": "arm",
    "shoulders": "arm", "handed": "arm",        # "a left-handed wave" (hyphens are spaces)
    "leg": "leg", "legs": "leg", "foot": "leg", "feet": "leg", "knee": "leg", "knees": "leg",
    "ankle": "leg", "ankles": "leg", "toe": "leg", "toes": "leg", "heel": "leg",
    "head": "head", "heads": "head", "neck": "head", "face": "head",
    "torso": "torso", "body": "torso", "upper body": "torso",
    "waist": "torso", "chest": "torso", "hips": "torso", "hip": "torso", "trunk": "torso",
    "spine": "torso",
}

# Arm texts while the legs walk/run (captions: arms of locomotion clips).
SWING = ACTIONS["walk"]["also"]["arms"]

# ---- grammar: the words the decomposer (core.text.parser) reads around the actions --------

# Actions that move the body over the ground; a distance or a step count sets their duration
# at these ground speeds (m/s; weight 1 is about two seconds).
LOCOMOTION_ACTIONS = ("walk", "run", "dash", "step", "jump", "hop")
GROUND_SPEEDS = {"walk": 1.3, "step": 1.0, "run": 3.0, "dash": 5.0, "jump": 2.0, "hop": 1.5}
# Actions whose direction may be a path phrase ("walks to the door", "points at the car").
PATH_ACTIONS = LOCOMOTION_ACTIONS + ("carry", "push", "pull", "drag", "point", "reach", "look")
# ... and those a path phrase sends forward ("jumps into the air" stays up, "looks over his
# shoulder" and "points down the road" are no travel)
TRAVELS = ("walk", "run", "dash", "step", "carry", "push", "pull", "drag")
# Verbs that walk when they have a direction ("stomps toward the door"; "stomps his foot" kicks).
WALK_WHEN_DIRECTED = {"stomp", "stamp"}
# Nouns that read as travelling before a path ("heads towards the exit").
TRAVEL_NOUNS = {"heads", "headed", "heading"}
# Generic motion verbs whose object decides the action ("moves his arm", "moves the head").
GENERIC_MOTION_VERBS = ("move", "go", "come")
GENERIC_MOTION_OF = {"head": "look", "torso": "lean"}        # ... arms and legs: move_limb
# (action, direction) an action becomes when its object is the head ("bows his head": nod).
HEAD_ACTIONS = {"turn": ("look", None), "raise": ("look", "up"), "lift": ("look", "up"),
                "lean": ("tilt_head", None),
                "lower": ("nod", None), "bow": ("nod", None), "move": ("look", None),
                "shake_head": ("shake_head", None)}

SIDE_WORDS = {"left": "left", "right": "right", "both": "both", "two": "both", "each": "both"}
# Words before a body noun that name whose it is ("his left hand", "one of the arms").
OWNER_WORDS = {"his", "her", "their", "the", "its", "my", "your", "own", "of", "and", "one"}
# Plural limb nouns: both sides when no side word is said ("raises the hands").
PLURAL_LIMB_NOUNS = ("hands", "arms", "legs", "feet", "fists", "knees", "palms", "elbows",
                     "wrists", "shoulders")
# Who moves and filler: words that carry no action or content of their own.
SUBJECT_WORDS = {"a", "an", "the", "this", "that", "one", "person", "man", "woman", "guy",
                 "girl", "boy", "child", "kid", "figure", "character", "human", "someone",
                 "somebody", "people", "lady", "gentleman", "individual", "he", "she", "they",
                 "it", "his", "her", "their", "its", "is", "are", "was", "who", "and", "then",
                 "slowly", "also", "first", "actor", "dancer", "player", "someone's", "body",
                 "stands", "standing", "up", "there", "while", "as", "of", "in", "with", "to"}
DETERMINERS = {"a", "an", "the", "this", "that", "his", "her", "their", "its", "my", "your",
               "our", "some", "one"}
# Words that end a noun phrase after a path preposition ("across the room with ...").
NOUN_PHRASE_STOPS = {"with", "without", "for", "again", "once", "twice", "thrice", "times",
                     "while", "whilst", "as", "and", "but", "or", "then", "before", "after",
                     "at", "in", "on", "from", "into", "toward", "towards", "by", "like", "to",
                     "until", "so", "not", "forward", "forwards", "backward", "backwards",
                     "sideways", "carefully", "holding", "carrying", "it", "them", "him",
                     "himself", "herself", "themselves"}
# Words that refer back to the previous period ("lowers it", "waves again").
BACK_REFERENCES = {"it", "them", "again"}
# A clause without a known verb repeats the previous period only when it says so: "again",
# "does it again", "repeats it", "does the same" (not "opens it" after a walk).
REPEAT_VERBS = {"repeat", "repeats", "repeated", "repeating"}
DO_VERBS = {"do", "does", "did", "doing"}
REPEAT_OBJECTS = {"it", "that", "this", "same", "so"}
# Particles split from their verb by the object ("puts his hands down", "picks the box up");
# only arm actions take an object between (not "gets the kids up").
SPLIT_PARTICLES = ("up", "down", "out")
# Words that open a clause without a verb ("..., then on his right foot"): no phrase of its own.
PREPOSITIONS = {"on", "in", "at", "with", "by", "for", "from", "to", "into", "onto", "over",
                "under", "behind", "toward", "towards", "across", "through", "like", "of",
                "off", "without", "up", "down", "using", "near", "around"}
# Possessives folded to "the" in the user's own words kept on a part ("rubs his hands" ->
# "rubs the hands"), as the captions say "the left hand".
POSSESSIVES = {"his", "her", "their", "its", "my", "your", "our"}
# Before a length, these make it the size of a thing ("a 2 m pole", "his 3 metre rope"), not a
# distance moved ("the 3 metres to the door", "some 3 metres", "that 3 metres", "one hundred
# metres" are distances), unless a noun of going follows ("a 40 m sprint", "a 5 metre walk").
SIZE_DETERMINERS = {"a", "an"} | POSSESSIVES
DISTANCE_NOUNS = {"walk", "run", "sprint", "jog", "dash", "stroll", "hike", "march", "distance",
                  "stretch", "lap", "trip", "journey", "path", "route", "way"}
# "his back" is the torso ("arches his back"); a bare "back" is a direction ("walks back").
BACK_NOUN = "back"
# Pronouns after "as" that make it a simultaneity marker ("waves as he walks").
AS_SUBJECTS = {"he", "she", "they", "it", "the", "his", "her", "their", "someone"}
# Adverbs kept with the verb that follows them in a period's text ("slowly turns").
LEADING_ADVERBS = {"slightly", "quickly", "slowly", "not", "never", "then", "gently",
                   "suddenly", "carefully"}

# Held states and stillness: "with both arms raised", "keeping his head still".
HOLD_WORDS = ("keep", "keeps", "keeping", "with", "hold", "holds", "holding")
HELD_WORDS = ("held", "kept")       # ", right arm held up": the state after them
STILL_WORDS = {"still", "motionless", "steady", "relaxed", "down", "idle", "static", "fixed"}
AT_THE_SIDE = (("at", "by"), ("his", "her", "their", "the", "sides", "side"))  # "at his side"
STATE_WORDS = {"raised": "hold_raised", "up": "hold_raised", "lifted": "hold_raised",
               "overhead": "hold_raised", "aloft": "hold_raised", "outstretched": "hold_out",
               "stretched": "hold_out", "extended": "hold_out",
               "crossed": "cross_arms", "folded": "cross_arms"}
STATE_EXTENSIONS = ("out", "forward", "outward", "wide")  # "stretched out"
# Verbs that put the hands somewhere and keep them there ("puts his hands on his hips").
POSE_VERBS = {"put", "puts", "putting", "place", "places", "placing", "rest", "rests",
              "resting", "tuck", "tucks", "tucking", "stick", "sticks", "hide", "hides"}
# Where arms point, after "raises", "stretches", "holds ... " (owner words such as "his",
# "the" are skipped when matching: "out to his sides" = "out to sides"). The direction text
# goes into the action's template; raise implies "up" (IMPLIED_DIRECTIONS).
ARM_DIRECTIONS = {
    "out to sides": "out to the sides", "out to side": "out to the sides",
    "to sides": "out to the sides", "to side": "out to the sides", "sideways": "out to the sides",
    "out sideways": "out to the sides", "outward": "out to the sides",
    "outwards": "out to the sides", "out wide": "out to the sides", "wide": "out to the sides",
    "wide open": "out to the sides", "apart": "out to the sides", "wide apart":
    "out to the sides", "horizontally": "out to the sides", "out horizontally":
    "out to the sides",
    "forward": "forward", "forwards": "forward", "in front": "forward", "out in front":
    "forward", "straight ahead": "forward", "ahead": "forward", "straight out": "forward",
    "straight forward": "forward", "out forward": "forward", "in front of him": "forward",
    "in front of her": "forward", "in front of them": "forward", "in front of body": "forward",
    "up": "up", "upward": "up", "upwards": "up", "straight up": "up", "overhead": "up",
    "above head": "up", "over head": "up", "high": "up", "up high": "up", "in air": "up",
    "into air": "up", "up in air": "up", "skyward": "up", "to sky": "up", "toward sky": "up",
    "towards sky": "up", "to ceiling": "up", "up to sky": "up",
    "down": "down", "downward": "down", "downwards": "down",
    "behind back": "behind the back", "behind": "behind the back",
    "back": "backward", "backward": "backward", "backwards": "backward",
    "out": "out",
}
# Where hands rest in a held pose (owner words skipped as above): "keeps {the_hand} ...".
HAND_PLACES = {
    "in pockets": "in the pockets", "in pocket": "in the pockets",
    "on hips": "on the hips", "on hip": "on the hips", "on waist": "on the hips",
    "behind back": "behind the back", "behind head": "behind the head",
    "on head": "on the head", "on knees": "on the knees",
}
# Owner words skipped inside those phrases.
PHRASE_OWNERS = {"his", "her", "their", "its", "the", "my", "your", "both", "each"}
# A held arm direction -> the held-pose action (None: the arms stay down, idle).
HOLD_OF_DIRECTION = {"up": "hold_raised", "forward": "hold_out", "down": None}
# Directions an action already says ("raises his hands up": "raises both hands").
IMPLIED_DIRECTIONS = {"raise": "up", "lower": "down"}
# Arm actions whose template takes an ARM_DIRECTIONS text.
ARM_DIRECTION_ACTIONS = ("raise", "stretch", "move_limb", "hold_arms")
# Plural places said of one arm ("holds the left arm out to the side").
ONE_SIDE_FORMS = {"the sides": "the side", "the pockets": "the pocket", "the hips": "the hip"}
HEAD_STATES = ("down", "up")                              # "with his head down": a look
NEGATORS = {"not", "never", "no"}
# Verbs after "without"/"not" that force the part named idle ("without moving his arms").
WITHOUT_VERBS = {"moving", "using", "swinging", "lifting", "bending", "raising", "turning",
                 "stepping", "walking"}
IRREGULAR_VERBS = {"ran": "run", "went": "go", "stood": "stand", "sat": "sit", "rose": "rise",
                   "threw": "throw", "caught": "catch", "knelt": "kneel", "leapt": "leap",
                   "got": "get", "took": "take", "spun": "spin", "struck": "strike",
                   "bent": "bend", "came": "come", "swung": "swing", "strode": "stride",
                   "hid": "hide", "shook": "shake", "lay": "lie", "stepped": "step",
                   "dropped": "drop"}

# Amounts: distances (word -> metres), steps, repetitions.
DISTANCE_UNITS = {"metre": 1.0, "metres": 1.0, "meter": 1.0, "meters": 1.0, "m": 1.0,
                  "kilometre": 1000.0, "kilometer": 1000.0, "km": 1000.0, "feet": 0.3048,
                  "foot": 0.3048, "ft": 0.3048, "yard": 0.9144, "yards": 0.9144}
STEP_NOUNS = ("step", "steps", "pace", "paces")
# words between a count and its steps that size them ("two small steps")
STEP_SIZES = {"small", "little", "tiny", "big", "large", "long", "short", "quick", "slow",
              "careful", "heavy", "light", "giant", "huge", "baby"}
# "looks very tired": words between a linking "look" and the style it says
DEGREE_WORDS = {"very", "so", "quite", "rather", "really", "pretty", "somewhat", "extremely",
                "a", "bit", "little", "kind", "sort", "of", "slightly", "truly", "fairly"}
# An arm stretched or reached up is the data's raise (parser): "stretches both arms to the sky".
RAISED_BY_DIRECTION = {"stretch": "up", "reach": "up"}

# Verbs of a greeting that a bow beside them already is (parser): "bows in greeting".
GREETING_VERBS = {"greet"}

# Where the body faces is not where it goes: "still facing forward" is no walk (parser).
FACING_WORDS = {"face", "faces", "facing", "faced"}

# The directions of a lean or a bend that are a bow where the body stands (parser).
BOW_DIRECTIONS = {"lean": (None, "forward"), "bend": (None, "", "forward", "down", "over")}

# Verbs that are actions of their own but only carry a named action after them: "throws a
# punch" is a punch, "throws a kick" a kick ("throws the ball" stays a throw).
CARRIER_VERBS = ("throw",)
FEW_WORDS = ("few", "several")          # "walks a few steps": an amount, not a second action
COUNT_WORDS = {1: "once", 2: "twice", 3: "three times", 4: "four times", 5: "five times"}
APPROXIMATE_WORDS = {"about", "around", "roughly", "approximately", "nearly", "almost", "some",
                     "over"}
# Pairs joined by "and" that are one phrase, not two actions ("up and down").
AND_PHRASES = {("up", "down"), ("back", "forth"), ("left", "right"), ("right", "left"),
               ("to", "fro"), ("over", "over"), ("forward", "backward"),
               ("forwards", "backwards")}

# Boundary markers, longest first: (words, kind). "seq" starts a new period, "sim" joins the
# current one, "and"/"comma" decide by the parts involved, "after"/"before" reorder.
MARKERS = sorted([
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


def one_side(text, side):
    """A direction or place said of one arm: "out to the sides" -> "out to the side" for
    side "left"/"right"; unchanged for "both" or None."""
    if side in ("left", "right"):
        for plural, single in ONE_SIDE_FORMS.items():
            text = text.replace(plural, single)
    return text


def sized(words, start, unit):
    """Whether the length said by words[start:unit] (its number) and words[unit] is a thing's
    size ("a 2 m pole"): after a SIZE_DETERMINERS word that is not part of the number ("a
    hundred metres"), and not before a noun of going ("a 40 m sprint")."""
    before = words[start - 1] if start > 0 else ""
    after = words[unit + 1] if unit + 1 < len(words) else ""
    return (before in SIZE_DETERMINERS and f"{before} {words[start]}" not in NUMBERS
            and after not in DISTANCE_NOUNS)


def side_noun(side, noun):
    """("left", "hand") -> "the left hand"; ("both", "hand") -> "both hands"."""
    if side == "both":
        return "both " + _NOUN_PLURAL.get(noun, noun + "s")
    return f"the {side} {noun}"


def _limb_parts(limb, side):
    if side == "both":
        return (f"left_{limb}", f"right_{limb}")
    return (f"{side}_{limb}",)


def role_parts(role, side):
    """The parts a template role names, for a side ("left", "right", "both" or None)."""
    side = side or "both"
    if role in ("arm", "leg"):
        return _limb_parts(role, side)
    if role in ("other_arm", "other_leg"):
        if side == "both":
            return ()
        return _limb_parts(role[6:], "right" if side == "left" else "left")
    if role in ("arms", "legs"):
        return _limb_parts(role[:-1], "both")
    return (role,)


def render(template, side=None, direction="", steps="a few steps"):
    """Fill a template's fields; collapse the spaces left by empty fields."""
    side = side or "both"
    text = template.format(
        the_hand=side_noun(side, "hand"), the_arm=side_noun(side, "arm"),
        the_leg=side_noun(side, "leg"), the_foot=side_noun(side, "foot"),
        side=side, direction=direction, steps=steps)
    return " ".join(text.split())


def action_parts(action, side=None, direction=None, limb=None, steps="a few steps"):
    """The texts of one action: ({part: text} it drives, {part: text} it moves on the side).

    side: "left"/"right"/"both" (default: the action's own); direction: template text
    (default: the action's own); limb: "arm"/"leg" to move a sided action to another limb
    ("raises the right leg") when the action has a template for it.
    """
    spec = ACTIONS[action]
    side = side or spec.get("side")
    direction = spec.get("direction", "") if direction is None else direction
    limb = limb if limb in spec["moves"] else spec.get("limb")

    def fill(templates, skip_other_limb):
        out = {}
        for role, template in templates.items():
            if role in ("arm", "leg") and role != limb:
                continue
            if skip_other_limb and role.startswith("other_") and role[6:] != limb:
                continue
            for part in role_parts(role, side):
                out[part] = render(template, side, direction, steps)
        return out

    moves = fill(spec["moves"], False)
    also = {p: t for p, t in fill(spec.get("also", {}), True).items() if p not in moves}
    return moves, also


def content_parts(content, side=None):
    """All seven part texts of a dataset content ("wave-right-hand" -> right_arm "waves the
    right hand", the rest idle). side overrides the content's side (for mirrored clips)."""
    action, options = CONTENTS[content]
    moves, also = action_parts(action, side=side or options.get("side"),
                               direction=options.get("direction"))
    return {p: moves.get(p) or also.get(p) or IDLE[p] for p in PARTS}


def style_words(name):
    """All words and phrases of a canonical style, adjectives first."""
    s = STYLES[name]
    return s["adjectives"] + s["adverbs"] + s["characters"]
