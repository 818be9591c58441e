"""Where things are: the one definition of the repository's folders and the default data and
cache locations. Everything else imports these names; nothing computes them again.

The repository root is the extension root, so inside Blender REPO_ROOT is the installed
extension's folder and the model folders are the shipped ones.
"""
import os
from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parents[1]
MODELS_DIR = REPO_ROOT / "models"
TEXT_ENCODER_DIR = MODELS_DIR / "text_encoder"
EVALUATORS_DIR = MODELS_DIR / "evaluators"
GENERATOR_DIR = MODELS_DIR / "generator"
TOOLS_DIR = REPO_ROOT / "tools"
BENCHMARKS_MD = REPO_ROOT / "BENCHMARKS.md"
BENCH_JSON = REPO_ROOT / "benchmarks" / "bench.json"

# The labelled mocap beside the clone (MOTION_DATA overrides) and the training-set cache
# (outside the repository, never shipped).
DEFAULT_DATA = Path(os.environ.get("MOTION_DATA") or
                    REPO_ROOT.parent / "shared" / "datasets" / "bandai-namco-research-motion")
DEFAULT_CACHE = Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "text2motion"
