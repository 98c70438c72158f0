"""Finite-element model of a finite, discretely supported rail (time domain).

The rail is a chain of two-node beam elements (w, theta per node; displacement
positive downward, theta = dw/dx for the Euler beam). The Timoshenko element
uses the interdependent interpolation (the static solution of the Timoshenko
beam, Reddy 1997), whose shear strain is constant over the element and which
is therefore free of shear locking; with phi = 12 EI / (kAG h^2) = 0 it is the
Hermite cubic Euler-Bernoulli element. Mass matrices are consistent (the same
shape functions, rho A for w and rho I for theta), and a point force at x is
distributed by the same shape functions, so that a load crossing a node moves
continuously (no node-crossing jump in the work done).

Each sleeper sits under a rail node: railpad (k_p, c_p) between rail and rigid
sleeper (M_s), ballast (k_b, c_b) from sleeper to ground, as in the frequency-
domain model. The rail ends carry damped end zones: mass-proportional damping
alpha(x) M rising quadratically over ``end_zone`` bays to ``absorber_damping``.

References
----------
Reddy, J.N. (1997), On locking-free shear deformable beam finite elements,
Comput. Methods Appl. Mech. Eng. 149, 113-132.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..parameters import Track
from ..rail import check_beam

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(5)


def _phi(track: Track, beam: str, length: float) -> float:
    return 12 * track.bending_stiffness / (track.shear_stiffness * length**2) if beam == "timoshenko" else 0.0


def shape_functions(track: Track, beam: str, length: float, xi):
    """Shape functions of deflection and rotation and their x-derivatives.

    Parameters
    ----------
    xi : array_like
        Local coordinate x / h in [0, 1].

    Returns
    -------
    nw, nt, dnw, dnt : ndarray, shape (..., 4)
        N_w (1, m/rad), N_theta (1/m, 1) against the element DOFs
        (w1, theta1, w2, theta2), and their derivatives d/dx.
    """
    p = _phi(track, check_beam(beam), length)
    h = length
    s = np.asarray(xi, dtype=float)[..., None]
    c = 1 / (1 + p)
    s2, s3 = s**2, s**3
    nw = c * np.concatenate([2 * s3 - 3 * s2 - p * s + 1 + p,
                             h * (s3 - (2 + p / 2) * s2 + (1 + p / 2) * s),
                             -(2 * s3 - 3 * s2 - p * s),
                             h * (s3 - (1 - p / 2) * s2 - (p / 2) * s)], axis=-1)
    dnw = c / h * np.concatenate([6 * s2 - 6 * s - p,
                                  h * (3 * s2 - (4 + p) * s + 1 + p / 2),
                                  -(6 * s2 - 6 * s - p),
                                  h * (3 * s2 - (2 - p) * s - p / 2)], axis=-1)
    nt = c * np.concatenate([6 / h * (s2 - s), 3 * s2 - (4 + p) * s + 1 + p,
                             -6 / h * (s2 - s), 3 * s2 - (2 - p) * s], axis=-1)
    dnt = c / h * np.concatenate([6 / h * (2 * s - 1), 6 * s - (4 + p),
                                  -6 / h * (2 * s - 1), 6 * s - (2 - p)], axis=-1)
    return nw, nt, dnw, dnt


def element_matrices(track: Track, beam: str, length: float):
    """Stiffness (N/m...) and consistent mass (kg...) of one rail element, 4 x 4.

    K = int EI N_theta'^T N_theta' + kAG (N_w' - N_theta)^T (N_w' - N_theta) dx
    (the shear term only for the Timoshenko beam); M = int rho A N_w^T N_w
    + rho I N_theta^T N_theta dx (rotary inertia only for the Timoshenko beam,
    as in :func:`trackdeg.rail.beam_operator`). Gauss quadrature, exact here.
    """
    beam = check_beam(beam)
    xi = (_GAUSS_X + 1) / 2
    wq = _GAUSS_W / 2 * length
    nw, nt, dnw, dnt = shape_functions(track, beam, length, xi)
    k = track.bending_stiffness * np.einsum("q,qi,qj->ij", wq, dnt, dnt)
    m = track.mass_per_length * np.einsum("q,qi,qj->ij", wq, nw, nw)
    if beam == "timoshenko":
        gamma = dnw - nt
        k = k + track.shear_stiffness * np.einsum("q,qi,qj->ij", wq, gamma, gamma)
        m = m + track.rotary_inertia * np.einsum("q,qi,qj->ij", wq, nt, nt)
    return k, m


@dataclass(frozen=True)
class BallastTransition:
    """Ballast stiffness changing along the track, N/m at position x (m).

    ``before`` for x < position, ``after`` beyond position + ramp_length, linear
    in between (``ramp_length`` 0 is a sharp transition).
    """

    before: float
    after: float
    position: float = 0.0
    ramp_length: float = 0.0

    def __post_init__(self):
        for name in ("before", "after"):
            v = getattr(self, name)
            if not (math.isfinite(v) and v > 0):
                raise ValueError(f"{name} = {v!r} N/m is out of range: ballast stiffness must be > 0 N/m")
        if not (math.isfinite(self.ramp_length) and self.ramp_length >= 0):
            raise ValueError(f"ramp_length = {self.ramp_length!r} m must be >= 0 m")
        if not math.isfinite(self.position):
            raise ValueError(f"position = {self.position!r} m must be finite")

    def __call__(self, x):
        x = np.asarray(x, dtype=float)
        if self.ramp_length == 0:
            share = (x >= self.position).astype(float)
        else:
            share = np.clip((x - self.position) / self.ramp_length, 0.0, 1.0)
        return self.before + (self.after - self.before) * share


@dataclass(frozen=True)
class HangingSleeper:
    """A sleeper hanging a ``gap`` (m) above its ballast: the ballast acts only once closed.

    The ballast force on the sleeper nearest ``position`` (m) is
    max(0, k_b (w_s - gap) + c_b dw_s/dt) while w_s > gap, and zero otherwise.
    """

    position: float
    gap: float

    def __post_init__(self):
        if not math.isfinite(self.position):
            raise ValueError(f"position = {self.position!r} m must be finite")
        if not (math.isfinite(self.gap) and self.gap >= 0):
            raise ValueError(f"gap = {self.gap!r} m is out of range: it must be >= 0 m")


@dataclass(frozen=True)
class Mesh:
    """Assembled track: matrices over rail DOFs (2 per node) then sleeper DOFs.

    Attributes
    ----------
    node_x : ndarray
        Rail node positions, m.
    sleeper_x : ndarray
        Sleeper positions, m (x = i l_s).
    sleeper_node : ndarray of int
        Rail node above each sleeper.
    ballast_stiffness : ndarray
        k_b of each sleeper, N/m.
    stiffness, mass, damping, absorber : scipy.sparse.csc_matrix
        K, M, C (pads, ballast and end zones) and the end-zone part of C alone.
    element_length : float
        h, m.
    """

    track: Track
    beam: str
    node_x: np.ndarray
    sleeper_x: np.ndarray
    sleeper_node: np.ndarray
    ballast_stiffness: np.ndarray
    stiffness: sp.csc_matrix
    mass: sp.csc_matrix
    damping: sp.csc_matrix
    absorber: sp.csc_matrix
    element_length: float

    @property
    def n_rail_dofs(self) -> int:
        return 2 * self.node_x.size

    @property
    def sleeper_dofs(self) -> np.ndarray:
        return self.n_rail_dofs + np.arange(self.sleeper_x.size)

    @property
    def rail_dofs_at_sleepers(self) -> np.ndarray:
        return 2 * self.sleeper_node

    def load_vectors(self, x):
        """Consistent load vectors of a unit force at positions ``x`` (m).

        Returns
        -------
        first_dof : ndarray of int
            First of the four DOFs (w1, theta1, w2, theta2) of the element holding each x.
        values : ndarray, shape (n, 4)
            N_w at x: the load vector, and the interpolation of the rail deflection there.
        local_flexibility : ndarray
            Deflection under a unit force at x of the element clamped at its nodes,
            m/N (:func:`clamped_flexibility`).
        """
        h = self.element_length
        x = np.asarray(x, dtype=float)
        e = np.clip(np.floor((x - self.node_x[0]) / h).astype(int), 0, self.node_x.size - 2)
        xi = (x - self.node_x[e]) / h
        nw = shape_functions(self.track, self.beam, h, xi)[0]
        return 2 * e, nw, clamped_flexibility(self.track, self.beam, h, xi)


def clamped_flexibility(track: Track, beam: str, length: float, xi):
    """Deflection under a unit point force at x = xi h of a beam element clamped at both ends, m/N.

    The element's shape functions are the exact static solutions without an
    interior load, so the nodal displacements of a consistent point load are
    exact in statics but the deflection under the load lacks the element's own
    clamped response. Splitting the element at the load into two exact
    elements of lengths a = xi h and b = h - a, the inner node's stiffness is
    K_a,22 + K_b,11 and its deflection under the unit force is this
    flexibility. For the Timoshenko beam it restores the shear kink under the
    load, which the element cannot carry and whose absence makes the contact
    flexibility oscillate as the wheel crosses nodes (node-crossing noise).
    Euler-Bernoulli: a^3 b^3 / (3 EI h^3).
    """
    xi = np.clip(np.asarray(xi, dtype=float), 0.0, 1.0)
    a, b = xi * length, (1 - xi) * length
    ei = track.bending_stiffness
    inner = (a > 1e-9 * length) & (b > 1e-9 * length)
    a, b = np.where(inner, a, length / 2), np.where(inner, b, length / 2)
    if check_beam(beam) == "euler":
        out = a**3 * b**3 / (3 * ei * length**3)
    else:
        def block(s, sign):
            p = 12 * ei / (track.shear_stiffness * s**2)
            c = ei / (s**3 * (1 + p))
            return 12 * c, sign * 6 * s * c, (4 + p) * s**2 * c
        k11a, k12a, k22a = block(a, -1)
        k11b, k12b, k22b = block(b, 1)
        k11, k12, k22 = k11a + k11b, k12a + k12b, k22a + k22b
        out = k22 / (k11 * k22 - k12**2)
    return np.where(inner, out, 0.0)


def build_mesh(track: Track, beam: str, first_sleeper: int, sleepers: int, elements_per_bay: int,
               end_zone: int, absorber_damping: float, ballast_stiffness=None, unsupported=()) -> Mesh:
    """Assemble the rail over sleepers ``first_sleeper`` .. ``first_sleeper + sleepers - 1``.

    Parameters
    ----------
    track : Track
    beam : {"timoshenko", "euler"}
    first_sleeper, sleepers : int
        Index of the first sleeper (at x = first_sleeper l_s) and their number.
    elements_per_bay : int
        Rail elements between two sleepers.
    end_zone : int
        Bays at each end with mass-proportional damping rising to ``absorber_damping``.
    absorber_damping : float
        Peak end-zone damping alpha, 1/s (C += alpha(x) M over the rail).
    ballast_stiffness : callable or None
        k_b(x) in N/m at the sleeper positions; None keeps ``track.ballast_stiffness``.
    unsupported : sequence of int
        Sleepers (0-based in this mesh) whose ballast is left out of K and C
        (hanging sleepers: the solver adds their ballast as a contact force).
    """
    beam = check_beam(beam)
    ls = track.sleeper_spacing
    h = ls / elements_per_bay
    n_el = (sleepers - 1) * elements_per_bay
    node_x = first_sleeper * ls + h * np.arange(n_el + 1)
    sleeper_x = ls * (first_sleeper + np.arange(sleepers))
    sleeper_node = elements_per_bay * np.arange(sleepers)
    n_rail = 2 * node_x.size
    ndof = n_rail + sleepers

    ke, me = element_matrices(track, beam, h)
    dofs = 2 * np.arange(n_el)[:, None] + np.arange(4)
    rows = np.repeat(dofs, 4, axis=1).ravel()
    cols = np.tile(dofs, (1, 4)).ravel()
    shape = (ndof, ndof)
    stiffness = sp.coo_matrix((np.tile(ke.ravel(), n_el), (rows, cols)), shape=shape)
    mass = sp.coo_matrix((np.tile(me.ravel(), n_el), (rows, cols)), shape=shape)

    # end zones: alpha(x) = alpha_max (distance into the zone / zone length)^2
    mid = node_x[:-1] + h / 2
    zone = end_zone * ls
    depth = np.maximum(np.maximum(node_x[0] + zone - mid, mid - (node_x[-1] - zone)), 0.0)
    alpha = absorber_damping * (depth / zone) ** 2 if zone > 0 else np.zeros(n_el)
    absorber = sp.coo_matrix((np.outer(alpha, me.ravel()).ravel(), (rows, cols)), shape=shape)

    kb = np.full(sleepers, track.ballast_stiffness) if ballast_stiffness is None \
        else np.asarray(ballast_stiffness(sleeper_x), dtype=float) * np.ones(sleepers)
    if not np.all(np.isfinite(kb) & (kb > 0)):
        raise ValueError("ballast_stiffness(x) must be finite and > 0 N/m at every sleeper")
    r, s = 2 * sleeper_node, n_rail + np.arange(sleepers)
    kp, cp = track.pad_stiffness, track.pad_damping
    cb = track.ballast_damping

    def support(pad, ballast):
        i = np.concatenate([r, s, r, s])
        j = np.concatenate([r, s, s, r])
        v = np.concatenate([np.full(sleepers, pad), pad + ballast, np.full(2 * sleepers, -pad)])
        return sp.coo_matrix((v, (i, j)), shape=shape)

    on = np.ones(sleepers)
    on[np.asarray(unsupported, dtype=int)] = 0.0
    stiffness = (stiffness + support(kp, kb * on)).tocsc()
    absorber = absorber.tocsc()
    damping = (support(cp, cb * on) + absorber).tocsc()
    mass = (mass + sp.coo_matrix((np.full(sleepers, track.sleeper_mass), (s, s)), shape=shape)).tocsc()
    return Mesh(track, beam, node_x, sleeper_x, sleeper_node, kb, stiffness, mass, damping,
                absorber, h)
