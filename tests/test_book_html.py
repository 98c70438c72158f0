"""Tests of the built HTML book: offline assets and rendering in Chromium."""

from __future__ import annotations

import functools
import http.server
import os
import re
import signal
import subprocess
import tempfile
import threading
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urljoin, urlparse

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCREENSHOTS = ROOT / "_build" / "screenshots"
EXTERNAL = re.compile(r"^\s*(?:[a-z][a-z0-9+.-]*:)?//", re.I)
ASSET_RELS = {"stylesheet", "preload", "prefetch", "preconnect", "dns-prefetch",
              "modulepreload", "icon", "shortcut", "apple-touch-icon", "manifest"}


class _Tags(HTMLParser):
    """Collect tags with their attributes and inline style text."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.tags: list[tuple[str, dict]] = []
        self.styles: list[str] = []
        self._in_style = False

    def handle_starttag(self, tag, attrs):
        self.tags.append((tag, {k: (v or "") for k, v in attrs}))
        self._in_style = tag == "style"

    def handle_endtag(self, tag):
        if tag == "style":
            self._in_style = False

    def handle_data(self, data):
        if self._in_style:
            self.styles.append(data)


def _parse(text: str) -> _Tags:
    parser = _Tags()
    parser.feed(text)
    return parser


def _external_assets(text: str) -> list[str]:
    """Return external asset references of an HTML document.

    Parameters
    ----------
    text : str
        HTML source.

    Returns
    -------
    list of str
        Offending ``tag attr=value`` descriptions.
    """
    parsed = _parse(text)
    bad = []
    for tag, attrs in parsed.tags:
        refs = []
        if tag in {"script", "img", "iframe", "audio", "video", "source", "embed", "track"}:
            refs += [attrs.get("src", ""), attrs.get("srcset", "")]
        if tag == "link":
            rels = set(attrs.get("rel", "").lower().split())
            if rels & ASSET_RELS or attrs.get("as"):
                refs.append(attrs.get("href", ""))
        if tag == "object":
            refs.append(attrs.get("data", ""))
        refs += re.findall(r"url\(\s*['\"]?([^'\")]+)", attrs.get("style", ""))
        bad += [f"<{tag}> {ref}" for ref in refs if ref and EXTERNAL.match(ref)]
    for css in parsed.styles:
        bad += [f"<style> {ref}" for ref in _css_external(css)]
    return bad


def _css_external(css: str) -> list[str]:
    refs = re.findall(r"url\(\s*['\"]?([^'\")]+)", css)
    refs += re.findall(r"@import\s+['\"]([^'\"]+)", css)
    return [ref for ref in refs if EXTERNAL.match(ref)]


def _toc_pages(driver) -> list[tuple[str, bool]]:
    """Every page of the table of contents (as Sphinx reads it) and whether it is a notebook chapter."""
    from sphinx_external_toc.parsing import parse_toc_yaml

    notebooks = {c.docname for c in driver.read_toc(ROOT / "_toc.yml")}
    return [(doc, doc in notebooks) for doc in parse_toc_yaml(ROOT / "_toc.yml")]


def test_every_toc_page_is_built(html_dir, driver):
    for docname, _ in _toc_pages(driver):
        assert (html_dir / f"{docname}.html").is_file(), docname


def test_no_page_references_external_assets(html_dir):
    pages = sorted(html_dir.rglob("*.html"))
    assert pages
    offenders = {}
    for page in pages:
        bad = _external_assets(page.read_text(encoding="utf-8"))
        if bad:
            offenders[str(page.relative_to(html_dir))] = bad
    assert offenders == {}


def test_no_stylesheet_imports_external_fonts(html_dir):
    offenders = {}
    for css in sorted(html_dir.rglob("*.css")):
        bad = _css_external(css.read_text(encoding="utf-8", errors="replace"))
        if bad:
            offenders[str(css.relative_to(html_dir))] = bad
    assert offenders == {}


def test_no_page_shows_error_output(html_dir, driver):
    for docname, _ in _toc_pages(driver):
        text = (html_dir / f"{docname}.html").read_text(encoding="utf-8")
        assert "Traceback (most recent call last)" not in text, docname
        assert not re.search(r'class="[^"]*\b(?:traceback|output error)\b', text), docname
        assert '"ename"' not in text, docname


def test_no_page_shows_warnings_or_paths_of_the_build_machine(html_dir, driver):
    """Warnings reach the reader as the page's accuracy section, never as stderr with file paths."""
    for docname, _ in _toc_pages(driver):
        text = (html_dir / f"{docname}.html").read_text(encoding="utf-8")
        shown = re.sub(r"<(script|style)\b.*?</\1>", "", text, flags=re.S | re.I)
        assert not re.search(r'class="[^"]*\boutput stderr\b', text), f"{docname}: a cell printed to stderr"
        for path in (str(ROOT), os.path.join(tempfile.gettempdir(), ""), "site-packages", "ipykernel_"):
            assert path not in shown, f"{docname} shows the path {path!r} of the build machine"
        assert not re.search(r"\b\w+Warning: ", _strip_code(text)), f"{docname} shows a raw Python warning"


def test_mathjax_is_served_locally(html_dir):
    text = (html_dir / "book" / "model.html").read_text(encoding="utf-8")
    scripts = [a.get("src", "") for t, a in _parse(text).tags if t == "script"]
    mathjax = [s for s in scripts if "mathjax" in s.lower()]
    assert mathjax, "no MathJax script on the model page"
    for src in mathjax:
        target = (html_dir / "book" / urlparse(src).path).resolve()
        assert target.is_file(), src


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    """Static file handler that records requests instead of logging them."""

    requests: list[tuple[str, int]]

    def log_message(self, format, *args):
        pass

    def log_request(self, code="-", size="-"):
        path = unquote(urlparse(self.path).path)
        try:
            status = int(code)
        except (TypeError, ValueError):
            status = 0
        self.server.requests.append((path, status))


@pytest.fixture(scope="module")
def server(html_dir):
    handler = functools.partial(_QuietHandler, directory=str(html_dir))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    httpd.requests = []
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    try:
        yield httpd
    finally:
        httpd.shutdown()
        httpd.server_close()


def _chromium(chromium: Path, *args: str) -> subprocess.CompletedProcess:
    with tempfile.TemporaryDirectory(prefix="trackdeg-chromium-", ignore_cleanup_errors=True) as profile:
        cmd = [
            str(chromium), "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
            "--no-first-run", "--disable-background-networking", "--disable-component-update",
            "--disable-sync", "--disable-dev-shm-usage", "--hide-scrollbars",
            f"--user-data-dir={profile}", "--virtual-time-budget=10000", *args,
        ]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def _strip_code(dom: str) -> str:
    for tag in ("script", "style", "pre", "code", "textarea", "mjx-assistive-mml"):
        dom = re.sub(rf"<{tag}\b.*?</{tag}>", "", dom, flags=re.S | re.I)
    return dom


@pytest.fixture(scope="module")
def rendered(server, chromium, driver):
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    base = f"http://127.0.0.1:{server.server_address[1]}/"
    pages = {}
    for docname, is_notebook in _toc_pages(driver):
        url = urljoin(base, f"{docname}.html")
        server.requests.clear()
        proc = _chromium(chromium, "--dump-dom", url)
        assert proc.returncode == 0, proc.stderr[-2000:]
        requests = list(server.requests)
        shot = SCREENSHOTS / f"{docname.replace('/', '_')}.png"
        shot.unlink(missing_ok=True)
        shot_proc = _chromium(chromium, f"--screenshot={shot}", "--window-size=1200,1600", url)
        assert shot_proc.returncode == 0, shot_proc.stderr[-2000:]
        pages[docname] = {
            "url": url, "dom": proc.stdout, "requests": requests,
            "notebook": is_notebook, "screenshot": shot,
        }
    return pages


def test_chromium_typesets_math(rendered, html_dir):
    typeset_pages = 0
    for docname, page in rendered.items():
        static = (html_dir / f"{docname}.html").read_text(encoding="utf-8")
        math_nodes = len(re.findall(r'class="[^"]*\bmath\b', static))
        dom = page["dom"]
        containers = dom.count("<mjx-container")
        if math_nodes:
            typeset_pages += 1
            assert containers >= math_nodes, f"{docname}: {containers} of {math_nodes} typeset"
        errors = re.findall(r'<mjx-merror[^>]*data-mjx-error="([^"]*)"', dom) or re.findall(r"<mjx-merror", dom)
        assert not errors, f"{docname}: MathJax could not typeset {len(errors)} formula(s): {errors[:3]}"
        text = _strip_code(dom)
        for raw in ("$$", "\\[", "\\(", "\\begin{"):
            assert raw not in text, f"{docname}: raw math {raw!r} left in the page"
    assert typeset_pages >= 1


def test_chromium_loads_notebook_figures(rendered):
    for docname, page in rendered.items():
        if not page["notebook"]:
            continue
        srcs = re.findall(r"<img\b[^>]*\bsrc=\"([^\"]+)\"", page["dom"])
        srcs = [s for s in srcs if not s.startswith("data:") or len(s) > 100]
        if not srcs and 'class="td-plot"' in page["dom"]:  # the explorer draws inline SVG
            assert "<path" in page["dom"], f"{docname}: the explorer drew nothing"
            continue
        if docname == "book/glossary":  # a page of one table, drawn from the package metadata
            continue
        assert srcs, f"{docname}: no <img> on a notebook chapter"
        loaded = {path for path, code in page["requests"] if code == 200}
        page_url = page["url"]
        fetched = [s for s in srcs if s.startswith("data:")
                   or unquote(urlparse(urljoin(page_url, s)).path) in loaded]
        assert fetched, f"{docname}: no figure was served to the browser ({srcs})"


def test_chromium_requests_only_existing_local_assets(rendered):
    for docname, page in rendered.items():
        missing = [(p, c) for p, c in page["requests"] if c >= 400 and p != "/favicon.ico"]
        assert missing == [], f"{docname}: {missing}"


def test_chromium_page_shows_no_error_output(rendered):
    for docname, page in rendered.items():
        dom = page["dom"]
        assert "Traceback (most recent call last)" not in dom, docname
        assert not re.search(r'class="[^"]*\b(?:traceback|output error)\b', dom), docname
        assert not re.search(r"\bename\b", _strip_code(dom)), docname


def test_screenshots_are_taken(rendered):
    for docname, page in rendered.items():
        shot = page["screenshot"]
        assert shot.is_file() and shot.stat().st_size > 10_000, docname
        assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", docname


class _DevTools:
    """One headless-Chromium page driven over the DevTools protocol (keyboard input, JavaScript)."""

    KEYS = {"ArrowRight": 39, "ArrowLeft": 37}

    def __init__(self, chromium: Path, url: str):
        import asyncio
        import json
        import time
        import urllib.request

        from tornado.websocket import websocket_connect

        self._json, self._time = json, time
        # chromium's helper processes may still write to the profile as it exits
        self.profile = tempfile.TemporaryDirectory(prefix="trackdeg-devtools-", ignore_cleanup_errors=True)
        self.proc = subprocess.Popen(
            [str(chromium), "--headless", "--no-sandbox", "--disable-gpu", "--no-first-run",
             "--disable-background-networking", "--disable-component-update", "--disable-sync",
             "--disable-dev-shm-usage", f"--user-data-dir={self.profile.name}", "--remote-debugging-port=0", url],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
        port_file = Path(self.profile.name) / "DevToolsActivePort"
        deadline = time.monotonic() + 60
        while not (port_file.is_file() and port_file.read_text().strip()) and time.monotonic() < deadline:
            time.sleep(0.1)
        port = port_file.read_text().split()[0]
        pages = []
        while not pages and time.monotonic() < deadline:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list") as reply:
                pages = [t for t in json.load(reply) if t["type"] == "page"]
            time.sleep(0.1)
        self.loop, self.count = asyncio.new_event_loop(), 0

        async def connect():
            return await websocket_connect(pages[0]["webSocketDebuggerUrl"], max_message_size=2**26)

        self.ws = self.loop.run_until_complete(connect())

    def call(self, method: str, **params):
        import asyncio

        self.count += 1
        ident = self.count

        async def exchange():
            await self.ws.write_message(self._json.dumps({"id": ident, "method": method, "params": params}))
            while True:
                message = self._json.loads(await self.ws.read_message())
                if message.get("id") == ident:
                    return message

        message = self.loop.run_until_complete(asyncio.wait_for(exchange(), 60))
        assert "error" not in message, message
        return message["result"]

    def js(self, expression: str):
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True)
        assert "exceptionDetails" not in result, result["exceptionDetails"]
        return result["result"].get("value")

    def wait_for(self, expression: str, seconds: float = 30):
        deadline = self._time.monotonic() + seconds
        while not self.js(expression):
            assert self._time.monotonic() < deadline, f"timed out waiting for {expression}"
            self._time.sleep(0.1)

    def press(self, key: str):
        for kind in ("keyDown", "keyUp"):
            self.call("Input.dispatchKeyEvent", type=kind, key=key, code=key, windowsVirtualKeyCode=self.KEYS[key])

    def close(self):
        self.ws.close()
        os.killpg(self.proc.pid, signal.SIGTERM)  # the browser and its helper processes
        self.proc.wait(30)
        self.loop.close()
        self.profile.cleanup()


def test_explorer_sliders_move_the_figure(server, chromium, html_dir):
    """Moving each slider of the explorer page with the keyboard redraws the curve or the resonance lines."""
    page = html_dir / "book" / "explorer.html"
    assert page.is_file(), "the explorer page was not built"
    static = page.read_text(encoding="utf-8")
    assert "plotly" not in static.lower() and not _external_assets(static)
    server.requests.clear()
    browser = _DevTools(chromium, f"http://127.0.0.1:{server.server_address[1]}/book/explorer.html")
    try:
        browser.wait_for("!!document.querySelector('.td-explorer .td-curve')")
        sliders = browser.js("[...document.querySelectorAll('.td-explorer input[type=range]')].map(i => i.id)")
        assert len(sliders) >= 6, sliders
        for ident in sliders:
            state = ("JSON.stringify([document.querySelector('.td-explorer .td-curve').getAttribute('d'),"
                     "[...document.querySelectorAll('.td-explorer .td-resonance')].map(l => l.getAttribute('x1'))])")
            before, value = browser.js(state), browser.js(f"document.getElementById('{ident}').value")
            at_max = browser.js(f"(e => e.value === e.max)(document.getElementById('{ident}'))")
            browser.js(f"document.getElementById('{ident}').focus()")
            browser.press("ArrowLeft" if at_max else "ArrowRight")
            assert browser.js(f"document.getElementById('{ident}').value") != value, f"{ident} did not move"
            assert browser.js(state) != before, f"moving {ident} did not change the figure"
    finally:
        browser.close()
    missing = [(p, c) for p, c in server.requests if c >= 400 and p != "/favicon.ico"]
    assert missing == []
