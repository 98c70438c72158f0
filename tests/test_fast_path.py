"""The fast solver path: closed-form Floquet sum, pole breakpoints, per-output error estimates.

Checked against independent references: a brute-force Floquet sum, the roots of
the beam operator, the explicit Fourier series, and a refined solve with every
truncation doubled over random Table 1 designs.
"""

import warnings

import numpy as np
import pytest

import trackdeg as td
from trackdeg import accuracy
from trackdeg.quadrature import rail_poles
from trackdeg.rail import floquet_sum

TRACK, WHEEL = td.NOMINAL_TRACK, td.NOMINAL_WHEEL
LOG_UNIFORM = ("pad_stiffness", "pad_damping")


def _brute_floquet(track, beam, xi, omega, terms=200_000):
    z = 2 * np.pi / track.sleeper_spacing
    p = np.arange(-terms, terms + 1)
    total = np.sum(1 / td.beam_operator(track, beam, p * z - xi, omega))
    if beam == "timoshenko":  # remainder of the 1/(kAG k^2) tail beyond |p| = terms
        total += 2 / (track.shear_stiffness * z * z * terms)
    return total


@pytest.mark.parametrize("beam", ["timoshenko", "euler"])
@pytest.mark.parametrize("speed", [0.0, 1e-3, 0.5, 5.0, 40.0, 83.0])
def test_closed_form_floquet_sum_equals_brute_force_sum(beam, speed):
    for xi in (1e-3, 0.3, 3.0, 7.7, 31.0, 200.0):
        omega = speed * xi
        closed = floquet_sum(TRACK, beam, np.array([xi]), np.array([omega]))[0]
        assert closed == pytest.approx(_brute_floquet(TRACK, beam, xi, omega), rel=1e-8)


def test_closed_form_floquet_sum_above_the_shear_cutoff():
    # above omega_c = sqrt(kAG / rho I) both poles kappa_+- of 1/Lambda are positive
    omega = 1.2 * np.sqrt(TRACK.shear_stiffness / TRACK.rotary_inertia)
    for xi in (0.4, 5.0):
        closed = floquet_sum(TRACK, "timoshenko", np.array([xi]), np.array([omega]))[0]
        assert closed == pytest.approx(_brute_floquet(TRACK, "timoshenko", xi, omega), rel=1e-8)


@pytest.mark.parametrize("beam", ["timoshenko", "euler"])
def test_rail_poles_are_roots_of_the_beam_operator(beam):
    v, zones = 70.0, 12
    z = 2 * np.pi / TRACK.sleeper_spacing
    poles = rail_poles(TRACK, beam, v, zones)
    assert 2 * zones - 2 <= poles.size <= 2 * zones + 2  # two per zone: waves ahead and behind
    for xi in poles:
        p = np.arange(0, zones + 2)
        lam = np.abs(td.beam_operator(TRACK, beam, p * z - xi, v * xi))
        assert lam.min() < 1e-9 * TRACK.bending_stiffness * z**4


def test_period_samples_by_fft_equal_the_explicit_series():
    sol = td.solve(TRACK, WHEEL, 120 / 3.6)
    t, force, deflection = sol.sample_period(200)
    assert np.allclose(force, sol.contact_force_history(t), rtol=0, atol=1e-9 * WHEEL.wheel_load)
    assert np.allclose(deflection, sol.rail_deflection_history(t), rtol=0, atol=1e-9 * abs(deflection).max())


def _random_cases(count, seed):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        values = {}
        for name, (lower, _, upper) in td.TABLE1.items():
            u = rng.uniform()
            values[name] = lower * (upper / lower) ** u if name in LOG_UNIFORM else lower + (upper - lower) * u
        track, wheel = td.with_parameters(TRACK, WHEEL, **values)
        yield track, wheel, rng.uniform(40, min(300, 0.9 * 3.6 * td.critical_speed(track))) / 3.6


def _energy_difference(track, wheel, v):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", td.ConvergenceWarning)
        base = td.energy_per_unit_damping(td.solve(track, wheel, v))
        fine = td.energy_per_unit_damping(td.solve(track, wheel, v, numerics=td.DEFAULT_NUMERICS.doubled()))
    return abs(base / fine - 1)


def test_fast_path_agrees_with_the_doubled_solve_on_random_designs():
    # a CI-sized subset; benchmarks/validate_fast_path.py runs 200 designs
    diffs = [_energy_difference(*case) for case in _random_cases(12, seed=11)]
    assert max(diffs) <= 1e-4


@pytest.mark.parametrize("kmh", [20.0, 60.0, 140.0, 300.0])
def test_fast_path_agrees_with_the_doubled_solve_on_the_nominal_track(kmh):
    assert _energy_difference(TRACK, WHEEL, kmh / 3.6) <= 1e-4


def test_contact_force_range_at_low_speed_is_flagged_naming_the_field():
    # issue: the range was returned 41 % low at 10 km/h without a warning
    sol = td.solve(TRACK, WHEEL, 10 / 3.6, warn=False)
    errors = accuracy.output_errors(sol, ["contact_force_range", "contact_force_amplitude"])
    assert min(errors.values()) > sol.numerics.waveform_tolerance
    with pytest.warns(td.ConvergenceWarning, match="contact_force_range.*max_harmonics"):
        accuracy.check_outputs(sol, errors)


def test_waveform_error_above_tolerance_is_flagged():
    # the waveform outputs converge as 1/N_t (shear kink); against 4 N_t harmonics, every
    # output whose error exceeds the waveform tolerance has an estimate above it too
    for kmh in (30.0, 100.0, 300.0):
        base = td.solve(TRACK, WHEEL, kmh / 3.6, warn=False)
        fine = td.solve(TRACK, WHEEL, kmh / 3.6, numerics=td.Numerics(harmonics=4 * base.harmonic_index.size // 2),
                        warn=False)
        est, tol = accuracy.output_errors(base), base.numerics.waveform_tolerance
        for name, value in accuracy.waveform_outputs(base).items():
            actual = abs(value / accuracy.waveform_outputs(fine)[name] - 1)
            assert actual <= tol or est[name] > tol, (kmh, name, actual, est[name])


def test_energy_is_not_flagged_where_it_is_converged():
    with warnings.catch_warnings():
        warnings.simplefilter("error", td.ConvergenceWarning)
        for kmh in (80.0, 140.0, 300.0):
            td.solve(TRACK, WHEEL, kmh / 3.6)


@pytest.mark.parametrize("beam", ["timoshenko", "euler"])
def test_flexibility_equals_the_direct_sherman_morrison_integral(beam):
    # the solver integrates Theta in even/odd harmonic combinations with compiled loops;
    # here Theta = diag(a) - s a a^T, a = 1/Lambda_m from beam_operator, summed directly
    sol = td.solve(TRACK, WHEEL, 90 / 3.6, beam=beam)
    m, xi, w = sol.harmonic_index, sol.xi, sol.weights
    omega = sol.speed * xi
    a = 1 / td.beam_operator(TRACK, beam, 2 * np.pi * m / TRACK.sleeper_spacing - xi[:, None], omega[:, None])
    g = td.support_stiffness(TRACK, omega) / TRACK.sleeper_spacing
    s = g / (1 + g * floquet_sum(TRACK, beam, xi, omega))
    half = np.diag(w @ a) - np.einsum("i,im,in->mn", w * s, a, a)
    theta = (half + half[::-1, ::-1].conj()) / (2 * np.pi)
    # Theta_00 is a difference of terms ~1/xi^4 near xi = 0 (cancellation): rounding level 1e-6 there
    n = m.size // 2
    off = np.ones(theta.shape, bool)
    off[n, n] = False
    assert np.allclose(sol.flexibility[off], theta[off], rtol=0, atol=1e-9 * abs(theta).max())
    assert sol.flexibility[n, n] == pytest.approx(theta[n, n], rel=1e-6)
    assert np.allclose(sol.support_deflection, (a @ sol.contact_force) * s / g, rtol=1e-9)


@pytest.mark.parametrize("kmh", [5.0, 60.0, 140.0, 300.0])
def test_waveform_estimates_bound_the_error_against_a_refined_solve(kmh):
    # the reference is an independent solve with 6 N_t harmonics (not the estimator's truncations);
    # 5 km/h has N_t capped at max_harmonics, 140 and 300 km/h N_t = min_harmonics
    base = td.solve(TRACK, WHEEL, kmh / 3.6, warn=False)
    n = base.harmonic_index.size // 2
    ref = accuracy.waveform_outputs(td.solve(TRACK, WHEEL, kmh / 3.6, numerics=td.Numerics(harmonics=6 * n),
                                             warn=False))
    est = accuracy.output_errors(base, accuracy.WAVEFORM_OUTPUTS)
    for name, value in accuracy.waveform_outputs(base).items():
        assert abs(value / ref[name] - 1) <= est[name], (kmh, name, value, ref[name], est[name])
