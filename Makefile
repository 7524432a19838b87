# vdwdrop: `make demo` and `make test` set up everything on a fresh Debian machine.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
JOBS ?= 2
CPP_BUILD := build/cpp
APT_PACKAGES := libeigen3-dev libhdf5-dev pkg-config g++ make
# The build tools (the package's own dependencies come from pyproject.toml), pinned by constraints.txt.
BUILD_PACKAGES := pybind11 scikit-build-core cmake ninja
CONSTRAINTS := constraints.txt

.PHONY: demo test system venv install cpp cpp-portable bench ctest ctest-portable pytest fuzz constraints clean

demo: install
	$(PY) -m vdwdrop run -o out

test: install cpp ctest ctest-portable pytest

# Debian packages, installed only when missing (apt-get update first).
system:
	@missing=""; for p in $(APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing; \
	fi; \
	command -v ffmpeg >/dev/null || echo "note: ffmpeg not found; animations fall back to GIF (apt-get install ffmpeg for MP4)"

$(VENV)/.stamp: Makefile $(CONSTRAINTS)
	$(MAKE) system
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q -c $(CONSTRAINTS) pip
	$(PY) -m pip install -q -c $(CONSTRAINTS) $(BUILD_PACKAGES)
	touch $@

venv: $(VENV)/.stamp

# The package with its dependencies and extras (pyproject.toml), at the tested versions.
install: venv
	$(PY) -m pip install -q -c $(CONSTRAINTS) --no-build-isolation ".[test,dask]"

cpp: venv
	$(VENV)/bin/cmake -S . -B $(CPP_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DVDWDROP_BUILD_PYTHON=OFF \
	  -DCMAKE_MAKE_PROGRAM=$(abspath $(VENV))/bin/ninja >/dev/null
	$(VENV)/bin/cmake --build $(CPP_BUILD) -j $(JOBS)

ctest: cpp
	$(VENV)/bin/ctest --test-dir $(CPP_BUILD) --output-on-failure

# The C++ tests once more with the portable pair loops in place of the AVX-512 lanes (the code
# every machine without AVX-512 runs).
cpp-portable: venv
	$(VENV)/bin/cmake -S . -B $(CPP_BUILD)-portable -G Ninja -DCMAKE_BUILD_TYPE=Release -DVDWDROP_BUILD_PYTHON=OFF \
	  -DVDWDROP_BUILD_BENCH=OFF -DVDWDROP_PAIR_LANES=OFF -DCMAKE_MAKE_PROGRAM=$(abspath $(VENV))/bin/ninja >/dev/null
	$(VENV)/bin/cmake --build $(CPP_BUILD)-portable -j $(JOBS)

ctest-portable: cpp-portable
	$(VENV)/bin/ctest --test-dir $(CPP_BUILD)-portable --output-on-failure

pytest: install
	VDWDROP_BENCH=$(abspath $(CPP_BUILD))/bench/vdwdrop-bench $(PY) -m pytest -q

# The random-input tests with 2000 examples each (60 in `make test`).
fuzz: install
	$(PY) -m pytest -q tests/test_random_input.py --hypothesis-profile=fuzz

bench: cpp
	$(CPP_BUILD)/bench/vdwdrop-bench --threads 1
	$(CPP_BUILD)/bench/vdwdrop-bench --threads 2

# Refresh constraints.txt: the latest versions the unpinned dependencies resolve to, in a fresh venv.
constraints:
	rm -rf build/constraints-venv
	$(PYTHON) -m venv build/constraints-venv
	build/constraints-venv/bin/pip install -q --upgrade pip
	build/constraints-venv/bin/pip install -q $(BUILD_PACKAGES)
	build/constraints-venv/bin/pip install -q --no-build-isolation ".[test,dask]"
	{ sed -n '1,2p' $(CONSTRAINTS); build/constraints-venv/bin/pip freeze --exclude vdwdrop | grep -v '@ file'; \
	  build/constraints-venv/bin/pip list --format=freeze | grep '^pip=='; } > $(CONSTRAINTS).new
	mv $(CONSTRAINTS).new $(CONSTRAINTS)
	rm -rf build/constraints-venv

clean:
	rm -rf build out
