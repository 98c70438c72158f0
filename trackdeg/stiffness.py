"""Static and dynamic track stiffness (paper Sections 2.2.2 and 2.2.3, eqs 44-56)."""

from __future__ import annotations

import functools
import math
import numbers
import warnings

import numpy as np
from numpy.typing import ArrayLike

from .moving import ConvergenceWarning, Solution, one_blas_thread
from .parameters import Track
from .rail import check_beam

DEFAULT_SLEEPERS = 100
"""Sleepers kept in the static solution (eq 51); 50 and 200 agree to 1e-9 relative."""
MIN_SLEEPERS = 8
"""Fewer sleepers cannot hold the rail: 2 and 4 give stiffnesses wrong in sign or by 86 %."""
STATIC_TOLERANCE = 1e-6
"""Largest accepted change of the deflection (relative to the one under the load)
when the sleepers are halved; a larger one raises a :class:`ConvergenceWarning`."""


def static_green(track: Track, beam: str, distance: ArrayLike) -> np.ndarray:
    """Static Green's function of the free infinite rail (eq 50).

    Upsilon(x) = abs(x)^3 / (12 EI) - abs(x) / (2 kAG); the shear term is absent for
    the Euler-Bernoulli beam. Defined up to a rigid-body motion a + b x.

    Parameters
    ----------
    track : Track
        The rail's EI [N m2] and kAG [N] are used.
    beam : {"timoshenko", "euler"}
        Beam theory.
    distance : array_like
        Distance from the load [m].

    Returns
    -------
    numpy.ndarray
        Upsilon [m N-1].
    """
    x = np.abs(np.asarray(distance, dtype=float))
    out = x**3 / (12 * track.bending_stiffness)
    if check_beam(beam) == "timoshenko":
        out = out - x / (2 * track.shear_stiffness)
    return out


def _finite(name: str, value, unit: str) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value):
        raise ValueError(f"{name} must be a finite number in {unit}; got {value!r}")
    return float(value)


def _check_sleepers(sleepers) -> int:
    if isinstance(sleepers, bool) or not isinstance(sleepers, numbers.Integral) or sleepers % 2:
        raise ValueError(f"sleepers must be an even integer >= {MIN_SLEEPERS}; got {sleepers!r}")
    if sleepers < MIN_SLEEPERS:
        raise ValueError(f"sleepers = {sleepers} is too few to model the track: it must be an even "
                         f"integer >= {MIN_SLEEPERS} (default {DEFAULT_SLEEPERS})")
    return int(sleepers)


def _deflection(track: Track, beam: str, sleepers: int, load: float, position: float,
                x: np.ndarray) -> np.ndarray:
    """Eqs (46)-(52) with sleepers at i l_s, i = -sleepers/2..sleepers/2: the deflection at ``x``."""
    half = sleepers // 2
    xs = np.arange(-half, half + 1) * track.sleeper_spacing
    k = track.support_static_stiffness
    mat = np.eye(xs.size) + k * static_green(track, beam, xs[:, None] - xs[None, :])
    rhs = load * static_green(track, beam, xs - position)
    with one_blas_thread():
        w = np.linalg.solve(mat, rhs)
    return load * static_green(track, beam, x - position) - k * static_green(track, beam, x[:, None] - xs) @ w


def static_deflection(track: Track, load: float = 1.0, position: float = 0.0, *,
                      beam: str = "timoshenko", sleepers: int = DEFAULT_SLEEPERS,
                      at: ArrayLike | None = None) -> float | np.ndarray:
    """Static rail deflection under a point load on the discretely supported rail.

    Eqs (46)-(52): the supports are replaced by forces K w(x_i), K = k_p k_b /
    (k_p + k_b) (eq 49), the deflection is superposed from the free-beam Green's
    function (eq 50), and eq (51) is solved for the deflections at the sleepers.
    The infinite track is periodic: the load position is reduced to the span
    [-l_s/2, l_s/2] around the middle sleeper (``at`` moves with it). The
    truncation is checked by halving the sleepers.

    Parameters
    ----------
    track : Track
        The track.
    load : float
        Static load F [N] (downward positive).
    position : float
        Load position x_F [m]; sleepers are at x = i l_s.
    beam : {"timoshenko", "euler"}
        Beam theory.
    sleepers : int
        Number of sleepers N_s modelled around the load (even, >= 8).
    at : array_like, optional
        Where to return the deflection [m]; default the load position. Points
        farther from the load than the modelled track (N_s l_s / 2) are refused.

    Returns
    -------
    float or numpy.ndarray
        Deflection w [m], downward positive; an array of the shape of ``at``
        when ``at`` is given as an array.

    Warns
    -----
    ConvergenceWarning
        When halving ``sleepers`` changes the deflection by more than
        :data:`STATIC_TOLERANCE` of the one under the load.

    References
    ----------
    Sadri & Steenbergen (2018), Section 2.2.2, eqs (44)-(52).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    out, note = _static_deflection(track, load, position, beam=beam, sleepers=sleepers, at=at)
    if note:
        warnings.warn(note, ConvergenceWarning, stacklevel=2)
    return out


def _static_deflection(track: Track, load: float = 1.0, position: float = 0.0, *,
                      beam: str = "timoshenko", sleepers: int = DEFAULT_SLEEPERS,
                      at: ArrayLike | None = None) -> tuple:
    """:func:`static_deflection` and its convergence message ('' when converged), without warning."""
    load = _finite("load", load, "N")
    position = _finite("position", position, "m")
    sleepers = _check_sleepers(sleepers)
    ls = track.sleeper_spacing
    shift = round(position / ls) * ls
    x = position - shift + np.zeros(1) if at is None else np.asarray(at, dtype=float).ravel() - shift
    if not np.all(np.isfinite(x)):
        raise ValueError("at must hold finite positions in m")
    reach = sleepers // 2 * ls
    if np.any(np.abs(x) > reach * (1 + 1e-9)):
        far = float(np.max(np.abs(x - (position - shift))))
        raise ValueError(f"at: a position {far:g} m from the load lies beyond the modelled track "
                         f"(sleepers = {sleepers}, {reach:g} m either side); raise sleepers")
    points = np.concatenate([[position - shift], x])
    fine = _deflection(track, beam, sleepers, load, position - shift, points)
    coarse_n = max(sleepers // 4 * 2, 4)
    inside = np.abs(points) <= coarse_n // 2 * ls * (1 + 1e-9)
    coarse = _deflection(track, beam, coarse_n, load, position - shift, points[inside])
    change = float(np.max(np.abs(fine[inside] - coarse)) / abs(fine[0]))
    note = "" if change <= STATIC_TOLERANCE else (
        f"static deflection not converged in sleepers = {sleepers}: halving it changes the deflection by "
        f"{change:.2g} of the one under the load (tolerance {STATIC_TOLERANCE:g}); raise sleepers")
    out = fine[1:]
    return (float(out[0]) if at is None or np.ndim(at) == 0 else out.reshape(np.shape(at))), note


def static_stiffness(track: Track, position: float = 0.0, *, beam: str = "timoshenko",
                     sleepers: int = DEFAULT_SLEEPERS) -> float:
    """Static track stiffness k_st = F / w(x_F) (eqs 44-52).

    Parameters
    ----------
    track : Track
        The track.
    position : float
        Load position x_F [m]: 0 is above a sleeper, l_s/2 at midspan (the
        minimum, k_st,min of eq 56); reduced by periodicity.
    beam : {"timoshenko", "euler"}
        Beam theory.
    sleepers : int
        Number of sleepers modelled (even, >= 8); see :func:`static_deflection`.

    Returns
    -------
    float
        Static stiffness [N m-1].

    Warns
    -----
    ConvergenceWarning
        When the truncation to ``sleepers`` is not converged.

    References
    ----------
    Sadri & Steenbergen (2018), Section 2.2.2, eqs (44)-(52) and (56).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    k, note = static_stiffness_verdict(track, position, beam=beam, sleepers=sleepers)
    if note:
        warnings.warn(note, ConvergenceWarning, stacklevel=2)
    return k


def static_stiffness_verdict(track: Track, position: float = 0.0, *, beam: str = "timoshenko",
                             sleepers: int = DEFAULT_SLEEPERS) -> tuple[float, str]:
    """:func:`static_stiffness` [N m-1] and its convergence message ('' when converged), without warning
    (for cases evaluated in threads, where warnings cannot be captured per case)."""
    w, note = _static_deflection(track, 1.0, position, beam=beam, sleepers=sleepers)
    if not (math.isfinite(w) and w > 0):
        raise ValueError(f"static deflection {w!r} m/N is not positive: the track {track!r} cannot be "
                         f"solved statically with sleepers = {sleepers}")
    return 1.0 / w, note


@functools.lru_cache(maxsize=256)
def midspan_static_stiffness(track: Track, beam: str = "timoshenko") -> float:
    """k_st,min of eq (56): the static stiffness at midspan [N/m], cached per track."""
    return static_stiffness(track, track.sleeper_spacing / 2, beam=beam)


def dynamic_stiffness(solution: Solution, samples: int | None = None) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Dynamic track stiffness over one sleeper-passing period (eqs 53-55), N/m.

    Returns ``(time, k_dyn1, k_dyn2)``: k_dyn1 = Q / w_b(vt, t) (eq 54) and
    k_dyn2 = F_c(t) / w_b(vt, t) (eq 55), sampled at ``samples`` instants of one
    period (default 16 (2 N_t + 1), enough to resolve every harmonic), by inverse FFT.
    Error estimate: :func:`trackdeg.accuracy.output_errors`.

    Parameters
    ----------
    solution : Solution
        A steady-state solution from :func:`trackdeg.solve`, speed > 0.
    samples : int, optional
        Instants sampled over one period; None for the default.

    Returns
    -------
    time : numpy.ndarray
        Instants t over one sleeper-passing period [s].
    k_dyn1 : numpy.ndarray
        Q / w_b(vt, t) [N m-1] (eq 54).
    k_dyn2 : numpy.ndarray
        F_c(t) / w_b(vt, t) [N m-1] (eq 55).

    References
    ----------
    Sadri & Steenbergen (2018), Section 2.2.3, eqs (53)-(55).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    if solution.speed == 0:
        raise ValueError("speed = 0: the dynamic stiffness needs a moving load (speed > 0 m/s)")
    t, force, u = solution.sample_period(samples)
    return t, solution.wheel.wheel_load / u, force / u


def dynamic_stiffness_variation(solution: Solution, samples: int | None = None) -> tuple[float, float]:
    """(max - min) of k_dyn1 and k_dyn2 over a period, in % of k_st at midspan (eq 56).

    Parameters
    ----------
    solution : Solution
        A steady-state solution from :func:`trackdeg.solve`, speed > 0.
    samples : int, optional
        Instants sampled over one period; None for the default.

    Returns
    -------
    tuple of float
        The variations of k_dyn1 and k_dyn2 [percent] of the static stiffness at midspan.

    References
    ----------
    Sadri & Steenbergen (2018), Section 2.2.3, eqs (54)-(56).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    _, k1, k2 = dynamic_stiffness(solution, samples)
    k_min = midspan_static_stiffness(solution.track, solution.beam)
    return float(100 * np.ptp(k1) / k_min), float(100 * np.ptp(k2) / k_min)
