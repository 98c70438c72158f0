"""Which code produced a result: the version (setuptools-scm), the git commit and whether the tree was dirty."""

from __future__ import annotations

import contextlib
import dataclasses
import importlib.metadata
import re
import subprocess
from pathlib import Path
from typing import Any

__all__ = ["VersionInfo", "version_info"]


@dataclasses.dataclass(frozen=True)
class VersionInfo:
    """Which code produced a result.

    Parameters
    ----------
    version : str
        Full version, setuptools-scm style (``0.1.dev12+gc0f523d.d20261216``
        when the tree is dirty).
    release : str
        Public part of the version (``0.1.dev12``).
    commit : str
        Full git commit hash, or ``"unknown"``.
    dirty : bool or None
        Whether the work tree had uncommitted changes; ``None`` when unknown.
    """

    version: str
    release: str
    commit: str
    dirty: bool | None

    @property
    def attrs(self) -> dict[str, Any]:
        """NetCDF global attributes (``git_dirty`` is 1, 0 or ``"unknown"``)."""
        dirty = "unknown" if self.dirty is None else int(self.dirty)
        return {"trackdeg_version": self.version, "trackdeg_release": self.release,
                "git_commit": self.commit, "git_dirty": dirty}


def _git(*args: str) -> str | None:
    """Output of ``git args`` run in the package folder, or None."""
    try:
        proc = subprocess.run(["git", *args], cwd=Path(__file__).resolve().parent, capture_output=True,
                              text=True, timeout=10, check=False)
    except (OSError, subprocess.SubprocessError):
        return None
    return proc.stdout.strip() if proc.returncode == 0 else None


def _installed_version() -> str:
    try:
        return importlib.metadata.version("trackdeg")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def version_info() -> VersionInfo:
    """The version of the running trackdeg, from its git repository when it has one.

    In a git work tree the version is computed now by setuptools-scm (so a
    commit or an edit since installation is seen) and the commit and dirty
    state come from git; otherwise from the installed metadata (a
    setuptools-scm version ``...+g<hash>[.d<date>]`` still tells the commit
    prefix and whether the tree was dirty at build time).

    Returns
    -------
    VersionInfo
    """
    commit = _git("rev-parse", "HEAD")
    if commit:
        status = _git("status", "--porcelain", "--untracked-files=no")
        dirty = None if status is None else bool(status)
        version = _installed_version()
        with contextlib.suppress(Exception):
            from setuptools_scm import get_version

            version = get_version(root=str(Path(_git("rev-parse", "--show-toplevel") or ".")))
        return VersionInfo(version, version.split("+")[0], commit, dirty)
    version = _installed_version()
    local = version.partition("+")[2]
    match = re.match(r"g([0-9a-f]+)", local)
    dirty = bool(re.search(r"\.d\d{8}$", local)) if match else None
    return VersionInfo(version, version.split("+")[0], match.group(1) if match else "unknown", dirty)
