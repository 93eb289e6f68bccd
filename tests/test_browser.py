"""The built book in a real browser: every chapter page renders, and every plotly figure draws, offline.

The test serves ``_build/html`` on 127.0.0.1 (http.server in a thread), opens each page of
``_toc.yml`` in headless Chromium (Debian's ``chromium``) with every other host unresolvable,
and reads the DOM after the scripts ran (``--dump-dom``). A page passes when it has its title,
shows no Python traceback, and each ``plotly-graph-div`` holds an ``svg.main-svg`` (plotly drew
it). The raw HTML must not load plotly from a CDN. Where the build serves MathJax locally
(``book/_ext/offline_assets.py``), the formulas must be typeset too.

- If ``_build/html`` is missing a page or is older than any file the build reads (the pages,
  ``_config.yml``, ``_toc.yml``, everything under ``book/``, and ``src/`` and ``results/``, which
  the chapters it executes read), the book is built first (``jupyter-book build . --all``), once
  per session; otherwise the build that is there is tested (CI builds the book just before it
  runs ``pytest``, so the chapters are not executed a second time for the browser).
- Without Chromium the test is skipped, unless ``REQUIRE_BROWSER=1`` (CI), where it fails.
- On failure a screenshot and the DOM are saved under ``$BROWSER_ARTIFACTS`` (default
  ``<tmp>/embodied-topology-browser``) and the message gives their paths.

A second browser test (``test_no_output_or_table_overflows``, see its docstring) lays
each page out at 1280 px with Selenium driving Debian's ``chromedriver`` (package
``chromium-driver``) and fails on every output block or table that scrolls sideways. A third
(``test_page_fits_the_screen``) lays each page out at 1280 and at 390 px (a phone) and fails
when the page scrolls sideways or a table, figure, image or code block reaches outside its own
scroll box; ``test_front_page_orients_in_two_screens`` measures the front page.

The rendered text of every page is read too, without a browser
(``test_rendered_text_reads_well``): every table has a caption (its number and what to look
at) and no caption is read twice (in a code cell shown above the table, or a table inside a
captioned figure), every image has alt text that says what it shows (not a file path), no
number is written "-0.00", and no ``_{`` of TeX stands outside math.

A phone is a first-class reader (issue 26): ``test_a_phone_reads_key_columns_and_figures``
lays each page out at 390 px with every dropdown opened and fails when a table's key column
(``src.figures.display.table(..., key=...)``, marked by ``book/_ext/key_column.py``) does not lie
on the screen, when a table with no key is wider than the screen, or when a static figure's
smallest text shows under 9 px (measured in the SVG or PNG file, scaled to the width the page
shows it at); ``test_the_phone_check_fails_on_a_wrong_page`` proves it can fail.
``test_no_console_error_and_one_search_box`` fails, at 1280 and 390 px, on any error in the
browser's console and on more or fewer than one visible search box.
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


BUILD_INPUTS = ("_config.yml", "_toc.yml", "book", "src", "results")
"""What ``jupyter-book build .`` reads, relative to the repository: its configuration, every page,
extension, style sheet and bibliography under ``book/``, and, through the chapters it executes, the
package and the shipped results. Caches (``__pycache__``, ``.ipynb_checkpoints``) are not inputs."""
NOT_INPUTS = {"__pycache__", ".ipynb_checkpoints", ".pytest_cache"}


def newest_input(root: Path = ROOT) -> tuple[int, Path | None]:
    """The newest modification time (ns) among the build's inputs under ``root``, and that file."""
    newest, which = 0, None
    for name in BUILD_INPUTS:
        top = root / name
        files = [top] if top.is_file() else (p for p in top.rglob("*") if p.is_file()) if top.is_dir() else []
        for path in files:
            if NOT_INPUTS.isdisjoint(path.relative_to(root).parts):
                mtime = path.stat().st_mtime_ns
                if mtime > newest:
                    newest, which = mtime, path
    return newest, which


def build_staleness(root: Path = ROOT, html: Path = HTML, pages=None) -> str | None:
    """Why the build in ``html`` does not show the sources under ``root`` (a page missing, or an input
    newer than the oldest page: a build that rewrote only some pages counts as stale), or None
    when it is up to date."""
    outputs = [html / (p + ".html") for p in (PAGES if pages is None else pages)]
    missing = [o for o in outputs if not o.is_file()]
    if missing:
        return f"{missing[0].relative_to(html)} is not built"
    oldest = min(outputs, key=lambda o: o.stat().st_mtime_ns)
    newest, which = newest_input(root)
    if newest > oldest.stat().st_mtime_ns:
        return f"{which.relative_to(root)} is newer than {oldest.relative_to(html)}"
    return None


@pytest.fixture(scope="session")
def built_book() -> Path:
    """``_build/html`` as it is when it is up to date with every input of the build
    (:func:`build_staleness`), else built afresh first, every page (once per session)."""
    stale = build_staleness()
    if stale is not None:
        exe = Path(sys.executable).with_name("jupyter-book")
        cmd = [str(exe) if exe.is_file() else "jupyter-book", "build", ".", "--all"]
        done = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=1800)
        if done.returncode != 0:
            pytest.fail(f"`jupyter-book build . --all` ({stale}) failed ({done.returncode}):\n"
                        f"{done.stdout[-3000:]}\n{done.stderr[-3000:]}")
        still = build_staleness()
        if still is not None:
            pytest.fail(f"`jupyter-book build . --all` left the book stale: {still}")
    return HTML


def test_a_build_older_than_any_input_is_stale(tmp_path):
    """The browser tests never read a stale book: a missing page, or any input the build reads (a
    chapter, the configuration, an extension, the package, a shipped result) newer than the oldest
    page, means build again; caches do not count."""
    import time

    def touch(path: Path, t: float) -> None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.touch()
        os.utime(path, ns=(int(t * 1e9), int(t * 1e9)))

    t0 = time.time() - 1000
    inputs = ["_config.yml", "_toc.yml", "book/a.ipynb", "book/_ext/x.py", "book/_static/book.css",
              "src/figures/canvas.py", "results/summary.csv"]
    for name in inputs:
        touch(tmp_path / name, t0)
    html = tmp_path / "_build" / "html"
    pages = ["book/a", "book/b"]
    touch(html / "book" / "a.html", t0 + 10)
    assert build_staleness(tmp_path, html, pages) == "book/b.html is not built"
    touch(html / "book" / "b.html", t0 + 20)
    assert build_staleness(tmp_path, html, pages) is None
    touch(tmp_path / "src" / "__pycache__" / "canvas.cpython-311.pyc", t0 + 100)   # a cache: not an input
    touch(tmp_path / "book" / ".ipynb_checkpoints" / "a-checkpoint.ipynb", t0 + 100)
    touch(tmp_path / "tests" / "test_x.py", t0 + 100)                            # not read by the build
    assert build_staleness(tmp_path, html, pages) is None
    for name in inputs:
        touch(tmp_path / name, t0 + 15)   # newer than a.html, older than b.html: a.html is stale
        assert build_staleness(tmp_path, html, pages) == f"{name} is newer than book/a.html", name
        touch(tmp_path / name, t0)
    assert build_staleness(tmp_path, html, pages) is None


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
    assert kinds & {"image/svg+xml", "image/png"}, "the downloadable notebook should hold its figures"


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
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})  # the console, for test_no_console_error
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



# ---------------------------------------------------------------------------------------------
# The rendered text (issue 18): captions, numbers, math. Read from the built HTML, no browser.

MINUS_ZERO = re.compile(r"(?<![\w.])[-\u2212]0\.0+(?![\d])")
"""A number written as minus zero: "-0.00", "−0.000" (not "-0.001")."""
SKIP_CLASSES = {"math", "cell_input", "highlight", "MathJax"}
"""Elements whose text is not prose: math (TeX source until MathJax typesets it) and code."""


class _ArticleText(HTMLParser):
    """The prose and output text of a page's article (code, math, scripts left out) and, per
    table, whether it has a caption with words in it."""

    SKIP_TAGS = {"script", "style", "pre", "code", "svg"}

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.depth = 0            # > 0 inside <article>
        self.stack: list[tuple[str, bool]] = []  # (tag, skipped) of the open elements in the article
        self.text: list[str] = []
        self.tables: list[dict] = []
        self._open_tables: list[dict] = []
        self._in_caption = 0
        self.images: list[dict] = []   # src and alt of every <img> in the article
        self.code: list[str] = []      # the text of the code cells shown (their input, not folded)
        self._in_code = 0
        self._folded = 0               # > 0 inside a <details> (a folded cell input or dropdown)

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if tag == "article":
            self.depth += 1
        if self.depth and tag == "img":
            self.images.append({"src": a.get("src") or "", "alt": a.get("alt")})
        if not self.depth or tag in VOID:
            return
        classes = set((a.get("class") or "").split())
        skipped = tag in self.SKIP_TAGS or bool(classes & SKIP_CLASSES) or (bool(self.stack) and self.stack[-1][1])
        self.stack.append((tag, skipped))
        if "cell_input" in classes or self._in_code:
            self._in_code += 1
        if tag == "details" or self._folded:
            self._folded += 1
        if tag == "table":
            record = {"id": a.get("id", ""), "caption": "", "first_cell": "",
                      "in_figure": any(t == "figure" for t, _ in self.stack[:-1])}
            self.tables.append(record)
            self._open_tables.append(record)
        if tag == "caption" and self._open_tables:
            self._in_caption += 1

    def handle_startendtag(self, tag, attrs):
        if tag == "img":
            self.handle_starttag(tag, attrs)

    def handle_endtag(self, tag):
        if not self.depth or tag in VOID:
            return
        if tag == "article":
            self.depth -= 1
            return
        while self.stack:
            top, _ = self.stack.pop()
            if self._in_code:
                self._in_code -= 1
            if self._folded:
                self._folded -= 1
            if top == "table" and self._open_tables:
                self._open_tables.pop()
            if top == "caption" and self._in_caption:
                self._in_caption -= 1
            if top == tag:
                break

    def handle_data(self, data):
        if not self.depth:
            return
        if self._in_code and not self._folded:
            self.code.append(data)
        if self._in_caption and self._open_tables:
            self._open_tables[-1]["caption"] += data
        elif self._open_tables and not self._open_tables[-1]["first_cell"]:
            self._open_tables[-1]["first_cell"] = data.strip()
        if not (self.stack and self.stack[-1][1]):
            self.text.append(data)


IMAGE_FILE = re.compile(r"(^|/)[^\s/]+\.(png|svg|jpe?g|gif)$|_images/|^[\w./-]+/[\w./-]+$", re.IGNORECASE)
"""An alt text that is a file's name or path (Sphinx writes the path when an image has no alt)."""


def _words(text: str) -> str:
    """Lowercase words only: a caption as it reads, whatever markup (code, math) it was written in."""
    return " ".join(re.findall(r"[a-z0-9]+", text.lower()))


def rendered_text_problems(html: str) -> list[str]:
    """What a first-time reader should not meet on a page: a table without a caption, a caption
    read twice (in the table and in the code cell shown above it, or a table's caption inside a
    figure's), an image whose alt text is missing or a file path, a number written as minus
    zero, TeX's ``_{`` outside math."""
    parser = _ArticleText()
    parser.feed(html)
    captions = [(t, re.sub(r"^\s*Table\s+[\d.]+\s*", "", " ".join(t["caption"].split()).rstrip("#")).strip())
                for t in parser.tables]
    problems = [f"a table without a caption (it starts {t['first_cell']!r})" for t, c in captions if not c]
    code = _words(" ".join(parser.code))
    for t, c in captions:
        words = _words(c).split()[:8]
        if len(words) >= 4 and " ".join(words) in code:
            problems.append(f"table {t['id'] or c[:30]!r}: its caption is read twice, in the table and in the code "
                            f"cell shown above it ({c[:50]!r}...): tag that cell remove-input")
        if c and t["in_figure"]:
            problems.append(f"table {t['id'] or c[:30]!r} sits in a figure with a caption of its own: two captions")
    for img in parser.images:
        alt = (img["alt"] or "").strip()
        if not alt or IMAGE_FILE.search(alt) or alt == img["src"] or len(alt.split()) < 3:
            problems.append(f"image {img['src']!r} has no alt text that says what it shows (alt {img['alt']!r}): "
                            "set BookFigure.alt (fig.describe(...)), mystnb: image: alt, or :alt: on {figure}")
    text = " ".join(" ".join(parser.text).split())
    for m in MINUS_ZERO.finditer(text):
        problems.append(f"a number written as minus zero: ...{text[max(0, m.start() - 40):m.end() + 20]}...")
    for m in re.finditer(r"_\{", text):
        problems.append(f"TeX outside math: ...{text[max(0, m.start() - 40):m.end() + 20]}...")
    return problems


def test_rendered_text_problems_are_found():
    good = ('<article><p>A mean of 0.03 ± 0.09 and -0.001, see <span class="math">\\(o_{n-1}\\)</span>.</p>'
            '<pre>x = f"a_{t}"</pre><table><caption><span class="caption-number">Table 1 </span>'
            '<span class="caption-text">What to look at.</span></caption><tr><td>-0.02</td></tr></table></article>')
    assert rendered_text_problems(good) == []
    bad = ('<article><p>copying o_{n-1}</p><table><tr><td>-0.00 [-0.01, 0.00]</td></tr></table>'
           '<table><caption><span class="caption-number">Table 2 </span></caption><tr><td>x</td></tr></table>'
           '</article><p>outside the article: -0.00</p>')
    problems = rendered_text_problems(bad)
    assert len(problems) == 4, problems
    assert sum(p.startswith("a table without a caption") for p in problems) == 2  # an empty caption too
    assert sum("minus zero" in p for p in problems) == 1 and sum("TeX" in p for p in problems) == 1


def test_alt_text_and_captions_read_twice_are_found():
    caption = ('<table id="tbl-a"><caption><span class="caption-number">Table 1 </span><span class="caption-text">'
               'The three claims and our <code>verdicts</code>, seeds 0-4.</span></caption><tr><td>x</td></tr></table>')
    good = (f'<article><img alt="The room from above with the agent." src="../_images/a1.svg"/>'
            f'<div class="cell_input"><pre>print(1)</pre></div>{caption}</article>')
    assert rendered_text_problems(good) == []
    shown = ('<article><div class="cell_input docutils container"><div class="highlight"><pre>table(rows, '
             'caption="The three claims and our `verdicts`, seeds 0-4.")</pre></div></div>' + caption + '</article>')
    (problem,) = rendered_text_problems(shown)
    assert "read twice" in problem and "tbl-a" in problem
    folded = shown.replace('<div class="cell_input', '<details class="hide above-input"><div class="cell_input')
    folded = folded.replace("</pre></div></div>", "</pre></div></div></details>")
    assert rendered_text_problems(folded) == []  # a folded code cell is not read unless opened
    in_figure = f'<article><figure>{caption}<figcaption>Fig. 1 Again.</figcaption></figure></article>'
    assert "two captions" in rendered_text_problems(in_figure)[0]
    bad = ('<article><img src="../_images/abc123.png" alt="../_images/abc123.png">'
           '<img src="x.svg"><img src="y.svg" alt=""><img src="z.png" alt="counts.png"><img src="w.png" alt="fig"></article>')
    problems = rendered_text_problems(bad)
    assert len(problems) == 5 and all("no alt text" in p for p in problems), problems


@pytest.mark.slow
@pytest.mark.parametrize("page", PAGES)
def test_rendered_text_reads_well(page, built_book):
    problems = rendered_text_problems((built_book / (page + ".html")).read_text(encoding="utf-8"))
    assert not problems, f"{page}: " + "; ".join(problems[:5]) + (f" (and {len(problems) - 5} more)" if len(problems) > 5 else "")


# ---------------------------------------------------------------------------------------------
# Layout at 1280 and at 390 px (a phone): the page never scrolls sideways, and every table,
# figure, image, plotly div and code block lies inside the screen or inside its own scroll box.

PHONE = 390
FIT_SELECTORS = ("table", "figure", "img", ".plotly-graph-div", "pre", "mjx-container", "div.cell_output",
                 ".admonition")

_FIT_JS = r"""
const [selectors] = arguments;
const root = document.querySelector('article') || document.body;
const width = document.documentElement.clientWidth;
function box(el) {  // the nearest ancestor that clips or scrolls sideways, or null (the screen)
  for (let e = el.parentElement; e && e !== document.body; e = e.parentElement) {
    if (['auto', 'scroll', 'hidden', 'clip'].includes(getComputedStyle(e).overflowX)) return e;
  }
  return null;
}
function label(el) {
  let s = el.tagName.toLowerCase() + (el.id ? '#' + el.id : '');
  for (const c of el.classList) if (!['docutils', 'container', 'notranslate'].includes(c)) s += '.' + c;
  return s;
}
const found = [];
for (const el of root.querySelectorAll(selectors.join(', '))) {
  const r = el.getBoundingClientRect();
  if (r.width === 0 || r.height === 0) continue;  // folded away (a closed dropdown)
  // inside a box that scrolls or clips, the element may be wider than the box (it scrolls in
  // it); then the box itself, the outermost such box, must lie within the screen
  let outer = null;
  for (let b = box(el); b; b = box(b)) outer = b;
  const r2 = outer ? outer.getBoundingClientRect() : r;
  if (r2.right > width + 1 || r2.left < -1) {
    const section = el.closest('section[id]');
    found.push({element: label(el), box: outer ? label(outer) : 'none', left: Math.round(r2.left),
                right: Math.round(r2.right), section: section ? section.id : ''});
  }
}
return {width: width, pageWidth: document.documentElement.scrollWidth, found: found};
"""


def _viewport(driver, width: int, height: int, mobile: bool = False) -> None:
    """Lay pages out in a viewport of exactly ``width`` x ``height`` CSS px (DevTools device
    metrics; ``mobile``: a phone, whose scrollbars take no width)."""
    driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                           {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": mobile})


@pytest.mark.slow
@pytest.mark.parametrize("width", [WIDTH, PHONE], ids=["1280px", "390px"])
@pytest.mark.parametrize("page", PAGES)
def test_page_fits_the_screen(page, width, webdriver_chromium, server):
    """At a laptop's 1280 px and a phone's 390 px the page does not scroll sideways, and every
    table, figure, image, plotly figure, code block and output lies within the screen, or
    within a box of its own that scrolls sideways (a wide table on a phone), itself within the
    screen. On failure a full-page screenshot is saved under ``$BROWSER_ARTIFACTS``."""
    driver = webdriver_chromium
    _viewport(driver, width, 900, mobile=width < 600)
    try:
        driver.get(f"{server}/{page}.html")
        driver.execute_async_script(_SETTLE_JS)
        result = driver.execute_script(_FIT_JS, list(FIT_SELECTORS))
        problems = []
        if result["pageWidth"] > result["width"] + 1:
            problems.append(f"the page scrolls sideways: {result['pageWidth']} px wide in a {result['width']} px window")
        problems += [f"{f['element']} in section {f['section']!r} (its scroll box: {f['box']}) reaches "
                     f"{f['left']}..{f['right']} px, outside the {result['width']} px screen" for f in result["found"]]
        if problems:
            ARTIFACTS.mkdir(parents=True, exist_ok=True)
            shot = ARTIFACTS / f"{page.replace('/', '_')}.fit-{width}.png"
            _full_page_screenshot(driver, shot)
            pytest.fail(f"{page} at {width} px: " + "; ".join(problems[:6]) + f"\nscreenshot: {shot}", pytrace=False)
    finally:
        driver.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})


@pytest.mark.slow
def test_front_page_orients_in_two_screens(webdriver_chromium, server):
    """At 1280 x 800 the front page shows, within its first two screens, the three bullets
    (the claim, what we measured, what we found), the figure, "Start here" and the whole list
    of chapters."""
    driver = webdriver_chromium
    _viewport(driver, WIDTH, 800)
    try:
        driver.get(f"{server}/book/index.html")
        driver.execute_async_script(_SETTLE_JS)
        where = driver.execute_script(r"""
const art = document.querySelector('article');
const bottom = el => el ? Math.round(el.getBoundingClientRect().bottom + window.scrollY) : null;
const bullets = Array.from(art.querySelectorAll('ul > li')).slice(0, 3).map(li => li.textContent.trim().slice(0, 20));
const start = Array.from(art.querySelectorAll('p')).find(p => p.textContent.trim().startsWith('Start here'));
let list = start; while (list && list.tagName !== 'OL') list = list.nextElementSibling;
return {screen: window.innerHeight, bullets: bullets, figure: bottom(art.querySelector('figure')),
        start: bottom(start), list: bottom(list), items: list ? list.querySelectorAll('li').length : 0};""")
    finally:
        driver.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})
    starts = ("The paper", "What we measured", "What we found")
    assert len(where["bullets"]) == 3 and all(b.startswith(s) for b, s in zip(where["bullets"], starts)), where
    assert where["start"] and where["items"] >= 9, f"no 'Start here' followed by the list of chapters: {where}"
    limit = 2 * where["screen"]
    for part in ("figure", "start", "list"):
        assert where[part] <= limit, f"the front page's {part} ends at {where[part]} px, below two screens ({limit} px): {where}"


@pytest.mark.slow
def test_interval_cells_stay_on_one_line_on_a_phone(webdriver_chromium, server):
    """At 390 px a number cell such as "0.58 ± 0.17" is one line (its table scrolls in its own
    box instead; book.css), on the page with the most of them."""
    driver = webdriver_chromium
    _viewport(driver, PHONE, 900, mobile=True)
    try:
        driver.get(f"{server}/book/ladder.html")
        driver.execute_async_script(_SETTLE_JS)
        cells = driver.execute_script(r"""
return Array.from(document.querySelectorAll('article table td')).filter(td => td.textContent.includes('±'))
  .filter(td => td.getClientRects().length > 0)   // laid out (a folded table is not)
  .map(td => {   // the cell's own lines of text, not its row's height
    const tops = new Set(), walker = document.createTreeWalker(td, NodeFilter.SHOW_TEXT);
    for (let node = walker.nextNode(); node; node = walker.nextNode()) {
      if (!node.textContent.trim()) continue;
      const range = document.createRange(); range.selectNodeContents(node);
      for (const r of range.getClientRects()) if (r.width > 0) tops.add(Math.round(r.top));
    }
    return {text: td.textContent.trim(), lines: tops.size};
  });""")
    finally:
        driver.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})
    assert len(cells) > 20, cells
    broken = [c for c in cells if c["lines"] > 1]
    assert not broken, f"{len(broken)} interval cells wrap at {PHONE} px, e.g. {broken[:3]}"


# ---------------------------------------------------------------------------------------------
# A phone is a first-class reader (issue 26). At 390 px: a table's key column (the one its
# caption points to: src.figures.display.table(key=...), book/_ext/key_column.py) lies on the
# screen, a table with no key fits the screen, and every static figure's text shows at 9 px or
# more. At 1280 and 390 px: no console error, one search box. Every image has alt text that says
# what it shows (the built HTML).

MIN_PHONE_TEXT_PX = 9
ASSUMED_PNG_TEXT_PT = 7.0
"""A PNG that does not say its smallest font (src.figures.canvas.TEXT_KEY) is taken to have the
book's smallest allowed at 1280 px (STYLE.md: 7 pt at 110 dpi): a bound in its favour."""

_PHONE_JS = r"""
const root = document.querySelector('article') || document.body;
for (const d of root.querySelectorAll('details')) d.open = true;  // a folded table is read when opened
for (const e of root.querySelectorAll('*')) if (e.scrollLeft) e.scrollLeft = 0;  // every box at its start
const width = document.documentElement.clientWidth;
const tables = [];
for (const t of root.querySelectorAll('table')) {
  const r = t.getBoundingClientRect();
  if (r.width === 0) continue;
  const cap = t.querySelector('caption');
  const key = [...t.classList].find(c => /^key-col-\d+$/.test(c)) || null;
  const head = t.querySelector('thead .key-column') || t.querySelector('.key-column');
  const h = head ? head.getBoundingClientRect() : null;
  tables.push({id: t.id, caption: cap ? cap.textContent.replace(/\s+/g, ' ').trim().slice(0, 70) : '', key: key,
               keyText: head ? head.textContent.trim() : null, keyLeft: h ? h.left : null, keyRight: h ? h.right : null,
               left: r.left, right: r.right});
}
const images = [];
for (const img of root.querySelectorAll('img')) {
  const r = img.getBoundingClientRect();
  if (r.width === 0 || img.closest('.plotly-graph-div')) continue;
  images.push({src: img.getAttribute('src'), url: img.src, alt: img.getAttribute('alt') || '', width: r.width,
               natural: img.naturalWidth});
}
return {width: width, tables: tables, images: images};
"""

_SVG_TEXT = re.compile(r"scale\(([\d.]+) -\1\)")  # matplotlib's text glyphs: scale(size/100, -size/100)
_VIEWBOX = re.compile(r'viewBox="[-\d.]+ [-\d.]+ ([\d.]+) [\d.]+"')


def image_text_px(data: bytes, shown_width: float) -> tuple[float | None, str]:
    """The smallest text of an image file (SVG or PNG) in CSS px when shown ``shown_width`` px
    wide, and how it was found. SVG (matplotlib's, text as glyph paths): each text's size is
    100 x the scale of its glyph group, in the units of the viewBox. PNG: the smallest font
    size its text chunk ``Smallest text (pt)`` states (:func:`src.figures.canvas.save_png`) at
    its dpi, else :data:`ASSUMED_PNG_TEXT_PT`. (None, why) when it cannot be told."""
    if data[:8] == b"\x89PNG\r\n\x1a\n":
        import io

        from PIL import Image

        from src.figures.canvas import TEXT_KEY

        with Image.open(io.BytesIO(data)) as im:
            dpi = float((im.info.get("dpi") or (110, 110))[0]) or 110.0
            stated = im.text.get(TEXT_KEY) if hasattr(im, "text") else None
            pt, how = (float(stated), "stated") if stated else (ASSUMED_PNG_TEXT_PT, "assumed")
            return pt * dpi / 72 * shown_width / im.width, f"PNG, {how} {pt:g} pt at {dpi:.0f} dpi"
    text = data.decode("utf-8", "replace")
    box = _VIEWBOX.search(text)
    sizes = [100 * float(s) for s in _SVG_TEXT.findall(text)]
    if not box or not sizes:
        return (None, "SVG without a viewBox") if not box else (float("inf"), "SVG without text")
    return min(sizes) * shown_width / float(box.group(1)), f"SVG, smallest text {min(sizes):g} units"


def phone_problems(result: dict, read) -> list[str]:
    """What a phone reader meets on a page, from ``_PHONE_JS``'s ``result``; ``read(url)`` gives
    an image's bytes."""
    width, problems = result["width"], []
    for t in result["tables"]:
        name = t["id"] or repr(t["caption"][:40])
        if t["key"]:
            if t["keyLeft"] is None:
                problems.append(f"table {name} declares {t['key']} but no cell is marked key-column "
                                "(book/_ext/key_column.py not loaded?)")
            elif t["keyLeft"] < -1 or t["keyRight"] > width + 1:
                problems.append(f"table {name}: its key column {t['keyText']!r} lies at {t['keyLeft']:.0f}.."
                                f"{t['keyRight']:.0f} px, off the {width} px screen: put it first (key=)")
        elif t["right"] > width + 1 or t["left"] < -1:
            problems.append(f"table {name} has no key column and is wider than the {width} px screen "
                            f"({t['left']:.0f}..{t['right']:.0f} px): declare the column its caption points "
                            "to (table(..., key=...)) or make it fit")
    for img in result["images"]:
        px, how = image_text_px(read(img["url"]), img["width"])
        if px is None or px < MIN_PHONE_TEXT_PX:
            problems.append(f"figure {img['src']} shown {img['width']:.0f} px wide: its smallest text is "
                            f"{'unknown' if px is None else f'{px:.1f} px'} ({how}), under {MIN_PHONE_TEXT_PX} px")
    return problems


def _reader(server: str, root: Path):
    def read(url: str) -> bytes:
        path = url.split("?")[0].split("#")[0]
        if path.startswith(server):
            path = path[len(server):]
        return (root / path.lstrip("/")).read_bytes()
    return read


@pytest.mark.slow
@pytest.mark.parametrize("page", PAGES)
def test_a_phone_reads_key_columns_and_figures(page, webdriver_chromium, server, built_book):
    """At 390 px (a phone): every table's key column lies on the screen and a table with no key
    fits it; every static figure's smallest text shows at 9 px or more (SVG: measured in the
    file, scaled to the width it is shown at)."""
    driver = webdriver_chromium
    _viewport(driver, PHONE, 900, mobile=True)
    try:
        driver.get(f"{server}/{page}.html")
        driver.execute_async_script(_SETTLE_JS)
        result = driver.execute_script(_PHONE_JS)
    finally:
        driver.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})
    problems = phone_problems(result, _reader(server, built_book))
    assert not problems, f"{page} at {PHONE} px: " + "; ".join(problems[:8]) + (
        f" (and {len(problems) - 8} more)" if len(problems) > 8 else "")


def test_the_phone_check_fails_on_a_wrong_page(webdriver_chromium, tmp_path):
    """The check itself can fail: a wide table whose key column comes last, a wide table with no
    key, and a figure with 7-pt text in a 5.9-in SVG (shown at about 5 px on a phone)."""
    import struct

    import src.figures as F

    fig = F.room_figure("wall", size=5.9)
    fig.axes[0].tick_params(labelsize=7)
    (tmp_path / "small.svg").write_text(fig.svg(), encoding="utf-8")
    big = F.loop_figure()
    (tmp_path / "big.svg").write_text(big.svg(), encoding="utf-8")
    cells = "".join(f"<td>column&nbsp;{i}&nbsp;with&nbsp;words</td>" for i in range(8))
    heads = "".join(f"<th>head&nbsp;{i}</th>" for i in range(7)) + '<th class="key-column">invisible_wall</th>'
    wide = f"<thead><tr>{heads}</tr></thead>"
    html = ("<!DOCTYPE html><html><head><meta name='viewport' content='width=device-width'></head><body><article>"
            f"<div style='overflow-x:auto'><table id='tbl-last' class='key-col-7'>{wide}<tr>{cells}</tr></table></div>"
            f"<div style='overflow-x:auto'><table id='tbl-nokey'><tr>{cells}</tr></table></div>"
            "<table id='tbl-small'><tr><td>fits</td></tr></table>"
            "<img src='small.svg' alt='a room' style='max-width:100%'><img src='big.svg' alt='the loop' "
            "style='max-width:100%'></article></body></html>")
    (tmp_path / "wrong.html").write_text(html, encoding="utf-8")
    handler = functools.partial(_QuietHandler, directory=str(tmp_path))
    httpd = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    url = f"http://127.0.0.1:{httpd.server_address[1]}"
    driver = webdriver_chromium
    _viewport(driver, PHONE, 900, mobile=True)
    try:
        driver.get(f"{url}/wrong.html")
        result = driver.execute_script(_PHONE_JS)
    finally:
        driver.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})
        httpd.shutdown()
        httpd.server_close()
    problems = phone_problems(result, _reader(url, tmp_path))
    assert len(problems) == 3, problems
    assert "tbl-last: its key column 'invisible_wall'" in problems[0]
    assert "tbl-nokey has no key column" in problems[1]
    assert "small.svg" in problems[2] and "big.svg" not in " ".join(problems)
    assert struct.unpack(">I", big.png()[16:20])[0] < 440


def test_image_text_is_measured_in_the_file():
    import src.figures as F
    from src.figures.canvas import save_png

    fig = F.loop_figure()
    svg = fig.svg().encode()
    width = float(re.search(rb'width="([\d.]+)px"', svg).group(1))
    px, how = image_text_px(svg, width)
    assert px == pytest.approx(8 * 110 / 72, rel=0.01) and how.startswith("SVG")  # 8 pt at 110 px an inch
    assert image_text_px(svg, width / 2)[0] == pytest.approx(px / 2, rel=0.01)  # shown at half size: half as tall
    path = save_png(fig, Path(tempfile.mkdtemp()) / "f.png")
    png = path.read_bytes()
    natural = struct_width(png)
    assert image_text_px(png, natural)[0] == pytest.approx(8 * 110 / 72, rel=0.02)
    plain = Path(tempfile.mkdtemp()) / "g.png"
    fig.savefig(plain, dpi=110)  # written without the text chunk: assumed 7 pt
    assert image_text_px(plain.read_bytes(), 342)[1].startswith("PNG, assumed 7 pt")


def struct_width(png: bytes) -> int:
    import struct

    return struct.unpack(">I", png[16:20])[0]


@pytest.mark.slow
@pytest.mark.parametrize("width", [WIDTH, PHONE], ids=["1280px", "390px"])
@pytest.mark.parametrize("page", PAGES)
def test_no_console_error_and_one_search_box(page, width, webdriver_chromium, server):
    """The page logs no error in the browser's console (a script that fails, a file not found:
    the book once declared ``const THEBE_JS_URL`` twice, see book/_ext/one_script_each.py), and
    shows one search box (pydata-sphinx-theme once added a second, empty one in the header)."""
    driver = webdriver_chromium
    _viewport(driver, width, 900, mobile=width < 600)
    try:
        driver.get_log("browser")  # empties the log
        driver.get(f"{server}/{page}.html")
        driver.execute_async_script(_SETTLE_JS)
        searches = driver.execute_script(
            "return [...document.querySelectorAll('.search-button-field, .search-button, input[type=search]')]"
            ".filter(e => e.checkVisibility()).map(e => e.className)")
        errors = [e["message"][:200] for e in driver.get_log("browser") if e["level"] == "SEVERE"]
    finally:
        driver.execute_cdp_cmd("Emulation.clearDeviceMetricsOverride", {})
    assert not errors, f"{page} at {width} px logs {len(errors)} console error(s): {errors[:3]}"
    assert len(searches) == 1, f"{page} at {width} px shows {len(searches)} search boxes: {searches}"
