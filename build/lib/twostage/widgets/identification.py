"""Widget exercises of the LB600 chapter: steady-state settings, and tuning-rule choice.

Both builders return an object with the ipywidgets controls as attributes,
``update()`` (also called on every control change), the last result in
``.result`` and ``.widget`` to display. No numerics here: every callback calls
:mod:`twostage.identification` or :mod:`twostage.tuning`; figures are shown with
:func:`twostage.widgets.output.show_figure`.

The kernel-free static version of the key exploration is
:func:`twostage.identification.detection_figure` (δ, T_s -> Figure).
"""

from __future__ import annotations

import ipywidgets as widgets

from ..identification import (
    LABORATORY_NOISE_STD,
    REFERENCE_MODEL,
    autotune,
    closed_loop,
    lab_tank,
    plot_closed_loops,
    plot_step_test,
)
from ..tuning import RULES, tune
from .output import show_figure

__all__ = ["build_detection_widget", "build_tuning_widget", "DetectionWidget", "TuningWidget"]


class DetectionWidget:
    """δ and T_s sliders over one LB600 step test (see :func:`build_detection_widget`).

    Attributes
    ----------
    deviation, stabilization_time : ipywidgets.FloatSlider
    method : ipywidgets.ToggleButtons
    noise : ipywidgets.Checkbox
        Laboratory measurement noise on/off.
    result : StepTest or None
        Last step test (None if the last settings gave an error).
    figure : matplotlib Figure or None
        Last figure drawn (closed; shown in `out` when running in a kernel).
    message : str
        Empty, or the error of the last update (e.g. "never settled").
    widget : ipywidgets.VBox
    """

    def __init__(self, plant=None, *, deviation=1.0, stabilization_time=15.0, seed=0):
        self.plant = REFERENCE_MODEL if plant is None else plant
        self.seed = seed
        self.deviation = widgets.FloatSlider(value=deviation, min=0.5, max=6.0, step=0.5,
                                             description="δ (%)", continuous_update=False)
        self.stabilization_time = widgets.FloatSlider(
            value=stabilization_time, min=2.0, max=60.0, step=1.0, description="T_s (s)",
            continuous_update=False)
        self.method = widgets.ToggleButtons(options=[("ZN tangent", "tangent"),
                                                     ("CC two-point", "two-point")],
                                            value="tangent", description="method")
        self.noise = widgets.Checkbox(value=False, description="lab noise")
        self.out = widgets.Output()
        self.status = widgets.HTML()
        self.result = None
        self.message = ""
        for w in (self.deviation, self.stabilization_time, self.method, self.noise):
            w.observe(self._on_change, names="value")
        self.widget = widgets.VBox([widgets.HBox([self.deviation, self.stabilization_time]),
                                    widgets.HBox([self.method, self.noise]), self.status,
                                    self.out])
        self.update()

    def _on_change(self, change):
        self.update()

    def update(self):
        """Rerun the step test for the current controls and redraw."""
        noise = LABORATORY_NOISE_STD if self.noise.value else 0.0
        try:
            self.result = autotune(self.plant, stabilization_time=self.stabilization_time.value,
                                   deviation=self.deviation.value, method=self.method.value,
                                   noise_std=noise, seed=self.seed,
                                   smoothing=2.0 if noise else 0.0)
            self.message = ""
        except ValueError as err:
            self.result, self.message = None, str(err)
        self.figure = None
        if self.result is not None:
            self.figure, ax = plot_step_test(self.result)
            ax.set_xlim(0.0, max(150.0, self.result.detection.time + 40.0))
        show_figure(self.out, self.figure)
        if self.result is None:
            self.status.value = f"<b>no model:</b> {self.message}"
        else:
            e = self.result.model.relative_errors(REFERENCE_MODEL)
            wait = self.result.detection.time - self.result.t_step
            self.status.value = (f"declared steady {wait:.1f} s after the step; errors "
                                 f"T0 {e[0]:.1f} %, T {e[1]:.1f} %, k {e[2]:.1f} %")
        return self.result


def build_detection_widget(plant=None, **kwargs):
    """Build the δ / T_s exercise: step record, detection instant, identified model.

    Examples
    --------
    >>> w = build_detection_widget()
    >>> w.deviation.value = 6.0
    >>> round(w.result.model.gain, 2)
    0.83
    """
    return DetectionWidget(plant, **kwargs)


class TuningWidget:
    """Tuning-rule chooser closing the loop on the nonlinear tank.

    Attributes
    ----------
    rule : ipywidgets.Dropdown
        A key of :data:`twostage.tuning.RULES`.
    controller : ipywidgets.ToggleButtons
        "PI" or "PID".
    model_source : ipywidgets.Dropdown
        "reference" (eq. 5) or an autotune setting "δ %, T_s s".
    result : ClosedLoop or None
        Last closed-loop run (None if the rule does not apply, see `message`).
    reference_result : ClosedLoop or None
        The same rule tuned on eq. (5), for comparison.
    figure : matplotlib Figure or None
        Last figure drawn.
    widget : ipywidgets.VBox
    """

    SOURCES = {"reference eq. (5)": None, "autotune δ = 1 %, T_s = 5 s": (1.0, 5.0),
               "autotune δ = 1 %, T_s = 15 s": (1.0, 15.0),
               "autotune δ = 6 %, T_s = 15 s": (6.0, 15.0)}

    def __init__(self, *, rule="Ziegler-Nichols", controller="PI", method="tangent"):
        self.tank = lab_tank()
        self.method = method
        self.rule = widgets.Dropdown(options=list(RULES), value=rule, description="rule")
        self.controller = widgets.ToggleButtons(options=["PI", "PID"], value=controller,
                                                description="controller")
        self.model_source = widgets.Dropdown(options=list(self.SOURCES),
                                             value="autotune δ = 1 %, T_s = 5 s",
                                             description="model")
        self.out = widgets.Output()
        self.status = widgets.HTML()
        self.result = self.reference_result = None
        self.model = None
        self.message = ""
        self._reference_cache = {}
        for w in (self.rule, self.controller, self.model_source):
            w.observe(self._on_change, names="value")
        self.widget = widgets.VBox([widgets.HBox([self.rule, self.controller]),
                                    self.model_source, self.status, self.out])
        self.update()

    def _on_change(self, change):
        self.update()

    def _identified(self):
        setting = self.SOURCES[self.model_source.value]
        if setting is None:
            return REFERENCE_MODEL
        return autotune(REFERENCE_MODEL, deviation=setting[0], stabilization_time=setting[1],
                        method=self.method).model

    def update(self):
        """Tune with the chosen rule on the chosen model, close the loop, redraw."""
        self.model = self._identified()
        try:
            params = tune(self.model, self.rule.value, self.controller.value)
            ref_params = tune(REFERENCE_MODEL, self.rule.value, self.controller.value)
        except ValueError as err:
            self.result = self.reference_result = None
            self.message = str(err)
        else:
            self.message = ""
            self.result = closed_loop(self.tank, params)
            self.reference_result = closed_loop(self.tank, ref_params)
        self.figure = None
        if self.result is not None:
            self.figure, _ = plot_closed_loops({"tuned on the chosen model": self.result,
                                                "tuned on eq. (5)": self.reference_result})
        show_figure(self.out, self.figure)
        if self.result is None:
            self.status.value = f"<b>rule not applicable:</b> {self.message}"
        else:
            p = self.result.parameters
            self.status.value = (f"model {self.model!r}; settings K = {p.K:.3g}, "
                                 f"Ti = {p.Ti:.3g} s, Td = {p.Td:.3g} s")
        return self.result


def build_tuning_widget(**kwargs):
    """Build the tuning-rule chooser: closed loop on the tank for the chosen rule and model.

    Examples
    --------
    >>> w = build_tuning_widget()
    >>> w.rule.value = "SIMC"
    >>> w.result.parameters.Td
    0.0
    """
    return TuningWidget(**kwargs)
