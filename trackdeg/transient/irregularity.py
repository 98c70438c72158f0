"""Vertical rail irregularity under the wheel: harmonic, or random from a PSD.

A profile r(x) (m, positive downward: a dip of the rail surface) enters the
contact compression as delta = w_wheel - w_rail(x) - r(x).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np


def _positive(name, value, unit):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a number in {unit}; got {value!r}") from None
    if not (math.isfinite(x) and x > 0):
        raise ValueError(f"{name} = {value!r} {unit} is out of range: it must be > 0 {unit}")
    return x


@dataclass(frozen=True)
class HarmonicIrregularity:
    """r(x) = amplitude cos(2 pi x / wavelength + phase).

    Parameters
    ----------
    wavelength : float
        m, > 0.
    amplitude : float
        m, >= 0 (half the peak-to-peak value).
    phase : float
        rad.
    """

    wavelength: float
    amplitude: float
    phase: float = 0.0

    def __post_init__(self):
        _positive("wavelength", self.wavelength, "m")
        a = float(self.amplitude)
        if not (math.isfinite(a) and a >= 0):
            raise ValueError(f"amplitude = {self.amplitude!r} m is out of range: it must be >= 0 m")

    def __call__(self, x):
        return self.amplitude * np.cos(2 * np.pi * np.asarray(x, float) / self.wavelength + self.phase)


def fra_psd(wavenumber, roughness: float = 0.0339e-4, cutoff: float = 0.8245, scale: float = 0.25):
    """One-sided vertical-profile PSD of the US FRA track classes, m^2/(rad/m).

    S(Omega) = scale A_v Omega_c^2 / (Omega^2 (Omega^2 + Omega_c^2)), Omega in rad/m.
    The defaults (A_v = 0.0339e-4 m rad, Omega_c = 0.8245 rad/m, scale 0.25) are
    FRA class 6, the best class (Hamid & Yang 1981, as widely quoted).
    """
    w = np.asarray(wavenumber, dtype=float)
    return scale * roughness * cutoff**2 / (w**2 * (w**2 + cutoff**2))


@dataclass(frozen=True)
class RandomIrregularity:
    """A random profile with a one-sided PSD, as a sum of cosines with random phases.

    r(x) = sum_k sqrt(2 S(Omega_k) dOmega) cos(Omega_k x + phi_k), Omega_k the
    midpoints of ``components`` equal bins dOmega spanning
    [2 pi / max_wavelength, 2 pi / min_wavelength], phi_k uniform
    in [0, 2 pi) drawn from ``seed``. Its variance is int S dOmega over that band.

    Parameters
    ----------
    psd : callable
        One-sided PSD S(Omega), m^2/(rad/m), of the wavenumber Omega in rad/m
        (default :func:`fra_psd`).
    min_wavelength, max_wavelength : float
        Band of wavelengths kept, m.
    components : int
        Number of cosines.
    seed : int
        Seed of the phases.
    """

    psd: object = fra_psd
    min_wavelength: float = 0.1
    max_wavelength: float = 3.0
    components: int = 400
    seed: int = 0
    _table: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self):
        lo = _positive("min_wavelength", self.min_wavelength, "m")
        hi = _positive("max_wavelength", self.max_wavelength, "m")
        if lo >= hi:
            raise ValueError(f"min_wavelength = {lo} m must be below max_wavelength = {hi} m")
        if not isinstance(self.components, (int, np.integer)) or self.components < 1:
            raise ValueError(f"components = {self.components!r} must be an integer >= 1")
        d_omega = (2 * np.pi / lo - 2 * np.pi / hi) / self.components
        omega = 2 * np.pi / hi + d_omega * (np.arange(self.components) + 0.5)
        amp = np.sqrt(2 * np.asarray(self.psd(omega), float) * d_omega)
        if not np.all(np.isfinite(amp)):
            raise ValueError("psd(Omega) must be finite and >= 0 m^2/(rad/m) over the band")
        phase = np.random.default_rng(self.seed).uniform(0, 2 * np.pi, self.components)
        object.__setattr__(self, "_table", (omega, amp, phase))

    @property
    def rms(self) -> float:
        """Root-mean-square of the profile, m."""
        return float(np.sqrt(0.5 * np.sum(self._table[1] ** 2)))

    def __call__(self, x):
        omega, amp, phase = self._table
        x = np.asarray(x, float)
        return np.cos(np.multiply.outer(x, omega) + phase) @ amp
