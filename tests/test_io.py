"""Results files: groups, CF global attributes, provenance, one atomic write."""

from __future__ import annotations

import dataclasses
import importlib.util
import json
import os
import re
import subprocess
import sys

import numpy as np
import pytest
import xarray as xr

import trackdeg as td
from trackdeg import io as tio
from trackdeg import provenance


def _sweep():
    return xr.Dataset({"energy": ("speed", np.array([0.0, 1.5, 2.5]), {"units": "m2 s-1", "long_name": "E_b/c_b"})},
                      coords={"speed": ("speed", [0.0, 10.0, 20.0], {"units": "m s-1", "long_name": "train speed"})})


def _receptance():
    return xr.Dataset({"receptance": ("frequency", np.array([1 + 2j, 3 - 1j]), {"units": "m N-1", "long_name": "H"})},
                      coords={"frequency": ("frequency", [10.0, 20.0], {"units": "Hz", "long_name": "frequency"})},
                      attrs={"beam": "euler"})


def test_groups_round_trip_without_renaming(tmp_path):
    # two groups with the same dimension name and different coordinates: no renaming to merge
    other = _sweep().assign_coords(speed=("speed", [5.0, 6.0, 7.0], {"units": "m s-1", "long_name": "train speed"}))
    path = tio.save_results({"sweep": _sweep(), "fine": other, "receptance": _receptance()}, tmp_path / "c.nc",
                            {"speed_max_kmh": 300.0}, track=td.NOMINAL_TRACK, wheel=td.NOMINAL_WHEEL,
                            numerics=td.DEFAULT_NUMERICS, beam="timoshenko")
    tree = tio.load_tree(path)
    assert sorted(tree.children) == ["fine", "receptance", "sweep"]
    np.testing.assert_array_equal(tree["fine"].to_dataset().speed, [5.0, 6.0, 7.0])
    np.testing.assert_array_equal(tio.load_results(path, "receptance").receptance, [1 + 2j, 3 - 1j])
    assert tree.attrs["param_speed_max_kmh"] == 300.0
    # every group records what it was solved with; a group's own value wins
    for name in ("sweep", "fine", "receptance"):
        attrs = tree[name].attrs
        assert attrs["ballast_stiffness"] == td.NOMINAL_TRACK.ballast_stiffness
        assert attrs["contact_stiffness"] == td.NOMINAL_WHEEL.contact_stiffness
        assert attrs["numerics_max_frequency"] == td.DEFAULT_NUMERICS.max_frequency
        assert attrs["numerics_harmonics"] == "None"
    assert tree["sweep"].attrs["beam"] == "timoshenko" and tree["receptance"].attrs["beam"] == "euler"
    # the file really has groups (read by plain netCDF4, not xarray)
    netCDF4 = pytest.importorskip("netCDF4")
    with netCDF4.Dataset(path) as nc:
        assert sorted(nc.groups) == ["fine", "receptance", "sweep"]


def test_cf_global_attributes_and_history(tmp_path):
    path = tio.save_results(_sweep().assign_attrs(history="2020-01-01 made by hand"), tmp_path / "s.nc",
                            title="a test")
    attrs = tio.load_results(path).attrs
    assert attrs["Conventions"].startswith("CF-1.")
    assert attrs["title"] == "a test"
    assert "10.1016/j.jsv.2018.01.029" in attrs["references"]
    assert attrs["source"].startswith("trackdeg ")
    lines = attrs["history"].splitlines()
    assert lines[0] == "2020-01-01 made by hand" and "written by trackdeg" in lines[1]
    for key in ("trackdeg_version", "trackdeg_release", "git_commit", "git_dirty", "created"):
        assert key in attrs


def test_provenance_records_a_dirty_tree_as_dirty(monkeypatch):
    answers = {("rev-parse", "HEAD"): "a" * 40, ("rev-parse", "--show-toplevel"): None}
    monkeypatch.setattr(provenance, "_git", lambda *a: answers.get(a, " M trackdeg/io.py"))
    info = tio.version_info()
    assert info.dirty is True and info.commit == "a" * 40 and info.attrs["git_dirty"] == 1
    monkeypatch.setattr(provenance, "_git", lambda *a: answers.get(a, ""))
    assert tio.version_info().dirty is False


def test_provenance_matches_git_in_a_checkout():
    root = subprocess.run(["git", "rev-parse", "--show-toplevel"], cwd=os.path.dirname(tio.__file__),
                          capture_output=True, text=True)
    if root.returncode:
        pytest.skip("trackdeg is not in a git work tree")
    head = subprocess.run(["git", "rev-parse", "HEAD"], cwd=root.stdout.strip(), capture_output=True, text=True)
    status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=root.stdout.strip(),
                            capture_output=True, text=True)
    info = tio.version_info()
    assert info.commit == head.stdout.strip()
    assert info.dirty is bool(status.stdout.strip())
    assert info.release in info.version and info.release[0].isdigit()
    local = re.search(r"\+g([0-9a-f]+)", info.version)
    if importlib.util.find_spec("setuptools_scm") and local:  # the version is of this commit, not of the install
        assert head.stdout.startswith(local.group(1))


def test_version_from_installed_metadata_when_there_is_no_repository(monkeypatch):
    monkeypatch.setattr(provenance, "_git", lambda *a: None)
    monkeypatch.setattr(provenance, "_installed_version", lambda: "0.1.dev3+gabc1234.d20261216")
    info = tio.version_info()
    assert (info.release, info.commit, info.dirty) == ("0.1.dev3", "abc1234", True)
    monkeypatch.setattr(provenance, "_installed_version", lambda: "0.2.0")
    assert tio.version_info().dirty is None


def test_atomic_write_cleans_up_after_a_killed_writer(tmp_path):
    target = tmp_path / "out.json"
    # a writer killed with SIGKILL leaves its temporary file behind
    code = ("import os, sys; from trackdeg.io import atomic_write\n"
            "def w(tmp):\n    tmp.write_text('half'); os._exit(9)\n"
            f"atomic_write({str(target)!r}, w)\n")
    proc = subprocess.run([sys.executable, "-c", code])
    assert proc.returncode == 9
    assert [p.name for p in tmp_path.iterdir()][0].startswith(".out.json.")
    tio.atomic_write(target, lambda tmp: tmp.write_text("whole"))
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"] and target.read_text() == "whole"


def test_atomic_write_leaves_previous_file_on_error(tmp_path):
    target = tmp_path / "a.txt"
    tio.atomic_write(target, lambda tmp: tmp.write_text("old"))

    def broken(tmp):
        tmp.write_text("ne")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError):
        tio.atomic_write(target, broken)
    assert target.read_text() == "old" and [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_unwritable_outputs_are_refused_before_any_work(tmp_path):
    with pytest.raises(ValueError, match="is a directory"):
        tio.check_writable(tmp_path)
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        if os.access(locked, os.W_OK):
            pytest.skip("running as a user who may write anywhere")
        with pytest.raises(ValueError, match="not a writable folder"):
            tio.save_results(_sweep(), locked / "sub" / "r.nc")
    finally:
        locked.chmod(0o700)
    assert tio.check_writable(tmp_path / "new" / "r.nc").name == "r.nc"


def test_group_without_units_is_refused_by_name(tmp_path):
    bad = _sweep()
    del bad.energy.attrs["units"]
    with pytest.raises(ValueError, match="'energy' of group '/oat' is missing attribute"):
        tio.save_results({"good": _sweep(), "oat": bad}, tmp_path / "x.nc")
    assert list(tmp_path.iterdir()) == []


def test_parameter_metadata_gives_the_netcdf_attributes():
    for name, info in td.PARAMETERS.items():
        assert info.attrs == {"units": td.UNITS[name], "long_name": info.long_name}


def test_swept_parameters_are_not_recorded_as_fixed(tmp_path):
    grid = _sweep().assign_attrs(varied="ballast_stiffness")
    sample = _sweep().assign_attrs(swept="pad_stiffness wheel_mass speed")
    path = tio.save_results({"grid": grid, "sample": sample}, tmp_path / "g.nc", track=td.NOMINAL_TRACK,
                            wheel=td.NOMINAL_WHEEL)
    tree = tio.load_tree(path)
    assert "ballast_stiffness" not in tree["grid"].attrs and "pad_stiffness" in tree["grid"].attrs
    assert "pad_stiffness" not in tree["sample"].attrs and "wheel_mass" not in tree["sample"].attrs
    assert tree["sample"].attrs["ballast_stiffness"] == td.NOMINAL_TRACK.ballast_stiffness


def _stored(tmp_path, **solved):
    solved = {"track": td.NOMINAL_TRACK, "wheel": td.NOMINAL_WHEEL, "numerics": td.DEFAULT_NUMERICS,
              "beam": "timoshenko", **solved}
    return tio.save_results({"sweep": _sweep()}, tmp_path / "producer.nc", **solved)


def _never():
    raise AssertionError("computed although the stored group matches")


def test_reuse_reads_a_group_solved_as_asked_at_the_speeds_asked(tmp_path):
    path = _stored(tmp_path)
    ds, note = tio.reuse_results(path, "sweep", _never, track=td.NOMINAL_TRACK, wheel=td.NOMINAL_WHEEL,
                                 numerics=td.DEFAULT_NUMERICS, beam="timoshenko", coords={"speed": [20.0, 0.0]})
    assert note == "read from producer.nc, group sweep"
    np.testing.assert_array_equal(ds.energy, [2.5, 0.0])


@pytest.mark.parametrize(("asked", "reason"), [
    ({"track": td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, ballast_stiffness=100e6)[0]},
     "ballast_stiffness"),
    ({"wheel": td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, wheel_mass=1200.0)[1]}, "wheel_mass"),
    ({"numerics": td.Numerics(max_frequency=1000.0)}, "numerics_max_frequency"),
    ({"beam": "euler"}, "beam"),
    ({"coords": {"speed": [0.0, 15.0]}}, "speed does not hold"),
])
def test_reuse_computes_what_was_solved_otherwise(tmp_path, asked, reason):
    path = _stored(tmp_path)
    solved = {"track": td.NOMINAL_TRACK, "wheel": td.NOMINAL_WHEEL, "numerics": td.DEFAULT_NUMERICS,
              "beam": "timoshenko", **asked}
    ds, note = tio.reuse_results(path, "sweep", lambda: xr.Dataset(attrs={"fresh": 1}), **solved)
    assert ds.attrs == {"fresh": 1} and note.startswith("computed here (producer.nc") and reason in note


def test_reuse_computes_without_the_file_or_the_group(tmp_path):
    path = _stored(tmp_path)
    for where, group in ((tmp_path / "absent.nc", "sweep"), (path, "absent")):
        ds, note = tio.reuse_results(where, group, lambda: xr.Dataset(attrs={"fresh": 1}), track=td.NOMINAL_TRACK)
        assert ds.attrs == {"fresh": 1} and "not found" in note


def test_reuse_ignores_the_stored_value_of_a_varied_parameter(tmp_path):
    path = tio.save_results({"grid": _sweep().assign_attrs(varied="ballast_stiffness")}, tmp_path / "p.nc",
                            track=td.NOMINAL_TRACK, wheel=td.NOMINAL_WHEEL)
    other, _ = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, ballast_stiffness=100e6)
    assert tio.reuse_results(path, "grid", _never, track=other, wheel=td.NOMINAL_WHEEL)[1].startswith("read")
    stiffer, _ = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, pad_stiffness=500e6)
    assert tio.reuse_results(path, "grid", dict, track=stiffer)[1].startswith("computed")


def test_reuse_trusts_a_sweep_s_own_record_of_its_numerics_over_the_file_s(tmp_path):
    own = json.dumps(dataclasses.asdict(td.Numerics(max_frequency=1000.0)))  # as the sweeps record it
    path = tio.save_results({"sweep": _sweep().assign_attrs(numerics=own)}, tmp_path / "p.nc",
                            track=td.NOMINAL_TRACK, wheel=td.NOMINAL_WHEEL, numerics=td.DEFAULT_NUMERICS)
    _, note = tio.reuse_results(path, "sweep", dict, track=td.NOMINAL_TRACK, wheel=td.NOMINAL_WHEEL,
                                numerics=td.DEFAULT_NUMERICS)
    assert note.startswith("computed here") and "numerics" in note
    _, note = tio.reuse_results(path, "sweep", _never, track=td.NOMINAL_TRACK, wheel=td.NOMINAL_WHEEL)
    assert note.startswith("read")  # numerics not asked for: not compared


def test_track_name_names_the_changes_from_the_nominal_track():
    """A rerun's results say which track they are: the nominal name and every changed parameter."""
    import trackdeg as td
    from trackdeg.io import run_attributes, track_label

    assert track_label(td.NOMINAL_TRACK, td.NOMINAL_WHEEL) == "nominal"
    track, wheel = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, pad_stiffness=200e6, wheel_mass=600.0)
    assert track_label(track, wheel) == "nominal, k_p = 200 MN/m, m_w = 600 kg"
    assert track_label(track) == "nominal, k_p = 200 MN/m"  # without the wheel, the track's own changes
    assert run_attributes(track, wheel)["track_name"] == "nominal, k_p = 200 MN/m, m_w = 600 kg"
    rail, _ = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, mass_per_length=60.0)
    assert track_label(rail) == "nominal, ρ A = 60 kg/m"
    import dataclasses
    assert track_label(dataclasses.replace(track, name="stiff subgrade")) == "stiff subgrade"
