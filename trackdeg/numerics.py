"""Truncations of the moving-load solver and the convergence verdicts on E_b/c_b.

:class:`Numerics` holds every truncation of the frequency-domain solution
(:mod:`trackdeg.moving`) with its default, shown converged in the book and over
random Table 1 designs (``benchmarks/validate_fast_path.py``). The solver
estimates the error of E_b/c_b from the nodes it already has
(:func:`error_estimates`); an estimate above ``Numerics.tolerance`` becomes a
message naming the field to raise (:func:`convergence_messages`), or a
:class:`ConvergenceWarning` (:func:`check_convergence`). The other outputs'
estimates: :mod:`trackdeg.accuracy`.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
import warnings
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .moving import Solution

GAUSS_KRONROD_RATIO = 10.0
"""abs(Gauss - Kronrod) / GAUSS_KRONROD_RATIO is the quadrature error estimate of E_b/c_b."""


class ConvergenceWarning(UserWarning):
    """A truncation parameter is too small for the requested tolerance."""


@dataclass(frozen=True)
class Shortfall:
    """An output whose error estimate exceeds its tolerance, in ``cases`` cases.

    Carried by a :class:`ConvergenceWarning` (attribute ``shortfalls``) so that a page can
    tabulate what its warnings say (:meth:`ConvergenceLog.report`).

    Attributes
    ----------
    output : str
        The output's name (a key of :data:`OUTPUT_SYMBOLS`).
    largest : float
        Its largest relative error estimate [1].
    tolerance : float
        The tolerance it is held to [1] (``Numerics.tolerance`` or ``waveform_tolerance``).
    cases : int
        Cases over the tolerance.
    where : str
        The case of the largest estimate, in words (speed in km/h, what differs from the design).
    remedy : str
        The truncation to raise (``"Numerics.max_harmonics"``), from the warning's message.
    """

    output: str
    largest: float
    tolerance: float
    cases: int = 1
    where: str = ""
    remedy: str = ""


def warn_shortfalls(message: str, shortfalls, stacklevel: int = 2) -> None:
    """Warn (:class:`ConvergenceWarning`) with ``message``, the warning carrying ``shortfalls``."""
    warning = ConvergenceWarning(message)
    warning.shortfalls = tuple(shortfalls)
    warnings.warn(warning, stacklevel=stacklevel + 1)


def _real(value) -> bool:
    return isinstance(value, numbers.Real) and not isinstance(value, (bool, np.bool_))


@dataclass(frozen=True)
class Numerics:
    """Truncations of the frequency-domain solution, each shown converged in the book.

    Parameters
    ----------
    harmonics : int or None
        N_t: the contact force keeps 2 N_t + 1 harmonics m = -N_t..N_t of the
        sleeper-passing frequency (eqs 9, 36-41). ``None`` (default) derives it
        from the physics: enough harmonics to reach ``max_frequency``,
        N_t = clip(ceil(max_frequency l_s / v), min_harmonics, max_harmonics).
    min_harmonics, max_harmonics : int
        Bounds of the derived N_t. The upper bound keeps very low speeds cheap;
        there the error estimate says when it is reached.
    max_frequency : float
        Highest frequency, Hz, that the contact-force harmonics must cover.
    extra_zones : int
        The quadrature over xi = omega/v is panelled up to (N_t + extra_zones) 2 pi / l_s,
        beyond which mapped panels xi = Xi/t take the rest to infinity. (The
        Floquet sum over all harmonics in CO, eq 30, is exact, in closed form:
        :func:`trackdeg.rail.floquet_sum`.)
    panels_per_zone : int
        Gauss-Kronrod (7/15) panels per Brillouin zone 2 pi / l_s.
    tail_panels : int
        Panels of the mapped tail.
    tolerance : float
        Relative accuracy of E_b/c_b the defaults are shown to reach (1e-4 over
        random Table 1 designs, ``benchmarks/validate_fast_path.py``); a larger error
        estimate raises a :class:`ConvergenceWarning` naming what to increase.
    waveform_tolerance : float
        The same for the outputs read off the waveform over a period (contact force
        range, dynamic stiffness variation, :mod:`trackdeg.accuracy`), which
        converge as 1/N_t because of the Timoshenko shear kink above a sleeper.
    breakpoints : bool
        End panels also at the real poles of the free-rail terms 1/Lambda_m
        (:func:`trackdeg.quadrature.rail_poles`), next to which the supported
        track has its lightly damped resonances.
    """

    harmonics: int | None = None
    min_harmonics: int = 24
    max_harmonics: int = 64
    max_frequency: float = 1500.0
    extra_zones: int = 3
    panels_per_zone: int = 3
    tail_panels: int = 4
    tolerance: float = 1e-4
    waveform_tolerance: float = 1e-2
    breakpoints: bool = True

    def __post_init__(self):
        names = ["min_harmonics", "max_harmonics", "extra_zones", "panels_per_zone", "tail_panels"]
        if self.harmonics is not None:
            names.append("harmonics")
        for name in names:
            value = getattr(self, name)
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) or value < 1:
                raise ValueError(f"Numerics.{name} = {value!r} must be an integer >= 1")
        if not isinstance(self.breakpoints, (bool, np.bool_)):
            raise ValueError(f"Numerics.breakpoints = {self.breakpoints!r} must be True or False")
        if not (_real(self.max_frequency) and math.isfinite(self.max_frequency) and self.max_frequency > 0):
            raise ValueError(f"Numerics.max_frequency = {self.max_frequency!r} must be a number of Hz > 0 Hz")
        for name in ("tolerance", "waveform_tolerance"):
            if not (_real(getattr(self, name)) and 0 < getattr(self, name) < 1):
                raise ValueError(f"Numerics.{name} = {getattr(self, name)!r} must be a number in (0, 1)")

    def harmonics_for(self, speed: float, sleeper_spacing: float) -> int:
        """N_t used at ``speed`` (m/s) on sleepers ``sleeper_spacing`` (m) apart."""
        if self.harmonics is not None:
            return self.harmonics
        if speed == 0:
            return self.min_harmonics
        wanted = math.ceil(self.max_frequency * sleeper_spacing / speed)
        return min(max(self.min_harmonics, wanted), max(self.max_harmonics, self.min_harmonics))

    def doubled(self) -> Numerics:
        """Every truncation doubled (for convergence checks)."""
        return dataclasses.replace(
            self, harmonics=None if self.harmonics is None else 2 * self.harmonics,
            min_harmonics=2 * self.min_harmonics, max_harmonics=2 * self.max_harmonics,
            max_frequency=2 * self.max_frequency,
            extra_zones=2 * self.extra_zones, panels_per_zone=2 * self.panels_per_zone,
            tail_panels=2 * self.tail_panels)


DEFAULT_NUMERICS = Numerics()


def check_numerics(numerics) -> Numerics:
    """``numerics`` if it is a :class:`Numerics`, else ValueError naming the argument."""
    if not isinstance(numerics, Numerics):
        raise ValueError(f"numerics must be a trackdeg.Numerics (e.g. trackdeg.Numerics(max_frequency=3000)); "
                         f"got {numerics!r}")
    return numerics


def error_estimates(kronrod, gauss, kept) -> dict:
    """Relative error estimates of the ballast dissipation E_b/c_b (eq 43).

    From the integral of xi^2 abs(H_s q)^2 by the Kronrod weights (``kronrod``),
    by the embedded Gauss weights (``gauss``) and by the Kronrod weights with the
    top harmonics of the contact force left out (``kept``):
    "quadrature": the 15-point Kronrod result against the embedded 7-point
    Gauss one, from the same nodes, divided by GAUSS_KRONROD_RATIO: the Kronrod
    rule is far more accurate than the Gauss rule, and over random Table 1
    designs this scaled difference bounds the change on doubling every
    truncation (``benchmarks/validate_fast_path.py``);
    "harmonics": the share of the dissipation carried by the contact-force
    harmonics 3 N_t/4 < abs(m) <= N_t (the dissipation with them left out, against
    the whole). Estimates of the other outputs: :func:`trackdeg.accuracy.output_errors`.
    """
    return {"quadrature": float(abs(gauss - kronrod) / kronrod) / GAUSS_KRONROD_RATIO,
            "harmonics": float(abs(kept - kronrod) / kronrod)}


def harmonics_advice(solution: Solution) -> str:
    """The Numerics field to raise when the harmonics do not suffice."""
    nu, n = solution.numerics, solution.harmonic_index.size // 2
    if nu.harmonics is not None:
        return "harmonics"
    if solution.speed > 0 and n == max(nu.max_harmonics, nu.min_harmonics):
        return "max_harmonics (N_t is capped at this speed)"
    return "max_frequency (or min_harmonics)"


def convergence_shortfalls(solution: Solution) -> list[tuple[str, Shortfall]]:
    """(message, :class:`Shortfall`) of each error estimate of E_b/c_b above the tolerance; the
    message names the Numerics field to raise."""
    tol, out = solution.numerics.tolerance, []
    kmh, n = 3.6 * solution.speed, solution.harmonic_index.size // 2
    for key, value in solution.error_estimates.items():
        if value > tol:
            field = "panels_per_zone" if key == "quadrature" else harmonics_advice(solution)
            out.append((f"energy_per_unit_damping: {key} error estimate {value:.1e} exceeds tolerance {tol:g} "
                        f"at speed {solution.speed:g} m/s ({kmh:.4g} km/h, N_t = {n}): raise Numerics.{field}",
                        Shortfall("energy_per_unit_damping", value, tol, where=f"{kmh:.4g} km/h",
                                  remedy=f"Numerics.{field.split()[0]}")))
    return out


def convergence_messages(solution: Solution) -> list[str]:
    """One message per error estimate of E_b/c_b above the tolerance, naming the Numerics field to raise.

    A return value, not a warning, so that cases evaluated in threads each get
    their own verdict (:func:`warnings.catch_warnings` is not thread-safe).
    """
    return [message for message, _ in convergence_shortfalls(solution)]


def check_convergence(solution: Solution) -> None:
    """Warn (ConvergenceWarning) for every error estimate of E_b/c_b above the tolerance."""
    for message, shortfall in convergence_shortfalls(solution):
        warn_shortfalls(message, [shortfall], stacklevel=3)
