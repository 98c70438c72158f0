"""Both models against railFE, an independent public finite-element code (tests/data/railfe.csv).

Tolerances follow railFE's stated limitations (the file's header): its energies
are from a coarse mesh with dt 5e-5 s (we allow 0.2 %), its contact force carries
0.2-0.3 kN rms of node-crossing noise (we allow 1.5 kN on the extremes, five
times that rms), its mean deflection has a -0.09 % offset (we allow 0.3 %), and
its coarse mesh puts the pinned-pinned peak 0.9 % high (we compare with its
converged 945.9 Hz).
"""

import csv

import numpy as np
import pytest

import trackdeg as td
from trackdeg.transient import CI_TRANSIENT, solve_transient

from conftest import DATA


def _railfe():
    with open(DATA / "railfe.csv") as fh:
        rows = [r for r in csv.DictReader(line for line in fh if not line.startswith("#"))]
    out = {}
    for r in rows:
        speed = float(r["speed_kmh"]) if r["speed_kmh"] else None
        out[(r["quantity"], r["beam"], r["position"], speed)] = float(r["value"])
    return out


RAILFE = _railfe()
SPEEDS = (80.0, 140.0, 250.0)


@pytest.fixture(scope="module")
def transient():
    return {v: solve_transient(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, v / 3.6, numerics=CI_TRANSIENT) for v in SPEEDS}


@pytest.mark.parametrize("speed", SPEEDS)
def test_energy_both_models(speed, transient):
    ref = RAILFE[("energy_per_unit_damping", "timoshenko", "", speed)]
    fd = td.energy_per_unit_damping(td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, speed / 3.6))
    assert fd == pytest.approx(ref, rel=2e-3)
    assert transient[speed].energy_per_unit_damping == pytest.approx(ref, rel=2e-3)


@pytest.mark.parametrize("speed", SPEEDS)
def test_contact_force_range_and_mean_deflection(speed, transient):
    s = transient[speed]
    f = s.contact_force[s.window]
    assert f.min() == pytest.approx(RAILFE[("contact_force_min", "timoshenko", "", speed)], abs=1.5e3)
    assert f.max() == pytest.approx(RAILFE[("contact_force_max", "timoshenko", "", speed)], abs=1.5e3)
    mean = np.mean(s.rail_deflection[s.window][:-1])
    assert mean == pytest.approx(RAILFE[("mean_rail_deflection_under_wheel", "timoshenko", "", speed)], rel=3e-3)


@pytest.mark.parametrize("beam", ["timoshenko", "euler"])
@pytest.mark.parametrize("position", ["above_sleeper", "midspan"])
def test_static_stiffness(beam, position):
    x = 0.0 if position == "above_sleeper" else td.NOMINAL_TRACK.sleeper_spacing / 2
    ref = RAILFE[("static_stiffness", beam, position, 0.0)]
    # railFE's Euler rail is emulated by scaling E and G, so allow 0.5 % there
    rel = 1e-3 if beam == "timoshenko" else 5e-3
    assert td.static_stiffness(td.NOMINAL_TRACK, x, beam=beam) == pytest.approx(ref, rel=rel)


def test_pinned_pinned_frequency():
    # railFE's coarse mesh: 954.12 Hz, converging to 945.9 Hz on refinement (header)
    f = td.pinned_pinned_frequency(td.NOMINAL_TRACK)
    assert f == pytest.approx(945.9, rel=2e-3)
    assert RAILFE[("pinned_pinned_frequency", "timoshenko", "midspan", None)] == pytest.approx(f, rel=1.5e-2)
