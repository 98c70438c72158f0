"""Finite-element model of a finite, discretely supported rail (time domain).

The rail is a chain of two-node beam elements (w, theta per node; displacement
positive downward, theta = dw/dx for the Euler beam). The Timoshenko element
uses the interdependent interpolation (the static solution of the Timoshenko
beam, Reddy 1997), whose shear strain is constant over the element and which
is therefore free of shear locking; with phi = 12 EI / (kAG h^2) = 0 it is the
Hermite cubic Euler-Bernoulli element. Mass matrices are consistent (the same
shape functions, rho A for w and rho I for theta). The contact force enters
through the same shape functions, spread along the rail by a kernel that
moves it smoothly from node to node and shrinks to a point over each sleeper
(:func:`contact_kernel`); the rail deflection under the wheel is read with
the same weights, so the coupling is symmetric and the work done exact.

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

    def load_vectors(self, x, contact_path: str = "spread"):
        """Consistent load vectors of a unit contact force at positions ``x`` (m).

        Parameters
        ----------
        x : array_like
            Contact positions, m.
        contact_path : {"spread", "point"}
            How the force is spread along the rail around x (:func:`contact_kernel`);
            the load vector is int p(s - x) N_w(s) ds.

        Returns
        -------
        first_dof : ndarray of int
            First of the DOFs the load vectors act on (4 for a point force, else 8).
        values : ndarray, shape (n, 4) or (n, 8)
            The load vector, and the interpolation of the rail deflection under the
            contact (the same weights: the coupling is symmetric).
        local_flexibility : ndarray
            Deflection of the elements clamped at their nodes under a unit contact
            force, weighted with the same p, m/N (:func:`clamped_flexibility`,
            :func:`clamped_load_deflection`).
        """
        h, ls = self.element_length, self.track.sleeper_spacing
        x = np.asarray(x, dtype=float)
        pieces = contact_kernel(contact_path, h, np.abs(x - ls * np.rint(x / ls)))
        if not pieces:
            e = np.clip(np.floor((x - self.node_x[0]) / h).astype(int), 0, self.node_x.size - 2)
            xi = (x - self.node_x[e]) / h
            nw = shape_functions(self.track, self.beam, h, xi)[0]
            return 2 * e, nw, clamped_flexibility(self.track, self.beam, h, xi)
        e0 = np.clip(np.floor((x - h - self.node_x[0]) / h).astype(int), 0, self.node_x.size - 4)
        gx, gw = np.polynomial.legendre.leggauss(3)
        gx, gw = (gx + 1) / 2, gw / 2
        values = np.zeros((x.size, 8))
        local = np.zeros(x.size)
        for k in range(3):  # the (up to) three elements under [x - h, x + h]; clamped, they are independent
            origin = self.node_x[e0 + k]
            parts = [(a, np.clip(x + lo - origin, 0, h), np.clip(x + hi - origin, 0, h)) for a, lo, hi in pieces]
            for a, c, d in parts:
                nw = shape_functions(self.track, self.beam, h, (c[:, None] + (d - c)[:, None] * gx) / h)[0]
                values[:, 2 * k:2 * k + 4] += (a * (d - c))[:, None] * np.einsum("q,nqi->ni", gw, nw)
                for a2, c2, d2 in parts:
                    local += a * a2 * clamped_load_deflection(self.track, self.beam, h, c, d, c2, d2)
        return 2 * e0, values, local


CONTACT_PATHS = ("spread", "point")
"""How the moving contact force enters the rail (:func:`contact_kernel`)."""

SPREAD_WEIGHT = (math.sqrt(41) - 5) / 2
"""alpha of the spread contact, (1 + alpha) box(h) - alpha box(2h) (:func:`contact_kernel`)."""


def contact_kernel(contact_path: str, length: float, sleeper_distance):
    """Load density p(s) of a unit contact force at s = 0, as pieces (value 1/m, from m, to m).

    Parameters
    ----------
    contact_path : {"spread", "point"}
    length : float
        Element length h, m.
    sleeper_distance : ndarray
        Distance of each contact point from the nearest sleeper, m.

    Notes
    -----
    "point": no pieces, a point force (N_w at the contact point). Each node's
    share of it kinks as the wheel crosses the node. On the Timoshenko rail,
    whose deflection kinks under the load, every node crossing then sets waves
    going at the node-crossing frequency v/h and its harmonics that only the
    pads damp: the pad dissipation comes out tens of per cent high and does
    not converge with the element size (book, verification chapter).

    "spread": (1 + alpha) box(h) - alpha box(2h), box(b) uniform over a width
    b centred on the contact. Boxes of width h and 2h have no Fourier
    component at the node-crossing wavenumbers 2 pi m / h, so the mesh sees a
    load moving smoothly. Spreading blunts the rail's shear kink under the
    load, a first-order error in h of the contact flexibility, which is
    proportional to int int p(s) p(s') abs(s - s') ds ds' (1/3, 2/3 and 13/24 of h
    for box(h) with itself, box(2h) with itself and box(h) with box(2h));
    alpha = (sqrt 41 - 5)/2 makes it vanish. Within h of a sleeper the kernel
    shrinks in proportion to the distance (it never reaches over the
    sleeper), so that the wheel passes each sleeper as a point force: the
    pad and the sleeper see the velocity step of the shear kink unblunted.
    """
    c = str(contact_path).lower()
    if c not in CONTACT_PATHS:
        raise ValueError(f"contact_path = {contact_path!r} is not a contact path; valid: {list(CONTACT_PATHS)}")
    if c == "point":
        return []
    h, a = length, SPREAD_WEIGHT
    r = np.clip(np.asarray(sleeper_distance, dtype=float), 1e-3 * h, h)  # the kernel's reach
    side, middle = -a / (2 * r), (1 + a) / r - a / (2 * r)
    return [(side, -r, -r / 2), (middle, -r / 2, r / 2), (side, r / 2, r)]


def clamped_load_deflection(track: Track, beam: str, length: float, start, stop, start2, stop2):
    """int_[c2, d2] int_[c, d] G(x, y) dx dy of a beam element clamped at both ends, m^3/N.

    G is the element's static Green's function (deflection at y under a unit
    force at x, both ends clamped, 0 <= x, y <= h): the deflection integrated
    over [c2, d2] under a unit load per unit length on [c, d]. Weighted by a
    contact kernel it is the flexibility the contact has beyond the nodal
    interpolation (the bending and the shear kink within the element); over
    a vanishing interval it tends to :func:`clamped_flexibility`. Closed form
    from S' = -q, M' = -S, EI theta' = M, w' = theta + S/(kAG) (no shear term
    for the Euler beam), w = theta = 0 at both ends. Over the whole element:
    h^5/(720 EI) + h^3/(12 kAG).
    """
    h, ei = length, track.bending_stiffness
    c = np.clip(np.asarray(start, dtype=float), 0.0, h)
    d = np.clip(np.asarray(stop, dtype=float), c, h)
    e = np.clip(np.asarray(start2, dtype=float), 0.0, h)
    f = np.clip(np.asarray(stop2, dtype=float), e, h)
    shear = 1 / track.shear_stiffness if check_beam(beam) == "timoshenko" else 0.0

    def load(k, t):  # k-fold integral from 0 of the unit load on [c, d], at t
        return (np.maximum(t - c, 0.0) ** k - np.maximum(t - d, 0.0) ** k) / math.factorial(k)

    # theta(h) = 0 and w(h) = 0 for the end moment m0 and end shear force s0
    a11, a12, b1 = h / ei, -h**2 / (2 * ei), -load(3, h) / ei
    a21, a22, b2 = h**2 / (2 * ei), -h**3 / (6 * ei) + h * shear, -load(4, h) / ei + load(2, h) * shear
    det = a11 * a22 - a12 * a21
    m0 = (b1 * a22 - a12 * b2) / det
    s0 = (a11 * b2 - a21 * b1) / det
    return ((m0 * (f**3 - e**3) / 6 - s0 * (f**4 - e**4) / 24 + load(5, f) - load(5, e)) / ei
            + (s0 * (f**2 - e**2) / 2 - (load(3, f) - load(3, e))) * shear)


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
