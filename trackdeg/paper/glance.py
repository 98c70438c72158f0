"""The verdicts each chapter records in its results file, and the first page's table of all of them.

A chapter turns each verdict it glues into a :func:`record` row and stores the
rows as a results group (:func:`group`); the chapter that runs last reads every
chapter's group and builds the first page's "results at a glance" table
(:func:`gather`, :func:`glance_html`, :func:`glance_summary`).
"""

from __future__ import annotations

import numpy as np

from .assessment import BY_KEY, assess
from .words import AGREES, DIFFERS, INCONCLUSIVE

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
