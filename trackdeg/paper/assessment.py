"""The paper's quantitative claims as data, and the one function that decides a verdict.

Each :class:`Claim` records what Sadri & Steenbergen (2018) say, where, the
number or range they give, how the book recomputes it and the test applied
(:data:`CLAIMS`). :func:`assess` is the only place a verdict ("agrees",
"differs", "inconclusive") is decided.

References
----------
Sadri, M. and Steenbergen, M. (2018). Effects of railway track design on the
expected degradation: parametric study on energy dissipation. Journal of Sound
and Vibration 419, 281-301. https://doi.org/10.1016/j.jsv.2017.12.015
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..moving import DEFAULT_NUMERICS
from .words import AGREES, DIFFERS, INCONCLUSIVE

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
