"""Small studies built on the solver, returned as labelled xarray Datasets.

Used by the book's chapters: the convergence of the
solution in the number of contact-force harmonics (paper Fig 2), a check of the
default truncations by doubling them, time histories over a sleeper period,
receptance Datasets (Appendix A, Fig 4), the receptance with the wheel standing
at a different point than the force, and summaries of the one-at-a-time study
(peak speeds, effects of the parameter levels). SI units throughout; every
variable and coordinate carries ``units`` and ``long_name``.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import xarray as xr
from scipy.optimize import minimize_scalar

from ..energy import energy_per_unit_damping
from ..moving import DEFAULT_NUMERICS, Numerics, Solution, solve
from ..parameters import Track, Wheel
from ..rail import check_beam
from ..receptance import (
    DEFAULT_SLEEPERS,
    first_resonance,
    pinned_pinned_closed_form,
    pinned_pinned_frequency,
    receptance,
)
from ..stiffness import dynamic_stiffness
from ..sweeps import design_variants

__all__ = ["harmonics_convergence", "doubling_check", "history_dataset", "receptance_dataset",
           "peak_frequency", "pinned_pinned_study", "beam_on_elastic_foundation_stiffness",
           "level_effects", "variant_resonances", "first_resonances", "dynamic_stiffness_dataset"]


def _attrs(units, long_name):
    return {"units": units, "long_name": long_name}


def _speed_coord(speeds):
    speeds = np.asarray(speeds, dtype=float)
    return {"speed": ("speed", speeds, _attrs("m s-1", "train speed")),
            "speed_kmh": ("speed", 3.6 * speeds, _attrs("km h-1", "train speed"))}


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
        coords=_speed_coord(speeds), attrs={"beam": beam})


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


def receptance_dataset(track: Track, frequency, *, wheel_masses=(0.0, 600.0, 900.0, 1200.0),
                       positions=("sleeper", "midspan"), wheel: Wheel | None = None,
                       beam: str = "timoshenko", sleepers: int = DEFAULT_SLEEPERS) -> xr.Dataset:
    """Receptance of the track, free and with the wheel (Appendix A, Fig 4).

    Calls :func:`trackdeg.receptance` (force and wheel at the same point) for
    each excitation position and wheel mass; ``wheel_mass = 0`` is the free
    track (Z_w = 0 in eq A.8).

    Parameters
    ----------
    frequency : array_like
        Frequencies, Hz (> 0).
    wheel_masses : sequence of float
        Unsprung masses m_w, kg; 0 means no wheel.
    positions : sequence of {"sleeper", "midspan"}
    wheel : Wheel, optional
        Template for the load and contact stiffness (default nominal wheel).
    sleepers : int
        Sleepers kept in eq (A.6).

    Returns
    -------
    xarray.Dataset
        ``receptance`` (complex, m/N) and ``magnitude`` (m/N), dimensions
        (``position``, ``wheel_mass``, ``frequency``).
    """
    base = Wheel() if wheel is None else wheel
    f = np.asarray(frequency, dtype=float)
    data = np.empty((len(positions), len(wheel_masses), f.size), dtype=complex)
    for i, pos in enumerate(positions):
        for j, mw in enumerate(wheel_masses):
            w = None if mw == 0 else Wheel(float(mw), base.wheel_load, base.contact_stiffness)
            data[i, j] = receptance(track, f, pos, wheel=w, beam=beam, sleepers=sleepers)
    dims = ("position", "wheel_mass", "frequency")
    return xr.Dataset(
        {"receptance": (dims, data, _attrs("m N-1", "rail receptance at the excitation point")),
         "magnitude": (dims, np.abs(data), _attrs("m N-1", "magnitude of the rail receptance"))},
        coords={"position": ("position", list(positions), _attrs("1", "excitation point")),
                "wheel_mass": ("wheel_mass", np.asarray(wheel_masses, float),
                               _attrs("kg", "unsprung wheel mass at the excitation point (0: no wheel)")),
                "frequency": ("frequency", f, _attrs("Hz", "frequency"))},
        attrs={"beam": beam, "sleepers": int(sleepers)})


def peak_frequency(response, bracket, step: float = 1.0) -> float:
    """Frequency (Hz) of the largest abs(response) inside ``bracket``, refined.

    ``response`` maps an array of frequencies (Hz) to complex (or real) values,
    e.g. ``lambda f: trackdeg.receptance(track, f, "midspan")``. The largest
    magnitude on a grid of spacing ``step`` is refined by a bounded scalar
    search. If it sits on an end of the bracket there is no peak inside the
    bracket and NaN is returned (rather than the bracket edge).

    Parameters
    ----------
    response : callable
    bracket : (float, float)
        Frequency range, Hz.
    step : float
        Grid spacing, Hz.
    """
    lo, hi = map(float, bracket)
    grid = np.arange(lo, hi + 0.5 * step, step)
    mag = np.abs(np.asarray(response(grid)))
    i = int(np.argmax(mag))
    if i == 0 or i == grid.size - 1:
        return float("nan")
    res = minimize_scalar(lambda x: -abs(np.asarray(response(np.array([x])))[0]),
                          bounds=(grid[i - 1], grid[i + 1]), method="bounded", options={"xatol": 1e-3})
    return float(res.x)


def pinned_pinned_study(track: Track, wheel: Wheel, frequency, *, beam: str = "timoshenko",
                        sleepers: int = DEFAULT_SLEEPERS, width: float = 0.25) -> xr.Dataset:
    """The pinned-pinned peak of the midspan receptance, without and with the wheel (Appendix A, Fig 4).

    Searches ``(1 -/+ width)`` times the closed form of ``beam``: the free
    track's peak (:func:`trackdeg.pinned_pinned_frequency`), its height with
    ``sleepers`` and twice as many (the undamped mode's height grows with the
    modelled length), the peak with the wheel at the excitation point (NaN when
    the wheel suppresses it), the highest peak above the bracket's lower end
    with the wheel there, and, for the literal reading of eq (A.6), the peak
    and the first peak with the wheel above the neighbouring sleeper
    (``wheel_position = -l_s / 2``).

    Parameters
    ----------
    frequency : array_like
        Frequencies of the receptance with the wheel above the neighbouring sleeper, Hz.
    sleepers : int
        Sleepers kept on each side in eq (A.6).
    width : float
        Half-width of the search bracket relative to the closed form.

    Returns
    -------
    xarray.Dataset
        Scalars (Hz unless said): ``pinned_pinned_frequency``, the closed forms
        ``pinned_pinned_closed_form_timoshenko``/``_euler``, ``bracket_low``/``_high``,
        ``height_ratio_doubled_sleepers`` (1), ``pinned_pinned_wheel_at_point``,
        ``highest_peak_wheel_at_point`` (from the bracket up to the largest frequency),
        ``pinned_pinned_wheel_at_sleeper``,
        ``first_resonance_wheel_at_sleeper``; along ``frequency`` the complex
        ``receptance_wheel_at_sleeper`` (m/N).
    """
    f = np.asarray(frequency, dtype=float)
    closed = {b: pinned_pinned_closed_form(track, b) for b in ("timoshenko", "euler")}
    f_cf = closed[check_beam(beam)]
    bracket = ((1 - width) * f_cf, (1 + width) * f_cf)
    heights = []
    for n in (sleepers, 2 * sleepers):
        def midspan(x, n=n):
            return receptance(track, x, "midspan", beam=beam, sleepers=n)
        heights.append(abs(midspan(peak_frequency(midspan, (f_cf - 3.0, f_cf + 3.0), step=0.05))))
    nominal = Wheel(wheel.wheel_mass, wheel.wheel_load, wheel.contact_stiffness)

    def at_point(x):
        return receptance(track, x, "midspan", wheel=nominal, beam=beam, sleepers=sleepers)

    def apart(x):
        return receptance(track, x, "midspan", wheel=nominal, wheel_position=-track.sleeper_spacing / 2,
                          beam=beam, sleepers=sleepers)

    top = max(float(f.max()), bracket[1])
    hz = {"pinned_pinned_frequency": (pinned_pinned_frequency(track, beam=beam, bracket=bracket, sleepers=sleepers),
                                      "pinned-pinned peak of the midspan receptance, track only"),
          **{f"pinned_pinned_closed_form_{b}": (v, f"pinned-pinned frequency, {b} rail on rigid supports")
             for b, v in closed.items()},
          "bracket_low": (bracket[0], "lower end of the pinned-pinned search bracket"),
          "bracket_high": (bracket[1], "upper end of the pinned-pinned search bracket"),
          "pinned_pinned_wheel_at_point": (peak_frequency(at_point, bracket, step=2.0),
                                           "pinned-pinned peak at midspan, wheel at the excitation point (NaN: none)"),
          "highest_peak_wheel_at_point": (peak_frequency(at_point, (bracket[0], top), step=2.0),
                                          "largest high-frequency peak at midspan, wheel at the excitation point"),
          "pinned_pinned_wheel_at_sleeper": (peak_frequency(apart, bracket, step=2.0),
                                             "pinned-pinned peak at midspan, wheel above the next sleeper"),
          "first_resonance_wheel_at_sleeper": (peak_frequency(apart, (10.0, 200.0), step=1.0),
                                               "first peak at midspan, wheel above the next sleeper")}
    data = {k: ((), float(v), _attrs("Hz", text)) for k, (v, text) in hz.items()}
    data["height_ratio_doubled_sleepers"] = ((), float(heights[1] / heights[0]), _attrs(
        "1", f"pinned-pinned peak height with {2 * sleepers} sleepers / with {sleepers}"))
    data["receptance_wheel_at_sleeper"] = ("frequency", apart(f), _attrs(
        "m N-1", "receptance at midspan, wheel (nominal mass) above the neighbouring sleeper"))
    return xr.Dataset(data, coords={"frequency": ("frequency", f, _attrs("Hz", "frequency"))},
                      attrs={"beam": beam, "sleepers": int(sleepers)})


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


def variant_resonances(track: Track, wheel: Wheel, *, position="sleeper", beam="timoshenko",
                       sleepers: int = DEFAULT_SLEEPERS, bracket=(10.0, 300.0)) -> xr.DataArray:
    """First wheel/track resonance (Hz) of each one-at-a-time variant of Table 1.

    Uses :func:`trackdeg.design_variants` and :func:`trackdeg.first_resonance`
    with the wheel; identical variants are computed once.

    Returns
    -------
    xarray.DataArray
        Dimensions (``parameter``, ``level``), Hz.
    """
    variants = design_variants(track, wheel)
    cache, rows = {}, []
    for levels in variants.values():
        row = []
        for lvl in ("lower", "nominal", "upper"):
            key = levels[lvl]
            if key not in cache:
                cache[key] = first_resonance(key[0], wheel=key[1], position=position, beam=beam,
                                             sleepers=sleepers, bracket=bracket)
            row.append(cache[key])
        rows.append(row)
    return xr.DataArray(
        np.array(rows), dims=("parameter", "level"),
        coords={"parameter": ("parameter", list(variants), _attrs("1", "design parameter varied")),
                "level": ("level", ["lower", "nominal", "upper"], _attrs("1", "Table 1 level"))},
        attrs=_attrs("Hz", "first wheel/track resonance (receptance with the wheel)"))


def first_resonances(track: Track, wheel: Wheel, wheel_masses, *, positions=("sleeper", "midspan"),
                     beam: str = "timoshenko", sleepers: int = DEFAULT_SLEEPERS) -> xr.DataArray:
    """First peak of the receptance (Hz) per excitation position and wheel mass (0: the free track).

    :func:`trackdeg.first_resonance` with the wheel (``wheel``'s load and contact
    stiffness, mass from ``wheel_masses``) standing at the excitation point.

    Returns
    -------
    xarray.DataArray
        Dimensions (``position``, ``wheel_mass``), Hz.
    """
    rows = [[first_resonance(track, wheel=None if m == 0 else Wheel(float(m), wheel.wheel_load,
                                                                  wheel.contact_stiffness),
                             position=pos, beam=beam, sleepers=sleepers) for m in wheel_masses]
            for pos in positions]
    return xr.DataArray(
        np.array(rows), dims=("position", "wheel_mass"),
        coords={"position": ("position", list(positions), _attrs("1", "excitation point")),
                "wheel_mass": ("wheel_mass", np.asarray(wheel_masses, float),
                               _attrs("kg", "unsprung wheel mass at the excitation point (0: no wheel)"))},
        attrs=_attrs("Hz", "first resonance of the receptance (wheel at the excitation point)"))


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
                      coords=_speed_coord(speeds), attrs={"harmonics": int(harmonics), "beam": beam})


def matching_value(track: Track, wheel: Wheel, name: str, target: float, speed: float, bracket, *,
                   beam: str = "timoshenko") -> float:
    """Value of parameter ``name`` (SI) in ``bracket`` at which E_b/c_b at ``speed`` equals ``target``.

    NaN when E_b/c_b - target does not change sign over the bracket (no such value).
    """
    from scipy.optimize import brentq

    from ..parameters import with_parameters

    def miss(x):
        t, w = with_parameters(track, wheel, **{name: x})
        return energy_per_unit_damping(solve(t, w, speed, beam=beam)) - target

    lo, hi = map(float, bracket)
    f_lo, f_hi = miss(lo), miss(hi)
    if np.sign(f_lo) == np.sign(f_hi):
        return float("nan")
    return float(brentq(miss, lo, hi, xtol=1e-3 * abs(hi - lo)))
