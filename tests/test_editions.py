"""The book's editions (_ext/twostage_editions.py): handout, PDF, notebook downloads.

Fast tests check the pieces without a build: the solution splitter on every
page, the notebook conversion, the widget-frame walk. Tests marked ``book``
build the handout and the PDF edition from the forced test build's executed
notebooks (``editionbuild``), search the handout for leaked solution text, and
download every chapter's ``.ipynb`` from the built site and run it outside the
repository.
"""

from __future__ import annotations

import ast
import base64
import functools
import html as htmllib
import http.server
import json
import os
import re
import shutil
import subprocess
import sys
import threading
import urllib.parse
import urllib.request
from concurrent.futures import ThreadPoolExecutor

import nbformat
import pandas as pd
import pytest
import yaml
from playwright.sync_api import sync_playwright

from bookbuild import ROOT, chapter_files, toc_files
from editionbuild import build_edition
from twostage.notebook import glue

sys.path.insert(0, str(ROOT / "_ext"))
import twostage_editions as ed  # noqa: E402  (the extension folder is not a package)
import twostage_exec  # noqa: E402
import twostage_notebooks as tn  # noqa: E402

from test_notebooks import MYST_LEFT, _stub_context  # noqa: E402

CHAPTERS = chapter_files()
if os.environ.get("TWOSTAGE_TEST_PAGES"):   # developer shortcut with TWOSTAGE_BUILT_BOOK
    CHAPTERS = os.environ["TWOSTAGE_TEST_PAGES"].split()     # (a small test book; not in CI)
#: words in a row that make a solution's fingerprint: long enough not to occur by
#: chance in the exercise text, short enough to survive Markdown and maths markup
FINGERPRINT_WORDS = 6
#: s per cell: the book build's own limit (_config.yml execute.timeout; it was 100 here
#: while the build allowed 300, and a loaded run timed the synthesis study out)
CONFIG = yaml.safe_load((ROOT / "_config.yml").read_text(encoding="utf-8"))
NOTEBOOK_TIMEOUT = CONFIG["execute"]["timeout"]
#: the downloads run in the build pool's order (``twostage_execute_first``, then the
#: longest source first), so that the longest run does not start last and finish alone
DOWNLOAD_ORDER = [item[0] for item in twostage_exec.execution_order(
    [(page, ROOT / f"{page}.md") for page in CHAPTERS],
    CONFIG["sphinx"]["config"].get("twostage_execute_first", ()))]


def _source(page):
    return (ROOT / f"{page}.md").read_text(encoding="utf-8")


def normalise(text):
    """Lower-case words and numbers separated by single spaces (markup-blind)."""
    return " ".join(re.findall(r"[a-z0-9]+", text.lower()))


def html_text(page_html):
    """The visible and scripted text of an HTML page, tags dropped."""
    return htmllib.unescape(re.sub(r"<[^>]+>", " ", page_html))


@functools.cache
def _handout_text():
    """Everything the handout keeps, of every page (normalised)."""
    return " | ".join(normalise(ed.split_solutions(_source(f))[0]) for f in toc_files())


def fingerprints(page):
    """Runs of words from the page's solutions that no page's handout text contains."""
    _, blocks = ed.split_solutions(_source(page))
    kept = _handout_text()
    prints = set()
    for block in blocks:
        words = normalise(re.sub(r"\{[\w:-]+\}|:\w+:.*", " ", block)).split()
        for i in range(0, max(0, len(words) - FINGERPRINT_WORDS + 1), 3):
            run = " ".join(words[i:i + FINGERPRINT_WORDS])
            if run not in kept:
                prints.add(run)
    return prints


# ---------------------------------------------------------------- fast


@pytest.mark.parametrize("page", CHAPTERS)
def test_every_solution_block_is_split_off(page):
    source = _source(page)
    kept, blocks = ed.split_solutions(source)
    starts = len(re.findall(r"^`{3,}\{solution-start\}", source, re.MULTILINE))
    plain = len(re.findall(r"^[`:]{3,}\{solution\}", source, re.MULTILINE))
    assert starts + plain >= 3, page                        # house rule: >= 3 exercises
    assert len(blocks) == starts + plain
    assert "{solution" not in kept
    # exercises (and self-checks) stay: the same count of exercise directives
    for name in ("exercise", "exercise-start", "selfcheck"):
        pattern = rf"^[`:]{{3,}}\{{{name}\}}"
        assert (len(re.findall(pattern, kept, re.MULTILINE))
                == len(re.findall(pattern, source, re.MULTILINE))), (page, name)
    # nothing else is lost: the kept lines and the blocks make the page again
    assert sorted(kept.splitlines() + "".join(blocks).splitlines()) == sorted(
        source.splitlines())


def test_split_solutions_plain_directive_and_errors():
    page = "A\n```{solution} ex\nB\n```\nC\n"
    assert ed.split_solutions(page) == ("A\nC\n", ["```{solution} ex\nB\n```\n"])
    with pytest.raises(ValueError, match="line 2 has no solution-end"):
        ed.split_solutions("A\n````{solution-start} ex\n````\nB\n")
    with pytest.raises(ValueError, match="never closed"):
        ed.split_solutions("A\n```{solution} ex\nB\n")
    with pytest.raises(TypeError, match="text must be"):
        ed.split_solutions(b"A")


#: import name -> the distribution in requirements-student.txt that provides it
STUDENT_IMPORTS = {"twostage": ".", "numpy": "numpy", "scipy": "scipy", "control": "control",
                   "casadi": "casadi", "matplotlib": "matplotlib", "ipywidgets": "ipywidgets",
                   "pandas": "pandas", "sklearn": "scikit-learn", "schemdraw": "schemdraw",
                   "IPython": "ipykernel"}


@pytest.mark.slow
def test_student_install_covers_every_import_of_the_downloads():
    """Each module a chapter's download imports is the standard library's or comes with a
    requirement of requirements-student.txt (myst-nb, the book build's glue, is not one)."""
    listed = {re.split(r"[<>=\s#]", line.strip(), maxsplit=1)[0]
              for line in (ROOT / "requirements-student.txt").read_text().splitlines()
              if line.strip() and not line.startswith("#")}
    assert set(STUDENT_IMPORTS.values()) <= listed, set(STUDENT_IMPORTS.values()) - listed
    for page in CHAPTERS:
        nb = nbformat.reads(tn.render_notebook(_source(page), _stub_context(_source(page))),
                            as_version=4)
        code = "\n".join(c.source for c in nb.cells if c.cell_type == "code")
        modules = set(re.findall(r"^\s*(?:from|import)\s+([A-Za-z_]\w*)", code, re.MULTILINE))
        foreign = modules - set(sys.stdlib_module_names) - set(STUDENT_IMPORTS)
        assert not foreign, f"{page} imports {sorted(foreign)}: not in the student install"


def _png(tag):
    return base64.b64encode(b"\x89PNG" + tag).decode()


def test_widget_frames_follow_the_initially_shown_child():
    """A Tab shows its selected tab, a Stack (a kernel-free explorer) its selected
    frame, a box all children; an Output widget its image outputs."""
    img = {f"i{k}": {"model_name": "ImageModel", "state": {"format": "png"},
                     "buffers": [{"path": ["value"], "data": _png(bytes([k])),
                                  "encoding": "base64"}]} for k in range(3)}
    models = {
        **img,
        "stack": {"model_name": "StackModel",
                  "state": {"children": ["IPY_MODEL_i0", "IPY_MODEL_i1"], "selected_index": 1}},
        "out": {"model_name": "OutputModel", "state": {"outputs": [
            {"output_type": "display_data", "data": {"image/png": _png(b"o"),
                                                      "text/plain": "<Figure>"}}]}},
        "box": {"model_name": "VBoxModel", "state": {"children": ["IPY_MODEL_stack",
                                                                  "IPY_MODEL_out"]}},
        "tab": {"model_name": "TabModel", "state": {"children": ["IPY_MODEL_box",
                                                                 "IPY_MODEL_i2"]}},
    }
    assert ed.widget_frames(models, "tab") == [b"\x89PNG\x01", b"\x89PNGo"]
    models["tab"]["state"]["selected_index"] = 1
    assert ed.widget_frames(models, "tab") == [b"\x89PNG\x02"]
    assert ed.widget_frames(models, "missing") == []


def test_widget_frames_read_img_html():
    """Explorer frames and widget figures are <img alt> HTML (widgets/static, widgets/output):
    an HTML widget's PNG and an Output widget's text/html PNG are frames too."""
    tag = f'<img class="f" src="data:image/png;base64,{_png(b"h")}" alt="a step response">'
    models = {
        "html": {"model_name": "HTMLModel", "state": {"value": f"<div>{tag}</div>"}},
        "out": {"model_name": "OutputModel", "state": {"outputs": [
            {"output_type": "display_data", "data": {"text/html": tag.replace('"f"', '"g"'),
                                                      "text/plain": "<HTML>"}}]}},
        "empty": {"model_name": "HTMLModel", "state": {"value": "<b>no figure</b>"}},
        "box": {"model_name": "VBoxModel", "state": {"children": [
            "IPY_MODEL_html", "IPY_MODEL_out", "IPY_MODEL_empty"]}},
    }
    assert ed.widget_frames(models, "box") == [b"\x89PNGh", b"\x89PNGh"]
    assert ed.widget_frames(models, "empty") == []


def test_html_table_reads_a_styler_with_spans_and_hidden_index():
    """A pandas Styler's HTML (two header levels, an index name row, a hidden index) comes
    back cell for cell, formats applied; the table node is rectangular."""
    frame = pd.DataFrame([[0.0, 1.0, 2.0], [3.0, 4.0, 5.0]],
                         index=pd.Index(["a", "b"], name="plant"),
                         columns=pd.MultiIndex.from_tuples([("x", "1"), ("x", "2"), ("y", "1")]))
    table = ed.html_table(frame.style.format("{:.2f}").to_html())
    assert [[c["text"] for c in r] for r in table["head"]] == [
        ["", "x", "y"], ["", "1", "2", "1"], ["plant", "", "", ""]]
    assert [c["colspan"] for c in table["head"][0]] == [1, 2, 1]
    assert [[c["text"] for c in r] for r in table["body"]] == [
        ["a", "0.00", "1.00", "2.00"], ["b", "3.00", "4.00", "5.00"]]
    node = ed.table_node(table)
    group = node.children[0]
    assert group["cols"] == 4
    rows = list(group.findall(ed.nodes.row))
    assert len(rows) == 5
    widths = [sum(1 + e.get("morecols", 0) for e in r.children) for r in rows]
    assert widths == [4] * 5
    hidden = ed.html_table(frame.style.hide(axis="index").to_html())
    assert [c["text"] for c in hidden["body"][0]] == ["0.000000", "1.000000", "2.000000"]
    assert ed.html_table("<b>no table</b>") is None


def test_numbers_per_chapter_count_in_page_order():
    """Exercises and algorithms: chapter.k in page order, whatever section they sit in
    (the HTML's numfig_secnum_depth 1); figures and equations stay LaTeX's own."""
    got = ed.numbers_per_chapter({"algorithm": {"alg": (7, 4, 1)},
                                  "exercise": {"e1": (7, 8, 1), "e2": (7, 8, 2), "e3": (7, 9, 1)},
                                  "displaymath": {"q": (7, 2, 1)}})
    assert got == {"algorithm": {"alg": (7, 1)},
                   "exercise": {"e1": (7, 1), "e2": (7, 2), "e3": (7, 3)},
                   "displaymath": {"q": (7, 2, 1)}}


def test_glue_stand_in_shows_like_myst_nb():

    assert glue("k", 1.0, display=False) is None
    with pytest.raises(TypeError, match="name must be a str"):
        glue(3, 1.0)


# ---------------------------------------------------------------- built editions


@pytest.fixture(scope="session")
def full_build(built_book):
    proc, _, html = built_book
    assert proc.returncode == 0, "the forced build failed; see test_book"
    return html.parent.parent           # the --path-output folder


@pytest.fixture(scope="session")
def handout(full_build, tmp_path_factory):
    out = tmp_path_factory.mktemp("handout")
    proc, seconds = build_edition(full_build, out, edition="handout")
    print(f"handout edition: {seconds:.0f} s from the forced build's cache")
    return proc, out / "_build" / "html"


#: files of the published folder that hold no text (images, fonts): searched by the
#: orphan check below instead (each image is one a page shows)
BINARY_SUFFIXES = {".png", ".jpg", ".jpeg", ".gif", ".ico", ".woff", ".woff2", ".ttf", ".eot",
                   ".otf", ".pdf", ".zip", ".inv", ".mo"}


def _site_files(html):
    """Every file of the published folder (``_build/html/``) that holds text: pages,
    search index, sources, notebook downloads, scripts, styles, anything else."""
    for path in sorted(html.rglob("*")):
        if path.is_file() and path.suffix.lower() not in BINARY_SUFFIXES:
            yield path


@pytest.mark.book
def test_handout_builds(handout):
    proc, html = handout
    assert proc.returncode == 0, f"{proc.stdout[-6000:]}\n{proc.stderr[-6000:]}"
    for page in toc_files():           # every page says which edition it is
        assert "Handout edition" in (html / f"{page}.html").read_text(encoding="utf-8"), page


@pytest.mark.book
def test_handout_leaks_no_solution(handout, full_build):
    """No run of six words from any solution (prose or code) appears in any text file of
    the handout's published folder, ``_build/html/`` (pages, search index, page sources,
    notebook downloads, scripts, styles); every image there is one a page shows; the same
    runs do appear in the full edition (the check can see a solution when there is one)."""
    proc, html = handout
    assert proc.returncode == 0
    full_html = full_build / "_build" / "html"
    full_pages = {f: normalise(html_text((full_html / f"{f}.html").read_text(encoding="utf-8")))
                  for f in CHAPTERS}
    prints = {}                                  # run of words -> the page it comes from
    for page in CHAPTERS:
        own = fingerprints(page)
        seen = [p for p in own if p in full_pages[page]]
        assert len(seen) >= 0.5 * len(own), (page, "the full edition misses its solutions?")
        prints.update(dict.fromkeys(own, page))
    # every text file, each run of FINGERPRINT_WORDS words looked up (the folder holds
    # some 40 MB of text, vendored scripts included: one pass per file, not per run)
    leaks = {}
    for path in _site_files(html):
        words = normalise(html_text(path.read_text(encoding="utf-8", errors="replace"))).split()
        found = {" ".join(words[i:i + FINGERPRINT_WORDS])
                 for i in range(len(words) - FINGERPRINT_WORDS + 1)} & prints.keys()
        if found:
            leaks[str(path.relative_to(html))] = sorted(f"{prints[f]}: {f}" for f in found)[:3]
    assert not leaks, f"solution text in the handout: {leaks}"
    for path in _site_files(html):
        assert "Solution to" not in path.read_text(encoding="utf-8", errors="replace"), path
    # the images: each is one a handout page shows (no solution figure left lying there)
    shown = " ".join((html / f"{page}.html").read_text(encoding="utf-8") for page in toc_files())
    orphans = [p.name for p in (html / "_images").glob("*") if p.name not in shown]
    assert not orphans, f"images no handout page shows: {orphans[:5]}"
    # and the published folder is _build/html alone: jupyter_execute (executed solutions)
    # sits beside it, outside (README: "publish _build/html/")
    assert (html.parent / "jupyter_execute").is_dir() and not (html / "jupyter_execute").exists()
    # the downloads and page sources verbatim: no line of a solution (30+ characters, not
    # a fence) in any .md or in any notebook cell
    kept = "\n".join(ed.split_solutions(_source(f))[0] for f in toc_files())
    lines = {line.strip() for page in CHAPTERS for block in ed.split_solutions(_source(page))[1]
             for line in block.splitlines()
             if len(line.strip()) >= 30 and not line.lstrip().startswith(("```", ":::"))
             and line.strip() not in kept}
    assert len(lines) > 50, len(lines)
    for path in sorted((html / "_sources").rglob("*")):
        if path.suffix == ".ipynb":
            text = "\n".join("".join(c["source"]) for c in json.loads(path.read_text())["cells"])
        elif path.suffix == ".md":
            text = path.read_text(encoding="utf-8")
        else:
            continue
        found = [line for line in lines if line in text]
        assert not found, f"{path.relative_to(html)}: solution lines {found[:3]}"


@pytest.mark.book
def test_downloads_read_as_pages(handout, full_build):
    """The built downloads (both editions) hold no MyST; every glued number of the page's
    prose is written in, formatted as the HTML prints it; one check cell per self-check;
    the full edition's solutions are collapsed markdown, the handout has none."""
    full_html = full_build / "_build" / "html"
    for html, edition in ((full_html, "full"), (handout[1], "handout")):
        for page in CHAPTERS:
            nb = nbformat.read(html / "_sources" / f"{page}.ipynb", as_version=4)
            md = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
            for myst in MYST_LEFT:
                assert myst not in md, (edition, page, myst)
            glued = json.loads((html.parent / "jupyter_execute" / f"{page}.glue.json")
                               .read_text(encoding="utf-8"))
            kept = ed.split_solutions(_source(page))[0]
            for name, spec in set(re.findall(r"\{glue:text\}`([^`:]+):?([^`]*)`", kept)):
                text = tn.glue_text(tn.Context(glue={name: glued[name]["data"]["text/plain"]}),
                                    f"{name}:{spec}" if spec else name)
                assert text in md, (edition, page, name, text)
            checks = [c for c in nb.cells if "selfcheck" in c.metadata.get("tags", [])]
            assert len(checks) == len(re.findall(r"^```\{selfcheck\}", kept, re.MULTILINE))
            solutions = [c for c in nb.cells if "solution" in c.metadata.get("tags", [])]
            if edition == "handout":
                assert not solutions, page
            else:
                assert len(solutions) >= 6 and all(c.cell_type == "markdown" for c in solutions)


@pytest.mark.book
def test_handout_keeps_every_exercise_and_self_check(handout, full_build):
    _, html = handout
    full_html = full_build / "_build" / "html"
    for page in CHAPTERS:
        a = (full_html / f"{page}.html").read_text(encoding="utf-8")
        b = (html / f"{page}.html").read_text(encoding="utf-8")
        for marker in ("exercise admonition", "twostage-selfcheck-form"):
            assert b.count(marker) == a.count(marker), (page, marker)
        assert a.count("exercise admonition") >= 3, page
        solution = 'class="solution '          # sphinx-exercise: "solution dropdown admonition"
        assert a.count(solution) >= 3 and b.count(solution) == 0, page


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="session")
def site(full_build):
    """The full edition served over HTTP on loopback, as a reader fetches it."""
    html = full_build / "_build" / "html"
    server = http.server.ThreadingHTTPServer(
        ("127.0.0.1", 0), lambda *a, **k: _Quiet(*a, directory=str(html), **k))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_address[1]}", html
    server.shutdown()
    server.server_close()


RUNNER = """
import sys, nbformat
sys.path.insert(0, sys.argv[3])   # stall-free kernel waits (_ext/twostage_exec.py)
import twostage_exec; twostage_exec.install()
from nbclient import NotebookClient
nb = nbformat.read(sys.argv[1], as_version=4)
NotebookClient(nb, timeout=int(sys.argv[2]), kernel_name="python3").execute()
nbformat.write(nb, sys.argv[1])
"""


def _answer_every_check(target, glue_file):
    """Type each check cell's right answer (the build's glued value) in place of ``...``."""
    glued = json.loads(glue_file.read_text(encoding="utf-8"))
    nb = nbformat.read(target, as_version=4)
    for cell in nb.cells:
        if "selfcheck" in cell.metadata.get("tags", []):
            name = re.search(r"check\('([^']+)'", cell.source).group(1)
            value = glued[name]["data"]["text/plain"].strip()
            value = re.sub(r"^np\.\w+\((.*)\)$", r"\1", value)
            choices = re.search(r"choices=(\[.*?\])", cell.source)
            if choices and re.fullmatch(r"\d+", value):      # a choice glued as its index:
                value = repr(ast.literal_eval(choices.group(1))[int(value)])  # type its text
            cell.source = cell.source.replace("answer = ...", f"answer = {value}", 1)
    nbformat.write(nb, target)


def _run_notebook(url, folder, glue_file=None):
    """Download ``url`` into ``folder`` (with ``glue_file``: answer every check cell
    right) and run it there; return (page, process)."""
    folder.mkdir(parents=True)
    target = folder / url.rsplit("/", 1)[-1]
    with urllib.request.urlopen(url) as resp:
        target.write_bytes(resp.read())
    if glue_file is not None:
        _answer_every_check(target, glue_file)
    env = {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}
    proc = subprocess.run([sys.executable, "-c", RUNNER, str(target), str(NOTEBOOK_TIMEOUT),
                           str(ROOT / "_ext")], cwd=folder, capture_output=True, text=True,
                          env=env)
    return target, proc


@pytest.mark.book
@pytest.mark.slow
def test_every_chapter_notebook_download_runs_outside_the_repository(site, tmp_path_factory):
    """Each chapter page links an .ipynb in its download menu; fetched from the site,
    every check cell answered with the book's glued value, and run top to bottom by
    nbclient in an empty folder outside the repository (two at a time), every one
    finishes without an error and every check cell says "Right"."""
    base, html = site
    urls = []
    for page in DOWNLOAD_ORDER:
        text = (html / f"{page}.html").read_text(encoding="utf-8")
        links = re.findall(r'href="([^"]+\.ipynb)"', text)
        assert links, f"{page}: no .ipynb in the download menu"
        urls.append(urllib.parse.urljoin(f"{base}/{page}.html", links[0]))
    work = tmp_path_factory.mktemp("downloads")
    assert ROOT not in work.parents
    with ThreadPoolExecutor(max_workers=2) as pool:
        runs = list(pool.map(lambda pu: _run_notebook(
            pu[1], work / pu[1].rsplit("/", 1)[-1][:-6],
            html.parent / "jupyter_execute" / f"{pu[0]}.glue.json"), zip(DOWNLOAD_ORDER, urls,
                                                                         strict=True)))
    failed = {str(t.name): p.stderr[-3000:] for t, p in runs if p.returncode != 0}
    assert not failed, failed
    for target, _ in runs:
        nb = nbformat.read(target, as_version=4)
        code = [c for c in nb.cells if c.cell_type == "code"]
        assert all(c.get("execution_count") for c in code), target.name   # ran to the end
        assert not [o for c in code for o in c.outputs if o.output_type == "error"]
        # each check cell, answered with the book's value, says so (twostage.notebook.check
        # found the value the notebook's own glue cells computed)
        for c in code:
            if "selfcheck" in c.metadata.get("tags", []):
                shown = "".join(o.get("data", {}).get("text/plain", "") for o in c.outputs)
                assert shown.startswith("Right"), (target.name, c.source, shown)


@pytest.fixture(scope="session")
def pdf_build(full_build):
    if not (shutil.which("xelatex") and shutil.which("latexmk")):
        if os.environ.get("TWOSTAGE_REQUIRE_PDF"):
            pytest.fail("TWOSTAGE_REQUIRE_PDF is set but xelatex/latexmk are missing")
        pytest.skip("no TeX (apt-get install texlive-xetex latexmk texlive-latex-extra ...)")
    proc, seconds = build_edition(full_build, builder="pdflatex")    # beside _build/html
    print(f"PDF edition: {seconds:.0f} s from the forced build's cache")
    return proc, full_build / "_build" / "latex"


def _pdftotext(pdf):
    return subprocess.run(["pdftotext", "-layout", str(pdf), "-"], capture_output=True,
                          text=True, check=True).stdout


#: Python reprs that must never print in the PDF: a Styler, any object's default repr
PYTHON_REPRS = re.compile(r"<pandas\.|Styler at 0x|object at 0x|<[\w.]+ at 0x[0-9a-f]+>|"
                          r"<Figure size|<matplotlib\.|<IPython\.")


@pytest.mark.book
def test_pdf_edition(pdf_build, full_build, tmp_path):
    """twostage.pdf: every chapter title, per-chapter exercise and figure numbers, widgets
    as images and computed tables as tables (never a Python repr), A4, the HTML's
    algorithm numbers, no raw-label proof index, no hyphenated table header, no overfull
    figure, no missing glyph; and one PDF per chapter (tools/chapter_pdfs.py)."""
    proc, latex = pdf_build
    assert proc.returncode == 0, f"{proc.stdout[-6000:]}\n{proc.stderr[-6000:]}"
    pdf = latex / "twostage.pdf"
    assert pdf.is_file(), sorted(p.name for p in latex.iterdir())
    info = subprocess.run(["pdfinfo", str(pdf)], capture_output=True, text=True,
                          check=True).stdout
    pages = int(re.search(r"^Pages:\s+(\d+)", info, re.MULTILINE).group(1))
    assert pages >= 50, pages        # seven chapters of text, figures and tables
    assert re.search(r"^Page size:.*\(A4\)", info, re.MULTILINE), info
    text = _pdftotext(pdf)
    flat = " ".join(text.split())
    for page in CHAPTERS:
        title = re.search(r"^# (.+)$", _source(page), re.MULTILINE).group(1)
        assert " ".join(title.split()[:3]) in flat, (page, title)
    for n in range(1, len(CHAPTERS) + 1):
        assert re.search(rf"Exercise {n}\.1\b", flat), f"no Exercise {n}.1"
        assert re.search(rf"Fig(?:ure|\.) {n}\.1\b", flat), f"no Figure {n}.1"
    for repr_ in ("Tab(children", "VBox(children", "HBox(children", "Output(", "IntSlider(",
                  "FloatSlider(", "Click to", "Show code cell"):
        assert repr_ not in flat, repr_
    assert not PYTHON_REPRS.search(flat), PYTHON_REPRS.search(flat).group(0)
    frames = list((latex / "widget-frames").glob("*.png"))
    assert frames, "no widget was replaced by its frame"
    # numbers as the HTML prints them: every "Algorithm n.k" of the HTML, and no other
    html = full_build / "_build" / "html"
    html_numbers = {m for f in CHAPTERS for m in re.findall(
        r"Algorithm \d+(?:\.\d+)+", (html / f"{f}.html").read_text(encoding="utf-8"))}
    assert html_numbers and set(re.findall(r"Algorithm \d+(?:\.\d+)+", flat)) == html_numbers
    assert "Proof Index" not in flat and "(book/" not in flat
    assert not re.search(r"\bsym-\s", text), "a hyphenated table header (sym-bol)"
    log = (latex / "twostage.log").read_text(encoding="utf-8", errors="replace")
    assert "Missing character" not in log
    # no figure taller than the page: an overfull page whose box ends just after an image
    # (a long verbatim output in a solution box may still overfill a page by a few lines)
    tex = (latex / "twostage.tex").read_text(encoding="utf-8").splitlines()
    tall = [(float(pt), int(line)) for pt, line in re.findall(
        r"Overfull \\vbox \(([\d.]+)pt too high\) detected at line (\d+)", log)]
    figures = [(pt, line) for pt, line in tall if pt > 1.0       # 1 pt: rounding
               and any("includegraphics" in t for t in tex[max(0, line - 15):line])]
    assert not figures, figures
    # the per-chapter PDFs: one per chapter, each with its own title and numbers only
    done = subprocess.run([sys.executable, str(ROOT / "tools" / "chapter_pdfs.py"),
                           "--pdf", str(pdf), "--out", str(tmp_path)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    for n, page in enumerate(CHAPTERS, start=1):
        part = tmp_path / f"{n:02d}-{page.split('/')[-1]}.pdf"
        own = " ".join(_pdftotext(part).split())
        assert re.search(rf"Exercise {n}\.1\b", own), part.name
        assert not re.search(rf"Exercise {n + 1}\.1\b", own), part.name
    assert (tmp_path / "back-matter.pdf").is_file()


CHROMIUM = "/usr/bin/chromium"
PRINT_CHECK = """() => {
  const shown = el => el.getClientRects().length > 0
    && getComputedStyle(el).visibility !== "hidden";
  const hints = [...document.querySelectorAll("button.toggle-button, details.hide > summary")]
    .filter(shown).length;
  const text = document.body.innerText;
  const pre = [...document.querySelectorAll("article div.highlight pre")];
  const cut = pre.filter(p => p.scrollWidth > p.clientWidth + 1).length;
  const wraps = pre.every(p => getComputedStyle(p).whiteSpace === "pre-wrap");
  const open = [...document.querySelectorAll(".solution.toggle-hidden")]
    .filter(s => [...s.children].slice(1).some(shown)).length;
  return {hints, clickTo: /Click to (show|hide)/.test(text), cut, wraps, pre: pre.length, open};
}"""


@pytest.mark.book
@pytest.mark.browser
def test_print_stylesheet(site):
    """Printed (media print), a chapter shows no toggle buttons or hints, its code wraps
    instead of being cut at the margin, and its closed solutions print as titles only."""
    base, _ = site
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=CHROMIUM,
                                    args=["--headless", "--no-sandbox", "--disable-gpu"])
        page = browser.new_page(viewport={"width": 800, "height": 1000})
        for chapter in CHAPTERS:
            page.goto(f"{base}/{chapter}.html", wait_until="load")
            page.emulate_media(media="print")
            got = page.evaluate(PRINT_CHECK)
            assert got["pre"] > 0 and got["wraps"], (chapter, got)
            assert got["hints"] == 0 and not got["clickTo"], (chapter, got)
            assert got["cut"] == 0, (chapter, got)
            assert got["open"] == 0, (chapter, got)
        browser.close()


@pytest.mark.book
def test_handout_does_not_carry_the_repository(handout):
    # the repository holds every solution: the handout writes no source archive and its
    # intro says why the repository is not linked (_ext/twostage_source.py)
    _, html = handout
    assert not (html / "twostage-book-source.zip").exists()
    intro = (html / "book" / "intro.html").read_text(encoding="utf-8")
    assert "twostage-book-source.zip" not in intro
    assert "the repository holds the solutions" in intro
