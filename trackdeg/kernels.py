"""Compiled (numba) loops over the quadrature nodes of the moving-load solver.

The solver's element-wise work, one pass over the nodes each: the free-rail
terms a_m = 1/Lambda_m (eqs 25-26), the closed-form Floquet sum (eq 30) and the
rank-one weights of Theta (eqs 30-34), written straight into the arrays the
matrix products read; and, after the contact-force solve, q(xi) and the E_b/c_b
integrals with their error estimates (eq 43). The products themselves are left
to BLAS. Each loop keeps one node's values in registers instead of making a
numpy pass (and a temporary array) per arithmetic step.

Harmonics are stored in their even/odd combinations (see :mod:`trackdeg.moving`):
E_0 = a_0, E_j = (a_j + a_-j)/sqrt 2, O_j = (a_j - a_-j)/sqrt 2, j = 1..N_t.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

SQRT_HALF = math.sqrt(0.5)


@njit(cache=True, nogil=True, error_model="numpy")
def _lattice_sum(kappa, xi, ls):
    """sum_p 1 / ((2 pi p / l_s - xi)^2 - kappa) in closed form, m^2 (see rail.floquet_sum)."""
    if kappa > 0:
        r = math.sqrt(kappa)
        # cos A - cos B = 2 sin((B + A)/2) sin((B - A)/2), free of cancellation
        den = 4 * r * math.sin((xi + r) * (ls / 2)) * math.sin((xi - r) * (ls / 2))
        return ls * math.sin(r * ls) / den
    s = math.sqrt(-kappa)
    e1 = -math.expm1(-s * ls)  # 1 - t, t = exp(-s l_s), accurate for small s
    t = 1 - e1
    half = math.sin(xi * (ls / 2))
    return ls * e1 * (1 + t) / (2 * s * (e1 * e1 + 4 * t * half * half))


@njit(cache=True, nogil=True, error_model="numpy")
def _coefficients(omega, ei, kag, rho_a, rho_i, euler):
    """(e, d, c2, c1, c0) of 1/Lambda = (e u + d)/(c2 u^2 + c1 u + c0), u = k^2 (rail.operator_coefficients)."""
    w2 = omega * omega
    if euler:
        return 0.0, 1.0, ei, 0.0, -rho_a * w2
    d = kag - rho_i * w2
    return ei, d, kag * ei, -(kag * rho_i + rho_a * ei) * w2, -rho_a * w2 * d


@njit(cache=True, nogil=True, error_model="numpy")
def floquet_term(xi, omega, ls, ei, kag, rho_a, rho_i, euler):
    """sum_p 1/Lambda(2 pi p / l_s - xi, omega), m/N, at one node (rail.floquet_sum)."""
    e, d, c2, c1, c0 = _coefficients(omega, ei, kag, rho_a, rho_i, euler)
    root = math.sqrt(c1 * c1 - 4 * c2 * c0)
    zone = 2 * math.pi / ls
    nearest = xi - zone * math.floor(xi / zone + 0.5)  # k of the harmonic nearest to resonance
    if root <= 1e-5 * c2 * nearest * nearest:  # the poles nearly coincide: static limit
        sn = math.sin(xi * ls / 2)
        csc2 = 1 / max(sn * sn, 1e-100)  # finite at a lattice point
        quartic = (ls / 2) ** 4 * (csc2 * csc2 - 2 * csc2 / 3) / ei
        shear = 0.0 if euler else (ls / 2) ** 2 * csc2 / kag
        return quartic + shear
    q = 0.5 * (root - c1)
    k_plus, k_minus = q / c2, c0 / q
    return ((e * k_plus + d) * _lattice_sum(k_plus, xi, ls)
            - (e * k_minus + d) * _lattice_sum(k_minus, xi, ls)) / (c2 * (k_plus - k_minus))


@njit(cache=True, nogil=True, error_model="numpy")
def floquet_sums(xi, omega, ls, ei, kag, rho_a, rho_i, euler, out):
    """:func:`floquet_term` at every node into ``out`` (1-D arrays of equal length)."""
    for i in range(xi.size):
        out[i] = floquet_term(xi[i], omega[i], ls, ei, kag, rho_a, rho_i, euler)


@njit(cache=True, nogil=True, error_model="numpy")
def node_arrays(xi, speed, weights, g, ls, n, ei, kag, rho_a, rho_i, euler, even, odd, root_even, root_odd,
                coupled, denominator, diagonal):
    """Everything the Theta products need, one pass over the nodes.

    Parameters
    ----------
    xi, weights : ndarray
        Nodes [rad/m] and Kronrod weights [rad/m].
    speed : float
        v [m/s]; omega = v xi.
    g : ndarray of complex
        G(omega)/l_s at the nodes [N/m^2].
    ls : float
        l_s [m].
    n : int
        N_t.
    ei, kag, rho_a, rho_i : float
        EI [N m^2], kAG [N], rho A [kg/m], rho I [kg m].
    euler : bool
        Euler-Bernoulli rail (else Timoshenko).
    even, odd : ndarray, (nodes, N_t + 1) and (nodes, N_t)
        Filled with E_j and O_j [m/N].
    root_even, root_odd : ndarray, (nodes, N_t + 1) and (nodes, N_t)
        Filled with sqrt(abs(Re(w s))) E and sqrt(abs(Re(w s))) O, s = g / (1 + g sum_p a_p): the
        rows with Re(w s) >= 0 first, in node order, then the others in reverse node order, so that
        E^T Re(w s) E is the difference of two symmetric rank-k products (BLAS syrk).
    coupled : ndarray, (nodes, N_t)
        Filled with Im(w s) O.
    denominator : ndarray of complex, (nodes,)
        Filled with 1 + g sum_p a_p (the Floquet sum over all harmonics).
    diagonal : ndarray, (N_t + 1,)
        Filled with sum_nodes w E_j [m/N rad/m].

    Returns
    -------
    int
        The number of rows with Re(w s) >= 0.

    Every kernel called by the solver fills arrays it is given and returns at most
    numbers: boxing a new array calls back into Python, where a Ctrl-C would
    surface as a SystemError instead of a KeyboardInterrupt.
    """
    nodes = xi.size
    zone = 2 * math.pi / ls
    diagonal[:] = 0.0
    ap = np.empty(n + 1)
    am = np.empty(n + 1)
    positive, negative = 0, nodes - 1
    for i in range(nodes):
        x = xi[i]
        omega = speed * x
        e, d, c2, c1, c0 = _coefficients(omega, ei, kag, rho_a, rho_i, euler)
        den = 1 + g[i] * floquet_term(x, omega, ls, ei, kag, rho_a, rho_i, euler)
        denominator[i] = den
        c = weights[i] * g[i] / den
        ci = c.imag
        root = math.sqrt(abs(c.real))
        if c.real >= 0:
            row = positive
            positive += 1
        else:
            row = negative
            negative -= 1
        w = weights[i]
        for j in range(n + 1):  # branch-free, so that it vectorises; one division for the pair
            kp = j * zone - x
            km = j * zone + x
            up, um = kp * kp, km * km
            dp = (c2 * up + c1) * up + c0
            dm = (c2 * um + c1) * um + c0
            inverse = 1 / (dp * dm)
            ap[j] = (e * up + d) * dm * inverse
            am[j] = (e * um + d) * dp * inverse
        even[i, 0] = ap[0]
        root_even[row, 0] = root * ap[0]
        diagonal[0] += w * ap[0]
        for j in range(1, n + 1):
            ev = (ap[j] + am[j]) * SQRT_HALF
            od = (ap[j] - am[j]) * SQRT_HALF
            even[i, j] = ev
            odd[i, j - 1] = od
            root_even[row, j] = root * ev
            root_odd[row, j - 1] = root * od
            coupled[i, j - 1] = ci * od
            diagonal[j] += w * ev
    return positive


@njit(cache=True, nogil=True, error_model="numpy")
def deflection_and_energy(even, odd, x, y, kept, denominator, transfer, xi, wk, wg, q):
    """q(xi) and the E_b/c_b integrals, one pass over the nodes.

    ``x`` and ``y`` are the contact force in the even/odd basis, F'_e = x and
    F'_o = j y (real x, y; the force is real in time), so that
    sum_m a_m F_m = E x + j O y. The harmonics abs(m) <= ``kept`` are those kept
    for the harmonics error estimate.

    ``q`` (complex, one per node) is filled with (sum_m a_m F_m) / denominator [m^2/s].

    Returns
    -------
    kronrod, gauss, kept : float
        int xi^2 abs(H_s q)^2 d(xi) by the Kronrod and the embedded Gauss weights,
        and by Kronrod with only the kept harmonics [m^2/s^2 rad/m].
    """
    nodes, n1 = even.shape
    kronrod = gauss = kept_integral = 0.0
    for i in range(nodes):
        re_k = even[i, 0] * x[0]
        im_k = 0.0
        for j in range(1, kept + 1):  # the kept harmonics, then the rest: branch-free, so that it vectorises
            re_k += even[i, j] * x[j]
            im_k += odd[i, j - 1] * y[j - 1]
        re, im = re_k, im_k
        for j in range(kept + 1, n1):
            re += even[i, j] * x[j]
            im += odd[i, j - 1] * y[j - 1]
        qi = complex(re, im) / denominator[i]
        qk = complex(re_k, im_k) / denominator[i]
        q[i] = qi
        hq = transfer[i] * qi
        hk = transfer[i] * qk
        x2 = xi[i] * xi[i]
        dens = x2 * (hq.real * hq.real + hq.imag * hq.imag)
        kronrod += wk[i] * dens
        gauss += wg[i] * dens
        kept_integral += wk[i] * x2 * (hk.real * hk.real + hk.imag * hk.imag)
    return kronrod, gauss, kept_integral


@njit(cache=True, nogil=True, error_model="numpy")
def _complex_harmonics(x, y, out):
    """c_m, m = -N..N, into ``out`` from c'_e = x, c'_o = j y (moving._harmonics)."""
    n = y.size
    out[n] = x[0]
    for j in range(1, n + 1):
        half = complex(x[j], y[j - 1]) * SQRT_HALF
        out[n + j] = half
        out[n - j] = half.conjugate()


@njit(cache=True, nogil=True, error_model="numpy")
def force_and_deflection(even, odd, coupling, x, y, force, deflection):
    """The contact force F_m [N] and the rail deflection under the wheel u_m = (Theta F)_m [m] (eq 33 at
    x = vt), m = -N..N, into ``force`` and ``deflection``, from F'_e = x, F'_o = j y and the even/odd blocks
    of Theta (moving.EvenOddFlexibility.apply)."""
    n = odd.shape[0]
    _complex_harmonics(x, y, force)
    ue = np.empty(n + 1)
    w = np.empty(n)
    for r in range(n + 1):
        total = 0.0
        for c in range(n + 1):
            total += even[r, c] * x[c]
        for c in range(n):
            total -= coupling[r, c] * y[c]
        ue[r] = total
    for r in range(n):
        total = 0.0
        for c in range(n + 1):
            total += coupling[c, r] * x[c]
        for c in range(n):
            total += odd[r, c] * y[c]
        w[r] = total
    _complex_harmonics(ue, w, deflection)


@njit(cache=True, nogil=True, error_model="numpy")
def support_arrays(xi, speed, pad_stiffness, pad_damping, ballast_stiffness, ballast_damping, sleeper_mass, ls,
                   g, h):
    """G(omega)/l_s [N/m^2] and H_s(omega) [1] at omega = v xi into ``g`` and ``h`` (as supports.support_stiffness
    and supports.sleeper_transfer).

    (k_p + j omega c_p)(-omega^2 M_s + j omega c_b + k_b) / (-omega^2 M_s + j omega (c_p + c_b) + k_p + k_b)
    per l_s, and the sleeper transfer (k_p + j omega c_p) / (the same denominator), eqs (19), (22).
    """
    for i in range(xi.size):
        w = speed * xi[i]
        pad = complex(pad_stiffness, w * pad_damping)
        rest = complex(ballast_stiffness - w * w * sleeper_mass, w * ballast_damping)
        transfer = pad / (pad + rest)
        h[i] = transfer
        g[i] = transfer * rest / ls


@njit(cache=True, nogil=True, error_model="numpy")
def finish_symmetric(block, scale, shift):
    """block <- scale * block + diag(shift), its lower triangle from its upper one (in place; BLAS syrk
    fills only the upper triangle)."""
    n = block.shape[0]
    for r in range(n):
        block[r, r] = scale * block[r, r] + shift[r]
        for c in range(r + 1, n):
            value = scale * block[r, c]
            block[r, c] = value
            block[c, r] = value


@njit(cache=True, nogil=True, error_model="numpy")
def contact_force(even, odd, coupling, omega_pass, contact_stiffness, wheel_mass, load, x, y):
    """Solve eqs (36)-(41) in the even/odd basis (moving._contact_force) into ``x`` (N_t + 1) and ``y`` (N_t).

    [[Theta_ee + D, -C], [C^T, Theta_oo + D]] [x; y] = -Q [Theta_ee[:, 0]; C[0]] over the rows and
    columns j = 1..N_t, D = diag(1/k_H - 1/(m_w (j Omega)^2)); x_0 = Q.
    """
    n = odd.shape[0]
    phi = np.empty((2 * n, 2 * n))
    rhs = np.empty(2 * n)
    for r in range(n):
        for c in range(n):
            phi[r, c] = even[r + 1, c + 1]
            phi[r, n + c] = -coupling[r + 1, c]
            phi[n + r, c] = coupling[c + 1, r]
            phi[n + r, n + c] = odd[r, c]
        jw = (r + 1) * omega_pass
        d = 1 / contact_stiffness - 1 / (wheel_mass * jw * jw)
        phi[r, r] += d
        phi[n + r, n + r] += d
        rhs[r] = -load * even[r + 1, 0]
        rhs[n + r] = -load * coupling[0, r]
    sol = np.linalg.solve(phi, rhs)
    x[0] = load
    for r in range(n):
        x[r + 1] = sol[r]
        y[r] = sol[n + r]


@njit(cache=True, nogil=True, error_model="numpy")
def _phase_velocity(k, ei, kag, rho_i, mass, k_f):
    """omega(k)/k [m/s] of the lower branch: (Lambda_T + k_f)(EI k^2 + kAG - rho I w^2) = 0
    as a quadratic in mu = w^2, its lower root."""
    k2 = k * k
    c2 = mass * rho_i
    c1 = -(kag * rho_i + mass * ei) * k2 - mass * kag - k_f * rho_i
    c0 = kag * ei * k2 * k2 + k_f * (ei * k2 + kag)
    mu = (-c1 - math.sqrt(c1 * c1 - 4 * c2 * c0)) / (2 * c2)
    return math.sqrt(mu) / k


@njit(cache=True, nogil=True, error_model="numpy")
def min_phase_velocity(ei, kag, rho_i, mass, k_f, points):
    """min over k in [1e-2, 1e3] rad/m of omega(k)/k, m/s, of the Timoshenko beam of mass
    ``mass`` [kg/m] on a smeared foundation ``k_f`` [N/m^2] (rail.critical_speed).

    The least of ``points`` log-spaced values, refined by golden-section search in
    log k between its neighbours (to 1e-12 in log k).
    """
    step = math.log(1e5) / (points - 1)
    best, at = np.inf, 0
    for i in range(points):
        c = _phase_velocity(1e-2 * math.exp(step * i), ei, kag, rho_i, mass, k_f)
        if c < best:
            best, at = c, i
    lo = math.log(1e-2) + step * max(at - 1, 0)
    hi = math.log(1e-2) + step * min(at + 1, points - 1)
    ratio = (math.sqrt(5) - 1) / 2
    x1, x2 = hi - ratio * (hi - lo), lo + ratio * (hi - lo)
    f1 = _phase_velocity(math.exp(x1), ei, kag, rho_i, mass, k_f)
    f2 = _phase_velocity(math.exp(x2), ei, kag, rho_i, mass, k_f)
    while hi - lo > 1e-12:
        if f1 < f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - ratio * (hi - lo)
            f1 = _phase_velocity(math.exp(x1), ei, kag, rho_i, mass, k_f)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + ratio * (hi - lo)
            f2 = _phase_velocity(math.exp(x2), ei, kag, rho_i, mass, k_f)
    return min(best, f1, f2)


@njit(cache=True, nogil=True, error_model="numpy")
def rail_pole_roots(zone, zones, c2, beta, gamma, delta, euler_c, out):
    """The real roots xi in (0, zones zone) of the quartics of quadrature.rail_poles, sorted, rad/m.

    For p = 1..zones, A4 xi^4 + A3 xi^3 + A2 xi^2 + A1 xi + A0 = 0 with
    A4 = c2 - beta + gamma, A3 = (2 beta - 4 c2) P, A2 = (6 c2 - beta) P^2 - delta,
    A1 = -4 c2 P^3, A0 = c2 P^4, P = p zone; two roots each by six Newton steps from
    the Euler-Bernoulli roots P - xi = -+ c sqrt(xi), ``euler_c`` = c; and the root
    sqrt(delta / A4) of p = 0. Snapped to 1e-9 of a zone, into ``out`` (2 zones + 1
    floats, unsorted); returns how many.
    """
    a4 = c2 - beta + gamma
    out[0] = math.sqrt(delta / a4)
    count = 1
    for p in range(1, zones + 1):
        big = p * zone
        a3 = (2 * beta - 4 * c2) * big
        a2 = (6 * c2 - beta) * big * big - delta
        a1 = -4 * c2 * big ** 3
        a0 = c2 * big ** 4
        for sign in (-1.0, 1.0):
            root = (math.sqrt(euler_c * euler_c + 4 * big) + sign * euler_c) / 2
            x = root * root
            for _ in range(6):
                f = (((a4 * x + a3) * x + a2) * x + a1) * x + a0
                df = ((4 * a4 * x + 3 * a3) * x + 2 * a2) * x + a1
                x = x - f / df
            if 0 < x < zones * zone:
                out[count] = x
                count += 1
    snap = 1e-9 * zone
    for i in range(count):
        out[i] = np.rint(out[i] / snap) * snap
    return count


@njit(cache=True, nogil=True, error_model="numpy")
def panel_nodes(edges, breakpoints, min_width, nodes, kronrod, gauss, xi, wk, wg):
    """Gauss-Kronrod nodes and weights on the panels between the union of ``edges`` and
    ``breakpoints`` (quadrature.xi_grid): an edge closer than ``min_width`` to the one
    before it is dropped, the last edge is kept. ``nodes``, ``kronrod``, ``gauss``: the rule on [-1, 1].
    Fills ``xi``, ``wk``, ``wg`` (room for (edges + breakpoints - 1) rule nodes) and returns
    how many nodes.
    """
    merged = np.unique(np.concatenate((edges, breakpoints)))
    kept = np.empty(merged.size)
    count = 0
    previous = -1.0
    for i in range(merged.size):
        if merged[i] - previous > min_width or i == merged.size - 1:
            kept[count] = merged[i]
            count += 1
        previous = merged[i]
    rule = nodes.size
    for p in range(count - 1):
        half = (kept[p + 1] - kept[p]) / 2
        mid = (kept[p + 1] + kept[p]) / 2
        for r in range(rule):
            xi[p * rule + r] = mid + half * nodes[r]
            wk[p * rule + r] = half * kronrod[r]
            wg[p * rule + r] = half * gauss[r]
    return (count - 1) * rule
