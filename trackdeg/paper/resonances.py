"""The receptance studies of the book (Appendix A, Fig 4): receptance Datasets, peak finding in
frequency, the pinned-pinned peak with and without the wheel, and the first wheel/track resonance of
the Table 1 variants. Frequencies in Hz, receptances in m/N; every variable and coordinate carries
``units`` and ``long_name``.
"""

from __future__ import annotations

import numpy as np
import xarray as xr
from scipy.optimize import minimize_scalar

from ..parameters import Track, Wheel
from ..rail import check_beam
from ..receptance import (
    DEFAULT_SLEEPERS,
    first_resonance,
    pinned_pinned_closed_form,
    pinned_pinned_frequency,
    receptance,
)
from ..sweeps import design_variants

__all__ = ["first_resonances", "peak_frequency", "pinned_pinned_study", "receptance_dataset", "variant_resonances"]


def _attrs(units, long_name):
    return {"units": units, "long_name": long_name}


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
