"""Small studies built on the solver, returned as labelled xarray Datasets.

Used by the book's chapters: the convergence of the
solution in the number of contact-force harmonics (paper Fig 2), a check of the
default truncations by doubling them, time histories over a sleeper period,
the dynamic stiffness over a period and summaries of the one-at-a-time study
(effects of the parameter levels). The receptance studies (Appendix A, Fig 4)
are in :mod:`.resonances` and importable from here too. SI units throughout;
every variable and coordinate carries ``units`` and ``long_name``.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import xarray as xr

from ..energy import energy_per_unit_damping
from ..moving import DEFAULT_NUMERICS, Numerics, Solution, solve
from ..parameters import Track, Wheel, with_parameters
from ..rail import check_beam
from ..stiffness import dynamic_stiffness
from ..sweeps.labels import speed_coords
from .resonances import (
    _attrs,
    first_resonances,
    peak_frequency,
    pinned_pinned_study,
    receptance_dataset,
    variant_resonances,
)

__all__ = ["harmonics_convergence", "doubling_check", "history_dataset", "receptance_dataset",
           "peak_frequency", "pinned_pinned_study", "beam_on_elastic_foundation_stiffness",
           "level_effects", "variant_resonances", "first_resonances", "dynamic_stiffness_dataset",
           "truncation_check", "matching_value"]


def harmonics_convergence(track: Track, wheel: Wheel, speed: float, harmonics, *,
                          beams=("timoshenko", "euler"),
                          numerics: Numerics = DEFAULT_NUMERICS) -> xr.Dataset:
    """Ballast dissipation against the number of contact-force harmonics (paper Fig 2).

    Solves with ``Numerics(harmonics=N)`` for each N in ``harmonics`` (all other
    truncations from ``numerics``). Deliberately under-resolved cases are part of
    the study, so the solver's convergence warning is switched off for these
    solves; the harmonics error estimate is returned instead.

    Parameters
    ----------
    track : Track
    wheel : Wheel
    speed : float
        Train speed, m/s (> 0).
    harmonics : sequence of int
        Values of N_t (2 N_t + 1 Fourier terms).
    beams : sequence of {"timoshenko", "euler"}
    numerics : Numerics
        Template for the other truncations.

    Returns
    -------
    xarray.Dataset
        Dimensions (``beam``, ``harmonics``): ``energy_per_unit_damping`` (m^2/s),
        ``relative_difference`` to the largest N_t of the same beam (1),
        ``error_estimate`` (the solver's harmonics estimate, 1); coordinate
        ``terms`` = 2 N_t + 1.
    """
    harmonics = np.asarray(harmonics, dtype=int)
    beams = [check_beam(b) for b in beams]
    energy = np.empty((len(beams), harmonics.size))
    estimate = np.empty_like(energy)
    for i, beam in enumerate(beams):
        for j, n in enumerate(harmonics):
            num = dataclasses.replace(numerics, harmonics=int(n))
            sol = solve(track, wheel, speed, beam=beam, numerics=num, warn=False)
            energy[i, j] = energy_per_unit_damping(sol)
            estimate[i, j] = sol.error_estimates.get("harmonics", 0.0)
    ref = energy[:, [int(np.argmax(harmonics))]]
    return xr.Dataset(
        {"energy_per_unit_damping": (("beam", "harmonics"), energy,
                                     _attrs("m2 s-1", "ballast dissipation per passage per unit damping E_b/c_b")),
         "relative_difference": (("beam", "harmonics"), energy / ref - 1,
                                 _attrs("1", "relative difference of E_b/c_b to the largest N_t")),
         "error_estimate": (("beam", "harmonics"), estimate,
                            _attrs("1", "solver's harmonics error estimate"))},
        coords={"beam": ("beam", beams, _attrs("1", "beam theory")),
                "harmonics": ("harmonics", harmonics, _attrs("1", "N_t, harmonics kept on each side")),
                "terms": ("harmonics", 2 * harmonics + 1, _attrs("1", "Fourier terms 2 N_t + 1"))},
        attrs={"speed": float(speed)})


def _period_samples(sol: Solution, samples: int):
    return np.linspace(0.0, sol.period, samples, endpoint=False)


def doubling_check(track: Track, wheel: Wheel, speeds, *, beam: str = "timoshenko",
                   numerics: Numerics = DEFAULT_NUMERICS, samples: int = 256) -> xr.Dataset:
    """Relative change of the results when every truncation is doubled.

    Compares the solution with ``numerics`` against one with
    ``numerics.doubled()`` (harmonics, frequency reach, Floquet zones, quadrature
    panels all doubled) at each speed.

    Parameters
    ----------
    speeds : array_like
        Train speeds, m/s (> 0).
    samples : int
        Time samples per sleeper period for the histories.

    Returns
    -------
    xarray.Dataset
        Dimension ``speed``: ``harmonics`` (N_t of ``numerics``),
        ``energy_per_unit_damping`` (m^2/s), and the relative changes
        ``change_energy`` (of E_b/c_b), ``change_deflection`` (max abs(change of the
        rail deflection under the wheel) / max deflection) and
        ``change_contact_force`` (max abs(change of F_c(t)) / Q) and
        ``change_contact_force_dynamic`` (the same, relative to the peak-to-peak
        range of F_c).
    """
    speeds = np.asarray(speeds, dtype=float)
    rows = []
    for v in speeds:
        a = solve(track, wheel, v, beam=beam, numerics=numerics)
        b = solve(track, wheel, v, beam=beam, numerics=numerics.doubled())
        t = _period_samples(a, samples)
        ea, eb = energy_per_unit_damping(a), energy_per_unit_damping(b)
        ua, ub = a.rail_deflection_history(t), b.rail_deflection_history(t)
        fa, fb = a.contact_force_history(t), b.contact_force_history(t)
        rows.append((int(a.harmonic_index.max()), ea, abs(eb / ea - 1),
                     np.abs(ub - ua).max() / np.abs(ua).max(),
                     np.abs(fb - fa).max() / wheel.wheel_load,
                     np.abs(fb - fa).max() / np.ptp(fb)))
    n, e, de, du, df, dd = map(np.array, zip(*rows))
    return xr.Dataset(
        {"harmonics": ("speed", n, _attrs("1", "N_t of the default truncation")),
         "energy_per_unit_damping": ("speed", e, _attrs("m2 s-1", "E_b/c_b, default truncation")),
         "change_energy": ("speed", de, _attrs("1", "relative change of E_b/c_b when truncations are doubled")),
         "change_deflection": ("speed", du, _attrs("1", "max change of the rail deflection under the wheel, relative")),
         "change_contact_force": ("speed", df, _attrs("1", "max change of the contact force, relative to Q")),
         "change_contact_force_dynamic": ("speed", dd, _attrs(
             "1", "max change of the contact force, relative to its peak-to-peak range"))},
        coords=speed_coords(speeds), attrs={"beam": beam})


def history_dataset(sol: Solution, samples: int = 200, sleeper_periods: float = 3.0) -> xr.Dataset:
    """Time histories of one solution (paper Section 2.1), as a Dataset.

    Over one sleeper period (t = 0 with the wheel above sleeper 0): contact
    force, rail deflection under the wheel, wheel displacement. Over
    ``-sleeper_periods .. +sleeper_periods`` periods: displacement and velocity
    of sleeper 0 as the wheel passes it.

    Returns
    -------
    xarray.Dataset
        Dimensions ``time`` (s, one period) and ``sleeper_time`` (s).
    """
    if sol.speed == 0:
        raise ValueError("speed = 0: time histories need a moving wheel (speed > 0 m/s)")
    t = _period_samples(sol, samples)
    ts = np.linspace(-sleeper_periods, sleeper_periods, int(2 * sleeper_periods * samples / 4) + 1) * sol.period
    return xr.Dataset(
        {"contact_force": ("time", sol.contact_force_history(t), _attrs("N", "wheel-rail contact force F_c")),
         "rail_deflection": ("time", sol.rail_deflection_history(t), _attrs("m", "rail deflection under the wheel")),
         "wheel_displacement": ("time", sol.wheel_displacement_history(t), _attrs("m", "wheel displacement")),
         "sleeper_displacement": ("sleeper_time", sol.sleeper_history(ts), _attrs("m", "displacement of sleeper 0")),
         "sleeper_velocity": ("sleeper_time", sol.sleeper_history(ts, velocity=True),
                              _attrs("m s-1", "velocity of sleeper 0"))},
        coords={"time": ("time", t, _attrs("s", "time (wheel above sleeper 0 at t = 0)")),
                "position": ("time", sol.speed * t, _attrs("m", "wheel position x = vt")),
                "sleeper_time": ("sleeper_time", ts, _attrs("s", "time (wheel above sleeper 0 at t = 0)"))},
        attrs={"speed": sol.speed, "beam": sol.beam})


def beam_on_elastic_foundation_stiffness(track: Track) -> float:
    """Static stiffness 2 k / beta of an Euler beam on a smeared foundation, N/m.

    k = k_p k_b / ((k_p + k_b) l_s) is the support stiffness per unit length
    and beta = (k / 4 EI)^(1/4).
    """
    k = track.support_static_stiffness / track.sleeper_spacing
    beta = (k / (4 * track.bending_stiffness)) ** 0.25
    return float(2 * k / beta)


def level_effects(ds: xr.Dataset, variables, speeds) -> xr.Dataset:
    """Effect of each parameter: (upper - lower) / nominal of ``variables`` at ``speeds``.

    Parameters
    ----------
    ds : xarray.Dataset
        A :func:`trackdeg.one_at_a_time` result.
    variables : sequence of str
    speeds : array_like
        Speeds, m/s; the nearest speeds of ``ds`` are used.

    Returns
    -------
    xarray.Dataset
        One variable per name in ``variables`` (units 1), dimensions
        (``parameter``, ``speed``). A positive value means the upper level
        increases the quantity.
    """
    sub = ds.sel(speed=np.asarray(speeds, float), method="nearest")
    out = {}
    for name in variables:
        x = sub[name]
        eff = ((x.sel(level="upper") - x.sel(level="lower")) / x.sel(level="nominal")).drop_vars(
            "level", errors="ignore")
        out[name] = eff.assign_attrs(_attrs("1", f"(upper - lower) / nominal of {name}"))
    return xr.Dataset(out)


def dynamic_stiffness_dataset(sol: Solution, samples: int = 256) -> xr.Dataset:
    """k_dyn,1 and k_dyn,2 (eqs 53-55) over one sleeper period, as a Dataset (N/m)."""
    t, k1, k2 = dynamic_stiffness(sol, samples)
    return xr.Dataset(
        {"k_dyn1": ("time", k1, _attrs("N m-1", "dynamic stiffness Q / w_b(vt, t) (eq 54)")),
         "k_dyn2": ("time", k2, _attrs("N m-1", "dynamic stiffness F_c(t) / w_b(vt, t) (eq 55)"))},
        coords={"time": ("time", t, _attrs("s", "time (wheel above sleeper 0 at t = 0)")),
                "position": ("time", sol.speed * t, _attrs("m", "wheel position x = vt"))},
        attrs={"speed": sol.speed, "beam": sol.beam})


def truncation_check(track: Track, wheel: Wheel, speeds, *, harmonics: int = 7, beam: str = "timoshenko",
                     numerics: Numerics = DEFAULT_NUMERICS) -> xr.Dataset:
    """E_b/c_b with the converged truncation and with a fixed coarse N_t (the paper's 15 terms: N_t = 7).

    Parameters
    ----------
    speeds : array_like
        Train speeds, m/s (> 0).
    harmonics : int
        The coarse N_t.

    Returns
    -------
    xarray.Dataset
        ``converged`` and ``coarse`` E_b/c_b (m^2/s) along ``speed``.
    """
    speeds = np.asarray(speeds, float)
    coarse_num = dataclasses.replace(numerics, harmonics=int(harmonics))
    conv = [energy_per_unit_damping(solve(track, wheel, v, beam=beam, numerics=numerics)) for v in speeds]
    coarse = [energy_per_unit_damping(solve(track, wheel, v, beam=beam, numerics=coarse_num, warn=False))
              for v in speeds]
    unit = "m2 s-1"
    return xr.Dataset({"converged": ("speed", np.array(conv), _attrs(unit, "E_b/c_b, converged truncation")),
                       "coarse": ("speed", np.array(coarse), _attrs(unit, f"E_b/c_b with N_t = {harmonics}"))},
                      coords=speed_coords(speeds), attrs={"harmonics": int(harmonics), "beam": beam})


def matching_value(track: Track, wheel: Wheel, name: str, target: float, speed: float, bracket, *,
                   beam: str = "timoshenko") -> float:
    """Value of parameter ``name`` (SI) in ``bracket`` at which E_b/c_b at ``speed`` equals ``target``.

    NaN when E_b/c_b - target does not change sign over the bracket (no such value).
    """
    from scipy.optimize import brentq

    def miss(x):
        t, w = with_parameters(track, wheel, **{name: x})
        return energy_per_unit_damping(solve(t, w, speed, beam=beam)) - target

    lo, hi = map(float, bracket)
    f_lo, f_hi = miss(lo), miss(hi)
    if np.sign(f_lo) == np.sign(f_hi):
        return float("nan")
    return float(brentq(miss, lo, hi, xtol=1e-3 * abs(hi - lo)))
