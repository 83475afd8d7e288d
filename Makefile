# sprayer_drake: two commands on a fresh machine with Python 3.11 and make.
#   make demo   - run the paper's Table 2 study, print where the report went
#   make test   - run the test suite (lint, types, every test)
#   make test-fast - lint, types and the tests not marked slow (< 3 min)
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.PHONY: demo test test-fast lint bench clean

$(STAMP): pyproject.toml
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -e ".[dev]"
	@touch $(STAMP)

# exit 1 if a run failed (the report still lists it, under "Failed runs")
demo: $(STAMP)
	@$(BIN)/sprayer-drake study studies/paper_2023.yaml --out results/paper_2023 --resume; \
	status=$$?; \
	echo "report: results/paper_2023/report.html (and report.md, figures/, metrics.csv)"; \
	exit $$status

# two workers (the machine's two cores); a test file stays on one worker,
# so its module fixtures are computed once (tests/conftest.py shares the
# session fixtures between the workers). The fault-injection tests, which
# time processes, signals and interrupts, then run alone: under the other
# worker's load the Ctrl-C test's study twice outlasted its 60 s.
FAULT_TESTS := tests/test_faults.py
test: lint
	$(BIN)/python -m pytest -q -n 2 --dist loadscope --ignore=$(FAULT_TESTS)
	$(BIN)/python -m pytest -q $(FAULT_TESTS)

# what a developer runs before committing: everything not marked slow
# (pytest.ini_options in pyproject.toml defines the marker)
test-fast: lint
	$(BIN)/python -m pytest -q -n 2 --dist loadscope -m "not slow" --ignore=$(FAULT_TESTS)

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
