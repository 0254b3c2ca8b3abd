# gaitref: `make demo` installs and runs the main job on MOS; `make test` installs and runs the tests.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
OUT    ?= out

.PHONY: install demo test lint bench examples clean

$(VENV)/.installed: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet -e ".[dev]"
	touch $@

install: $(VENV)/.installed

demo: install
	mkdir -p $(OUT)
	$(BIN)/gaitref make --vx 0.4 --out $(OUT)/ref_vx0.4.npz
	$(BIN)/gaitref plot $(OUT)/ref_vx0.4.npz --out $(OUT)/ref_vx0.4.png
	@echo "demo results in $(OUT)/: ref_vx0.4.npz (reference), ref_vx0.4.png (its plot)"

test: install
	$(BIN)/ruff check .
	$(BIN)/python -m pytest

lint: install
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

bench: install
	$(BIN)/python bench/bench_make.py

examples: install
	GAITREF=$(BIN)/gaitref bash examples/paper_references.sh $(OUT)

clean:
	rm -rf $(OUT) .pytest_cache .ruff_cache
