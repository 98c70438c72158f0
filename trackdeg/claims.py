"""Table 2, rankings and the quantitative claims of Sections 3.2 and 4.

Small pure functions of the labelled Datasets returned by
:func:`trackdeg.one_at_a_time`, :func:`trackdeg.parameter_grid` and
:func:`trackdeg.speed_sweep` (Sadri & Steenbergen 2018). They know nothing of
the physics: they select, interpolate, compare and rank. Datasets carry the
speed in m/s along the dimension ``speed``; arguments that the paper quotes in
km/h (80, 140, 250 km/h, speed bands) are named ``*_kmh`` and converted with
``/ 3.6``. Everything returned is SI (speeds in m/s) unless the name says
``_kmh``; the dissipation indicator E_b/c_b is in m^2/s, and Table 2 scales it
by 10^4 as the paper does.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

KMH = 1 / 3.6
"""One km/h in m/s."""

TABLE2_SPEEDS_KMH = (80.0, 140.0, 250.0)
"""The three "practically relevant" speeds of Table 2, km/h."""

TABLE2_SCALE = 1e4
"""Table 2 lists E_b/c_b (m^2/s) multiplied by 10^4 (NOTES.md)."""

TABLE2_PARAMETERS = ("ballast_stiffness", "pad_stiffness", "sleeper_spacing", "wheel_mass",
                     "sleeper_mass", "pad_damping", "rail_profile")
"""Parameters in the column order of the paper's Table 2."""

SYMBOLS = {"ballast_stiffness": "k_b", "pad_stiffness": "k_p", "sleeper_spacing": "l_s",
           "wheel_mass": "m_w", "sleeper_mass": "M_s", "pad_damping": "c_p",
           "rail_profile": "rail profile"}
"""The paper's symbol for each design parameter."""

ENERGY = "energy_per_unit_damping"


def _scaled_unit(units: str, scale: float) -> str:
    """Unit of a quantity multiplied by ``scale``: "1e-4 m2 s-1" for 10^4 m^2/s."""
    if scale == 1:
        return units
    exponent = np.log10(scale)
    if np.isclose(exponent, round(exponent)):
        return f"1e{-int(round(exponent))} {units}"
    return f"{1 / scale:g} {units}"


def at_speeds(obj, speeds_kmh, dim: str = "speed"):
    """Values of ``obj`` at the given speeds, linearly interpolated along ``dim``.

    Parameters
    ----------
    obj : xarray.DataArray or xarray.Dataset
        Data with a speed dimension ``dim`` in m/s.
    speeds_kmh : float or array_like
        Speeds in km/h; they must lie within the range of ``obj[dim]``.
    dim : str
        Name of the speed dimension.

    Returns
    -------
    xarray.DataArray or xarray.Dataset
        ``obj`` at ``speeds_kmh / 3.6`` m/s along ``dim``, with the coordinate
        ``speed_kmh`` set to exactly ``speeds_kmh``. Exact on grid points.

    Raises
    ------
    ValueError
        If a requested speed is outside the computed range (no extrapolation).
    """
    kmh = np.atleast_1d(np.asarray(speeds_kmh, dtype=float))
    grid = np.asarray(obj[dim], dtype=float)
    target = kmh * KMH
    tol = 1e-9 * max(1.0, float(np.max(np.abs(grid))))
    if np.any(target < grid.min() - tol) or np.any(target > grid.max() + tol):
        raise ValueError(f"speeds {kmh.tolist()} km/h are outside the computed range "
                         f"{3.6 * grid.min():g}-{3.6 * grid.max():g} km/h")
    target = np.clip(target, grid.min(), grid.max())
    out = obj.interp({dim: target})
    attrs = {"units": "km h-1", "long_name": "train speed"}
    return out.assign_coords(speed_kmh=(dim, kmh, attrs))


def table2(ds: xr.Dataset, speeds_kmh=TABLE2_SPEEDS_KMH, variable: str = ENERGY,
           scale: float = TABLE2_SCALE) -> xr.Dataset:
    """Table 2: minimum, maximum and their difference over the Table 1 levels.

    Parameters
    ----------
    ds : xarray.Dataset
        A one-at-a-time study (dimensions ``parameter``, ``level``, ``speed``).
    speeds_kmh : sequence of float
        Speeds of the table rows, km/h (the paper's 80, 140, 250).
    variable : str
        Variable to tabulate (default E_b/c_b, m^2/s).
    scale : float
        Factor applied to the values (10^4 for the paper's Table 2).

    Returns
    -------
    xarray.Dataset
        Variables ``minimum``, ``maximum``, ``delta`` = maximum - minimum
        (dims ``parameter``, ``speed``), and ``level_of_minimum`` /
        ``level_of_maximum`` naming the level where each extreme occurs.
    """
    data = at_speeds(ds[variable], speeds_kmh) * scale
    units = ds[variable].attrs.get("units", "1")
    unit = _scaled_unit(units, scale)
    lo, hi = data.min("level"), data.max("level")
    levels = data["level"].values
    out = xr.Dataset({
        "minimum": lo.assign_attrs(units=unit, long_name=f"minimum of {variable} over the levels, x {scale:g}"),
        "maximum": hi.assign_attrs(units=unit, long_name=f"maximum of {variable} over the levels, x {scale:g}"),
        "delta": (hi - lo).assign_attrs(units=unit, long_name=f"maximum - minimum of {variable}, x {scale:g}"),
        "level_of_minimum": (lo.dims, levels[data.argmin("level").values].astype(str),
                             {"units": "1", "long_name": "Table 1 level giving the minimum"}),
        "level_of_maximum": (hi.dims, levels[data.argmax("level").values].astype(str),
                             {"units": "1", "long_name": "Table 1 level giving the maximum"}),
    })
    return out.transpose("speed", "parameter")


def table2_frame(table: xr.Dataset, parameters=TABLE2_PARAMETERS, symbols=SYMBOLS):
    """Table 2 laid out as in the paper: one row per speed, (min, max, Δ) per parameter.

    Parameters
    ----------
    table : xarray.Dataset
        Output of :func:`table2`.
    parameters : sequence of str
        Column order (parameters absent from ``table`` are skipped).
    symbols : dict
        Column labels for the parameters.

    Returns
    -------
    pandas.DataFrame
        Index "80 km/h", ...; columns a MultiIndex (symbol, "min"/"max"/"Δ").
    """
    import pandas as pd

    names = [p for p in parameters if p in table["parameter"].values]
    rows = [f"{float(k):g} km/h" for k in table["speed_kmh"].values]
    cols, data = [], []
    for p in names:
        sub = table.sel(parameter=p)
        for label, var in (("min", "minimum"), ("max", "maximum"), ("Δ", "delta")):
            cols.append((symbols.get(p, p), label))
            data.append(np.asarray(sub[var].values, dtype=float))
    return pd.DataFrame(np.array(data).T, index=rows, columns=pd.MultiIndex.from_tuples(cols))


def level_delta(ds: xr.Dataset, variable: str = ENERGY) -> xr.DataArray:
    """Spread max - min of ``variable`` over the levels, for every parameter and speed.

    Parameters
    ----------
    ds : xarray.Dataset
        A one-at-a-time study (dimensions ``parameter``, ``level``, ``speed``).
    variable : str
        Variable whose spread is taken.

    Returns
    -------
    xarray.DataArray
        Dimensions (``parameter``, ``speed``), units of ``variable``.
    """
    da = ds[variable]
    out = da.max("level") - da.min("level")
    return out.assign_attrs(units=da.attrs.get("units", "1"),
                            long_name=f"spread (max - min over the Table 1 levels) of {variable}")


def efficiency_ratio(delta: xr.DataArray, parameter: str, reference: str, speed_kmh: float) -> float:
    """How many times more a design change of ``parameter`` achieves than one of ``reference``.

    The paper's "optimizing the ballast stiffness is 2.9 times more efficient
    than optimizing the railpad stiffness" at 250 km/h: Δ_parameter / Δ_reference,
    Δ the spread over the Table 1 levels at that speed.

    Parameters
    ----------
    delta : xarray.DataArray
        Spreads with dimensions ``parameter`` and ``speed`` (e.g. ``table2(...)["delta"]``
        or :func:`level_delta`).
    parameter, reference : str
        The two parameters compared.
    speed_kmh : float
        Speed, km/h.

    Returns
    -------
    float
    """
    d = at_speeds(delta, [speed_kmh]).isel(speed=0)
    return float(d.sel(parameter=parameter) / d.sel(parameter=reference))


def ranking(delta: xr.DataArray, dim: str = "parameter") -> xr.DataArray:
    """Rank of each parameter by its spread at each speed: 1 = largest effect.

    Parameters
    ----------
    delta : xarray.DataArray
        Spreads with dimension ``dim`` (and any other dimensions, e.g. ``speed``).
    dim : str
        Dimension along which to rank.

    Returns
    -------
    xarray.DataArray of int
        Same shape as ``delta``; ties keep the order of ``dim``.
    """
    axis = delta.get_axis_num(dim)
    order = np.argsort(-np.asarray(delta.values, float), axis=axis, kind="stable")
    ranks = np.argsort(order, axis=axis, kind="stable") + 1
    return xr.DataArray(ranks, dims=delta.dims, coords=delta.coords,
                        attrs={"units": "1", "long_name": f"rank of the effect (1 = largest) along {dim}"})


def ranked_frame(delta: xr.DataArray, speeds_kmh=TABLE2_SPEEDS_KMH, symbols=SYMBOLS, fmt="{:.3g}"):
    """Parameters ordered by their effect at each speed, as a table.

    Parameters
    ----------
    delta : xarray.DataArray
        Spreads with dimensions ``parameter`` and ``speed``.
    speeds_kmh : sequence of float
        Columns of the table, km/h.
    symbols : dict
        Display names of the parameters.
    fmt : str
        Format of the spread shown next to each name.

    Returns
    -------
    pandas.DataFrame
        Index rank 1..n; one column per speed with "name (Δ)" entries.
    """
    import pandas as pd

    d = at_speeds(delta, speeds_kmh)
    cols = {}
    for i, kmh in enumerate(speeds_kmh):
        col = d.isel(speed=i)
        order = np.argsort(-col.values, kind="stable")
        names = col["parameter"].values[order]
        cols[f"{kmh:g} km/h"] = [f"{symbols.get(str(n), n)} ({fmt.format(v)})"
                                 for n, v in zip(names, col.values[order])]
    return pd.DataFrame(cols, index=pd.RangeIndex(1, d.sizes["parameter"] + 1, name="rank"))


def band_mean(da: xr.DataArray, band_kmh, dim: str = "speed") -> xr.DataArray:
    """Mean over a speed band of the piecewise-linear interpolant of ``da``.

    Parameters
    ----------
    da : xarray.DataArray
        Data with a speed dimension ``dim`` in m/s.
    band_kmh : (float, float)
        Band limits, km/h (lower < upper).
    dim : str
        Name of the speed dimension.

    Returns
    -------
    xarray.DataArray
        (1/(v2 - v1)) int_v1^v2 da dv, exact for the linear interpolant; ``dim`` removed.
    """
    lo, hi = (float(x) for x in band_kmh)
    if not hi > lo:
        raise ValueError(f"band {band_kmh} km/h: the upper limit must exceed the lower one")
    grid_kmh = np.asarray(da[dim], float) / KMH
    nodes = np.union1d([lo, hi], grid_kmh[(grid_kmh > lo) & (grid_kmh < hi)])
    sample = at_speeds(da, nodes, dim).drop_vars("speed_kmh", errors="ignore")
    out = sample.integrate(dim) / ((hi - lo) * KMH)
    return out.assign_attrs(da.attrs)


def band_ratio(da: xr.DataArray, high_kmh=(250.0, 300.0), low_kmh=(80.0, 140.0),
               dim: str = "speed") -> xr.DataArray:
    """Ratio of the band means, high-speed band over conventional band.

    Parameters
    ----------
    da : xarray.DataArray
        Data with a speed dimension ``dim`` in m/s.
    high_kmh, low_kmh : (float, float)
        The two speed bands, km/h (defaults: high speed 250-300 km/h,
        conventional 80-140 km/h).
    dim : str
        Name of the speed dimension.

    Returns
    -------
    xarray.DataArray
        Dimensionless; ``dim`` removed.
    """
    out = band_mean(da, high_kmh, dim) / band_mean(da, low_kmh, dim)
    return out.assign_attrs(units="1", long_name=f"mean over {high_kmh} km/h / mean over {low_kmh} km/h")


def value_ratio(da: xr.DataArray, dim: str, numerator, denominator) -> xr.DataArray:
    """``da`` at ``dim = numerator`` divided by ``da`` at ``dim = denominator``.

    E.g. the dissipation on very poor subsoil over that on stiff subsoil:
    ``value_ratio(E, "ballast_stiffness", 25e6, 205e6)`` or, on a one-at-a-time
    study, ``value_ratio(E.sel(parameter="ballast_stiffness"), "level", "lower", "upper")``.

    Parameters
    ----------
    da : xarray.DataArray
    dim : str
    numerator, denominator
        Labels along ``dim`` (selected exactly).

    Returns
    -------
    xarray.DataArray
        Dimensionless, ``dim`` removed.
    """
    out = da.sel({dim: numerator}, drop=True) / da.sel({dim: denominator}, drop=True)
    return out.assign_attrs(units="1", long_name=f"ratio {dim} = {numerator} / {denominator}")


def peak_speeds(da: xr.DataArray, dim: str = "speed"):
    """Interior local maxima of a 1-D curve, refined by a parabola through three points.

    Parameters
    ----------
    da : xarray.DataArray
        One-dimensional data along ``dim`` (e.g. E_b/c_b against speed in m/s).
    dim : str
        The abscissa.

    Returns
    -------
    positions : ndarray
        Abscissae of the maxima (units of ``dim``), highest peak first.
    heights : ndarray
        Interpolated curve values at the maxima.
    """
    x = np.asarray(da[dim], float)
    y = np.asarray(da.transpose(dim).values, float)
    if y.ndim != 1:
        raise ValueError(f"peak_speeds needs a 1-D curve; got dims {da.dims}")
    i = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1
    pos, hgt = [], []
    for k in i:
        coef = np.polyfit(x[k - 1:k + 2] - x[k], y[k - 1:k + 2], 2)
        if coef[0] < 0:
            dx = -coef[1] / (2 * coef[0])
            dx = float(np.clip(dx, x[k - 1] - x[k], x[k + 1] - x[k]))
            pos.append(x[k] + dx)
            hgt.append(float(np.polyval(coef, dx)))
        else:
            pos.append(x[k])
            hgt.append(y[k])
    order = np.argsort(hgt)[::-1]
    return np.asarray(pos)[order], np.asarray(hgt)[order]


def trend(ds: xr.Dataset, parameter: str, variable: str = ENERGY) -> xr.DataArray:
    """Sign of the change of ``variable`` from the smallest to the largest parameter value.

    The levels are ordered by the Dataset's ``value`` (a level repeating the
    nominal value, like the pad stiffness whose upper and nominal values are
    both 1000 MN/m, is fine: the extreme values are compared).

    Parameters
    ----------
    ds : xarray.Dataset
        A one-at-a-time study with the variable ``value`` (parameter, level).
    parameter : str
    variable : str

    Returns
    -------
    xarray.DataArray of int
        +1 where ``variable`` increases with the parameter, -1 where it
        decreases, 0 where equal; along ``speed``.
    """
    sub = ds.sel(parameter=parameter)
    values = np.asarray(sub["value"].values, float)
    lo, hi = sub["level"].values[np.argmin(values)], sub["level"].values[np.argmax(values)]
    diff = sub[variable].sel(level=hi, drop=True) - sub[variable].sel(level=lo, drop=True)
    return xr.DataArray(np.sign(diff.values).astype(int), dims=diff.dims, coords=diff.coords,
                        attrs={"units": "1", "long_name": f"sign of d({variable})/d({parameter})"})


def relative_effect(delta: xr.DataArray, reference: str = "ballast_stiffness") -> xr.DataArray:
    """Spread of each parameter relative to that of ``reference`` (1 for the reference).

    Parameters
    ----------
    delta : xarray.DataArray
        Spreads with dimension ``parameter``.
    reference : str

    Returns
    -------
    xarray.DataArray
        Dimensionless.
    """
    out = delta / delta.sel(parameter=reference, drop=True)
    return out.assign_attrs(units="1", long_name=f"spread relative to that of {reference}")


def relative_spread(ds: xr.Dataset, variable: str = ENERGY) -> xr.DataArray:
    """Spread over the levels relative to the nominal value, (max - min) / nominal.

    Parameters
    ----------
    ds : xarray.Dataset
        A one-at-a-time study.
    variable : str

    Returns
    -------
    xarray.DataArray
        Dimensionless, dims (``parameter``, ``speed``); NaN where the nominal is 0.
    """
    nominal = ds[variable].sel(level="nominal", drop=True)
    out = level_delta(ds, variable) / nominal.where(nominal != 0)
    return out.assign_attrs(units="1", long_name=f"spread of {variable} over the levels / nominal value")


def optimum(grid: xr.DataArray, dim: str = "ballast_stiffness") -> xr.DataArray:
    """The value of ``dim`` that minimises ``grid`` (e.g. the best ballast stiffness per speed).

    Parameters
    ----------
    grid : xarray.DataArray
        Data over ``dim`` and other dimensions (e.g. ``speed``).
    dim : str

    Returns
    -------
    xarray.DataArray
        Grid value of ``dim`` at the minimum, in the units of ``dim``.
    """
    idx = grid.argmin(dim)
    out = grid[dim].isel({dim: idx}).drop_vars(dim)
    return out.assign_attrs(units=grid[dim].attrs.get("units", "1"),
                            long_name=f"{dim} minimising {grid.name or 'the data'}")


def stiffening_penalised(grid: xr.DataArray, dim: str = "ballast_stiffness") -> xr.DataArray:
    """Where a stiffer ``dim`` raises ``grid`` over part of the range (local penalty of stiffening).

    Parameters
    ----------
    grid : xarray.DataArray
        Data over ``dim`` (ascending) and other dimensions.
    dim : str

    Returns
    -------
    xarray.DataArray of bool
        True where the data increases between some two neighbouring values of
        ``dim``; ``dim`` removed.
    """
    inc = (grid.diff(dim) > 0).any(dim)
    return inc.assign_attrs(units="1", long_name=f"stiffening {dim} raises the data somewhere in its range")


def verdict(value: float, low: float, high: float | None = None, rel_tol: float = 0.1) -> str:
    """"agrees" or "differs": a recomputed value against the paper's number or range.

    Parameters
    ----------
    value : float
        Recomputed value.
    low : float
        The paper's value, or the lower end of its range.
    high : float, optional
        Upper end of the paper's range.
    rel_tol : float
        Relative slack on each end (the paper reads its factors off figures
        to one or two significant digits).

    Returns
    -------
    str
    """
    high = low if high is None else high
    ok = low * (1 - rel_tol) <= value <= high * (1 + rel_tol)
    return "agrees" if ok else "differs"
