"""Phrases that place the book's numbers against the paper's or against a resonance.

Like :mod:`~trackdeg.paper.words`, each function decides its words from the values alone:
how a resonance speed follows a parameter, whether a value lies near predicted points,
whether the paper's statements are reproduced, where a steep curve could explain a
difference, whether a table's differences are rounding or an offset of one sign.
"""

from __future__ import annotations

import math

import numpy as np

from .words import AGREES, listing, trend_word


def moves_phrase(predicted_kmh, values, heavier: str, what: str = "the knee") -> str:
    """How a predicted resonance speed follows a parameter: "a heavier wheel moves the knee to lower speed".

    Parameters
    ----------
    predicted_kmh : array_like
        Predicted speeds [km/h] (e.g. f_1 l_s) at the parameter's ``values``.
    values : array_like
        The parameter's values, in any order.
    heavier : str
        The subject for a larger value ("a heavier wheel").
    what : str
        What moves.

    Returns
    -------
    str
        "... moves {what} to lower speed" (falling), "to higher speed" (growing), "does not move
        {what}" (the same to 0.1 km/h) or "moves {what} back and forth" (neither).
    """
    order = np.argsort(np.asarray(values, float))
    y = np.round(np.asarray(predicted_kmh, float)[order], 1)
    word = trend_word(y)
    ends = {"falling": f"moves {what} to lower speed", "growing": f"moves {what} to higher speed",
            "constant": f"does not move {what}"}
    return f"{heavier} {ends.get(word, f'moves {what} back and forth')}"


def within(value: float, points, tolerance: float = 0.0) -> bool:
    """Whether ``value`` lies between the smallest and the largest of ``points``, widened by ``tolerance``."""
    p = np.asarray(points, float)
    if not (math.isfinite(value) and p.size and np.all(np.isfinite(p))):
        raise ValueError(f"within needs a finite value and finite points; got {value!r}, {points!r}")
    return bool(p.min() - tolerance <= value <= p.max() + tolerance)


def reproduces_phrase(verdicts: dict) -> str:
    """Which of the paper's statements a configuration reproduces, from their verdicts.

    "reproduces both of the paper's statements", "reproduces the paper's statement that X, not
    the one that Y", "reproduces none of the paper's statements" (any verdict other than
    :data:`AGREES` counts as not reproduced).

    Parameters
    ----------
    verdicts : dict
        The statement in words ("the wheel lowers the first peak") -> its verdict.
    """
    if not verdicts:
        raise ValueError("reproduces_phrase needs at least one verdict")
    yes = [k for k, v in verdicts.items() if v == AGREES]
    no = [k for k in verdicts if k not in yes]
    n = len(verdicts)
    if not no:
        return ("reproduces the paper's statement" if n == 1 else
                f"reproduces {'both' if n == 2 else f'all {n}'} of the paper's statements")
    if not yes:
        return "does not reproduce the paper's statement" if n == 1 else "reproduces none of the paper's statements"
    return (f"reproduces the paper's statement{'s' * (len(yes) > 1)} that {listing(yes, '{}')}, "
            f"not the one{'s' * (len(no) > 1)} that {listing(no, '{}')}")


def steep_phrase(speeds_kmh, changes, differences, shift: float, fmt: str = "{:.0f}") -> str:
    """Where a resonance shift could explain a difference: the speeds where moving the curve changes it more.

    "At 80 and 140 km/h a resonance 3 % higher or lower changes the value by up to 15 and 69 %,
    as much as the difference to the paper or more; at 250 km/h by only 2 %, less than the
    difference", with "at every one" / "at none" of the speeds when all fall on one side.

    Parameters
    ----------
    speeds_kmh : array_like
        The speeds [km/h].
    changes : array_like
        Largest relative change of the value when the curve moves by ``shift`` in speed [1]
        (:func:`trackdeg.paper.measures.shift_change`).
    differences : array_like
        Relative differences to be explained at those speeds [1], any sign.
    shift : float
        The relative shift of the resonance [1].
    """
    v, c, d = (np.atleast_1d(np.asarray(a, float)) for a in (speeds_kmh, changes, differences))
    if not (v.size == c.size == d.size > 0) or not np.all(np.isfinite(np.concatenate([v, c, d]))):
        raise ValueError("steep_phrase needs as many finite changes and differences as speeds")
    steep = c >= np.abs(d)
    head = f"a resonance {100 * shift:.0f} % higher or lower changes the value"

    def part(mask):
        pct = listing(100 * c[mask], fmt)
        return f"{listing(v[mask], fmt)} km/h", f"{pct} %"

    if steep.all():
        at, pct = part(steep)
        return f"At {at} {head} by up to {pct}, as much as the difference to the paper or more"
    if not steep.any():
        at, pct = part(~steep)
        return f"At {at} {head} by only {pct}, less than the difference to the paper"
    (at, pct), (at2, pct2) = part(steep), part(~steep)
    return (f"At {at} {head} by up to {pct}, as much as the difference to the paper or more; "
            f"at {at2} by only {pct2}, less than the difference")


def closest_phrase(value: float, grid, target: float, what: str, fmt: str = "{:.0f}", unit: str = "km/h") -> str:
    """Whether ``value`` is the point of ``grid`` closest to ``target``: "the speed of the study closest to X".

    "the speed of the study closest to {what}" or "not the speed of the study closest to {what}
    (that is 250 km/h)"; ties count as closest.
    """
    g = np.atleast_1d(np.asarray(grid, float))
    if g.size == 0 or not (math.isfinite(value) and math.isfinite(target)):
        raise ValueError(f"closest_phrase needs a grid and finite numbers; got {value!r}, {grid!r}, {target!r}")
    best = g[np.abs(g - target) == np.abs(g - target).min()]
    if np.any(np.isclose(best, value)):
        return f"the speed of the study closest to {what}"
    return f"not the speed of the study closest to {what} (that is {fmt.format(best[0])} {unit})"


def rising_from(values, positions):
    """The first position from which a sequence never falls again to its end (NaN when its last step falls).

    Parameters
    ----------
    values, positions : array_like
        The sequence and its abscissae, in the same (ascending) order.
    """
    y, x = np.asarray(values, float), np.asarray(positions, float)
    if y.size != x.size or y.size < 2 or not np.all(np.isfinite(y)):
        raise ValueError("rising_from needs at least two finite values, one per position")
    falls = np.flatnonzero(np.diff(y) < 0)
    if falls.size and falls[-1] == y.size - 2:
        return float("nan")
    return float(x[falls[-1] + 1]) if falls.size else float(x[0])


def offset_phrase(offsets, beyond, rail_rise: dict, kappa: float, kappa_low: float) -> str:
    """Whether the differences to a printed table are its rounding or an offset of one sign, in words.

    Parameters
    ----------
    offsets : array_like
        (ours − paper) / paper of each entry [%].
    beyond : array_like of bool
        Which entries differ by more than the rounding of their printed digits.
    rail_rise : dict
        Median change of the recomputed values [%] with the shear coefficient at ``kappa_low``
        (key ``"kappa"``) and with the bending stiffness 5 % lower (key ``"EI"``).
    kappa, kappa_low : float
        The track's shear coefficient and the lower one tried [1].

    Returns
    -------
    str
        Counts of the entries below/above and beyond rounding; for an offset of one sign (at
        least 80 % of the entries, most of them beyond rounding) whether a more flexible rail
        section would account for its size (a change of the other sign within a factor 3).
    """
    x, far = np.asarray(offsets, float).ravel(), np.asarray(beyond, bool).ravel()
    n, below, above, n_far = x.size, int((x < 0).sum()), int((x > 0).sum()), int(far.sum())
    counts = (f"Of these {n} entries {below} lie below the paper's and {above} above it, and {n_far} differ by "
              "more than the rounding of the paper's two printed digits (0.005 over the printed value)")
    if n_far <= n / 2:
        return counts + ": rounding accounts for most of the differences."
    if max(below, above) < 0.8 * n:
        return counts + ": the differences are larger than rounding and of both signs."
    median = float(np.median(x))
    fits = [k for k, r in rail_rise.items() if r * median < 0 and 1 / 3 <= abs(r / median) <= 3]
    changes = (f"a shear coefficient of {kappa_low:g} instead of {kappa:g} changes our values by "
               f"{rail_rise['kappa']:+.1f} %, a bending stiffness 5 % lower by {rail_rise['EI']:+.1f} % "
               "(medians over the Table 2 speeds)")
    verdict = ("so a slightly more flexible rail section in the paper's model would account for an offset of "
               "this size; the paper gives too little to prove it" if fits else
               "so neither change of the rail section accounts for it")
    return (f"{counts}: not rounding but an offset of one sign, with a median of {median:+.1f} %. "
            f"For comparison, {changes}, {verdict}.")
