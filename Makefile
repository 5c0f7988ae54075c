# pyltpda — the two set-up commands are `make demo` and `make test`; both create .venv when missing.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
STAMP_TEST := $(VENV)/.installed-test
STAMP_BENCH := $(VENV)/.installed-bench

.PHONY: demo test lint bench docs catalogue stubs clean

$(PY):
	$(PYTHON) -m venv $(VENV) || { [ "$$(id -u)" = 0 ] && command -v apt-get >/dev/null && \
		apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv && \
		rm -rf $(VENV) && $(PYTHON) -m venv $(VENV); }
	$(PY) -m pip install --quiet --upgrade pip

$(STAMP): $(PY) pyproject.toml
	$(PY) -m pip install --quiet -e .
	touch $(STAMP)

$(STAMP_TEST): $(PY) pyproject.toml
	$(PY) -m pip install --quiet -e ".[test,hdf5,postgres]"
	touch $(STAMP) $(STAMP_TEST)

$(STAMP_BENCH): $(STAMP_TEST)
	$(PY) -m pip install --quiet -e ".[test,hdf5,postgres,bench]"
	touch $(STAMP_BENCH)

demo: $(STAMP)
	MPLBACKEND=Agg $(VENV)/bin/pyltpda demo --output demo-output

lint: $(STAMP_TEST)
	$(VENV)/bin/ruff check src tests benchmarks scripts
	$(VENV)/bin/mypy
	$(PY) scripts/generate_methods.py --check

test: lint
	scripts/ensure-postgres.sh
	MPLBACKEND=Agg $(VENV)/bin/pytest -n 2 --dist loadgroup tests

bench: $(STAMP_BENCH)
	MPLBACKEND=Agg $(PY) benchmarks/run_all.py

stubs: $(STAMP)
	$(PY) scripts/generate_methods.py

catalogue: $(STAMP)
	$(VENV)/bin/pyltpda catalogue --output docs/catalogue.md

docs: $(STAMP_TEST) catalogue
	MPLBACKEND=Agg $(PY) scripts/docs_images.py docs/plotting.md
	$(VENV)/bin/mkdocs build --strict --site-dir site

clean:
	rm -rf $(VENV) site demo-output .pytest_cache .ruff_cache
