# fairspline developer entry points.  `make demo` and `make test` work on a fresh machine:
# each creates .venv when missing and installs the package with every extra it needs, at the
# versions pinned in uv.lock (`make lock` refreshes the lock; docs/design.md says why uv).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.fairspline-installed
DEMO_OUT ?= demo-output

# uv itself, pinned, in a virtual environment of its own (.tools/uv): nothing outside the
# checkout is installed or needed beyond a Python 3.11+.
UV_VERSION := 0.13.15
UV_HOME    := .tools/uv
UV         := $(UV_HOME)/bin/uv
export UV_PYTHON_DOWNLOADS := never
export UV_PROJECT_ENVIRONMENT := $(VENV)

# The drift check's environment: the newest release of everything, not the lock.
LATEST := .venv-latest

# Branch coverage (lines and branches together) the suite must keep: measured 90.9 % when the
# gate was set.  Raise it as tests are added, never lower it to let a change in.
COV_FAIL_UNDER ?= 90

.PHONY: install demo test test-latest lock lint typecheck pytest rust docs dist smoke browser bench fuzz clean

$(UV):
	$(PYTHON) -m venv $(UV_HOME)
	$(UV_HOME)/bin/python -m pip install -q --disable-pip-version-check uv==$(UV_VERSION)

# The compiled core (rust/) is rebuilt when its sources change, on the toolchain pinned in
# rust-toolchain.toml (scripts/ensure-rust); without cargo the install still succeeds and
# fairspline runs on its numpy backend.  The first sync installs the lock's
# setuptools and setuptools-rust, which the second builds fairspline with (no build isolation).
$(STAMP): pyproject.toml uv.lock $(wildcard rust-toolchain.toml rust/Cargo.toml rust/Cargo.lock rust/src/*.rs) | $(UV)
	@scripts/ensure-rust
	$(UV) sync -q --locked --python $(PYTHON) --extra test --no-install-project
	$(UV) sync -q --locked --python $(PYTHON) --extra all --group dist --reinstall-package fairspline
	@touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/fairspline demo --out $(DEMO_OUT)

# Resolve every dependency anew (the newest each range allows) and write uv.lock.
lock: $(UV)
	$(UV) lock --upgrade

# The browser tests drive Debian's Chromium; scripts/ensure-chromium installs it when missing.
browser:
	@scripts/ensure-chromium

lint: $(STAMP)
	$(BIN)/ruff check .

# The modules still listed with ignore_errors in pyproject.toml's [tool.mypy] are checked too,
# but their errors are not reported yet.
typecheck: $(STAMP)
	$(BIN)/mypy

# The gates on an environment's bin folder: ruff, mypy, the suite with its coverage gate, and the
# numpy-backend pass.
define gates
	$(1)/ruff check .
	$(1)/mypy
	$(1)/python -m pytest --cov=fairspline --cov-branch --cov-report=term --cov-fail-under=$(COV_FAIL_UNDER)
	FAIRSPLINE_BACKEND=numpy $(1)/python -m pytest -q -p no:cacheprovider tests/test_bspline.py tests/test_geometry.py tests/test_backends.py
endef

test: $(STAMP) browser
	$(call gates,$(BIN))

# The drift check: the newest versions of everything in a separate environment, then the same
# gates, so that the next breaking release is seen before `make lock` takes it in.  Not part of
# .ci/run: a release elsewhere must never block a landing.
test-latest: $(UV) browser
	rm -rf $(LATEST)
	$(UV) venv -q --python $(PYTHON) $(LATEST)
	$(UV) pip install -q --no-config --python $(LATEST)/bin/python --upgrade -e '.[all]'
	$(call gates,$(LATEST)/bin)

# The compiled core's own gates, on the toolchain pinned in rust-toolchain.toml.
rust:
	@scripts/ensure-rust
	cd rust && cargo fmt --check
	cd rust && cargo clippy -q --release --all-targets -- -D warnings
	cd rust && cargo test -q --release

# The API reference and the guides; -W: every warning is an error.
docs: $(STAMP)
	$(BIN)/sphinx-build -W --keep-going -b html -d docs/_build/doctrees docs docs/_build/html

# The sdist and the abi3 wheel into dist/, built with the lock's setuptools (no isolation), the
# wheel repaired to its manylinux tag by auditwheel.
dist: $(STAMP)
	rm -rf dist build/wheel
	$(BIN)/python -m build --no-isolation --sdist --outdir dist .
	$(BIN)/python -m build --no-isolation --wheel --outdir build/wheel .
	PATH="$(abspath $(BIN)):$$PATH" $(BIN)/auditwheel repair -w dist build/wheel/fairspline-*.whl
	@ls -l dist

# The wheel as a user gets it: a clean virtual environment, binary packages only (nothing is
# compiled), the lock's versions, and a PATH with no compiler or build tool on it.
smoke: dist
	scripts/smoke-wheel

# The fuzz harness of tests/fuzz runs in `make test` with a few examples per reader; here with
# many (FAIRSPLINE_FUZZ_EXAMPLES per reader, a fifth of it for each CAD reader).
FUZZ_EXAMPLES ?= 1000
fuzz: $(STAMP)
	FAIRSPLINE_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) $(BIN)/python -m pytest -q -p no:cacheprovider tests/fuzz

bench: $(STAMP)
	@for b in bench/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) $(LATEST) .tools $(DEMO_OUT) .pytest_cache .mypy_cache .ruff_cache .coverage build dist docs/_build src/*.egg-info
