"""The rule-based decomposer: a table of prompts with expected parts, periods and styles."""
import json
import subprocess
import sys

import pytest

from core.errors import MotionError
from core.paths import REPO_ROOT
from core.skeleton import PARTS
from core.text import vocabulary as V
from core.text.decompose import MAX_CHARS, MAX_PERIODS, decompose, validate_decomposition

SHORT = {"h": "head", "t": "torso", "la": "left_arm", "ra": "right_arm", "ll": "left_leg",
         "rl": "right_leg", "tr": "trajectory"}
IDLE = "-"

# (prompt, style, [period, ...]); a period is {part: expectation, "w": weight}:
#   "-"            the part's idle text
#   "words"        the part's text contains these words
#   "!words"       ... and does not contain them (in a tuple with other expectations)
# Parts a period does not name must be idle, except arms while the legs walk/run ("swing").
CASES = [
    # the papers' own examples
    ("a person waves the right hand and then slightly bends down to the right and takes a "
     "few steps forward", None,
     [{"ra": "waves the right hand", "la": IDLE, "w": 1.0},
      {"t": "slightly bends down to the right", "ll": "takes a few steps forward",
       "rl": "takes a few steps forward", "tr": "forward", "la": IDLE, "ra": IDLE, "w": 1.5}]),
    ("A man walks forward, then squats to pick something up with both hands, stands back up, "
     "and resumes walking", None,
     [{"ll": "walks forward", "rl": "walks forward", "tr": "moves forward", "la": "swing",
       "ra": "swing", "w": 2.0},
      {"ll": "squats", "rl": "squats", "la": "picks something up with both hands",
       "ra": "picks something up with both hands", "tr": "lowers", "t": "leans forward"},
      {"ll": "stands back up", "rl": "stands back up", "tr": "rises"},
      {"ll": "walks forward", "rl": "walks forward", "tr": "moves forward", "la": "swing",
       "ra": "swing"}]),
    ("a man kicks something with his left leg", None,
     [{"ll": "kicks with the left leg", "rl": ("supports", "!kick"), "la": "balance",
       "ra": "balance"}]),
    ("a person waves the right hand and then takes a few steps forward", None,
     [{"ra": "waves the right hand", "w": 1.0},
      {"ll": "takes a few steps forward", "rl": "takes a few steps forward",
       "tr": "moves forward", "w": 1.5}]),
    ("A man runs backward", None,       # the data runs only forward: its backward walk, quickly
     [{"ll": "walks backward quickly", "rl": "walks backward quickly", "tr": "backward",
       "la": "swing", "ra": "swing"}]),
    # left / right / both
    ("a man kicks with his right foot", None,
     [{"rl": "kicks with the right leg", "ll": ("supports", "!kick"), "la": "balance",
       "ra": "balance"}]),
    ("she waves her left hand", None, [{"la": "waves the left hand", "ra": IDLE}]),
    ("he waves with both hands", None,
     [{"la": "waves both hands", "ra": "waves both hands"}]),
    ("the man raises both arms above his head", None,
     [{"la": "raises both hands", "ra": "raises both hands"}]),
    ("a person raises the left hand", None, [{"la": "raises the left hand", "ra": IDLE}]),
    ("a woman lifts her right leg", None,
     [{"rl": "raises the right leg", "ll": ("supports", "!raises")}]),
    ("he waves his left and right hands", None,
     [{"la": "waves both hands", "ra": "waves both hands"}]),
    ("a person points to the right with his left hand", None,
     [{"la": ("points to the right with the left hand", "!both"), "ra": IDLE}]),
    ("He punches with his left fist, then kicks with his right foot", None,
     [{"la": "punches", "ra": IDLE, "t": "twists"},
      {"rl": "kicks with the right leg", "ll": ("supports", "!kick"), "la": "balance",
       "ra": "balance"}]),
    ("a man waves", None, [{"ra": "waves the right hand", "la": IDLE}]),
    ("he hops on his left foot", None,
     [{"ll": "hops on the left leg", "rl": ("lifted", "!hops"), "tr": "hops", "la": "balance",
       "ra": "balance"}]),
    ("a man jumps on his right leg", None,
     [{"rl": "hops on the right leg", "ll": ("lifted", "!hops"), "tr": "hops",
       "la": "balance", "ra": "balance"}]),
    ("the man stomps his left foot", None,
     [{"ll": "left leg", "rl": ("supports", "!kick"), "la": "balance", "ra": "balance"}]),
    ("she kicks with her left leg and then with her right leg", None,
     [{"ll": "kicks with the left leg", "rl": ("supports", "!kick"), "la": "balance",
       "ra": "balance"},
      {"rl": "kicks with the right leg", "ll": ("supports", "!kick"), "la": "balance",
       "ra": "balance"}]),
    ("he waves the right hand, then the left hand", None,
     [{"ra": "waves the right hand", "la": IDLE}, {"la": "waves the left hand", "ra": IDLE}]),
    ("The person lifts their left arm, waves it twice, then lowers it", None,
     [{"la": "raises the left hand", "ra": IDLE},
      {"la": "waves the left hand twice", "ra": IDLE, "w": 2.0},
      {"la": "lowers the left hand", "ra": IDLE}]),
    # sequence markers
    ("a man sits down, then stands up again", None,
     [{"ll": "sits down", "rl": "sits down", "tr": "lowers", "t": "leans back", "w": 1.5},
      {"ll": "stands back up", "rl": "stands back up", "tr": "rises", "w": 1.0}]),
    ("he bows. after that he waves goodbye", None,
     [{"t": "bows", "h": "bows"}, {"ra": "waves goodbye with the right hand"}]),
    ("Before waving, he bows", None,
     [{"t": "bows", "h": "bows"}, {"ra": "waves the right hand"}]),
    ("he waves after bowing", None,
     [{"t": "bows", "h": "bows"}, {"ra": "waves the right hand"}]),
    ("After jumping twice, she turns left 90 degrees", None,
     [{"ll": "jumps up twice", "rl": "jumps up twice", "tr": "jumps", "la": "swings up",
       "ra": "swings up", "w": 2.0},
      {"tr": "turns left 90 degrees", "ll": "turning", "rl": "turning"}]),
    ("walks forward; turns around; walks back", None,         # back where it came from
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward", "la": "swing",
       "ra": "swing"},
      {"tr": "turns around", "ll": "turning", "rl": "turning"},
      {"ll": "walks forward", "rl": "walks forward", "tr": "forward", "la": "swing",
       "ra": "swing"}]),
    ("a person turns around and walks backwards", None,      # said backwards: backwards
     [{"tr": "turns around", "ll": "turning", "rl": "turning"},
      {"ll": "walks backward", "rl": "walks backward", "tr": "backward"}]),
    ("first he claps, next he jumps, and finally he bows", None,
     [{"la": "claps", "ra": "claps"},
      {"ll": "jumps", "rl": "jumps", "tr": "jumps", "la": "swings up", "ra": "swings up"},
      {"t": "bows", "h": "bows"}]),
    ("a person crouches down and then leaps forward", None,
     [{"ll": "squats down", "rl": "squats down", "tr": "lowers", "t": "leans forward"},
      {"ll": "jumps forward", "rl": "jumps forward", "tr": "jumps forward",
       "la": "swings up", "ra": "swings up"}]),
    ("he walks and jumps", None,
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward", "la": "swing",
       "ra": "swing"},
      {"ll": "jumps", "rl": "jumps", "tr": "jumps", "la": "swings up", "ra": "swings up"}]),
    ("a man walks forward, waves his right hand", None,
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward", "la": "swing",
       "ra": "swing"},
      {"ra": "waves the right hand", "la": IDLE}]),
    ("someone strolls to the left and then sprints forward", None,
     [{"ll": "walks to the left", "rl": "walks to the left", "tr": "to the left",
       "la": "swing", "ra": "swing"},
      {"ll": "sprints forward", "rl": "sprints forward", "tr": "forward", "la": "pumps",
       "ra": "pumps"}]),
    # simultaneity
    ("a man walks forward, waving his right hand", None,
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward",
       "ra": ("waves the right hand", "!swing"), "la": "swing"}]),
    ("a person walks forward while waving the left hand", None,
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward",
       "la": "waves the left hand", "ra": "swing"}]),
    ("while walking, he waves with both hands", None,
     [{"ll": "walks", "rl": "walks", "tr": "forward", "la": "waves both hands",
       "ra": "waves both hands"}]),
    ("A man walks as he waves his right hand", None,
     [{"ll": "walks", "rl": "walks", "tr": "forward", "ra": "waves the right hand",
       "la": "swing"}]),
    ("she claps her hands while jumping", None,
     [{"la": "claps", "ra": "claps", "ll": "jumps", "rl": "jumps", "tr": "jumps"}]),
    ("walks with his hands raised", None,
     [{"la": "raised", "ra": "raised", "ll": "walks", "rl": "walks", "tr": "forward"}]),
    ("a man runs with his left hand raised", None,
     [{"la": "holds the left hand raised", "ra": "swings", "ll": "runs", "rl": "runs",
       "tr": "forward"}]),
    ("he nods while waving his right hand", None,
     [{"h": "nods", "ra": "waves the right hand", "la": IDLE}]),
    ("a person walks forward while turning left", None,
     [{"ll": "walks forward turning left", "rl": "walks forward turning left",
       "tr": "forward turning left", "la": "swing", "ra": "swing"}]),
    # repetition
    ("a happy girl jumps three times", "happy",
     [{"ll": "three times", "rl": "three times", "tr": "jumps", "la": "swings up",
       "ra": "swings up", "w": 3.0}]),
    ("she waves hello with her left hand twice", None,
     [{"la": "waves the left hand twice", "ra": IDLE, "w": 2.0}]),
    ("waves the left hand, then waves again", None,
     [{"la": "waves the left hand", "ra": IDLE}, {"la": "waves the left hand", "ra": IDLE}]),
    ("The figure spins around twice, then bows deeply.", None,
     [{"tr": "spins around twice", "ll": "twice", "rl": "twice", "la": "swings",
       "ra": "swings", "w": 2.0},
      {"t": "bows forward deeply", "h": "bows"}]),
    ("an angry man punches twice with his right hand and then kicks", "angry",
     [{"ra": "punches forward with the right hand twice", "la": IDLE, "t": "twists"},
      {"rl": "kicks", "ll": "supports", "la": "balance", "ra": "balance"}]),
    # negation
    ("walks forward about 3 metres without moving his arms", None,
     [{"ll": "walks forward about 3 metres", "rl": "walks forward about 3 metres",
       "tr": "about 3 metres", "la": IDLE, "ra": IDLE, "w": 1.15}]),
    ("the person keeps his arms still while running", None,
     [{"ll": "runs", "rl": "runs", "tr": "forward", "la": IDLE, "ra": IDLE}]),
    ("he does not wave", None, [{}]),
    ("a man waves his right hand without moving his legs", None,
     [{"ra": "waves the right hand"}]),
    # whole-body verbs
    ("a man dances happily", "happy",
     [{"h": "rhythm", "t": "sways", "la": "dances", "ra": "dances", "ll": "dances",
       "rl": "dances", "tr": "moves around", "w": 3.0}]),
    ("a proud man bows", "proud", [{"t": "bows forward", "h": "bows the head"}]),
    ("a person jumps", None,
     [{"ll": "jumps up", "rl": "jumps up", "tr": "jumps up", "la": "swings up",
       "ra": "swings up"}]),
    ("A person runs", None,
     [{"ll": "runs forward", "rl": "runs forward", "tr": "quickly", "la": "swings",
       "ra": "swings"}]),
    # direction and amount
    ("the person turns around and walks back", None,
     [{"tr": "turns around", "ll": "turning", "rl": "turning"},
      {"ll": "walks forward", "rl": "walks forward", "tr": "forward", "la": "swing",
       "ra": "swing"}]),
    ("a person jogs in a circle", None,
     [{"ll": "runs in a circle", "rl": "runs in a circle", "tr": "in a circle",
       "la": "swings", "ra": "swings"}]),
    ("a person walks quickly for about 10 meters, then stops", None,
     [{"ll": "about 10 metres", "rl": "about 10 metres", "tr": "about 10 metres",
       "la": "swing", "ra": "swing", "w": 3.85}, {"w": 1.0}]),
    ("Walk forward 5 steps.", None,
     [{"ll": ("walks forward 5 steps", "!takes"), "rl": "walks forward 5 steps",
       "tr": "forward", "la": "swing", "ra": "swing", "w": 2.5}]),
    ("takes five steps to the right", None,
     [{"ll": "takes five steps to the right", "rl": "takes five steps to the right",
       "tr": "to the right", "w": 2.5}]),
    # "looks" that says how someone looks is a style, not the head's action
    ("a character looks dynamic and runs forward", "active",
     [{"h": IDLE, "ll": "runs forward", "rl": "runs forward", "tr": "forward", "la": "swings",
       "ra": "swings"}]),
    ("someone looking a bit tired waves the left hand", "tired", [{"h": IDLE, "la": "waves"}]),
    ("he looks sad", "sad", [{}]),
    ("she looks like an old man and walks forward", "elderly",
     [{"h": IDLE, "ll": "walks forward", "rl": "walks forward", "tr": "forward", "la": "swing",
       "ra": "swing"}]),
    ("a person looks around happily", "happy", [{"h": "looks around"}]),
    ("a person looks up, then looks down", None, [{"h": "looks up"}, {"h": "looks down"}]),
    ("she turns her head to the right", None, [{"h": "looks to the right"}]),
    ("looks to the left, then looks right", None,
     [{"h": "looks to the left"}, {"h": "looks to the right"}]),
    ("A person moves his left arm up and down", None,
     [{"la": "moves the left arm up and down", "ra": IDLE}]),
    ("walks back and forth", None,
     [{"ll": "walks back and forth", "rl": "walks back and forth", "tr": "back and forth",
       "la": "swing", "ra": "swing"}]),
    ("a person walks in place", None,
     [{"ll": "walks in place", "rl": "walks in place", "tr": "in place", "la": "swing",
       "ra": "swing"}]),
    ("someone bends his knees", None,
     [{"ll": "bends the knees", "rl": "bends the knees", "tr": "lowers"}]),
    ("he raises his left hand and then lowers it", None,
     [{"la": "raises the left hand", "ra": IDLE}, {"la": "lowers the left hand", "ra": IDLE,
                                                   "w": 0.5}]),
    ("a man walks forward and turns left 90 degrees", None,
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward", "la": "swing",
       "ra": "swing"},
      {"tr": "turns left 90 degrees", "ll": "turning", "rl": "turning"}]),
    ("person takes two steps back", None,
     [{"ll": "takes two steps backward", "rl": "takes two steps backward", "tr": "backward",
       "w": 1.0}]),
    ("a man turns 180 degrees to the left", None,
     [{"tr": "turns left 180 degrees", "ll": "turning", "rl": "turning"}]),
    ("a figure walks diagonally to the left", None,
     [{"ll": "walks diagonally to the left", "rl": "walks diagonally to the left",
       "tr": "diagonally to the left", "la": "swing", "ra": "swing"}]),
    ("a sad man walks slowly with his head down", "sad",
     [{"h": ("looks down", "!slowly"), "ll": "walks forward slowly", "rl": "walks forward slowly",
       "tr": "forward", "la": "swing", "ra": "swing"}]),
    ("he turns his head left and then nods", None,
     [{"h": "looks to the left"}, {"h": "nods", "w": 0.5}]),
    ("he bows his head", None, [{"h": "nods", "t": IDLE}]),
    # synonyms and paraphrases
    ("he greets someone", None, [{"ra": "waves the right hand"}]),
    ("a person says goodbye", None, [{"ra": "waves goodbye"}]),
    ("an old man strolls", "elderly",
     [{"ll": "walks", "rl": "walks", "tr": "forward", "la": "swing", "ra": "swing"}]),
    ("a man lifts something with both hands", None,
     [{"la": "raises both hands", "ra": "raises both hands"}]),
    ("a person picks up a box", None,
     [{"ra": "picks something up", "t": "bends down"}]),
    ("he nods his head and shakes his head", None,
     [{"h": "nods"}, {"h": "shakes the head"}]),
    ("a man throws a ball with his left hand", None,
     [{"la": "throws with the left arm", "ra": IDLE, "t": "twists"}]),
    # styles and characters
    ("a tired old man walks slowly while waving his left hand", "tired",
     [{"ll": "walks forward slowly", "rl": "walks forward slowly", "tr": "forward",
       "la": "waves the left hand", "ra": "swing"}]),
    ("a person is walking like an old man", "elderly",
     [{"ll": "walks", "rl": "walks", "tr": "forward", "la": "swing", "ra": "swing"}]),
    ("a childish kid skips happily", "childish",
     [{"ll": "jumps", "rl": "jumps", "tr": "jumps", "la": "swings up", "ra": "swings up"}]),
    ("she walks gracefully", "feminine",
     [{"ll": "walks", "rl": "walks", "tr": "forward", "la": "swing", "ra": "swing"}]),
    ("an exhausted person walks", "tired",
     [{"ll": "walks", "rl": "walks", "tr": "forward", "la": "swing", "ra": "swing"}]),
    ("a shy person waves", "not-confident", [{"ra": "waves the right hand"}]),
    ("a man walks like a thug", "chimpira",
     [{"ll": "walks", "rl": "walks", "tr": "forward", "la": "swing", "ra": "swing"}]),
    ("walks energetically", "active",
     [{"ll": "walks", "rl": "walks", "tr": "forward", "la": "swing", "ra": "swing"}]),
    # new phrasings: style from hyphenated words, subjects and gait verbs (SYNONYM_STYLE);
    # unknown verbs with a path walk; carry/push/pull + path walk; "holds it up while ..."
    ("A self-assured woman struts across the room", "proud",
     [{"ll": "walks forward", "rl": "walks forward",     # a place it cannot see: forward
      "tr": "moves forward"}]),
    ("a child hops on one leg three times", "childish",
     [{"rl": "hops on the right leg three times", "ll": "lifted", "tr": "hops", "la": "balance",
      "ra": "balance", "w": 3.0}]),
    ("a zombie shambles forward with both arms stretched out", None,
     [{"ll": "walks forward", "rl": "walks forward", "tr": "moves forward",
      "la": ("stretched out", "!swing"), "ra": ("stretched out", "!swing")}]),
    ("a person walks to the left about 2 metres", None,       # the amount is not the path's
     [{"ll": ("walks to the left about 2 metres", "!about about"),
       "rl": ("walks to the left about 2 metres", "!about about"),
       "tr": ("to the left about 2 metres", "!about about")}]),
    ("a person walks forward holding a 2 m pole", None,       # a thing's size: no distance
     [{"ll": ("walks forward", "!metre"), "rl": ("walks forward", "!metre"),
       "tr": ("forward", "!metre"), "la": "swing", "ra": "swing"}]),
    ("steps sideways to the right about 2 metres", None,     # a step's distance is said;
     [{"ll": "walks sideways about 2 metres", "rl": "walks sideways about 2 metres",
       "tr": "sideways about 2 metres"}]),                   # steps sideways: a sideways walk
    ("a person steps to the right", None,
     [{"ll": "walks sideways", "rl": "walks sideways", "tr": "moves sideways"}]),
    ("a person takes a step to the left", None,              # one step stays a step
     [{"ll": "takes a step to the left", "rl": "takes a step to the left",
       "tr": "moves to the left"}]),
    ("a man heads forward and veers to the left", None,       # a veer is a turn
     [{"ll": "walks forward", "rl": "walks forward", "tr": "moves forward"},
      {"tr": "turns left", "ll": "turning", "rl": "turning"}]),
    ("she swerves right", None, [{"tr": "turns right", "ll": "turning", "rl": "turning"}]),
    ("she throws her hands up in the air", None,            # the split verb: a raise
     [{"la": "raises both hands", "ra": "raises both hands"}]),
    ("a person throws a ball", None, [{"ra": "throws with the right arm", "t": "twists"}]),
    ("a person walks, then makes a sharp left turn", None,   # the side before the noun
     [{"ll": "walks forward", "rl": "walks forward", "tr": "moves forward"},
      {"tr": "turns left", "ll": "turning", "rl": "turning"}]),
    ("takes 3 steps forward 2 metres", None,                  # both amounts, each its own
     [{"ll": "takes 3 steps forward 2 metres", "rl": "takes 3 steps forward 2 metres",
       "tr": "forward 2 metres"}]),
    ("a person steps back half a metre", None,                # the half is not read again
     [{"ll": "0.5 metres", "rl": "0.5 metres", "tr": "backward 0.5 metres"}]),
    ("a person walks forward one hundred metres", None,
     [{"ll": "walks forward 100 metres", "rl": "walks forward 100 metres",
       "tr": "forward 100 metres", "la": "swing", "ra": "swing"}]),
    ("walks forward 2 m with a 1 m stick", None,
     [{"ll": "walks forward 2 metres", "rl": "walks forward 2 metres",
       "tr": ("forward 2 metres", "!1 metre"), "la": "swing", "ra": "swing"}]),
    ("the character moonwalks backwards 5 meters", None,
     [{"ll": "walks backward 5 metres", "rl": "walks backward 5 metres", "tr": "backward",
      "w": 1.92}]),
    ("a person picks up a box and carries it forward", None,
     [{"ra": "picks something up", "t": "bends down"},
     {"ll": "walks forward", "rl": "walks forward", "tr": "forward",
      "la": "holds something in front", "ra": "holds something in front"}]),
    ("the character lifts its left arm and holds it up while walking backwards", None,
     [{"la": "raises the left hand", "ra": IDLE},
     {"la": "holds the left hand raised", "ll": "walks backward", "rl": "walks backward",
      "tr": "backward", "ra": "swing"}]),
    ("An elderly woman shuffles slowly to the kitchen", "elderly",
     [{"ll": "walks", "rl": "walks", "tr": "moves"}]),
    ("the kid skipped happily across the yard", "happy",
     [{"ll": "jumps", "rl": "jumps", "tr": "across the yard", "la": "swings up",
      "ra": "swings up"}]),
    ("a man staggers back three steps", "tired",
     [{"ll": "walks backward three steps", "rl": "walks backward three steps", "tr": "backward",
      "w": 1.5}]),
    ("THE OLD MAN HOBBLES TO THE DOOR", "elderly",
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward"}]),
    ("a teenager sprints 20 m, then stops", "youthful",
     [{"ll": "sprints forward 20 metres", "rl": "sprints forward 20 metres", "tr": "forward",
      "la": "pumps", "ra": "pumps", "w": 2.0},
     {}]),
    ("He stomps angrily toward the door", "angry",
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward"}]),
    ("the punk walks down the street", "chimpira",        # a place: walked backward before
     [{"ll": "walks forward", "rl": "walks forward", "tr": "moves forward"}]),
    ("he walks backward toward the wall", None,           # the way said before the place
     [{"ll": "walks backward", "rl": "walks backward", "tr": "moves backward"}]),
    ("a person jumps into the air", None,                 # no travel: the words stay
     [{"ll": "jumps into the air", "rl": "jumps into the air", "tr": "jumps into the air",
       "la": "swings up", "ra": "swings up"}]),
    ("he looks over his shoulder", None, [{"h": "looks over his shoulder"}]),
    ("a big heavy man runs forward", "giant",
     [{"ll": "runs forward", "rl": "runs forward", "tr": "forward", "la": "swings",
       "ra": "swings"}]),
    ("sprinting, right arm held up high", None,
     [{"ra": "holds the right hand raised high", "la": "pumps", "ll": "sprints",
       "rl": "sprints", "tr": "forward"}]),
    ("a woman pushes a cart forward for 4 metres", None,
     [{"ll": "walks forward 4 metres", "rl": "walks forward 4 metres", "tr": "forward",
      "la": ("pushes", "!swing"), "ra": ("pushes", "!swing"), "t": "leans forward", "w": 1.54}]),
    ("a person walks 3m forward and then turns right", None,
     [{"ll": "walks forward 3 metres", "rl": "walks forward 3 metres", "tr": "forward", "w": 1.15},
     {"tr": "turns right", "ll": "turning", "rl": "turning"}]),
    ("a person slides to the left", None,
     [{"ll": "walks to the left", "rl": "walks to the left", "tr": "to the left"}]),
    ("he waves with each hand", None,
     [{"la": "waves both hands", "ra": "waves both hands"}]),
    ("a person doesn't move their legs but waves the left hand", None,
     [{"la": "waves the left hand", "ra": IDLE}]),
    ("a tired man drags himself forward", "tired",
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward"}]),
    ("the figure swaggers across the street", "chimpira",
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward"}]),
    ("a woman marches forward ten steps 🚶", None,
     [{"ll": "walks forward ten steps", "rl": "walks forward ten steps", "tr": "forward",
      "w": 5.0}]),
    ("a person walks forward, stops, and looks around", None,
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward"},
     {},
     {"h": "looks around"}]),
    ("She takes 4 steps backwards then jumps.", None,
     [{"ll": "takes 4 steps backward", "rl": "takes 4 steps backward", "tr": "backward", "w": 2.0},
     {"ll": "jumps", "rl": "jumps", "tr": "jumps", "la": "swings up", "ra": "swings up"}]),
    ("a woman limps forward", None,
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward"}]),
    ("a man walks backwards for five metres while clapping", None,
     [{"ll": "walks backward 5 metres", "rl": "walks backward 5 metres", "tr": "backward",
      "la": "claps", "ra": "claps", "w": 1.92}]),
    ("a giant stomps forward", "giant",
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward"}]),
    ("a boy kicks a ball with his left foot twice", None,
     [{"ll": "kicks with the left leg twice", "rl": ("supports", "!kick"), "la": "balance",
      "ra": "balance", "w": 2.0}]),
    ("He walks 2 metres, turns around, and walks back.", None,
     [{"ll": "walks forward 2 metres", "rl": "walks forward 2 metres", "tr": "forward"},
     {"tr": "turns around", "ll": "turning", "rl": "turning"},
     {"ll": "walks forward", "rl": "walks forward", "tr": "forward"}]),
    ("a person runs to the right for 6 meters, then walks back slowly", None,
     [{"ll": "runs to the right 6 metres", "rl": "runs to the right 6 metres",
      "tr": "to the right", "la": "swings", "ra": "swings", "w": 1.0},
     {"ll": "walks backward slowly", "rl": "walks backward slowly", "tr": "backward"}]),
    ("a man paces back and forth", None,
     [{"ll": "walks back and forth", "rl": "walks back and forth", "tr": "back and forth"}]),
    ("A toddler waddles forward", "childish",
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward"}]),
    ("he strides 10 steps to the left", None,
     [{"ll": "walks to the left 10 steps", "rl": "walks to the left 10 steps",
      "tr": "to the left", "w": 5.0}]),
    ("a man, walking forward, waves", None,
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward",
       "ra": "waves the right hand", "la": "swing"}]),
    ("he heads towards the exit", None,
     [{"ll": "walks forward", "rl": "walks forward", "tr": "moves forward"}]),
    ("she backs away slowly", None,
     [{"ll": "walks backward slowly", "rl": "walks backward slowly", "tr": "backward"}]),
    ("carrying a tray, the waiter walks to the left", None,
     [{"ll": "walks to the left", "rl": "walks to the left", "tr": "to the left",
       "la": "holds something in front", "ra": "holds something in front"}]),
    ("a man carries a box to the table and puts it down", None,
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward",
       "la": "holds something in front", "ra": "holds something in front"},
      {"la": "lowers both hands", "ra": "lowers both hands", "w": 0.5}]),
    ("the zombie lurches forward, arms stretched out", None,
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward",
       "la": "holds both arms stretched out", "ra": "holds both arms stretched out"}]),
    # punctuation, casing, unicode, empty input
    ("ＡＮ ÉLDERLY man wálks ✨ forward!!!", "elderly",
     [{"ll": "walks forward", "rl": "walks forward", "tr": "forward", "la": "swing",
       "ra": "swing"}]),
    ("A MAN WAVES HIS LEFT HAND.", None, [{"la": "waves the left hand", "ra": IDLE}]),
    ("he doesn\u2019t walk; he waves", None, [{"ra": "waves the right hand"}]),
    ("", None, [{}]),
    ("a tired person", "tired", [{}]),
]


def _check_period(period, spec, where):
    parts = period["parts"]
    walking = any(w in parts["left_leg"] for w in ("walks", "runs", "sprints", "steps"))
    for key, part in SHORT.items():
        text = parts[part]
        expect = spec.get(key)
        if expect is None:
            if walking and part in ("left_arm", "right_arm") and text == V.SWING:
                continue
            assert text == V.IDLE[part], f"{where} {part}: expected idle, got {text!r}"
            continue
        for e in (expect if isinstance(expect, tuple) else (expect,)):
            if e == IDLE:
                assert text == V.IDLE[part], f"{where} {part}: expected idle, got {text!r}"
            elif e.startswith("!"):
                assert e[1:] not in text, f"{where} {part}: {text!r} contains {e[1:]!r}"
            else:
                assert e in text, f"{where} {part}: {text!r} lacks {e!r}"
    if "w" in spec:
        assert period["weight"] == pytest.approx(spec["w"]), f"{where}: weight"


def test_table_has_at_least_60_prompts():
    assert len(CASES) >= 60


@pytest.mark.parametrize("text,style,periods", CASES, ids=[c[0][:40] for c in CASES])
def test_decompose_table(text, style, periods):
    d = decompose(text)
    validate_decomposition(d)
    assert d["source"] == "rules"
    assert d["style"] == style
    got = [p["text"] for p in d["periods"]]
    assert len(d["periods"]) == len(periods), f"periods: {got}"
    for k, (period, spec) in enumerate(zip(d["periods"], periods)):
        _check_period(period, spec, f"{text!r} period {k} ({period['text']!r}):")


@pytest.mark.parametrize("text,style,periods", CASES, ids=[c[0][:40] for c in CASES])
def test_summary_and_every_part_present(text, style, periods):
    d = decompose(text)
    for parts in [d["parts"]] + [p["parts"] for p in d["periods"]]:
        assert list(parts) == list(PARTS)
        assert all(isinstance(t, str) and t.strip() for t in parts.values())
    # the summary names every non-idle period text of a part, in time order
    for part in PARTS:
        texts = [p["parts"][part] for p in d["periods"] if p["parts"][part] != V.IDLE[part]]
        if not texts:
            assert d["parts"][part] == V.IDLE[part]
        else:
            at = 0
            for t in texts:
                found = d["parts"][part].find(t, at)
                assert found >= 0, (part, t, d["parts"][part])
                at = found


def test_kick_left_never_right():
    for text in ("a man kicks something with his left leg", "kicks with the left foot",
                 "the man kicks his left leg forward", "a person does a kick with the left leg"):
        d = decompose(text)
        for parts in [d["parts"]] + [p["parts"] for p in d["periods"]]:
            assert "kick" in parts["left_leg"], text
            assert "kick" not in parts["right_leg"], text


def test_lgtm_table1_summary():
    """LGTM Table 1: head and left arm do nothing, right arm waves, torso bends, legs step."""
    d = decompose("a person waves the right hand and then slightly bends down to the right "
                  "and takes a few steps forward")
    s = d["parts"]
    assert s["head"] == V.IDLE["head"] and s["left_arm"] == V.IDLE["left_arm"]
    assert s["right_arm"] == "waves the right hand"
    assert s["torso"] == "slightly bends down to the right"
    assert s["left_leg"] == s["right_leg"] == "takes a few steps forward"
    assert [p["text"] for p in d["periods"]] == [
        "waves the right hand", "slightly bends down to the right and takes a few steps forward"]


def test_contract_example_exactly():
    d = decompose("a person waves the right hand and then takes a few steps forward")
    assert [(p["text"], p["weight"]) for p in d["periods"]] == [
        ("waves the right hand", 1.0), ("takes a few steps forward", 1.5)]
    assert d["style"] is None and d["text"].startswith("a person waves")


def test_style_argument_overrides_and_is_canonical():
    assert decompose("a tired man walks", style="happy")["style"] == "happy"
    assert decompose("a man walks", style="old")["style"] == "elderly"
    assert decompose("a man walks", style="Exhausted")["style"] == "tired"
    assert decompose("a man walks", style="like an old man")["style"] == "elderly"
    assert decompose("a man walks", style="like a robot")["style"] == "like a robot"
    assert decompose("a tired man walks", style="  ")["style"] is None


def test_every_dataset_style_label_is_recognised():
    for label, name in V.STYLE_OF_LABEL.items():
        assert decompose(f"a {label} person walks")["style"] == name, label


def test_every_dataset_content_decomposes_to_its_vocabulary_parts():
    """The decomposer's texts for a content's own words equal the caption vocabulary's."""
    prompts = {"wave-right-hand": "waves the right hand", "wave-left-hand": "waves the left hand",
               "wave-both-hands": "waves both hands", "raise-up-both-hands": "raises both hands",
               "raise-up-left-hand": "raises the left hand", "walk": "walks forward",
               "raise-up-right-hand": "raises the right hand", "walk-back": "walks backward",
               "run": "runs forward", "bow": "bows", "kick": "kicks with the right leg",
               "walk-turn-left": "walks forward turning left", "dance-short": "dances",
               "walk-turn-right": "walks forward turning right", "dash": "sprints forward",
               "walk-left": "walks to the left", "punch": "punches with both hands",
               "bye": "waves goodbye"}
    for content, prompt in prompts.items():
        d = decompose(prompt)
        assert len(d["periods"]) == 1, content
        assert d["periods"][0]["parts"] == V.content_parts(content), content


def test_vocabulary_tables_are_consistent():
    for word, action in V.ACTION_SYNONYMS.items():
        assert action in V.ACTIONS, word
    for content, mirrored in V.CONTENT_MIRROR.items():
        assert V.CONTENT_MIRROR[mirrored] == content
        assert set(V.content_parts(content)) == set(PARTS)
    assert V.content_parts("wave-left-hand")["left_arm"] == "waves the left hand"
    assert V.content_parts("wave-left-hand")["right_arm"] == V.IDLE["right_arm"]
    assert V.content_parts("punch", side="left")["left_arm"].endswith("the left hand")
    assert all(V.IDLE[p] for p in PARTS)


def test_style_tables_are_consistent_and_captions_honour_synonym_styles():
    from core.text import captions as C
    for word, style in V.SYNONYM_STYLE.items():
        assert word in V.ACTION_SYNONYMS and style in V.STYLES, word
    for noun, style in V.STYLE_SUBJECTS.items():
        assert style in V.STYLES, noun
    assert "struts forward" in C.verb_phrases({"content": "walk", "style": "proud"})
    assert "struts forward" not in C.verb_phrases({"content": "walk", "style": "normal"})


def test_styles_of_subjects_and_gaits_are_weaker_than_style_words():
    assert decompose("a man picks up a child")["style"] is None  # the child is no subject
    assert decompose("the kids run around")["style"] == "childish"
    assert decompose("a happy child struts")["style"] == "happy"
    assert decompose("a child struts")["style"] == "childish"
    assert decompose("the man stomps his left foot")["style"] is None  # a kick, not a gait
    assert decompose("the man stomps off to the left")["style"] == "angry"
    assert decompose("a worn-out man walks")["style"] == "tired"
    assert decompose("a man walks", style="happy")["style"] == "happy"


def test_unknown_verbs_walk_only_with_a_path():
    for text in ("he rolls the ball forward", "a man talks to the crowd", "three times forward",
                 "a person juggles"):
        legs = decompose(text)["periods"][0]["parts"]["left_leg"]
        assert "walks" not in legs, text
    assert decompose("he is not shambling forward")["parts"]["left_leg"] == V.IDLE["left_leg"]
    d = decompose("Shambling across the hall, the zombie groans")
    assert d["parts"]["left_leg"] == "walks forward"        # the hall: a place it cannot see


def test_very_long_input_is_truncated_at_a_boundary():
    text = "a man walks forward, then waves his left hand. " * 200
    d = decompose(text)
    validate_decomposition(d)
    assert len(d["periods"]) <= MAX_PERIODS
    assert all(len(p["text"]) <= MAX_CHARS for p in d["periods"])
    assert d["periods"][0]["parts"]["left_leg"] == "walks forward"
    one_word = decompose("wave" * 10000)  # no boundary at all
    validate_decomposition(one_word)


def test_never_crashes_on_odd_input():
    import random
    rng = random.Random(0)
    alphabet = "abc xyz,.;!?-'\"0123456789 walk wave left right then while and é中🙂\t\n\u200b"
    odd = ["", " ", ".", ",,,", "then then then", "and", "while", "as", "after", "before",
           "left right both", "twice again", "without", "with raised", "5", "3.5 metres",
           "-", "'s", "n't", "\x00\x01", "🙂" * 50, "walk-turn-left", "not-confident"]
    odd += ["".join(rng.choice(alphabet) for _ in range(rng.randint(1, 200)))
            for _ in range(200)]
    for text in odd:
        validate_decomposition(decompose(text))


def test_deterministic():
    text = "A tired man walks forward, then waves his left hand twice while nodding"
    assert json.dumps(decompose(text)) == json.dumps(decompose(text))


def test_bad_argument_types_raise_motion_error():
    with pytest.raises(MotionError, match="text must be a string"):
        decompose(None)
    with pytest.raises(MotionError, match="style must be a string"):
        decompose("walks", style=3)


def _valid():
    return decompose("a man waves, then walks")


@pytest.mark.parametrize("mutate,message", [
    (lambda d: d.pop("periods"), "missing key 'periods'"),
    (lambda d: d["parts"].pop("head"), "parts: missing part 'head'"),
    (lambda d: d["parts"].__setitem__("torso", "  "), "part 'torso' must be a non-empty"),
    (lambda d: d["parts"].__setitem__("hands", "waves"), "unknown part 'hands'"),
    (lambda d: d["periods"][1]["parts"].pop("left_leg"), r"periods\[1\].parts: missing part"),
    (lambda d: d["periods"][0].__setitem__("weight", 0), r"periods\[0\]: 'weight'"),
    (lambda d: d["periods"][0].__setitem__("weight", float("nan")), "'weight'"),
    (lambda d: d["periods"][0].__setitem__("weight", True), "'weight'"),
    (lambda d: d.__setitem__("periods", []), "non-empty list"),
    (lambda d: d.__setitem__("source", "gpt"), "'source'"),
    (lambda d: d.__setitem__("style", 5), "'style'"),
    (lambda d: d.__setitem__("text", None), "'text'"),
])
def test_validate_rejects_with_one_line_naming_the_key(mutate, message):
    d = _valid()
    validate_decomposition(d)
    mutate(d)
    with pytest.raises(MotionError, match=message) as e:
        validate_decomposition(d)
    assert "\n" not in str(e.value)
    with pytest.raises(MotionError, match="expected a JSON object"):
        validate_decomposition([])


def _cli(*args):
    return subprocess.run([sys.executable, "-m", "core", "decompose", *args], cwd=REPO_ROOT,
                          capture_output=True, text=True, timeout=60)


def test_cli_json_and_table():
    r = _cli("a man kicks something with his left leg", "--json")
    assert r.returncode == 0, r.stderr
    d = validate_decomposition(json.loads(r.stdout))
    assert "kick" in d["parts"]["left_leg"] and "kick" not in d["parts"]["right_leg"]
    r = _cli("a tired man waves, then walks")
    assert r.returncode == 0, r.stderr
    assert "style:  tired" in r.stdout and "right_arm" in r.stdout and "2. walks" in r.stdout
    r = _cli()
    assert r.returncode == 2 and r.stderr.startswith("error:")


@pytest.mark.parametrize("text", ["", "   ", "\t\n", "\x07", " \x1b\u200b "])
def test_cli_empty_prompt_is_bad_input(text):
    """Nothing to decompose is the user's error (CONTRACT.md section 6), not an idle motion."""
    r = _cli(text, "--json")
    assert r.returncode == 2 and r.stdout == ""
    assert r.stderr.startswith("error:") and "empty" in r.stderr
    assert len(r.stderr.splitlines()) == 1


def test_control_characters_are_stripped_before_parsing():
    d = decompose("a man wa\x07ves the right\x1b hand\x00")
    assert d["text"] == "a man waves the right hand"
    assert d["parts"]["right_arm"] == "waves the right hand"
    assert d == decompose("a man waves the right hand")
    r = _cli("walks\x07 forward", "--json")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["text"] == "walks forward" and "\x07" not in r.stdout
    assert out["parts"]["left_leg"] == "walks forward"


def _arms(text):
    p = decompose(text)["parts"]
    return p["left_arm"], p["right_arm"]


def test_a_side_said_without_its_noun_is_the_actions_own_limb():
    assert _arms("waves with the left")[0] == "waves the left hand"
    assert _arms("raises the left one") == ("raises the left hand", V.IDLE["right_arm"])
    assert _arms("a left-handed wave")[0] == "waves the left hand"
    assert decompose("kicks with his left")["parts"]["left_leg"] == "kicks with the left leg"
    # a side after "to the" is still where the arm goes
    assert _arms("raises the right hand to the left")[1] == "raises the right hand to the left"


def test_a_carrier_verb_is_the_action_it_names():
    assert _arms("throws a punch with the right fist")[1] == "punches forward with the right hand"
    assert "punch" not in _arms("throws the ball")[1]
    assert _arms("gives a little wave")[1] == "waves the right hand a little"


def test_an_amount_of_steps_after_a_walk_is_not_a_second_walk():
    legs = decompose("the character walks backward a couple of steps")["parts"]["left_leg"]
    assert legs == "walks backward a couple of steps"


def test_who_the_body_moves_like_decides_the_style_over_their_adjectives():
    assert decompose("waves with the right, like a cheerful child")["style"] == "childish"
    assert decompose("sprints like an angry thug")["style"] == "chimpira"
    assert decompose("walks like a grumpy old man")["style"] == "elderly"
    assert decompose("walks like the wind, happily")["style"] == "happy"


def test_standing_a_lean_or_bend_forward_is_a_bow():
    for text in ("a person bends forward at the waist", "she leans forward", "he bends over"):
        assert decompose(text)["parts"]["torso"] == V.ACTIONS["bow"]["moves"]["torso"], text
    assert decompose("he leans back")["parts"]["torso"] == "leans backward"
    assert decompose("walks forward leaning forward")["parts"]["torso"] == "leans forward"


def test_facing_is_not_travel_and_sideways_keeps_its_side_in_the_text():
    d = decompose("moves to his left sideways, still facing forward")
    assert len(d["periods"]) == 1 and d["parts"]["left_leg"] == "walks sideways"


def test_typing_slips_are_mended_and_real_words_are_not():
    from core.text.spelling import correction, spelled
    d = decompose("wlaks forwrad slowly")
    assert d["parts"]["left_leg"] == "walks forward slowly" and d["text"] == "wlaks forwrad slowly"
    assert spelled("He hadn't Wlaked foward") == "He hadn't Walked forward"
    for word in ("tried", "talked", "having", "height", "mops", "hoops", "juggles", "form",
                 "hunches", "pats", "swipes", "mopping", "wobbling", "looped", "squatted"):
        assert correction(word) is None, word       # words, if not the encoder's whole words
    assert correction("rihgt") == "right" and correction("sidways") == "sideways"


def test_gait_verbs_that_say_their_way_and_runs_the_data_has_only_forward():
    legs = lambda text: decompose(text)["parts"]["left_leg"]     # noqa: E731
    assert legs("he retreats") == "walks backward"
    assert legs("strafes left") == legs("slides to the right with side steps") == "walks sideways"
    assert legs("RUN BACKWARDS") == "walks backward quickly"
    assert legs("runs forward") == "runs forward"
    assert legs("retreats backward step by step") == "walks backward step by step"


def test_turns_curves_greetings_and_stretches_said_other_ways():
    assert decompose("walks in an arc toward the right")["parts"]["left_leg"] == \
        "walks forward turning right"
    d = decompose("bends at the waist in greeting")["parts"]
    assert d["torso"] == "bows forward" and d["right_arm"] == V.IDLE["right_arm"]
    assert decompose("bows and waves hello")["parts"]["right_arm"] == "waves the right hand"
    assert _arms("stretches both arms to the sky") == ("raises both hands", "raises both hands")
    assert _arms("a man stretches his arms")[0] == "stretches both arms up"   # as the verb says
    assert _arms("stretches his arms out")[0] == "stretches both arms out"
    assert _arms("flaps his right hand hello")[1] == "waves the right hand"
    assert decompose("walks in rhythm, like dancing to a song")["style"] == "musical"
    assert decompose("a young boy walks forward like a little child")["style"] == "childish"
    assert decompose("swaggering forward like a gangster")["parts"]["left_leg"] == "walks forward"


@pytest.mark.parametrize("text, way", [
    ("guy jogs a few steps then hangs a right", "turns right"), ("he makes a left", "turns left"),
    ("she made a right at the corner", "turns right"), ("take a left", "turns left"),
    ("he takes a left step", None), ("she made a right hand gesture", None),
    ("a man hangs a picture", None), ("jogs to the corner, cuts left", "turns left"),
    ("he cuts the rope", None), ("turns to face right, then waves", "turns right"),
    ("she turned to face the other way", "turns around"), ("does an about-face", "turns around"),
    ("About-face, then march", "turns around")])
def test_a_turn_said_as_a_driver_says_it(text, way):
    trajectories = [p["parts"]["trajectory"] for p in decompose(text)["periods"]]
    assert (way in trajectories) if way else not any(t.startswith("turns") for t in trajectories)


def test_words_only_the_decomposer_reads_are_no_caption_words():
    # a verb or style word added to the caption tables changes training and bench captions
    assert not set(V.READ_ACTION_SYNONYMS) & set(V.ACTION_SYNONYMS)
    for name, words in V.READ_STYLE_WORDS.items():
        assert not set(words) & set(V.style_words(name))


def test_a_text_that_names_no_motion_and_a_bare_way_read_as_said():
    from core.text.parser import says_no_motion, says_only_a_way
    assert all(says_no_motion(t) for t in ("proud", "like a giant", "an old woman", "angrily"))
    assert not says_no_motion("a person walks") and not says_no_motion("juggles")
    assert all(says_only_a_way(t) for t in ("forward", "sideways left", "to the left"))
    assert not says_only_a_way("moves forward") and not says_only_a_way("turn right")


def test_a_turn_said_after_a_gait_with_a_comma_is_the_gaits_turn_and_nouns_in_ed_no_verbs():
    d = decompose("walk forward, turning gradually to the left")
    assert len(d["periods"]) == 1 and d["parts"]["left_leg"] == "walks forward turning left"
    assert len(decompose("a person walks forward and turns left")["periods"]) == 2
    assert len(decompose("sprinting, full speed ahead")["periods"]) == 1
    assert decompose("backpedal quickly")["parts"]["left_leg"] == "walks backward quickly"
    assert decompose("walking w/ pride")["style"] == "proud"


@pytest.mark.parametrize("text", ["someone walks away", "a man runs away", "walking away"])
def test_going_away_goes_forward(text):
    legs = decompose(text)["parts"]["left_leg"]
    assert legs in ("walks forward", "runs forward"), legs


def test_a_count_of_sized_steps_is_read():
    assert decompose("a person takes two small steps backward")["parts"]["left_leg"] == \
        "takes two steps backward"
