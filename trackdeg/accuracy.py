"""Error estimates of every output of the moving-load solution, and their warnings.

The solver estimates the error of E_b/c_b itself (:attr:`Solution.error_estimates`).
The outputs taken from the time waveform over one sleeper period, the contact
force range and the dynamic stiffness (eqs 9, 53-56), converge more slowly:
the Timoshenko rail's shear kink above a sleeper makes the harmonics of the
deflection and the contact force decay as 1/m^2 once they are above the track's
resonances, so a peak converges as C / N_t there, and erratically below.

Their estimate is Richardson's from truncated systems, not from harmonics left
out of one solution. The flexibility theta_mn (eq 34) does not depend on N_t (the
Floquet sum in CO, eq 30, is exact), so the system truncated to abs(m) <= K is the
K-block of theta, solved in O(K^3). One refined solve with REFINEMENT N_t harmonics
gives X(K) for N_t < K <= REFINEMENT N_t; for an error C/N,

    e(N_t) = C / N_t = abs(X(K) - X(N_t)) / (1 - N_t / K),

the largest over K = 3/2, 7/4 and 2 N_t, plus the difference of X(N_t) between the
refined quadrature and the solution's own (quadrature, sampling). Truncations
below N_t would be cheaper, but below the resonances (up to about max_frequency)
their differences say nothing about the error (``benchmarks/validate_waveform_errors.py``).
Where N_t is capped (``max_harmonics``, low speeds) and does not reach
``max_frequency``, even the refined truncations can lie below a resonance: the
estimate is then scaled by the missing share of the harmonics (see
:func:`output_errors`).
"""

from __future__ import annotations

import dataclasses
import math
import warnings

import numpy as np

from .moving import (
    ConvergenceWarning,
    EvenOddFlexibility,
    Solution,
    _contact_force,
    _harmonics,
    _uniform_series,
    harmonics_advice,
    solve_quietly,
)
from .numerics import Shortfall, warn_shortfalls  # noqa: F401  (also trackdeg.accuracy's)
from .stiffness import midspan_static_stiffness

WAVEFORM_SAFETY = 2.0
"""Safety factor on the waveform estimates: a C/N error seen from N_t..2 N_t is underestimated by up to
about 2 at N_t = 24 (calibrated on random Table 1 designs, validated by ``benchmarks/validate_waveform_errors.py``;
3 times the largest change without the Richardson factors K / (K - N_t) raised fewer false alarms but missed
2 of 288 cases there)."""
REFINEMENT = 2
"""The refined solve of the waveform estimates has REFINEMENT N_t harmonics (about 4-5 times the cost)."""
RICHARDSON_TRUNCATIONS = (1.5, 1.75, 2.0)
"""Truncations K / N_t of the refined solve compared with N_t (module docstring)."""
ENERGY_OUTPUTS = ("energy_per_unit_damping", "ballast_energy")
WAVEFORM_OUTPUTS = ("contact_force_range", "contact_force_amplitude",
                    "dynamic_stiffness_variation_1", "dynamic_stiffness_variation_2")
OUTPUTS = ENERGY_OUTPUTS + WAVEFORM_OUTPUTS
"""Outputs with an error estimate (names of :data:`trackdeg.parametric.VARIABLES`)."""
OUTPUT_SYMBOLS = {"energy_per_unit_damping": "$E_b/c_b$", "ballast_energy": "$E_b$",
                  "contact_force_range": "contact-force range", "contact_force_amplitude": "contact-force amplitude",
                  "dynamic_stiffness_variation_1": r"$\Delta k_\mathrm{dyn,1}$",
                  "dynamic_stiffness_variation_2": r"$\Delta k_\mathrm{dyn,2}$"}
"""How a page's accuracy table names each output (:meth:`ConvergenceLog.report`)."""


def _waveforms(solution: Solution, samples: int | None):
    """(F_c(t_j), w_b(t_j)) over one period."""
    m = solution.harmonic_index
    n = samples or 16 * m.size
    return tuple(_uniform_series(c, m, n) for c in (solution.contact_force, solution.rail_deflection))


def _truncated_outputs(solution: Solution, keep: int, samples: int) -> dict:
    """The waveform outputs of the system truncated to abs(m) <= ``keep``: the keep-block of the
    flexibility theta (eq 34), solved for the contact force (eqs 36-41), sampled at ``samples`` instants."""
    full = solution.even_odd_flexibility  # truncation keeps the first rows of each block (per abs(m))
    theta = EvenOddFlexibility(full.even[:keep + 1, :keep + 1], full.odd[:keep, :keep], full.coupling[:keep + 1, :keep])
    x, y = _contact_force(theta, solution.wheel, solution.passing_frequency, keep)
    m = np.arange(-keep, keep + 1)
    series = (_uniform_series(c, m, samples) for c in (_harmonics(x, y), _harmonics(*theta.apply(x, y))))
    return _waveform_outputs(solution, *series)


def _richardson_errors(solution: Solution, wave, samples: int | None) -> dict:
    """Relative error estimates of the waveform outputs ``wave`` from one refined solve (module docstring)."""
    n = solution.harmonic_index.size // 2
    nu = solution.numerics
    fine = solve_quietly(solution.track, solution.wheel, solution.speed, solution.beam,
                         dataclasses.replace(nu, harmonics=REFINEMENT * n))
    count = samples or 16 * fine.harmonic_index.size
    x = _truncated_outputs(fine, n, count)
    own = waveform_outputs(solution, samples)
    ks = sorted({max(n + 1, int(r * n)) for r in RICHARDSON_TRUNCATIONS})
    others = [_truncated_outputs(fine, k, count) for k in ks]
    # N_t below what max_frequency asks (capped by max_harmonics, or given): the truncations may all lie
    # below a resonance, and their differences understate the error
    capped = max(1.0, math.ceil(nu.max_frequency * solution.track.sleeper_spacing / solution.speed) / n)
    out = {}
    for name in wave:
        if not x[name]:
            out[name] = 0.0
            continue
        richardson = max(abs(o[name] - x[name]) * k / (k - n) for o, k in zip(others, ks))
        out[name] = (WAVEFORM_SAFETY * capped * richardson + abs(own[name] - x[name])) / abs(x[name])
    return out


def _waveform_outputs(solution: Solution, force, deflection) -> dict:
    """Contact force range and amplitude [N], dynamic stiffness variations [%] (eqs 53-56)."""
    span = float(np.ptp(force))
    q = solution.wheel.wheel_load
    k_min = midspan_static_stiffness(solution.track, solution.beam)
    return {"contact_force_range": span, "contact_force_amplitude": span / 2,
            "dynamic_stiffness_variation_1": float(100 * np.ptp(q / deflection) / k_min),
            "dynamic_stiffness_variation_2": float(100 * np.ptp(force / deflection) / k_min)}


def waveform_outputs(solution: Solution, samples: int | None = None) -> dict:
    """The outputs taken from one period of the waveform, from one inverse FFT.

    Parameters
    ----------
    solution : Solution
        A steady-state solution from :func:`trackdeg.solve`.
    samples : int, optional
        Instants sampled over one period; None for the default.

    Returns
    -------
    dict
        contact_force_range [N], contact_force_amplitude [N] (half the range),
        dynamic_stiffness_variation_1/_2 [% of k_st at midspan] (eq 56);
        zero at v = 0.

    References
    ----------
    Sadri & Steenbergen (2018), eqs (9) and (53)-(56).
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    if solution.speed == 0:
        return dict.fromkeys(WAVEFORM_OUTPUTS, 0.0)
    return _waveform_outputs(solution, *_waveforms(solution, samples))


def output_errors(solution: Solution, outputs=OUTPUTS, samples: int | None = None) -> dict:
    """Relative error estimate of each output in ``outputs``, 1.

    E_b/c_b and the ballast energy: the largest of the solver's estimates
    (quadrature, harmonics). The waveform outputs X, from one refined solve with
    REFINEMENT N_t harmonics (same validation and numerics otherwise) and its
    truncated systems X(K), K = RICHARDSON_TRUNCATIONS N_t (see the module docstring):

        (WAVEFORM_SAFETY c max_K abs(X(K) - X(N_t)) K / (K - N_t) + abs(X_own - X(N_t))) / abs(X(N_t)),

    X_own the solution's own value; c = max(1, N_f / N_t), N_f = ceil(max_frequency l_s / v)
    the harmonics that ``max_frequency`` asks for: where N_t is below it (capped by
    ``max_harmonics`` at low speeds, or given) the truncations can lie below a resonance
    and their differences understate the error. Costs a solve with REFINEMENT N_t harmonics (4-5 times the solution's).

    Parameters
    ----------
    solution : Solution
        A steady-state solution from :func:`trackdeg.solve`.
    outputs : sequence of str
        Output names, a subset of ``OUTPUTS``.
    samples : int, optional
        Instants sampled over one period for the waveform outputs; None for the default.

    Returns
    -------
    dict
        Output name to relative error estimate [1].

    References
    ----------
    Sadri & Steenbergen (2018), eqs (9), (43) and (53)-(56) (the outputs); the
    estimates themselves are not in the paper.
    https://doi.org/10.1016/j.jsv.2018.01.029
    """
    unknown = set(outputs) - set(OUTPUTS)
    if unknown:
        raise ValueError(f"no error estimate for {sorted(unknown)}; valid: {list(OUTPUTS)}")
    out = {}
    energy = max(solution.error_estimates.values(), default=0.0)
    out.update({k: energy for k in outputs if k in ENERGY_OUTPUTS})
    wave = [k for k in outputs if k in WAVEFORM_OUTPUTS]
    if wave and solution.speed > 0:
        out.update(_richardson_errors(solution, wave, samples))
    elif wave:
        out.update(dict.fromkeys(wave, 0.0))
    return {k: float(out[k]) for k in outputs}


def _output_shortfalls(solution: Solution, errors: dict) -> list[tuple[str, Shortfall]]:
    """(message, :class:`Shortfall`) of each output of ``errors`` above its tolerance."""
    nu, n, kmh = solution.numerics, solution.harmonic_index.size // 2, 3.6 * solution.speed
    field, out = harmonics_advice(solution), []
    for name, err in errors.items():
        tol = nu.tolerance if name in ENERGY_OUTPUTS else nu.waveform_tolerance
        if err > tol:
            out.append((f"{name}: error estimate {err:.1e} exceeds tolerance {tol:g} at speed {solution.speed:g} "
                        f"m/s ({kmh:.4g} km/h, N_t = {n}): raise Numerics.{field}",
                        Shortfall(name, err, tol, where=f"{kmh:.4g} km/h", remedy=f"Numerics.{field.split()[0]}")))
    return out


def output_messages(solution: Solution, errors: dict) -> list[str]:
    """One message per output of ``errors`` whose estimate exceeds its tolerance (see :func:`check_outputs`);
    a return value, for verdicts that must not depend on capturing warnings (threads)."""
    return [message for message, _ in _output_shortfalls(solution, errors)]


def check_outputs(solution: Solution, errors: dict) -> None:
    """Warn (ConvergenceWarning) for each output whose error estimate exceeds its tolerance.

    E_b/c_b and the ballast energy against ``Numerics.tolerance``, the waveform
    outputs against ``Numerics.waveform_tolerance``; the message names the
    output and the Numerics field to raise, and the warning carries a
    :class:`Shortfall` per output.

    Parameters
    ----------
    solution : Solution
        The solution whose outputs were estimated.
    errors : dict
        Output name to relative error estimate [1], from :func:`output_errors`.

    Warns
    -----
    ConvergenceWarning
        For each output above its tolerance.
    """
    for message, shortfall in _output_shortfalls(solution, errors):
        warn_shortfalls(message, [shortfall], stacklevel=2)


def _percent(x: float) -> str:
    """A relative error in per cent, two significant digits: 0.083 %, 1 %, 1400 %."""
    return f"{100 * x:.2g} %" if x < 1 else f"{100 * x:.0f} %"


class ConvergenceLog:
    """The convergence warnings of a session, recorded instead of printed.

    A page that computes many results reports their accuracy once, in a table,
    rather than as warnings with the file and line that raised them. While the
    log runs, every :class:`ConvergenceWarning` is kept (each occurrence, not only
    the first per line of code); other warnings are shown as usual. Start it with
    :func:`record_convergence`.
    """

    def __init__(self):
        self.messages: list[str] = []
        self.shortfalls: list[Shortfall] = []
        self._shown = None

    def start(self) -> ConvergenceLog:
        """Record from now on; returns the log."""
        if self._shown is None:
            self._shown = warnings.showwarning
            warnings.filterwarnings("always", category=ConvergenceWarning)
            warnings.showwarning = self._show
        return self

    def stop(self) -> None:
        """Show warnings as before again."""
        if self._shown is not None:
            warnings.showwarning, self._shown = self._shown, None
            warnings.filterwarnings("default", category=ConvergenceWarning)

    def _show(self, message, category, filename, lineno, file=None, line=None):
        if not issubclass(category, ConvergenceWarning):
            self._shown(message, category, filename, lineno, file, line)
        elif getattr(message, "shortfalls", ()):
            self.shortfalls.extend(message.shortfalls)
        else:
            self.messages.append(str(message))

    def table(self) -> list[dict]:
        """One row per output over its tolerance: cases over it, the largest estimate and where."""
        rows = {}
        for f in self.shortfalls:
            row = rows.setdefault(f.output, {"cases": 0, "worst": f})
            row["cases"] += f.cases
            if f.largest > row["worst"].largest:
                row["worst"] = f
        out = []
        for name, row in rows.items():
            worst = row["worst"]
            out.append({"result": OUTPUT_SYMBOLS.get(name, name),
                        "cases over tolerance": row["cases"],
                        "largest estimate": _percent(worst.largest), "tolerance": _percent(worst.tolerance),
                        "worst case": worst.where or "–", "to converge, raise": worst.remedy or "–"})
        return out

    def report(self) -> str:
        """What the log holds as Markdown: a table of the outputs over their tolerance (:meth:`table`),
        then any other warnings, each once."""
        if not self.messages and not self.shortfalls:
            return ("No solve and no sweep on this page reported an error estimate above its tolerance. "
                    "(A solve made on purpose with a coarse truncation, to show its error, does not report; "
                    "the page says so where it uses one.)")
        parts = []
        rows = self.table()
        if rows:
            head = list(rows[0])
            parts.append("Some results on this page have an error estimate above their tolerance. The "
                         "estimate is the solver's measure of its truncation error, not a guaranteed bound:\n\n"
                         + "\n".join("| " + " | ".join(str(r[k]) for k in head) + " |"
                                      for r in [dict(zip(head, head)), dict.fromkeys(head, "---"), *rows]))
        if self.messages:
            counts = dict.fromkeys(self.messages, 0)
            for message in self.messages:
                counts[message] += 1
            parts.append("Other warnings of the solver, each once:\n\n" + "\n".join(
                f"- {message}" + (f" ({n} times)" if n > 1 else "") for message, n in counts.items()))
        return "\n\n".join(parts)


def record_convergence() -> ConvergenceLog:
    """Start recording the convergence warnings (see :class:`ConvergenceLog`).

    Returns
    -------
    ConvergenceLog
        The running log; :meth:`ConvergenceLog.report` words what it holds.
    """
    return ConvergenceLog().start()
