"""Time integration of the wheel running over the finite track (:func:`integrate`).

Newmark average acceleration (gamma = 1/2, beta = 1/4: unconditionally stable,
no numerical damping, and an exact discrete energy balance). The track's
effective matrix K + (2/dt) C + (4/dt^2) M does not change in time and is
factorised once (banded Cholesky, the DOFs ordered along the track). The wheel is not part of it: at each step the
track displacement is u = u_R + F g, with K_eff u_R = R (the history terms) and
K_eff g = N(x) (the consistent load vector at the contact point x = x0 + v t),
so the rail deflection under the wheel is w_c = N.u_R + F N.g and the wheel's
own Newmark update gives w_w = w_pred + (dt^2/4)(Q - F)/m_w. The contact law
F = f(w_w - w_c - r(x)) is then one scalar equation: linear in F for the
linearised spring, solved by Newton for the Hertz law (unique root, F >= 0).

Signs: displacement and force positive downward; the wheel presses the rail
with F > 0. Energies per sleeper are time integrals of the midpoint velocities
(v_n + v_n+1)/2, for which the discrete energy balance is exact:
work of the load = pad + ballast + end-zone dissipation + change of stored energy.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp

from ..parameters import Wheel
from .contact import contact_force, hanging_step, hertz_coefficient
from .model import Mesh

__all__ = ["integrate"]

_pbtrs = sla.get_lapack_funcs("pbtrs", dtype=float)


def _track_order(mesh: Mesh) -> np.ndarray:
    """DOF permutation along the track (w, theta of each node, then its sleeper): band width 4."""
    n_rail = mesh.n_rail_dofs
    key = np.concatenate([np.arange(n_rail) // 2 + 0.1 * (np.arange(n_rail) % 2),
                          mesh.sleeper_node + 0.5])
    return np.argsort(key, kind="stable")


def _cholesky_banded(matrix):
    """Cholesky factor (LAPACK upper band storage) of a banded SPD sparse matrix."""
    pm = matrix.tocoo()
    width = int(np.max(np.abs(pm.row - pm.col)))
    band = np.zeros((width + 1, pm.shape[0]))
    upper = pm.row <= pm.col
    band[width + pm.row[upper] - pm.col[upper], pm.col[upper]] = pm.data[upper]
    return sla.cholesky_banded(band)


def _back_substitute(factor, rhs):
    x, info = _pbtrs(factor, rhs)
    if info:
        raise np.linalg.LinAlgError(f"banded back-substitution failed (info {info})")
    return x


def integrate(mesh: Mesh, wheel: Wheel, contact: str, x, r, dt, window, steps_per_bay, hanging, gaps,
              contact_path):
    """Integrate the wheel's run over ``mesh`` (Newmark average acceleration), from static equilibrium.

    Parameters
    ----------
    mesh : Mesh
        The finite track (:func:`trackdeg.transient.build_mesh`).
    wheel : Wheel
    contact : {"linear", "hertz"}
    x, r : ndarray
        Wheel position and irregularity under the wheel at every step, m.
    dt : float
        Time step, s.
    window : slice
        Steps of the measured window.
    steps_per_bay : int
        Steps per sleeper period.
    hanging : ndarray of int
        Indices (in ``mesh``'s sleepers) of the hanging sleepers.
    gaps : ndarray
        Their gaps, m.
    contact_path : {"spread", "point"}
        How the contact force enters the rail (:meth:`Mesh.load_vectors`).

    Returns
    -------
    tuple
        Contact force, rail deflection and wheel displacement histories; ballast
        energy per unit damping and pad dissipation per sleeper; the window; the
        window's ballast and pad values per period and its two halves; work,
        pad, ballast and absorber dissipation and stored-energy change (J), in
        the order of the fields of
        :class:`trackdeg.transient.TransientSolution`.
    """
    order = _track_order(mesh)
    pos = np.empty_like(order)
    pos[order] = np.arange(order.size)

    def permuted(a):
        return a.tocsr()[order][:, order].tocsr()

    k, m, c, absorber = (permuted(a) for a in (mesh.stiffness, mesh.mass, mesh.damping, mesh.absorber))
    factor = _cholesky_banded(k + (2 / dt) * c + (4 / dt**2) * m)
    history = sp.hstack([m, c]).tocsr()
    zone = np.unique(absorber.nonzero()[0])  # the end zones' DOFs
    absorber_zone = absorber[zone][:, zone].tocsr()
    stack = np.empty(2 * k.shape[0])
    q, mw, kh = wheel.wheel_load, wheel.wheel_mass, wheel.contact_stiffness
    ch = hertz_coefficient(wheel)
    ndof = k.shape[0]
    s_dofs, r_dofs = pos[mesh.sleeper_dofs], pos[mesh.rail_dofs_at_sleepers]
    cb, cp = mesh.track.ballast_damping, mesh.track.pad_damping
    first_dof, nvecs, local = mesh.load_vectors(x, contact_path)
    width = nvecs.shape[1]
    # K_eff^-1 columns of every rail DOF on the wheel's path, computed at once
    path = np.arange(first_dof.min(), first_dof.max() + width)
    unit = np.zeros((ndof, path.size), order="F")
    unit[pos[path], np.arange(path.size)] = 1.0
    columns = np.ascontiguousarray(_back_substitute(factor, unit).T)
    starts = first_dof - path[0]
    dofs = pos[first_dof[:, None] + np.arange(width)]
    # hanging sleepers: their ballast force P (upward on the sleeper) is a second contact
    hd = s_dofs[hanging]
    kb_h = mesh.ballast_stiffness[hanging]
    unit = np.zeros((ndof, hd.size), order="F")
    unit[hd, np.arange(hd.size)] = 1.0
    h_cols = _back_substitute(factor, unit) if hd.size else np.zeros((ndof, 0))
    h_ss = h_cols[hd]
    p_h = np.zeros(hd.size)
    weight = np.ones(s_dofs.size)
    spring0 = 0.0

    # static equilibrium at the start
    d0, nvec = dofs[0], nvecs[0]
    f0 = np.zeros(ndof)
    f0[d0] = q * nvec
    if hd.size:  # static start: hanging sleepers stay hanging if the static sleeper deflection allows
        u, p_h = _static_hanging(k, f0, hd, kb_h, gaps)
        spring0 = 0.5 * float(kb_h @ np.maximum(u[hd] - gaps, 0) ** 2)
    else:
        u = _back_substitute(_cholesky_banded(k), f0)
    vel, acc = np.zeros(ndof), np.zeros(ndof)
    delta0 = q / kh if contact == "linear" else (q / ch) ** (2 / 3)
    ww = nvec @ u[d0] + local[0] * q + delta0 + r[0]
    vw = aw = 0.0
    force = q
    stored0 = 0.5 * u @ (k @ u)

    n = x.size
    hist = np.empty((3, n))
    hist[:, 0] = force, nvec @ u[d0] + local[0] * q, ww
    e_ballast = np.zeros(s_dofs.size)
    e_pad = np.zeros(s_dofs.size)
    e_win_b, e_win_p = np.zeros(n), np.zeros(n)
    work = absorbed = work_h = 0.0
    c1, c2, c3 = 4 / dt**2, 4 / dt, 2 / dt
    hw = dt**2 / (4 * mw)
    for i in range(1, n):
        d1, nvec_new = dofs[i], nvecs[i]
        nd = u.size
        np.multiply(u, c1, out=stack[:nd])
        stack[:nd] += c2 * vel
        stack[:nd] += acc
        np.multiply(u, c3, out=stack[nd:])
        stack[nd:] += vel
        u_r = _back_substitute(factor, history @ stack)
        g = nvec_new @ columns[starts[i]:starts[i] + width]  # a view: consecutive path DOFs
        w_pred = ww + dt * vw + dt**2 / 4 * aw
        a_coef = w_pred + hw * q - nvec_new @ u_r[d1] - r[i]
        b_coef = hw + nvec_new @ g[d1] + local[i]
        if hd.size:
            force_new, p_new = hanging_step(contact, a_coef, b_coef, kh, ch, nvec_new @ h_cols[d1], u_r[hd],
                                             g[hd], h_ss, u[hd], vel[hd], kb_h, cb, gaps, c3, p_h)
            u_new = u_r + force_new * g - h_cols @ p_new
        else:
            force_new = contact_force(contact, a_coef, b_coef, kh, ch)
            u_new = u_r + force_new * g
        du = u_new - u
        v_mid = du / dt  # (v_n + v_n+1) / 2 of the average-acceleration scheme
        vel_new = 2 * v_mid - vel
        acc_new = c3 * (vel_new - vel) - acc
        aw_new = (q - force_new) / mw
        ww, vw, aw = w_pred + dt**2 / 4 * aw_new, vw + dt / 2 * (aw + aw_new), aw_new
        # energies with midpoint velocities (exact discrete balance)
        vs = v_mid[s_dofs]
        if hd.size:
            weight[hanging] = 0.5 * ((p_h > 0).astype(float) + (p_new > 0))
            work_h += -0.5 * (p_h + p_new) @ (u_new[hd] - u[hd])
            p_h = p_new
        db = dt * weight * vs * vs
        e_ballast += db
        dp = (dt * cp) * (v_mid[r_dofs] - vs) ** 2
        e_pad += dp
        e_win_b[i], e_win_p[i] = db.sum(), dp.sum()
        vz = v_mid[zone]
        absorbed += dt * vz @ (absorber_zone @ vz)
        work += 0.5 * (force * (nvec @ du[d0]) + force_new * (nvec_new @ du[d1]))
        u, vel, acc, force, d0, nvec = u_new, vel_new, acc_new, force_new, d1, nvec_new
        hist[:, i] = force, nvec @ u[d1] + local[i] * force, ww

    stored = 0.5 * u @ (k @ u) + 0.5 * vel @ (m @ vel) - stored0
    if hd.size:  # the hanging ballast is part of the track: its spring energy is stored energy
        spring = 0.5 * float(kb_h @ np.maximum(u[hd] - gaps, 0) ** 2)
        stored += spring - spring0
    w0 = window.start + 1
    periods = (n - w0) / steps_per_bay
    half = w0 + (n - w0) // 2
    halves = (2 * e_win_b[w0:half].sum() / periods, 2 * e_win_b[half:].sum() / periods)
    return (hist[0], hist[1], hist[2], e_ballast, e_pad, window,
            float(e_win_b[w0:].sum() / periods), float(e_win_p[w0:].sum() / periods), halves,
            float(work), float(e_pad.sum()), float(cb * e_ballast.sum()), float(absorbed), float(stored))


def _static_hanging(k, f0, hd, kb_h, gaps, iterations=50):
    """Static equilibrium with hanging sleepers (ballast engaged only beyond the gap)."""
    engaged = np.zeros(hd.size, bool)
    for _ in range(iterations):
        kk = k.tolil(copy=True)
        f = f0.copy()
        for j, d in enumerate(hd):
            if engaged[j]:
                kk[d, d] += kb_h[j]
                f[d] += kb_h[j] * gaps[j]
        u = _back_substitute(_cholesky_banded(kk.tocsr()), f)
        new = u[hd] > gaps
        if np.array_equal(new, engaged):
            return u, np.where(engaged, kb_h * (u[hd] - gaps), 0.0)
        engaged = new
    raise RuntimeError("static equilibrium with hanging sleepers did not settle")
