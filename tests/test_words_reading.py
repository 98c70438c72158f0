"""The words of the sentences that must follow a rerun: decided from synthetic numbers."""

import numpy as np
import pytest
import xarray as xr

from trackdeg.paper import measures, phrases, words


def test_moves_phrase_follows_the_predicted_speeds_in_the_order_of_the_values():
    # values given out of order: the phrase sorts by value, not by position
    assert phrases.moves_phrase([99, 114, 88], [900, 600, 1200], "a heavier wheel") == \
        "a heavier wheel moves the knee to lower speed"
    assert phrases.moves_phrase([88, 99, 114], [600, 900, 1200], "a heavier sleeper") == \
        "a heavier sleeper moves the knee to higher speed"
    assert phrases.moves_phrase([99.01, 99.02, 99.0], [1, 2, 3], "x") == "x does not move the knee"
    assert phrases.moves_phrase([90, 99, 95], [1, 2, 3], "x") == "x moves the knee back and forth"


def test_within_widens_the_span_of_the_points():
    assert phrases.within(90.0, [114, 99, 88])
    assert not phrases.within(80.0, [114, 99, 88])
    assert phrases.within(84.0, [114, 99, 88], tolerance=5.0)
    with pytest.raises(ValueError, match="finite"):
        phrases.within(float("nan"), [1, 2])


def test_reproduces_phrase_counts_only_agreeing_verdicts():
    both = {"A": words.AGREES, "B": words.AGREES}
    assert phrases.reproduces_phrase(both) == "reproduces both of the paper's statements"
    assert phrases.reproduces_phrase({"A": words.AGREES, "B": words.DIFFERS}) == \
        "reproduces the paper's statement that A, not the one that B"
    assert phrases.reproduces_phrase({"A": words.INCONCLUSIVE, "B": words.DIFFERS}) == \
        "reproduces none of the paper's statements"
    assert phrases.reproduces_phrase({"A": words.AGREES, "B": words.AGREES, "C": words.AGREES}) == \
        "reproduces all 3 of the paper's statements"


def test_steep_phrase_splits_the_speeds_by_change_against_difference():
    text = phrases.steep_phrase([80, 140, 250], [0.15, 0.69, 0.02], [-0.11, -0.14, -0.09], 0.03)
    assert text == ("At 80 and 140 km/h a resonance 3 % higher or lower changes the value by up to 15 and 69 %, "
                    "as much as the difference to the paper or more; at 250 km/h by only 2 %, less than the difference")
    text = phrases.steep_phrase([80, 250], [0.01, 0.02], [0.1, 0.1], 0.05)
    assert text.endswith("less than the difference to the paper")
    assert phrases.steep_phrase([80], [0.3], [-0.1], 0.05).endswith("or more")
    with pytest.raises(ValueError, match="as many"):
        phrases.steep_phrase([80, 140], [0.1], [0.1], 0.03)


def test_closest_phrase_names_the_closest_grid_point_when_it_is_another():
    assert phrases.closest_phrase(140.0, [80, 140, 250], 155.0, "the resonance") == \
        "the speed of the study closest to the resonance"
    assert phrases.closest_phrase(80.0, [80, 140, 250], 155.0, "the resonance") == \
        "not the speed of the study closest to the resonance (that is 140 km/h)"


def test_shift_change_is_zero_on_a_flat_curve_and_large_on_a_flank():
    kmh = np.arange(0.0, 301.0, 5.0)
    flat = xr.DataArray(np.full(kmh.size, 2.0), dims="speed", coords={"speed": kmh / 3.6})
    np.testing.assert_allclose(measures.shift_change(flat, [80, 140], 0.05), 0.0)
    line = xr.DataArray(kmh + 0.0, dims="speed", coords={"speed": kmh / 3.6})  # E = v: a shift s changes it by s
    np.testing.assert_allclose(measures.shift_change(line, [100.0, 200.0], 0.05), 0.05, rtol=1e-12)
    peak = xr.DataArray(1 + np.exp(-((kmh - 150) / 10) ** 2), dims="speed", coords={"speed": kmh / 3.6})
    change = measures.shift_change(peak, [140.0, 250.0], 0.05)
    assert change[0] > 0.3 and change[1] < 1e-6
    with pytest.raises(ValueError, match="shift"):
        measures.shift_change(line, [100.0], 1.5)


def test_rising_from_finds_where_the_last_fall_ends():
    assert phrases.rising_from([1, 2, 3], [10, 20, 30]) == 10.0
    assert phrases.rising_from([1, 3, 2, 2, 4], [10, 20, 30, 40, 50]) == 30.0  # equal steps do not fall
    assert np.isnan(phrases.rising_from([1, 3, 2], [10, 20, 30]))
    with pytest.raises(ValueError, match="two finite"):
        phrases.rising_from([1.0], [10.0])


def test_offset_phrase_tells_rounding_from_a_one_signed_offset():
    rail = {"kappa": 2.5, "EI": 4.0}
    scatter = phrases.offset_phrase([-1.0, 1.2, -0.5, 0.8], [False, True, False, False], rail, 0.34, 0.30)
    assert "rounding accounts for most" in scatter and "2 lie below the paper's and 2 above" in scatter
    both = phrases.offset_phrase([-3.0, 3.0, -2.0, 2.5], [True] * 4, rail, 0.34, 0.30)
    assert "of both signs" in both
    one = phrases.offset_phrase([-3.0, -2.5, -3.2, -2.8, 1.0], [True] * 5, rail, 0.34, 0.30)
    assert "offset of one sign, with a median of -2.8 %" in one and "would account for" in one
    too_small = phrases.offset_phrase([-3.0, -2.5, -3.2, -2.8], [True] * 4, {"kappa": 0.2, "EI": 0.1}, 0.34, 0.3)
    assert "neither change of the rail section accounts for it" in too_small
    wrong_sign = phrases.offset_phrase([-3.0, -2.5, -3.2, -2.8], [True] * 4, {"kappa": -2.5, "EI": -3.0}, 0.34, 0.3)
    assert "neither change" in wrong_sign
