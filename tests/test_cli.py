"""The command line prints JSON, and bad input exits non-zero with the validation message."""

import json
import shutil
import subprocess
import sys

import pytest

import trackdeg as td

EXE = shutil.which("trackdeg") or str(__import__("pathlib").Path(sys.executable).with_name("trackdeg"))


def _run(*args):
    return subprocess.run([EXE, *args], capture_output=True, text=True, timeout=300)


def test_energy_json_matches_the_library():
    out = _run("energy", "--speed-kmh", "80", "250", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    assert data["speed_kmh"] == [80.0, 250.0]
    expected = td.energy_per_unit_damping(td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, 250 / 3.6))
    assert data["energy_per_unit_damping"][1] == pytest.approx(expected, rel=1e-12)
    assert data["energy"][1] == pytest.approx(expected * td.NOMINAL_TRACK.ballast_damping, rel=1e-12)
    assert data["parameters"]["ballast_stiffness"] == 50e6


def test_set_changes_the_track_and_euler_is_selectable():
    out = _run("energy", "--speed-kmh", "140", "--beam", "euler", "--set", "ballast_stiffness=100e6", "--json")
    data = json.loads(out.stdout)
    track, wheel = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, ballast_stiffness=100e6)
    expected = td.energy_per_unit_damping(td.solve(track, wheel, 140 / 3.6, beam="euler"))
    assert data["energy_per_unit_damping"][0] == pytest.approx(expected, rel=1e-12)
    assert data["parameters"]["ballast_stiffness"] == 100e6


def test_stiffness_json():
    data = json.loads(_run("stiffness", "--json").stdout)
    assert set(data["static_stiffness"]) == {"above_sleeper", "midspan"}
    assert data["static_stiffness"]["above_sleeper"] == pytest.approx(td.static_stiffness(td.NOMINAL_TRACK, 0.0))


@pytest.mark.parametrize("args,message", [
    (["energy", "--speed-kmh", "80", "--set", "ballast_stifness=1e8"], "ballast_stifness"),
    (["energy", "--speed-kmh", "80", "--set", "pad_stiffness=-3e7"], "pad_stiffness"),
    (["energy", "--speed-kmh", "-10"], "speed"),
    (["energy", "--speed-kmh", "5000"], "critical speed"),
])
def test_bad_input_exits_nonzero_without_traceback(args, message):
    out = _run(*args)
    assert out.returncode != 0
    assert message in out.stderr
    assert "Traceback" not in out.stderr
