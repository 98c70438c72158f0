"""The infinite rail: Euler-Bernoulli and Timoshenko beam operators.

Time dependence is exp(j omega t), space dependence exp(j k x); displacement and
load are positive downward.
"""

from __future__ import annotations

import functools

import numpy as np

from .parameters import Track

BEAMS = ("timoshenko", "euler")


def check_beam(beam: str) -> str:
    """Return ``beam`` lower-cased, or raise ValueError naming the valid theories."""
    b = str(beam).lower()
    if b not in BEAMS:
        raise ValueError(f"beam = {beam!r} is not a beam theory; valid: {list(BEAMS)}")
    return b


def beam_operator(track: Track, beam: str, wavenumber, omega):
    """Dynamic stiffness of the free rail for a wave exp(j(omega t + k x)), N/m^2.

    Euler-Bernoulli: Lambda = EI k^4 - rho A omega^2 (eq 26).
    Timoshenko (eqs 17 and 25, with the rotation eliminated):
    Lambda = kAG k^2 (EI k^2 - rho I omega^2) / (EI k^2 + kAG - rho I omega^2) - rho A omega^2.

    Parameters
    ----------
    track : Track
    beam : {"timoshenko", "euler"}
    wavenumber : array_like
        k, rad/m.
    omega : array_like
        Angular frequency, rad/s (broadcast against ``wavenumber``).
    """
    k2 = np.square(wavenumber)
    w2 = np.square(omega)
    ei, rho_a = track.bending_stiffness, track.mass_per_length
    if check_beam(beam) == "euler":
        return ei * k2 * k2 - rho_a * w2
    kag, rho_i = track.shear_stiffness, track.rotary_inertia
    bend = ei * k2 - rho_i * w2
    return kag * k2 * bend / (bend + kag) - rho_a * w2


def greens_function(track: Track, beam: str, distance, omega):
    """Receptance of the free infinite rail to a unit harmonic point force, m/N.

    Appendix A, eqs (A.1)-(A.5): G(x) = u1 exp(-j k1 |x|) + u2 exp(-k2 |x|), with
    the Euler-Bernoulli limit k1 = k2 = (rho A omega^2 / EI)^(1/4),
    u1 = -j / (4 EI k^3), u2 = -1 / (4 EI k^3).

    Parameters
    ----------
    distance : array_like
        x - x', m.
    omega : array_like
        Angular frequency, rad/s, > 0 (broadcast against ``distance``).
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
    """
    beam = check_beam(beam)
    ls = track.sleeper_spacing
    k_f = track.support_static_stiffness / ls
    mass = track.mass_per_length + track.sleeper_mass / ls
    ei = track.bending_stiffness
    if beam == "euler":
        return float((4 * k_f * ei / mass**2) ** 0.25)
    kag, rho_i = track.shear_stiffness, track.rotary_inertia
    k = np.geomspace(1e-2, 1e3, 4000)
    # (Lambda_T + k_f) (EI k^2 + kAG - rho I w^2) = 0 as a quadratic in mu = w^2
    c2 = mass * rho_i
    c1 = -(kag * rho_i + mass * ei) * k**2 - mass * kag - k_f * rho_i
    c0 = kag * ei * k**4 + k_f * (ei * k**2 + kag)
    mu = (-c1 - np.sqrt(c1**2 - 4 * c2 * c0)) / (2 * c2)
    return float(np.min(np.sqrt(mu) / k))
