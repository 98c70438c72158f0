"""The time-domain solver: its numerics, the run over the finite track, the solution and its checks.

:func:`solve_transient` sets the run up (time step, track extent, run-in,
hanging sleepers, the irregularity tapered in) and hands the time integration
to :func:`trackdeg.transient.newmark.integrate` (Newmark average acceleration,
exact discrete energy balance). Signs: displacement and force positive
downward; the wheel presses the rail with F > 0.
"""

from __future__ import annotations

import math
import time as _time
import warnings
from dataclasses import dataclass

import numpy as np

from ..moving import ConvergenceWarning, check_speed
from ..parameters import NOMINAL_WHEEL, Track, Wheel
from ..rail import check_beam
from .contact import hertz_coefficient
from .model import HangingSleeper, build_mesh, contact_kernel
from .newmark import integrate

__all__ = ["CI_TRANSIENT", "CONTACTS", "DEFAULT_TRANSIENT", "TransientNumerics", "TransientSolution",
           "check_transient", "hertz_coefficient", "solve_transient"]

CONTACTS = ("linear", "hertz")


@dataclass(frozen=True)
class TransientNumerics:
    """Discretisation of the time-domain model, each shown converged in the book.

    Parameters
    ----------
    elements_per_bay : int
        Rail elements between two sleepers.
    time_step : float
        Largest time step, s; the step used divides the sleeper period l_s/v
        into a whole number of steps.
    run_in : float
        Time the wheel runs before the measured window, s (the start-up
        transient decays); at least ``min_run_in_bays`` sleeper bays.
    min_run_in_bays : int
    periods : int
        Sleeper periods in the measured window of a uniform track.
    margin : int
        Undamped bays between the wheel's path and each end zone.
    end_zone : int
        Bays of each damped end zone.
    absorber_damping : float
        Peak mass-proportional damping of the end zones, 1/s.
    tolerance : float
        A ConvergenceWarning is raised when the two halves of the window
        differ by more (the run-in is too short) or the end zones absorb more
        than this share of the dissipation (margin too short).
    contact_path : {"spread", "point"}
        How the contact force enters the rail
        (:func:`trackdeg.transient.contact_kernel`). "point" kinks each node's
        share of the force as the wheel crosses it, which on the Timoshenko
        rail sets the mesh ringing at the node-crossing frequency and inflates
        the pad dissipation by tens of per cent, not converging; "spread"
        (default) moves the force smoothly between nodes and passes each
        sleeper as a point force (book, verification chapter).
    min_steps_per_element : int
        The time step is also at most h / (v min_steps_per_element): the
        spread contact crosses each node in several steps.
    """

    elements_per_bay: int = 48
    time_step: float = 4e-5
    run_in: float = 0.12
    min_run_in_bays: int = 6
    periods: int = 4
    margin: int = 14
    end_zone: int = 10
    absorber_damping: float = 500.0
    tolerance: float = 2e-3
    contact_path: str = "spread"
    min_steps_per_element: int = 4

    def __post_init__(self):
        for name in ("elements_per_bay", "min_run_in_bays", "periods", "margin", "min_steps_per_element"):
            v = getattr(self, name)
            if not isinstance(v, (int, np.integer)) or v < 1:
                raise ValueError(f"{name} = {v!r} must be an integer >= 1")
        if not isinstance(self.end_zone, (int, np.integer)) or self.end_zone < 0:
            raise ValueError(f"end_zone = {self.end_zone!r} must be an integer >= 0")
        for name, unit in (("time_step", "s"), ("tolerance", "1")):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v!r} {unit} is out of range: it must be > 0")
        contact_kernel(self.contact_path, 1.0, 0.0)
        for name, unit in (("run_in", "s"), ("absorber_damping", "1/s")):
            v = getattr(self, name)
            if not (math.isfinite(v) and v >= 0):
                raise ValueError(f"{name} = {v!r} {unit} is out of range: it must be >= 0")


DEFAULT_TRANSIENT = TransientNumerics()
"""The reference discretisation (E_b/c_b within 0.5 % of the frequency domain)."""
CI_TRANSIENT = TransientNumerics(elements_per_bay=24, time_step=8e-5, run_in=0.1, periods=2, margin=6, end_zone=8)
"""A coarse discretisation for CI and the book, still agreeing with the frequency domain within 0.5 %
(book, verification chapter; the stiff ballast near its resonance needs a longer ``run_in``)."""


@dataclass(frozen=True)
class TransientSolution:
    """Histories and energies of one wheel passage computed in the time domain.

    Attributes
    ----------
    time, position : ndarray
        t (s) and wheel position x = x0 + v t (m) at every step, t = 0 at x0.
    contact_force, rail_deflection, wheel_displacement : ndarray
        F_c (N), rail deflection under the wheel (m), wheel displacement (m).
    irregularity : ndarray
        r(x) under the wheel, m (tapered in over the run-in).
    sleeper_x : ndarray
        Sleeper positions, m.
    sleeper_energy_per_unit_damping : ndarray
        int v_s^2 dt over the whole run for each sleeper, m^2/s (E_b / c_b per sleeper).
    sleeper_pad_dissipation : ndarray
        c_p int (v_rail - v_s)^2 dt for each sleeper over the whole run, J.
    window : slice
        Steps of the measured window (after the run-in).
    window_ballast, window_pad : float
        Energy per unit ballast damping (m^2/s) and pad dissipation (J) of all
        sleepers in the window, per sleeper period.
    work, dissipated_pad, dissipated_ballast, dissipated_absorber, stored_change : float
        Energy balance over the whole run, J.
    cpu_time : float
        Process time of the solution, s.
    """

    track: Track
    wheel: Wheel
    speed: float
    beam: str
    contact: str
    numerics: TransientNumerics
    time: np.ndarray
    position: np.ndarray
    contact_force: np.ndarray
    rail_deflection: np.ndarray
    wheel_displacement: np.ndarray
    irregularity: np.ndarray
    sleeper_x: np.ndarray
    ballast_stiffness: np.ndarray
    sleeper_energy_per_unit_damping: np.ndarray
    sleeper_pad_dissipation: np.ndarray
    window: slice
    window_ballast: float
    window_pad: float
    window_halves: tuple
    work: float
    dissipated_pad: float
    dissipated_ballast: float
    dissipated_absorber: float
    stored_change: float
    cpu_time: float

    @property
    def period(self) -> float:
        """Sleeper-passing period l_s / v, s."""
        return self.track.sleeper_spacing / self.speed

    @property
    def energy_per_unit_damping(self) -> float:
        """E_b/c_b per passage of one support, m^2/s (steady state of a uniform track).

        All sleepers over one sleeper period in the measured window, which by
        periodicity equals one sleeper over the whole passage.
        """
        return self.window_ballast

    @property
    def loss_of_contact(self) -> float:
        """Fraction of the measured window without contact (F_c = 0), 0-1."""
        f = self.contact_force[self.window]
        return float(np.mean(f <= 0.0)) if f.size else 0.0

    @property
    def energy_residual(self) -> float:
        """(work - dissipation - stored-energy change) / work over the whole run."""
        diss = self.dissipated_pad + self.dissipated_ballast + self.dissipated_absorber
        return (self.work - diss - self.stored_change) / self.work if self.work else 0.0


def _check_contact(contact: str) -> str:
    c = str(contact).lower()
    if c not in CONTACTS:
        raise ValueError(f"contact = {contact!r} is not a contact law; valid: {list(CONTACTS)}")
    return c


def solve_transient(track: Track, wheel: Wheel = NOMINAL_WHEEL, speed: float = 30.0, *,
                    beam: str = "timoshenko", contact: str = "linear", irregularity=None,
                    ballast_stiffness=None, hanging_sleepers=(), start: float | None = None,
                    stop: float | None = None,
                    numerics: TransientNumerics = DEFAULT_TRANSIENT, warn: bool = True
                    ) -> TransientSolution:
    """Run the wheel over the finite track in the time domain.

    Parameters
    ----------
    track, wheel
        As for :func:`trackdeg.solve`.
    speed : float
        v, m/s, 0 < v < critical speed.
    beam : {"timoshenko", "euler"}
    contact : {"linear", "hertz"}
        Linearised spring k_H (tension allowed, as in the frequency domain), or
        F = C_H delta^(3/2) for delta > 0 and 0 otherwise (loss of contact),
        C_H from :func:`hertz_coefficient`.
    irregularity : callable or None
        r(x), m (e.g. :class:`HarmonicIrregularity`); tapered in (raised cosine)
        over the run-in so that the wheel starts in static equilibrium.
    ballast_stiffness : callable or None
        k_b(x), N/m (e.g. :class:`BallastTransition`); None: uniform track.
    hanging_sleepers : sequence of HangingSleeper
        Sleepers whose ballast acts only after a gap has closed (non-linear).
    start, stop : float or None
        Wheel path, m (sleepers at x = i l_s). Default: a uniform-track run whose
        measured window is ``numerics.periods`` bays from x = 0 (above a sleeper).
    numerics : TransientNumerics
    warn : bool
        Emit ConvergenceWarning when the run-in or the margin is too short.
    """
    cpu0 = _time.process_time()
    beam, contact = check_beam(beam), _check_contact(contact)
    v = check_speed(track, speed, beam)
    if v <= 0:
        raise ValueError(f"speed = {speed!r} m/s is out of range: the time-domain model needs speed > 0 m/s")
    ls, nm = track.sleeper_spacing, numerics
    steps_per_bay = max(math.ceil(ls / v / nm.time_step), nm.min_steps_per_element * nm.elements_per_bay)
    dt = ls / v / steps_per_bay
    run_in_bays = max(nm.min_run_in_bays, math.ceil(nm.run_in * v / ls))
    x0 = -run_in_bays * ls if start is None else float(start)
    x1 = nm.periods * ls if stop is None else float(stop)
    if not x1 - x0 > run_in_bays * ls:
        raise ValueError(f"stop - start = {x1 - x0:g} m must exceed the run-in of {run_in_bays * ls:g} m")
    n_steps = int(round((x1 - x0) / (v * dt)))
    first = math.floor(x0 / ls) - nm.margin - nm.end_zone
    last = math.ceil(x1 / ls) + nm.margin + nm.end_zone
    hanging = list(hanging_sleepers)
    if not all(isinstance(h, HangingSleeper) for h in hanging):
        raise ValueError("hanging_sleepers must be a sequence of HangingSleeper(position, gap)")
    idx = np.array([round(h.position / ls) - first for h in hanging], dtype=int)
    if np.any(idx < nm.end_zone) or np.any(idx > last - first - nm.end_zone) or len(set(idx)) < len(idx):
        raise ValueError("hanging sleeper positions must be distinct and lie between the end zones, "
                         f"{(first + nm.end_zone) * ls:g} m <= position <= {(last - nm.end_zone) * ls:g} m")
    mesh = build_mesh(track, beam, first, last - first + 1, nm.elements_per_bay, nm.end_zone,
                      nm.absorber_damping, ballast_stiffness, unsupported=idx)
    window = slice(run_in_bays * steps_per_bay, n_steps + 1)

    t = dt * np.arange(n_steps + 1)
    x = x0 + v * t
    r = np.zeros_like(x)
    if irregularity is not None:
        taper = 0.5 - 0.5 * np.cos(np.pi * np.clip((x - x0) / (run_in_bays * ls / 2), 0, 1))
        r = taper * np.asarray(irregularity(x), dtype=float)
        if not np.all(np.isfinite(r)):
            raise ValueError("irregularity(x) must be finite (m) along the wheel's path")
    gaps = np.array([h.gap for h in hanging], dtype=float)
    out = integrate(mesh, wheel, contact, x, r, dt, window, steps_per_bay, idx, gaps, nm.contact_path)
    sol = TransientSolution(track, wheel, v, beam, contact, nm, t, x, *out[:3], r, mesh.sleeper_x,
                            mesh.ballast_stiffness, *out[3:], cpu_time=_time.process_time() - cpu0)
    if warn:
        check_transient(sol, uniform=ballast_stiffness is None and not hanging and start is None and stop is None)
    return sol


def check_transient(sol: TransientSolution, uniform: bool = True) -> None:
    """Warn (ConvergenceWarning) when the run-in or the track margin is too short."""
    tol = sol.numerics.tolerance
    diss = sol.dissipated_pad + sol.dissipated_ballast + sol.dissipated_absorber
    if diss > 0 and sol.dissipated_absorber / diss > tol:
        warnings.warn(f"the end zones absorb {sol.dissipated_absorber / diss:.1e} of the dissipation "
                      f"(tolerance {tol:g}): raise TransientNumerics.margin", ConvergenceWarning, stacklevel=3)
    a, b = sol.window_halves
    if uniform and sol.contact == "linear" and abs(a - b) > tol * abs(a + b) / 2:
        warnings.warn(f"the two halves of the measured window differ by {abs(a - b) / abs(a + b) * 2:.1e} "
                      f"(tolerance {tol:g}): raise TransientNumerics.run_in", ConvergenceWarning, stacklevel=3)
