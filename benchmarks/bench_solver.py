"""Benchmark: one E_b/c_b evaluation and a 300-speed sweep of the nominal track, one core.

Run on demand (not part of the test suite):

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_solver.py

Prints the median wall time of a single evaluation at several speeds (with the
truncation the defaults choose there), the time of a 300-speed sweep 0-300 km/h,
and the share of the time spent in each stage of the solver.
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import cProfile  # noqa: E402
import pstats  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402

import trackdeg as td  # noqa: E402


def _time(fn, repeat=15):
    fn()
    samples = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - t0)
    return statistics.median(samples)


def main():
    track, wheel = td.NOMINAL_TRACK, td.NOMINAL_WHEEL
    print(f"trackdeg {td.__version__}, numpy {np.__version__}, one BLAS thread")
    print("\nsingle evaluation (solve + E_b/c_b), median of 15:")
    print(f"{'speed km/h':>10} {'beam':>11} {'N_t':>4} {'nodes':>6} {'time ms':>8}")
    for beam in ("timoshenko", "euler"):
        for kmh in (20, 80, 140, 250, 300):
            sol = td.solve(track, wheel, kmh / 3.6, beam=beam)
            t = _time(lambda: td.energy_per_unit_damping(td.solve(track, wheel, kmh / 3.6, beam=beam)))
            print(f"{kmh:>10} {beam:>11} {sol.harmonic_index.size // 2:>4} {sol.xi.size:>6} {1e3 * t:>8.2f}")
    speeds = np.linspace(0, 300, 300) / 3.6
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for lo in (0.0, 40.0):
            sweep = np.linspace(lo, 300, 300) / 3.6
            t0 = time.perf_counter()
            for v in sweep:
                td.energy_per_unit_damping(td.solve(track, wheel, v))
            print(f"\n300-speed sweep {lo:g}-300 km/h (Timoshenko): {time.perf_counter() - t0:.2f} s")
        prof = cProfile.Profile()
        prof.enable()
        for v in speeds:
            td.energy_per_unit_damping(td.solve(track, wheel, v))
        prof.disable()
    print("\nwhere the time goes (0-300 km/h sweep, cProfile, top 8 by own time):")
    pstats.Stats(prof).sort_stats("tottime").print_stats(8)


if __name__ == "__main__":
    main()
