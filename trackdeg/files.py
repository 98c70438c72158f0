"""Writing a file so that a reader never sees half of it, and refusing an unwritable output path
before any work (used for every results file, :mod:`trackdeg.io`)."""

from __future__ import annotations

import contextlib
import os
import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

__all__ = ["atomic_write", "check_writable", "glob_escape"]


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except OSError:  # exists, other user
        return True
    return True


def _remove_stale_temporaries(path: Path) -> None:
    """Remove ``.<name>.<pid>.tmp`` files left by killed writers of ``path``."""
    for tmp in path.parent.glob(f".{glob_escape(path.name)}.*.tmp"):
        pid = tmp.name[len(path.name) + 2:-4]
        if pid.isdigit() and not _pid_alive(int(pid)):
            with contextlib.suppress(OSError):
                tmp.unlink()


def glob_escape(name: str) -> str:
    """``name`` with the glob metacharacters escaped."""
    return re.sub(r"([*?\[])", r"[\1]", name)


def check_writable(path: str | os.PathLike) -> Path:
    """Refuse, before any work, an output path that cannot be written.

    Parameters
    ----------
    path : str or os.PathLike
        Output file.

    Returns
    -------
    pathlib.Path
        ``path``, resolved.

    Raises
    ------
    ValueError
        If ``path`` is a directory, or its folder (the nearest existing one)
        is not a directory or not writable.
    """
    path = Path(path).resolve()
    if path.is_dir():
        raise ValueError(f"output path {path} is a directory; give a file name")
    folder = path.parent
    while not folder.exists():
        folder = folder.parent
    if not folder.is_dir() or not os.access(folder, os.W_OK | os.X_OK):
        raise ValueError(f"cannot write {path}: {folder} is not a writable folder")
    return path


def atomic_write(path: str | os.PathLike, write: Callable[[Path], Any], *, mode: int = 0o644) -> Path:
    """Write a file so that readers see the old content or the new, never part of it.

    ``write(tmp)`` writes a temporary file ``.<name>.<pid>.tmp`` in the target's
    folder; it is flushed to disk, given ``mode`` and moved over ``path`` with
    :func:`os.replace`. On any failure (or Ctrl-C) the temporary file is
    removed and a previous file at ``path`` is left untouched; temporary files
    of killed writers are removed on the next write.

    Parameters
    ----------
    path : str or os.PathLike
        Target file. Missing parent folders are created.
    write : callable
        Called with the temporary path; writes the whole content there.
    mode : int
        Permission bits of the new file.

    Returns
    -------
    pathlib.Path
        ``path``.
    """
    path = check_writable(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    _remove_stale_temporaries(path)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    try:
        write(tmp)
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise
    with contextlib.suppress(OSError):
        fd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
    return path
