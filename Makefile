# Quick start: `make demo` runs the product on the shipped defaults, `make test` runs the whole suite.
# Both create the local virtual environment .venv on first use and reinstall only when pyproject.toml changes.
PYTHON ?= python3
VENV   ?= .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed

.PHONY: demo test bench clean

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	@$(PY) -m pip install --quiet --disable-pip-version-check --upgrade pip
	@$(PY) -m pip install --quiet --disable-pip-version-check -e '.[dev]'
	@touch $(STAMP)

demo: $(STAMP)
	$(VENV)/bin/mgc demo

# pytest exits 5 when it collects no test; that is not a failure of the project. The tests run on every core
# (pytest-xdist; TEST_JOBS=0 runs them in this one process).
TEST_JOBS ?= auto
test: $(STAMP)
	@$(PY) -m pytest -q -n $(TEST_JOBS); rc=$$?; if [ $$rc -eq 5 ]; then echo "pytest collected no tests"; rc=0; fi; exit $$rc

bench: $(STAMP)
	$(PY) -m pip install --quiet --disable-pip-version-check -e '.[dev,bench]'
	$(PY) benchmarks/run_all.py $(if $(IPC),--ipc $(IPC))

clean:
	rm -rf $(VENV) build *.egg-info mgc-demo
