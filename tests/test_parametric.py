"""The one-at-a-time study and sweeps: labelled, savable, and equal to single-case calls."""

import numpy as np
import pytest

import trackdeg as td
from trackdeg.io import load_results, save_results

SPEEDS = np.array([60.0, 200.0]) / 3.6


@pytest.fixture(scope="module")
def study():
    return td.one_at_a_time(speeds=SPEEDS)


def test_one_at_a_time_values_equal_single_cases(study):
    track, wheel = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, ballast_stiffness=200e6)
    single = td.energy_per_unit_damping(td.solve(track, wheel, SPEEDS[1]))
    got = study.energy_per_unit_damping.sel(parameter="ballast_stiffness", level="upper").isel(speed=1)
    assert float(got) == pytest.approx(single, rel=1e-12)
    rail = td.energy_per_unit_damping(td.solve(td.rail_profile("60E1 (paper)"), td.NOMINAL_WHEEL, SPEEDS[0]))
    got = study.energy_per_unit_damping.sel(parameter="rail_profile", level="upper").isel(speed=0)
    assert float(got) == pytest.approx(rail, rel=1e-12)


def test_every_variable_is_labelled_and_the_study_saves(study, tmp_path):
    for name, var in {**study.data_vars, **study.coords}.items():
        assert {"units", "long_name"} <= set(var.attrs), name
    path = save_results(study, tmp_path / "oat.nc", parameters={"speeds": "test"})
    back = load_results(path)
    assert np.allclose(back.energy_per_unit_damping, study.energy_per_unit_damping)


def test_parameter_grid_is_labelled():
    grid = td.parameter_grid(name="ballast_stiffness", values=[30e6, 120e6], speeds=SPEEDS)
    assert grid.energy_per_unit_damping.dims == ("ballast_stiffness", "speed")
    assert grid.energy_per_unit_damping.attrs["units"] == "m2 s-1"
    assert grid.ballast_stiffness.attrs["units"] == "N m-1"


def test_one_at_a_time_is_built_around_the_given_track():
    track, wheel = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, ballast_stiffness=100e6,
                                      sleeper_spacing=0.65)
    ds = td.one_at_a_time(track, wheel, SPEEDS[:1])
    lower, _, upper = td.TABLE1["ballast_stiffness"]
    assert td.level_values(ds, "ballast_stiffness").values.tolist() == [lower, 100e6, upper]
    assert td.level_values(ds, "ballast_stiffness").attrs["units"] == "N m-1"
    assert td.level_values(ds, "sleeper_spacing").sel(level="nominal") == 0.65
    nominal = td.energy_per_unit_damping(td.solve(track, wheel, SPEEDS[0]))
    for p in ds.parameter.values:   # every row's nominal level is the given design
        assert float(ds.energy_per_unit_damping.sel(parameter=p, level="nominal")[0]) == pytest.approx(nominal,
                                                                                                       rel=1e-12)
    assert ds.attrs["ballast_stiffness"] == 100e6 and ds.attrs["sleeper_spacing"] == 0.65
    assert "given" in ds.attrs["nominal_level"] and ds.attrs["track_name"] == "nominal, l_s = 0.65 m, k_b = 100 MN/m"


@pytest.mark.parametrize("speeds, match", [(80.0, "single value"), (np.arange(0, 10, -1.0), "non-empty"),
                                           ([10.0, -1.0], ">= 0"), (["a"], "numbers")])
def test_bad_speed_lists_are_refused(speeds, match):
    with pytest.raises(ValueError, match=match):
        td.speed_sweep(speeds=speeds)


def test_speed_sweep_refuses_bad_numerics():
    with pytest.raises(ValueError, match="numerics"):
        td.speed_sweep(speeds=SPEEDS, numerics="fast")
