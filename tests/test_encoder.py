"""Text encoder: the shipped ONNX model against the original torch model's recorded outputs,
semantic sanity, awkward input, determinism, the cache, and running inside bpy."""
import hashlib
import importlib.util
import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT
from core.errors import MotionError
from core.text import encoder as E

MODEL_DIR = ROOT / "models" / "text_encoder"


@pytest.fixture(scope="module")
def enc():
    return E.Encoder(cache=False)


def test_agrees_with_original_torch_model(enc):
    ref = json.loads((MODEL_DIR / "reference.json").read_text())
    expected = np.load(MODEL_DIR / ref["embeddings"])
    assert ref["max_seq_length"] == E.MAX_TOKENS
    assert expected.shape == (len(ref["sentences"]), E.DIM) and len(ref["sentences"]) >= 25
    got = enc.encode(ref["sentences"])
    cos = np.sum(got * expected, axis=1)
    worst = int(np.argmin(cos))
    assert cos.min() >= 0.99, f"cosine {cos[worst]:.4f} for {ref['sentences'][worst]!r}"


def test_model_card_checksums_match_files():
    card = (MODEL_DIR / "README.md").read_text()
    for name in ("model.onnx", "tokenizer.json", "LICENSE", "reference.json",
                 "reference_embeddings.npy"):
        digest = hashlib.sha256((MODEL_DIR / name).read_bytes()).hexdigest()
        assert f"{digest}  {name}" in card, name
    assert "Apache License" in (MODEL_DIR / "LICENSE").read_text()
    assert (MODEL_DIR / "model.onnx").stat().st_size < 30 * 2**20


PARAPHRASES = [
    ("a person walks forward", "someone strolls ahead"),
    ("waves the right hand", "greets someone by waving with the right hand"),
    ("raises both arms above the head", "lifts both hands up high"),
    ("a man runs in a circle", "a person jogs around in a loop"),
    ("bows politely", "bends forward at the waist to bow"),
    ("kicks with the left leg", "a person does a kick using the left foot"),
]
UNRELATED = ["the stock market fell sharply this morning",
             "photosynthesis converts light into chemical energy",
             "please preheat the oven to 200 degrees"]


def test_paraphrases_closer_than_unrelated(enc):
    for a, b in PARAPHRASES:
        va, vb, vu = enc.encode([a]), enc.encode([b]), enc.encode(UNRELATED)
        para = float(va[0] @ vb[0])
        unrelated = (vu @ va[0]).max()
        assert para > unrelated + 0.1, (a, b, para, unrelated)
    # and the motion paraphrases are closer to each other than to the other motions
    vecs = enc.encode([p for pair in PARAPHRASES for p in pair]).reshape(len(PARAPHRASES), 2, -1)
    sims = vecs[:, 0] @ vecs[:, 1].T
    assert (np.argmax(sims, axis=1) == np.arange(len(PARAPHRASES))).all(), np.round(sims, 2)


def test_awkward_input(enc):
    long_text = " ".join(["a person walks forward and then turns around"] * 200)
    texts = ["", "   ", "一个人向前走", "💃🎉", "naïve café — résumé", long_text, "\n\t", "x"]
    out = enc.encode(texts)
    assert out.shape == (len(texts), E.DIM) and out.dtype == np.float32
    assert np.isfinite(out).all()
    np.testing.assert_allclose(np.linalg.norm(out, axis=1), 1.0, atol=1e-5)
    # whitespace only is the empty text; truncation: more words past the limit change nothing
    assert np.array_equal(out[0], out[1]) and np.array_equal(out[0], out[6])
    assert np.array_equal(enc.encode([long_text + " and waves"])[0], out[5])
    assert enc.encode([]).shape == (0, E.DIM)
    assert enc.encode("walks").shape == (1, E.DIM)


def test_bad_input_is_one_clear_error(enc, tmp_path):
    with pytest.raises(MotionError, match="item 1"):
        enc.encode(["walks", None])
    with pytest.raises(MotionError, match="missing.onnx"):
        E.Encoder(model_path=tmp_path / "missing.onnx")
    bad = tmp_path / "bad.onnx"
    bad.write_bytes(b"not a model")
    with pytest.raises(MotionError, match="bad.onnx"):
        E.Encoder(model_path=bad)


def test_vector_is_a_pure_function_of_the_text(enc):
    texts = ["walks forward", "runs forward", "waves the left hand", "a tired man bows",
             "jumps", "kicks with the right leg", "walks forward"]
    together = enc.encode(texts)
    alone = np.stack([enc.encode([t])[0] for t in texts])
    reverse = enc.encode(texts[::-1])[::-1]
    fresh = E.Encoder(cache=False).encode(texts)
    for other in (alone, reverse, fresh):
        assert np.array_equal(together, other)
    assert np.array_equal(together[0], together[-1])


def test_cache_and_single_load(monkeypatch):
    enc = E.Encoder()
    calls = []
    run = enc.session.run
    monkeypatch.setattr(enc.session, "run", lambda *a, **k: calls.append(1) or run(*a, **k))
    first = enc.encode(["walks forward", "waves"])
    n = len(calls)
    again = enc.encode(["waves", "walks forward", "waves"])
    assert n > 0 and len(calls) == n and set(enc.cache) == {"walks forward", "waves"}
    assert np.array_equal(again[1], first[0]) and np.array_equal(again[0], again[2])
    again[0] += 1  # callers get copies: the cache cannot be corrupted
    assert np.array_equal(enc.encode(["waves"])[0], first[1])
    assert E.get_encoder() is E.get_encoder()


def test_import_is_light_and_works_inside_bpy(enc):
    text = "a person waves the right hand"
    expected = enc.encode([text])[0]
    probe = ("import sys, core.text.encoder; "
             "print('onnxruntime' in sys.modules, 'tokenizers' in sys.modules)")
    light = subprocess.run([sys.executable, "-c", probe], cwd=ROOT, capture_output=True,
                           text=True, check=True)
    assert light.stdout.split() == ["False", "False"]
    if importlib.util.find_spec("bpy") is None:
        pytest.skip("bpy not installed in this environment")
    code = ("import bpy, sys, numpy as np; from core.text.encoder import encode; "
            f"v = encode([{text!r}]); assert bpy.app.background; "
            "sys.stdout.write(v.astype('<f4').tobytes().hex())")
    out = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    got = np.frombuffer(bytes.fromhex(out.stdout.strip()[-E.DIM * 8:]), "<f4")
    assert np.array_equal(got, expected)
