# fairspline developer entry points.  `make demo` and `make test` work on a fresh machine:
# each creates .venv when missing and installs the package with every extra it needs.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.fairspline-installed
DEMO_OUT ?= demo-output

.PHONY: install demo test browser bench clean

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

test: $(STAMP) browser
	$(BIN)/python -m pytest
	FAIRSPLINE_BACKEND=numpy $(BIN)/python -m pytest -q -p no:cacheprovider tests/test_bspline.py tests/test_geometry.py

bench: $(STAMP)
	@for b in bench/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) $(DEMO_OUT) .pytest_cache build src/*.egg-info
