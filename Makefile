# railwear: every target creates the virtual environment (.venv) and installs the package when missing.
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed-stamp

.PHONY: demo test validate bench clean

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	$(PY) -m pip install --quiet -e '.[test]'
	@# the report's browser test needs Debian's chromium; apt-get as root, through sudo otherwise
	@command -v chromium >/dev/null 2>&1 || { \
	  if [ "$$(id -u)" = 0 ]; then SUDO=; elif command -v sudo >/dev/null 2>&1; then SUDO="sudo -n"; \
	  else echo "chromium missing and not root: install it (apt-get install chromium) for tests/integration/test_report.py" >&2; exit 0; fi; \
	  APT="$$SUDO env DEBIAN_FRONTEND=noninteractive apt-get -y -qq"; \
	  $$APT install chromium >/dev/null 2>&1 || \
	  { $$APT update >/dev/null 2>&1 && $$APT install chromium >/dev/null 2>&1; } || \
	  echo "could not install chromium: tests/integration/test_report.py will fail" >&2; }
	@touch $(STAMP)

demo: $(STAMP)  ## the packaged default case, results in results/demo
	$(VENV)/bin/railwear demo --out results/demo

test: $(STAMP)  ## the test suite without the slow validations
	$(PY) -m pytest

validate: $(STAMP)  ## the slow validations
	$(PY) -m pytest -m slow

bench: $(STAMP)  ## benchmarks: prints a table, writes bench-results.json
	$(PY) benchmarks/run.py --out bench-results.json

clean:
	rm -rf results bench-results.json .pytest_cache
