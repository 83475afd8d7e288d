# sprayer_drake: two commands on a fresh machine with Python 3.12 or newer
# (found on PATH or under ~/.pyenv/versions, or given as PYTHON=...) and make.
#   make demo   - run the paper's Table 2 study, print where the report went
#   make test   - run the test suite (lint, types, every test)
#   make test-fast - lint, types and the tests not marked slow (< 3 min)
# the first Python >= 3.12 (Drake 1.58's wheels need it)
PYTHON ?= $(shell for p in python3.12 python3.13 \
	$$HOME/.pyenv/versions/3.12*/bin/python3 \
	$$HOME/.pyenv/versions/3.13*/bin/python3 python3; do \
	command -v $$p >/dev/null 2>&1 && \
	$$p -c 'import sys; sys.exit(sys.version_info < (3, 12))' 2>/dev/null \
	&& { command -v $$p; break; }; done)
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.PHONY: demo test test-fast lint bench clean

$(STAMP): pyproject.toml
	@test -n "$(PYTHON)" || { echo "sprayer_drake needs Python 3.12 or" \
	  "newer (Drake 1.58), and none is on PATH or under ~/.pyenv/versions:" \
	  "install one (e.g. pyenv install 3.12) or give it: make" \
	  "PYTHON=/path/to/python3.12" >&2; exit 2; }
	@test ! -x $(BIN)/python || $(BIN)/python -c 'import sys; \
	  sys.exit(sys.version_info < (3, 12))' || { echo "$(VENV) is an" \
	  "older Python's: making it anew with $(PYTHON)"; rm -rf $(VENV); }
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check \
	  --no-compile -e ".[dev]"
	@# the packages' bytecode on every core: pip's own pass is one process
	@# (60 of the 110 s of a fresh install here, against 27 s on two
	@# cores); a file that does not compile is reported and left, as pip
	@# leaves it
	@$(BIN)/python -m compileall -q -j 0 $(VENV)/lib > /dev/null || \
	  echo "some installed files did not compile to bytecode (as with pip)"
	@touch $(STAMP)

# exit 1 if a run failed (the report still lists it, under "Failed runs")
demo: $(STAMP)
	@$(BIN)/sprayer-drake study studies/paper_2023.yaml --out results/paper_2023 --resume; \
	status=$$?; \
	echo "report: results/paper_2023/report.html (and report.md, figures/, metrics.csv)"; \
	exit $$status

# two workers (the machine's two cores); a test file stays on one worker,
# so its module fixtures are computed once (tests/conftest.py shares the
# session fixtures between the workers). The fault-injection tests (signals,
# kills, Ctrl-C) run in the same pool again: what made their Ctrl-C study
# outlast its 60 s is found and fixed (docs/reliability.md, "The Ctrl-C
# hang"), and it passed 10 times in a row under a two-core CPU hog.
test: lint
	$(BIN)/python -m pytest -q -n 2 --dist loadscope --durations=15

# what a developer runs before committing: everything not marked slow
# (pytest.ini_options in pyproject.toml defines the marker)
test-fast: lint
	$(BIN)/python -m pytest -q -n 2 --dist loadscope -m "not slow"

# ruff (lint and format, the whole tree) and mypy (the packages
# [tool.mypy] lists), configured in pyproject.toml
lint: $(STAMP)
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy

bench: $(STAMP)
	$(BIN)/python benchmarks/flat_speed.py

clean:
	rm -rf $(VENV) results .pytest_cache
