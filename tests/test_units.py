"""Every ``units`` attribute the book's results carry parses as a UDUNITS unit (cf-units)."""

from __future__ import annotations

from pathlib import Path

import pytest
import xarray as xr

import trackdeg as td

cf_units = pytest.importorskip("cf_units")

RESULTS = Path(__file__).resolve().parent.parent / "results"


def _units(path: Path):
    """(group/variable, units) of every variable and coordinate of every group of ``path``."""
    with xr.open_datatree(path, engine="netcdf4") as tree:
        for node in tree.subtree:
            for name, var in node.to_dataset(inherit=False).variables.items():
                yield f"{path.name}:{node.path}{name}", var.attrs.get("units")


def _bad(items):
    bad = []
    for where, units in items:
        try:
            ok = isinstance(units, str) and not cf_units.Unit(units).is_unknown()
        except (ValueError, TypeError):
            ok = False
        if not ok:
            bad.append(f"{where} units={units!r}")
    return bad


def test_book_results_units_parse():
    files = sorted(RESULTS.glob("*.nc"))
    assert files, f"no results in {RESULTS}: build the book first (make book)"
    items = [item for path in files for item in _units(path)]
    assert len(items) > 100
    bad = _bad(items)
    assert not bad, "units that are not UDUNITS:\n" + "\n".join(bad)


def test_the_check_catches_a_bad_unit():
    assert _bad([("x", "SI (see parameter)"), ("y", None), ("z", "N m-1")]) == ["x units='SI (see parameter)'",
                                                                                "y units=None"]


def test_parameter_units_parse():
    assert not _bad(td.UNITS.items())
