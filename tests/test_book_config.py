"""The book's configuration and its helpers, without building the book.

- ``book/_ext/repository_switch.py``: with ``repository.url`` empty, no launch, repository or
  issues button survives into the Sphinx theme options; with an address, they stay as asked.
  Checked on fake Sphinx configs and on what jupyter-book makes of the real ``_config.yml``
  (with its address emptied or set), which writes no other address than ``repository.url``.
- ``book/_ext/author_year_labels.py``: bibliography labels are author-year ("Wolpert et al.,
  1995"), for every entry of ``book/references.bib`` too, and unique.
- ``book/install_cell.py``: the hidden first cell is plain Python, does nothing where
  ``import src`` works, installs from the repository where it does not and an address is set,
  raises a one-line ImportError where it does not and none is set; ``--write`` is idempotent
  and ``--check`` notices a stale cell (on a copy of a chapter); chapters that carry the cell
  carry the configured address (skipped while none does). Two slow tests run the cell
  where the book and the tests run it: a myst-nb build (the ``remove-cell`` tag keeps it off
  the page) and nbval.
"""
from __future__ import annotations

import ast
import copy
import importlib.util
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
EXT = ROOT / "book" / "_ext"


def _load(name: str, path: Path):
    spec = importlib.util.spec_from_file_location(name, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


switch = _load("repository_switch", EXT / "repository_switch.py")
labels = _load("author_year_labels", EXT / "author_year_labels.py")
install_cell = _load("install_cell", ROOT / "book" / "install_cell.py")

URL = "https://github.com/someone/embodied-topology"


def _theme_options(url: str) -> dict:
    """Theme options as jupyter-book 1.0.4 builds them from a _config.yml like ours."""
    return {
        "search_bar_text": "Search this book...",
        "launch_buttons": {"notebook_interface": "classic", "binderhub_url": "https://mybinder.org",
                           "jupyterhub_url": "", "thebe": True, "colab_url": "https://colab.research.google.com",
                           "deepnote_url": "", "jupyterlite_url": "lite/"},
        "path_to_docs": "", "repository_url": url, "repository_branch": "main",
        "use_repository_button": True, "use_issues_button": True, "use_edit_page_button": True,
        "use_source_button": True, "use_download_button": True,
    }


# --- launch and repository buttons -------------------------------------------------------------

@pytest.mark.parametrize("empty", ["", "   ", None])
def test_switch_turns_every_launch_and_repository_button_off_without_an_address(empty):
    config = SimpleNamespace(html_theme_options=_theme_options(empty))
    changed = switch.switch_off_without_repository(config)
    options = config.html_theme_options
    for key in switch.REPOSITORY_BUTTONS:
        assert options[key] is False, key
    launch = options["launch_buttons"]
    assert not any(launch.get(k) for k in switch.LAUNCH_URLS) and launch["thebe"] is False
    assert launch["notebook_interface"] == "classic"  # other keys kept
    assert options["use_download_button"] is True  # needs no repository
    assert options["repository_url"] == ""
    assert set(changed) == {*switch.REPOSITORY_BUTTONS, "launch_buttons.binderhub_url", "launch_buttons.colab_url",
                            "launch_buttons.jupyterlite_url", "launch_buttons.thebe"}


def test_switch_leaves_everything_as_asked_with_an_address():
    config = SimpleNamespace(html_theme_options=_theme_options(URL))
    before = copy.deepcopy(config.html_theme_options)
    assert switch.switch_off_without_repository(config) == []
    assert config.html_theme_options == before


def test_switch_copes_with_no_theme_options():
    config = SimpleNamespace(html_theme_options={})
    switch.switch_off_without_repository(config)
    assert config.html_theme_options["use_repository_button"] is False
    assert "launch_buttons" not in config.html_theme_options


def _jupyter_book_theme_options(config_text: str, tmp_path: Path) -> dict:
    from jupyter_book.config import get_final_config

    path = tmp_path / "_config.yml"
    path.write_text(config_text, encoding="utf-8")
    sphinx_config, _ = get_final_config(user_yaml=path, cli_config={"latex_individualpages": False}, sourcedir=tmp_path)
    return sphinx_config


def _real_config_with(url: str) -> str:
    text = (ROOT / "_config.yml").read_text(encoding="utf-8")
    current = yaml.safe_load(text)["repository"]["url"]
    old = f"url: {json.dumps(current)}" if not current else f"url: {current}"
    assert old in text, f"repository.url is not written as {old!r} in _config.yml"
    return text.replace(old, f"url: {json.dumps(url)}", 1)


def test_config_writes_the_repository_address_once():
    """repository.url is the only address in _config.yml besides the launch services'."""
    text = (ROOT / "_config.yml").read_text(encoding="utf-8")
    config = yaml.safe_load(text)
    url = config["repository"]["url"]
    services = {v for v in config.get("launch_buttons", {}).values() if isinstance(v, str) and "://" in v}
    others = [u for u in re.findall(r"https?://[^\s\"']+", text) if u not in services and u != url]
    assert not others, f"addresses other than repository.url in _config.yml: {others}"
    assert "repository_switch" in config["sphinx"]["local_extensions"]


def test_config_without_an_address_has_no_buttons_left(tmp_path):
    """The real _config.yml with repository.url empty (as it is while no public repository
    exists): through jupyter-book and the switch no button is left that would point at a
    repository or a launcher."""
    sphinx_config = _jupyter_book_theme_options(_real_config_with(""), tmp_path)
    assert "repository_switch" in sphinx_config["extensions"]
    options = sphinx_config["html_theme_options"]
    assert options["use_repository_button"] and options["use_issues_button"]  # asked for ...
    assert options["launch_buttons"]["binderhub_url"] and options["launch_buttons"]["colab_url"]
    switched = SimpleNamespace(html_theme_options=options)
    switch.switch_off_without_repository(switched)  # ... and switched off, since the url is empty
    assert not any(switched.html_theme_options[k] for k in switch.REPOSITORY_BUTTONS)
    assert not any(switched.html_theme_options["launch_buttons"].get(k) for k in switch.LAUNCH_URLS)


def test_config_with_an_address_keeps_its_buttons(tmp_path):
    options = _jupyter_book_theme_options(_real_config_with(URL), tmp_path)["html_theme_options"]
    assert options["repository_url"] == URL
    config = SimpleNamespace(html_theme_options=options)
    assert switch.switch_off_without_repository(config) == []
    assert config.html_theme_options["use_repository_button"] and config.html_theme_options["use_issues_button"]
    assert config.html_theme_options["launch_buttons"]["colab_url"] == "https://colab.research.google.com"


# --- author-year labels --------------------------------------------------------------------------

BIB = r"""
@article{wilson2002six, title = {Six views}, author = {Wilson, Margaret}, year = {2002}}
@article{ha2018world, title = {World Models}, author = {Ha, David and Schmidhuber, J{\"u}rgen}, year = {2018}}
@article{wolpert1995internal, title = {An internal model}, author = {Wolpert, Daniel M. and Ghahramani, Zoubin and Jordan, Michael I.}, year = {1995}}
@inproceedings{brown2020language, title = {Few-Shot}, author = {Brown, Tom B. and others}, year = {2020}}
@inproceedings{barreto2017successor, title = {Successor}, author = {Barreto, Andr{\'e} and van Hasselt, Hado}, year = {2017}}
@incollection{x1999, title = {Edited}, editor = {Tschacher, Wolfgang}, year = {1999}}
@misc{paper, title = {The Role of Embodiment: Discovering Space}}
@article{ho2020a, title = {A}, author = {Ho, Jonathan and Jain, Ajay and Abbeel, Pieter}, year = {2020}}
@article{ho2020b, title = {B}, author = {Ho, Jonathan and Salimans, Tim and Gritsenko, Alexey}, year = {2020}}
"""


def _labels(bib: str, style: str = labels.NAME) -> dict[str, str]:
    import pybtex.plugin
    from pybtex.database import parse_string

    labels.register()
    data = parse_string(bib, "bibtex")
    formatting = pybtex.plugin.find_plugin("pybtex.style.formatting", style)()
    entries = formatting.sort(list(data.entries.values()))
    return {entry.key: label for entry, label in zip(entries, formatting.format_labels(entries))}


def test_labels_are_author_year_like_the_citations():
    got = _labels(BIB)
    assert got["wilson2002six"] == "Wilson, 2002"
    assert got["ha2018world"] == "Ha and Schmidhuber, 2018"
    assert got["wolpert1995internal"] == "Wolpert et al., 1995"
    assert got["brown2020language"] == "Brown et al., 2020"  # "and others"
    assert got["barreto2017successor"] == "Barreto and van Hasselt, 2017"
    assert got["x1999"] == "Tschacher, 1999"  # editors when there is no author
    assert got["paper"] == "The Role of Embodiment, n.d."  # no author, no year: short title, n.d.
    assert {got["ho2020a"], got["ho2020b"]} == {"Ho et al., 2020a", "Ho et al., 2020b"}


def test_the_formatting_is_alpha_s_with_other_labels():
    import pybtex.plugin

    labels.register()
    style = pybtex.plugin.find_plugin("pybtex.style.formatting", labels.NAME)
    alpha = pybtex.plugin.find_plugin("pybtex.style.formatting", "alpha")
    assert issubclass(style, alpha) and style.default_label_style == labels.NAME
    assert _labels(BIB, "alpha")["wolpert1995internal"] == "WGJ95"  # what the bibliography showed before


def test_every_reference_gets_a_unique_author_year_label():
    got = _labels((ROOT / "book" / "references.bib").read_text(encoding="utf-8"))
    assert len(set(got.values())) == len(got), f"duplicate labels: {sorted(got.values())}"
    for key, label in got.items():
        names, _, year = label.rpartition(", ")
        assert names and (year[:4].isdigit() or year == "n.d."), (key, label)
    assert got["wolpert1995internal"] == "Wolpert et al., 1995"
    assert got["schrodinger1944life"] == "Schrödinger, 1944"
    assert got["laflaquiere2019unsupervised"] == "Laflaquière and Garcia Ortiz, 2019"


def test_the_reproduced_paper_is_in_the_references():
    from pybtex.database import parse_file

    entry = parse_file(str(ROOT / "book" / "references.bib")).entries["roleofembodiment"]
    assert entry.fields["title"] == ("The Role of Embodiment in Learning Representations: "
                                     "Discovering Space Topology via Sensory-Motor Prediction")


def test_config_selects_the_author_year_bibliography_style():
    config = yaml.safe_load((ROOT / "_config.yml").read_text(encoding="utf-8"))
    assert config["sphinx"]["config"]["bibtex_default_style"] == labels.NAME
    assert config["sphinx"]["config"]["bibtex_reference_style"] == "author_year"
    assert "author_year_labels" in config["sphinx"]["local_extensions"]


# --- the hidden install cell ----------------------------------------------------------------------

@pytest.mark.parametrize("url", ["", URL])
def test_install_cell_is_plain_python_ipython_leaves_alone(url):
    from IPython.core.inputtransformer2 import TransformerManager

    source = install_cell.install_cell_source(url)
    ast.parse(source)  # no magics: plain Python
    assert TransformerManager().transform_cell(source).strip() == source.strip()
    assert source.startswith(install_cell.MARKER)
    assert f"REPOSITORY_URL = {url!r}" in source


def test_install_cell_does_nothing_where_src_imports(monkeypatch):
    import subprocess as sp

    calls = []
    monkeypatch.setattr(sp, "check_call", lambda *a, **k: calls.append(a))
    namespace: dict = {}
    exec(compile(install_cell.install_cell_source(URL), "<install cell>", "exec"), namespace)
    assert calls == [] and namespace["src"].__name__ == "src"


def test_install_cell_installs_from_the_repository_where_src_is_missing(monkeypatch):
    import subprocess as sp

    calls = []

    def fake_pip(args, **kwargs):
        calls.append(args)
        monkeypatch.delitem(sys.modules, "src")  # "installed": the next import finds src
        return 0

    monkeypatch.setitem(sys.modules, "src", None)  # import src -> ModuleNotFoundError(name='src')
    monkeypatch.setattr(sp, "check_call", fake_pip)
    namespace: dict = {}
    exec(compile(install_cell.install_cell_source(URL), "<install cell>", "exec"), namespace)
    assert calls == [[sys.executable, "-m", "pip", "install", "-q", f"embodied-topology @ git+{URL}"]]
    assert namespace["src"].__name__ == "src"


def _run_isolated(source: str, cwd: Path, path: list[str] | None = None) -> subprocess.CompletedProcess:
    """The cell in a fresh interpreter without site-packages (-S) or the environment (-I), where
    ``src`` cannot be imported unless ``path`` provides one."""
    prelude = f"import sys; sys.path[:0] = {path or []!r}\n"
    return subprocess.run([sys.executable, "-I", "-S", "-c", prelude + source], cwd=cwd,
                          capture_output=True, text=True, timeout=60)


def test_install_cell_without_address_raises_a_one_line_import_error(tmp_path):
    done = _run_isolated(install_cell.install_cell_source(""), tmp_path)
    assert done.returncode == 1
    last = done.stderr.strip().splitlines()[-1]
    assert last == f"ImportError: {install_cell.MESSAGE}"
    assert "pip install -r requirements.txt" in last and "\n" not in install_cell.MESSAGE
    assert "During handling" not in done.stderr  # `from None`: no chained traceback


def test_install_cell_reraises_a_missing_dependency_of_src(tmp_path):
    (tmp_path / "pkg" / "src").mkdir(parents=True)
    (tmp_path / "pkg" / "src" / "__init__.py").write_text("import not_installed_dependency_xyz\n")
    done = _run_isolated(install_cell.install_cell_source(URL), tmp_path, [str(tmp_path / "pkg")])
    assert done.returncode == 1
    assert "ModuleNotFoundError: No module named 'not_installed_dependency_xyz'" in done.stderr
    assert "pip" not in done.stderr


def _config_with(tmp_path: Path, url: str) -> Path:
    config = tmp_path / "_config.yml"
    config.write_text(f"repository:\n  url: {json.dumps(url)}\n", encoding="utf-8")
    return config


def test_configured_url_reads_repository_url(tmp_path):
    assert install_cell.configured_url(_config_with(tmp_path, "")) == ""
    assert install_cell.configured_url(_config_with(tmp_path, URL)) == URL
    (tmp_path / "none.yml").write_text("title: x\n")
    assert install_cell.configured_url(tmp_path / "none.yml") == ""
    assert install_cell.configured_url() == yaml.safe_load((ROOT / "_config.yml").read_text())["repository"]["url"]


def test_write_is_idempotent_and_check_notices_a_stale_cell(tmp_path, capsys):
    import nbformat

    chapter = tmp_path / "rooms.ipynb"
    original = nbformat.read(ROOT / "book" / "rooms.ipynb", as_version=4)
    original.cells = [c for c in original.cells if c.get("id") != install_cell.CELL_ID]   # a chapter without it
    nbformat.write(original, chapter)
    original = nbformat.read(chapter, as_version=4)
    empty, with_url = _config_with(tmp_path, ""), tmp_path / "url.yml"
    with_url.write_text(f"repository:\n  url: {URL}\n")

    assert install_cell.main(["--check", "--config", str(empty), str(chapter)]) == 1  # no cell yet
    assert install_cell.main(["--write", "--config", str(empty), str(chapter)]) == 0
    first = chapter.read_bytes()
    nb = nbformat.read(chapter, as_version=4)
    nbformat.validate(nb)
    assert len(nb.cells) == len(original.cells) + 1
    cell = nb.cells[0]
    assert cell.cell_type == "code" and cell.id == install_cell.CELL_ID
    assert cell.metadata["tags"] == [install_cell.TAG] and cell.outputs == [] and cell.execution_count is None
    assert cell.source == install_cell.install_cell_source("")
    assert nb.cells[1:] == original.cells  # the chapter itself untouched

    assert install_cell.main(["--write", "--config", str(empty), str(chapter)]) == 0
    assert chapter.read_bytes() == first  # idempotent
    assert install_cell.main(["--check", "--config", str(empty), str(chapter)]) == 0

    assert install_cell.main(["--check", "--config", str(with_url), str(chapter)]) == 1  # the address changed
    assert chapter.read_bytes() == first  # --check writes nothing
    install_cell.main(["--write", "--config", str(with_url), str(chapter)])
    nb = nbformat.read(chapter, as_version=4)
    assert len(nb.cells) == len(original.cells) + 1  # replaced, not inserted again
    assert nb.cells[0].source == install_cell.install_cell_source(URL)
    assert "stale or missing install cell" in capsys.readouterr().out


def test_chapters_install_cells_match_the_config():
    """A chapter that carries the hidden first cell carries the current repository.url (after
    changing the address: python book/install_cell.py --write book/*.ipynb)."""
    import nbformat

    chapters = sorted((ROOT / "book").glob("*.ipynb"))
    with_cell = [p for p in chapters if (c := nbformat.read(p, as_version=4).cells) and install_cell.is_install_cell(c[0])]
    if not with_cell:
        pytest.skip("no chapter has the install cell yet (python book/install_cell.py --write book/*.ipynb)")
    stale = install_cell.process(with_cell, install_cell.configured_url(), write=False)
    assert not stale, f"install cell stale (run python book/install_cell.py --write book/*.ipynb): {stale}"


def test_the_committed_chapters_keep_their_format_when_written(tmp_path):
    """``--write`` writes as refresh_outputs.py does: a chapter that already has the cell is
    left byte for byte."""
    import nbformat

    chapter = tmp_path / "data.ipynb"
    shutil.copy(ROOT / "book" / "data.ipynb", chapter)
    install_cell.process([chapter], "", write=True)
    text = chapter.read_text(encoding="utf-8")
    assert text == nbformat.writes(nbformat.reads(text, as_version=4)) + "\n"


def _chapter_with_cell(tmp_path: Path) -> Path:
    import nbformat

    nb = nbformat.v4.new_notebook()
    nb.metadata = {"kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"},
                   "language_info": {"name": "python"}}
    nb.cells = [nbformat.v4.new_markdown_cell("# A chapter\n\nSome prose."),
                nbformat.v4.new_code_cell("print(src.__name__, 'imported')")]
    for i, cell in enumerate(nb.cells):
        cell["id"] = f"c{i}"
    install_cell.updated(nb, install_cell.install_cell_source(""))
    path = tmp_path / "chapter.ipynb"
    path.write_text(nbformat.writes(nb) + "\n", encoding="utf-8")
    return path


def _env() -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    return env


@pytest.mark.slow
def test_myst_nb_runs_the_cell_and_leaves_it_off_the_page(tmp_path):
    """A one-chapter Sphinx build with myst-nb executing it: no error, and the cell (tag
    ``remove-cell``) is not on the page while the chapter's own output is."""
    src_dir = tmp_path / "src_dir"
    src_dir.mkdir()
    _chapter_with_cell(src_dir).rename(src_dir / "index.ipynb")
    (src_dir / "conf.py").write_text("extensions = ['myst_nb']\nnb_execution_mode = 'force'\n"
                                     "nb_execution_raise_on_error = True\nexclude_patterns = ['_build']\n")
    out = tmp_path / "html"
    done = subprocess.run([sys.executable, "-m", "sphinx", "-b", "html", "-q", str(src_dir), str(out)],
                          capture_output=True, text=True, timeout=600, env=_env())
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    html = (out / "index.html").read_text(encoding="utf-8")
    assert "src imported" in html
    assert "REPOSITORY_URL" not in html and "install_cell.py" not in html


@pytest.mark.slow
def test_nbval_runs_the_cell_as_a_no_op(tmp_path):
    chapter = _chapter_with_cell(tmp_path)
    done = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "--nbval-lax",
                           "--nbval-current-env", str(chapter), "-o", "addopts=", "--rootdir", str(tmp_path)],
                          capture_output=True, text=True, timeout=600, cwd=tmp_path, env=_env())
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    assert "2 passed" in done.stdout


# --- the bibliography and the book's own style (issue 18) ---------------------------------------

def test_each_page_lists_what_it_cites_and_the_references_page_everything():
    """A page's bibliography is filtered to what that page cites; book/references.md lists the
    whole bibliography and is in the table of contents; the config lets one entry stand in two
    lists (a citation links to its own page's list first) without a warning."""
    pages = sorted((ROOT / "book").glob("*.ipynb")) + [ROOT / "book" / "index.md"]
    for page in pages:
        text = page.read_text(encoding="utf-8")
        cites = "{cite:" in text
        lists = re.findall(r"```\{bibliography\}[^`]*```", text.replace("\\n", "\n").replace('\\"', '"'))
        assert len(lists) == (1 if cites else 0), f"{page.name}: {len(lists)} bibliographies, cites: {cites}"
        assert all(":filter: docname in docnames" in b for b in lists), page.name
    full = (ROOT / "book" / "references.md").read_text(encoding="utf-8")
    assert "```{bibliography}\n```" in full
    toc = yaml.safe_load((ROOT / "_toc.yml").read_text(encoding="utf-8"))
    chapters = toc.get("chapters", []) + [c for p in toc.get("parts", []) for c in p["chapters"]]
    assert {"file": "book/references"} in chapters
    config = yaml.safe_load((ROOT / "_config.yml").read_text(encoding="utf-8"))["sphinx"]["config"]
    assert {"myst.domains", "bibtex.duplicate_citation"} <= set(config["suppress_warnings"])


def test_the_reproduced_paper_is_cited_by_its_title():
    """It names no authors or year, so {cite:t}/{cite:p} would print "n.d.": the book cites it
    with {cite:author} / {cite:authorpar}, which print its title."""
    for page in [*sorted((ROOT / "book").glob("*.ipynb")), *sorted((ROOT / "book").glob("*.md"))]:
        text = page.read_text(encoding="utf-8")
        assert not re.search(r"\{cite:(t|p|ts|ps)\}`[^`]*roleofembodiment", text), page.name


def test_config_serves_the_book_css():
    config = yaml.safe_load((ROOT / "_config.yml").read_text(encoding="utf-8"))["sphinx"]["config"]
    assert config["html_css_files"] == ["book.css"]
    (static,) = config["html_static_path"]
    css = (ROOT / static / "book.css").read_text(encoding="utf-8")
    assert "figcaption" in css and "var(--pst-color-text-base)" in css  # captions at body contrast
    assert ".pst-scrollable-table-container" in css and "overflow-x: auto" in css
