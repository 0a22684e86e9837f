# Every target sets up its own virtual environment on first use.
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: demo test check fuzz bench clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/robtest demo

test: $(STAMP)
	$(BIN)/python -m pytest -q --durations=15

# Everyday work: the suite without the cases marked slow.
check: $(STAMP)
	$(BIN)/python -m pytest -q -m "not slow"

# The fuzz targets with 10,000 examples each (long: hours on 2 cores); FUZZ_EXAMPLES=N for another budget.
FUZZ_EXAMPLES ?= 10000
fuzz: $(STAMP)
	ROBTEST_HYPOTHESIS_PROFILE=fuzz ROBTEST_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) $(BIN)/python -m pytest -q -m fuzz --hypothesis-show-statistics

bench: $(STAMP)
	$(BIN)/robtest bench reach
	$(BIN)/robtest bench implicit
	$(BIN)/robtest bench search --quick
	$(BIN)/robtest bench paper --quick -o bench-out/paper-quick
	$(BIN)/robtest bench picture --repeat 1

clean:
	rm -rf $(VENV) robtest-demo
