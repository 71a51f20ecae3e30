# Every target creates its own virtual environment; only Python 3.11+ is needed.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin

.PHONY: demo test bench lint clean

$(BIN)/chainsat: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	$(BIN)/python -m chainsat.fast.warmup  # compile numba kernels once, into the disk cache
	touch $@

demo: $(BIN)/chainsat
	$(BIN)/chainsat modes examples/table1.toml
	$(BIN)/chainsat simulate examples/table1.toml --orbits 10 --plot out/fig3.png --out out/table1_run.nc

test: $(BIN)/chainsat
	$(BIN)/ruff check src tests bench examples
	$(BIN)/python -m pytest -q

bench: $(BIN)/chainsat
	$(BIN)/python -m pip install --quiet -e ".[test,bench]"
	$(BIN)/python bench/run.py

clean:
	rm -rf $(VENV) out
