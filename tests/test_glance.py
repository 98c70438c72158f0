"""The first page's "results at a glance": every chapter's verdicts, each row linking to a section that exists."""

from __future__ import annotations

import re
from html import unescape

from trackdeg.paper import claims

CHAPTERS = ("model", "energy", "stiffness", "parametric", "sensitivity", "notes")
"""The chapters that judge claims of the paper."""


def _glance_rows(html_dir):
    page = (html_dir / "book" / "intro.html").read_text(encoding="utf-8")
    section = page[page.index('id="results-at-a-glance"'):]
    table = section[section.index("<table"):section.index("</table>")]
    return [row for row in re.findall(r"<tr>(.*?)</tr>", table, flags=re.S) if "<td" in row]


def test_the_glance_table_gathers_every_chapter_and_links_existing_sections(html_dir):
    rows = _glance_rows(html_dir)
    links = [link for row in rows for link in re.findall(r'href="([^"]+)"', row)]
    pages = {link.split(".html")[0] for link in links}
    assert pages >= set(CHAPTERS), f"chapters without a row: {set(CHAPTERS) - pages}"
    ids = {}
    broken = []
    for link in links:
        page, anchor = link.split("#")
        if page not in ids:
            ids[page] = set(re.findall(r'id="([^"]+)"', (html_dir / "book" / page).read_text(encoding="utf-8")))
        if anchor not in ids[page]:
            broken.append(link)
    assert not broken, f"links to sections that do not exist: {broken}"
    verdicts = [unescape(re.sub(r"<[^>]+>", "", cells[-2])).strip()
                for cells in (re.findall(r"<td>(.*?)</td>", row, flags=re.S) for row in rows)]
    assert set(verdicts) <= {claims.AGREES, claims.DIFFERS, claims.INCONCLUSIVE} and len(verdicts) == len(rows)
    assert "yes (" not in " ".join(rows)  # a yes always comes with the numbers behind it
