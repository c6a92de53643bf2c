# Two entry points do the whole set-up on a fresh machine:
#   make demo   - install into .venv and run the demo simulation (rerun recording + figure)
#   make test   - install into .venv and run the test suite (what CI runs)
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: install demo test bench clean

install: $(STAMP)

# torch first: the CPU wheel on local disk; any other version pulls gigabytes.
$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --upgrade pip
	$(PY) -m pip install torch==2.13.0
	$(PY) -m pip install -e ".[all]"
	# the first run's one-time work (contact tables, numba kernels of the demo, envs, simulate),
	# so that `make demo` and a first gym.make start warm
	OPENBLAS_NUM_THREADS=1 $(VENV)/bin/rail-env warmup
	touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/rail-env demo --out out

# One BLAS thread per pytest worker: two workers already fill the two cores, and threaded
# BLAS made the FE basis builds 2-3x slower here.
test: $(STAMP)
	OPENBLAS_NUM_THREADS=1 OMP_NUM_THREADS=1 $(PY) -m pytest -n 2 --dist loadfile

bench: $(STAMP)
	$(PY) benchmarks/run.py

clean:
	rm -rf $(VENV) out .pytest_cache
