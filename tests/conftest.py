"""Shared fixtures for the trackdeg tests."""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
DATA = Path(__file__).resolve().parent / "data"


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
