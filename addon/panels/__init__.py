"""The N-panel "Motion" tab: a main panel and collapsible sub-panels (one base class, base.py).
Order here is the order on screen."""
from . import authoring, character, results, rig

CLASSES = character.CLASSES + authoring.CLASSES + results.CLASSES + rig.CLASSES
