"""The paper's tables beside ours: Table 1 (the design levels), Table 2 (min/max of E_b/c_b), and the
frames of the chapters' checks and studies.

The symbols, meanings and display units come from :mod:`.symbols` (which also
makes the glossary), the cell formats from :mod:`.formats`; both are importable
from here too. The published Table 2 is package data (``data/table2.csv``,
transcribed from Sadri & Steenbergen 2018, Table 2, doi:10.1016/j.jsv.2018.01.029).
"""

from __future__ import annotations

from importlib import resources

import numpy as np
import xarray as xr

from .. import parameters as pm
from .formats import formatted, markdown, number, table_value
from .measures import ENERGY, at_speeds
from .symbols import (
    NOT_VARIED,
    QUANTITIES,
    SHORT_NAMES,
    SYMBOLS,
    case_label,
    display,
    glossary,
    label,
    short_label,
    short_symbol,
)

__all__ = ["NOT_VARIED", "QUANTITIES", "SHORT_NAMES", "SYMBOLS", "TABLE1_ALSO", "TABLE2_PARAMETERS", "TABLE2_SCALE",
           "TABLE2_SPEEDS_KMH", "case_label", "display", "doubling_frame", "factor_table", "formatted", "glossary",
           "label", "level_effects_frame", "markdown", "number", "paper_table2", "ranked_frame", "short_label",
           "short_symbol", "table1", "table2", "table2_comparison", "table2_frame"]

TABLE2_SPEEDS_KMH = (80.0, 140.0, 250.0)
"""The three "practically relevant" speeds of Table 2, km/h."""

TABLE2_SCALE = 1e4
"""Table 2 lists E_b/c_b (m^2/s) multiplied by 10^4."""

TABLE2_PARAMETERS = ("ballast_stiffness", "pad_stiffness", "sleeper_spacing", "wheel_mass",
                     "sleeper_mass", "pad_damping", "rail_profile")
"""Parameters in the column order of the paper's Table 2."""


TABLE1_ALSO = {"pad_stiffness": (200e6,)}
"""Values that Table 1 lists besides its lower, nominal and upper levels, SI (the pad row reads "30, 200")."""

def table1(track: pm.Track = pm.NOMINAL_TRACK, wheel: pm.Wheel = pm.NOMINAL_WHEEL, table=None,
           speeds_kmh=(0.0, 300.0)):
    """Table 1 in engineering units: every parameter with its lower, nominal and upper value.

    Parameters
    ----------
    track, wheel : Track, Wheel
        The nominal track and wheel (their values fill the "nominal" column and
        every parameter without levels).
    table : dict, optional
        Parameter -> (lower, nominal, upper), SI (default :data:`trackdeg.TABLE1`);
        the nominal column is taken from ``track``/``wheel``.
    speeds_kmh : (float, float)
        Speed range of the study, km/h.

    Returns
    -------
    pandas.DataFrame
        Index: parameter symbol; columns "parameter", "unit", "lower", "nominal", "upper".
    """
    import pandas as pd

    table = pm.TABLE1 if table is None else table
    values = pm.parameters_dict(track, wheel)
    values["poisson_ratio"] = track.youngs_modulus / (2 * track.shear_modulus) - 1
    rows = []
    profiles = {lvl: pm.RAIL_PROFILES[p] for lvl, p in (("lower", "54E1 (paper)"),
                                                          ("nominal", "54E1 (paper)"),
                                                          ("upper", "60E1 (paper)"))}
    order = ("bending_stiffness", "mass_per_length", "shear_coefficient", "youngs_modulus", "poisson_ratio",
             "density", "pad_stiffness", "pad_damping", "sleeper_mass", "sleeper_spacing",
             "ballast_stiffness", "ballast_damping", "wheel_mass", "wheel_load", "contact_stiffness")
    for name in order:
        sym, meaning, unit, _, _ = SYMBOLS[name]
        nominal = display(name, values[name])
        if name in table:
            lo, _, hi = (display(name, x) for x in table[name])
        elif name in ("bending_stiffness", "mass_per_length"):
            lo, hi = (display(name, profiles[k][name]) for k in ("lower", "upper"))
        else:
            lo = hi = None
        also = [display(name, x) for x in TABLE1_ALSO.get(name, ())]
        lower = ", ".join(table_value(x) for x in sorted([lo, *also])) if lo is not None else NOT_VARIED
        rows.append({"symbol": sym, "parameter": meaning, "unit": unit, "lower": lower, "nominal": table_value(nominal),
                     "upper": NOT_VARIED if hi is None else table_value(hi)})
    rows.append({"symbol": SYMBOLS["speed"][0], "parameter": "train speed", "unit": "km/h",
                 "lower": table_value(speeds_kmh[0]), "nominal": "swept", "upper": table_value(speeds_kmh[1])})
    return pd.DataFrame(rows).set_index("symbol")


def paper_table2() -> xr.Dataset:
    """The published Table 2: minimum and maximum of E_b/c_b × 10^4 (m²/s) per speed and parameter.

    Returns
    -------
    xarray.Dataset
        ``minimum``, ``maximum``, ``delta`` (dims ``speed_kmh``, ``parameter``), as printed.
    """
    import pandas as pd

    with resources.files(__package__).joinpath("data/table2.csv").open() as f:
        frame = pd.read_csv(f, comment="#")
    ds = frame.set_index(["speed_kmh", "parameter"]).to_xarray()
    unit = "1e-4 m2 s-1"
    out = xr.Dataset({"minimum": ds["min_x1e4"].assign_attrs(units=unit, long_name="paper's minimum x 1e4"),
                      "maximum": ds["max_x1e4"].assign_attrs(units=unit, long_name="paper's maximum x 1e4")})
    out["delta"] = (out.maximum - out.minimum).assign_attrs(units=unit, long_name="paper's max - min x 1e4")
    return out


def doubling_frame(check: xr.Dataset):
    """The doubling check (:func:`trackdeg.paper.studies.doubling_check`) for a page: one row per speed,
    the relative changes under readable headers, as text (:func:`number`)."""
    import pandas as pd

    frame = pd.DataFrame({
        "$N_t$": [f"{int(n)}" for n in check["harmonics"].values],
        "$E_b/c_b$": check["change_energy"].values,
        "$w_b(vt,t)$, per its max": check["change_deflection"].values,
        "$F_c(t)$, per $Q$": check["change_contact_force"].values,
        "$F_c(t)$, per its range": check["change_contact_force_dynamic"].values},
        index=pd.Index([f"{v:g}" for v in check["speed_kmh"].values], name="speed (km/h)"))
    return formatted(frame)


def level_effects_frame(effects: xr.Dataset, names: dict):
    """Effects of the Table 1 levels (:func:`trackdeg.paper.studies.level_effects`) for a page: one row per
    parameter and speed, one column per quantity (``names``: variable -> header), as signed text."""
    import pandas as pd

    frame = effects[list(names)].to_dataframe()
    speeds = effects["compare_speed_kmh"].to_series() if "compare_speed_kmh" in effects else None
    rows = [{"parameter": SYMBOLS[p][0] if p in SYMBOLS else p,
             "speed (km/h)": f"{(speeds[v] if speeds is not None else 3.6 * v):.0f}",
             **{names[k]: f"{row[k]:+.2f}" for k in names}} for (p, v), row in frame.iterrows()]
    return pd.DataFrame(rows)


def _scaled_unit(units: str, scale: float) -> str:
    """Unit of a quantity multiplied by ``scale``: "1e-4 m2 s-1" for 10^4 m^2/s."""
    if scale == 1:
        return units
    exponent = np.log10(scale)
    if np.isclose(exponent, round(exponent)):
        return f"1e{-int(round(exponent))} {units}"
    return f"{1 / scale:g} {units}"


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


def table2_frame(table: xr.Dataset, parameters=TABLE2_PARAMETERS):
    """Table 2 laid out as in the paper: one row per speed, (min, max, Δ) per parameter.

    Parameters
    ----------
    table : xarray.Dataset
        Output of :func:`table2`.
    parameters : sequence of str
        Column order (parameters absent from ``table`` are skipped).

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
        for column, var in (("min", "minimum"), ("max", "maximum"), ("Δ", "delta")):
            cols.append((short_symbol(p), column))
            data.append(np.asarray(sub[var].values, dtype=float))
    return pd.DataFrame(np.array(data).T, index=rows, columns=pd.MultiIndex.from_tuples(cols))


def ranked_frame(delta: xr.DataArray, speeds_kmh=TABLE2_SPEEDS_KMH, fmt="{:.3g}"):
    """Parameters ordered by their effect at each speed, as a table.

    Parameters
    ----------
    delta : xarray.DataArray
        Spreads with dimensions ``parameter`` and ``speed``.
    speeds_kmh : sequence of float
        Columns of the table, km/h.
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
        cols[f"{kmh:g} km/h"] = [f"{short_symbol(str(n))} ({fmt.format(v)})"
                                 for n, v in zip(names, col.values[order])]
    return pd.DataFrame(cols, index=pd.RangeIndex(1, d.sizes["parameter"] + 1, name="rank"))


def table2_comparison(ours: xr.Dataset, paper: xr.Dataset | None = None, parameters=TABLE2_PARAMETERS):
    """Table 2 of the paper beside ours: per speed and parameter, min and max, and the relative difference.

    Parameters
    ----------
    ours : xarray.Dataset
        Output of :func:`table2` (scaled by 10^4 like the paper's).
    paper : xarray.Dataset, optional
        Output of :func:`paper_table2` (default: the published table).
    parameters : sequence of str
        Row order.

    Returns
    -------
    pandas.DataFrame
        Index (speed "80 km/h", parameter symbol); columns paper min/max, ours
        min/max and (ours − paper) / paper of each, in per cent.
    """
    import pandas as pd

    paper = paper_table2() if paper is None else paper
    rows = []
    for kmh in ours["speed_kmh"].values:
        mine = ours.isel(speed=int(np.flatnonzero(ours["speed_kmh"].values == kmh)[0]))
        for p in parameters:
            if p not in mine["parameter"].values or p not in paper["parameter"].values:
                continue
            pub = paper.sel(speed_kmh=float(kmh), parameter=p)
            row = {"speed": f"{float(kmh):g} km/h", "parameter": short_symbol(p)}
            for end, var in (("min", "minimum"), ("max", "maximum")):
                a, b = float(pub[var]), float(mine[var].sel(parameter=p))
                row[f"paper {end}"], row[f"ours {end}"] = a, b
                row[f"Δ{end} (%)"] = 100 * (b / a - 1)
            rows.append(row)
    return pd.DataFrame(rows).set_index(["speed", "parameter"])


def factor_table(factors):
    """The factors of a Sobol study in engineering units: symbol, meaning, range, unit, distribution.

    Parameters
    ----------
    factors : sequence of trackdeg.Factor
        E.g. from :func:`trackdeg.design_factors`; bounds in SI units.

    Returns
    -------
    pandas.DataFrame
        One row per factor (index: its symbol), the bounds in the unit of
        :data:`SYMBOLS`; the rail factor's bounds are its two profiles, and its
        distribution says how the section moves between them.
    """
    import pandas as pd

    rows = []
    for f in factors:
        sym, meaning, unit, scale, _ = SYMBOLS.get(f.name, (f.name, f.long_name, f.units, 1.0, ""))
        if f.profiles:
            rows.append({"factor": sym, "meaning": meaning, "lower": f.profiles[0], "upper": f.profiles[1],
                         "unit": "–", "distribution": f"{f.scale} u in [{f.lower:g}, {f.upper:g}]: EI and ρA "
                         "move linearly from the lower profile (u = 0) to the upper one (u = 1)"})
            continue
        rows.append({"factor": sym, "meaning": meaning, "lower": table_value(f.lower * scale),
                     "upper": table_value(f.upper * scale), "unit": unit, "distribution": f.scale})
    return pd.DataFrame(rows).set_index("factor")
