"""A rerun renders and stays true: chapters rerun with parameters far from nominal.

Each rerun goes through ``make chapter`` (the user's path) and is checked on what a reader
sees: the executed notebook (glued values) and the rendered HTML page (numbers filled in,
no raw markup, no degenerate range, no error output), plus the figures for slides.

The chapters take 30-60 s each (the sensitivity chapter several minutes), so CI runs the
``CI_RERUNS`` subset: every parameter set once and every cheap chapter once. The whole
matrix (every chapter with every set) runs with ``TRACKDEG_FULL_RERUNS=1`` (``make test-reruns``).
"""

from __future__ import annotations

import html
import json
import os
import re
import subprocess
from pathlib import Path

import pytest

from trackdeg.io import load_results

ROOT = Path(__file__).resolve().parent.parent
PARAMETER_SETS = {
    "stiff-ballast": {"ballast_stiffness": 200e6},
    "doubled-ballast-damping": {"ballast_damping": 110e3},
    "wide-sleepers": {"sleeper_spacing": 0.7},
    "soft-pad": {"pad_stiffness": 60e6},
}
CHAPTERS = ["model", "energy", "stiffness", "parametric", "sensitivity", "explorer"]
CI_RERUNS = {("energy", "doubled-ballast-damping"), ("stiffness", "stiff-ballast"),
             ("model", "wide-sleepers"), ("explorer", "soft-pad")}
"""Reruns of the default test run: each parameter set once, on the chapters that cost least."""
FULL = os.environ.get("TRACKDEG_FULL_RERUNS") == "1"
KNOWN_DEFECTS: dict[tuple[str, str], str] = {}  # (chapter, parameter set): a defect of its prose, still open


def _readme_example() -> tuple[str, str]:
    """The rerun example of the README: its YAML block and its make command."""
    text = (ROOT / "README.md").read_text()
    section = text.split("## Rerun one chapter with your own parameters", 1)[1].split("\n## ", 1)[0]
    yaml_block = re.search(r"```yaml\n(.*?)```", section, re.S).group(1)
    command = re.search(r"```bash\n(make chapter [^\n]*)\n", section).group(1)
    return yaml_block, command


def make_chapter(name: str, params: Path | None, out: Path) -> subprocess.CompletedProcess:
    args = ["make", "--no-print-directory", "chapter", f"NAME={name}", f"OUT={out}"]
    if params is not None:
        args.append(f"PARAMS={params}")
    return subprocess.run(args, cwd=ROOT, capture_output=True, text=True, timeout=3600)


def _glued(notebook: Path) -> dict[str, str]:
    """Name -> text/plain representation of every value a notebook glued."""
    found = {}
    for cell in json.loads(notebook.read_text())["cells"]:
        for output in cell.get("outputs", []):
            name = output.get("metadata", {}).get("scrapbook", {}).get("name")
            if name:
                plain = [v for k, v in output.get("data", {}).items() if k.endswith("text/plain")]
                found[name] = "".join(plain[0]) if plain else ""
    return found


def _visible_text(page: str) -> str:
    for tag in ("script", "style", "pre", "code", "textarea"):
        page = re.sub(rf"<{tag}\b.*?</{tag}>", " ", page, flags=re.S | re.I)
    return html.unescape(re.sub(r"<[^>]+>", " ", page))


def check_rerun(name: str, out: Path) -> list[str]:
    """What is wrong with the rerun of chapter ``name`` in ``out`` (empty when nothing)."""
    problems = []
    notebook, page = out / f"{name}.ipynb", out / "html" / f"{name}.html"
    for key, value in _glued(notebook).items():
        if re.fullmatch(r"''|\"\"|\[\]|.*\bnan\b.*", value.strip(), re.I | re.S):
            problems.append(f"glued value {key} is {value!r}")
    for cell in json.loads(notebook.read_text())["cells"]:
        for output in cell.get("outputs", []):
            if output.get("output_type") == "error" or "Traceback" in "".join(output.get("text", "")):
                problems.append(f"error output in cell {cell.get('execution_count')}")
    text = _visible_text(page.read_text(encoding="utf-8"))
    for raw in ("{glue:", "{glue}", ":::", "```", "{admonition}", "{dropdown}"):
        if raw in text:
            at = text.index(raw)
            problems.append(f"raw markup {raw!r} on the page: ...{text[max(0, at - 60):at + 60]}...")
    for match in re.finditer(r"(?<![\d.])(\d+(?:\.\d+)?)\s*[–-]\s*\1(?![\d.])\s*(km/h|Hz|MN/m|%|kN|m\b)", text):
        problems.append(f"degenerate range {match.group(0)!r}")
    for match in re.finditer(r"\b(?:at|of|to|from|is|are|and)\s{2,}(?:km/h|Hz|MN/m|%)", text):
        problems.append(f"empty value in {text[max(0, match.start() - 40):match.end()]!r}")
    for match in re.finditer(r"(?:[=≈]\s*nan\b|\bnan\s*(?:km/h|Hz|MN/m|kN|%))", text, re.I):
        problems.append(f"NaN in the prose: {text[max(0, match.start() - 60):match.end() + 20]!r}")
    return problems


def _cases():
    for name in CHAPTERS:
        for label in PARAMETER_SETS:
            marks = []
            if (name, label) not in CI_RERUNS:
                marks.append(pytest.mark.skipif(not FULL, reason="full rerun matrix: TRACKDEG_FULL_RERUNS=1"))
            if (name, label) in KNOWN_DEFECTS:
                marks.append(pytest.mark.xfail(reason=KNOWN_DEFECTS[name, label], strict=False))
            yield pytest.param(name, label, marks=marks, id=f"{name}-{label}")


@pytest.mark.parametrize(("name", "label"), list(_cases()))
def test_rerun_far_from_nominal_stays_true(name, label, tmp_path):
    params = tmp_path / "params.yaml"
    params.write_text("".join(f"{k}: {v!r}\n" for k, v in PARAMETER_SETS[label].items()))
    out = tmp_path / "out"
    proc = make_chapter(name, params, out)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert check_rerun(name, out) == []
    ds = load_results(out / f"{name}.nc")
    for key, value in PARAMETER_SETS[label].items():
        assert ds.attrs[f"param_{key}"] == value
    # the page, the results and the figures say what this run is
    page = _visible_text((out / "html" / f"{name}.html").read_text(encoding="utf-8"))
    assert "This page was run with:" in page and "(book: " in page
    assert ds.attrs["track_name"].startswith("nominal, ") and ds.attrs["param_results_dir"] == str(out)
    assert not [p.name for p in (out / "figures").iterdir() if re.search(r"-fig\d+\.", p.name)]
    assert "MissingIDFieldWarning" not in proc.stdout + proc.stderr


def test_readme_example_runs_as_written(tmp_path):
    """The README's example, with its parameters and chapter as written (OUT and PARAMS in tmp_path)."""
    yaml_block, command = _readme_example()
    params = tmp_path / "my-track.yaml"
    params.write_text(yaml_block)
    name = re.search(r"NAME=(\S+)", command).group(1)
    results = ROOT / "results"
    before = {p: p.stat().st_mtime_ns for p in results.glob("*")} if results.exists() else {}
    book = {p: p.stat().st_mtime_ns for p in (ROOT / "book").glob("*")}
    out = tmp_path / "my-run"
    proc = make_chapter(name, params, out)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    assert f"open {out / 'html' / (name + '.html')}" in proc.stdout
    page = (out / "html" / f"{name}.html").read_text(encoding="utf-8")
    mathjax = re.findall(r'<script[^>]+src="([^"]*mathjax[^"]*)"', page, re.I)
    assert mathjax and all(not re.match(r"(https?:)?//", src) for src in mathjax)
    assert all((out / "html" / src.split("?")[0]).is_file() for src in mathjax)
    assert re.search(r'href="_static/reading\.css', page), "the page lacks the book's stylesheet"
    assert 'class="toggle' in page or "dropdown" in page, "solutions are not folded"
    pngs, svgs = sorted((out / "figures").glob("*.png")), sorted((out / "figures").glob("*.svg"))
    assert pngs and [p.stem for p in pngs] == [p.stem for p in svgs]
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in pngs)
    assert all(b"<svg" in p.read_bytes()[:2000] for p in svgs)
    ds = load_results(out / f"{name}.nc")
    for line in yaml_block.splitlines():
        if ":" in line and not line.lstrip().startswith("#"):
            key, value = (s.strip() for s in line.split(":", 1))
            assert ds.attrs[f"param_{key}"] == float(value)
    assert check_rerun(name, out) == []
    after = {p: p.stat().st_mtime_ns for p in results.glob("*")} if results.exists() else {}
    assert after == before
    assert {p: p.stat().st_mtime_ns for p in (ROOT / "book").glob("*")} == book


# ---------------------------------------------------------------- what a rerun's page and files say about it

def test_rerun_banner_names_each_change_against_the_book(driver):
    chapter = driver.find_chapter("parametric")
    checked = driver.check_params(chapter, {"pad_stiffness": 200e6, "speed_max_kmh": 250})
    text = driver.banner(driver.changes(chapter, checked))
    assert r"This page was run with: $k_\mathrm{p}$ = 200 MN/m (book: 1000 MN/m)" in text  # Table 1: 1000 MN/m
    assert "`speed_max_kmh` = 250 (book: 300)" in text
    assert text.startswith("```{admonition}") and text.rstrip().endswith("```")
    same = driver.check_params(chapter, {"pad_stiffness": 1000e6, "speed_max_kmh": 300})
    assert driver.changes(chapter, same) == []  # the book's own values change nothing
    assert "the book's own parameters" in driver.banner([])


def test_banner_goes_under_the_title_of_the_page(driver, tmp_path):
    notebook = tmp_path / "c.ipynb"
    cells = [{"cell_type": "code", "source": "x = 1", "metadata": {}, "outputs": []},
             {"cell_type": "markdown", "source": "# Title\n\nThe first paragraph.", "metadata": {}}]
    notebook.write_text(json.dumps({"cells": cells, "metadata": {}, "nbformat": 4, "nbformat_minor": 5}))
    driver.add_banner(notebook, "BOX\n")
    source = json.loads(notebook.read_text())["cells"][1]["source"]
    assert source.startswith("# Title\n") and source.index("BOX") < source.index("The first paragraph.")


def test_figures_are_named_by_what_they_show(driver):
    png = {"image/png": "iVBORw0KGgo="}
    svg = {**png, "image/svg+xml": "<svg><!-- train speed (km/h) --><!-- Fig 3: nominal track --></svg>"}
    cells = [{"cell_type": "markdown", "source": "# The chapter\n"},
             {"cell_type": "code", "source": "", "outputs": [{"data": png}]},
             {"cell_type": "markdown", "source": "## Why the stiff *subgrade* has $f_1$ peaks\n"},
             {"cell_type": "code", "source": "", "outputs": [{"data": png}, {"data": {"text/plain": "x"}},
                                                            {"data": png}, {"data": svg}]}]
    assert [name for _, name in driver.figure_names(cells)] == [
        "the-chapter", "why-the-stiff-subgrade-has-peaks", "why-the-stiff-subgrade-has-peaks-2",
        "paper-fig3-nominal-track"]


def test_chapters_are_read_without_nbformat_warnings(driver):
    """Cell ids normalised before papermill: nothing warns that missing ids "will become a hard error"."""
    import warnings

    import nbformat

    for chapter in driver.read_toc():
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            nb = driver.normalised(chapter.path)
            nbformat.validate(nb)
            driver.parameter_defaults(chapter.path)
        ids = [cell["id"] for cell in nb.cells]
        assert len(set(ids)) == len(ids) and ids == [c["id"] for c in driver.normalised(chapter.path).cells]


def test_results_record_the_output_folder_not_the_staging_one(driver, tmp_path):
    import numpy as np
    import xarray as xr

    from trackdeg.io import save_results

    staging, out = tmp_path / ".run-abc123", tmp_path / "my-run"
    data = xr.Dataset({"e": ("s", np.ones(2), {"units": "m2 s-1", "long_name": "energy"})},
                      coords={"s": ("s", [1.0, 2.0], {"units": "m s-1", "long_name": "speed"})})
    save_results(data, staging / "c.nc", parameters={"results_dir": str(staging), "speed_max_kmh": 250.0})
    driver.record_output_folder(staging, out)
    attrs = load_results(staging / "c.nc").attrs
    assert attrs["param_results_dir"] == str(out) and attrs["param_speed_max_kmh"] == 250.0


def test_executed_notebook_has_cell_ids_and_names_its_source(driver, data_dir, tmp_path):
    """The normalised notebook goes to papermill; the executed copy names its source file, not the whole node."""
    driver.run("failing", data_dir / "_toc.yml", tmp_path / "staging", tmp_path / "results", log=lambda msg: None)
    nb = json.loads((tmp_path / "staging" / "failing.ipynb").read_text())
    assert nb["metadata"]["papermill"]["input_path"] == "failing.ipynb"
    ids = [cell.get("id") for cell in nb["cells"]]
    assert all(ids) and len(set(ids)) == len(ids)
