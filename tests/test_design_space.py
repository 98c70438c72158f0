"""Design-space sweeps: grid and sample values equal single-case calls, resume after a kill,
the Dask path on a local cluster, progress bars and the ``trackdeg sweep`` command line."""

import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest
import xarray as xr
from sweep_child import SLOW, kill_when_chunks

import trackdeg as td
from trackdeg import cli
from trackdeg.io import load_results
from trackdeg.sweeps import executors, parts_directory
from trackdeg.sweeps.cases import result_names

RTOL = 1e-8  # not bitwise: the quadrature panels end at poles that move with the last bit of the speed
# (140 km/h given as 140 / 3.6 or as 140 * (1 / 3.6)), which moves results by up to ~1e-9


def single(speed, outputs=("energy_per_unit_damping",), numerics=td.DEFAULT_NUMERICS, **values):
    """One case, evaluated directly (every solve runs BLAS on one thread, as in a sweep)."""
    track, wheel = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, **values)
    return list(td.evaluate(track, wheel, speed, outputs, beam="timoshenko", numerics=numerics, warn=False).values())


def test_grid_equals_single_cases():
    outputs = ["energy_per_unit_damping", "contact_force_amplitude", "static_stiffness_midspan",
               "dynamic_stiffness_variation_1"]
    ds = td.sweep(speed_kmh=[80.0, 140.0], ballast_stiffness=[30e6, 200e6], pad_stiffness=[100e6, 1000e6],
                  sleeper_mass=100.0, outputs=outputs, client="serial")
    assert ds.energy_per_unit_damping.dims == ("speed_kmh", "ballast_stiffness", "pad_stiffness")
    assert ds.attrs["sleeper_mass"] == 100.0 and "ballast_stiffness" not in ds.attrs
    for name in ds.variables:
        assert {"units", "long_name"} <= set(ds[name].attrs), name
    np.testing.assert_allclose(ds.speed, ds.speed_kmh / 3.6)
    for kmh in (80.0, 140.0):
        for kb in (30e6, 200e6):
            for kp in (100e6, 1000e6):
                sel = ds.sel(speed_kmh=kmh, ballast_stiffness=kb, pad_stiffness=kp)
                want = single(kmh / 3.6, outputs, ballast_stiffness=kb, pad_stiffness=kp, sleeper_mass=100.0)
                got = [float(sel[o]) for o in result_names(outputs)]  # outputs, then their estimates
                np.testing.assert_allclose(got[0], want[0], rtol=RTOL)
                # the stiffnesses go through an ill-conditioned static solve (eq 51), whose last
                # ~5 digits depend on the memory layout of the operands
                np.testing.assert_allclose(got[1:len(outputs)], want[1:len(outputs)], rtol=RTOL)
                # the waveform estimates are differences of nearly equal truncations (Richardson), which
                # magnify those last digits: equal to 1e-5, far finer than any tolerance they are held to
                np.testing.assert_allclose(got[len(outputs):], want[len(outputs):], rtol=1e-5)
    # the published single-case API agrees as well
    t, w = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, ballast_stiffness=30e6, pad_stiffness=100e6,
                              sleeper_mass=100.0)
    e = td.energy_per_unit_damping(td.solve(t, w, 80 / 3.6))
    np.testing.assert_allclose(ds.energy_per_unit_damping[0, 0, 0], e, rtol=RTOL)


def test_sample_equals_single_cases_and_crosses_speed():
    rng = np.random.default_rng(1)
    cases = {"ballast_stiffness": rng.uniform(30e6, 200e6, 3), "sleeper_spacing": rng.uniform(0.5, 0.7, 3)}
    ds = td.sweep(cases=cases, speed=[25.0, 40.0], client="serial", chunk_size=2)
    assert ds.energy_per_unit_damping.dims == ("case", "speed")
    np.testing.assert_array_equal(ds.ballast_stiffness, cases["ballast_stiffness"])
    for i in range(3):
        for v in (25.0, 40.0):
            want = single(v, ballast_stiffness=cases["ballast_stiffness"][i],
                          sleeper_spacing=cases["sleeper_spacing"][i])[0]
            np.testing.assert_allclose(ds.energy_per_unit_damping.sel(case=i, speed=v), want, rtol=RTOL)
    # a list of dicts, with the speed as a column, gives the same values
    rows = [{"ballast_stiffness": kb, "sleeper_spacing": ls, "speed": 25.0}
            for kb, ls in zip(cases["ballast_stiffness"], cases["sleeper_spacing"])]
    ds2 = td.sweep(cases=rows, client="serial")
    np.testing.assert_allclose(ds2.energy_per_unit_damping, ds.energy_per_unit_damping.sel(speed=25.0), rtol=RTOL)
    # and so does a fixed speed, which becomes an attribute
    ds3 = td.sweep(cases=cases, speed_kmh=90.0, client="serial")
    assert ds3.energy_per_unit_damping.dims == ("case",) and ds3.attrs["speed"] == 25.0
    np.testing.assert_allclose(ds3.energy_per_unit_damping, ds2.energy_per_unit_damping, rtol=RTOL)


@pytest.mark.parametrize("kwargs, match", [
    ({"speed": [20.0], "bogus": [1.0, 2.0]}, "unknown parameter"),
    ({"speed": [20.0], "ballast_stiffness": [-1.0, 50e6]}, "ballast_stiffness"),
    ({"ballast_stiffness": [30e6, 50e6]}, "speed exactly once"),
    ({"speed": [20.0], "speed_kmh": [80.0]}, "speed exactly once"),
    ({"speed": [20.0], "outputs": ["nope"]}, "unknown output"),
    ({"speed": [20.0], "pad_damping": [np.nan]}, "finite"),
    ({"speed": [-1.0]}, "speed"),
    ({"speed": 20.0}, "nothing to sweep"),
])
def test_validation(kwargs, match):
    with pytest.raises(ValueError, match=match):
        td.sweep(client="serial", **kwargs)


SLOW_NUMERICS = "td.Numerics(harmonics=100)"  # ~0.1 s a case: slow enough to kill halfway


def test_resume_after_kill(tmp_path, monkeypatch):
    store = tmp_path / "sweep.nc"
    parts = parts_directory(store)
    script = textwrap.dedent(f"""
        import trackdeg as td
        td.sweep(numerics={SLOW_NUMERICS}, client="serial", store={str(store)!r}, progress=False, **{SLOW!r})
    """)
    kill_when_chunks(subprocess.Popen([sys.executable, "-c", script]), parts, 2, timeout=60)
    assert not store.exists()
    finished = len(list(parts.glob("chunk-*.nc")))
    assert 2 <= finished < 10

    calls = []
    original = executors.evaluate_chunk
    monkeypatch.setattr(executors, "evaluate_chunk", lambda *a: calls.append(a[0]) or original(*a))
    resumed = td.sweep(numerics=td.Numerics(harmonics=100), client="serial", store=store, **SLOW)
    assert len(calls) == 10 - finished  # only the missing chunks were computed
    assert store.exists() and not parts.exists()
    whole = td.sweep(numerics=td.Numerics(harmonics=100), client="serial", **SLOW)
    np.testing.assert_allclose(resumed.energy_per_unit_damping, whole.energy_per_unit_damping, rtol=RTOL)
    xr.testing.assert_equal(resumed.drop_vars(list(resumed.data_vars)), whole.drop_vars(list(whole.data_vars)))
    assert resumed.energy_per_unit_damping.attrs["units"] == "m2 s-1"

    # rerunning a finished sweep reads the file and computes nothing
    calls.clear()
    again = td.sweep(numerics=td.Numerics(harmonics=100), client="serial", store=store, **SLOW)
    assert calls == []
    xr.testing.assert_identical(again, resumed)


def test_store_of_another_sweep(tmp_path):
    store = tmp_path / "s.nc"
    parts = parts_directory(store)
    parts.mkdir()
    (parts / "manifest.json").write_text('{"signature": "other"}')
    with pytest.raises(ValueError, match="different sweep"):
        td.sweep(speed=[30.0], ballast_stiffness=[50e6, 60e6], client="serial", store=store)
    ds = td.sweep(speed=[30.0], ballast_stiffness=[50e6, 60e6], client="serial", store=store, overwrite=True)
    assert load_results(store).energy_per_unit_damping.shape == (1, 2) and ds.sizes["speed"] == 1


def test_progress_bar(capsys):
    td.sweep(speed=[30.0], ballast_stiffness=[50e6, 60e6], client="serial", progress=True)
    assert "trackdeg sweep" in capsys.readouterr().err
    td.sweep(speed=[30.0], ballast_stiffness=[50e6, 60e6], client="serial")  # not a terminal: silent
    td.sweep(speed=[30.0], ballast_stiffness=[50e6, 60e6], client="serial", progress=False)
    assert capsys.readouterr().err == ""


def test_command_line(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    out = cli.run(["sweep", "--speed-kmh", "80:140:2", "--set-range", "ballast_stiffness=30e6:200e6:3",
                   "--set", "pad_stiffness=200e6", "--workers", "1", "-o", "r.nc"])
    assert out["dims"] == {"speed_kmh": 2, "ballast_stiffness": 3}
    ds = load_results(tmp_path / "r.nc")
    assert ds.energy_per_unit_damping.dims == ("speed_kmh", "ballast_stiffness")
    np.testing.assert_allclose(ds.ballast_stiffness, [30e6, 115e6, 200e6])
    assert ds.attrs["pad_stiffness"] == 200e6
    want = single(140 / 3.6, ballast_stiffness=200e6, pad_stiffness=200e6)[0]
    np.testing.assert_allclose(ds.energy_per_unit_damping.sel(speed_kmh=140, ballast_stiffness=200e6), want,
                               rtol=RTOL)
    for bad in (["--speed-kmh", "80:140", "-o", "x.nc"],
                ["--speed-kmh", "80:140:2", "--set-range", "ballast_stiffness=-1:2e8:3", "-o", "x.nc"],
                ["--speed-kmh", "80", "--set-range", "nope=1:2:3", "-o", "x.nc"],
                ["--speed-kmh", "80", "--set", "pad_stiffness=1e8", "--set-range", "pad_stiffness=1e8:2e8:2",
                 "-o", "x.nc"]):
        with pytest.raises((ValueError, SystemExit)):
            cli.run(["sweep", *bad])
    assert cli.main(["sweep", "--speed-kmh", "-5", "--set-range", "ballast_stiffness=3e7:4e7:2", "-o", "x.nc"]) == 2
    assert not (tmp_path / "x.nc").exists()


def test_dask_local_cluster():
    distributed = pytest.importorskip("distributed")
    kw = dict(speed_kmh=[80.0, 140.0], ballast_stiffness=[30e6, 60e6, 100e6], wheel_mass=[600.0, 1200.0])
    serial = td.sweep(client="serial", **kw)
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=None) as cluster, distributed.Client(cluster) as client:
        on_client = td.sweep(client=client, chunk_size=2, **kw)
        on_address = td.sweep(client=cluster.scheduler_address, **kw)
        workers = {w for w in client.run(os.getpid).values()}
    assert len(workers) == 2 and os.getpid() not in workers
    default_local = td.sweep(client="local", n_workers=2, **kw)  # the default path for large sweeps
    for ds in (on_client, on_address, default_local):
        np.testing.assert_allclose(ds.energy_per_unit_damping, serial.energy_per_unit_damping, rtol=RTOL)
        xr.testing.assert_equal(ds.drop_vars(list(ds.data_vars)), serial.drop_vars(list(serial.data_vars)))


def test_local_cluster_tls_and_worker_environment():
    pytest.importorskip("distributed")
    pytest.importorskip("cryptography")
    kw = dict(speed=[30.0], ballast_stiffness=[50e6, 60e6], progress=False)
    import dask

    with executors.worker_environment():
        env = dask.config.get("distributed.nanny.pre-spawn-environ")
    # (the workers' own os.environ is not checked: Dask's nanny writes these variables into the
    # parent's os.environ, so a plain LocalCluster made earlier in this process leaks into it)
    assert int(env["MALLOC_MMAP_THRESHOLD_"]) >= 2**24 and int(env["MALLOC_TRIM_THRESHOLD_"]) >= 2**24
    with executors.client_for("local", 1, 1, security=True) as client:
        assert client.scheduler.address.startswith("tls://")
        on_tls = td.sweep(client=client, **kw)
    np.testing.assert_allclose(on_tls.energy_per_unit_damping, td.sweep(client="serial", **kw).energy_per_unit_damping,
                               rtol=RTOL)
    with pytest.raises(ValueError, match="security"):
        td.sweep(client="local", security="yes", **kw)
