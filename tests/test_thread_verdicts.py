"""Convergence verdicts land with their own case when cases run concurrently in threads.

``warnings.catch_warnings`` swaps process-wide state, so a per-case capture in threads
(a threaded Dask worker, a ThreadPoolExecutor around ``evaluate``) loses warnings or files
them under another case. The verdicts are return values instead (issue 12, warning capture).
"""

from __future__ import annotations

import warnings
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

import trackdeg as td
from trackdeg.sweeps.cases import NOT_CONVERGED, OK, evaluate_case, evaluate_chunk

SLOW_KMH, FAST_KMH = 10.0, 140.0
"""At 10 km/h the default harmonics do not suffice for E_b/c_b (N_t capped); at 140 km/h they do."""


def _expected(kmh):
    sol = td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, kmh / 3.6, warn=False)
    return bool(max(sol.error_estimates.values()) > sol.numerics.tolerance)


def test_the_two_speeds_differ_in_their_verdict():
    assert _expected(SLOW_KMH) and not _expected(FAST_KMH)


def test_chunks_in_threads_keep_their_own_verdicts():
    pattern = [SLOW_KMH, FAST_KMH] * 12
    rng = np.random.default_rng(3)
    rng.shuffle(pattern)
    args = [(i, i, td.NOMINAL_TRACK, td.NOMINAL_WHEEL, kmh / 3.6, [], np.zeros((1, 0)),
             ("energy_per_unit_damping",), "timoshenko", td.DEFAULT_NUMERICS) for i, kmh in enumerate(pattern)]
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # nothing may leak out of a case as a warning
        with ThreadPoolExecutor(4) as pool:
            results = list(pool.map(lambda a: evaluate_chunk(*a), args))
    for kmh, r in zip(pattern, results):
        assert r.status[0] == (NOT_CONVERGED if kmh == SLOW_KMH else OK), (kmh, r.convergence)
        assert (f"at speed {kmh / 3.6:g} m/s" in r.convergence) == (kmh == SLOW_KMH), (kmh, r.convergence)


def test_evaluate_case_in_threads_returns_each_case_its_messages():
    speeds = [SLOW_KMH, FAST_KMH] * 8
    with ThreadPoolExecutor(4) as pool:
        out = list(pool.map(lambda kmh: evaluate_case(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, kmh / 3.6,
                                                      ["energy_per_unit_damping"]), speeds))
    for kmh, (_, messages) in zip(speeds, out):
        assert bool(messages) == (kmh == SLOW_KMH)
        assert all(f"{kmh / 3.6:g} m/s" in m and "Numerics." in m for m in messages)


def test_threaded_dask_sweep_flags_the_right_cases():
    distributed = pytest.importorskip("distributed")
    speeds = [SLOW_KMH, FAST_KMH, SLOW_KMH, FAST_KMH, FAST_KMH, SLOW_KMH, FAST_KMH, SLOW_KMH]
    with distributed.Client(processes=False, n_workers=1, threads_per_worker=4, dashboard_address=None) as client:
        with pytest.warns(td.ConvergenceWarning, match="4 of 8 cases have an error estimate above the tolerance"):
            ds = td.sweep(speed_kmh=speeds, client=client, chunk_size=1)
    flagged = ds.error_estimate.values > td.DEFAULT_NUMERICS.tolerance
    assert list(flagged) == [kmh == SLOW_KMH for kmh in speeds]


def test_public_evaluate_still_warns():
    with pytest.warns(td.ConvergenceWarning, match="energy_per_unit_damping.*Numerics"):
        td.evaluate(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, SLOW_KMH / 3.6, ["energy_per_unit_damping"])
