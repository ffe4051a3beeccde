# The two set-up commands of the README: `make demo` and `make test`.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test env clean figures

# setup.py and the C source: pip compiles the kernels (swarmpath._ckernel) at install.
$(STAMP): pyproject.toml setup.py src/swarmpath/_ckernel.c
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e ".[test]"
	touch $(STAMP)

env: $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/swarmpath plan static-3 --seed 0 --out out/

test: $(STAMP)
	$(PY) -m pytest

clean:
	rm -rf $(VENV) out .pytest_cache build src/swarmpath/_ckernel*.so

# The README's picture (the demo's plan figure) and docs/terrain.md's two.
figures: demo
	mkdir -p docs/img
	cp out/plan.png docs/img/demo-plan.png
	$(VENV)/bin/swarmpath plan spso --algorithm spso --seed 0 --out out/spso/
	cp out/spso/plan.png docs/img/spso-plan.png
	$(VENV)/bin/swarmpath plan static-3-terrain --seed 0 --out out/static-3-terrain/
	cp out/static-3-terrain/plan.png docs/img/static-3-terrain-plan.png
