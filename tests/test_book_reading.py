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
  const out = {equations: [], figures: [], errors: []};
  try {
    const sleep = ms => new Promise(r => setTimeout(r, ms));
    for (let i = 0; i < 100 && !(window.MathJax && MathJax.startup && MathJax.startup.promise); i++) {
      await sleep(100);
    }
    if (window.MathJax && MathJax.startup && MathJax.startup.promise) { await MathJax.startup.promise; }
    else if (document.querySelector('.math')) { out.errors.push('MathJax did not start'); }
    await Promise.all([...document.images].map(i => i.complete ? null :
      new Promise(r => { i.addEventListener('load', r); i.addEventListener('error', r); })));
    const scroller = el => {
      for (let a = el.parentElement; a && a !== document.documentElement; a = a.parentElement) {
        const ox = getComputedStyle(a).overflowX;
        if (ox === 'auto' || ox === 'scroll') return a;
      }
      return null;
    };
    document.querySelectorAll('mjx-container[display="true"], mjx-container[display="block"]').forEach((c, i) => {
      const m = c.querySelector('mjx-math') || c;
      let r = {left: Infinity, right: -Infinity, width: 0};
      m.querySelectorAll('mjx-c').forEach(g => {  // the glyphs: where the ink is
        const b = g.getBoundingClientRect();
        if (b.width > 0) { r.left = Math.min(r.left, b.left); r.right = Math.max(r.right, b.right); }
      });
      if (!isFinite(r.left)) { r = m.getBoundingClientRect(); }
      r.width = r.right - r.left;
      const s = scroller(m);
      const sr = s ? s.getBoundingClientRect() : {left: 0, right: window.innerWidth};
      const reach = s ? sr.left + s.scrollWidth : window.innerWidth;
      out.equations.push({index: i, left: r.left, right: r.right, box_left: sr.left, box_right: sr.right,
                          reach: reach, scrolls: !!s, width: r.width,
                          text: (c.getAttribute('aria-label') || c.textContent || '').slice(0, 60)});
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
    """Display equations with a part a reader cannot reach.

    A part left of the box that scrolls the equation cannot be scrolled into
    view; a part right of it must lie within the box's scroll width; without a
    scrolling box the equation must fit the window.
    """
    bad = []
    for e in equations:
        if e["left"] < e["box_left"] - SLACK_PX or e["right"] > e["reach"] + SLACK_PX:
            bad.append(e)
        elif not e["scrolls"] and (e["left"] < -SLACK_PX or e["right"] > e["box_right"] + SLACK_PX):
            bad.append(e)
    return bad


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
    cut = {"left": -40.0, "right": 600.0, "box_left": 0.0, "box_right": 700.0, "reach": 700.0, "scrolls": True}
    wide = {"left": 10.0, "right": 1400.0, "box_left": 0.0, "box_right": 700.0, "reach": 700.0, "scrolls": False}
    fine = {"left": 10.0, "right": 1400.0, "box_left": 0.0, "box_right": 700.0, "reach": 1410.0, "scrolls": True}
    assert unreachable_equations([cut, wide, fine]) == [cut, wide]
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
            offenders[f"{name} @ {width} px"] = [(e["index"], e["text"][:40]) for e in bad]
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
    ("the project notes expected", "project history"), ("(0 sweeps flagged ( ))", "empty list")])
def test_the_text_scan_finds_each_kind_of_problem(sample, kind):
    assert any(p.startswith(kind) for p in problems(sample))


def test_the_text_scan_passes_clean_prose():
    assert problems("The peak lies at 155 km/h; 80–140 km/h and 0.5–0.7 m; E = 2.1 at 250 km/h.") == []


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
