"""The shared pieces: the onnxruntime session factory and atomic writes."""
import numpy as np
import pytest

from core.atomic import write_json, write_npz, write_text
from core.errors import MotionError
from core.paths import TEXT_ENCODER_DIR
from core.runtime import session


def test_session_errors_name_the_file_and_the_rebuild(tmp_path):
    with pytest.raises(MotionError, match=r"missing\.onnx: model file missing.*make it"):
        session(tmp_path / "missing.onnx", rebuild="make it")
    bad = tmp_path / "bad.onnx"
    bad.write_bytes(b"not a model")
    with pytest.raises(MotionError, match=r"bad\.onnx: cannot load text encoder") as e:
        session(bad, what="text encoder")
    assert "\n" not in str(e.value)


def test_session_runs_a_shipped_model():
    s = session(TEXT_ENCODER_DIR / "model.onnx")
    assert [i.name for i in s.get_inputs()] == ["input_ids", "attention_mask"]


def test_atomic_writes_replace_whole_files_or_nothing(tmp_path):
    path = tmp_path / "a.json"
    write_json(path, {"x": 1})
    write_text(tmp_path / "b.txt", "hello\n")
    assert path.read_text() == '{\n "x": 1\n}\n' and (tmp_path / "b.txt").read_text() == "hello\n"
    with pytest.raises(TypeError):
        write_json(path, {"x": object()})       # a failing writer leaves the old file
    assert path.read_text() == '{\n "x": 1\n}\n'
    write_npz(tmp_path / "arrays", a=np.arange(3))                  # no ".npz" appended
    assert np.load(tmp_path / "arrays")["a"].tolist() == [0, 1, 2]
    with pytest.raises(MotionError, match="cannot write"):
        write_text(tmp_path / "no" / "such" / "dir.txt", "x")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "arrays", "b.txt"]
