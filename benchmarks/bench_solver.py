"""Benchmark: one E_b/c_b evaluation and a 300-speed sweep of the nominal track, one core.

Run on demand (not part of the test suite):

    OPENBLAS_NUM_THREADS=1 .venv/bin/python benchmarks/bench_solver.py

Prints the CPU time (time.process_time: the machine may be shared) of one
evaluation, solve + E_b/c_b at the default truncation, best of several repeats,
at 20/80/140/300 km/h; the time of a 300-speed sweep 0-300 km/h (best of
three); an estimate of a 2^20-case Sobol sample on two cores from the per-case
cost at 140 km/h; and the share of the time of each stage (cProfile).
"""

import os

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")

import cProfile  # noqa: E402
import pstats  # noqa: E402
import time  # noqa: E402
import warnings  # noqa: E402

import numpy as np  # noqa: E402

import trackdeg as td  # noqa: E402


def cpu_time(fn, repeat=7, inner=10):
    """Best CPU time of ``fn`` [s] over ``repeat`` rounds of ``inner`` calls."""
    fn()
    best = np.inf
    for _ in range(repeat):
        t0 = time.process_time()
        for _ in range(inner):
            fn()
        best = min(best, (time.process_time() - t0) / inner)
    return best


def evaluation(track, wheel, v, beam="timoshenko"):
    return td.energy_per_unit_damping(td.solve(track, wheel, v, beam=beam, warn=False))


def main():
    track, wheel = td.NOMINAL_TRACK, td.NOMINAL_WHEEL
    print(f"trackdeg {td.__version__}, numpy {np.__version__}, one BLAS thread, "
          f"load average {os.getloadavg()[0]:.1f}")
    print("\nsingle evaluation (solve + E_b/c_b), CPU time, best of 7 x 10:")
    print(f"{'speed km/h':>10} {'beam':>11} {'N_t':>4} {'nodes':>6} {'CPU ms':>8}")
    for beam in ("timoshenko", "euler"):
        for kmh in (20, 80, 140, 300):
            sol = td.solve(track, wheel, kmh / 3.6, beam=beam, warn=False)
            t = cpu_time(lambda kmh=kmh, beam=beam: evaluation(track, wheel, kmh / 3.6, beam))
            print(f"{kmh:>10} {beam:>11} {sol.harmonic_index.size // 2:>4} {sol.xi.size:>6} {1e3 * t:>8.2f}")
    speeds = np.linspace(0, 300, 300) / 3.6
    sweep = cpu_time(lambda: [evaluation(track, wheel, v) for v in speeds], repeat=3, inner=1)
    print(f"\n300-speed sweep 0-300 km/h (Timoshenko): {sweep:.2f} s CPU")
    per_case = cpu_time(lambda: evaluation(track, wheel, 140 / 3.6))
    print(f"2^20 cases at 140 km/h on 2 cores at this per-case cost: {2**20 * per_case / 2 / 60:.1f} min "
          f"({2 / per_case:.0f} cases/s), before any sweep overhead")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        prof = cProfile.Profile()
        prof.enable()
        for v in speeds:
            evaluation(track, wheel, v)
        prof.disable()
    print("\nwhere the time goes (0-300 km/h sweep, cProfile, top 10 by own time):")
    pstats.Stats(prof).sort_stats("tottime").print_stats(10)


if __name__ == "__main__":
    main()
