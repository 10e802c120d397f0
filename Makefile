# The two commands a newcomer needs: `make demo` and `make test`. Both set up .venv first.
PYTHON ?= python3.11
VENV := .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed

.PHONY: demo test docs lint layers bench clean

$(STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip
	# The CPU wheel first: a plain `torch` requirement would pull a multi-GB CUDA build.
	$(PY) -m pip install --quiet torch==2.13.0
	# The OpenCV that drew the shipped screen PNGs and made results/object-search (navrl.sensors.textures):
	# another one rasterises their text and finds SIFT keypoints slightly differently.
	$(PY) -m pip install --quiet opencv-python-headless==5.0.0.93
	$(PY) -m pip install --quiet -e '.[dev,zoo,report,sweep]'
	@touch $(STAMP)

# The browser of navrl report's test (issue 22): Debian's Chromium, driven by Playwright (no browser download).
.PHONY: chromium
chromium:
	@command -v chromium >/dev/null || command -v chromium-browser >/dev/null || \
		{ apt-get update -qq && apt-get install -y -qq chromium; } || \
		echo "chromium could not be installed: the browser test of navrl report will be skipped"

demo: $(STAMP)
	$(VENV)/bin/navrl demo

test: $(STAMP) chromium
	$(PY) -m pytest -q
	$(MAKE) docs

# The documentation site (docs/, mkdocs.yml) into site/; --strict: a broken link or page fails.
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(VENV)/bin/mkdocs build --strict --site-dir site

lint: $(STAMP) layers
	$(VENV)/bin/ruff check src tests benchmarks
	$(VENV)/bin/mypy

# The import-linter layers contract of pyproject.toml (README, "Layers"); CI runs it before the tests.
layers: $(STAMP)
	$(VENV)/bin/lint-imports

bench: $(STAMP)
	$(PY) benchmarks/env_steps.py

clean:
	rm -rf $(VENV) build site *.egg-info
