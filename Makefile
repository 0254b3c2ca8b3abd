# gaitref: `make demo` installs and runs the main job on MOS; `make test` installs and runs the tests.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
OUT    ?= out
DEMO_MINUTES ?= 8

.PHONY: install demo test test-fast lint bench examples clean

$(VENV)/.installed: pyproject.toml
	@# Offscreen rendering (gaitref check --video) uses Mesa's EGL; install it if it is missing.
	@ldconfig -p | grep -q libEGL_mesa || { [ "$$(id -u)" = 0 ] && apt-get update -qq && \
	  apt-get install -y -qq libegl1 libegl-mesa0 libgl1-mesa-dri >/dev/null; } || \
	  echo "warning: Mesa EGL not found; videos need: apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri"
	@# The studio's browser test drives Debian's Chromium headless; install it if it is missing.
	@command -v chromium >/dev/null && command -v chromedriver >/dev/null || { [ "$$(id -u)" = 0 ] && \
	  apt-get update -qq && apt-get install -y -qq chromium chromium-driver >/dev/null; } || \
	  echo "warning: chromium not found; the studio's browser test needs: apt-get install chromium chromium-driver"
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet -e ".[dev]"
	touch $@

install: $(VENV)/.installed

demo: install
	mkdir -p $(OUT)
	$(BIN)/gaitref make --vx 0.4 --out $(OUT)/ref_vx0.4.npz
	$(BIN)/gaitref plot $(OUT)/ref_vx0.4.npz --out $(OUT)/ref_vx0.4.png
	$(BIN)/gaitref check $(OUT)/ref_vx0.4.npz --json $(OUT)/check_vx0.4.json --plot $(OUT)/check_vx0.4.png
	rm -rf $(OUT)/demo_run
	$(BIN)/gaitref train $(OUT)/ref_vx0.4.npz --target 0.4,0,0 --until-walks --minutes $(DEMO_MINUTES) \
	  --out $(OUT)/demo_run
	$(BIN)/gaitref eval $(OUT)/demo_run --seconds 10 --json $(OUT)/demo_eval.json \
	  --video $(OUT)/demo_side_by_side.mp4 --side-by-side --frame $(OUT)/demo_frame.png
	$(BIN)/gaitref plot-run $(OUT)/demo_run --out $(OUT)/demo_curves.png
	$(BIN)/gaitref play $(OUT)/demo_run --seconds 10 --no-viewer --json $(OUT)/demo_play.json
	@# the deploy report card: exit 3 (NOT READY FOR HARDWARE) is its verdict, not a failure of the demo
	$(BIN)/gaitref eval $(OUT)/demo_run --deploy --json $(OUT)/demo_card.json --card $(OUT)/demo_card.png \
	  || [ $$? -eq 3 ]
	@echo "demo results in $(OUT)/: ref_vx0.4.npz (the casual reference) and ref_vx0.4.png (its plot);"
	@echo "  check_vx0.4.png/.json (open-loop playback: it falls; holding still, it stands);"
	@echo "  demo_run/ (AdaMimic training until it walks: policy.pt/.onnx/.json, progress.csv, walking.json, tb/),"
	@echo "  demo_eval.json (does it walk?), demo_side_by_side.mp4 (left: the reference open loop, falling;"
	@echo "  right: the learned policy) with demo_frame.png, demo_curves.png (learning curves), and"
	@echo "  demo_play.json (the ONNX policy played without torch in other physics: the sim-to-sim check),"
	@echo "  demo_card.png/.json (the deploy report card: the policy under the conditions a robot brings)"

# everything (about 3-4 minutes on 2 cores), with the 20 slowest tests listed
test: install
	$(BIN)/ruff check .
	$(BIN)/python -m pytest --durations=20

# the edit loop: everything but the tests marked slow (about a minute)
test-fast: install
	$(BIN)/ruff check .
	$(BIN)/python -m pytest -m "not slow" --durations=10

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
