# pyltpda — the two set-up commands are `make demo` and `make test`; both create .venv when missing.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
STAMP_TEST := $(VENV)/.installed-test
STAMP_BENCH := $(VENV)/.installed-bench

.PHONY: demo test lint coverage bench docs catalogue stubs clean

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

# Line coverage of the package (the full suite: the lead's queue only).  Targeted, e.g.
#   make coverage COV_TESTS="tests/io tests/repository" COV_JOBS=0
# The numba kernels cannot be measured compiled: a second pass runs the tests that compare each
# kernel with its plain-Python/numpy reference with NUMBA_DISABLE_JIT=1 (the kernels then run as
# Python) and is appended to the first.
COV_TESTS ?= tests
COV_JOBS ?= 2
KERNEL_TESTS ?= tests/ssm/test_ssm_simulate.py::test_kernel_equals_plain_numpy_loop \
	"tests/spectral/test_spec_lpsd.py::test_matches_plain_reference" \
	"tests/spectral/test_spec_lpsd.py::test_block_path_equals_whole_table_path" \
	tests/fitting/test_fit_freqresp.py::test_kernel_equals_dense_solve \
	tests/noise/test_noise_validation.py::test_the_valid_call_works

coverage: $(STAMP_TEST)
	scripts/ensure-postgres.sh
	rm -f .coverage .coverage.*
	MPLBACKEND=Agg $(VENV)/bin/pytest -n $(COV_JOBS) --dist loadgroup -p no:cacheprovider \
		--cov --cov-report= $(COV_TESTS)
	MPLBACKEND=Agg NUMBA_DISABLE_JIT=1 $(VENV)/bin/pytest -n 0 -p no:cacheprovider \
		--cov --cov-append --cov-report= $(KERNEL_TESTS)
	$(VENV)/bin/coverage report --skip-covered
	$(VENV)/bin/coverage report --format=total > .coverage-total && echo "total line coverage: $$(cat .coverage-total) %"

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
	rm -rf $(VENV) site demo-output .pytest_cache .ruff_cache .coverage .coverage.* .coverage-total
