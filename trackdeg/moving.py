"""The moving wheel on the periodically supported rail (paper Section 2.1).

The contact force is periodic with the sleeper-passing period l_s/v, eq (9):
F_c(t) = sum_m F_m exp(j m Omega t), Omega = 2 pi v / l_s. For each frequency the
rail response is a Floquet series of 2N+1 spatial harmonics, eq (12), whose
coefficients solve CO W = F / v, eq (29), with CO = diag(Lambda_m) + G/l_s 1 1^T
(eq 30). That matrix is diagonal plus rank one, so its inverse is written with
the Sherman-Morrison formula:

    Theta = diag(a) - s a a^T,   a_m = 1/Lambda_m,   s = g / (1 + g sum(a)),   g = G/l_s.

The frequency integral of Theta, eq (34), is taken over xi = omega/v (rad/m),
i.e. theta(0)/v = (1/2 pi) int Theta d(xi), which is finite at v = 0 (the
quasi-static limit). Signs: displacement and force positive downward, F_0 = +Q
(the paper writes F_0 = -Q with upward positive).

The truncations (:class:`Numerics`) and the convergence verdicts on E_b/c_b live in
:mod:`trackdeg.numerics` (importable from here too), the compiled per-node loops in
:mod:`trackdeg.kernels`, the quadrature grid in :mod:`trackdeg.quadrature`.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import math
import threading
import warnings
from dataclasses import dataclass

import numpy as np
from scipy.linalg import blas
from threadpoolctl import ThreadpoolController

from . import kernels
from .numerics import (  # noqa: F401 (re-exported: trackdeg.moving.X as before)
    DEFAULT_NUMERICS,
    GAUSS_KRONROD_RATIO,
    ConvergenceWarning,
    Numerics,
    check_convergence,
    check_numerics,
    convergence_messages,
    harmonics_advice,
)
from .numerics import error_estimates as _error_estimates
from .parameters import NOMINAL_WHEEL, Track, Wheel
from .quadrature import GAUSS_WEIGHTS, KRONROD_NODES, KRONROD_WEIGHTS, rail_poles, xi_grid  # noqa: F401
from .rail import check_beam, critical_speed
from .supports import sleeper_transfer

SPEED_UNIT_WARNING = 120.0
"""Speeds above this (m/s, 432 km/h) warn that ``speed`` is in m/s, not km/h."""

@functools.cache
def _blas() -> ThreadpoolController:
    return ThreadpoolController()


@contextlib.contextmanager
def one_blas_thread():
    """Context manager running BLAS on one thread (a few us to enter).

    The solver's matrices are small: threading them slows the solver several
    times on a machine with few cores, so every solve runs single-threaded;
    parallelism belongs one level up, over cases (:func:`trackdeg.sweep`).
    Only the BLAS libraries not already on one thread are changed (and restored).
    """
    changed = [(lib, n) for lib in _blas().lib_controllers
               if lib.user_api == "blas" and (n := lib.num_threads) != 1]
    for lib, _ in changed:
        lib.set_num_threads(1)
    try:
        yield
    finally:
        for lib, n in changed:
            lib.set_num_threads(n)


def check_speed(track: Track, speed, beam: str = "timoshenko", *, hint: bool = True) -> float:
    """Validate a train speed in m/s and return it as float.

    Raises ValueError for a negative, non-finite or supercritical speed (at or
    above :func:`trackdeg.rail.critical_speed`); warns above 120 m/s, where a
    value in km/h is the likely slip (unless ``hint`` is false: a sweep gives
    that hint once for all its cases).
    """
    try:
        v = float(speed)
    except (TypeError, ValueError):
        raise ValueError(f"speed must be a number in m/s; got {speed!r}") from None
    if not math.isfinite(v) or v < 0:
        raise ValueError(f"speed = {speed!r} m/s is out of range: it must be finite and >= 0 m/s")
    v_cr = critical_speed(track, beam)
    if v >= v_cr:
        raise ValueError(
            f"speed = {v:g} m/s is at or above the critical speed of this track "
            f"({v_cr:.1f} m/s = {3.6 * v_cr:.0f} km/h); valid range: 0 <= speed < {v_cr:.1f} m/s"
        )
    if hint and v > SPEED_UNIT_WARNING:
        warnings.warn(
            f"speed = {v:g} m/s ({3.6 * v:.0f} km/h) is very high: `speed` is in m/s, "
            "not km/h", UserWarning, stacklevel=3)
    return v


@dataclass(frozen=True)
class Solution:
    """Steady-state periodic solution of the moving wheel on the track.

    Attributes
    ----------
    track, wheel, speed, beam, numerics
        What was solved (speed in m/s).
    harmonic_index : ndarray of int
        m = -N_t..N_t.
    contact_force : ndarray of complex
        Fourier coefficients F_m of the contact force, N (eq 9); F_0 = Q.
    rail_deflection : ndarray of complex
        Coefficients u_m of the rail deflection at the contact point, m (eq 33 at x = vt).
    even_odd_flexibility : EvenOddFlexibility
        theta(0)/v = (1/2 pi) int Theta d(omega/v), m/N (eq 34), as three real blocks;
        the property ``flexibility`` assembles the complex (2N+1, 2N+1) matrix.
    xi, weights : ndarray
        Quadrature nodes over omega/v (rad/m, >= 0) and Kronrod weights.
    support_deflection : ndarray of complex
        q = v w_b(0, omega) at the nodes, i.e. (a . F) / (1 + g sum_m a_m), m^2/s
        (eq 32 at x = 0, by Sherman-Morrison).
    error_estimates : dict
        Relative error estimates of the ballast dissipation E_b/c_b:
        "quadrature" (Kronrod against the embedded Gauss rule) and "harmonics"
        (the share carried by the contact-force harmonics 3 N_t / 4 < abs(m) <= N_t).
        The other outputs: :func:`trackdeg.accuracy.output_errors`.
    gauss_weights : ndarray
        Embedded Gauss weights at the nodes (rad/m; zero at the Kronrod-only nodes).
    support_force_factor : ndarray of complex
        g = G(omega)/l_s at the nodes, N/m^2 (eqs 22, 30).
    transfer : ndarray of complex
        Sleeper transfer H_s(omega) at the nodes, 1 (eq 19).
    dissipation_integral : float or None
        int xi^2 abs(H_s q)^2 d(xi) by the Kronrod weights, m^4/s^2 rad/m, from the solver's pass over the
        nodes: E_b/c_b = (v / pi) times it (eq 43, :func:`trackdeg.energy_per_unit_damping`).
    """

    track: Track
    wheel: Wheel
    speed: float
    beam: str
    numerics: Numerics
    harmonic_index: np.ndarray
    contact_force: np.ndarray
    rail_deflection: np.ndarray
    even_odd_flexibility: EvenOddFlexibility
    xi: np.ndarray
    weights: np.ndarray
    support_deflection: np.ndarray
    error_estimates: dict
    gauss_weights: np.ndarray | None = None
    support_force_factor: np.ndarray | None = dataclasses.field(default=None, repr=False)
    transfer: np.ndarray | None = dataclasses.field(default=None, repr=False)
    dissipation_integral: float | None = None

    @property
    def flexibility(self) -> np.ndarray:
        """theta(0)/v, complex (2N+1, 2N+1), m/N (eq 34), assembled from :attr:`even_odd_flexibility`."""
        return self.even_odd_flexibility.matrix()

    @property
    def period(self) -> float:
        """Sleeper-passing period l_s / v, s (inf at v = 0)."""
        return math.inf if self.speed == 0 else self.track.sleeper_spacing / self.speed

    @property
    def passing_frequency(self) -> float:
        """Sleeper-passing angular frequency Omega = 2 pi v / l_s, rad/s."""
        return 2 * np.pi * self.speed / self.track.sleeper_spacing

    def _series(self, coefficients, time):
        t = np.asarray(time, dtype=float)
        phase = np.exp(1j * self.passing_frequency * np.multiply.outer(t, self.harmonic_index))
        return (phase @ coefficients).real

    def sample_period(self, samples: int | None = None):
        """One sleeper period sampled at ``samples`` equal steps, by inverse FFT.

        Parameters
        ----------
        samples : int, optional
            Number of instants t_j = j l_s / (v samples); default 16 (2 N_t + 1),
            at least 2 N_t + 1.

        Returns
        -------
        time : ndarray
            t_j [s] (zeros at v = 0).
        contact_force : ndarray
            F_c(t_j) [N] (eq 9).
        rail_deflection : ndarray
            w_b(v t_j, t_j) [m] under the wheel.
        """
        n = samples or 16 * self.harmonic_index.size
        if n < self.harmonic_index.size:
            raise ValueError(f"samples = {n} must be >= 2 N_t + 1 = {self.harmonic_index.size}")
        time = np.arange(n) * (self.period / n if self.speed else 0.0)
        return (time, *(_uniform_series(c, self.harmonic_index, n)
                         for c in (self.contact_force, self.rail_deflection)))

    def contact_force_history(self, time):
        """Contact force F_c(t), N, at times ``time`` (s); t = 0 with the wheel above a sleeper."""
        return self._series(self.contact_force, time)

    def rail_deflection_history(self, time):
        """Rail deflection under the wheel w_b(vt, t), m."""
        return self._series(self.rail_deflection, time)

    @property
    def wheel_displacement(self):
        """Fourier coefficients of the wheel displacement, m (eq 35)."""
        return self.rail_deflection + self.contact_force / self.wheel.contact_stiffness

    def wheel_displacement_history(self, time):
        """Wheel displacement w_w(t), m."""
        return self._series(self.wheel_displacement, time)

    def sleeper_history(self, time, sleeper: int = 0, velocity: bool = False):
        """Displacement (m) or velocity (m/s) of sleeper ``sleeper`` at times ``time``.

        The wheel is above sleeper 0 (x = 0) at t = 0 and above sleeper i at
        t = i l_s / v; by periodicity (eq 7) w_s,i(t) = w_s,0(t - i l_s / v).
        The inverse transform reuses the solver's quadrature nodes, which
        resolve the pulse while the wheel is within about ten sleepers
        (abs(v t) < 6 m); beyond that the response has decayed below 1 % of its peak.
        """
        t = np.asarray(time, dtype=float) - sleeper * self.period if self.speed else np.asarray(time, float)
        omega = self.speed * self.xi
        spec = sleeper_transfer(self.track, omega) * self.support_deflection * self.weights
        if velocity:
            spec = 1j * omega * spec
        if self.speed == 0:
            return np.full(t.shape, 0.0 if velocity else (spec.sum().real / np.pi))
        return (np.exp(1j * np.multiply.outer(t, omega)) @ spec).real / np.pi


def _uniform_series(coefficients, m, samples):
    """sum_m c_m exp(2 pi j m k / samples), k = 0..samples-1, real part (inverse FFT)."""
    spectrum = np.zeros(samples, dtype=complex)
    np.add.at(spectrum, m % samples, coefficients)
    return np.fft.ifft(spectrum).real * samples


def _from_even_odd(b, n):
    """The matrix T^T b T in harmonic order m = -N_t..N_t, from ``b`` in the even/odd order.

    T maps x_m to (x_e, x_o): x_e,0 = x_0, x_e,j = (x_j + x_-j)/sqrt 2, x_o,j = (x_j - x_-j)/sqrt 2.
    """
    r = math.sqrt(0.5)
    cols = np.empty_like(b)
    cols[:, n] = b[:, 0]
    cols[:, n + 1:] = (b[:, 1:n + 1] + b[:, n + 1:]) * r
    cols[:, n - 1::-1] = (b[:, 1:n + 1] - b[:, n + 1:]) * r
    out = np.empty_like(b)
    out[n] = cols[0]
    out[n + 1:] = (cols[1:n + 1] + cols[n + 1:]) * r
    out[n - 1::-1] = (cols[1:n + 1] - cols[n + 1:]) * r
    return out


@dataclass(frozen=True)
class EvenOddFlexibility:
    """theta(0)/v (eq 34) in the even/odd combinations of the harmonics, three real blocks, m/N.

    With T the orthogonal map x_m -> (x_e, x_o), x_e,0 = x_0, x_e,j = (x_j + x_-j)/sqrt 2,
    x_o,j = (x_j - x_-j)/sqrt 2 (j = 1..N), the reality of the response makes
    T Theta T^T = [[even, j coupling], [j coupling^T, odd]] with real blocks; a
    real (in time) force has F'_e = x and F'_o = j y with x, y real.
    """

    even: np.ndarray       # (N+1, N+1)
    odd: np.ndarray        # (N, N)
    coupling: np.ndarray   # (N+1, N)

    def apply(self, x, y):
        """(u_e, w): Theta F in the even/odd basis for F'_e = x, F'_o = j y; u'_e = u_e, u'_o = j w."""
        return self.even @ x - self.coupling @ y, self.coupling.T @ x + self.odd @ y

    def matrix(self):
        """Theta, complex (2N+1, 2N+1), harmonics m = -N..N."""
        n = self.odd.shape[0]
        b = np.zeros((2 * n + 1, 2 * n + 1), dtype=complex)
        b.real[:n + 1, :n + 1] = self.even
        b.real[n + 1:, n + 1:] = self.odd
        b.imag[:n + 1, n + 1:] = self.coupling
        b.imag[n + 1:, :n + 1] = self.coupling.T
        return _from_even_odd(b, n)


def _symmetric_product(rows, positive, shift):
    """-(R_+^T R_+ - R_-^T R_-) / pi + diag(shift), R_+ = rows[:positive], R_- = rows[positive:]
    (two BLAS syrk: half the flops of a gemm)."""
    out = blas.dsyrk(1.0, rows[:positive].T)
    if positive < rows.shape[0]:
        out = blas.dsyrk(-1.0, rows[positive:].T, beta=1.0, c=out, overwrite_c=True)
    kernels.finish_symmetric(out, -1 / np.pi, shift)
    return out


def _theta(even, odd, root_even, root_odd, coupled, positive, diagonal) -> EvenOddFlexibility:
    """(1/2 pi) int Theta d(xi) over xi in R, Theta = diag(a) - s a a^T (eqs 30-34).

    ``a`` is real (the free rail is undamped) and the nodes xi >= 0 are folded by
    reality, Theta_mn(-xi) = conj(Theta_-m,-n(xi)). In the even/odd combinations of
    the harmonics (:mod:`trackdeg.kernels`) the folded integral splits into three
    real products: E^T Re(w s) E and O^T Re(w s) O (the real part, even-even and
    odd-odd; symmetric, each the difference of two syrk products over the nodes
    with Re(w s) >= 0 and < 0, ``root_even`` and ``root_odd`` holding
    sqrt(abs(Re(w s))) E and O, the first ``positive`` rows those with Re(w s) >= 0)
    and E^T Im(w s) O (the imaginary part, even-odd; ``coupled`` is Im(w s) O).
    """
    d = np.sqrt(2) * diagonal  # sum of w (a_j + a_-j)
    d[0] = 2 * diagonal[0]
    d /= 2 * np.pi
    ee = _symmetric_product(root_even, positive, d)
    oo = _symmetric_product(root_odd, positive, d[1:])
    return EvenOddFlexibility(ee, oo, (even.T @ coupled) * (-1 / np.pi))


def _contact_force(theta: EvenOddFlexibility, wheel: Wheel, omega_pass: float, n: int):
    """Solve eqs (36)-(41) for F_m, m != 0, with F_0 = Q; return (x, y), F'_e = x, F'_o = j y.

    In the even/odd basis the m != 0 equations are the real system
    [[Theta_ee + D, -C], [C^T, Theta_oo + D]] [x; y] = -Q [Theta_ee[:, 0]; C[0]]
    (rows and columns j = 1..N; D = diag(1/k_H - 1/(m_w (j Omega)^2)), C the coupling).
    """
    x = np.zeros(n + 1)
    x[0] = wheel.wheel_load
    y = np.zeros(n)
    if omega_pass == 0:
        return x, y
    kernels.contact_force(theta.even, theta.odd, theta.coupling, omega_pass, wheel.contact_stiffness,
                          wheel.wheel_mass, wheel.wheel_load, x, y)
    return x, y


def _harmonics(x, y):
    """Complex coefficients c_m, m = -N..N, of c'_e = x, c'_o = j y (x_0 is c_0)."""
    half = (x[1:] + 1j * y) * math.sqrt(0.5)
    return np.concatenate([half[::-1].conj(), [complex(x[0])], half])


def solve(track: Track, wheel: Wheel = NOMINAL_WHEEL, speed: float = 0.0, *,
          beam: str = "timoshenko", numerics: Numerics = DEFAULT_NUMERICS,
          warn: bool = True) -> Solution:
    """Solve the moving wheel on the discretely supported rail (eqs 9-41).

    Parameters
    ----------
    track : Track
        The track.
    wheel : Wheel
        The unsprung wheel mass, static load and contact stiffness.
    speed : float
        Train speed v [m s-1], 0 <= v < critical speed. v = 0 is the static limit.
    beam : {"timoshenko", "euler"}
        Beam theory of the rail.
    numerics : Numerics
        Truncations; the defaults are converged to 1e-4 on E_b/c_b (see the book
        and ``benchmarks/validate_fast_path.py``).
    warn : bool
        Emit a :class:`ConvergenceWarning` when an error estimate exceeds
        ``numerics.tolerance``.

    Returns
    -------
    Solution
        The steady-state harmonics of the contact force and the rail and sleeper
        response (SI units, see :class:`Solution`).

    References
    ----------
    Sadri & Steenbergen (2018), Section 2.1, eqs (9)-(41).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    beam = check_beam(beam)
    v = check_speed(track, speed, beam)
    check_numerics(numerics)
    with one_blas_thread():
        sol = _solve(track, wheel, v, beam, numerics)
    if warn:
        check_convergence(sol)
    return sol


def solve_quietly(track: Track, wheel: Wheel, speed: float, beam: str, numerics: Numerics) -> Solution:
    """:func:`solve` without any warning (validation as there): the verdicts are the caller's,
    from :func:`convergence_messages`, e.g. for a sweep's cases run in threads."""
    beam = check_beam(beam)
    v = check_speed(track, speed, beam, hint=False)
    check_numerics(numerics)
    with one_blas_thread():
        return _solve(track, wheel, v, beam, numerics)


_WORK = threading.local()


def _workspace(nodes, n):
    """Scratch arrays E, O, sqrt(abs(Re(w s))) E and O, Im(w s) O (nodes x N+1, N, N+1, N, N).

    Views of one array of this thread, reused across solves: freshly mapped
    memory costs a page fault per 4 KiB, more than the arithmetic here.
    """
    size = nodes * (5 * n + 2)
    work = getattr(_WORK, "array", None)
    if work is None or work.size < size:
        work = _WORK.array = np.empty(max(size, 2 * getattr(work, "size", 0)))
    out, start = [], 0
    for cols in (n + 1, n, n + 1, n, n):
        out.append(work[start:start + nodes * cols].reshape(nodes, cols))
        start += nodes * cols
    return out


def _solve(track, wheel, v, beam, numerics):
    n = numerics.harmonics_for(v, track.sleeper_spacing)
    m = np.arange(-n, n + 1)
    zones = n + numerics.extra_zones
    ls = track.sleeper_spacing
    poles = rail_poles(track, beam, v, zones) if numerics.breakpoints else None
    xi, wk, wg = xi_grid(ls, zones, numerics.panels_per_zone, numerics.tail_panels, poles)
    g, h = np.empty(xi.size, dtype=complex), np.empty(xi.size, dtype=complex)
    kernels.support_arrays(xi, v, track.pad_stiffness, track.pad_damping, track.ballast_stiffness,
                           track.ballast_damping, track.sleeper_mass, ls, g, h)
    even, odd, root_even, root_odd, coupled = _workspace(xi.size, n)
    denominator, diagonal = np.empty(xi.size, dtype=complex), np.empty(n + 1)
    positive = kernels.node_arrays(xi, v, wk, g, ls, n, track.bending_stiffness, track.shear_stiffness,
                                   track.mass_per_length, track.rotary_inertia, beam == "euler", even, odd,
                                   root_even, root_odd, coupled, denominator, diagonal)
    theta = _theta(even, odd, root_even, root_odd, coupled, positive, diagonal)
    x, y = _contact_force(theta, wheel, v * 2 * np.pi / ls, n)
    q = np.empty(xi.size, dtype=complex)
    kronrod, gauss, kept = kernels.deflection_and_energy(even, odd, x, y, (3 * n) // 4, denominator, h, xi, wk, wg, q)
    estimates = _error_estimates(kronrod, gauss, kept) if v else {}
    force, deflection = np.empty(2 * n + 1, dtype=complex), np.empty(2 * n + 1, dtype=complex)
    kernels.force_and_deflection(theta.even, theta.odd, theta.coupling, x, y, force, deflection)
    return Solution(track, wheel, v, beam, numerics, m, force, deflection, theta, xi, wk, q, estimates,
                    gauss_weights=wg, support_force_factor=g, transfer=h, dissipation_integral=kronrod)
