"""Gauss-Kronrod quadrature over xi = omega / v for the moving-load solver (eq 34).

The frequency integral of eq (34) is taken over xi = omega/v >= 0 (rad/m) and
folded by reality. The range [0, xi_max] is split into equal Gauss-Kronrod
(7/15) panels; the rest, xi > xi_max, is mapped to t = xi_max / xi in (0, 1].
Every node carries its Kronrod weight and the weight of the embedded 7-point
Gauss rule, whose difference from the Kronrod result is the quadrature error
estimate.
"""

from __future__ import annotations

import functools

import numpy as np

# Gauss-Kronrod 7/15 nodes and weights on [-1, 1] (QUADPACK qk15).
_XK = np.array([0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                0.207784955007898467600689403773245, 0.0])
_WK = np.array([0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                0.204432940075298892414161999234649, 0.209482141084727828012999174891714])
_WG = np.array([0.0, 0.129484966168869693270611432679082, 0.0, 0.279705391489276667901467771423780,
                0.0, 0.381830050505118944950369775488975, 0.0, 0.417959183673469387755102040816327])
KRONROD_NODES = np.concatenate([-_XK[:-1], _XK[::-1]])
KRONROD_WEIGHTS = np.concatenate([_WK[:-1], _WK[::-1]])
GAUSS_WEIGHTS = np.concatenate([_WG[:-1], _WG[::-1]])


def _panels(edges):
    """Kronrod nodes, Kronrod weights and Gauss weights on the panels between ``edges``."""
    half = np.diff(edges)[:, None] / 2
    mid = (edges[:-1] + edges[1:])[:, None] / 2
    return ((mid + half * KRONROD_NODES).ravel(), (half * KRONROD_WEIGHTS).ravel(),
            (half * GAUSS_WEIGHTS).ravel())


@functools.lru_cache(maxsize=64)
def xi_grid(sleeper_spacing: float, zones: int, panels_per_zone: int, tail_panels: int):
    """Nodes xi > 0 (rad/m) with their Kronrod and embedded Gauss weights (rad/m).

    Parameters
    ----------
    sleeper_spacing : float
        l_s [m]; a Brillouin zone is 2 pi / l_s [rad/m] wide.
    zones : int
        Zones panelled directly: xi_max = zones 2 pi / l_s [rad/m].
    panels_per_zone : int
        Equal panels per zone.
    tail_panels : int
        Panels over t = xi_max / xi in (0, 1], d(xi) = xi_max / t^2 dt.

    Returns
    -------
    xi, kronrod, gauss : ndarray (read-only)
    """
    xi_max = zones * 2 * np.pi / sleeper_spacing
    xi, wk, wg = _panels(np.linspace(0.0, xi_max, zones * panels_per_zone + 1))
    t, tk, tg = _panels(np.linspace(0.0, 1.0, tail_panels + 1))
    jac = xi_max / t**2
    xi = np.concatenate([xi, xi_max / t])
    wk = np.concatenate([wk, tk * jac])
    wg = np.concatenate([wg, tg * jac])
    for arr in (xi, wk, wg):
        arr.flags.writeable = False
    return xi, wk, wg
