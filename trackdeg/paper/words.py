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
