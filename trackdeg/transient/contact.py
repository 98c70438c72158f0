"""Contact laws of one time step: the wheel on the rail, hanging sleepers on their ballast."""

from __future__ import annotations

import math

import numpy as np

from ..parameters import Wheel


def hertz_coefficient(wheel: Wheel) -> float:
    """C_H of F = C_H delta^(3/2), N/m^(3/2), with dF/d(delta) = k_H at F = Q.

    k_H = 1.5 C_H^(2/3) Q^(1/3), so C_H = (k_H / (1.5 Q^(1/3)))^(3/2).
    """
    return (wheel.contact_stiffness / (1.5 * wheel.wheel_load ** (1 / 3))) ** 1.5


def hanging_step(contact, a, b, kh, ch, c_vec, w_r, g_s, h_ss, w_old, v_old, kb_h, cb, gaps, c3, p0):
    """Contact force F and hanging-ballast forces P of one step.

    delta = a - b F + c.P; sleeper displacements w = w_r + F g_s - H_ss P;
    P = max(0, k_b (w - gap) + c_b v) where w > gap, else 0, v the Newmark
    velocity c3 (w - w_old) - v_old. P_j - phi_j(P) increases with P_j, so each
    P_j is found by a fixed-point iteration (which converges fast where the law
    is smooth: H_ss is small against 1/k_b and 1/(c3 c_b)) or, where the
    sleeper lands within the step and the law jumps, by bisection, sleeper by
    sleeper (Gauss-Seidel; their coupling is weaker still).
    """
    def state(p):
        f = contact_force(contact, a + c_vec @ p, b, kh, ch)
        w = w_r + f * g_s - h_ss @ p
        force = kb_h * (w - gaps) + cb * (c3 * (w - w_old) - v_old)
        return f, np.where(w > gaps, np.maximum(force, 0.0), 0.0)

    p = p0.copy()
    for _ in range(20):
        f, p_new = state(p)
        if np.max(np.abs(p_new - p)) <= 1e-11 * (abs(f) + np.max(np.abs(p_new)) + 1.0):
            return f, p_new
        p = p_new
    for _ in range(20):
        p_start = p.copy()
        for j in range(p.size):
            lo, hi = 0.0, 2 * max(state(np.where(np.arange(p.size) == j, 0.0, p))[1][j], 1.0)
            for _ in range(80):
                p[j] = 0.5 * (lo + hi)
                if p[j] - state(p)[1][j] > 0:
                    hi = p[j]
                else:
                    lo = p[j]
                if hi - lo <= 1e-12 * (hi + 1.0):
                    break
        if np.max(np.abs(p - p_start)) <= 1e-10 * (np.max(np.abs(p)) + 1.0):
            return contact_force(contact, a + c_vec @ p, b, kh, ch), p
    raise RuntimeError("hanging-sleeper contact iteration did not converge; reduce TransientNumerics.time_step")


def contact_force(contact, a, b, kh, ch):
    """Solve F = f(a - b F) for F (linear: f = k_H delta; Hertz: C_H max(delta, 0)^1.5)."""
    if contact == "linear":
        return kh * a / (1 + kh * b)
    if a <= 0:
        return 0.0
    # g(d) = d + b C_H d^1.5 - a = 0, increasing and convex in d >= 0: Newton from above converges
    d = min(a, (a / (b * ch)) ** (2 / 3))
    for _ in range(50):
        sq = math.sqrt(d)
        g = d + b * ch * d * sq - a
        step = g / (1 + 1.5 * b * ch * sq)
        d -= step
        if abs(step) <= 1e-14 * a:
            break
    return ch * max(d, 0.0) ** 1.5
