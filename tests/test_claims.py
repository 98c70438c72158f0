"""Tests of trackdeg.paper.claims, measures, tables and words on small synthetic Datasets with known answers.

None of these touch the physics: the Datasets are built by hand with the
layout of trackdeg.one_at_a_time / parameter_grid (speed in m/s along
``speed``, coordinate ``speed_kmh``).
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from trackdeg.paper import claims, formats, measures, tables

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
         **{f"value_{n}": ("level", np.array(values[n], float), {"units": "1", "long_name": n})
            for n in names}},
        coords={**_speed_coords(), "parameter": ("parameter", names), "level": ("level", LEVELS)})
    return ds


def test_at_speeds_is_exact_on_grid_points_and_linear_between():
    da = xr.DataArray(SPEEDS_KMH / 3.6 * 2.0, dims="speed", coords=_speed_coords())
    out = measures.at_speeds(da, [80.0, 85.0, 300.0])
    np.testing.assert_allclose(out.values, 2.0 * np.array([80.0, 85.0, 300.0]) / 3.6)
    np.testing.assert_array_equal(out.speed_kmh.values, [80.0, 85.0, 300.0])


def test_at_speeds_refuses_to_extrapolate():
    da = xr.DataArray(SPEEDS_KMH, dims="speed", coords=_speed_coords())
    with pytest.raises(ValueError, match="outside the computed range"):
        measures.at_speeds(da, [310.0])


def test_table2_min_max_delta_over_levels_with_levels_named():
    ds = _oat({"a": (1.0, 2.0, 4.0), "b": (3.0, 1.0, 2.0)})
    t = tables.table2(ds, speeds_kmh=(90.0,), scale=10.0)
    v = 90.0 / 3.6
    np.testing.assert_allclose(t["minimum"].sel(parameter="a").values, [10 * 1.0 * v])
    np.testing.assert_allclose(t["maximum"].sel(parameter="a").values, [10 * 4.0 * v])
    np.testing.assert_allclose(t["delta"].sel(parameter="b").values, [10 * 2.0 * v])
    assert t["level_of_minimum"].sel(parameter="b").item() == "nominal"
    assert t["level_of_maximum"].sel(parameter="b").item() == "lower"
    assert t["delta"].attrs["units"] == "1e-1 m2 s-1"


def test_table2_frame_has_paper_layout_and_order():
    ds = _oat({"pad_stiffness": (1.0, 2.0, 2.0), "ballast_stiffness": (5.0, 2.0, 1.0)})
    frame = tables.table2_frame(tables.table2(ds, speeds_kmh=(80.0, 140.0)))
    assert list(frame.index) == ["80 km/h", "140 km/h"]
    assert list(frame.columns) == [("k_b", "min"), ("k_b", "max"), ("k_b", "Δ"),
                                   ("k_p", "min"), ("k_p", "max"), ("k_p", "Δ")]
    np.testing.assert_allclose(frame[("k_b", "Δ")].values, 4.0 * np.array([80, 140]) / 3.6 * 1e4)


def test_efficiency_ratio_is_ratio_of_spreads():
    ds = _oat({"ballast_stiffness": (1.0, 2.0, 7.0), "pad_stiffness": (1.0, 3.0, 3.0)})
    delta = measures.level_delta(ds)
    assert measures.efficiency_ratio(delta, "ballast_stiffness", "pad_stiffness", 250.0) == pytest.approx(3.0)


def test_ranking_puts_largest_spread_first_at_every_speed():
    ds = _oat({"small": (1.0, 1.1, 1.2), "large": (1.0, 2.0, 5.0), "mid": (1.0, 1.5, 2.0)})
    ranks = measures.ranking(measures.level_delta(ds).isel(speed=slice(1, None)))
    assert (ranks.sel(parameter="large") == 1).all()
    assert (ranks.sel(parameter="mid") == 2).all()
    assert (ranks.sel(parameter="small") == 3).all()


def test_ranked_frame_lists_names_in_order_of_effect():
    ds = _oat({"pad_stiffness": (1.0, 2.0, 2.0), "ballast_stiffness": (1.0, 2.0, 9.0)})
    frame = tables.ranked_frame(measures.level_delta(ds), speeds_kmh=(100.0,))
    assert frame["100 km/h"].iloc[0].startswith("k_b")
    assert frame["100 km/h"].iloc[1].startswith("k_p")


def test_band_mean_of_linear_function_is_value_at_band_centre():
    da = xr.DataArray(3.0 * SPEEDS_KMH / 3.6, dims="speed", coords=_speed_coords())
    assert float(measures.band_mean(da, (85.0, 145.0))) == pytest.approx(3.0 * 115.0 / 3.6)


def test_band_ratio_of_linear_function():
    da = xr.DataArray(SPEEDS_KMH / 3.6, dims="speed", coords=_speed_coords())
    assert float(measures.band_ratio(da, (250.0, 300.0), (80.0, 140.0))) == pytest.approx(275.0 / 110.0)


def test_value_ratio_selects_numerator_and_denominator():
    k = np.array([25e6, 100e6, 205e6])
    da = xr.DataArray(np.outer(1 / k, SPEEDS_KMH + 1.0), dims=("ballast_stiffness", "speed"),
                      coords={"ballast_stiffness": k, **_speed_coords()})
    ratio = measures.value_ratio(da, "ballast_stiffness", 25e6, 205e6)
    np.testing.assert_allclose(ratio.values, 205 / 25)


def test_peak_speeds_finds_parabola_vertex_between_grid_points_highest_first():
    x = np.linspace(0.0, 10.0, 41)
    y = np.where(x < 5, 1 - (x - 2.13) ** 2, 3 - (x - 7.41) ** 2)
    da = xr.DataArray(y, dims="speed", coords={"speed": x})
    pos, hgt = measures.peak_speeds(da)
    np.testing.assert_allclose(pos, [7.41, 2.13], atol=1e-9)
    np.testing.assert_allclose(hgt, [3.0, 1.0], atol=1e-9)


def test_peak_speeds_of_monotonic_curve_is_empty():
    da = xr.DataArray(np.arange(5.0), dims="speed", coords={"speed": np.arange(5.0)})
    assert measures.peak_speeds(da)[0].size == 0


def test_trend_follows_parameter_values_not_level_names():
    # values decrease from lower to upper: E increasing with level means decreasing with value
    ds = _oat({"p": (1.0, 2.0, 3.0), "q": (1.0, 2.0, 2.0)},
              values={"p": (3.0, 2.0, 1.0), "q": (1.0, 5.0, 5.0)})
    assert (measures.trend(ds, "p").isel(speed=slice(1, None)) == -1).all()
    assert (measures.trend(ds, "q").isel(speed=slice(1, None)) == 1).all()
    assert measures.trend(ds, "p").isel(speed=0) == 0


def test_relative_effect_and_spread():
    ds = _oat({"ballast_stiffness": (1.0, 2.0, 5.0), "m": (1.9, 2.0, 2.3)})
    delta = measures.level_delta(ds).isel(speed=slice(1, None))
    np.testing.assert_allclose(measures.relative_effect(delta).sel(parameter="m"), 0.1)
    spread = measures.relative_spread(ds)
    np.testing.assert_allclose(spread.sel(parameter="m").isel(speed=slice(1, None)), 0.2)
    assert np.isnan(spread.sel(parameter="m").isel(speed=0))


def test_optimum_and_stiffening_penalty_on_grid_with_interior_minimum():
    k = np.array([1.0, 2.0, 3.0, 4.0])
    # at speed A the data falls monotonically with k; at speed B it has its minimum at k = 2
    data = np.array([[4.0, 3.0, 2.0, 1.0], [3.0, 1.0, 2.0, 5.0]]).T
    da = xr.DataArray(data, dims=("ballast_stiffness", "speed"),
                      coords={"ballast_stiffness": k, "speed": [10.0, 20.0]})
    np.testing.assert_array_equal(measures.optimum(da).values, [4.0, 2.0])
    np.testing.assert_array_equal(measures.stiffening_penalised(da).values, [False, True])


@pytest.mark.parametrize("value,low,high,expected", [
    (2.9, 2.9, None, "agrees"), (3.1, 2.9, None, "agrees"), (3.3, 2.9, None, "differs"),
    (7.5, 7.0, 8.0, "agrees"), (10.1, 7.0, 8.0, "differs"), (1.85, 2.0, 3.0, "agrees")])
def test_assess_within_uses_relative_slack_on_both_ends(value, low, high, expected):
    claim = claims.Claim("x", "Sec 0", "q", "p", "within", low, high)
    assert claims.assess(claim, value, rel_tol=0.1) == expected


def test_assess_every_value_of_an_array_must_pass_and_empty_or_nan_is_inconclusive():
    claim = claims.Claim("x", "Sec 0", "q", "p", "within", 2.0, 3.0)
    assert claims.assess(claim, [2.1, 2.9]) == "agrees"
    assert claims.assess(claim, [2.1, 3.9]) == "differs"
    assert claims.assess(claim, []) == "inconclusive"
    assert claims.assess(claim, [2.5, np.nan]) == "inconclusive"


def test_assess_overlap_below_at_least_holds():
    assert claims.assess(claims.Claim("x", "", "", "", "overlaps", 7.0, 8.0), [2.0, 7.5]) == "agrees"
    assert claims.assess(claims.Claim("x", "", "", "", "overlaps", 7.0, 8.0), [2.0, 5.0]) == "differs"
    assert claims.assess(claims.Claim("x", "", "", "", "below", 0.1), [0.05, 0.09]) == "agrees"
    assert claims.assess(claims.Claim("x", "", "", "", "below", 0.1), 0.1) == "differs"
    assert claims.assess(claims.Claim("x", "", "", "", "at_least", 1.0), 1.0) == "agrees"
    assert claims.assess(claims.Claim("x", "", "", "", "holds"), False) == "differs"


def test_assess_with_uncertainty_straddling_the_threshold_is_inconclusive():
    claim = claims.Claim("x", "", "", "", "below", 0.05)
    assert claims.assess(claim, 0.04, uncertainty=0.02) == "inconclusive"
    assert claims.assess(claim, 0.01, uncertainty=0.02) == "agrees"
    assert claims.assess(claim, 0.2, uncertainty=0.05) == "differs"


def test_claim_rejects_unknown_test():
    with pytest.raises(ValueError, match="test must be one of"):
        claims.Claim("x", "", "", "", "roughly")


@pytest.mark.parametrize("values,word", [
    ([1.157, 1.197, 1.182, 1.192], "varies"), ([1, 2, 3], "growing"), ([3, 2, 2], "falling"),
    ([1, 3, 2], "peaks at 1"), ([2, 1, 3], "dips at 1"), ([2, 2, 2], "constant")])
def test_trend_word_is_computed_from_the_values(values, word):
    assert claims.trend_word(values) == word


def test_trend_word_names_the_position_of_the_peak():
    assert claims.trend_word([1, 4, 2, 1], positions=[80, 140, 250, 300], unit="km/h") == "peaks at 140 km/h"


def test_share_word_span_listing_and_except_phrase():
    assert claims.share_word([True, True]) == "always"
    assert claims.share_word([False, False]) == "never"
    assert claims.share_word([True, False]) == "not always"
    assert claims.span(85.2, 84.9) == "85"
    assert claims.span(80.0, 90.0) == "80–90"
    with pytest.raises(ValueError):
        claims.span(float("nan"), 1.0)
    assert claims.listing([]) == "none"
    assert claims.listing([150, 155, 160]) == "150, 155 and 160"
    assert claims.except_phrase([]) == "at every speed of the grid"
    assert claims.except_phrase([150.0]) == "except at 150 km/h"


def test_summary_counts_verdicts_and_names_rows():
    assert claims.summary(["agrees", "agrees"]) == "all 2 agree"
    assert claims.summary(["agrees", "differs", "inconclusive"]) == "1 of 3 agree; row 2: differs; row 3: inconclusive"


def _synthetic_study(kb_factor_300=7.5):
    """A one-at-a-time study, speed sweeps and grid built by hand with known claim values."""
    kmh = np.arange(0.0, 301.0, 5.0)
    v = kmh / 3.6
    names = ["ballast_stiffness", "pad_stiffness", "sleeper_spacing", "rail_profile",
             "wheel_mass", "sleeper_mass", "pad_damping"]
    base = 1e-5 * (1 + v / 20)
    spread = {"ballast_stiffness": (kb_factor_300, 1.0, 1.0), "pad_stiffness": (0.6, 1.0, 1.0),
              "sleeper_spacing": (0.8, 1.0, 1.2), "rail_profile": (1.0, 1.0, 0.8),
              "wheel_mass": (0.99, 1.0, 1.01), "sleeper_mass": (0.995, 1.0, 1.005),
              "pad_damping": (1.0, 1.0, 0.999)}
    data = np.array([[base * f for f in spread[n]] for n in names])
    data[0, 2] = base / (1 + 0.0 * v)  # the stiff level: the nominal curve divided by the factor below
    data[0, 0] = base * kb_factor_300
    values = {"ballast_stiffness": (30e6, 50e6, 200e6), "pad_stiffness": (30e6, 1000e6, 1000e6),
              "sleeper_spacing": (0.5, 0.6, 0.7), "rail_profile": (4.25e6, 4.25e6, 6.11e6),
              "wheel_mass": (600, 900, 1200), "sleeper_mass": (50, 142.5, 202), "pad_damping": (20e3, 30e3, 1970e3)}
    coords = _speed_coords(kmh)
    oat = xr.Dataset({"energy_per_unit_damping": (("parameter", "level", "speed"), data),
                      **{f"value_{n}": ("level", np.array(values[n], float)) for n in names}},
                     coords={**coords, "parameter": names, "level": LEVELS})
    timo = xr.DataArray(base * 1.2, dims="speed", coords=coords)
    euler = xr.DataArray(base, dims="speed", coords=coords)
    kb = np.array([25e6, 105e6, 205e6])
    grid = xr.DataArray(np.array([base * 8, base * 2, base]), dims=("ballast_stiffness", "speed"),
                        coords={"ballast_stiffness": kb, **coords})
    return oat, timo, euler, grid


def test_evaluate_and_table_on_a_synthetic_study_with_known_answers():
    oat, timo, euler, grid = _synthetic_study(7.5)
    values = claims.evaluate(oat, timo, euler, grid)
    assert values["factor_300"] == pytest.approx(7.5)
    assert values["factor_300_grid"] == pytest.approx(8.0)
    assert values["ballast_first"] == pytest.approx(1.0)
    assert values["monotonic_trends"] is True
    np.testing.assert_allclose(values["euler_under"], 1.2)
    assert values["euler_gap_grows"] is True
    assert np.isnan(values["main_peak"])  # no interior peak in this smooth study
    t = claims.table(values)
    assert t.loc["factor_300", "verdict"] == "agrees"
    assert t.loc["factor_300_abstract", "verdict"] == "agrees"  # 7.5 within 7 +- 10 %
    assert t.loc["main_peak", "verdict"] == "inconclusive"
    assert t.loc["negligible_wheel_mass", "verdict"] == "agrees"
    assert t.loc["stiffening_band", "verdict"] == "inconclusive"  # no stiffening penalty anywhere
    t_far = claims.table(claims.evaluate(*_synthetic_study(20.0)))
    assert t_far.loc["factor_300", "verdict"] == "differs"


def test_signed_span_says_below_above_or_both():
    assert claims.signed_span(-14.4, -9.1) == "9–14 % below"
    assert claims.signed_span(2.1, 2.4) == "2 % above"
    assert claims.signed_span(-4.8, 3.6, "{:.1f}") == "between 4.8 % below and 3.6 % above"


def test_listing_takes_labels_as_well_as_numbers():
    assert claims.listing(["M_s lower", "k_b upper"], "{}") == "M_s lower and k_b upper"
    assert claims.listing(np.array([150.0, 155.0])) == "150 and 155"


def test_peak_speed_is_the_largest_value_refined_or_the_end():
    x = np.linspace(0.0, 10.0, 11)
    rising = np.array([0, 1, 3, 1, 0, 2, 4, 6, 8, 9, 10.0])  # a bump, but the largest value at the end
    peaked = np.array([0, 1, 5, 9, 5, 1, 0, 0, 0, 0, 0.0])   # symmetric peak at x = 3
    da = xr.DataArray(np.array([rising, peaked]), dims=("case", "speed"), coords={"speed": x})
    np.testing.assert_allclose(measures.peak_speed(da).values, [10.0, 3.0])


def test_claims_and_trend_tables_wrap_their_quotes_in_a_bounded_column():
    import pandas as pd

    frame = pd.DataFrame({"paper's words": ["a long quote " * 12], "paper": ["2–3"], "ours": [2.47]})
    html = claims.styled(frame).to_html()
    assert "td.col0" in html and "max-width" in html  # the quote column wraps within a width
    assert "td.col1" not in html and "td.col2" not in html  # short text and numbers keep their width
    # the trend table keeps the wrapping through the renames and .style calls a chapter makes
    trend = formats.sentence_table(pd.DataFrame({"paper": ["q " * 40], "verdict": ["agrees"]}, index=["k_b"]))
    styled = trend.rename(index=str.upper).style.format({})
    assert "white-space: normal" in styled.to_html() and "td.col0" in styled.to_html()


def test_factor_table_in_engineering_units_explains_the_rail_factor():
    import trackdeg as td

    rows = tables.factor_table(td.design_factors())
    kb = rows.loc[r"$k_\mathrm{b}$"]
    assert (kb["lower"], kb["upper"], kb["unit"]) == ("30", "200", "MN/m")
    rail = rows.loc["rail profile"]
    assert rail["lower"] == "54E1 (paper)" and "u = 0" in rail["distribution"] and "u = 1" in rail["distribution"]
    assert tables.short_label("ballast_stiffness") == r"ballast stiffness $k_\mathrm{b}$"
    assert tables.short_label("rail_profile") == "rail profile"
    # table headers are plain text: the upright subscript and the backslashes go
    assert [tables.short_symbol(p) for p in ("ballast_stiffness", "mass_per_length", "rail_profile")] == [
        "k_b", "ρ A", "rail profile"]


def _verdicts(page_rows):
    return {page: claims.group(rows) for page, rows in page_rows.items()}


def test_gather_keeps_every_chapters_verdicts_and_links_each_to_its_section():
    pp = claims.BY_KEY["pinned_pinned"]
    model = [claims.record("fifteen_terms", 1.2e-4, "1.2e-4 with 15 terms", "convergence"),  # above 1e-4
             claims.record(pp, 880.0, "880 Hz", "receptance")]
    stiffness = [claims.record("high_speed_independent", 2.0, "ratio 2.0 at 250 km/h", "checking")]
    sensitivity = [claims.record(claims.Claim("neg", "Sec 4", "no <significant> influence", "negligible",
                                              "below", 0.05), 0.04, f"S_T = 0.04 ± 0.02 for {name}", "sobol",
                                 key=f"neg_{name}", uncertainty=0.02) for name in ("m_w", "c_p")]
    frame = claims.gather(_verdicts({"model": model, "stiffness": stiffness, "sensitivity": sensitivity}),
                          {"model": "The model", "sensitivity": "Beyond the paper"})
    assert list(frame["verdict"]) == ["differs", "agrees", "differs", "inconclusive", "inconclusive"]
    assert list(frame["chapter"])[:2] == ['<a href="model.html#convergence">The model</a>',
                                         '<a href="model.html#receptance">The model</a>']
    assert frame["chapter"][2] == '<a href="stiffness.html#checking">stiffness</a>'  # no title: the page name
    assert frame["ours (what it measures)"][1] == f"880 Hz ({pp.how})"
    assert frame["claim"][3] == "no &lt;significant&gt; influence"  # escaped: the table is rendered as HTML
    assert claims.gather(_verdicts({"model": model}), width=10)["claim"].str.len().max() <= 12
    assert claims.glance_summary(frame) == "5 claims from 3 chapters: 1 agree, 2 differ, 2 inconclusive"
    html = claims.glance_html(frame)
    assert html.count("<col ") == frame.shape[1] and "table-layout: fixed" in html and "width: 100%" in html
    assert "text-align: right" not in html and html.count('<a href="model.html#') == 2  # links kept as HTML
    with pytest.raises(ValueError, match="no width for column"):
        claims.glance_html(frame.assign(extra=1))


def test_gather_merges_only_rows_that_show_the_same_value_and_verdict():
    same = claims.record("main_peak", 155.2, "155.2 km/h", "peaks")
    other = claims.record("main_peak", 170.0, "170.0 km/h", "claims")
    frame = claims.gather(_verdicts({"energy": [same], "parametric": [same], "notes": [other]}))
    assert list(frame["verdict"]) == ["agrees", "differs"]
    assert frame["chapter"][0] == ('<a href="energy.html#peaks">energy</a>, '
                                   '<a href="parametric.html#peaks">parametric</a>')
    assert frame["chapter"][1] == '<a href="notes.html#claims">notes</a>'


def test_trend_records_give_the_tables_verdicts_with_their_numbers():
    factors = {"ballast_stiffness": (10.0, 5.0, 1.0), "pad_stiffness": (1.0, 2.0, 4.0),  # Δ_kp = 0.3 Δ_kb
               "sleeper_spacing": (2.0, 1.5, 1.0),  # E falls with l_s: the paper's trend fails
               "rail_profile": (3.0, 2.0, 1.0), "wheel_mass": (1.0, 1.2, 1.5),  # Δ_mw = 0.056 Δ_kb
               "sleeper_mass": (1.0, 2.0, 3.0), "pad_damping": (1.0, 1.0, 1.0)}  # Δ_Ms = 0.22 Δ_kb
    oat = _oat(factors)
    trends = claims.trend_table(oat)
    rows = {r["key"]: r for r in claims.trend_records(trends, oat, "trends")}
    assert list(rows) == [f"trend_{p}" for p in claims.TRENDS]
    assert [r["verdict"] for r in rows.values()] == list(trends["verdict"])
    n = SPEEDS_KMH.size - (SPEEDS_KMH[0] == 0)
    assert rows["trend_pad_stiffness"]["ours"] == f"E rises with k_p at all {n} speeds; Δ/Δ_kb up to 0.33"
    assert rows["trend_pad_stiffness"]["verdict"] == "agrees"
    assert rows["trend_sleeper_spacing"]["ours"].startswith("E rises with l_s at 0 of")
    assert rows["trend_sleeper_spacing"]["verdict"] == "differs"
    assert rows["trend_rail_profile"]["paper"] == "E falls with the rail's EI"
    assert rows["trend_wheel_mass"]["ours"].startswith("Δ/Δ_kb up to 0.06 ")
    assert rows["trend_wheel_mass"]["verdict"] == "agrees" and rows["trend_sleeper_mass"]["verdict"] == "differs"
    claims.group(list(rows.values()))  # a valid group


def test_group_refuses_rows_that_cannot_be_shown():
    row = claims.record("main_peak", 155.2, "155.2 km/h", "peaks")
    with pytest.raises(ValueError, match="distinct keys"):
        claims.group([row, row])
    with pytest.raises(ValueError, match="distinct keys"):
        claims.group([])
    with pytest.raises(ValueError, match="'main_peak'.*a value and a section"):
        claims.group([{**row, "ours": ""}])
    with pytest.raises(ValueError, match="'main_peak'"):
        claims.group([{**row, "verdict": "maybe"}])


def test_group_of_the_claims_table_survives_a_results_file(tmp_path):
    import trackdeg as td
    from trackdeg.io import add_groups, load_results, load_tree, save_results

    table = claims.table({"fifteen_terms": 5e-5, "pinned_pinned": 1000.0})
    ds = claims.group(table, section="the-claims-one-by-one")
    path = save_results({"sweep": ds.drop_vars(list(ds.data_vars)).assign(e=((), 1.0, {"units": "m2 s-1",
                         "long_name": "E"}))}, tmp_path / "x.nc", track=td.NOMINAL_TRACK,
                        wheel=td.NOMINAL_WHEEL, numerics=td.DEFAULT_NUMERICS)
    before = load_tree(path)
    add_groups(path, {"claims": ds})
    back = load_results(path, "claims")
    assert list(back.claim.values) == ["fifteen_terms", "pinned_pinned"]
    assert list(back.verdict.values) == ["agrees", "differs"]  # 1000 Hz is above 900 Hz + 10 %
    assert set(back.section.values) == {"the-claims-one-by-one"}
    assert back.attrs["pad_stiffness"] == td.NOMINAL_TRACK.pad_stiffness  # the run the root records
    after = load_tree(path)
    assert float(after["sweep"].to_dataset().e) == 1.0 and set(after.children) == {"sweep", "claims"}
    assert after.attrs["history"].startswith(before.attrs["history"]) and "claims added" in after.attrs["history"]
    with pytest.raises(ValueError, match="root"):
        add_groups(path, {"/": ds})
    with pytest.raises(ValueError, match="long_name"):
        add_groups(path, {"bad": ds.assign(x=("claim", [1, 2]))})
    with pytest.raises(FileNotFoundError, match="save_results first"):
        add_groups(tmp_path / "none.nc", {"claims": ds})


def test_the_numbers_behind_a_yes_are_shown():
    values = {"euler_gap_grows": False, "euler_gap": [0.121e-4, 0.089e-4, 0.152e-4, 0.198e-4],
              "ballast_first": 58 / 59, "ballast_first_speeds": (58, 59), "monotonic_trends": True,
              "trend_speeds": {"pad_stiffness": (59, 59), "sleeper_spacing": (59, 59), "rail_profile": (59, 59)}}
    ours = claims.table(values)["ours"]
    assert ours["euler_gap_grows"] == "no: 0.121 → 0.089 → 0.152 → 0.198 ×10⁻⁴ m²/s"
    assert ours["ballast_first"] == "k_b first at 58 of 59 speeds"
    assert ours["monotonic_trends"] == "E rises with k_p and l_s and falls with the rail's EI at all 59 speeds"
    values["trend_speeds"]["sleeper_spacing"] = (50, 59)
    assert "E rises with l_s at 50 of 59 speeds" in claims.table(values)["ours"]["monotonic_trends"]


def test_fifteen_terms_is_judged_by_the_solvers_tolerance():
    import trackdeg as td

    tol = td.DEFAULT_NUMERICS.tolerance
    assert claims.assess(claims.BY_KEY["fifteen_terms"], 1.2 * tol) == "differs"
    assert claims.assess(claims.BY_KEY["fifteen_terms"], 0.8 * tol) == "agrees"


@pytest.mark.parametrize("x,digits,text", [
    (3.335618e-08, 2, "3.3 × 10⁻⁸"), (-0.01936628, 2, "-0.019"), (76.798011, 3, "76.8"), (1372.103, 2, "1372"),
    (0.0, 2, "0"), (9.99e-5, 2, "1.0 × 10⁻⁴"), (12345.6, 3, "1.23 × 10⁴"), (float("nan"), 2, "–")])
def test_number_prints_for_a_reader_without_e_notation(x, digits, text):
    assert tables.number(x, digits).replace("\u00a0", " ") == text


def test_formatted_writes_every_numeric_cell_as_text_in_its_format():
    import pandas as pd

    frame = pd.DataFrame({"a": [1.23456, 2e-7], "b": ["x", "y"], "c": [3, 4]}, index=[10.0, 20.0])
    out = tables.formatted(frame, {"c": "{:d} kg"}, index_formats="{:g}")
    assert out.to_dict("list") == {"a": ["1.2", "2.0\u00a0×\u00a010⁻⁷"], "b": ["x", "y"], "c": ["3 kg", "4 kg"]}
    assert list(out.index) == ["10", "20"]
    assert not any("e-" in cell or "e+" in cell for cell in out.to_numpy().ravel())


def test_table1_has_no_blank_cells_and_every_level_of_the_study():
    import trackdeg as td

    t = tables.table1()
    assert not (t == "").any().any()
    assert t.loc[r"$k_\mathrm{p}$", "lower"] == "30, 200" and t.loc[r"$k_\mathrm{p}$", "upper"] == "1000"
    assert t.loc["$EI$", "lower"] == "4.25" and t.loc["$EI$", "upper"] == "6.11"
    assert t.loc[r"$c_\mathrm{b}$", "lower"] == tables.NOT_VARIED
    for name, (lo, _, hi) in td.TABLE1.items():
        row = t.loc[tables.SYMBOLS[name][0]]
        assert f"{tables.display(name, hi):.4g}" == row["upper"]
        assert f"{tables.display(name, lo):.4g}" in row["lower"]


def test_level_effects_frame_has_one_row_per_parameter_and_speed_with_signed_values():
    import xarray as xr

    effects = xr.Dataset({"e": (("parameter", "compare_speed"), [[0.5, -1.25]])},
                         coords={"parameter": ["ballast_stiffness"], "compare_speed": [100 / 3.6, 250 / 3.6],
                                 "compare_speed_kmh": ("compare_speed", [100.0, 250.0])})
    frame = tables.level_effects_frame(effects, {"e": "E"})
    assert frame.to_dict("list") == {"parameter": [r"$k_\mathrm{b}$"] * 2, "speed (km/h)": ["100", "250"],
                                     "E": ["+0.50", "-1.25"]}


def test_speed_bands_are_the_runs_of_the_mask_with_their_end_speeds():
    kmh = np.arange(10.0, 71.0, 10.0)
    mask = xr.DataArray([True, True, False, True, False, False, True], dims="speed", coords=_speed_coords(kmh))
    assert measures.speed_bands(mask) == [(10.0, 20.0), (40.0, 40.0), (70.0, 70.0)]
    assert measures.speed_bands(mask & False) == []
    with pytest.raises(ValueError, match="along 'speed' only"):
        measures.speed_bands(xr.DataArray([[True]], dims=("level", "speed")))


def test_bands_phrase_never_prints_an_empty_or_degenerate_range():
    assert claims.bands_phrase([(10.0, 20.0), (40.0, 40.0), (70.0, 70.0)]) == "10–20, 40 and 70 km/h"
    assert claims.bands_phrase([]) == "no speed"
    assert claims.except_bands([]) == "at every speed of the grid"
    assert claims.except_bands([(150.0, 170.0)]) == "except at 150–170 km/h"


@pytest.mark.parametrize("bands,note", [
    ([], ""),
    ([(145.0, 165.0)], ", around a resonance peak of X (155.0 km/h)"),
    ([(75.0, 80.0), (145.0, 165.0)], ", each band around a resonance peak of X (77.5 and 155.0 km/h)"),
    ([(20.0, 30.0), (145.0, 165.0)], "; of these only the band at 145–165 km/h lies around a resonance peak of X "
                                     "(155.0 km/h)"),
    ([(200.0, 210.0)], "; it does not lie near a resonance peak of X"),
    ([(20.0, 30.0), (200.0, 210.0)], "; no band lies near a resonance peak of X"),
    ([(160.0, 170.0)], ", around a resonance peak of X (155.0 km/h)"),  # within one grid step of the band
])
def test_peaks_note_says_which_bands_hold_a_peak(bands, note):
    assert claims.peaks_note(bands, [155.0, 77.5], 5.0, "X") == note


def test_stiffening_phrase_follows_a_synthetic_resonance_bump():
    """E = v / k_b, times a bump 1 + 4 exp(-((v - 150 km/h) / 15 km/h)^2) for the stiffest k_b: by hand the
    stiffest exceeds the middle one at 130-170 km/h of the 10 km/h grid (at 120 and 180 km/h it does not)."""
    kb, kmh = np.array([1.0, 2.0, 3.0]), SPEEDS_KMH[1:]
    v, bump = kmh / 3.6, 1 + 4 * np.exp(-(((kmh - 150.0) / 15.0) ** 2))
    grid = xr.DataArray(np.array([v / k * (bump if k == 3.0 else 1.0) for k in kb]),
                        dims=("ballast_stiffness", "speed"), coords={"ballast_stiffness": kb, **_speed_coords(kmh)})
    bands = measures.speed_bands(measures.stiffening_penalised(grid))
    assert bands == [(130.0, 170.0)]
    peaks = measures.peak_speeds(grid.sel(ballast_stiffness=3.0))[0] * 3.6
    assert claims.stiffening_phrase(bands, peaks, 10.0, "the stiff track").startswith(
        "a stiffer subgrade dissipates more over part of the range at 130–170 km/h, around a resonance peak of "
        "the stiff track (15")
    plain = grid.copy(data=np.array([v / k for k in kb]))
    assert measures.speed_bands(measures.stiffening_penalised(plain)) == []
    assert claims.stiffening_phrase([], peaks, 10.0) == ("at every speed a stiffer subgrade dissipates less, over the "
                                                         "whole range of stiffnesses")


def test_peaks_sentence_names_the_peaks_found_and_never_a_missing_one():
    two = claims.peaks_sentence([155.3, 77.6], [8.0, 1.0], [157.4, 80.5])
    assert two == ("The computed curve peaks at 155.3 km/h and 77.6 km/h (the parabola-refined maxima of the sweep "
                   "grid give 157.4 and 80.5 km/h); the main peak is 8 times higher than the second one")
    assert claims.peaks_sentence([107.3], [2.0], [106.9]) == (
        "The computed curve has one peak in this window, at 107.3 km/h (the sweep grid has one, at 106.9 km/h)")
    assert claims.peaks_sentence([], [], []) == "The computed curve has no peak in this window"
    assert "nan" not in claims.peaks_sentence([107.3], [2.0], []).lower()


@pytest.mark.parametrize("main,second,start", [
    (155.0, 78.0, "Both lie inside"),
    (155.0, 90.0, "The main peak lies inside the band spanned by the midspan and above-sleeper predictions of its "
                  "harmonic, the second peak outside"),
    (170.0, 78.0, "The second peak lies inside"), (170.0, 90.0, "Neither peak lies inside"),
    (155.0, float("nan"), "The main peak lies inside the band"), (170.0, float("nan"), "The main peak lies outside")])
def test_in_bands_phrase_judges_each_peak_against_its_band(main, second, start):
    assert claims.in_bands_phrase(main, second, (150.0, 160.0), (75.0, 80.0)).startswith(start)


def test_negligible_phrase_follows_each_value_against_the_threshold():
    names = ("the unsprung mass", "the sleeper mass", "the pad damping")
    assert claims.negligible_phrase(dict(zip(names, (0.03, 0.04, 0.005))), 0.1) == (
        "The unsprung mass, the sleeper mass and the pad damping are negligible")
    assert claims.negligible_phrase(dict(zip(names, (0.13, 0.04, 0.26))), 0.1) == (
        "Of the unsprung mass, the sleeper mass and the pad damping only the sleeper mass is negligible")
    assert claims.negligible_phrase(dict(zip(names, (0.2, 0.3, 0.4))), 0.1) == (
        "None of the unsprung mass, the sleeper mass and the pad damping is negligible")
