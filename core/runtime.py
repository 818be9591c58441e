"""The one onnxruntime session factory: every shipped model (text encoder, evaluators,
generator) is opened here, with the same options.

    from .runtime import session
    s = session(path, rebuild="make evaluators")     # -> onnxruntime.InferenceSession

Deterministic by construction: CPU provider, sequential execution, a fixed thread count (1 by
default: bit-identical outputs run to run, and the Blender host keeps its cores). A missing or
unreadable file is a MotionError naming the file and the command that rebuilds it.
"""
from pathlib import Path

from .errors import MotionError

THREADS = 1


def session(path, threads=THREADS, rebuild=None, what="model"):
    """An onnxruntime InferenceSession on `path` (CPU).

    rebuild: the command that recreates the file ("make evaluators"), said in the error;
    what: what the file is ("text encoder"), for the error message."""
    import onnxruntime as ort        # imported here: `import core` stays fast in Blender
    path = Path(path)
    hint = f" (rebuild it with: {rebuild})" if rebuild else ""
    if not path.is_file():
        raise MotionError(f"{path}: {what} file missing{hint}")
    opts = ort.SessionOptions()
    opts.intra_op_num_threads = int(threads)
    opts.inter_op_num_threads = 1
    opts.execution_mode = ort.ExecutionMode.ORT_SEQUENTIAL
    opts.log_severity_level = 3      # errors only: warnings about unused initialisers are noise
    try:
        return ort.InferenceSession(str(path), sess_options=opts,
                                    providers=["CPUExecutionProvider"])
    except Exception as e:  # onnxruntime raises its own types; the user needs the file
        first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
        raise MotionError(f"{path}: cannot load {what}: {first}{hint}") from None
