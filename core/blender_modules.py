"""The add-on's bpy modules for core code that runs inside bpy (the batch's render workers,
`python -m core export` to .fbx / .glb).

They are imported as the package `text2motion` (they import `..core`), loaded from this
repository without running the extension's __init__.py: registering the UI is not needed
headless.
"""
import importlib
import sys
import types

from .paths import REPO_ROOT


def addon_module(name):
    """text2motion.addon.NAME, loaded from this repository without registering the add-on."""
    for pkg, folder in (("text2motion", REPO_ROOT), ("text2motion.addon", REPO_ROOT / "addon")):
        if pkg not in sys.modules:
            module = types.ModuleType(pkg)
            module.__path__ = [str(folder)]
            sys.modules[pkg] = module
    return importlib.import_module(f"text2motion.addon.{name}")
