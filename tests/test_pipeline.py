"""Tests of the chapter driver and of the atomic results writer."""

from __future__ import annotations

import hashlib
import json
import os
import stat
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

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


def _run_driver(root: Path, *args: str, **env: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, str(root / "tools" / "chapters.py"), *args],
        cwd=root, capture_output=True, text=True, timeout=600, env={**os.environ, **env},
    )


def _chapter(driver, name):
    return driver.find_chapter(name)


def test_unknown_parameter_is_refused_before_executing(driver, root, tmp_path):
    params = tmp_path / "params.yaml"
    params.write_text("ballast_stifness: 1.0e8\n")
    out = tmp_path / "run"
    proc = _run_driver(root, "rerun", "model", "--params", str(params), "--output", str(out))
    assert proc.returncode == 1
    assert "'ballast_stifness'" in proc.stderr
    assert "valid parameters:" in proc.stderr and "ballast_stiffness" in proc.stderr and "speed_min_kmh" in proc.stderr
    assert "running" not in proc.stdout
    assert not out.exists()


def test_track_fields_at_top_level_fold_into_overrides(driver):
    checked = driver.check_params(_chapter(driver, "model"), {"ballast_stiffness": 100_000_000, "speed_max_kmh": 200})
    assert checked == {"overrides": {"ballast_stiffness": 1e8}, "speed_max_kmh": 200.0}
    assert isinstance(checked["overrides"]["ballast_stiffness"], float)
    merged = driver.check_params(_chapter(driver, "energy"),
                                 {"overrides": {"pad_stiffness": 2e8}, "sleeper_spacing": 0.7})
    assert merged == {"overrides": {"pad_stiffness": 2e8, "sleeper_spacing": 0.7}}


@pytest.mark.parametrize(("params", "message"), [
    ({"overrides": {"ballast_stifness": 1e8}},
     "unknown track/wheel field.*'ballast_stifness'.*valid: .*ballast_stiffness"),
    ({"ballast_stiffness": -1e6}, "ballast_stiffness.*out of range"),
    ({"ballast_stiffness": "soft"}, "ballast_stiffness must be a number; got the string 'soft'"),
    ({"ballast_stiffness": True}, "ballast_stiffness must be a real number, not bool"),
    ({"overrides": {"pad_damping": 1e4}, "pad_damping": 2e4}, "given twice.*pad_damping"),
    ({"doubling_speeds_kmh": 50.0}, "doubling_speeds_kmh must be a list"),
    ({"speed_max_kmh": "fast"}, "speed_max_kmh must be a float"),
    ({"largest_harmonics": 4.5}, "largest_harmonics must be a int"),
    ({"results_dir": "/elsewhere"}, "results_dir.*set by the driver"),
])
def test_bad_parameters_are_refused_by_name(driver, params, message):
    with pytest.raises(driver.DriverError, match=message):
        driver.check_params(_chapter(driver, "model"), params)


def test_chapter_without_overrides_refuses_track_fields(driver):
    with pytest.raises(driver.DriverError, match="unknown parameter.*'ballast_stiffness'.*valid parameters: beam"):
        driver.check_params(_chapter(driver, "notes"), {"ballast_stiffness": 1e8})


def test_parameter_given_twice_in_yaml_is_refused(driver, tmp_path):
    params = tmp_path / "p.yaml"
    params.write_text("ballast_stiffness: 1e8\nspeed_max_kmh: 200\nballast_stiffness: 2e8\n")
    with pytest.raises(driver.DriverError, match="given twice: ballast_stiffness"):
        driver.load_params(params)


def test_unknown_chapter_lists_chapters(driver):
    with pytest.raises(driver.DriverError, match="no notebook chapter named 'nope'.*model"):
        driver.find_chapter("nope")


def test_yaml_floats_stay_floats(driver, data_dir, tmp_path):
    params = tmp_path / "p.yaml"
    params.write_text("value: 2\nother: 1e8\nthird: 3.0\nname: soft\n")
    loaded = driver.load_params(params)
    assert loaded == {"value": 2, "other": 1e8, "third": 3.0, "name": "soft"}
    assert isinstance(loaded["other"], float) and isinstance(loaded["third"], float)
    chapter = driver.find_chapter("failing", data_dir / "_toc.yml")
    checked = driver.check_params(chapter, {"value": 2, "fail": False})
    assert isinstance(checked["value"], float) and checked["fail"] is False


def test_parameter_names_come_from_tagged_cell(driver, data_dir):
    failing = driver.find_chapter("failing", data_dir / "_toc.yml")
    assert driver.parameter_defaults(failing.path) == {"results_dir": ".", "fail": False, "value": 1.0}


def test_every_chapter_takes_overrides_but_notes(driver):
    for chapter in driver.read_toc():
        defaults = driver.parameter_defaults(chapter.path)
        assert ("overrides" in defaults) == (chapter.name not in ("notes", "glossary")), chapter.name
        if "overrides" in defaults:
            assert defaults["overrides"] == {}, chapter.name
        text = chapter.path.read_text()
        assert ("td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, **overrides)" in text
                or chapter.name in ("notes", "glossary"))
        assert "bending_stiffness" not in defaults and "ballast_stiffness" not in defaults, chapter.name


def test_parameters_cells_give_units(driver):
    """Every numeric knob of a parameters cell carries a comment (its unit, or what it counts)."""
    import papermill

    for chapter in driver.read_toc():
        for name, info in papermill.inspect_notebook(str(chapter.path)).items():
            if name not in ("results_dir", "beam", "overrides", "rail_lower", "rail_upper") and info["help"] == "":
                raise AssertionError(f"{chapter.name}: parameter {name} has no unit comment")


def test_failing_cell_names_chapter_and_exits_nonzero(driver, root, data_dir, tmp_path):
    params = tmp_path / "fail.yaml"
    params.write_text("fail: true\n")
    source = _digest(data_dir / "failing.ipynb")
    with pytest.raises(driver.DriverError) as info:
        driver.rerun("failing", params, tmp_path / "api", toc=data_dir / "_toc.yml", html=False, log=lambda m: None)
    assert "chapter failing failed" in str(info.value) and "requested failure" in str(info.value)
    assert sorted(p.name for p in (tmp_path / "api").iterdir()) == ["failing.failed.ipynb"]

    proc = _run_driver(root, "--toc", str(data_dir / "_toc.yml"), "rerun", "failing", "--no-html",
                       "--params", str(params), "--output", str(tmp_path / "cli"))
    assert proc.returncode == 1
    assert "chapter failing failed: RuntimeError: requested failure" in proc.stderr
    assert _digest(data_dir / "failing.ipynb") == source


def test_reference_run_executes_into_staging_over_ipc(driver, root, data_dir, tmp_path):
    staging, results = tmp_path / "staging", tmp_path / "results"
    before = _tree(data_dir)
    seconds = driver.run("failing", data_dir / "_toc.yml", staging, results, log=lambda msg: None)
    assert seconds > 0
    executed = (staging / "failing.ipynb").read_text()
    assert "2.0" in executed and str(results) in executed
    assert results.is_dir() and _tree(data_dir) == before
    assert sorted(p.name for p in staging.iterdir()) == ["failing.ipynb"], "IPC sockets or partial files left behind"
    proc = _run_driver(root, "--toc", str(data_dir / "_toc.yml"), "rerun", "failing", "--no-html",
                       "--output", str(tmp_path / "cli"))
    assert proc.returncode == 0, proc.stderr
    assert "without encryption" not in proc.stdout + proc.stderr


def test_rules_make_a_reader_depend_on_the_chapter_it_reads(driver, data_dir, tmp_path):
    for name, source in (("first", "save('first.nc')"), ("second", "load('first.nc')")):
        nb = json.loads((data_dir / "failing.ipynb").read_text())
        nb["cells"][-1]["source"] = source
        (tmp_path / f"{name}.ipynb").write_text(json.dumps(nb))
    (tmp_path / "intro.md").write_text("# intro\n")
    (tmp_path / "_toc.yml").write_text("format: jb-book\nroot: intro\nchapters:\n- file: first\n- file: second\n")
    rules = driver.rules(tmp_path / "_toc.yml").splitlines()
    assert "EXECUTED := $(STAGE)/first.ipynb $(STAGE)/second.ipynb" in rules
    assert "$(STAGE)/second.ipynb: $(STAGE)/first.ipynb" in rules
    assert not any(line.startswith("$(STAGE)/first.ipynb:") for line in rules)


@pytest.mark.parametrize("out", ["book", "results", ".", "trackdeg/x", "_build", "tests", ".."])
def test_output_may_not_be_a_project_folder(driver, root, out):
    before = _tree(root / "book")
    proc = subprocess.run(["make", "--no-print-directory", "chapter", "NAME=model", f"OUT={out}"],
                          cwd=root, capture_output=True, text=True, timeout=600)
    assert proc.returncode != 0
    assert "choose another one" in proc.stderr
    assert _tree(root / "book") == before


def test_make_chapter_passes_names_without_a_shell(root, tmp_path):
    pwned = tmp_path / "pwned"
    for var in (f"NAME=model'; touch {pwned}; echo '", f'NAME=model"; touch {pwned}; echo "'):
        proc = subprocess.run(["make", "--no-print-directory", "chapter", var], cwd=root,
                              capture_output=True, text=True, timeout=600)
        assert proc.returncode != 0
        assert "no notebook chapter named" in proc.stderr
    proc = subprocess.run(["make", "--no-print-directory", "chapter", "NAME=model",
                           f"PARAMS={tmp_path}/x'$(touch {pwned})'.yaml"],
                          cwd=root, capture_output=True, text=True, timeout=600)
    assert proc.returncode != 0 and "cannot read parameter file" in proc.stderr
    assert not pwned.exists()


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


def _live_explorer(driver, root, tmp_path) -> Path:
    chapter = driver.Chapter("explorer_live", "book/explorer_live", root / "book" / "explorer_live.ipynb")
    driver.execute(chapter, tmp_path / "live.ipynb", tmp_path, {"speed_step_kmh": 40.0}, cell_timeout=120)
    return tmp_path / "live.ipynb"


def test_live_explorer_runs_headless_against_the_model(driver, root, tmp_path):
    """papermill runs the widget notebook to the end (it hung while the figure sat in an Output widget)."""
    outputs = [o for c in json.loads(_live_explorer(driver, root, tmp_path).read_text())["cells"]
               for o in c.get("outputs", [])]
    assert not any(o.get("output_type") == "error" for o in outputs)
    assert any("application/vnd.jupyter.widget-view+json" in o.get("data", {}) for o in outputs), "no sliders"
    assert len([o for o in outputs if "image/png" in o.get("data", {})]) == 1, "not one figure"


def test_live_explorer_slider_redraws_the_figure(root, tmp_path):
    """A front end's slider update (a comm message, as JupyterLab sends it) replaces the figure by a new one."""
    from jupyter_client.manager import KernelManager

    cells = json.loads((root / "book" / "explorer_live.ipynb").read_text())["cells"]
    code = ["".join(c["source"]) for c in cells if c["cell_type"] == "code"]
    code.insert(code.index(next(c for c in code if "speed_step_kmh =" in c)) + 1, "speed_step_kmh = 40.0")
    km = KernelManager(kernel_name="trackdeg", transport="ipc", ip=str(tmp_path / "kernel"))
    km.start_kernel(cwd=str(tmp_path))
    kc = km.client()
    kc.start_channels()
    try:
        kc.wait_for_ready(timeout=60)
        shown = []
        for source in code:
            reply = kc.execute_interactive(source, timeout=120, output_hook=shown.append)
            assert reply["content"]["status"] == "ok", reply["content"]
        before = [m["content"]["data"]["image/png"] for m in shown if "image/png" in m["content"].get("data", {})]
        assert len(before) == 1
        found = []
        kc.execute_interactive('print(sliders["ballast_mn"].model_id, shown.display_id)', timeout=60,
                               output_hook=lambda msg: found.append(msg["content"].get("text", "")))
        model_id, display_id = "".join(found).split()
        state = {"method": "update", "state": {"value": 150.0}, "buffer_paths": []}
        kc.shell_channel.send(kc.session.msg("comm_msg", {"comm_id": model_id, "data": state}))
        while True:
            msg = kc.get_iopub_msg(timeout=120)
            if msg["msg_type"] == "update_display_data":
                break
        assert msg["content"]["transient"]["display_id"] == display_id
        assert msg["content"]["data"]["image/png"] not in ("", before[0])
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)


def test_launch_buttons_need_the_repository_url(driver, root, monkeypatch):
    """Without a URL the theme would fail the build on its launch buttons: they are left out, as on a rerun's page."""
    for url in ("", "https://git.example.org/trackdeg"):  # no URL, or a host the theme cannot link to
        monkeypatch.setattr(driver, "repository_url", lambda root=root, url=url: url)
        assert "launch_buttons" not in driver.book_config(root)
    monkeypatch.setattr(driver, "repository_url", lambda root=root: "https://github.com/example/trackdeg")
    config = driver.book_config(root)
    assert config["repository"]["url"] == "https://github.com/example/trackdeg" and config["launch_buttons"]
    assert "launch_buttons" not in driver.book_config(root, launch=False)


def test_launch_buttons_render_with_a_repository_url(driver, root, monkeypatch, tmp_path):
    """The book's configuration draws Binder and Colab buttons on a notebook page (theme options merged)."""
    monkeypatch.setattr(driver, "repository_url", lambda root=root: "https://github.com/example/trackdeg")
    config = driver.book_config(root)
    config["sphinx"]["config"]["html_static_path"] = []  # the page needs no static files of the book
    (tmp_path / "_config.yml").write_text(yaml.safe_dump(config, sort_keys=False))
    (tmp_path / "_toc.yml").write_text("format: jb-book\nroot: page\n")
    cell = {"cell_type": "code", "id": "c1", "metadata": {}, "execution_count": 1, "outputs": [], "source": "1 + 1"}
    (tmp_path / "page.ipynb").write_text(json.dumps({
        "cells": [{"cell_type": "markdown", "id": "m1", "metadata": {}, "source": "# Page"}, cell], "nbformat": 4,
        "nbformat_minor": 5, "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3"},
                                          "language_info": {"name": "python"}}}))
    proc = subprocess.run([str(Path(sys.executable).with_name("jupyter-book")), "build", str(tmp_path), "--builder",
                           "html", "-W"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    page = (tmp_path / "_build" / "html" / "page.html").read_text()
    assert "https://mybinder.org/v2/gh/example/trackdeg/main?urlpath=lab/tree/page.ipynb" in page
    assert "https://colab.research.google.com/github/example/trackdeg/blob/main/page.ipynb" in page


def test_project_kernel_and_lab_are_installed(root):
    """`make` installs the project's kernel into .venv (what `make lab` and the driver use) and JupyterLab."""
    from jupyter_client.kernelspec import KernelSpecManager

    spec = KernelSpecManager().get_kernel_spec("trackdeg")
    assert Path(spec.argv[0]).absolute().parent == Path(sys.executable).absolute().parent
    lab = subprocess.run([str(Path(sys.executable).with_name("jupyter-lab")), "--version"],
                         capture_output=True, text=True, timeout=120)
    assert lab.returncode == 0, lab.stderr
