# sprayer_drake: two commands on a fresh machine with Python 3.11 and make.
#   make demo   - run the paper's Table 2 study, print where the report went
#   make test   - run the test suite
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed-stamp

.PHONY: demo test bench clean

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
test: $(STAMP)
	$(BIN)/python -m pytest -q -n 2 --dist loadscope --ignore=$(FAULT_TESTS)
	$(BIN)/python -m pytest -q $(FAULT_TESTS)

bench: $(STAMP)
	$(BIN)/python benchmarks/flat_speed.py

clean:
	rm -rf $(VENV) results .pytest_cache
