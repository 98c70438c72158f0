SHELL := /bin/bash
.SHELLFLAGS := -eu -o pipefail -c
.DEFAULT_GOAL := help
.DELETE_ON_ERROR:

# one BLAS thread per process: the solver's matrices are small, and threading them
# on two cores slows it down several times (see benchmarks/)
export OPENBLAS_NUM_THREADS ?= 1
export OMP_NUM_THREADS ?= 1
export MKL_NUM_THREADS ?= 1

PYTHON ?= python3
VENV := .venv
PY := $(VENV)/bin/python
VENV_STAMP := $(VENV)/.installed.stamp
BUILD := _build
STAGE := $(BUILD)/executed
HTML := $(BUILD)/html
BOOK_STAMP := $(BUILD)/.book.stamp
CHROMIUM := /usr/bin/chromium
SUDO := $(shell [ "$$(id -u)" = 0 ] || echo sudo)
BOOK_SOURCES := _config.yml _toc.yml tools/chapters.py pyproject.toml \
	$(shell find book trackdeg -type f -not -path '*/.ipynb_checkpoints/*' \
	  -not -path '*/__pycache__/*' 2>/dev/null)

NAME ?=
PARAMS ?=
OUT ?= runs/$(NAME)

.PHONY: help venv book test chapter chromium clean distclean

help:
	@echo "make book     execute the chapters and build the HTML book into $(HTML)"
	@echo "make test     build the book if needed and run the test suite"
	@echo "make chapter NAME=<chapter> [PARAMS=params.yaml] [OUT=dir]"
	@echo "              rerun one chapter with own parameters into OUT (default runs/NAME)"
	@echo "make clean    remove build output and reference results"
	@echo "make distclean  also remove the virtual environment"

venv: $(VENV_STAMP)

$(VENV_STAMP): pyproject.toml
	@test -x $(PY) || $(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet -e '.[book,test]'
	@touch $@

book: $(VENV_STAMP)
	$(PY) tools/chapters.py run
	rm -rf $(HTML)
	$(VENV)/bin/jupyter-book build $(STAGE) --path-output . --builder html --all -W --keep-going
	@touch $(BOOK_STAMP)

$(BOOK_STAMP): $(BOOK_SOURCES) $(VENV_STAMP)
	$(MAKE) book

chromium:
	@if [ ! -x $(CHROMIUM) ]; then \
	  echo "installing chromium with apt-get"; \
	  $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get update -q; \
	  $(SUDO) env DEBIAN_FRONTEND=noninteractive apt-get install -y -q chromium; \
	fi

test: $(VENV_STAMP) chromium $(BOOK_STAMP)
	$(PY) -m pytest tests

chapter: $(VENV_STAMP)
	@if [ -z "$(NAME)" ]; then \
	  echo "usage: make chapter NAME=<chapter> [PARAMS=params.yaml] [OUT=dir]" >&2; exit 2; fi
	$(PY) tools/chapters.py run --only '$(NAME)' $(if $(PARAMS),--params '$(PARAMS)') --output '$(OUT)'

clean:
	rm -rf $(BUILD) results .pytest_cache *.egg-info
	find . -name __pycache__ -type d -not -path './$(VENV)/*' -prune -exec rm -rf {} +

distclean: clean
	rm -rf $(VENV)
