"""Receptance of the track and of the coupled wheel/track (paper Section 3.1, Appendix A)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike
from scipy.optimize import minimize_scalar

from .moving import one_blas_thread
from .parameters import Track, Wheel
from .rail import check_beam, greens_function
from .supports import support_stiffness

DEFAULT_SLEEPERS = 160
"""Sleepers kept in eq (A.6); the receptance changes by < 1e-3 when doubled (tests),
except within about 20 Hz of the pinned-pinned frequency, where the undamped mode
(nodes at the supports) makes the peak height grow with the track length."""

POSITIONS = {"sleeper": 0.0, "midspan": 0.5}


def _offset(position: str | float) -> float:
    if isinstance(position, str):
        if position not in POSITIONS:
            raise ValueError(f"position = {position!r}; valid: {sorted(POSITIONS)} or a number in [0, 1)")
        return POSITIONS[position]
    return float(position)


def wheel_stiffness(wheel: Wheel, omega: ArrayLike) -> np.ndarray:
    """Dynamic stiffness the wheel adds to the rail through the contact spring, N/m (eq A.8).

    Z_w = k_H m_w omega^2 / (k_H - m_w omega^2); it enters eq (A.6) with a plus sign.
    """
    w2 = np.square(omega)
    kh, mw = wheel.contact_stiffness, wheel.wheel_mass
    return kh * mw * w2 / (kh - mw * w2)


def receptance(track: Track, frequency: ArrayLike, position: str | float = "midspan", *,
               wheel: Wheel | None = None, wheel_position: float = 0.0, beam: str = "timoshenko",
               sleepers: int = DEFAULT_SLEEPERS) -> complex | np.ndarray:
    """Rail receptance at the excitation point, m/N (eq A.6).

    A harmonic point force at x = 0 on the rail, with sleepers at
    x = (i + offset) l_s; the wheel (if given) stands on the rail at
    x = ``wheel_position``. The sleeper reactions -Z_s w(x_i) and the wheel
    force +Z_w w(x_w) are superposed with the free-rail Green's function
    (eqs A.1-A.8): the N_s + 2 unknown displacements at the sleepers and the
    wheel are solved for at each frequency, and the response at the force
    point follows from eq (A.6).

    Parameters
    ----------
    track : Track
        The track.
    frequency : array_like
        Frequency [Hz], > 0.
    position : {"sleeper", "midspan"} or float
        Excitation point: above a sleeper, at midspan, or a fraction of l_s [1].
    wheel : Wheel, optional
        Couple a stationary wheel mass through the contact spring.
    wheel_position : float
        Where the wheel stands [m] from the excitation point (0: at it, the
        configuration of a rolling wheel; -l_s/2 with ``position="midspan"``:
        above the neighbouring sleeper).
    beam : {"timoshenko", "euler"}
        Beam theory of the rail.
    sleepers : int
        Number of sleepers N_s kept.

    Returns
    -------
    complex or numpy.ndarray
        Receptance at the excitation point [m N-1], the shape of ``frequency``.

    References
    ----------
    Sadri & Steenbergen (2018), Appendix A, eqs (A.6)-(A.8).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    beam = check_beam(beam)
    f = np.atleast_1d(np.asarray(frequency, dtype=float))
    if np.any(~np.isfinite(f)) or np.any(f <= 0):
        raise ValueError("frequency must be finite and > 0 Hz")
    half = sleepers // 2
    xs = (np.arange(-half, half + 1) + _offset(position)) * track.sleeper_spacing
    out = np.empty(f.size, dtype=complex)
    with one_blas_thread():
        _fill(out, track, beam, 2 * np.pi * f, xs, wheel, float(wheel_position))
    return out if np.ndim(frequency) else out[0]


def _fill(out, track, beam, omega, xs, wheel, xw):
    """Solve eq (A.6) in chunks of frequencies; unknowns: sleeper points, then the wheel point."""
    n = xs.size
    pts = np.append(xs, xw)
    dist = np.abs(pts[:, None] - pts[None, :])
    for start in range(0, omega.size, 32):
        w = omega[start:start + 32, None, None]
        g = greens_function(track, beam, dist, w)
        g_f = greens_function(track, beam, pts, w[:, 0])  # from the force at x = 0
        zs = support_stiffness(track, w)[:, :, 0]
        zw = np.zeros_like(zs) if wheel is None else wheel_stiffness(wheel, w)[:, :, 0]
        z = np.concatenate([np.broadcast_to(-zs, (w.shape[0], n)), zw], axis=1)
        mat = np.eye(n + 1) - g * z[:, None, :]
        disp = np.linalg.solve(mat, g_f[..., None])[..., 0]
        g0 = greens_function(track, beam, 0.0, w[:, 0, 0])
        out[start:start + 32] = g0 + np.einsum("fk,fk,fk->f", g_f, z, disp)


def _refined_peak(track, grid, mag, i, position, wheel, beam, sleepers):
    res = minimize_scalar(
        lambda x: -abs(receptance(track, x, position, wheel=wheel, beam=beam, sleepers=sleepers)),
        bounds=(grid[i - 1], grid[i + 1]), method="bounded", options={"xatol": 1e-3})
    return float(res.x)


def _local_peaks(mag):
    return np.flatnonzero((mag[1:-1] > mag[:-2]) & (mag[1:-1] >= mag[2:])) + 1


def pinned_pinned_frequency(track: Track, *, beam: str = "timoshenko",
                            bracket: tuple[float, float] = (700.0, 1300.0),
                            sleepers: int = DEFAULT_SLEEPERS) -> float:
    """Frequency of the pinned-pinned peak of the free track's midspan receptance, Hz.

    The local maximum of abs(receptance) at midspan within ``bracket`` (Hz) that
    lies nearest to :func:`pinned_pinned_closed_form`, located on a 2 Hz grid
    and refined by a bounded scalar search; ValueError if there is none.
    With a wheel standing at the excitation point (eq A.6) the contact spring
    pins the rail at the mode's antinode and the peak all but disappears, so
    there is no wheel option: plot :func:`receptance` with the wheel instead.

    Parameters
    ----------
    track : Track
        The track.
    beam : {"timoshenko", "euler"}
        Beam theory of the rail.
    bracket : tuple of float
        Frequency range searched [Hz].
    sleepers : int
        Number of sleepers modelled in the receptance (see :func:`receptance`).

    Returns
    -------
    float
        Pinned-pinned frequency [Hz].

    References
    ----------
    Sadri & Steenbergen (2018), Section 3.1 and Appendix A, eq (A.6).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    grid = np.arange(bracket[0], bracket[1], 2.0)
    wheel = None
    mag = np.abs(receptance(track, grid, "midspan", beam=beam, sleepers=sleepers))
    peaks = _local_peaks(mag)
    if peaks.size == 0:
        raise ValueError(f"no pinned-pinned peak within {bracket} Hz")
    i = peaks[np.argmin(np.abs(grid[peaks] - pinned_pinned_closed_form(track, beam)))]
    return _refined_peak(track, grid, mag, i, "midspan", wheel, beam, sleepers)


def pinned_pinned_closed_form(track: Track, beam: str = "timoshenko") -> float:
    """Pinned-pinned frequency of the free rail between rigid point supports, Hz.

    The rail's bending wave of wavelength 2 l_s: Euler-Bernoulli
    (pi / l_s)^2 sqrt(EI / rho A) / 2 pi; Timoshenko, the lower root of
    Lambda(pi / l_s, omega) = 0.

    Parameters
    ----------
    track : Track
        The track (rail and sleeper spacing).
    beam : {"timoshenko", "euler"}
        Beam theory of the rail.

    Returns
    -------
    float
        Closed-form pinned-pinned frequency [Hz].

    References
    ----------
    Sadri & Steenbergen (2018), Section 3.1 (the pinned-pinned peak); Lambda is the
    rail operator of :func:`trackdeg.beam_operator`. The closed form itself is not in the paper.
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    k = np.pi / track.sleeper_spacing
    ei, rho_a = track.bending_stiffness, track.mass_per_length
    if check_beam(beam) == "euler":
        return float(k**2 * np.sqrt(ei / rho_a) / (2 * np.pi))
    kag, rho_i = track.shear_stiffness, track.rotary_inertia
    c2 = rho_a * rho_i
    c1 = -(kag * rho_i + rho_a * ei) * k**2 - rho_a * kag
    c0 = kag * ei * k**4
    mu = (-c1 - np.sqrt(c1**2 - 4 * c2 * c0)) / (2 * c2)
    return float(np.sqrt(mu) / (2 * np.pi))


def first_resonance(track: Track, *, wheel: Wheel | None = None, position: str | float = "sleeper",
                    beam: str = "timoshenko", bracket: tuple[float, float] = (5.0, 500.0),
                    sleepers: int = DEFAULT_SLEEPERS) -> float:
    """Frequency of the lowest peak of abs(receptance) in ``bracket`` (Hz), Hz.

    With ``wheel`` this is the first wheel/track resonance that the paper links to
    the dissipation peaks (Section 3.2): the sleeper-passing frequency v / l_s, or
    a multiple of it, meets this frequency at the peak speeds.

    Parameters
    ----------
    track : Track
        The track.
    wheel : Wheel, optional
        The wheel standing on the rail (eq A.6); None for the free track.
    position : {"sleeper", "midspan"} or float
        Excitation point: above a sleeper, at midspan, or a fraction of l_s [1].
    beam : {"timoshenko", "euler"}
        Beam theory of the rail.
    bracket : tuple of float
        Frequency range searched [Hz].
    sleepers : int
        Number of sleepers modelled in the receptance (see :func:`receptance`).

    Returns
    -------
    float
        Frequency of the first receptance peak [Hz].

    References
    ----------
    Sadri & Steenbergen (2018), Sections 3.1-3.2 and Appendix A, eq (A.6).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    grid = np.geomspace(bracket[0], bracket[1], 600)
    mag = np.abs(receptance(track, grid, position, wheel=wheel, beam=beam, sleepers=sleepers))
    peaks = _local_peaks(mag)
    if peaks.size == 0:
        raise ValueError(f"no receptance peak within {bracket} Hz")
    return _refined_peak(track, grid, mag, peaks[0], position, wheel, beam, sleepers)
