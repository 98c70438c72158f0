"""The words the chapters glue, decided from synthetic numbers."""

import numpy as np
import pytest
import xarray as xr

from trackdeg.paper import measures, words


def test_runs_join_neighbours_and_single_values():
    assert words.runs([80, 85, 90, 250, 300, 295]) == "80–90, 250 and 295–300 km/h"
    assert words.runs([100.0]) == "100 km/h"
    assert words.runs([]) == "none"


def test_exceedance_names_never_and_sometimes():
    text = words.exceedance({"a": np.array([]), "b": np.array([]), "c": np.array([250.0, 255.0])},
                            {"a": "A", "b": "B", "c": "C"})
    assert text == "smaller than that of A and B at every speed, and larger than that of C at 250–255 km/h"
    assert words.exceedance({"a": np.array([10.0])}, {"a": "A"}) == "larger than that of A at 10 km/h"


def test_speeds_exceeding_compares_each_other_parameter():
    speed = np.array([10.0, 20.0, 30.0]) / 3.6
    delta = xr.DataArray([[1.0, 2.0, 3.0], [2.0, 2.0, 2.0], [0.5, 0.5, 0.5]], dims=("parameter", "speed"),
                         coords={"parameter": ["x", "y", "z"], "speed": speed, "speed_kmh": ("speed", speed * 3.6)})
    out = measures.speeds_exceeding(delta, "x")
    assert list(out) == ["y", "z"]
    np.testing.assert_allclose(out["y"], [30.0])
    np.testing.assert_allclose(out["z"], [10.0, 20.0, 30.0])


def test_relation_names_the_side_of_the_limit():
    assert words.relation(1.2e-4, 1e-4) == "above"
    assert words.relation(0.9e-4, 1e-4) == "below"
    assert words.relation(1e-4, 1e-4) == "equal to"
    assert words.relation(2.0, 1.0, below="within", above="beyond") == "beyond"
    with pytest.raises(ValueError):
        words.relation(float("nan"), 1.0)
