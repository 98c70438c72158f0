"""``trackdeg transient`` prints JSON matching the library, and bad input names the parameter."""

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

import trackdeg as td

EXE = shutil.which("trackdeg") or str(Path(sys.executable).with_name("trackdeg"))


def _run(*args):
    return subprocess.run([EXE, "transient", *args], capture_output=True, text=True, timeout=600)


def test_transient_json_agrees_with_the_frequency_domain():
    out = _run("--speed-kmh", "140", "--contact", "hertz", "--json")
    assert out.returncode == 0, out.stderr
    data = json.loads(out.stdout)
    for key in ("energy_per_unit_damping", "contact_force_min", "contact_force_max", "loss_of_contact",
                "parameters", "numerics"):
        assert key in data
    assert all(math.isfinite(data[k]) for k in ("energy_per_unit_damping", "contact_force_min",
                                                "contact_force_max", "loss_of_contact"))
    fd = td.energy_per_unit_damping(td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, 140 / 3.6))
    # the default (reference) discretisation, Hertz contact on a smooth rail: within 0.5 %
    assert data["energy_per_unit_damping"] == pytest.approx(fd, rel=5e-3)
    assert data["loss_of_contact"] == 0.0
    assert data["contact_force_min"] < 100e3 < data["contact_force_max"]


@pytest.mark.parametrize("args,name", [
    (("--speed-kmh", "-5"), "speed"),
    (("--speed-kmh", "100", "--irregularity", "0.6"), "irregularity"),
    (("--speed-kmh", "100", "--irregularity=0:1e-4"), "wavelength"),
    (("--speed-kmh", "100", "--set", "pad_stiffness=-1"), "pad_stiffness"),
    (("--speed-kmh", "100", "--set", "colour=3"), "colour"),
    (("--speed-kmh", "100", "--contact", "rigid"), "contact"),
])
def test_bad_input_is_refused_with_the_parameter_named(args, name):
    out = _run(*args, "--json")
    assert out.returncode == 2
    assert name in out.stderr
    assert out.stdout == ""
