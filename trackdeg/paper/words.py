"""Numbers into the words the chapters glue: trends, shares, ranges, lists, verdict summaries.

Each function decides its word from the values alone, so a sentence built
from it stays true when a chapter is rerun with other parameters.
"""

from __future__ import annotations

import math

import numpy as np

AGREES, DIFFERS, INCONCLUSIVE = "agrees", "differs", "inconclusive"


def trend_word(values, positions=None, fmt: str = "{:g}", unit: str = "", rel: float = 1e-9) -> str:
    """How a sequence changes: "growing", "falling", "constant", "peaks at x", "dips at x" or "varies".

    Parameters
    ----------
    values : array_like
        The sequence, in the order of ``positions``.
    positions : array_like, optional
        Abscissae named in "peaks at"/"dips at" (default the indices).
    fmt, unit : str
        Format of the abscissa and its unit.
    rel : float
        Changes smaller than ``rel`` times the largest abs(value) count as none.
    """
    y = np.asarray(values, float)
    x = np.arange(y.size) if positions is None else np.asarray(positions, float)
    if y.size == 0 or not np.all(np.isfinite(y)):
        raise ValueError("trend_word needs a non-empty finite sequence")
    d = np.diff(y)
    d[np.abs(d) <= rel * max(np.abs(y).max(), 1e-300)] = 0.0
    where = (fmt.format(x[int(np.argmax(y))]) + (f" {unit}" if unit else ""),
             fmt.format(x[int(np.argmin(y))]) + (f" {unit}" if unit else ""))
    if np.all(d == 0):
        return "constant"
    if np.all(d >= 0):
        return "growing"
    if np.all(d <= 0):
        return "falling"
    signs = np.sign(d[d != 0])
    if np.count_nonzero(np.diff(signs)) == 1:
        return f"peaks at {where[0]}" if signs[0] > 0 else f"dips at {where[1]}"
    return "varies"


def trend_verb(word: str) -> str:
    """The verb for a :func:`trend_word`: "grows", "falls", "stays constant", "peaks at x", "varies"."""
    verbs = {"growing": "grows", "falling": "falls", "constant": "stays constant"}
    return verbs.get(word, word)


def share_phrase(share: float, of: str = "the speeds", fmt: str = "{:.0f}") -> str:
    """"at every one of the speeds", "at none of the speeds" or "at 93 % of the speeds" from a share in [0, 1]."""
    if not 0.0 <= share <= 1.0:
        raise ValueError(f"share_phrase needs a share in [0, 1]; got {share!r}")
    percent = fmt.format(100 * share)
    if share == 1.0:
        return f"at every one of {of}"
    if share == 0.0:
        return f"at none of {of}"
    if percent in (fmt.format(100), fmt.format(0)):  # rounds to an end but is not one
        percent = f"{'nearly 100' if share > 0.5 else 'under 1'}"
    return f"at {percent} % of {of}"


def relation(value: float, limit: float, below: str = "below", above: str = "above",
             equal: str = "equal to") -> str:
    """``below`` when ``value < limit``, ``above`` when ``value > limit``, else ``equal``; ValueError on NaN."""
    if not (math.isfinite(value) and math.isfinite(limit)):
        raise ValueError(f"relation needs finite numbers; got {value!r}, {limit!r}")
    return below if value < limit else (above if value > limit else equal)


def share_word(mask) -> str:
    """"always", "never" or "not always" for a boolean array (e.g. over speeds)."""
    m = np.asarray(mask, bool).ravel()
    if m.size == 0:
        raise ValueError("share_word needs at least one value")
    return "always" if m.all() else ("never" if not m.any() else "not always")


def span(low: float, high: float, fmt: str = "{:.0f}", sep: str = "–") -> str:
    """"low–high", or one number when both ends print the same."""
    if not (math.isfinite(low) and math.isfinite(high)):
        raise ValueError(f"span needs finite ends; got {low!r}, {high!r}")
    a, b = fmt.format(low), fmt.format(high)
    return a if a == b else f"{a}{sep}{b}"


def listing(values, fmt: str = "{:g}", empty: str = "none") -> str:
    """"80, 85 and 90" from values, or ``empty`` when there are none."""
    values = list(values) if isinstance(values, (list, tuple)) else np.atleast_1d(np.asarray(values)).tolist()
    items = [fmt.format(v) for v in values]
    if not items:
        return empty
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


def except_phrase(speeds_kmh, everywhere: str = "at every speed of the grid") -> str:
    """"except at 150 and 155 km/h", or ``everywhere`` when there is no exception."""
    s = np.atleast_1d(np.asarray(speeds_kmh, float))
    return everywhere if s.size == 0 else f"except at {listing(s)} km/h"


def bands_phrase(bands, fmt: str = "{:.0f}", unit: str = "km/h", none: str = "no speed") -> str:
    """"70–80 and 140–175 km/h" from (first, last) pairs, or ``none`` when there are no bands.

    Parameters
    ----------
    bands : sequence of (float, float)
        Bands, e.g. from :func:`trackdeg.paper.measures.speed_bands` [km/h].
    fmt, unit : str
        Format of a speed and the unit written once after the list.
    none : str
        The words when ``bands`` is empty.
    """
    if len(bands) == 0:
        return none
    return f"{listing([span(lo, hi, fmt) for lo, hi in bands], '{}')} {unit}".rstrip()


def except_bands(bands, everywhere: str = "at every speed of the grid", **fmt) -> str:
    """"except at 150–170 km/h", or ``everywhere`` when there are no bands (see :func:`bands_phrase`)."""
    return everywhere if len(bands) == 0 else f"except at {bands_phrase(bands, **fmt)}"


def near(band, points, tolerance: float) -> list[float]:
    """The ``points`` inside ``band`` = (first, last), widened by ``tolerance`` on each side."""
    lo, hi = band
    return [float(p) for p in np.atleast_1d(np.asarray(points, float)) if lo - tolerance <= p <= hi + tolerance]


def peaks_note(bands, peaks_kmh, tolerance_kmh: float, peaks_of: str) -> str:
    """Whether each band holds one of the peaks, as a clause to append to a sentence naming the bands.

    ", around a resonance peak of X (155.0 km/h)" (one band), ", each band around a resonance
    peak of X (77.5 and 155.0 km/h)", "; of these only the band at 145–170 km/h lies around ...",
    "; no band lies near a resonance peak of X" or "; it does not lie near ..."; empty without bands.

    Parameters
    ----------
    bands : sequence of (float, float)
        Speed bands [km/h] (:func:`trackdeg.paper.measures.speed_bands`).
    peaks_kmh : array_like
        Speeds of the resonance peaks [km/h].
    tolerance_kmh : float
        A peak counts as in a band when within this distance of it [km/h] (the grid's step:
        the bands are sampled on a grid, the peaks refined between its points).
    peaks_of : str
        What the peaks belong to, in the words of the page.
    """
    if len(bands) == 0:
        return ""
    held = [near(b, peaks_kmh, tolerance_kmh) for b in bands]
    with_peak = [b for b, h in zip(bands, held) if h]
    peaks = sorted({p for h in held for p in h})
    named = f"{peaks_of} ({listing(peaks, '{:.1f}')} km/h)" if peaks else peaks_of
    if len(with_peak) == len(bands):
        return f", {'each band ' if len(bands) > 1 else ''}around a resonance peak of {named}"
    if with_peak:
        one = len(with_peak) == 1
        return (f"; of these only the band{'' if one else 's'} at {bands_phrase(with_peak)} "
                f"lie{'s' if one else ''} around a resonance peak of {named}")
    return f"; {'no band lies' if len(bands) > 1 else 'it does not lie'} near a resonance peak of {peaks_of}"


def stiffening_phrase(bands, peaks_kmh, tolerance_kmh: float, peaks_of: str = "the resonance study") -> str:
    """Where stiffening the subgrade raises the dissipation, and whether those bands hold resonance peaks.

    A clause to follow "On the grid ... and": "at every speed a stiffer subgrade dissipates
    less, over the whole range of stiffnesses", or "a stiffer subgrade dissipates
    more over part of the range at 75–80 and 145–170 km/h" followed by :func:`peaks_note`.

    Parameters
    ----------
    bands : sequence of (float, float)
        Speeds [km/h] where a stiffer subgrade dissipates more somewhere in the range of
        stiffnesses (:func:`trackdeg.paper.measures.speed_bands` of
        :func:`trackdeg.paper.measures.stiffening_penalised`).
    peaks_kmh, tolerance_kmh, peaks_of
        As in :func:`peaks_note`.
    """
    if len(bands) == 0:
        return "at every speed a stiffer subgrade dissipates less, over the whole range of stiffnesses"
    return (f"a stiffer subgrade dissipates more over part of the range at {bands_phrase(bands)}"
            + peaks_note(bands, peaks_kmh, tolerance_kmh, peaks_of))


def peaks_sentence(peaks_kmh, heights, grid_peaks_kmh, fmt: str = "{:.1f}") -> str:
    """The two highest peaks of a finely sampled curve in words, beside those of the coarse sweep grid.

    "The computed curve peaks at 155.3 km/h and 77.6 km/h (the parabola-refined maxima of the sweep
    grid give 157.4 and 80.5 km/h); the main peak is 8 times higher than the second one", or with
    one peak "The computed curve has one peak in this window, at 107.3 km/h (...)".

    Parameters
    ----------
    peaks_kmh, heights : array_like
        Speeds [km/h] and heights of the fine curve's peaks, highest first
        (:func:`trackdeg.paper.measures.peak_speeds`).
    grid_peaks_kmh : array_like
        Speeds of the coarse curve's peaks [km/h], highest first.
    fmt : str
        Format of a speed.
    """
    fine, grid = list(np.asarray(peaks_kmh, float)[:2]), list(np.asarray(grid_peaks_kmh, float)[:2])
    if not fine:
        return "The computed curve has no peak in this window"
    on_grid = (f"the parabola-refined maxima of the sweep grid give {listing(grid, fmt)} km/h" if len(grid) > 1
               else f"the sweep grid has one, at {fmt.format(grid[0])} km/h" if grid else "the sweep grid has none")
    if len(fine) == 1:
        return f"The computed curve has one peak in this window, at {fmt.format(fine[0])} km/h ({on_grid})"
    return (f"The computed curve peaks at {fmt.format(fine[0])} km/h and {fmt.format(fine[1])} km/h ({on_grid}); "
            f"the main peak is {heights[0] / heights[1]:.0f} times higher than the second one")


def in_bands_phrase(main_kmh: float, second_kmh: float, main_band, second_band) -> str:
    """Whether the main and the second peak lie in the speed bands their harmonics predict.

    "Both lie inside the bands spanned by the midspan and above-sleeper predictions, as expected
    ...", "The main peak lies inside ..., the second peak outside its band", "Neither peak lies
    inside ..."; with no second peak (NaN) only the main one is judged.

    Parameters
    ----------
    main_kmh, second_kmh : float
        Speeds of the peaks [km/h]; ``second_kmh`` NaN when there is none.
    main_band, second_band : (float, float)
        (low, high) predicted speeds [km/h] of the harmonics m = 1 and m = 2.
    """
    where = "the band spanned by the midspan and above-sleeper predictions of its harmonic"
    main = main_band[0] <= main_kmh <= main_band[1]
    if not math.isfinite(second_kmh):
        return f"The main peak lies {'inside' if main else 'outside'} {where}"
    second = second_band[0] <= second_kmh <= second_band[1]
    if main and second:
        return ("Both lie inside the bands spanned by the midspan and above-sleeper predictions, as expected "
                "for a wheel that sees the support stiffness vary along the bay")
    if main or second:
        return (f"The {'main' if main else 'second'} peak lies inside {where}, the "
                f"{'second' if main else 'main'} peak outside its band")
    return f"Neither peak lies inside {where}"


def negligible_phrase(relative: dict, threshold: float) -> str:
    """Which of some parameters are negligible: each one's largest relative effect against ``threshold``.

    "The unsprung mass, the sleeper mass and the pad damping are negligible", "Of the unsprung
    mass, the sleeper mass and the pad damping only the sleeper mass is negligible" or "None of
    ... is negligible".

    Parameters
    ----------
    relative : dict
        Name in words -> largest effect relative to the reference [1].
    threshold : float
        Largest relative effect of a negligible parameter [1].
    """
    names = list(relative)
    small = [n for n in names if relative[n] < threshold]
    everyone = listing(names, "{}")
    if len(small) == len(names):
        return f"{everyone[0].upper()}{everyone[1:]} {'are' if len(names) > 1 else 'is'} negligible"
    if small:
        return f"Of {everyone} only {listing(small, '{}')} {'is' if len(small) == 1 else 'are'} negligible"
    return f"None of {everyone} is negligible"


def summary(verdicts) -> str:
    """"all 20 agree" or "17 of 20 agree; rows 3, 5 and 9 differ" from a verdict column."""
    import pandas as pd

    v = pd.Series(list(verdicts))
    n, agree = len(v), int((v == AGREES).sum())
    if agree == n:
        return f"all {n} agree"
    parts = [f"{agree} of {n} agree"]
    for word in (DIFFERS, INCONCLUSIVE):
        rows = np.flatnonzero(v.values == word) + 1
        if rows.size:
            parts.append(f"{'row' if rows.size == 1 else 'rows'} {listing(rows, '{:.0f}')}: {word}")
    return "; ".join(parts)


def signed_span(low: float, high: float, fmt: str = "{:.0f}", unit: str = "%") -> str:
    """A range of signed differences in words: "9–14 % below", "2 % above", "between 4.8 % below and 3.6 % above"."""
    if high < 0:
        return f"{span(-high, -low, fmt)} {unit} below".replace("  ", " ")
    if low > 0:
        return f"{span(low, high, fmt)} {unit} above".replace("  ", " ")
    return f"between {fmt.format(-low)} {unit} below and {fmt.format(high)} {unit} above".replace("  ", " ")


def runs(values, fmt: str = "{:g}", unit: str = "km/h", empty: str = "none", step: float | None = None) -> str:
    """"80–95 and 245–300 km/h": sorted grid values joined into runs of neighbours.

    Neighbours are values at most 1.01 times the grid's step apart: ``step``, or by
    default the smallest spacing of ``values`` (give ``step`` when the values are a
    subset of a grid, else two values two steps apart read as neighbours); a run of
    one value prints as that value.
    """
    x = np.unique(np.asarray(values, float))
    if x.size == 0:
        return empty
    if step is None:
        step = np.diff(x).min() if x.size > 1 else 0.0
    breaks = np.flatnonzero(np.diff(x) > 1.01 * step) + 1 if x.size > 1 else []
    parts = [span(r[0], r[-1], fmt) for r in np.split(x, breaks)]
    return f"{listing(parts, fmt='{}')} {unit}".strip()


def exceedance(speeds_by_name: dict, labels: dict, what: str = "that of") -> str:
    """"smaller than that of A and B at every speed, and larger than that of C at 250–300 km/h".

    Parameters
    ----------
    speeds_by_name : dict
        Name -> speeds [km/h] at which the quantity exceeds that name's (empty: never),
        e.g. from :func:`trackdeg.paper.measures.speeds_exceeding`.
    labels : dict
        Name -> the words for it.
    what : str
        The words before each name.
    """
    never = [labels[k] for k, s in speeds_by_name.items() if np.size(s) == 0]
    some = [f"{what} {labels[k]} at {runs(s)}" for k, s in speeds_by_name.items() if np.size(s)]
    parts = []
    if never:
        parts.append(f"smaller than {what} {listing(never, fmt='{}')} at every speed")
    if some:
        parts.append(f"larger than {'; '.join(some)}")
    return ", and ".join(parts)
