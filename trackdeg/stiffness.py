"""Static and dynamic track stiffness (paper Sections 2.2.2 and 2.2.3, eqs 44-56)."""

from __future__ import annotations

import functools

import numpy as np

from .moving import Solution, one_blas_thread
from .parameters import Track
from .rail import check_beam

DEFAULT_SLEEPERS = 100
"""Sleepers kept in the static solution (eq 51); 50 and 200 agree to 1e-9 relative."""


def static_green(track: Track, beam: str, distance):
    """Static Green's function of the free infinite rail, m/N (eq 50).

    Upsilon(x) = |x|^3 / (12 EI) - |x| / (2 kAG); the shear term is absent for
    the Euler-Bernoulli beam. Defined up to a rigid-body motion a + b x.
    """
    x = np.abs(np.asarray(distance, dtype=float))
    out = x**3 / (12 * track.bending_stiffness)
    if check_beam(beam) == "timoshenko":
        out = out - x / (2 * track.shear_stiffness)
    return out


def static_deflection(track: Track, load: float = 1.0, position: float = 0.0, *,
                      beam: str = "timoshenko", sleepers: int = DEFAULT_SLEEPERS, at=None):
    """Static rail deflection under a point load on the discretely supported rail, m.

    Eqs (46)-(52): the supports are replaced by forces K w(x_i), K = k_p k_b /
    (k_p + k_b), and the deflection is superposed from the free-beam Green's
    function (eq 50), and eq (51) is solved for the deflections at the sleepers.

    Parameters
    ----------
    load : float
        Static load F, N (downward positive).
    position : float
        Load position x_F, m; sleepers are at x = i l_s, i = -sleepers/2..sleepers/2.
    sleepers : int
        Number of sleepers N_s (even).
    at : array_like, optional
        Where to return the deflection (m); default the load position.
    """
    ls = track.sleeper_spacing
    half = sleepers // 2
    xs = np.arange(-half, half + 1) * ls
    k = track.support_static_stiffness
    n = xs.size
    mat = np.eye(n) + k * static_green(track, beam, xs[:, None] - xs[None, :])
    rhs = load * static_green(track, beam, xs - position)
    with one_blas_thread():
        w = np.linalg.solve(mat, rhs)
    x = np.atleast_1d(position if at is None else np.asarray(at, dtype=float))
    out = (load * static_green(track, beam, x - position)
           - k * static_green(track, beam, x[:, None] - xs[None, :]) @ w)
    return out[0] if at is None or np.ndim(at) == 0 else out


def static_stiffness(track: Track, position: float = 0.0, *, beam: str = "timoshenko",
                     sleepers: int = DEFAULT_SLEEPERS) -> float:
    """Static track stiffness F / w(x_F), N/m (eqs 44-52).

    ``position`` 0 is above a sleeper, l_s/2 at midspan (the minimum, k_st,min of eq 56).
    """
    return 1.0 / static_deflection(track, 1.0, position, beam=beam, sleepers=sleepers)


@functools.lru_cache(maxsize=256)
def midspan_static_stiffness(track: Track, beam: str = "timoshenko") -> float:
    """k_st,min of eq (56): the static stiffness at midspan [N/m], cached per track."""
    return static_stiffness(track, track.sleeper_spacing / 2, beam=beam)


def dynamic_stiffness(solution: Solution, samples: int | None = None):
    """Dynamic track stiffness over one sleeper-passing period (eqs 53-55), N/m.

    Returns ``(time, k_dyn1, k_dyn2)``: k_dyn1 = Q / w_b(vt, t) (eq 54) and
    k_dyn2 = F_c(t) / w_b(vt, t) (eq 55), sampled at ``samples`` instants of one
    period (default 16 (2 N_t + 1), enough to resolve every harmonic), by inverse FFT.
    Error estimate: :func:`trackdeg.accuracy.output_errors`.
    """
    if solution.speed == 0:
        raise ValueError("speed = 0: the dynamic stiffness needs a moving load (speed > 0 m/s)")
    t, force, u = solution.sample_period(samples)
    return t, solution.wheel.wheel_load / u, force / u


def dynamic_stiffness_variation(solution: Solution, samples: int | None = None):
    """(max - min) of k_dyn1 and k_dyn2 over a period, in % of k_st at midspan (eq 56)."""
    _, k1, k2 = dynamic_stiffness(solution, samples)
    k_min = midspan_static_stiffness(solution.track, solution.beam)
    return float(100 * np.ptp(k1) / k_min), float(100 * np.ptp(k2) / k_min)
