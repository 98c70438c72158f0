#!/usr/bin/env python3
"""Benchmark of design-space sweeps: cases per second in-process and on Dask workers, CPU time and
minor page faults per case, and the time of a one-million-case Sobol sample extrapolated from it.

A sample of ``--cases`` design points (the first rows of the Saltelli sample of the Table 1
factors used by the sensitivity chapter) is run at one speed

1. in-process, one core (``client="serial"``);
2. on a LocalCluster with one worker process (started before timing: the distributed path,
   the same as a remote cluster handed to ``sweep``), in three worker environments:
   Dask's default (``MALLOC_TRIM_THRESHOLD_=65536``), Dask's default without that variable
   (what trackdeg used before), and :func:`trackdeg.sweeps.worker_environment`
   (``MALLOC_MMAP_THRESHOLD_`` and ``MALLOC_TRIM_THRESHOLD_`` set high);
3. on a LocalCluster with two workers, and through the default path ``client=None``
   (a temporary cluster, start-up included), with and without a store on disk.

CPU time (``time.process_time`` of the process that solves) and minor page faults
(``ru_minflt``) per case are the figures to compare on a loaded machine; wall time is
given too. Usage: ``python benchmarks/bench_design_space.py [--cases 2000] [--speed-kmh 140]
[--quick]``. This is a benchmark, not a test: the figures depend on the machine and its load.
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


def _usage():
    r = resource.getrusage(resource.RUSAGE_SELF)
    return time.process_time(), r.ru_minflt, r.ru_maxrss / 1024


@contextlib.contextmanager
def _dask_env(kind):
    """The worker environment: "dask" (default), "untrimmed" (before) or "trackdeg" (now)."""
    import dask

    from trackdeg.sweeps import worker_environment

    if kind == "trackdeg":
        with worker_environment():
            yield
        return
    env = dict(dask.config.get("distributed.nanny.pre-spawn-environ", {}))
    if kind == "untrimmed":
        env.pop("MALLOC_TRIM_THRESHOLD_", None)
    with dask.config.set({"distributed.nanny.pre-spawn-environ": env}):
        yield


def _solve_here(kw):
    """Run a sweep in this thread; its CPU time and minor page faults (this thread only, so a
    worker's event loop, heartbeats and profiler are not counted)."""
    import trackdeg as td

    r0, t0 = resource.getrusage(resource.RUSAGE_THREAD).ru_minflt, time.thread_time()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", td.ConvergenceWarning)
        td.sweep(client="serial", **kw)
    return time.thread_time() - t0, resource.getrusage(resource.RUSAGE_THREAD).ru_minflt - r0


def per_thread(kw, n) -> None:
    """CPU time and faults per case of the solving thread: in-process and in one worker per environment."""
    from distributed import Client, LocalCluster

    _solve_here({**kw, "cases": {c: v[:8] for c, v in kw["cases"].items()}})  # warm up
    rows = [("in-process", *_solve_here(kw))]
    for env in ("dask", "untrimmed", "trackdeg"):
        with _dask_env(env), LocalCluster(n_workers=1, threads_per_worker=1, processes=True,
                                          dashboard_address=None) as cluster, Client(cluster) as client:
            client.submit(_solve_here, {**kw, "cases": {c: v[:8] for c, v in kw["cases"].items()}}).result()
            rows.append((f"1 worker, {env} environment", *client.submit(_solve_here, kw, pure=False).result()))
    print(f"\nSolving thread only, {n} cases: CPU ms/case and minor faults/case")
    print("| where | CPU ms/case | minor faults/case |\n|---|---|---|")
    for label, cpu, faults in rows:
        print(f"| {label} | {1e3 * cpu / n:.1f} | {faults / n:.0f} |")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--cases", type=int, default=2000)
    p.add_argument("--speed-kmh", type=float, default=140.0)
    p.add_argument("--quick", action="store_true", help="only in-process and the single-worker runs")
    p.add_argument("--thread-only", action="store_true",
                   help="only the solving thread's CPU time and page faults, in-process and in one worker")
    args = p.parse_args(argv)

    from distributed import Client, LocalCluster

    import trackdeg as td
    from trackdeg.sweeps import sensitivity as se

    factors = se.design_factors()
    k = len(factors)
    n_base = 1 << int(np.ceil(np.log2(max(2, args.cases / (2 * k + 2)))))
    cases = se.factor_cases(factors, se.sobol_sample(factors, n_base)[: args.cases])
    kw = dict(cases=cases, speed_kmh=args.speed_kmh, progress=False)
    n = args.cases
    if args.thread_only:
        per_thread(kw, n)
        return 0
    rows = []

    def record(label, cores, wall, cpu=None, faults=None):
        rows.append((label, cores, wall, n / wall, cpu, faults))
        extra = "" if cpu is None else f", {1e3 * cpu / n:.1f} ms CPU/case, {faults / n:.0f} faults/case"
        print(f"  {label}: {wall:.1f} s{extra}", file=sys.stderr, flush=True)

    def quiet(fn):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", td.ConvergenceWarning)
            return fn()

    print(f"{n} cases at {args.speed_kmh:g} km/h, {os.cpu_count()} cores, load average "
          f"{os.getloadavg()[0]:.1f}", file=sys.stderr)
    quiet(lambda: td.sweep(client="serial", **{**kw, "cases": {c: v[:8] for c, v in cases.items()}}))  # warm up
    cpu0, flt0, _ = _usage()
    t0 = time.perf_counter()
    ref = quiet(lambda: td.sweep(client="serial", **kw))
    wall = time.perf_counter() - t0
    cpu1, flt1, serial_rss = _usage()
    record("in-process (client='serial')", 1, wall, cpu1 - cpu0, flt1 - flt0)

    worker_rss = []
    for workers, env in ((1, "dask"), (1, "untrimmed"), (1, "trackdeg")) + (() if args.quick else ((2, "trackdeg"),)):
        with _dask_env(env), LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                          dashboard_address=None) as cluster, Client(cluster) as client:
            client.run(lambda: quiet(lambda: td.sweep(client="serial", speed=[30.0], ballast_stiffness=[5e7])))
            before = client.run(_usage)
            t0 = time.perf_counter()
            ds = quiet(lambda: td.sweep(client=client, **kw))
            wall = time.perf_counter() - t0
            after = client.run(_usage)
            worker_rss += [a[2] for a in after.values()]
        cpu = sum(after[w][0] - before[w][0] for w in after)
        faults = sum(after[w][1] - before[w][1] for w in after)
        label = {"dask": "Dask's default worker env (MALLOC_TRIM_THRESHOLD_=65536)",
                 "untrimmed": "Dask's env without MALLOC_TRIM_THRESHOLD_ (trackdeg before)",
                 "trackdeg": "trackdeg.sweeps.worker_environment (MALLOC_MMAP/TRIM_THRESHOLD_ set)"}[env]
        record(f"LocalCluster, {workers} worker(s), {label}", workers, wall, cpu, faults)
        np.testing.assert_allclose(ds.energy_per_unit_damping, ref.energy_per_unit_damping, rtol=1e-12)
    size = None
    if not args.quick:
        t0 = time.perf_counter()
        quiet(lambda: td.sweep(n_workers=2, **kw))
        record("default client=None (temporary local cluster, start-up included)", 2, time.perf_counter() - t0)
        with tempfile.TemporaryDirectory() as tmp:
            t0 = time.perf_counter()
            ds = quiet(lambda: td.sweep(n_workers=2, store=Path(tmp) / "bench.nc", **kw))
            record("default + store on disk (chunk files, consolidation)", 2, time.perf_counter() - t0)
            size = (Path(tmp) / "bench.nc").stat().st_size / 1024
        np.testing.assert_allclose(ds.energy_per_unit_damping, ref.energy_per_unit_damping, rtol=1e-12)

    million = 65536 * (2 * k + 2)  # Saltelli sample with second order, N = 2^16
    print(f"\nDesign-space sweep benchmark: {n} cases (Saltelli rows of the {k} Table 1 factors) at "
          f"{args.speed_kmh:g} km/h")
    print("| run | cores | wall (s) | cases/s | CPU ms/case | minor faults/case | "
          f"1M-case Sobol ({million:,} runs), h |")
    print("|---|---|---|---|---|---|---|")
    for label, cores, wall, rate, cpu, faults in rows:
        c = "" if cpu is None else f"{1e3 * cpu / n:.1f}"
        f = "" if faults is None else f"{faults / n:.0f}"
        print(f"| {label} | {cores} | {wall:.1f} | {rate:.1f} | {c} | {f} | {million / rate / 3600:.1f} |")
    print(f"\npeak memory: client process {serial_rss:.0f} MiB (in-process run included), worker processes "
          f"{max(worker_rss):.0f} MiB each at most" + (f"; stored result {size:.0f} KiB" if size else ""))
    print(f"load average at the end: {os.getloadavg()[0]:.1f} (the machine is shared; wall times vary, "
          "CPU time per case is the steadier figure)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
