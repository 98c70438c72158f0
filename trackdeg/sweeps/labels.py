"""Labels of sweep results: units and long names of every coordinate, the speed coordinates.

The one place where a sweep's coordinates are built, so that a speed sweep,
the one-at-a-time study and a design-space sweep label their axes alike.
"""

from __future__ import annotations

import numpy as np

from ..parameters import PARAMETERS, UNITS

LONG_NAMES = {"speed": "train speed", "speed_kmh": "train speed",
              **{name: f"{info.long_name} {info.plain_symbol}" for name, info in PARAMETERS.items()}}
"""Descriptive ``long_name`` of every parameter a sweep can vary."""

SPEED_UNITS = {"speed": ("m s-1", 1.0), "speed_kmh": ("km h-1", 1 / 3.6)}
"""The two names of the train speed: name -> (units, factor to m/s)."""
UNIT_SYMBOLS = {"speed": "m/s", "speed_kmh": "km/h"}


def to_si(name: str) -> float:
    """Factor from the unit of ``name`` to SI (1 but for ``speed_kmh``)."""
    return SPEED_UNITS[name][1] if name in SPEED_UNITS else 1.0


def si_name(name: str) -> str:
    """The SI name of a quantity: ``speed`` for either speed name."""
    return "speed" if name in SPEED_UNITS else name


def units(name: str) -> str:
    """Units of a parameter or speed name."""
    return SPEED_UNITS[name][0] if name in SPEED_UNITS else UNITS[name]


def quote(name: str, value: float) -> str:
    """``name = value unit`` in the unit of the name the user gave (km/h stays km/h)."""
    unit = UNIT_SYMBOLS.get(name, UNITS.get(name, ""))
    return f"{name} = {value:g} {unit}".rstrip()


def coordinate(name: str, values, dim: str) -> tuple:
    """A labelled coordinate ``(dim, values, attrs)`` of a parameter or speed."""
    return (dim, np.asarray(values, float), {"units": units(name), "long_name": LONG_NAMES.get(name, name)})


def speed_coords(values, name: str = "speed", dim: str | None = None) -> dict:
    """Both speed coordinates, ``speed`` (m/s) and ``speed_kmh`` (km/h), along ``dim``.

    ``values`` are in the unit of ``name``; ``dim`` defaults to ``name``.
    """
    values = np.asarray(values, float)
    dim = name if dim is None else dim
    other = "speed_kmh" if name == "speed" else "speed"
    factor = 3.6 if other == "speed_kmh" else 1 / 3.6
    return {name: coordinate(name, values, dim), other: coordinate(other, values * factor, dim)}


def speed_values(speeds, name: str = "speeds", unit: str = "m/s") -> np.ndarray:
    """A list of speeds as a 1-D float array, or a one-line ValueError naming ``name``."""
    if np.ndim(speeds) == 0:
        raise ValueError(f"{name} must be a sequence of speeds in {unit}; got the single value "
                         f"{speeds!r} (write [{speeds!r}] for one speed)")
    try:
        arr = np.asarray(speeds, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a sequence of numbers in {unit}; got {speeds!r}") from None
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D sequence of speeds in {unit}; got shape {arr.shape}")
    bad = arr[~np.isfinite(arr) | (arr < 0)]
    if bad.size:
        raise ValueError(f"{name} must be finite and >= 0 {unit}; got {bad[0]!r}")
    return arr
