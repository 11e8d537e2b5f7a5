# Set-up and the two entry points: `make demo` and `make test`.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin

.PHONY: demo test docs bench lint clean

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --upgrade pip

$(VENV)/.installed-run: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -e .
	touch $@

$(VENV)/.installed-dev: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -e ".[test,dev,cluster,docs]"
	touch $@ $(VENV)/.installed-run

# the peers that benchmarks/step_time.py times taskqp against (placo, pink) are the bench extra
$(VENV)/.installed-bench: pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install -e ".[test,dev,cluster,docs,bench]"
	touch $@ $(VENV)/.installed-dev $(VENV)/.installed-run

demo: $(VENV)/.installed-run
	$(BIN)/taskqp demo

# the site: docs/*.md (MyST) and the API from the docstrings, into docs/_build/html; a warning
# fails it (-W), after listing them all (--keep-going); -E reads every page again, so that an
# edited docstring is checked too
SPHINX := $(BIN)/python -m sphinx -E -W --keep-going -b html docs docs/_build/html

docs: $(VENV)/.installed-dev
	$(SPHINX)

# the site is built after the static checks and before pytest: as cheap as they are, it fails
# before the long run on a docstring that does not render
# tests/test_replay.py opens the replay in headless chromium: installed here if it is missing
# and root or sudo (without a password) can install it; without it that test is skipped,
# except where CI=true, where it fails
test: $(VENV)/.installed-dev
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .
	$(BIN)/mypy
	$(SPHINX)
	@if ! command -v chromium >/dev/null 2>&1 && command -v apt-get >/dev/null 2>&1; then \
		if [ "$$(id -u)" = 0 ]; then SUDO=; \
		elif command -v sudo >/dev/null 2>&1 && sudo -n true 2>/dev/null; then SUDO=sudo; \
		else echo "chromium is missing, and neither root nor sudo can install it"; exit 0; fi; \
		$$SUDO apt-get update -q && \
		$$SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium; \
	fi
	$(BIN)/python -m pytest

bench: $(VENV)/.installed-bench
	$(BIN)/python benchmarks/step_time.py

clean:
	rm -rf $(VENV) build docs/_build *.egg-info .mypy_cache .pytest_cache .ruff_cache
