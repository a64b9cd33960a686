# fairspline developer entry points.  `make demo` and `make test` work on a fresh machine:
# each creates .venv when missing and installs the package with every extra it needs.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.fairspline-installed
DEMO_OUT ?= demo-output

.PHONY: install demo test browser bench clean

$(STAMP): pyproject.toml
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

bench: $(STAMP)
	@for b in bench/bench_*.py; do echo "== $$b"; $(BIN)/python $$b || exit 1; done

clean:
	rm -rf $(VENV) $(DEMO_OUT) .pytest_cache build src/*.egg-info
