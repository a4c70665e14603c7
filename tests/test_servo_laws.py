"""The servo laws' documented edge rules, defaults and closed forms (issue 15).

These pin what survived the servo mutation run:

* the time-optimal law on the switching curve (s = 0: u = -u_max sgn(y)), its float
  result for one run and its +0.0 at the target (the docstring example);
* the supervisor's output partition: "TO" and "PDI" complementary shoulders on the
  stage axis with centres 0 and 1, so the centre-average output is
  o_PDI = mu_small(|e|) mu_small(|y|) (:func:`twostage.servo.supervisor_rules`);
* the PDI's default limit u_max = 1 as seen by its conditional integration;
* :func:`twostage.servo.model.minimum_time_analytic` with tau != 1 and y0 != 0 against
  the closed-form braking time from the switching curve, and the argument names in
  the validators' messages;
* the plant's documented 4 RK4 substeps and the `substeps` argument reaching it.
"""

import math

import numpy as np
import pytest

from twostage.servo import PDI, TWO_STAGE, TimeOptimalLaw, supervisor_rules
from twostage.servo.model import minimum_time_analytic, servo_plant, switching_curve

# e.g. the supervisor's thresholds of the tuned set, with the blend zone on both inputs
E_SMALL, E_LARGE, V_SMALL, V_LARGE = (TWO_STAGE.e_small, TWO_STAGE.e_large,
                                      TWO_STAGE.v_small, TWO_STAGE.v_large)


def _mu_small(z, a, b):
    # left shoulder: 1 up to a, linear to 0 at b
    return float(np.clip((b - z) / (b - a), 0.0, 1.0))


# ---------------------------------------------------------------- time-optimal law


@pytest.mark.parametrize("vel", [0.5, -0.5, 0.9])
def test_time_optimal_law_on_the_curve_follows_it(vel):
    # docstring: on the curve (s = 0) the control that follows it, -u_max sgn(y);
    # the state is built with switching_curve itself, so s = 0 exactly
    law = TimeOptimalLaw()
    x = float(switching_curve(vel))
    assert law(0.0, [x, vel]) == -math.copysign(1.0, vel)


def test_time_optimal_law_sign_of_s_off_the_curve():
    # s = (x - r) - x_c(y) = 1 at (1, 0): right of the curve, u = -u_max sgn(s) = -1
    assert TimeOptimalLaw()(0.0, [1.0, 0.0]) == -1.0
    assert TimeOptimalLaw(u_max=2.0)(0.0, [-1.0, 0.0]) == 2.0


def test_time_optimal_law_returns_a_float_and_plus_zero_at_the_target():
    # docstring example: law(...) gives (1.0, -1.0, 0.0), plain floats for one run,
    # and 0.0 (not -0.0) at the target itself
    law = TimeOptimalLaw()
    out = law(1.0, [0.0, 0.0]), law(1.0, [0.95, 0.5]), law(0.0, [0.0, 0.0])
    assert all(type(u) is float for u in out)
    assert repr(out) == "(1.0, -1.0, 0.0)"
    assert math.copysign(1.0, law(0.0, [0.0, 0.0])) == 1.0
    # a batch stays an array
    assert isinstance(law(np.zeros(3), np.zeros((3, 2))), np.ndarray)


# ---------------------------------------------------------------- supervisor rules


def test_supervisor_output_sets_are_complementary_shoulders_with_centres_0_and_1():
    # docstring: output sets "TO" (centre 0) and "PDI" (centre 1) on the stage axis;
    # each is 1 at its own centre and 0 at the other's, and they sum to 1 in between
    out = supervisor_rules(TWO_STAGE).output
    assert out.labels == ("TO", "PDI")
    assert out.centres.tolist() == [0.0, 1.0]
    to, pdi = out.sets
    s = np.linspace(0.0, 1.0, 11)
    assert to(0.0) == 1.0 and to(1.0) == 0.0
    assert pdi(0.0) == 0.0 and pdi(1.0) == 1.0
    # tolerance: the two linear edges are evaluated separately, rounding only
    np.testing.assert_allclose(to(s) + pdi(s), 1.0, atol=1e-15)


@pytest.mark.parametrize("e, vel", [(0.0, 0.0), (0.05, 0.0), (0.0, 0.2), (0.06, 0.1),
                                    (0.5, 0.0), (0.0, 1.0)])
def test_supervisor_centre_average_is_the_pdi_share(e, vel):
    # docstring: centre-average defuzzification gives o_PDI = mu_small(|e|) mu_small(|y|)
    rb = supervisor_rules(TWO_STAGE)
    expected = _mu_small(e, E_SMALL, E_LARGE) * _mu_small(vel, V_SMALL, V_LARGE)
    # tolerance: products and one division of numbers in [0, 1]
    assert float(rb(e, vel)) == pytest.approx(expected, abs=1e-12)


# ---------------------------------------------------------------- PDI


def test_pdi_default_limit_is_one_for_the_anti_windup():
    # docstring: u_max, the loop's limit, for the anti-windup test; default 1.
    # e = 1, Kp = 1.5: u = 1.5 > 1 with the error driving it further, so z must hold
    c = PDI(1.5, 1.0, 0.0, dt=0.1)
    assert c.u_max == 1.0
    assert c(1.0, [0.0, 0.0]) == 1.5
    assert c(1.0, [0.0, 0.0]) == 1.5                    # z did not advance
    # inside the limit (u_max = 2) the same request integrates: 1.5 + Ki e h
    wide = PDI(1.5, 1.0, 0.0, dt=0.1, u_max=2.0)
    wide(1.0, [0.0, 0.0])
    assert wide(1.0, [0.0, 0.0]) == pytest.approx(1.6, abs=1e-12)   # rounding only


# ---------------------------------------------------------------- minimum time


@pytest.mark.parametrize("tau, y0", [(2.0, 0.5), (0.8, -0.3), (1.2, 0.7)])
def test_minimum_time_from_the_curve_is_the_braking_time(tau, y0):
    # on the switching curve of the plant with time constant tau the time-optimal
    # control brakes straight to the origin: dy/dt = (-sgn(y0) - y) / tau gives
    # |y|(t) = -1 + (1 + |y0|) e^(-t / tau), zero at T = tau ln(1 + |y0|)
    x0 = float(switching_curve(y0, tau=tau))
    T = minimum_time_analytic(x0, y0, tau=tau)
    # tolerance: closed forms, rounding of the log/exp only
    assert T == pytest.approx(tau * math.log1p(abs(y0)), rel=1e-9)


def test_minimum_time_scales_with_tau_at_a_moving_start():
    # docstring: T_tau(x0, y0) = tau T_1(x0 / tau, y0), the velocity unchanged
    T = minimum_time_analytic(-2.0, 0.3, tau=2.0)
    assert T == pytest.approx(2.0 * minimum_time_analytic(-1.0, 0.3), rel=1e-12)
    assert T != pytest.approx(2.0 * minimum_time_analytic(-1.0, 0.0), rel=1e-3)


@pytest.mark.parametrize("kwargs, error, message", [
    (dict(x0="a"), TypeError, "^x0 must be a real number"),
    (dict(x0=-1.0, y0="a"), TypeError, "^y0 must be a real number"),
    (dict(x0=-1.0, tau=0.0), ValueError, "^tau must be positive"),
    (dict(x0=-1.0, tau="a"), TypeError, "^tau must be a real number"),
])
def test_minimum_time_errors_name_the_argument(kwargs, error, message):
    with pytest.raises(error, match=message):
        minimum_time_analytic(**kwargs)


def test_switching_curve_errors_name_the_argument():
    with pytest.raises(ValueError, match="^tau must be positive"):
        switching_curve(0.5, tau=0.0)
    with pytest.raises(ValueError, match="^u_max must be positive"):
        switching_curve(0.5, u_max=0.0)


# ---------------------------------------------------------------- plant


def test_servo_plant_substeps_default_and_argument():
    # docstring: RK4 with `substeps` per sample; 4 substeps at h = 0.05 give ~1e-10
    assert servo_plant().substeps == 4
    assert servo_plant(substeps=1).substeps == 1
    assert servo_plant(substeps=9).substeps == 9
