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


def test_runs_of_a_subset_take_the_grid_step():
    # 70 and 80 km/h on a 5 km/h grid are not neighbours; without the step they read as one run
    assert words.runs([70, 80]) == "70–80 km/h"
    assert words.runs([70, 80], step=5.0) == "70 and 80 km/h"
    assert words.runs([70, 75, 80, 90], step=5.0) == "70–80 and 90 km/h"


def test_trend_verb_turns_the_trend_word_into_a_verb():
    assert [words.trend_verb(w) for w in ("growing", "falling", "constant", "varies", "peaks at 150 km/h")] == [
        "grows", "falls", "stays constant", "varies", "peaks at 150 km/h"]
    values = [1.157, 1.197, 1.182, 1.192]  # up, down, up: no monotonic word
    assert words.trend_verb(words.trend_word(values)) == "varies"


def test_share_phrase_says_every_none_or_the_percentage_without_rounding_to_an_end():
    assert words.share_phrase(1.0) == "at every one of the speeds"
    assert words.share_phrase(0.0, "the runs") == "at none of the runs"
    assert words.share_phrase(634 / 6144, "the runs") == "at 10 % of the runs"
    assert words.share_phrase(0.999) == "at nearly 100 % of the speeds"
    assert words.share_phrase(0.001) == "at under 1 % of the speeds"
    with pytest.raises(ValueError, match="share"):
        words.share_phrase(1.5)


def test_relation_names_the_side_of_the_limit():
    assert words.relation(1.2e-4, 1e-4) == "above"
    assert words.relation(0.9e-4, 1e-4) == "below"
    assert words.relation(1e-4, 1e-4) == "equal to"
    assert words.relation(2.0, 1.0, below="within", above="beyond") == "beyond"
    with pytest.raises(ValueError):
        words.relation(float("nan"), 1.0)
