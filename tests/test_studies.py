"""Tests for trackdeg.paper.studies (helpers of the "model" and "stiffness" chapters)."""

from __future__ import annotations

import numpy as np
import pytest

import trackdeg as td
from trackdeg.paper import measures, studies

TRACK, WHEEL = td.NOMINAL_TRACK, td.NOMINAL_WHEEL


def _has_metadata(ds):
    return all({"units", "long_name"} <= set(v.attrs) for v in ds.variables.values())


def test_harmonics_convergence_matches_direct_solve():
    v = 200 / 3.6
    conv = studies.harmonics_convergence(TRACK, WHEEL, v, [3, 7, 12], beams=("timoshenko",))
    direct = td.energy_per_unit_damping(td.solve(TRACK, WHEEL, v, numerics=td.Numerics(harmonics=7), warn=False))
    assert float(conv.energy_per_unit_damping.sel(beam="timoshenko", harmonics=7)) == pytest.approx(direct, rel=1e-12)
    assert float(conv.relative_difference.sel(beam="timoshenko", harmonics=12)) == 0.0
    assert list(conv.terms.values) == [7, 15, 25]
    assert _has_metadata(conv)


def test_doubling_check_small_changes():
    check = studies.doubling_check(TRACK, WHEEL, [140 / 3.6], samples=64)
    assert float(check.change_energy.max()) < 1e-3
    assert float(check.change_deflection.max()) < 1e-3
    assert int(check.harmonics[0]) == td.solve(TRACK, WHEEL, 140 / 3.6).harmonic_index.max()
    assert _has_metadata(check)


def test_history_dataset_consistent_with_solution():
    sol = td.solve(TRACK, WHEEL, 140 / 3.6)
    hist = studies.history_dataset(sol, samples=50)
    assert np.allclose(hist.contact_force, sol.contact_force_history(hist.time.values))
    # mean contact force over a period is the static load
    assert float(hist.contact_force.mean()) == pytest.approx(WHEEL.wheel_load, rel=1e-9)
    assert _has_metadata(hist)
    with pytest.raises(ValueError):
        studies.history_dataset(td.solve(TRACK, WHEEL, 0.0))


def test_receptance_dataset_zero_mass_is_free_track():
    f = np.array([50.0, 300.0, 900.0])
    rec = studies.receptance_dataset(TRACK, f, wheel_masses=(0.0, 900.0), positions=("midspan",), sleepers=40)
    free = td.receptance(TRACK, f, "midspan", sleepers=40)
    loaded = td.receptance(TRACK, f, "midspan", wheel=WHEEL, sleepers=40)
    assert np.allclose(rec.receptance.sel(position="midspan", wheel_mass=0.0), free)
    assert np.allclose(rec.receptance.sel(position="midspan", wheel_mass=900.0), loaded)
    assert _has_metadata(rec)


def test_peak_frequency_interior_and_edge():
    def lorentz(f):
        return 1.0 / (1.0 + ((np.asarray(f) - 123.4) / 5.0) ** 2)

    assert studies.peak_frequency(lorentz, (100.0, 150.0)) == pytest.approx(123.4, abs=1e-2)
    assert np.isnan(studies.peak_frequency(lorentz, (130.0, 200.0)))


def test_boef_stiffness_formula():
    k = TRACK.support_static_stiffness / TRACK.sleeper_spacing
    beta = (k / (4 * TRACK.bending_stiffness)) ** 0.25
    assert studies.beam_on_elastic_foundation_stiffness(TRACK) == pytest.approx(2 * k / beta)
    # the smeared Euler beam is close to the discrete Euler track
    k_st = td.static_stiffness(TRACK, TRACK.sleeper_spacing / 2, beam="euler")
    assert studies.beam_on_elastic_foundation_stiffness(TRACK) == pytest.approx(k_st, rel=0.05)


def test_peak_speed_and_level_effects():
    speeds = np.array([60.0, 100.0, 200.0]) / 3.6
    ds = td.one_at_a_time(TRACK, WHEEL, speeds, table={"wheel_mass": (600.0, 900.0, 1200.0)})
    peaks = measures.peak_speed(ds["energy_per_unit_damping"])
    assert set(peaks.dims) == {"parameter", "level"}
    assert peaks.attrs["units"] == "m s-1"
    eff = studies.level_effects(ds, ["energy_per_unit_damping"], [100 / 3.6])
    x = ds.energy_per_unit_damping.sel(parameter="wheel_mass", speed=100 / 3.6)
    expected = (x.sel(level="upper") - x.sel(level="lower")) / x.sel(level="nominal")
    assert float(eff.energy_per_unit_damping.sel(parameter="wheel_mass").squeeze()) == pytest.approx(float(expected))
    assert "level" not in eff.coords


def test_dynamic_stiffness_dataset_matches_package():
    sol = td.solve(TRACK, WHEEL, 140 / 3.6)
    kd = studies.dynamic_stiffness_dataset(sol, samples=64)
    t, k1, k2 = td.dynamic_stiffness(sol, 64)
    assert np.allclose(kd.k_dyn1, k1) and np.allclose(kd.k_dyn2, k2)
    assert _has_metadata(kd)


def test_variant_resonances_nominal_matches_first_resonance():
    res = studies.variant_resonances(TRACK, WHEEL, sleepers=30)
    ref = td.first_resonance(TRACK, wheel=WHEEL, sleepers=30, bracket=(10.0, 300.0))
    assert float(res.sel(parameter="ballast_stiffness", level="nominal")) == pytest.approx(ref)
    # a stiffer ballast raises the first wheel/track resonance
    assert float(res.sel(parameter="ballast_stiffness", level="upper")) > ref
    assert res.attrs["units"] == "Hz"


def test_pinned_pinned_study_finds_the_mode_at_its_closed_form_and_the_wheel_at_a_node_leaves_it():
    pp = studies.pinned_pinned_study(TRACK, WHEEL, np.array([50.0, 500.0]), sleepers=30)
    closed = td.pinned_pinned_closed_form(TRACK, "timoshenko")
    assert float(pp.pinned_pinned_closed_form_timoshenko) == pytest.approx(closed)
    assert float(pp.pinned_pinned_frequency) == pytest.approx(closed, rel=0.01)  # nearly rigid supports
    # the wheel above a sleeper stands at a node of the mode: the peak stays (Appendix A, literal eq A.6)
    assert float(pp.pinned_pinned_wheel_at_sleeper) == pytest.approx(float(pp.pinned_pinned_frequency), rel=0.01)
    assert float(pp.bracket_low) < closed < float(pp.bracket_high)
    assert float(pp.height_ratio_doubled_sleepers) > 1.0  # undamped mode: height grows with the modelled length
    assert pp.receptance_wheel_at_sleeper.shape == (2,) and pp.receptance_wheel_at_sleeper.attrs["units"] == "m N-1"


def test_first_resonances_drop_with_the_wheel_mass():
    res = studies.first_resonances(TRACK, WHEEL, [0.0, 600.0, 1200.0], positions=("sleeper",), sleepers=30)
    assert res.dims == ("position", "wheel_mass") and res.attrs["units"] == "Hz"
    f = res.sel(position="sleeper").values
    assert f[0] > f[1] > f[2] > 0  # a heavier wheel bouncing on the same track stiffness
