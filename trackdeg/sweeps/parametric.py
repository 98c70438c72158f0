"""Speed sweeps and the one-at-a-time parametric study of Table 1, on the sweep engine.

Each function is a plan for :func:`trackdeg.sweep` (run in-process, no
progress bar) and a reshaping of its labelled result.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import xarray as xr

from ..io import track_label
from ..moving import DEFAULT_NUMERICS, Numerics
from ..parameters import (
    NOMINAL_TRACK,
    NOMINAL_WHEEL,
    PARAMETERS,
    TABLE1,
    UNITS,
    Track,
    Wheel,
    parameters_dict,
    rail_profile,
    with_parameters,
)
from .cases import STIFFNESS_OUTPUTS, SWEEP_OUTPUTS
from .engine import sweep
from .labels import speed_values

LEVELS = ("lower", "nominal", "upper")
DEFAULT_SPEEDS = np.linspace(0, 300 / 3.6, 61)
"""Default speeds of a speed sweep, m/s: 0 to 300 km/h every 5 km/h."""
RAIL_LEVELS = ("54E1 (paper)", None, "60E1 (paper)")
"""The rail profile's lower and upper levels (Fig 12); the nominal is the rail of the given track."""


def _attrs(track, wheel, beam, numerics, **extra) -> dict:
    return {**parameters_dict(track, wheel), "beam": beam, "track_name": track_label(track, wheel),
            "numerics": json.dumps(dataclasses.asdict(numerics)), **extra}


def _run(track, wheel, speeds, outputs, beam, numerics, **values) -> xr.Dataset:
    return sweep(track, wheel, speed=speed_values(speeds), outputs=outputs, beam=beam, numerics=numerics,
                 client="serial", progress=False, **values)


def speed_sweep(track: Track = NOMINAL_TRACK, wheel: Wheel = NOMINAL_WHEEL, speeds=None, *,
                beam="timoshenko", numerics: Numerics = DEFAULT_NUMERICS,
                stiffness: bool = False) -> xr.Dataset:
    """Evaluate one track over a range of speeds (m/s).

    Returns a Dataset with dimension ``speed`` and the :data:`SWEEP_OUTPUTS`
    (E_b/c_b and the ballast energy; the dynamic stiffness variations too with
    ``stiffness=True``), each with ``units`` and ``long_name``, and their error
    estimates (``error_estimate`` of E_b/c_b, ``error_estimate_<output>`` of the
    waveform outputs); the parameters, beam and numerics are global attributes.
    Other outputs (the contact-force range) come from :func:`trackdeg.sweep`.
    A non-converged case warns once per sweep, naming each output over its tolerance.
    """
    speeds = DEFAULT_SPEEDS if speeds is None else speeds
    outputs = SWEEP_OUTPUTS + (STIFFNESS_OUTPUTS if stiffness else ())
    ds = _run(track, wheel, speeds, outputs, beam, numerics)
    ds.attrs = _attrs(track, wheel, beam, numerics)
    return ds


def design_variants(track: Track = NOMINAL_TRACK, wheel: Wheel = NOMINAL_WHEEL, table=None):
    """The one-at-a-time variants of Table 1 around the given design: {parameter: {level: (track, wheel)}}.

    ``table`` maps a parameter to (lower, nominal, upper) values (default
    :data:`TABLE1`): the lower and upper levels take the table's values, the
    nominal level is ``track`` and ``wheel`` as given (the table's nominal
    column is not used). The rail profile varies from "54E1 (paper)" (lower)
    to "60E1 (paper)" (upper), as in Fig 12, around the given rail.
    """
    table = TABLE1 if table is None else table
    out = {}
    for name, (lower, _, upper) in table.items():
        out[name] = {"lower": with_parameters(track, wheel, **{name: lower}), "nominal": (track, wheel),
                     "upper": with_parameters(track, wheel, **{name: upper})}
    out["rail_profile"] = {lvl: (track, wheel) if prof is None else (rail_profile(prof, track), wheel)
                           for lvl, prof in zip(LEVELS, RAIL_LEVELS)}
    return out


def one_at_a_time(track: Track = NOMINAL_TRACK, wheel: Wheel = NOMINAL_WHEEL, speeds=None, *,
                  beam="timoshenko", numerics: Numerics = DEFAULT_NUMERICS, stiffness=False,
                  table=None) -> xr.Dataset:
    """The paper's parametric study around the given design: each parameter at its lower, nominal, upper level.

    The nominal level of every row is ``track`` and ``wheel`` as given; the
    lower and upper levels are Table 1's (see :func:`design_variants`). Each
    distinct design is solved once. Returns a Dataset with dimensions
    (``parameter``, ``level``, ``speed``) and one variable ``value_<parameter>``
    per row giving the parameter value at each level (SI, with its own unit; for
    the rail profile, its bending stiffness); read it with :func:`level_values`; the attributes
    are the given design's parameters.
    """
    variants = design_variants(track, wheel, table)
    params = [[parameters_dict(*variants[p][lvl]) for lvl in LEVELS] for p in variants]
    base = parameters_dict(track, wheel)
    columns = [k for k in base if any(row[k] != base[k] for levels in params for row in levels)] or ["sleeper_mass"]
    designs = list(dict.fromkeys(tuple(row[k] for k in columns) for levels in params for row in levels))
    cases = {k: [d[j] for d in designs] for j, k in enumerate(columns)}
    outputs = SWEEP_OUTPUTS + (STIFFNESS_OUTPUTS if stiffness else ())
    runs = _run(track, wheel, DEFAULT_SPEEDS if speeds is None else speeds, outputs, beam, numerics,
                cases=cases)
    index = np.array([[designs.index(tuple(row[k] for k in columns)) for row in levels] for levels in params])
    data = {name: (("parameter", "level", "speed"), var.values[index], var.attrs)
            for name, var in runs.data_vars.items()}
    for p, levels in zip(variants, params):
        key = _value_key(p)
        info = PARAMETERS[key]
        data[f"value_{p}"] = ("level", np.array([row[key] for row in levels]),
                              {"units": info.units, "long_name": f"{info.long_name} at each level of {p}"})
    coords = {"parameter": ("parameter", list(variants), {"long_name": "design parameter varied", "units": "1"}),
              "level": ("level", list(LEVELS), {"long_name": "level: Table 1 lower and upper, nominal = the "
                                                "design given", "units": "1"}),
              **{c: runs[c].variable for c in ("speed", "speed_kmh")}}
    attrs = _attrs(track, wheel, beam, numerics, nominal_level="the design given: these attributes "
                   f"(track {track.name!r}); lower and upper levels from Table 1")
    return xr.Dataset(data, coords=coords, attrs=attrs)


def _value_key(parameter: str) -> str:
    """The Track/Wheel field that gives a one-at-a-time row's value (the rail profile: its EI)."""
    return "bending_stiffness" if parameter == "rail_profile" else parameter


def level_values(ds: xr.Dataset, parameter: str) -> xr.DataArray:
    """The values of ``parameter`` at each level of a :func:`one_at_a_time` result (SI units).

    Each row of the study has its own variable ``value_<parameter>`` (its own unit); the rail
    profile's row gives the bending stiffness EI of each profile [N m2].
    """
    name = f"value_{parameter}"
    if name not in ds:
        rows = sorted(str(v)[len("value_"):] for v in ds.data_vars if str(v).startswith("value_"))
        raise ValueError(f"no one-at-a-time row {parameter!r} in this dataset; rows: {rows}")
    return ds[name]


def parameter_grid(track: Track = NOMINAL_TRACK, wheel: Wheel = NOMINAL_WHEEL, name="ballast_stiffness",
                   values=None, speeds=None, *, beam="timoshenko",
                   numerics: Numerics = DEFAULT_NUMERICS, unit=None) -> xr.Dataset:
    """The speed-sweep outputs over a grid of one parameter's ``values`` (SI) and ``speeds`` (m/s) (Fig 6).

    ``unit`` is checked against the parameter's SI unit (:data:`trackdeg.UNITS`), which labels the axis.
    """
    if name not in UNITS:
        raise ValueError(f"unknown parameter name {name!r}; valid: {sorted(UNITS)}")
    if unit is not None and unit != UNITS[name]:
        raise ValueError(f"{name} values are in {UNITS[name]} (SI); got unit={unit!r}")
    if values is None or np.ndim(values) != 1 or len(values) == 0:
        raise ValueError(f"values must be a non-empty 1-D sequence of {name} values in {UNITS[name]}; "
                         f"got {values!r}")
    ds = _run(track, wheel, DEFAULT_SPEEDS if speeds is None else speeds, SWEEP_OUTPUTS, beam, numerics,
              **{name: list(values)})
    ds = ds.transpose(name, "speed")
    ds.attrs = _attrs(track, wheel, beam, numerics, varied=name)
    return ds
