# sphillway: make install | run | test | bench
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed

.PHONY: install run run-dam-break test test-slow bench clean

install: $(STAMP)

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

# The built-in default case: the Meireles-Matos stepped spillway, h_c = 0.0716 m, at a coarse
# dx = 0.02 m for the paper's 12 s (about 5 minutes on 2 cores). Writes summary.json with the
# discharge, series/outflow CSVs, snapshots (HDF5, VTK) and figures to runs/meireles-matos.
run: install
	$(BIN)/sphillway run meireles-matos --dx 0.02 --t-end 12 --out runs/meireles-matos

# The dam-break validation run (about 2 minutes on 2 cores).
run-dam-break: install
	$(BIN)/sphillway run dam-break --dx 0.01 --t-end 0.62 --out runs/dam-break

test: install
	$(BIN)/python -m pytest -q

test-slow: install
	$(BIN)/python -m pytest -q -m slow

bench: install
	$(BIN)/sphillway bench --dx 0.01 --t-end 0.25 --threads 1 2

clean:
	rm -rf $(VENV) runs .pytest_cache
