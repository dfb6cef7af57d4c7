# Two commands do everything on a fresh machine: `make demo` (the main job) and `make test`.
# Both run the idempotent set-up first: system packages for headless rendering (only when needed),
# the pinned virtual environment at .venv, and Fetch's derived planning files (cached).
PYTHON ?= python3
VENV := .venv
STAMP := $(VENV)/.installed
export VK_ICD_FILENAMES ?= $(shell [ -d /proc/driver/nvidia ] || [ ! -f /usr/share/vulkan/icd.d/lvp_icd.json ] || echo /usr/share/vulkan/icd.d/lvp_icd.json)

.PHONY: setup system demo test lint lock bench clean-cache

setup: system $(STAMP)
	@$(VENV)/bin/pigi prepare

system:
	@bash scripts/setup_system.sh

# uv (from PyPI, into the venv) installs the lock, compiling the bytecode as pip does (without it, every
# process compiles torch's sources again where PYTHONDONTWRITEBYTECODE is set): 33 s with a warm cache on
# the 2-core machine, against about 4 minutes for pip with a warm cache (torch's CUDA wheels dominate).
UV_VERSION := 0.13.8
UV := $(VENV)/bin/uv pip install -q --compile-bytecode --python $(VENV)/bin/python

$(STAMP): requirements.lock pyproject.toml
	@$(PYTHON) -c 'import sys; assert sys.version_info[:2] == (3, 11), "Python 3.11 is required, found " + sys.version' 
	@[ -x $(VENV)/bin/python ] || $(PYTHON) -m venv $(VENV)
	@[ -x $(VENV)/bin/uv ] || $(VENV)/bin/pip install -q --disable-pip-version-check uv==$(UV_VERSION)
	$(UV) -r requirements.lock
	$(UV) --no-deps -e .
	@touch $(STAMP)

demo: setup
	$(VENV)/bin/pigi demo

lint: $(STAMP)
	$(VENV)/bin/ruff check pigi_sapien tests scripts
	$(VENV)/bin/mypy

# One test process per core (pytest-xdist), a test file per process at a time: module fixtures are built
# once. ruff and mypy run inside it (tests/lint), beside the other tests; `make lint` runs them alone.
test: setup
	@$(VENV)/bin/python -m compileall -q -j 0 pigi_sapien tests scripts >/dev/null  # for PYTHONDONTWRITEBYTECODE=1
	$(VENV)/bin/pytest -q -n auto --dist loadfile

bench: setup
	$(VENV)/bin/python scripts/bench_world.py

# Regenerate the lock from requirements.in (needs the network and a clean venv).
lock:
	rm -rf /tmp/pigi-lock-venv && $(PYTHON) -m venv /tmp/pigi-lock-venv
	/tmp/pigi-lock-venv/bin/pip install -q -r requirements.in
	/tmp/pigi-lock-venv/bin/pip freeze --exclude-editable > requirements.lock
