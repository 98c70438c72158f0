"""Bad input gets a clear error naming the parameter, its unit and the valid range."""

import dataclasses
import math
import re
import warnings

import numpy as np
import pytest

import trackdeg as td

TRACK_FIELDS = [f.name for f in dataclasses.fields(td.Track) if f.name != "name"]
WHEEL_FIELDS = ["wheel_mass", "wheel_load", "contact_stiffness"]
MAY_BE_ZERO = {"pad_damping", "ballast_damping", "poisson_ratio"}


@pytest.mark.parametrize("name", TRACK_FIELDS)
@pytest.mark.parametrize("bad", [-1.0, math.nan, math.inf, "soft", True, False, None, [1e6], 1e6 + 0j])
def test_track_rejects_negative_non_finite_and_non_numbers(name, bad):
    if bad is None and name == "shear_modulus":
        pytest.skip("None derives the shear modulus")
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


# --- one place per fact -------------------------------------------------------------

def test_every_field_is_described_once():
    fields = TRACK_FIELDS + WHEEL_FIELDS
    assert list(td.PARAMETERS) == fields
    for name, info in td.PARAMETERS.items():
        assert info.name == name and info.units == td.UNITS[name] and info.long_name and info.symbol
        lo, hi = info.plausible
        assert 0 <= lo < hi


def test_units_are_udunits_and_match_the_paper_dimensions():
    cf_units = pytest.importorskip("cf_units")
    dims = {"N m-1": "N/m", "N s m-1": "N s/m", "kg": "kg", "m": "m", "Pa": "N/m^2", "kg m-3": "kg/m^3",
            "N m2": "N m^2", "kg m-1": "kg/m", "1": "1", "N": "N"}
    for name, units in td.UNITS.items():
        assert cf_units.Unit(units) == cf_units.Unit(dims[units]), name


def test_table1_is_the_levels_and_its_nominal_is_the_default():
    assert list(td.TABLE1) == ["sleeper_mass", "sleeper_spacing", "pad_stiffness", "pad_damping",
                               "ballast_stiffness", "wheel_mass"]
    # published values (the book's reconstruction of Table 1)
    assert td.TABLE1["ballast_stiffness"] == (30e6, 50e6, 200e6)
    assert td.TABLE1["pad_damping"] == (20e3, 30e3, 1970e3)
    for name, (_, nominal, _) in td.TABLE1.items():
        obj = td.NOMINAL_WHEEL if name in WHEEL_FIELDS else td.NOMINAL_TRACK
        assert getattr(obj, name) == nominal
        lo, hi = td.PARAMETERS[name].plausible
        assert all(lo <= x <= hi for x in td.TABLE1[name])


def test_parameter_info_labels_and_lookup():
    info = td.parameter_info("pad_stiffness")
    assert info.label() == r"$k_\mathrm{p}$ (MN/m)" and info.display(1e9) == pytest.approx(1000.0)
    assert info.attrs == {"units": "N m-1", "long_name": "railpad stiffness"}
    with pytest.raises(ValueError, match="pad_stifness.*valid.*pad_stiffness"):
        td.parameter_info("pad_stifness")


def test_shear_modulus_is_derived_from_e_and_nu():
    t = td.NOMINAL_TRACK
    assert t.shear_modulus == 210e9 / (2 * 1.3)  # the paper's steel, E = 210 GPa, nu = 0.3
    t2, _ = td.with_parameters(t, td.NOMINAL_WHEEL, poisson_ratio=0.25)
    assert t2.shear_modulus == pytest.approx(210e9 / 2.5)
    t3, _ = td.with_parameters(t, td.NOMINAL_WHEEL, youngs_modulus=200e9)
    assert t3.shear_modulus == pytest.approx(200e9 / 2.6)
    t4, _ = td.with_parameters(t, td.NOMINAL_WHEEL, youngs_modulus=200e9, shear_modulus=70e9)
    assert t4.shear_modulus == 70e9


# --- conversion, booleans, strings -----------------------------------------------------

@pytest.mark.parametrize("value", [50_000_000, np.float32(5e7), np.int64(50_000_000), np.array(5e7), "50e6",
                                   " 5.0e+7 "])
def test_numbers_and_numeric_strings_are_stored_as_float(value):
    track, _ = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, ballast_stiffness=value)
    assert type(track.ballast_stiffness) is float and track.ballast_stiffness == 50e6
    assert track == td.NOMINAL_TRACK


@pytest.mark.parametrize("value", [True, np.bool_(True)])
def test_booleans_are_refused(value):
    with pytest.raises(ValueError, match=r"ballast_stiffness must be a real number, not .*bool.*N m-1.*1e\+06"):
        td.Track(ballast_stiffness=value)


def test_non_numeric_string_is_refused_by_name_with_unit_and_range():
    with pytest.raises(ValueError, match=r"wheel_mass must be a number; got the string '9OO'.*kg.*50"):
        td.Wheel(wheel_mass="9OO")


def test_yaml_exponent_without_dot_is_read_as_a_number():
    yaml = pytest.importorskip("yaml")
    values = yaml.safe_load("ballast_stiffness: 50e6\npad_stiffness: 1.0e+9\n")
    assert isinstance(values["ballast_stiffness"], str)  # YAML 1.1 reads "50e6" as a string
    track, _ = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, **values)
    assert track.ballast_stiffness == 50e6 and track.pad_stiffness == 1e9


# --- plausible ranges and unit slips ---------------------------------------------------

@pytest.mark.parametrize("name,value,slip", [
    ("pad_stiffness", 1000, "MN/m"), ("ballast_stiffness", 50, "MN/m"), ("sleeper_spacing", 60, "cm"),
    ("sleeper_spacing", 600, "mm"), ("wheel_load", 100, "kN"), ("pad_damping", 30, "kN s/m"),
    ("youngs_modulus", 210, "GPa"), ("sleeper_mass", 0.1425, "t"), ("bending_stiffness", 4.25, "MN m²"),
])
def test_unit_slip_is_named(name, value, slip):
    with pytest.raises(ValueError) as err:
        td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, **{name: value})
    msg = str(err.value)
    assert msg.startswith(f"{name} = {value!r} is implausible")  # quoted as given
    assert f"did you give {slip}?" in msg and td.UNITS[name] in msg and "plausible" in msg


@pytest.mark.parametrize("name,value", [("ballast_stiffness", 1e300), ("shear_coefficient", 1e-12),
                                        ("sleeper_spacing", 1e-9), ("wheel_mass", 1e7)])
def test_implausible_values_are_refused_with_the_range(name, value):
    lo, hi = td.PARAMETERS[name].plausible
    with pytest.raises(ValueError, match=rf"{name} = .* implausible.*plausible {re.escape(f'{lo:g}–{hi:g}')}"):
        td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, **{name: value})


def test_pad_stiffness_message_as_in_the_issue():
    with pytest.raises(ValueError, match=r"pad_stiffness = 1000 .*plausible 1e\+06–1e\+10 N m-1.*did you give MN/m\? "
                                         r"pad_stiffness is in N m-1"):
        td.Track(pad_stiffness=1000)


def test_limit_studies_may_leave_the_plausible_range():
    with td.allow_implausible():
        t = dataclasses.replace(td.NOMINAL_TRACK, shear_modulus=1e15)
        with pytest.raises(ValueError, match="shear_modulus"):
            dataclasses.replace(td.NOMINAL_TRACK, shear_modulus=-1.0)
    assert t.shear_modulus == 1e15
    with pytest.raises(ValueError, match="implausible"):
        dataclasses.replace(td.NOMINAL_TRACK, shear_modulus=1e15)


# --- static stiffness (issue: sleepers=2, positions beyond the model) ------------------

def test_static_stiffness_refuses_too_few_sleepers():
    for n in (0, 2, 4, 6, 7, 9.0, True):
        with pytest.raises(ValueError, match="sleepers"):
            td.static_stiffness(td.NOMINAL_TRACK, 0.0, sleepers=n)


def test_static_stiffness_warns_when_truncation_is_not_converged():
    with pytest.warns(td.ConvergenceWarning, match="sleepers = 8"):
        td.static_stiffness(td.NOMINAL_TRACK, 0.3, sleepers=8)
    soft, _ = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, ballast_stiffness=1e6, pad_stiffness=1e6,
                                 sleeper_spacing=0.2)
    with pytest.warns(td.ConvergenceWarning, match="sleepers = 100"):
        td.static_stiffness(soft, 0.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        k = td.static_stiffness(soft, 0.0, sleepers=400)
    # converged: the value does not move when the model is doubled again
    assert k == pytest.approx(td.static_stiffness(soft, 0.0, sleepers=800), rel=1e-9)


@pytest.mark.parametrize("periods", [1, 7, 50, -51, 1000])
def test_static_stiffness_is_periodic_in_the_load_position(periods):
    ls = td.NOMINAL_TRACK.sleeper_spacing
    for x in (0.0, 0.13, ls / 2):
        k = td.static_stiffness(td.NOMINAL_TRACK, x)
        assert td.static_stiffness(td.NOMINAL_TRACK, x + periods * ls) == pytest.approx(k, rel=1e-9)


def test_static_deflection_refuses_points_beyond_the_model_and_bad_numbers():
    ls = td.NOMINAL_TRACK.sleeper_spacing
    with pytest.raises(ValueError, match="beyond the modelled track"):
        td.static_deflection(td.NOMINAL_TRACK, 1.0, 0.0, at=[0.0, 51 * ls])
    for kw in (dict(load=math.nan), dict(position=math.inf), dict(load=True)):
        with pytest.raises(ValueError, match=next(iter(kw))):
            td.static_deflection(td.NOMINAL_TRACK, **kw)
    # the sleeper span around a load at x: the deflection moves with the load
    w0 = td.static_deflection(td.NOMINAL_TRACK, 1.0, 0.1, at=[0.1, 1.0])
    w1 = td.static_deflection(td.NOMINAL_TRACK, 1.0, 0.1 + 40 * ls, at=[0.1 + 40 * ls, 1.0 + 40 * ls])
    np.testing.assert_allclose(w1, w0, rtol=1e-9)
