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
    assert len(log.messages) == 2 and "max_harmonics" in log.messages[0]
    report = log.report()
    assert report.startswith("2 computations") and "(2 times)" in report


def test_empty_log_says_every_result_converged():
    log = td.record_convergence()
    try:
        td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, 140 / 3.6)
    finally:
        log.stop()
    assert log.messages == [] and log.report().startswith("Every result on this page met")


def test_stopped_log_shows_warnings_again():
    log = td.record_convergence()
    log.stop()
    with pytest.warns(td.ConvergenceWarning):
        td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, 0.5)
    assert log.messages == []
