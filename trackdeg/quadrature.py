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

from . import kernels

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


def xi_grid(sleeper_spacing: float, zones: int, panels_per_zone: int, tail_panels: int, breakpoints=None):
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
    breakpoints : ndarray, optional
        Further panel edges in (0, xi_max) [rad/m], e.g. :func:`rail_poles`.

    Returns
    -------
    xi, kronrod, gauss : ndarray (read-only)
    """
    if breakpoints is None or len(breakpoints) == 0:
        return _uniform_grid(sleeper_spacing, zones, panels_per_zone, tail_panels)
    xi_max = zones * 2 * np.pi / sleeper_spacing
    edges, breakpoints = _edges(xi_max, zones * panels_per_zone), np.asarray(breakpoints, dtype=float)
    tail = _uniform_grid(sleeper_spacing, zones, 1, tail_panels, head=False)
    room = (edges.size + breakpoints.size - 1) * KRONROD_NODES.size
    out = np.empty((3, room + tail[0].size))
    count = kernels.panel_nodes(edges, breakpoints, 1e-3 * xi_max / (zones * panels_per_zone),
                                KRONROD_NODES, KRONROD_WEIGHTS, GAUSS_WEIGHTS, *out)
    for row, t in zip(out, tail):
        row[count:count + t.size] = t
    return tuple(out[:, :count + tail[0].size])


@functools.lru_cache(maxsize=64)
def _edges(xi_max, panels):
    return np.linspace(0.0, xi_max, panels + 1)


@functools.lru_cache(maxsize=64)
def _uniform_grid(sleeper_spacing, zones, panels_per_zone, tail_panels, head=True):
    xi_max = zones * 2 * np.pi / sleeper_spacing
    xi, wk, wg = _panels(np.linspace(0.0, xi_max, zones * panels_per_zone + 1 if head else 1))
    t, tk, tg = _panels(np.linspace(0.0, 1.0, tail_panels + 1))
    jac = xi_max / t**2
    xi = np.concatenate([xi, xi_max / t])
    wk = np.concatenate([wk, tk * jac])
    wg = np.concatenate([wg, tg * jac])
    for arr in (xi, wk, wg):
        arr.flags.writeable = False
    return xi, wk, wg


def rail_poles(track, beam: str, speed: float, zones: int):
    """Real poles xi in (0, zones 2 pi / l_s) of the a_p = 1/Lambda(2 pi p / l_s - xi, v xi), rad/m.

    There the free rail's bending wave (eqs 25-26) is in resonance with the
    moving load's harmonic p; the supported track has a lightly damped
    resonance next to each, which panels ending at the poles resolve. For
    p = 0..zones the condition Lambda = 0 is a quartic in xi (see
    :func:`trackdeg.rail.operator_coefficients` with u = (2 pi p / l_s - xi)^2,
    omega = v xi) with two real roots xi = 2 pi p / l_s -+ k(v xi), k the free
    bending wavenumber: found by Newton's method from the Euler-Bernoulli
    roots, for all p at once; p = 0 has the one root xi = v sqrt(rho A / EI) (Euler).
    """
    if speed == 0:
        return np.empty(0)
    z = 2 * np.pi / track.sleeper_spacing
    v2 = speed * speed
    ei, rho_a = track.bending_stiffness, track.mass_per_length
    if beam == "euler":
        c2, beta, gamma, delta = ei, 0.0, 0.0, rho_a * v2
    else:
        kag, rho_i = track.shear_stiffness, track.rotary_inertia
        c2, beta = kag * ei, (kag * rho_i + rho_a * ei) * v2
        gamma, delta = rho_a * rho_i * v2 * v2, rho_a * kag * v2
    # Lambda = 0 with u = (p z - xi)^2 is A4 xi^4 + A3 xi^3 + A2 xi^2 + A1 xi + A0 = 0;
    # Euler: p z - xi = -+ c sqrt(xi); snapped to 1e-9 of a zone: a speed that differs
    # in the last bit (km/h or m/s) gives the same panels
    out = np.empty(2 * zones + 1)
    count = kernels.rail_pole_roots(z, zones, c2, beta, gamma, delta, (rho_a * v2 / ei) ** 0.25, out)
    return np.sort(out[:count])
