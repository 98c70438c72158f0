"""Sobol indices: the Ishigami function's known indices recovered by the code path of the
design study, the factor transforms and a tiny design study."""

import numpy as np
import pytest

import trackdeg as td
from trackdeg.sweeps import sensitivity as se


def test_ishigami_recovered():
    exact = se.ishigami_indices()
    ds, y = se.sobol(se.ISHIGAMI_FACTORS, se.ishigami, 4096, nested=(2048,), num_resamples=200)
    assert y.shape == (4096 * 8,)
    big = ds.sel(base_samples=4096)
    np.testing.assert_allclose(big.S1, exact["S1"], atol=0.02)
    np.testing.assert_allclose(big.ST, exact["ST"], atol=0.02)
    np.testing.assert_allclose(big.S2.sel(factor="x1", factor_j="x3"), exact["S13"], atol=0.05)
    np.testing.assert_allclose(big.S2.sel(factor="x1", factor_j="x2"), 0.0, atol=0.05)
    # the bootstrap intervals cover the exact values (loosely: 3 half-widths)
    assert np.all(np.abs(big.S1 - exact["S1"]) < 3 * big.S1_conf + 1e-3)
    assert np.all(np.abs(big.ST - exact["ST"]) < 3 * big.ST_conf + 1e-3)
    # doubling the sample changes the indices by less than their intervals
    half = ds.sel(base_samples=2048)
    assert np.all(np.abs(big.ST - half.ST) < half.ST_conf)
    for name in ("S1", "ST", "S2", "S1_conf"):
        assert {"units", "long_name"} <= set(ds[name].attrs)


def test_first_order_only_and_validation():
    ds, _ = se.sobol(se.ISHIGAMI_FACTORS, se.ishigami, 1024, second_order=False, num_resamples=100)
    assert "S2" not in ds and ds.attrs["model_runs"] == 1024 * 5
    np.testing.assert_allclose(ds.ST, se.ishigami_indices()["ST"], atol=0.04)
    with pytest.raises(ValueError, match="power of 2"):
        se.sobol_sample(se.ISHIGAMI_FACTORS, 100)
    with pytest.raises(ValueError, match="multiple"):
        se.sobol_indices(np.zeros(10), se.ISHIGAMI_FACTORS)
    with pytest.raises(ValueError, match="log-uniform"):
        se.Factor("pad_stiffness", 0.0, 1e9, "log-uniform")


def test_nested_indices_from_the_first_order_rows():
    """The nested sample's indices, from its first-order rows only, are those of an analysis with S2 of
    the same base points, and its S2 is left NaN. S_T is invariant under SALib's standardisation of the
    outputs (its mean is taken over the rows analysed); S_1 is not, and moves by far less than its interval."""
    ds, y = se.sobol(se.ISHIGAMI_FACTORS, se.ishigami, 256, nested=(128,), num_resamples=100)
    half = ds.sel(base_samples=128)
    direct = se.sobol_indices(y, se.ISHIGAMI_FACTORS, n=128, num_resamples=100)
    for key in ("ST", "ST_conf"):
        np.testing.assert_allclose(half[key], direct[key], rtol=1e-9)
    for key in ("S1", "S1_conf"):
        assert np.all(np.abs(half[key] - direct[key]) < 0.01 * direct.S1_conf)
    assert np.all(np.isnan(half.S2)) and np.isfinite(ds.S2.sel(base_samples=256, factor="x1", factor_j="x3"))


def test_nested_samples():
    a = se.sobol_sample(se.ISHIGAMI_FACTORS, 64, seed=3)
    b = se.sobol_sample(se.ISHIGAMI_FACTORS, 128, seed=3)
    np.testing.assert_array_equal(a, b[: len(a)])


def test_design_factors():
    factors = se.design_factors()
    names = [f.name for f in factors]
    assert names[0] == "rail_profile" and set(names[1:]) == set(td.TABLE1)
    cases = se.factor_cases(factors, np.array([[0.0] * len(factors), [1.0] * len(factors)]))
    for key in ("bending_stiffness", "mass_per_length"):
        np.testing.assert_allclose(cases[key], [td.RAIL_PROFILES["54E1 (paper)"][key],
                                                td.RAIL_PROFILES["60E1 (paper)"][key]])
    for name, (lower, _, upper) in td.TABLE1.items():
        np.testing.assert_allclose(cases[name], [lower, upper])
    pad = next(f for f in factors if f.name == "pad_stiffness")
    assert pad.scale == "log-uniform"
    np.testing.assert_allclose(pad.value(0.5), np.sqrt(30e6 * 1000e6))
    kb = next(f for f in factors if f.name == "ballast_stiffness")
    np.testing.assert_allclose(kb.value(0.5), 115e6)


def test_design_sobol_runs_the_sweep():
    numerics = td.Numerics(max_frequency=1000.0, min_harmonics=20)
    ds = td.design_sobol(n=2, speed_kmh=[140.0], client="serial", num_resamples=20, numerics=numerics)
    k = len(se.design_factors())
    assert ds.sizes["case"] == 2 * (2 * k + 2) and ds.S1.dims == ("factor", "speed_kmh")
    assert np.all(np.isfinite(ds.ST))
    i = 5
    values = {n: float(ds[n][i]) for n in ("bending_stiffness", "mass_per_length", *td.TABLE1)}
    t, w = td.with_parameters(td.NOMINAL_TRACK, td.NOMINAL_WHEEL, **values)
    e = td.energy_per_unit_damping(td.solve(t, w, 140 / 3.6, numerics=numerics))
    np.testing.assert_allclose(ds.energy_per_unit_damping[i, 0], e, rtol=1e-10)


def test_bootstrap_intervals_are_reproducible():
    u = se.sobol_sample(se.ISHIGAMI_FACTORS, 64)
    y = se.ishigami(se.factor_cases(se.ISHIGAMI_FACTORS, u))
    a, b = (se.sobol_indices(y, se.ISHIGAMI_FACTORS, num_resamples=50) for _ in range(2))
    np.testing.assert_array_equal(a.S1_conf, b.S1_conf)
    c = se.sobol_indices(y, se.ISHIGAMI_FACTORS, num_resamples=50, seed=7)
    assert not np.array_equal(a.S1_conf, c.S1_conf)
