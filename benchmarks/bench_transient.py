"""CPU time of one time-domain case against the frequency-domain solver (run: python benchmarks/bench_transient.py)."""

import time

import trackdeg as td
from trackdeg import transient


def main(repeat: int = 3):
    v = 140 / 3.6
    for name, numerics in (("reference", transient.DEFAULT_TRANSIENT), ("CI", transient.CI_TRANSIENT)):
        times, e = [], None
        for _ in range(repeat):
            s = transient.solve_transient(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, v, numerics=numerics)
            times.append(s.cpu_time)
            e = s.energy_per_unit_damping
        print(f"time domain, {name}: min CPU {min(times):.2f} s over {repeat}, E_b/c_b = {e:.6e} m2/s")
    t0 = time.process_time()
    for _ in range(repeat):
        e = td.energy_per_unit_damping(td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, v))
    print(f"frequency domain: mean CPU {(time.process_time() - t0) / repeat:.3f} s, E_b/c_b = {e:.6e} m2/s")


if __name__ == "__main__":
    main()
