"""Numbers and tables as a page shows them: numbers in words a reader takes in, pipe tables, styled sentence tables.

:func:`number` writes a value for a sentence or a cell ("0.012", "1.2 × 10⁻⁵"),
:func:`formatted` a whole DataFrame, :func:`markdown` a pipe table whose ``$...$``
symbols typeset in the book, and :func:`styled` a table of quotes that wraps in
the book's text column.
"""

from __future__ import annotations

import functools

import numpy as np

__all__ = ["SENTENCE_LENGTH", "formatted", "markdown", "number", "sentence_table", "styled", "table_value"]


def table_value(x: float) -> str:
    """A cell of Table 1, the glossary and the factor table: whole from 10^4 on, else 4 significant digits."""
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


def markdown(frame, index: bool = True) -> str:
    """A DataFrame as a pipe table, cells as they are (so ``$...$`` symbols typeset in the book)."""
    cols = ([frame.index.name or ""] if index else []) + [str(c) for c in frame.columns]
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for key, row in frame.iterrows():
        cells = ([str(key)] if index else []) + [str(v) for v in row.values]
        lines.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
    return "\n".join(lines)



SENTENCE_LENGTH = 40
"""Text columns whose longest cell exceeds this many characters are sentences (wrapped, given a width)."""


def styled(frame, sentence_length: int = SENTENCE_LENGTH):
    """A table of sentences as a pandas Styler that reads in a book column.

    Sentence columns (text whose longest cell exceeds ``sentence_length``
    characters) wrap within a bounded width, headers wrap too, and cells are
    padded, top-aligned and ruled, so that a quote never runs into the next
    column and the table fits the text column.

    Parameters
    ----------
    frame : pandas.DataFrame
    sentence_length : int
        Characters above which a text column counts as sentences.

    Returns
    -------
    pandas.io.formats.style.Styler
    """
    import pandas as pd
    from pandas.io.formats.style import Styler

    plain = pd.DataFrame(frame)
    styles = [{"selector": "", "props": "border-collapse: collapse; font-size: 0.85em; margin-bottom: 1em;"},
              {"selector": "th", "props": "white-space: normal; text-align: left; vertical-align: bottom; "
                                          "padding: 0.3em 0.45em; border-bottom: 1px solid #999;"},
              {"selector": "th.row_heading", "props": "vertical-align: top; border-bottom: 1px solid #ddd;"},
              {"selector": "td", "props": "vertical-align: top; padding: 0.3em 0.45em; border-bottom: 1px solid #ddd;"}]
    for i, name in enumerate(plain.columns):
        text = plain[name].astype(str)
        if not pd.api.types.is_numeric_dtype(plain[name]) and text.str.len().max() > sentence_length:
            styles.append({"selector": f"td.col{i}",
                           "props": "white-space: normal; min-width: 10em; max-width: 18em; overflow-wrap: anywhere;"})
    return Styler(plain).set_table_styles(styles)


def sentence_table(frame):
    """``frame`` as a DataFrame whose ``.style`` is :func:`styled` (kept by rename, loc, ...)."""
    return _sentence_table_type()(frame)


@functools.cache
def _sentence_table_type():
    """The DataFrame subclass of :func:`sentence_table` (made on first use: pandas is imported late)."""
    import pandas as pd

    class SentenceTable(pd.DataFrame):
        """A pandas DataFrame of sentences whose ``.style`` wraps them (:func:`styled`)."""

        @property
        def _constructor(self):
            return SentenceTable

        @property
        def style(self):
            return styled(self)

    return SentenceTable
