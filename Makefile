# Two commands on a fresh machine (see README.md):
#   make reproduce   .venv + dependencies + release build of afford._core, then the main job
#   make test        the same set-up, then cargo test, pytest and the stub check
# Every step leaves a stamp in .venv/, so a second run only redoes what changed.

PYTHON ?= python3
VENV := .venv
VPY := $(VENV)/bin/python
RUST_SOURCES := $(shell find crates -name '*.rs' -o -name Cargo.toml) Cargo.toml Cargo.lock
OUT ?= results/traversability

.PHONY: all setup reproduce test test-rust test-python stubtest typecheck bench clean

all: test

$(VENV)/.created:
	$(PYTHON) -m venv $(VENV)
	touch $@

# Build and runtime dependencies plus the test, rl and ray extras (the tests of the optional
# extras run in CI; without an extra they skip), read from pyproject.toml.
$(VENV)/.deps: pyproject.toml tools/pydeps.py $(VENV)/.created
	$(VPY) -m pip install --quiet --disable-pip-version-check $$($(PYTHON) tools/pydeps.py test rl ray)
	touch $@

# The extension in release mode, installed into the venv (editable: python/ is on the path).
$(VENV)/.built: $(RUST_SOURCES) pyproject.toml $(VENV)/.deps
	$(VENV)/bin/maturin develop --release --extras test,rl,ray
	$(VPY) -c "import afford; print('afford', afford.__version__, 'built')"
	touch $@

setup: $(VENV)/.built

reproduce: setup
	$(VENV)/bin/afford reproduce traversability --out $(OUT)

test: test-rust test-python stubtest typecheck

test-rust:
	cargo test

test-python: setup
	$(VPY) -m pytest

stubtest: setup
	$(VPY) -m mypy.stubtest afford._core --allowlist .mypy-stubtest-allowlist

# mypy over python/afford (config in pyproject.toml).
typecheck: setup
	$(VPY) -m mypy

bench: setup
	$(VENV)/bin/afford bench scan --peers

clean:
	rm -rf $(VENV) results
