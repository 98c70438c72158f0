"""Receptance of the track and wheel/track (Appendix A) against closed forms and direct transforms."""

import numpy as np
import pytest
from scipy.integrate import quad

import trackdeg as td

TRACK = td.NOMINAL_TRACK


@pytest.mark.parametrize("beam", ["timoshenko", "euler"])
@pytest.mark.parametrize("x", [0.0, 0.3, 1.7])
def test_greens_function_equals_numerical_inverse_transform(beam, x):
    # G(x) = (1/2 pi) int exp(j k x) / Lambda(k, omega) dk, with a little damping (omega - j eps)
    # so the integrand is smooth on the real axis; Appendix A's closed form (A.1)-(A.5) must match
    omega = 2 * np.pi * 400.0 * (1 - 0.02j)
    def part(fn):
        def f(k):
            return fn(1 / td.beam_operator(TRACK, beam, k, omega))

        near = quad(lambda k: f(k) * np.cos(k * x), 0, 40, points=[2.5, 3.0, 3.5], limit=800,
                    epsabs=0, epsrel=1e-11)[0]
        if x == 0:
            return near + quad(f, 40, np.inf, epsabs=0, epsrel=1e-11)[0]
        return near + quad(f, 40, np.inf, weight="cos", wvar=x, epsabs=1e-19)[0]

    re, im = part(np.real) / np.pi, part(np.imag) / np.pi
    closed = td.greens_function(TRACK, beam, x, omega)
    assert closed == pytest.approx(re + 1j * im, rel=1e-6)


def test_receptance_at_low_frequency_is_the_static_flexibility():
    # eq (A.6) at f -> 0 against the static solution of eqs (49)-(52): two different Green's functions
    low = td.receptance(TRACK, 0.05, "sleeper")
    assert low.real == pytest.approx(1 / td.static_stiffness(TRACK, 0.0), rel=1e-3)
    mid = td.receptance(TRACK, 0.05, "midspan")
    assert mid.real == pytest.approx(1 / td.static_stiffness(TRACK, TRACK.sleeper_spacing / 2), rel=1e-3)


def test_pinned_pinned_peak_within_euler_and_paper_bracket():
    # paper, Section 3.1: "sharp peak at ~900 Hz" at midspan; Euler closed form (pi/l_s)^2 sqrt(EI/rho A)
    f_pp = td.pinned_pinned_frequency(TRACK)
    assert 900.0 < f_pp < td.pinned_pinned_closed_form(TRACK, "euler")
    assert f_pp == pytest.approx(td.pinned_pinned_closed_form(TRACK, "timoshenko"), rel=0.02)


def test_wheel_mass_barely_matters_near_the_pinned_pinned_frequency():
    # above sqrt(k_H/m_w)/2pi ~ 200 Hz the wheel acts on the rail like the contact spring alone,
    # whatever its mass: the receptance around the pinned-pinned frequency hardly depends on m_w
    f = np.linspace(900.0, 1000.0, 11)
    light, heavy = (np.abs(td.receptance(TRACK, f, "midspan", wheel=td.Wheel(wheel_mass=m))) for m in (600.0, 1200.0))
    assert np.max(np.abs(light / heavy - 1)) < 0.05


def test_wheel_far_from_the_force_leaves_the_free_track_receptance():
    # a wheel many bays away hardly changes the receptance at the force point at high frequency
    far = td.receptance(TRACK, 600.0, "midspan", wheel=td.NOMINAL_WHEEL, wheel_position=12 * TRACK.sleeper_spacing,
                        sleepers=60)
    assert far == pytest.approx(td.receptance(TRACK, 600.0, "midspan", sleepers=60), rel=1e-2)


def test_wheel_above_a_sleeper_leaves_the_pinned_pinned_peak():
    # the wheel at a node of the pinned-pinned mode (above a sleeper) cannot pin it
    f_pp = td.pinned_pinned_frequency(TRACK)
    f = np.linspace(f_pp - 30, f_pp + 30, 61)
    free = np.abs(td.receptance(TRACK, f, "midspan"))
    apart = np.abs(td.receptance(TRACK, f, "midspan", wheel=td.NOMINAL_WHEEL,
                                 wheel_position=-TRACK.sleeper_spacing / 2))
    assert abs(f[np.argmax(apart)] - f[np.argmax(free)]) <= 1.0


def test_wheel_mass_lowers_the_first_resonance():
    free = td.first_resonance(TRACK)
    f = [td.first_resonance(TRACK, wheel=td.Wheel(wheel_mass=m)) for m in (600.0, 900.0, 1200.0)]
    assert free > f[0] > f[1] > f[2]


def test_receptance_converged_in_sleepers():
    f = np.array([50.0, 300.0, 950.0])
    a = td.receptance(TRACK, f, "midspan", sleepers=td.receptance.__globals__["DEFAULT_SLEEPERS"])
    b = td.receptance(TRACK, f, "midspan", sleepers=2 * td.receptance.__globals__["DEFAULT_SLEEPERS"])
    assert np.max(np.abs(a - b) / np.abs(b)) < 1e-3


def test_bad_frequency_raises():
    with pytest.raises(ValueError, match="frequency"):
        td.receptance(TRACK, -5.0)
