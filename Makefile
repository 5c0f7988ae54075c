# pyltpda — the two set-up commands are `make demo` and `make test`; both create .venv when missing.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
STAMP_TEST := $(VENV)/.installed-test

.PHONY: demo test lint bench docs catalogue clean

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

$(STAMP): $(PY) pyproject.toml
	$(PY) -m pip install --quiet -e .
	touch $(STAMP)

$(STAMP_TEST): $(PY) pyproject.toml
	$(PY) -m pip install --quiet -e ".[test,hdf5,postgres]"
	touch $(STAMP) $(STAMP_TEST)

demo: $(STAMP)
	MPLBACKEND=Agg $(VENV)/bin/pyltpda demo --output demo-output

lint: $(STAMP_TEST)
	$(VENV)/bin/ruff check src tests benchmarks

test: lint
	MPLBACKEND=Agg $(VENV)/bin/pytest -n 2 --dist loadgroup tests

bench: $(STAMP_TEST)
	MPLBACKEND=Agg $(PY) benchmarks/run_all.py

catalogue: $(STAMP)
	$(VENV)/bin/pyltpda catalogue --output docs/catalogue.md

docs: $(STAMP_TEST) catalogue
	$(VENV)/bin/mkdocs build --strict --site-dir site

clean:
	rm -rf $(VENV) site demo-output .pytest_cache .ruff_cache
