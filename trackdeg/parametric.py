"""Speed sweeps and the one-at-a-time parametric study of Table 1, as labelled xarray Datasets."""

from __future__ import annotations

import warnings

import numpy as np
import xarray as xr

from .energy import energy_per_unit_damping
from .moving import DEFAULT_NUMERICS, ConvergenceWarning, Numerics, solve
from .parameters import NOMINAL_TRACK, NOMINAL_WHEEL, TABLE1, Track, Wheel, parameters_dict, rail_profile, with_parameters
from .stiffness import dynamic_stiffness_variation, static_stiffness

LEVELS = ("lower", "nominal", "upper")

VARIABLES = {
    "energy_per_unit_damping": ("m2 s-1", "ballast dissipation per wheel passage per unit ballast damping E_b/c_b"),
    "ballast_energy": ("J", "energy dissipated in one ballast damper per wheel passage"),
    "contact_force_range": ("N", "peak-to-peak contact force over a sleeper period"),
    "dynamic_stiffness_variation_1": ("percent", "variation of k_dyn,1 = Q/w over a period, % of k_st at midspan (eq 56)"),
    "dynamic_stiffness_variation_2": ("percent", "variation of k_dyn,2 = F_c/w over a period, % of k_st at midspan (eq 56)"),
    "error_estimate": ("1", "largest relative error estimate of the solution (quadrature, harmonics)"),
    "contact_force_amplitude": ("N", "contact force amplitude: half its peak-to-peak variation over a sleeper period"),
    "static_stiffness_sleeper": ("N/m", "static track stiffness with the load above a sleeper"),
    "static_stiffness_midspan": ("N/m", "static track stiffness with the load at midspan"),
}
SWEEP_OUTPUTS = ("energy_per_unit_damping", "ballast_energy", "contact_force_range")
"""What :func:`speed_sweep` returns, besides the error estimate (and the dynamic stiffness on request)."""
STIFFNESS_OUTPUTS = ("dynamic_stiffness_variation_1", "dynamic_stiffness_variation_2")


def _speed_coords(speeds):
    speeds = np.asarray(speeds, dtype=float)
    return {
        "speed": ("speed", speeds, {"units": "m s-1", "long_name": "train speed"}),
        "speed_kmh": ("speed", speeds * 3.6, {"units": "km h-1", "long_name": "train speed"}),
    }


def evaluate(track: Track, wheel: Wheel, speed: float, outputs=SWEEP_OUTPUTS, *, beam="timoshenko",
             numerics: Numerics = DEFAULT_NUMERICS, warn: bool = True) -> dict:
    """The ``outputs`` (names of VARIABLES) of one case, plus its error estimate, as floats.

    The case is solved once and each quantity computed at most once.
    """
    unknown = [o for o in outputs if o not in VARIABLES]
    if unknown:
        raise ValueError(f"unknown output(s) {unknown}; valid: {sorted(VARIABLES)}")
    sol = solve(track, wheel, speed, beam=beam, numerics=numerics, warn=warn)
    out = {"error_estimate": max(sol.error_estimates.values(), default=0.0)}
    wanted = set(outputs)
    if wanted & {"energy_per_unit_damping", "ballast_energy"}:
        e = energy_per_unit_damping(sol)
        out.update(energy_per_unit_damping=e, ballast_energy=e * track.ballast_damping)
    if wanted & {"contact_force_range", "contact_force_amplitude"}:
        t = np.linspace(0, sol.period, 16 * sol.harmonic_index.size, endpoint=False) if speed else np.zeros(1)
        span = float(np.ptp(sol.contact_force_history(t)))
        out.update(contact_force_range=span, contact_force_amplitude=span / 2)
    if wanted & {"dynamic_stiffness_variation_1", "dynamic_stiffness_variation_2"}:
        d1, d2 = dynamic_stiffness_variation(sol) if speed else (0.0, 0.0)
        out.update(dynamic_stiffness_variation_1=d1, dynamic_stiffness_variation_2=d2)
    if "static_stiffness_sleeper" in wanted:
        out["static_stiffness_sleeper"] = static_stiffness(track, 0.0, beam=beam)
    if "static_stiffness_midspan" in wanted:
        out["static_stiffness_midspan"] = static_stiffness(track, track.sleeper_spacing / 2, beam=beam)
    return {k: out[k] for k in (*outputs, "error_estimate")}


def speed_sweep(track: Track = NOMINAL_TRACK, wheel: Wheel = NOMINAL_WHEEL, speeds=None, *,
                beam="timoshenko", numerics: Numerics = DEFAULT_NUMERICS,
                stiffness: bool = False) -> xr.Dataset:
    """Evaluate one track over a range of speeds (m/s).

    Returns a Dataset with dimension ``speed`` and the VARIABLES (the dynamic
    stiffness only with ``stiffness=True``), each with ``units`` and
    ``long_name``; the parameters are global attributes. A non-converged case
    warns once per sweep with the worst error estimate.
    """
    speeds = np.linspace(0, 300 / 3.6, 61) if speeds is None else np.asarray(speeds, float)
    rows = []
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always", ConvergenceWarning)
        for v in speeds:
            rows.append(evaluate(track, wheel, v, SWEEP_OUTPUTS + (STIFFNESS_OUTPUTS if stiffness else ()),
                                 beam=beam, numerics=numerics))
    conv = [w for w in caught if issubclass(w.category, ConvergenceWarning)]
    for w in caught:
        if not issubclass(w.category, ConvergenceWarning):
            warnings.warn_explicit(w.message, w.category, w.filename, w.lineno)
    if conv:
        warnings.warn(f"{len(conv)} of {speeds.size} speeds not converged; first: {conv[0].message}",
                      ConvergenceWarning, stacklevel=2)
    data = {k: ("speed", np.array([r[k] for r in rows]), {"units": VARIABLES[k][0], "long_name": VARIABLES[k][1]})
            for k in rows[0]}
    attrs = {**parameters_dict(track, wheel), "beam": beam, "track_name": track.name}
    return xr.Dataset(data, coords=_speed_coords(speeds), attrs=attrs)


def design_variants(track: Track = NOMINAL_TRACK, wheel: Wheel = NOMINAL_WHEEL, table=None):
    """The one-at-a-time variants of Table 1: {parameter: {level: (track, wheel)}}.

    ``table`` maps a parameter to (lower, nominal, upper) values (default
    :data:`TABLE1`); the rail profile varies from "54E1 (paper)" (lower and
    nominal) to "60E1 (paper)" (upper), as in Fig 12.
    """
    table = TABLE1 if table is None else table
    out = {}
    for name, values in table.items():
        out[name] = {lvl: with_parameters(track, wheel, **{name: val}) for lvl, val in zip(LEVELS, values)}
    out["rail_profile"] = {"lower": (rail_profile("54E1 (paper)", track), wheel),
                           "nominal": (rail_profile("54E1 (paper)", track), wheel),
                           "upper": (rail_profile("60E1 (paper)", track), wheel)}
    return out


def one_at_a_time(track: Track = NOMINAL_TRACK, wheel: Wheel = NOMINAL_WHEEL, speeds=None, *,
                  beam="timoshenko", numerics: Numerics = DEFAULT_NUMERICS, stiffness=False,
                  table=None) -> xr.Dataset:
    """The paper's parametric study: each design parameter at its Table 1 levels.

    Returns a Dataset with dimensions (``parameter``, ``level``, ``speed``) and
    a variable ``value`` giving the parameter value at each level (SI; for the
    rail profile, its bending stiffness).
    """
    variants = design_variants(track, wheel, table)
    sweeps, values, done = [], [], {}
    for name, levels in variants.items():
        row = []
        for lvl in LEVELS:
            case = levels[lvl]
            if case not in done:  # the nominal track recurs in every row
                done[case] = speed_sweep(*case, speeds, beam=beam, numerics=numerics, stiffness=stiffness)
            row.append(done[case])
        sweeps.append(xr.concat(row, dim="level", combine_attrs="override"))
        key = "bending_stiffness" if name == "rail_profile" else name
        values.append([parameters_dict(*levels[lvl])[key] for lvl in LEVELS])
    ds = xr.concat(sweeps, dim="parameter", combine_attrs="override")
    ds = ds.assign_coords(
        parameter=("parameter", list(variants), {"long_name": "design parameter varied", "units": "1"}),
        level=("level", list(LEVELS), {"long_name": "Table 1 level", "units": "1"}))
    ds["value"] = (("parameter", "level"), np.array(values),
                   {"units": "SI (see parameter)", "long_name": "parameter value at each level"})
    ds.attrs = {**parameters_dict(track, wheel), "beam": beam}
    return ds


def parameter_grid(track: Track = NOMINAL_TRACK, wheel: Wheel = NOMINAL_WHEEL, name="ballast_stiffness",
                   values=None, speeds=None, *, beam="timoshenko",
                   numerics: Numerics = DEFAULT_NUMERICS, unit="N/m") -> xr.Dataset:
    """E_b/c_b over a grid of one parameter's ``values`` and ``speeds`` (Fig 6)."""
    rows = [speed_sweep(*with_parameters(track, wheel, **{name: val}), speeds, beam=beam, numerics=numerics)
            for val in values]
    ds = xr.concat(rows, dim=name, combine_attrs="override")
    ds = ds.assign_coords({name: (name, np.asarray(values, float), {"units": unit, "long_name": name.replace("_", " ")})})
    ds.attrs = {**parameters_dict(track, wheel), "beam": beam, "varied": name}
    return ds
