# Every target creates .venv on first use and installs navzoo with the pinned constraints.
PYTHON ?= python3
VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.navzoo-installed
DOCS_STAMP := $(VENV)/.navzoo-docs-installed

.PHONY: demo test lint bench docs docs-check clean

$(STAMP): pyproject.toml constraints.txt
	test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q -c constraints.txt -e ".[all]"
	touch $(STAMP)

$(DOCS_STAMP): $(STAMP)
	$(PY) -m pip install -q -c constraints.txt -e ".[all,docs]"
	touch $(DOCS_STAMP)

demo: $(STAMP)
	$(PY) -m navzoo.zoo.demo

test: $(STAMP)
	$(PY) -m ruff check navzoo hydra_plugins tests benchmarks experiments docs
	$(VENV)/bin/lint-imports
	$(PY) -m pytest -q -n 2  # two pytest workers (pytest-xdist) on the two cores

lint: $(STAMP)
	$(PY) -m ruff check navzoo hydra_plugins tests benchmarks experiments docs
	$(VENV)/bin/lint-imports

bench: $(STAMP)
	$(PY) -m pip install -q -c constraints.txt -e ".[bench]"
	$(PY) benchmarks/throughput.py

# the docs site (mkdocs-material, API from the docstrings): site/
docs: $(DOCS_STAMP)
	NO_MKDOCS_2_WARNING=1 $(PY) -m mkdocs build --strict

# serve the built site on 127.0.0.1 and open the leaderboard and paper pages in headless Chromium
docs-check: docs
	@command -v chromium >/dev/null 2>&1 || (apt-get update -qq && \
		DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null)
	$(PY) docs/check_site.py

clean:
	rm -rf $(VENV) runs site .pytest_cache
