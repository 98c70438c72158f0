"""Tests of trackdeg.claims on small synthetic Datasets with known answers.

None of these touch the physics: the Datasets are built by hand with the
layout of trackdeg.one_at_a_time / parameter_grid (speed in m/s along
``speed``, coordinate ``speed_kmh``).
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from trackdeg import claims

SPEEDS_KMH = np.arange(0.0, 301.0, 10.0)
LEVELS = ["lower", "nominal", "upper"]


def _speed_coords(kmh=SPEEDS_KMH):
    return {"speed": ("speed", kmh / 3.6, {"units": "m s-1", "long_name": "train speed"}),
            "speed_kmh": ("speed", kmh, {"units": "km h-1", "long_name": "train speed"})}


def _oat(factors: dict, values: dict | None = None) -> xr.Dataset:
    """One-at-a-time study with E = factor[level] * v (v in m/s), known min/max."""
    names = list(factors)
    v = SPEEDS_KMH / 3.6
    data = np.array([[f * v for f in factors[n]] for n in names])
    values = values or {n: (1.0, 2.0, 3.0) for n in names}
    ds = xr.Dataset(
        {"energy_per_unit_damping": (("parameter", "level", "speed"), data,
                                     {"units": "m2 s-1", "long_name": "E_b/c_b"}),
         "value": (("parameter", "level"), np.array([values[n] for n in names], float),
                   {"units": "SI", "long_name": "parameter value"})},
        coords={**_speed_coords(), "parameter": ("parameter", names), "level": ("level", LEVELS)})
    return ds


def test_at_speeds_is_exact_on_grid_points_and_linear_between():
    da = xr.DataArray(SPEEDS_KMH / 3.6 * 2.0, dims="speed", coords=_speed_coords())
    out = claims.at_speeds(da, [80.0, 85.0, 300.0])
    np.testing.assert_allclose(out.values, 2.0 * np.array([80.0, 85.0, 300.0]) / 3.6)
    np.testing.assert_array_equal(out.speed_kmh.values, [80.0, 85.0, 300.0])


def test_at_speeds_refuses_to_extrapolate():
    da = xr.DataArray(SPEEDS_KMH, dims="speed", coords=_speed_coords())
    with pytest.raises(ValueError, match="outside the computed range"):
        claims.at_speeds(da, [310.0])


def test_table2_min_max_delta_over_levels_with_levels_named():
    ds = _oat({"a": (1.0, 2.0, 4.0), "b": (3.0, 1.0, 2.0)})
    t = claims.table2(ds, speeds_kmh=(90.0,), scale=10.0)
    v = 90.0 / 3.6
    np.testing.assert_allclose(t["minimum"].sel(parameter="a").values, [10 * 1.0 * v])
    np.testing.assert_allclose(t["maximum"].sel(parameter="a").values, [10 * 4.0 * v])
    np.testing.assert_allclose(t["delta"].sel(parameter="b").values, [10 * 2.0 * v])
    assert t["level_of_minimum"].sel(parameter="b").item() == "nominal"
    assert t["level_of_maximum"].sel(parameter="b").item() == "lower"
    assert t["delta"].attrs["units"] == "1e-1 m2 s-1"


def test_table2_frame_has_paper_layout_and_order():
    ds = _oat({"pad_stiffness": (1.0, 2.0, 2.0), "ballast_stiffness": (5.0, 2.0, 1.0)})
    frame = claims.table2_frame(claims.table2(ds, speeds_kmh=(80.0, 140.0)))
    assert list(frame.index) == ["80 km/h", "140 km/h"]
    assert list(frame.columns) == [("k_b", "min"), ("k_b", "max"), ("k_b", "Δ"),
                                   ("k_p", "min"), ("k_p", "max"), ("k_p", "Δ")]
    np.testing.assert_allclose(frame[("k_b", "Δ")].values, 4.0 * np.array([80, 140]) / 3.6 * 1e4)


def test_efficiency_ratio_is_ratio_of_spreads():
    ds = _oat({"ballast_stiffness": (1.0, 2.0, 7.0), "pad_stiffness": (1.0, 3.0, 3.0)})
    delta = claims.level_delta(ds)
    assert claims.efficiency_ratio(delta, "ballast_stiffness", "pad_stiffness", 250.0) == pytest.approx(3.0)


def test_ranking_puts_largest_spread_first_at_every_speed():
    ds = _oat({"small": (1.0, 1.1, 1.2), "large": (1.0, 2.0, 5.0), "mid": (1.0, 1.5, 2.0)})
    ranks = claims.ranking(claims.level_delta(ds).isel(speed=slice(1, None)))
    assert (ranks.sel(parameter="large") == 1).all()
    assert (ranks.sel(parameter="mid") == 2).all()
    assert (ranks.sel(parameter="small") == 3).all()


def test_ranked_frame_lists_names_in_order_of_effect():
    ds = _oat({"pad_stiffness": (1.0, 2.0, 2.0), "ballast_stiffness": (1.0, 2.0, 9.0)})
    frame = claims.ranked_frame(claims.level_delta(ds), speeds_kmh=(100.0,))
    assert frame["100 km/h"].iloc[0].startswith("k_b")
    assert frame["100 km/h"].iloc[1].startswith("k_p")


def test_band_mean_of_linear_function_is_value_at_band_centre():
    da = xr.DataArray(3.0 * SPEEDS_KMH / 3.6, dims="speed", coords=_speed_coords())
    assert float(claims.band_mean(da, (85.0, 145.0))) == pytest.approx(3.0 * 115.0 / 3.6)


def test_band_ratio_of_linear_function():
    da = xr.DataArray(SPEEDS_KMH / 3.6, dims="speed", coords=_speed_coords())
    assert float(claims.band_ratio(da, (250.0, 300.0), (80.0, 140.0))) == pytest.approx(275.0 / 110.0)


def test_value_ratio_selects_numerator_and_denominator():
    k = np.array([25e6, 100e6, 205e6])
    da = xr.DataArray(np.outer(1 / k, SPEEDS_KMH + 1.0), dims=("ballast_stiffness", "speed"),
                      coords={"ballast_stiffness": k, **_speed_coords()})
    ratio = claims.value_ratio(da, "ballast_stiffness", 25e6, 205e6)
    np.testing.assert_allclose(ratio.values, 205 / 25)


def test_peak_speeds_finds_parabola_vertex_between_grid_points_highest_first():
    x = np.linspace(0.0, 10.0, 41)
    y = np.where(x < 5, 1 - (x - 2.13) ** 2, 3 - (x - 7.41) ** 2)
    da = xr.DataArray(y, dims="speed", coords={"speed": x})
    pos, hgt = claims.peak_speeds(da)
    np.testing.assert_allclose(pos, [7.41, 2.13], atol=1e-9)
    np.testing.assert_allclose(hgt, [3.0, 1.0], atol=1e-9)


def test_peak_speeds_of_monotonic_curve_is_empty():
    da = xr.DataArray(np.arange(5.0), dims="speed", coords={"speed": np.arange(5.0)})
    assert claims.peak_speeds(da)[0].size == 0


def test_trend_follows_parameter_values_not_level_names():
    # values decrease from lower to upper: E increasing with level means decreasing with value
    ds = _oat({"p": (1.0, 2.0, 3.0), "q": (1.0, 2.0, 2.0)},
              values={"p": (3.0, 2.0, 1.0), "q": (1.0, 5.0, 5.0)})
    assert (claims.trend(ds, "p").isel(speed=slice(1, None)) == -1).all()
    assert (claims.trend(ds, "q").isel(speed=slice(1, None)) == 1).all()
    assert claims.trend(ds, "p").isel(speed=0) == 0


def test_relative_effect_and_spread():
    ds = _oat({"ballast_stiffness": (1.0, 2.0, 5.0), "m": (1.9, 2.0, 2.3)})
    delta = claims.level_delta(ds).isel(speed=slice(1, None))
    np.testing.assert_allclose(claims.relative_effect(delta).sel(parameter="m"), 0.1)
    spread = claims.relative_spread(ds)
    np.testing.assert_allclose(spread.sel(parameter="m").isel(speed=slice(1, None)), 0.2)
    assert np.isnan(spread.sel(parameter="m").isel(speed=0))


def test_optimum_and_stiffening_penalty_on_grid_with_interior_minimum():
    k = np.array([1.0, 2.0, 3.0, 4.0])
    # at speed A the data falls monotonically with k; at speed B it has its minimum at k = 2
    data = np.array([[4.0, 3.0, 2.0, 1.0], [3.0, 1.0, 2.0, 5.0]]).T
    da = xr.DataArray(data, dims=("ballast_stiffness", "speed"),
                      coords={"ballast_stiffness": k, "speed": [10.0, 20.0]})
    np.testing.assert_array_equal(claims.optimum(da).values, [4.0, 2.0])
    np.testing.assert_array_equal(claims.stiffening_penalised(da).values, [False, True])


@pytest.mark.parametrize("value,low,high,expected", [
    (2.9, 2.9, None, "agrees"), (3.1, 2.9, None, "agrees"), (3.3, 2.9, None, "differs"),
    (7.5, 7.0, 8.0, "agrees"), (10.1, 7.0, 8.0, "differs"), (1.85, 2.0, 3.0, "agrees")])
def test_verdict_uses_relative_slack_on_both_ends(value, low, high, expected):
    assert claims.verdict(value, low, high) == expected
