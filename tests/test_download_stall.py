"""A notebook run outside the book build cannot stall (issue 35, item 4).

The stall (``twostage.runner``'s docstring): about 1.5–3 % of page executions on a
loaded 2-core machine waited the whole cell timeout for a reply that had arrived, always
after a widget cell. Its cause is a send on the shell socket by nbclient's Output-widget
emulation while it waits for the reply there (tests/test_runner.py shows it on real
sockets); the package's figures no longer make the client send anything (the first test
below, deterministic). Twenty runs of every chapter download take over an hour
(``tools/download_stress.py`` does that and reports it). Here, in a few minutes, the
cheapest stall-prone case runs many times: a notebook that builds the CDM explorer (the
widget cell after which the 899 s stall was seen) and then executes many short cells,
each one more request/reply exchange in which a reply can be missed. Every run has a
per-cell timeout, so a stall cannot hang the test: it shows as a run whose cell took
the timeout.

* ``plain``: ``jupyter nbconvert --execute`` in a fresh process, nothing of the
  repository's patch (what a student or a grading pipeline runs);
* ``runner``: ``python -m twostage.runner`` (the package's sliced waits).
"""

import json
import subprocess
import sys
from concurrent.futures import ThreadPoolExecutor

import nbformat
import pytest

from bookbuild import ROOT

sys.path.insert(0, str(ROOT / "tools"))
import download_stress  # noqa: E402  (the tool, put on the path above)

#: runs per mode, two at a time (about 6 s each on a quiet machine, 40 s under load). The
#: exposure is the number of exchanges after the widget, RUNS x SHORT_CELLS = 240 as with
#: the former 8 x 30, in half the kernel start-ups (most of a run's time)
RUNS = 4
#: per-cell timeout (s): each cell here takes well under a second, the explorer cell a
#: few seconds on a loaded machine; a stall costs the whole timeout
TIMEOUT = 30.0
#: short cells after the widget: request/reply exchanges, each a chance to miss a reply
SHORT_CELLS = 60


def _stall_prone(folder):
    cells = ["from twostage.widgets.cdm import build_cdm_explorer",
             "explorer = build_cdm_explorer()\nexplorer.widget"]
    cells += [f"x = {k} * 2\nx" for k in range(SHORT_CELLS)]
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(c) for c in cells])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    path = folder / "stall_prone.ipynb"
    nbformat.write(nb, path)
    return path


@pytest.mark.slow
@pytest.mark.parametrize("mode", download_stress.MODES)
def test_the_stall_prone_case_never_stalls(tmp_path, mode):
    assert ROOT not in tmp_path.parents                     # outside the repository
    notebook = _stall_prone(tmp_path)
    # a stall is a cell that took (nearly) the whole timeout; the slowest healthy cell
    # here is the explorer's build, a few seconds
    stall = 0.5 * TIMEOUT
    with ThreadPoolExecutor(max_workers=2) as pool:       # two at a time, as in a build
        records = list(pool.map(
            lambda i: download_stress.run_once(mode, notebook, TIMEOUT, stall, i), range(RUNS)))
    bad = [r for r in records if r["verdict"] != "ok"]
    assert not bad, download_stress.report(records) + "\n" + repr(bad)


#: Executes a notebook with nbclient (nbconvert's client) and prints, as JSON, the type
#: of every message the client sent to the kernel.
_RECORDER = """
import json, sys
import nbformat
from jupyter_client.channels import ZMQSocketChannel
from nbclient import NotebookClient

sent = []
original = ZMQSocketChannel.send

def recording(self, msg):
    sent.append(msg["header"]["msg_type"])
    return original(self, msg)

ZMQSocketChannel.send = recording
path = sys.argv[1]
nb = nbformat.read(path, as_version=4)
NotebookClient(nb, timeout=float(sys.argv[2]), kernel_name="python3").execute()
nbformat.write(nb, path.replace(".ipynb", ".out.ipynb"))
print(json.dumps(sent))
"""


@pytest.mark.slow
def test_a_widget_figure_makes_the_client_send_nothing_back_on_the_shell_socket(tmp_path):
    """The stall's trigger, removed at its source (``twostage.widgets.output``): a figure
    captured into an Output widget (``with output: display(...)``) makes nbclient, the
    client of ``jupyter nbconvert --execute``, send the captured outputs back to the kernel
    on the shell socket while it waits there for the cell's reply (``OutputWidget
    .sync_state``), and that send can swallow the reply's wake-up
    (tests/test_runner.py, the stall on real sockets). The package sets the Output's
    content instead: executed as nbconvert executes it, the explorer notebook's client
    sends execute requests and nothing else on the shell socket."""
    # in a child process, as nbconvert runs: an in-process kernel manager leaves sockets
    # and /dev/null handles for the garbage collector, which fail a later test
    script = tmp_path / "record.py"
    script.write_text(_RECORDER, encoding="utf-8")
    notebook = _stall_prone(tmp_path)
    proc = subprocess.run([sys.executable, str(script), str(notebook), str(TIMEOUT)],
                          capture_output=True, text=True, cwd=tmp_path, timeout=20 * TIMEOUT)
    assert proc.returncode == 0, proc.stderr[-2000:]
    sent = json.loads(proc.stdout.strip().splitlines()[-1])
    nb = nbformat.read(notebook.with_suffix(".out.ipynb"), as_version=4)
    # the figure really is in the saved widget state (what the static page shows)
    outputs = [state["state"].get("outputs") for state in
               nb.metadata.widgets["application/vnd.jupyter.widget-state+json"]["state"]
               .values() if state["model_name"] == "OutputModel"]
    assert any(o and "<img" in o[0]["data"]["text/html"] for o in outputs)
    assert "comm_msg" not in sent, sent
    assert sent.count("execute_request") == len(nb.cells)


def test_commands_are_plain_nbconvert_or_the_package_runner(tmp_path):
    plain = download_stress.command("plain", tmp_path / "a.ipynb", tmp_path / "b.ipynb", 120)
    assert plain[1:6] == ["-m", "jupyter", "nbconvert", "--to", "notebook"]
    assert "--execute" in plain and "--ExecutePreprocessor.timeout=120" in plain
    assert not any("_ext" in part or "twostage" in part for part in plain)   # no patch
    runner = download_stress.command("runner", tmp_path / "a.ipynb", tmp_path / "b.ipynb", 60)
    assert runner[1:3] == ["-m", "twostage.runner"] and "60" in runner
    with pytest.raises(ValueError, match="mode must be one of"):
        download_stress.command("papermill", tmp_path, tmp_path, 1)


def test_a_download_is_written_outside_the_repository_from_its_page(tmp_path):
    path = download_stress.write_download("servo", tmp_path)
    nb = nbformat.read(path, as_version=4)
    assert not any("myst_nb" in c.source for c in nb.cells if c.cell_type == "code")
    with pytest.raises(ValueError, match="outside the repository"):
        download_stress.stress(["servo"], runs=1, concurrency=1, timeout=1, modes=("plain",),
                               folder=ROOT / "book")


@pytest.mark.slow
@pytest.mark.parametrize("mode", download_stress.MODES)
def test_a_cell_that_takes_the_timeout_is_reported_as_a_stall(tmp_path, mode):
    """The detector the test above relies on: a cell that outlives the per-cell
    timeout (as a missed reply does) ends the run, and the run is a stall."""
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("import time"),
                                         nbformat.v4.new_code_cell("time.sleep(60)")])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3",
                                 "language": "python"}
    path = tmp_path / "sleeps.ipynb"
    nbformat.write(nb, path)
    record = download_stress.run_once(mode, path, 3.0, 2.7, 0)
    assert record["verdict"] == "stall", record
    assert record["wall"] < 60                      # ended at the timeout, not the sleep
