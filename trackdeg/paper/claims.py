"""The paper's quantitative claims as data, one assessment function, and the words of the prose.

Each :class:`Claim` records what Sadri & Steenbergen (2018) say, where, the
number or range they give, how the book recomputes it and the test applied.
:func:`assess` is the only place a verdict ("agrees", "differs",
"inconclusive") is decided; :func:`trend_word`, :func:`share_word`,
:func:`span` and :func:`listing` turn numbers into the words the chapters glue
("growing", "peaks at 150 km/h", "always", "80–90"), so that a sentence stays
true when a chapter is rerun with other parameters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..moving import DEFAULT_NUMERICS
from . import measures as ms
from .formats import SENTENCE_LENGTH, sentence_table, styled  # noqa: F401  (claims.styled: the chapters' name)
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

TESTS = ("within", "overlaps", "below", "at_least", "holds")


@dataclass(frozen=True)
class Claim:
    """One statement of the paper and the test that checks it.

    Parameters
    ----------
    key : str
        Short identifier (a key of :func:`evaluate`'s values).
    where : str
        Section of the paper.
    quote : str
        The paper's words.
    paper : str
        The paper's value as printed.
    test : {"within", "overlaps", "below", "at_least", "holds"}
        ``within``: every recomputed value lies in [low, high] widened by
        ``rel_tol`` on each side; ``overlaps``: the range of the values meets
        that widened range; ``below``: every value < low; ``at_least``: every
        value >= low; ``holds``: the value is true.
    low, high : float, optional
        The paper's number or range (``high`` defaults to ``low``).
    rel_tol : float, optional
        Relative slack of ``within``/``overlaps``; None: the chapter's tolerance.
    how : str
        How the book recomputes it.
    """

    key: str
    where: str
    quote: str
    paper: str
    test: str
    low: float | None = None
    high: float | None = None
    rel_tol: float | None = None
    how: str = ""

    def __post_init__(self):
        if self.test not in TESTS:
            raise ValueError(f"test must be one of {TESTS}; got {self.test!r}")


def _finite(values) -> np.ndarray | None:
    x = np.atleast_1d(np.asarray(values, dtype=float)).ravel()
    return None if x.size == 0 or not np.all(np.isfinite(x)) else x


def assess(claim: Claim, value, rel_tol: float = 0.1, uncertainty=None) -> str:
    """The verdict on ``claim`` for the recomputed ``value``.

    Parameters
    ----------
    claim : Claim
    value : float, bool or array_like
        Recomputed value(s); empty or non-finite values give "inconclusive".
    rel_tol : float
        Relative slack used when ``claim.rel_tol`` is None.
    uncertainty : float or array_like, optional
        Half-width of the uncertainty of ``value`` (e.g. a confidence
        interval): when the verdict at ``value - uncertainty`` and at
        ``value + uncertainty`` differ, the verdict is "inconclusive".

    Returns
    -------
    str
        "agrees", "differs" or "inconclusive".
    """
    if claim.test == "holds":
        if value is None or (isinstance(value, float) and math.isnan(value)):
            return INCONCLUSIVE
        return AGREES if bool(value) else DIFFERS
    x = _finite(value)
    if x is None:
        return INCONCLUSIVE
    if uncertainty is not None:
        u = np.abs(np.broadcast_to(np.asarray(uncertainty, float), x.shape))
        ends = {_decide(claim, x - u, rel_tol), _decide(claim, x + u, rel_tol)}
        return ends.pop() if len(ends) == 1 else INCONCLUSIVE
    return _decide(claim, x, rel_tol)


def _decide(claim: Claim, x: np.ndarray, rel_tol: float) -> str:
    tol = claim.rel_tol if claim.rel_tol is not None else rel_tol
    low = claim.low
    high = low if claim.high is None else claim.high
    if claim.test == "below":
        ok = bool(np.all(x < low))
    elif claim.test == "at_least":
        ok = bool(np.all(x >= low))
    else:
        lo, hi = low * (1 - tol), high * (1 + tol)
        ok = (bool(np.all((x >= lo) & (x <= hi))) if claim.test == "within"
              else bool(x.min() <= hi and x.max() >= lo))
    return AGREES if ok else DIFFERS


CLAIMS = (
    Claim("efficiency_250", "Sec 3.2", "at 250 km/h, optimizing the ballast/subgrade stiffness is 2.9 "
          "times more efficient than optimizing the railpad stiffness", "2.9", "within", 2.9,
          how="Δ_kb / Δ_kp at 250 km/h (Table 2)"),
    Claim("factor_300", "Sec 4", "The difference between very poor and stiff subsoil is roughly a factor "
          "7 to 8 for a high-speed line at 300 km/h", "7–8", "within", 7.0, 8.0,
          how="E(k_b lower) / E(k_b upper) at 300 km/h, Table 1 range"),
    Claim("factor_300_grid", "Sec 4 (Fig 6 range)", "[same sentence, with the ends of the Fig 6 range "
          "as 'very poor' and 'stiff']", "7–8", "within", 7.0, 8.0,
          how="E(softest) / E(stiffest) of the Fig 6 grid at 300 km/h"),
    Claim("factor_300_abstract", "Abstract", "a stiff subgrade is always favorable and can reduce the "
          "sensitivity to degradation substantially, with roughly a factor up to 7", "≈ 7", "within", 7.0,
          how="as above, Table 1 range"),
    Claim("factor_conventional", "Sec 4", "for conventional track, this can be in the same range", "7–8",
          "overlaps", 7.0, 8.0, how="E(k_b lower) / E(k_b upper) over the conventional band; "
          "agrees if its range meets 7–8"),
    Claim("high_vs_conventional", "Sec 3.2, Sec 4", "the difference [high-speed vs conventional track] "
          "is roughly a factor 2 to 3", "2–3", "within", 2.0, 3.0,
          how="mean E over the high-speed band / mean over the conventional band, nominal track"),
    Claim("high_vs_conventional_levels", "Sec 3.2, Sec 4", "[same, for the three Table 1 ballast "
          "stiffnesses]", "2–3", "within", 2.0, 3.0, how="as above, each Table 1 ballast stiffness"),
    Claim("stiffening_band", "Sec 4", "in the range from 100 - 200 km/h subgrade stiffening is not "
          "necessarily a solution, as the dissipation shows localized peaks as a function of the "
          "speed with increasing stiffness", "100–200 km/h", "within", 100.0, 200.0,
          how="speeds (≥ 90 km/h) where a stiffer k_b raises E somewhere in the Fig 6 range"),
    Claim("negligible_wheel_mass", "Sec 4", "The unsprung vehicle mass ... [was] found to have no "
          "significant influence", "negligible", "below", how="max over the Table 2 speeds of Δ_mw / Δ_kb"),
    Claim("negligible_sleeper_mass", "Sec 4", "[the] sleeper mass [was] found to have no significant "
          "influence", "negligible", "below", how="max over the Table 2 speeds of Δ_Ms / Δ_kb"),
    Claim("negligible_pad_damping", "Sec 3.2", "[pad damping has] a negligible influence on the energy "
          "dissipated in the substructure", "negligible", "below",
          how="max over the Table 2 speeds of Δ_cp / Δ_kb"),
    Claim("considerable", "Sec 4", "Also railpad stiffness, sleeper distance and rail profile were found "
          "to have considerable effect", "considerable", "at_least",
          how="min over k_p, l_s, rail profile and the Table 2 speeds of Δ_p / Δ_kb"),
    Claim("ballast_first", "Sec 3.2, Sec 4", "apart from the operational train speed, the "
          "ballast/substructure stiffness is the most significant parameter", "at every speed",
          "within", 1.0, rel_tol=0.0, how="share of speeds > 0 at which k_b has rank 1"),
    Claim("monotonic_trends", "Sec 4", "with degradation increasing with railpad stiffness, increasing "
          "sleeper distance and decreasing rail profile bending stiffness", "at all speeds", "holds",
          how="sign of E(largest value) − E(smallest value) at every speed > 0"),
    Claim("growing_small", "Sec 3.2", "[sleeper mass, pad damping:] the effect of these parameters "
          "becomes more important with increasing speed", "> 1", "at_least", 1.0,
          how="Δ(250 km/h) / Δ(80 km/h) for M_s and c_p"),
    Claim("growing_pad", "Sec 3.2", "[pad stiffness:] Especially for high-speed tracks this may become "
          "an important parameter", "> 1", "at_least", 1.0, how="Δ_kp(250 km/h) / Δ_kp(80 km/h)"),
    Claim("euler_under", "Sec 3 (Fig 3)", "the Euler model underestimates the dissipated energy",
          "> 1", "at_least", 1.0, how="E_Timoshenko / E_Euler at 80, 140, 250, 300 km/h"),
    Claim("euler_gap_grows", "Sec 3 (Fig 3)", "there is a significant difference, particularly at "
          "higher speeds", "growing", "holds",
          how="trend of E_Timoshenko − E_Euler over 80, 140, 250, 300 km/h"),
    Claim("fifteen_terms", "Sec 3 (Fig 2)", "15 terms [2 N_t + 1] are sufficient for convergence", "15 terms",
          "below", DEFAULT_NUMERICS.tolerance, how="|E(N_t = 7) / E(largest N_t) − 1| at the model chapter's "
          "speed, against the solver's tolerance (Numerics.tolerance)"),
    Claim("pinned_pinned", "Sec 3.1 (Fig 4)", "the pinned-pinned resonance at about 900 Hz", "≈ 900 Hz",
          "within", 900.0, how="lowest peak of the free track's midspan receptance near the closed form"),
    Claim("wheel_lowers_first", "Sec 3.1 (Fig 4)", "the wheel mass shifts the first resonance peak to a "
          "lower frequency", "lower", "holds", how="first receptance peak with the wheel < without it"),
    Claim("wheel_keeps_pinned_pinned", "Sec 3.1 (Fig 4)", "the wheel mass has no significant effect on the "
          "pinned-pinned frequency", "no effect", "within", 1.0, rel_tol=0.02,
          how="pinned-pinned peak with the wheel at midspan / without it (no peak: inconclusive)"),
    Claim("critical_velocity", "Sec 3.3", "At this critical velocity, the sleeper passing frequency coincides "
          "with the first resonance frequency of the wheel/track model", "v_cr = f_1 l_s", "below", 2.0,
          how="max over the variants of |peak speed of Δk_dyn,1 − f_1 l_s| in speed-grid steps"),
    Claim("high_speed_small", "Sec 3.3", "For speeds exceeding 200 km/h, the stiffness variation is relatively "
          "small and becomes nearly independent of speed", "small, flat", "holds",
          how="nominal Δk_dyn,1 above 200 km/h below half its peak and within a factor 1.5"),
    Claim("high_speed_independent", "Sec 3.3", "[and nearly independent of] other track parameters",
          "independent", "below", 1.5, how="largest / smallest Δk_dyn,1 over the variants at 250 km/h"),
    Claim("second_definition_top", "Sec 3.3", "[k_dyn,2:] no peak and the largest magnitude of the variation at "
          "the highest speed", "at the top speed", "holds", how="every variant's Δk_dyn,2 largest at the top speed"),
    Claim("ballast_misranked", "Sec 3.3", "the effect of a higher ballast/soil stiffness, leading to a higher "
          "stiffness variation and therefore to an assumed higher degradation rate, is predicted incorrectly",
          "opposite signs", "holds", how="sign of the k_b effect on E_b/c_b opposite to both stiffness variations"),
    Claim("design_ranked", "Sec 3.3", "the effects of increasing railpad stiffness, increasing sleeper spacing, "
          "decreasing rail profile stiffness ... are correctly predicted", "same signs", "holds",
          how="same sign on E_b/c_b and both stiffness variations for k_p, l_s, rail profile"),
    Claim("pad_damping_stiffness", "Sec 3.3", "the effects of track parameters (except the pad damping which has "
          "no significant influence) are illustrated in Fig. 13", "no significant influence", "below", 0.1,
          how="largest |Δk_dyn,1(c_p level) − Δk_dyn,1(nominal)| / Δk_dyn,1(nominal) over the speeds"),
    Claim("small_ranked", "Sec 3.3", "as well as the either negligible or non-unique effects of railpad damping, "
          "sleeper mass and unsprung mass", "negligible", "below", 0.1,
          how="largest |(upper − lower) / nominal| of Δk_dyn,1 for c_p, M_s, m_w"),
    Claim("sobol_kb_first", "Sec 3.2, Sec 4", "apart from the operational train speed, the "
          "ballast/substructure stiffness is the most significant parameter", "most significant", "holds",
          how="k_b has the largest total Sobol index S_T at every speed of the sensitivity chapter"),
    Claim("main_peak", "Sec 3.2", "for the ballast stiffness of 200 MN/m, a main peak appears around "
          "155 km/h", "155 km/h", "within", 155.0, rel_tol=0.05,
          how="highest local maximum of the k_b upper curve, parabola-refined"),
    Claim("second_peak", "Sec 3.2", "A second, smaller peak is observed at the speed of 77.5 km/h",
          "77.5 km/h", "within", 77.5, rel_tol=0.05, how="second-highest local maximum, parabola-refined"),
)
"""The quantitative claims of Sections 3.2 and 4 and of the abstract."""

BY_KEY = {c.key: c for c in CLAIMS}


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


GLANCE_WIDTHS = {"claim": 18, "where": 11, "paper": 12, "ours (what it measures)": 26, "verdict": 18, "chapter": 15}
"""Column widths of the first page's table, per cent of the text column."""


def glance_html(frame, widths=GLANCE_WIDTHS) -> str:
    """A :func:`gather` table as HTML that fits the text column: fixed column widths, headers over their cells.

    Parameters
    ----------
    frame : pandas.DataFrame
        Output of :func:`gather` (its text already escaped).
    widths : mapping of str to float
        Column name -> width, per cent of the column; every column of ``frame`` needs one.

    Returns
    -------
    str
        A ``<table>`` whose long words wrap rather than widen it.
    """
    missing = [c for c in frame.columns if c not in widths]
    if missing:
        raise ValueError(f"widths: no width for column(s) {missing}")
    cols = "".join(f'<col style="width: {widths[c]:g}%">' for c in frame.columns)
    out = frame.to_html(index=False, escape=False, classes="table", border=0)
    out = out.replace('<tr style="text-align: right;">', '<tr style="text-align: left;">', 1)
    out = out.replace("<table ", '<table style="width: 100%; table-layout: fixed; overflow-wrap: break-word" ', 1)
    return out.replace("<thead>", f"<colgroup>{cols}</colgroup>\n  <thead>", 1)


def glance_summary(frame) -> str:
    """"36 claims from 6 chapters: 25 agree, 8 differ, 3 inconclusive" for a :func:`gather` table."""
    import re

    pages = {page for links in frame["chapter"] for page in re.findall(r'href="([^".#]+)', links)}
    counts = frame["verdict"].value_counts()
    parts = [f"{int(counts.get(word, 0))} {verb}" for word, verb in
             ((AGREES, "agree"), (DIFFERS, "differ"), (INCONCLUSIVE, "inconclusive")) if counts.get(word, 0)]
    return (f"{len(frame)} {'claim' if len(frame) == 1 else 'claims'} from {len(pages)} "
            f"{'chapter' if len(pages) == 1 else 'chapters'}: {', '.join(parts)}")


FIELDS = {"where": "section of the paper", "quote": "the paper's words", "paper": "the paper's value",
          "ours": "the value this book recomputes, with what it measures", "verdict": "verdict of claims.assess",
          "how": "how the book recomputes it", "section": "anchor of the chapter's section that shows it"}
"""The fields of a recorded verdict (:func:`record`, :func:`group`), each a variable of the group."""


def record(claim, value, ours: str, section: str, *, key: str | None = None, how: str | None = None,
           rel_tol: float = 0.1, uncertainty=None) -> dict:
    """One verdict as a chapter computes it, for its results file.

    Parameters
    ----------
    claim : Claim or str
        The claim, or its key in :data:`BY_KEY`.
    value, rel_tol, uncertainty
        As for :func:`assess`, which gives the verdict.
    ours : str
        The recomputed value as the chapter shows it, with its unit or what
        it counts (e.g. "k_b first at all 59 speeds"); not empty.
    section : str
        Anchor of the chapter's section that shows it.
    key : str, optional
        Key of the row (default the claim's; e.g. a claim judged at several speeds).
    how : str, optional
        How the chapter recomputes it (default the claim's ``how``).

    Returns
    -------
    dict
        ``key`` and the :data:`FIELDS`.
    """
    claim = BY_KEY[claim] if isinstance(claim, str) else claim
    return {"key": key or claim.key, "where": claim.where, "quote": claim.quote, "paper": claim.paper,
            "ours": ours, "verdict": assess(claim, value, rel_tol, uncertainty),
            "how": claim.how if how is None else how,
            "section": section}


def group(rows, section: str | None = None):
    """The verdicts of one chapter as a results group (dimension ``claim``).

    Parameters
    ----------
    rows : sequence of dict or pandas.DataFrame
        :func:`record` rows, or the output of :func:`table` (index the key).
    section : str, optional
        Anchor for rows that give none (a :func:`table`).

    Returns
    -------
    xarray.Dataset
        One string variable per field of :data:`FIELDS`.

    Raises
    ------
    ValueError
        If there is no row, a key repeats, a verdict is not one of the three
        words, or a row has no value or section.
    """
    import xarray as xr

    if hasattr(rows, "to_dict"):
        frame = rows.rename(columns={"paper's words": "quote", "how it is recomputed": "how"})
        rows = [{"key": k, **r} for k, r in frame.to_dict("index").items()]
    rows = [{"section": section, **r} if r.get("section") is None else r for r in rows]
    keys = [str(r["key"]) for r in rows]
    if not rows or len(set(keys)) < len(keys):
        raise ValueError(f"rows: expected verdicts with distinct keys; got {keys}")
    for r in rows:
        if r["verdict"] not in (AGREES, DIFFERS, INCONCLUSIVE) or not r["ours"] or not r["section"]:
            raise ValueError(f"claim {r['key']!r}: needs a verdict of {AGREES}/{DIFFERS}/{INCONCLUSIVE}, "
                             f"a value and a section; got {r['verdict']!r}, {r['ours']!r}, {r['section']!r}")
    data = {f: ("claim", np.array([str(r.get(f) or "") for r in rows], dtype=object),
                {"units": "1", "long_name": long}) for f, long in FIELDS.items()}
    coords = {"claim": ("claim", np.array(keys, dtype=object), {"units": "1", "long_name": "claim key"})}
    return xr.Dataset(data, coords=coords)


def gather(groups, titles=None, width: int | None = None):
    """The claims table of the first page: every chapter's verdicts, with a link to its section.

    Rows of the same claim with the same value and verdict in several chapters
    are one row linking each chapter; otherwise each chapter's row is kept.

    Parameters
    ----------
    groups : mapping of str to xarray.Dataset
        Chapter page name (e.g. "model") -> its :func:`group`, in reading order.
    titles : mapping of str to str, optional
        Chapter page name -> the link's text (default the page name).
    width : int, optional
        Longest quote shown, characters (None: the whole quote).

    Returns
    -------
    pandas.DataFrame
        Columns claim, where, paper, "ours (what it measures)", verdict and
        chapter (HTML links); text is HTML-escaped (render with ``escape=False``).
    """
    import html

    import pandas as pd

    def short(text):
        return text if width is None or len(text) <= width else text[:width].rsplit(" ", 1)[0] + " …"

    def escape(text):
        return html.escape(text, quote=False)

    rows: dict = {}
    for page, ds in groups.items():
        link_text = escape((titles or {}).get(page, page))
        for i in range(ds.sizes["claim"]):
            r = {f: str(ds[f].values[i]) for f in FIELDS}
            link = f'<a href="{page}.html#{r["section"]}">{link_text}</a>'
            same = (str(ds.claim.values[i]), r["ours"], r["verdict"])
            if same in rows:
                rows[same]["chapter"] += f", {link}"
                continue
            ours = f"{r['ours']} ({r['how']})" if r["how"] else r["ours"]
            rows[same] = {"claim": escape(short(r["quote"])), "where": escape(r["where"]),
                          "paper": escape(r["paper"]), "ours (what it measures)": escape(ours),
                          "verdict": r["verdict"], "chapter": link}
    return pd.DataFrame(list(rows.values()),
                        columns=["claim", "where", "paper", "ours (what it measures)", "verdict", "chapter"])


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
                     "share of speeds where E rises": float((ms.trend(moving, name) > 0).mean()),
                     "max Δ/Δ_kb (80, 140, 250 km/h)": effect,
                     "max spread / nominal": float(spread.sel(parameter=name).max()),
                     "at (km/h)": float(spread.speed_kmh[at]), "verdict": verdict})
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
