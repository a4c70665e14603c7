"""One entry point for every speed figure the book promises.

Usage (from the repository root, with the requirements installed)::

    python benchmarks/run_all.py            # everything (about 10 minutes)
    python benchmarks/run_all.py --quick    # chapter benchmarks only
    python benchmarks/run_all.py --install  # also time a clean install (downloads)
    python benchmarks/run_all.py --book     # the book and test-loop figures only

It runs every ``benchmarks/bench_*.py`` module's ``main()`` (each returns rows
with the measured value, its target and a ratio against a baseline), then
measures the whole book: a forced executed build (every page executed, pages run
in parallel by ``_ext/twostage_exec.py``), a cached rebuild with no change, and the
fast test loop (``FAST_LOOP``, the command the README gives). With ``--install`` it
also times ``pip install -r requirements.txt`` into a fresh virtual environment.
Timing is wall-clock on this machine; measure on a quiet machine. It is reported,
never asserted in tests.
"""

from __future__ import annotations

import argparse
import importlib.util
import pathlib
import shlex
import subprocess
import sys
import tempfile
import time

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))
sys.path.insert(0, str(ROOT / "benchmarks"))

from bookbuild import build_book  # noqa: E402  (tests/ is put on the path just above)

# Targets (issue 20, a 2-core machine, quiet): forced build < 240 s, cached rebuild
# < 30 s, fast loop < 60 s, clean install < 3 min. Baselines: what the same figure
# measured before that work (forced build 332 s, fast loop 415 s serial over
# 1789 tests, install 180 s); the cached rebuild's baseline is its target.
TARGETS = {"forced executed book build": 240.0, "cached rebuild, no change": 30.0,
           "fast test loop": 60.0, "clean install (pip)": 180.0}
BASELINES = {"forced executed book build": 332.0, "cached rebuild, no change": 30.0,
             "fast test loop": 415.0, "clean install (pip)": 180.0}
#: The fast loop, as the README and CONTRIBUTING give it.
FAST_LOOP = 'pytest -n 2 -m "not slow and not book and not browser"'


def _row(source, name, value):
    return {"source": source, "name": name, "value": value, "unit": "s",
            "target": TARGETS[name], "baseline": BASELINES[name]}


def chapter_rows():
    rows = []
    for path in sorted((ROOT / "benchmarks").glob("bench_*.py")):
        spec = importlib.util.spec_from_file_location(path.stem, path)
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        for row in module.main():
            rows.append({"source": path.name, **row})
    return rows


def book_rows():
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        proc, forced = build_book(tmp, execute="force")
        if proc.returncode != 0:
            raise SystemExit(f"book build failed:\n{proc.stdout[-3000:]}\n{proc.stderr[-3000:]}")
        # A forced build executes into a fresh cache of its own (_ext/twostage_exec.py),
        # so the first build in cache mode executes every page again: build once to fill
        # the cache, then time the rebuild with no change (a developer's second
        # `jupyter-book build .`)
        build_book(tmp, execute="cache")
        proc, cached = build_book(tmp, execute="cache")
    rows.append(_row("jupyter-book", "forced executed book build", forced))
    rows.append(_row("jupyter-book", "cached rebuild, no change", cached))
    t0 = time.perf_counter()
    subprocess.run([sys.executable, "-m", *shlex.split(FAST_LOOP), "-q", "-p", "no:cacheprovider"],
                   cwd=ROOT, check=True, capture_output=True)
    rows.append(_row("pytest", "fast test loop", time.perf_counter() - t0))
    return rows


def install_rows():
    """Time ``pip install -r requirements.txt`` into a fresh venv (network: the registry)."""
    with tempfile.TemporaryDirectory() as tmp:
        venv = pathlib.Path(tmp) / "venv"
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
        t0 = time.perf_counter()
        subprocess.run([str(venv / "bin" / "python"), "-m", "pip", "install", "-q",
                        "--no-cache-dir", "-r", "requirements.txt"], cwd=ROOT, check=True,
                       capture_output=True)
        return [_row("pip", "clean install (pip)", time.perf_counter() - t0)]


def _fmt(x):
    if x is None:
        return "-"
    return f"{x:.4g}" if isinstance(x, float) else str(x)


def print_table(rows):
    head = ("source", "figure", "value", "unit", "target", "value/target", "baseline",
            "value/baseline")

    def ratio(a, b):
        return a / b if (a is not None and b) else None

    lines = [(r["source"], r["name"], _fmt(r["value"]), r.get("unit", ""), _fmt(r.get("target")),
              _fmt(ratio(r["value"], r.get("target"))), _fmt(r.get("baseline")),
              _fmt(ratio(r["value"], r.get("baseline")))) for r in rows]
    widths = [max(len(str(x)) for x in col) for col in zip(head, *lines, strict=True)]
    for line in (head, *lines):
        print("  ".join(str(x).ljust(w) for x, w in zip(line, widths, strict=True)))


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="chapter benchmarks only")
    parser.add_argument("--book", action="store_true",
                        help="only the book build and fast-loop figures")
    parser.add_argument("--install", action="store_true",
                        help="also time a clean install into a fresh venv (downloads)")
    args = parser.parse_args(argv)
    rows = [] if args.book else chapter_rows()
    if not args.quick:
        rows += book_rows()
    if args.install:
        rows += install_rows()
    print_table(rows)
    print("\nvalue/target < 1 meets the target. Baselines: chapter benchmarks name theirs "
          "(structure 1a, simulate_loop, a new figure per redraw); for the book, test and "
          "install figures the baseline is the figure before issue 20's work.")
    return rows


if __name__ == "__main__":
    main()
