"""The paper's claims recomputed from the chapters' studies, and the words of the prose.

The claims themselves and the verdict rule live in :mod:`~trackdeg.paper.assessment`
(:class:`Claim`, :data:`CLAIMS`, :func:`assess`), the recorded verdicts and the
first page's table in :mod:`~trackdeg.paper.glance`; both are importable from
here, where the chapters find them. :func:`evaluate` recomputes every claim from
the parametric study, :func:`table` lays them out, :func:`trend_table` judges the
qualitative trends of Section 3.2. :func:`trend_word`, :func:`share_word`,
:func:`span` and :func:`listing` (from :mod:`~trackdeg.paper.words`) turn numbers
into the words the chapters glue ("growing", "peaks at 150 km/h", "always",
"80–90"), so that a sentence stays true when a chapter is rerun with other parameters.
"""

from __future__ import annotations

import math

import numpy as np

from . import measures as ms
from .assessment import BY_KEY, CLAIMS, TESTS, Claim, assess  # noqa: F401  (claims.assess: the chapters' name)
from .formats import SENTENCE_LENGTH, sentence_table, styled  # noqa: F401  (claims.styled: the chapters' name)
from .glance import FIELDS, GLANCE_WIDTHS, gather, glance_html, glance_summary, group, record  # noqa: F401
from .words import (  # noqa: F401
    AGREES,
    DIFFERS,
    INCONCLUSIVE,
    bands_phrase,
    except_bands,
    except_phrase,
    in_bands_phrase,
    listing,
    near,
    negligible_phrase,
    peaks_note,
    peaks_sentence,
    share_word,
    signed_span,
    span,
    stiffening_phrase,
    summary,
    trend_word,
)


def evaluate(oat, timoshenko, euler, grid, *, conventional_kmh=(80.0, 140.0),
             high_speed_kmh=(250.0, 300.0), negligible=0.1):
    """Recompute every value of :data:`CLAIMS` from the chapter's Datasets.

    Parameters
    ----------
    oat : xarray.Dataset
        One-at-a-time study over speed (``energy_per_unit_damping``, ``value``).
    timoshenko, euler : xarray.DataArray or None
        E_b/c_b of the nominal track against speed for the two beams, m^2/s
        (None: the Euler/Timoshenko claims are not evaluated).
    grid : xarray.DataArray
        E_b/c_b over (``ballast_stiffness``, ``speed``) (Fig 6), m^2/s.
    conventional_kmh, high_speed_kmh : (float, float)
        Speed bands, km/h.
    negligible : float
        Threshold of Δ_p / Δ_kb below which an effect is negligible.

    Returns
    -------
    dict
        Claim key -> recomputed value (float, bool or array), and a few extra
        numbers the prose needs (keys not in :data:`CLAIMS`).
    """
    E = oat[ms.ENERGY]
    kb = E.sel(parameter="ballast_stiffness")
    moving = oat.isel(speed=slice(1, None)) if float(oat.speed[0]) == 0 else oat
    delta = ms.level_delta(moving)
    at = lambda da, kmh: ms.at_speeds(da, [kmh]).isel(speed=0)  # noqa: E731
    lo_hi = ("level", "lower", "upper")
    kb_grid = grid["ballast_stiffness"].values
    v = {"efficiency_250": ms.efficiency_ratio(delta, "ballast_stiffness", "pad_stiffness", 250.0),
         "factor_300": float(ms.value_ratio(at(kb, 300.0), *lo_hi)),
         "factor_300_grid": float(ms.value_ratio(at(grid, 300.0), "ballast_stiffness",
                                                 float(kb_grid[0]), float(kb_grid[-1])))}
    v["factor_300_abstract"] = v["factor_300"]
    kmh = E.speed_kmh.values
    conv = kmh[(kmh >= conventional_kmh[0]) & (kmh <= conventional_kmh[1])]
    v["factor_conventional"] = ms.value_ratio(ms.at_speeds(kb, conv), *lo_hi).values
    v["high_vs_conventional"] = float(ms.band_ratio(kb.sel(level="nominal"), high_speed_kmh, conventional_kmh))
    v["high_vs_conventional_levels"] = ms.band_ratio(kb, high_speed_kmh, conventional_kmh).values
    pen = ms.stiffening_penalised(grid)
    pen_kmh = pen.speed_kmh.values[pen.values]
    v["stiffening_band"] = pen_kmh[pen_kmh >= 90.0]
    v["stiffening_low"] = pen_kmh[pen_kmh < 90.0]
    rel = ms.relative_effect(ms.at_speeds(delta, (80.0, 140.0, 250.0)))
    for name in ("wheel_mass", "sleeper_mass", "pad_damping"):
        v[f"negligible_{name}"] = float(rel.sel(parameter=name).max())
    v["considerable"] = float(rel.sel(parameter=["pad_stiffness", "sleeper_spacing", "rail_profile"]).min())
    rank = ms.ranking(delta)
    first = rank.sel(parameter="ballast_stiffness") == 1
    v["ballast_first"] = float(first.mean())
    v["ballast_first_speeds"] = (int(first.sum()), int(first.size))
    signs = {p: ms.trend(moving, p) for p in ("pad_stiffness", "sleeper_spacing", "rail_profile")}
    v["trend_speeds"] = {p: (int((s == (-1 if p == "rail_profile" else 1)).sum()), int(s.size))
                         for p, s in signs.items()}
    v["monotonic_trends"] = bool((signs["pad_stiffness"] > 0).all() and (signs["sleeper_spacing"] > 0).all()
                                 and (signs["rail_profile"] < 0).all())
    growth = at(delta, 250.0) / at(delta, 80.0)
    v["growing_small"] = growth.sel(parameter=["sleeper_mass", "pad_damping"]).values
    v["growing_pad"] = float(growth.sel(parameter="pad_stiffness"))
    if timoshenko is not None and euler is not None:
        speeds = (80.0, 140.0, 250.0, 300.0)
        te = ms.at_speeds(timoshenko, speeds)
        eu = ms.at_speeds(euler, speeds)
        v["euler_under"] = (te / eu).values
        v["euler_gap"] = (te - eu).values
        v["euler_gap_grows"] = trend_word(v["euler_gap"]) == "growing"
    peaks, _ = ms.peak_speeds(kb.sel(level="upper"))
    v["main_peak"] = float(peaks[0] / ms.KMH) if peaks.size else math.nan
    v["second_peak"] = float(peaks[1] / ms.KMH) if peaks.size > 1 else math.nan
    v["negligible"] = negligible
    return v


def sequence(values, fmt: str = "{:.3f}") -> str:
    """Values in order joined by arrows: "0.040 → 0.089 → 0.152"."""
    return " → ".join(fmt.format(float(x)) for x in np.atleast_1d(values))


def _of(count_total, what: str) -> str:
    n, total = count_total
    return f"{what} at all {total} speeds" if n == total else f"{what} at {n} of {total} speeds"


def _shown(value, key, values=None) -> str:
    """The recomputed value as the tables print it, with the numbers behind a yes or no."""
    values = values or {}
    if key == "ballast_first" and "ballast_first_speeds" in values:
        return _of(values["ballast_first_speeds"], "k_b first")
    if key == "monotonic_trends" and "trend_speeds" in values:
        words = {"pad_stiffness": "E rises with k_p", "sleeper_spacing": "E rises with l_s",
                 "rail_profile": "E falls with the rail's EI"}
        counts = values["trend_speeds"]
        if len(set(counts.values())) == 1:
            return _of(next(iter(counts.values())), "E rises with k_p and l_s and falls with the rail's EI")
        return "; ".join(_of(c, words[p]) for p, c in counts.items())
    if key == "euler_gap_grows" and "euler_gap" in values:
        return (f"{'yes' if value else 'no'}: {sequence(1e4 * np.asarray(values['euler_gap']))} "
                "×10⁻⁴ m²/s")
    if isinstance(value, (bool, np.bool_)):
        return "yes" if value else "no"
    x = np.atleast_1d(np.asarray(value, float))
    if x.size == 0:
        return "none"
    if key == "stiffening_band":
        return span(x.min(), x.max()) + " km/h"
    if key in ("factor_conventional",):
        return span(x.min(), x.max(), "{:.1f}")
    digits = "{:.3f}" if key.startswith(("euler", "negligible")) else "{:.2f}"
    if key.endswith("peak"):
        return ", ".join(f"{e:.1f} km/h" for e in x)
    return ", ".join(digits.format(e) if abs(e) >= 0.01 else f"{e:.2g}" for e in x)


def shown(value, key: str, values=None) -> str:
    """The recomputed value of claim ``key`` as the claims table prints it (so chapters print it alike).

    Parameters
    ----------
    value : float, bool or array_like
    key : str
        Claim key (its format: e.g. peak speeds in km/h with one decimal).
    values : dict, optional
        :func:`evaluate`'s values, for the numbers behind a yes or no.
    """
    return _shown(value, key, values)


def table(values: dict, rel_tol: float = 0.1, claims=CLAIMS):
    """The claims table: where, the paper's words and value, ours, the verdict, how.

    Parameters
    ----------
    values : dict
        Output of :func:`evaluate`.
    rel_tol : float
        The chapter's tolerance for claims without their own.
    claims : sequence of Claim

    Returns
    -------
    pandas.DataFrame
        One row per claim (index the claim key).
    """
    import pandas as pd

    rows = []
    for c in (c for c in claims if c.key in values):
        value = values[c.key]
        if c.key == "stiffening_band":  # the band's ends are the values
            value = [np.min(value), np.max(value)] if np.size(value) else []
        low = values["negligible"] if c.test in ("below", "at_least") and c.low is None else c.low
        claim = Claim(**{**c.__dict__, "low": low})
        rows.append({"key": c.key, "where": c.where, "paper's words": c.quote, "paper": c.paper,
                     "ours": _shown(values[c.key], c.key, values), "verdict": assess(claim, value, rel_tol),
                     "how it is recomputed": c.how})
    return pd.DataFrame(rows).set_index("key")


TRENDS = {
    # parameter: (the paper's words, expected sign of dE/d(value) or None for "negligible", share of speeds)
    "ballast_stiffness": ("generally, the degradation increases ... with softer substructures", -1, 0.9),
    "pad_stiffness": ("degradation increases with the pad stiffness for the entire speed domain", +1, 1.0),
    "sleeper_spacing": ("increasing the distance between sleepers results in a higher rate of degradation "
                        "for all speeds", +1, 1.0),
    "rail_profile": ("a stiffer rail increases the long-term performance for the entire speed domain", -1, 1.0),
    "wheel_mass": ("the unsprung mass has a negligible effect", None, None),
    "sleeper_mass": ("[sleeper mass] a negligible influence", None, None),
    "pad_damping": ("[pad damping] a negligible influence", None, None),
}
"""The qualitative trends of Section 3.2, per parameter."""


def trend_table(oat, negligible: float = 0.1, trends=TRENDS):
    """Each qualitative trend of the paper against a one-at-a-time study.

    A trend with a sign agrees when the sign of E(largest value) − E(smallest
    value) matches at the required share of the speeds above 0 and the effect
    is not negligible; a "negligible" statement agrees when Δ_p / Δ_kb stays
    below ``negligible`` at the Table 2 speeds.

    Returns
    -------
    pandas.DataFrame
        Index: parameter name; its ``.style`` wraps the quotes (:func:`styled`).
    """
    import pandas as pd

    moving = oat.isel(speed=slice(1, None)) if float(oat.speed[0]) == 0 else oat
    rel_kb = ms.relative_effect(ms.at_speeds(ms.level_delta(moving), (80.0, 140.0, 250.0)))
    spread = ms.relative_spread(moving)
    rows = []
    for name, (quote, sign, required) in trends.items():
        effect = float(rel_kb.sel(parameter=name).max())
        share = float((ms.trend(moving, name) == (sign or 0)).mean())
        if sign is None:
            verdict = assess(Claim(name, "", quote, "negligible", "below", negligible), effect)
        else:
            verdict = assess(Claim(name, "", quote, "", "holds"), share >= required and effect >= negligible)
        at = int(spread.sel(parameter=name).argmax("speed"))
        rows.append({"parameter": name, "paper": quote,
                     "share of the speeds at which E rises with the parameter": float(
                         (ms.trend(moving, name) > 0).mean()),
                     "largest Δ/Δ_kb at 80, 140, 250 km/h": effect,
                     "largest spread (max − min over the levels) / nominal": float(spread.sel(parameter=name).max()),
                     "speed of the largest spread (km/h)": float(spread.speed_kmh[at]), "verdict": verdict})
    return sentence_table(pd.DataFrame(rows).set_index("parameter"))


def trend_records(trends, oat, section: str, negligible: float = 0.1, trend_claims=TRENDS) -> list:
    """The verdicts of :func:`trend_table` as :func:`record` rows, with the numbers behind them.

    Parameters
    ----------
    trends : pandas.DataFrame
        Output of :func:`trend_table` for ``oat`` (its ``paper`` and ``verdict`` columns are used).
    oat : xarray.Dataset
        The one-at-a-time study it was computed from.
    section : str
        Anchor of the chapter's section that shows the table.
    negligible : float
        The threshold the table used.

    Returns
    -------
    list of dict
        Keys ``trend_<parameter>``.
    """
    from .symbols import short_symbol

    moving = oat.isel(speed=slice(1, None)) if float(oat.speed[0]) == 0 else oat
    rel_kb = ms.relative_effect(ms.at_speeds(ms.level_delta(moving), (80.0, 140.0, 250.0)))
    rows = []
    for name, (quote, sign, _) in trend_claims.items():
        effect = float(rel_kb.sel(parameter=name).max())
        if sign is None:
            paper, ours = "negligible", f"Δ/Δ_kb up to {effect:.2f} at 80, 140, 250 km/h (threshold {negligible:g})"
        else:
            label = "the rail's EI" if name == "rail_profile" else short_symbol(name)
            paper = f"E {'rises' if sign > 0 else 'falls'} with {label}"
            hits = ms.trend(moving, name) == sign
            ours = f"{_of((int(hits.sum()), int(hits.size)), paper)}; Δ/Δ_kb up to {effect:.2f}"
        rows.append({"key": f"trend_{name}", "where": "Sec 3.2", "quote": quote, "paper": paper, "ours": ours,
                     "verdict": str(trends.loc[name, "verdict"]), "how": "", "section": section})
    return rows
