"""Tests for twostage.identification.tank: the laboratory tank of Obstawski (2013), Sec. 3-4.

Reference data
--------------
==================================  ===================  ==============================
quantity                            value                source
==================================  ===================  ==============================
linearised model at 50 % level      1.7 e^{-6s}/(64.5s+1)  paper eq. (5)
static characteristic               nonlinear < ~35 % input, near-linear above   Sec. 4, Fig. 4
==================================  ===================  ==============================
"""

import numpy as np
import pytest

from twostage.identification import (
    LABORATORY_NOISE_STD,
    REFERENCE_MODEL,
    LabTank,
    autotune,
    lab_tank,
    plot_static_characteristic,
)
from twostage.identification._autotune import _StepInput, _tank_record
from twostage.simulate import NonlinearPlant, simulate_loop


def test_linearisation_gives_eq5():
    m = lab_tank().linearise(50.0)
    # calibrated by a root solve to xtol 1e-14: equal to eq. (5) to rounding
    assert m.gain == pytest.approx(1.7, rel=1e-9)
    assert m.time_constant == pytest.approx(64.5, rel=1e-12)
    assert m.delay == 6.0


@pytest.mark.slow
def test_linearisation_matches_small_step_simulation():
    tank = lab_tank()
    u0 = tank.operating_point(50.0)
    res = simulate_loop(tank.plant(50.0), lambda r, y: u0 + 1.0, 400.0, dt=0.2,
                        delay=tank.delay, u_initial=u0)
    lin = REFERENCE_MODEL.step_response(res.t, du=1.0)
    # a 1 % step moves the level by 1.7 %; the square-root nonlinearity bends the response
    # by O(Δy / y*) = 3 %: accept 4 % of Δy
    assert np.max(np.abs(res.y - 50.0 - lin)) < 0.04 * 1.7


def test_static_characteristic_shape():
    tank = lab_tank()
    u_full = tank.operating_point(99.999)
    g35 = tank.static_gain(np.linspace(35.0, u_full - 0.1, 50))
    # near-linear above 35 %: the local gain stays within 6 % of the linear slope
    assert np.all(g35 >= 0.94 * tank.slope) and np.all(g35 <= tank.slope)
    # strongly nonlinear below: the gain at 25 % is under a third of it, at 10 % ~ 0
    assert tank.static_gain(25.0) < tank.slope / 3
    assert tank.static_gain(10.0) < 1e-2
    y = tank.static_characteristic(np.array([0.0, 100.0]))
    assert y[0] < 1e-3 and y[1] == 100.0                    # empty; spills at the rim


def test_operating_point_inverts_the_characteristic():
    tank = lab_tank()
    for level in (1.0, 20.0, 50.0, 90.0):
        assert tank.static_characteristic(tank.operating_point(level)) == pytest.approx(level)


@pytest.mark.slow
def test_steady_state_holds_and_rim_caps_level():
    tank = lab_tank()
    u0 = tank.operating_point(50.0)
    res = simulate_loop(tank.plant(50.0), lambda r, y: u0, 100.0, dt=0.5, delay=tank.delay,
                        u_initial=u0)
    assert np.max(np.abs(res.y - 50.0)) < 1e-9
    full = simulate_loop(tank.plant(90.0), lambda r, y: 100.0, 600.0, dt=0.5)
    assert full.y.max() <= 100.0 + 1e-9 and full.y[-1] == pytest.approx(100.0, abs=0.2)


@pytest.mark.slow
def test_seeded_noise_is_reproducible():
    kw = dict(stabilization_time=15.0, deviation=3.0, noise_std=LABORATORY_NOISE_STD)
    a = autotune(lab_tank(), seed=5, **kw)
    b = autotune(lab_tank(), seed=5, **kw)
    c = autotune(lab_tank(), seed=6, **kw)
    np.testing.assert_array_equal(a.y, b.y)
    assert not np.array_equal(a.y, c.y)
    # the same seed gives the same identified model; noise is what changes it
    assert (a.model.gain, a.model.time_constant, a.model.delay) == (
        b.model.gain, b.model.time_constant, b.model.delay)
    assert a.model.time_constant != c.model.time_constant


def test_validation():
    with pytest.raises(ValueError, match="level must lie in"):
        lab_tank().operating_point(0.0)
    with pytest.raises(ValueError, match="width must be positive"):
        lab_tank(width=-1.0)
    with pytest.raises(ValueError, match="beta must be positive"):
        LabTank(beta=0.0, slope=1.0, threshold=20.0, width=1.0, delay=1.0)
    with pytest.raises(ValueError, match="no pump characteristic"):
        lab_tank(gain=100.0)   # slope can never be that steep at 50 %
    with pytest.raises(ValueError, match="takes the pump drive"):
        autotune(lab_tank(), stabilization_time=5.0, deviation=1.0, du=50.0)


def test_static_characteristic_figure():
    fig, axes = plot_static_characteristic(lab_tank())
    assert len(axes) == 2 and axes[0].get_xlabel() == "pump drive u (%)"
    with pytest.raises(TypeError, match="tank must be a LabTank"):
        plot_static_characteristic(REFERENCE_MODEL)


def test_tank_step_is_the_generic_rk4_bit_for_bit():
    """The tank's float RK4 step (speed) is NonlinearPlant's RK4 on LabTank.rhs, exactly."""
    tank = lab_tank()
    plant = tank.plant(50.0)
    generic = NonlinearPlant(plant.rhs, plant.output, plant.x0, plant.substeps).stepper(0.2)
    fast = plant.stepper(0.2)
    rng = np.random.default_rng(0)
    # levels across the range, below empty and past the rim (the spill clamp); drives 0-100 %
    for x, u in zip(rng.uniform(-1.0, 101.0, 500), rng.uniform(0.0, 100.0, 500), strict=True):
        a, b = generic(np.array([x]), np.array([u])), fast(np.array([x]), np.array([u]))
        assert a.shape == b.shape == (1,) and a.tobytes() == b.tobytes(), (x, u)


@pytest.mark.slow
def test_tank_step_record_is_simulate_loops_bit_for_bit():
    """autotune's tank record (one cached noise-free run + noise) is simulate_loop's record."""
    tank = lab_tank()
    u0 = tank.operating_point(50.0)
    p = tank.plant(50.0)
    generic = NonlinearPlant(p.rhs, p.output, p.x0, p.substeps)    # the generic RK4 step
    for noise, seed in ((0.0, None), (LABORATORY_NOISE_STD, 3), (0.2, 3)):
        res = simulate_loop(generic, _StepInput(u0, 10.0, 10.0), 410.0, dt=0.2,
                            delay=tank.delay, noise_std=noise, seed=seed, u_initial=u0)
        t, y_true, y, u = _tank_record(tank, 50.0, 10.0, 0.2, 10.0, 400.0, noise, seed)
        for got, want in ((t, res.t), (y_true, res.y), (y, res.y_measured), (u, res.u)):
            assert got.tobytes() == want.tobytes()
    # the cached run is not shared with the caller, nor y with y_true (as in simulate_loop)
    t, y_true, y, u = _tank_record(tank, 50.0, 10.0, 0.2, 10.0, 400.0, 0.0, None)
    assert not np.shares_memory(y, y_true)
    y_true[:] = t[:] = u[:] = 0.0
    t, y_true, y, u = _tank_record(tank, 50.0, 10.0, 0.2, 10.0, 400.0, 0.0, None)
    assert (t[-1], y_true[0], u[0]) == (res.t[-1], res.y[0], res.u[0])
