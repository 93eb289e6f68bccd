"""The built book in a real browser: every chapter page renders, and every plotly figure draws, offline.

The test serves ``_build/html`` on 127.0.0.1 (http.server in a thread), opens each page of
``_toc.yml`` in headless Chromium (Debian's ``chromium``) with every other host unresolvable,
and reads the DOM after the scripts ran (``--dump-dom``). A page passes when it has its title,
shows no Python traceback, and each ``plotly-graph-div`` holds an ``svg.main-svg`` (plotly drew
it). The raw HTML must not load plotly from a CDN. Where the build serves MathJax locally
(``book/_ext/offline_assets.py``), the formulas must be typeset too.

- If ``_build/html`` is missing or older than the chapters, the book is built first
  (``jupyter-book build .``), once per session.
- Without Chromium the test is skipped, unless ``REQUIRE_BROWSER=1`` (CI), where it fails.
- On failure a screenshot and the DOM are saved under ``$BROWSER_ARTIFACTS`` (default
  ``<tmp>/embodied-topology-browser``) and the message gives their paths.

A second browser test (``test_no_output_or_table_overflows``, see its docstring) lays
each page out at 1280 px with Selenium driving Debian's ``chromedriver`` (package
``chromium-driver``) and fails on every output block or table that scrolls sideways.
"""
from __future__ import annotations

import ast
import functools
import http.server
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
import threading
from html.parser import HTMLParser
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
ARTIFACTS = Path(os.environ.get("BROWSER_ARTIFACTS", Path(tempfile.gettempdir()) / "embodied-topology-browser"))
BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
DRIVERS = ("chromedriver",)  # Debian: package chromium-driver, /usr/bin/chromedriver
CDN = re.compile(r"""https?://[^"'\s>]*plotly""", re.IGNORECASE)
VOID = {"area", "base", "br", "col", "embed", "hr", "img", "input", "link", "meta", "source", "track", "wbr"}


def toc_pages() -> list[str]:
    """Every page of ``_toc.yml`` (root, chapters, parts, sections), as 'book/name' without suffix."""
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text(encoding="utf-8"))
    pages = [toc["root"]]

    def walk(entries):
        for entry in entries or []:
            if "file" in entry:
                pages.append(entry["file"])
            walk(entry.get("sections"))
            walk(entry.get("chapters"))

    walk(toc.get("chapters"))
    for part in toc.get("parts") or []:
        walk(part.get("chapters"))
    return [str(Path(p).with_suffix("")) for p in pages]


PAGES = toc_pages()


def source_of(page: str) -> Path:
    for suffix in (".ipynb", ".md"):
        if (ROOT / (page + suffix)).is_file():
            return ROOT / (page + suffix)
    raise FileNotFoundError(f"no source for {page} in _toc.yml")


def find_browser() -> str | None:
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    return None


@pytest.fixture(scope="session")
def browser() -> str:
    path = find_browser()
    if path is None:
        if os.environ.get("REQUIRE_BROWSER") == "1":
            pytest.fail("REQUIRE_BROWSER=1 but no Chromium found: apt-get install -y chromium")
        pytest.skip("no Chromium on this machine (apt-get install -y chromium); set REQUIRE_BROWSER=1 to fail instead")
    return path


@pytest.fixture(scope="session")
def built_book() -> Path:
    """``_build/html``, built first if it is missing or older than the chapters (once per session)."""
    sources = [source_of(p) for p in PAGES] + [ROOT / "_config.yml", ROOT / "_toc.yml"]
    outputs = [HTML / (p + ".html") for p in PAGES]
    newest_source = max(s.stat().st_mtime for s in sources)
    if not all(o.is_file() for o in outputs) or min(o.stat().st_mtime for o in outputs) < newest_source:
        exe = Path(sys.executable).with_name("jupyter-book")
        cmd = [str(exe) if exe.is_file() else "jupyter-book", "build", "."]
        done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=1800)
        if done.returncode != 0:
            pytest.fail(f"`jupyter-book build .` failed ({done.returncode}):\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}")
    return HTML


@pytest.fixture(scope="session")
def server(built_book):
    handler = functools.partial(_QuietHandler, directory=str(built_book))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=httpd.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{httpd.server_address[1]}"
    httpd.shutdown()
    httpd.server_close()


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


def chromium(browser: str, url: str, *args: str, timeout: int = 120) -> subprocess.CompletedProcess:
    with tempfile.TemporaryDirectory(prefix="chromium-") as profile:
        cmd = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
               "--disable-component-update", "--disable-sync", "--no-first-run", f"--user-data-dir={profile}",
               # offline: every host but the local server is unresolvable
               "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
               "--virtual-time-budget=15000", *args, url]
        return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)


class _PlotlyDivs(HTMLParser):
    """Finds each ``div.plotly-graph-div`` and whether an ``svg.main-svg`` lies inside it."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.stack: list[str] = []
        self.open: list[tuple[int, dict]] = []  # (stack depth, record) of plotly divs being read
        self.figures: list[dict] = []
        self.title = ""
        self._in_title = False
        self._in_script = False
        self.h1 = 0

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        classes = (a.get("class") or "").split()
        if tag == "svg" and "main-svg" in classes:
            for _, record in self.open:
                record["drawn"] = True
        if tag == "title":
            self._in_title = True
        if tag == "script":
            self._in_script = True
        if tag == "h1":
            self.h1 += 1
        if tag in VOID:
            return
        self.stack.append(tag)
        if tag == "div" and "plotly-graph-div" in classes:
            record = {"id": a.get("id", "?"), "drawn": False, "text": ""}
            self.figures.append(record)
            self.open.append((len(self.stack), record))

    def handle_startendtag(self, tag, attrs):
        a = dict(attrs)
        if tag == "svg" and "main-svg" in (a.get("class") or "").split():
            for _, record in self.open:
                record["drawn"] = True

    def handle_endtag(self, tag):
        if tag == "title":
            self._in_title = False
        if tag == "script":
            self._in_script = False
        if tag in VOID or tag not in self.stack:
            return
        while self.stack:
            top = self.stack.pop()
            self.open = [(d, r) for d, r in self.open if d <= len(self.stack)]
            if top == tag:
                break

    def handle_data(self, data):
        if self._in_title:
            self.title += data
        if not self._in_script:
            for _, record in self.open:
                record["text"] += data


def _artifacts(browser: str, url: str, page: str, dom: str) -> str:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    stem = page.replace("/", "_")
    shot = ARTIFACTS / f"{stem}.png"
    (ARTIFACTS / f"{stem}.dom.html").write_text(dom, encoding="utf-8")
    chromium(browser, url, f"--screenshot={shot}", "--window-size=1280,5000")
    return f"screenshot: {shot} (exists: {shot.is_file()}), DOM: {ARTIFACTS / (stem + '.dom.html')}"


@pytest.mark.slow
@pytest.mark.parametrize("page", PAGES)
def test_page_renders_and_plotly_draws(page, browser, server, built_book):
    html_file = built_book / (page + ".html")
    raw = html_file.read_text(encoding="utf-8")
    assert not CDN.search(raw), f"{html_file} loads plotly from the internet: {CDN.search(raw).group(0)}"
    if "plotly-graph-div" in raw:
        assert re.search(r'<script src="[^"]*_static/plotly\.min\.js', raw), f"{html_file} has a plotly figure but no _static/plotly.min.js"
        assert (built_book / "_static" / "plotly.min.js").is_file(), "the build did not copy plotly.min.js into _static/"

    url = f"{server}/{page}.html"
    done = chromium(browser, url, "--dump-dom")
    dom = done.stdout
    parser = _PlotlyDivs()
    parser.feed(dom)
    problems = []
    if done.returncode != 0 or not dom.strip():
        problems.append(f"chromium exited {done.returncode} with no DOM: {done.stderr[-500:]}")
    if not parser.title.strip() or parser.h1 == 0:
        problems.append(f"no title or heading (title {parser.title.strip()!r}, {parser.h1} h1)")
    if "Traceback (most recent call last)" in dom or re.search(r'class="[^"]*\btraceback\b', dom):
        problems.append("a Python traceback is on the page")
    failed = [f["id"] for f in parser.figures if "did not load" in f["text"]]
    if failed:
        problems.append(f"plotly figures say plotly.js did not load: {failed}")
    if re.search(r'<script[^>]*src="[^"]*_static/mathjax/tex-svg\.js', raw) and 'class="math' in raw:
        if "mjx-container" not in dom:
            problems.append("the page has formulas but MathJax (served locally) typeset none")
    expected = raw.count('class="plotly-graph-div"')
    if len(parser.figures) != expected:
        problems.append(f"{expected} plotly figures in the HTML but {len(parser.figures)} in the DOM")
    undrawn = [f["id"] for f in parser.figures if not f["drawn"]]
    if undrawn:
        problems.append(f"plotly figures not drawn (no svg.main-svg): {undrawn}")
    if problems:
        pytest.fail(f"{url}: " + "; ".join(problems) + "\n" + _artifacts(browser, url, page, dom))


def test_every_chapter_is_in_the_toc():
    """The browser test covers the pages of _toc.yml; every notebook in book/ should be one of them."""
    notebooks = {str(p.relative_to(ROOT).with_suffix("")) for p in (ROOT / "book").glob("*.ipynb")}
    missing = sorted(notebooks - set(PAGES))
    assert not missing, f"notebooks not in _toc.yml (the book would leave them out): {missing}"


@pytest.mark.slow
def test_download_button_offers_executed_notebooks(built_book):
    """The committed chapters keep only their checked outputs; the book offers the executed ones."""
    import json

    nb = json.loads((built_book / "_sources" / "book" / "rooms.ipynb").read_text())
    kinds = {k for cell in nb["cells"] if cell["cell_type"] == "code" for out in cell.get("outputs", [])
             for k in out.get("data", {})}
    assert "image/png" in kinds, "the downloadable notebook should hold its figures"


# ---------------------------------------------------------------------------------------------
# Layout at 1280 px: no output block and no table scrolls sideways.

WIDTH = 1280  # CSS px: a laptop screen; sphinx-book-theme then shows both sidebars
#: What is measured. myst-nb 1.x writes a code cell as ``div.cell > div.cell_input`` (the
#: source) and ``div.cell_output`` holding one ``div.output`` per output (``div.output.stream``
#: or ``div.output.text_plain`` > ``div.highlight`` > ``pre`` for text, ``div.output.text_html``
#: for HTML such as a DataFrame). pydata-sphinx-theme wraps prose tables in
#: ``div.pst-scrollable-table-container``; ``.table-wrapper`` and ``.output_area`` are other
#: themes' and nbconvert's names for the same things, kept so that a theme change cannot
#: silently empty the check. Only the article is searched, not the theme's sidebars.
OVERFLOW_SELECTORS = (
    "div.cell_output",
    "div.cell_output div.output",
    "div.cell_output div.highlight",
    "div.cell_output pre",
    "div.cell_output .output_area",
    "table",
    ".pst-scrollable-table-container",
    ".table-wrapper",
)
#: Not measured: code *input* (a cell's source may be wide; it is code, read as code, and the
#: chapters' style sets its own line length), and plotly figures. A plotly div is drawn by
#: plotly.js with ``responsive: True`` (``src.figures.interactive.CONFIG``): it resizes to its container,
#: and its inner layers (modebar, hover labels, absolutely placed SVGs) make scrollWidth
#: meaningless. The output block *around* a figure is still measured, so a figure wider than
#: the column is still caught there.
OVERFLOW_EXCLUDE = (".cell_input", ".plotly-graph-div")

_OVERFLOW_JS = r"""
const [selectors, excluded] = arguments;
const root = document.querySelector('article') || document.querySelector('main') || document.body;
const cells = Array.from(root.querySelectorAll('div.cell'));
function short(el) {  // tag and the classes that say what it is: 'div.output.stream', 'pre'
  let s = el.tagName.toLowerCase();
  for (const c of el.classList) {
    if (!['docutils', 'container', 'notranslate'].includes(c) && !c.startsWith('highlight-')) s += '.' + c;
  }
  return s;
}
function path(el) {  // inside an output: from the output block down, e.g. 'div.output.stream > pre'
  const block = el.closest('div.cell_output');
  if (!block || block === el) return short(el);
  const parts = [];
  for (let e = el; e && e !== block; e = e.parentElement) {
    if (e === el || !e.matches('div.highlight')) parts.unshift(short(e));
  }
  return parts.join(' > ');
}
const found = [];
for (const el of root.querySelectorAll(selectors.join(', '))) {
  if (excluded.some(x => el.closest(x))) continue;
  if (el.scrollWidth <= el.clientWidth + 1) continue;
  const cell = el.closest('div.cell');
  const section = el.closest('section[id]');
  const heading = section && section.querySelector('h1, h2, h3, h4');
  const text = el.innerText || el.textContent || '';  // innerText: table cells apart, lines kept
  found.push({
    selector: path(el),
    cell: cell ? cells.indexOf(cell) + 1 : null,
    section: heading ? heading.textContent.replace(/[#¶]\s*$/, '').trim() : (section ? section.id : ''),
    scrollWidth: el.scrollWidth,
    clientWidth: el.clientWidth,
    longest: Math.max(0, ...text.split('\n').map(l => l.length)),
    text: text,
    top: Math.round(el.getBoundingClientRect().top + window.scrollY),
  });
  el.style.boxShadow = 'inset 0 0 0 3px red';  // marks it in the screenshot (an outline would be clipped)
}
return {width: window.innerWidth, measured: root.querySelectorAll(selectors.join(', ')).length, found: found};
"""

#: Waits until web fonts are in and MathJax (when the page loads it) has typeset: both change widths.
_SETTLE_JS = r"""
const done = arguments[arguments.length - 1];
const waits = [document.fonts ? document.fonts.ready : Promise.resolve()];
if (window.MathJax && MathJax.startup && MathJax.startup.promise) waits.push(MathJax.startup.promise);
Promise.all(waits).then(() => requestAnimationFrame(() => done(true)), () => done(false));
"""


def _one_line(text: str, limit: int = 80) -> str:
    text = " ".join(text.split())
    return text if len(text) <= limit else text[: limit - 3] + "..."


def overflow_message(page: str, url: str, found: list[dict], width: int = WIDTH) -> str:
    """The failure message for one page: one line per overflowing element, so an author can find it.

    ``found`` is what ``_OVERFLOW_JS`` returns: per element ``selector`` (tag and classes, from
    the output block down, e.g. ``div.output.stream > pre``), ``cell`` (1-based number of the
    code cell among those shown on the page: cells tagged ``remove-cell`` do not count; None
    outside cells), ``section`` (the heading above it), ``scrollWidth``, ``clientWidth``,
    ``longest`` (characters in its longest line) and ``text``. For text blocks (``pre``) the
    message estimates how many characters fit.
    """
    if not found:
        return ""
    lines = [f"{page}: {len(found)} output block(s)/table(s) scroll sideways at {width} px ({url})"]
    for item in found:
        where = []
        if item.get("section"):
            where.append(f"section {item['section']!r}")
        if item.get("cell"):
            where.append(f"code cell {item['cell']} of the page")
        sw, cw = item["scrollWidth"], item["clientWidth"]
        line = f"  - {', '.join(where) or 'page'}: {item['selector']}: scrollWidth {sw} > clientWidth {cw}"
        longest = item.get("longest") or 0
        if longest and sw > 0 and item["selector"].endswith("pre"):
            line += f" (longest line {longest} chars, about {longest * cw // sw} fit)"
        lines.append(line + f": {_one_line(item.get('text', ''))!r}")
    return "\n".join(lines)


def find_driver() -> str | None:
    for name in DRIVERS:
        path = shutil.which(name)
        if path:
            return path
    return "/usr/bin/chromedriver" if Path("/usr/bin/chromedriver").is_file() else None


def _missing(what: str) -> None:
    if os.environ.get("REQUIRE_BROWSER") == "1":
        pytest.fail(f"REQUIRE_BROWSER=1 but {what}")
    pytest.skip(f"{what}; set REQUIRE_BROWSER=1 to fail instead")


@pytest.fixture(scope="session")
def webdriver_chromium(browser):
    """One headless Chromium driven by Selenium 4 through Debian's chromedriver, offline.

    The driver's path is given to ``Service``, so Selenium Manager (which would try to
    download a driver) never runs.
    """
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        _missing("selenium is not installed (pip install -r requirements.txt)")
    driver_path = find_driver()
    if driver_path is None:
        _missing("no chromedriver found (apt-get install -y chromium-driver)")
    os.environ.setdefault("SE_OFFLINE", "true")  # belt and braces: Selenium Manager must not download
    profile = tempfile.mkdtemp(prefix="chromium-selenium-")
    options = webdriver.ChromeOptions()
    options.binary_location = browser
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                "--disable-component-update", "--disable-sync", "--no-first-run",
                f"--user-data-dir={profile}", f"--window-size={WIDTH},1000",
                # offline: every host but the local server is unresolvable
                "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1"):
        options.add_argument(arg)
    driver = webdriver.Chrome(service=Service(executable_path=driver_path), options=options)
    driver.set_page_load_timeout(120)
    driver.set_script_timeout(60)
    try:
        yield driver
    finally:
        driver.quit()
        shutil.rmtree(profile, ignore_errors=True)


def _full_page_screenshot(driver, target: Path) -> bool:
    """The whole page at the current width (DevTools ``captureBeyondViewport``), as PNG."""
    import base64

    try:
        shot = driver.execute_cdp_cmd("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True})
        target.write_bytes(base64.b64decode(shot["data"]))
    except Exception:  # an older driver without CDP: the viewport only
        driver.save_screenshot(str(target))
    return target.is_file()


@pytest.mark.slow
@pytest.mark.parametrize("page", PAGES)
def test_no_output_or_table_overflows(page, webdriver_chromium, server, built_book):
    """At a window 1280 px wide, no output block and no table of the page scrolls sideways.

    Each element matching ``OVERFLOW_SELECTORS`` inside the article fails the test when
    ``scrollWidth > clientWidth + 1`` (1 px for rounding), measured in Chromium after fonts
    and MathJax have settled. Code *input* cells are not measured: source code may be wide
    and is read as code. Every output (printed text, HTML, DataFrames) and every table is.
    Plotly figure divs are not (they are responsive and resize to their container; their
    inner layers make scrollWidth meaningless), but the output block around them is.

    On failure the message lists, per element, where it is (section, number of the code cell
    among those shown on the page), a short selector, scrollWidth vs clientWidth and its first
    80 characters; the page's full-length screenshot at 1280 px (overflowing elements framed in
    red) and the list (text and JSON) are saved under ``$BROWSER_ARTIFACTS``. Fix it in the
    chapter: fewer columns, shorter labels, a line break, or a DataFrame (which the theme
    wraps) instead of printed text. At 1280 px about 76 characters of printed text fit.
    """
    driver = webdriver_chromium
    url = f"{server}/{page}.html"
    driver.get(url)
    driver.execute_async_script(_SETTLE_JS)
    result = driver.execute_script(_OVERFLOW_JS, list(OVERFLOW_SELECTORS), list(OVERFLOW_EXCLUDE))
    assert result["width"] == WIDTH, f"the window is {result['width']} px wide, not {WIDTH}"
    if 'class="cell_output' in (built_book / (page + ".html")).read_text(encoding="utf-8"):
        assert result["measured"] > 0, f"{url}: the page has outputs but OVERFLOW_SELECTORS match none (theme changed?)"
    message = overflow_message(page, url, result["found"], WIDTH)
    if message:
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        stem = page.replace("/", "_") + f".overflow-{WIDTH}"
        shot = ARTIFACTS / f"{stem}.png"
        saved = _full_page_screenshot(driver, shot)
        (ARTIFACTS / f"{stem}.txt").write_text(message + "\n", encoding="utf-8")
        (ARTIFACTS / f"{stem}.json").write_text(json.dumps(result["found"], indent=1), encoding="utf-8")
        pytest.fail(f"{message}\nscreenshot at {WIDTH} px: {shot} (exists: {saved}); list: {ARTIFACTS / (stem + '.txt')}",
                    pytrace=False)


def test_sideways_scroll_message_names_each_element():
    """The pure part of the overflow test: the JS result becomes a message an author can act on."""
    found = [
        {"selector": "div.output.stream > pre", "cell": 3,
         "section": "Crossings", "scrollWidth": 1161, "clientWidth": 676, "longest": 120,
         "text": "  seed 0:  17 crossings,\n  452 of 5072 moves stopped by the invisible wall, " + "x" * 100},
        {"selector": "div.pst-scrollable-table-container", "cell": None, "section": "", "scrollWidth": 900,
         "clientWidth": 700, "longest": 10, "text": "a | b"},
    ]
    message = overflow_message("book/invisible", "http://127.0.0.1:1/book/invisible.html", found)
    lines = message.splitlines()
    assert lines[0].startswith("book/invisible: 2 output block(s)/table(s) scroll sideways at 1280 px")
    assert lines[1].startswith("  - section 'Crossings', code cell 3 of the page: div.output.stream > pre: ")
    assert "scrollWidth 1161 > clientWidth 676" in lines[1]
    assert "(longest line 120 chars, about 69 fit)" in lines[1]
    quoted = lines[1].split("fit): ", 1)[1]
    assert quoted.startswith("'seed 0: 17 crossings, 452 of 5072") and len(ast.literal_eval(quoted)) == 80  # whitespace collapsed, 80 chars
    assert lines[2].startswith("  - page: div.pst-scrollable-table-container: scrollWidth 900 > clientWidth 700: 'a | b'")
    assert "fit" not in lines[2]  # no character estimate for a table
    assert overflow_message("book/index", "u", []) == ""
