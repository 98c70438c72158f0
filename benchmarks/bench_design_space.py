#!/usr/bin/env python3
"""Benchmark of design-space sweeps: cases per second on 1 and 2 cores, peak memory, and the
time of a one-million-case Sobol sample extrapolated from it.

A sample of ``--cases`` design points (the first rows of the Saltelli sample of the Table 1
factors used by the sensitivity chapter) is run at one speed

1. in-process, one core (``client="serial"``);
2. on a dask.distributed LocalCluster with 1 worker process, then with 2 worker processes
   (the cluster is started before timing: this is the distributed path, the same as a remote
   cluster handed to ``sweep`` as a Client or a scheduler address), with
   :func:`trackdeg.design_space.worker_environment`, and once more with Dask's default worker
   environment, whose ``MALLOC_TRIM_THRESHOLD_`` slows the solver down;
3. through the default path, ``client=None``, which starts and stops a temporary local
   cluster with one worker per core (start-up included in the time);
4. as 3 with a store on disk (chunk files + consolidation), to show the cost of resumability.

Usage: ``python benchmarks/bench_design_space.py [--cases 10000] [--speed-kmh 140]``.
This is a benchmark, not a test: the figures depend on the machine and its load.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import resource
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np


def _maxrss_mib(who=resource.RUSAGE_SELF) -> float:
    return resource.getrusage(who).ru_maxrss / 1024  # Linux: KiB


def _worker_maxrss():
    import resource as r

    return r.getrusage(r.RUSAGE_SELF).ru_maxrss / 1024


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", type=int, default=10_000)
    p.add_argument("--speed-kmh", type=float, default=140.0)
    args = p.parse_args(argv)

    import trackdeg as td
    from distributed import Client, LocalCluster
    from trackdeg import design_space, sensitivity as se

    factors = se.design_factors()
    k = len(factors)
    n_base = 1 << int(np.ceil(np.log2(args.cases / (2 * k + 2))))
    u = se.sobol_sample(factors, n_base)[: args.cases]
    cases = se.factor_cases(factors, u)
    kw = dict(cases=cases, speed_kmh=args.speed_kmh, progress=False)
    rows = []

    def timed(label, cores, fn):
        t0 = time.perf_counter()
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", td.ConvergenceWarning)
            ds = fn()
        dt = time.perf_counter() - t0
        rows.append((label, cores, dt, args.cases / dt))
        print(f"  {label}: {dt:.1f} s", file=sys.stderr, flush=True)
        return ds

    print(f"{args.cases} cases at {args.speed_kmh:g} km/h, {os.cpu_count()} cores, "
          f"load average {os.getloadavg()[0]:.1f}", file=sys.stderr)
    ref = timed("in-process (client='serial')", 1, lambda: td.sweep(client="serial", **kw))
    serial_rss = _maxrss_mib()
    worker_rss = []
    for n, env in ((1, True), (2, True), (2, False)):
        context = design_space.worker_environment() if env else contextlib.nullcontext()
        label = "" if env else ", dask's default worker env (MALLOC_TRIM_THRESHOLD_)"
        with context, LocalCluster(n_workers=n, threads_per_worker=1, processes=True,
                                   dashboard_address=None) as cluster, Client(cluster) as client:
            ds = timed(f"LocalCluster, {n} worker(s), started beforehand{label}", n,
                       lambda: td.sweep(client=client, **kw))
            worker_rss += list(client.run(_worker_maxrss).values())
        np.testing.assert_allclose(ds.energy_per_unit_damping, ref.energy_per_unit_damping, rtol=1e-12)
    timed("default client=None (temporary local cluster, start-up included)", 2,
          lambda: td.sweep(n_workers=2, **kw))
    with tempfile.TemporaryDirectory() as tmp:
        ds = timed("default + store on disk (chunk files, consolidation)", 2,
                   lambda: td.sweep(n_workers=2, store=Path(tmp) / "bench.nc", **kw))
        size = (Path(tmp) / "bench.nc").stat().st_size / 1024
    np.testing.assert_allclose(ds.energy_per_unit_damping, ref.energy_per_unit_damping, rtol=1e-12)

    million = 65536 * (2 * k + 2)  # Saltelli sample with second order, N = 2^16
    print()
    print(f"Design-space sweep benchmark: {args.cases} cases (Saltelli rows of the {k} Table 1 factors) "
          f"at {args.speed_kmh:g} km/h, chunk size {ds.attrs['chunk_size']}")
    print(f"| run | cores | time (s) | cases/s | 1M-case Sobol sample ({million:,} runs), h |")
    print("|---|---|---|---|---|")
    for label, cores, dt, rate in rows:
        print(f"| {label} | {cores} | {dt:.1f} | {rate:.0f} | {million / rate / 3600:.2f} |")
    one = rows[1][3]
    two = rows[2][3]
    print()
    print(f"speed-up 1 -> 2 workers: {two / one:.2f}x (parallel efficiency {two / one / 2:.0%})")
    print(f"peak memory: client process {serial_rss:.0f} MiB (in-process run included), "
          f"worker processes {max(worker_rss):.0f} MiB each at most; stored result {size:.0f} KiB")
    print(f"load average at the end: {os.getloadavg()[0]:.1f} (the machine is shared; figures vary)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
