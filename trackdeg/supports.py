"""The discrete support: railpad, rigid sleeper, ballast (Kelvin-Voigt each)."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .parameters import Track


def _parts(track: Track, omega):
    w = np.asarray(omega)
    pad = track.pad_stiffness + 1j * w * track.pad_damping
    ballast = track.ballast_stiffness + 1j * w * track.ballast_damping
    sleeper = -(w**2) * track.sleeper_mass
    return pad, ballast, sleeper


def support_stiffness(track: Track, omega: ArrayLike) -> complex | np.ndarray:
    """Dynamic stiffness of one support seen by the rail, N/m (eq 22, eq A.7).

    G(omega) = (k_p + j omega c_p)(-omega^2 M_s + j omega c_b + k_b)
               / (-omega^2 M_s + j omega (c_p + c_b) + k_p + k_b).

    Parameters
    ----------
    track : Track
        The track (pad, sleeper and ballast parameters).
    omega : float or array_like
        Angular frequency omega [rad s-1].

    Returns
    -------
    complex or numpy.ndarray
        G(omega) [N m-1], the shape of ``omega``.

    References
    ----------
    Sadri & Steenbergen (2018), eq (22) and Appendix A, eq (A.7).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    pad, ballast, sleeper = _parts(track, omega)
    return pad * (sleeper + ballast) / (sleeper + pad + ballast)


def sleeper_transfer(track: Track, omega: ArrayLike) -> complex | np.ndarray:
    """Sleeper displacement per rail displacement at the support, 1 (eq 19).

    Parameters
    ----------
    track : Track
        The track (pad, sleeper and ballast parameters).
    omega : float or array_like
        Angular frequency omega [rad s-1].

    Returns
    -------
    complex or numpy.ndarray
        H_s(omega) = (k_p + j omega c_p) / (-omega^2 M_s + j omega (c_p + c_b) + k_p + k_b) [1],
        the shape of ``omega``.

    References
    ----------
    Sadri & Steenbergen (2018), eq (19).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    pad, ballast, sleeper = _parts(track, omega)
    return pad / (sleeper + pad + ballast)
