"""The Timoshenko rail tends to the Euler-Bernoulli rail as shear stiffness grows and rotary inertia vanishes."""

import dataclasses

import numpy as np
import pytest

import trackdeg as td


def _stiff_shear(factor):
    t = td.NOMINAL_TRACK
    # density / factor: rotary inertia rho*I -> 0 and area -> factor * A; G * factor: kAG grows by factor^2
    with td.allow_implausible():  # a limit study: G and rho far outside a real rail's
        return dataclasses.replace(t, shear_modulus=t.shear_modulus * factor, density=t.density / factor)


def test_beam_operator_tends_to_euler():
    k = np.linspace(0.1, 60, 50)
    omega = 2 * np.pi * 300.0
    euler = td.beam_operator(td.NOMINAL_TRACK, "euler", k, omega)
    errs = [np.max(np.abs(td.beam_operator(_stiff_shear(f), "timoshenko", k, omega) - euler))
            / np.max(np.abs(euler)) for f in (10, 100, 1000)]
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 1e-4


def test_greens_function_tends_to_euler():
    x = np.linspace(0, 3, 13)
    omega = 2 * np.pi * 500.0
    euler = td.greens_function(td.NOMINAL_TRACK, "euler", x, omega)
    timo = td.greens_function(_stiff_shear(1000), "timoshenko", x, omega)
    assert np.max(np.abs(timo - euler)) / np.max(np.abs(euler)) < 1e-4


@pytest.mark.parametrize("kmh", [80.0, 250.0])
def test_dissipation_tends_to_euler(kmh):
    v = kmh / 3.6
    euler = td.energy_per_unit_damping(td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, v, beam="euler"))
    errs = []
    for factor in (3, 30, 300):
        timo = td.energy_per_unit_damping(td.solve(_stiff_shear(factor), td.NOMINAL_WHEEL, v))
        errs.append(abs(timo / euler - 1))
    assert errs[0] > errs[1] > errs[2]
    assert errs[2] < 2e-3


def test_timoshenko_dissipates_more_than_euler_at_high_speed():
    # paper, Section 3 and Fig 3: the Euler model underestimates the dissipation at higher speeds
    v = 300 / 3.6
    e = {b: td.energy_per_unit_damping(td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, v, beam=b))
         for b in ("euler", "timoshenko")}
    assert e["timoshenko"] > 1.05 * e["euler"]


def test_critical_speed_tends_to_euler_closed_form():
    track = td.NOMINAL_TRACK
    k = track.support_static_stiffness / track.sleeper_spacing
    m = track.mass_per_length + track.sleeper_mass / track.sleeper_spacing
    closed = (4 * k * track.bending_stiffness / m**2) ** 0.25
    assert td.critical_speed(track, "euler") == pytest.approx(closed)
    assert td.critical_speed(track, "timoshenko") < closed
    assert td.critical_speed(_stiff_shear(1000), "timoshenko") == pytest.approx(closed, rel=1e-3)
