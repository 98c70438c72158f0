"""The convergence log: warnings recorded and worded, other warnings untouched."""

import warnings

import pytest

import trackdeg as td


def test_log_records_every_convergence_warning_and_words_them(monkeypatch):
    shown = []
    monkeypatch.setattr(warnings, "showwarning", lambda message, *args, **kw: shown.append(str(message)))
    log = td.record_convergence()
    try:
        for _ in range(2):
            td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, 0.5)  # N_t capped: estimate above 1e-4
        warnings.warn("something else", UserWarning, stacklevel=1)
    finally:
        log.stop()
    assert shown == ["something else"], "other warnings are shown as before"
    (row,) = log.table()  # the two solves' shortfalls in one row, with the truncation to raise
    assert row["cases over tolerance"] == 2 and row["to converge, raise"] == "Numerics.max_harmonics"
    assert row["worst case"] == "1.8 km/h" and "| $E_b/c_b$ | 2 |" in log.report()


def test_empty_log_says_every_result_converged():
    log = td.record_convergence()
    try:
        td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, 140 / 3.6)
    finally:
        log.stop()
    assert log.messages == log.shortfalls == [] and log.report().startswith("No solve and no sweep")


def test_stopped_log_shows_warnings_again():
    log = td.record_convergence()
    log.stop()
    with pytest.warns(td.ConvergenceWarning):
        td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, 0.5)
    assert log.messages == log.shortfalls == []


def test_sweep_shortfalls_are_tabulated_with_their_worst_case():
    """Two sweeps over a low speed: the table adds their cases, keeps the largest estimate and says
    where it is (km/h and the parameter that differs from the design), in per cent."""
    log = td.record_convergence()
    try:
        grid = td.sweep(speed_kmh=[3.0, 140.0], ballast_stiffness=[50e6, 200e6], client="serial")
        single = td.sweep(speed_kmh=[3.0, 140.0], client="serial")
    finally:
        log.stop()
    tol = td.DEFAULT_NUMERICS.tolerance
    over = int((grid.error_estimate > tol).sum() + (single.error_estimate > tol).sum())
    assert over > 0, "3 km/h with N_t capped must exceed the tolerance"
    (row,) = log.table()
    assert row["result"] == "$E_b/c_b$"
    assert row["cases over tolerance"] == over
    worst = float(max(grid.error_estimate.max(), single.error_estimate.max()))
    assert row["largest estimate"] == f"{100 * worst:.2g} %" and row["tolerance"] == "0.01 %"
    at = grid.error_estimate.where(grid.error_estimate == grid.error_estimate.max(), drop=True)
    if worst == float(grid.error_estimate.max()):
        assert row["worst case"].startswith(f"{float(at.speed_kmh[0]):.4g} km/h")
        if float(at.ballast_stiffness[0]) != td.NOMINAL_TRACK.ballast_stiffness:
            assert f"{float(at.ballast_stiffness[0]) / 1e6:.4g} MN/m" in row["worst case"]
    assert "| $E_b/c_b$ |" in log.report()
