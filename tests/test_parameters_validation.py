"""Bad input gets a clear error naming the parameter, its unit and the valid range."""

import dataclasses
import math
import warnings

import pytest

import trackdeg as td

TRACK_FIELDS = [f.name for f in dataclasses.fields(td.Track) if f.name != "name"]
WHEEL_FIELDS = ["wheel_mass", "wheel_load", "contact_stiffness"]
MAY_BE_ZERO = {"pad_damping", "ballast_damping"}


@pytest.mark.parametrize("name", TRACK_FIELDS)
@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf, "soft"])
def test_track_rejects_negative_or_non_finite(name, bad):
    with pytest.raises(ValueError, match=name) as err:
        dataclasses.replace(td.NOMINAL_TRACK, **{name: bad})
    assert td.UNITS[name] in str(err.value)


@pytest.mark.parametrize("name", [n for n in TRACK_FIELDS if n not in MAY_BE_ZERO])
def test_track_rejects_zero_stiffness_mass_spacing(name):
    with pytest.raises(ValueError, match=rf"{name} = 0.* must be > 0"):
        dataclasses.replace(td.NOMINAL_TRACK, **{name: 0.0})


@pytest.mark.parametrize("name", sorted(MAY_BE_ZERO))
def test_zero_damping_is_allowed(name):
    assert getattr(dataclasses.replace(td.NOMINAL_TRACK, **{name: 0.0}), name) == 0.0


@pytest.mark.parametrize("name", WHEEL_FIELDS)
@pytest.mark.parametrize("bad", [0.0, -5.0, math.nan])
def test_wheel_rejects_bad_values(name, bad):
    with pytest.raises(ValueError, match=name):
        dataclasses.replace(td.NOMINAL_WHEEL, **{name: bad})


def test_hertz_stiffness_of_100_kN_matches_notes():
    # NOTES.md: k_H = (3e22 Q)^(1/3) = 1.442e9 N/m at Q = 100 kN
    assert td.NOMINAL_WHEEL.contact_stiffness == pytest.approx(1.442e9, rel=1e-3)


def test_changing_wheel_load_rederives_contact_stiffness():
    _, wheel = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, wheel_load=50e3)
    assert wheel.contact_stiffness == pytest.approx((3e22 * 50e3) ** (1 / 3))


def test_unknown_parameter_name_lists_valid_ones():
    with pytest.raises(ValueError, match="ballast_stifness.*valid.*ballast_stiffness"):
        td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, ballast_stifness=1e8)


def test_negative_speed_raises():
    with pytest.raises(ValueError, match=r"speed = -1.* >= 0 m/s"):
        td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, -1.0)


def test_supercritical_speed_raises_with_range():
    v_cr = td.critical_speed(td.NOMINAL_TRACK)
    with pytest.raises(ValueError, match="critical speed.*valid range"):
        td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, 1.01 * v_cr)


def test_speed_in_kmh_by_mistake_warns():
    with pytest.warns(UserWarning, match="m/s, not km/h"):
        td.check_speed(td.NOMINAL_TRACK, 250.0)


def test_ordinary_speed_does_not_warn():
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        td.check_speed(td.NOMINAL_TRACK, 250 / 3.6)


def test_unknown_beam_theory_raises():
    with pytest.raises(ValueError, match="beam.*valid"):
        td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, 10.0, beam="rayleigh")


@pytest.mark.parametrize("field,bad", [("harmonics", 0), ("panels_per_zone", 1.5), ("max_frequency", -1.0),
                                       ("tolerance", 2.0)])
def test_numerics_rejects_bad_truncations(field, bad):
    with pytest.raises(ValueError, match=field):
        td.Numerics(**{field: bad})


def test_speed_zero_is_the_static_limit():
    sol = td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, 0.0)
    assert td.energy_per_unit_damping(sol) == 0.0
    w_static = td.static_deflection(td.NOMINAL_TRACK, td.NOMINAL_WHEEL.wheel_load, 0.0)
    assert sol.rail_deflection_history(0.0) == pytest.approx(w_static, rel=1e-3)
