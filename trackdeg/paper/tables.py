"""The paper's tables beside ours: Table 1 (the design levels), Table 2 (min/max of E_b/c_b), the glossary.

One table of symbols, meanings and display units (:data:`SYMBOLS`) serves
Table 1, Table 2, the glossary and the figures' labels. The published Table 2 is
package data (``data/table2.csv``, transcribed from Sadri & Steenbergen 2018,
Table 2, doi:10.1016/j.jsv.2018.01.029).
"""

from __future__ import annotations

from importlib import resources

import numpy as np
import xarray as xr

from .. import parameters as pm
from .measures import ENERGY, at_speeds

TABLE2_SPEEDS_KMH = (80.0, 140.0, 250.0)
"""The three "practically relevant" speeds of Table 2, km/h."""

TABLE2_SCALE = 1e4
"""Table 2 lists E_b/c_b (m^2/s) multiplied by 10^4."""

TABLE2_PARAMETERS = ("ballast_stiffness", "pad_stiffness", "sleeper_spacing", "wheel_mass",
                     "sleeper_mass", "pad_damping", "rail_profile")
"""Parameters in the column order of the paper's Table 2."""


NOT_VARIED = "–"
"""Table 1's lower and upper cells of a parameter the study does not vary."""

TABLE1_ALSO = {"pad_stiffness": (200e6,)}
"""Values that Table 1 lists besides its lower, nominal and upper levels, SI (the pad row reads "30, 200")."""

SYMBOLS = {
    # name: (symbol, meaning, display unit, display scale (display = SI * scale), where defined)
    "bending_stiffness": (r"$EI$", "rail bending stiffness", "MN m²", 1e-6, "eq (3)"),
    "mass_per_length": (r"$\rho A$", "rail mass per unit length", "kg/m", 1.0, "eq (2)"),
    "shear_coefficient": (r"$\kappa$", "Timoshenko shear coefficient", "–", 1.0, "eqs (2)–(3)"),
    "youngs_modulus": (r"$E$", "Young's modulus of rail steel", "GPa", 1e-9, r"Sec 3 ($G = E/2(1 + \nu)$)"),
    "poisson_ratio": (r"$\nu$", "Poisson's ratio of rail steel", "–", 1.0, r"Sec 3 ($G = E/2(1 + \nu)$)"),
    "shear_modulus": (r"$G$", r"shear modulus of rail steel, $E/2(1 + \nu)$", "GPa", 1e-9, "eqs (2)–(3)"),
    "density": (r"$\rho$", "density of rail steel", "kg/m³", 1.0, r"eq (3) ($\rho I$)"),
    "pad_stiffness": (r"$k_p$", "railpad stiffness", "MN/m", 1e-6, "eq (5)"),
    "pad_damping": (r"$c_p$", "railpad damping", "kN s/m", 1e-3, "eq (5)"),
    "sleeper_mass": (r"$M_s$", "sleeper mass per rail (half a sleeper)", "kg", 1.0, "eq (6)"),
    "sleeper_spacing": (r"$l_s$", "sleeper spacing", "m", 1.0, "eq (7)"),
    "ballast_stiffness": (r"$k_b$", "ballast/subgrade stiffness per sleeper and rail", "MN/m", 1e-6,
                          "eq (6)"),
    "ballast_damping": (r"$c_b$", "ballast/subgrade damping per sleeper and rail", "kN s/m", 1e-3,
                        "eq (6)"),
    "wheel_mass": (r"$m_w$", "unsprung wheel mass", "kg", 1.0, "eq (1)"),
    "wheel_load": (r"$Q$", "static wheel load (half the axle load)", "kN", 1e-3, r"eq (1) ($m_\mathrm{tot}g$)"),
    "contact_stiffness": (r"$k_H$", r"linearised Hertz contact stiffness, $\sqrt[3]{3\times10^{22}\,Q}$ ($Q$ in N)",
                          "MN/m", 1e-6, "eq (4); Sec 3"),
    "speed": (r"$v$", "train speed", "km/h", 3.6, "eqs (1)–(2)"),
    "rail_profile": ("rail profile", "rail section (EI, ρA)", "", 1.0, "Table 1"),
}
"""Symbol, meaning, display unit, display scale and where defined, per parameter name."""

QUANTITIES = (
    # symbol, meaning, unit, where defined
    (r"$w_b(x, t)$", "rail deflection at $x$ and time $t$, downward positive", "m", "eqs (2)–(3)"),
    (r"$w_b(vt, t)$", "rail deflection under the moving wheel (the contact point)", "m", "eqs (4), (33)"),
    (r"$\psi_b(x, t)$", "rotation of the rail cross-section (Timoshenko)", "rad", "eqs (2)–(3)"),
    (r"$w_w(t)$", "wheel displacement, downward positive", "m", "eqs (1), (35)"),
    (r"$w_{s,0}(t)$", "displacement of sleeper 0", "m", "eqs (5)–(6)"),
    (r"$F_c(t)$", "wheel–rail contact force", "N", "eq (4)"),
    (r"$\omega$, $f$", "angular frequency, frequency", "rad/s, Hz", "Sec 2.1"),
    (r"$N_t$", "contact-force harmonics kept on each side ($2N_t + 1$ Fourier terms)", "–", "eq (9)"),
    (r"$E_{\mathrm{diss},0}$", "energy dissipated in the ballast under one sleeper per passage", "J", "eq (42)"),
    (r"$E_{\mathrm{diss},0}/c_b$",
     "dissipation per unit ballast damping, the degradation indicator (the chapters' $E_b/c_b$)", "m²/s", "eq (43)"),
    (r"$f_1$", "first wheel/track resonance frequency", "Hz", "App A"),
    (r"$k_{\mathrm{st}}$", r"static track stiffness $F_0/w_b(x_F)$ ($k_{\mathrm{st,min}}$: at midspan)", "MN/m",
     "eqs (49)–(52)"),
    (r"$k_{\mathrm{dyn},1}$", "dynamic stiffness $Q/w_b(vt, t)$", "MN/m", "eq (54)"),
    (r"$k_{\mathrm{dyn},2}$", "dynamic stiffness $F_c(t)/w_b(vt, t)$", "MN/m", "eq (55)"),
    (r"$\Delta k_{\mathrm{dyn},i}/k_{\mathrm{st,min}}$", r"variation of $k_{\mathrm{dyn},i}$ over a sleeper bay, "
     "per static stiffness at midspan", "%", "eq (56)"),
    (r"$\Delta_p$", "spread of $E_b/c_b$ over the Table 1 levels of parameter $p$", "m²/s", "Table 2"),
    (r"$S_i$, $S_{T,i}$", "first-order and total Sobol indices", "–", "sensitivity chapter"),
)
"""Derived quantities of the glossary: symbol, meaning, unit, where defined."""


def label(name: str, unit: bool = True) -> str:
    """Axis label of a parameter: "ballast/subgrade stiffness $k_b$ (MN/m)"."""
    sym, meaning, disp, _, _ = SYMBOLS[name]
    text = f"{meaning.split(',')[0]} {sym}" if sym.startswith("$") else meaning
    return f"{text} ({disp})" if unit and disp not in ("", "–") else text


SHORT_NAMES = {"ballast_stiffness": "ballast stiffness", "ballast_damping": "ballast damping",
               "pad_stiffness": "pad stiffness", "pad_damping": "pad damping", "sleeper_mass": "sleeper mass",
               "sleeper_spacing": "sleeper spacing", "wheel_mass": "unsprung mass", "rail_profile": "rail profile"}
"""Short names of the design parameters for legends and tick labels."""


def short_label(name: str) -> str:
    """Legend label of a design parameter: "ballast stiffness $k_b$", "rail profile"."""
    sym = SYMBOLS[name][0] if name in SYMBOLS else ""
    text = SHORT_NAMES.get(name, name.replace("_", " "))
    return f"{text} {sym}" if sym.startswith("$") else text


def display(name: str, value: float) -> float:
    """``value`` (SI) in the display unit of ``name``."""
    return float(value) * SYMBOLS[name][3]


def _fmt(x: float) -> str:
    return f"{x:.0f}" if abs(x) >= 1e4 else f"{x:.4g}"


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def number(x: float, digits: int = 2) -> str:
    """``x`` for a reader: fixed point from 0.001 to 9999 ("0.012", "123"), else "1.2 × 10⁻⁵" (no-break
    spaces, so that it never wraps); never e-notation.

    Parameters
    ----------
    x : float
    digits : int
        Significant digits (>= 1). A non-finite value prints as "–".
    """
    x = float(x)
    if not np.isfinite(x):
        return "–"
    if x == 0:
        return "0"
    exp = int(np.floor(np.log10(abs(x))))
    if -3 <= exp < 4:
        return f"{x:.{max(digits - 1 - exp, 0)}f}"
    mantissa = x / 10.0 ** exp
    if round(abs(mantissa), digits - 1) >= 10:
        mantissa, exp = mantissa / 10, exp + 1
    return f"{mantissa:.{digits - 1}f}\u00a0×\u00a010{str(exp).translate(_SUPERSCRIPT)}"  # no-break spaces


def formatted(frame, formats: dict | None = None, default=number, index_formats=None):
    """A copy of ``frame`` with every cell as text: ``formats`` per column (a format string or a
    function), ``default`` for the other numeric columns; for :func:`markdown`.

    Parameters
    ----------
    frame : pandas.DataFrame
    formats : dict, optional
        Column -> ``"{:.1f}"`` or a callable of the value.
    default : callable
        Format of numeric columns not in ``formats`` (default :func:`number`).
    index_formats : str or callable, optional
        Format of the index values.
    """
    import pandas as pd

    def fmt(f):
        return f.format if isinstance(f, str) else f

    out = frame.copy().astype(object)
    for col in frame.columns:
        f = (formats or {}).get(col)
        if f is not None or pd.api.types.is_numeric_dtype(frame[col]):
            out[col] = [fmt(f or default)(v) for v in frame[col]]
    if index_formats is not None:
        out.index = pd.Index([fmt(index_formats)(v) for v in frame.index], name=frame.index.name)
    return out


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
        lower = ", ".join(_fmt(x) for x in sorted([lo, *also])) if lo is not None else NOT_VARIED
        rows.append({"symbol": sym, "parameter": meaning, "unit": unit, "lower": lower, "nominal": _fmt(nominal),
                     "upper": NOT_VARIED if hi is None else _fmt(hi)})
    rows.append({"symbol": SYMBOLS["speed"][0], "parameter": "train speed", "unit": "km/h",
                 "lower": _fmt(speeds_kmh[0]), "nominal": "swept", "upper": _fmt(speeds_kmh[1])})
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


def short_symbol(name: str) -> str:
    """Plain-text symbol of a parameter for table headers: "k_b", "rail profile"."""
    sym = SYMBOLS[name][0] if name in SYMBOLS else name
    return sym.strip("$").replace("\\", "")


def case_label(parameter: str, level: str) -> str:
    """A one-at-a-time variant for a table row: "$k_b$ lower", "rail profile upper"."""
    return f"{SYMBOLS[parameter][0] if parameter in SYMBOLS else parameter} {level}"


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
        for label, var in (("min", "minimum"), ("max", "maximum"), ("Δ", "delta")):
            cols.append((short_symbol(p), label))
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


def glossary(track: pm.Track = pm.NOMINAL_TRACK, wheel: pm.Wheel = pm.NOMINAL_WHEEL):
    """Every symbol of the book: symbol, meaning, unit, nominal value, where defined.

    Returns
    -------
    pandas.DataFrame
    """
    import pandas as pd

    values = pm.parameters_dict(track, wheel)
    values["poisson_ratio"] = track.youngs_modulus / (2 * track.shear_modulus) - 1
    rows = []
    for name, (sym, meaning, unit, _, where) in SYMBOLS.items():
        if name in ("rail_profile", "speed"):
            continue
        rows.append({"symbol": sym, "meaning": meaning, "unit": unit,
                     "nominal value": _fmt(display(name, values[name])), "where defined": where})
    rows.append({"symbol": SYMBOLS["speed"][0], "meaning": "train speed", "unit": "km/h",
                 "nominal value": "0–300 (swept)", "where defined": SYMBOLS["speed"][4]})
    for sym, meaning, unit, where in QUANTITIES:
        rows.append({"symbol": sym, "meaning": meaning, "unit": unit, "nominal value": NOT_VARIED,
                     "where defined": where})
    return pd.DataFrame(rows)


def markdown(frame, index: bool = True) -> str:
    """A DataFrame as a pipe table, cells as they are (so ``$...$`` symbols typeset in the book)."""
    cols = ([frame.index.name or ""] if index else []) + [str(c) for c in frame.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for key, row in frame.iterrows():
        cells = ([str(key)] if index else []) + [str(v) for v in row.values]
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines)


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
        rows.append({"factor": sym, "meaning": meaning, "lower": _fmt(f.lower * scale),
                     "upper": _fmt(f.upper * scale), "unit": unit, "distribution": f.scale})
    return pd.DataFrame(rows).set_index("factor")
