# Every target creates its own virtual environment; only Python 3.11+ is needed.
PYTHON ?= python3
VENV   ?= .venv
BIN    := $(VENV)/bin
# The suite starts hundreds of Python processes (every CLI test): let them keep compiled bytecode.
unexport PYTHONDONTWRITEBYTECODE

.PHONY: demo test docs bench lint clean

# chainsat itself (editable, no extras): all that the demo needs.
$(BIN)/chainsat: pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e .
	$(BIN)/python -m chainsat.fast.warmup  # the planar kernels the demo runs, into the disk cache
	touch $@

# Everything the tests exercise: test tools, the control and cluster extras, the docs builder.
# The other kernels (3-D, ensemble, eccentric loop, Floquet) compile here, two processes at
# once, so no test waits for them.
$(VENV)/.test-deps: $(BIN)/chainsat
	$(BIN)/python -m pip install --quiet -e ".[test]"
	$(BIN)/python -m chainsat.fast.warmup --all
	touch $@

demo: $(BIN)/chainsat
	$(BIN)/chainsat modes table1
	$(BIN)/chainsat simulate table1 --orbits 10 --plot out/fig3.png --out out/table1_run.nc

test: $(VENV)/.test-deps
	$(BIN)/ruff check src tests bench examples
	$(BIN)/python -m pytest -q -n auto --dist loadfile  # pytest-xdist: one worker per core

docs: $(VENV)/.test-deps
	$(BIN)/mkdocs build --strict --site-dir out/site

bench: $(VENV)/.test-deps
	$(BIN)/python -m pip install --quiet -e ".[test,bench]"
	$(BIN)/python bench/run.py

clean:
	rm -rf $(VENV) out
