# fairspline developer entry points.  `make demo` and `make test` work on a fresh machine:
# each creates .venv when missing and installs the package with every extra it needs.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.fairspline-installed
DEMO_OUT ?= demo-output

# Branch coverage (lines and branches together) the suite must keep: measured 90.9 % when the
# gate was set.  Raise it as tests are added, never lower it to let a change in.
COV_FAIL_UNDER ?= 90

.PHONY: install demo test lint typecheck docs dist browser bench fuzz clean

# The compiled core (rust/) is rebuilt when its sources change; without cargo the install
# still succeeds and fairspline runs on its numpy backend.
$(STAMP): pyproject.toml $(wildcard rust/Cargo.toml rust/src/*.rs)
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q -e '.[all]'
	@touch $(STAMP)

install: $(STAMP)

demo: $(STAMP)
	$(BIN)/fairspline demo --out $(DEMO_OUT)

# The browser tests drive Debian's Chromium; scripts/ensure-chromium installs it when missing.
browser:
	@scripts/ensure-chromium

lint: $(STAMP)
	$(BIN)/ruff check .

# The modules still listed with ignore_errors in pyproject.toml's [tool.mypy] are checked too,
# but their errors are not reported yet.
typecheck: $(STAMP)
	$(BIN)/mypy

test: lint typecheck browser
	$(BIN)/python -m pytest --cov=fairspline --cov-branch --cov-report=term --cov-fail-under=$(COV_FAIL_UNDER)
	FAIRSPLINE_BACKEND=numpy $(BIN)/python -m pytest -q -p no:cacheprovider tests/test_bspline.py tests/test_geometry.py tests/test_backends.py

# The API reference and the guides; -W: every warning is an error.
docs: $(STAMP)
	$(BIN)/sphinx-build -W --keep-going -b html -d docs/_build/doctrees docs docs/_build/html

# sdist and wheel into dist/.
dist: $(STAMP)
	$(BIN)/python -m build --outdir dist .

# The fuzz harness of tests/fuzz runs in `make test` with a few examples per reader; here with
# many (FAIRSPLINE_FUZZ_EXAMPLES per reader, a fifth of it for each CAD reader).
FUZZ_EXAMPLES ?= 1000
fuzz: $(STAMP)
	FAIRSPLINE_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) $(BIN)/python -m pytest -q -p no:cacheprovider tests/fuzz

bench: $(STAMP)
	@for b in bench/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) $(DEMO_OUT) .pytest_cache .mypy_cache .ruff_cache .coverage build dist docs/_build src/*.egg-info
