# quadsym: derive -> generated/ -> runtime.  `make run` and `make test` work on a fresh clone.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed
RUN_STAMP := $(VENV)/.runtime-installed

.PHONY: install browser derive check-generated lint format test mutants run bench gallery notebook clean

install: $(STAMP)

# What running needs and nothing more: `make run` on a fresh clone answers in 40 s
# (pip 27 s, then the first solve compiles only its own kernels, 14 s; measured on 2
# cores shared with other work, 2026-12-23, as in the README's quick start).
$(RUN_STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -e .
	touch $(RUN_STAMP)

# Everything else: the test, cluster and explorer extras, and every kernel the README's
# commands use compiled into the cache (from a fresh clone 9 min on the same machine:
# pip 1 min, the precompile 8 min).
$(STAMP): $(RUN_STAMP)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[dev,dask,explore,sim]'
	$(PY) -m quadsym.precompile
	touch $(STAMP)

# The bench's peers (JAX, CasADi): optional; the bench notes any it cannot import.
BENCH_STAMP := $(VENV)/.bench-installed
$(BENCH_STAMP): $(STAMP)
	$(PY) -m pip install --quiet -e '.[bench]' || echo "make: the bench extra did not install; its peers will be skipped"
	touch $(BENCH_STAMP)

derive: $(STAMP)
	$(PY) -m derive

check-generated: $(STAMP)
	$(PY) -m derive --check

# Formatting and lint (ruff, pinned in the dev extras); generated/ is formatted by its emitter.
lint: $(STAMP)
	$(VENV)/bin/ruff format --check src tests derive bench docs/examples
	$(VENV)/bin/ruff check src tests derive bench docs/examples

format: $(STAMP)
	$(VENV)/bin/ruff format src tests derive bench docs/examples
	$(VENV)/bin/ruff check --fix src tests derive bench docs/examples

# The explorer's browser tests drive Debian's chromium (tests/test_explore_browser.py);
# installed here where it is missing (as root, or through sudo).
browser:
	@command -v chromium >/dev/null || { \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get install -y -qq chromium >/dev/null 2>&1 || \
	  { $$SUDO apt-get update -qq && $$SUDO apt-get install -y -qq chromium >/dev/null; }; }
	@command -v chromium >/dev/null || { echo "make: Debian's chromium did not install; the browser tests need it"; exit 1; }

# The precompile first (quick where the cache is warm), checked: a fresh process then
# loads every kernel of its entries.  On two processes (pytest-xdist): the cold-cache
# tests compile side by side.
test: $(STAMP) check-generated lint browser
	$(PY) -m quadsym.precompile --check
	$(PY) -m pytest -n 2 --durations=15

# Seeded faults (tests/mutants.py): each in a temporary copy, regenerated and
# recompiled, against the physics tests.  Fails if a fault survives.  Not in `test`.
mutants: $(STAMP)
	$(PY) -m tests.mutants

run: $(RUN_STAMP)
	$(PY) -m quadsym.present.table

# BASELINE=REV also times git revision REV side by side (solve and sweep ratios).
bench: $(BENCH_STAMP)
	BASELINE="$(BASELINE)" $(PY) bench/bench.py

# The README's gallery: the paper's case, figures and report.
gallery: $(STAMP)
	rm -rf build/paper
	$(VENV)/bin/quadsym paper --out build/paper
	$(VENV)/bin/quadsym energy --out build/energy
	$(VENV)/bin/quadsym animate --swing-z septic --fps 6 --out build/animate
	mkdir -p docs/gallery
	cp build/paper/*.png build/paper/report.md build/energy/energy_vs_speed.png build/animate/walk.gif docs/gallery/

# The worked notebook, run and written with its outputs.
notebook: $(STAMP)
	QUADSYM_COMPILE_NOTICE=0 $(PY) docs/examples/make_notebook.py

clean:
	rm -rf $(VENV) *.egg-info .pytest_cache bench/results.json
	find . -name '__pycache__' -type d -prune -exec rm -rf {} +
