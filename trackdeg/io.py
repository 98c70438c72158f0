"""Reading and writing trackdeg results as self-describing NetCDF4 files.

Every result file carries ``units`` and ``long_name`` on all variables and
coordinates, plus global provenance attributes (package version, git commit,
creation time and the parameters of the run). Complex variables are stored as
real arrays with a trailing dimension ``part`` = ``["re", "im"]`` because
NetCDF4 has no portable complex type; :func:`load_results` reassembles them.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import importlib.metadata
import numbers
import os
import subprocess
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

__all__ = ["save_results", "load_results", "COMPLEX_DIM", "COMPLEX_CONVENTION"]

COMPLEX_DIM = "part"
COMPLEX_PARTS = ("re", "im")
COMPLEX_CONVENTION = (
    "complex values stored as a real array with trailing dimension "
    "'part' = ['re', 'im'] holding the real and imaginary parts"
)
REQUIRED_ATTRS = ("units", "long_name")


def _package_version() -> str:
    """Return the installed version of trackdeg.

    Returns
    -------
    str
        Version string from the package metadata, or ``"unknown"`` when
        trackdeg is not installed.
    """
    try:
        return importlib.metadata.version("trackdeg")
    except importlib.metadata.PackageNotFoundError:
        return "unknown"


def _git_commit() -> str:
    """Return the commit hash of the repository holding this package.

    Returns
    -------
    str
        Output of ``git rev-parse HEAD`` run in the package folder, or
        ``"unknown"`` when git is missing, the folder is not a repository or
        the repository has no commit yet.
    """
    try:
        proc = subprocess.run(
            ["git", "rev-parse", "HEAD"],
            cwd=Path(__file__).resolve().parent,
            capture_output=True,
            text=True,
            timeout=10,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    commit = proc.stdout.strip()
    if proc.returncode != 0 or not commit:
        return "unknown"
    return commit


def _attr_value(value: Any) -> Any:
    """Convert a parameter value into a NetCDF attribute value.

    Parameters
    ----------
    value : object
        Parameter value.

    Returns
    -------
    int, float, str or numpy.ndarray
        Booleans become ``0``/``1``, numbers stay numbers, ``None`` becomes
        ``"None"``, sequences of numbers become numeric arrays and anything
        else becomes its ``str``.
    """
    if isinstance(value, np.generic):
        value = value.item()
    if value is None:
        return "None"
    if isinstance(value, bool):
        return int(value)
    if isinstance(value, numbers.Integral):
        return int(value)
    if isinstance(value, numbers.Real):
        return float(value)
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple, np.ndarray)):
        arr = np.asarray(value)
        if arr.dtype.kind == "b":
            return arr.astype(np.int64)
        if arr.dtype.kind in "iuf" and arr.ndim == 1:
            return arr
    return str(value)


def _check_metadata(dataset: xr.Dataset) -> None:
    """Check that every variable and coordinate is documented.

    Parameters
    ----------
    dataset : xarray.Dataset
        Dataset to check.

    Raises
    ------
    ValueError
        If a data variable or coordinate lacks a ``units`` or ``long_name``
        attribute; the message names the variable and the missing attributes.
    """
    for name, var in dataset.variables.items():
        missing = [a for a in REQUIRED_ATTRS if a not in var.attrs]
        if missing:
            kind = "coordinate" if name in dataset.coords else "data variable"
            raise ValueError(
                f"{kind} {name!r} is missing attribute(s) {', '.join(missing)}"
            )


def _encode_complex(dataset: xr.Dataset) -> xr.Dataset:
    """Split complex variables into a trailing real/imaginary dimension.

    Parameters
    ----------
    dataset : xarray.Dataset
        Dataset possibly holding complex data variables or coordinates.

    Returns
    -------
    xarray.Dataset
        Copy of ``dataset`` in which each complex variable is real with a
        trailing ``part`` dimension and a ``complex_convention`` attribute.

    Raises
    ------
    ValueError
        If the dataset already uses the ``part`` dimension name or holds a
        complex dimension coordinate.
    """
    complex_names = [
        name for name, var in dataset.variables.items() if var.dtype.kind == "c"
    ]
    if not complex_names:
        return dataset.copy()
    if COMPLEX_DIM in dataset.dims or COMPLEX_DIM in dataset.variables:
        raise ValueError(
            f"dimension name {COMPLEX_DIM!r} is reserved for complex variables"
        )
    out = dataset.copy()
    for name in complex_names:
        if name in dataset.dims:
            raise ValueError(f"dimension coordinate {name!r} cannot be complex")
        var = dataset[name]
        parts = xr.concat(
            [var.real, var.imag],
            dim=xr.DataArray(list(COMPLEX_PARTS), dims=COMPLEX_DIM),
        ).transpose(..., COMPLEX_DIM)
        parts = parts.drop_vars(COMPLEX_DIM)
        parts.attrs = dict(var.attrs, complex_convention=COMPLEX_CONVENTION)
        parts.encoding = {}
        if name in dataset.coords:
            out = out.drop_vars(name).assign_coords({name: parts})
        else:
            out[name] = parts
    out = out.assign_coords(
        {
            COMPLEX_DIM: (
                COMPLEX_DIM,
                np.array(COMPLEX_PARTS, dtype=object),
                {"units": "1", "long_name": "real (re) or imaginary (im) part"},
            )
        }
    )
    return out


def _fsync_directory(directory: Path) -> None:
    """Flush a directory entry to disk where the platform allows it.

    Parameters
    ----------
    directory : pathlib.Path
        Directory whose entries were changed.
    """
    with contextlib.suppress(OSError):
        fd = os.open(directory, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


def save_results(
    dataset: xr.Dataset,
    path: str | os.PathLike,
    parameters: dict | None = None,
) -> Path:
    """Write a results dataset to NetCDF4 atomically.

    The dataset is written to a temporary file in the target directory,
    flushed to disk, given mode ``0o644`` and moved over ``path`` with
    :func:`os.replace`. If anything fails the temporary file is removed and
    a previous file at ``path`` is left untouched.

    Parameters
    ----------
    dataset : xarray.Dataset
        Results to store. Every data variable and coordinate must carry
        ``units`` and ``long_name`` attributes.
    path : str or os.PathLike
        Target file. Missing parent directories are created.
    parameters : dict, optional
        Run parameters, stored as global attributes ``param_<name>``.
        Numbers stay numbers, booleans become integers, ``None`` becomes the
        string ``"None"``.

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ValueError
        If a variable or coordinate lacks ``units`` or ``long_name``.

    Notes
    -----
    Global attributes added: ``trackdeg_version``, ``git_commit``,
    ``created`` (UTC, ISO 8601) and one ``param_<name>`` per parameter.
    Complex variables are stored as real arrays with a trailing dimension
    ``part`` = ``["re", "im"]``; see :func:`load_results`.
    """
    if not isinstance(dataset, xr.Dataset):
        raise TypeError(f"expected an xarray.Dataset, got {type(dataset).__name__}")
    _check_metadata(dataset)
    out = _encode_complex(dataset)
    attrs = dict(dataset.attrs)
    attrs["trackdeg_version"] = _package_version()
    attrs["git_commit"] = _git_commit()
    attrs["created"] = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    if COMPLEX_DIM in out.dims:
        attrs["complex_convention"] = COMPLEX_CONVENTION
    for name, value in (parameters or {}).items():
        attrs[f"param_{name}"] = _attr_value(value)
    out.attrs = attrs

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp_name = tempfile.mkstemp(
        prefix=f".{path.name}.", suffix=".tmp", dir=path.parent
    )
    os.close(fd)
    tmp = Path(tmp_name)
    try:
        out.to_netcdf(tmp, engine="netcdf4", format="NETCDF4")
        with open(tmp, "rb+") as fh:
            os.fsync(fh.fileno())
        os.chmod(tmp, 0o644)
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()
        raise
    _fsync_directory(path.parent)
    return path


def load_results(path: str | os.PathLike) -> xr.Dataset:
    """Read a results file written by :func:`save_results`.

    Parameters
    ----------
    path : str or os.PathLike
        NetCDF4 file to read.

    Returns
    -------
    xarray.Dataset
        Dataset loaded into memory (the file is closed). Variables with a
        ``part`` dimension are reassembled into complex arrays and the
        ``part`` coordinate is dropped when no variable uses it any more.
    """
    with xr.open_dataset(path, engine="netcdf4") as handle:
        ds = handle.load()
    if COMPLEX_DIM not in ds.dims:
        return ds
    for name in list(ds.variables):
        var = ds[name]
        if name == COMPLEX_DIM or COMPLEX_DIM not in var.dims:
            continue
        values = var.sel({COMPLEX_DIM: COMPLEX_PARTS[0]}, drop=True) + 1j * var.sel(
            {COMPLEX_DIM: COMPLEX_PARTS[1]}, drop=True
        )
        attrs = {k: v for k, v in var.attrs.items() if k != "complex_convention"}
        values.attrs = attrs
        if name in ds.coords:
            ds = ds.drop_vars(name).assign_coords({name: values})
        else:
            ds[name] = values
    if not any(COMPLEX_DIM in v.dims for n, v in ds.variables.items() if n != COMPLEX_DIM):
        ds = ds.drop_vars(COMPLEX_DIM)
    ds.attrs.pop("complex_convention", None)
    return ds
