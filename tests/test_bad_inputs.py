"""The bad-input audit of issue 12 as a test matrix: every case refused in one line naming the parameter
(and its range or unit), or correctly accepted; never a traceback, never silent.

Three entry points: the command line (``trackdeg.cli.main``, what ``python -m trackdeg`` runs), the Python
API, and a chapter's YAML through the rerun driver (``tools/chapters.py rerun``, what ``make chapter``
runs), whose notebook execution is replaced by a stub: a refused YAML never reaches it, an accepted one
reaches it with the checked parameters. Categories are the numbered items of the issue; the sweep store's
kill/resume/damage cases (1, 4, 6, 7) run in tests/test_sweep_store.py and tests/test_io.py.
"""

from __future__ import annotations

import json
import math
import warnings

import numpy as np
import pytest

import trackdeg as td
from trackdeg import cli

NOMINAL = td.NOMINAL_TRACK, td.NOMINAL_WHEEL


# --------------------------------------------------------------------------- both entry points
UNIT_SLIPS = [  # (parameter, value as typed, substrings of the error): refused on the command line and in YAML
    ("pad_stiffness", "1000", ["pad_stiffness", "MN/m"]),
    ("sleeper_spacing", "60", ["sleeper_spacing", "cm"]),
    ("ballast_stiffness", "1.0e300", ["ballast_stiffness", "plausible"]),
]


# --------------------------------------------------------------------------- command line
# (category, argv, None: accepted | substrings of the one error line)
CLI = [
    (2, ["energy", "--speed-kmh", "20", "--numerics", "max_frequency=3000"], None),
    (2, ["sweep", "--speed-kmh", "1,140", "--output-variable", "contact_force_range", "-o", "{tmp}/a.nc",
         "--no-progress"], None),
    (2, ["energy", "--speed-kmh", "20", "--numerics", "fast"], ["--numerics", "max_frequency"]),
    (2, ["energy", "--speed-kmh", "20", "--numerics", "harmonics=none"], None),
    (2, ["energy", "--speed-kmh", "20", "--numerics", "panels_per_zone=0"], ["panels_per_zone"]),
    (2, ["energy", "--speed-kmh", "20", "--numerics", "min_harmonics=1.5"], ["min_harmonics", "integer"]),
    (2, ["energy", "--speed-kmh", "20", "--numerics", "tolerance=nan"], ["tolerance"]),
    (2, ["energy", "--speed-kmh", "20", "--numerics", "max_frequency=3000", "--numerics", "max_frequency=4000"],
     ["max_frequency", "more than once"]),
    (3, ["stiffness", "--set", "sleeper_spacing=1e-9"], ["sleeper_spacing", "plausible"]),
    (3, ["stiffness", "--set", "sleeper_spacing=0.7"], None),
    (3, ["stiffness", "--set", "ballast_stiffness=0"], ["ballast_stiffness", "> 0"]),
    (5, ["energy", "--speed-kmh", "80", "--set", "ballast_stiffness=True"], ["ballast_stiffness", "number"]),
    (5, ["energy", "--speed-kmh", "80", "--set", "ballast_stiffness=1e8", "--set", "ballast_stiffness=2e8"],
     ["ballast_stiffness", "more than once"]),
    (5, ["energy", "--speed-kmh", "80", "--set", "ballast_stiffness"], ["NAME=VALUE"]),
    (5, ["energy", "--speed-kmh", "80", "--set", "ballast_stifness=1e8"], ["ballast_stifness", "valid"]),
    (5, ["energy", "--speed-kmh", "80", "--set", "speed_kmh=80"], ["speed", "--speed-kmh"]),
    (5, ["sweep", "--speed-kmh", "80", "--set-range", "ballast_stiffness=1e7:2e8:3",
         "--set-range", "ballast_stiffness=1e7:2e8:4", "-o", "{tmp}/a.nc"], ["ballast_stiffness", "more than once"]),
    (5, ["sweep", "--speed-kmh", "80", "--set", "ballast_stiffness=1e8",
         "--set-range", "ballast_stiffness=1e7:2e8:4", "-o", "{tmp}/a.nc"], ["ballast_stiffness", "more than once"]),
    (6, ["sweep", "--speed-kmh", "80", "-o", "{tmp}"], ["{tmp}"]),
    (6, ["sweep", "--speed-kmh", "80", "-o", "{tmp}/missing/a.nc", "--no-progress"], None),  # made
    (7, ["sweep", "--speed-kmh", "80,5000", "-o", "{tmp}/a.nc", "--no-progress"], ["5000", "km/h", "critical"]),
    (7, ["sweep", "--speed-kmh", "80,5000", "-o", "{tmp}/a.nc", "--skip-unsolvable", "--no-progress"], None),
    *[(9, ["energy", "--speed-kmh", "80", "--set", f"{name}={value}"], words) for name, value, words in UNIT_SLIPS],
    (9, ["energy", "--speed-kmh", "80", "--set", "shear_coefficient=1e-12"], ["shear_coefficient", "plausible"]),
    (9, ["energy", "--speed-kmh", "80", "--set", "sleeper_mass=0.1425"], ["sleeper_mass", "t"]),
    (9, ["energy", "--speed-kmh", "80", "--set", "wheel_load=100"], ["wheel_load", "kN"]),
    (9, ["energy", "--speed-kmh", "5000"], ["5000 km/h", "critical"]),
    (9, ["energy", "--speed-kmh", "-10"], ["-10 km/h"]),
    (9, ["energy", "--speed-kmh", "nan"], ["speed", "finite"]),
    (9, ["transient", "--speed-kmh", "0"], ["0 km/h", "> 0"]),
    (9, ["energy", "--speed-kmh", "80", "--set", "ballast_damping=0"], None),
    (10, ["sweep", "--speed-kmh", "0:300:1000000000", "-o", "{tmp}/a.nc"], ["COUNT", "1,000,000"]),
    (10, ["sweep", "--speed-kmh", "0:300", "-o", "{tmp}/a.nc"], ["START:STOP:COUNT"]),
    (10, ["sweep", "--speed-kmh", "80:300:x", "-o", "{tmp}/a.nc"], ["COUNT", "integer"]),
    (10, ["sweep", "--speed-kmh", "80", "--set-range", "ballast_stiffness=1e300:1e301:2", "-o", "{tmp}/a.nc"],
     ["ballast_stiffness", "plausible"]),
    (10, ["sweep", "--speed-kmh", "80", "--set-range", "ballast_stiffness=", "-o", "{tmp}/a.nc"], ["empty"]),
    (10, ["sweep", "--speed-kmh", "80", "--workers", "0", "-o", "{tmp}/a.nc"], ["--workers", ">= 1"]),
    (10, ["sweep", "--speed-kmh", "80", "--chunk-size", "0", "-o", "{tmp}/a.nc"], ["chunk_size", ">= 1"]),
    (10, ["transient", "--speed-kmh", "80", "--irregularity", "0.6"], ["WAVELENGTH_M:AMPLITUDE_M"]),
    (10, ["transient", "--speed-kmh", "80", "--irregularity", "0:50e-6"], ["wavelength"]),
    (10, ["energy"], ["--speed-kmh"]),
    (10, ["energie", "--speed-kmh", "80"], ["energie"]),
    (11, ["sweep", "--speed-kmh", "80", "--tls", "--workers", "1", "-o", "{tmp}/a.nc", "--no-progress"], None),
]


def _error_lines(text: str) -> list[str]:
    return [ln for ln in text.splitlines() if "error:" in ln]


@pytest.mark.parametrize("category,argv,expect", CLI, ids=[f"{c}-{' '.join(a)[:60]}" for c, a, _ in CLI])
def test_command_line(category, argv, expect, tmp_path, capsys):
    argv = [a.replace("{tmp}", str(tmp_path)) for a in argv]
    try:
        status = cli.main(argv)
    except SystemExit as exc:  # argparse's refusal: usage and one error line
        status = exc.code
    out, err = capsys.readouterr()
    assert "Traceback" not in err
    if expect is None:
        assert status == 0, err
        data = json.loads(out)  # JSON without NaN (allow_nan=False on writing)
        assert "NaN" not in out and "Infinity" not in out and data
        return
    assert status not in (0, None), out
    lines = _error_lines(err)
    assert len(lines) == 1, err
    for word in expect:
        assert word.replace("{tmp}", str(tmp_path)) in lines[0], err


# --------------------------------------------------------------------------- Python API
def _sweep(**kw):
    return lambda tmp: td.sweep(**{"client": "serial", "progress": False, **kw})


def _in_tmp(fn):
    return fn


API = [
    # 2: every output its own estimate and a warning naming it and the Numerics field
    (2, "contact force range at 10 km/h flagged", lambda tmp: _warns_naming(
        lambda: td.accuracy.check_outputs(s := td.solve(*NOMINAL, 10 / 3.6, warn=False),
                                          td.output_errors(s, ["contact_force_range"])),
        "contact_force_range", "Numerics."), None),
    (2, "sweep of the contact force range at 1 km/h flagged", lambda tmp: _warns_naming(
        lambda: td.sweep(speed_kmh=[1.0, 140.0], outputs=["contact_force_range"], client="serial"),
        "contact_force_range", "Numerics."), None),
    (2, "sweep stores each waveform output's own estimate", lambda tmp: _own_estimates(), None),
    (2, "numerics='fast'", lambda tmp: td.solve(*NOMINAL, 30.0, numerics="fast"), ["numerics"]),
    (2, "Numerics(max_frequency=0)", lambda tmp: td.Numerics(max_frequency=0), ["max_frequency"]),
    (2, "Numerics(harmonics=True)", lambda tmp: td.Numerics(harmonics=True), ["harmonics"]),
    (2, "Numerics(max_frequency='3000')", lambda tmp: td.Numerics(max_frequency="3000"), ["max_frequency"]),
    (2, "Numerics(tolerance='x')", lambda tmp: td.Numerics(tolerance="x"), ["tolerance"]),
    (2, "sweep numerics='fast'", _sweep(speed=[30.0], numerics="fast"), ["numerics"]),
    # 3: static stiffness
    (3, "static_stiffness sleepers=2", lambda tmp: td.static_stiffness(td.NOMINAL_TRACK, 0.0, sleepers=2),
     ["sleepers"]),
    (3, "static_stiffness sleepers=7.5", lambda tmp: td.static_stiffness(td.NOMINAL_TRACK, 0.0, sleepers=7.5),
     ["sleepers"]),
    (3, "static_stiffness position 1000 m (periodic)", lambda tmp: _close(
        td.static_stiffness(td.NOMINAL_TRACK, 1000 * 0.6 + 0.3), td.static_stiffness(td.NOMINAL_TRACK, 0.3)), None),
    (3, "static_stiffness position nan", lambda tmp: td.static_stiffness(td.NOMINAL_TRACK, math.nan), ["position"]),
    (3, "static_deflection at 100 m", lambda tmp: td.static_deflection(td.NOMINAL_TRACK, 1.0, 0.0, at=100.0),
     ["at", "sleepers"]),
    (3, "static_stiffness beam='beam'", lambda tmp: td.static_stiffness(td.NOMINAL_TRACK, beam="beam"), ["beam"]),
    # 5: booleans, strings, duplicates
    (5, "Track(ballast_stiffness=True)", lambda tmp: td.Track(ballast_stiffness=True), ["ballast_stiffness"]),
    (5, "Wheel(wheel_mass=False)", lambda tmp: td.Wheel(wheel_mass=False), ["wheel_mass"]),
    (5, "Track(ballast_stiffness='50e6') stored as float", lambda tmp: _is_float(
        td.Track(ballast_stiffness="50e6").ballast_stiffness, 50e6), None),
    (5, "Track(ballast_stiffness='soft')", lambda tmp: td.Track(ballast_stiffness="soft"), ["ballast_stiffness",
                                                                                            "string"]),
    (5, "Track(ballast_stiffness=np.float32)", lambda tmp: _is_float(
        td.Track(ballast_stiffness=np.float32(5e7)).ballast_stiffness, 5e7), None),
    (5, "Track(ballast_stiffness=[5e7])", lambda tmp: td.Track(ballast_stiffness=[5e7]), ["ballast_stiffness"]),
    (5, "Track(ballast_stiffness=None)", lambda tmp: td.Track(ballast_stiffness=None), ["ballast_stiffness"]),
    (5, "Track(ballast_stiffness=1+2j)", lambda tmp: td.Track(ballast_stiffness=1 + 2j), ["ballast_stiffness"]),
    (5, "with_parameters(unknown)", lambda tmp: td.with_parameters(*NOMINAL, ballast_stifness=1e8),
     ["ballast_stifness", "valid"]),
    (5, "sweep speed and speed_kmh", _sweep(speed=[10.0], speed_kmh=[36.0]), ["speed"]),
    (5, "sweep both in cases and keywords", _sweep(cases={"ballast_stiffness": [5e7, 6e7]},
                                                   ballast_stiffness=[5e7], speed=30.0), ["ballast_stiffness"]),
    (5, "sweep ballast_stiffness=[True, False]", _sweep(speed=[30.0], ballast_stiffness=[True, False]),
     ["ballast_stiffness"]),
    (5, "sweep ballast_stiffness=['5e7', '6e7']", _sweep(speed=[30.0], ballast_stiffness=["5e7", "6e7"]), None),
    (5, "sweep ballast_stiffness=['soft']", _sweep(speed=[30.0], ballast_stiffness=["soft"]),
     ["ballast_stiffness"]),
    # 6: output paths
    (6, "sweep store is a folder", lambda tmp: _sweep(speed=[30.0], ballast_stiffness=[5e7], store=tmp)(tmp),
     ["is a directory"]),
    (6, "sweep store in a missing folder (made)", lambda tmp: _sweep(speed=[30.0], ballast_stiffness=[5e7],
                                                                    store=tmp / "no" / "a.nc")(tmp), None),
    (6, "sweep store over another file", lambda tmp: _other_file(tmp), ["a.nc", "overwrite"]),
    # 7: unsolvable cases found before any work
    (7, "supercritical case in a grid", _sweep(speed_kmh=[80.0, 5000.0], ballast_stiffness=[5e7]),
     ["5000 km/h", "critical", "on_error"]),
    (7, "on_error='skip'", _sweep(speed=[30.0], ballast_stiffness=[5e7], on_error="skip"), ["on_error"]),
    (7, "on_error='nan' stores NaN and flags", lambda tmp: _nan_flagged(), None),
    # 9: unit slips
    (9, "pad_stiffness=1000 (MN/m)", lambda tmp: td.Track(pad_stiffness=1000), ["pad_stiffness", "MN/m"]),
    (9, "shear_coefficient=1e-12", lambda tmp: td.Track(shear_coefficient=1e-12), ["shear_coefficient",
                                                                                    "plausible"]),
    (9, "sleeper_spacing=60 (cm)", lambda tmp: td.Track(sleeper_spacing=60), ["sleeper_spacing", "cm"]),
    (9, "ballast_stiffness=1e300", lambda tmp: td.Track(ballast_stiffness=1e300), ["ballast_stiffness"]),
    (9, "sleeper_mass=0.1425 (t)", lambda tmp: td.Track(sleeper_mass=0.1425), ["sleeper_mass", "t"]),
    (9, "wheel_load=100 (kN)", lambda tmp: td.Wheel(wheel_load=100), ["wheel_load", "kN"]),
    (9, "youngs_modulus=210 (GPa)", lambda tmp: td.Track(youngs_modulus=210), ["youngs_modulus", "GPa"]),
    (9, "solve speed 5000 m/s", lambda tmp: td.solve(*NOMINAL, 5000.0), ["m/s", "critical"]),
    (9, "sweep speed_kmh quoted in km/h", _sweep(speed_kmh=[-10.0, 80.0]), ["-10 km/h"]),
    (9, "solve 150 m/s hints km/h", lambda tmp: _warns_naming(lambda: td.solve(*NOMINAL, 150.0), "km/h", "m/s"),
     None),
    (9, "ballast_damping=0 accepted", lambda tmp: td.Track(ballast_damping=0), None),
    # 10: crashes before the fixes
    (10, "sweep with a scalar for every parameter", _sweep(speed=30.0), ["nothing to sweep"]),
    (10, "sweep with a 2-D list", _sweep(speed=[[30.0, 40.0]]), ["speed", "1-D"]),
    (10, "sweep with an empty list", _sweep(speed=[]), ["speed"]),
    (10, "sweep of 1e9 cases", _sweep(speed=np.zeros(10), ballast_stiffness=np.zeros(10**5) + 5e7,
                                      sleeper_mass=np.zeros(10**4) + 100.0), ["cases"]),
    (10, "sweep outputs=['energy']", _sweep(speed=[30.0], outputs=["energy"]), ["energy", "valid"]),
    (10, "sweep chunk_size=0", _sweep(speed=[30.0], chunk_size=0), ["chunk_size"]),
    (10, "sweep beam='timo'", _sweep(speed=[30.0], beam="timo"), ["beam"]),
    (10, "stepped_values step 0", lambda tmp: td.stepped_values(speed_min_kmh=0.0, speed_max_kmh=300.0,
                                                                speed_step_kmh=0), ["speed_step_kmh", "> 0"]),
    (10, "stepped_values step < 0", lambda tmp: td.stepped_values(speed_min_kmh=0.0, speed_max_kmh=300.0,
                                                                  speed_step_kmh=-5.0), ["speed_step_kmh", "> 0"]),
    (10, "stepped_values min > max", lambda tmp: td.stepped_values(speed_min_kmh=400.0, speed_max_kmh=300.0,
                                                                   speed_step_kmh=5.0), ["speed_max_kmh",
                                                                                         "speed_min_kmh"]),
    (10, "stepped_values step too small", lambda tmp: td.stepped_values(a_kmh=0.0, b_kmh=300.0, c_kmh=1e-9),
     ["c_kmh"]),
    (10, "stepped_values as np.arange", lambda tmp: _equal(td.stepped_values(a=20.0, b=300.0, c=10.0),
                                                           np.arange(20.0, 305.0, 10.0)), None),
    # 11: TLS for the local cluster
    (11, "security='yes'", _sweep(speed=[30.0], security="yes", client="local", n_workers=1), ["security"]),
]


def _warns_naming(fn, *words):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        fn()
    messages = [str(w.message) for w in caught]
    assert any(all(w in m for w in words) for m in messages), messages


def _own_estimates():
    with pytest.warns(td.ConvergenceWarning, match="dynamic_stiffness_variation_1|contact_force_range"):
        ds = td.sweep(speed_kmh=[1.0, 140.0], outputs=["contact_force_range", "dynamic_stiffness_variation_1"],
                      client="serial")
    tol = td.DEFAULT_NUMERICS.waveform_tolerance
    for name in ("contact_force_range", "dynamic_stiffness_variation_1"):
        own = ds[f"error_estimate_{name}"]
        assert own.attrs["units"] == "1" and name in own.attrs["long_name"]
        assert float(own.sel(speed_kmh=1.0)) > tol  # the range is 75 % low at 1 km/h (against 6 N_t harmonics)
    assert float(ds.error_estimate.sel(speed_kmh=1.0)) < tol  # E_b/c_b's estimate would have hidden it


def _close(a, b):
    assert a == pytest.approx(b, rel=1e-9)


def _equal(a, b):
    assert np.array_equal(a, b)


def _is_float(value, expected):
    assert type(value) is float and value == expected


def _other_file(tmp):
    (tmp / "a.nc").write_text("someone else's results")
    _sweep(speed=[30.0], ballast_stiffness=[5e7], store=tmp / "a.nc")(tmp)


def _nan_flagged():
    with pytest.warns(UserWarning, match="1 of 2 cases could not be solved"):
        ds = _sweep(speed_kmh=[80.0, 5000.0], on_error="nan")(None)
    assert np.isnan(ds.energy_per_unit_damping.values[1]) and list(ds.failed.values) == [0, 1]


@pytest.mark.parametrize("category,what,call,expect", API, ids=[f"{c}-{w}" for c, w, _, _ in API])
def test_python_api(category, what, call, expect, tmp_path):
    if expect is None:
        call(tmp_path)
        return
    with pytest.raises(ValueError) as info:
        call(tmp_path)
    message = str(info.value)
    assert "\n" not in message, message
    for word in expect:
        assert word in message, message


# --------------------------------------------------------------------------- chapter YAML
class Reached(Exception):
    """The driver got as far as executing the notebook."""


def _cases(category: int, chapter: str, *cases: tuple) -> list[tuple]:
    """Rows (category, chapter, text, expect) of one category and chapter from its (text, expect) pairs."""
    return [(category, chapter, text, expect) for text, expect in cases]


STEP_REFUSED = ("speed_step_kmh: 0\n", ["speed_step_kmh", "> 0"])
"""Every chapter with a speed grid refuses a zero step (category 10)."""

YAML = [  # (category, chapter, YAML text, None: accepted | substrings of the one error line)
    *_cases(5, "model",
            ("ballast_stiffness: true\n", ["ballast_stiffness"]),
            ("ballast_stiffness: '50e6'\n", None),
            ("ballast_stiffness: 50e6\n", None),
            ("ballast_stiffness: 50e6\nballast_stiffness: 60e6\n", ["ballast_stiffness", "twice"]),
            ("ballast_stiffness: 5e7\noverrides: {ballast_stiffness: 6e7}\n", ["ballast_stiffness", "twice"]),
            ("speed_step_kmh: '5'\n", ["speed_step_kmh", "float"]),
            ("speed_step_kmh: true\n", ["speed_step_kmh"]),
            ("ballast_stifness: 5e7\n", ["ballast_stifness", "valid"]),
            ("results_dir: elsewhere\n", ["results_dir", "OUT"]),
            ("- 1\n- 2\n", ["mapping"]),
            ("a: [unclosed\n", ["cannot read"])),
    (5, "notes", "ballast_stiffness: 5e7\n", ["ballast_stiffness"]),
    *[(9, "model", f"{name}: {value}\n", words) for name, value, words in UNIT_SLIPS],
    (9, "model", "overrides: {shear_coefficient: 1.0e-12}\n", ["shear_coefficient"]),
    *[(10, chapter, *STEP_REFUSED) for chapter in ("model", "energy", "parametric", "stiffness", "explorer")],
    *_cases(10, "model",
            ("speed_step_kmh: -5\n", ["speed_step_kmh", "> 0"]),
            ("speed_min_kmh: 400\n", ["speed_min_kmh", "speed_max_kmh"]),
            ("speed_step_kmh: 1.0e-9\n", ["speed_step_kmh"]),
            ("speed_max_kmh: .nan\n", ["speed_max_kmh", "finite"]),
            ("speed_max_kmh: .inf\n", ["speed_max_kmh", "finite"]),
            ("frequency_step_hz: 0\n", ["frequency_step_hz", "> 0"]),
            ("frequency_min_hz: 3000\n", ["frequency_max_hz", "frequency_min_hz"]),
            ("doubling_speeds_kmh: 80\n", ["doubling_speeds_kmh", "list"]),
            ("doubling_speeds_kmh: [80, fast]\n", ["doubling_speeds_kmh[1]", "number"]),
            ("doubling_speeds_kmh: [80, -1]\n", ["doubling_speeds_kmh[1]", ">= 0"]),
            ("doubling_speeds_kmh: []\n", ["doubling_speeds_kmh", "empty"]),
            ("largest_harmonics: 0\n", ["largest_harmonics", ">= 1"]),
            ("largest_harmonics: 2.5\n", ["largest_harmonics", "int"]),
            ("beam: timo\n", ["beam", "timoshenko"]),
            ("beam: euler\n", None),
            ("speed_step_kmh: 10\n", None)),
    *_cases(10, "energy",
            ("low_speed_step_kmh: 0\n", ["low_speed_step_kmh", "> 0"]),
            ("low_speed_limit_kmh: 400\n", ["speed_max_kmh", "low_speed_limit_kmh"]),
            ("fine_speed_min_kmh: 200\nfine_speed_max_kmh: 100\n", ["fine_speed_max_kmh", "fine_speed_min_kmh"]),
            ("grid_ballast_step: 0\n", ["grid_ballast_step", "> 0"]),
            ("grid_ballast_min: -1.0e6\n", ["grid_ballast_min", ">= 0"])),
    (10, "parametric", "grid_ballast_max: 1.0e6\n", ["grid_ballast_max", "grid_ballast_min"]),
    *_cases(10, "stiffness",
            ("max_frequency_hz: 0\n", ["max_frequency_hz", "> 0"]),
            ("max_frequency_hz: 3000\n", None)),
    *_cases(10, "explorer",
            ("speed_max_kmh: 10\n", ["speed_max_kmh", "speed_min_kmh"]),
            ("workers: 0\n", ["workers", ">= 1"])),
    *_cases(10, "sensitivity",
            ("seed: 0\n", None),
            ("rail_upper: '60E2'\n", ["rail_upper", "rail profile", "60E1 (paper)"]),
            ("rail_upper: 60E1\n", ["rail_upper", "600.0", "quote it"]),
            ("rail_upper: '60E1'\n", None),
            ("log_uniform: pad_stiffness pad_dampin\n", ["log_uniform", "'pad_dampin'"]),
            ("log_uniform: ''\n", None)),
    (10, "beyond_linear", "ranking_parameters: [ballast_stiffness, wheel_mas]\n",
     ["ranking_parameters[1]", "'wheel_mas'"]),
    (10, "verification", "time_step: 0\n", ["time_step", "> 0"]),
    (10, "beyond_linear", "contact_speeds_kmh: [100, -155]\n", ["contact_speeds_kmh[1]", ">= 0"]),
]


@pytest.fixture
def stubbed(driver, monkeypatch):
    def execute(chapter, output, cwd, parameters, svg=False):
        raise Reached(parameters)
    monkeypatch.setattr(driver, "execute", execute)
    return driver


@pytest.mark.parametrize("category,chapter,text,expect", YAML,
                         ids=[f"{c}-{n}-{t.strip()[:40]}" for c, n, t, _ in YAML])
def test_chapter_yaml(category, chapter, text, expect, stubbed, tmp_path, capsys):
    params = tmp_path / "params.yaml"
    params.write_text(text)
    out = tmp_path / "out"
    if expect is None:
        with pytest.raises(Reached) as info:
            stubbed.main(["rerun", chapter, "--params", str(params), "--output", str(out), "--no-html"])
        given = {k: v for k, v in info.value.args[0].items() if k != "results_dir"}
        assert given and all(isinstance(v, (int, float, str, list, dict)) for v in given.values())
        assert not any(isinstance(v, bool) for v in given.values())
        fields = given.get("overrides", {})
        assert all(type(v) is float for v in fields.values()), fields  # a quoted number stored as float
        return
    status = stubbed.main(["rerun", chapter, "--params", str(params), "--output", str(out), "--no-html"])
    err = capsys.readouterr().err
    assert status == 1 and "Traceback" not in err
    assert len(err.strip().splitlines()) == 1, err
    for word in expect:
        assert word in err, err
    assert not out.exists()


@pytest.mark.parametrize("name,out,expect", [
    ("model'; touch INJECTED; '", None, ["no notebook chapter named"]),
    ("$(touch INJECTED)", None, ["no notebook chapter named"]),
    ("model", "book", ["book/"]),
    ("model", "results", ["results/"]),
    ("model", ".", ["folder"]),
])
def test_make_chapter_environment(name, out, expect, stubbed, root, monkeypatch, capsys):
    """Category 8 and 6: what ``make chapter`` passes through the environment is checked, never run."""
    monkeypatch.setenv("CHAPTER_NAME", name)
    monkeypatch.delenv("CHAPTER_PARAMS", raising=False)
    if out is None:
        monkeypatch.delenv("CHAPTER_OUT", raising=False)
    else:
        monkeypatch.setenv("CHAPTER_OUT", str(root / out))
    assert stubbed.main(["rerun", "--no-html"]) == 1
    err = capsys.readouterr().err
    assert len(err.strip().splitlines()) == 1 and all(w in err for w in expect), err
    assert not (root / "INJECTED").exists()


def test_finished_store_of_other_code_is_recomputed(tmp_path, monkeypatch):
    """Category 1 in-process (the killed-and-resumed runs of edited code: tests/test_sweep_store.py)."""
    from trackdeg.sweeps import cases, engine, store

    def code(name):
        for module in (cases, engine, store):
            monkeypatch.setattr(module, "code_fingerprint", lambda: name)

    kw = dict(speed=[30.0], ballast_stiffness=[5e7, 6e7], client="serial", progress=False, store=tmp_path / "a.nc")
    code("old")
    assert td.sweep(**kw).attrs["sweep_code"] == "old"
    code("new")
    with pytest.warns(td.sweeps.StoreWarning, match="other trackdeg code"):
        assert td.sweep(**kw).attrs["sweep_code"] == "new"
    assert td.sweep(**kw).attrs["sweep_code"] == "new"  # served as is only when the code matches


@pytest.mark.parametrize("damage", ["flip", "swap"])
def test_damaged_or_swapped_chunk_is_recomputed(damage, tmp_path, monkeypatch):
    """Category 4 in-process: a sweep interrupted after three chunks, a chunk damaged, the rerun."""
    import netCDF4

    from trackdeg.sweeps import store

    kw = dict(speed=[30.0], ballast_stiffness=[4e7, 5e7, 6e7, 7e7], client="serial", progress=False,
              chunk_size=1, store=tmp_path / "a.nc")
    clean = td.sweep(**{**kw, "store": None})
    write, written = store.Store.write, []

    def interrupted(self, result):
        write(self, result)
        written.append(result.index)
        if len(written) == 3:
            raise KeyboardInterrupt

    monkeypatch.setattr(store.Store, "write", interrupted)
    with pytest.raises(KeyboardInterrupt):
        td.sweep(**kw)
    monkeypatch.setattr(store.Store, "write", write)
    chunks = sorted(store.parts_directory(tmp_path / "a.nc").glob("chunk-*.nc"))
    assert len(chunks) == 3
    if damage == "flip":
        with netCDF4.Dataset(chunks[0], "a") as nc:
            nc["values"][0, 0] = nc["values"][0, 0] * (1 + 1e-12)
    else:
        chunks[0].rename(tmp_path / "x.nc")
        chunks[1].rename(chunks[0])
        (tmp_path / "x.nc").rename(chunks[1])
    with pytest.warns(td.sweeps.StoreWarning, match="damaged|misplaced"):
        resumed = td.sweep(**kw)
    np.testing.assert_array_equal(resumed.energy_per_unit_damping.values, clean.energy_per_unit_damping.values)
