# sphillway: make install | run | test | bench
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed

.PHONY: install run test test-slow bench clean

install: $(STAMP)

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[test]'
	touch $(STAMP)

# The built-in default case: the dam break, dx = 0.01 m, to T = t sqrt(2g/L) = 2.75 (about 2 minutes on 2 cores).
run: install
	$(BIN)/sphillway run dam-break --dx 0.01 --t-end 0.62 --out runs/dam-break

test: install
	$(BIN)/python -m pytest -q

test-slow: install
	$(BIN)/python -m pytest -q -m slow

bench: install
	$(BIN)/sphillway bench --dx 0.01 --t-end 0.25 --threads 1 2

clean:
	rm -rf $(VENV) runs .pytest_cache
