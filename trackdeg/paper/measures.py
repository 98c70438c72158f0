"""Measures on the labelled study Datasets: select, interpolate, compare, rank.

Small pure functions of the Datasets returned by :func:`trackdeg.one_at_a_time`,
:func:`trackdeg.parameter_grid` and :func:`trackdeg.speed_sweep` (Sadri &
Steenbergen 2018). They know nothing of the physics. Datasets carry the speed in
m/s along the dimension ``speed``; arguments that the paper quotes in km/h (80,
140, 250 km/h, speed bands) are named ``*_kmh`` and converted with ``/ 3.6``.
Everything returned is SI (speeds in m/s) unless the name says ``_kmh``; the
dissipation indicator E_b/c_b is in m^2/s.
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from ..sweeps import level_values

KMH = 1 / 3.6
"""One km/h in m/s."""

ENERGY = "energy_per_unit_damping"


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


def _local_maxima(x: np.ndarray, y: np.ndarray):
    """Interior local maxima of y(x), each refined by a parabola through three points."""
    i = np.flatnonzero((y[1:-1] > y[:-2]) & (y[1:-1] >= y[2:])) + 1
    pos, hgt = [], []
    for k in i:
        coef = np.polyfit(x[k - 1:k + 2] - x[k], y[k - 1:k + 2], 2)
        if coef[0] < 0:
            dx = float(np.clip(-coef[1] / (2 * coef[0]), x[k - 1] - x[k], x[k + 1] - x[k]))
            pos.append(x[k] + dx)
            hgt.append(float(np.polyval(coef, dx)))
        else:
            pos.append(x[k])
            hgt.append(y[k])
    order = np.argsort(hgt)[::-1]
    return np.asarray(pos, float)[order], np.asarray(hgt, float)[order]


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
    if da.ndim != 1:
        raise ValueError(f"peak_speeds needs a 1-D curve; got dims {da.dims}")
    return _local_maxima(np.asarray(da[dim], float), np.asarray(da.values, float))


def peak_speed(da: xr.DataArray, dim: str = "speed") -> xr.DataArray:
    """Abscissa of the largest value along ``dim``, for every other index.

    Where the largest value is interior it is refined by the parabola of
    :func:`peak_speeds`; where it sits at an end of the range (a monotonic
    curve), that end.

    Returns
    -------
    xarray.DataArray
        ``dim`` removed, in the units of ``dim``.
    """
    x = np.asarray(da[dim], float)

    def highest(y):
        k = int(np.argmax(y))
        if k in (0, y.size - 1):
            return x[k]
        pos, _ = _local_maxima(x[k - 1:k + 2], y[k - 1:k + 2])
        return pos[0] if pos.size else x[k]

    out = xr.apply_ufunc(highest, da, input_core_dims=[[dim]], vectorize=True)
    out = out.drop_vars([c for c in out.coords if dim in da[c].dims and c != dim], errors="ignore")
    return out.assign_attrs(units=da[dim].attrs.get("units", "1"),
                            long_name=f"{dim} of the largest {da.name or 'value'}")


def trend(ds: xr.Dataset, parameter: str, variable: str = ENERGY) -> xr.DataArray:
    """Sign of the change of ``variable`` from the smallest to the largest parameter value.

    The levels are ordered by the row's values (:func:`trackdeg.level_values`; a level repeating the
    nominal value, like the pad stiffness whose upper and nominal values are
    both 1000 MN/m, is fine: the extreme values are compared).

    Parameters
    ----------
    ds : xarray.Dataset
        A one-at-a-time study (:func:`trackdeg.one_at_a_time`).
    parameter : str
    variable : str

    Returns
    -------
    xarray.DataArray of int
        +1 where ``variable`` increases with the parameter, -1 where it
        decreases, 0 where equal; along ``speed``.
    """
    sub = ds.sel(parameter=parameter)
    values = np.asarray(level_values(ds, parameter).values, float)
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


def speeds_exceeding(delta: xr.DataArray, parameter: str, dim: str = "speed") -> dict:
    """The speeds at which ``parameter``'s spread exceeds that of each other parameter.

    Parameters
    ----------
    delta : xarray.DataArray
        Spreads with dimensions ``parameter`` and ``dim`` (e.g. :func:`level_delta`),
        with a ``speed_kmh`` coordinate along ``dim``.
    parameter : str
        The parameter compared with the others.
    dim : str
        The speed dimension.

    Returns
    -------
    dict
        Other parameter name -> array of speeds [km/h] (empty where it never exceeds),
        in the order of ``delta.parameter``.
    """
    mine = delta.sel(parameter=parameter)
    speeds = delta[dim].values * 3.6 if "speed_kmh" not in delta.coords else delta["speed_kmh"].values
    return {str(p): speeds[(mine > delta.sel(parameter=p)).values]
            for p in delta.parameter.values if p != parameter}


def speed_bands(mask: xr.DataArray, dim: str = "speed", kmh: str = "speed_kmh") -> list[tuple[float, float]]:
    """The bands of consecutive grid speeds where ``mask`` holds, as (first, last) speed [km/h].

    Parameters
    ----------
    mask : xarray.DataArray of bool
        One-dimensional along ``dim`` (ascending speeds), e.g. :func:`stiffening_penalised`.
    dim : str
        The speed dimension.
    kmh : str
        The coordinate along ``dim`` holding the speed in km/h (default ``speed_kmh``).

    Returns
    -------
    list of (float, float)
        One (first, last) pair [km/h] per run of True values, in grid order; a run of one speed
        gives a pair of equal speeds; empty when ``mask`` holds nowhere.
    """
    if mask.dims != (dim,):
        raise ValueError(f"speed_bands needs a mask along {dim!r} only; got dims {mask.dims}")
    held = np.asarray(mask.values, bool)
    speeds = np.asarray(mask[kmh].values, float)
    edges = np.diff(np.concatenate([[0], held.astype(int), [0]]))
    starts, stops = np.flatnonzero(edges == 1), np.flatnonzero(edges == -1) - 1
    return [(float(speeds[a]), float(speeds[b])) for a, b in zip(starts, stops)]


def shift_change(da: xr.DataArray, speeds_kmh, shift: float, dim: str = "speed") -> np.ndarray:
    """Largest relative change of a curve at some speeds when it moves by ``shift`` in speed.

    A resonance a fraction ``shift`` higher moves a resonance-dominated curve E(v) to about
    E(v / (1 + shift)): this is max(|E(v (1 - shift)) / E(v) - 1|, |E(v (1 + shift)) / E(v) - 1|),
    the linear interpolant of the curve read at the shifted speeds (clipped to its range).

    Parameters
    ----------
    da : xarray.DataArray
        One-dimensional curve along ``dim`` (speed in m/s), positive.
    speeds_kmh : array_like
        Speeds [km/h].
    shift : float
        Relative shift, in (0, 1).
    dim : str
        The speed dimension.

    Returns
    -------
    numpy.ndarray
        Relative changes [1], one per speed.
    """
    if not 0.0 < shift < 1.0:
        raise ValueError(f"shift_change needs a relative shift in (0, 1); got {shift!r}")
    if da.ndim != 1:
        raise ValueError(f"shift_change needs a 1-D curve; got dims {da.dims}")
    x, y = np.asarray(da[dim], float) / KMH, np.asarray(da.values, float)
    v = np.atleast_1d(np.asarray(speeds_kmh, float))
    at = np.interp(v, x, y)
    moved = [np.interp(np.clip(v * f, x.min(), x.max()), x, y) for f in (1 - shift, 1 + shift)]
    return np.max([np.abs(m / at - 1) for m in moved], axis=0)
