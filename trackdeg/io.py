"""Reading and writing trackdeg results as self-describing NetCDF4 files.

A chapter's results are one file: a single :class:`xarray.Dataset`, or several
in groups (an :class:`xarray.DataTree`, or a mapping ``{group: Dataset}``), each
group as it was computed, with no renaming to merge. Every variable and
coordinate carries ``units`` (UDUNITS) and ``long_name``; every group records
the track, wheel and numerics it was solved with (:func:`run_attributes`); the
root carries CF global attributes (``Conventions``, ``title``, ``source``,
``references``, ``history``) and the provenance of the code
(:func:`version_info`: release, commit, dirty state).

Complex variables are stored as real arrays with a trailing dimension
``part`` = ``["re", "im"]`` because NetCDF4 has no portable complex type;
:func:`load_results` and :func:`load_tree` reassemble them. Every file is
written through :func:`atomic_write` (:mod:`trackdeg.files`): a reader sees
the old file or the new one, never half of one.
"""

from __future__ import annotations

import dataclasses
import datetime as _dt
import json
import numbers
import os
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from .files import atomic_write, check_writable
from .provenance import VersionInfo, version_info

__all__ = ["save_results", "add_groups", "load_results", "load_tree", "atomic_write", "check_writable",
           "reuse_results", "run_attributes", "track_label", "version_info", "VersionInfo", "COMPLEX_DIM",
           "COMPLEX_CONVENTION", "CONVENTIONS", "REFERENCES"]

COMPLEX_DIM = "part"
COMPLEX_PARTS = ("re", "im")
COMPLEX_CONVENTION = (
    "complex values stored as a real array with trailing dimension "
    "'part' = ['re', 'im'] holding the real and imaginary parts"
)
REQUIRED_ATTRS = ("units", "long_name")
CONVENTIONS = "CF-1.11"
REFERENCES = ("Sadri, M. and Steenbergen, M. (2018): Effects of railway track design on the expected "
              "degradation: parametric study on energy dissipation. Journal of Sound and Vibration 419, "
              "281-301, doi:10.1016/j.jsv.2018.01.029")
SOURCE = "trackdeg {version}: frequency-domain model of a moving wheel on a rail on discrete periodic supports"


# ----------------------------------------------------------------------------- attributes
def _attr_value(value: Any) -> Any:
    """A parameter value as a NetCDF attribute value.

    Booleans become 0/1, numbers stay numbers, ``None`` becomes ``"None"``,
    sequences of numbers become numeric arrays, anything else its ``str``.
    """
    if isinstance(value, np.generic):
        value = value.item()
    if value is None:
        return "None"
    if isinstance(value, (bool, numbers.Integral)):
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


def track_label(track, wheel=None) -> str:
    """The track's name, followed by every parameter in which it (and ``wheel``) differs from the nominal.

    Parameters
    ----------
    track : Track
        The track; when it bears the nominal track's name, its fields (and
        those of ``wheel``) are compared with :data:`trackdeg.NOMINAL_TRACK`
        (and :data:`trackdeg.NOMINAL_WHEEL`).
    wheel : Wheel, optional
        The wheel run with it.

    Returns
    -------
    str
        ``"nominal"``, or ``"nominal, k_p = 200 MN/m"`` (symbols and display
        units of :data:`trackdeg.PARAMETERS`); another name unchanged.
    """
    from .parameters import NOMINAL_TRACK, NOMINAL_WHEEL, PARAMETERS, TRACK_PARAMETERS, WHEEL_PARAMETERS

    if track.name != NOMINAL_TRACK.name:
        return track.name
    pairs = [(n, getattr(track, n), getattr(NOMINAL_TRACK, n)) for n in TRACK_PARAMETERS]
    if wheel is not None:
        pairs += [(n, getattr(wheel, n), getattr(NOMINAL_WHEEL, n)) for n in WHEEL_PARAMETERS]
    changed = []
    for name, value, nominal in pairs:
        if isinstance(value, numbers.Real) and isinstance(nominal, numbers.Real) and value != nominal:
            info = PARAMETERS[name]
            unit = info.display_units or info.units
            unit = "" if unit in ("1", "–", "") else f" {unit}"
            changed.append(f"{info.plain_symbol} = {info.display(value):.4g}{unit}")
    return ", ".join([track.name, *changed])


def run_attributes(track=None, wheel=None, numerics=None, beam: str | None = None) -> dict[str, Any]:
    """Attributes recording what a result was solved with.

    Parameters
    ----------
    track : Track, optional
        Its parameters as attributes named like the fields (SI units, see
        :data:`trackdeg.UNITS`) and ``track_name`` (:func:`track_label`).
    wheel : Wheel, optional
        Its parameters (the contact stiffness resolved).
    numerics : Numerics, optional
        Its fields as ``numerics_<field>`` (``"None"`` where derived).
    beam : str, optional
        The beam theory, ``beam``.

    Returns
    -------
    dict
        Attribute name -> NetCDF attribute value.
    """
    from .parameters import TRACK_PARAMETERS, WHEEL_PARAMETERS

    out: dict[str, Any] = {}
    if track is not None:
        out.update({n: getattr(track, n) for n in TRACK_PARAMETERS}, track_name=track_label(track, wheel))
    if wheel is not None:
        out.update({n: getattr(wheel, n) for n in WHEEL_PARAMETERS})
    if numerics is not None:
        out.update({f"numerics_{f.name}": _attr_value(getattr(numerics, f.name))
                    for f in dataclasses.fields(numerics)})
    if beam is not None:
        out["beam"] = beam
    return {k: _attr_value(v) for k, v in out.items()}


# ----------------------------------------------------------------------------- datasets
def _check_metadata(dataset: xr.Dataset, group: str = "/") -> None:
    """Raise ValueError naming a variable or coordinate without ``units`` or ``long_name``."""
    for name, var in dataset.variables.items():
        missing = [a for a in REQUIRED_ATTRS if a not in var.attrs]
        if missing:
            kind = "coordinate" if name in dataset.coords else "data variable"
            where = "" if group == "/" else f" of group {group!r}"
            raise ValueError(f"{kind} {name!r}{where} is missing attribute(s) {', '.join(missing)}")


def _encode_complex(dataset: xr.Dataset) -> xr.Dataset:
    """A copy of ``dataset`` with each complex variable split along a trailing ``part`` dimension."""
    complex_names = [name for name, var in dataset.variables.items() if var.dtype.kind == "c"]
    if not complex_names:
        return dataset.copy()
    if COMPLEX_DIM in dataset.dims or COMPLEX_DIM in dataset.variables:
        raise ValueError(f"dimension name {COMPLEX_DIM!r} is reserved for complex variables")
    out = dataset.copy()
    for name in complex_names:
        if name in dataset.dims:
            raise ValueError(f"dimension coordinate {name!r} cannot be complex")
        var = dataset[name]
        parts = xr.concat([var.real, var.imag], dim=xr.DataArray(list(COMPLEX_PARTS), dims=COMPLEX_DIM))
        parts = parts.transpose(..., COMPLEX_DIM).drop_vars(COMPLEX_DIM)
        parts.attrs = dict(var.attrs, complex_convention=COMPLEX_CONVENTION)
        parts.encoding = {}
        if name in dataset.coords:
            out = out.drop_vars(name).assign_coords({name: parts})
        else:
            out[name] = parts
    part = (COMPLEX_DIM, np.array(COMPLEX_PARTS, dtype=object),
            {"units": "1", "long_name": "real (re) or imaginary (im) part"})
    out = out.assign_coords({COMPLEX_DIM: part})
    out.attrs["complex_convention"] = COMPLEX_CONVENTION
    return out


def _decode_complex(ds: xr.Dataset) -> xr.Dataset:
    """Reassemble the variables :func:`_encode_complex` split."""
    if COMPLEX_DIM not in ds.dims:
        return ds
    for name in list(ds.variables):
        var = ds[name]
        if name == COMPLEX_DIM or COMPLEX_DIM not in var.dims:
            continue
        values = (var.sel({COMPLEX_DIM: COMPLEX_PARTS[0]}, drop=True)
                  + 1j * var.sel({COMPLEX_DIM: COMPLEX_PARTS[1]}, drop=True))
        values.attrs = {k: v for k, v in var.attrs.items() if k != "complex_convention"}
        if name in ds.coords:
            ds = ds.drop_vars(name).assign_coords({name: values})
        else:
            ds[name] = values
    if not any(COMPLEX_DIM in v.dims for n, v in ds.variables.items() if n != COMPLEX_DIM):
        ds = ds.drop_vars(COMPLEX_DIM)
    ds.attrs.pop("complex_convention", None)
    return ds


def _as_groups(results) -> dict[str, xr.Dataset]:
    """``{path: Dataset}`` of a Dataset (the root), a DataTree or a mapping of Datasets."""
    if isinstance(results, xr.Dataset):
        return {"/": results}
    if isinstance(results, xr.DataTree):
        return {node.path: node.to_dataset(inherit=False) for node in results.subtree}
    if isinstance(results, Mapping):
        groups = {"/": xr.Dataset()}
        for name, ds in results.items():
            if not isinstance(ds, xr.Dataset):
                raise TypeError(f"group {name!r}: expected an xarray.Dataset, got {type(ds).__name__}")
            key = "/" + str(name).strip("/")
            if key == "/":
                groups["/"] = ds
            else:
                groups[key] = ds
        return groups
    raise TypeError(f"expected an xarray.Dataset, DataTree or mapping of Datasets, got {type(results).__name__}")


def save_results(results, path: str | os.PathLike, parameters: Mapping | None = None, *,
                 track=None, wheel=None, numerics=None, beam: str | None = None,
                 title: str | None = None) -> Path:
    """Write a chapter's results to one NetCDF4 file, atomically (:func:`atomic_write`).

    Parameters
    ----------
    results : xarray.Dataset, xarray.DataTree or mapping of str to xarray.Dataset
        One dataset (written as the root group) or several, each written as a
        group under its name, as computed (no renaming to merge). Every data
        variable and coordinate must carry ``units`` and ``long_name``.
    path : str or os.PathLike
        Target file. Missing parent folders are created.
    parameters : mapping, optional
        The run's inputs (a chapter's ``parameters`` cell), stored on the root
        as ``param_<name>``.
    track, wheel, numerics, beam : optional
        What the results were solved with (:func:`run_attributes`); added to
        every group that does not record its own value of an attribute, except
        the parameters a group names in its ``swept`` or ``varied`` attribute.
    title : str, optional
        CF ``title``; default the root dataset's ``title`` attribute.

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ValueError
        If a variable or coordinate lacks ``units`` or ``long_name`` (nothing
        is written).

    Notes
    -----
    Root attributes added: ``Conventions``, ``title``, ``source``,
    ``references`` (the paper's DOI), ``history`` (appended to a history
    already present), ``created`` (UTC, ISO 8601), the :class:`VersionInfo`
    attributes ``trackdeg_version``, ``trackdeg_release``, ``git_commit`` and
    ``git_dirty``, and one ``param_<name>`` per parameter.
    """
    groups = _as_groups(results)
    for name, ds in groups.items():
        _check_metadata(ds, name)
    solved = run_attributes(track, wheel, numerics, beam)
    encoded = {}
    for name, ds in groups.items():
        out = _encode_complex(ds)
        varied = set(str(ds.attrs.get("swept", "")).split()) | set(str(ds.attrs.get("varied", "")).split())
        fill = {k: v for k, v in solved.items() if k not in varied}
        out.attrs = {k: _attr_value(v) for k, v in {**fill, **out.attrs}.items()}
        encoded[name] = out
    root = encoded["/"]
    info = version_info()
    now = _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
    state = {True: " (dirty work tree)", False: "", None: " (work tree state unknown)"}[info.dirty]
    history = f"{now} written by trackdeg {info.version} at commit {info.commit}{state}"
    attrs = {"Conventions": CONVENTIONS, "title": title or root.attrs.get("title", "trackdeg results"),
             "source": SOURCE.format(version=info.version), "references": REFERENCES,
             "history": "\n".join(filter(None, [root.attrs.get("history"), history])),
             "created": now, **info.attrs}
    root.attrs = {**root.attrs, **attrs,
                  **{f"param_{k}": _attr_value(v) for k, v in (parameters or {}).items()}}
    tree = xr.DataTree.from_dict(encoded)

    def write(tmp: Path) -> None:
        if len(encoded) == 1:
            root.to_netcdf(tmp, engine="netcdf4", format="NETCDF4")
        else:
            tree.to_netcdf(tmp, engine="netcdf4", format="NETCDF4")

    return atomic_write(path, write)


def add_groups(path: str | os.PathLike, groups: Mapping[str, xr.Dataset]) -> Path:
    """Add groups to a file written by :func:`save_results`, atomically.

    For what a chapter computes after its save call (e.g. the verdicts on the
    paper's claims). The file's other groups are kept as they are; each new
    group records the run the root records (track, wheel, numerics, beam),
    and the root's ``history`` says which groups were added.

    Parameters
    ----------
    path : str or os.PathLike
        An existing results file.
    groups : mapping of str to xarray.Dataset
        Group name (not the root) -> Dataset; every variable and coordinate
        must carry ``units`` and ``long_name``. A group of that name is replaced.

    Returns
    -------
    pathlib.Path
        The path written.

    Raises
    ------
    ValueError
        If a group is the root or lacks metadata (nothing is written).
    FileNotFoundError
        If ``path`` does not exist.
    """
    if not Path(path).is_file():
        raise FileNotFoundError(f"no results file {path}: write it with save_results first")
    added = {}
    for name, ds in groups.items():
        key = "/" + str(name).strip("/")
        if key == "/":
            raise ValueError("add_groups adds groups; the root is written by save_results")
        _check_metadata(ds, key)
        added[key] = ds
    with xr.open_datatree(path, engine="netcdf4") as handle:
        stored = {node.path: node.to_dataset(inherit=False).load() for node in handle.subtree}
    from .parameters import TRACK_PARAMETERS, WHEEL_PARAMETERS

    solved = {*TRACK_PARAMETERS, *WHEEL_PARAMETERS, "track_name", "beam"}
    run = {k: v for k, v in stored["/"].attrs.items() if k in solved or k.startswith("numerics_")}
    for key, ds in added.items():
        out = _encode_complex(ds)
        out.attrs = {k: _attr_value(v) for k, v in {**run, **out.attrs}.items()}
        stored[key] = out
    info, now = version_info(), _dt.datetime.now(_dt.UTC).isoformat(timespec="seconds")
    line = f"{now} group(s) {', '.join(k.strip('/') for k in added)} added by trackdeg {info.version}"
    stored["/"].attrs["history"] = "\n".join(filter(None, [stored["/"].attrs.get("history"), line]))
    tree = xr.DataTree.from_dict(stored)
    return atomic_write(path, lambda tmp: tree.to_netcdf(tmp, engine="netcdf4", format="NETCDF4"))


def load_results(path: str | os.PathLike, group: str | None = None) -> xr.Dataset:
    """Read one group (default the root) of a file written by :func:`save_results`.

    Parameters
    ----------
    path : str or os.PathLike
        NetCDF4 file to read.
    group : str, optional
        Group name; default the root group.

    Returns
    -------
    xarray.Dataset
        Loaded into memory (the file is closed), complex variables reassembled.
    """
    with xr.open_dataset(path, engine="netcdf4", group=group) as handle:
        ds = handle.load()
    return _decode_complex(ds)


def load_tree(path: str | os.PathLike) -> xr.DataTree:
    """Read every group of a file written by :func:`save_results`.

    Parameters
    ----------
    path : str or os.PathLike
        NetCDF4 file to read.

    Returns
    -------
    xarray.DataTree
        Loaded into memory, complex variables reassembled; ``tree["name"]``
        is the group ``name``, ``tree["name"].to_dataset()`` its Dataset.
    """
    with xr.open_datatree(path, engine="netcdf4") as handle:
        groups = {node.path: _decode_complex(node.to_dataset(inherit=False).load()) for node in handle.subtree}
    return xr.DataTree.from_dict(groups)


def _differs(stored: Any, wanted: Any) -> bool:
    """Whether an attribute read back from a file differs from the value a run would record."""
    if isinstance(stored, str) or isinstance(wanted, str):
        return str(stored) != str(wanted)
    stored, wanted = np.atleast_1d(stored), np.atleast_1d(wanted)
    return stored.shape != wanted.shape or not np.allclose(stored, wanted, rtol=1e-12, atol=0.0)


def _mismatch(ds: xr.Dataset, wanted: Mapping[str, Any], numerics, coords: Mapping) -> tuple[str, dict]:
    """The first way ``ds`` was not solved as ``wanted`` ('' if none), and the positions of ``coords`` in it."""
    varied = set(str(ds.attrs.get("swept", "")).split()) | set(str(ds.attrs.get("varied", "")).split())
    for name, value in wanted.items():  # the track's name is a label, not what was solved
        if name not in varied | {"track_name"} and (name not in ds.attrs or _differs(ds.attrs[name], value)):
            return f"{name} = {ds.attrs.get(name, 'not recorded')} there, {value} here", {}
    if dataclasses.is_dataclass(numerics) and "numerics" in ds.attrs:
        if json.loads(ds.attrs["numerics"]) != json.loads(json.dumps(dataclasses.asdict(numerics))):
            return f"numerics {ds.attrs['numerics']} there, {dataclasses.asdict(numerics)} here", {}
    where = {}
    for name, values in coords.items():
        stored = ds[name].values if name in ds.coords else np.array([])
        hits = [np.flatnonzero(np.isclose(stored, v, rtol=1e-12, atol=0.0)) for v in np.atleast_1d(values)]
        if not all(hit.size for hit in hits):
            return f"{name} does not hold every value asked for", {}
        where[name] = [int(hit[0]) for hit in hits]
    return "", where


def reuse_results(path: str | os.PathLike, group: str, compute: Callable[[], xr.Dataset], *, track=None,
                  wheel=None, numerics=None, beam: str | None = None,
                  coords: Mapping | None = None) -> tuple[xr.Dataset, str]:
    """Another chapter's stored group if it was solved as asked, else ``compute()``.

    The group is used only when it records the same track, wheel, numerics and
    beam as :func:`run_attributes` would for this run (a parameter named in its
    ``swept`` or ``varied`` attribute excepted) and its coordinates hold every
    value of ``coords``; it is then returned at those values. A missing file
    or group, or any difference, computes the result instead.

    Parameters
    ----------
    path : str or os.PathLike
        Results file of the other chapter (:func:`save_results`).
    group : str
        Group of that file.
    compute : callable
        Returns the result when the stored one cannot be used.
    track, wheel, numerics, beam : optional
        What this run solves with.
    coords : mapping, optional
        Coordinate name -> the values this run needs (e.g. ``{"speed": speeds}`` [m/s]).

    Returns
    -------
    dataset : xarray.Dataset
        Read or computed.
    note : str
        Where it comes from, and why it was computed if it was.
    """
    where = f"{Path(path).name}, group {group}"
    try:
        stored = load_results(path, group)
    except OSError:  # no such file or group
        return compute(), f"computed here ({where} not found)"
    reason, positions = _mismatch(stored, run_attributes(track, wheel, numerics, beam), numerics, coords or {})
    if reason:
        return compute(), f"computed here ({where} was solved otherwise: {reason})"
    return stored.isel(positions), f"read from {where}"
