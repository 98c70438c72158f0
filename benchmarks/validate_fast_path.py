#!/usr/bin/env python3
"""Validation of the default truncations against a refined solve (every truncation doubled).

Random Table 1 designs (each parameter uniform between its lower and upper level,
pad stiffness and damping log-uniform, the rail interpolated between the two
paper profiles), each at one random speed in 40-300 km/h (below 0.9 of its
critical speed), and the nominal track at 20-300 km/h. For every case it prints
nothing; at the end the largest relative difference of each output between
``Numerics()`` and ``Numerics().doubled()``, the largest error estimate, and how
often the estimate bounded the difference.

Usage: ``python benchmarks/validate_fast_path.py [--designs 200] [--seed 2026]``.
Run on demand; it takes a few minutes on one core.
"""

from __future__ import annotations

import argparse
import os
import time
import warnings

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402

import trackdeg as td  # noqa: E402
from trackdeg import accuracy  # noqa: E402

LOG_UNIFORM = ("pad_stiffness", "pad_damping")


def random_design(rng):
    """A random Table 1 track and wheel."""
    values = {}
    for name, (lower, _, upper) in td.TABLE1.items():
        u = rng.uniform()
        values[name] = lower * (upper / lower) ** u if name in LOG_UNIFORM else lower + (upper - lower) * u
    u = rng.uniform()
    a, b = td.RAIL_PROFILES["54E1 (paper)"], td.RAIL_PROFILES["60E1 (paper)"]
    for key in ("bending_stiffness", "mass_per_length"):
        values[key] = a[key] + (b[key] - a[key]) * u
    return td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, **values)


def compare(track, wheel, speed, numerics):
    """Relative difference of each output to the doubled solve, and its error estimate."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", td.ConvergenceWarning)
        base = td.solve(track, wheel, speed, numerics=numerics)
        fine = td.solve(track, wheel, speed, numerics=numerics.doubled())
    out = {}
    est = accuracy.output_errors(base)
    values = [{"energy_per_unit_damping": td.energy_per_unit_damping(s), **accuracy.waveform_outputs(s)}
              for s in (base, fine)]
    for name in values[0]:
        diff = abs(values[0][name] / values[1][name] - 1) if values[1][name] else 0.0
        tol = numerics.tolerance if name in accuracy.ENERGY_OUTPUTS else numerics.waveform_tolerance
        out[name] = (diff, est[name], tol)
    return out


def summarise(label, rows):
    print(f"\n{label}: {len(rows)} cases")
    print(f"{'output':>32} {'tol':>6} {'max diff':>9} {'median':>9} {'est>=diff':>9} {'>tol':>5} "
          f"{'unflagged':>9} {'false alarm':>11}  {'max diff unflagged':>18} {'factor needed':>13}")
    for name in rows[0]:
        diff, est, tol = (np.array([r[name][k] for r in rows]) for k in range(3))
        over, flagged = diff > tol, est > tol
        quiet = diff[~flagged].max() if (~flagged).any() else 0.0
        # the factor by which the estimates would have to grow to flag every case over tolerance
        factor = max(1.0, (tol[over] / np.maximum(est[over], 1e-300)).max()) if over.any() else 1.0
        print(f"{name:>32} {tol[0]:6.0e} {diff.max():9.1e} {np.median(diff):9.1e} {np.mean(est >= diff):9.0%} "
              f"{over.sum():5d} {(over & ~flagged).sum():9d} {(flagged & ~over).sum():11d}  {quiet:18.1e} "
              f"{factor:13.2f}")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--designs", type=int, default=200)
    p.add_argument("--seed", type=int, default=2026)
    args = p.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    numerics = td.DEFAULT_NUMERICS
    print(f"trackdeg {td.__version__}; {numerics}")
    t0 = time.process_time()
    rows, worst = [], (0.0, None)
    for i in range(args.designs):
        track, wheel = random_design(rng)
        kmh = rng.uniform(40.0, min(300.0, 0.9 * 3.6 * td.critical_speed(track)))
        rows.append(compare(track, wheel, kmh / 3.6, numerics))
        e = rows[-1]["energy_per_unit_damping"][0]
        if e > worst[0]:
            worst = (e, (i, round(kmh, 1), td.parameters_dict(track, wheel)))
    summarise("random Table 1 designs, 40-300 km/h", rows)
    print(f"worst E_b/c_b case: {worst[0]:.1e} at design {worst[1]}")
    nominal = [compare(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, kmh / 3.6, numerics) for kmh in range(20, 301, 10)]
    summarise("nominal track, 20-300 km/h", nominal)
    print(f"\nCPU time {time.process_time() - t0:.0f} s")


if __name__ == "__main__":
    main()
