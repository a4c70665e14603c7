"""Redraw time of the CDM chapter's widgets (target: < 200 ms per redraw; γ₁: 100 ms).

Each measurement changes one control, which runs the widget's callback exactly as in
the notebook: the CDM design, the responses, the in-place figure update and the PNG
rendering that the widget's Output displays (the widget renders the PNG itself, once,
at the figure's size). A γ₁ move keeps the axes (they hold the slider's whole range)
and repaints only the curves, titles and legend over the cached rest of the figure
(``twostage.widgets.output.BlitRenderer``); a τ move computes the new axes over seven
γ₁ designs and repaints everything. The figure is the best of `repeat` redraws in wall time
(time.perf_counter; on a shared machine this includes waiting for a core, so take the
best of several runs).

Baseline: the naive redraw, a new figure each time (mathtext labels, automatic label
and title placement) rendered the way the inline backend renders a displayed Figure,
``print_figure(fig, "png", bbox_inches="tight")``, which draws it twice.
"""

from __future__ import annotations

import contextlib
import io
import itertools
import os
import time

os.environ.setdefault("MPLBACKEND", "Agg")

import matplotlib.pyplot as plt  # noqa: E402
from _timing import best_of  # noqa: E402
from IPython.core.pylabtools import print_figure  # noqa: E402

from twostage import cdm  # noqa: E402
from twostage.widgets import cdm as wcdm  # noqa: E402

TARGET = 0.200  # s per redraw (issue 4)
GAMMA_TARGET = 0.100  # s per redraw of the gamma_1 explorer (issue 20)


def _best(values, action, repeat):
    """Best wall time of `repeat` redraws, each with the next control value (a change)."""
    cycle = itertools.cycle(values)
    return best_of(lambda: action(next(cycle)), repeat)


def _naive(tau):
    """Baseline: design, a new figure drawn with mathtext labels, inline-style rendering."""
    e = cdm.explore(tau, (2.5, 2.0, 2.0))
    with plt.rc_context({"figure.constrained_layout.use": True}):
        fig, (ax, ay) = plt.subplots(1, 2, figsize=(9.0, 3.8))
        cdm.coefficient_diagram(e.design, ax, mathtext=True)
        ay.plot(e.step.t, e.step.y, label="y")
        ay.plot(e.step.t, e.step.u, label="u")
        ay.legend(loc="best")
        ay.set_xlabel("time t (s)")
        print_figure(fig, "png", bbox_inches="tight")
    plt.close(fig)


def _best_cpu(values, action, repeat):
    """Best process CPU time of `repeat` redraws: what a busy shared machine distorts least."""
    cycle = itertools.cycle(values)
    best = float("inf")
    for _ in range(repeat):
        t0 = time.process_time()
        action(next(cycle))
        best = min(best, time.process_time() - t0)
    return best


def main(repeat=7):
    sink = io.StringIO()
    with contextlib.redirect_stdout(sink):          # IPython display prints a repr off-kernel
        explorer = wcdm.build_cdm_explorer()
        chooser = wcdm.build_structure_chooser()

        def set_tau(x):
            explorer.tau.value = x

        def set_gamma(x):
            explorer.gamma1.value = x

        def set_dist(x):
            chooser.disturbance.value = x

        baseline = _best([1.0, 2.0, 3.0, 1.5, 2.5], _naive, repeat)
        rows = []
        for name, action, values, target in [
                ("CDM explorer: tau slider redraw", set_tau, [1.0, 2.0, 3.0, 1.5, 2.5], TARGET),
                ("CDM explorer: gamma_1 slider redraw", set_gamma, [2.0, 3.0, 2.5, 1.8, 3.5],
                 GAMMA_TARGET),
                ("structure chooser: disturbance redraw", set_dist,
                 ["none", "ramp", "impulse", "sinusoid", "step"], TARGET)]:
            t = _best(values, action, repeat)
            cpu = _best_cpu(values, action, repeat)
            rows.append({"name": name, "value": t, "unit": "s", "target": target,
                         "baseline": baseline, "ratio": t / target, "cpu": cpu})
    plt.close("all")
    return rows


if __name__ == "__main__":
    for r in main():
        print(f"{r['name']:48s} {r['value'] * 1e3:7.1f} ms  target {r['target'] * 1e3:.0f} ms"
              f"  ratio to target {r['ratio']:.2f}  (CPU {r['cpu'] * 1e3:.1f} ms; naive "
              f"baseline {r['baseline'] * 1e3:.1f} ms)")
