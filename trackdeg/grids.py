"""Evenly stepped grids (of speeds, frequencies, stiffnesses) from named start, stop and step knobs.

A chapter's speed grid comes from three knobs of its ``parameters`` cell
(``speed_min_kmh``, ``speed_max_kmh``, ``speed_step_kmh``). :func:`stepped_values`
takes them by name, so that a step of 0, a negative start or a start above the
stop is refused in one line naming the knob and its valid range, before any
work, instead of crashing inside :func:`numpy.arange` or running an empty grid.
"""

from __future__ import annotations

import math
import numbers

import numpy as np

MAX_POINTS = 100_000
"""Most values a grid may have (more is a slip of the hand, e.g. a step in the wrong unit)."""

_UNITS = {"_kmh": "km/h", "_hz": "Hz", "_ms": "m/s", "_s": "s", "_m": "m"}
"""Unit of a knob, from the end of its name; others give ``unit=``."""


def _unit(name: str, unit: str | None) -> str:
    if unit is not None:
        return unit
    return next((u for suffix, u in _UNITS.items() if name.endswith(suffix)), "")


def _number(name: str, value, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(float(value)):
        raise ValueError(f"{name} must be a finite number{f' in {unit}' if unit else ''}; got {value!r}")
    return float(value)


def stepped_values(*, unit: str | None = None, lower: float = 0.0, **knobs: float) -> np.ndarray:
    """Values from a start to a stop (both included) in equal steps, the three given as named knobs.

    Parameters
    ----------
    unit : str, optional
        Unit of the knobs, quoted in messages; by default read from the end of the
        first knob's name (``_kmh``: km/h, ``_hz``: Hz).
    lower : float
        Smallest start accepted [same unit as the knobs] (0: speeds, frequencies
        and stiffnesses are not negative).
    **knobs : float
        Exactly three, in this order: the start, the stop and the step, each
        under its knob's name, e.g.
        ``stepped_values(speed_min_kmh=20.0, speed_max_kmh=300.0, speed_step_kmh=10.0)``.

    Returns
    -------
    numpy.ndarray
        start, start + step, ... up to the stop (included when a whole number of
        steps reaches it), in the knobs' unit.

    Raises
    ------
    ValueError
        Naming the knob and its valid range: a value that is not a finite number
        (booleans included), a start below ``lower``, a start above the stop, a
        step <= 0 or a step so small that the grid has more than
        :data:`MAX_POINTS` values.
    """
    if len(knobs) != 3:
        raise ValueError(f"stepped_values takes three knobs (start, stop, step) by name; got {list(knobs)}")
    (n_start, start), (n_stop, stop), (n_step, step) = knobs.items()
    u = _unit(n_start, unit)
    start, stop, step = (_number(n, v, u) for n, v in knobs.items())
    tail = f" {u}" if u else ""
    if start < lower:
        raise ValueError(f"{n_start} = {start:g}{tail} is out of range: it must be >= {lower:g}{tail}")
    if stop < lower:
        raise ValueError(f"{n_stop} = {stop:g}{tail} is out of range: it must be >= {lower:g}{tail}")
    if stop < start:
        raise ValueError(f"{n_stop} = {stop:g}{tail} is below {n_start} = {start:g}{tail}: "
                         f"it must be >= {n_start}")
    if step <= 0:
        raise ValueError(f"{n_step} = {step:g}{tail} is out of range: it must be > 0{tail} "
                         f"(at most {n_stop} - {n_start} = {stop - start:g}{tail} for more than one value)")
    count = math.floor((stop - start) / step * (1 + 1e-12)) + 1
    if count > MAX_POINTS:
        raise ValueError(f"{n_step} = {step:g}{tail} gives {count:,} values from {start:g} to {stop:g}{tail}, "
                         f"more than {MAX_POINTS:,}: it must be >= {(stop - start) / (MAX_POINTS - 1):.3g}{tail}")
    return start + step * np.arange(count)
