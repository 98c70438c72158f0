"""The sweep engine: plan, check, run the missing chunks on an executor, store, label.

One *case* is one track, wheel and speed: ``solve`` then the requested outputs
(E_b/c_b by default). :func:`sweep` evaluates many cases, either over the outer
product of swept values (a grid) or over an explicit list of cases (a sample,
e.g. for Sobol indices), and returns a labelled :class:`xarray.Dataset`.
The speed sweeps and the one-at-a-time study (:mod:`trackdeg.sweeps.parametric`)
run on the same engine.

Cases are grouped in *chunks* of contiguous cases; one chunk is one Dask task
that evaluates its cases one after the other, so a worker holds the frequency
grid of a single case at a time and a task returns only a few floats per case
(:mod:`~trackdeg.sweeps.executors`). With ``store=`` every finished chunk is kept
on disk as it arrives, and a rerun resumes (:mod:`~trackdeg.sweeps.store`).
"""

from __future__ import annotations

import math
import re
import warnings

import numpy as np
import xarray as xr

from ..accuracy import Shortfall, warn_shortfalls
from ..moving import DEFAULT_NUMERICS, Numerics
from ..parameters import NOMINAL_TRACK, NOMINAL_WHEEL, PARAMETERS, Track, Wheel, parameters_dict
from .cases import FAILED, NOT_CONVERGED, CaseError, ChunkResult, code_fingerprint, estimate_name, result_names
from .executors import client_for, progress_bar, run_dask, run_serial
from .plan import Plan, build_plan, dataset, unsolvable
from .store import Store, version

MAX_CHUNK = 1000
SERIAL_BELOW = 64
"""Sweeps with fewer cases than this run in-process when no client is given."""
ON_ERROR = ("raise", "nan")


def _estimate_variable(output: str) -> str:
    return "error_estimate" if output == "energy_per_unit_damping" else estimate_name(output)


def case_words(values: xr.DataArray, plan: Plan) -> str:
    """The case where ``values`` is largest, in words: its speed in km/h and what differs there from
    the plan's track and wheel (display units)."""
    at = values.isel(values.argmax(...)) if values.ndim else values
    speed = float(at["speed_kmh"]) if "speed_kmh" in at.coords else 3.6 * plan.fixed.get("speed", np.nan)
    design = parameters_dict(plan.track, plan.wheel)
    parts = [f"{speed:.4g} km/h"] if np.isfinite(speed) else []
    for name, value in at.coords.items():
        if name in PARAMETERS and not np.isclose(float(value), design.get(name, np.nan)):
            info = PARAMETERS[name]
            parts.append(f"${info.symbol}$ = {float(value) * info.display_scale:.4g} {info.display_units}")
    return ", ".join(parts)


def shortfalls(ds: xr.Dataset, plan: Plan, first: str = "") -> list[Shortfall]:
    """Each output of a sweep's result whose estimate exceeds its tolerance, with its worst case; the
    truncation to raise is the one the ``first`` case's message names (the workers return text)."""
    found = re.search(r"raise (Numerics\.\w+)", first)
    nu, out, remedy = plan.numerics, [], found.group(1) if found else ""
    for name in (str(k) for k in ds.data_vars if str(k).startswith("error_estimate")):
        output = "energy_per_unit_damping" if name == "error_estimate" else name.removeprefix("error_estimate_")
        tol = nu.tolerance if name == "error_estimate" else nu.waveform_tolerance
        count = int((ds[name] > tol).sum())
        if count:
            out.append(Shortfall(output, float(ds[name].max()), tol, count, case_words(ds[name], plan), remedy))
    return out


def default_chunk_size(n_cases: int) -> int:
    """Cases per chunk: about 64 chunks, at most 1000 cases each (independent of the cluster,
    so that a rerun on other hardware resumes the same chunks)."""
    return int(min(MAX_CHUNK, max(1, math.ceil(n_cases / 64))))


def sweep(track: Track = NOMINAL_TRACK, wheel: Wheel = NOMINAL_WHEEL, *, cases=None,
          outputs=("energy_per_unit_damping",), beam: str = "timoshenko",
          numerics: Numerics = DEFAULT_NUMERICS, client=None, n_workers: int | None = None,
          chunk_size: int | None = None, store=None, overwrite: bool = False,
          progress: bool | None = None, on_error: str = "raise", security=None, **values) -> xr.Dataset:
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
        name used, and messages quote speeds in its unit.
    **values : float or sequence
        Any :class:`Track`/:class:`Wheel` parameter (SI, see :data:`trackdeg.UNITS`).
        A scalar fixes it (stored as an attribute); a sequence sweeps it: the
        grid is the outer product of all sequences, with one dimension per
        swept name in the order given.
    outputs : sequence of str
        Names from :data:`trackdeg.sweeps.VARIABLES`; ``error_estimate`` (of E_b/c_b) is always
        added, and ``error_estimate_<output>`` for each waveform output (contact force range and
        amplitude, dynamic stiffness variations), whose estimates are :func:`trackdeg.output_errors`.
    beam, numerics
        As in :func:`trackdeg.solve`.
    client : None, "serial", "local", dask.distributed.Client or str
        ``None``: a temporary local cluster with ``n_workers`` single-threaded
        worker processes (default: one per core) or in-process for small sweeps
        or one worker; ``"serial"``: in-process; ``"local"``: always a
        temporary local cluster; a Client or a scheduler address: that cluster
        (its workers must run the same trackdeg sources; this is checked).
    n_workers : int, optional
        Worker processes of the temporary local cluster.
    chunk_size : int, optional
        Cases per task and per stored chunk (default :func:`default_chunk_size`).
    store : path, optional
        Final NetCDF file. Chunks are kept in ``<store>.parts`` while the sweep
        runs, so that rerunning the same call resumes it; the consolidated
        result is written atomically to ``store``. See :mod:`trackdeg.sweeps.store`.
    overwrite : bool
        Discard the chunks of a different sweep found in ``<store>.parts``, and
        replace a ``store`` file that is not this sweep's result, instead of
        raising. A folder that is not a sweep store is never deleted.
    progress : bool or None
        Progress bar over cases (tqdm); ``None`` shows it in a terminal or a
        Jupyter notebook only.
    on_error : {"raise", "nan"}
        What an unsolvable case does (e.g. a speed at or above its track's
        critical speed, found before any work): ``"raise"`` refuses the sweep
        naming the first such case; ``"nan"`` stores NaN for it, marks it in a
        variable ``failed`` and goes on.
    security : None, True or distributed.security.Security
        TLS for the temporary local cluster (or for a scheduler address):
        ``True`` makes a throw-away certificate. The default local cluster
        listens on localhost without authentication (see
        :mod:`trackdeg.sweeps.executors`).

    Returns
    -------
    xarray.Dataset
        One variable per output (plus ``error_estimate`` and, for a waveform
        output, ``error_estimate_<output>``) over the swept
        dimensions, every variable and coordinate with ``units`` and
        ``long_name``; the fixed parameters, beam, numerics and sweep size as
        attributes. A ``speed`` dimension (m/s) gets a ``speed_kmh``
        coordinate and vice versa.

    Raises
    ------
    ValueError
        Unknown names, invalid values (the package's validation, every case
        checked before any work), an unsolvable case (``on_error="raise"``),
        an output that cannot be written, or a store holding something else.

    Warns
    -----
    ConvergenceWarning
        Once per sweep, with the number of cases with an error estimate above its tolerance
        (``numerics.tolerance`` for E_b/c_b, ``numerics.waveform_tolerance`` for the waveform
        outputs) and the first such case's message, naming the output and the Numerics field.
    trackdeg.sweeps.store.StoreWarning
        For each stored chunk that is recomputed (damaged, misplaced, other code).
    """
    if on_error not in ON_ERROR:
        raise ValueError(f"on_error = {on_error!r}; valid: {list(ON_ERROR)}")
    plan = build_plan(track, wheel, cases, values, outputs, beam, numerics)
    bad, reason = unsolvable(plan)
    if bad.size and on_error == "raise":
        raise ValueError(f"{reason}. {bad.size} of {plan.size} cases are unsolvable; fix the grid, "
                         "or pass on_error='nan' (--skip-unsolvable) to store NaN for them")
    n = plan.size
    chunk_size = default_chunk_size(n) if chunk_size is None else int(chunk_size)
    if chunk_size < 1:
        raise ValueError(f"chunk_size = {chunk_size} must be >= 1")
    runner = _Runner(plan, chunk_size, Store(store, plan.inputs_hash(chunk_size), chunk_size, n)
                     if store is not None else None)
    if runner.store is not None:
        done = runner.store.finished(overwrite)
        if done is not None:
            return done
        runner.store.open(overwrite)
    runner.load(bad)
    if runner.todo:
        serial = client is None and (n < SERIAL_BELOW or n_workers == 1)
        with client_for("serial" if serial else client, n_workers, len(runner.todo), security) as c:
            bar = progress_bar(progress, n, n - runner.remaining())  # once the cluster is up
            try:
                runner.bar = bar
                tasks = runner.tasks(on_error)
                run_serial(tasks, runner.handle) if c is None else run_dask(c, tasks, runner.handle)
            except CaseError as exc:
                raise ValueError(f"{plan.describe(exc.case)}: {exc.reason}") from None
            finally:
                if bar is not None:
                    bar.close()
    return runner.result(bad, reason)


class _Runner:
    """The state of one run: the flat results, what is left to do, what to warn about."""

    def __init__(self, plan: Plan, chunk_size: int, store: Store | None):
        self.plan, self.chunk_size, self.store = plan, chunk_size, store
        self.n_chunks = math.ceil(plan.size / chunk_size)
        self.flat = np.full((plan.size, len(result_names(plan.outputs))), np.nan)
        self.status = np.zeros(plan.size, np.int8)
        self.todo: list[int] = []
        self.convergence = self.failure = ""
        self.bar = None

    def bounds(self, i: int) -> tuple[int, int]:
        return i * self.chunk_size, min((i + 1) * self.chunk_size, self.plan.size)

    def load(self, bad: np.ndarray) -> None:
        """Read the sound chunks on disk; the others are to do. ``bad`` cases are FAILED up front."""
        self.status[bad] = FAILED
        for i in range(self.n_chunks):
            start, stop = self.bounds(i)
            old = (self.store.read(i, stop - start, self.flat.shape[1]) if self.store is not None else None)
            if old is None:
                self.todo.append(i)
            else:
                self._keep(old)

    def remaining(self) -> int:
        return sum(np.subtract(*self.bounds(i)[::-1]) for i in self.todo)

    def tasks(self, on_error: str):
        p = self.plan
        for i in self.todo:
            start, stop = self.bounds(i)
            yield (i, start, p.track, p.wheel, p.fixed.get("speed"), p.columns, p.matrix(start, stop),
                   p.outputs, p.beam, p.numerics, on_error)

    def _keep(self, r: ChunkResult) -> None:
        start, stop = self.bounds(r.index)
        self.flat[start:stop] = r.values
        self.status[start:stop] = np.maximum(self.status[start:stop], r.status)
        self.convergence = self.convergence or r.convergence
        self.failure = self.failure or r.failure

    def handle(self, r: ChunkResult) -> None:
        if r.code != code_fingerprint():
            raise ValueError(f"a worker runs other trackdeg sources ({r.code}) than this process "
                             f"({code_fingerprint()}); install the same trackdeg on the cluster")
        start, stop = self.bounds(r.index)
        r.status = np.maximum(r.status, self.status[start:stop])  # cases found unsolvable up front
        r.values[r.status == FAILED] = np.nan
        if self.store is not None:
            self.store.write(r)
        self._keep(r)
        if self.bar is not None:
            self.bar.update(stop - start)

    def result(self, bad: np.ndarray, reason: str) -> xr.Dataset:
        plan, n = self.plan, self.plan.size
        attrs = {"chunk_size": self.chunk_size, "sweep_version": version(), "sweep_code": code_fingerprint()}
        failed = int(np.sum(self.status == FAILED))
        if failed:
            attrs["failed_cases"] = failed
            attrs["first_failure"] = reason or self.failure
            warnings.warn(f"{failed} of {n} cases could not be solved and are NaN (variable failed); "
                          f"first: {reason or self.failure}", UserWarning, stacklevel=3)
        ds = dataset(plan, self.flat, self.status, attrs)
        slow = int(np.sum(self.status == NOT_CONVERGED))
        if slow:
            over = shortfalls(ds, plan, self.convergence)
            words = "; ".join(f"{f.output} in {f.cases} (estimates up to {f.largest:.1e}, tolerance "
                              f"{f.tolerance:g}; variable {_estimate_variable(f.output)})" for f in over)
            warn_shortfalls(f"{slow} of {n} cases have an error estimate above the tolerance: {words}; "
                            f"first: {self.convergence}", over, stacklevel=3)
        return ds if self.store is None else self.store.finish(ds)
