"""The per-platform extension zips: each carries its platform's onnxruntime and tokenizers
wheels (the versions development pins), the models, and stays within the size budget."""
import os
import re
import tomllib
import zipfile

from conftest import ROOT

MAX_ZIP_BYTES = 60_000_000
PLATFORM_TAGS = {"linux_x64": "x86_64", "windows_x64": "win_amd64", "macos_arm64": "arm64"}


def pins():
    out = {}
    for line in (ROOT / "requirements" / "run.txt").read_text().splitlines():
        m = re.match(r"^([A-Za-z0-9_.-]+)==([^\s#]+)", line)
        if m:
            out[m.group(1).lower()] = m.group(2)
    return out


def test_manifest_wheels_are_the_pinned_versions():
    manifest = tomllib.loads((ROOT / "blender_manifest.toml").read_text())
    wheels = [w.rsplit("/", 1)[-1] for w in manifest["wheels"]]
    p = pins()
    for w in wheels:
        name, version = w.split("-")[:2]
        assert p[name.lower()] == version, f"{w}: requirements/run.txt pins {p.get(name.lower())}"
    for pkg in ("onnxruntime", "tokenizers"):           # one wheel per platform each
        assert len([w for w in wheels if w.startswith(pkg + "-")]) == len(manifest["platforms"])


def test_one_zip_per_platform_within_budget(extension_zips):
    assert sorted(extension_zips) == sorted(PLATFORM_TAGS)
    for platform, path in extension_zips.items():
        size = os.path.getsize(path)
        assert size <= MAX_ZIP_BYTES, f"{platform}: {size / 1e6:.1f} MB"
        names = zipfile.ZipFile(path).namelist()
        wheels = [n for n in names if n.endswith(".whl")]
        assert len(wheels) == 2 and all(PLATFORM_TAGS[platform] in w for w in wheels), wheels
        for model in ("models/generator/generator.onnx", "models/generator/memory.npz",
                      "models/text_encoder/model.onnx",
                      "models/text_encoder/tokenizer.json"):
            assert model in names, f"{platform}: {model} missing"
        assert not [n for n in names if n.startswith(("models/evaluators", "models/training"))]
