# `make demo` and `make test` create their own virtual environment (.venv).
PYTHON ?= python3
VENV   ?= .venv
BIN     = $(VENV)/bin
STAMP   = $(VENV)/.installed

.PHONY: demo test test-all bench soak clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e ".[test]"
	touch $(STAMP)

demo: $(STAMP)
	$(BIN)/python examples/demo.py

# twice: JAX's x64 on (float64 kernels) and off (JAX's default, the users' mode; conftest.py); the second run parses
# text of every size with Arrow's parser (lepp._accel.fast_floats), the first leaves small files to NumPy's
test: $(STAMP)
	$(BIN)/python -m pytest -q --x64=on
	LEPP_ARROW_PARSE_MIN=0 $(BIN)/python -m pytest -q --x64=off

# also the long runs marked `slow`
test-all: $(STAMP)
	$(BIN)/python -m pytest -q -m "" --x64=on
	LEPP_ARROW_PARSE_MIN=0 $(BIN)/python -m pytest -q -m "" --x64=off

# the speed targets in one table (benchmarks/bench_targets.py; 1e6 and 1e7 points, a few minutes)
bench: $(STAMP)
	$(BIN)/python benchmarks/bench_targets.py

# 10^6 generated triangulations against the paper's properties (not in CI; property_tests/scale.py)
SOAK_COUNT ?= 1000000
SOAK_SEED  ?= 0
soak: $(STAMP)
	$(BIN)/python property_tests/scale.py --count $(SOAK_COUNT) --seed $(SOAK_SEED)

clean:
	rm -rf $(VENV) demo-out .pytest_cache .hypothesis
