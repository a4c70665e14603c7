"""Widget exercises for the Coefficient Diagram Method chapter.

* :func:`build_cdm_explorer`: sliders for tau and gamma_1..gamma_3 redraw the
  coefficient diagram, the step response and the control signal
  (:func:`twostage.cdm.explore` + :func:`twostage.cdm.plot_exploration`).
* :func:`build_structure_chooser`: a disturbance-type chooser (and the plant
  order m) shows the controller degrees of Hamamci's table (paper Tab. 1) and
  the response to that disturbance (:func:`twostage.cdm.structure_figure`).

No numerics here. The pure params -> Figure function for the static version is
:func:`twostage.cdm.exploration_figure`. Figures are shown with
:class:`twostage.widgets.output.FigureOutput` (rendered once as PNG at the figure's own
size: the fixed layouts of :mod:`twostage.cdm.figures` need no tight crop, which would
draw every frame twice).
"""

from __future__ import annotations

import ipywidgets as widgets
import numpy as np

from .. import cdm
from .output import FigureOutput

__all__ = ["CDMExplorer", "StructureChooser", "build_cdm_explorer", "build_structure_chooser",
           "degrees_html"]


class CDMExplorer(FigureOutput):
    """tau and gamma_i sliders; `.result` is the last :class:`twostage.cdm.Exploration`."""

    def __init__(self, tau=1.6, gamma=(2.5, 2.0, 2.0)):
        super().__init__(tight=False)     # fixed layouts: no tight crop, one draw
        self.tau = widgets.FloatSlider(value=tau, min=0.2, max=5.0, step=0.1,
                                       description="τ (s)", continuous_update=False)
        self.gammas = [widgets.FloatSlider(value=g, min=0.5, max=5.0, step=0.1,
                                           description=f"γ{i + 1}", continuous_update=False)
                       for i, g in enumerate(gamma)]
        self.gamma1, self.gamma2, self.gamma3 = self.gammas
        self.result = None
        self.limits = None
        self._limits_for = None
        for c in [self.tau, *self.gammas]:
            c.observe(lambda change: self.update(), names="value")
        self.widget = widgets.VBox([widgets.HBox([self.tau, *self.gammas[:1]]),
                                    widgets.HBox(self.gammas[1:]), self.output])
        self.update()

    @property
    def gamma(self):
        """Current (gamma_1, gamma_2, gamma_3)."""
        return tuple(g.value for g in self.gammas)

    def update(self):
        """Redesign with the slider values and redraw.

        The axes hold every γ₁ of its slider at the current τ, γ₂, γ₃
        (:meth:`gamma1_limits`): moving γ₁ moves the curves, not the axes, and
        repaints only the curves and titles (the blitted fast path).
        """
        self.result = cdm.explore(self.tau.value, self.gamma)
        self.show(cdm.plot_exploration(self.result, fig=self.figure,
                                       limits=self.gamma1_limits()))

    #: γ₁ values over which the fixed axes are computed: log-spaced over the slider
    GAMMA1_GRID = 7

    def gamma1_limits(self):
        """:class:`twostage.cdm.ExplorationLimits` over γ₁'s slider range (cached)."""
        key = (self.tau.value, self.gamma2.value, self.gamma3.value)
        if key != self._limits_for:
            s = self.gamma1
            grid = np.geomspace(s.min, s.max, self.GAMMA1_GRID)
            self.limits = cdm.exploration_limits(
                cdm.explore(self.tau.value, (g, *key[1:])) for g in grid)
            self._limits_for = key
        return self.limits


def degrees_html(degrees, design=None):
    """HTML table of a :class:`twostage.cdm.ControllerDegrees` (and the designed A, B)."""
    rows = [("expected disturbance", degrees.disturbance), ("plant order m", degrees.m),
            ("deg A(s)", degrees.degree_A), ("deg B(s)", degrees.degree_B),
            ("deg P(s) = n", degrees.degree_P), ("condition", degrees.condition),
            ("unknowns l_i, k_i", degrees.unknowns)]
    if design is not None:
        rows += [("A(s), highest power first", ", ".join(f"{c:.4g}" for c in design.A)),
                 ("B(s), highest power first", ", ".join(f"{c:.4g}" for c in design.B))]
    body = "".join(f"<tr><td>{k}</td><td><b>{val}</b></td></tr>" for k, val in rows)
    return f"<table>{body}</table>"


class StructureChooser(FigureOutput):
    """Disturbance-type chooser; `.result` is the last :class:`twostage.cdm.ControllerDegrees`.

    `.design` is the design for the paper's plant (m = 2) with that structure.
    """

    def __init__(self, disturbance="step", m=2, tau=1.6):
        super().__init__(tight=False)     # fixed layouts: no tight crop, one draw
        self.tau = tau
        self.disturbance = widgets.Dropdown(options=list(cdm.DISTURBANCES), value=disturbance,
                                            description="disturbance",
                                            style={"description_width": "initial"})
        # the description's own width: the default 80 px cut "plant order m" (issue 25)
        self.m = widgets.IntSlider(value=m, min=1, max=6, description="plant order m",
                                   style={"description_width": "initial"})
        self.table = widgets.HTML()
        self.result = None
        self.design = None
        self.disturbance.observe(lambda change: self.update(), names="value")
        self.m.observe(lambda change: self.update(redraw=False), names="value")
        self.widget = widgets.VBox([widgets.HBox([self.disturbance, self.m]),
                                    self.table, self.output])
        self.update()

    def update(self, redraw=True):
        """Recompute the degrees (and, for a new disturbance type, the figure)."""
        self.result = cdm.controller_degrees(self.m.value, self.disturbance.value)
        self.design = cdm.design(cdm.paper_plant(), tau=self.tau,
                                 disturbance=self.disturbance.value)
        self.table.value = degrees_html(self.result,
                                        self.design if self.m.value == 2 else None)
        if redraw:
            self.show(cdm.structure_figure(self.disturbance.value, tau=self.tau,
                                           fig=self.figure))


def build_cdm_explorer(tau=1.6, gamma=(2.5, 2.0, 2.0)):
    """Widget: tau, gamma_1..gamma_3 sliders for the paper's plant (display `.widget`)."""
    return CDMExplorer(tau, gamma)


def build_structure_chooser(disturbance="step", m=2):
    """Widget: disturbance type -> controller degrees (Tab. 1) and response (display `.widget`)."""
    return StructureChooser(disturbance, m)
