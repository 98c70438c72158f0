"""One case and one chunk of cases: each requested output computed once, its verdicts returned.

A *case* is one track, wheel and speed; a *chunk* is a run of consecutive
cases of a sweep, the unit of work of every executor (one Dask task, one
stored file). This module is what runs in a worker process.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import warnings
from pathlib import Path

import numpy as np

from ..accuracy import WAVEFORM_OUTPUTS, output_errors, output_messages
from ..energy import energy_per_unit_damping
from ..moving import DEFAULT_NUMERICS, ConvergenceWarning, Numerics, check_speed, convergence_messages, solve_quietly
from ..parameters import Track, Wheel, with_parameters
from ..rail import check_beam
from ..stiffness import dynamic_stiffness_variation, static_stiffness_verdict

VARIABLES = {
    "energy_per_unit_damping": ("m2 s-1", "ballast dissipation per wheel passage per unit ballast damping E_b/c_b"),
    "ballast_energy": ("J", "energy dissipated in one ballast damper per wheel passage"),
    "contact_force_range": ("N", "peak-to-peak contact force over a sleeper period"),
    "dynamic_stiffness_variation_1": ("percent",
                                      "variation of k_dyn,1 = Q/w over a period, % of k_st at midspan (eq 56)"),
    "dynamic_stiffness_variation_2": ("percent",
                                      "variation of k_dyn,2 = F_c/w over a period, % of k_st at midspan (eq 56)"),
    "error_estimate": ("1", "largest relative error estimate of the solution (quadrature, harmonics)"),
    "contact_force_amplitude": ("N", "contact force amplitude: half its peak-to-peak variation over a sleeper period"),
    "static_stiffness_sleeper": ("N/m", "static track stiffness with the load above a sleeper"),
    "static_stiffness_midspan": ("N/m", "static track stiffness with the load at midspan"),
}
"""Quantities a case can return: name -> (units, long_name); each waveform output of a sweep also gets
its own error estimate, ``error_estimate_<output>`` (:func:`result_names`)."""
SWEEP_OUTPUTS = ("energy_per_unit_damping", "ballast_energy")
"""What :func:`trackdeg.speed_sweep` returns by default, besides the error estimate: the paper's
degradation indicator. Waveform outputs (the contact-force range, the dynamic stiffness) are asked for
with ``outputs=``: each needs its own error estimate (a second solve at twice the harmonics), which
costs about five times the energy alone, and at low speed more harmonics than E_b/c_b does."""
STIFFNESS_OUTPUTS = ("dynamic_stiffness_variation_1", "dynamic_stiffness_variation_2")

OK, NOT_CONVERGED, FAILED = 0, 1, 2
"""Case status codes stored with every chunk."""


def estimate_name(output: str) -> str:
    """Name of the variable holding the error estimate of a waveform output."""
    return f"error_estimate_{output}"


def result_names(outputs) -> tuple:
    """What a case returns for ``outputs`` (checked), in order: the outputs, ``error_estimate`` (E_b/c_b's,
    the solver's), then the estimate of each waveform output (:data:`trackdeg.accuracy.WAVEFORM_OUTPUTS`)."""
    return (*outputs, "error_estimate", *(estimate_name(o) for o in outputs if o in WAVEFORM_OUTPUTS))


def variable_attrs(name: str) -> dict:
    """``units`` and ``long_name`` of a result name."""
    if name.startswith("error_estimate_"):
        return {"units": "1", "long_name": f"relative error estimate of {name[len('error_estimate_'):]} "
                                           "(Richardson, from a solve with 2 N_t harmonics, trackdeg.accuracy)"}
    units, long_name = VARIABLES[name]
    return {"units": units, "long_name": long_name}


def check_outputs(outputs) -> tuple:
    """``outputs`` as a tuple of known names without ``error_estimate`` (always added)."""
    outputs = (outputs,) if isinstance(outputs, str) else tuple(outputs)
    outputs = tuple(dict.fromkeys(o for o in outputs if o != "error_estimate"))
    unknown = [o for o in outputs if o not in VARIABLES]
    if unknown:
        raise ValueError(f"unknown output(s) {unknown}; valid: {sorted(VARIABLES)}")
    return outputs


def evaluate(track: Track, wheel: Wheel, speed: float, outputs=SWEEP_OUTPUTS, *, beam="timoshenko",
             numerics: Numerics = DEFAULT_NUMERICS, warn: bool = True) -> dict:
    """The ``outputs`` (names of VARIABLES) of one case, plus their error estimates, as floats.

    Keys: the outputs, ``error_estimate`` (E_b/c_b's, the solver's) and
    ``error_estimate_<output>`` for each waveform output (:func:`result_names`).
    The case is solved once and each quantity computed at most once. With
    ``warn`` a :class:`ConvergenceWarning` per estimate above its tolerance
    (and the speed-unit hint of :func:`trackdeg.check_speed`).
    """
    if warn:
        check_speed(track, speed, check_beam(beam))
    values, messages = evaluate_case(track, wheel, speed, outputs, beam=beam, numerics=numerics)
    for message in messages if warn else ():
        warnings.warn(message, ConvergenceWarning, stacklevel=2)
    return values


def evaluate_case(track: Track, wheel: Wheel, speed: float, outputs=SWEEP_OUTPUTS, *, beam="timoshenko",
                  numerics: Numerics = DEFAULT_NUMERICS) -> tuple[dict, list[str]]:
    """:func:`evaluate` without warnings: the values and the convergence verdicts (messages, empty when
    converged) as return values, so that cases evaluated concurrently in threads each keep their own."""
    outputs = check_outputs(outputs)
    sol = solve_quietly(track, wheel, speed, beam, numerics)
    messages = convergence_messages(sol)
    out = {"error_estimate": max(sol.error_estimates.values(), default=0.0)}
    wanted = set(outputs)
    if wanted & {"energy_per_unit_damping", "ballast_energy"}:
        e = energy_per_unit_damping(sol)
        out.update(energy_per_unit_damping=e, ballast_energy=e * track.ballast_damping)
    if wanted & {"contact_force_range", "contact_force_amplitude"}:
        t = np.linspace(0, sol.period, 16 * sol.harmonic_index.size, endpoint=False) if speed else np.zeros(1)
        span = float(np.ptp(sol.contact_force_history(t)))
        out.update(contact_force_range=span, contact_force_amplitude=span / 2)
    if wanted & {"dynamic_stiffness_variation_1", "dynamic_stiffness_variation_2"}:
        d1, d2 = dynamic_stiffness_variation(sol) if speed else (0.0, 0.0)
        out.update(dynamic_stiffness_variation_1=d1, dynamic_stiffness_variation_2=d2)
    for name, position in (("static_stiffness_sleeper", 0.0), ("static_stiffness_midspan", track.sleeper_spacing / 2)):
        if name in wanted:
            out[name], note = static_stiffness_verdict(track, position, beam=beam)
            messages += [note] if note else []
    wave = [o for o in outputs if o in WAVEFORM_OUTPUTS]
    if wave:  # each waveform output its own estimate and verdict (they converge as 1/N_t)
        errors = output_errors(sol, wave)
        messages += output_messages(sol, errors)
        out.update({estimate_name(k): v for k, v in errors.items()})
    return {k: out[k] for k in result_names(outputs)}, messages


class CaseError(ValueError):
    """A case of a sweep cannot be solved: ``case`` is its flat index, ``reason`` the solver's message."""

    def __init__(self, case: int, reason: str):
        super().__init__(case, reason)
        self.case, self.reason = case, reason

    def __str__(self):
        return f"case {self.case}: {self.reason}"


@dataclasses.dataclass
class ChunkResult:
    """What evaluating one chunk returns: a few floats per case and the first messages."""

    index: int
    values: np.ndarray          # (cases, result_names(outputs)): the outputs, then the error estimates
    status: np.ndarray          # (cases,) OK, NOT_CONVERGED or FAILED
    convergence: str = ""       # the first convergence warning of the chunk
    failure: str = ""           # the first error of a FAILED case, with its offset in the chunk
    code: str = ""              # fingerprint of the code that computed it


def evaluate_chunk(index: int, start: int, track: Track, wheel: Wheel, speed, names, matrix, outputs,
                   beam: str, numerics: Numerics, on_error: str = "raise") -> ChunkResult:
    """Evaluate the cases of one chunk, one after the other.

    ``matrix`` holds one row per case, one column per name of ``names`` (SI;
    the speed in m/s under ``"speed"``, else the fixed ``speed``). With
    ``on_error="nan"`` a case that raises ValueError gets NaN and status
    FAILED instead of ending the sweep.
    """
    values = np.full((len(matrix), len(result_names(outputs))), np.nan)
    status = np.zeros(len(matrix), np.int8)
    failure = convergence = ""
    for j, row in enumerate(matrix):
        case = dict(zip(names, row.tolist()))
        v = case.pop("speed", speed)
        messages = []
        try:
            t, w = with_parameters(track, wheel, **case)
            result, messages = evaluate_case(t, w, v, outputs, beam=beam, numerics=numerics)
            values[j] = list(result.values())
        except ValueError as exc:
            if on_error != "nan":
                raise CaseError(start + j, str(exc)) from None
            status[j] = FAILED
            failure = failure or f"case {start + j}: {exc}"
        if messages and status[j] == OK:
            status[j] = NOT_CONVERGED
            convergence = convergence or messages[0]
    return ChunkResult(index, values, status, convergence, failure, code_fingerprint())


@functools.cache
def code_fingerprint() -> str:
    """SHA-256 of the package's Python sources: what determines a sweep's numbers.

    It changes with any edit of the code, committed or not, and is the same
    on every machine running the same sources (a worker of a remote cluster
    included), unlike a version string.
    """
    root = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for path in sorted(root.rglob("*.py")):
        h.update(path.relative_to(root).as_posix().encode() + b"\0")
        h.update(path.read_bytes())
    return h.hexdigest()[:20]
