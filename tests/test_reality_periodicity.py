"""Real-valued time signals and periodic responses of the steady state."""

import numpy as np
import pytest

import trackdeg as td


@pytest.fixture(scope="module")
def sol():
    return td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, 140 / 3.6)


def test_contact_force_coefficients_are_hermitian(sol):
    f = sol.contact_force
    assert np.allclose(f[::-1], np.conj(f), rtol=0, atol=1e-9 * abs(f).max())


def test_rail_deflection_coefficients_are_hermitian(sol):
    u = sol.rail_deflection
    assert np.allclose(u[::-1], np.conj(u), rtol=0, atol=1e-9 * abs(u).max())


def test_flexibility_matrix_has_the_reality_symmetry(sol):
    th = sol.flexibility
    assert np.allclose(th[::-1, ::-1], np.conj(th), rtol=0, atol=1e-9 * abs(th).max())


def test_sleeper_response_is_a_delayed_copy_of_its_neighbour(sol):
    # eq (7): R_i(t) = R_0(t - i l_s / v)
    t = np.linspace(-0.05, 0.05, 201)
    w0 = sol.sleeper_history(t, sleeper=0)
    w3 = sol.sleeper_history(t + 3 * sol.period, sleeper=3)
    assert np.allclose(w0, w3, rtol=0, atol=1e-12 * abs(w0).max() + 1e-18)


def test_sleeper_pulse_peaks_when_the_wheel_is_near(sol):
    t = np.linspace(-0.2, 0.2, 801)
    w = sol.sleeper_history(t)
    assert abs(t[np.argmax(w)]) < 2 * sol.period
    assert w[0] < 0.05 * w.max() and w[-1] < 0.05 * w.max()


def test_sleeper_displacement_under_the_wheel_is_static_share_at_low_speed():
    track = td.NOMINAL_TRACK
    sol = td.solve(track, td.NOMINAL_WHEEL, 0.5)
    rail = td.static_deflection(track, td.NOMINAL_WHEEL.wheel_load, 0.0)
    share = track.pad_stiffness / (track.pad_stiffness + track.ballast_stiffness)  # eq (46)
    assert sol.sleeper_history(0.0) == pytest.approx(share * rail, rel=3e-3)


def test_wheel_follows_rail_plus_contact_compression(sol):
    t = np.linspace(0, sol.period, 50)
    gap = sol.wheel_displacement_history(t) - sol.rail_deflection_history(t)
    assert np.allclose(gap, sol.contact_force_history(t) / sol.wheel.contact_stiffness)
