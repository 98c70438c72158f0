"""The plan of a sweep: its validated cases, their coordinates and the labelled result.

A plan is either the outer product of swept values (a *grid*) or an explicit
list of cases (a *sample*, dimension ``case``), possibly crossed with swept
values. Every case is checked before any work: each parameter's values by the
package's validation, and each case's speed against its track's critical
speed, so that an unsolvable case is named before anything is computed.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import warnings

import numpy as np
import xarray as xr

from ..io import track_label
from ..moving import SPEED_UNIT_WARNING, Numerics
from ..parameters import UNITS, Track, Wheel, parameters_dict, with_parameters
from ..rail import check_beam, critical_speed
from .cases import FAILED, check_outputs, result_names, variable_attrs
from .labels import SPEED_UNITS, coordinate, quote, si_name, speed_coords, to_si

MAX_CASES = 100_000_000
"""Largest sweep accepted (a plan of more cases is a slip of the hand, not a study)."""


@dataclasses.dataclass
class Plan:
    """The cases of a sweep: shape, dimensions and how the flat index maps to values."""

    track: Track
    wheel: Wheel
    speed_name: str                      # "speed" or "speed_kmh": the name the user gave
    dims: list                           # [(dim, values)], the first may be ("case", None)
    sample: dict                         # name -> 1-D array along "case" (empty for a grid)
    fixed: dict                          # name -> scalar (the speed in m/s under "speed")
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
        return [si_name(n) for n in self.names]

    def matrix(self, start: int, stop: int) -> np.ndarray:
        """Values (SI) of the cases ``start:stop`` of the flat (C-order) index, one row per case."""
        return self.rows(np.arange(start, stop))

    def rows(self, cases: np.ndarray) -> np.ndarray:
        """Values (SI) of the cases of flat (C-order) indices ``cases``, one row per case."""
        idx = np.unravel_index(cases, self.shape)
        cols = []
        for (dim, values), ix in zip(self.dims, idx):
            if values is None:
                cols.extend(self.sample[n][ix] * to_si(n) for n in self.sample)
            else:
                cols.append(values[ix] * to_si(dim))
        return np.column_stack(cols)

    def describe(self, case: int) -> str:
        """Case ``case`` of the flat index, in the units the user gave its values."""
        idx = np.unravel_index(case, self.shape)
        parts = []
        for (dim, values), i in zip(self.dims, idx):
            if values is None:
                parts += [quote(n, self.sample[n][i]) for n in self.sample]
            else:
                parts.append(quote(dim, values[i]))
        return f"case {case} of {self.size} ({', '.join(parts)})"

    def inputs_hash(self, chunk_size: int) -> str:
        """Hash of everything the sweep is asked to compute (not of the code that computes it)."""
        h = hashlib.sha256()
        meta = {"track": parameters_dict(self.track, self.wheel), "beam": self.beam,
                "numerics": dataclasses.asdict(self.numerics), "outputs": list(self.outputs),
                "dims": [d for d, _ in self.dims], "sample": list(self.sample),
                "fixed": self.fixed, "speed_name": self.speed_name, "chunk_size": chunk_size}
        h.update(json.dumps(meta, sort_keys=True, default=repr).encode())
        for _, values in self.dims:
            if values is not None:
                h.update(np.ascontiguousarray(values, float).tobytes())
        for name in self.sample:
            h.update(name.encode())
            h.update(np.ascontiguousarray(self.sample[name], float).tobytes())
        return h.hexdigest()


# ----------------------------------------------------------------------------- build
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
    if name not in UNITS and name not in SPEED_UNITS:
        raise ValueError(f"unknown parameter name {name!r}; valid: {sorted(set(UNITS) | set(SPEED_UNITS))}")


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
        if any(set(c) != set(keys) for c in cases):
            raise ValueError("every case must give the same parameter names")
        cases = {k: [c[k] for c in cases] for k in keys}
    if not isinstance(cases, dict) or not cases:
        raise ValueError("cases must be a mapping name -> values, a DataFrame or a list of dicts")
    out = {str(k): _as_values(f"cases[{k!r}]", v) for k, v in cases.items()}
    sizes = {len(v) for v in out.values()}
    if len(sizes) != 1:
        raise ValueError(f"all columns of cases must have the same length; got {sorted(sizes)}")
    return out


def build_plan(track, wheel, cases, values, outputs, beam, numerics) -> Plan:
    """Validate the arguments of :func:`trackdeg.sweep` and return the plan of its cases."""
    beam = check_beam(beam)
    if not isinstance(numerics, Numerics):
        raise ValueError(f"numerics must be a trackdeg.Numerics; got {numerics!r}")
    outputs = check_outputs(outputs)
    sample = _cases_dict(cases) if cases is not None else {}
    for name in list(sample) + list(values):
        _check_name(name)
    both = set(sample) & set(values)
    if both:
        raise ValueError(f"parameter(s) {sorted(both)} given both in cases and as keywords")
    speeds = [n for n in list(sample) + list(values) if n in SPEED_UNITS]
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
    if not dims:
        raise ValueError("nothing to sweep: give cases= or at least one sequence of values")
    if speed_name in fixed:
        _check_speed_values(speed_name, np.array([fixed[speed_name]]))
        fixed["speed"] = fixed.pop(speed_name) * to_si(speed_name)
    track, wheel = with_parameters(track, wheel, **{k: v for k, v in fixed.items() if k != "speed"})
    plan = Plan(track, wheel, speed_name, dims, sample, fixed, outputs, beam, numerics)
    if plan.size > MAX_CASES:
        raise ValueError(f"{plan.size:.3g} cases is more than a sweep takes ({MAX_CASES:.0e}); "
                         f"check the counts of {[d for d, _ in dims]}")
    _validate_values(plan)
    return plan


def _check_speed_values(name, values):
    bad = values[~np.isfinite(values) | (values < 0)]
    if bad.size:
        unit = "km/h" if name == "speed_kmh" else "m/s"
        raise ValueError(f"{quote(name, bad[0])} is out of range: it must be finite and >= 0 {unit}")


def _validate_values(plan: Plan) -> None:
    """Every parameter at its extreme values (the package's validation), the speeds' range."""
    columns = list(plan.sample.items()) + [(d, v) for d, v in plan.dims if v is not None]
    for name, values in columns:
        if name in SPEED_UNITS:
            _check_speed_values(name, values)
            continue
        if not np.all(np.isfinite(values)):
            raise ValueError(f"{name} must be finite; got {values[~np.isfinite(values)][0]!r}")
        for x in (float(np.min(values)), float(np.max(values))):
            with_parameters(plan.track, plan.wheel, **{name: x})
    speed = dict(columns).get(plan.speed_name)
    v_hi = plan.fixed["speed"] if speed is None else float(np.max(speed)) * to_si(plan.speed_name)
    if v_hi > SPEED_UNIT_WARNING and plan.speed_name == "speed":
        warnings.warn(f"speed up to {v_hi:g} m/s ({3.6 * v_hi:.0f} km/h) is very high: `speed` is in m/s, "
                      "not km/h (use speed_kmh= for km/h)", UserWarning, stacklevel=4)


def unsolvable(plan: Plan) -> tuple[np.ndarray, str]:
    """Flat indices of the cases at or above their track's critical speed, and the first one's reason.

    Every case's track is built (and so validated) once per combination of the
    non-speed values; its critical speed (:func:`trackdeg.critical_speed`) is
    compared with every speed of that track.
    """
    shape = plan.shape
    speed_axis = next((k for k, (d, _) in enumerate(plan.dims) if d == plan.speed_name), None)
    track_axes = [k for k in range(len(shape)) if k != speed_axis]
    track_shape = tuple(shape[k] for k in track_axes)
    rows_shape = track_shape or (1,)  # one track when only the speed varies
    v_cr = np.empty(rows_shape)
    speeds = np.empty(rows_shape) if plan.speed_name in plan.sample else None
    names = [n for n in plan.columns if n != "speed"]
    n_tracks = int(np.prod(track_shape, dtype=np.int64))
    for first in range(0, n_tracks, 65536):  # the rows of a block at once
        idx = np.unravel_index(np.arange(first, min(n_tracks, first + 65536)), rows_shape)
        full = [np.zeros_like(idx[0]) if k == speed_axis else None for k in range(len(shape))]
        for k, i in zip(track_axes, idx):
            full[k] = i
        flat = np.ravel_multi_index(full, shape)
        for j, row in enumerate(plan.rows(flat).tolist()):
            case = dict(zip(plan.columns, row))
            at = tuple(i[j] for i in idx)
            if speeds is not None:
                speeds[at] = case["speed"]
            try:
                t, _ = with_parameters(plan.track, plan.wheel, **{n: case[n] for n in names})
            except ValueError as exc:
                raise ValueError(f"{plan.describe(int(flat[j]))}: {exc}") from None
            v_cr[at] = critical_speed(t, plan.beam)
    v_cr = v_cr.reshape(track_shape)
    speeds = None if speeds is None else speeds.reshape(track_shape)
    if speed_axis is not None:
        v_cr = np.expand_dims(v_cr, speed_axis)
        v = (plan.dims[speed_axis][1] * to_si(plan.speed_name)).reshape(
            [-1 if k == speed_axis else 1 for k in range(len(shape))])
    else:
        v = plan.fixed["speed"] if speeds is None else speeds
    bad = np.flatnonzero(np.broadcast_to(v >= v_cr, shape))
    if not bad.size:
        return bad, ""
    i = int(bad[0])
    vc = np.broadcast_to(v_cr, shape).flat[i]
    unit, factor = ("km/h", 3.6) if plan.speed_name == "speed_kmh" else ("m/s", 1.0)
    reason = (f"{plan.describe(i)}: the speed is at or above the critical speed of its track "
              f"({vc * factor:.4g} {unit}); the model holds below it")
    return bad, reason


# ----------------------------------------------------------------------------- label
def dataset(plan: Plan, flat: np.ndarray, status: np.ndarray, attrs: dict) -> xr.Dataset:
    """The labelled result: one variable per output over the plan's dimensions."""
    dims = [d for d, _ in plan.dims]
    data = {}
    for k, name in enumerate(result_names(plan.outputs)):
        data[name] = (dims, flat[:, k].reshape(plan.shape), variable_attrs(name))
    if np.any(status == FAILED):
        data["failed"] = (dims, (status == FAILED).astype(np.int8).reshape(plan.shape),
                          {"units": "1", "long_name": "1 where the case could not be solved (outputs NaN)"})
    coords = {}
    for dim, values in plan.dims:
        if values is None:
            coords["case"] = ("case", np.arange(plan.shape[0]),
                              {"units": "1", "long_name": "case number in the sample"})
            for name, col in plan.sample.items():
                coords[name] = coordinate(name, col, "case")
        else:
            coords[dim] = coordinate(dim, values, dim)
    if plan.speed_name in coords:
        dim, values, _ = coords[plan.speed_name]
        coords.update(speed_coords(values, plan.speed_name, dim))
    out = {k: v for k, v in parameters_dict(plan.track, plan.wheel).items()
           if k not in plan.sample and k not in dims}
    if ("wheel_load" in plan.sample or "wheel_load" in dims) and "contact_stiffness" not in plan.fixed:
        out["contact_stiffness"] = "Hertz, from the wheel load of each case"
    if "speed" in plan.fixed:
        out["speed"] = plan.fixed["speed"]
        out["speed_kmh"] = plan.fixed["speed"] * 3.6
    out.update(beam=plan.beam, track_name=track_label(plan.track, plan.wheel), cases=plan.size,
               swept=" ".join(plan.columns), numerics=json.dumps(dataclasses.asdict(plan.numerics)), **attrs)
    return xr.Dataset(data, coords=coords, attrs=out)
