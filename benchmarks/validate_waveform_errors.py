#!/usr/bin/env python3
"""Validation of the waveform outputs' error estimates against a refined reference.

Random Table 1 designs (as in ``validate_fast_path.py``), each at ``--speeds`` random
speeds in 5-300 km/h (below 0.9 of its critical speed). For each case the four
waveform outputs (contact force range and amplitude, dynamic stiffness variations
1 and 2) of the default solve are compared with a reference solve with
``--refine`` N_t harmonics (default 8). The reference has an error of its own
(about 1/8 of the default's for an error C/N), so the true error is bracketed by the
difference to the reference and to its Richardson extrapolation 2 X(8 N_t) - X(4 N_t)
(X(4 N_t) from the reference's truncated system): a false negative is counted when
the larger exceeds the tolerance, a false alarm when the smaller does not; "ambiguous"
counts the cases whose bracket straddles the tolerance, "gross" the false alarms
whose true error is below a third of the tolerance.

Two estimators are compared against ``Numerics.waveform_tolerance``:
"before", the change when the harmonics K < abs(m) <= N_t of the same solution are
left out (K = N_t/2, 3 N_t/4, times 3; commit 9f99777), and "after",
:func:`trackdeg.accuracy.output_errors` (Richardson from a refined solve). It prints
the confusion table per output (over tolerance, false negatives, false alarms),
the worst ratio true/estimate, and the CPU time per case. (WAVEFORM_SAFETY was
chosen on another seed; the default seed here is the validation.)

Usage: ``python benchmarks/validate_waveform_errors.py [--designs 6] [--speeds 12] [--seed 2027]``.
Run on demand; the default takes about 5 minutes on one core (the references dominate).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
import warnings
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import trackdeg as td  # noqa: E402
from trackdeg import accuracy  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from validate_fast_path import random_design  # noqa: E402


def left_out_estimate(solution, safety=3.0):
    """The estimate of commit 9f99777: harmonics K < abs(m) <= N_t of the same solution left out."""
    m, n = solution.harmonic_index, solution.harmonic_index.size // 2
    samples = 16 * m.size

    def outputs(keep):
        mask = np.abs(m) <= keep
        series = (accuracy._uniform_series(c[mask], m[mask], samples)
                  for c in (solution.contact_force, solution.rail_deflection))
        return accuracy._waveform_outputs(solution, *series)

    full, cut = outputs(n), [outputs(k) for k in (n // 2, (3 * n) // 4)]
    return {k: safety * max(abs(full[k] - c[k]) for c in cut) / abs(full[k]) if full[k] else 0.0
            for k in accuracy.WAVEFORM_OUTPUTS}


def case(track, wheel, speed, refine):
    """True error, before and after estimate of each waveform output, and the CPU times."""
    t0 = time.process_time()
    base = td.solve(track, wheel, speed, warn=False)
    values = accuracy.waveform_outputs(base)
    t1 = time.process_time()
    after = accuracy.output_errors(base, accuracy.WAVEFORM_OUTPUTS)
    t2 = time.process_time()
    before = left_out_estimate(base)
    t3 = time.process_time()
    n = base.harmonic_index.size // 2
    ref = td.solve(track, wheel, speed, numerics=td.Numerics(harmonics=refine * n), warn=False)
    fine = accuracy.waveform_outputs(ref)
    half = accuracy._truncated_outputs(ref, refine * n // 2, 16 * ref.harmonic_index.size)
    rows = {}
    for name, value in values.items():
        extrapolated = 2 * fine[name] - half[name]
        pair = abs(value / fine[name] - 1), abs(value / extrapolated - 1)
        rows[name] = (max(pair), min(pair), before[name], after[name])
    return rows, (t1 - t0, t3 - t2, t2 - t1), n < base.numerics.max_frequency * track.sleeper_spacing / speed


def summarise(rows, tol):
    print(f"{'output':>30} {'cases':>5} {'>tol':>5} {'ambig.':>6} | {'before: FN':>10} {'FA':>4} {'gross':>5} "
          f"{'true/est':>8} | {'after: FN':>9} {'FA':>4} {'gross':>5} {'true/est':>8}")
    totals = np.zeros(8, int)
    for name in rows[0]:
        high, low, before, after = (np.array([r[name][k] for r in rows]) for k in range(4))
        over, under = high > tol, low <= tol
        gross = low <= tol / 3
        counts = [over.sum(), (over & under).sum(),
                  (over & (before <= tol)).sum(), (under & (before > tol)).sum(), (gross & (before > tol)).sum(),
                  (over & (after <= tol)).sum(), (under & (after > tol)).sum(), (gross & (after > tol)).sum()]
        totals += counts
        print(f"{name:>30} {len(high):5d} {counts[0]:5d} {counts[1]:6d} | {counts[2]:10d} {counts[3]:4d} "
              f"{counts[4]:5d} {(high / before).max():8.2f} | {counts[5]:9d} {counts[6]:4d} {counts[7]:5d} "
              f"{(high / after).max():8.2f}")
    print(f"{'all':>30} {len(rows) * len(rows[0]):5d} {totals[0]:5d} {totals[1]:6d} | {totals[2]:10d} "
          f"{totals[3]:4d} {totals[4]:5d} {'':8} | {totals[5]:9d} {totals[6]:4d} {totals[7]:5d}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--designs", type=int, default=6)
    p.add_argument("--speeds", type=int, default=12)
    p.add_argument("--seed", type=int, default=2027)
    p.add_argument("--refine", type=int, default=8)
    args = p.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    tol = td.DEFAULT_NUMERICS.waveform_tolerance
    print(f"trackdeg {td.__version__}; {td.DEFAULT_NUMERICS}; reference {args.refine} N_t harmonics")
    rows, times, capped = [], [], []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", td.ConvergenceWarning)
        for _ in range(args.designs):
            track, wheel = random_design(rng)
            top = min(300.0, 0.9 * 3.6 * td.critical_speed(track))
            for kmh in np.sort(rng.uniform(5.0, top, args.speeds)):
                r, t, c = case(track, wheel, kmh / 3.6, args.refine)
                rows.append(r)
                times.append(t)
                capped.append(c)
    print(f"\nrandom Table 1 designs x speeds 5-300 km/h: {len(rows)} cases, tolerance {tol:g}; FN: true > tol "
          "but estimate <= tol; FA: estimate > tol but true <= tol; true/est: the worst ratio; ambig.: the "
          "reference bracket straddles the tolerance; gross: false alarms with the true error below tol/3")
    summarise(rows, tol)
    capped = np.array(capped)
    if capped.any():
        print(f"\nof which N_t capped at max_harmonics below max_frequency: {capped.sum()} cases")
        summarise([r for r, c in zip(rows, capped) if c], tol)
    t = np.array(times) * 1e3
    print(f"\nCPU per case [ms], mean (max): solve + outputs {t[:, 0].mean():.1f} ({t[:, 0].max():.0f}), "
          f"before {t[:, 1].mean():.1f} ({t[:, 1].max():.0f}), after {t[:, 2].mean():.1f} ({t[:, 2].max():.0f})")


if __name__ == "__main__":
    main()
