"""Shared fixtures for the trackdeg tests."""

from __future__ import annotations

import importlib.util
import os
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).resolve().parent / "data"
HTML = ROOT / "_build" / "html"
CHROMIUM = Path("/usr/bin/chromium")


def _load_driver():
    """Import ``tools/chapters.py`` as a module.

    Returns
    -------
    module
        The chapter driver.
    """
    spec = importlib.util.spec_from_file_location("chapters", ROOT / "tools" / "chapters.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


@pytest.fixture(scope="session")
def driver():
    """The chapter driver module."""
    return _load_driver()


@pytest.fixture(scope="session")
def root() -> Path:
    """The repository root."""
    return ROOT


@pytest.fixture(scope="session")
def data_dir() -> Path:
    """The folder of test fixtures."""
    return DATA


@pytest.fixture(scope="session")
def html_dir() -> Path:
    """The built HTML book; the test fails when it is missing."""
    if not (HTML / "index.html").is_file():
        pytest.fail(f"built book missing: run `make book` first ({HTML.relative_to(ROOT)})")
    return HTML


@pytest.fixture(scope="session")
def chromium() -> Path:
    """The Chromium binary the rendering tests drive; missing: skip locally, fail on CI."""
    if not CHROMIUM.is_file():
        if os.environ.get("CI"):
            pytest.fail(f"{CHROMIUM} is missing; `make test` installs it with apt-get")
        pytest.skip(f"{CHROMIUM} is missing (local run; CI fails here)")
    return CHROMIUM
