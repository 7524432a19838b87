# vdwdrop: `make demo` and `make test` set up everything on a fresh Debian machine.
SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
JOBS ?= 2
CPP_BUILD := build/cpp
APT_PACKAGES := libeigen3-dev libhdf5-dev pkg-config g++ make
PY_PACKAGES := numpy scipy h5py matplotlib tqdm pytest hypothesis pybind11 scikit-build-core cmake ninja distributed

.PHONY: demo test system venv install cpp bench ctest pytest clean

demo: install cpp
	$(PY) -m vdwdrop run -o out

test: install cpp ctest pytest

# Debian packages, installed only when missing (apt-get update first).
system:
	@missing=""; for p in $(APT_PACKAGES); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing Debian packages:$$missing"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing; \
	fi; \
	command -v ffmpeg >/dev/null || echo "note: ffmpeg not found; animations fall back to GIF (apt-get install ffmpeg for MP4)"

$(VENV)/.stamp: Makefile
	$(MAKE) system
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q $(PY_PACKAGES)
	touch $@

venv: $(VENV)/.stamp

install: venv
	$(PY) -m pip install -q --no-build-isolation .

cpp: venv
	$(VENV)/bin/cmake -S . -B $(CPP_BUILD) -G Ninja -DCMAKE_BUILD_TYPE=Release -DVDWDROP_BUILD_PYTHON=OFF \
	  -DCMAKE_MAKE_PROGRAM=$(abspath $(VENV))/bin/ninja >/dev/null
	$(VENV)/bin/cmake --build $(CPP_BUILD) -j $(JOBS)

ctest: cpp
	$(VENV)/bin/ctest --test-dir $(CPP_BUILD) --output-on-failure

pytest: install
	VDWDROP_BENCH=$(abspath $(CPP_BUILD))/bench/vdwdrop-bench $(PY) -m pytest -q

bench: cpp
	$(CPP_BUILD)/bench/vdwdrop-bench --threads 1
	$(CPP_BUILD)/bench/vdwdrop-bench --threads 2

clean:
	rm -rf build out
