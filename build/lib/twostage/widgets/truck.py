"""Widget exercises of the truck chapter: pick a start; change a first-stage rule.

The callbacks only call :mod:`twostage.truck` functions and its figures; they hold
no numerics. Each widget keeps its last result in ``.result`` so that tests can
drive it.
"""

from __future__ import annotations

import ipywidgets as W

from ..truck import figures, studies
from ..truck.method import FIRST_STAGE_RULES, PHI_SETS, THETA_SETS, first_stage
from .output import show_figure

__all__ = ["StartExercise", "RuleExercise"]


class StartExercise:
    """Sliders for a start (x0, phi0); both controllers are run and drawn.

    Attributes
    ----------
    x0, phi0 : ipywidgets.FloatSlider
        The start (phi0 in degrees).
    result : twostage.truck.studies.StartComparison
        The last comparison (single stage, two-stage, gate along the path).
    summary : ipywidgets.HTML
        Errors and outcomes of the last comparison.
    widget : ipywidgets.VBox
        What the notebook displays.
    """

    def __init__(self, *, x0=2.0, phi0=220.0):
        style = {"description_width": "initial"}
        self.x0 = W.FloatSlider(value=x0, min=0.0, max=20.0, step=0.5, description="start x₀",
                                style=style, continuous_update=False)
        self.phi0 = W.FloatSlider(value=phi0, min=-90.0, max=270.0, step=5.0,
                                  description="start heading φ₀ (°)", style=style,
                                  continuous_update=False)
        self.summary = W.HTML()
        self.output = W.Output()
        self.result = None
        for control in (self.x0, self.phi0):
            control.observe(self.update, names="value")
        self.widget = W.VBox([W.HBox([self.x0, self.phi0]), self.summary, self.output])
        self.update()

    def update(self, change=None):
        """Run both controllers from the current start and redraw."""
        self.result = studies.compare_start(self.x0.value, self.phi0.value)
        s, t = self.result.single, self.result.two
        word = {True: "parks", False: "fails"}
        self.summary.value = (
            f"single stage: ε<sub>c</sub> = {s.error[0]:.3f} ({word[bool(s.success[0])]}, "
            f"{s.steps[0]} steps) &nbsp;|&nbsp; two-stage: ε<sub>c</sub> = {t.error[0]:.3f} "
            f"({word[bool(t.success[0])]}, {t.steps[0]} steps)")
        self.png = show_figure(self.output, figures.start_figure(self.phi0.value, self.x0.value))


class RuleExercise:
    """Change one rule of the first stage and see the two-stage success map.

    Attributes
    ----------
    heading : ipywidgets.Dropdown
        The first-stage rule to change (a heading set S3 ... B3).
    steering : ipywidgets.Dropdown
        Its new steering set, or "(none)" to delete the rule.
    result : twostage.truck.studies.SuccessMap
        Two-stage map of the last setting (a coarse grid: every 1 in x, 10 deg in phi).
    summary : ipywidgets.HTML
    widget : ipywidgets.VBox
    """

    def __init__(self, *, x_step=1.0, phi_step=10.0):
        self.x_step, self.phi_step = x_step, phi_step
        self.heading = W.Dropdown(options=list(PHI_SETS.labels), value="B3",
                                  description="IF φ is")
        self.steering = W.Dropdown(options=[*THETA_SETS.labels, "(none)"],
                                   value=FIRST_STAGE_RULES["B3"], description="THEN θ is")
        self.summary = W.HTML()
        self.output = W.Output()
        self.result = None
        self.heading.observe(self._show_rule, names="value")
        self.steering.observe(self.update, names="value")
        self.widget = W.VBox([W.HBox([self.heading, self.steering]), self.summary, self.output])
        self.update()

    def _show_rule(self, change=None):
        """A new heading set: show its rule as it is in the chapter's first stage."""
        if self.steering.value == FIRST_STAGE_RULES[self.heading.value]:
            self.update()
        else:
            self.steering.value = FIRST_STAGE_RULES[self.heading.value]   # triggers update

    def rules(self):
        """The first stage's rules with the current change."""
        rules = dict(FIRST_STAGE_RULES)
        rules[self.heading.value] = "" if self.steering.value == "(none)" else self.steering.value
        return rules

    def update(self, change=None):
        """Rebuild the first stage and recompute the two-stage success map."""
        controller = studies.two_stage_controller(first=first_stage(self.rules()))
        self.result = studies.success_map(controller, x_step=self.x_step, phi_step=self.phi_step)
        changed = self.rules()[self.heading.value] != FIRST_STAGE_RULES[self.heading.value]
        self.summary.value = (f"rule IF φ is {self.heading.value} THEN θ is "
                              f"{self.steering.value}{' (changed)' if changed else ''}: "
                              f"the two-stage controller parks from "
                              f"<b>{100 * self.result.fraction:.1f} %</b> of "
                              f"{self.result.success.size} starts")
        self.png = show_figure(self.output, figures.plot_maps([self.result], figsize=(5.0, 4.0)))
