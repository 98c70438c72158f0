"""At low speed the moving solution tends to the static one of the supported beam."""

import dataclasses

import numpy as np
import pytest

import trackdeg as td

Q = td.NOMINAL_WHEEL.wheel_load


def _deflection_under_load(sol, position):
    m = sol.harmonic_index
    phase = np.exp(2j * np.pi * m * position / sol.track.sleeper_spacing)
    return float((phase @ sol.rail_deflection).real)


@pytest.mark.parametrize("beam", ["euler", "timoshenko"])
@pytest.mark.parametrize("fraction", [0.0, 0.25, 0.5])
def test_floquet_static_deflection_equals_finite_sleeper_solution(beam, fraction):
    track = td.NOMINAL_TRACK
    x = fraction * track.sleeper_spacing
    floquet = _deflection_under_load(td.solve(track, td.NOMINAL_WHEEL, 0.0, beam=beam), x)
    direct = td.static_deflection(track, Q, x, beam=beam)
    assert floquet == pytest.approx(direct, rel=1e-3 if beam == "timoshenko" else 1e-5)


def _static_error(beam, harmonics, fraction):
    track = td.NOMINAL_TRACK
    x = fraction * track.sleeper_spacing
    sol = td.solve(track, td.NOMINAL_WHEEL, 0.0, beam=beam, numerics=td.Numerics(harmonics=harmonics))
    return abs(_deflection_under_load(sol, x) / td.static_deflection(track, Q, x, beam=beam) - 1)


def test_shear_kink_above_sleeper_converges_as_one_over_harmonics():
    # the Timoshenko influence line has a kink (|x|/2kAG in eq 50) above each sleeper:
    # its Fourier series converges as 1/N there and as 1/N^2 between sleepers
    above = [_static_error("timoshenko", n, 0.0) for n in (16, 32, 64)]
    assert above[0] / above[1] == pytest.approx(2, rel=0.1)
    assert above[1] / above[2] == pytest.approx(2, rel=0.1)
    mid = [_static_error("timoshenko", n, 0.5) for n in (16, 32)]
    assert mid[0] / mid[1] == pytest.approx(4, rel=0.15)


def test_low_speed_contact_force_is_the_static_load():
    sol = td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, 1.0)
    t = np.linspace(0, sol.period, 400, endpoint=False)
    force = sol.contact_force_history(t)
    assert force.mean() == pytest.approx(Q, rel=1e-12)
    assert np.ptp(force) / Q < 1e-2


def test_low_speed_deflection_follows_the_static_profile():
    track = td.NOMINAL_TRACK
    sol = td.solve(track, td.NOMINAL_WHEEL, 0.5)
    for fraction in (0.0, 0.5):
        t = fraction * sol.period
        static = td.static_deflection(track, Q, fraction * track.sleeper_spacing)
        assert sol.rail_deflection_history(t) == pytest.approx(static, rel=2e-3)


def test_dissipation_vanishes_with_speed():
    e = [td.energy_per_unit_damping(td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, v)) for v in (2.0, 1.0, 0.5)]
    assert e[0] > e[1] > e[2] > 0
    assert e[2] / e[0] < 0.3


def test_static_stiffness_tends_to_beam_on_elastic_foundation():
    # closely spaced supports with the same stiffness per length: 2 k / beta
    base = td.NOMINAL_TRACK
    errors = []
    for ls in (0.3, 0.1, 0.03):
        with td.allow_implausible():  # a limit study: supports closer than any real track's
            track = dataclasses.replace(base, sleeper_spacing=ls, pad_stiffness=base.pad_stiffness * ls / 0.6,
                                        ballast_stiffness=base.ballast_stiffness * ls / 0.6)
        k = track.support_static_stiffness / ls
        beta = (k / (4 * track.bending_stiffness)) ** 0.25
        sleepers = int(40 / ls) // 2 * 2
        errors.append(abs(td.static_stiffness(track, 0.0, beam="euler", sleepers=sleepers) / (2 * k / beta) - 1))
    assert errors[0] > errors[1] > errors[2]
    assert errors[2] < 1e-6


def test_static_stiffness_is_largest_above_a_sleeper():
    track = td.NOMINAL_TRACK
    above, mid = (td.static_stiffness(track, x) for x in (0.0, track.sleeper_spacing / 2))
    assert above > mid
    assert 80e6 < mid < above < 130e6


def test_static_solution_converged_in_sleepers():
    track = td.NOMINAL_TRACK
    a, b = (td.static_stiffness(track, 0.3, sleepers=n) for n in (50, 100))
    assert a == pytest.approx(b, rel=1e-8)
