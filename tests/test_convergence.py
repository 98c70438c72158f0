"""Results change by less than 1e-3 (E_b/c_b: 1e-4) when every truncation is doubled."""

import numpy as np
import pytest

import trackdeg as td

kb200, _ = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, ballast_stiffness=200e6)
ls07, _ = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, sleeper_spacing=0.7)
kp30, _ = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, pad_stiffness=30e6)


@pytest.mark.parametrize("track,kmh", [(td.NOMINAL_TRACK, 40.0), (td.NOMINAL_TRACK, 200.0), (kb200, 155.0),
                                       (ls07, 80.0), (kp30, 300.0)])
@pytest.mark.parametrize("beam", ["timoshenko", "euler"])
def test_doubling_every_truncation_changes_results_below_tolerance(track, kmh, beam):
    base = td.solve(track, td.NOMINAL_WHEEL, kmh / 3.6, beam=beam)
    fine = td.solve(track, td.NOMINAL_WHEEL, kmh / 3.6, beam=beam, numerics=td.DEFAULT_NUMERICS.doubled())
    e0, e1 = td.energy_per_unit_damping(base), td.energy_per_unit_damping(fine)
    assert abs(e0 / e1 - 1) < 1e-4
    t = np.linspace(0, base.period, 64, endpoint=False)
    u0, u1 = base.rail_deflection_history(t), fine.rail_deflection_history(t)
    assert np.max(np.abs(u0 - u1)) / np.max(np.abs(u1)) < 1e-3
    # the contact force (rms over a period, relative to Q) converges more slowly than the energy:
    # 1.2e-3 in the worst, resonant case (k_b = 200 MN/m at 155 km/h, force swinging +-45 % of Q)
    f0, f1 = base.contact_force_history(t), fine.contact_force_history(t)
    assert np.sqrt(np.mean((f0 - f1) ** 2)) / td.NOMINAL_WHEEL.wheel_load < 1.5e-3


def test_contact_force_peak_above_sleeper_converges_as_one_over_harmonics():
    # the Timoshenko shear kink above a sleeper makes F_m decay as 1/m^2, so the peak
    # converges as 1/N: the change on doubling halves with every doubling
    peaks = []
    for n in (16, 32, 64, 128):
        sol = td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, 140 / 3.6, numerics=td.Numerics(harmonics=n))
        peaks.append(sol.contact_force_history(np.linspace(0, sol.period, 4001)).max())
    steps = np.abs(np.diff(peaks))
    assert steps[0] > steps[1] > steps[2]
    assert steps[2] / td.NOMINAL_WHEEL.wheel_load < 1e-4


def test_dynamic_stiffness_variation_converged_with_48_harmonics():
    # eq (56) takes max - min of k_dyn; with the kink it needs more harmonics than the energy
    for kmh in (100.0, 250.0):
        d = [td.dynamic_stiffness_variation(td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, kmh / 3.6,
                                                     numerics=td.Numerics(harmonics=n)))
             for n in (48, 96)]
        assert abs(d[0][0] / d[1][0] - 1) < 2e-3
        assert abs(d[0][1] / d[1][1] - 1) < 5e-3


def test_error_estimates_bound_the_actual_change():
    # the contract: a change above the tolerance is flagged (estimate above tolerance too)
    for numerics in (td.DEFAULT_NUMERICS, td.Numerics(harmonics=12, panels_per_zone=1)):
        base = td.solve(kb200, td.NOMINAL_WHEEL, 155 / 3.6, numerics=numerics, warn=False)
        fine = td.solve(kb200, td.NOMINAL_WHEEL, 155 / 3.6, numerics=numerics.doubled(), warn=False)
        change = abs(td.energy_per_unit_damping(base) / td.energy_per_unit_damping(fine) - 1)
        assert change <= max(2 * max(base.error_estimates.values()), numerics.tolerance)


def test_too_few_harmonics_warns_naming_the_parameter():
    with pytest.warns(td.ConvergenceWarning, match="harmonics"):
        td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, 40 / 3.6, numerics=td.Numerics(harmonics=3))


def test_too_coarse_quadrature_warns_naming_the_parameter():
    with pytest.warns(td.ConvergenceWarning, match="panels_per_zone"):
        td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, 250 / 3.6,
                 numerics=td.Numerics(panels_per_zone=1, extra_zones=1))


def test_kronrod_rule_integrates_polynomials_exactly():
    from trackdeg.moving import GAUSS_WEIGHTS, KRONROD_NODES, KRONROD_WEIGHTS

    for degree in range(0, 23):
        exact = (1 - (-1) ** (degree + 1)) / (degree + 1)
        assert KRONROD_WEIGHTS @ KRONROD_NODES**degree == pytest.approx(exact, abs=1e-14)
        if degree <= 13:
            assert GAUSS_WEIGHTS @ KRONROD_NODES**degree == pytest.approx(exact, abs=1e-14)
