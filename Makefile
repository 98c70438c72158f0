SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := help
.DELETE_ON_ERROR:

# one BLAS thread per process: the solver's matrices are small, and threading them
# on two cores slows it down several times (see benchmarks/)
export OPENBLAS_NUM_THREADS ?= 1
export OMP_NUM_THREADS ?= 1
export MKL_NUM_THREADS ?= 1
# the project's kernel (installed into .venv) comes before any of the user's
export JUPYTER_PREFER_ENV_PATH := 1

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
VENV_STAMP := $(VENV)/.installed.stamp
BUILD := _build
STAGE := $(BUILD)/executed
HTML := $(BUILD)/html
CHROMIUM := /usr/bin/chromium
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
PACKAGE := $(shell find trackdeg -name '*.py' -not -path '*/__pycache__/*' 2>/dev/null)
PAGES := $(shell find book -type f -not -name '*.ipynb' -not -path '*/.ipynb_checkpoints/*' 2>/dev/null)

.PHONY: help venv book html test test-reruns chapter lab chromium clean distclean

help:
	@echo "make book     execute the chapters whose inputs changed and build the HTML book into $(HTML)"
	@echo "make test     build the book if needed and run the test suite (may install chromium with sudo apt-get)"
	@echo "make chapter NAME=<chapter> [PARAMS=params.yaml] [OUT=dir]"
	@echo "              rerun one chapter with own parameters into OUT (default runs/NAME):"
	@echo "              executed notebook, NetCDF results, an HTML page and the figures as PNG and SVG"
	@echo "make test-reruns  rerun every chapter with four parameter sets far from nominal (about an hour)"
	@echo "make lab      open JupyterLab on the book's notebooks with the project's kernel"
	@echo "make clean    remove build output and reference results"
	@echo "make distclean  also remove the virtual environment"

venv: $(VENV_STAMP)

# pip prints what it downloads and installs (a fresh install takes a few minutes)
$(VENV_STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	@echo "installing trackdeg and the book's tools into $(VENV)/ ..."
	$(PY) -m pip install --progress-bar on -e '.[book,test,lab]'
	$(PY) -c 'import trackdeg, papermill, jupyter_book'
	$(PY) -m ipykernel install --sys-prefix --name trackdeg --display-name 'Python (trackdeg)'
	@touch $@

# per-chapter rules: the chapters, and which reads another's results, come from the driver
ifneq ($(filter book test html,$(MAKECMDGOALS)),)
include $(BUILD)/chapters.mk
endif

$(BUILD)/chapters.mk: _toc.yml $(wildcard book/*.ipynb) tools/chapters.py $(VENV_STAMP)
	@mkdir -p $(BUILD)
	$(PY) tools/chapters.py rules > $@

# a chapter reruns when its notebook, the package or the environment changed
$(STAGE)/%.ipynb: %.ipynb $(PACKAGE) $(VENV_STAMP)
	$(PY) tools/chapters.py run $*

$(STAGE)/.sources: _config.yml _toc.yml $(PAGES) $(VENV_STAMP)
	$(PY) tools/chapters.py stage
	@touch $@

$(HTML)/index.html: $(EXECUTED) $(STAGE)/.sources
	rm -rf $(HTML)
	$(VENV)/bin/jupyter-book build $(STAGE) --path-output . --builder html --all -W --keep-going

book html: $(HTML)/index.html

chromium:
	@if [ ! -x $(CHROMIUM) ]; then \
	  echo "installing chromium with apt-get (needs the network$(if $(SUDO), and sudo))"; \
	  $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get update -q; \
	  $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium; \
	fi

test: $(VENV_STAMP) chromium $(HTML)/index.html
	$(VENV)/bin/ruff check .
	$(PY) -m pytest tests

# every chapter rerun with every parameter set far from nominal (tests/test_rerun.py), about an hour
test-reruns: $(VENV_STAMP)
	TRACKDEG_FULL_RERUNS=1 $(PY) -m pytest tests/test_rerun.py

# NAME, PARAMS and OUT reach the driver through the environment, never through the shell
chapter: export CHAPTER_NAME := $(value NAME)
chapter: export CHAPTER_PARAMS := $(value PARAMS)
chapter: export CHAPTER_OUT := $(value OUT)
chapter: $(VENV_STAMP)
	$(PY) tools/chapters.py rerun

# kernels talk to JupyterLab over IPC sockets in Jupyter's runtime folder, not over TCP (which makes
# every kernel warn that it runs "over TCP without encryption")
lab: $(VENV_STAMP)
	$(VENV)/bin/jupyter-lab --notebook-dir=book \
	  --MappingKernelManager.default_kernel_name=trackdeg --ServerApp.open_browser=True \
	  --KernelManager.transport=ipc --KernelManager.ip="$$($(VENV)/bin/jupyter --runtime-dir)/kernel-ipc"

clean:
	rm -rf $(BUILD) results .pytest_cache *.egg-info
	find . -name __pycache__ -type d -not -path './$(VENV)/*' -prune -exec rm -rf {} +

distclean: clean
	rm -rf $(VENV)
