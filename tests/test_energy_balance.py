"""Work done by the moving load equals the energy dissipated in pads and ballast."""

import numpy as np
import pytest

import trackdeg as td

CASES = [(td.NOMINAL_TRACK, 80.0), (td.NOMINAL_TRACK, 250.0),
         (td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, ballast_stiffness=200e6)[0], 155.0),
         (td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, pad_stiffness=30e6)[0], 300.0)]


@pytest.mark.parametrize("beam", ["timoshenko", "euler"])
@pytest.mark.parametrize("track,kmh", CASES)
def test_load_work_equals_pad_plus_ballast_dissipation(track, kmh, beam):
    balance = td.energy_balance(td.solve(track, td.NOMINAL_WHEEL, kmh / 3.6, beam=beam))
    assert balance.work > 0 and balance.pad > 0 and balance.ballast > 0
    assert abs(balance.relative_residual) < 1e-6


@pytest.mark.parametrize("track,kmh", CASES[:3])
def test_one_support_per_passage_equals_all_supports_per_period(track, kmh):
    # eq (43) and NOTES.md: by periodicity, sum_i int_0^T c_b v_i(t)^2 dt = int c_b v_0(t)^2 dt.
    # Here the left side is a direct time-domain sum over sleepers of the sleeper velocity histories.
    sol = td.solve(track, td.NOMINAL_WHEEL, kmh / 3.6)
    n = 400
    t = (np.arange(n) + 0.5) * sol.period / n
    total = 0.0
    for i in range(-12, 13):
        v = sol.sleeper_history(t, sleeper=i, velocity=True)
        total += np.sum(v**2) * sol.period / n
    assert total == pytest.approx(td.energy_per_unit_damping(sol), rel=2e-3)


def test_no_ballast_damping_no_ballast_dissipation():
    track, _ = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, ballast_damping=0.0)
    sol = td.solve(track, td.NOMINAL_WHEEL, 40.0, warn=False)
    assert td.ballast_dissipation(sol) == 0.0
    assert td.energy_balance(sol).relative_residual == pytest.approx(0.0, abs=1e-6)
