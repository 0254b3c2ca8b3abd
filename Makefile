# gaitref: `make demo` installs and runs the main job on MOS; `make test` installs and runs the tests.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
OUT    ?= out

.PHONY: install demo test lint bench examples clean

$(VENV)/.installed: pyproject.toml
	@# Offscreen rendering (gaitref check --video) uses Mesa's EGL; install it if it is missing.
	@ldconfig -p | grep -q libEGL_mesa || { [ "$$(id -u)" = 0 ] && apt-get update -qq && \
	  apt-get install -y -qq libegl1 libegl-mesa0 libgl1-mesa-dri >/dev/null; } || \
	  echo "warning: Mesa EGL not found; videos need: apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri"
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet -e ".[dev]"
	touch $@

install: $(VENV)/.installed

demo: install
	mkdir -p $(OUT)
	$(BIN)/gaitref make --vx 0.4 --out $(OUT)/ref_vx0.4.npz
	$(BIN)/gaitref plot $(OUT)/ref_vx0.4.npz --out $(OUT)/ref_vx0.4.png
	$(BIN)/gaitref check $(OUT)/ref_vx0.4.npz --json $(OUT)/check_vx0.4.json --plot $(OUT)/check_vx0.4.png
	@echo "demo results in $(OUT)/: ref_vx0.4.npz (reference), ref_vx0.4.png (its plot),"
	@echo "  check_vx0.4.png and check_vx0.4.json (open-loop playback: it falls; holding still, it stands)"

test: install
	$(BIN)/ruff check .
	$(BIN)/python -m pytest

lint: install
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

bench: install
	$(BIN)/python bench/bench_make.py
	$(BIN)/python bench/bench_check.py

examples: install
	GAITREF=$(BIN)/gaitref bash examples/paper_references.sh $(OUT)

clean:
	rm -rf $(OUT) .pytest_cache .ruff_cache
