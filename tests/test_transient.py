"""The time-domain model against the frequency-domain one, closed-form limits and invariants."""

import dataclasses

import numpy as np
import pytest

import trackdeg as td
from trackdeg.transient import (
    CI_TRANSIENT,
    PAD_FD_NUMERICS,
    BallastTransition,
    HarmonicIrregularity,
    RandomIrregularity,
    TransientNumerics,
    build_mesh,
    clamped_flexibility,
    clamped_load_deflection,
    element_matrices,
    hertz_coefficient,
    solve_transient,
)

TRACK, WHEEL = td.NOMINAL_TRACK, td.NOMINAL_WHEEL


@pytest.fixture(scope="module")
def nominal_140():
    return solve_transient(TRACK, WHEEL, 140 / 3.6, numerics=CI_TRANSIENT)


def test_timoshenko_element_is_the_exact_static_element():
    # closed-form stiffness of the Timoshenko element (e.g. Przemieniecki), against quadrature
    h = 0.05
    k, _ = element_matrices(TRACK, "timoshenko", h)
    ei, p = TRACK.bending_stiffness, 12 * TRACK.bending_stiffness / (TRACK.shear_stiffness * h**2)
    ref = ei / (h**3 * (1 + p)) * np.array([[12, 6 * h, -12, 6 * h],
                                             [6 * h, (4 + p) * h**2, -6 * h, (2 - p) * h**2],
                                             [-12, -6 * h, 12, -6 * h],
                                             [6 * h, (2 - p) * h**2, -6 * h, (4 + p) * h**2]])
    np.testing.assert_allclose(k, ref, rtol=1e-12, atol=1e-9 * np.abs(ref).max())


def test_clamped_flexibility_closed_forms():
    h = 0.1
    assert clamped_flexibility(TRACK, "euler", h, 0.5) == pytest.approx(h**3 / (192 * TRACK.bending_stiffness))
    # Timoshenko at midspan: bending plus two half-lengths in shear in parallel, h / (4 kAG)
    expected = h**3 / (192 * TRACK.bending_stiffness) + h / (4 * TRACK.shear_stiffness)
    assert clamped_flexibility(TRACK, "timoshenko", h, 0.5) == pytest.approx(expected, rel=1e-9)
    assert clamped_flexibility(TRACK, "timoshenko", h, 0.0) == 0.0


def test_clamped_load_deflection_closed_forms_reciprocity_and_point_limit():
    h, ei, kag = 0.1, TRACK.bending_stiffness, TRACK.shear_stiffness
    # uniform load on the whole clamped-clamped element: int w = h^5/(720 EI) (+ h^3/(12 kAG), shear)
    assert clamped_load_deflection(TRACK, "euler", h, 0, h, 0, h) == pytest.approx(h**5 / (720 * ei), rel=1e-12)
    assert clamped_load_deflection(TRACK, "timoshenko", h, 0, h, 0, h) == pytest.approx(
        h**5 / (720 * ei) + h**3 / (12 * kag), rel=1e-12)
    for beam in ("euler", "timoshenko"):
        # Maxwell-Betti: the load on [c, d] seen over [e, f] equals the load on [e, f] seen over [c, d]
        assert clamped_load_deflection(TRACK, beam, h, 0.01, 0.03, 0.05, 0.08) == pytest.approx(
            clamped_load_deflection(TRACK, beam, h, 0.05, 0.08, 0.01, 0.03), rel=1e-10)
        # a short patch: the point flexibility
        b = 1e-4
        assert clamped_load_deflection(TRACK, beam, h, 0.03, 0.03 + b, 0.03, 0.03 + b) / b**2 == pytest.approx(
            clamped_flexibility(TRACK, beam, h, (0.03 + b / 2) / h), rel=1e-3)


def _static_contact_flexibility(beam, position, elements_per_bay, contact_path):
    import scipy.sparse.linalg as spla
    mesh = build_mesh(TRACK, beam, -40, 81, elements_per_bay, 0, 0.0)
    first, nvec, local = mesh.load_vectors(np.array([position]), contact_path)
    dofs = first[0] + np.arange(nvec.shape[1])
    f = np.zeros(mesh.stiffness.shape[0])
    f[dofs] = nvec[0]
    u = spla.spsolve(mesh.stiffness.tocsc(), f)
    return nvec[0] @ u[dofs] + local[0]


@pytest.mark.parametrize("beam", ["timoshenko", "euler"])
@pytest.mark.parametrize("position", [0.0, 0.3, 0.13])
def test_finite_element_statics_match_the_influence_line(beam, position):
    """The FE track's static deflection under a point load equals eqs 46-52 (no mesh node at 0.13 m);
    the spread contact's differs by the spreading only, a second-order error in h."""
    exact = td.static_deflection(TRACK, 1.0, position, beam=beam)
    assert _static_contact_flexibility(beam, position, 6, "point") == pytest.approx(exact, rel=1e-6)
    errors = [abs(_static_contact_flexibility(beam, position, n, "spread") / exact - 1) for n in (6, 12, 24)]
    assert errors[-1] < 1e-3
    assert errors[2] < errors[0] / 8 or errors[0] < 1e-5  # second order (a point force above a sleeper)


@pytest.mark.parametrize("kmh", [80, 140, 250])
def test_energy_agrees_with_the_frequency_domain(kmh):
    """E_b/c_b of the CI discretisation within 0.1 % of the frequency-domain solver (book: verification)."""
    fd = td.energy_per_unit_damping(td.solve(TRACK, WHEEL, kmh / 3.6))
    td_ = solve_transient(TRACK, WHEEL, kmh / 3.6, numerics=CI_TRANSIENT).energy_per_unit_damping
    assert td_ == pytest.approx(fd, rel=1e-3)


@pytest.mark.parametrize("beam,ballast", [("euler", 50e6), ("timoshenko", 30e6), ("euler", 200e6)])
def test_other_tracks_agree_with_the_frequency_domain(beam, ballast):
    track, wheel = td.with_parameters(TRACK, WHEEL, ballast_stiffness=ballast)
    fd = td.solve(track, wheel, 100 / 3.6, beam=beam)
    sol = solve_transient(track, wheel, 100 / 3.6, beam=beam, numerics=CI_TRANSIENT)
    assert sol.energy_per_unit_damping == pytest.approx(td.energy_per_unit_damping(fd), rel=2e-3)
    # contact force: the same history (against the FD with every truncation doubled, which better
    # resolves the Timoshenko shear kink above the sleepers), rms difference within 4 % of its range
    fine = td.solve(track, wheel, 100 / 3.6, beam=beam, numerics=td.DEFAULT_NUMERICS.doubled())
    t = sol.time[sol.window]
    f_fd = fine.contact_force_history(t - t[0])
    rms = np.sqrt(np.mean((sol.contact_force[sol.window] - f_fd) ** 2))
    assert rms < 0.04 * np.ptp(f_fd)


def test_energy_balance_and_ends(nominal_140):
    s = nominal_140
    assert abs(s.energy_residual) < 1e-9
    assert s.dissipated_absorber < 1e-4 * (s.dissipated_pad + s.dissipated_ballast)
    # steady state: the window's pad + ballast dissipation per period equals the FD work per period
    fd = td.energy_balance(td.solve(TRACK, WHEEL, 140 / 3.6))
    assert s.window_ballast * TRACK.ballast_damping == pytest.approx(fd.ballast, rel=1e-3)
    # the pad dissipation too (against the frequency domain with its pad-converged truncations)
    pad = td.pad_dissipation(td.solve(TRACK, WHEEL, 140 / 3.6, numerics=PAD_FD_NUMERICS))
    assert s.window_pad == pytest.approx(pad, rel=0.04)


def test_a_longer_track_changes_nothing(nominal_140):
    longer = dataclasses.replace(CI_TRANSIENT, margin=2 * CI_TRANSIENT.margin, end_zone=2 * CI_TRANSIENT.end_zone)
    s = solve_transient(TRACK, WHEEL, 140 / 3.6, numerics=longer)
    assert s.energy_per_unit_damping == pytest.approx(nominal_140.energy_per_unit_damping, rel=1e-5)


def test_converges_in_element_size_and_time_step(nominal_140):
    fine = dataclasses.replace(CI_TRANSIENT, elements_per_bay=2 * CI_TRANSIENT.elements_per_bay,
                               time_step=CI_TRANSIENT.time_step / 2)
    s = solve_transient(TRACK, WHEEL, 140 / 3.6, numerics=fine)
    assert s.energy_per_unit_damping == pytest.approx(nominal_140.energy_per_unit_damping, rel=1e-3)
    assert s.contact_force[s.window].max() == pytest.approx(nominal_140.contact_force[nominal_140.window].max(),
                                                            abs=100)
    assert s.window_pad == pytest.approx(nominal_140.window_pad, rel=0.03)


def test_pad_dissipation_converges_with_the_spread_contact_not_with_the_point_force():
    """The node-crossing pitfall: with a point force the Timoshenko pad dissipation rises as the time step
    resolves the waves each node crossing sets off (tens of per cent above the frequency domain, book:
    verification); with the spread contact it settles in the time step and approaches the frequency domain."""
    pad = td.pad_dissipation(td.solve(TRACK, WHEEL, 140 / 3.6, numerics=PAD_FD_NUMERICS))

    def rel(path, dt):
        nm = dataclasses.replace(CI_TRANSIENT, contact_path=path, time_step=dt)
        return solve_transient(TRACK, WHEEL, 140 / 3.6, numerics=nm).window_pad / pad - 1

    spread = [rel("spread", dt) for dt in (8e-5, 2e-5)]
    point = [rel("point", dt) for dt in (8e-5, 2e-5)]
    assert abs(spread[1] - spread[0]) < 0.01 and max(map(abs, spread)) < 0.04
    assert point[1] > point[0] + 0.05 and point[1] > 0.15


def test_euler_limit_of_the_timoshenko_elements():
    """kAG -> inf and rho I -> 0 (E x 1e4 at fixed EI, G x 1e4): the Timoshenko model tends to Euler."""
    with td.allow_implausible():  # a limit study: no real steel
        stiff, _ = td.with_parameters(TRACK, WHEEL, youngs_modulus=TRACK.youngs_modulus * 1e4,
                                      shear_modulus=TRACK.shear_modulus * 1e4)
    t = solve_transient(stiff, WHEEL, 140 / 3.6, numerics=CI_TRANSIENT).energy_per_unit_damping
    e = solve_transient(TRACK, WHEEL, 140 / 3.6, beam="euler", numerics=CI_TRANSIENT).energy_per_unit_damping
    assert t == pytest.approx(e, rel=1e-3)


def test_slow_wheel_follows_the_static_influence_line():
    nm = TransientNumerics(elements_per_bay=24, time_step=2e-3, run_in=0.0, min_run_in_bays=1, periods=1)
    s = solve_transient(TRACK, WHEEL, 1 / 3.6, numerics=nm)
    i = slice(s.window.start, None, 20)
    static = [td.static_deflection(TRACK, WHEEL.wheel_load, x) for x in s.position[i]]
    np.testing.assert_allclose(s.rail_deflection[i], static, rtol=2e-3)
    np.testing.assert_allclose(s.contact_force[s.window], WHEEL.wheel_load, rtol=2e-3)


def test_hertz_coefficient_is_consistent_with_the_linearised_stiffness():
    ch = hertz_coefficient(WHEEL)
    q = WHEEL.wheel_load
    d0 = (q / ch) ** (2 / 3)
    slope = (ch * (d0 * 1.0001) ** 1.5 - ch * (d0 * 0.9999) ** 1.5) / (0.0002 * d0)
    assert slope == pytest.approx(WHEEL.contact_stiffness, rel=1e-6)


def test_hertz_equals_linear_at_small_amplitude(nominal_140):
    s = solve_transient(TRACK, WHEEL, 140 / 3.6, contact="hertz", numerics=CI_TRANSIENT)
    assert s.loss_of_contact == 0
    assert s.energy_per_unit_damping == pytest.approx(nominal_140.energy_per_unit_damping, rel=3e-3)


def test_large_irregularity_loses_contact_with_hertz_only():
    bump = HarmonicIrregularity(wavelength=0.08, amplitude=0.2e-3)
    hertz = solve_transient(TRACK, WHEEL, 100 / 3.6, contact="hertz", irregularity=bump, numerics=CI_TRANSIENT,
                            warn=False)
    linear = solve_transient(TRACK, WHEEL, 100 / 3.6, irregularity=bump, numerics=CI_TRANSIENT, warn=False)
    assert 0 < hertz.loss_of_contact < 1
    assert hertz.contact_force.min() == 0.0
    assert linear.contact_force.min() < 0
    assert abs(hertz.energy_residual) < 1e-9


def test_random_irregularity_has_the_variance_of_its_psd():
    r = RandomIrregularity(min_wavelength=0.5, max_wavelength=5.0, components=300, seed=3)
    x = np.linspace(0, 2000, 200001)
    assert np.std(r(x)) == pytest.approx(r.rms, rel=0.05)
    from scipy.integrate import quad
    band = quad(td.transient.fra_psd, 2 * np.pi / 5.0, 2 * np.pi / 0.5)[0]
    assert r.rms**2 == pytest.approx(band, rel=0.02)
    assert not np.allclose(r(x[:100]), RandomIrregularity(min_wavelength=0.5, max_wavelength=5.0, seed=4)(x[:100]))


def test_transition_energy_profile_goes_from_soft_to_stiff_levels():
    """Far from a sharp transition each sleeper dissipates what the uniform track of its side does."""
    nm = dataclasses.replace(CI_TRANSIENT, margin=10)
    step = BallastTransition(before=30e6, after=200e6, position=0.0)
    s = solve_transient(TRACK, WHEEL, 100 / 3.6, ballast_stiffness=step, start=-9.0, stop=6.0, numerics=nm)
    e = s.sleeper_energy_per_unit_damping
    for kb, x in ((30e6, -3.0), (200e6, 3.6)):
        track, wheel = td.with_parameters(TRACK, WHEEL, ballast_stiffness=kb)
        ref = td.energy_per_unit_damping(td.solve(track, wheel, 100 / 3.6))
        assert e[np.argmin(np.abs(s.sleeper_x - x))] == pytest.approx(ref, rel=0.03)
    assert abs(s.energy_residual) < 1e-9


def test_bad_input_names_the_parameter():
    with pytest.raises(ValueError, match="contact"):
        solve_transient(TRACK, WHEEL, 30.0, contact="rigid")
    with pytest.raises(ValueError, match="speed"):
        solve_transient(TRACK, WHEEL, 0.0)
    with pytest.raises(ValueError, match="elements_per_bay"):
        TransientNumerics(elements_per_bay=0)
    with pytest.raises(ValueError, match="time_step"):
        TransientNumerics(time_step=-1e-5)
    with pytest.raises(ValueError, match="wavelength"):
        HarmonicIrregularity(wavelength=0.0, amplitude=1e-4)
    with pytest.raises(ValueError, match="after"):
        BallastTransition(before=30e6, after=-1.0)


def test_short_run_in_warns():
    nm = dataclasses.replace(CI_TRANSIENT, run_in=0.0, min_run_in_bays=1)
    stiff, wheel = td.with_parameters(TRACK, WHEEL, ballast_stiffness=200e6)
    with pytest.warns(td.ConvergenceWarning, match="run_in"):
        solve_transient(stiff, wheel, 160 / 3.6, numerics=nm)


def test_random_irregularity_runs_differ_by_seed_and_carry_the_profile_rms():
    from trackdeg.transient import random_irregularity_runs

    ds = random_irregularity_runs(TRACK, WHEEL, 140.0, [0, 1], numerics=CI_TRANSIENT)
    assert float(ds.profile_rms[0]) == pytest.approx(RandomIrregularity(seed=0).rms)
    change = ds.energy / ds.energy_smooth - 1
    assert np.all(np.isfinite(change)) and float(abs(change[0] - change[1])) > 1e-3  # the profiles differ
    assert np.all(ds.contact_force_min < WHEEL.wheel_load) and np.all(ds.contact_force_max > WHEEL.wheel_load)


def test_studies_in_worker_processes_match_and_keep_warnings():
    """The verification studies' time-domain runs in two processes give the same numbers as in one, and a
    run's warning (a window too short to be periodic) reaches the caller from the worker."""
    import warnings

    from trackdeg import transient

    coarse = dataclasses.replace(transient.CI_TRANSIENT, elements_per_bay=6, time_step=1.6e-4, run_in=0.01)
    runs = {}
    for workers in (1, 2):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            runs[workers] = transient.compare_domains(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, [140.0, 200.0],
                                                      beams=("timoshenko",), numerics=coarse, workers=workers)
        assert any("raise TransientNumerics.run_in" in str(w.message) for w in caught), workers
    for name in ("energy_td", "pad_td", "contact_force_max_td", "periodicity_error"):
        np.testing.assert_array_equal(runs[1][name], runs[2][name])
    with pytest.raises(ValueError, match="workers"):
        transient.compare_domains(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, [140.0], numerics=coarse, workers=0)
