"""The built book as read: equations reachable, figures legible, sentences free of broken values.

Each chapter is opened in headless Chromium at the widths readers use (1280 and
768 px). A small script, added to the page only by this test's server, waits
for MathJax and the figures and measures the page: every typeset display
equation against the box that can scroll it, every figure against the column
and the body text. The static HTML is scanned for raw markup, NaN, empty glued
values, degenerate ranges and references to files readers do not have.
"""

from __future__ import annotations

import functools
import http.server
import json
import re
import subprocess
import tempfile
import threading
from html import unescape
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
WIDTHS = (1280, 768)
SLACK_PX = 1.0

MEASURE_JS = r"""
(async () => {
  const out = {equations: [], figures: [], code: [], tables: [], errors: []};
  try {
    const sleep = ms => new Promise(r => setTimeout(r, ms));
    for (let i = 0; i < 100 && !(window.MathJax && MathJax.startup && MathJax.startup.promise); i++) {
      await sleep(100);
    }
    if (window.MathJax && MathJax.startup && MathJax.startup.promise) { await MathJax.startup.promise; }
    else if (document.querySelector('.math')) { out.errors.push('MathJax did not start'); }
    await Promise.all([...document.images].map(i => i.complete ? null :
      new Promise(r => { i.addEventListener('load', r); i.addEventListener('error', r); })));
    // every box that clips what it holds (overflow not visible), from the innermost out: its padding
    // box, and how far to the right its content reaches when it scrolls (scrolling starts at its
    // left edge: nothing left of that can be scrolled into view)
    const clips = el => {
      const out = [];
      for (let a = el; a && a !== document.documentElement; a = a.parentElement) {
        const ox = getComputedStyle(a).overflowX;
        if (ox === 'visible') continue;
        const left = a.getBoundingClientRect().left + a.clientLeft, scrolls = ox === 'auto' || ox === 'scroll';
        out.push({tag: a.tagName.toLowerCase() + (a.className ? '.' + String(a.className).split(' ')[0] : ''),
                  left: left, right: left + a.clientWidth, scrolls: scrolls,
                  extent: scrolls ? left - a.scrollLeft + a.scrollWidth : left + a.clientWidth});
      }
      return out;
    };
    document.querySelectorAll('mjx-container[display="true"], mjx-container[display="block"]').forEach((c, i) => {
      const m = c.querySelector('mjx-math') || c;
      let r = {left: Infinity, right: -Infinity};
      m.querySelectorAll('mjx-c').forEach(g => {  // the glyphs: where the ink is
        const b = g.getBoundingClientRect();
        if (b.width > 0) { r.left = Math.min(r.left, b.left); r.right = Math.max(r.right, b.right); }
      });
      if (!isFinite(r.left)) { const b = m.getBoundingClientRect(); r = {left: b.left, right: b.right}; }
      out.equations.push({index: i, left: r.left, right: r.right, clips: clips(m.parentElement),
                          viewport: document.documentElement.clientWidth,
                          text: (c.getAttribute('aria-label') || c.textContent || '').slice(0, 60)});
    });
    // code and text outputs: a line longer than its box is cut (or hidden behind a scrollbar)
    document.querySelectorAll('article pre').forEach((pre, i) => {
      if (!pre.clientWidth || !pre.getClientRects().length) return;  // folded away, not shown
      const lines = pre.textContent.split('\n');
      const longest = lines.reduce((a, b) => (b.length > a.length ? b : a), '');
      out.code.push({index: i, scroll: pre.scrollWidth, client: pre.clientWidth, chars: longest.length,
                     line: longest.slice(0, 60)});
    });
    // tables: within the text column, each header aligned as the cells under it
    document.querySelectorAll('article table').forEach((t, i) => {
      const r = t.getBoundingClientRect(), col = (t.closest('section') || t.closest('article')).getBoundingClientRect();
      const rows = [...t.querySelectorAll('tbody tr')], head = t.querySelector('thead tr');
      const misaligned = !head || !rows.length ? [] : [...head.children].filter((h, k) => {
        const cell = rows[0].children[k];
        const side = e => (a => ({start: 'left', end: 'right'})[a] || a)(getComputedStyle(e).textAlign);
        return cell && side(h) !== side(cell);  // (left-to-right text: start is left)
      }).map(h => h.textContent.trim().slice(0, 30));
      out.tables.push({index: i, right: r.right, left: r.left, column_left: col.left, column_right: col.right,
                       misaligned: misaligned, head: head ? head.textContent.trim().slice(0, 40) : ''});
    });
    const p = document.querySelector('article p, main p');
    const body = p ? parseFloat(getComputedStyle(p).fontSize) : 16;
    document.querySelectorAll('.cell_output img').forEach((img, i) => {
      const r = img.getBoundingClientRect();
      const col = (img.closest('.cell_output') || img.parentElement).getBoundingClientRect();
      out.figures.push({index: i, src: img.getAttribute('src').slice(-40), width: r.width,
                        natural: img.naturalWidth, left: r.left, right: r.right,
                        column_left: col.left, column_right: col.right, body_px: body});
    });
  } catch (e) { out.errors.push(String(e)); }
  const pre = document.createElement('pre');
  pre.id = 'trackdeg-measure';
  pre.textContent = JSON.stringify(out);
  document.body.appendChild(pre);
})();
"""


class _MeasuringHandler(http.server.SimpleHTTPRequestHandler):
    """Serve the book; ``?measure`` pages get the measuring script before ``</body>``."""

    def log_message(self, format, *args):
        pass

    def do_GET(self):
        path, _, query = self.path.partition("?")
        if path == "/__measure.js":
            return self._send(MEASURE_JS.encode(), "application/javascript")
        if "measure" in query and path.endswith(".html"):
            file = Path(self.directory) / path.lstrip("/")
            text = file.read_text(encoding="utf-8")
            text = text.replace("</body>", '<script src="/__measure.js"></script></body>')
            return self._send(text.encode(), "text/html; charset=utf-8")
        return super().do_GET()

    def _send(self, data: bytes, kind: str):
        self.send_response(200)
        self.send_header("Content-Type", kind)
        self.send_header("Content-Length", str(len(data)))
        self.end_headers()
        self.wfile.write(data)


def _chapters() -> list[str]:
    import yaml

    toc = yaml.safe_load((ROOT / "_toc.yml").read_text())
    names = [toc["root"]]
    for entry in toc.get("chapters", []):
        names.append(entry["file"])
    return [re.sub(r"\.(ipynb|md)$", "", n) for n in names]


@pytest.fixture(scope="module")
def base_url(html_dir):
    handler = functools.partial(_MeasuringHandler, directory=str(html_dir))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    try:
        yield f"http://127.0.0.1:{httpd.server_address[1]}/"
    finally:
        httpd.shutdown()
        httpd.server_close()


def _measure(chromium: Path, url: str, width: int) -> dict:
    with tempfile.TemporaryDirectory(prefix="trackdeg-reading-", ignore_cleanup_errors=True) as profile:
        cmd = [str(chromium), "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
               "--no-first-run", "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage",
               "--hide-scrollbars", f"--user-data-dir={profile}", f"--window-size={width},2000",
               "--virtual-time-budget=20000", "--dump-dom", url]
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=180)
    assert proc.returncode == 0, proc.stderr[-2000:]
    found = re.search(r'<pre id="trackdeg-measure"[^>]*>(.*?)</pre>', proc.stdout, re.S)
    assert found, f"the measuring script did not report on {url} at {width} px"
    return json.loads(unescape(found.group(1)))


@pytest.fixture(scope="module")
def measured(chromium, base_url):
    return {(name, w): _measure(chromium, f"{base_url}{name}.html?measure", w)
            for name in _chapters() for w in WIDTHS}


def unreachable_equations(equations: list[dict]) -> list[dict]:
    """Display equations with ink a reader cannot reach, each with ``why``.

    The glyphs (``left``..``right``, viewport px) must lie within every box
    that clips them (``clips``, innermost first) and, last, within the
    viewport. Inside a box that scrolls, a glyph may lie right of the box as
    far as its scroll extent, never left of it (scrolling starts at the left
    edge); around it the ink then reaches from where it lies to the box's
    right edge at most.
    """
    bad = []
    for e in equations:
        left, right = e["left"], e["right"]
        viewport = {"tag": "viewport", "left": 0.0, "right": e["viewport"], "extent": e["viewport"], "scrolls": False}
        for box in [*e["clips"], viewport]:
            if left < box["left"] - SLACK_PX or right > box["extent"] + SLACK_PX:
                cut = max(box["left"] - left, right - box["extent"])
                bad.append({**e, "why": f"{cut:.0f} px cut by {box['tag']}"})
                break
            if box["scrolls"]:  # the leftmost ink stays put, the rightmost can be scrolled to its right edge
                right = min(right, box["right"])
    return bad


def cut_code(blocks: list[dict]) -> list[dict]:
    """Shown code or text blocks (``pre``) whose longest line does not fit their box."""
    return [b for b in blocks if b["scroll"] > b["client"] + SLACK_PX]


def small_figures(figures: list[dict], font_pt: float, dpi: float, ratio: float = 0.8) -> list[dict]:
    """Figures wider than their column, or whose text (``font_pt`` at ``dpi``) shows below ``ratio`` x body text."""
    bad = []
    for f in figures:
        if f["natural"] <= 0:
            bad.append({**f, "why": "not loaded"})
            continue
        shown_px = font_pt * dpi / 72 * f["width"] / f["natural"]
        if f["right"] > f["column_right"] + SLACK_PX or f["left"] < f["column_left"] - SLACK_PX:
            bad.append({**f, "why": "wider than the column"})
        elif shown_px < ratio * f["body_px"]:
            bad.append({**f, "why": f"text {shown_px:.1f} px against body {f['body_px']:.1f} px"})
    return bad


def test_the_geometry_checks_can_fail():
    column = {"tag": "div.math", "left": 285.0, "right": 961.0, "extent": 961.0, "scrolls": True}
    # main's build at 1280 px: the equation's own box scrolls but is wider than the column, and the
    # column (a row-reversed flex box) lets it overflow to the left, where no scrollbar reaches
    box = {"tag": "mjx-container", "left": 204.0, "right": 961.0, "extent": 961.0, "scrolls": True}
    cut = {"left": 246.7, "right": 961.0, "clips": [box, column], "viewport": 1265.0}
    # fixed: the box is the column wide and scrolls to the equation's right end
    fits = {"left": 290.0, "right": 1042.0, "viewport": 1265.0,
            "clips": [{**box, "left": 285.0, "extent": 1042.0}, column]}
    hidden = {"left": 290.0, "right": 1042.0, "viewport": 1265.0,
              "clips": [{**column, "scrolls": False}]}  # clipped on the right by a box that does not scroll
    wide = {"left": 10.0, "right": 1400.0, "clips": [], "viewport": 1265.0}  # past the window
    assert [e["why"] for e in unreachable_equations([cut, fits, hidden, wide])] == [
        "38 px cut by div.math", "81 px cut by div.math", "135 px cut by viewport"]
    assert cut_code([{"scroll": 900, "client": 676}, {"scroll": 676, "client": 676}]) == [
        {"scroll": 900, "client": 676}]
    fig = {"natural": 1200, "width": 700, "left": 0, "right": 700, "column_left": 0, "column_right": 700,
           "body_px": 16.0}
    assert small_figures([fig], font_pt=10, dpi=100)  # 10 pt at 100 dpi shrunk to 58 %: too small
    assert not small_figures([{**fig, "natural": 700}], font_pt=12, dpi=100)


def test_every_display_equation_is_reachable(measured):
    offenders = {}
    for (name, width), page in measured.items():
        assert not page["errors"], (name, width, page["errors"])
        bad = unreachable_equations(page["equations"])
        if bad:
            offenders[f"{name} @ {width} px"] = [(e["index"], e["text"][:40], e["why"]) for e in bad]
    assert offenders == {}


def test_tables_fit_the_column_with_headers_over_their_cells(measured):
    offenders = {}
    for (name, width), page in measured.items():
        for t in page["tables"]:
            if t["right"] > t["column_right"] + SLACK_PX or t["left"] < t["column_left"] - SLACK_PX:
                offenders.setdefault(f"{name} @ {width} px", []).append(
                    f"table {t['index']} ({t['head']}) {t['right'] - t['column_right']:.0f} px wider than the column")
            if t["misaligned"]:
                offenders.setdefault(f"{name} @ {width} px", []).append(
                    f"table {t['index']}: headers {t['misaligned']} aligned unlike their cells")
    assert offenders == {}


def test_no_shown_code_line_is_cut(measured):
    """Every line of a shown code cell or text output fits its box at both widths (lines wrap)."""
    offenders = {}
    for (name, width), page in measured.items():
        bad = cut_code(page["code"])
        if bad:
            offenders[f"{name} @ {width} px"] = [(b["chars"], b["line"][:50]) for b in bad]
    assert offenders == {}


def test_figures_fit_the_column_and_their_text_is_legible(measured):
    from trackdeg.paper import figures

    offenders = {}
    for (name, width), page in measured.items():
        if width != WIDTHS[0]:
            continue  # the legibility rule is for the full column; at 768 px they only must fit
        bad = small_figures(page["figures"], figures.STYLE["font.size"], figures.STYLE["figure.dpi"])
        if bad:
            offenders[name] = [(f["src"], f["why"]) for f in bad]
    for (name, width), page in measured.items():
        wide = [f["src"] for f in page["figures"] if f["right"] > f["column_right"] + SLACK_PX]
        if wide:
            offenders.setdefault(f"{name} @ {width} px", []).extend(wide)
    assert offenders == {}


# ---------------------------------------------------------------- the text of the built pages

def _visible_text(html: str) -> str:
    html = re.sub(r"<(script|style|pre|textarea|mjx-assistive-mml)\b.*?</\1>", " ", html, flags=re.S | re.I)
    html = re.sub(r"<code\b.*?</code>", " CODE ", html, flags=re.S | re.I)
    html = re.sub(r'<div class="cell_input.*?</div>\s*</div>', " ", html, flags=re.S)
    html = re.sub(r'<span class="math[^"]*">.*?</span>', " MATH ", html, flags=re.S)
    html = re.sub(r'<div class="math[^"]*">.*?</div>', " MATH ", html, flags=re.S)
    text = re.sub(r"<[^>]+>", " ", html)
    return re.sub(r"\s+", " ", unescape(text))


def problems(text: str) -> list[str]:
    """Broken values and stray markup in a page's visible text."""
    found = []
    patterns = {
        "raw markup": r"\{glue:\w+\}|\{doc\}|\{ref\}|```|:::|\{admonition\}",
        "NaN": r"(?<!returns )\b(?:nan|NaN)\b",
        "degenerate range": r"(?<![\d.])(\d+(?:\.\d+)?)\s*[–-]\s*\1(?![\d.])",
        "empty value": r"\b(?:at|is|of|from|to|by|reaches|and)\s+(?:km/h|MN/m|Hz|%|m²/s)",
        # a tolerance or a change printed with too few digits ("within 0.0 %", "within 0 of"); a signed
        # zero ("+0.00 %") in a column of differences is a change that rounds to zero, and is allowed
        "degenerate value": r"(?<![\d.+−-])0\.0+\s?%|\bwithin\s+0(?:\.0+)?(?![.\d])",
        "empty list": r"\(\s*\)|,\s*,|\bat\s+,",
        "file readers lack": r"NOTES\.md|\.\./shared|table2\.csv|railfe",
        "project history": r"project notes|were raised|outside this project|the defaults were",
    }
    for what, pattern in patterns.items():
        for m in re.finditer(pattern, text):
            found.append(f"{what}: …{text[max(0, m.start() - 50):m.end() + 30]}…")
    return found


@pytest.mark.parametrize("sample,kind", [
    ("peaks at 85–85 km/h", "degenerate range"), ("more except at  km/h, where", "empty value"),
    ("the value nan here", "NaN"), ("see {glue:text}`x`", "raw markup"), ("(see NOTES.md)", "file readers lack"),
    ("the project notes expected", "project history"), ("(0 sweeps flagged ( ))", "empty list"),
    ("the dissipation within 0.0 % of a converged value", "degenerate value"),
    ("a change by 0.00% only", "degenerate value"), ("agrees within 0 of the paper", "degenerate value")])
def test_the_text_scan_finds_each_kind_of_problem(sample, kind):
    assert any(p.startswith(kind) for p in problems(sample))


def test_the_text_scan_passes_clean_prose():
    assert problems("The peak lies at 155 km/h; 80–140 km/h and 0.5–0.7 m; E = 2.1 at 250 km/h.") == []
    assert problems("changes of +0.00 % and −0.0 %; within 0.05 % and within 0.01 (1 %); 10.0 % and 20.0%") == []


def test_built_pages_have_no_broken_values_or_stray_markup(html_dir):
    offenders = {}
    for name in _chapters():
        if name == "book/api":  # docstrings, not results: "NaN" there is a word of the text
            continue
        text = _visible_text((html_dir / f"{name}.html").read_text(encoding="utf-8"))
        found = problems(text)
        if found:
            offenders[name] = found[:10]
    assert offenders == {}


def test_no_visible_code_cell_is_long_and_no_raw_reprs(html_dir):
    lengths, offenders = [], {}
    for name in _chapters():
        html = (html_dir / f"{name}.html").read_text(encoding="utf-8")
        cells = re.split(r'<div class="cell docutils container', html)[1:]
        shown = [c for c in cells if not re.match(r'[^"]*tag_(?:hide-input|hide-cell|remove-input)', c)]
        blocks = [b for c in shown for b in re.findall(r'<div class="cell_input.*?<pre>(.*?)</pre>', c, flags=re.S)[:1]]
        for block in blocks:
            n = len(unescape(re.sub(r"<[^>]+>", "", block)).strip("\n").splitlines())
            lengths.append(n)
            if n > 30:
                offenders.setdefault(name, []).append(f"code cell of {n} lines")
        for block in re.findall(r'<div class="cell_output.*?</div>\s*</div>', html, flags=re.S):
            text = unescape(re.sub(r"<[^>]+>", "", block))
            if re.search(r"\b(?:EnergyBalance|Track|Wheel|Solution|Numerics)\(", text):
                offenders.setdefault(name, []).append("raw repr: " + text.strip()[:60])
    assert offenders == {}
    lengths.sort()
    assert lengths and lengths[len(lengths) // 2] <= 12, f"median visible code cell {lengths[len(lengths) // 2]} lines"
