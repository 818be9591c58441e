"""The repository imported as the installed extension would be: the package `text2motion`.

For scripts run inside bpy (tools/demo.py, tests/blender_scripts/*) that need the add-on without
installing a zip. Importing this module does nothing; `load_extension()` does the import.
"""
import importlib.util
import sys
from pathlib import Path

# Found from this file, not from core.paths: importing `core` here would load a second copy of
# it beside text2motion.core.
_ROOT = Path(__file__).resolve().parents[1]


def load_extension(root=_ROOT):
    """Import the extension root (its __init__.py) as `text2motion`; returns the module."""
    spec = importlib.util.spec_from_file_location("text2motion", Path(root) / "__init__.py",
                                                  submodule_search_locations=[str(root)])
    module = importlib.util.module_from_spec(spec)
    sys.modules["text2motion"] = module
    spec.loader.exec_module(module)
    return module
