# Two entry points, both self-contained on a fresh machine:
#   make study   set up the environment and run the full paper study (snakemake -j2)
#   make test    set up the environment and run the test suite
VENV ?= .venv
PY := $(VENV)/bin/python
SNAKEMAKE := $(VENV)/bin/snakemake
JOBS ?= 2

.PHONY: setup study test test-slurm benchmark clean

setup: $(VENV)/.installed

# the tested versions (requirements-lock.txt) as constraints; pyproject.toml keeps the ranges
$(VENV)/.installed: pyproject.toml requirements-lock.txt
	python3 -m venv $(VENV)
	$(VENV)/bin/pip install --quiet --upgrade pip
	$(VENV)/bin/pip install --quiet -c requirements-lock.txt -e '.[test]'
	touch $@

# a study killed hard leaves Snakemake's lock; the same command resumes it (workflow/unlock_if_stale.py)
study: setup
	$(PY) workflow/unlock_if_stale.py .
	$(SNAKEMAKE) -j$(JOBS)

# the test files spread over $(JOBS) workers, each file's tests in one of them (its fixtures built once)
test: setup
	$(PY) -m pytest -n $(JOBS) --dist loadfile

# opt-in: installs Debian's SLURM and munge, runs the tiny study on a one-node cluster (root needed)
test-slurm: setup
	PY=$(PY) bash tests/cluster/run_slurm.sh

# the step's phases before and after: BENCHMARK_BEFORE is a commit (or a folder) timed beside this
# checkout; the default is the last commit before the extrapolated Newton step (issue 44)
BENCHMARK_BEFORE ?= e0e303b
benchmark: setup
	$(PY) benchmarks/run.py
	$(PY) benchmarks/step_phases.py --against $(BENCHMARK_BEFORE) --figure results/benchmarks/step_phases.png

clean:
	rm -rf results/* .snakemake
