# deltalane — one Makefile; CI calls the same targets (.ci/run → make test).
SHELL := /bin/bash
VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip
# xvfb, mesa-vulkan-drivers, libvulkan1: headless screenshots of the Rerun viewer (tests, docs/replay.png);
# chromium: the headless browser test of deltalane report
APT_PACKAGES := libopenblas-dev libgfortran-12-dev pkg-config xvfb mesa-vulkan-drivers libvulkan1 chromium
DEMO_SCENARIO ?= scenarios/highway_lane_change.toml

.PHONY: setup system-deps venv build demo test lint fmt rust-test py-test bench clean

## setup: system packages, .venv, Python dependencies, the native module (idempotent)
setup: system-deps venv build

system-deps:
	@missing=""; for p in $(APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing system packages:$$missing"; \
	  SUDO=""; [ "$$(id -u)" = 0 ] || SUDO=sudo; \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing; \
	fi

$(VENV)/.deps-stamp: pyproject.toml
	test -x $(PY) || python3 -m venv $(VENV)
	$(PIP) install -q --upgrade pip
	$(PIP) install -q "maturin[patchelf]>=1.9,<2"
	$(PIP) install -q $$($(PY) -c 'import tomllib; d = tomllib.load(open("pyproject.toml", "rb"))["project"]; \
	  o = d["optional-dependencies"]; print(" ".join(repr(x) for x in d["dependencies"] + o["dev"] + o["ray"]))' | tr -d "'")
	touch $@

venv: $(VENV)/.deps-stamp

build: venv
	VIRTUAL_ENV=$(abspath $(VENV)) $(VENV)/bin/maturin develop --release -q
	@$(PY) -c "import deltalane; print('deltalane', deltalane.__version__, 'built')"

## demo: set up, then run the main job on the default scenario
demo: setup
	$(VENV)/bin/deltalane demo $(DEMO_SCENARIO)

## test: set up, then lint and all tests
test: setup lint rust-test py-test

# clippy in the release profile reuses the build scripts and proc macros that `build` compiled
# (in the dev profile it compiled them again at opt-level 2: 5.5 min against 45 s here)
lint: venv
	cargo fmt --all -- --check
	cargo clippy --release --all-targets --features python -- -D warnings
	$(VENV)/bin/ruff check python tests
	$(VENV)/bin/ruff format --check python tests

fmt: venv
	cargo fmt --all
	$(VENV)/bin/ruff format python tests
	$(VENV)/bin/ruff check --fix python tests

rust-test:
	cargo test --release

py-test: build
	$(VENV)/bin/pytest -q

## bench: criterion benchmarks (planner, Monte Carlo, MCAP logs) and the harness overhead; see BENCHMARKS.md
bench: setup
	cargo bench --bench planner --bench montecarlo --bench mcap_log
	$(VENV)/bin/python python/benchmarks/harness_overhead.py --episodes 600 --repeats 5

clean:
	cargo clean
	rm -rf $(VENV)
