"""The chunk store of a resumable sweep: ``<output>.parts/`` while it runs, ``<output>`` when done.

Every finished chunk is written atomically to ``<output>.parts/chunk-NNNNNN.nc``
with its index, its first case, a SHA-256 checksum of its values and the
signature of the sweep; ``manifest.json`` names the sweep. The signature
covers what the sweep computes (parameters, values, outputs, numerics, chunk
size) *and* the code that computes it (:func:`code_fingerprint`), so

- rerunning the same sweep skips the chunks on disk;
- chunks computed by other code (a resumed sweep after an edit of the
  package) are recomputed, with a message, never mixed with new ones;
- a damaged or misplaced chunk (checksum, index or shape wrong) is
  recomputed, with a message;
- a finished file is served only when its signature matches;
- a folder or file that is not this sweep's is never deleted or replaced
  without ``overwrite``, and a folder that is not a sweep store at all is
  never deleted.
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import re
import shutil
import warnings
from pathlib import Path

import numpy as np
import xarray as xr

from .cases import ChunkResult, code_fingerprint

FORMAT = "trackdeg sweep store 2"
_OWN_FILES = re.compile(r"(manifest\.json|chunk-\d{6}\.nc|\.chunk-\d{6}\.nc\.\d+\.tmp|manifest\.tmp)$")


class StoreWarning(UserWarning):
    """A stored chunk or result is not used (damaged, misplaced or computed by other code)."""


def parts_directory(store) -> Path:
    """Folder holding the finished chunks of the sweep whose result is ``store``."""
    store = Path(store)
    return store.with_name(store.name + ".parts")


def version() -> str:
    """The package version recorded with a sweep (the one call site of the version look-up).

    Provenance only: what decides whether stored numbers are reused is
    :func:`code_fingerprint`, which sees uncommitted edits too.
    """
    from ..io import version_info

    v = version_info()  # release, commit and dirty state
    return f"{v.version} (commit {v.commit}{', dirty' if v.dirty else ''})"


def check_output_path(store: Path) -> None:
    """Refuse, before any work, an output that cannot be written: a folder, a read-only place."""
    if store.is_dir():
        raise ValueError(f"output {store} is a directory; give the name of a NetCDF file")
    parent = store.parent
    while not parent.exists():
        parent = parent.parent
    if not parent.is_dir():
        raise ValueError(f"output {store}: {parent} is a file, not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ValueError(f"output {store}: the directory {parent} is not writable")
    parts = parts_directory(store)
    if parts.exists() and not (parts.is_dir() and os.access(parts, os.W_OK | os.X_OK)):
        raise ValueError(f"output {store}: {parts} exists and is not a writable directory")


def _checksum(values: np.ndarray, status: np.ndarray) -> str:
    h = hashlib.sha256(np.ascontiguousarray(values, "<f8").tobytes())
    h.update(np.ascontiguousarray(status, "i1").tobytes())
    return h.hexdigest()


class Store:
    """The store of one sweep at ``path`` (see the module docstring)."""

    def __init__(self, path, inputs: str, chunk_size: int, n_cases: int):
        self.path = Path(path)
        self.parts = parts_directory(self.path)
        self.inputs, self.code = inputs, code_fingerprint()
        self.signature = hashlib.sha256(f"{inputs}:{self.code}".encode()).hexdigest()
        self.chunk_size, self.n_cases = chunk_size, n_cases
        self.info = {"format": FORMAT, "inputs": inputs, "code": self.code, "version": version(),
                     "chunk_size": chunk_size, "cases": n_cases}

    # ---------------------------------------------------------------- the result file
    def finished(self, overwrite: bool):
        """The finished result if ``path`` holds this very sweep, else None.

        Raises ValueError if ``path`` holds something else and ``overwrite`` is false.
        """
        check_output_path(self.path)
        if not self.path.exists():
            return None
        try:
            with xr.open_dataset(self.path, engine="netcdf4") as ds:
                attrs = dict(ds.attrs)
        except Exception:
            attrs = None
        if attrs is not None and attrs.get("sweep_signature") == self.signature:
            from ..io import load_results

            return None if self.parts.exists() else load_results(self.path)
        if attrs is not None and attrs.get("sweep_inputs") == self.inputs:
            warnings.warn(f"{self.path} holds this sweep computed by other trackdeg code "
                          f"(version {attrs.get('trackdeg_version', '?')}); recomputing it", StoreWarning,
                          stacklevel=3)
            return None
        if not overwrite:
            what = ("is not a NetCDF file" if attrs is None else "holds another sweep" if "sweep_inputs" in attrs
                    or "sweep_signature" in attrs else "is not a trackdeg sweep result")
            raise ValueError(f"{self.path} exists and {what}; choose another output or pass "
                             "overwrite=True (--overwrite) to replace it when the sweep is done")
        return None

    # ----------------------------------------------------------------- the parts folder
    def _own(self) -> bool:
        return self.parts.is_dir() and all(_OWN_FILES.fullmatch(p.name) and p.is_file()
                                           for p in self.parts.iterdir())

    def _clear(self) -> None:
        """Remove the parts folder, which holds only files of a sweep store."""
        for p in self.parts.iterdir():
            p.unlink()
        self.parts.rmdir()

    def open(self, overwrite: bool) -> None:
        """Create the parts folder, or check the one on disk is this sweep's (see the module docstring)."""
        manifest = self.parts / "manifest.json"
        if self.parts.exists():
            if not self._own():
                foreign = sorted(p.name for p in self.parts.iterdir() if not _OWN_FILES.fullmatch(p.name))
                raise ValueError(f"{self.parts} is not a trackdeg sweep store (it holds {foreign[:3]}); "
                                 "it is left alone: move it away or choose another output")
            try:
                old = json.loads(manifest.read_text())
            except (OSError, ValueError):
                old = {}
            same_sweep = (old.get("format") == FORMAT and old.get("inputs") == self.inputs
                          and old.get("chunk_size") == self.chunk_size and old.get("cases") == self.n_cases)
            if same_sweep and old.get("code") != self.code:
                warnings.warn(f"the chunks in {self.parts} were computed by other trackdeg code (version "
                              f"{old.get('version', '?')}, sources {old.get('code', '?')}, now {self.code}); "
                              "recomputing them", StoreWarning, stacklevel=3)
                self._clear()
            elif not same_sweep:
                if not overwrite:
                    raise ValueError(
                        f"{self.parts} holds the chunks of a different sweep (or is damaged); rerun the "
                        "same sweep to resume it, or pass overwrite=True (--overwrite) to discard them")
                self._clear()
        self.parts.mkdir(parents=True, exist_ok=True)
        if not manifest.exists():
            tmp = self.parts / "manifest.tmp"
            tmp.write_text(json.dumps(self.info))
            os.replace(tmp, manifest)

    def chunk_path(self, index: int) -> Path:
        return self.parts / f"chunk-{index:06d}.nc"

    def write(self, result: ChunkResult) -> None:
        """Write one finished chunk atomically, with its index, first case and checksum."""
        path = self.chunk_path(result.index)
        tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
        attrs = {"index": result.index, "start": result.index * self.chunk_size, "signature": self.signature,
                 "checksum": _checksum(result.values, result.status), "convergence": result.convergence,
                 "failure": result.failure}
        ds = xr.Dataset({"values": (("case", "output"), result.values), "status": ("case", result.status)},
                        attrs=attrs)
        try:
            ds.to_netcdf(tmp, engine="netcdf4")
            os.replace(tmp, path)
        finally:
            with contextlib.suppress(FileNotFoundError):
                tmp.unlink()

    def read(self, index: int, rows: int, cols: int) -> ChunkResult | None:
        """Chunk ``index`` if on disk and sound, else None (a damaged or misplaced one with a message)."""
        path = self.chunk_path(index)
        if not path.exists():
            return None
        problem = None
        try:
            with xr.open_dataset(path, engine="netcdf4") as ds:
                attrs = dict(ds.attrs)
                values, status = ds["values"].values, ds["status"].values.astype(np.int8)
        except Exception as exc:  # unreadable: recomputed
            problem, attrs = f"unreadable ({type(exc).__name__})", {}
        if problem is None:
            if attrs.get("signature") != self.signature:
                problem = "from another sweep or other code"
            elif attrs.get("index") != index or attrs.get("start") != index * self.chunk_size:
                problem = f"misplaced (it holds chunk {attrs.get('index')})"
            elif values.shape != (rows, cols) or status.shape != (rows,):
                problem = f"of the wrong shape {values.shape}"
            elif attrs.get("checksum") != _checksum(values, status):
                problem = "damaged (checksum mismatch)"
        if problem is not None:
            warnings.warn(f"{path.name} in {self.parts} is {problem}; recomputing it", StoreWarning, stacklevel=3)
            path.unlink()
            return None
        return ChunkResult(index, values, status, str(attrs.get("convergence", "")),
                           str(attrs.get("failure", "")), self.code)

    def finish(self, ds: xr.Dataset) -> xr.Dataset:
        """Write the consolidated result atomically, remove the parts, return the result as read back."""
        from ..io import load_results, save_results

        ds.attrs.update(sweep_signature=self.signature, sweep_inputs=self.inputs, sweep_code=self.code)
        save_results(ds, self.path)
        shutil.rmtree(self.parts, ignore_errors=True)
        return load_results(self.path)
