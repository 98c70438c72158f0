"""A hanging sleeper: the ballast acts only after the gap has closed (non-linear support)."""

import dataclasses

import numpy as np
import pytest

import trackdeg as td
from trackdeg.transient import CI_TRANSIENT, HangingSleeper, solve_transient

NUMERICS = dataclasses.replace(CI_TRANSIENT, margin=10)
SPEED = 100 / 3.6


def _run(gap=None):
    hanging = [] if gap is None else [HangingSleeper(0.0, gap)]
    return solve_transient(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, SPEED, start=-6.0, stop=6.0, numerics=NUMERICS,
                           hanging_sleepers=hanging)


@pytest.fixture(scope="module")
def runs():
    return {gap: _run(gap) for gap in (None, 0.0, 0.5e-3, 1.0)}


def test_energy_balance_closes(runs):
    for s in runs.values():
        assert abs(s.energy_residual) < 1e-3


def test_zero_gap_is_nearly_the_uniform_track(runs):
    # only the (unloaded) uplift of sleepers far from the wheel differs: no ballast tension
    i = np.argmin(np.abs(runs[None].sleeper_x))
    near = slice(i - 2, i + 3)
    ratio = runs[0.0].sleeper_energy_per_unit_damping[near] / runs[None].sleeper_energy_per_unit_damping[near]
    np.testing.assert_allclose(ratio, 1.0, atol=0.03)


def test_a_sleeper_that_never_lands_dissipates_nothing_and_loads_its_neighbours(runs):
    s, base = runs[1.0], runs[None]
    i = np.argmin(np.abs(s.sleeper_x))
    assert s.sleeper_energy_per_unit_damping[i] == 0.0
    e, e_base = s.sleeper_energy_per_unit_damping, base.sleeper_energy_per_unit_damping
    assert np.all(e[[i - 1, i + 1]] > 1.2 * e_base[[i - 1, i + 1]])
    # a small gap lies in between: the sleeper lands, but dissipates less than when supported
    e_small = runs[0.5e-3].sleeper_energy_per_unit_damping[i]
    assert 0 < e_small < base.sleeper_energy_per_unit_damping[i]


def test_bad_hanging_input():
    with pytest.raises(ValueError, match="gap"):
        HangingSleeper(0.0, -1e-3)
    with pytest.raises(ValueError, match="hanging"):
        solve_transient(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, SPEED, start=-6.0, stop=6.0, numerics=NUMERICS,
                        hanging_sleepers=[HangingSleeper(500.0, 1e-3)])


def test_hanging_sleeper_profile_study_sheds_load_to_the_neighbours():
    """The study behind the book's section: a sleeper hanging higher than it ever deflects dissipates
    nothing, its two neighbours take more than on the uniform track, sleepers far away are unchanged."""
    from trackdeg.transient import hanging_sleeper_profiles

    ds = hanging_sleeper_profiles(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, 100.0, [1.0], numerics=NUMERICS)
    ratio = (ds.energy / ds.energy_uniform).sel(gap=1.0)
    assert float(ratio.sel(x=0.0)) < 1e-6
    assert float(ratio.sel(x=-0.6)) > 1.2 and float(ratio.sel(x=0.6)) > 1.2
    np.testing.assert_allclose(ratio.where(np.abs(ratio.x) > 2.5, drop=True), 1.0, atol=0.05)
    assert abs(float(ds.energy_residual.max())) < 1e-3
    for name in list(ds.data_vars) + list(ds.coords):
        assert {"units", "long_name"} <= set(ds[name].attrs)
