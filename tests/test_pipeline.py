"""Tests of the chapter driver and of the atomic results writer."""

from __future__ import annotations

import hashlib
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from trackdeg import io as tio


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def _tree(path: Path) -> dict[str, float]:
    return {
        str(p.relative_to(path)): p.stat().st_mtime_ns
        for p in sorted(path.rglob("*"))
        if p.is_file()
    }


def _dataset(scale: float = 1.0) -> xr.Dataset:
    frequency = np.linspace(1.0, 100.0, 8)
    omega = 2 * np.pi * frequency
    receptance = scale / (1e8 - 1e3 * omega**2 + 1j * omega * 5e4)
    return xr.Dataset(
        {
            "receptance": ("frequency", receptance, {"units": "m/N", "long_name": "receptance"}),
            "energy": ((), 2.5 * scale, {"units": "J", "long_name": "dissipated energy"}),
        },
        coords={"frequency": ("frequency", frequency, {"units": "Hz", "long_name": "frequency"})},
    )


def _run_driver(root: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(root / "tools" / "chapters.py"), *args],
        cwd=root,
        capture_output=True,
        text=True,
        timeout=600,
    )


def _model_defaults(driver, root) -> dict:
    chapter = driver.notebook_chapters(root / "_toc.yml", "model")[0]
    return driver.parameter_defaults(chapter.path)


def test_unknown_parameter_is_refused_before_executing(driver, root, tmp_path):
    valid = sorted(_model_defaults(driver, root))
    params = tmp_path / "params.yaml"
    params.write_text("ballast_stifness: 1.0e8\n")
    staging, results = tmp_path / "staging", tmp_path / "results"
    proc = _run_driver(
        root, "run", "--only", "model", "--params", str(params),
        "--staging", str(staging), "--results", str(results),
    )
    assert proc.returncode != 0
    assert "ballast_stifness" in proc.stderr
    assert f"valid parameters: {', '.join(valid)}" in proc.stderr
    assert "running" not in proc.stdout
    assert not staging.exists() and not results.exists()


def test_unknown_parameter_with_output_writes_nothing(root, tmp_path):
    params = tmp_path / "params.yaml"
    params.write_text("ballast_stifness: 1.0e8\n")
    out = tmp_path / "run"
    proc = _run_driver(root, "run", "--only", "model", "--params", str(params), "--output", str(out))
    assert proc.returncode != 0
    assert "ballast_stifness" in proc.stderr
    assert not out.exists()


def test_results_dir_cannot_be_overridden(driver, root):
    chapter = driver.notebook_chapters(root / "_toc.yml", "model")[0]
    with pytest.raises(driver.DriverError, match="results_dir"):
        driver.check_params(chapter, {"results_dir": "/elsewhere"})


def test_unknown_chapter_lists_chapters(driver, root):
    with pytest.raises(driver.DriverError, match="no notebook chapter named 'nope'.*model"):
        driver.notebook_chapters(root / "_toc.yml", "nope")


def test_yaml_floats_stay_floats(driver, data_dir, tmp_path):
    params = tmp_path / "p.yaml"
    params.write_text("value: 2\nother: 1e8\nthird: 3.0\nname: soft\n")
    loaded = driver.load_params(params)
    assert loaded == {"value": 2, "other": 1e8, "third": 3.0, "name": "soft"}
    assert isinstance(loaded["other"], float) and isinstance(loaded["third"], float)
    chapter = driver.notebook_chapters(data_dir / "_toc.yml")[0]
    checked = driver.check_params(chapter, {"value": 2, "fail": False})
    assert isinstance(checked["value"], float) and checked["fail"] is False


def test_parameter_names_come_from_tagged_cell(driver, root, data_dir):
    assert "results_dir" in _model_defaults(driver, root)
    failing = driver.notebook_chapters(data_dir / "_toc.yml")[0]
    assert driver.parameter_defaults(failing.path) == {
        "results_dir": ".", "fail": False, "value": 1.0,
    }


def test_failing_cell_names_chapter_and_exits_nonzero(driver, root, data_dir, tmp_path):
    params = tmp_path / "fail.yaml"
    params.write_text("fail: true\n")
    source = _digest(data_dir / "failing.ipynb")
    with pytest.raises(driver.DriverError) as info:
        driver.run(
            toc=data_dir / "_toc.yml", params_file=params,
            output=tmp_path / "api", log=lambda msg: None,
        )
    assert "chapter failing failed" in str(info.value)
    assert "requested failure" in str(info.value)

    proc = _run_driver(
        root, "--toc", str(data_dir / "_toc.yml"), "run",
        "--params", str(params), "--output", str(tmp_path / "cli"),
    )
    assert proc.returncode != 0
    assert "chapter failing failed: RuntimeError: requested failure" in proc.stderr
    assert _digest(data_dir / "failing.ipynb") == source


def test_reference_run_stages_book_and_reports_time(driver, data_dir, tmp_path):
    staging, results = tmp_path / "staging", tmp_path / "results"
    before = _tree(data_dir)
    times = driver.run(
        toc=data_dir / "_toc.yml", staging=staging, results=results, log=lambda msg: None,
    )
    assert set(times) == {"failing"} and times["failing"] > 0
    assert (staging / "_toc.yml").is_file() and (staging / "intro.md").is_file()
    executed = (staging / "failing.ipynb").read_text()
    assert "2.0" in executed and str(results) in executed
    assert results.is_dir()
    assert _tree(data_dir) == before


def test_user_rerun_writes_output_folder_not_results(driver, root, tmp_path):
    defaults = _model_defaults(driver, root)
    name = next(k for k, v in defaults.items() if isinstance(v, float))
    value = int(round(defaults[name])) + 1
    params = tmp_path / "my-track.yaml"
    params.write_text(f"{name}: {value}\n")
    out = tmp_path / "my-run"
    results = root / "results"
    before = _tree(results) if results.exists() else None
    digests = {p: _digest(results / p) for p in before or {}}
    book_before = _tree(root / "book")
    proc = subprocess.run(
        ["make", "--no-print-directory", "chapter", "NAME=model", f"PARAMS={params}", f"OUT={out}"],
        cwd=root, capture_output=True, text=True, timeout=600,
    )
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "chapter model: ok in" in proc.stdout
    assert (out / "model.ipynb").is_file()
    assert f"{name} = {float(value)!r}" in (out / "model.ipynb").read_text()
    written = sorted(out.glob("*.nc"))
    assert written, "the chapter wrote no NetCDF file into OUT"
    for path in written:
        ds = tio.load_results(path)
        assert ds.attrs[f"param_{name}"] == float(value)
        assert isinstance(ds.attrs[f"param_{name}"], (float, np.floating))
    if before is None:
        assert not results.exists()
    else:
        assert _tree(results) == before
        assert {p: _digest(results / p) for p in before} == digests
    assert _tree(root / "book") == book_before


def test_save_results_writes_mode_0644_with_provenance(tmp_path):
    path = tmp_path / "out.nc"
    tio.save_results(
        _dataset(), path,
        parameters={"speed_kmh": 120.0, "n_supports": 40, "damped": True, "label": "soft", "extra": None},
    )
    assert stat.S_IMODE(path.stat().st_mode) == 0o644
    with xr.open_dataset(path, engine="netcdf4") as raw:
        attrs = dict(raw.attrs)
        assert raw["receptance"].dims == ("frequency", "part")
        assert list(raw["part"].values) == ["re", "im"]
        assert "complex_convention" in raw["receptance"].attrs
    for key in ("trackdeg_version", "git_commit", "created"):
        assert attrs[key]
    assert attrs["created"].endswith("+00:00")
    assert attrs["param_speed_kmh"] == 120.0
    assert attrs["param_n_supports"] == 40
    assert attrs["param_damped"] == 1
    assert attrs["param_label"] == "soft"
    assert attrs["param_extra"] == "None"
    assert [p.name for p in tmp_path.iterdir()] == ["out.nc"]


def test_complex_round_trip_through_part_dimension(tmp_path):
    ds = _dataset()
    tio.save_results(ds, tmp_path / "c.nc")
    back = tio.load_results(tmp_path / "c.nc")
    assert back["receptance"].dtype.kind == "c"
    assert "part" not in back.dims
    np.testing.assert_array_equal(back["receptance"].values, ds["receptance"].values)
    assert back["receptance"].attrs["units"] == "m/N"
    assert "complex_convention" not in back["receptance"].attrs
    assert float(back["energy"]) == 2.5


@pytest.mark.parametrize("target", ["to_netcdf", "replace"])
def test_interrupted_write_keeps_previous_file(tmp_path, monkeypatch, target):
    path = tmp_path / "res.nc"
    tio.save_results(_dataset(1.0), path)
    previous = path.read_bytes()

    if target == "to_netcdf":
        original = xr.Dataset.to_netcdf

        def broken(self, tmp, *args, **kwargs):
            original(self, tmp, *args, **kwargs)
            with open(tmp, "r+b") as fh:
                fh.truncate(100)
            raise OSError("disk full")

        monkeypatch.setattr(xr.Dataset, "to_netcdf", broken)
    else:
        def broken(src, dst):
            raise OSError("interrupted")

        monkeypatch.setattr(tio.os, "replace", broken)

    with pytest.raises(OSError):
        tio.save_results(_dataset(2.0), path)
    assert path.read_bytes() == previous
    assert [p.name for p in tmp_path.iterdir()] == ["res.nc"]


def test_interrupted_first_write_leaves_nothing(tmp_path, monkeypatch):
    def broken(self, *args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(xr.Dataset, "to_netcdf", broken)
    with pytest.raises(KeyboardInterrupt):
        tio.save_results(_dataset(), tmp_path / "new.nc")
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize(
    ("name", "attr"),
    [("energy", "units"), ("receptance", "long_name"), ("frequency", "units")],
)
def test_missing_units_or_long_name_is_refused(tmp_path, name, attr):
    ds = _dataset()
    del ds[name].attrs[attr]
    with pytest.raises(ValueError, match=rf"'{name}' is missing attribute\(s\) {attr}"):
        tio.save_results(ds, tmp_path / "bad.nc")
    assert list(tmp_path.iterdir()) == []


def test_reserved_part_dimension_is_refused(tmp_path):
    ds = _dataset().assign(
        other=("part", [1.0, 2.0], {"units": "1", "long_name": "clash"})
    )
    ds = ds.assign_coords(part=("part", ["a", "b"], {"units": "1", "long_name": "p"}))
    with pytest.raises(ValueError, match="reserved"):
        tio.save_results(ds, tmp_path / "bad.nc")
