"""The sweep store under code changes, damage and slips of the hand: nothing served stale, nothing
mixed, nothing deleted that is not the store's own, every unsolvable case named before any work."""

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
from sweep_child import SLOW, kill_when_chunks

import trackdeg as td
from trackdeg.io import load_results

PACKAGE = Path(td.__file__).resolve().parent
NUMERICS = td.Numerics(harmonics=100)  # ~0.1 s a case: slow enough to kill halfway
FAST = dict(speed=[30.0], ballast_stiffness=[50e6, 60e6], client="serial", progress=False)


def parts_of(store: Path) -> Path:
    return store.with_name(store.name + ".parts")


def edited_package(tmp_path) -> Path:
    """A copy of trackdeg whose E_b/c_b is twice the true one: "the code changed"."""
    root = tmp_path / "edited"
    shutil.copytree(PACKAGE, root / "trackdeg", ignore=shutil.ignore_patterns("__pycache__"))
    with open(root / "trackdeg" / "energy.py", "a") as fh:
        fh.write("\n_true = energy_per_unit_damping\n\n\ndef energy_per_unit_damping(solution):\n"
                 "    return 2 * _true(solution)\n")
    return root


def run_child(store, pythonpath=None, kill_after=None, kwargs="FAST"):
    """Run a sweep into ``store`` in a child process; kill it once ``kill_after`` chunks are on disk."""
    script = textwrap.dedent(f"""
        import trackdeg as td
        SLOW, FAST = {SLOW!r}, {FAST!r}
        td.sweep(numerics=td.Numerics(harmonics=100) if {kwargs!r} == "SLOW" else td.DEFAULT_NUMERICS,
                 store={str(store)!r}, **{{"client": "serial", "progress": False, **{kwargs}}})
    """)
    env = dict(os.environ, PYTHONPATH=str(pythonpath)) if pythonpath else None
    proc = subprocess.Popen([sys.executable, "-c", script], env=env, cwd=store.parent)
    if kill_after is None:
        assert proc.wait(timeout=300) == 0
        return
    kill_when_chunks(proc, parts_of(store), kill_after, timeout=120)


def fresh_slow():
    return td.sweep(numerics=NUMERICS, client="serial", **SLOW)


def test_finished_file_of_other_code_is_not_served(tmp_path):
    store = tmp_path / "s.nc"
    run_child(store, edited_package(tmp_path))
    stale = load_results(store).energy_per_unit_damping
    with pytest.warns(UserWarning, match="other trackdeg code"):
        ds = td.sweep(store=store, **FAST)
    fresh = td.sweep(**FAST)
    np.testing.assert_allclose(stale, 2 * fresh.energy_per_unit_damping, rtol=1e-12)  # the edit took effect
    np.testing.assert_array_equal(ds.energy_per_unit_damping, fresh.energy_per_unit_damping)


def test_resume_after_code_change_does_not_mix(tmp_path):
    store = tmp_path / "s.nc"
    run_child(store, edited_package(tmp_path), kill_after=3, kwargs="SLOW")
    with pytest.warns(UserWarning, match="other trackdeg code"):
        resumed = td.sweep(numerics=NUMERICS, client="serial", store=store, **SLOW)
    np.testing.assert_array_equal(resumed.energy_per_unit_damping, fresh_slow().energy_per_unit_damping)


@pytest.mark.parametrize("damage", ["flip", "swap", "truncate"])
def test_damaged_or_misplaced_chunk_is_recomputed(tmp_path, damage):
    store = tmp_path / "s.nc"
    run_child(store, kill_after=3, kwargs="SLOW")
    parts = parts_of(store)
    a, b = parts / "chunk-000000.nc", parts / "chunk-000001.nc"
    assert a.exists() and b.exists()
    if damage == "flip":   # one value changed in the last digits, the file otherwise intact
        with xr.open_dataset(a, engine="netcdf4") as ds:
            ds = ds.load()
        ds["values"][0, 0] = ds["values"][0, 0] * (1 + 1e-9)
        ds.to_netcdf(a, engine="netcdf4")
    elif damage == "swap":
        tmp = parts / "x"
        a.rename(tmp), b.rename(a), tmp.rename(b)
    else:
        a.write_bytes(a.read_bytes()[:100])
    with pytest.warns(UserWarning, match="chunk-00000[01].nc .*recomputing"):
        resumed = td.sweep(numerics=NUMERICS, client="serial", store=store, **SLOW)
    np.testing.assert_array_equal(resumed.energy_per_unit_damping, fresh_slow().energy_per_unit_damping)


def test_overwrite_never_deletes_a_folder_that_is_not_a_store(tmp_path):
    store = tmp_path / "s.nc"
    parts = parts_of(store)
    parts.mkdir()
    (parts / "notes.txt").write_text("my thesis")
    (parts / "manifest.json").write_text("{}")
    for overwrite in (False, True):
        with pytest.raises(ValueError, match="not a trackdeg sweep store"):
            td.sweep(store=store, overwrite=overwrite, **FAST)
    assert (parts / "notes.txt").read_text() == "my thesis"


def test_another_file_is_not_replaced_without_overwrite(tmp_path):
    store = tmp_path / "s.nc"
    td.sweep(store=store, **{**FAST, "ballast_stiffness": [70e6, 80e6]})   # another sweep's result
    before = store.read_bytes()
    with pytest.raises(ValueError, match="another sweep"):
        td.sweep(store=store, **FAST)
    assert store.read_bytes() == before
    other = tmp_path / "notes.nc"
    other.write_text("not a result")
    with pytest.raises(ValueError, match="not a NetCDF file"):
        td.sweep(store=other, **FAST)
    assert other.read_text() == "not a result"
    ds = td.sweep(store=store, overwrite=True, **FAST)
    np.testing.assert_array_equal(load_results(store).ballast_stiffness, [50e6, 60e6])
    assert ds.sizes["ballast_stiffness"] == 2


def _supercritical_grid():
    """A grid whose nominal track is subcritical at every speed but whose softest ballast is not."""
    soft = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, ballast_stiffness=2e6)[0]
    v_soft, v_nom = td.critical_speed(soft), td.critical_speed(td.NOMINAL_TRACK)
    assert v_soft < v_nom
    return dict(speed_kmh=[50.0, 3.6 * (v_soft + v_nom) / 2], ballast_stiffness=[50e6, 2e6])


def test_unsolvable_case_named_before_any_work(tmp_path):
    store = tmp_path / "s.nc"
    grid = _supercritical_grid()
    with pytest.raises(ValueError, match=r"case 3 of 4 \(speed_kmh = .* km/h, ballast_stiffness = 2e\+06 N m-1\)"
                                         r".*critical speed .* km/h"):
        td.sweep(store=store, client="serial", chunk_size=1, progress=False, **grid)
    assert not list(parts_of(store).glob("chunk-*")) and not store.exists()


def test_unsolvable_cases_stored_as_nan_on_request(tmp_path):
    grid = _supercritical_grid()
    with pytest.warns(UserWarning, match="1 of 4 cases could not be solved.*case 3 of 4"):
        ds = td.sweep(client="serial", on_error="nan", **grid)
    assert ds.failed.values.tolist() == [[0, 0], [0, 1]]
    assert np.isnan(ds.energy_per_unit_damping[1, 1]) and np.all(np.isfinite(ds.energy_per_unit_damping[0]))
    assert ds.attrs["failed_cases"] == 1


def test_output_path_checked_before_any_work(tmp_path):
    with pytest.raises(ValueError, match="is a directory"):
        td.sweep(store=tmp_path, **FAST)
    (tmp_path / "file").write_text("")
    with pytest.raises(ValueError, match="is a file, not a directory"):
        td.sweep(store=tmp_path / "file" / "s.nc", **FAST)


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0, reason="root writes anywhere")
def test_read_only_output_refused_before_any_work(tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        with pytest.raises(ValueError, match="not writable"):
            td.sweep(store=ro / "s.nc", **FAST)
    finally:
        ro.chmod(0o755)


@pytest.mark.parametrize("kwargs, match", [
    ({"speed_kmh": [-5.0, 80.0]}, "speed_kmh = -5 km/h"),
    ({"speed": [20.0], "numerics": "fast"}, "numerics must be"),
    ({"speed": [20.0], "on_error": "skip"}, "on_error"),
    ({"speed": np.zeros(10**5), "ballast_stiffness": np.ones(10**4)}, "more than a sweep takes"),
])
def test_bad_sweeps_refused_in_one_line(kwargs, match):
    with pytest.raises(ValueError, match=match):
        td.sweep(client="serial", **{"ballast_stiffness": [5e7, 6e7], **kwargs})
