# make run   : set up the virtual environment and run the paper's push sweep (MuJoCo)
# make test  : set up the virtual environment and run the test suite
# make bench : run the speed benchmarks and save their JSON under results/benchmarks/
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: run test bench lint clean

$(STAMP): pyproject.toml
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[all,test]"
	touch $(STAMP)

run: $(STAMP)
	$(VENV)/bin/fallbench run scenarios/push_sweep.yaml

test: $(STAMP)
	$(PY) -m pytest

bench: $(STAMP)
	mkdir -p results/benchmarks
	$(PY) -m pytest benchmarks --benchmark-only --benchmark-json=results/benchmarks/bench.json

lint: $(STAMP)
	$(VENV)/bin/ruff check fallbench plugins robots tests benchmarks

clean:
	rm -rf $(VENV) results/*/
