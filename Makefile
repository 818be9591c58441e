# Everything a newcomer needs, from the package registries. `make test` is the test command.
PY ?= python3
VENV := .venv
VENV50 := .venv50
VENVTRAIN := .venv-train
DATA ?= ../shared/datasets/bandai-namco-research-motion
CACHE ?= $(HOME)/.cache/text2motion
BIN := $(VENV)/bin/python

.PHONY: setup setup-train test demo extension dataset evaluators train memory bench clean browser

setup: $(VENV)/.stamp $(VENV50)/.stamp

# A stamp per environment, remade only when its requirements change: setup is quick when done.
$(VENV)/.stamp: requirements/run.txt
	test -x $(VENV)/bin/python || $(PY) -m venv $(VENV)
	$(VENV)/bin/pip install -q --disable-pip-version-check -r requirements/run.txt
	touch $@

$(VENV50)/.stamp: requirements/blender50.txt
	test -x $(VENV50)/bin/python || $(PY) -m venv $(VENV50)
	$(VENV50)/bin/pip install -q --disable-pip-version-check -r requirements/blender50.txt
	touch $@

# torch lives here only: nothing that runs or tests the add-on needs it.
setup-train: $(VENVTRAIN)/.stamp
$(VENVTRAIN)/.stamp: requirements/train.txt
	test -x $(VENVTRAIN)/bin/python || $(PY) -m venv $(VENVTRAIN)
	$(VENVTRAIN)/bin/pip install -q --disable-pip-version-check -r requirements/train.txt
	touch $@

test: setup
	$(BIN) -m pytest -q tests

# Headless Chromium for the batch gallery test (Debian's package; root or sudo for apt).
browser:
	command -v chromium >/dev/null || { apt-get update -q && \
		DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium; }

extension: setup
	$(BIN) tools/build_extension.py --out dist --split-platforms

demo: setup extension
	$(BIN) tools/demo.py --data $(DATA) --out out/demo

dataset: setup
	$(BIN) -m core dataset build --data $(DATA) --cache $(CACHE)

# Evaluators are trained on real clips only (torch, training env) and exported to ONNX.
evaluators: setup-train dataset
	$(VENVTRAIN)/bin/python -m models.training.evaluators --cache $(CACHE)

# The shipped generator (models/generator): about 100 min on 2 cores, progress and ETA on the
# terminal; rerun to resume from its checkpoint (in $(CACHE)/generator, outside the repository).
train: setup-train dataset
	$(VENVTRAIN)/bin/python -m models.training.generator --cache $(CACHE)
	$(MAKE) memory

# The generator's motion bank (models/generator/memory.npz, core.generate.memory): seconds.
memory: setup dataset
	$(BIN) -m models.training.memory --cache $(CACHE)

# Scores real data, the retrieval baseline and the shipped generator (the product's sampler,
# its draft preset of 4 steps, the product asked for style "any", the retrieval-initialised
# variant, 10 steps, and four ablations: no start from the motion bank, bank starts without
# their render error given back, guidance on the pure-noise step, the network's own ground
# path); writes BENCHMARKS.md + JSON.
GENERATORS := diffusion diffusion_draft diffusion_any_style retrieval_init diffusion_steps10 \
	diffusion_no_memory diffusion_as_rendered diffusion_guided_from_start diffusion_network_path
bench: dataset
	$(BIN) -m core bench --cache $(CACHE) $(foreach g,$(GENERATORS),--generator core.generate.adapters:$(g))

clean:
	rm -rf dist out .pytest_cache
