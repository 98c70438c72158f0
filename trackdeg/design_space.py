"""Design-space sweeps at scale: grids and samples of cases on Dask, resumable, with progress.

One *case* is one track, wheel and speed: ``solve`` then the requested outputs
(E_b/c_b by default). :func:`sweep` evaluates many cases, either over the outer
product of swept values (a grid) or over an explicit list of cases (a sample,
e.g. for Sobol indices), and returns a labelled :class:`xarray.Dataset`.

Execution
---------
Cases are grouped in *chunks* of contiguous cases; one chunk is one Dask task
that evaluates its cases one after the other, so a worker holds the frequency
grid of a single case at a time and a task returns only a few floats per case.
Tasks go to a :class:`dask.distributed.Client`: the one given (or the
scheduler at the address given), or else a temporary local cluster with one
single-threaded worker process per core; every solve runs BLAS on one thread
(:func:`trackdeg.moving.one_blas_thread`), so the worker processes do not
oversubscribe the cores. Small sweeps (or ``client="serial"``) run in-process.

Resume
------
With ``store="out.nc"`` every finished chunk is written atomically to
``out.nc.parts/chunk-NNNNNN.nc`` as it arrives (by the client, so a remote
cluster needs no shared file system); at the end the chunks are consolidated
into the single NetCDF file ``out.nc`` and the parts are removed. Rerunning the
same sweep skips the chunks already on disk, so a killed run loses at most the
chunks in flight; rerunning a finished sweep just reads ``out.nc``. A
signature of the sweep (parameters, values, numerics, outputs, chunk size)
guards against mixing chunks of different sweeps.
"""

from __future__ import annotations

import contextlib
import dataclasses
import hashlib
import json
import math
import os
import shutil
import sys
import warnings
from pathlib import Path

import numpy as np
import xarray as xr

from .moving import DEFAULT_NUMERICS, SPEED_UNIT_WARNING, ConvergenceWarning, Numerics, check_speed
from .parametric import VARIABLES, evaluate
from .parameters import NOMINAL_TRACK, NOMINAL_WHEEL, UNITS, Track, Wheel, parameters_dict, with_parameters
from .rail import check_beam

__all__ = ["sweep", "OUTPUTS", "LONG_NAMES", "default_chunk_size", "parts_directory", "worker_environment"]

OUTPUTS = VARIABLES
"""Quantities a sweep can return: name -> (units, long_name). ``error_estimate``
is always returned."""

LONG_NAMES = {
    "speed": "train speed",
    "speed_kmh": "train speed",
    "bending_stiffness": "rail bending stiffness EI",
    "mass_per_length": "rail mass per unit length rho A",
    "shear_coefficient": "Timoshenko shear coefficient kappa",
    "youngs_modulus": "Young's modulus of the rail steel",
    "shear_modulus": "shear modulus of the rail steel",
    "density": "density of the rail steel",
    "pad_stiffness": "railpad stiffness k_p",
    "pad_damping": "railpad damping c_p",
    "sleeper_mass": "sleeper mass per rail M_s",
    "sleeper_spacing": "sleeper spacing l_s",
    "ballast_stiffness": "ballast/subgrade stiffness k_b",
    "ballast_damping": "ballast/subgrade damping c_b",
    "wheel_mass": "unsprung wheel mass m_w",
    "wheel_load": "static wheel load Q",
    "contact_stiffness": "linearised Hertz contact stiffness k_H",
}
"""Descriptive ``long_name`` of every parameter a sweep can vary."""

_SPEED_UNITS = {"speed": ("m s-1", 1.0), "speed_kmh": ("km h-1", 1 / 3.6)}
_PARAMETERS = tuple(UNITS)
MAX_CHUNK = 1000
SERIAL_BELOW = 64
"""Sweeps with fewer cases than this run in-process when no client is given."""


# ----------------------------------------------------------------------------- cases
def _evaluate_case(track: Track, wheel: Wheel, speed: float, outputs, beam, numerics) -> list[float]:
    """The requested outputs of one case, then its error estimate."""
    return list(evaluate(track, wheel, speed, outputs, beam=beam, numerics=numerics, warn=False).values())


def _evaluate_chunk(index, track, wheel, speed, names, matrix, outputs, beam, numerics):
    """Evaluate the cases of one chunk (a Dask task).

    ``matrix`` holds one row per case, one column per name of ``names`` (SI;
    the speed in m/s under ``"speed"``, else the fixed ``speed``). Returns ``(index, values)`` with
    ``values`` of shape (cases, len(outputs) + 1).
    """
    out = np.empty((len(matrix), len(outputs) + 1))
    with warnings.catch_warnings():
        # the client warns once per sweep about speed units and convergence
        warnings.simplefilter("ignore", UserWarning)
        for j, row in enumerate(matrix):
            values = dict(zip(names, row.tolist()))
            v = values.pop("speed", speed)
            t, w = with_parameters(track, wheel, **values)
            out[j] = _evaluate_case(t, w, v, outputs, beam, numerics)
    return index, out


# ------------------------------------------------------------------------------ plan
@dataclasses.dataclass
class _Plan:
    """The cases of a sweep: shape, dimensions and how flat index maps to values."""

    track: Track
    wheel: Wheel
    speed_name: str                      # "speed" or "speed_kmh": the name the user gave
    dims: list                           # [(dim, values)], the first may be ("case", None)
    sample: dict                         # name -> 1-D array along "case" (empty for a grid)
    fixed: dict                          # name -> scalar
    outputs: tuple
    beam: str
    numerics: Numerics

    @property
    def shape(self) -> tuple:
        n_sample = len(next(iter(self.sample.values()))) if self.sample else 0
        return tuple(n_sample if v is None else len(v) for _, v in self.dims)

    @property
    def size(self) -> int:
        return int(np.prod(self.shape, dtype=np.int64))

    @property
    def names(self) -> list[str]:
        """The varying quantities, as given (the columns of ``cases`` for a ``case`` dim)."""
        out = []
        for dim, values in self.dims:
            out.extend(self.sample if values is None else [dim])
        return out

    @property
    def columns(self) -> list[str]:
        """The varying quantities in SI, the speed as "speed" (m/s): columns of :meth:`matrix`."""
        return [_si_name(n) for n in self.names]

    def matrix(self, start: int, stop: int) -> np.ndarray:
        """Values (SI) of the cases ``start:stop`` of the flat (C-order) index, one row per case."""
        idx = np.unravel_index(np.arange(start, stop), self.shape)
        cols = []
        for (dim, values), ix in zip(self.dims, idx):
            if values is None:
                cols.extend(self.sample[n][ix] * _to_si(n) for n in self.sample)
            else:
                cols.append(values[ix] * _to_si(dim))
        return np.column_stack(cols)

    def signature(self, chunk_size: int) -> str:
        """Hash of everything that determines the results of this sweep."""
        from . import __version__

        h = hashlib.sha256()
        meta = {"track": parameters_dict(self.track, self.wheel), "beam": self.beam,
                "numerics": dataclasses.asdict(self.numerics), "outputs": list(self.outputs),
                "dims": [d for d, _ in self.dims], "sample": list(self.sample),
                "fixed": self.fixed, "speed_name": self.speed_name, "chunk_size": chunk_size,
                "version": __version__}
        h.update(json.dumps(meta, sort_keys=True, default=repr).encode())
        for _, values in self.dims:
            if values is not None:
                h.update(np.ascontiguousarray(values, float).tobytes())
        for name in self.sample:
            h.update(name.encode())
            h.update(np.ascontiguousarray(self.sample[name], float).tobytes())
        return h.hexdigest()


def _si_name(name):
    return "speed" if name in _SPEED_UNITS else name


def _to_si(name):
    return _SPEED_UNITS[name][1] if name in _SPEED_UNITS else 1.0


def _as_values(name, value):
    """A swept quantity as a 1-D float array; raise ValueError if it is not one."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number or a 1-D sequence of numbers; got {value!r}") from None
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D sequence of numbers; got shape {arr.shape}")
    return arr


def _check_name(name):
    if name not in _PARAMETERS and name not in _SPEED_UNITS:
        raise ValueError(f"unknown parameter name {name!r}; valid: "
                         f"{sorted(set(_PARAMETERS) | set(_SPEED_UNITS))}")


def _cases_dict(cases) -> dict:
    """Normalise ``cases`` (mapping of columns, DataFrame, Dataset or list of dicts)."""
    if isinstance(cases, xr.Dataset):
        cases = {k: cases[k].values for k in cases.data_vars}
    elif hasattr(cases, "to_dict") and hasattr(cases, "columns"):  # pandas DataFrame
        cases = {str(k): np.asarray(cases[k]) for k in cases.columns}
    elif isinstance(cases, (list, tuple)):
        if not cases or not all(isinstance(c, dict) for c in cases):
            raise ValueError("cases must be a non-empty list of dicts {name: value}")
        keys = list(cases[0])
        if any(list(c) != keys and set(c) != set(keys) for c in cases):
            raise ValueError("every case must give the same parameter names")
        cases = {k: [c[k] for c in cases] for k in keys}
    if not isinstance(cases, dict) or not cases:
        raise ValueError("cases must be a mapping name -> values, a DataFrame or a list of dicts")
    out = {str(k): _as_values(f"cases[{k!r}]", v) for k, v in cases.items()}
    sizes = {len(v) for v in out.values()}
    if len(sizes) != 1:
        raise ValueError(f"all columns of cases must have the same length; got {sorted(sizes)}")
    return out


def _validate(plan: _Plan) -> None:
    """Check names and values before any work: every parameter at its extremes, the speeds."""
    ranges = {}
    for name, values in list(plan.sample.items()) + [(d, v) for d, v in plan.dims if v is not None]:
        if not np.all(np.isfinite(values)):
            raise ValueError(f"{name} must be finite; got {values[~np.isfinite(values)][0]!r}")
        ranges[name] = (float(np.min(values)), float(np.max(values)))
    for name, (lo, hi) in ranges.items():
        if name in _SPEED_UNITS:
            continue
        for x in (lo, hi):
            with_parameters(plan.track, plan.wheel, **{name: x})
    speed_name = next((n for n in ranges if n in _SPEED_UNITS), None)
    if speed_name is None:
        v_lo = v_hi = plan.fixed["speed"]
    else:
        v_lo, v_hi = (x * _to_si(speed_name) for x in ranges[speed_name])
    if v_lo < 0:
        raise ValueError(f"speed = {v_lo:g} m/s is out of range: it must be finite and >= 0 m/s")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UserWarning)
        check_speed(plan.track, v_hi, plan.beam)  # supercritical on the base track?
    if v_hi > SPEED_UNIT_WARNING:
        warnings.warn(f"speed up to {v_hi:g} m/s ({3.6 * v_hi:.0f} km/h) is very high: `speed` is in m/s, "
                      "not km/h (use speed_kmh= for km/h)", UserWarning, stacklevel=4)


def _plan(track, wheel, cases, values, outputs, beam, numerics) -> _Plan:
    beam = check_beam(beam)
    if not isinstance(numerics, Numerics):
        raise ValueError(f"numerics must be a trackdeg.Numerics; got {numerics!r}")
    outputs = tuple(dict.fromkeys(o for o in ((outputs,) if isinstance(outputs, str) else outputs)
                                  if o != "error_estimate"))
    bad = [o for o in outputs if o not in OUTPUTS]
    if bad:
        raise ValueError(f"unknown output(s) {bad}; valid: {sorted(OUTPUTS)}")
    sample = _cases_dict(cases) if cases is not None else {}
    for name in list(sample) + list(values):
        _check_name(name)
    both = set(sample) & set(values)
    if both:
        raise ValueError(f"parameter(s) {sorted(both)} given both in cases and as keywords")
    speeds = [n for n in list(sample) + list(values) if n in _SPEED_UNITS]
    if len(speeds) != 1:
        raise ValueError("give the train speed exactly once: speed= (m/s) or speed_kmh= (km/h), "
                         f"as a keyword or a column of cases; got {speeds or 'none'}")
    fixed, dims = {}, [("case", None)] if sample else []
    for name, value in values.items():
        if np.ndim(value) == 0:
            try:
                fixed[name] = float(value)
            except (TypeError, ValueError):
                raise ValueError(f"{name} must be a number (SI units); got {value!r}") from None
        else:
            dims.append((name, _as_values(name, value)))
    speed_name = speeds[0]
    if speed_name in fixed:
        fixed["speed"] = fixed.pop(speed_name) * _to_si(speed_name)
    base = {k: v for k, v in fixed.items() if k != "speed"}
    track, wheel = with_parameters(track, wheel, **base)
    plan = _Plan(track, wheel, speed_name, dims, sample, fixed, outputs, beam, numerics)
    if not dims:
        raise ValueError("nothing to sweep: give cases= or at least one sequence of values")
    _validate(plan)
    return plan


# ----------------------------------------------------------------------------- store
def parts_directory(store) -> Path:
    """Folder holding the finished chunks of the sweep whose result is ``store``."""
    store = Path(store)
    return store.with_name(store.name + ".parts")


def default_chunk_size(n_cases: int) -> int:
    """Cases per chunk: about 64 chunks, at most 1000 cases each (independent of the cluster,
    so that a rerun on other hardware resumes the same chunks)."""
    return int(min(MAX_CHUNK, max(1, math.ceil(n_cases / 64))))


def _chunk_path(parts: Path, index: int) -> Path:
    return parts / f"chunk-{index:06d}.nc"


def _write_chunk(parts: Path, index: int, start: int, values: np.ndarray, signature: str) -> None:
    path = _chunk_path(parts, index)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    ds = xr.Dataset({"values": (("case", "output"), values)},
                    attrs={"start": start, "signature": signature})
    try:
        ds.to_netcdf(tmp, engine="netcdf4")
        os.replace(tmp, path)
    finally:
        with contextlib.suppress(FileNotFoundError):
            tmp.unlink()


def _read_chunk(parts: Path, index: int, signature: str, rows: int, cols: int):
    """The values of a finished chunk, or None if absent, unreadable or foreign."""
    path = _chunk_path(parts, index)
    if not path.exists():
        return None
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            if ds.attrs.get("signature") != signature:
                return None
            values = ds["values"].values
    except Exception:  # a damaged file is recomputed
        return None
    return values if values.shape == (rows, cols) else None


def _open_parts(store, signature: str, chunk_size: int, n_cases: int, overwrite: bool) -> Path:
    parts = parts_directory(store)
    manifest = parts / "manifest.json"
    info = {"signature": signature, "chunk_size": chunk_size, "cases": n_cases}
    if parts.exists():
        try:
            old = json.loads(manifest.read_text())
        except (OSError, ValueError):
            old = None
        if old != info:
            if not overwrite:
                raise ValueError(
                    f"{parts} holds the chunks of a different sweep (or is damaged); rerun the "
                    "same sweep to resume it, or pass overwrite=True (--overwrite) to discard them")
            shutil.rmtree(parts)
    parts.mkdir(parents=True, exist_ok=True)
    if not manifest.exists():
        tmp = manifest.with_suffix(".tmp")
        tmp.write_text(json.dumps(info))
        os.replace(tmp, manifest)
    return parts


# -------------------------------------------------------------------------- progress
def _in_notebook() -> bool:
    ip = sys.modules.get("IPython")
    try:
        shell = ip.get_ipython() if ip else None
    except Exception:
        return False
    return shell is not None and type(shell).__name__ == "ZMQInteractiveShell"


def _progress_bar(enabled, total, initial):
    """A tqdm bar over cases, or None: auto (``None``) shows it in a terminal or a notebook."""
    if enabled is None:
        enabled = _in_notebook() or bool(getattr(sys.stderr, "isatty", lambda: False)())
    if not enabled:
        return None
    bar = None
    if _in_notebook():
        try:
            import ipywidgets  # noqa: F401
            from tqdm.notebook import tqdm as bar
        except ImportError:
            bar = None
    if bar is None:
        from tqdm.std import tqdm as bar
    kwargs = {} if bar.__module__.endswith("notebook") else {"file": sys.stderr, "dynamic_ncols": True}
    return bar(total=total, initial=initial, unit="case", desc="trackdeg sweep", **kwargs)


# ---------------------------------------------------------------------------- engine
@contextlib.contextmanager
def _client_for(client, n_workers, n_chunks):
    """Yield a distributed Client (or None for in-process) for ``client``."""
    if client is not None and not isinstance(client, str):
        yield client  # a dask.distributed.Client given by the user
        return
    if client == "serial":
        yield None
        return
    from distributed import Client, LocalCluster

    if isinstance(client, str) and client != "local":
        with Client(client, set_as_default=False) as c:   # a scheduler address
            yield c
        return
    cores = len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count()
    n = max(1, min(int(n_workers or cores or 1), n_chunks))
    if client is None and n == 1:
        yield None
        return
    import logging

    with worker_environment(), \
            LocalCluster(n_workers=n, threads_per_worker=1, processes=True, dashboard_address=None,
                         silence_logs=logging.ERROR) as cluster, \
            Client(cluster, set_as_default=False) as c:
        yield c


def worker_environment():
    """Dask configuration for worker processes that suits the solver (a context manager).

    Dask's nanny starts workers with ``MALLOC_TRIM_THRESHOLD_=65536``; in glibc
    that also fixes the mmap threshold, so every medium-sized numpy temporary
    of the solver is mapped and unmapped afresh, which makes a case about 1.8
    times slower. This keeps the other defaults (``OMP_NUM_THREADS=1`` etc.)
    and drops that one. Use it around the creation of your own LocalCluster::

        with trackdeg.design_space.worker_environment():
            cluster = LocalCluster(n_workers=2, threads_per_worker=1)
    """
    import dask

    env = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}))
    env.pop("MALLOC_TRIM_THRESHOLD_", None)
    return dask.config.set({"distributed.nanny.pre-spawn-environ": env})


def _run_serial(plan, todo, chunk_size, args, handle):
    for i in todo:
        start, stop = i * chunk_size, min((i + 1) * chunk_size, plan.size)
        handle(*_evaluate_chunk(i, *args[:3], plan.columns, plan.matrix(start, stop), *args[3:]))


def _run_dask(client, plan, todo, chunk_size, args, handle):
    from distributed import as_completed

    todo = iter(todo)
    window = max(4, 2 * sum(client.nthreads().values()))
    seq = as_completed(loop=client.loop)
    futures = set()

    def submit():
        i = next(todo, None)
        if i is None:
            return
        start, stop = i * chunk_size, min((i + 1) * chunk_size, plan.size)
        f = client.submit(_evaluate_chunk, i, *args[:3], plan.columns, plan.matrix(start, stop),
                          *args[3:], pure=False)
        futures.add(f)
        seq.add(f)

    for _ in range(window):
        submit()
    try:
        for future in seq:
            index, values = future.result()   # re-raises a worker's exception here
            futures.discard(future)
            handle(index, values)
            submit()
    finally:
        if futures:
            client.cancel(list(futures))


# ------------------------------------------------------------------------------- API
def sweep(track: Track = NOMINAL_TRACK, wheel: Wheel = NOMINAL_WHEEL, *, cases=None,
          outputs=("energy_per_unit_damping",), beam: str = "timoshenko",
          numerics: Numerics = DEFAULT_NUMERICS, client=None, n_workers: int | None = None,
          chunk_size: int | None = None, store=None, overwrite: bool = False,
          progress: bool | None = None, **values) -> xr.Dataset:
    """Evaluate many cases (a grid or a sample) in parallel; return a labelled Dataset.

    Parameters
    ----------
    track, wheel : Track, Wheel
        The base design; every parameter not swept keeps its value.
    cases : mapping, pandas.DataFrame, xarray.Dataset or list of dict, optional
        An explicit sample: columns name -> values (equal lengths), one case per
        row. The result gets a dimension ``case`` with the columns as coordinates.
        Keyword values given as sequences are crossed with the sample (e.g. a
        sample at several speeds: dims ``case`` x ``speed``).
    speed, speed_kmh : float or sequence
        The train speed in m/s (``speed``) or km/h (``speed_kmh``), exactly one of
        them, as a keyword or a column of ``cases``. The dimension keeps the
        name used.
    **values : float or sequence
        Any :class:`Track`/:class:`Wheel` parameter (SI, see :data:`trackdeg.UNITS`).
        A scalar fixes it (stored as an attribute); a sequence sweeps it: the
        grid is the outer product of all sequences, with one dimension per
        swept name in the order given.
    outputs : sequence of str
        Names from :data:`OUTPUTS`; ``error_estimate`` is always added.
    beam, numerics
        As in :func:`trackdeg.solve`.
    client : None, "serial", "local", dask.distributed.Client or str
        ``None``: a temporary local cluster with ``n_workers`` single-threaded
        worker processes (default: one per core) or in-process for small sweeps
        or one worker; ``"serial"``: in-process; ``"local"``: always a
        temporary local cluster; a Client or a scheduler address: that cluster
        (its workers must have trackdeg installed).
    n_workers : int, optional
        Worker processes of the temporary local cluster.
    chunk_size : int, optional
        Cases per task and per stored chunk (default :func:`default_chunk_size`).
    store : path, optional
        Final NetCDF file. Chunks are kept in ``<store>.parts`` while the sweep
        runs, so that rerunning the same call resumes it; the consolidated
        result is written to ``store`` (with :func:`trackdeg.io.save_results`).
    overwrite : bool
        Discard chunks of a different sweep found in ``<store>.parts`` instead
        of raising.
    progress : bool or None
        Progress bar over cases (tqdm); ``None`` shows it in a terminal or a
        Jupyter notebook only.

    Returns
    -------
    xarray.Dataset
        One variable per output (plus ``error_estimate``) over the swept
        dimensions, every variable and coordinate with ``units`` and
        ``long_name``; the fixed parameters, beam and sweep size as attributes.
        A ``speed`` dimension (m/s) gets a ``speed_kmh`` coordinate and vice
        versa.

    Raises
    ------
    ValueError
        Unknown names, invalid values (the package's validation, checked on
        each parameter's extreme values before any work; a supercritical case
        raises when it is met), or a store holding another sweep.

    Warns
    -----
    ConvergenceWarning
        Once per sweep, with the number of cases whose error estimate exceeds
        ``numerics.tolerance`` (see the ``error_estimate`` variable).
    """
    plan = _plan(track, wheel, cases, values, outputs, beam, numerics)
    n = plan.size
    chunk_size = default_chunk_size(n) if chunk_size is None else int(chunk_size)
    if chunk_size < 1:
        raise ValueError(f"chunk_size = {chunk_size} must be >= 1")
    n_chunks = math.ceil(n / chunk_size)
    signature = plan.signature(chunk_size)
    cols = len(plan.outputs) + 1
    flat = np.full((n, cols), np.nan)

    store = Path(store) if store is not None else None
    if store is not None and store.exists() and not parts_directory(store).exists():
        from .io import load_results

        with contextlib.suppress(Exception):
            done = load_results(store)
            if done.attrs.get("sweep_signature") == signature:
                return done
    parts = _open_parts(store, signature, chunk_size, n, overwrite) if store is not None else None

    todo = []
    for i in range(n_chunks):
        start, stop = i * chunk_size, min((i + 1) * chunk_size, n)
        old = _read_chunk(parts, i, signature, stop - start, cols) if parts is not None else None
        if old is None:
            todo.append(i)
        else:
            flat[start:stop] = old
    bar = None
    finished = n - sum(min(chunk_size, n - i * chunk_size) for i in todo)

    def handle(index, vals):
        start = index * chunk_size
        flat[start:start + len(vals)] = vals
        if parts is not None:
            _write_chunk(parts, index, start, vals, signature)
        if bar is not None:
            bar.update(len(vals))

    args = (plan.track, plan.wheel, plan.fixed.get("speed"), plan.outputs, plan.beam, plan.numerics)
    try:
        if todo:
            serial = client is None and (n < SERIAL_BELOW or n_workers == 1)
            with _client_for("serial" if serial else client, n_workers, len(todo)) as c:
                bar = _progress_bar(progress, n, finished)  # once the cluster is up
                if c is None:
                    _run_serial(plan, todo, chunk_size, args, handle)
                else:
                    _run_dask(c, plan, todo, chunk_size, args, handle)
    finally:
        if bar is not None:
            bar.close()

    ds = _dataset(plan, flat, signature, chunk_size)
    bad = int(np.sum(flat[:, -1] > plan.numerics.tolerance))
    if bad:
        warnings.warn(f"{bad} of {n} cases not converged (error estimate up to {np.max(flat[:, -1]):.1e} > "
                      f"tolerance {plan.numerics.tolerance:g}); see the variable error_estimate",
                      ConvergenceWarning, stacklevel=2)
    if store is None:
        return ds
    from .io import load_results, save_results

    save_results(ds, store)
    shutil.rmtree(parts, ignore_errors=True)
    return load_results(store)


def _coord(name, values, dim):
    if name in _SPEED_UNITS:
        units = _SPEED_UNITS[name][0]
    else:
        units = UNITS[name]
    return (dim, np.asarray(values, float), {"units": units, "long_name": LONG_NAMES.get(name, name)})


def _dataset(plan: _Plan, flat: np.ndarray, signature: str, chunk_size: int) -> xr.Dataset:
    dims = [d for d, _ in plan.dims]
    shape = plan.shape
    data = {}
    for k, name in enumerate(list(plan.outputs) + ["error_estimate"]):
        units, long_name = OUTPUTS[name]
        data[name] = (dims, flat[:, k].reshape(shape), {"units": units, "long_name": long_name})
    coords = {}
    for dim, values in plan.dims:
        if values is None:
            coords["case"] = ("case", np.arange(shape[0]), {"units": "1", "long_name": "case number in the sample"})
            for name, col in plan.sample.items():
                coords[name] = _coord(name, col, "case")
        else:
            coords[dim] = _coord(dim, values, dim)
    speed_dim = plan.speed_name
    if speed_dim in coords:
        other = "speed_kmh" if speed_dim == "speed" else "speed"
        dim = coords[speed_dim][0]
        factor = 3.6 if other == "speed_kmh" else 1 / 3.6
        coords[other] = _coord(other, coords[speed_dim][1] * factor, dim)
    attrs = {k: v for k, v in parameters_dict(plan.track, plan.wheel).items()
             if k not in plan.sample and k not in dims}
    if ("wheel_load" in plan.sample or "wheel_load" in dims) and "contact_stiffness" not in plan.fixed:
        attrs["contact_stiffness"] = "Hertz, from the wheel load of each case"
    if "speed" in plan.fixed:
        attrs["speed"] = plan.fixed["speed"]
        attrs["speed_kmh"] = plan.fixed["speed"] * 3.6
    attrs.update(beam=plan.beam, track_name=plan.track.name, cases=plan.size, chunk_size=chunk_size,
                 swept=" ".join(plan.columns), sweep_signature=signature,
                 numerics=json.dumps(dataclasses.asdict(plan.numerics)))
    return xr.Dataset(data, coords=coords, attrs=attrs)
