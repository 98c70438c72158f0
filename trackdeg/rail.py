"""The infinite rail: Euler-Bernoulli and Timoshenko beam operators.

Time dependence is exp(j omega t), space dependence exp(j k x); displacement and
load are positive downward.
"""

from __future__ import annotations

import functools

import numpy as np
from numpy.typing import ArrayLike

from . import kernels
from .parameters import Track

BEAMS = ("timoshenko", "euler")


def check_beam(beam: str) -> str:
    """Return ``beam`` lower-cased, or raise ValueError naming the valid theories."""
    b = str(beam).lower()
    if b not in BEAMS:
        raise ValueError(f"beam = {beam!r} is not a beam theory; valid: {list(BEAMS)}")
    return b


def beam_operator(track: Track, beam: str, wavenumber: ArrayLike, omega: ArrayLike) -> np.ndarray:
    """Dynamic stiffness of the free rail for a wave exp(j(omega t + k x)), N/m^2.

    Euler-Bernoulli: Lambda = EI k^4 - rho A omega^2 (eq 26).
    Timoshenko (eqs 17 and 25, with the rotation eliminated):
    Lambda = kAG k^2 (EI k^2 - rho I omega^2) / (EI k^2 + kAG - rho I omega^2) - rho A omega^2.

    Parameters
    ----------
    track : Track
        The track (rail parameters).
    beam : {"timoshenko", "euler"}
        Beam theory of the rail.
    wavenumber : array_like
        k [rad m-1].
    omega : array_like
        Angular frequency [rad s-1] (broadcast against ``wavenumber``).

    Returns
    -------
    numpy.ndarray
        Lambda(k, omega) [N m-2].

    References
    ----------
    Sadri & Steenbergen (2018), eqs (17), (25) and (26).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    k2 = np.square(wavenumber)
    w2 = np.square(omega)
    ei, rho_a = track.bending_stiffness, track.mass_per_length
    if check_beam(beam) == "euler":
        return ei * k2 * k2 - rho_a * w2
    kag, rho_i = track.shear_stiffness, track.rotary_inertia
    bend = ei * k2 - rho_i * w2
    return kag * k2 * bend / (bend + kag) - rho_a * w2


def operator_coefficients(track: Track, beam: str, omega):
    """Coefficients of 1/Lambda as a rational function of u = k^2 (eqs 17, 25, 26).

    1/Lambda(k, omega) = (e u + d) / (c2 u^2 + c1 u + c0), u = k^2 [rad^2/m^2]:
    Timoshenko e = EI, d = kAG - rho I omega^2, c2 = kAG EI,
    c1 = -(kAG rho I + rho A EI) omega^2, c0 = -rho A omega^2 (kAG - rho I omega^2);
    Euler-Bernoulli e = 0, d = 1, c2 = EI, c1 = 0, c0 = -rho A omega^2.

    Parameters
    ----------
    track : Track
    beam : {"timoshenko", "euler"}
    omega : ndarray
        Angular frequency [rad/s].

    Returns
    -------
    e, d, c2, c1, c0 : float or ndarray
    """
    w2 = np.square(omega)
    ei, rho_a = track.bending_stiffness, track.mass_per_length
    if check_beam(beam) == "euler":
        return 0.0, np.ones_like(w2), ei, np.zeros_like(w2), -rho_a * w2
    kag, rho_i = track.shear_stiffness, track.rotary_inertia
    d = kag - rho_i * w2
    return ei, d, kag * ei, -(kag * rho_i + rho_a * ei) * w2, -rho_a * w2 * d


def floquet_sum(track: Track, beam: str, xi, omega):
    """sum_p 1/Lambda(2 pi p / l_s - xi, omega) over all integers p, m/N (eq 30), closed form.

    1/Lambda is rational in u = k^2 with the two real poles kappa_+ >= kappa_-
    of the undamped free rail (:func:`operator_coefficients`), so the sum is
    A_+ f(kappa_+) + A_- f(kappa_-), A_+- = (e kappa_+- + d) / (c2 (kappa_+- - kappa_-+)),
    with the lattice sum f in closed form. Where the poles nearly coincide
    (their gap below 1e-5 k^2 of the nearest harmonic, omega -> 0) the static limit
    sum_p (1/(EI k_p^4) + 1/(kAG k_p^2)) is used.

    Parameters
    ----------
    xi : ndarray
        xi [rad/m] (not a multiple of 2 pi / l_s).
    omega : ndarray
        Angular frequency [rad/s], same shape as ``xi``.
    """
    xi = np.asarray(xi, dtype=float)
    omega = np.broadcast_to(np.asarray(omega, dtype=float), xi.shape)
    euler = check_beam(beam) == "euler"
    out = np.empty(xi.size)
    kernels.floquet_sums(np.ravel(xi), np.ravel(omega), track.sleeper_spacing, track.bending_stiffness,
                         track.shear_stiffness, track.mass_per_length, track.rotary_inertia, euler, out)
    return out.reshape(xi.shape)


def greens_function(track: Track, beam: str, distance: ArrayLike, omega: ArrayLike) -> np.ndarray:
    """Receptance of the free infinite rail to a unit harmonic point force, m/N.

    Appendix A, eqs (A.1)-(A.5): G(x) = u1 exp(-j k1 abs(x)) + u2 exp(-k2 abs(x)), with
    the Euler-Bernoulli limit k1 = k2 = (rho A omega^2 / EI)^(1/4),
    u1 = -j / (4 EI k^3), u2 = -1 / (4 EI k^3).

    Parameters
    ----------
    track : Track
        The track (rail parameters).
    beam : {"timoshenko", "euler"}
        Beam theory of the rail.
    distance : array_like
        x - x' [m].
    omega : array_like
        Angular frequency [rad s-1], > 0 (broadcast against ``distance``).

    Returns
    -------
    numpy.ndarray
        G(x) [m N-1], complex.

    References
    ----------
    Sadri & Steenbergen (2018), Appendix A, eqs (A.1)-(A.5).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    x = np.abs(np.asarray(distance, dtype=float))
    w = np.asarray(omega, dtype=complex)
    ei, rho_a = track.bending_stiffness, track.mass_per_length
    if check_beam(beam) == "euler":
        k = (rho_a * w**2 / ei) ** 0.25
        u = -1.0 / (4 * ei * k**3)
        return u * (1j * np.exp(-1j * k * x) + np.exp(-k * x))
    kag, rho_i = track.shear_stiffness, track.rotary_inertia
    b = rho_i / ei + rho_a / kag
    root = np.sqrt(b**2 + 4 * rho_a * (kag - rho_i * w**2) / (kag * ei * w**2))
    k1 = np.sqrt(w**2 * (b + root) / 2)
    k1 = np.where(k1.imag > 0, -k1, k1)
    k2 = np.sqrt(w**2 * (root - b) / 2)
    k2 = np.where(k2.real < 0, -k2, k2)
    den = kag * ei * (k1**2 + k2**2)
    u1 = 1j * (rho_i * w**2 - kag - ei * k1**2) / (2 * k1 * den)
    u2 = (rho_i * w**2 - kag + ei * k2**2) / (2 * k2 * den)
    return u1 * np.exp(-1j * k1 * x) + u2 * np.exp(-k2 * x)


@functools.lru_cache(maxsize=256)
def critical_speed(track: Track, beam: str = "timoshenko") -> float:
    """Critical speed of the track, m/s: a conservative, continuous estimate.

    The discrete model holds only for subcritical speeds (paper, Section 3.2).
    This is the lowest speed at which a constant moving load resonates with a
    free bending wave of the rail on a smeared elastic foundation: stiffness
    k_p k_b / ((k_p + k_b) l_s) per length (pads and ballast in series), with
    the sleeper mass added to the rail's, M_s / l_s. It is the minimum over
    wavenumber of the phase velocity omega(k)/k of that beam; for the Euler
    beam it is (4 k EI / m^2)^(1/4).

    Parameters
    ----------
    track : Track
        The track.
    beam : {"timoshenko", "euler"}
        Beam theory of the rail.

    Returns
    -------
    float
        Critical speed [m s-1].

    References
    ----------
    Sadri & Steenbergen (2018), Section 3.2 (subcritical speeds only); the estimate
    itself is not in the paper.
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    beam = check_beam(beam)
    ls = track.sleeper_spacing
    k_f = track.support_static_stiffness / ls
    mass = track.mass_per_length + track.sleeper_mass / ls
    ei = track.bending_stiffness
    if beam == "euler":
        return float((4 * k_f * ei / mass**2) ** 0.25)
    return float(kernels.min_phase_velocity(ei, track.shear_stiffness, track.rotary_inertia, mass, k_f, 200))
