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


def test_a_parameter_given_twice_is_refused():
    out = _run("energy", "--speed-kmh", "80", "--set", "ballast_stiffness=1e8", "--set", "ballast_stiffness=2e8")
    assert out.returncode == 2 and "ballast_stiffness" in out.stderr and "more than once" in out.stderr
    assert "Traceback" not in out.stderr


def test_numerics_can_be_set():
    out = _run("energy", "--speed-kmh", "20", "--numerics", "max_frequency=3000", "--numerics", "min_harmonics=40")
    assert out.returncode == 0, out.stderr
    numerics = td.Numerics(max_frequency=3000.0, min_harmonics=40)
    expected = td.energy_per_unit_damping(td.solve(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, 20 / 3.6, numerics=numerics))
    assert json.loads(out.stdout)["energy_per_unit_damping"][0] == pytest.approx(expected, rel=1e-12)
    for bad, message in ((["--numerics", "fast"], "NAME=VALUE"),
                         (["--numerics", "panels_per_zone=0"], "panels_per_zone"),
                         (["--numerics", "tolerance=x"], "tolerance")):
        out = _run("energy", "--speed-kmh", "20", *bad)
        assert out.returncode == 2 and message in out.stderr and "Traceback" not in out.stderr


def test_json_never_holds_nan():
    out = _run("energy", "--speed-kmh", "80", "--set", "ballast_stiffness=1e300")
    assert "NaN" not in out.stdout and "Infinity" not in out.stdout and "Traceback" not in out.stderr
    if out.returncode == 0:
        json.loads(out.stdout, parse_constant=lambda c: pytest.fail(f"JSON holds {c}"))
    else:
        assert "ballast_stiffness" in out.stderr or "finite" in out.stderr


def test_speeds_are_quoted_in_the_unit_given():
    out = _run("energy", "--speed-kmh", "5000")
    assert "5000 km/h" in out.stderr and "m/s" not in out.stderr
    out = _run("energy", "--speed-kmh", "-10")
    assert "-10 km/h" in out.stderr


def test_huge_count_is_one_line(tmp_path):
    out = _run("sweep", "--speed-kmh", "0:100:10000000000", "--set-range", "ballast_stiffness=3e7:4e7:2",
               "-o", str(tmp_path / "x.nc"))
    assert out.returncode == 2 and "COUNT" in out.stderr and "Traceback" not in out.stderr


def test_broken_pipe_is_quiet():
    proc = subprocess.Popen([EXE, "stiffness"], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()   # the reader goes away before the output is written
    err = proc.stderr.read().decode()
    proc.wait(timeout=300)
    assert err == ""


def test_ctrl_c_ends_a_sweep_in_one_line(tmp_path):
    import signal
    import time

    out = tmp_path / "s.nc"
    proc = subprocess.Popen([EXE, "sweep", "--speed-kmh", "100:110:2", "--set-range", "ballast_stiffness=3e7:2e8:6",
                             "--numerics", "harmonics=100", "--workers", "1", "--chunk-size", "1", "-o", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    parts = tmp_path / "s.nc.parts"
    deadline = time.monotonic() + 120
    while not list(parts.glob("chunk-*.nc")):
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.02)
    proc.send_signal(signal.SIGINT)
    stdout, stderr = proc.communicate(timeout=120)
    assert proc.returncode == 130 and stdout == ""
    assert "interrupted" in stderr and len(stderr.strip().splitlines()) == 1, stderr
    assert list(parts.glob("chunk-*.nc"))   # the finished chunks are kept for a rerun


def test_sweep_skips_unsolvable_cases_on_request(tmp_path):
    soft = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, ballast_stiffness=2e6)[0]
    kmh = 3.6 * (td.critical_speed(soft) + td.critical_speed(td.NOMINAL_TRACK)) / 2
    args = ["sweep", "--speed-kmh", f"50,{kmh}", "--set-range", "ballast_stiffness=5e7,2e6", "--workers", "1"]
    out = _run(*args, "-o", str(tmp_path / "a.nc"))
    assert out.returncode == 2 and f"speed_kmh = {kmh:g} km/h" in out.stderr and "--skip-unsolvable" in out.stderr
    assert not (tmp_path / "a.nc.parts").exists() or not list((tmp_path / "a.nc.parts").glob("chunk-*"))
    out = _run(*args, "--skip-unsolvable", "-o", str(tmp_path / "b.nc"))
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout)["unsolvable_cases"] == 1
