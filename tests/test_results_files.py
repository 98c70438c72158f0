"""The book's results files: one per chapter that saves results, in groups, each recording what it solved."""

from __future__ import annotations

from pathlib import Path

from trackdeg.io import load_tree
from trackdeg.parameters import TRACK_PARAMETERS, WHEEL_PARAMETERS

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "results"
GLOBAL = ("Conventions", "title", "source", "references", "history", "trackdeg_version", "git_commit", "git_dirty")


def _saving(driver):
    """The chapters that write a results file."""
    return [c for c in driver.read_toc() if "save_results(" in c.path.read_text(encoding="utf-8")]


def _problems(path: Path) -> list[str]:
    tree = load_tree(path)
    problems = [f"{path.name}: no global attribute {key}" for key in GLOBAL if key not in tree.attrs]
    if "doi:10.1016/j.jsv.2018.01.029" not in str(tree.attrs.get("references")):
        problems.append(f"{path.name}: the references do not give the paper's DOI")
    if not tree.children:
        problems.append(f"{path.name}: no groups")
    for node in tree.subtree:
        attrs = node.attrs
        varied = set(str(attrs.get("varied", "")).split()) | set(str(attrs.get("swept", "")).split())
        lacking = [name for name in (*TRACK_PARAMETERS, *WHEEL_PARAMETERS) if name not in attrs and name not in varied]
        if lacking:
            problems.append(f"{path.name}:{node.path} does not record {', '.join(lacking)}")
        if not any(key.startswith("numerics_") for key in attrs):
            problems.append(f"{path.name}:{node.path} does not record its numerics")
    return problems


def test_every_chapter_that_saves_writes_one_file_in_groups_that_record_what_they_solved(driver):
    chapters = _saving(driver)
    assert len(chapters) >= 8
    missing = [c.name for c in chapters if not (RESULTS / f"{c.name}.nc").is_file()]
    assert not missing, f"no results file of {', '.join(missing)} in {RESULTS}: build the book first (make book)"
    problems = [p for c in chapters for p in _problems(RESULTS / f"{c.name}.nc")]
    assert not problems, "\n".join(problems)


def test_the_check_catches_a_group_without_its_track(tmp_path):
    import xarray as xr

    import trackdeg as td
    from trackdeg.io import save_results

    ds = xr.Dataset({"e": ((), 1.0, {"units": "m2 s-1", "long_name": "E_b/c_b"})})
    path = save_results({"a": ds}, tmp_path / "x.nc", wheel=td.NOMINAL_WHEEL, numerics=td.DEFAULT_NUMERICS)
    problems = _problems(path)
    assert any("x.nc:/a does not record bending_stiffness" in p for p in problems)
    assert not any("numerics" in p or "DOI" in p or "global" in p for p in problems)


def test_the_parametric_chapter_runs_after_the_energy_chapter_whose_sweeps_it_reads(driver):
    assert "$(STAGE)/book/parametric.ipynb: $(STAGE)/book/energy.ipynb" in driver.rules().splitlines()


def test_the_chapter_that_gathers_the_claims_runs_after_every_chapter_that_records_them(driver):
    """The first page's claims table is glued by the notes chapter from the other chapters' ``claims`` groups."""
    recording = [c.name for c in driver.read_toc() if "claims.group(" in c.path.read_text(encoding="utf-8")]
    assert {"model", "energy", "stiffness", "parametric", "sensitivity", "notes"} <= set(recording)
    rule = next(line for line in driver.rules().splitlines() if line.startswith("$(STAGE)/book/notes.ipynb:"))
    assert all(f"$(STAGE)/book/{name}.ipynb" in rule.split(":", 1)[1] for name in recording if name != "notes")
