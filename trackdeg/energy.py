"""Energy dissipated per wheel passage (paper Section 2.2.1, eqs 42-43).

With xi = omega/v and q(xi) = v w_b(0, omega) (see :mod:`trackdeg.moving`), the
sleeper velocity at x = 0 is v_s(omega) = j xi H_s(omega) q(xi), eq (42), and
Parseval's theorem turns eq (43) into

    E_b / c_b = int v_s(t)^2 dt = (v / pi) int_0^inf xi^2 abs(H_s)^2 abs(q)^2 d(xi)   [m^2/s].

By the periodicity of the steady state this is also the energy dissipated in
all supports in one sleeper-passing period (NOTES.md on eq 43).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .moving import Solution
from .rail import beam_operator
from .supports import sleeper_transfer, support_stiffness


def _integral(solution: Solution, transfer, weights=None):
    w = solution.weights if weights is None else weights
    xi = solution.xi
    integrand = xi**2 * np.abs(transfer * solution.support_deflection) ** 2
    return solution.speed / np.pi * float(w @ integrand)


def _transfer(solution: Solution):
    """H_s at the nodes: kept by the solver, else recomputed (eq 19)."""
    if solution.transfer is not None:
        return solution.transfer
    return sleeper_transfer(solution.track, solution.speed * solution.xi)


def energy_per_unit_damping(solution: Solution) -> float:
    """Ballast dissipation per wheel passage per unit ballast damping E_b/c_b, m^2/s (eqs 42-43).

    The paper's "unit damping" indicator (Figs 5-12, Table 2 x 1e4): the dynamics
    are solved with the track's c_b and the dissipated energy is divided by c_b.
    Error estimate: ``solution.error_estimates`` (:func:`trackdeg.accuracy.output_errors`).

    Parameters
    ----------
    solution : Solution
        A steady-state solution from :func:`trackdeg.solve`.

    Returns
    -------
    float
        E_b/c_b [m2 s-1].

    References
    ----------
    Sadri & Steenbergen (2018), Section 2.2.1, eqs (42)-(43).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    if solution.dissipation_integral is not None:  # the solver's own pass over the nodes
        return solution.speed / np.pi * solution.dissipation_integral
    return _integral(solution, _transfer(solution))


def ballast_dissipation(solution: Solution) -> float:
    """Energy dissipated in the ballast damper of one support per passage, J (eq 43).

    Parameters
    ----------
    solution : Solution
        A steady-state solution from :func:`trackdeg.solve`.

    Returns
    -------
    float
        c_b E_b/c_b [J].

    References
    ----------
    Sadri & Steenbergen (2018), Section 2.2.1, eq (43).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    return solution.track.ballast_damping * energy_per_unit_damping(solution)


def pad_dissipation(solution: Solution) -> float:
    """Energy dissipated in the railpad damper of one support per passage, J.

    c_p int (w_b'(0,t) - w_s'(0,t))^2 dt, the pad's relative velocity being
    j omega (1 - H_s) w_b(0, omega).

    Parameters
    ----------
    solution : Solution
        A steady-state solution from :func:`trackdeg.solve`.

    Returns
    -------
    float
        Pad dissipation per passage [J].

    References
    ----------
    Sadri & Steenbergen (2018), Section 2.2.1: the paper evaluates eq (43) for the
    ballast damper only; this is the same integral for the railpad damper.
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    return solution.track.pad_damping * _integral(solution, 1 - _transfer(solution))


def load_work(solution: Solution) -> float:
    """Work done on the track by the moving contact force in one period, J.

    The vertical work of the wheel over a period vanishes (its motion is
    periodic), so the power fed into the track is that of the horizontal
    drag, P = -v F_c(t) dw_b/dx at x = vt. Its mean over a period times l_s/v:

        W = -l_s sum_m conj(F_m) D_m,   D_m = (1/2 pi) int sum_n j k_m Theta_mn F_n d(xi),

    with k_m = 2 pi m / l_s - xi; (Theta F)_m = a_m (F_m - g q) by Sherman-Morrison.
    In the steady state W equals the pad plus ballast dissipation per passage.

    Parameters
    ----------
    solution : Solution
        A steady-state solution from :func:`trackdeg.solve`.

    Returns
    -------
    float
        Work per sleeper-passing period [J].

    References
    ----------
    Sadri & Steenbergen (2018): not in the paper, a check of its eq (43) by the
    energy balance; the harmonics F_m and q are those of eqs (9)-(41).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    s = solution
    tr = s.track
    zone = 2 * np.pi / tr.sleeper_spacing
    m = s.harmonic_index
    k = m * zone - s.xi[:, None]
    omega = s.speed * s.xi
    a = 1 / beam_operator(tr, s.beam, k, omega[:, None])
    g = (s.support_force_factor if s.support_force_factor is not None
         else support_stiffness(tr, omega) / tr.sleeper_spacing)
    f = s.contact_force
    theta_f = a * (f - (g * s.support_deflection)[:, None])
    integrand = (np.conj(f) * 1j * k * theta_f).sum(axis=1)
    mean_power_per_v = 2 * (s.weights @ integrand).real / (2 * np.pi)
    return float(-tr.sleeper_spacing * mean_power_per_v)


@dataclass(frozen=True)
class EnergyBalance:
    """Energies per wheel passage (J): work in, pad and ballast dissipation.

    Attributes
    ----------
    work : float
        Work of the moving contact force, :func:`load_work` [J].
    pad : float
        Dissipation in the railpad damper of one support, :func:`pad_dissipation` [J].
    ballast : float
        Dissipation in the ballast damper of one support, :func:`ballast_dissipation` [J] (eq 43).

    References
    ----------
    Sadri & Steenbergen (2018), Section 2.2.1, eq (43) (the ballast term).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """

    work: float
    pad: float
    ballast: float

    @property
    def relative_residual(self) -> float:
        """(work - pad - ballast) / work."""
        return (self.work - self.pad - self.ballast) / self.work if self.work else 0.0


def energy_balance(solution: Solution) -> EnergyBalance:
    """Work of the moving load against pad and ballast dissipation per passage.

    Parameters
    ----------
    solution : Solution
        A steady-state solution from :func:`trackdeg.solve`.

    Returns
    -------
    EnergyBalance
        :func:`load_work`, :func:`pad_dissipation` and :func:`ballast_dissipation` [J].

    References
    ----------
    Sadri & Steenbergen (2018), Section 2.2.1, eq (43) (the ballast term).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    return EnergyBalance(load_work(solution), pad_dissipation(solution),
                         ballast_dissipation(solution))
