"""Tests of identification's numerics that a mutation audit found unpinned (issue 15).

Reference values (derivations):

=====================================  ======================================================
case                                   value
=====================================  ======================================================
centred moving average of a ramp       the ramp itself wherever the full window fits (the
                                       mean of a + b t over a window symmetric about t_k is
                                       a + b t_k); at the ends the window shrinks to the
                                       samples available: y_0 -> mean(t_0 .. t_h) = h dt / 2
constant record                        unchanged everywhere, ends included
tank step test, du = 2 %               the linearisation at 50 %, eq. (5): 1.7, 64.5 s, 6 s
                                       (the square-root outflow bends a 3.4 % response by
                                       O(dy / y*) ~ 7 %: 5 % accepted on k and T_Z)
manual output of the step test         u0 = u*(50 %) before t_p, u0 + du from t_p on
tank above its rim                     static gain 0 (the level cannot rise further)
two-point times of an FOPDT            t_1 = t_p + T_0 + T_Z ln 2, t_2 = t_p + T_0 + T_Z
                                       (paper eqs. 1-2 solved for t_1, t_2)
record jumping past 100 % between two  crossing interpolated linearly in z (ln(1 - z) is
samples                                undefined at z >= 1)
=====================================  ======================================================
"""

import math
import warnings

import numpy as np
import pytest

from twostage.identification import (
    FOPDT,
    REFERENCE_MODEL,
    LabTank,
    autotune,
    detect_steady_state,
    identify_tangent,
    identify_two_point,
    lab_tank,
    tangent_fit,
    two_point_fit,
)
from twostage.identification._fit import _moving_average


@pytest.mark.parametrize("width, h", [(1.0, 5), (2.0, 10), (0.5, 2)])   # dt = 0.1: m = 10,
def test_moving_average_passes_a_ramp_unchanged_away_from_the_ends(width, h):  # 20, 5
    t = np.arange(0.0, 10.0, 0.1)
    y = 3.0 + 2.0 * t
    ys = _moving_average(t, y, width)
    # full windows: half-width h = m // 2 samples each side; float sums: 1e-12 absolute
    np.testing.assert_allclose(ys[h:-h], y[h:-h], rtol=0, atol=1e-12)
    # the first output averages y_0 .. y_h: 3 + 2 * (h * 0.1) / 2
    assert ys[0] == pytest.approx(3.0 + 0.1 * h, abs=1e-12)
    assert ys[-1] == pytest.approx(3.0 + 2.0 * (t[-1] - 0.1 * h / 2), abs=1e-12)
    np.testing.assert_allclose(_moving_average(t, np.full_like(t, 4.0), width), 4.0,
                               rtol=0, atol=1e-12)


def test_moving_average_narrower_than_two_samples_is_the_identity():
    t = np.arange(0.0, 1.0, 0.1)
    y = np.sin(t)
    assert _moving_average(t, y, 0.0) is y
    assert _moving_average(t, y, 0.14) is y          # m = round(1.4) = 1 < 2
    assert not np.array_equal(_moving_average(t, y, 0.2), y)    # m = 2: smoothing acts


def test_tank_step_test_applies_the_step_and_identifies_the_linearisation():
    tank = lab_tank()
    r = autotune(tank, stabilization_time=200.0, deviation=0.5, du=2.0, t_max=600.0)
    u0 = tank.operating_point(50.0)
    after = r.t >= r.t_step - 1e-9
    np.testing.assert_array_equal(r.u[~after], u0)                   # manual output u0 ...
    np.testing.assert_array_equal(r.u[after], u0 + 2.0)              # ... plus du from t_p
    assert r.model.gain == pytest.approx(1.7, rel=0.05)
    assert r.model.time_constant == pytest.approx(64.5, rel=0.05)
    assert r.model.delay == pytest.approx(6.0, abs=0.2)              # one sample, dt = 0.2 s


def test_identify_tangent_passes_smoothing_and_tolerance():
    t = np.arange(0.0, 600.0, 0.5)
    y = 50.0 + REFERENCE_MODEL.step_response(t, t_step=10.0, du=10.0)
    y = y + 0.2 * np.random.default_rng(1).standard_normal(t.size)
    def fields(m):
        return m.gain, m.time_constant, m.delay

    for width in (0.0, 5.0):
        assert (fields(identify_tangent(t, y, 10.0, 10.0, y_final=67.0, smoothing=width))
                == fields(tangent_fit(t, y, 10.0, 10.0, y_final=67.0, smoothing=width).model))
    assert (identify_tangent(t, y, 10.0, 10.0, y_final=67.0, smoothing=5.0).time_constant
            != identify_tangent(t, y, 10.0, 10.0, y_final=67.0).time_constant)
    # an underdamped record falls back by ~50 % of the step: refused at the default 0.1,
    # accepted when the tolerance allows it
    tau = np.clip(t - 10.0, 0, None)
    osc = 50 + 10 * (1 - np.exp(-0.05 * tau) * np.cos(0.3 * tau))
    with pytest.raises(ValueError, match="must be monotone"):
        identify_tangent(t, osc, 10.0, 10.0)
    identify_tangent(t, osc, 10.0, 10.0, monotone_tolerance=1.0)


def test_two_point_fit_default_is_the_standard_dead_time():
    t = np.arange(0.0, 800.0, 0.5)
    y = 50.0 + REFERENCE_MODEL.step_response(t, t_step=10.0, du=10.0)
    f = two_point_fit(t, y, 10.0, 10.0, y_final=67.0)
    assert f.dead_time == "standard"
    assert f.model.delay == pytest.approx(6.0, abs=1e-8)             # t - t_p, not t_1 - t_p


def test_tank_static_gain_is_zero_above_the_rim():
    tank = lab_tank()
    # the drive whose static level would be 100.5 %: y_s(u) = s w ln(1 + e^z) inverted
    a = 100.5 / (tank.slope * tank.width)
    u = tank.threshold + tank.width * (a + math.log(-math.expm1(-a)))
    g = tank.static_gain(np.array([u, 50.0]))
    assert g[0] == 0.0 and g.dtype == float and g[1] > 0.0
    assert tank.static_gain(100.0) == 0.0


def test_two_point_times_and_fields_of_an_fopdt():
    t = np.arange(0.0, 800.0, 0.5)
    y = 50.0 + REFERENCE_MODEL.step_response(t, t_step=10.0, du=10.0)
    f = two_point_fit(t, y, 10.0, 10.0, y_final=67.0, dead_time="printed")
    # ln(1 - z) interpolation is exact for the first-order rise: rounding only
    assert f.t1 == pytest.approx(10.0 + 6.0 + 64.5 * math.log(2.0), abs=1e-8)
    assert f.t2 == pytest.approx(10.0 + 6.0 + 64.5, abs=1e-8)
    assert f.t_aux == pytest.approx(16.0, abs=1e-8) and f.dead_time == "printed"
    assert f.baseline == 50.0 and f.final == 67.0


@pytest.mark.parametrize("K, T, L", [(2.0, 0.5, 0.3), (1.0, 0.8, 0.0)])
def test_two_point_recovers_short_time_constants_and_delays(K, T, L):
    # T_Z < 1 s and T_0 < 1 s are valid models (dt = 0.01 s, delay a whole number of samples)
    t = np.arange(0.0, 20.0, 0.01)
    y = FOPDT(K, T, L).step_response(t, t_step=1.0, du=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")                                  # no warning either
        m = identify_two_point(t, y, 1.0, 1.0, y_final=K)
    assert m.time_constant == pytest.approx(T, rel=1e-9)
    assert m.delay == pytest.approx(L, abs=1e-9)


def test_two_point_crossing_past_the_final_value_is_linear():
    # z = 0, 0, 0, 1.2, 1, ...: both levels are crossed between t = 2 and t = 3, where
    # ln(1 - z) does not exist; linear interpolation: t = 2 + level / 1.2
    t = np.arange(0.0, 10.0, 1.0)
    z = np.array([0.0, 0.0, 0.0, 1.2, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    f = two_point_fit(t, z, 1.0, 1.0, y_final=1.0)
    assert f.t1 == pytest.approx(2.0 + 0.5 / 1.2)
    assert f.t2 == pytest.approx(2.0 + (1.0 - math.exp(-1.0)) / 1.2)
    # from z = 0.3 to 1.2 between t = 2 and 3: t = 2 + (level - 0.3) / 0.9
    z = np.array([0.0, 0.0, 0.3, 1.2, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    f = two_point_fit(t, z, 1.0, 1.0, y_final=1.0)
    assert f.t1 == pytest.approx(2.0 + 0.2 / 0.9)
    assert f.t2 == pytest.approx(2.0 + (1.0 - math.exp(-1.0) - 0.3) / 0.9)


def test_two_point_level_already_reached_at_the_first_sample():
    # the last sample up to t_p = 3 s and the first after it both sit at z = 0.55: the
    # response has reached 50 % at the first sample after the step, t1 = t[4] = 4 s
    t = np.arange(0.0, 10.0, 1.0)
    c = 0.55 / 0.8875                      # z = (c - c/4) / (1 - c/4) = 0.55, y0 = c/4
    y = np.array([0.0, 0.0, 0.0, c, c, 0.8, 1.0, 1.0, 1.0, 1.0])
    f = two_point_fit(t, y, 3.0, 1.0, y_final=1.0)
    assert f.t1 == 4.0 and 4.0 < f.t2 < 5.0


def test_negative_two_point_dead_time_warns_at_the_caller():
    # the response starts 2 s before the declared step: the dead time t - t_p is negative,
    # set to 0 with a warning attributed to the caller (stacklevel)
    t = np.arange(0.0, 200.0, 0.5)
    y = FOPDT(1.0, 10.0, 0.0).step_response(t, t_step=8.0, du=1.0)
    with pytest.warns(UserWarning, match="dead time .* is negative") as record:
        m = identify_two_point(t, y, 10.0, 1.0, y_final=1.0)
    assert m.delay == 0.0
    # attributed to a caller, not to the fitting module (a mutation runner's trampolines
    # add frames between the test and the library, so the exact caller is not asserted)
    assert not record[0].filename.endswith("_fit.py")


def test_two_point_crossings_of_an_ideal_step():
    # z jumps 0 -> 1 exactly between t = 2 and t = 3: ln(1 - z) is -inf at z = 1, so the
    # crossings are linear in that interval: t = 2 + level
    t = np.arange(0.0, 10.0, 1.0)
    z = np.array([0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0, 1.0])
    f = two_point_fit(t, z, 1.0, 1.0, y_final=1.0)
    assert f.t1 == 2.5 and f.t2 == pytest.approx(3.0 - math.exp(-1.0))


def test_two_point_refuses_a_record_already_settled_at_the_step():
    # the output jumped before the declared step (t_p = 3 s): the baseline (mean of the
    # samples up to t_p) is 2.5 and the last of them is already at the final level, so both
    # levels are "reached" at the first sample after the step: t1 = t2, T_Z = 0
    t = np.arange(0.0, 10.0, 1.0)
    y = np.array([0.0, 0.0, 0.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0])
    with pytest.raises(ValueError, match="times coincide"):
        two_point_fit(t, y, 3.0, 1.0)


def test_autotune_refuses_negative_noise():
    with pytest.raises(ValueError, match="noise_std must be non-negative"):
        autotune(REFERENCE_MODEL, stabilization_time=15.0, deviation=6.0, noise_std=-0.1)


def test_autotune_defaults():
    # level 50 %, t_p = 10 s, t_max = 400 s after it, dt = 0.2 s, tangent method without
    # smoothing on the record up to the detection
    r = autotune(REFERENCE_MODEL, stabilization_time=15.0, deviation=6.0)
    assert r.y[0] == 50.0 and r.t_step == 10.0 and r.du == 10.0 and r.method == "tangent"
    assert r.t[-1] == pytest.approx(410.0) and r.t[1] - r.t[0] == pytest.approx(0.2)
    used = r.used
    f = tangent_fit(r.t[used], r.y[used], 10.0, 10.0)
    assert (r.model.gain, r.model.time_constant, r.model.delay) == (
        f.model.gain, f.model.time_constant, f.model.delay)


@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(stabilization_time=0.0), ValueError, "stabilization_time must be positive"),
    (dict(deviation=-1.0), ValueError, "deviation must be positive"),
    (dict(level=0.0), ValueError, "level must lie in"),
    (dict(level=100.0), ValueError, "level must lie in"),
    (dict(dt=0.0), ValueError, "dt must be positive"),
    (dict(t_pre=0.0), ValueError, "t_pre must be positive"),
    (dict(t_max=-1.0), ValueError, "t_max must be positive"),
    (dict(du="10"), TypeError, "du must be a real number"),
    (dict(du=0.0), ValueError, "du must be positive"),
    (dict(final="median"), ValueError, "final must be one of"),
    (dict(method="tangents"), ValueError, "method must be one of"),
])
def test_autotune_argument_checks(kwargs, exc, match):
    args = dict(stabilization_time=15.0, deviation=6.0) | kwargs
    with pytest.raises(exc, match=match):
        autotune(REFERENCE_MODEL, **args)



# -- the steady-state detector's edges (paper Sec. 2: "no change of more than delta within T_s")
@pytest.mark.parametrize("reading", ["band", "window", "endpoint"])
def test_flat_record_is_steady_after_exactly_ts(reading):
    # without the departure rule a flat output is steady as soon as T_s of it exist:
    # at t = T_s (inclusive), the interval starting at t = 0
    t = np.arange(0.0, 10.0, 1.0)
    d = detect_steady_state(t, np.zeros_like(t), stabilization_time=3.0, deviation=1.0,
                            require_departure=False, reading=reading)
    assert (d.fired, d.index, d.time, d.armed_time, d.anchor_time) == (True, 3, 3.0, 0.0, 0.0)


def test_detector_baseline_rules():
    t = np.arange(0.0, 10.0, 1.0)
    # the test starts after the record: nothing after t_start, nothing declared; the baseline
    # is the mean of the samples up to t_start
    d = detect_steady_state(t, t.copy(), stabilization_time=3.0, deviation=1.0, t_start=100.0)
    assert d.fired is False and d.armed_time is None and d.baseline == pytest.approx(4.5)
    # no sample at or before t_start: the baseline is y[0], and a flat record never departs
    d = detect_steady_state(t + 5.0, np.full_like(t, 2.0), stabilization_time=3.0,
                            deviation=1.0, t_start=0.0)
    assert d.baseline == 2.0 and d.fired is False and d.armed_time is None
    d = detect_steady_state(t + 5.0, 2.0 + 0.1 * t, stabilization_time=3.0, deviation=1.0,
                            t_start=0.0)
    assert d.baseline == 2.0                                        # y[0], not y[1]
    # the sample at t_start itself belongs to the pre-step mean
    y = np.array([0.0, 0.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0, 3.0])
    d = detect_steady_state(t, y, stabilization_time=3.0, deviation=1.0, t_start=2.0)
    assert d.baseline == pytest.approx(1.0)
    # one sample after t_start: armed there, nothing declared
    d = detect_steady_state(t, np.where(t < 9, 0.0, 5.0), stabilization_time=3.0,
                            deviation=1.0, t_start=9.0)
    assert d.fired is False and d.armed_time == 9.0
    # an explicit baseline: the output sits 5 above it, so the detector is armed at once
    d = detect_steady_state(t, np.full_like(t, 5.0), stabilization_time=3.0, deviation=1.0,
                            baseline=0.0)
    assert d.baseline == 0.0 and d.armed_time == 0.0 and d.time == 3.0
    with pytest.raises(TypeError, match="baseline must be a real number"):
        detect_steady_state(t, t, stabilization_time=3.0, deviation=1.0, baseline="0")
    with pytest.raises(TypeError, match="t_start must be a real number"):
        detect_steady_state(t, t, stabilization_time=3.0, deviation=1.0, t_start="0")


# -- the tank model (Sec. 3): linearisation T = 2 sqrt(y*) / beta, k = y_s'(u*) ------------
def test_tank_linearisation_at_other_levels():
    tank = lab_tank()
    m = tank.linearise(25.0)
    assert m.time_constant == pytest.approx(64.5 * math.sqrt(25.0 / 50.0), rel=1e-12)
    assert m.gain == pytest.approx(float(tank.static_gain(tank.operating_point(25.0))))
    assert m.delay == 6.0
    # calibrated at another level, the linearisation there is eq. (5) again
    m = lab_tank(level=30.0).linearise(30.0)
    assert (m.gain, m.time_constant) == (pytest.approx(1.7, rel=1e-9), pytest.approx(64.5))


def test_tank_rhs_at_the_limits():
    tank = lab_tank()
    inflow = tank.beta * math.sqrt(float(tank.static_characteristic(50.0)))
    # an empty tank (or a solver overshoot below 0) has no outflow
    assert tank.rhs(np.array([-1.0]), np.array([50.0]))[0] == pytest.approx(inflow)
    assert tank.rhs(np.array([0.0]), np.array([50.0]))[0] == pytest.approx(inflow)
    # at the rim, filling stops (spill) but draining does not
    assert tank.rhs(np.array([100.0]), np.array([100.0]))[0] == 0.0
    assert tank.rhs(np.array([100.0]), np.array([0.0]))[0] < 0.0
    assert tank.rhs(np.array([50.0]), np.array([tank.operating_point(50.0)]))[0] == (
        pytest.approx(0.0, abs=1e-12))                                  # steady state


@pytest.mark.parametrize("kwargs, match", [
    (dict(slope=0.0), "slope must be positive"),
    (dict(threshold=-1.0), "threshold must lie in"),
    (dict(width=0.0), "width must be positive"),
    (dict(delay=-1.0), "delay must be non-negative"),
])
def test_tank_parameter_checks(kwargs, match):
    args = dict(beta=0.2, slope=1.0, threshold=20.0, width=1.0, delay=1.0) | kwargs
    with pytest.raises(ValueError, match=match):
        LabTank(**args)


@pytest.mark.parametrize("kwargs, match", [
    (dict(gain=0.0), "gain must be positive"),
    (dict(time_constant=0.0), "time_constant must be positive"),
    (dict(delay=-1.0), "delay must be non-negative"),
    (dict(level=100.0), "level must lie in"),
    (dict(threshold=101.0), "threshold must lie in"),
])
def test_lab_tank_checks(kwargs, match):
    with pytest.raises(ValueError, match=match):
        lab_tank(**kwargs)


def test_tank_plant_starts_at_its_level():
    tank = lab_tank()
    with pytest.raises(ValueError, match="level must lie in"):
        tank.plant(101.0)
    p = tank.plant(30.0)
    assert p.x0.tolist() == [30.0] and p.substeps == 2                # default 2 RK4 steps
    assert tank.plant(0.0).x0.tolist() == [0.0]                       # closed range [0, 100]
    assert tank.plant(substeps=4).x0.tolist() == [50.0] and tank.plant(substeps=4).substeps == 4
    assert p.output(np.array([100.5])) == 100.0                       # the level reads <= 100
    with pytest.raises(ValueError, match="level must lie in"):
        tank.operating_point(100.0)                                   # open range (0, 100)


def test_autotune_accepts_small_steps_and_low_operating_points():
    # any du > 0 and any level in the open range (0, 100) % are valid settings
    # (T_s = 60 s, delta = 0.05 %: the test runs to 98 % of the rise, k within 2 %)
    r = autotune(REFERENCE_MODEL, stabilization_time=60.0, deviation=0.05, du=0.5, level=0.5)
    assert r.du == 0.5 and r.y[0] == 0.5
    assert r.model.gain == pytest.approx(1.7, rel=0.02)


def test_tank_step_may_drive_the_pump_to_exactly_100_percent():
    tank = lab_tank()
    u0 = tank.operating_point(50.0)
    # u0 + du = 100 % (full delivery) is a valid step; above it the drive saturates
    r = autotune(tank, stabilization_time=15.0, deviation=3.0, du=100.0 - u0, t_max=200.0)
    assert r.u[-1] == 100.0
    with pytest.raises(ValueError, match="takes the pump drive"):
        autotune(tank, stabilization_time=15.0, deviation=3.0, du=100.5 - u0)


def test_autotune_passes_the_departure_rule():
    # without it, T_s = 5 s is "satisfied" inside the 6 s dead time: the record is cut
    # before the response moves and cannot be fitted (Sec. 2 reading, see detect_steady_state)
    with pytest.raises(ValueError, match="does not move"):
        autotune(REFERENCE_MODEL, stabilization_time=5.0, deviation=1.0, require_departure=False)


def test_autotune_fits_the_whole_used_record_with_noise():
    # the fit sees every sample from t = 0 to the detection (the baseline is their mean
    # before t_p): the same model as fitting that record directly
    r = autotune(REFERENCE_MODEL, stabilization_time=15.0, deviation=3.0, noise_std=0.05,
                 seed=2, smoothing=2.0)
    used = r.used
    assert used[0] and used.sum() == r.detection.index + 1
    f = tangent_fit(r.t[used], r.y[used], 10.0, 10.0, smoothing=2.0)
    assert (r.model.gain, r.model.time_constant, r.model.delay) == (
        f.model.gain, f.model.time_constant, f.model.delay)


@pytest.mark.parametrize("method", ["tangent", "two-point"])
def test_final_mean_is_over_the_satisfying_interval_ends_included(method):
    # final="mean": the mean of y over [anchor, detection], both samples included (docstring:
    # "the mean over the T_s interval that satisfied the test"); the response still rises
    # there, so dropping or adding a sample at either end moves the mean
    r = autotune(REFERENCE_MODEL, stabilization_time=15.0, deviation=3.0, final="mean",
                 method=method)
    d = r.detection
    ka = int(np.flatnonzero(np.isclose(r.t, d.anchor_time, rtol=0, atol=1e-9))[0])
    window = r.y[ka:d.index + 1]
    assert window.size == round((d.time - d.anchor_time) / 0.2) + 1
    assert np.ptp(window) > 0.01
    assert r.fit.final == pytest.approx(float(np.mean(window)), rel=1e-13)


def test_tangent_construction_fields():
    # Fig. 1 on the reference record: the steepest chord starts at the kink t_p + T_0 = 16 s,
    # where y is still the baseline; t_b = t_a + T_Z (T_Z within dt of 64.5 s)
    t = np.arange(0.0, 600.0, 0.5)
    y = 50.0 + REFERENCE_MODEL.step_response(t, t_step=10.0, du=10.0)
    f = tangent_fit(t, y, 10.0, 10.0, y_final=67.0)
    assert (f.t_inflection, f.y_inflection, f.baseline, f.final) == (16.0, 50.0, 50.0, 67.0)
    assert f.t_b == pytest.approx(16.0 + f.model.time_constant)
    assert 64.5 <= f.model.time_constant <= 65.0
    assert f.model.gain == pytest.approx(1.7)


def test_tangent_refuses_a_record_that_does_not_rise_after_the_step():
    # the output moved before the declared step and is flat after it: no positive chord
    t = np.arange(0.0, 6.0, 1.0)
    with pytest.raises(ValueError, match="does not rise after the step"):
        identify_tangent(t, np.array([0.0, 0.0, 10.0, 10.0, 10.0, 10.0]), 2.5, 1.0)


@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(smoothing=-1.0), ValueError, "smoothing must be non-negative"),
    (dict(monotone_tolerance=0.0), ValueError, "monotone_tolerance must be positive"),
    (dict(y_final="67"), TypeError, "y_final must be a real number"),
])
def test_tangent_argument_checks(kwargs, exc, match):
    t = np.arange(0.0, 600.0, 0.5)
    y = 50.0 + REFERENCE_MODEL.step_response(t, t_step=10.0, du=10.0)
    with pytest.raises(exc, match=match):
        identify_tangent(t, y, 10.0, 10.0, **kwargs)


def test_record_checks():
    t = np.arange(0.0, 10.0, 1.0)
    with pytest.raises(ValueError, match="t must be one-dimensional"):
        identify_two_point(t[None, :], t, 0.0, 1.0)
    with pytest.raises(ValueError, match="y must be one-dimensional"):
        identify_two_point(t, t[None, :], 0.0, 1.0)
    with pytest.raises(TypeError, match="t_step must be a real number"):
        identify_two_point(t, t, "0", 1.0)
    with pytest.raises(TypeError, match="du must be a real number"):
        identify_two_point(t, t, 0.0, "1")
    # exactly three samples after the step are enough to try
    m = identify_two_point(np.array([0.0, 1.0, 2.0, 3.0]), np.array([0.0, 0.5, 0.9, 1.0]),
                           0.0, 1.0, y_final=1.0)
    assert m.gain == 1.0


@pytest.mark.parametrize("reading", ["band", "window", "endpoint"])
def test_detector_reports_the_arming_time_when_it_never_fires(reading):
    # a ramp of 1 %/s never holds within 0.5 % for 3 s; armed once it moved 0.5 % (t = 1 s)
    t = np.arange(0.0, 10.0)
    d = detect_steady_state(t, t.copy(), stabilization_time=3.0, deviation=0.5, reading=reading)
    assert (d.fired, d.index, d.time, d.anchor_time, d.armed_time) == (False, None, None, None,
                                                                      1.0)
    assert d.fired is False and d.baseline == 0.0


def test_step_test_records_the_noise_free_output():
    r = autotune(REFERENCE_MODEL, stabilization_time=15.0, deviation=3.0, noise_std=0.1, seed=3)
    assert r.y_true.shape == r.y.shape
    np.testing.assert_allclose(r.y_true, 50.0 + REFERENCE_MODEL.step_response(
        r.t, t_step=10.0, du=10.0), rtol=0, atol=1e-12)
    assert 0.05 < np.std(r.y - r.y_true) < 0.15                      # the 0.1 % noise


def test_tangent_fit_default_tolerance_refuses_oscillation():
    t = np.arange(0.0, 200.0, 0.5)
    tau = np.clip(t - 10.0, 0, None)
    y = 50 + 10 * (1 - np.exp(-0.05 * tau) * np.cos(0.3 * tau))     # falls back ~50 %
    with pytest.raises(ValueError, match="must be monotone"):
        tangent_fit(t, y, 10.0, 10.0)


def test_tangent_without_dead_time_does_not_warn():
    # FOPDT without delay, step on a sample: the steepest chord starts at t_p with z = 0, so
    # the tangent meets the baseline at t_p exactly: T_0 = 0, no "before the step" warning
    t = np.arange(0.0, 200.0, 0.5)
    y = FOPDT(1.0, 10.0, 0.0).step_response(t, t_step=10.0, du=1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        m = identify_tangent(t, y, 10.0, 1.0, y_final=1.0)
    assert m.delay == 0.0


def test_tangent_negative_delay_warning_points_past_the_library():
    t = np.arange(0.0, 100.0, 1.0)
    y = np.zeros_like(t)
    y[9:] = 5 * (1 - np.exp(-(t[9:] - 9) / 10))             # starts before t_step = 10
    with pytest.warns(UserWarning, match="before the step") as record:
        identify_tangent(t, y, 10.0, 1.0)
    assert not record[0].filename.endswith("_fit.py")


def test_tangent_fall_back_equal_to_the_tolerance_is_allowed():
    # y falls from 10 to 9 of a 10 % step: a fall-back of exactly (1.0 - 0.9) of it;
    # monotone_tolerance is the largest fall-back *allowed*
    t = np.arange(0.0, 6.0, 1.0)
    y = np.array([0.0, 0.0, 5.0, 10.0, 9.0, 10.0])
    identify_tangent(t, y, 1.0, 1.0, y_final=10.0, monotone_tolerance=1.0 - 0.9)
    with pytest.raises(ValueError, match="must be monotone"):
        identify_tangent(t, y, 1.0, 1.0, y_final=10.0, monotone_tolerance=0.09)


def test_endpoint_reading_compares_with_the_sample_ts_earlier():
    # ramp 1 %/s to 10 %, then flat; T_s = 4 s, delta = 1 %: |y_k - y(t_k - 4)| <= 1 first at
    # t = 13 (y = 10 against y(9) = 9), anchor 9 s
    t = np.arange(0.0, 30.0, 1.0)
    d = detect_steady_state(t, np.minimum(t, 10.0), stabilization_time=4.0, deviation=1.0,
                            reading="endpoint")
    assert (d.fired, d.time, d.anchor_time, d.baseline) == (True, 13.0, 9.0, 0.0)


def test_window_history_counts_from_the_first_sample():
    # a flat record starting at t = 5 s: T_s = 3 s of history exist first at t = 8 s
    t = np.arange(5.0, 15.0, 1.0)
    d = detect_steady_state(t, np.zeros_like(t), stabilization_time=3.0, deviation=1.0,
                            require_departure=False, t_start=5.0, reading="window")
    assert (d.time, d.anchor_time) == (8.0, 5.0)


def test_tangent_passes_through_the_record_at_the_inflection():
    # two equal lags, y = 50 + 10 (1 - (1 + tau/T) e^{-tau/T}): the steepest chord starts near
    # the inflection tau = T, mid-rise; the tangent point lies on the record (no smoothing)
    t = np.arange(0.0, 300.0, 0.5)
    tau = np.clip(t - 10.0, 0.0, None) / 20.0
    y = 50.0 + 10.0 * (1.0 - (1.0 + tau) * np.exp(-tau))
    f = tangent_fit(t, y, 10.0, 10.0, y_final=60.0)
    k = int(np.flatnonzero(t == f.t_inflection)[0])
    assert f.t_inflection == pytest.approx(30.0, abs=0.5)           # tau = T = 20 s
    assert f.y_inflection == pytest.approx(y[k], rel=1e-14)
    assert 52.0 < f.y_inflection < 53.5                              # 50 + 10 (1 - 2/e)


# -- records: the shortest accepted record and strictly increasing time (issue 15) -----------

def test_two_samples_are_a_record_and_repeated_instants_are_not():
    # _record promises "at least 2 samples": a two-sample record flat within the band is
    # steady after T_s = 1 s, the second sample (band reading, timer started at sample 0)
    d = detect_steady_state([0.0, 1.0], [5.0, 5.0], stabilization_time=1.0, deviation=1.0,
                            require_departure=False)
    assert d.fired and d.index == 1 and d.time == 1.0
    with pytest.raises(ValueError, match="at least 2 samples, got 1"):
        detect_steady_state([0.0], [5.0], stabilization_time=1.0, deviation=1.0)
    # a repeated instant (dt = 0) is not strictly increasing, in both entry points
    with pytest.raises(ValueError, match="strictly increasing"):
        detect_steady_state([0.0, 1.0, 1.0, 2.0], [5.0] * 4, stabilization_time=1.0,
                            deviation=1.0)
    t = np.array([0.0, 1.0, 2.0, 2.0, 3.0, 4.0, 5.0])
    with pytest.raises(ValueError, match="strictly increasing"):
        two_point_fit(t, 1.0 - np.exp(-np.maximum(t - 1.0, 0.0)), 1.0, 1.0)


# -- "the response does not move": |y_end - y0| <= 1e-9 max(1, max|y|) (issue 15) ------------

def _fopdt_record(scale):
    t = np.arange(0.0, 200.0, 0.5)
    y = scale * REFERENCE_MODEL.step_response(t, t_step=10.0, du=1.0) / REFERENCE_MODEL.gain
    return t, y


@pytest.mark.parametrize("scale, moves", [
    (1.5e-9, True),        # |y| < 1: the threshold is 1e-9 absolute
    (0.5e-9, False),
    (2.0e3 * 1.5e-9, True),  # |y| = 3e-6 < 1: still absolute
])
def test_the_no_movement_threshold_is_absolute_below_one(scale, moves):
    t, y = _fopdt_record(scale)
    if moves:
        m = two_point_fit(t, y, 10.0, 1.0, y_final=scale).model
        # the identified gain is the move itself (du = 1), so the record was accepted as is
        assert m.gain == pytest.approx(scale, rel=1e-9)
    else:
        with pytest.raises(ValueError, match="does not move"):
            two_point_fit(t, y, 10.0, 1.0, y_final=scale)


def test_the_no_movement_threshold_is_inclusive_and_relative_above_one():
    t, y = _fopdt_record(1.0)
    # exactly on the threshold (baseline 0, final level 1e-9, max|y| <= 1): does not move
    with pytest.raises(ValueError, match="does not move"):
        two_point_fit(t, y * 1e-9, 10.0, 1.0, y_final=1e-9)
    # a 1000 % offset: the threshold is 1e-9 * 1000 = 1e-6, so a 5e-7 move does not count
    with pytest.raises(ValueError, match="does not move"):
        two_point_fit(t, 1000.0 + 5e-7 * y, 10.0, 1.0, y_final=1000.0 + 5e-7)
    m = two_point_fit(t, 1000.0 + 5e-6 * y, 10.0, 1.0, y_final=1000.0 + 5e-6).model
    assert m.gain == pytest.approx(5e-6, rel=1e-3)       # 1e-3: 1000 + 5e-6 y keeps 10 digits


# -- the tank's own equations (tank.py docstring; issue 15) -----------------------------------

def test_tank_rhs_is_torricelli_below_the_rim_and_spills_at_it():
    tank = lab_tank()
    u = tank.operating_point(50.0) + 10.0
    inflow = math.sqrt(float(tank.static_characteristic(u)))
    for y in (0.0, 0.25, 0.81, 50.0, 99.0):       # dy/dt = beta (sqrt(y_s(u)) - sqrt(y))
        assert tank.rhs(np.array([y]), np.array([u]))[0] == pytest.approx(
            tank.beta * (inflow - math.sqrt(y)), rel=1e-12)
    # a level below 0 (a solver overshoot) drains like an empty tank
    assert tank.rhs(np.array([-1e-3]), np.array([u]))[0] == pytest.approx(tank.beta * inflow)
    # at the rim: inflow above the outflow cannot raise the level; outflow still drains
    full = tank.operating_point(99.9) + 20.0
    assert tank.rhs(np.array([100.0]), np.array([full]))[0] == 0.0
    assert tank.rhs(np.array([100.0]), np.array([0.0]))[0] == pytest.approx(
        tank.beta * (math.sqrt(float(tank.static_characteristic(0.0))) - 10.0))


def test_tank_parameter_ranges_are_the_documented_ones():
    # level: the open interval (0, 100) %; threshold: the closed interval [0, 100] %
    for level in (0.0, 100.0):
        with pytest.raises(ValueError, match=r"level must lie in \(0.0, 100.0\)"):
            lab_tank(level=level)
    assert lab_tank(level=4.5, gain=1.7, width=2.5).linearise(4.5).gain == pytest.approx(1.7)
    assert lab_tank(level=0.9, gain=0.1, width=2.5).linearise(0.9).gain == pytest.approx(0.1)
    for threshold in (0.0, 0.5, 100.0):
        assert lab_tank(threshold=threshold).threshold == threshold
        assert LabTank(beta=0.1, slope=1.0, threshold=threshold, width=1.0,
                       delay=1.0).threshold == threshold
    with pytest.raises(ValueError, match=r"threshold must lie in \[0.0, 100.0\]"):
        lab_tank(threshold=100.5)
    with pytest.raises(ValueError, match=r"threshold must lie in \[0.0, 100.0\]"):
        LabTank(beta=0.1, slope=1.0, threshold=100.5, width=1.0, delay=1.0)
